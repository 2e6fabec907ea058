/* tools/bench: wall time of full runs on the backends, printed as CSV (never a test).
 *
 *   bench [MODEL] [--repeat N] [--dt S] [--ref-dt S] [--no-accuracy] [--steady] [--optimize MODEL]
 *         [--paths [--callgrind-optimize]] [--free FREE_MODEL]
 *
 * Part 6 ("free", with --free FREE_MODEL, then alone): the free-running steady state of
 * FREE_MODEL (a chain constraint, a free crank) beside MODEL's constrained steady state
 * with moving legs, in one run: the best total wall time of N evaluations each (loading,
 * statics, shooting) at the default step and tolerance; the free one twice, with its
 * mean cadence matched to 84 rpm (the grade solved for: the study of
 * docs/free-running.md) and at the grade that gives (the period the only extra unknown);
 * and the ratios free / constrained.
 *
 * Part 1 ("timing"): for each leg variant and each backend, the best wall time of N
 * repeats of the 4-revolution run at the given step (default: the default run step,
 * 5 ms; integration only, and the whole run
 * with the statics), the steps, and the solver's steps per second.
 *
 * Part 2 ("accuracy", unless --no-accuracy): for each leg variant, a converged reference
 * (the natural-coordinate solver at --ref-dt, default 0.125 ms), then for each backend the
 * largest step of 16, 8, 4, 2, 1, 0.5, 0.25 ms at which it and every smaller step of the
 * list give the damper power within 1 % of the reference, and the best wall time of N
 * repeats at that step; the last line of each variant is the wall-time ratios
 * ode / natural and mujoco / natural at the steps they need. The backends are natural,
 * ode and, when bobsim is built with it, mujoco (at its default settings); a backend
 * that fails at the timing step gets a "failed" row.
 *
 * Part 4 ("steady", with --steady): for each leg variant, the periodic steady state's
 * damper power converged (natural, 0.25 ms, shooting tolerance 1e-6) as the reference;
 * then, at steps of 16, 12, 10, 8 and 5 ms and shooting tolerances 1e-2 and 1e-3, the best
 * total wall time of N repeated steady evaluations (loading, statics and shooting), the
 * periods integrated and the power's error against the reference; beside them the
 * 4-revolution protocol's total time at 5 ms. Then the best wall time of `modes` (the
 * linearization and eigenvalues, statics included).
 *
 * Part 5 ("paths", with --paths): each figure of the natural solver on its reference path
 * (BOB_PATH_REFERENCE, bobsim 0.2's linear algebra and Newton) beside its fast path
 * (BOB_PATH_FAST, the default), in one run: the median wall time of N repeats and, when
 * valgrind is on the PATH, the instructions callgrind counts (the deterministic figure;
 * bench runs itself under callgrind with --measure, collecting only the measured call) of
 *   steady      one periodic steady-state evaluation, moving legs (load, statics, shooting)
 *   protocol    one 4-revolution protocol run, moving legs (load, statics, integration)
 *   startup     a `bobsim info MODEL` process, whole (the bobsim next to bench)
 *   optimize    with --optimize M: a default optimization of M (callgrind only with
 *               --callgrind-optimize: it takes minutes under valgrind; --opt-evals N
 *               caps its budget)
 * with the power each reaches.
 *
 * Part 3 ("optimization", with --optimize MODEL, e.g. models/four_bar.yaml): the wall time
 * and the number of evaluations of a default `bobsim optimize` run (COBYLA, moving legs as
 * the file says, natural backend, default step and budget), and the power it reaches.
 */
#include "bob_limits.h"
#include "cli.h"
#include "model_file.h"
#include "modes.h"
#include "natural.h"
#include "mujoco_backend.h"
#include "design.h"
#include "ode_backend.h"
#include "run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const double candidates[] = {0.016, 0.008, 0.004, 0.002, 0.001, 0.0005, 0.00025};
#define NCANDIDATES ((int)(sizeof candidates / sizeof candidates[0]))

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* One run of path (legs held or not) on be at dt; the whole time including the statics
 * into *total (may be NULL). Returns the status; r is filled on success. */
static bob_status run_once(const char *path, int hold, const bob_backend_ops *be, double dt,
                           bob_run *r, double *total)
{
    double t0 = now_seconds();
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = hold;
    bob_model *m;
    bob_error err = {0};
    bob_status st = bob_model_load(path, &lo, &m, &err);
    if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
    bob_run_options o = bob_default_run_options();
    o.backend = be;
    o.dt = dt;
    st = bob_simulate(m, &o, r, &err);
    if (total) *total = now_seconds() - t0;
    if (st != BOB_OK) bob_cli_fail(st, "%s at dt %g s: %s", be->name, dt, err.msg);
    bob_model_free(m);
    return st;
}

/* Best integration and total wall times of repeat runs; the last run stays in r. */
static bob_status best_of(const char *path, int hold, const bob_backend_ops *be, double dt,
                          int repeat, bob_run *r, double *best_int, double *best_total)
{
    *best_int = *best_total = INFINITY;
    memset(r, 0, sizeof *r);
    for (int k = 0; k < repeat; k++) {
        double total;
        bob_run_free(r);
        bob_status st = run_once(path, hold, be, dt, r, &total);
        if (st != BOB_OK) return st;
        if (r->wall_seconds < *best_int) *best_int = r->wall_seconds;
        if (total < *best_total) *best_total = total;
    }
    return BOB_OK;
}

/* One steady evaluation of path: total wall time (s), power and periods. */
static bob_status steady_once(const char *path, int hold, double dt, double tol, double *wall,
                              double *power, int *periods)
{
    double t0 = now_seconds();
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = hold;
    bob_model *m;
    bob_error err = {0};
    bob_status st = bob_model_load(path, &lo, &m, &err);
    if (st != BOB_OK) return st;
    bob_run_options o = bob_default_run_options();
    o.dt = dt;
    o.steady = 1;
    o.steady_tol = tol;
    bob_run r;
    st = bob_simulate(m, &o, &r, &err);
    *wall = now_seconds() - t0;
    if (st == BOB_OK) {
        *power = r.metrics.damper_power;
        *periods = r.steady_periods;
        bob_run_free(&r);
    } else {
        bob_cli_fail(st, "steady at dt %g s: %s", dt, err.msg);
    }
    bob_model_free(m);
    return st;
}

/* One free-running steady evaluation (match_rpm > 0: the grade solved; else at grade,
 * percent): total wall time (s), power, periods and the grade reached. */
static bob_status free_once(const char *path, double match_rpm, double grade, double *wall,
                            double *power, int *periods, double *grade_out)
{
    double t0 = now_seconds();
    bob_load_options lo = bob_default_load_options();
    bob_model *m;
    bob_error err = {0};
    bob_status st = bob_model_load(path, &lo, &m, &err);
    if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
    if (!(match_rpm > 0)) st = bob_model_set_operating(m, NAN, NAN, grade, &err);
    bob_run_options o = bob_default_run_options();
    o.steady = 1;
    o.match_cadence = match_rpm;
    bob_run r;
    if (st == BOB_OK) st = bob_simulate(m, &o, &r, &err);
    *wall = now_seconds() - t0;
    if (st == BOB_OK) {
        *power = r.metrics.damper_power;
        *periods = r.steady_periods;
        *grade_out = r.free.grade;
        bob_run_free(&r);
    } else {
        bob_cli_fail(st, "free-running steady state: %s", err.msg);
    }
    bob_model_free(m);
    return st;
}

/* Part 6: the free-running steady state's cost against the constrained one's. */
static int bench_free(const char *path, const char *free_path, int repeat)
{
    double best[3] = {INFINITY, INFINITY, INFINITY}, power[3] = {0}, grade = NAN, g;
    int periods[3] = {0};
    const bob_run_options d = bob_default_run_options();
    for (int k = 0; k < repeat && !bob_cli_signal; k++) {
        double w, p;
        int per;
        bob_status st = steady_once(path, 0, d.dt, d.steady_tol, &w, &p, &per);
        if (st != BOB_OK) return st;
        if (w < best[0]) best[0] = w, power[0] = p, periods[0] = per;
        if ((st = free_once(free_path, 84, 0, &w, &p, &per, &g)) != BOB_OK) return st;
        if (w < best[1]) best[1] = w, power[1] = p, periods[1] = per;
        grade = g;
        if ((st = free_once(free_path, 0, grade, &w, &p, &per, &g)) != BOB_OK) return st;
        if (w < best[2]) best[2] = w, power[2] = p, periods[2] = per;
    }
    printf("# free: the free-running steady state against the constrained one (moving legs), "
           "best total wall time of %d evaluations (load, statics, shooting)\n",
           repeat);
    printf("model,variant,grade_percent,periods,best_total_ms,damper_power_W,ratio_to_"
           "constrained\n");
    printf("%s,constrained,default,%d,%.3f,%.4f,1\n", path, periods[0], best[0] * 1e3, power[0]);
    printf("%s,free cadence matched to 84 rpm (grade solved),%.4f,%d,%.3f,%.4f,%.2f\n", free_path,
           grade, periods[1], best[1] * 1e3, power[1], best[1] / best[0]);
    printf("%s,free at that grade (period unknown),%.4f,%d,%.3f,%.4f,%.2f\n", free_path, grade,
           periods[2], best[2] * 1e3, power[2], best[2] / best[0]);
    return 0;
}

/* Part 4: the steady state's cost against its accuracy, and modes. */
static int bench_steady(const char *path, int repeat)
{
    static const double steps[] = {0.016, 0.012, 0.010, 0.008, 0.005}, tols[] = {1e-2, 1e-3};
    const char *legs[2] = {"fixed", "moving"};
    printf("# steady: total wall time of a steady evaluation against its error\n");
    printf("model,legs,dt_s,tolerance,periods,best_total_ms,power_W,error_vs_converged,"
           "protocol_5ms_total_ms\n");
    for (int v = 0; v < 2; v++) {
        double ref, w;
        int per;
        bob_status st = steady_once(path, v == 0, 2.5e-4, 1e-6, &w, &ref, &per);
        if (st != BOB_OK) return st;
        bob_run pr;
        double best_int, proto;
        st = best_of(path, v == 0, &bob_backend_natural, 5e-3, repeat, &pr, &best_int, &proto);
        if (st != BOB_OK) return st;
        bob_run_free(&pr);
        for (int i = 0; i < (int)(sizeof steps / sizeof steps[0]); i++)
            for (int j = 0; j < 2; j++) {
                double best = INFINITY, p = NAN;
                for (int k = 0; k < repeat; k++) {
                    st = steady_once(path, v == 0, steps[i], tols[j], &w, &p, &per);
                    if (st != BOB_OK) return st;
                    best = fmin(best, w);
                }
                printf("%s,%s,%.4g,%.0e,%d,%.3f,%.6f,%.3e,%.3f\n", path, legs[v], steps[i], tols[j],
                       per, best * 1e3, p, p / ref - 1, proto * 1e3);
            }
    }
    double best = INFINITY;
    for (int k = 0; k < repeat; k++) {
        double t0 = now_seconds();
        bob_model *m;
        bob_error err = {0};
        bob_load_options lo = bob_default_load_options();
        bob_status st = bob_model_load(path, &lo, &m, &err);
        if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
        bob_modes md;
        if ((st = bob_modes_compute(m, &md, &err)) != BOB_OK) {
            bob_model_free(m);
            return bob_cli_fail(st, "%s", err.msg);
        }
        best = fmin(best, now_seconds() - t0);
        bob_modes_free(&md);
        bob_model_free(m);
    }
    printf("# modes\nmodel,best_total_ms\n%s,%.3f\n", path, best * 1e3);
    return 0;
}

/* Part 3: one default optimization run. */
static int bench_optimize(const char *path)
{
    bob_design_options o = bob_default_design_options();
    bob_opt_settings s = bob_default_opt_settings();
    bob_design *d;
    bob_error err = {0};
    bob_status cst = bob_design_create(path, &o, &d, &err);
    if (cst != BOB_OK) return bob_cli_fail(cst, "%s", err.msg);
    bob_opt_result r;
    double t0 = now_seconds();
    bob_status st = bob_opt_run(bob_design_problem(d), &s, &r, &err);
    double wall = now_seconds() - t0;
    bob_design_free(d);
    if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
    printf("# optimization\n");
    printf("model,algorithm,evaluations,failed,wall_s,initial_power_W,optimum_power_W,feasible\n");
    printf("%s,%s,%d,%d,%.3f,%.6f,%.6f,%d\n", path, bob_opt_algo_name(s.algo), r.evals, r.failures,
           wall, r.initial.objective, r.best.objective, r.feasible);
    return 0;
}

/* ---- part 5: the reference path beside the fast one ------------------------------------- */

static int opt_evals;      /* --opt-evals: the optimization's budget (0: its default) */
static int measured_evals; /* evaluations of the last optimization measured */

/* The figure's work, once; *value receives the power it reaches (W). */
static __attribute__((noinline)) int bench_measured(const char *figure, const char *path,
                                                    double *value)
{
    *value = NAN;
    if (strcmp(figure, "steady") == 0) {
        double wall;
        int periods;
        return steady_once(path, 0, bob_default_run_options().dt,
                           bob_default_run_options().steady_tol, &wall, value, &periods) == BOB_OK
                   ? 0
                   : 1;
    }
    if (strcmp(figure, "protocol") == 0) {
        bob_run r;
        if (run_once(path, 0, &bob_backend_natural, bob_default_run_options().dt, &r, NULL) !=
            BOB_OK)
            return 1;
        *value = r.metrics.damper_power;
        bob_run_free(&r);
        return 0;
    }
    if (strcmp(figure, "optimize") == 0) {
        bob_design_options o = bob_default_design_options();
        bob_opt_settings st = bob_default_opt_settings();
        if (opt_evals > 0) st.max_evals = opt_evals;
        bob_design *d;
        bob_error err = {0};
        if (bob_design_create(path, &o, &d, &err) != BOB_OK) {
            fprintf(stderr, "bench: %s\n", err.msg);
            return 1;
        }
        bob_opt_result r;
        bob_status status = bob_opt_run(bob_design_problem(d), &st, &r, &err);
        bob_design_free(d);
        if (status != BOB_OK) return 1;
        *value = r.best.objective;
        measured_evals = r.evals;
        return 0;
    }
    return 2;
}

/* The directory bench runs from (for the bobsim beside it), with a trailing '/'. */
static void own_directory(char *dir, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", dir, size - 1);
    if (n <= 0) n = 0;
    dir[n] = 0;
    char *slash = strrchr(dir, '/');
    if (slash)
        slash[1] = 0;
    else
        dir[0] = 0;
}

static int valgrind_present(void)
{
    return system("valgrind --version >/dev/null 2>&1") == 0;
}

/* Instructions callgrind counts for the command (its "Collected" line), or -1. */
static double callgrind_count(const char *command)
{
    char line[4096];
    snprintf(line, sizeof line,
             "valgrind --tool=callgrind --callgrind-out-file=/dev/null %s 2>&1 >/dev/null",
             command);
    FILE *p = popen(line, "r");
    if (!p) return -1;
    double count = -1;
    while (fgets(line, sizeof line, p)) {
        char *at = strstr(line, "Collected :");
        if (at) {
            count = 0;
            for (char *c = at + 11; *c; c++)
                if (*c >= '0' && *c <= '9') count = count * 10 + (*c - '0');
        }
    }
    return pclose(p) == 0 ? count : -1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *x, int n)
{
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* Median wall time (s) of repeat runs of figure on the path, and the power reached. */
static int wall_of(const char *figure, const char *path, bob_solver_path sp, int repeat,
                   double *wall, double *value)
{
    double *w = malloc(sizeof *w * (size_t)repeat);
    if (!w) return 1;
    bob_natural_set_path(sp);
    for (int k = 0; k < repeat; k++) {
        double t0 = now_seconds();
        if (bench_measured(figure, path, value) != 0) {
            free(w);
            bob_natural_set_path(BOB_PATH_FAST);
            return 1;
        }
        w[k] = now_seconds() - t0;
    }
    bob_natural_set_path(BOB_PATH_FAST);
    *wall = median(w, repeat);
    free(w);
    return 0;
}

/* The startup rows: for a `bobsim info MODEL` process and a `bobsim simulate MODEL
 * --revolutions 1` process (natural solver), the instructions callgrind counts outside main
 * (the dynamic loader's mapping and relocation of the shared libraries, their
 * initializers, and the exit: the whole process less a second count collected only inside
 * main, --toggle-collect=main) and the whole process, with its median wall time over
 * repeat runs. The bobsim beside bench is the "fast" column; with a baseline (another
 * build's bobsim, --startup-baseline) that one is the "reference" column, measured in the
 * same run. Outside-main rows carry no wall time (it cannot be split off a process). */
static const char *startup_baseline;

static int startup_measure(const char *bobsim, const char *args, int repeat, int vg,
                           double *wall, double *whole, double *in_main)
{
    char cmd[8192];
    *wall = *whole = *in_main = -1;
    double *w = malloc(sizeof *w * (size_t)repeat);
    if (!w) return 1;
    snprintf(cmd, sizeof cmd, "'%s' %s >/dev/null 2>&1", bobsim, args);
    for (int k = 0; k < repeat; k++) {
        double t0 = now_seconds();
        if (system(cmd) != 0) {
            free(w);
            fprintf(stderr, "bench: %s failed\n", cmd);
            return 1;
        }
        w[k] = now_seconds() - t0;
    }
    *wall = median(w, repeat);
    free(w);
    if (vg) {
        snprintf(cmd, sizeof cmd, "'%s' %s", bobsim, args);
        *whole = callgrind_count(cmd);
        snprintf(cmd, sizeof cmd, "--collect-atstart=no --toggle-collect=main '%s' %s", bobsim,
                 args);
        *in_main = callgrind_count(cmd);
    }
    return 0;
}

static void startup_print(const char *figure, const char *path, double wr, double wf, double ir,
                          double ifast)
{
    printf("%s,%s,", figure, path);
    if (wr > 0) printf("%.3f", wr * 1e3);
    printf(",");
    if (wf > 0) printf("%.3f", wf * 1e3);
    printf(",");
    if (wr > 0 && wf > 0) printf("%.3f", wr / wf);
    printf(",");
    if (ir > 0) printf("%.0f", ir);
    printf(",");
    if (ifast > 0) printf("%.0f", ifast);
    printf(",");
    if (ir > 0 && ifast > 0) printf("%.3f", ir / ifast);
    printf(",,,,\n");
}

static int startup_rows(const char *dir, const char *path, int repeat, int vg, int header)
{
    if (header) {
        printf("# startup: instructions outside main and whole processes of this build%s; median "
               "wall of %d repeats%s\n",
               startup_baseline ? " (fast) beside the baseline's (reference)" : "", repeat,
               vg ? ", callgrind instructions" : " (valgrind absent: no instruction counts)");
        printf("figure,model,reference_wall_ms,fast_wall_ms,wall_ratio,reference_Ir,fast_Ir,"
               "Ir_ratio,reference_power_W,fast_power_W,reference_evaluations,fast_evaluations\n");
    }
    char self[4200], args[8192];
    snprintf(self, sizeof self, "%sbobsim", dir);
    const char *what[2] = {"info", "simulate on natural"};
    for (int k = 0; k < 2; k++) {
        snprintf(args, sizeof args, k == 0 ? "info '%s'" : "simulate '%s' --revolutions 1", path);
        double wf, whole_f, main_f, wr = -1, whole_r = -1, main_r = -1;
        if (startup_measure(self, args, repeat, vg, &wf, &whole_f, &main_f) != 0) return 1;
        if (startup_baseline &&
            startup_measure(startup_baseline, args, repeat, vg, &wr, &whole_r, &main_r) != 0)
            return 1;
        char figure[96];
        snprintf(figure, sizeof figure, "startup (bobsim %s: outside main)", what[k]);
        startup_print(figure, path, -1, -1,
                      whole_r > 0 && main_r > 0 ? whole_r - main_r : -1,
                      whole_f > 0 && main_f > 0 ? whole_f - main_f : -1);
        snprintf(figure, sizeof figure, "bobsim %s process (whole)", what[k]);
        startup_print(figure, path, wr, wf, whole_r, whole_f);
    }
    return 0;
}

static int bench_paths(const char *path, const char *optimize, int repeat, int callgrind_optimize)
{
    char dir[4096], cmd[8192];
    own_directory(dir, sizeof dir);
    int vg = valgrind_present();
    printf("# paths: the natural solver's reference path (bobsim 0.2) beside its fast path; "
           "median wall of %d repeats%s\n",
           repeat, vg ? ", callgrind instructions" : " (valgrind absent: no instruction counts)");
    printf("figure,model,reference_wall_ms,fast_wall_ms,wall_ratio,reference_Ir,fast_Ir,Ir_ratio,"
           "reference_power_W,fast_power_W,reference_evaluations,fast_evaluations\n");
    const char *figures[3] = {"steady", "protocol", "optimize"};
    for (int f = 0; f < 3; f++) {
        const char *model = f < 2 ? path : optimize;
        if (!model) continue;
        int reps = f < 2 ? repeat : 1;
        double wr, wf, vr, vf, ir = -1, ifast = -1;
        int er = 0, ef = 0;
        int bad = wall_of(figures[f], model, BOB_PATH_REFERENCE, reps, &wr, &vr) != 0;
        er = measured_evals;
        bad = bad || wall_of(figures[f], model, BOB_PATH_FAST, reps, &wf, &vf) != 0;
        ef = measured_evals;
        if (bad) {
            fprintf(stderr, "bench: %s on %s failed\n", figures[f], model);
            return 1;
        }
        if (vg && (f < 2 || callgrind_optimize)) {
            char evals_arg[32] = "";
            if (opt_evals > 0) snprintf(evals_arg, sizeof evals_arg, "--opt-evals %d", opt_evals);
            snprintf(cmd, sizeof cmd,
                     "--collect-atstart=no --toggle-collect=bench_measured '%sbench' --measure %s "
                     "--path reference %s '%s'",
                     dir, figures[f], evals_arg, model);
            ir = callgrind_count(cmd);
            snprintf(cmd, sizeof cmd,
                     "--collect-atstart=no --toggle-collect=bench_measured '%sbench' --measure %s "
                     "--path fast %s '%s'",
                     dir, figures[f], evals_arg, model);
            ifast = callgrind_count(cmd);
        }
        printf("%s,%s,%.3f,%.3f,%.3f,", figures[f], model, wr * 1e3, wf * 1e3, wr / wf);
        if (ir > 0 && ifast > 0)
            printf("%.0f,%.0f,%.3f,", ir, ifast, ir / ifast);
        else
            printf(",,,");
        printf("%.6f,%.6f,", vr, vf);
        if (f == 2)
            printf("%d,%d\n", er, ef);
        else
            printf(",\n");
    }
    return startup_rows(dir, path, repeat, vg, 0);
}

int main(int argc, char **argv)
{
    bob_cli_program = "bench";
    const char *path = "models/single_pivot.yaml";
    const char *optimize = NULL;
    int repeat = 20, accuracy = 1, steady = 0, paths = 0, callgrind_optimize = 0, startup = 0;
    const char *measure = NULL, *measure_path = "fast", *free_path = NULL;
    double dt = bob_default_run_options().dt, ref_dt = 1.25e-4;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: bench [MODEL] [--repeat N] [--dt S] [--ref-dt S] [--no-accuracy] "
                   "[--steady] [--optimize MODEL] [--free FREE_MODEL]\n"
                   "Wall times of whole runs on both backends, as CSV (default MODEL\n"
                   "models/single_pivot.yaml, from the repository root):\n"
                   "  --repeat N     best of N repeats (default 20)\n"
                   "  --dt S         the timing part's step (default 0.005 s)\n"
                   "  --ref-dt S     the accuracy part's converged reference step (0.000125 s)\n"
                   "  --no-accuracy  skip the largest-step-for-1 %% part\n"
                   "  --steady       the periodic steady state's cost against its error, and\n"
                   "                 the modes' cost\n"
                   "  --optimize M   the wall time of a default optimization of model M\n"
                   "  --paths        only the natural solver's reference path beside its fast\n"
                   "                 one: steady evaluation, protocol, startup (and --optimize M)\n"
                   "  --callgrind-optimize  with --paths: count the optimization's instructions\n"
                   "  --startup      only the startup rows (a bobsim info and a natural simulate\n"
                   "                 process: instructions outside main, whole, wall)\n"
                   "  --startup-baseline BOBSIM  the startup rows of another build's bobsim\n"
                   "                 too, as the reference column (--paths, --startup)\n"
                   "  --opt-evals N  the optimization's evaluation budget (default: its own)\n"
                   "  --measure FIG --path reference|fast  one run of FIG (steady, protocol,\n"
                   "                 optimize) on MODEL, for callgrind\n"
                   "  --free F       only the free-running steady state of model F beside\n"
                   "                 MODEL's constrained one (moving legs), their time ratio\n");
            return 0;
        } else if (strcmp(argv[i], "--steady") == 0) {
            steady = 1;
        } else if (strcmp(argv[i], "--paths") == 0) {
            paths = 1;
        } else if (strcmp(argv[i], "--startup") == 0) {
            startup = 1;
        } else if (strcmp(argv[i], "--callgrind-optimize") == 0) {
            callgrind_optimize = 1;
        } else if (strcmp(argv[i], "--measure") == 0 && i + 1 < argc) {
            measure = argv[++i];
        } else if (strcmp(argv[i], "--path") == 0 && i + 1 < argc) {
            measure_path = argv[++i];
        } else if (strcmp(argv[i], "--no-accuracy") == 0) {
            accuracy = 0;
        } else if (argv[i][0] != '-') {
            path = argv[i];
        } else if (strcmp(argv[i], "--repeat") && strcmp(argv[i], "--dt") &&
                   strcmp(argv[i], "--ref-dt") && strcmp(argv[i], "--optimize") &&
                   strcmp(argv[i], "--opt-evals") && strcmp(argv[i], "--startup-baseline") &&
                   strcmp(argv[i], "--free")) {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", argv[i]);
        } else if (i + 1 >= argc) {
            return bob_cli_fail(2, "option %s needs a value (see --help)", argv[i]);
        } else if (strcmp(argv[i], "--repeat") == 0) {
            long n;
            if (bob_cli_integer(argv[++i], 1, 1000, &n))
                return bob_cli_fail(2, "--repeat must be a whole number in [1, 1000] (is '%s')",
                                    argv[i]);
            repeat = (int)n;
        } else if (strcmp(argv[i], "--dt") == 0 || strcmp(argv[i], "--ref-dt") == 0) {
            const char *a = argv[i];
            if (bob_cli_number(argv[++i], BOB_MIN_DT, BOB_MAX_DT, a[2] == 'd' ? &dt : &ref_dt))
                return bob_cli_fail(2, "%s must be a number in [%g, %g] s (is '%s')", a, BOB_MIN_DT,
                                    BOB_MAX_DT, argv[i]);
        } else if (strcmp(argv[i], "--optimize") == 0) {
            optimize = argv[++i];
        } else if (strcmp(argv[i], "--free") == 0) {
            free_path = argv[++i];
        } else if (strcmp(argv[i], "--startup-baseline") == 0) {
            startup_baseline = argv[++i];
            if (access(startup_baseline, X_OK) != 0)
                return bob_cli_fail(2, "--startup-baseline: '%s' is not an executable program",
                                    startup_baseline);
        } else if (strcmp(argv[i], "--opt-evals") == 0) {
            long n;
            if (bob_cli_integer(argv[++i], 1, 100000, &n))
                return bob_cli_fail(
                    2, "--opt-evals must be a whole number in [1, 100000] (is '%s')", argv[i]);
            opt_evals = (int)n;
        } else {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", argv[i]);
        }
    }
    /* a model that cannot be read is an input error before any timing */
    const char *models[2] = {path, optimize};
    for (int k = 0; k < 2; k++) {
        bob_model *m;
        bob_error err = {0};
        bob_load_options lo = bob_default_load_options();
        if (!models[k]) continue;
        bob_status st = bob_model_load(models[k], &lo, &m, &err);
        if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
        bob_model_free(m);
    }
    if (measure) {
        if (strcmp(measure_path, "reference") != 0 && strcmp(measure_path, "fast") != 0)
            return bob_cli_fail(2, "--path must be reference or fast (is '%s')", measure_path);
        bob_natural_set_path(strcmp(measure_path, "reference") == 0 ? BOB_PATH_REFERENCE
                                                                    : BOB_PATH_FAST);
        double value;
        int rc = bench_measured(measure, path, &value);
        if (rc == 2)
            return bob_cli_fail(2, "--measure takes steady, protocol or optimize (is '%s')",
                                measure);
        return rc;
    }
    if (paths) return bench_paths(path, optimize, repeat, callgrind_optimize);
    if (free_path) {
        bob_model *m;
        bob_error err = {0};
        bob_load_options lo = bob_default_load_options();
        bob_status st = bob_model_load(free_path, &lo, &m, &err);
        if (st != BOB_OK) return bob_cli_fail(st, "%s", err.msg);
        int ok = bob_model_free_running(m) && !m->ndrivers;
        bob_model_free(m);
        if (!ok)
            return bob_cli_fail(2,
                                "--free: %s is no free-running model (a chain constraint, "
                                "no driver)",
                                free_path);
        bob_cli_stop_runs_on_signal();
        return bench_free(path, free_path, repeat);
    }
    if (startup) {
        char dir[4096];
        own_directory(dir, sizeof dir);
        return startup_rows(dir, path, repeat, valgrind_present(), 1);
    }
    bob_cli_stop_runs_on_signal();
    const bob_backend_ops *backends[3] = {&bob_backend_natural, &bob_backend_ode,
                                          &bob_backend_mujoco};
    int nb = bob_mujoco_available() ? 3 : 2;
    const char *legs[2] = {"fixed", "moving"};
    printf("# timing\n");
    printf("model,backend,legs,dt_s,steps,best_integration_ms,best_total_ms,steps_per_s,damper_"
           "power_W\n");
    for (int v = 0; v < 2; v++) {
        for (int b = 0; b < nb; b++) {
            bob_run r;
            double best_int, best_total;
            bob_status st =
                best_of(path, v == 0, backends[b], dt, repeat, &r, &best_int, &best_total);
            if (st != BOB_OK) {
                bob_run_free(&r);
                if (b < 2 || bob_cli_signal) return st;
                printf("%s,%s,%s,%.6g,failed,,,,\n", path, backends[b]->name, legs[v], dt);
                continue;
            }
            printf("%s,%s,%s,%.6g,%ld,%.3f,%.3f,%.0f,%.4f\n", path, backends[b]->name, legs[v],
                   r.dt, r.stats.steps, best_int * 1e3, best_total * 1e3, r.stats.steps / best_int,
                   r.metrics.damper_power);
            bob_run_free(&r);
        }
    }
    int steady_st = steady ? bench_steady(path, repeat) : 0;
    if (steady_st) return steady_st;
    if (!accuracy) return optimize ? bench_optimize(optimize) : 0;
    printf("# accuracy: largest step with the damper power within 1 %% of the reference "
           "(natural at %.6g s) at it and every smaller step\n",
           ref_dt);
    printf("model,legs,backend,reference_power_W,needed_dt_s,damper_power_W,power_error,"
           "best_integration_ms,wall_per_simulated_s\n");
    for (int v = 0; v < 2; v++) {
        bob_run ref;
        bob_status ref_st = run_once(path, v == 0, &bob_backend_natural, ref_dt, &ref, NULL);
        if (ref_st != BOB_OK) return ref_st;
        double p_ref = ref.metrics.damper_power, sim = ref.samples[ref.nsamples - 1].t;
        bob_run_free(&ref);
        double wall[3] = {NAN, NAN, NAN};
        for (int b = 0; b < nb; b++) {
            int needed = -1;
            for (int k = NCANDIDATES - 1; k >= 0; k--) {
                bob_run r;
                bob_status st = run_once(path, v == 0, backends[b], candidates[k], &r, NULL);
                if (st != BOB_OK && bob_cli_signal) return st;
                if (st != BOB_OK) break;
                double e = fabs(r.metrics.damper_power / p_ref - 1);
                bob_run_free(&r);
                if (!(e <= 0.01)) break;
                needed = k;
            }
            if (needed < 0) {
                printf("%s,%s,%s,%.6f,none,,,,\n", path, legs[v], backends[b]->name, p_ref);
                continue;
            }
            bob_run r;
            double best_int, best_total;
            bob_status st = best_of(path, v == 0, backends[b], candidates[needed], repeat, &r,
                                    &best_int, &best_total);
            if (st != BOB_OK) {
                bob_run_free(&r);
                return st;
            }
            wall[b] = best_int;
            printf("%s,%s,%s,%.6f,%.6g,%.6f,%.3e,%.3f,%.4e\n", path, legs[v], backends[b]->name,
                   p_ref, r.dt, r.metrics.damper_power, r.metrics.damper_power / p_ref - 1,
                   best_int * 1e3, best_int / sim);
            bob_run_free(&r);
        }
        printf("# %s legs: wall time ode / natural at the steps they need: %.3g", legs[v],
               wall[1] / wall[0]);
        if (nb == 3) printf(", mujoco / natural: %.3g", wall[2] / wall[0]);
        printf("\n");
    }
    return optimize ? bench_optimize(optimize) : 0;
}
