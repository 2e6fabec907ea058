/* bobsim uq: uncertainty in model parameters propagated to the damper power, the mean and
 * amplitude of the shock's motion and its phase lag (the ensemble driver, ensemble.h).
 *
 *   bobsim uq MODEL --vary NAME=DIST [--vary ...] --samples N [--design sobol|halton|lhs]
 *
 * Sample k's inputs are quasi-random (or Latin-hypercube) points of the unit cube mapped
 * through each input's inverse distribution function; each sample is one run of the
 * model with those values. Prints each output's mean, standard deviation and
 * percentiles (5, 25, 50, 75, 95; Hyndman and Fan's type 7) and the Pearson correlation
 * of each output with each input; writes every sample as CSV and the histograms.
 */
#include "cli.h"
#include "opt_table.h"
#include "ens_cli.h"
#include "run_opts.h"

#include "ensemble.h"
#include "run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define UQ_MAX_INPUTS 16

static void usage_uq(FILE *to)
{
    fprintf(to,
            "usage: bobsim uq MODEL --vary NAME=DIST [--vary NAME=DIST ...] --samples N "
            "[options]\n"
            "Runs MODEL for N samples of the uncertain inputs and summarizes damper power,\n"
            "mean, amplitude and phase lag: percentiles, histograms, correlations with each\n"
            "input. NAME is a parameter of the model file, or cadence (rpm), torque (N m),\n"
            "grade (%%). DIST is uniform:LO:HI, normal:MEAN:SD (absolute), uniform:R%%\n"
            "(the file's value +- R %%) or normal:S%% (its value, standard deviation S %%).\n"
            "Runs on every MPI rank when started by mpirun or srun, with the same output.\n"
            "  --samples N           samples (2 to 10000000)\n"
            "  --design sobol|halton|lhs   (default sobol; GSL)\n"
            "  --seed S              the Latin hypercube's seed (default 1)\n"
            "  --csv FILE            every sample (FILE.part: the checkpoint)\n"
            "  --resume              go on from FILE.part of a stopped run\n"
            "  --plot FILE.png       histograms of the four outputs (gnuplot)\n"
            "  run options as for simulate (--legs, --steady, --backend, --dt, --param, ...)\n");
}

enum { O_POWER, O_MEAN, O_AMPLITUDE, O_PHASE, O_COUNT };
/* a task's values: the outputs, then the shock's stroke (known: 1 when the shock has a
 * range; mm beyond full extension and beyond full compression, 0 inside) */
enum { U_STROKE = O_COUNT, U_ABOVE, U_BELOW, U_COUNT };
static const char *const out_names[O_COUNT] = {"damper_power_W", "mean_mm", "amplitude_mm",
                                               "phase_lag_deg"};
static const char *const out_labels[O_COUNT] = {"damper power (W)", "mean (mm)", "amplitude (mm)",
                                                "phase lag (deg)"};

typedef struct uq {
    bob_run_opts c;
    int n;
    char name[UQ_MAX_INPUTS][BOB_NAME_MAX];
    const char *spec[UQ_MAX_INPUTS];
    int is_param[UQ_MAX_INPUTS]; /* a model-file parameter (else cadence, torque, grade) */
    bob_ens_dist dist[UQ_MAX_INPUTS];
    double *x; /* samples x n input values */
} uq;

static bob_status uq_task(void *ctx, long k, double *values, char *msg, size_t size)
{
    const uq *q = ctx;
    bob_run_opts point = q->c;
    for (int i = 0; i < q->n; i++) {
        double v = q->x[(size_t)k * q->n + i];
        if (q->is_param[i]) {
            if (point.nparams == BOB_RUN_OPTS_MAX_PARAMS) {
                snprintf(msg, size, "too many parameters");
                return BOB_ERR_INPUT;
            }
            point.params[point.nparams++] = (bob_override){q->name[i], v};
        } else if (strcmp(q->name[i], "cadence") == 0) {
            point.cadence = v;
        } else if (strcmp(q->name[i], "torque") == 0) {
            point.torque = v;
        } else {
            point.grade = v;
        }
    }
    bob_model *m;
    bob_error err = {{0}};
    bob_status st = bob_run_opts_load_err(&point, &m, &err);
    if (st != BOB_OK) {
        snprintf(msg, size, "%s", err.msg);
        return st;
    }
    bob_run_options o = bob_run_opts_run(&point);
    bob_run r;
    st = bob_simulate(m, &o, &r, &err);
    bob_stroke stroke = {0};
    if (st == BOB_OK) stroke = bob_run_stroke(m, &r);
    bob_model_free(m);
    if (st != BOB_OK) {
        snprintf(msg, size, "%s", err.msg);
        return st;
    }
    values[U_STROKE] = stroke.known;
    values[U_ABOVE] = stroke.above * 1e3;
    values[U_BELOW] = stroke.below * 1e3;
    values[O_POWER] = r.metrics.damper_power;
    values[O_MEAN] = r.metrics.mean * 1e3;
    values[O_AMPLITUDE] = r.metrics.amplitude * 1e3;
    values[O_PHASE] = r.metrics.phase_lag_deg;
    bob_run_free(&r);
    return BOB_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int plot_histograms(const char *png, const bob_ens_result *r, const char *title)
{
    bob_plot pl;
    int st = bob_plot_open(&pl, png, 1000, 750);
    if (st) return st;
    FILE *gp = pl.gp;
    fprintf(gp, "set multiplot layout 2,2 title ");
    bob_plot_quote(gp, title);
    fprintf(gp, "\nset grid\nunset key\nset style fill solid 0.6 border -1\nset ylabel "
                "'samples'\n");
    for (int o = 0; o < O_COUNT; o++) {
        double lo = INFINITY, hi = -INFINITY;
        long cnt = 0;
        for (long k = 0; k < r->ntasks; k++)
            if (r->status[k] == BOB_OK) {
                double v = r->values[(size_t)k * U_COUNT + o];
                lo = fmin(lo, v);
                hi = fmax(hi, v);
                cnt++;
            }
        int bins = (int)fmax(5, fmin(40, ceil(sqrt((double)cnt))));
        if (!(hi > lo)) hi = lo + 1e-9 * fmax(1, fabs(lo));
        double w = (hi - lo) / bins;
        long h[40] = {0};
        for (long k = 0; k < r->ntasks; k++)
            if (r->status[k] == BOB_OK) {
                int b = (int)((r->values[(size_t)k * U_COUNT + o] - lo) / w);
                h[b < 0 ? 0 : b >= bins ? bins - 1 : b]++;
            }
        fprintf(gp, "set xlabel ");
        bob_plot_quote(gp, out_labels[o]);
        fprintf(gp, "\nset boxwidth %.9g\nplot '-' using 1:2 with boxes lc rgb '#1f77b4'\n", w);
        for (int b = 0; b < bins; b++)
            fprintf(gp, "%.9g %ld\n", lo + (b + 0.5) * w, h[b]);
        fprintf(gp, "e\n");
    }
    fprintf(gp, "unset multiplot\n");
    return bob_plot_close(&pl);
}

/* --vary NAME=DIST: one more input (its distribution is read later). */
static int uq_vary(void *ctx, const char *name, const char *v)
{
    (void)name;
    uq *q = ctx;
    const char *eq = strchr(v, '=');
    if (!eq || eq == v || (size_t)(eq - v) >= BOB_NAME_MAX)
        return bob_cli_fail(2, "--vary takes NAME=DIST (is '%s')", v);
    if (q->n == UQ_MAX_INPUTS) return bob_cli_fail(2, "--vary: at most %d inputs", UQ_MAX_INPUTS);
    memcpy(q->name[q->n], v, (size_t)(eq - v));
    q->name[q->n][eq - v] = 0;
    for (int j = 0; j < q->n; j++)
        if (strcmp(q->name[j], q->name[q->n]) == 0)
            return bob_cli_fail(2, "--vary %s: %s is varied twice", v, q->name[j]);
    q->spec[q->n++] = eq + 1;
    return 0;
}

int bob_cmd_uq(int argc, char **argv)
{
    uq q;
    memset(&q, 0, sizeof q);
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return BOB_ERR_INTERNAL;
    int nrest = 0, resume = 0, st;
    long samples = 0, seed_value = 1;
    bob_ens_design design = BOB_ENS_SOBOL;
    const char *csv = NULL, *plot = NULL;
    /* uq's own options; the others are the run options (run_opts.h) */
    const bob_opt table[] = {
        {.name = "--vary", .kind = BOB_OPT_CUSTOM, .custom = uq_vary, .ctx = &q},
        bob_ens_cli_samples_opt(&samples, 2),
        bob_ens_cli_design_opt(&design),
        bob_ens_cli_seed_opt(&seed_value),
        {.name = "--csv", .kind = BOB_OPT_TEXT, .to = &csv},
        {.name = "--plot", .kind = BOB_OPT_TEXT, .to = &plot},
    };
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage_uq(stdout);
            free(rest);
            return 0;
        }
        if (strcmp(a, "--resume") == 0) {
            resume = 1;
            continue;
        }
        if (!bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, &i, &st)) {
            rest[nrest++] = argv[i]; /* the run options */
            continue;
        }
        if (st) {
            free(rest);
            return st;
        }
    }
    unsigned long seed = (unsigned long)seed_value;
    bob_run_opts *c = &q.c;
    bob_run_opts_init(c);
    for (int i = 0; i < nrest; i++) {
        if (bob_run_opts_parse(c, nrest, rest, &i, &st)) {
            if (st) {
                free(rest);
                return st;
            }
        } else if (rest[i][0] == '-') {
            st = bob_cli_fail(2, "unknown option '%s' (see --help)", rest[i]);
            free(rest);
            return st;
        } else if (c->model) {
            st = bob_cli_fail(2, "unexpected argument '%s'", rest[i]);
            free(rest);
            return st;
        } else {
            c->model = rest[i];
        }
    }
    free(rest);
    if (!c->model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    if (!q.n) return bob_cli_fail(2, "uq needs --vary NAME=DIST (see --help)%s", "");
    if (!samples) return bob_cli_fail(2, "uq needs --samples N (see --help)%s", "");
    if (resume && !csv) return bob_cli_fail(2, "--resume needs --csv FILE%s", "");
    char part[1100];
    const char *checkpoint = bob_ens_cli_checkpoint(csv, part, sizeof part);
    const char *outs[] = {csv, plot, checkpoint}, *ins[] = {c->model};
    if ((st = bob_cli_check_outputs(outs, 3, ins, 1))) return st;
    /* the nominal values: the model as loaded with the run options */
    bob_model *m;
    if ((st = bob_run_opts_load(c, &m)) != BOB_OK) return st;
    char model_name[sizeof m->name];
    snprintf(model_name, sizeof model_name, "%s", m->name);
    for (int i = 0; i < q.n; i++) {
        int k = bob_model_find_param(m, q.name[i]);
        double nominal = NAN;
        if (k >= 0) {
            q.is_param[i] = 1;
            nominal = m->params[k].value;
        } else if (strcmp(q.name[i], "cadence") == 0 || strcmp(q.name[i], "torque") == 0 ||
                   strcmp(q.name[i], "grade") == 0) {
            double given = q.name[i][0] == 'c'   ? c->cadence
                           : q.name[i][0] == 't' ? c->torque
                                                 : c->grade;
            nominal = given; /* relative widths need the value on the command line */
        } else {
            bob_model_free(m);
            return bob_cli_fail(2,
                                "--vary %s: %s has no parameter '%s' (nor is it cadence, "
                                "torque or grade)",
                                q.name[i], c->model, q.name[i]);
        }
        for (int j = 0; j < c->nparams; j++)
            if (strcmp(c->params[j].name, q.name[i]) == 0) {
                bob_model_free(m);
                return bob_cli_fail(2, "--vary %s: also set with --param", q.name[i]);
            }
        char why[256];
        if (bob_ens_dist_parse(q.spec[i], nominal, &q.dist[i], why, sizeof why)) {
            bob_model_free(m);
            return bob_cli_fail(2, "--vary %s: %s", q.name[i], why);
        }
    }
    bob_model_free(m);
    q.x = malloc(sizeof *q.x * (size_t)samples * q.n);
    if (!q.x) return bob_cli_fail(BOB_ERR_INTERNAL, "out of memory for %ld samples", samples);
    bob_error err = {{0}};
    if ((st = bob_ens_sample(design, q.n, samples, seed, q.x, &err)) != BOB_OK) {
        free(q.x);
        return bob_cli_fail(st, "%s", err.msg);
    }
    for (long k = 0; k < samples; k++)
        for (int i = 0; i < q.n; i++) {
            double *x = &q.x[(size_t)k * q.n + i];
            *x = bob_ens_dist_value(&q.dist[i], *x);
        }

    bob_cli_catch_signals();
    char *sig = bob_ens_cli_signature("uq", argc, argv, c->model);
    bob_ens_options eo = {0};
    eo.ntasks = samples;
    eo.nvalues = U_COUNT;
    eo.checkpoint = checkpoint;
    eo.resume = resume;
    eo.signature = sig;
    eo.stop = (const volatile int *)&bob_cli_signal;
    eo.progress = c->quiet ? NULL : stderr;
    eo.label = "uq";
    bob_ens_result r;
    st = bob_ens_run(&eo, uq_task, &q, &r, &err);
    free(sig);
    if (st != BOB_OK) {
        if (bob_ens_rank() == 0) fprintf(stderr, "bobsim: %s\n", err.msg);
        free(q.x);
        return st;
    }
    if (bob_ens_rank() != 0) {
        free(q.x);
        return bob_cli_interrupt_status();
    }
    bob_ens_cli_report("uq", &r, c->quiet);
    printf("# bobsim uq %s (%s): %ld samples (%s), %s\n", c->model, model_name, samples,
           bob_ens_design_name(design),
           c->steady ? "periodic steady state" : "last of the revolutions");
    for (int i = 0; i < q.n; i++)
        printf("#   %s: %s, mean %.6g, standard deviation %.6g\n", q.name[i],
               q.dist[i].kind == BOB_DIST_UNIFORM ? "uniform" : "normal",
               bob_ens_dist_mean(&q.dist[i]), bob_ens_dist_sd(&q.dist[i]));
    printf("# %ld runs, %ld failed\n", r.done, r.failed);
    int *use = calloc((size_t)samples, sizeof *use);
    double *col = malloc(sizeof *col * (size_t)samples);
    long nok = 0;
    for (long k = 0; use && k < samples; k++)
        nok += use[k] = r.status[k] == BOB_OK;
    if (use && col && nok > 0) {
        printf("%-16s %12s %12s %12s %12s %12s %12s %12s\n", "output", "mean", "std dev", "p5",
               "p25", "p50", "p75", "p95");
        for (int o = 0; o < O_COUNT; o++) {
            long n = 0;
            double s = 0, s2 = 0;
            for (long k = 0; k < samples; k++)
                if (use[k]) col[n++] = r.values[(size_t)k * U_COUNT + o];
            for (long k = 0; k < n; k++)
                s += col[k];
            double mean = s / n;
            for (long k = 0; k < n; k++)
                s2 += (col[k] - mean) * (col[k] - mean);
            qsort(col, (size_t)n, sizeof *col, cmp_double);
            printf("%-16s %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g %12.6g\n", out_names[o], mean,
                   n > 1 ? sqrt(s2 / (n - 1)) : NAN, bob_ens_quantile(col, n, 0.05),
                   bob_ens_quantile(col, n, 0.25), bob_ens_quantile(col, n, 0.5),
                   bob_ens_quantile(col, n, 0.75), bob_ens_quantile(col, n, 0.95));
        }
        printf("# Pearson correlation of each output with each input\n%-16s", "output");
        for (int i = 0; i < q.n; i++)
            printf(" %14.14s", q.name[i]);
        printf("\n");
        for (int o = 0; o < O_COUNT; o++) {
            printf("%-16s", out_names[o]);
            for (int i = 0; i < q.n; i++)
                printf(" %14.4f",
                       bob_ens_correlation(samples, &r.values[o], U_COUNT, &q.x[i], q.n, use));
            printf("\n");
        }
    }
    free(use);
    free(col);
    /* the runs whose shock left its stroke: counted, and the farthest beyond each end */
    long outside = 0;
    double worst_above = 0, worst_below = 0;
    for (long k = 0; k < samples; k++) {
        const double *sv = &r.values[(size_t)k * U_COUNT];
        if (r.status[k] != BOB_OK || sv[U_STROKE] == 0) continue;
        if (sv[U_ABOVE] > 0 || sv[U_BELOW] > 0) outside++;
        worst_above = fmax(worst_above, sv[U_ABOVE]);
        worst_below = fmax(worst_below, sv[U_BELOW]);
    }
    if (outside) {
        printf("# %ld run(s) left the shock's stroke: up to %.2f mm beyond full extension, "
               "%.2f mm beyond full compression\n",
               outside, worst_above, worst_below);
        fprintf(stderr,
                "bobsim: warning: %ld of %ld run(s) left the shock's stroke (up to %.2f mm "
                "beyond full extension, %.2f mm beyond full compression; --csv column "
                "in_stroke 'no'); their numbers hold only with the bumpers' model\n",
                outside, r.done - r.failed, worst_above, worst_below);
    }
    st = 0;
    if (csv) {
        char tmp[1024];
        FILE *f = bob_cli_create(csv, tmp, sizeof tmp);
        if (!f) st = BOB_ERR_OUTPUT;
        if (f) {
            fprintf(f, "sample");
            for (int i = 0; i < q.n; i++)
                fprintf(f, ",%s", q.name[i]);
            fprintf(f, ",status");
            for (int o = 0; o < O_COUNT; o++)
                fprintf(f, ",%s", out_names[o]);
            fprintf(f, ",in_stroke,beyond_extension_mm,beyond_compression_mm,message\n");
            for (long k = 0; k < samples; k++) {
                if (r.status[k] < 0) continue;
                fprintf(f, "%ld", k);
                for (int i = 0; i < q.n; i++)
                    fprintf(f, ",%.9g", q.x[(size_t)k * q.n + i]);
                fprintf(f, ",%d", r.status[k]);
                for (int o = 0; o < O_COUNT; o++) {
                    double v = r.values[(size_t)k * U_COUNT + o];
                    if (isfinite(v))
                        fprintf(f, ",%.9g", v);
                    else
                        fputc(',', f);
                }
                const double *sv = &r.values[(size_t)k * U_COUNT];
                if (r.status[k] != BOB_OK)
                    fprintf(f, ",,,");
                else
                    fprintf(f, ",%s,%.6f,%.6f",
                            sv[U_STROKE] == 0                    ? "unknown"
                            : sv[U_ABOVE] > 0 || sv[U_BELOW] > 0 ? "no"
                                                                 : "yes",
                            sv[U_ABOVE], sv[U_BELOW]);
                fputc(',', f);
                bob_ens_cli_quoted(f, r.msg[k]);
                fputc('\n', f);
            }
            if (bob_cli_commit(f, tmp, csv)) st = BOB_ERR_OUTPUT;
        }
    }
    int interrupted = bob_cli_interrupt_status();
    if (!st && plot && !interrupted && nok > 0) {
        char title[512];
        snprintf(title, sizeof title, "%s: %ld samples", model_name, samples);
        if (plot_histograms(plot, &r, title))
            st = BOB_ERR_OUTPUT;
        else
            printf("# histograms written to %s\n", plot);
    }
    if (!st) bob_ens_cli_finish_checkpoint("uq", &r, checkpoint);
    bob_ens_result_free(&r);
    free(q.x);
    if (interrupted) {
        fprintf(stderr, "bobsim: uq interrupted by signal %d: the samples done are written\n",
                (int)bob_cli_signal);
        return interrupted;
    }
    if (!st && nok == 0) st = r.failed ? BOB_ERR_DIVERGED : 0;
    return st;
}
