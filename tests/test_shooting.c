/* The periodic steady state (shooting) and the sensitivities, against physics.
 *
 * Physics checked:
 * - the driven oscillator is linear, so its period map is affine and Newton with its
 *   monodromy converges in one step: from rest (the reference path) the accepted state
 *   comes after 2 periods at the tolerance 1e-3 (one period for the Jacobian, one to
 *   confirm), 3 at 1e-6 (the monodromy is that of the continuous system, the period map
 *   the integrator's); from the linearized periodic response (the fast path), which is
 *   then the exact periodic solution of the continuous system to the harmonics sampled,
 *   after 1 and 2; the
 *   residual is below the tolerance, and it is what one more period from the accepted
 *   state gives (its change over the period against its range, recomputed here);
 * - on the single-pivot bike (nonlinear) the quasi-Newton iteration reaches 1e-8 in 4
 *   periods (a wrong Broyden update or Jacobian costs periods);
 * - with the default options the pivot bike's steady state is the long-time limit of an
 *   80-revolution protocol run (converged: its last two revolutions agree to 1e-9) to
 *   2e-4 in power, amplitude and mean, its residual within the default tolerance 1e-3;
 * - beside a free disc (a neutral coordinate: Phi - I singular) the shooting falls back to
 *   plain period steps, which shrink the transient by the Floquet multiplier
 *   exp(-c T / (2 m_eff)) = 0.0952 per period: the residuals at two tolerances fall at
 *   that rate (within 20 %), the state is the oscillator's closed form and the disc stays
 *   at rest;
 * - on every engine the steady state equals the long-time limit of the study's protocol
 *   (the last of 40 revolutions, the transient decayed by 0.0952^40) to 2e-5, and the
 *   oscillator's closed form to the engine's step error (5e-4);
 * - `bobsim sensitivity` on the parameterized oscillator: every column (power, |mean|,
 *   amplitude, phase) equals the two-run central difference to 1e-4; for a linear system
 *   d ln|mean| / d ln T0 = d ln(amplitude) / d ln T0 = 1, d ln(power) / d ln T0 = 2 and
 *   d ln|mean| / d ln k = -1 exactly; the rows are sorted by |d ln(power)|, largest
 *   first; a parameter given with --param is held (no row) and the others' sensitivities
 *   are taken at its value.
 */
#include "mujoco_backend.h"
#include "natural.h"
#include "ode_backend.h"
#include "run.h"
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double MEFF = 4.0 + 0.05 / 0.09, K = 2000, C = 30, R = 0.3, T0 = 3,
                    W = 84 * 2 * M_PI / 60;

static double closed_amplitude(void)
{
    return (T0 / R) / sqrt(pow(K - MEFF * W * W, 2) + pow(C * W, 2));
}

static bob_status steady(const char *path, const bob_backend_ops *be, double tol, bob_run *r)
{
    bob_model *m = test_load(path, -1, NULL, 0);
    bob_run_options o = bob_default_run_options();
    if (be) o.backend = be;
    if (be == &bob_backend_ode) o.dt = 1e-3;
    if (be == &bob_backend_mujoco) o.dt = 5e-4;
    o.steady = 1;
    o.steady_tol = tol;
    bob_error err = {0};
    bob_status st = bob_simulate(m, &o, r, &err);
    if (st != BOB_OK) fprintf(stderr, "%s on %s: %s\n", path, be ? be->name : "natural", err.msg);
    bob_model_free(m);
    return st;
}

/* The residual of the period map at r's accepted state, recomputed: one more period
 * from it, the largest change of a reduced coordinate or rate over its range. */
static double recomputed_residual(const char *path, const bob_run *r)
{
    bob_model *m = test_load(path, -1, NULL, 0);
    bob_run_options o = bob_default_run_options();
    o.initial = &r->initial;
    o.s_eq = r->s_eq;
    o.revolutions = 1;
    o.keep_states = 1;
    bob_run p;
    bob_error err = {0};
    bob_reduced *red = NULL;
    double residual = NAN;
    if (bob_simulate(m, &o, &p, &err) == BOB_OK &&
        bob_reduced_new(m, &r->initial, BOB_LOADS_ALL, &red, &err) == BOB_OK) {
        int f = bob_reduced_dim(red), np = m->npoints;
        double x0[16], x[16], lo[16], hi[16];
        for (int i = 0; i < p.nsamples; i++) {
            const double *pos = p.states + (size_t)i * 4 * np;
            bob_reduced_project(red, pos, pos + 2 * np, x, x + f);
            for (int k = 0; k < 2 * f; k++) {
                if (i == 0) x0[k] = lo[k] = hi[k] = x[k];
                lo[k] = fmin(lo[k], x[k]);
                hi[k] = fmax(hi[k], x[k]);
            }
        }
        residual = 0;
        for (int k = 0; k < 2 * f; k++)
            residual = fmax(residual, fabs(x[k] - x0[k]) / fmax(hi[k] - lo[k], 1e-9));
        bob_reduced_free(red);
        bob_run_free(&p);
    } else {
        CHECK(0, "one period from the steady state: %s", err.msg);
    }
    bob_model_free(m);
    return residual;
}

static void newton_on_a_linear_map(bob_solver_path path)
{
    const double tol[2] = {1e-3, 1e-6};
    /* from rest (the reference path): 2 and 3; from the linearized response (the fast
     * path), which for this linear system is its periodic solution to the harmonics
     * sampled: 1 and 2 */
    const int periods[2][2] = {{1, 2}, {2, 3}};
    for (int k = 0; k < 2; k++) {
        bob_run r;
        bob_natural_set_path(path);
        bob_status st = steady("tests/models/driven_oscillator.yaml", NULL, tol[k], &r);
        bob_natural_set_path(BOB_PATH_FAST);
        if (st != BOB_OK) {
            CHECK(0, "the oscillator's steady state failed");
            continue;
        }
        int want = periods[path == BOB_PATH_REFERENCE][k];
        printf("oscillator, %s path, tolerance %g: %d periods, residual %.3g\n",
               path == BOB_PATH_REFERENCE ? "reference" : "fast", tol[k], r.steady_periods,
               r.steady_residual);
        CHECK(r.steady_periods == want, "tolerance %g: %d periods (Newton on an affine map: %d)",
              tol[k], r.steady_periods, want);
        CHECK(r.steady_residual <= tol[k], "residual %g above %g", r.steady_residual, tol[k]);
        CHECK(r.steady_residual > 0, "residual %g", r.steady_residual);
        double again = recomputed_residual("tests/models/driven_oscillator.yaml", &r);
        printf("  one more period from the accepted state: residual %.6g\n", again);
        CHECK(fabs(again / r.steady_residual - 1) < 0.02, "reported residual %g, recomputed %g",
              r.steady_residual, again);
        bob_run_free(&r);
    }
}

static void bike_periods(void)
{
    bob_run r;
    if (steady("models/single_pivot.yaml", NULL, 1e-8, &r) != BOB_OK) {
        CHECK(0, "the bike's steady state failed");
        return;
    }
    printf("bike, tolerance 1e-8: %d periods, residual %.3g\n", r.steady_periods,
           r.steady_residual);
    CHECK(r.steady_periods == 4, "the bike's steady state to 1e-8 in %d periods (4)",
          r.steady_periods);
    CHECK(r.steady_residual <= 1e-8, "residual %g", r.steady_residual);
    bob_run_free(&r);
}

/* The bike with its shock's damping at its bound (100 N s/m, zeta about 0.02) and fixed
 * legs at 42 N m, 2 ms, on the reference path (whose first period starts from static
 * equilibrium): the transient reaches the bumpers. There are two periodic motions: a
 * small one (1.69 W, inside the stroke), which the fast path's linearized start reaches
 * in 2 periods, and one in both bumpers (11.2 W), which the bike settles to from its
 * equilibrium. From the equilibrium Newton's full steps converged to the small one with
 * a Broyden estimate of the multipliers beyond 1.02 (1.06): the shooting then integrates
 * on from the first period, so its answer must be the settled motion, the last of 70
 * plain revolutions from equilibrium, to 0.2 % in power and 0.05 mm in mean. Before the
 * damped retries, at 5 ms the first Newton step threw the state into a bumper and the
 * period failed at its first step. */
static void bumpers_reached(void)
{
    bob_natural_set_path(BOB_PATH_REFERENCE);
    bob_override ov = {"shock_damping", 100};
    bob_model *m = test_load("models/single_pivot.yaml", 1, &ov, 1);
    if (!m) {
        CHECK(0, "single_pivot.yaml with shock_damping 100 loads");
        bob_natural_set_path(BOB_PATH_FAST);
        return;
    }
    bob_error err = {0};
    CHECK(bob_model_set_operating(m, NAN, 42, NAN, &err) == BOB_OK, "42 N m: %s", err.msg);
    bob_run_options o = bob_default_run_options();
    o.dt = 2e-3;
    o.steady = 1;
    bob_run st, plain;
    bob_status a = bob_simulate(m, &o, &st, &err);
    CHECK(a == BOB_OK, "the steady state with little damping: %s", err.msg);
    o.steady = 0;
    o.revolutions = 70;
    bob_status b = bob_simulate(m, &o, &plain, &err);
    CHECK(b == BOB_OK, "70 revolutions: %s", err.msg);
    if (a == BOB_OK && b == BOB_OK) {
        bob_stroke sk = bob_run_stroke(m, &st);
        printf("little damping, 42 N m: steady %.4f W (%d periods, residual %.2g), mean %.3f "
               "mm; 70th revolution %.4f W, mean %.3f mm; %.2f mm beyond full extension\n",
               st.metrics.damper_power, st.steady_periods, st.steady_residual,
               st.metrics.mean * 1e3, plain.metrics.damper_power, plain.metrics.mean * 1e3,
               sk.above * 1e3);
        CHECK(fabs(st.metrics.damper_power / plain.metrics.damper_power - 1) < 2e-3,
              "steady %.5f W against the settled %.5f W", st.metrics.damper_power,
              plain.metrics.damper_power);
        CHECK(fabs(st.metrics.mean - plain.metrics.mean) < 5e-5, "steady mean %.6f against %.6f m",
              st.metrics.mean, plain.metrics.mean);
        CHECK(sk.above > 0, "the settled motion reaches the top-out bumper (%.3g m beyond)",
              sk.above);
    }
    if (a == BOB_OK) bob_run_free(&st);
    if (b == BOB_OK) bob_run_free(&plain);
    /* where no orbit settles within the periods allowed (5 ms: the integration itself
     * does not repeat to the tolerance), the answer is a clear no, BOB_ERR_DIVERGED
     * (status 4), not a failed first step */
    o.steady = 1;
    o.dt = 5e-3;
    o.steady_max_periods = 10;
    bob_run c;
    err.msg[0] = 0;
    bob_status s5 = bob_simulate(m, &o, &c, &err);
    CHECK(s5 == BOB_ERR_DIVERGED && strstr(err.msg, "no periodic steady state found"),
          "5 ms, 10 periods: status %d, %s", s5, err.msg);
    if (s5 == BOB_OK) bob_run_free(&c);
    bob_model_free(m);
    bob_natural_set_path(BOB_PATH_FAST);
}

/* With the default options (steady state, default tolerance) the pivot bike's answer is
 * the long-time limit of its protocol run (80 revolutions from static equilibrium, whose
 * last two revolutions agree to 1e-9: the transient is gone): the default tolerance, 1e-3
 * of the motion's size, must give the damper power, amplitude and mean to 2e-4 (measured
 * at commit cd404e1: 1e-5 or better on this bike; a tolerance of 1e-1 gives 0.9 %). */
static void default_tolerance_bike(void)
{
    bob_model *m = test_load("models/validation/pivot_bike.yaml", -1, NULL, 0);
    bob_run_options o = bob_default_run_options();
    bob_run st, lg, lg2;
    bob_error err = {0};
    o.steady = 1;
    if (bob_simulate(m, &o, &st, &err) != BOB_OK) {
        CHECK(0, "the pivot bike's steady state: %s", err.msg);
        bob_model_free(m);
        return;
    }
    o.steady = 0;
    o.dt = st.dt;
    o.revolutions = 80;
    bob_status s1 = bob_simulate(m, &o, &lg, &err);
    o.revolutions = 79;
    bob_status s2 = s1 == BOB_OK ? bob_simulate(m, &o, &lg2, &err) : s1;
    CHECK(s1 == BOB_OK && s2 == BOB_OK, "the long protocol runs: %s", err.msg);
    if (s1 == BOB_OK && s2 == BOB_OK) {
        printf("pivot bike, default tolerance: %d periods, residual %.2g; power %.7f W, 80 "
               "revolutions %.7f W (79: %.7f W)\n",
               st.steady_periods, st.steady_residual, st.metrics.damper_power,
               lg.metrics.damper_power, lg2.metrics.damper_power);
        CHECK_NEAR(lg2.metrics.damper_power / lg.metrics.damper_power, 1.0, 1e-9,
                   "the 80-revolution run has converged");
        CHECK(st.steady_residual <= 1e-3, "residual %g", st.steady_residual);
        CHECK_NEAR(st.metrics.damper_power / lg.metrics.damper_power, 1.0, 2e-4,
                   "default steady state's power / the long-time limit");
        CHECK_NEAR(st.metrics.amplitude / lg.metrics.amplitude, 1.0, 2e-4,
                   "default steady state's amplitude / the long-time limit");
        CHECK_NEAR(st.metrics.mean / lg.metrics.mean, 1.0, 2e-4,
                   "default steady state's mean / the long-time limit");
    }
    if (s1 == BOB_OK) bob_run_free(&lg);
    if (s2 == BOB_OK && s1 == BOB_OK) bob_run_free(&lg2);
    bob_run_free(&st);
    bob_model_free(m);
}

static void singular_fallback(void)
{
    const double tol[2] = {1e-3, 1e-6};
    double res[2] = {0, 0};
    int periods[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        bob_run r;
        if (steady("tests/models/oscillator_free_disc.yaml", NULL, tol[k], &r) != BOB_OK) {
            CHECK(0, "the steady state beside a free disc failed (tolerance %g)", tol[k]);
            return;
        }
        periods[k] = r.steady_periods;
        res[k] = r.steady_residual;
        CHECK(res[k] <= tol[k], "residual %g above %g", res[k], tol[k]);
        if (k == 1) {
            CHECK_NEAR(r.metrics.amplitude / closed_amplitude(), 1.0, 1e-4,
                       "amplitude beside the disc / closed form");
            double vmax = 0; /* the disc's points: at rest throughout */
            for (int i = 0; i < r.initial.npoints * 2; i++)
                if (i / 2 == 5 || i / 2 == 6) vmax = fmax(vmax, fabs(r.initial.vel[i]));
            CHECK(vmax < 1e-9, "the disc moves: %g m/s", vmax);
        }
        bob_run_free(&r);
    }
    double mu = exp(-C * (2 * M_PI / W) / (2 * MEFF));
    double rate =
        periods[1] > periods[0] ? pow(res[1] / res[0], 1.0 / (periods[1] - periods[0])) : NAN;
    printf("free disc: %d periods (residual %.3g), %d periods (%.3g): %.4f per period, Floquet "
           "multiplier %.4f\n",
           periods[0], res[0], periods[1], res[1], rate, mu);
    CHECK(periods[0] > 2, "the plain period steps converged in %d periods", periods[0]);
    /* each plain period step contracts the error by the Floquet multiplier mu, so the
     * tolerance is reached some log(tol) / log(mu) periods after the first (3 here); a
     * fallback step taken the wrong way only converges through the second attempt (the
     * periods integrated on from the first), some 25 periods later */
    int bound = 1 + (int)ceil(log(tol[0]) / log(mu)) + 2;
    CHECK(periods[0] <= bound,
          "the plain period steps needed %d periods, the multiplier %.4f "
          "allows %d",
          periods[0], mu, bound);
    CHECK(fabs(rate / mu - 1) < 0.2, "residual falls %.4f per period, the multiplier is %.4f", rate,
          mu);
}

static void every_engine(void)
{
    const bob_backend_ops *be[] = {&bob_backend_natural, &bob_backend_rmatrix, &bob_backend_ali3p,
                                   &bob_backend_ode, &bob_backend_mujoco};
    for (size_t k = 0; k < sizeof be / sizeof be[0]; k++) {
        if (be[k] == &bob_backend_mujoco && !bob_mujoco_available()) {
            printf("MuJoCo not in this build: its steady state not checked\n");
            continue;
        }
        bob_run st, lg;
        if (steady("tests/models/driven_oscillator.yaml", be[k], 1e-6, &st) != BOB_OK) {
            CHECK(0, "steady state on %s failed", be[k]->name);
            continue;
        }
        bob_model *m = test_load("tests/models/driven_oscillator.yaml", -1, NULL, 0);
        bob_run_options o = bob_default_run_options();
        o.backend = be[k];
        o.dt = st.dt;
        o.revolutions = 40;
        bob_error err = {0};
        if (bob_simulate(m, &o, &lg, &err) != BOB_OK) {
            CHECK(0, "40 revolutions on %s: %s", be[k]->name, err.msg);
            bob_run_free(&st);
            bob_model_free(m);
            continue;
        }
        printf("%-8s steady %.7f W, %.7f mm (%d periods, residual %.2g); 40 revolutions %.7f W, "
               "%.7f mm\n",
               be[k]->name, st.metrics.damper_power, st.metrics.amplitude * 1e3, st.steady_periods,
               st.steady_residual, lg.metrics.damper_power, lg.metrics.amplitude * 1e3);
        CHECK_NEAR(st.metrics.damper_power / lg.metrics.damper_power, 1.0, 2e-5, be[k]->name);
        CHECK_NEAR(st.metrics.amplitude / lg.metrics.amplitude, 1.0, 2e-5, be[k]->name);
        CHECK_NEAR(st.metrics.mean / lg.metrics.mean, 1.0, 2e-5, be[k]->name);
        CHECK_NEAR(st.metrics.amplitude / closed_amplitude(), 1.0, 5e-4, be[k]->name);
        CHECK(st.steady_residual <= 1e-6, "%s: residual %g", be[k]->name, st.steady_residual);
        bob_run_free(&st);
        bob_run_free(&lg);
        bob_model_free(m);
    }
}

typedef struct sens {
    char name[32];
    double value, power, mean, amplitude, phase;
} sens;

/* Runs `bobsim sensitivity` on the parameterized oscillator with extra options; its rows. */
static int sensitivity_rows(const char *bobsim, const char *extra, sens *row, int max)
{
    char dir[] = "/tmp/bobsim_sensXXXXXX", cmd[2048], line[512];
    if (!mkdtemp(dir)) return -1;
    snprintf(cmd, sizeof cmd,
             "'%s' sensitivity tests/models/oscillator_params.yaml %s --csv %s/s.csv >/dev/null "
             "&& cat %s/s.csv; rm -rf %s",
             bobsim, extra, dir, dir, dir);
    FILE *f = popen(cmd, "r");
    int n = 0;
    if (!f) return -1;
    if (fgets(line, sizeof line, f))
        CHECK(strcmp(line, "parameter,value,dlnpower_dlnp,dlnabsmean_dlnp,dlnamplitude_dlnp,"
                           "dphase_deg_dlnp\n") == 0,
              "sensitivity CSV header: %s", line);
    while (n < max && fgets(line, sizeof line, f)) {
        sens *s = &row[n];
        char *comma = strchr(line, ',');
        if (!comma || comma - line >= (long)sizeof s->name) break;
        memcpy(s->name, line, (size_t)(comma - line));
        s->name[comma - line] = 0;
        if (sscanf(comma + 1, "%lf,%lf,%lf,%lf,%lf", &s->value, &s->power, &s->mean, &s->amplitude,
                   &s->phase) != 5)
            break;
        n++;
    }
    CHECK(pclose(f) == 0, "bobsim sensitivity %s failed", extra);
    return n;
}

/* The steady state's metrics with the overrides ov. */
static bob_metrics metrics_at(const bob_override *ov, int nov)
{
    bob_model *m = test_load("tests/models/oscillator_params.yaml", -1, ov, nov);
    bob_run_options o = bob_default_run_options();
    o.steady = 1;
    bob_run r;
    bob_error err = {0};
    bob_metrics out;
    memset(&out, 0, sizeof out);
    if (bob_simulate(m, &o, &r, &err) == BOB_OK) {
        out = r.metrics;
        bob_run_free(&r);
    } else {
        CHECK(0, "steady state: %s", err.msg);
    }
    bob_model_free(m);
    return out;
}

/* Checks a row against the two-run central difference, the other overrides held. */
static void two_run(const sens *s, const bob_override *held, int nheld)
{
    const double h = 0.01, dl = log1p(h) - log1p(-h);
    bob_override ov[4];
    for (int k = 0; k < nheld; k++)
        ov[k] = held[k];
    ov[nheld] = (bob_override){s->name, s->value * (1 + h)};
    bob_metrics up = metrics_at(ov, nheld + 1);
    ov[nheld].value = s->value * (1 - h);
    bob_metrics down = metrics_at(ov, nheld + 1);
    double power = (log(up.damper_power) - log(down.damper_power)) / dl;
    double mean = (log(fabs(up.mean)) - log(fabs(down.mean))) / dl;
    double amplitude = (log(up.amplitude) - log(down.amplitude)) / dl;
    double dphi = up.phase_lag_deg - down.phase_lag_deg;
    dphi -= 360 * round(dphi / 360);
    printf("%-3s power %9.5f (two runs %9.5f) mean %9.5f (%9.5f) amplitude %9.5f (%9.5f) phase "
           "%9.4f (%9.4f)\n",
           s->name, s->power, power, s->mean, mean, s->amplitude, amplitude, s->phase, dphi / dl);
    CHECK_NEAR(s->power, power, 1e-4, "d ln(power) against two runs");
    CHECK_NEAR(s->mean, mean, 1e-4, "d ln|mean| against two runs");
    CHECK_NEAR(s->amplitude, amplitude, 1e-4, "d ln(amplitude) against two runs");
    CHECK_NEAR(s->phase, dphi / dl, 1e-3, "d phase against two runs");
}

static void sensitivities(const char *bobsim)
{
    sens row[8];
    int n = sensitivity_rows(bobsim, "", row, 8);
    CHECK(n == 4, "%d sensitivity rows (m, k, c, T0)", n);
    const char *names[4] = {"m", "k", "c", "T0"};
    const double values[4] = {4.0, 1500, 30, 3};
    for (int k = 0; k < n; k++) {
        if (k > 0)
            CHECK(fabs(row[k].power) <= fabs(row[k - 1].power), "row %d (%s) out of order", k,
                  row[k].name);
        int found = -1;
        for (int q = 0; q < 4; q++)
            if (strcmp(row[k].name, names[q]) == 0) found = q;
        CHECK(found >= 0, "unknown parameter %s", row[k].name);
        if (found < 0) continue;
        CHECK_NEAR(row[k].value, values[found], 1e-9, "the parameter's value");
        two_run(&row[k], NULL, 0);
        if (strcmp(row[k].name, "T0") == 0) { /* linear in the forcing */
            CHECK_NEAR(row[k].mean, 1.0, 1e-4, "d ln|mean| / d ln T0");
            CHECK_NEAR(row[k].amplitude, 1.0, 1e-4, "d ln(amplitude) / d ln T0");
            CHECK_NEAR(row[k].power, 2.0, 1e-4, "d ln(power) / d ln T0");
            CHECK_NEAR(row[k].phase, 0.0, 1e-3, "d phase / d ln T0");
        }
        if (strcmp(row[k].name, "k") == 0) /* mean = -T0 / (R k) */
            CHECK_NEAR(row[k].mean, -1.0, 1e-4, "d ln|mean| / d ln k");
    }
    /* k held at 2000: no row for it, the others at k = 2000 */
    bob_override held = {"k", 2000};
    n = sensitivity_rows(bobsim, "--param k=2000", row, 8);
    CHECK(n == 3, "%d rows with k held", n);
    for (int k = 0; k < n; k++) {
        CHECK(strcmp(row[k].name, "k") != 0, "k is held but has a row");
        if (strcmp(row[k].name, "c") == 0) two_run(&row[k], &held, 1);
    }
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_shooting PATH_TO_BOBSIM\n");
        return 2;
    }
    newton_on_a_linear_map(BOB_PATH_REFERENCE);
    newton_on_a_linear_map(BOB_PATH_FAST);
    bike_periods();
    bumpers_reached();
    default_tolerance_bike();
    singular_fallback();
    every_engine();
    sensitivities(argv[1]);
    return test_finish("test_shooting");
}
