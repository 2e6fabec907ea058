/* bobsim compare: the model on several backends over a list of steps, side by side.
 *
 *   bobsim compare MODEL [--backends LIST] [--dt LIST] [--legs fixed|moving]
 *                        [--revolutions N] [--mujoco-... V] [--csv FILE] [--plot FILE.png]
 *
 * Prints one row per (backend, step): the measurements of the last revolution, the
 * damper power's error and the s(theta) difference against the reference (the
 * natural-coordinate solver at the smallest step), the largest constraint violation,
 * the energy balance error relative to the largest work term, and the wall time per
 * simulated second. --csv writes the same rows; --plot draws the speed-accuracy plot
 * (damper power error against wall time, one curve per backend) with gnuplot.
 */
#include "bob_limits.h"
#include "cli.h"
#include "run_opts.h"
#include "compare.h"
#include "model_file.h"
#include "mujoco_opts.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

int bob_cmd_compare(int argc, char **argv);

#define DEFAULT_DTS "0.004,0.002,0.001,0.0005,0.00025"

static void usage_compare(FILE *to)
{
    fprintf(to,
            "usage: bobsim compare MODEL [options]\n"
            "Runs MODEL on each backend at each step and prints them side by side against\n"
            "the reference: the natural-coordinate solver at the smallest step.\n"
            "  --backends LIST       comma separated, each once: natural, rmatrix, ali3p,\n"
            "                        ali3p4 (the natural-coordinate solver's integrators, as\n"
            "                        for --backend), ode, mujoco (default natural,ode; all\n"
            "                        three engines: natural,ode,mujoco). natural at the\n"
            "                        smallest step is always run, as the reference. Exit\n"
            "                        status: that of the runs when every run of a backend\n"
            "                        failed (the table is printed first)\n"
            "  --dt LIST             steps in s, comma separated, at most %d\n"
            "                        (default " DEFAULT_DTS ")\n"
            "  --csv FILE            write the table as CSV\n"
            "  --plot FILE.png       speed-accuracy plot (needs gnuplot): damper power error\n"
            "                        against wall time per simulated second, one curve per\n"
            "                        backend\n"
            "and the common options (--backend excepted: --backends says which run; --dt is\n"
            "the list above):\n",
            BOB_COMPARE_MAX_STEPS);
    bob_run_opts_help_for(to, BOB_RO_EXPORT);
}

/* Parses "a,b,c" into dts (each in [BOB_MIN_DT, BOB_MAX_DT] s, the strict number parser);
 * returns the count, -1 on a bad entry. */
static int parse_dts(const char *text, double *dts)
{
    return bob_cli_number_list(text, BOB_MIN_DT, BOB_MAX_DT, dts, BOB_COMPARE_MAX_STEPS);
}

/* Parses "natural,ode,mujoco" into backends; the count, -1 on a malformed list or a
 * repeated name, -2 on an unknown or absent engine (bob_cli_backend has said why). */
static int parse_backends(const char *text, const bob_backend_ops **backends)
{
    int n = 0;
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char name[32];
        if (len == 0 || len >= sizeof name || n == BOB_COMPARE_MAX_BACKENDS) return -1;
        memcpy(name, p, len);
        name[len] = 0;
        const bob_backend_ops *b = bob_cli_backend(name, "--backends");
        if (!b) return -2;
        for (int k = 0; k < n; k++)
            if (backends[k] == b) return -1;
        backends[n++] = b;
        if (!end) break;
        p = end + 1;
        if (!*p) return -1;
    }
    return n;
}

/* Writes the rows as CSV through a temporary file. */
static int write_csv(const char *path, const char *model, const char *legs, const bob_compare *c)
{
    char tmp[1024];
    FILE *f = bob_cli_create(path, tmp, sizeof tmp);
    if (!f) return BOB_ERR_OUTPUT;
    fprintf(f, "model,legs,backend,dt_s,status,steps,mean_mm,amplitude_mm,phase_lag_deg,"
               "damper_power_W,power_error,s_max_diff_mm,s_rms_diff_mm,pos_max_diff_mm,pos_rms_"
               "diff_mm,max_violation_m,"
               "energy_error_J,work_scale_J,driver_power_W,wall_per_sim_s,speed_mps,cadence_rpm,"
               "tension_N,free_damper_power_W,slack_samples\n");
    for (int i = 0; i < c->nrows; i++) {
        const bob_compare_row *r = &c->rows[i];
        if (r->status != BOB_OK) {
            bob_cli_csv_field(f, model);
            fprintf(f, ",%s,%s,%.6g,failed,,,,,,,,,,,,,,,,,,,,\n", legs, r->backend,
                    r->dt_requested);
            continue;
        }
        bob_cli_csv_field(f, model);
        fprintf(f,
                ",%s,%s,%.6g,ok,%ld,%.6f,%.6f,%.4f,%.6f,%.6e,%.6f,%.6f,%.6e,%.6e,%.3e,%.4e,"
                "%.4e,%.5f,%.5e,",
                legs, r->backend, r->dt, r->steps, r->metrics.mean * 1e3,
                r->metrics.amplitude * 1e3, r->metrics.phase_lag_deg, r->metrics.damper_power,
                r->power_error, r->s_max_diff * 1e3, r->s_rms_diff * 1e3, r->pos_max_diff * 1e3,
                r->pos_rms_diff * 1e3, r->max_violation, r->energy_error, r->work_scale,
                r->driver_power, r->wall_per_sim);
        if (c->free_running) /* the free-running variant's last crank revolution */
            fprintf(f, "%.7f,%.5f,%.4f,%.6f,%d\n", r->free.mean_speed, r->free.cadence,
                    r->free.tension_mean, r->free.damper_power, r->free.slack_samples);
        else
            fprintf(f, ",,,,\n");
    }
    return bob_cli_commit(f, tmp, path);
}

/* Speed-accuracy plot through gnuplot (bob_plot: no user text reaches gnuplot's command
 * language unquoted). Rows with zero error (the reference) are left out of the log-log
 * axes. */
static int write_plot(const char *path, const char *model, const bob_compare *c)
{
    int points = 0;
    for (int k = 0; k < c->nrows; k++)
        points += c->rows[k].status == BOB_OK && fabs(c->rows[k].power_error) > 0 &&
                  c->rows[k].wall_per_sim > 0;
    if (points == 0)
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s: no damper power errors to plot: no plot written",
                            path);
    bob_plot pl;
    int st = bob_plot_open(&pl, path, 800, 560);
    if (st) return st;
    FILE *g = pl.gp;
    char title[700];
    snprintf(title, sizeof title, "%s: speed and accuracy (reference: natural, smallest step)",
             model);
    fprintf(g, "set title ");
    bob_plot_quote(g, title);
    fprintf(g, "\n"
               "set logscale xy\n"
               "set xlabel 'wall time per simulated second (s)'\n"
               "set ylabel '|damper power error| (-)'\n"
               "set grid\n"
               "set format y '%%.0e'\n"
               "set key top right\n"
               "plot ");
    int per = c->nrows / c->nbackends;
    for (int b = 0; b < c->nbackends; b++) /* backend names are the program's own */
        fprintf(g, "%s'-' using 1:2 with linespoints title '%s'", b ? ", " : "",
                c->rows[b * per].backend);
    fprintf(g, "\n");
    for (int b = 0; b < c->nbackends; b++) {
        for (int k = 0; k < per; k++) {
            const bob_compare_row *r = &c->rows[b * per + k];
            if (r->status != BOB_OK || !(fabs(r->power_error) > 0) || !(r->wall_per_sim > 0))
                continue;
            fprintf(g, "%.6e %.6e\n", r->wall_per_sim, fabs(r->power_error));
        }
        fprintf(g, "e\n");
    }
    st = bob_plot_close(&pl);
    if (st == 0) printf("# plot written to %s\n", path);
    return st;
}

static void print_table(const char *model_path, const bob_model *m, const char *legs,
                        const bob_compare *c)
{
    const bob_compare_row *ref = &c->rows[c->reference];
    char conditions[300];
    bob_cli_conditions(m, conditions, sizeof conditions);
    (void)legs;
    printf("# bobsim compare %s (%s)%s%s", model_path, m->name, conditions[0] ? ", " : "",
           conditions);
    if (m->ndrivers && m->drivers[0].theta_origin != BOB_THETA_COORDINATE)
        printf(", theta origin %s",
               m->drivers[0].theta_origin == BOB_THETA_HORIZONTAL ? "horizontal" : "top");
    printf("\n");
    if (c->free_running)
        printf("# reference: natural at dt %.4f ms; each run measured over its last crank "
               "revolution\n",
               ref->dt * 1e3);
    else
        printf("# reference: natural at dt %.4f ms; %s differences over the %s\n", ref->dt * 1e3,
               c->has_shock ? "s(theta)" : "point trajectory",
               c->has_driver ? "last revolution" : "whole run");
    if (c->free_running) { /* the free-running variant: its last crank revolution */
        printf("# free-running (a chain constraint, a free crank); with --steady the natural "
               "solver's periodic orbit and the other\n# engines' long-time limit from it (they "
               "have no shooting)\n");
        printf("%-8s %8s %9s %8s %8s %8s %9s %8s %9s %8s %7s %9s %9s %10s\n", "backend", "dt_ms",
               "speed_m/s", "dv_%", "rpm", "dN_%", "tension_N", "dT_%", "power_W", "dP_%",
               "slack_%", "violation", "dE/W", "wall/sim");
        for (int i = 0; i < c->nrows; i++) {
            const bob_compare_row *r = &c->rows[i];
            if (r->status != BOB_OK) {
                printf("%-8s %8.4f  failed: %s\n", r->backend, r->dt_requested * 1e3, r->error);
                continue;
            }
            const bob_free_metrics *f = &r->free;
            long per = r->steps > 0 && f->period > 0 ? lround(f->period / r->dt) : 0;
            printf("%-8s %8.4f %9.5f %8.4f %8.3f %8.4f %9.3f %8.3f %9.4f %8.3f %7.2f %9.2e %9.2e "
                   "%10.3e\n",
                   r->backend, r->dt * 1e3, f->mean_speed, 100 * r->speed_error, f->cadence,
                   100 * r->cadence_error, f->tension_mean, 100 * r->tension_error, f->damper_power,
                   100 * r->power_error, per > 0 ? 100.0 * f->slack_samples / per : 0.0,
                   r->max_violation, r->work_scale > 0 ? r->energy_error / r->work_scale : 0.0,
                   r->wall_per_sim);
        }
        printf(
            "# speed: the first hub's mean over the revolution; rpm: 60 / its time; tension: the\n"
            "# chain's mean; power: the damper's mean; d*: relative to the reference; slack: the\n"
            "# share of the revolution the freewheel overran; dE/W: energy balance error over the\n"
            "# largest work term; wall/sim: wall s per simulated s\n");
        return;
    }
    if (!c->has_shock) { /* any mechanism: point trajectories, energy, constraint drift */
        printf("%-8s %8s %12s %12s %10s %10s %10s %10s\n", "backend", "dt_ms", "dr_max_mm",
               "dr_rms_mm", "violation", "dE_J", "dE/W", "wall/sim");
        for (int i = 0; i < c->nrows; i++) {
            const bob_compare_row *r = &c->rows[i];
            if (r->status != BOB_OK) {
                printf("%-8s %8.4f  failed: %s\n", r->backend, r->dt_requested * 1e3, r->error);
                continue;
            }
            printf("%-8s %8.4f %12.4e %12.4e %10.2e %10.2e %10.2e %10.3e\n", r->backend,
                   r->dt * 1e3, r->pos_max_diff * 1e3, r->pos_rms_diff * 1e3, r->max_violation,
                   r->energy_error, r->work_scale > 0 ? r->energy_error / r->work_scale : 0.0,
                   r->wall_per_sim);
        }
        printf("# dr: distance of the points from their places in the reference run (largest,\n"
               "# RMS over points and samples); dE: energy balance error (J), the energy drift\n"
               "# when no work is done; wall/sim: wall s per simulated s\n");
        return;
    }
    printf("%-8s %8s %8s %8s %8s %10s %9s %9s %9s %9s %9s %9s %10s\n", "backend", "dt_ms",
           "mean_mm", "amp_mm", "lag_deg", "power_W", "dP_%", "ds_max_%", "ds_rms_%", "violation",
           "dE_J", "dE/W", "wall/sim");
    for (int i = 0; i < c->nrows; i++) {
        const bob_compare_row *r = &c->rows[i];
        if (r->status != BOB_OK) {
            printf("%-8s %8.4f  failed: %s\n", r->backend, r->dt_requested * 1e3, r->error);
            continue;
        }
        double amp = ref->metrics.amplitude > 0 ? ref->metrics.amplitude : 1.0;
        printf("%-8s %8.4f %8.3f %8.3f %8.2f %10.4f %9.3f %9.3f %9.3f %9.2e %9.2e %9.2e %10.3e\n",
               r->backend, r->dt * 1e3, r->metrics.mean * 1e3, r->metrics.amplitude * 1e3,
               r->metrics.phase_lag_deg, r->metrics.damper_power, 100 * r->power_error,
               100 * r->s_max_diff / amp, 100 * r->s_rms_diff / amp, r->max_violation,
               r->energy_error, r->work_scale > 0 ? r->energy_error / r->work_scale : 0.0,
               r->wall_per_sim);
    }
    printf("# dP: damper power error; ds: s(theta) difference, %% of the reference amplitude;\n"
           "# dE: energy balance error (J); dE/W: the same over the largest work term (1 when no\n"
           "# work is done: dE is then the energy drift); wall/sim: wall s per simulated s\n");
}

int bob_cmd_compare(int argc, char **argv)
{
    const char *csv = NULL, *plot = NULL;
    double dts[BOB_COMPARE_MAX_STEPS];
    int ndts = parse_dts(DEFAULT_DTS, dts);
    bob_compare_options co = bob_default_compare_options();
    bob_run_opts ro;
    bob_run_opts_init(&ro);
    ro.command = "compare";
    ro.unused = BOB_RO_EXPORT;
    ro.unused_why = "only simulate writes the MJCF of a run";
    const bob_backend_ops *backends[BOB_COMPARE_MAX_BACKENDS];
    int nbackends = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int st;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage_compare(stdout);
            return 0;
        }
        if (a[0] != '-') {
            if (ro.model) return bob_cli_fail(2, "unexpected argument '%s'", a);
            ro.model = a;
            continue;
        }
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--dt") == 0 || strcmp(a, "--csv") == 0 || strcmp(a, "--plot") == 0) {
            if (!v) return bob_cli_fail(2, "option %s needs a value", a);
            i++;
            if (a[2] == 'c')
                csv = v;
            else if (a[2] == 'p')
                plot = v;
            else if ((ndts = parse_dts(v, dts)) < 1)
                return bob_cli_fail(
                    2, "--dt takes up to 16 comma-separated steps in [1e-07, 0.1] s (is '%s')", v);
        } else if (strcmp(a, "--backends") == 0) {
            if (!v) return bob_cli_fail(2, "option %s needs a value", a);
            i++;
            if ((nbackends = parse_backends(v, backends)) == -2) return 2;
            if (nbackends < 1)
                return bob_cli_fail(2,
                                    "--backends takes up to %d comma-separated names from natural, "
                                    "rmatrix, ali3p, ali3p4, ode, mujoco, each once (is '%s')",
                                    BOB_COMPARE_MAX_BACKENDS, v);
        } else if (strcmp(a, "--backend") == 0) {
            return bob_cli_fail(2, "compare takes --backends LIST%s", "");
        } else if (bob_run_opts_parse(&ro, argc, argv, &i, &st)) {
            if (st) return st;
        } else {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", a);
        }
    }
    const char *model = ro.model;
    if (!model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    const char *outs[] = {csv, plot}, *ins[] = {model};
    int out_st = bob_cli_check_outputs(outs, 2, ins, 1);
    if (out_st) return out_st;
    co.run = bob_run_opts_run(&ro);
    bob_model *m;
    bob_error err = {0};
    bob_status st = bob_run_opts_load(&ro, &m);
    if (st != BOB_OK) return st;
    const char *legs_used = !m->ndrivers ? "-" : m->drivers[0].hold ? "fixed" : "moving";
    co.dts = dts;
    co.ndts = ndts;
    co.backends = backends;
    co.nbackends = nbackends;
    co.backends = backends;
    co.nbackends = nbackends;

    bob_compare c;
    st = bob_compare_run(m, &co, &c, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_model_free(m);
        return st;
    }
    print_table(model, m, legs_used, &c);
    for (int k = 0; k < c.nrows; k++) {
        const bob_compare_row *row = &c.rows[k];
        if (row->status != BOB_OK || !row->stroke.known) continue;
        char context[96];
        snprintf(context, sizeof context, "%s at dt %g s", row->backend, row->dt);
        bob_run_opts_stroke_warning(m, &row->stroke, context);
    }
    int rc = 0, runs_rc = 0;
    /* a backend none of whose runs succeeded is a failed comparison: its runs' status (the
     * table and the outputs are still written, with the failed rows) */
    for (int b = 0; b < c.nbackends && !runs_rc; b++) {
        int per = c.nrows / c.nbackends, failed = 0;
        const bob_compare_row *first = &c.rows[b * per];
        for (int k = 0; k < per; k++)
            failed += c.rows[b * per + k].status != BOB_OK;
        if (per > 0 && failed == per) {
            runs_rc = first->status;
            fprintf(stderr, "bobsim: compare: every run on %s failed (%s)\n", first->backend,
                    first->error);
        }
    }
    if (csv && (rc = write_csv(csv, model, legs_used, &c)) == BOB_OK)
        printf("# table written to %s\n", csv);
    if (!rc && plot) rc = write_plot(plot, model, &c);
    bob_compare_free(&c);
    bob_model_free(m);
    return rc ? rc : runs_rc;
}
