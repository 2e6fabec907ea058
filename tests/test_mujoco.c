/* The MuJoCo backend against analytic references and the natural-coordinate solver.
 *
 *  - The compound pendulum released from horizontal (models/pendulum.yaml) swings with
 *    the analytic large-amplitude period 1.933335 s (elliptic integral; analytic): within
 *    1e-4 s at MuJoCo's default step. The pendulum is a tree root hinged at its fixed
 *    point, so no equality is involved; a wrong inertia, centre of mass or load
 *    application point shifts the period.
 *  - The single-pivot bike, fixed and moving legs, at MuJoCo's default settings
 *    (BOB_MUJOCO_DEFAULT_DT, bob_mujoco_default_options) agrees with the natural solver
 *    at 0.125 ms (independent solver, converged to ~1e-5 in power) on damper power,
 *    amplitude, mean and phase. Tolerances: about 3x the agreement measured at the
 *    default step (docs/engines.md): power 1 %, amplitude 0.6 %, mean 0.01 mm, phase
 *    0.2 deg. (The required bounds are 2 %, 2 %, 0.2 mm and 3 deg.) A soft equality
 *    wrongly stiffened or loosened, a lagging driver or a wrong gear sign moves these.
 *    The power error's ratio at twice the step is the measured one within 10 %: 4.09
 *    with fixed legs (second order), 5.83 with moving legs (a second-order error and a
 *    first-order part of the other sign, measured and explained at the check).
 *  - The four-bar bike runs over 4 revolutions and reports its loop-closure drift (largest
 *    gap of the connect equalities and rolling, m) and the angle equalities' residual.
 *  - An exported MJCF (bob_mujoco_mjcf written to a file) loads back with mj_loadXML and
 *    gives bit-identical first 100 steps (regression: the export is the text the backend
 *    runs), for the single-pivot bike and the slider-crank (slide joints).
 *  - Sliders: the driven slider-crank's piston (a tree root sliding on its guide) follows
 *    the closed form x_B = r cos(theta) + sqrt(l^2 - r^2 sin^2 theta) within the softness
 *    of the loop's connect equality and the driver's tendon, second order in the step,
 *    and stays on its line to round-off; the collar on a turned rod (a slide child of
 *    the rod) moves as r0 cosh(omega t) with the second-order error of Stoermer-Verlet
 *    (MuJoCo's semi-implicit Euler with the backend's half-step start; derived), plus
 *    the driver's impedance; a slider point off its line counts in
 *    the reported violation; a slider that can only close a loop (a carriage on two
 *    rails) is refused with a message naming it.
 *  - Bad settings (negative step, solref out of range, solimp out of range, a time
 *    constant below twice the step) are refused with BOB_ERR_INPUT and a message naming
 *    the setting.
 *
 * Without MuJoCo in the build the test prints why and exits 77 (CTest: skipped).
 */
#include "compare.h"
#include "model_file.h"
#include "mujoco_backend.h"
#include "natural.h"
#include "run.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PI 3.14159265358979323846

/* ---- pendulum ------------------------------------------------------------------------ */

static void pendulum(void)
{
    const double T = 1.933335, h = BOB_MUJOCO_DEFAULT_DT; /* s */
    bob_model *m = test_load("models/pendulum.yaml", -1, NULL, 0);
    CHECK(m != NULL, "pendulum loads");
    if (!m) return;
    bob_initial init = {0};
    bob_error err = {0};
    void *ctx = NULL;
    if (bob_natural_assemble(m, &init, &err) != BOB_OK ||
        bob_backend_mujoco.create(m, &init, h, &ctx, &err) != BOB_OK) {
        CHECK(0, "pendulum on MuJoCo: %s", err.msg);
        bob_initial_free(&init);
        bob_model_free(m);
        return;
    }
    int o = bob_model_find_point(m, "O"), p = bob_model_find_point(m, "P");
    double crossing[3], prev_x = 0, prev_t = 0, gap = 0;
    int nc = 0;
    for (int i = 0; i <= (int)(2.6 / h) && nc < 3; i++) {
        bob_backend_state s;
        if (i > 0 && bob_backend_mujoco.step(ctx, &err) != BOB_OK) {
            CHECK(0, "pendulum on MuJoCo: %s", err.msg);
            break;
        }
        bob_backend_mujoco.state(ctx, &s);
        gap = fmax(gap, hypot(s.pos[2 * o], s.pos[2 * o + 1]));
        double x = s.pos[2 * p] - s.pos[2 * o];
        if (i > 0 && (x > 0) != (prev_x > 0) && s.pos[2 * p + 1] < 0)
            crossing[nc++] = prev_t + (s.t - prev_t) * prev_x / (prev_x - x);
        prev_x = x;
        prev_t = s.t;
    }
    bob_backend_mujoco.destroy(ctx);
    double period = nc == 3 ? crossing[2] - crossing[0] : NAN;
    printf("pendulum MuJoCo (%.2g ms): period %.6f s (analytic %.6f), pivot gap %.2e m\n", h * 1e3,
           period, T, gap);
    CHECK(fabs(period - T) < 1e-4, "MuJoCo pendulum period %.6f vs %.6f s", period, T);
    CHECK(gap < 1e-9, "MuJoCo pendulum pivot gap %.3g m", gap);
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- the single-pivot bike ----------------------------------------------------------- */

static void bike(int hold)
{
    const char *legs = hold ? "fixed" : "moving";
    bob_model *m = test_load("models/single_pivot.yaml", hold, NULL, 0);
    CHECK(m != NULL, "single_pivot.yaml loads");
    if (!m) return;
    bob_run ref, mj, coarse;
    if (test_run(m, &bob_backend_natural, 1.25e-4, &ref) != BOB_OK) {
        CHECK(0, "%s legs: natural run", legs);
        bob_model_free(m);
        return;
    }
    if (test_run(m, &bob_backend_mujoco, BOB_MUJOCO_DEFAULT_DT, &mj) != BOB_OK) {
        CHECK(0, "%s legs: MuJoCo run", legs);
        bob_run_free(&ref);
        bob_model_free(m);
        return;
    }
    if (test_run(m, &bob_backend_mujoco, 2 * BOB_MUJOCO_DEFAULT_DT, &coarse) != BOB_OK) {
        CHECK(0, "%s legs: MuJoCo run at twice the step", legs);
        bob_run_free(&ref);
        bob_run_free(&mj);
        bob_model_free(m);
        return;
    }
    const bob_metrics *a = &mj.metrics, *b = &ref.metrics;
    double t1 = ref.samples[ref.nsamples - 1].t, t0 = t1 - 2 * PI / m->drivers[0].speed;
    double smax, srms;
    bob_curve_difference(&mj, &ref, t0, t1, &smax, &srms);
    printf("single pivot, %s legs, MuJoCo at %.3g ms: power %+.3e, amplitude %+.3e (relative), "
           "mean %+.2e m, lag %+.4f deg, s rms %.3e of amplitude, largest gap %.2e m, energy "
           "error %.2e of %.3g J, wall %.1f ms (natural at 0.125 ms: %.1f ms)\n",
           legs, BOB_MUJOCO_DEFAULT_DT * 1e3, a->damper_power / b->damper_power - 1,
           a->amplitude / b->amplitude - 1, a->mean - b->mean, a->phase_lag_deg - b->phase_lag_deg,
           srms / b->amplitude, mj.max_violation, mj.energy_error, mj.work_scale,
           mj.wall_seconds * 1e3, ref.wall_seconds * 1e3);
    CHECK(fabs(a->damper_power / b->damper_power - 1) < 0.01,
          "%s legs: damper power %.6f vs %.6f W", legs, a->damper_power, b->damper_power);
    CHECK(fabs(a->amplitude / b->amplitude - 1) < 0.006, "%s legs: amplitude %.8f vs %.8f m", legs,
          a->amplitude, b->amplitude);
    CHECK(fabs(a->mean - b->mean) < 1e-5, "%s legs: mean %.8f vs %.8f m", legs, a->mean, b->mean);
    CHECK(fabs(a->phase_lag_deg - b->phase_lag_deg) < 0.2, "%s legs: phase lag %.4f vs %.4f deg",
          legs, a->phase_lag_deg, b->phase_lag_deg);
    CHECK(mj.max_violation < 1e-4, "%s legs: largest constraint gap %.3g m", legs,
          mj.max_violation);
    /* the order: the damper power's error at twice the step over that at the step.
     * Measured against the natural solver at 0.0625 ms (`bobsim compare
     * models/single_pivot.yaml --legs fixed|moving --backends natural,mujoco --dt H`, H
     * from 4 ms halving to 0.03125 ms, relative errors of the damper power):
     *  - fixed legs: -1.29e-1, -3.86e-2, -9.44e-3, -2.31e-3, -5.70e-4, -1.41e-4,
     *    -3.5e-5: ratios 3.35, 4.09, 4.08, 4.05, 4.04, 4.05, second order (the softness
     *    2 h shrinking with the step);
     *  - moving legs: -1.045e-1, -2.71e-2, -5.69e-3, -9.77e-4, -3.7e-5, +9.2e-5, +7.3e-5,
     *    +4.3e-5 (4 ms .. 0.03125 ms): the error changes sign near 0.2 ms. It is
     *    A h^2 + E h with A = -7.0e-3 per ms^2 and a first-order part E = +1.6e-3 per
     *    ms (fitted at 0.0625 and 0.125 ms, it gives the 0.03125, 0.5, 1 and 4 ms errors
     *    to 1e-7, 3e-5, 3e-4 and 1e-3), so the ratio at the test's steps (h = 0.5 ms) is
     *    (A + E) / (A / 4 + E / 2) = 5.7 (5.83 measured, with the higher orders), not 4. The same
     * first-order part is on the bike identified before (13.66 W; E = -8e-4 per ms, the other sign,
     * which made its ratio 3.8): it is older than the re-identification, and only with moving legs
     *    (the legs' loops); its source in the backend is not found yet.
     * Each window is the measured ratio +- 10 %: the fixed legs' [3.7, 4.5] (4.09), the
     * moving legs' [5.25, 6.4] (5.83). A first-order error in the dampers (no velocity
     * extrapolation) makes it -3.5; a first-order part in the moving legs twice today's
     * makes it 25, none makes it 4. */
    double ratio = (coarse.metrics.damper_power / b->damper_power - 1) /
                   (a->damper_power / b->damper_power - 1);
    printf("single pivot, %s legs: MuJoCo's power error ratio on doubling the step %.2f\n", legs,
           ratio);
    double lo = hold ? 3.7 : 5.25, hi = hold ? 4.5 : 6.4;
    CHECK(ratio > lo && ratio < hi,
          "%s legs: MuJoCo's power error ratio %.2f on doubling the step (measured %s)", legs,
          ratio, hold ? "4.09" : "5.83");
    bob_run_free(&coarse);
    CHECK(mj.energy_error < 0.01 * mj.work_scale, "%s legs: energy balance error %.3g of %.3g J",
          legs, mj.energy_error, mj.work_scale);
    bob_run_free(&ref);
    bob_run_free(&mj);
    bob_model_free(m);
}

/* ---- the four-bar bike: drift ------------------------------------------------------- */

static void fourbar(void)
{
    bob_model *m = test_load("models/four_bar.yaml", 0, NULL, 0);
    CHECK(m != NULL, "four_bar.yaml loads");
    if (!m) return;
    bob_initial init = {0};
    bob_error err = {0};
    void *ctx = NULL;
    if (bob_natural_equilibrium(m, &init, &err) != BOB_OK ||
        bob_backend_mujoco.create(m, &init, BOB_MUJOCO_DEFAULT_DT, &ctx, &err) != BOB_OK) {
        CHECK(0, "four-bar on MuJoCo: %s", err.msg);
        bob_initial_free(&init);
        bob_model_free(m);
        return;
    }
    double gap = 0, T = 4 * 2 * PI / m->drivers[0].speed;
    int n = (int)ceil(T / BOB_MUJOCO_DEFAULT_DT), ok = 1;
    for (int i = 0; i < n; i++) {
        if (bob_backend_mujoco.step(ctx, &err) != BOB_OK) {
            CHECK(0, "four-bar MuJoCo step %d: %s", i, err.msg);
            ok = 0;
            break;
        }
        bob_backend_state s;
        bob_backend_mujoco.state(ctx, &s);
        gap = fmax(gap, s.violation);
    }
    double angle, slip;
    bob_mujoco_drift(ctx, &angle, &slip);
    printf("four-bar bike, MuJoCo at %.3g ms, 4 revolutions: largest loop-closure / rolling gap "
           "%.2e m, slip %.2e m, angle equalities' residual %.2e rad\n",
           BOB_MUJOCO_DEFAULT_DT * 1e3, gap, slip, angle);
    CHECK(ok, "four-bar runs 4 revolutions");
    CHECK(gap > 0 && gap < 1e-4, "four-bar loop-closure drift %.3g m", gap);
    CHECK(angle < 1e-3, "four-bar angle residual %.3g rad", angle);
    bob_backend_mujoco.destroy(ctx);
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- export and reload -------------------------------------------------------------- */

static void export_reload(const char *model, int equilibrium)
{
    bob_model *m = test_load(model, 0, NULL, 0);
    CHECK(m != NULL, "%s loads", model);
    if (!m) return;
    bob_initial init = {0};
    bob_error err = {0};
    if ((equilibrium ? bob_natural_equilibrium(m, &init, &err)
                     : bob_natural_assemble(m, &init, &err)) != BOB_OK) {
        CHECK(0, "equilibrium: %s", err.msg);
        bob_model_free(m);
        return;
    }
    const double h = BOB_MUJOCO_DEFAULT_DT;
    char *xml = NULL;
    CHECK(bob_mujoco_mjcf(m, &init, h, NULL, &xml, &err) == BOB_OK, "MJCF: %s", err.msg);
    char path[] = "/tmp/bobsim_mjcf_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0, "temporary file");
    if (fd < 0 || !xml) {
        free(xml);
        bob_initial_free(&init);
        bob_model_free(m);
        return;
    }
    FILE *f = fdopen(fd, "w");
    fputs(xml, f);
    fclose(f);
    free(xml);
    void *a = NULL, *b = NULL;
    CHECK(bob_backend_mujoco.create(m, &init, h, &a, &err) == BOB_OK, "in memory: %s", err.msg);
    CHECK(bob_mujoco_create_from_file(m, &init, h, path, &b, &err) == BOB_OK, "from file: %s",
          err.msg);
    double worst = a && b ? 0 : INFINITY;
    for (int i = 0; i < 100 && a && b; i++) {
        bob_status sa = bob_backend_mujoco.step(a, &err), sb = bob_backend_mujoco.step(b, &err);
        CHECK(sa == BOB_OK && sb == BOB_OK, "step %d: %s", i, err.msg);
        bob_backend_state x, y;
        bob_backend_mujoco.state(a, &x);
        bob_backend_mujoco.state(b, &y);
        for (int k = 0; k < 2 * m->npoints; k++)
            worst = fmax(worst, fmax(fabs(x.pos[k] - y.pos[k]), fabs(x.vel[k] - y.vel[k])));
    }
    printf("%s: exported MJCF reloaded: largest difference over 100 steps %.3g\n", model, worst);
    CHECK(worst == 0, "exported MJCF differs from the in-memory model by %.3g", worst);
    if (a) bob_backend_mujoco.destroy(a);
    if (b) bob_backend_mujoco.destroy(b);
    /* a file that is not MJCF: a clear refusal, not an exit */
    f = fopen(path, "w");
    fputs("<mujoco><worldbody><body name=\"x\"></worldbody></mujoco>\n", f);
    fclose(f);
    b = NULL;
    bob_status st = bob_mujoco_create_from_file(m, &init, h, path, &b, &err);
    CHECK(st == BOB_ERR_INPUT && b == NULL, "broken MJCF: status %d", st);
    printf("broken MJCF: %s\n", err.msg);
    unlink(path);
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- sliders (prismatic joints) ------------------------------------------------------ */

#define R_CRANK 0.1 /* m */
#define L_ROD 0.3   /* m */

/* The closed-form piston position (m) at crank angle theta (rad). */
static double piston_x(double theta)
{
    double s = R_CRANK * sin(theta);
    return R_CRANK * cos(theta) + sqrt(L_ROD * L_ROD - s * s);
}

/* The driven slider-crank (models/slider_crank.yaml) on MuJoCo at step dt over one crank
 * turn: the largest |x_B - closed form| (m); fills the largest distance of B and C from
 * the guide line y = 0 (m) and the largest reported violation (m). */
static double crank_error(double dt, double *off_line, double *violation)
{
    *off_line = *violation = INFINITY;
    bob_model *m = test_load("models/slider_crank.yaml", -1, NULL, 0);
    CHECK(m != NULL, "slider_crank.yaml loads");
    if (!m) return INFINITY;
    bob_initial init = {0};
    bob_error err = {0};
    void *ctx = NULL;
    if (bob_natural_assemble(m, &init, &err) != BOB_OK ||
        bob_backend_mujoco.create(m, &init, dt, &ctx, &err) != BOB_OK) {
        CHECK(0, "slider-crank on MuJoCo: %s", err.msg);
        bob_initial_free(&init);
        bob_model_free(m);
        return INFINITY;
    }
    int b = bob_model_find_point(m, "B"), c = bob_model_find_point(m, "C");
    double theta0 = m->drivers[0].initial, omega = m->drivers[0].speed;
    double worst = 0, line = 0, viol = 0;
    long steps = lround(2 * PI / omega / dt);
    for (long k = 0; k < steps; k++) {
        if (bob_backend_mujoco.step(ctx, &err) != BOB_OK) {
            CHECK(0, "slider-crank MuJoCo step %ld: %s", k, err.msg);
            worst = INFINITY;
            break;
        }
        bob_backend_state st;
        bob_backend_mujoco.state(ctx, &st);
        worst = fmax(worst, fabs(st.pos[2 * b] - piston_x(theta0 + omega * st.t)));
        line = fmax(line, fmax(fabs(st.pos[2 * b + 1]), fabs(st.pos[2 * c + 1])));
        viol = fmax(viol, st.violation);
    }
    bob_backend_mujoco.destroy(ctx);
    bob_initial_free(&init);
    bob_model_free(m);
    *off_line = line;
    *violation = viol;
    return worst;
}

static void slider_crank(void)
{
    const double h = BOB_MUJOCO_DEFAULT_DT;
    double line1, line2, v1, v2;
    double e1 = crank_error(h, &line1, &v1), e2 = crank_error(2 * h, &line2, &v2);
    printf("slider-crank on MuJoCo, one crank turn: piston %.3g m off the closed form at %.3g ms, "
           "%.3g m at %.3g ms (ratio %.2f); off its guide line %.2g, %.2g m; largest violation "
           "%.3g, %.3g m\n",
           e1, h * 1e3, e2, 2 * h * 1e3, e2 / e1, line1, line2, v1, v2);
    /* The piston is a tree root on a slide along the guide: on the line by construction
     * (round-off). The loop closes at the crank's pivot O through a soft connect equality
     * and the crank follows the clock through a soft tendon equality; with the time
     * constant 2 h their residual is about (pin acceleration omega^2 r = 16 m/s^2) x
     * (2 h)^2 = 1.6e-5 m at 0.5 ms, and the piston's error is of that size: measured
     * 1.1e-5 m. Tolerance 3e-5 m (0.015 % of the 0.2 m stroke); the error is the
     * softness, second order in the step (ratio at twice the step in [3, 5]). */
    CHECK(e1 < 3e-5, "MuJoCo piston %.3g m off the closed form at %.3g ms", e1, h * 1e3);
    CHECK(e2 / e1 > 3 && e2 / e1 < 5, "MuJoCo piston error ratio %.2f on doubling the step",
          e2 / e1);
    CHECK(line1 < 1e-12 && line2 < 1e-12, "MuJoCo piston %.3g m off its guide line", line1);
    CHECK(v1 > 0 && v1 < 1e-4, "MuJoCo slider-crank violation %.3g m", v1);
}

/* The closed-form radius (m) of the collar's centre of mass at t (s): r'' = omega^2 r
 * from r0 (m) at the radial speed v0 (m/s). */
static double collar_r(double r0, double v0, double omega, double t)
{
    return r0 * cosh(omega * t) + v0 / omega * sinh(omega * t);
}

/* The collar on the rod turned at omega (tests/models/rotating_slider.yaml) on MuJoCo at
 * step dt over 0.3 s, started at the radial speed v0 (m/s): the largest relative error
 * |r - collar_r| / collar_r of its centre of mass (the midpoint of P and Q), and its
 * value at the end (signed); in *tip the largest radial component of the rod tip T's
 * reported velocity (m/s; the rod turns about O, so T moves across its radius). With
 * `offset` the collar starts that far (m) off its rod, across it (and is not run). */
static double collar_error(double dt, double v0, double offset, double *end, double *violation,
                           double *tip)
{
    *end = *violation = *tip = NAN;
    bob_model *m = test_load("tests/models/rotating_slider.yaml", -1, NULL, 0);
    CHECK(m != NULL, "rotating_slider.yaml loads");
    if (!m) return INFINITY;
    bob_initial init = {0};
    bob_error err = {0};
    void *ctx = NULL;
    m->vel_value[0] = v0; /* the file's P.x: 0 (the rod lies along x) */
    if (bob_natural_assemble(m, &init, &err) != BOB_OK ||
        bob_natural_set_velocities(m, &init, &err) != BOB_OK) {
        CHECK(0, "rotating slider start: %s", err.msg);
        bob_initial_free(&init);
        bob_model_free(m);
        return INFINITY;
    }
    int p = bob_model_find_point(m, "P"), q = bob_model_find_point(m, "Q"),
        tp = bob_model_find_point(m, "T");
    init.pos[2 * p + 1] += offset; /* the rod lies along x at the start */
    init.pos[2 * q + 1] += offset;
    if (bob_backend_mujoco.create(m, &init, dt, &ctx, &err) != BOB_OK) {
        CHECK(0, "rotating slider on MuJoCo: %s", err.msg);
        bob_initial_free(&init);
        bob_model_free(m);
        return INFINITY;
    }
#define COM_RADIUS(x)                                                                              \
    hypot(0.5 * ((x)[2 * p] + (x)[2 * q]), 0.5 * ((x)[2 * p + 1] + (x)[2 * q + 1]))
    double r0 = COM_RADIUS(init.pos), omega = m->drivers[0].speed, worst = 0, radial = 0;
    bob_backend_state st;
    bob_backend_mujoco.state(ctx, &st);
    *violation = st.violation;
    long steps = offset == 0 ? lround(0.3 / dt) : 0;
    for (long k = 0; k < steps; k++) {
        if (bob_backend_mujoco.step(ctx, &err) != BOB_OK) {
            CHECK(0, "rotating slider MuJoCo step %ld: %s", k, err.msg);
            worst = INFINITY;
            break;
        }
        bob_backend_mujoco.state(ctx, &st);
        double want = collar_r(r0, v0, omega, st.t);
        *end = (COM_RADIUS(st.pos) - want) / want;
        worst = fmax(worst, fabs(*end));
        *violation = fmax(*violation, st.violation);
        const double *x = &st.pos[2 * tp], *v = &st.vel[2 * tp];
        radial = fmax(radial, fabs(x[0] * v[0] + x[1] * v[1]) / hypot(x[0], x[1]));
    }
    *tip = radial;
#undef COM_RADIUS
    bob_backend_mujoco.destroy(ctx);
    bob_initial_free(&init);
    bob_model_free(m);
    return worst;
}

/* The radius (m) that MuJoCo's semi-implicit Euler, started half a step back, gives at
 * t = n h for r'' = omega^2 r from r0 (m) at the radial speed v0 (m/s): the scheme is
 * Stoermer-Verlet, r(n+1) - 2 r(n) + r(n-1) = (omega h)^2 r(n), with r(1) = r0 + h v0 +
 * h^2 omega^2 r0 / 2; its exact solution is r0 cosh(k t) + h v0 sinh(k t) / sinh(k h)
 * with cosh(k h) = 1 + (omega h)^2 / 2, k = omega (1 - (omega h)^2 / 24 + ...). */
static double collar_verlet(double r0, double v0, double omega, double h, double t)
{
    double k = acosh(1 + 0.5 * (omega * h) * (omega * h)) / h;
    return r0 * cosh(k * t) + h * v0 * sinh(k * t) / sinh(k * h);
}

static void rotating_collar(void)
{
    const double h = BOB_MUJOCO_DEFAULT_DT, omega = 2 * PI, T = 0.3, r0 = 0.225; /* m */
    double ends[4];
    for (int i = 0; i < 4; i++) {
        /* 0: h; 1: h / 2; 2: h with a radial start speed; 3: h, the driver's tendon at
         * impedance 0.9999 */
        double dt = i == 1 ? h / 2 : h, v0 = i == 2 ? 0.5 : 0.0, end, viol, tip; /* s, m/s */
        bob_mujoco_options o = bob_mujoco_default_options();
        bob_error er = {0};
        if (i == 3) {
            o.solimp[0] = o.solimp[1] = 0.9999;
            CHECK(bob_mujoco_set_options(&o, &er) == BOB_OK, "solimp: %s", er.msg);
        }
        double e = collar_error(dt, v0, 0, &end, &viol, &tip);
        o = bob_mujoco_default_options();
        bob_mujoco_set_options(&o, &er);
        ends[i] = end;
        /* The collar slides on the rod through a tree slide joint (no equality) and the
         * rod's hinge at O is a tree root: r'' = omega^2 r holds in MuJoCo's generalized
         * coordinates, up to the driver's soft tendon. MuJoCo's semi-implicit Euler
         * (v1 = v0 + h a0, x1 = x0 + h v1), started half a step back (the backend's
         * leapfrog start, qvel(-h/2) = qvel(0) - h/2 qddot(0)), is Stoermer-Verlet with
         * its second-order start, whose exact solution is collar_verlet (derived): the
         * relative error is -tanh(omega t) omega t (omega h)^2 / 24 + O(h^4) for v0 = 0,
         * -7.40e-7 at 0.5 ms, t = 0.3 s, and falls 4x per halving. Started with qvel(0)
         * instead (the first-order start) it would be +h omega tanh(omega t) / 2 =
         * +1.50e-3. The driver's tendon, at the default impedance dmin = 0.99, applies
         * 99 % of the Coriolis torque 2 m r r' omega that keeps the rod's speed: the rod
         * slows slightly and the error grows by 10 % (measured 9.6 %, 9.7 % at h / 2,
         * 11.5 % with v0; still second order); at impedance 0.9999 that is gone
         * (measured: 0.1 % off the Verlet solution). The checks: the error at the end
         * has the Verlet solution's sign and size, within [1, 1.2] x it at the default
         * impedance and within 1 % at 0.9999; the largest over the run no larger than
         * 1.2 x its end value; the ratio h / (h / 2) in [3.8, 4.2]. A first-order start,
         * a wrong Coriolis coupling, axis or initial rate (v0 = 0.5 m/s: the slide's rate
         * is the collar's speed relative to the rod) would be off by far more. */
        double exact = collar_r(r0, v0, omega, T);
        double want = collar_verlet(r0, v0, omega, dt, T) / exact - 1;
        printf("rotating collar on MuJoCo at %.3g ms, v0 %.2g m/s%s: relative error %.4g at "
               "most, %+.5g at 0.3 s (Stoermer-Verlet %+.5g, ratio %.4f), violation %.2g m, rod "
               "tip's radial speed %.2g m/s\n",
               dt * 1e3, v0, i == 3 ? ", impedance 0.9999" : "", e, end, want, end / want, viol,
               tip);
        if (i == 3)
            CHECK(fabs(end / want - 1) < 0.01, "collar error %.4g at 0.3 s, Verlet %.4g", end,
                  want);
        else
            CHECK(end / want >= 1 && end / want < 1.2, "collar error %.4g at 0.3 s, Verlet %.4g",
                  end, want);
        CHECK(e <= 1.2 * fabs(end), "collar error %.4g at most, %.4g at the end", e, end);
        CHECK(viol < 1e-12, "collar: violation %.3g m (a tree slide: exact)", viol);
        /* The reported velocities are the joint rates extrapolated to the step's end, put
         * on the end pose: the rod tip T (1 m from O on a rod hinged at O) then moves
         * exactly across its radius, whatever the rates. Extrapolating the points'
         * velocities instead (the midpoint's rate on the end pose) gives T a radial
         * speed of -h/2 omega^2 |OT| = -9.9e-3 m/s at 0.5 ms (derived), first order. */
        CHECK(tip < 1e-9, "rod tip's radial speed %.3g m/s (per-point extrapolation: %.3g)", tip,
              dt / 2 * omega * omega);
    }
    printf("rotating collar: error ratio on halving the step %.3f\n", ends[0] / ends[1]);
    CHECK(ends[0] / ends[1] > 3.8 && ends[0] / ends[1] < 4.2,
          "collar error ratio %.3f on halving the step (second order)", ends[0] / ends[1]);
    /* the slider's point off its line counts in the reported violation: the collar started
     * 1e-4 m across its rod (the tree then keeps it there) reports 1e-4 m */
    double end, viol, tip;
    collar_error(h, 0, 1e-4, &end, &viol, &tip);
    printf("collar started 1e-4 m off its rod: violation %.6g m\n", viol);
    CHECK_NEAR(viol, 1e-4, 1e-9, "collar off its rod: violation (m)");
}

/* A slider the tree can only have as a loop closure is refused, naming it. */
static void slider_loop(void)
{
    bob_model *m = test_load("tests/models/slider_two_rails.yaml", -1, NULL, 0);
    CHECK(m != NULL, "slider_two_rails.yaml loads");
    if (!m) return;
    bob_initial init = {0};
    bob_error err = {0};
    void *ctx = NULL;
    bob_status st = bob_natural_assemble(m, &init, &err);
    CHECK(st == BOB_OK, "two rails assemble: %s", err.msg);
    if (st == BOB_OK) {
        st = bob_backend_mujoco.create(m, &init, BOB_MUJOCO_DEFAULT_DT, &ctx, &err);
        printf("carriage on two rails: %s\n", err.msg);
        CHECK(st == BOB_ERR_INPUT && !ctx, "two rails on MuJoCo: status %d", st);
        CHECK(strstr(err.msg, "slider_two_rails.yaml:25") && strstr(err.msg, "'rail2'") &&
                  strstr(err.msg, "can only close a loop") && strstr(err.msg, "point-on-line"),
              "two rails: message '%s'", err.msg);
        char *xml = NULL;
        st = bob_mujoco_mjcf(m, &init, BOB_MUJOCO_DEFAULT_DT, NULL, &xml, &err);
        CHECK(st == BOB_ERR_INPUT && !xml, "two rails MJCF: status %d", st);
        free(xml);
        if (ctx) bob_backend_mujoco.destroy(ctx);
    }
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- bad settings ------------------------------------------------------------------- */

static void bad_settings(void)
{
    bob_model *m = test_load("models/pendulum.yaml", -1, NULL, 0);
    if (!m) return;
    bob_initial init = {0};
    bob_error err = {0};
    bob_natural_assemble(m, &init, &err);
    void *ctx = NULL;
    bob_status st = bob_backend_mujoco.create(m, &init, -1e-3, &ctx, &err);
    CHECK(st == BOB_ERR_INPUT && !ctx && strstr(err.msg, "time step"), "negative step: %d %s", st,
          err.msg);
    struct {
        const char *name, *value, *text;
    } bad[] = {
        {"solref", "-0.02,1", "solref"},        {"solref", "0.02,0", "solref"},
        {"solref", "0.02", "solref"},           {"solimp", "0.9,1.2,0.001", "solimp"},
        {"solimp", "0.99,0.9,0.001", "solimp"}, {"integrator", "leapfrog", "integrator"},
        {"iterations", "0", "iterations"},      {"solver", "x", "solver"},
        {"tolerance", "nan", "tolerance"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        bob_mujoco_options o = bob_mujoco_default_options();
        err.msg[0] = 0;
        st = bob_mujoco_parse_option(&o, bad[k].name, bad[k].value, &err);
        CHECK(st == BOB_ERR_INPUT && strstr(err.msg, bad[k].text), "%s %s: status %d, '%s'",
              bad[k].name, bad[k].value, st, err.msg);
    }
    /* a time constant below twice the step: MuJoCo would silently change it */
    bob_mujoco_options o = bob_mujoco_default_options();
    o.solref[0] = 1e-3;
    st = bob_mujoco_check_options(&o, 1e-3, &err);
    CHECK(st == BOB_ERR_INPUT && strstr(err.msg, "twice the step"), "solref below 2 dt: %s",
          err.msg);
    CHECK(bob_mujoco_check_options(&o, 5e-4, &err) == BOB_OK, "solref 2 dt accepted: %s", err.msg);
    bob_initial_free(&init);
    bob_model_free(m);
}

int main(void)
{
    if (!bob_mujoco_available()) {
        printf("SKIP: bobsim was built without MuJoCo (install libmujoco-dev and rebuild)\n");
        return 77;
    }
    pendulum();
    bike(1);
    bike(0);
    fourbar();
    export_reload("models/single_pivot.yaml", 1);
    export_reload("models/slider_crank.yaml", 0); /* slide joints, a slide root */
    slider_crank();
    rotating_collar();
    slider_loop();
    bad_settings();
    return test_finish("test_mujoco");
}
