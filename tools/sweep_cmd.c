/* bobsim sweep: runs over a grid of one or more parameters (their product), on the
 * ensemble driver (ensemble.h): serial, or spread over MPI ranks with the same CSV.
 *
 *   bobsim sweep MODEL --param NAME=FROM:TO:N [--param NAME2=FROM:TO:N ...] [options]
 *
 * A task is one grid point with one rider model; the first --param varies slowest, the
 * rider model fastest (the rows' order). A point that fails (does not assemble, diverges)
 * is a row with its status and reason, and the sweep goes on.
 */
#include "cli.h"
#include "opt_table.h"
#include "ens_cli.h"
#include "run_opts.h"

#include "bob_limits.h"
#include "ensemble.h"
#include "run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SWEEP_MAX_AXES 8
#define SWEEP_MAX_POINTS 1000000L

static void usage_sweep(FILE *to)
{
    fprintf(to,
            "usage: bobsim sweep MODEL --param NAME=FROM:TO:N [--param NAME=FROM:TO:N ...] "
            "[options]\n"
            "Runs MODEL for N values of NAME evenly spaced from FROM to TO and measures each\n"
            "(the last crank revolution). NAME is cadence (rpm), torque (N m), grade (%%) or\n"
            "a parameter of the model file. Several ranges (up to %d) run their product, the\n"
            "first one varying slowest; --param NAME=VALUE sets a value for every run. Runs\n"
            "on every MPI rank when started by mpirun or srun, with the same output. A point\n"
            "that fails is a row with its status and reason. Options as for simulate (not\n"
            "--states, --excitation or --export-mjcf), and:\n",
            SWEEP_MAX_AXES);
    bob_run_opts_help_for(to, BOB_RO_EXPORT);
    fprintf(to, "  --legs fixed|moving|both  rider models to run (default both)\n"
                "  --csv FILE                the table as CSV (FILE.part: the checkpoint)\n"
                "  --resume                  go on from FILE.part of a stopped run\n"
                "  --plot FILE.png           damper power against the first NAME (gnuplot)\n");
}

typedef struct sweep_axis {
    char name[BOB_NAME_MAX];
    double from, to;
    int n;
} sweep_axis;

typedef struct sweep {
    bob_run_opts c;
    sweep_axis axis[SWEEP_MAX_AXES];
    int naxes, first, nv; /* rider models: variants[first .. first + nv - 1] */
    long npoints;
} sweep;

static const char *const variants[2] = {"fixed", "moving"};

/* a task's values; the stroke's: known (1: the shock has a range), m beyond each end */
enum { V_MEAN, V_AMPLITUDE, V_PHASE, V_POWER, V_SPEED, V_STROKE, V_ABOVE, V_BELOW, V_COUNT };

static double axis_value(const sweep_axis *a, int k)
{
    return a->from + (a->to - a->from) * k / (a->n - 1);
}

/* Grid point p's index along each axis (the first axis slowest). */
static void point_indices(const sweep *s, long p, int *idx)
{
    for (int a = s->naxes - 1; a >= 0; a--) {
        idx[a] = (int)(p % s->axis[a].n);
        p /= s->axis[a].n;
    }
}

/* The run options of grid point p with rider model v. */
static int point_options(const sweep *s, long p, int v, bob_run_opts *point)
{
    int idx[SWEEP_MAX_AXES];
    point_indices(s, p, idx);
    *point = s->c;
    point->legs = variants[v];
    for (int a = 0; a < s->naxes; a++) {
        const char *name = s->axis[a].name;
        double value = axis_value(&s->axis[a], idx[a]);
        if (strcmp(name, "cadence") == 0)
            point->cadence = value;
        else if (strcmp(name, "torque") == 0)
            point->torque = value;
        else if (strcmp(name, "grade") == 0)
            point->grade = value;
        else {
            if (point->nparams == BOB_RUN_OPTS_MAX_PARAMS) return -1;
            point->params[point->nparams++] = (bob_override){name, value};
        }
    }
    return 0;
}

/* One task: grid point t / nv, rider model first + t % nv. The model is loaded quietly:
 * its errors go into the row. */
static bob_status sweep_task(void *ctx, long t, double *values, char *msg, size_t size)
{
    const sweep *s = ctx;
    bob_run_opts point;
    if (point_options(s, t / s->nv, s->first + (int)(t % s->nv), &point) != 0) {
        snprintf(msg, size, "too many parameters");
        return BOB_ERR_INPUT;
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
    values[V_STROKE] = stroke.known;
    values[V_ABOVE] = stroke.above;
    values[V_BELOW] = stroke.below;
    values[V_MEAN] = r.metrics.mean;
    values[V_AMPLITUDE] = r.metrics.amplitude;
    values[V_PHASE] = r.metrics.phase_lag_deg;
    values[V_POWER] = r.metrics.damper_power;
    values[V_SPEED] = r.implied_speed;
    bob_run_free(&r);
    return BOB_OK;
}

/* Both ends of every range within the option's limits (or the parameter's bounds in the
 * model file) before anything runs. */
static int check_axis(const bob_run_opts *c, const sweep_axis *ax)
{
    static const struct {
        const char *name, *unit;
        double lo, hi;
    } op[] = {{"cadence", "rpm", BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM},
              {"torque", "N m", 0, BOB_MAX_TORQUE},
              {"grade", "%", -BOB_MAX_GRADE_PERCENT, BOB_MAX_GRADE_PERCENT}};
    for (size_t k = 0; k < sizeof op / sizeof op[0]; k++)
        if (strcmp(ax->name, op[k].name) == 0) {
            if (!(ax->from >= op[k].lo && ax->from <= op[k].hi && ax->to >= op[k].lo &&
                  ax->to <= op[k].hi))
                return bob_cli_fail(2,
                                    "--param %s=%g:%g: a sweep of %s must stay within "
                                    "[%g, %g] %s",
                                    ax->name, ax->from, ax->to, ax->name, op[k].lo, op[k].hi,
                                    op[k].unit);
            return 0;
        }
    double ends[2] = {ax->from, ax->to};
    for (int e = 0; e < 2; e++) {
        bob_run_opts point = *c;
        if (point.nparams == BOB_RUN_OPTS_MAX_PARAMS)
            return bob_cli_fail(2, "too many --param options%s", "");
        point.params[point.nparams++] = (bob_override){ax->name, ends[e]};
        bob_model *m;
        int st = bob_run_opts_load(&point, &m);
        if (st != BOB_OK) return st;
        bob_model_free(m);
    }
    return 0;
}

static int plot_sweep(const sweep *s, const bob_ens_result *r, const char *plot)
{
    bob_plot pl;
    int st = bob_plot_open(&pl, plot, 800, 500);
    if (st) return st;
    FILE *gp = pl.gp;
    const char *name = s->axis[0].name;
    char unit[24] = "", label[128], title[512], mname[128] = "";
    if (strcmp(name, "cadence") == 0)
        snprintf(unit, sizeof unit, "rpm");
    else if (strcmp(name, "torque") == 0)
        snprintf(unit, sizeof unit, "N m");
    else if (strcmp(name, "grade") == 0)
        snprintf(unit, sizeof unit, "%%");
    bob_model *um = NULL;
    bob_load_options ulo = bob_default_load_options();
    bob_error uerr = {{0}};
    if (bob_model_load(s->c.model, &ulo, &um, &uerr) == BOB_OK) {
        int k = bob_model_find_param(um, name);
        if (!unit[0] && k >= 0) snprintf(unit, sizeof unit, "%s", um->params[k].unit);
        snprintf(mname, sizeof mname, "%s", um->name);
        bob_model_free(um);
    }
    snprintf(label, sizeof label, unit[0] ? "%s (%s)" : "%s", name, unit);
    snprintf(title, sizeof title, "%s: damper power against %s%s", mname[0] ? mname : s->c.model,
             name, s->c.steady ? " (periodic steady state)" : " (last of the revolutions)");
    fprintf(gp, "set title ");
    bob_plot_quote(gp, title);
    fprintf(gp, "\nset xlabel ");
    bob_plot_quote(gp, label);
    fprintf(gp, "\nset ylabel 'damper power (W)'\nset grid\nset key outside right top\nplot ");
    /* one curve per rider model and combination of the other axes */
    long per = s->npoints / s->axis[0].n, curves = per * s->nv;
    for (long q = 0; q < curves; q++) {
        int v = s->first + (int)(q % s->nv);
        char key[256];
        size_t len = (size_t)snprintf(key, sizeof key, "%s legs", variants[v]);
        int idx[SWEEP_MAX_AXES];
        point_indices(s, q / s->nv, idx);
        for (int a = 1; a < s->naxes && len < sizeof key; a++)
            len += (size_t)snprintf(key + len, sizeof key - len, ", %s %g", s->axis[a].name,
                                    axis_value(&s->axis[a], idx[a]));
        fprintf(gp, "%s'-' using 1:2 with linespoints lw 2 title ", q ? ", " : "");
        bob_plot_quote(gp, key);
    }
    fprintf(gp, "\n");
    for (long q = 0; q < curves; q++) {
        for (int k = 0; k < s->axis[0].n; k++) {
            long t = (k * per + q / s->nv) * s->nv + q % s->nv;
            double y = r->status[t] == BOB_OK ? r->values[(size_t)t * V_COUNT + V_POWER] : NAN;
            fprintf(gp, "%.17g %.17g\n", axis_value(&s->axis[0], k), y);
        }
        fprintf(gp, "e\n");
    }
    return bob_plot_close(&pl);
}

int bob_cmd_sweep(int argc, char **argv)
{
    sweep s;
    memset(&s, 0, sizeof s);
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return BOB_ERR_INTERNAL;
    int nrest = 0, resume = 0;
    const char *legs = "both", *plot = NULL, *csv_path = NULL;
    /* sweep's own options, when a value follows (else they are the run options') */
    const bob_opt table[] = {
        {.name = "--legs",
         .kind = BOB_OPT_WORD,
         .to = &legs,
         .choices = "fixed|moving|both",
         .bad = "--legs must be fixed, moving or both (is '{v}')"},
        {.name = "--plot", .kind = BOB_OPT_TEXT, .to = &plot},
        {.name = "--csv", .kind = BOB_OPT_TEXT, .to = &csv_path},
    };
    int opt_st = 0;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage_sweep(stdout);
            free(rest);
            return 0;
        }
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (v && strcmp(argv[i], "--param") == 0 && strchr(v, ':')) {
            const char *eq = strchr(v, '=');
            char tail[128];
            double count, from, to;
            if (!eq || eq == v || (size_t)(eq - v) >= BOB_NAME_MAX ||
                sscanf(eq + 1, "%lf:%lf:%lf%127s", &from, &to, &count, tail) != 3 ||
                !isfinite(from) || !isfinite(to) || count != floor(count) || count < 2 ||
                count > 1000) {
                free(rest);
                return bob_cli_fail(2, "--param %s: a sweep is NAME=FROM:TO:N with 2 <= N <= 1000",
                                    v);
            }
            if (s.naxes == SWEEP_MAX_AXES) {
                free(rest);
                return bob_cli_fail(2, "--param %s: at most %d ranges", v, SWEEP_MAX_AXES);
            }
            sweep_axis *ax = &s.axis[s.naxes];
            memcpy(ax->name, v, (size_t)(eq - v));
            ax->name[eq - v] = 0;
            for (int a = 0; a < s.naxes; a++)
                if (strcmp(s.axis[a].name, ax->name) == 0) {
                    free(rest);
                    return bob_cli_fail(2, "--param %s: %s is swept twice", v, ax->name);
                }
            ax->from = from;
            ax->to = to;
            ax->n = (int)count;
            s.naxes++;
            i++;
        } else if (v && bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, &i,
                                      &opt_st)) {
            if (opt_st) {
                free(rest);
                return opt_st;
            }
        } else if (strcmp(argv[i], "--resume") == 0) {
            resume = 1;
        } else {
            rest[nrest++] = argv[i]; /* the run options */
        }
    }
    bob_run_opts *c = &s.c;
    bob_run_opts_init(c);
    c->command = "sweep";
    c->unused = BOB_RO_EXPORT;
    c->unused_why = "only simulate writes the MJCF of a run";
    for (int i = 0; i < nrest; i++) {
        int st;
        if (bob_run_opts_parse(c, nrest, rest, &i, &st)) {
            if (st) {
                free(rest);
                return st;
            }
        } else if (rest[i][0] == '-') {
            int r = bob_cli_fail(2, "unknown option '%s' (see --help)", rest[i]);
            free(rest);
            return r;
        } else if (c->model) {
            int r = bob_cli_fail(2, "unexpected argument '%s'", rest[i]);
            free(rest);
            return r;
        } else {
            c->model = rest[i];
        }
    }
    free(rest);
    if (!c->model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    if (!s.naxes) return bob_cli_fail(2, "sweep needs --param NAME=FROM:TO:N (see --help)%s", "");
    if (resume && !csv_path) return bob_cli_fail(2, "--resume needs --csv FILE%s", "");
    s.npoints = 1;
    for (int a = 0; a < s.naxes; a++) {
        s.npoints *= s.axis[a].n;
        if (s.npoints > SWEEP_MAX_POINTS)
            return bob_cli_fail(2, "the grid has more than %ld points", SWEEP_MAX_POINTS);
    }
    char part[1100];
    const char *checkpoint = bob_ens_cli_checkpoint(csv_path, part, sizeof part);
    const char *outs[] = {csv_path, plot, checkpoint}, *ins[] = {c->model};
    int st;
    if ((st = bob_cli_check_outputs(outs, 3, ins, 1))) return st;
    for (int a = 0; a < s.naxes; a++)
        if ((st = check_axis(c, &s.axis[a])) != 0) return st;
    /* the table's words follow what the model has: a bike's legs, another mechanism's
     * driver (held or turning), and a speed only with wheels */
    int bike;
    {
        bob_model *pm;
        if ((st = bob_run_opts_load(c, &pm)) != 0) return st;
        bike = pm->nwheels > 0;
        bob_model_free(pm);
    }
    s.first = strcmp(legs, "moving") == 0;
    s.nv = strcmp(legs, "both") == 0 ? 2 : 1;

    bob_cli_catch_signals();
    char *sig = bob_ens_cli_signature("sweep", argc, argv, c->model);
    bob_ens_options eo = {0};
    eo.ntasks = s.npoints * s.nv;
    eo.nvalues = V_COUNT;
    eo.checkpoint = checkpoint;
    eo.resume = resume;
    eo.signature = sig;
    eo.stop = (const volatile int *)&bob_cli_signal;
    eo.progress = c->quiet ? NULL : stderr;
    eo.label = "sweep";
    bob_ens_result r;
    bob_error err = {{0}};
    st = bob_ens_run(&eo, sweep_task, &s, &r, &err);
    free(sig);
    if (st != BOB_OK) {
        if (bob_ens_rank() == 0) fprintf(stderr, "bobsim: %s\n", err.msg);
        return st;
    }
    if (bob_ens_rank() != 0) return bob_cli_interrupt_status();
    bob_ens_cli_report("sweep", &r, c->quiet);

    char tmp[1024];
    FILE *csv = NULL;
    if (csv_path) {
        if (!(csv = bob_cli_create(csv_path, tmp, sizeof tmp))) {
            bob_ens_result_free(&r);
            return BOB_ERR_OUTPUT;
        }
        for (int a = 0; a < s.naxes; a++) { /* names quoted per RFC 4180 where they must be */
            bob_cli_csv_field(csv, s.axis[a].name);
            fputc(',', csv);
        }
        fprintf(csv, "legs,mean_mm,amplitude_mm,phase_lag_forcing_deg,damper_power_W,speed_m_s,"
                     "in_stroke,beyond_extension_mm,beyond_compression_mm,status,message\n");
    }
    printf("# bobsim sweep %s:", c->model);
    for (int a = 0; a < s.naxes; a++)
        printf("%s %s from %g to %g, %d values", a ? " x" : "", s.axis[a].name, s.axis[a].from,
               s.axis[a].to, s.axis[a].n);
    printf("\n# %s", c->steady ? "periodic steady state" : "last of the revolutions");
    printf(", backend %s, dt %g s", c->backend ? c->backend : "natural", bob_run_opts_dt(c));
    if (c->gear >= 0) printf(", gear %s", c->gear ? "absolute" : "relative");
    if (!isnan(c->cadence)) printf(", cadence %g rpm", c->cadence);
    if (!isnan(c->torque)) printf(", torque %g N m", c->torque);
    if (!isnan(c->grade)) printf(", grade %g %%", c->grade);
    for (int q = 0; q < c->nparams; q++)
        printf(", %s = %g", c->params[q].name, c->params[q].value);
    printf("\n");
    printf("# lag: the shock's lag behind the %s 2-theta forcing, in degrees of\n"
           "# that forcing (half of it in crank degrees)\n",
           bike ? "pedalling torque's" : "torque's");
    for (int a = 0; a < s.naxes; a++)
        printf("%12s ", s.axis[a].name);
    printf("%7s %10s %14s %18s %12s", bike ? "legs" : "driver", "mean (mm)", "amplitude (mm)",
           "lag (forcing deg)", "power (W)");
    if (bike) printf(" %10s", "speed (m/s)");
    printf("  %s\n", "stroke (mm beyond)");
    long ok = 0, first_failure = -1, outside = 0;
    for (long t = 0; t < r.ntasks; t++) {
        if (r.status[t] < 0) continue; /* not run: the sweep was stopped */
        int idx[SWEEP_MAX_AXES];
        point_indices(&s, t / s.nv, idx);
        const char *lg = variants[s.first + t % s.nv];
        const char *shown = bike ? lg : strcmp(lg, "fixed") == 0 ? "held" : "turning";
        const double *v = &r.values[(size_t)t * V_COUNT];
        for (int a = 0; a < s.naxes; a++) {
            double x = axis_value(&s.axis[a], idx[a]);
            printf("%12.4g ", x);
            if (csv) fprintf(csv, "%.6g,", x);
        }
        if (r.status[t] == BOB_OK) {
            ok++;
            bob_stroke sk = {0};
            sk.known = v[V_STROKE] != 0;
            sk.above = v[V_ABOVE];
            sk.below = v[V_BELOW];
            char word[64];
            bob_run_opts_stroke_word(&sk, word, sizeof word);
            int in = !sk.known || (sk.above <= 0 && sk.below <= 0);
            outside += !in;
            printf("%7s %10.3f %14.3f %18.2f %12.4f", shown, v[V_MEAN] * 1e3, v[V_AMPLITUDE] * 1e3,
                   v[V_PHASE], v[V_POWER]);
            if (bike) printf(" %10.3f", v[V_SPEED]);
            printf("  %s\n", word);
            if (csv)
                fprintf(csv, "%s,%.6f,%.6f,%.4f,%.6f,%.6f,%s,%.6f,%.6f,0,\"\"\n", lg,
                        v[V_MEAN] * 1e3, v[V_AMPLITUDE] * 1e3, v[V_PHASE], v[V_POWER], v[V_SPEED],
                        !sk.known ? "unknown"
                        : in      ? "yes"
                                  : "no",
                        sk.above * 1e3, sk.below * 1e3);
        } else {
            if (first_failure < 0) first_failure = t;
            printf("%7s failed (status %d): %s\n", shown, r.status[t], r.msg[t]);
            if (csv) {
                fprintf(csv, "%s,,,,,,,,,%d,", lg, r.status[t]);
                bob_ens_cli_quoted(csv, r.msg[t]);
                fputc('\n', csv);
            }
        }
    }
    if (outside)
        fprintf(stderr,
                "bobsim: warning: %ld run(s) left the shock's stroke (column 'stroke': mm beyond "
                "full extension 'top' or compression 'bottom'); their numbers hold only with the "
                "bumpers' model and are no design\n",
                outside);
    if (csv && bob_cli_commit(csv, tmp, csv_path) != 0) {
        bob_ens_result_free(&r);
        return BOB_ERR_OUTPUT;
    }
    bob_ens_cli_finish_checkpoint("sweep", &r, checkpoint);
    if (r.failed)
        fprintf(stderr, "bobsim: sweep: %ld of %ld runs failed (their rows say why)\n", r.failed,
                r.done);
    int interrupted = bob_cli_interrupt_status();
    if (interrupted) {
        fprintf(stderr,
                "bobsim: sweep interrupted by signal %d after %ld of %ld runs: %s%s; no plot\n",
                (int)bob_cli_signal, r.done, r.ntasks,
                csv_path ? "the rows done are written to " : "the rows done are printed",
                csv_path ? csv_path : "");
        bob_ens_result_free(&r);
        return interrupted;
    }
    st = 0;
    if (!ok && first_failure >= 0) st = r.status[first_failure]; /* nothing ran */
    if (plot && ok) {
        int ps = plot_sweep(&s, &r, plot);
        if (ps == 0)
            printf("# plot written to %s\n", plot);
        else
            st = ps;
    }
    bob_ens_result_free(&r);
    return st;
}
