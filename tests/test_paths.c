/* The natural solver's fast path (BOB_PATH_FAST: the compiled fixed-pivot-order LU of
 * Phi_d, the Taylor + R predictor of the dependent coordinates, the contraction-rate
 * stopping test of the integrator Newton) against its reference path (BOB_PATH_REFERENCE:
 * klu_refactor / klu_solve, the previous predictor and stopping test), on every reference
 * model: the bikes and mechanisms of models/, the validation models, the IFToMM
 * benchmark problems (also by their digits against the published solutions) and the
 * test mechanisms.
 *
 * Both paths solve the same discrete equations (the trapezoidal rule on the reduced
 * dynamics, the position problem to 1e-12) and differ only in how far each Newton
 * iteration is driven below its tolerance and in the rounding of the factorization, so
 * their difference must be far below the step's own error, measured here as the
 * reference path's change when the step halves (e_h):
 *   - the last state's point positions and velocities within 1e-3 e_h (with floors of
 *     1e-11 m and 1e-9 m/s for the fully driven mechanisms, whose motion is kinematic);
 *   - the damper power over the last revolution within 1e-3 of its e_h (floor 1e-9
 *     relative);
 *   - the periodic steady state, which the fast path starts from the linearized response
 *     and reaches in fewer periods, against the reference path's converged orbit: the
 *     shock's length and rate over the period within the shooting's tolerance of their
 *     range, the damper power within 0.1 e_h and 1e-3, no more periods;
 *   - the assembled and static configurations within 1e-13 (compare_assembly);
 *   - the smallest wheel load and the last gear reaction (the multipliers, from the
 *     transposed solve) likewise;
 *   - the constraints held to round-off (1e-10 m) on both;
 * and the fast path must need fewer Jacobian factorizations where the integrator iterates
 * (what it is for; counted, not timed). A wrong factor, solve or transposed solve (the
 * wheel loads), a predictor that moved the dependent coordinates off their constraints,
 * or a stopping test that accepted an unconverged step (the first iteration's error is
 * ~1e-7 m, 1e-2 of e_h on the bikes) would each move the motion by far more. The rotating
 * slider's collar runs away as cosh(omega t), so there every difference grows, the step's
 * error with it.
 */
#include "benchmark.h"
#include "natural.h"
#include "run.h"
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* each model with its step and length of run (0: the defaults, 5 ms and 4 revolutions or
 * 1 s): the rotating slider's collar for one revolution (it leaves the rod's end after
 * about 1.9 s). Andrews' mechanism (A03) is compared by its digits below. */
typedef struct path_case {
    const char *path;
    double dt;       /* s */
    int revolutions; /* with a driver */
    double duration; /* s, without one */
} path_case;

static const path_case cases[] = {
    {"models/single_pivot.yaml", 0, 0, 0},
    {"models/four_bar.yaml", 0, 0, 0},
    {"models/four_bar_optimum.yaml", 0, 0, 0},
    {"models/fourbar_linkage.yaml", 0, 0, 0},
    {"models/pendulum.yaml", 0, 0, 0},
    {"models/slider_crank.yaml", 0, 0, 0},
    {"models/validation/driven_damper.yaml", 0, 0, 0},
    {"models/validation/pivot_bike.yaml", 0, 0, 0},
    {"models/benchmarks/A01_simple_pendulum.yaml", 0, 0, 0},
    {"models/benchmarks/A02_nfourbar_N2.yaml", 0, 0, 0},
    {"tests/models/driven_oscillator.yaml", 0, 0, 0},
    {"tests/models/hanging_pendulum.yaml", 0, 0, 0},
    {"tests/models/rolling_oscillator.yaml", 0, 0, 0},
    {"tests/models/rotating_slider.yaml", 0, 1, 0},
};

static double rel(double a, double b)
{
    double s = fmax(fabs(a), fabs(b));
    return s > 0 ? fabs(a - b) / s : 0.0;
}

static double steady_tol = 0; /* > 0: the shooting's tolerance for run_path (else the default) */

static bob_status run_path(bob_model *m, const path_case *c, bob_solver_path path, int steady,
                           int hold, double dt_scale, bob_run *r)
{
    bob_natural_set_path(path);
    bob_run_options o = bob_default_run_options();
    o.steady = steady;
    if (steady_tol > 0) o.steady_tol = steady_tol;
    if (c->dt > 0) o.dt = c->dt;
    o.dt *= dt_scale;
    if (c->revolutions > 0) o.revolutions = c->revolutions;
    if (c->duration > 0) o.duration = c->duration;
    bob_error err = {0};
    bob_status st = bob_simulate(m, &o, r, &err);
    if (st != BOB_OK && !steady) /* a steady state's failure shows in the status check */
        fprintf(stderr, "%s path, steady %d, hold %d: %s\n",
                path == BOB_PATH_FAST ? "fast" : "reference", steady, hold, err.msg);
    bob_natural_set_path(BOB_PATH_FAST);
    return st;
}

/* Runs c's model on both paths and compares them; a steady state the model cannot have
 * (no degree of freedom with the driver) is skipped. */
static void compare(const path_case *c, int hold, int steady)
{
    const char *path = c->path;
    bob_model *m = test_load(path, hold, NULL, 0);
    bob_run ref, fast;
    bob_status sr = run_path(m, c, BOB_PATH_REFERENCE, steady, hold, 1.0, &ref);
    if (steady && sr == BOB_ERR_INPUT) {
        bob_model_free(m);
        return;
    }
    bob_status sf = run_path(m, c, BOB_PATH_FAST, steady, hold, 1.0, &fast);
    CHECK(sr == sf, "%s hold %d steady %d: status %d (reference) vs %d (fast)", path, hold, steady,
          sr, sf);
    if (sr != BOB_OK || sf != BOB_OK) {
        if (sr == BOB_OK) bob_run_free(&ref);
        if (sf == BOB_OK) bob_run_free(&fast);
        bob_model_free(m);
        return;
    }
    int np = m->npoints;
    /* a periodic steady state: the fast path starts its shooting from the linearized
     * response and stops after fewer periods, so its orbit is compared with the reference
     * path's converged one (tolerance 1e-9) instead of with its orbit at the default
     * tolerance. The shooting stops when the period map's residual is below the tolerance
     * (1e-3 of the motion over the period), so its orbit is that close to the converged
     * one: the shock's length and rate at every sample of the period within the tolerance
     * times their range; the damper power within a tenth of the step's error (the
     * shooting's error well below the integration's) and within 1e-3; the smallest wheel
     * load and the gear reaction within 1e-3 */
    bob_run conv;
    int have_conv = 0, ref_periods = ref.steady_periods;
    if (steady) {
        steady_tol = 1e-9;
        bob_status sc = run_path(m, c, BOB_PATH_REFERENCE, steady, hold, 1.0, &conv);
        steady_tol = 0;
        CHECK(sc == BOB_OK, "%s hold %d: the converged reference steady state failed", path, hold);
        if (sc == BOB_OK) {
            bob_run_free(&ref);
            ref = conv;
            have_conv = 1;
        }
    }
    double share = have_conv ? 0.1 : 1e-3; /* of the step's error */
    /* the step's own error: the reference at half the step */
    bob_run half;
    double epos = INFINITY, evel = INFINITY, epow = INFINITY, eload = INFINITY, egear = INFINITY;
    if (run_path(m, c, BOB_PATH_REFERENCE, steady, hold, 0.5, &half) == BOB_OK) {
        epos = evel = 0;
        for (int k = 0; k < 2 * np; k++) {
            epos = fmax(epos, fabs(half.final_pos[k] - ref.final_pos[k]));
            evel = fmax(evel, fabs(half.final_vel[k] - ref.final_vel[k]));
        }
        epow = rel(half.metrics.damper_power, ref.metrics.damper_power);
        eload = fabs(half.min_wheel_load - ref.min_wheel_load);
        egear = fabs(half.samples[half.nsamples - 1].gear_torque -
                     ref.samples[ref.nsamples - 1].gear_torque);
        bob_run_free(&half);
    } else {
        CHECK(0, "%s hold %d steady %d: the reference at half the step failed", path, hold, steady);
    }
    double dpos = 0, dvel = 0;
    for (int k = 0; k < 2 * np; k++) {
        dpos = fmax(dpos, fabs(fast.final_pos[k] - ref.final_pos[k]));
        dvel = fmax(dvel, fabs(fast.final_vel[k] - ref.final_vel[k]));
    }
    double dpow = rel(fast.metrics.damper_power, ref.metrics.damper_power);
    char what[256];
    if (have_conv && fast.nsamples == ref.nsamples) {
        double ds = 0, dsd = 0, slo = INFINITY, shi = -INFINITY, vlo = INFINITY, vhi = -INFINITY;
        for (int i = 0; i < ref.nsamples; i++) {
            ds = fmax(ds, fabs(fast.samples[i].s - ref.samples[i].s));
            dsd = fmax(dsd, fabs(fast.samples[i].sd - ref.samples[i].sd));
            slo = fmin(slo, ref.samples[i].s), shi = fmax(shi, ref.samples[i].s);
            vlo = fmin(vlo, ref.samples[i].sd), vhi = fmax(vhi, ref.samples[i].sd);
        }
        double tol = bob_default_run_options().steady_tol;
        snprintf(what, sizeof what, "%s hold %d: the shock's length over the period (m)", path,
                 hold);
        CHECK_NEAR(ds, 0.0, fmax(tol * (shi - slo), 1e-12), what);
        snprintf(what, sizeof what, "%s hold %d: the shock's rate over the period (m/s)", path,
                 hold);
        CHECK_NEAR(dsd, 0.0, fmax(tol * (vhi - vlo), 1e-10), what);
    } else {
        CHECK(!have_conv, "%s hold %d: %d samples (fast) vs %d", path, hold, fast.nsamples,
              ref.nsamples);
        snprintf(what, sizeof what, "%s hold %d steady %d: final positions (m)", path, hold,
                 steady);
        CHECK_NEAR(dpos, 0.0, fmax(1e-3 * epos, 1e-11), what);
        snprintf(what, sizeof what, "%s hold %d steady %d: final velocities (m/s)", path, hold,
                 steady);
        CHECK_NEAR(dvel, 0.0, fmax(1e-3 * evel, 1e-9), what);
    }
    snprintf(what, sizeof what, "%s hold %d steady %d: damper power (relative)", path, hold,
             steady);
    CHECK_NEAR(dpow, 0.0, fmax(share * epow, 1e-9), what);
    if (have_conv) CHECK_NEAR(dpow, 0.0, 1e-3, what);
    if (isfinite(ref.min_wheel_load)) { /* the multipliers: the transposed solve */
        snprintf(what, sizeof what, "%s hold %d steady %d: smallest wheel load (N)", path, hold,
                 steady);
        CHECK_NEAR(fast.min_wheel_load, ref.min_wheel_load,
                   have_conv ? 1e-3 * fabs(ref.min_wheel_load)
                             : fmax(1e-3 * eload, 1e-9 * fabs(ref.min_wheel_load)),
                   what);
    }
    double gf = fast.samples[fast.nsamples - 1].gear_torque,
           gr = ref.samples[ref.nsamples - 1].gear_torque;
    if (isfinite(gr)) {
        snprintf(what, sizeof what, "%s hold %d steady %d: last gear reaction (N m)", path, hold,
                 steady);
        CHECK_NEAR(gf, gr, have_conv ? 1e-3 * fabs(gr) : fmax(1e-3 * egear, 1e-9 * fabs(gr)), what);
    }
    CHECK(fast.max_violation <= 1e-10 && ref.max_violation <= 1e-10,
          "%s hold %d steady %d: constraint violation %.3g (fast), %.3g (reference)", path, hold,
          steady, fast.max_violation, ref.max_violation);
    if (steady)
        CHECK(fast.steady_periods <= ref_periods, "%s hold %d: %d periods (fast) vs %d", path, hold,
              fast.steady_periods, ref_periods);
    /* with independent coordinates (f > 0), where the integrator iterates (a steady state's
     * factorizations are those of its periods, compared above) */
    if (!steady && fast.stats.method == 1 && ref.stats.newton_iterations > ref.stats.steps)
        CHECK(fast.stats.factorizations < ref.stats.factorizations,
              "%s hold %d steady %d: %ld factorizations (fast) vs %ld (reference)", path, hold,
              steady, fast.stats.factorizations, ref.stats.factorizations);
    printf("%-44s hold %2d steady %d: fast - reference%s / step error: positions %.2e / %.2e m, "
           "velocities %.2e / %.2e m/s, power %.2e / %.2e; factorizations %ld / %ld; "
           "periods %d / %d\n",
           path, hold, steady, have_conv ? " (converged)" : "", dpos, epos, dvel, evel, dpow, epow,
           fast.stats.factorizations, ref.stats.factorizations, fast.steady_periods, ref_periods);
    bob_run_free(&ref);
    bob_run_free(&fast);
    bob_model_free(m);
}

/* The assembly and the statics on both paths. Each Gauss-Newton correction of the
 * assembly is the minimum-norm one, by SVD on the reference path and by the Cholesky
 * factors of J J^T on the fast one (the SVD where J is nearly rank deficient, as at the
 * four-bar's drawing): mathematically the same step from the same drawing, so the
 * assembled and the static configurations must agree to rounding (1e-13 m; both are
 * solved to 1e-12 in the constraints). Any other solution of the underdetermined step
 * (a particular instead of the minimum-norm one) lands elsewhere on the constraint
 * manifold, millimetres away. */
static void compare_assembly(const char *path, int hold)
{
    bob_initial a[2], e[2];
    bob_status sa[2], se[2];
    for (int p = 0; p < 2; p++) {
        bob_model *m = test_load(path, hold, NULL, 0);
        bob_error err = {0};
        bob_natural_set_path(p ? BOB_PATH_FAST : BOB_PATH_REFERENCE);
        sa[p] = bob_natural_assemble(m, &a[p], &err);
        se[p] = m->nsprings ? bob_natural_equilibrium(m, &e[p], &err) : BOB_ERR_INPUT;
        bob_model_free(m);
    }
    bob_natural_set_path(BOB_PATH_FAST);
    CHECK(sa[0] == BOB_OK && sa[1] == BOB_OK, "%s hold %d: assembly %d / %d", path, hold, sa[0],
          sa[1]);
    CHECK(se[0] == se[1], "%s hold %d: statics %d / %d", path, hold, se[0], se[1]);
    double da = 0, de = 0;
    if (sa[0] == BOB_OK && sa[1] == BOB_OK) {
        for (int k = 0; k < a[0].nq; k++)
            da = fmax(da, fabs(a[0].q[k] - a[1].q[k]));
        char what[256];
        snprintf(what, sizeof what, "%s hold %d: assembled coordinates (m, rad)", path, hold);
        CHECK_NEAR(da, 0.0, 1e-13, what);
    }
    if (se[0] == BOB_OK && se[1] == BOB_OK) {
        for (int k = 0; k < e[0].nq; k++)
            de = fmax(de, fabs(e[0].q[k] - e[1].q[k]));
        char what[256];
        snprintf(what, sizeof what, "%s hold %d: static equilibrium (m, rad)", path, hold);
        CHECK_NEAR(de, 0.0, 1e-13, what);
    }
    printf("%-44s hold %2d: assembly fast - reference %.2e m, statics %.2e m\n", path, hold, da,
           de);
    for (int p = 0; p < 2; p++) {
        if (sa[p] == BOB_OK) bob_initial_free(&a[p]);
        if (se[p] == BOB_OK) bob_initial_free(&e[p]);
    }
}

/* The IFToMM problems at their own steps (bobsim benchmark): the same correct digits
 * against the published solutions on both paths. Andrews' mechanism (A03, 1e-5 s, stiff
 * springs) is compared this way and not by its motion: there the step's own error is only
 * 1.2e-7 m, and changing nothing but how many exact Newton iterations a step takes moves
 * its final positions by 6e-9 m on either path (the position problem's 1e-12 m, taken
 * afresh each step and amplified by the springs); its digits are 4.8-5 either way. */
static void benchmark_digits(void)
{
    const char *files[] = {"models/benchmarks/A01_simple_pendulum.yaml",
                           "models/benchmarks/A02_nfourbar_N2.yaml",
                           "models/benchmarks/A03_andrews.yaml"};
    for (int i = 0; i < 3; i++) {
        bob_model *m = test_load(files[i], -1, NULL, 0);
        bob_bench_result r[2];
        bob_status st[2];
        for (int p = 0; p < 2; p++) {
            bob_error err = {0};
            bob_natural_set_path(p ? BOB_PATH_FAST : BOB_PATH_REFERENCE);
            st[p] = bob_benchmark_run(m, &bob_backend_natural, m->benchmark.dt, &r[p], &err);
            CHECK(st[p] == BOB_OK, "%s: %s", files[i], err.msg);
        }
        bob_natural_set_path(BOB_PATH_FAST);
        if (st[0] == BOB_OK && st[1] == BOB_OK) {
            CHECK(r[1].digits >= m->benchmark.digits,
                  "%s: %.2f digits on the fast path (target %.2f)", files[i], r[1].digits,
                  m->benchmark.digits);
            CHECK_NEAR(r[1].digits, r[0].digits, 0.02, files[i]);
            printf("%-44s digits: reference %.3f, fast %.3f (target %.2f)\n", files[i], r[0].digits,
                   r[1].digits, m->benchmark.digits);
        }
        bob_model_free(m);
    }
}

int main(void)
{
    benchmark_digits();
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bob_model *m = test_load(cases[i].path, -1, NULL, 0);
        int turning = m->ndrivers > 0 && m->drivers[0].speed != 0;
        bob_model_free(m);
        compare_assembly(cases[i].path, -1);
        compare(&cases[i], -1, 0); /* as the file says (the bikes: legs held) */
        if (turning) {
            compare(&cases[i], 0, 0);  /* the driver moving: the bikes' moving legs */
            compare(&cases[i], -1, 1); /* and the periodic steady states */
            compare(&cases[i], 0, 1);
        }
    }
    return test_finish("test_paths");
}
