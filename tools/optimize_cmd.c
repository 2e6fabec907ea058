/* bobsim optimize: NLopt over a model file's bounded parameters (the bike-design problem of
 * design.h on the engine of optimize.h).
 *
 *   bobsim optimize MODEL [--algo cobyla|auglag|isres|direct] [--max-evals N]
 *                   [--legs fixed|moving] [--backend natural|ode] [--dt S]
 *                   [--vars A,B,...] [--tol-geometry M] [--tol-mass F]
 *                   --out FILE [--history FILE.csv]
 *
 * Prints the constraints and a table of the initial design against the optimum; writes
 * the optimum as a model file (FILE) and, with --history, every evaluation as CSV.
 * Exit status: 0 success (a feasible design written), 1 no feasible design found, 2 bad
 * input, 3 the initial design cannot assemble, 5 internal failure, 6 the initial design
 * has no static equilibrium, 7 an output cannot be written, 130 / 143 stopped by SIGINT /
 * SIGTERM (the evaluation in progress is finished, the history holds whole rows and the
 * best feasible design so far is written to --out).
 */
#include "bob_limits.h"
#include "cli.h"
#include "design_opts.h"
#include "opt_table.h"
#include "ode_backend.h"
#include "design.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int optimize_algo(void *ctx, const char *name, const char *v)
{
    (void)name;
    if (bob_opt_algo_parse(v, ctx))
        return bob_cli_fail(2, "--algo must be cobyla, auglag, isres or direct (is '%s')", v);
    return 0;
}

int bob_cmd_optimize(int argc, char **argv);
/* tools/multistart_cmd.c */
int bob_optimize_multistart(const char *model, const bob_design_options *o,
                            const bob_opt_settings *settings, int starts, double distinct,
                            const char *out, const char *csv, int argc, char **argv);

static void usage_optimize(FILE *to)
{
    fprintf(to,
            "usage: bobsim optimize MODEL --out FILE [options]\n"
            "Minimizes the damper power of the last crank revolution over MODEL's parameters\n"
            "with bounds (min and max), subject to the feasibility constraints (the linkage\n"
            "assembles over the shock stroke on its branch without toggle or lock-up;\n"
            "wheelbase and bottom-bracket height at sag; the shock within its stroke;\n"
            "suspension-link mass). Writes the optimum as a model file.\n"
            "  --out FILE            the optimized model file (required)\n"
            "  --algo NAME           cobyla (default), auglag (with BOBYQA), isres, direct\n"
            "  --max-evals N         evaluation budget, 1-100000 (default 300)\n"
            "  --max-time S          wall time limit, (0, 1e6] s (default none)\n"
            "  --legs fixed|moving   rider variant (default: as the model file says)\n"
            "  --backend NAME        natural (default) or ode, when built\n"
            "  --dt S                time step, [1e-7, 0.1] s (default 0.005 natural, 0.001\n"
            "                        ode); an evaluation has at most 2000000 steps\n"
            "  --revolutions N       crank revolutions per evaluation, 2-100 (default 4), with\n"
            "                        --protocol\n"
            "  --protocol            evaluate the study's 4-revolution protocol instead of\n"
            "                        the periodic steady state (the default)\n"
            "  --param NAME=VALUE    set a parameter that is not a design variable for the\n"
            "                        whole run (repeatable; written into the optimum)\n"
            "  --gear relative|absolute  the gear relation (default: as the file says)\n"
            "  --theta-origin top|horizontal  the crank angle's origin (default: as the file)\n"
            "  --vars A,B,...        the design variables (default: every bounded parameter)\n"
            "  --tol-geometry M      wheelbase and BB-height tolerance, (0, 0.1] m (0.010)\n"
            "  --tol-mass F          suspension-mass tolerance, relative, (0, 1] (0.03)\n"
            "  --tol-travel F        rear-wheel travel tolerance, relative, (0, 1] (0.05)\n"
            "  --step F              initial step, fraction of each range, (0, 1] (0.15)\n"
            "  --plot FILE.png       the history plotted: damper power and suspension mass\n"
            "                        against the evaluation\n"
            "  --history FILE.csv    every evaluation: variables, power, constraints, mass\n"
            "                        (written next to FILE.csv and renamed onto it when the\n"
            "                        run ends, also when stopped)\n"
            "SIGINT or SIGTERM stops the run after the evaluation in progress: the best\n"
            "feasible design so far is written to --out, and the exit status is 130 / 143.\n"
            "  --quiet               no progress on stderr\n"
            "  --multistart K        K local optimizations from Sobol starts over the bounds\n"
            "                        (on every MPI rank under mpirun / srun); lists the\n"
            "                        distinct optima, writes the best to --out\n"
            "  --distinct F          optima within F of each range are one (default 0.02)\n"
            "  --csv FILE            with --multistart: every start and its optimum\n"
            "                        (FILE.part: the checkpoint; --resume goes on from it)\n");
}

static void print_table(const bob_opt_problem *p, const bob_opt_result *r, const char *const *units)
{
    const bob_opt_eval *a = &r->initial, *b = &r->best;
    printf("%-28s %14s %14s %10s\n", "quantity", "initial", "optimum", "change");
    double pa = a->objective, pb = b->objective;
    printf("%-28s %14.5g %14.5g %9.1f%%\n", "damper power (W)", pa, pb, 100 * (pb / pa - 1));
    printf("%-28s %14.3f %14.3f\n", "mean (mm)", 1e3 * a->extra[BOB_X_MEAN],
           1e3 * b->extra[BOB_X_MEAN]);
    printf("%-28s %14.3f %14.3f\n", "amplitude (mm)", 1e3 * a->extra[BOB_X_AMPLITUDE],
           1e3 * b->extra[BOB_X_AMPLITUDE]);
    printf("%-28s %14.2f %14.2f\n", "phase lag (deg)", a->extra[BOB_X_PHASE],
           b->extra[BOB_X_PHASE]);
    printf("%-28s %14.4f %14.4f %9.2f%%\n", "suspension-link mass (kg)", a->extra[BOB_X_MASS],
           b->extra[BOB_X_MASS], 100 * (b->extra[BOB_X_MASS] / a->extra[BOB_X_MASS] - 1));
    printf("%-28s %14.4f %14.4f %+9.2f mm\n", "wheelbase at sag (m)", a->extra[BOB_X_WHEELBASE],
           b->extra[BOB_X_WHEELBASE],
           1e3 * (b->extra[BOB_X_WHEELBASE] - a->extra[BOB_X_WHEELBASE]));
    printf("%-28s %14.4f %14.4f %+9.2f mm\n", "BB height at sag (m)", a->extra[BOB_X_BB_HEIGHT],
           b->extra[BOB_X_BB_HEIGHT],
           1e3 * (b->extra[BOB_X_BB_HEIGHT] - a->extra[BOB_X_BB_HEIGHT]));
    printf("%-28s %14.4f %14.4f\n", "leverage ratio at sag (-)", fabs(a->extra[BOB_X_LEVERAGE]),
           fabs(b->extra[BOB_X_LEVERAGE]));
    printf("%-28s %14.4f %14.4f\n", "shock length at sag (m)", a->extra[BOB_X_S_EQ],
           b->extra[BOB_X_S_EQ]);
    for (int i = 0; i < p->nvars; i++) {
        /* the change in the parameter's own unit (millimetres for metres) */
        const char *unit = units && units[i] ? units[i] : "";
        int metres = strcmp(unit, "m") == 0;
        printf("%-28s %14.6g %14.6g %+12.5g %s\n", p->var_names[i], p->x0[i], r->x[i],
               (metres ? 1e3 : 1.0) * (r->x[i] - p->x0[i]), metres ? "mm" : unit);
    }
}

/* The optimization history plotted: damper power of every evaluation (feasible ones
 * marked) and the best feasible one so far, and the suspension links' mass, against the
 * evaluation number (the study's Figures 5 and 6), read back from the history CSV. */
static int plot_history(const char *csv, const char *png, const char *model)
{
    FILE *f = fopen(csv, "r");
    if (!f) return bob_cli_fail(BOB_ERR_OUTPUT, "%s: cannot read the history back", csv);
    char line[8192];
    int c_eval = -1, c_feas = -1, c_obj = -1, c_mass = -1, ncol = 0;
    if (fgets(line, sizeof line, f)) {
        for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), ncol++) {
            if (!strcmp(tok, "eval")) c_eval = ncol;
            if (!strcmp(tok, "feasible")) c_feas = ncol;
            if (!strcmp(tok, "objective")) c_obj = ncol;
            if (!strcmp(tok, "suspension_mass_kg")) c_mass = ncol;
        }
    }
    if (c_eval < 0 || c_feas < 0 || c_obj < 0) {
        fclose(f);
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s: not a history file", csv);
    }
    bob_plot pl;
    int st = bob_plot_open(&pl, png, 900, 700);
    if (st) {
        fclose(f);
        return st;
    }
    FILE *gp = pl.gp;
    fprintf(gp, "$h << EOD\n");
    double best = INFINITY;
    while (fgets(line, sizeof line, f)) {
        double v[4] = {NAN, NAN, NAN, NAN};
        int col = 0;
        for (char *p = line; *p && col < ncol; col++) {
            double x = strtod(p, NULL);
            if (col == c_eval) v[0] = x;
            if (col == c_feas) v[1] = x;
            if (col == c_obj) v[2] = x;
            if (col == c_mass) v[3] = x;
            p = strchr(p, ',');
            if (!p) break;
            p++;
        }
        if (v[1] == 1 && v[2] < best) best = v[2];
        fprintf(gp, "%.0f %.0f %.9g %.9g %.9g\n", v[0], v[1], v[2], isinf(best) ? NAN : best, v[3]);
    }
    fclose(f);
    fprintf(gp, "EOD\nset multiplot layout 2,1 title ");
    char title[512];
    snprintf(title, sizeof title, "%s: optimization history", model);
    bob_plot_quote(gp, title);
    fprintf(gp, "\nset grid\nset key outside right top\nset xlabel 'evaluation'\n"
                "set ylabel 'damper power (W)'\nset logscale y\n"
                "plot $h using 1:($2 == 1 ? $3 : NaN) with points pt 7 ps 0.6 title 'feasible', "
                "$h using 1:($2 == 1 ? NaN : ($3 < 1000 ? $3 : NaN)) with points pt 1 ps 0.6 "
                "lc rgb '#aaaaaa' title 'infeasible', $h using 1:4 with lines lw 2 title 'best "
                "feasible'\nunset logscale y\nset ylabel 'suspension-link mass (kg)'\n"
                "plot $h using 1:($2 == 1 ? $5 : NaN) with points pt 7 ps 0.6 title 'feasible'\n"
                "unset multiplot\n");
    st = bob_plot_close(&pl);
    if (!st) printf("# history plot written to %s\n", png);
    return st;
}

/* The temporary history of --plot without --history: removed however the command ends. */
static char plot_tmpdir[64], plot_tmphist[80];
static void remove_plot_history(void)
{
    if (plot_tmphist[0]) remove(plot_tmphist);
    if (plot_tmpdir[0]) rmdir(plot_tmpdir);
}

int bob_cmd_optimize(int argc, char **argv)
{
    const char *model = NULL, *out = NULL, *history = NULL, *plot = NULL;
    bob_design_cli dc; /* the design problem's options (design_opts.h) */
    bob_design_cli_init(&dc);
    bob_opt_settings s = bob_default_opt_settings();
    s.progress = stderr;
    int multistart = 0;
    double distinct = 0.02;
    const char *ms_csv = NULL;
    /* the optimizer's own options */
    const bob_opt table[] = {
        {.name = "--algo", .kind = BOB_OPT_CUSTOM, .custom = optimize_algo, .ctx = &s.algo},
        {.name = "--max-evals",
         .kind = BOB_OPT_WHOLE,
         .to = &s.max_evals,
         .lo = 1,
         .hi = 100000,
         .bad = "--max-evals must be a whole number from {lo} to {hi} (is '{v}')"},
        {.name = "--max-time",
         .kind = BOB_OPT_NUMBER,
         .to = &s.max_seconds,
         .lo = 1e-9,
         .hi = 1e6,
         .bad = "--max-time must be a number in (0, 1e6] s (is '{v}')"},
        {.name = "--step",
         .kind = BOB_OPT_NUMBER,
         .to = &s.initial_step,
         .lo = 1e-9,
         .hi = 1,
         .bad = "--step must be a number in (0, 1] (is '{v}')"},
        {.name = "--multistart",
         .kind = BOB_OPT_WHOLE,
         .to = &multistart,
         .lo = 1,
         .hi = 100000,
         .bad = "--multistart must be a whole number from {lo} to {hi} (is '{v}')"},
        {.name = "--distinct",
         .kind = BOB_OPT_NUMBER,
         .to = &distinct,
         .lo = 1e-9,
         .hi = 1,
         .bad = "--distinct must be a number in (0, 1] (is '{v}')"},
        {.name = "--csv", .kind = BOB_OPT_TEXT, .to = &ms_csv},
        {.name = "--out", .kind = BOB_OPT_TEXT, .to = &out},
        {.name = "--history", .kind = BOB_OPT_TEXT, .to = &history},
        {.name = "--plot", .kind = BOB_OPT_TEXT, .to = &plot},
    };
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int st = 0;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage_optimize(stdout);
            return 0;
        }
        if (strcmp(a, "--quiet") == 0) {
            s.progress = NULL;
            continue;
        }
        if (strcmp(a, "--resume") == 0) /* with --multistart --csv */
            continue;
        if (a[0] == '-' && !v && strcmp(a, "--protocol") && strcmp(a, "--steady"))
            return bob_cli_fail(2, "option %s needs a value", a);
        if (strcmp(a, "--backend") == 0) { /* any engine, with the common message */
            if (!bob_cli_backend(v, "--backend")) return 2;
            dc.o.backend = v;
            i++;
            continue;
        }
        if (bob_design_cli_parse(&dc, argc, argv, &i, &st) ||
            bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, &i, &st)) {
            if (st) return st;
        } else if (a[0] == '-') {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", a);
        } else {
            if (model) return bob_cli_fail(2, "unexpected argument '%s'", a);
            model = a;
        }
    }
    if (!model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    if (!out) return bob_cli_fail(2, "--out FILE is required (see --help)%s", "");
    bob_design_cli_finish(&dc); /* the ODE step without --dt, the held parameters */
    bob_design_options o = dc.o;
    if (multistart) {
        if (history || plot)
            return bob_cli_fail(2,
                                "--history and --plot are for one optimization, not "
                                "--multistart (its --csv has every start)%s",
                                "");
        if (ms_csv && strlen(ms_csv) > 1000)
            return bob_cli_fail(2, "--csv: the path is too long%s", "");
        char part[1100];
        if (ms_csv) snprintf(part, sizeof part, "%s.part", ms_csv);
        const char *outs[] = {out, ms_csv, ms_csv ? part : NULL}, *ins[] = {model};
        int ms_st = bob_cli_check_outputs(outs, 3, ins, 1);
        if (ms_st) return ms_st;
        bob_cli_catch_signals();
        return bob_optimize_multistart(model, &o, &s, multistart, distinct, out, ms_csv, argc,
                                       argv);
    }
    if (ms_csv) return bob_cli_fail(2, "--csv goes with --multistart (see --help)%s", "");
    const char *outs[] = {out, history, plot}, *ins[] = {model};
    int out_st = bob_cli_check_outputs(outs, 3, ins, 1);
    if (out_st) return out_st;
    /* the plot reads the history: without --history, one in a private temporary directory */
    if (plot && !history) {
        snprintf(plot_tmpdir, sizeof plot_tmpdir, "/tmp/bobsim_historyXXXXXX");
        if (!mkdtemp(plot_tmpdir)) {
            plot_tmpdir[0] = 0;
            return bob_cli_fail(BOB_ERR_OUTPUT, "cannot make a temporary directory");
        }
        snprintf(plot_tmphist, sizeof plot_tmphist, "%s/h.csv", plot_tmpdir);
        atexit(remove_plot_history);
        history = plot_tmphist;
    }
    s.history = history;
    bob_cli_catch_signals();
    s.stop = (const volatile int *)&bob_cli_signal;

    bob_design *d;
    bob_error err = {{0}};
    bob_status st = bob_design_create(model, &o, &d, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        return st;
    }
    const bob_opt_problem *p = bob_design_problem(d);
    const char *legs = o.hold_driver < 0 ? "as the file says" : o.hold_driver ? "fixed" : "moving";
    printf("# bobsim optimize %s: %d variables, %d constraints, algorithm %s, legs %s, backend "
           "%s, dt %.4g s\n",
           model, p->nvars, p->ncons, bob_opt_algo_name(s.algo), legs, o.backend, o.dt);
    bob_opt_result r;
    st = bob_opt_run(p, &s, &r, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_design_free(d);
        return st;
    }
    printf("# NLopt: %s after %d evaluations, each a design simulated once (%d failed and "
           "penalized, %d infeasible), %.1f s\n",
           r.nlopt_text, r.evals, r.failures, r.infeasible, r.wall_seconds);
    if (r.cache_hits)
        printf("# %d more requests were for a design already simulated (NLopt asks for the\n"
               "# objective and the constraints of a design separately): answered from memory\n",
               r.cache_hits);
    if (r.initial.status != BOB_OK)
        printf("# the initial design failed: %s\n", r.initial.msg);
    else if (r.initial.msg[0]) /* feasible or not, what its evaluation said */
        printf("# the initial design: %s\n", r.initial.msg);
    printf("%-20s %12s %12s  %s\n", "constraint (<= 0)", "initial", "optimum", "");
    for (int i = 0; i < p->ncons; i++)
        printf("%-20s %12.4g %12.4g  %s\n", p->con_names[i], r.initial.cons[i], r.best.cons[i],
               r.best.cons[i] <= s.cons_tol ? "ok" : "VIOLATED");
    const char *units[BOB_OPT_MAX_VARS] = {0};
    bob_model *um = NULL;
    bob_load_options ulo = bob_default_load_options();
    if (bob_model_load(model, &ulo, &um, &err) == BOB_OK) /* the variables' units */
        for (int i = 0; i < p->nvars; i++) {
            int k = bob_model_find_param(um, p->var_names[i]);
            units[i] = k >= 0 ? um->params[k].unit : "";
        }
    print_table(p, &r, units);
    bob_model_free(um);
    int interrupted = r.interrupted ? bob_cli_interrupt_status() : 0;
    if (interrupted)
        printf("# interrupted by signal %d after %d evaluations\n", (int)bob_cli_signal, r.evals);
    if (!r.feasible) {
        if (interrupted) {
            fprintf(stderr,
                    "bobsim: optimize interrupted after %d evaluations: no feasible design "
                    "yet, nothing written to %s%s%s\n",
                    r.evals, out, history ? "; the history is in " : "", history ? history : "");
            bob_design_free(d);
            return interrupted;
        }
        printf("# no feasible design found; most violated: %s = %.4g\n",
               r.worst_con >= 0 ? p->con_names[r.worst_con] : "(evaluation failed)",
               r.worst_con >= 0 ? r.best.cons[r.worst_con] : 0.0);
        fprintf(stderr,
                "bobsim: no feasible design found; most violated: %s: nothing written to %s\n",
                r.worst_con >= 0 ? p->con_names[r.worst_con] : "(evaluation failed)", out);
        bob_design_free(d);
        return 1;
    }
    /* provenance: the command as given (it re-runs as written), and what it reached */
    char comment[2048], given[1400] = "";
    size_t len = 0;
    for (int i = 0; i < argc && len < sizeof given - 2; i++)
        len += (size_t)snprintf(given + len, sizeof given - len, " %s", argv[i]);
    snprintf(comment, sizeof comment,
             "optimum of %s, written by:\n  bobsim optimize%s\n(%s, %s, %d evaluations; legs "
             "%s)\ndamper power %.4f W (initial %.4f W)",
             model, given, bob_opt_algo_name(s.algo), interrupted ? "interrupted" : r.nlopt_text,
             r.evals, legs, r.best.objective, r.initial.objective);
    st = bob_design_write(d, r.x, out, comment, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_design_free(d);
        return st;
    }
    printf("# %s written to %s\n", interrupted ? "best feasible design so far" : "optimum", out);
    if (history && !plot_tmphist[0]) printf("# history written to %s\n", history);
    if (plot && plot_history(history, plot, model) != 0)
        interrupted = interrupted ? interrupted : BOB_ERR_OUTPUT;

    if (interrupted)
        fprintf(stderr,
                "bobsim: optimize interrupted after %d evaluations: the best feasible design so "
                "far (damper power %.5g W) is written to %s%s%s\n",
                r.evals, r.best.objective, out, history ? ", the history to " : "",
                history ? history : "");
    bob_design_free(d);
    return interrupted;
}
