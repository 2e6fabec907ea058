/* bobsim validate: every reference case with a known answer: pass, known deviation, or fail.
 *
 * A case runs a model from models/ and compares one measured quantity with its expected
 * value, labelled by what it is:
 *   analytic     a closed-form result;
 *   published    the study's own fixed-leg row for the single-pivot bike (González,
 *                Cuadrado, González, Dopico, MUSME 2008), measured as the study did (4
 *                revolutions from equilibrium, the last one measured) at a converged step;
 *   solver       the converged natural-coordinate solver, for the ODE backend;
 *   regression   this version's own earlier output (bobsim 0.3), so that a change to the
 *                code or a model never moves a result silently; never validation;
 *   statement    one of the study's conclusions (its section on leg motion, cadence, grade
 *                and torque), measured on the reference bike's periodic steady state with
 *                moving legs: the statement holds (pass) or is a documented deviation.
 * A case within its tolerance passes. A case outside it whose deviation is documented
 * (the reason, and the value bobsim is known to give) reads "known deviation" while the
 * value stays where the documentation says; anything else fails.
 */
#include "backend.h"
#include "benchmark.h"
#include "cli.h"
#include "model_file.h"
#include "run.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef enum quantity {
    Q_MEAN,
    Q_AMPLITUDE,
    Q_PHASE,
    Q_PHASE_CRANK,
    Q_POWER,
    Q_SPEED,
    Q_BENCH, /* a benchmark's first reference value, at its reference time */
    /* the study's conclusions, on the periodic steady state (moving legs unless said) */
    Q_LEG_POWER,     /* moving-leg power / fixed-leg power (-) */
    Q_LEG_MEAN,      /* moving-leg mean - fixed-leg mean (mm; < 0: more compression) */
    Q_LEG_AMPLITUDE, /* moving-leg amplitude / fixed-leg amplitude (-) */
    Q_CADENCE_PEAK,  /* the cadence of the largest power over 58-110 rpm, 2 rpm steps */
    Q_GRADE_CHANGE,  /* power at 12 % / power at 0 % - 1 (-) */
    Q_TORQUE_GROWTH  /* power at 84 N m / power at 34 N m (-) */
} quantity;

static const char *quantity_name[] = {
    "mean (mm)",         "amplitude (mm)",     "phase (forcing deg)", "phase (crank deg)",
    "damper power (W)",  "speed (m/s)",        "reference (m, rad)",  "moving/fixed power",
    "moving-fixed mean", "moving/fixed ampl.", "peak cadence (rpm)",  "grade 0-12 % change",
    "P(84)/P(34 N m)"};

typedef enum kind { K_ANALYTIC, K_PUBLISHED, K_SOLVER, K_REGRESSION, K_STATEMENT } kind;
static const char *kind_name[] = {"analytic", "published", "solver", "regression", "statement"};

/* How a case's observed value meets its expected one. */
typedef enum test { T_NEAR, T_BELOW, T_ABOVE, T_AT_MOST } test;

typedef struct vcase {
    const char *name;
    const char *model;
    int hold; /* -1 as the file, 0 moving, 1 fixed legs */
    const char *backend;
    double dt;  /* s */
    int steady; /* 1: the periodic steady state */
    quantity q;
    double expected; /* in the quantity's unit */
    double tol;      /* absolute, same unit (T_NEAR; the others ignore it) */
    kind k;
    const char *source;
    /* a documented deviation: the value bobsim gives instead, within dtol, and why */
    double documented, dtol;
    const char *reason;
    test t; /* T_NEAR (the default): within tol; T_BELOW / T_ABOVE: below / above expected;
               T_AT_MOST: not above it */
} vcase;

#define SP "models/single_pivot.yaml"
#define FB "models/four_bar.yaml"
#define STUDY "the study's fixed-leg row, within 10 %"
#define REG "bobsim 0.3"
#define NODEV 0, 0, NULL, T_NEAR

static const vcase cases[] = {
    {"driven damper power", "models/validation/driven_damper.yaml", -1, "natural", 1e-3, 0, Q_POWER,
     0.197392088, 2e-5, K_ANALYTIC, "c w^2 A^2 / 2", NODEV},
    {"driven damper amplitude", "models/validation/driven_damper.yaml", -1, "natural", 1e-3, 0,
     Q_AMPLITUDE, 10.0, 1e-3, K_ANALYTIC, "the crank radius", NODEV},
    {"single pivot, moving legs: speed", SP, 0, "natural", 5e-3, 0, Q_SPEED, 7.87911, 0.001,
     K_ANALYTIC, "84 rpm x 38/14 x 0.33 m", NODEV},
    {"single pivot, fixed legs: mean", SP, 1, "natural", 2e-3, 0, Q_MEAN, -6.61, 0.661, K_PUBLISHED,
     STUDY, NODEV},
    {"single pivot, fixed legs: amplitude", SP, 1, "natural", 2e-3, 0, Q_AMPLITUDE, 7.61, 0.761,
     K_PUBLISHED, STUDY, NODEV},
    {"single pivot, fixed legs: damper power", SP, 1, "natural", 2e-3, 0, Q_POWER, 10.3, 1.03,
     K_PUBLISHED, STUDY, 9.2068, 0.005,
     "-10.6 %: the fit's compromise with the phase lag and the leverage window at sag "
     "(docs/fidelity.md)",
     T_NEAR},
    {"single pivot, fixed legs: phase lag", SP, 1, "natural", 2e-3, 0, Q_PHASE_CRANK, 91.0, 9.1,
     K_PUBLISHED, STUDY, 69.76, 0.05,
     "-23 %: every bike near the other three numbers lags 60-72 crank deg (docs/fidelity.md)",
     T_NEAR},
    {"single pivot, fixed legs, ODE 1 ms: power", SP, 1, "ode", 1e-3, 0, Q_POWER, 9.2116, 0.006,
     K_SOLVER, "natural, 0.125 ms", NODEV},
    {"single pivot, moving legs, ODE 1 ms: power", SP, 0, "ode", 1e-3, 0, Q_POWER, 7.1093, 0.006,
     K_SOLVER, "natural, 0.125 ms", NODEV},
    {"single pivot, moving legs, ODE 1 ms: phase", SP, 0, "ode", 1e-3, 0, Q_PHASE, 120.54, 0.05,
     K_SOLVER, "natural, 0.125 ms", NODEV},
    {"single pivot, moving legs: damper power", SP, 0, "natural", 5e-3, 0, Q_POWER, 7.0860, 0.001,
     K_REGRESSION, REG, NODEV},
    {"single pivot, moving legs: amplitude", SP, 0, "natural", 5e-3, 0, Q_AMPLITUDE, 7.014, 0.001,
     K_REGRESSION, REG, NODEV},
    {"single pivot, moving legs: phase lag", SP, 0, "natural", 5e-3, 0, Q_PHASE, 120.62, 0.01,
     K_REGRESSION, REG, NODEV},
    {"single pivot, moving legs: mean", SP, 0, "natural", 5e-3, 0, Q_MEAN, -6.108, 0.001,
     K_REGRESSION, REG, NODEV},
    {"single pivot, moving legs, steady: power", SP, 0, "natural", 5e-3, 1, Q_POWER, 7.0663, 0.002,
     K_REGRESSION, REG, NODEV},
    {"study: moving legs dissipate less", SP, 0, "natural", 5e-3, 1, Q_LEG_POWER, 1, 0, K_STATEMENT,
     "moving/fixed power below 1", 0, 0, NULL, T_BELOW},
    {"study: ... with a higher compression", SP, 0, "natural", 5e-3, 1, Q_LEG_MEAN, 0, 0,
     K_STATEMENT, "moving - fixed mean below 0 mm", 0, 0, NULL, T_BELOW},
    {"study: ... and a smaller amplitude", SP, 0, "natural", 5e-3, 1, Q_LEG_AMPLITUDE, 1, 0,
     K_STATEMENT, "moving/fixed amplitude below 1", 0, 0, NULL, T_BELOW},
    {"study: power falls with cadence, 58-110 rpm", SP, 0, "natural", 5e-3, 1, Q_CADENCE_PEAK, 58,
     0, K_STATEMENT, "the largest power at 58 rpm", 66, 0.5,
     "a maximum at 66 rpm: the mode (2.25 Hz) meets the 2-theta forcing at 67 rpm; the row's "
     "amplitude over mean needs it above 2.05 Hz, the fall from 58 rpm below 1.9 Hz "
     "(docs/fidelity.md)",
     T_AT_MOST},
    {"study: the grade effect is minimal, 0-12 %", SP, 0, "natural", 5e-3, 1, Q_GRADE_CHANGE, 0,
     0.1, K_STATEMENT, "a change within 10 %", NODEV},
    {"study: power increases heavily with torque", SP, 0, "natural", 5e-3, 1, Q_TORQUE_GROWTH,
     84.0 / 34.0, 0, K_STATEMENT, "faster than the torque, 34 to 84 N m", 0, 0, NULL, T_ABOVE},
    {"four-bar (Table 7), moving legs, steady: power", FB, 0, "natural", 5e-3, 1, Q_POWER, 0.7463,
     0.0002, K_REGRESSION, REG, NODEV},
    {"four-bar (Table 7), fixed legs, steady: power", FB, 1, "natural", 5e-3, 1, Q_POWER, 0.2372,
     0.0002, K_REGRESSION, REG, NODEV},
    {"A01 pendulum: P1.x at 10 s, 1 ms", "models/benchmarks/A01_simple_pendulum.yaml", -1,
     "natural", 1e-3, 0, Q_BENCH, 0.2750874625761169, 1e-4, K_ANALYTIC,
     "closed form (docs/benchmarks.md)", NODEV},
    {"A02 N-four-bar N=2: B0.x at 10 s, 0.1 ms", "models/benchmarks/A02_nfourbar_N2.yaml", -1,
     "natural", 1e-4, 0, Q_BENCH, 0.3284581115408154, 1e-6, K_ANALYTIC,
     "closed form (docs/benchmarks.md)", NODEV},
    {"A03 Andrews: beta at 0.03 s, 0.01 ms", "models/benchmarks/A03_andrews.yaml", -1, "natural",
     1e-5, 0, Q_BENCH, 15.81077119629904, 1e-4, K_PUBLISHED, "Test Set for IVP Solvers", NODEV},
    {"slider-crank: piston B.x at 0.3 s, 1 ms", "models/slider_crank.yaml", -1, "natural", 1e-3, 0,
     Q_BENCH, 0.24507858322199882, 1e-9, K_ANALYTIC, "closed form (models/slider_crank.yaml)",
     NODEV},
    {"slider-crank, ODE: piston B.x at 0.3 s, 1 ms", "models/slider_crank.yaml", -1, "ode", 1e-3, 0,
     Q_BENCH, 0.24507858322199882, 1e-4, K_ANALYTIC, "closed form (models/slider_crank.yaml)",
     NODEV},
    {"four-bar optimum, moving legs, steady: power", "models/four_bar_optimum.yaml", 0, "natural",
     5e-3, 1, Q_POWER, 0.0474, 0.0002, K_REGRESSION, REG " (bobsim optimize's result)", NODEV},
};

static double pick(const bob_run *r, quantity q)
{
    switch (q) {
    case Q_MEAN:
        return r->metrics.mean * 1e3;
    case Q_AMPLITUDE:
        return r->metrics.amplitude * 1e3;
    case Q_PHASE:
        return r->metrics.phase_lag_deg;
    case Q_PHASE_CRANK:
        return r->metrics.phase_lag_crank_deg;
    case Q_POWER:
        return r->metrics.damper_power;
    case Q_SPEED:
        return r->speed;
    default: /* Q_BENCH and the statements: measured elsewhere */
        break;
    }
    return NAN;
}

/* The shock's stroke over the runs of the case being run: how many left it, and the
 * farthest beyond each end (m). */
static struct {
    int outside;
    double above, below;
} case_stroke;

static void note_stroke(const bob_model *m, const bob_run *r)
{
    bob_stroke sk = bob_run_stroke(m, r);
    if (!sk.known || (sk.above <= 0 && sk.below <= 0)) return;
    case_stroke.outside++;
    case_stroke.above = fmax(case_stroke.above, sk.above);
    case_stroke.below = fmax(case_stroke.below, sk.below);
}

/* The periodic steady state of the model at path with the legs held (1) or moving (0) and
 * the operating conditions (NAN: the file's), on the natural solver at dt. */
static int steady(const char *path, int hold, double dt, double cadence, double torque,
                  double grade, bob_metrics *out, bob_error *err)
{
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = hold;
    bob_model *m;
    bob_status st = bob_model_load(path, &lo, &m, err);
    if (st != BOB_OK) return st;
    st = bob_model_set_operating(m, cadence, torque, grade, err);
    bob_run_options o = bob_default_run_options();
    o.dt = dt;
    o.steady = 1;
    bob_run r;
    if (st == BOB_OK) {
        st = bob_simulate(m, &o, &r, err);
        if (st == BOB_OK) {
            *out = r.metrics;
            note_stroke(m, &r);
        }
        bob_run_free(&r);
    }
    bob_model_free(m);
    return st;
}

/* A statement of the study's (section 7 of its conclusions) measured on c's model. */
static int statement(const vcase *c, double *observed, bob_error *err)
{
    bob_metrics a, b;
    int st;
    switch (c->q) {
    case Q_LEG_POWER:
    case Q_LEG_MEAN:
    case Q_LEG_AMPLITUDE:
        if ((st = steady(c->model, 0, c->dt, NAN, NAN, NAN, &a, err)) ||
            (st = steady(c->model, 1, c->dt, NAN, NAN, NAN, &b, err)))
            return st;
        *observed = c->q == Q_LEG_POWER  ? a.damper_power / b.damper_power
                    : c->q == Q_LEG_MEAN ? (a.mean - b.mean) * 1e3
                                         : a.amplitude / b.amplitude;
        return 0;
    case Q_CADENCE_PEAK: {
        double best = -1;
        for (int rpm = 58; rpm <= 110; rpm += 2) {
            if ((st = steady(c->model, c->hold, c->dt, rpm, NAN, NAN, &a, err))) return st;
            if (a.damper_power > best) {
                best = a.damper_power;
                *observed = rpm;
            }
        }
        return 0;
    }
    case Q_GRADE_CHANGE:
        if ((st = steady(c->model, c->hold, c->dt, NAN, NAN, 12, &a, err)) ||
            (st = steady(c->model, c->hold, c->dt, NAN, NAN, 0, &b, err)))
            return st;
        *observed = a.damper_power / b.damper_power - 1;
        return 0;
    case Q_TORQUE_GROWTH:
        if ((st = steady(c->model, c->hold, c->dt, NAN, 84, NAN, &a, err)) ||
            (st = steady(c->model, c->hold, c->dt, NAN, 34, NAN, &b, err)))
            return st;
        *observed = a.damper_power / b.damper_power;
        return 0;
    default:
        return BOB_ERR_INTERNAL;
    }
}

/* Runs case c; returns 0 with *observed set, or the failure status. */
static int run_case(const vcase *c, double *observed, bob_error *err)
{
    if (c->k == K_STATEMENT) return statement(c, observed, err);
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = c->hold;
    bob_model *m;
    bob_status st = bob_model_load(c->model, &lo, &m, err);
    if (st != BOB_OK) return st;
    bob_run_options o = bob_default_run_options();
    o.dt = c->dt;
    o.steady = c->steady;
    o.backend = bob_backend_find(c->backend);
    if (!o.backend) {
        bob_model_free(m);
        snprintf(err->msg, sizeof err->msg, "backend '%s' is not built in", c->backend);
        return BOB_ERR_INPUT;
    }
    if (c->q == Q_BENCH) {
        bob_bench_result b;
        st = bob_benchmark_run(m, o.backend, c->dt, &b, err);
        if (st == BOB_OK) *observed = b.value[0];
        bob_model_free(m);
        return st;
    }
    bob_run r;
    st = bob_simulate(m, &o, &r, err);
    if (st == BOB_OK) {
        *observed = pick(&r, c->q);
        note_stroke(m, &r);
    }
    bob_run_free(&r);
    bob_model_free(m);
    return st;
}

/* Changes into the directory that holds models/ (the working directory, the source tree
 * of the build, or the installation: bob_cli_data_dir). 0, or -1 if none is found. */
static int find_models(void)
{
    char dir[4400];
    if (bob_cli_data_dir("models/single_pivot.yaml", dir, sizeof dir) != 0) return -1;
    return chdir(dir) == 0 ? 0 : -1;
}

int bob_cmd_validate(int argc, char **argv)
{
    const char *models_dir = NULL;
    const char *names[32];
    int nnames = 0;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: bobsim validate [NAME...] [--models DIR]\n"
                   "Runs every reference case with a known answer (analytic results, the\n"
                   "study's calibration row, this version's regression values) and prints\n"
                   "pass, known deviation or fail for each, with the kind of each expected value.\n"
                   "  NAME          run only the cases whose name contains NAME (repeatable)\n"
                   "  --models DIR  the directory that holds models/ (default: the working\n"
                   "                directory, the source tree of the build it belongs to, or\n"
                   "                the installation)\n"
                   "Exit status 0 when no case fails, 1 when one does (README's table), 2 on a\n"
                   "bad argument or no models/ directory.\n");
            return 0;
        }
        if (strcmp(argv[i], "--models") == 0) {
            if (i + 1 >= argc) return bob_cli_fail(2, "validate: --models needs a directory");
            models_dir = argv[++i];
        } else if (argv[i][0] == '-') {
            return bob_cli_fail(2, "validate: unknown option '%s' (see --help)", argv[i]);
        } else if (nnames < (int)(sizeof names / sizeof names[0])) {
            names[nnames++] = argv[i];
        } else {
            return bob_cli_fail(2, "validate: at most %d names",
                                (int)(sizeof names / sizeof names[0]));
        }
    }
    if (models_dir) {
        char probe[4200];
        snprintf(probe, sizeof probe, "%s/models", models_dir);
        if (access(probe, R_OK | X_OK) != 0 || chdir(models_dir) != 0)
            return bob_cli_fail(2, "validate: --models %s: no models/ directory there", models_dir);
    } else if (find_models() != 0) {
        fprintf(stderr, "bobsim: validate: cannot find the models/ directory (run it from the "
                        "repository, use an installed bobsim, or give --models DIR)\n");
        return 2;
    }
    int selected[sizeof cases / sizeof cases[0]], nsel = 0;
    for (int i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
        int take = nnames == 0;
        for (int k = 0; k < nnames && !take; k++)
            take = strstr(cases[i].name, names[k]) != NULL;
        if (take) selected[nsel++] = i;
    }
    if (nsel == 0) return bob_cli_fail(2, "validate: no case's name contains the names given");
    int passed = 0, known = 0, failed = 0;
    printf("%-46s %-19s %10s %10s %9s  %-15s %-10s %s\n", "case", "quantity", "observed",
           "expected", "tolerance", "result", "kind", "source");
    for (int i = 0; i < nsel; i++) {
        const vcase *c = &cases[selected[i]];
        double observed = NAN;
        bob_error err = {0};
        memset(&case_stroke, 0, sizeof case_stroke);
        int st = run_case(c, &observed, &err);
        int met = c->t == T_BELOW     ? observed < c->expected
                  : c->t == T_ABOVE   ? observed > c->expected
                  : c->t == T_AT_MOST ? observed <= c->expected
                                      : fabs(observed - c->expected) <= c->tol;
        int ok = st == BOB_OK && met;
        int dev = !ok && st == BOB_OK && c->reason && fabs(observed - c->documented) <= c->dtol;
        ok ? passed++ : dev ? known++ : failed++;
        char tol[16];
        if (c->t == T_NEAR)
            snprintf(tol, sizeof tol, "%9.3g", c->tol);
        else
            snprintf(tol, sizeof tol, "%9s",
                     c->t == T_BELOW   ? "below"
                     : c->t == T_ABOVE ? "above"
                                       : "at most");
        printf("%-46s %-19s %10.6g %10.6g %s  %-15s %-10s %s\n", c->name, quantity_name[c->q],
               observed, c->expected, tol,
               ok    ? "pass"
               : dev ? "known deviation"
                     : "FAIL",
               kind_name[c->k], c->source);
        if (dev) printf("    known deviation: %s\n", c->reason);
        if (st != BOB_OK) printf("    error: %s\n", err.msg);
        if (case_stroke.outside) {
            printf("    stroke: %d run(s) of this case left the shock's stroke, up to %.2f mm "
                   "beyond full extension and %.2f mm beyond full compression (the bumpers "
                   "held it)\n",
                   case_stroke.outside, case_stroke.above * 1e3, case_stroke.below * 1e3);
            fprintf(stderr,
                    "bobsim: warning: validate %s: %d run(s) left the shock's stroke, up to "
                    "%.2f mm beyond full extension, %.2f mm beyond full compression\n",
                    c->name, case_stroke.outside, case_stroke.above * 1e3, case_stroke.below * 1e3);
        }
    }
    printf("%d passed, %d failed (%d known deviations, documented)\n", passed, failed, known);
    return failed ? 1 : 0;
}
