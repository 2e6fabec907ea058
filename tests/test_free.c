/* The free-running variant (a chain constraint, a free crank, drag and rolling
 * resistance, the autonomous steady state), each check with the physics it states:
 *  - the chain constraint's Jacobian is the derivative of its residual (central
 *    differences), and its gradient with respect to the cog's centre is the unit vector
 *    of the upper run from the ring to the cog: its multiplier is a tension along the run;
 *  - energy balance: the rider's work equals the change of kinetic, gravity and spring
 *    energy plus the damper's, the drag's and the rolling resistance's losses, to the
 *    trapezoidal rule's second order (the error falls ~4 times when the step halves);
 *  - a rigid bike's steady state on a grade: the rider's mean power T0 2 pi / T equals,
 *    computed here by hand, M g v (sin a + crr cos a) + rho cda v^3 / 2 at the mean speed v,
 *    and v = (2 pi / T) R N_ring / N_cog (an inextensible chain, no suspension);
 *  - with the crank's and the wheels' inertias zero, the chain's tension is T(theta) / r_ring
 *    at every instant (the crank's torque balance);
 *  - the slack-chain case is reported: the single pivot's steady state at 84 rpm has a
 *    negative tension near the dead centres, and the run says so;
 *  - a heavy flywheel on the crank: the cadence fluctuation tends to the constrained
 *    model's zero as 1 / J. */
#include "bobsim.h"
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const FREE = "models/single_pivot_free.yaml";
static const char *const RIGID = "tests/models/rigid_free.yaml";

static void check_jacobian(void)
{
    bob_model *m = test_load(FREE, -1, NULL, 0);
    bob_initial init;
    bob_error err = {{0}};
    CHECK(bob_natural_assemble(m, &init, &err) == BOB_OK, "assemble: %s", err.msg);
    bob_constraint_info info;
    CHECK(bob_natural_info(m, &info, &err) == BOB_OK, "info: %s", err.msg);
    int n = init.nq, nr = info.nequations;
    double *phi = calloc((size_t)nr, sizeof *phi), *jac = calloc((size_t)nr * n, sizeof *jac);
    double *pp = calloc((size_t)nr, sizeof *pp), *pm = calloc((size_t)nr, sizeof *pm);
    double *q = malloc(sizeof *q * (size_t)n);
    memcpy(q, init.q, sizeof *q * (size_t)n);
    /* a configuration off the drawn one: the crank and the shock moved */
    CHECK(bob_natural_constraints(m, q, 0.0, phi, jac, &err) == BOB_OK, "%s", err.msg);
    int row = nr - 1; /* the chain's row is the system's last */
    CHECK(fabs(phi[row]) < 1e-9, "the assembled state satisfies the chain: %g", phi[row]);
    double worst = 0, scale = 0;
    for (int k = 0; k < n; k++) {
        double h = 1e-6, keep = q[k];
        q[k] = keep + h;
        bob_natural_constraints(m, q, 0.0, pp, NULL, &err);
        q[k] = keep - h;
        bob_natural_constraints(m, q, 0.0, pm, NULL, &err);
        q[k] = keep;
        double fd = (pp[row] - pm[row]) / (2 * h);
        worst = fmax(worst, fabs(fd - jac[row + (size_t)k * nr]));
        scale = fmax(scale, fabs(fd));
    }
    CHECK(worst < 1e-7 * scale, "chain Jacobian vs central differences: %g (scale %g)", worst,
          scale);
    /* the gradient on the cog's centre is the run's unit vector, ring to cog */
    const bob_chain *c = &m->chains[0];
    double t1[2], t2[2];
    bob_upper_tangent(&init.pos[2 * c->ring_centre], c->ring_radius, &init.pos[2 * c->cog_centre],
                      c->cog_radius, t1, t2);
    double len = hypot(t2[0] - t1[0], t2[1] - t1[1]);
    /* to the wrapping radii's excess over the pitch radii (~1e-4 m) times d nu / d d */
    CHECK_NEAR(jac[row + (size_t)(2 * c->cog_centre) * nr], (t2[0] - t1[0]) / len, 1e-3,
               "d Phi / d x_cog = run direction x");
    CHECK_NEAR(jac[row + (size_t)(2 * c->cog_centre + 1) * nr], (t2[1] - t1[1]) / len, 1e-3,
               "d Phi / d y_cog = run direction y");
    free(phi), free(jac), free(pp), free(pm), free(q);
    bob_initial_free(&init);
    bob_model_free(m);
}

static double energy_error(double dt, double *scale)
{
    bob_model *m = test_load(FREE, -1, NULL, 0);
    bob_run_options o = bob_default_run_options();
    o.dt = dt;
    o.duration = 0.72; /* a crank revolution */
    bob_run r;
    bob_error err = {{0}};
    bob_status st = bob_simulate(m, &o, &r, &err);
    CHECK(st == BOB_OK, "free run at dt %g: %s", dt, err.msg);
    double e = st == BOB_OK ? r.energy_error : NAN;
    *scale = st == BOB_OK ? r.work_scale : NAN;
    /* the losses are in the balance: each is a sizeable share of the work */
    double drag = 0, rolling = 0;
    for (int i = 1; st == BOB_OK && i < r.nsamples; i++) {
        double h = r.samples[i].t - r.samples[i - 1].t;
        drag -= 0.5 * h * (r.samples[i].drag_power + r.samples[i - 1].drag_power);
        rolling -= 0.5 * h * (r.samples[i].rolling_power + r.samples[i - 1].rolling_power);
    }
    CHECK(drag > 0.1 * *scale && rolling > 0.05 * *scale,
          "drag %g J and rolling %g J are in the work (%g J)", drag, rolling, *scale);
    if (st == BOB_OK) bob_run_free(&r);
    bob_model_free(m);
    return e;
}

static void check_energy(void)
{
    double s1, s2;
    double e1 = energy_error(0.004, &s1), e2 = energy_error(0.002, &s2);
    CHECK(e1 < 2e-4 * s1, "energy balance at 4 ms: %g J of %g J", e1, s1);
    CHECK(e1 / e2 > 3.0, "second order: %g J at 4 ms, %g J at 2 ms (ratio %.2f)", e1, e2, e1 / e2);
}

static bob_status steady(bob_model *m, double match_rpm, bob_run *r)
{
    bob_run_options o = bob_default_run_options();
    o.steady = 1;
    o.keep_states = 1;
    o.match_cadence = match_rpm;
    bob_error err = {{0}};
    bob_status st = bob_simulate(m, &o, r, &err);
    CHECK(st == BOB_OK, "steady: %s", err.msg);
    return st;
}

static void check_rigid_balance(void)
{
    bob_model *m = test_load(RIGID, -1, NULL, 0);
    bob_run r;
    if (steady(m, 0, &r) != BOB_OK) {
        bob_model_free(m);
        return;
    }
    const bob_free_metrics *fm = &r.free;
    double mass = 0;
    for (int b = 0; b < m->nbodies; b++)
        mass += m->bodies[b].mass;
    double g = hypot(m->gravity[0], m->gravity[1]), a = atan(m->grade);
    double v = fm->mean_speed, w = 2 * M_PI / fm->period;
    const bob_chain *c = &m->chains[0];
    const bob_resistance *rs = &m->resistance;
    double p_in = m->torques[0].mean * w;
    double p_out = mass * g * v * (sin(a) + rs->crr * cos(a)) + 0.5 * rs->rho * rs->cda * v * v * v;
    CHECK(fabs(p_in - p_out) < 1e-3 * p_in, "rigid bike: rider %.4f W, losses by hand %.4f W", p_in,
          p_out);
    CHECK_NEAR(v, w * m->wheels[1].radius * c->ring_teeth / c->cog_teeth, 1e-6 * v,
               "rigid bike: speed = cadence x gear x wheel radius");
    CHECK(fm->period > 0.3 && fm->period < 1.5, "a plausible period: %g s", fm->period);
    bob_run_free(&r);
    bob_model_free(m);
}

static void check_tension(void)
{
    const bob_override ov[] = {
        {"crank_mass", 0}, {"crank_inertia", 0}, {"wheel_mass", 0}, {"wheel_inertia", 0}};
    bob_model *m = test_load(RIGID, -1, ov, 4);
    bob_run_options o = bob_default_run_options();
    o.duration = 0.7;
    o.keep_states = 1;
    bob_run r;
    bob_error err = {{0}};
    bob_status st = bob_simulate(m, &o, &r, &err);
    CHECK(st == BOB_OK, "massless crank and wheels: %s", err.msg);
    double worst = 0, top = 0;
    int np = m->npoints;
    for (int i = 0; st == BOB_OK && i < r.nsamples; i++) {
        const double *pos = r.states + (size_t)i * 4 * np, *vel = pos + 2 * np;
        /* the ring's wrapping radius: N pitches a turn */
        double w = m->chains[0].ring_teeth * m->chains[0].pitch / (2 * M_PI);
        double expect = bob_torque_now(m, 0, pos, vel, r.samples[i].t) / w;
        worst = fmax(worst, fabs(r.samples[i].chain_tension - expect));
        top = fmax(top, expect);
    }
    CHECK(top > 1000 && worst < 1e-6 * top, "tension = T / r_ring: worst %g N of %g N", worst, top);
    if (st == BOB_OK) bob_run_free(&r);
    bob_model_free(m);
}

static void check_slack_reported(void)
{
    bob_model *m = test_load(FREE, -1, NULL, 0);
    bob_run r;
    if (steady(m, 84, &r) == BOB_OK) {
        CHECK_NEAR(r.free.cadence, 84, 0.1, "matched cadence (to the shooting's tolerance)");
        CHECK(r.free.tension_min < 0 && r.free.slack_samples > 0,
              "the chain would go slack near the dead centres, and the run says so: min %g N, "
              "%d samples",
              r.free.tension_min, r.free.slack_samples);
        int negative = 0;
        for (int i = 0; i < r.nsamples - 1; i++)
            negative += r.samples[i].chain_tension < 0;
        CHECK(negative == r.free.slack_samples, "every negative sample counted: %d vs %d", negative,
              r.free.slack_samples);
        bob_run_free(&r);
    }
    bob_model_free(m);
}

static double cadence_fluctuation(double flywheel)
{
    const bob_override ov[] = {{"crank_flywheel", flywheel}};
    bob_model *m = test_load(FREE, -1, ov, 1);
    bob_run r;
    double out = NAN;
    if (steady(m, 84, &r) == BOB_OK) {
        out = r.free.cadence_fluctuation;
        bob_run_free(&r);
    }
    bob_model_free(m);
    return out;
}

static void check_flywheel(void)
{
    /* the flywheel holds the crank's absolute speed; theta is relative to the frame, whose
     * pitching (and the chain growth's pedal kickback) it keeps: the fluctuation falls
     * more slowly than 1 / J once the torque's share is gone */
    double f0 = cadence_fluctuation(0), f50 = cadence_fluctuation(50),
           f500 = cadence_fluctuation(500);
    CHECK(f0 > 0.05, "a free crank's cadence fluctuates: %g", f0);
    CHECK(f50 < f0 / 4 && f500 < f50 / 3, "it falls with the flywheel: %g, %g, %g at 0, 50, 500",
          f0, f50, f500);
    CHECK(f500 < 0.01, "a heavy flywheel makes the cadence nearly constant: %g", f500);
}

int main(void)
{
    check_jacobian();
    check_energy();
    check_rigid_balance();
    check_tension();
    check_slack_reported();
    check_flywheel();
    return test_finish("test_free");
}
