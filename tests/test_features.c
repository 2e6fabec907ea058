/* The 0.2 features against independent references.
 *
 * Physics checked:
 * - ALI3-P against the R-matrix method on the single-pivot bike over a crank revolution:
 *   the road's normal loads on both wheels and the reaction torques of both angle
 *   relations (the gear and the crank pair) agree step by step to 1e-3 of their range;
 *   ALI3-P's Newton iterations on this reference case (1 ms, 700 steps), ALI3-P4's (100
 *   steps) and ALI3-P's on A02 (N = 2) through its flat positions (2 s, where the penalty
 *   is raised) stay within 2 of the recorded counts (a flipped geometric stiffness, a
 *   smaller penalty, a coarser predictor, a loosened tolerance or a boost of beta alone
 *   changes them by 5 to thousands);
 * - the loader: a point mass on a body with its own mass and centre of mass moves the
 *   centre to the mass-weighted mean and adds both parallel-axis terms; parts combine
 *   with the parallel-axis theorem; a gyration radius r gives m r^2;
 * - an initial velocity on a driven mechanism (a pendulum hanging from a driven crank):
 *   the named component is met exactly, the crank's share (its point's 0.1 w upwards)
 *   included, and the rest follows
 *   the constraints (the pendulum's rod keeps its length: (v_P - v_C) . (P - C) = 0);
 * - the angle of a vector between points on two bodies, measured from a third body (the
 *   double pendulum's tip O->P2 relative to bar 1, whose length changes): a run in that
 *   angle as an independent coordinate follows the run in the bars' absolute angles to
 *   2e-5 m over 1 s (its gamma term: the relative angle's second derivative);
 * - benchmark digits: -log10 of the worst relative error of the references, exactly, on
 *   every benchmark problem; the energy balance (trapezoidal work) of Andrews' mechanism
 *   falls more than 3 x when the step halves (second order).
 */
#include "backend.h"
#include "benchmark.h"
#include "mechanics.h"
#include "model_file.h"
#include "natural.h"
#include "run.h"
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Newton iterations recorded on the reference cases (within 2: a wrong tangent or penalty
 * moves them by 5 to thousands; the single pivot's re-recorded on its re-identified bike,
 * bobsim 0.3, and again when the assembly's minimum-norm corrections came from a Cholesky
 * factorization instead of an SVD: the equilibrium then moved by one rounding unit,
 * 4.4e-16 m, and the counts from 3490 and 1575, as a stopping test met at its threshold in
 * a few steps is on either side of it) */
#define ALI3P_RECORDED_ITERATIONS 3515L
#define ALI3P4_RECORDED_ITERATIONS 1580L
#define ALI3P_A02_RECORDED_ITERATIONS 6854L

/* Loads model text written to a temporary file. */
static bob_model *load_text(const char *text)
{
    char path[] = "/tmp/bobsim_featXXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return NULL;
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
    bob_model *m = NULL;
    bob_error err = {0};
    bob_load_options lo = bob_default_load_options();
    if (bob_model_load(path, &lo, &m, &err) != BOB_OK) CHECK(0, "model does not load: %s", err.msg);
    unlink(path);
    return m;
}

static int point_of(const bob_model *m, const char *name)
{
    for (int p = 0; p < m->npoints; p++)
        if (strcmp(m->points[p].name, name) == 0) return p;
    return -1;
}

/* ---- ALI3-P against the R-matrix method ------------------------------------------- */

static void ali3p_reactions(void)
{
    bob_model *m = test_load("models/single_pivot.yaml", 1, NULL, 0);
    bob_initial eq;
    bob_error err = {0};
    if (bob_natural_equilibrium(m, &eq, &err) != BOB_OK) {
        CHECK(0, "bike equilibrium: %s", err.msg);
        bob_model_free(m);
        return;
    }
    const double dt = 1e-3;
    const int steps = 700;
    void *ra = NULL, *al = NULL;
    CHECK(bob_backend_rmatrix.create(m, &eq, dt, &ra, &err) == BOB_OK, "R-matrix: %s", err.msg);
    CHECK(bob_backend_ali3p.create(m, &eq, dt, &al, &err) == BOB_OK, "ALI3-P: %s", err.msg);
    double dw = 0, dl = 0, wrange = 0, lrange = 0;
    int ok = ra && al;
    for (int k = 0; ok && k < steps; k++) {
        if (bob_backend_rmatrix.step(ra, &err) != BOB_OK || bob_backend_ali3p.step(al, &err) != BOB_OK) {
            CHECK(0, "step %d: %s", k, err.msg);
            ok = 0;
            break;
        }
        bob_backend_state a, b;
        bob_backend_rmatrix.state(ra, &a);
        bob_backend_ali3p.state(al, &b);
        for (int w = 0; w < m->nwheels; w++) {
            dw = fmax(dw, fabs(a.wheel_load[w] - b.wheel_load[w]));
            wrange = fmax(wrange, fabs(a.wheel_load[w]));
        }
        for (int l = 0; l < m->nlinks; l++) {
            dl = fmax(dl, fabs(a.link_torque[l] - b.link_torque[l]));
            lrange = fmax(lrange, fabs(a.link_torque[l]));
        }
    }
    bob_solver_stats st = {0};
    if (al) bob_backend_ali3p.stats(al, &st);
    printf("ALI3-P vs R-matrix over %d steps: wheel loads %.3g N (of %.1f N), link torques %.3g N "
           "m (of %.1f N m); ALI3-P Newton iterations %ld\n",
           steps, dw, wrange, dl, lrange, st.newton_iterations);
    CHECK(ok && m->nwheels == 2 && m->nlinks == 2, "the bike has 2 wheels and 2 angle relations");
    CHECK(dw <= 1e-3 * wrange, "wheel loads differ by %g N", dw);
    CHECK(dl <= 1e-3 * lrange, "link torques differ by %g N m", dl);
    /* the recorded count of this case (1 ms, 700 steps from static equilibrium) */
    const long recorded = ALI3P_RECORDED_ITERATIONS;
    CHECK(labs(st.newton_iterations - recorded) <= 2,
          "ALI3-P Newton iterations %ld, recorded %ld", st.newton_iterations, recorded);
    if (ra) bob_backend_rmatrix.destroy(ra);
    if (al) bob_backend_ali3p.destroy(al);
    /* the triple jump (ALI3-P4, sub-steps of g dt with the penalty alpha0 / g^2) */
    void *a4 = NULL;
    long it4 = -1;
    if (bob_backend_ali3p4.create(m, &eq, dt, &a4, &err) == BOB_OK) {
        for (int k = 0; k < 100; k++)
            if (bob_backend_ali3p4.step(a4, &err) != BOB_OK) {
                CHECK(0, "ALI3-P4 step %d: %s", k, err.msg);
                break;
            }
        bob_backend_ali3p4.stats(a4, &st);
        it4 = st.newton_iterations;
        bob_backend_ali3p4.destroy(a4);
    } else {
        CHECK(0, "ALI3-P4: %s", err.msg);
    }
    printf("ALI3-P4, 100 steps: %ld Newton iterations\n", it4);
    CHECK(labs(it4 - ALI3P4_RECORDED_ITERATIONS) <= 2, "ALI3-P4 Newton iterations %ld, recorded %ld",
          it4, ALI3P4_RECORDED_ITERATIONS);
    bob_initial_free(&eq);
    bob_model_free(m);

    /* A02 (N = 2) passes flat, singular positions, where the penalty is raised */
    m = test_load("models/benchmarks/A02_nfourbar_N2.yaml", -1, NULL, 0);
    bob_initial init;
    long ita = -1;
    if (bob_natural_assemble(m, &init, &err) == BOB_OK &&
        bob_natural_set_velocities(m, &init, &err) == BOB_OK &&
        bob_backend_ali3p.create(m, &init, 1e-3, &al, &err) == BOB_OK) {
        for (int k = 0; k < 2000; k++)
            if (bob_backend_ali3p.step(al, &err) != BOB_OK) {
                CHECK(0, "A02 step %d: %s", k, err.msg);
                break;
            }
        bob_backend_ali3p.stats(al, &st);
        ita = st.newton_iterations;
        bob_backend_ali3p.destroy(al);
        bob_initial_free(&init);
    } else {
        CHECK(0, "A02 on ALI3-P: %s", err.msg);
    }
    printf("ALI3-P on A02 (N = 2), 2000 steps of 1 ms: %ld Newton iterations\n", ita);
    CHECK(labs(ita - ALI3P_A02_RECORDED_ITERATIONS) <= 2, "A02 Newton iterations %ld, recorded %ld",
          ita, ALI3P_A02_RECORDED_ITERATIONS);
    bob_model_free(m);
}

/* ---- the loader's masses ------------------------------------------------------------- */

static void loader_masses(void)
{
    /* a bar O-P of its own mass 2 kg, centre of mass (0.1, 0.05) and inertia 0.03 kg m^2 in
     * its frame, and 0.5 kg at P (0.4 m along its axis) */
    bob_model *m = load_text("name: point mass\n"
                             "gravity: {g: 9.81, grade_percent: 0}\n"
                             "points:\n"
                             "  O: {at: [0, 0], fixed: true}\n"
                             "  P: {at: [0.4, 0], mass: 0.5}\n"
                             "bodies:\n"
                             "  bar: {points: [O, P], mass: 2, com: [0.1, 0.05], inertia: 0.03}\n"
                             "  arm: {points: [O, P], parts: [{mass: 1, com: [0.1, 0], inertia: "
                             "0.002}, {mass: 3, com: [0.3, 0.1], gyration: 0.05}]}\n"
                             "coordinates:\n"
                             "  phi: {angle: [O, P]}\n");
    if (!m) return;
    const bob_body *b = &m->bodies[0];
    int k = b->point[0] == point_of(m, "P") ? 0 : 1;
    double px = b->local[k][0], py = b->local[k][1];
    double M = 2.5, cx = (2 * 0.1 + 0.5 * px) / M, cy = (2 * 0.05 + 0.5 * py) / M;
    double I = 0.03 + 2 * (pow(0.1 - cx, 2) + pow(0.05 - cy, 2)) +
               0.5 * (pow(px - cx, 2) + pow(py - cy, 2));
    CHECK_NEAR(b->mass, M, 1e-12, "body + point mass");
    CHECK_NEAR(b->com[0], cx, 1e-12, "centre of mass x");
    CHECK_NEAR(b->com[1], cy, 1e-12, "centre of mass y");
    CHECK_NEAR(b->inertia, I, 1e-12, "inertia about the new centre (both parallel-axis terms)");
    /* parts: 1 kg at (0.1, 0) with 0.002, 3 kg at (0.3, 0.1) with 3 x 0.05^2 */
    const bob_body *a = &m->bodies[1];
    double ax = (0.1 + 3 * 0.3) / 4, ay = (3 * 0.1) / 4;
    double Ia = 0.002 + 1 * (pow(0.1 - ax, 2) + ay * ay) + 3 * 0.05 * 0.05 +
                3 * (pow(0.3 - ax, 2) + pow(0.1 - ay, 2));
    CHECK_NEAR(a->mass, 4.0, 1e-12, "parts' mass");
    CHECK_NEAR(a->com[0], ax, 1e-12, "parts' centre x");
    CHECK_NEAR(a->com[1], ay, 1e-12, "parts' centre y");
    CHECK_NEAR(a->inertia, Ia, 1e-12, "parts' inertia (gyration m r^2, parallel axes)");
    bob_model_free(m);
}

/* ---- an initial velocity on a driven mechanism ---------------------------------------- */

static void driven_initial_velocity(void)
{
    bob_model *m = load_text("name: pendulum on a driven crank\n"
                             "gravity: {g: 9.81, grade_percent: 0}\n"
                             "points:\n"
                             "  O: {at: [0, 0], fixed: true}\n"
                             "  C: [0.1, 0]\n"
                             "  P: [-0.2, -0.4]\n"
                             "bodies:\n"
                             "  crank: {points: [O, C], length: 0.1, mass: 0.2}\n"
                             "  rod: {points: [C, P], length: 0.5, mass: 1}\n"
                             "coordinates:\n"
                             "  psi: {angle: [O, C]}\n"
                             "  phi: {angle: [C, P]}\n"
                             "driver: {coordinate: psi, cadence_rpm: 120}\n"
                             "start: assembled\n"
                             "initial_velocity: {P.y: 0.3}\n");
    if (!m) return;
    bob_initial init;
    bob_error err = {0};
    CHECK(bob_natural_assemble(m, &init, &err) == BOB_OK, "%s", err.msg);
    CHECK(bob_natural_set_velocities(m, &init, &err) == BOB_OK, "%s", err.msg);
    int c = point_of(m, "C"), p = point_of(m, "P");
    double w = 120 * 2 * M_PI / 60; /* the crank: C moves at w x (C - O) = (0, 0.1 w) */
    CHECK_NEAR(init.vel[2 * c], 0.0, 1e-12, "C's x velocity from the driver");
    CHECK_NEAR(init.vel[2 * c + 1], 0.1 * w, 1e-12, "C's y velocity from the driver");
    CHECK_NEAR(init.vel[2 * p + 1], 0.3, 1e-12, "P.y as asked, the driver's share included");
    double along = (init.vel[2 * p] - init.vel[2 * c]) * (init.pos[2 * p] - init.pos[2 * c]) +
                   (init.vel[2 * p + 1] - init.vel[2 * c + 1]) * (init.pos[2 * p + 1] - init.pos[2 * c + 1]);
    CHECK(fabs(along) < 1e-12, "the rod stretches: %g", along);
    CHECK(init.velocity_removed < 1e-12, "velocity removed %g", init.velocity_removed);
    bob_initial_free(&init);
    bob_model_free(m);
    /* asking more than the mechanism can do: the rest is reported as removed */
    m = load_text("name: pendulum on a driven crank\n"
                  "gravity: {g: 9.81, grade_percent: 0}\n"
                  "points:\n"
                  "  O: {at: [0, 0], fixed: true}\n"
                  "  C: [0.1, 0]\n"
                  "  P: [0.1, -0.5]\n"
                  "bodies:\n"
                  "  crank: {points: [O, C], length: 0.1, mass: 0.2}\n"
                  "  rod: {points: [C, P], length: 0.5, mass: 1}\n"
                  "coordinates:\n"
                  "  psi: {angle: [O, C]}\n"
                  "  phi: {angle: [C, P]}\n"
                  "driver: {coordinate: psi, cadence_rpm: 120}\n"
                  "start: assembled\n"
                  "initial_velocity: {C.x: 0.5}\n");
    if (!m) return;
    CHECK(bob_natural_assemble(m, &init, &err) == BOB_OK, "%s", err.msg);
    CHECK(bob_natural_set_velocities(m, &init, &err) == BOB_OK, "%s", err.msg);
    CHECK_NEAR(init.velocity_removed, 0.5, 1e-12, "the driven crank's C.x cannot be 0.5 m/s");
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- the angle of a vector between points on two bodies, from a third ---------------- */

static const char *double_pendulum_text(const char *independent)
{
    static char text[2048];
    snprintf(text, sizeof text,
             "name: double pendulum\n"
             "gravity: {g: 9.81, grade_percent: 0}\n"
             "points:\n"
             "  O: {at: [0, 0], fixed: true}\n"
             "  P1: [0.70710678118654752, -0.70710678118654752]\n"
             "  P2: [1.70710678118654752, -0.70710678118654752]\n"
             "bodies:\n"
             "  bar1: {points: [O, P1], length: 1.0, density: 1.0}\n"
             "  bar2: {points: [P1, P2], length: 1.0, density: 1.0}\n"
             "coordinates:\n"
             "  phi1: {angle: [O, P1]}\n"
             "  phi2: {angle: [P1, P2]}\n"
             "  tip: {angle: [O, P2], relative_to: bar1}\n"
             "independent: [%s]\n"
             "start: assembled\n",
             independent);
    return text;
}

static void two_body_angle(void)
{
    double end[2][2];
    for (int k = 0; k < 2; k++) {
        bob_model *m = load_text(double_pendulum_text(k ? "phi1, tip" : "phi1, phi2"));
        if (!m) return;
        bob_run_options o = bob_default_run_options();
        o.backend = &bob_backend_rmatrix;
        o.dt = 1e-3;
        o.duration = 1.0;
        bob_run r;
        bob_error err = {0};
        if (bob_simulate(m, &o, &r, &err) != BOB_OK) {
            CHECK(0, "double pendulum in %s: %s", k ? "(phi1, tip)" : "(phi1, phi2)", err.msg);
            bob_model_free(m);
            return;
        }
        int p2 = point_of(m, "P2");
        end[k][0] = r.final_pos[2 * p2];
        end[k][1] = r.final_pos[2 * p2 + 1];
        bob_run_free(&r);
        bob_model_free(m);
    }
    double d = hypot(end[0][0] - end[1][0], end[0][1] - end[1][1]);
    printf("double pendulum tip after 1 s: (%.6f, %.6f) in the bars' angles, (%.6f, %.6f) in the "
           "tip's angle from bar 1: %.2g m apart\n",
           end[0][0], end[0][1], end[1][0], end[1][1], d);
    CHECK(d < 2e-5, "the two coordinate choices part by %g m", d);
}

/* ---- a slider on a moving guide ------------------------------------------------------ */

/* A carriage sliding without friction on a swinging bar, along a line through two of the
 * bar's points, neither of them the pivot: nothing dissipates and nothing drives, so the
 * energy stays at its initial value to the integrator's error (6e-4 J over 1 s at 1 ms,
 * with up to 33 J of kinetic energy: held to 1e-4 of that); the carriage's point stays on
 * its line. */
static void slider_on_moving_guide(void)
{
    bob_model *m = load_text("name: carriage on a swinging bar\n"
                             "gravity: {g: 9.81, grade_percent: 0}\n"
                             "points:\n"
                             "  O: {at: [0, 0], fixed: true}\n"
                             "  A: [0.2, 0]\n"
                             "  B: [1.0, 0]\n"
                             "  S: [0.5, 0]\n"
                             "  T: [0.6, 0]\n"
                             "bodies:\n"
                             "  bar: {points: [O, A, B], mass: 1, com: [0.5, 0], inertia: 0.1}\n"
                             "  carriage: {points: [S, T], mass: 0.5, inertia: 0.01}\n"
                             "sliders:\n"
                             "  rail: {body: carriage, point: S, guide: bar, line: [A, B]}\n"
                             "coordinates:\n"
                             "  phi: {angle: [O, B]}\n"
                             "start: assembled\n");
    if (!m) return;
    bob_run_options o = bob_default_run_options();
    o.backend = &bob_backend_rmatrix;
    o.dt = 1e-3;
    o.duration = 1.0;
    o.keep_states = 1;
    bob_run r;
    bob_error err = {0};
    if (bob_simulate(m, &o, &r, &err) != BOB_OK) {
        CHECK(0, "carriage on a swinging bar: %s", err.msg);
        bob_model_free(m);
        return;
    }
    int np = m->npoints, a = point_of(m, "A"), b = point_of(m, "B"), sp = point_of(m, "S");
    double e0 = 0, drift = 0, off = 0, swing = 0;
    for (int i = 0; i < r.nsamples; i++) {
        const double *pos = r.states + (size_t)i * 4 * np, *vel = pos + 2 * np;
        bob_energy e = bob_energy_eval(m, pos, vel, r.samples[i].t);
        double total = e.kinetic + e.gravity + e.spring;
        if (i == 0) e0 = total;
        drift = fmax(drift, fabs(total - e0));
        swing = fmax(swing, e.kinetic);
        double ux = pos[2 * b] - pos[2 * a], uy = pos[2 * b + 1] - pos[2 * a + 1];
        double wx = pos[2 * sp] - pos[2 * a], wy = pos[2 * sp + 1] - pos[2 * a + 1];
        off = fmax(off, fabs(ux * wy - uy * wx) / hypot(ux, uy));
    }
    printf("carriage on a swinging bar, 1 s: energy drift %.3g J (kinetic energy up to %.3g J), "
           "off the line %.3g m\n",
           drift, swing, off);
    CHECK(swing > 1, "the bar hardly swings: %g J", swing);
    CHECK(drift < 1e-4 * swing, "energy drift %g J of %g J", drift, swing);
    CHECK(off < 1e-9, "the carriage leaves its line by %g m", off);
    bob_run_free(&r);
    bob_model_free(m);
}

/* ---- benchmark digits ---------------------------------------------------------------- */

static void benchmark_digits(void)
{
    const char *files[] = {"models/benchmarks/A01_simple_pendulum.yaml",
                           "models/benchmarks/A02_nfourbar_N2.yaml",
                           "models/benchmarks/A03_andrews.yaml"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        bob_model *m = test_load(files[i], -1, NULL, 0);
        bob_bench_result r;
        bob_error err = {0};
        if (bob_benchmark_run(m, &bob_backend_natural, m->benchmark.dt, &r, &err) != BOB_OK) {
            CHECK(0, "%s: %s", files[i], err.msg);
            bob_model_free(m);
            continue;
        }
        double worst = 0;
        for (int k = 0; k < m->benchmark.nref; k++) {
            const bob_reference *ref = &m->benchmark.ref[k];
            CHECK_NEAR(r.error[k], r.value[k] - ref->value, 0.0, "error = value - reference");
            worst = fmax(worst, fabs(r.value[k] - ref->value) / fmax(fabs(ref->value), 1e-3));
        }
        double digits = fmin(16, -log10(worst));
        printf("%s: %d references, digits %.6f, -log10(worst relative error) %.6f; energy balance "
               "%.3g J of %.3g J\n",
               files[i], m->benchmark.nref, r.digits, digits, r.energy_drift, r.energy_scale);
        CHECK(r.digits == digits, "%s: digits %.17g, -log10 of the worst %.17g", files[i],
              r.digits, digits);
        CHECK(r.digits > 2, "%s: %.2f digits", files[i], r.digits);
        if (i == 2) { /* the energy balance (trapezoidal work) is second order */
            bob_bench_result h;
            if (bob_benchmark_run(m, &bob_backend_natural, m->benchmark.dt / 2, &h, &err) == BOB_OK) {
                printf("  energy balance at dt / 2: %.3g J (ratio %.2f)\n", h.energy_drift,
                       r.energy_drift / h.energy_drift);
                CHECK(r.energy_drift / h.energy_drift > 3, "energy balance falls %.2f x at dt / 2",
                      r.energy_drift / h.energy_drift);
            } else {
                CHECK(0, "%s at dt / 2: %s", files[i], err.msg);
            }
        }
        bob_model_free(m);
    }
}

int main(void)
{
    ali3p_reactions();
    loader_masses();
    driven_initial_velocity();
    two_body_angle();
    slider_on_moving_guide();
    benchmark_digits();
    return test_finish("test_features");
}
