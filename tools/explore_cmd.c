/* bobsim explore: a map of a bike's design space (the ensemble driver, ensemble.h).
 *
 *   bobsim explore MODEL --samples N [--design sobol|halton|lhs] [--csv FILE] ...
 *
 * Quasi-random samples of the design variables (those `bobsim optimize` varies, within
 * their bounds), each evaluated as the optimizer evaluates a design: the constraints and
 * the steady-state damper power. Prints the counts (failed, infeasible and why), the best
 * feasible design, the Pareto fronts of damper power against anti-squat at sag and
 * against the suspension links' mass (all minimized: anti-squat costs pedal kickback,
 * mass costs weight), and which variables matter: standardized regression coefficients
 * of power, anti-squat and mass over the feasible designs. Writes every sample, the
 * feasible set and the fronts as CSV and the pairwise scatter plots (gnuplot).
 */
#include "cli.h"
#include "opt_table.h"
#include "design_opts.h"
#include "ens_cli.h"

#include "ensemble.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void usage_explore(FILE *to)
{
    fprintf(to,
            "usage: bobsim explore MODEL --samples N [options]\n"
            "Samples the design variables of MODEL (as optimize: the parameters marked\n"
            "`design: true`, or --vars) quasi-randomly within their bounds and evaluates\n"
            "each design with the optimizer's constraints and objective. Runs on every MPI\n"
            "rank when started by mpirun or srun, with the same output. Options:\n"
            "  --samples N           designs to evaluate (1 to 10000000)\n"
            "  --design sobol|halton|lhs   the sample design (default sobol; GSL)\n"
            "  --seed S              the Latin hypercube's seed (default 1)\n"
            "  --no-screen           simulate every design; by default a design that already\n"
            "                        violates a constraint of the stroke sweep or the mass is\n"
            "                        not simulated (its power and the run's constraints empty)\n");
    bob_design_cli_help(to);
    fprintf(to, "  --csv FILE            every sample (FILE.part: the checkpoint)\n"
                "  --resume              go on from FILE.part of a stopped run\n"
                "  --feasible FILE       the feasible designs as CSV\n"
                "  --pareto FILE         the two Pareto fronts as CSV\n"
                "  --plot FILE.png       pairwise scatter plots of the variables (feasible\n"
                "                        designs coloured by damper power)\n"
                "  --pareto-plot FILE.png  the two fronts over the feasible designs\n"
                "  --quiet               no progress on stderr\n");
}

static void number_field(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.9g", v);
    else
        fputc(',', f);
}

static void sample_row(FILE *f, const bob_opt_problem *p, const bob_explore_result *r, long k)
{
    fprintf(f, "%ld,%d,%d", k, r->ens.status[k], r->feasible[k]);
    for (int i = 0; i < p->nvars; i++)
        fprintf(f, ",%.9g", r->x[(size_t)k * p->nvars + i]);
    number_field(f, bob_explore_objective(p, r, k));
    for (int i = 0; i < p->ncons; i++)
        number_field(f, bob_explore_con(p, r, k, i));
    for (int i = 0; i < p->nextra; i++)
        number_field(f, bob_explore_extra(p, r, k, i));
    fputc(',', f);
    bob_ens_cli_quoted(f, r->ens.msg[k]);
    fputc('\n', f);
}

static void sample_header(FILE *f, const bob_opt_problem *p)
{
    fprintf(f, "sample,status,feasible");
    for (int i = 0; i < p->nvars; i++)
        fprintf(f, ",%s", p->var_names[i]);
    fprintf(f, ",damper_power_W");
    for (int i = 0; i < p->ncons; i++)
        fprintf(f, ",%s", p->con_names[i]);
    for (int i = 0; i < p->nextra; i++)
        fprintf(f, ",%s", p->extra_names[i]);
    fprintf(f, ",message\n");
}

static int write_samples(const char *path, const bob_opt_problem *p, const bob_explore_result *r,
                         int only_feasible)
{
    char tmp[1024];
    FILE *f = bob_cli_create(path, tmp, sizeof tmp);
    if (!f) return BOB_ERR_OUTPUT;
    sample_header(f, p);
    for (long k = 0; k < r->n; k++)
        if (r->ens.status[k] >= 0 && (!only_feasible || r->feasible[k])) sample_row(f, p, r, k);
    return bob_cli_commit(f, tmp, path) ? BOB_ERR_OUTPUT : 0;
}

typedef struct front {
    const char *name, *label; /* CSV name, printed label */
    int extra;                /* the criterion: extra index, -1 absent */
    int *on;                  /* n: on the front */
    long count;
} front;

static int write_pareto(const char *path, const bob_opt_problem *p, const bob_explore_result *r,
                        front *fr, int nfr)
{
    char tmp[1024];
    FILE *f = bob_cli_create(path, tmp, sizeof tmp);
    if (!f) return BOB_ERR_OUTPUT;
    fprintf(f, "front,sample,damper_power_W,criterion");
    for (int i = 0; i < p->nvars; i++)
        fprintf(f, ",%s", p->var_names[i]);
    fprintf(f, "\n");
    for (int q = 0; q < nfr; q++)
        for (long k = 0; fr[q].on && k < r->n; k++)
            if (fr[q].on[k]) {
                fprintf(f, "%s,%ld,%.9g,%.9g", fr[q].name, k, bob_explore_objective(p, r, k),
                        bob_explore_extra(p, r, k, fr[q].extra));
                for (int i = 0; i < p->nvars; i++)
                    fprintf(f, ",%.9g", r->x[(size_t)k * p->nvars + i]);
                fprintf(f, "\n");
            }
    return bob_cli_commit(f, tmp, path) ? BOB_ERR_OUTPUT : 0;
}

/* The pairwise scatter plots: variable j against variable i below the diagonal (feasible
 * designs coloured by damper power over the infeasible ones in grey), damper power against
 * each variable on it. */
static int plot_pairs(const char *png, const bob_opt_problem *p, const bob_explore_result *r,
                      const char *title)
{
    int nv = p->nvars, px = nv < 4 ? 360 : 220;
    bob_plot pl;
    int st = bob_plot_open(&pl, png, px * nv + 80, px * nv + 60);
    if (st) return st;
    FILE *gp = pl.gp;
    fprintf(gp, "$d << EOD\n");
    for (long k = 0; k < r->n; k++) {
        if (r->ens.status[k] < 0) continue;
        fprintf(gp, "%d %.9g", r->feasible[k],
                r->feasible[k] ? bob_explore_objective(p, r, k) : NAN);
        for (int i = 0; i < nv; i++)
            fprintf(gp, " %.9g", r->x[(size_t)k * nv + i]);
        fprintf(gp, "\n");
    }
    fprintf(gp, "EOD\nset multiplot layout %d,%d title ", nv, nv);
    bob_plot_quote(gp, title);
    fprintf(gp, "\nunset key\nset tics font ',7'\nset format '%%g'\nunset colorbox\n"
                "set palette rgbformulae 22,13,-31\n");
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < nv; j++) {
            if (j > i) {
                fprintf(gp, "set multiplot next\n");
                continue;
            }
            fprintf(gp, "set xlabel ");
            bob_plot_quote(gp, p->var_names[j]);
            fprintf(gp, " font ',8'\nset ylabel ");
            bob_plot_quote(gp, i == j ? "damper power (W)" : p->var_names[i]);
            fprintf(gp, " font ',8'\n");
            if (i == j)
                fprintf(gp,
                        "plot $d using %d:($1 == 1 ? $2 : NaN) with points pt 7 ps 0.3 "
                        "lc rgb '#1f77b4'\n",
                        3 + j);
            else
                fprintf(gp,
                        "plot $d using %d:($1 == 1 ? NaN : $%d) with dots lc rgb '#cccccc', "
                        "$d using %d:($1 == 1 ? $%d : NaN):2 with points pt 7 ps 0.3 lc "
                        "palette\n",
                        3 + j, 3 + i, 3 + j, 3 + i);
        }
    fprintf(gp, "unset multiplot\n");
    return bob_plot_close(&pl);
}

static int plot_fronts(const char *png, const bob_opt_problem *p, const bob_explore_result *r,
                       front *fr, int nfr, const char *title)
{
    bob_plot pl;
    int st = bob_plot_open(&pl, png, 1000, 450);
    if (st) return st;
    FILE *gp = pl.gp;
    fprintf(gp, "set multiplot layout 1,%d title ", nfr);
    bob_plot_quote(gp, title);
    fprintf(gp, "\nset grid\nset key top right\nset ylabel 'damper power (W)'\n");
    for (int q = 0; q < nfr; q++) {
        fprintf(gp, "set xlabel ");
        bob_plot_quote(gp, fr[q].label);
        fprintf(gp, "\nplot '-' using 1:2 with points pt 7 ps 0.3 lc rgb '#999999' title "
                    "'feasible', '-' using 1:2 with linespoints pt 7 lw 2 lc rgb '#d62728' "
                    "title 'Pareto front'\n");
        for (int pass = 0; pass < 2; pass++) {
            /* the front in order of its criterion */
            double last = -INFINITY;
            for (;;) {
                long best = -1;
                for (long k = 0; k < r->n; k++) {
                    if (!r->feasible[k] || (pass && !fr[q].on[k])) continue;
                    double c = bob_explore_extra(p, r, k, fr[q].extra);
                    if (!pass) {
                        fprintf(gp, "%.9g %.9g\n", c, bob_explore_objective(p, r, k));
                        continue;
                    }
                    if (c > last && (best < 0 || c < bob_explore_extra(p, r, best, fr[q].extra)))
                        best = k;
                }
                if (!pass || best < 0) break;
                last = bob_explore_extra(p, r, best, fr[q].extra);
                fprintf(gp, "%.9g %.9g\n", last, bob_explore_objective(p, r, best));
            }
            fprintf(gp, "e\n");
        }
    }
    fprintf(gp, "unset multiplot\n");
    return bob_plot_close(&pl);
}

int bob_cmd_explore(int argc, char **argv)
{
    bob_design_cli dc;
    bob_design_cli_init(&dc);
    dc.o.screen = 1; /* an infeasible design's power is not needed for the map */
    const char *model = NULL, *csv = NULL, *feas = NULL, *pareto = NULL, *plot = NULL,
               *pplot = NULL;
    long samples = 0;
    int resume = 0, quiet = 0;
    long seed_value = 1;
    bob_ens_design design = BOB_ENS_SOBOL;
    /* explore's own options (the design problem's: design_opts.h) */
    const bob_opt table[] = {
        bob_ens_cli_samples_opt(&samples, 1),
        bob_ens_cli_design_opt(&design),
        bob_ens_cli_seed_opt(&seed_value),
        {.name = "--csv", .kind = BOB_OPT_TEXT, .to = &csv},
        {.name = "--feasible", .kind = BOB_OPT_TEXT, .to = &feas},
        {.name = "--pareto", .kind = BOB_OPT_TEXT, .to = &pareto},
        {.name = "--plot", .kind = BOB_OPT_TEXT, .to = &plot},
        {.name = "--pareto-plot", .kind = BOB_OPT_TEXT, .to = &pplot},
    };
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int st;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage_explore(stdout);
            return 0;
        }
        if (bob_design_cli_parse(&dc, argc, argv, &i, &st)) {
            if (st) return st;
            continue;
        }
        if (strcmp(a, "--resume") == 0) {
            resume = 1;
            continue;
        }
        if (strcmp(a, "--quiet") == 0) {
            quiet = 1;
            continue;
        }
        if (strcmp(a, "--no-screen") == 0) {
            dc.o.screen = 0;
            continue;
        }
        if (a[0] == '-' && !v) return bob_cli_fail(2, "option %s needs a value", a);
        if (bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, &i, &st)) {
            if (st) return st;
        } else if (a[0] == '-') {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", a);
        } else {
            if (model) return bob_cli_fail(2, "unexpected argument '%s'", a);
            model = a;
        }
    }
    unsigned long seed = (unsigned long)seed_value;
    if (!model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    if (!samples) return bob_cli_fail(2, "explore needs --samples N (see --help)%s", "");
    if (resume && !csv) return bob_cli_fail(2, "--resume needs --csv FILE%s", "");
    bob_design_cli_finish(&dc);
    char part[1100];
    const char *checkpoint = bob_ens_cli_checkpoint(csv, part, sizeof part);
    const char *outs[] = {csv, feas, pareto, plot, pplot, checkpoint}, *ins[] = {model};
    int st = bob_cli_check_outputs(outs, 6, ins, 1);
    if (st) return st;

    bob_design *d;
    bob_error err = {{0}};
    if ((st = bob_design_create(model, &dc.o, &d, &err)) != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        return st;
    }
    const bob_opt_problem *p = bob_design_problem(d);
    bob_opt_settings os = bob_default_opt_settings();
    bob_cli_catch_signals();
    char *sig = bob_ens_cli_signature("explore", argc, argv, model);
    bob_explore_options eo = {0};
    eo.samples = samples;
    eo.design = design;
    eo.seed = seed;
    eo.checkpoint = checkpoint;
    eo.resume = resume;
    eo.signature = sig;
    eo.stop = (const volatile int *)&bob_cli_signal;
    eo.progress = quiet ? NULL : stderr;
    bob_explore_result r;
    st = bob_explore_run(p, &eo, os.cons_tol, &r, &err);
    free(sig);
    if (st != BOB_OK) {
        if (bob_ens_rank() == 0) fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_design_free(d);
        return st;
    }
    if (bob_ens_rank() != 0) {
        bob_explore_result_free(&r);
        bob_design_free(d);
        return bob_cli_interrupt_status();
    }
    bob_ens_cli_report("explore", &r.ens, quiet);
    const char *legs = dc.o.hold_driver < 0 ? "as the file says"
                       : dc.o.hold_driver   ? "fixed"
                                            : "moving";
    printf("# bobsim explore %s: %ld samples (%s), %d variables, %d constraints, legs %s, "
           "backend %s, dt %.4g s, %s\n",
           model, samples, bob_ens_design_name(design), p->nvars, p->ncons, legs, dc.o.backend,
           dc.o.dt, dc.o.steady ? "periodic steady state" : "the study's 4 revolutions");
    /* the counts: failures by status, infeasible designs by their most violated constraint */
    long failed_by[256] = {0}, worst_by[BOB_OPT_MAX_CONS] = {0}, infeasible = 0;
    for (long k = 0; k < r.n; k++) {
        int s = r.ens.status[k];
        if (s < 0) continue;
        if (s != BOB_OK) {
            failed_by[s & 255]++;
            continue;
        }
        if (r.feasible[k]) continue;
        infeasible++;
        int w = 0;
        for (int i = 1; i < p->ncons; i++)
            if (bob_explore_con(p, &r, k, i) > bob_explore_con(p, &r, k, w)) w = i;
        worst_by[w]++;
    }
    long screened = 0;
    for (long k = 0; k < r.n; k++)
        screened += r.ens.status[k] == BOB_OK && strncmp(r.ens.msg[k], "screened:", 9) == 0;
    printf("# %ld evaluated: %ld feasible, %ld infeasible (%ld of them screened: not simulated), "
           "%ld failed\n",
           r.ens.done, r.nfeasible, infeasible, screened, r.ens.failed);
    for (int s = 1; s < 256; s++)
        if (failed_by[s])
            printf("#   failed with status %d (%s): %ld\n", s,
                   s == 3   ? "does not assemble"
                   : s == 4 ? "diverged"
                   : s == 6 ? "no static equilibrium"
                            : "other",
                   failed_by[s]);
    for (int i = 0; i < p->ncons; i++)
        if (worst_by[i])
            printf("#   infeasible, most violated %s: %ld\n", p->con_names[i], worst_by[i]);
    /* the simulated designs whose shock left its stroke in the run: infeasible (the
     * constraint shock_in_motion, a column of --csv), counted and reported */
    int c_motion = -1;
    for (int i = 0; i < p->ncons; i++)
        if (strcmp(p->con_names[i], "shock_in_motion") == 0) c_motion = i;
    long outside = 0;
    double worst_mm = 0;
    for (long k = 0; c_motion >= 0 && k < r.n; k++) {
        double c = r.ens.status[k] == BOB_OK ? bob_explore_con(p, &r, k, c_motion) : NAN;
        if (!(c > 0)) continue; /* inside the stroke, not simulated (NAN) or failed */
        outside++;
        worst_mm = fmax(worst_mm, c * BOB_DESIGN_STROKE_SCALE * 1e3);
    }
    if (outside) {
        printf("# %ld simulated design(s) left the shock's stroke in the run, up to %.2f mm "
               "beyond it: infeasible (constraint shock_in_motion)\n",
               outside, worst_mm);
        fprintf(stderr,
                "bobsim: warning: %ld design(s) left the shock's stroke in the run, up to %.2f mm "
                "beyond it; they are infeasible (--csv column shock_in_motion > 0, in units of "
                "%g mm beyond the stroke)\n",
                outside, worst_mm, BOB_DESIGN_STROKE_SCALE * 1e3);
    }
    long best = -1;
    for (long k = 0; k < r.n; k++)
        if (r.feasible[k] &&
            (best < 0 || bob_explore_objective(p, &r, k) < bob_explore_objective(p, &r, best)))
            best = k;
    if (best >= 0) {
        printf("# least damper power among the feasible: sample %ld, %.5g W:", best,
               bob_explore_objective(p, &r, best));
        for (int i = 0; i < p->nvars; i++)
            printf(" %s %.6g", p->var_names[i], r.x[(size_t)best * p->nvars + i]);
        printf("\n");
    }
    /* the fronts */
    front fr[2] = {{"anti_squat", "anti-squat at sag (%)", -1, NULL, 0},
                   {"suspension_mass", "suspension-link mass (kg)", -1, NULL, 0}};
    int nfr = 0;
    for (int i = 0; i < p->nextra; i++) {
        if (strcmp(p->extra_names[i], "anti_squat_pct") == 0) fr[0].extra = i;
        if (strcmp(p->extra_names[i], "suspension_mass_kg") == 0) fr[1].extra = i;
    }
    double *f1 = malloc(sizeof *f1 * (size_t)r.n), *f2 = malloc(sizeof *f2 * (size_t)r.n);
    for (int q = 0; q < 2 && f1 && f2; q++) {
        if (fr[q].extra < 0) continue;
        fr[q].on = calloc((size_t)r.n, sizeof *fr[q].on);
        if (!fr[q].on) continue;
        for (long k = 0; k < r.n; k++) {
            f1[k] = r.feasible[k] ? bob_explore_objective(p, &r, k) : NAN;
            f2[k] = r.feasible[k] ? bob_explore_extra(p, &r, k, fr[q].extra) : NAN;
        }
        fr[q].count = bob_ens_pareto(r.n, f2, f1, r.feasible, fr[q].on);
        printf("# Pareto front, damper power against %s (both minimized): %ld designs\n",
               fr[q].label, fr[q].count);
        printf("%10s %14s %14s\n", "sample", "power (W)", fr[q].name);
        /* printed in order of the criterion */
        double last = -INFINITY;
        for (;;) {
            long b = -1;
            for (long k = 0; k < r.n; k++)
                if (fr[q].on[k] && f2[k] > last && (b < 0 || f2[k] < f2[b])) b = k;
            if (b < 0) break;
            last = f2[b];
            printf("%10ld %14.5g %14.5g\n", b, f1[b], f2[b]);
        }
        if (q == 0 || fr[0].extra < 0)
            nfr = q + 1;
        else
            nfr = 2;
    }
    /* keep the fronts that exist, in order */
    front used[2];
    int nused = 0;
    for (int q = 0; q < 2; q++)
        if (fr[q].on) used[nused++] = fr[q];
    (void)nfr;
    /* what matters: standardized regression coefficients over the feasible designs */
    if (r.nfeasible >= p->nvars + 2 && f1) {
        const char *outs_name[3] = {"damper power", "anti-squat", "mass"};
        int idx[3] = {-1, fr[0].extra, fr[1].extra};
        double beta[3][BOB_OPT_MAX_VARS], r2[3];
        int have[3] = {0};
        for (int o = 0; o < 3; o++) {
            if (o > 0 && idx[o] < 0) continue;
            for (long k = 0; k < r.n; k++)
                f1[k] = !r.feasible[k] ? NAN
                        : o == 0       ? bob_explore_objective(p, &r, k)
                                       : bob_explore_extra(p, &r, k, idx[o]);
            bob_error e2 = {{0}};
            have[o] =
                bob_ens_src(r.n, p->nvars, r.x, f1, r.feasible, beta[o], &r2[o], &e2) == BOB_OK;
        }
        printf("# what matters: standardized regression coefficients over the %ld feasible "
               "designs (beta^2: the share of the output's variance; r2 of the linear fit)\n",
               r.nfeasible);
        printf("%-20s", "variable");
        for (int o = 0; o < 3; o++)
            if (have[o]) printf(" %14s", outs_name[o]);
        printf("\n");
        for (int i = 0; i < p->nvars; i++) {
            printf("%-20s", p->var_names[i]);
            for (int o = 0; o < 3; o++)
                if (have[o]) printf(" %14.3f", beta[o][i]);
            printf("\n");
        }
        printf("%-20s", "r2");
        for (int o = 0; o < 3; o++)
            if (have[o]) printf(" %14.3f", r2[o]);
        printf("\n");
    } else {
        printf("# what matters: too few feasible designs (%ld) for a regression on %d variables\n",
               r.nfeasible, p->nvars);
    }
    free(f1);
    free(f2);
    st = 0;
    if (csv && write_samples(csv, p, &r, 0)) st = BOB_ERR_OUTPUT;
    if (!st && feas && write_samples(feas, p, &r, 1)) st = BOB_ERR_OUTPUT;
    if (!st && pareto && write_pareto(pareto, p, &r, used, nused)) st = BOB_ERR_OUTPUT;
    int interrupted = bob_cli_interrupt_status();
    char title[512];
    bob_model *um = NULL;
    bob_load_options ulo = bob_default_load_options();
    snprintf(title, sizeof title, "%s: %ld designs (%s)", model, samples,
             bob_ens_design_name(design));
    if (bob_model_load(model, &ulo, &um, &err) == BOB_OK) {
        snprintf(title, sizeof title, "%s: %ld designs (%s)", um->name, samples,
                 bob_ens_design_name(design));
        bob_model_free(um);
    }
    if (!st && !interrupted && plot) {
        if (plot_pairs(plot, p, &r, title))
            st = BOB_ERR_OUTPUT;
        else
            printf("# scatter plots written to %s\n", plot);
    }
    if (!st && !interrupted && pplot && nused) {
        if (plot_fronts(pplot, p, &r, used, nused, title))
            st = BOB_ERR_OUTPUT;
        else
            printf("# Pareto fronts plotted in %s\n", pplot);
    }
    if (!st) bob_ens_cli_finish_checkpoint("explore", &r.ens, checkpoint);
    for (int q = 0; q < 2; q++)
        free(fr[q].on);
    bob_explore_result_free(&r);
    bob_design_free(d);
    if (interrupted) {
        fprintf(stderr, "bobsim: explore interrupted by signal %d: the samples done are written\n",
                (int)bob_cli_signal);
        return interrupted;
    }
    return st;
}
