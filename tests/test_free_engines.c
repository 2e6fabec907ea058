/* The free-running variant (a free crank, the chain as a constraint, drag and rolling
 * resistance) on the ODE and MuJoCo engines, against the natural-coordinate solver and
 * against closed forms.
 *
 * Every run of the single pivot starts from the same state: the free-running model
 * assembled from its drawing (drawn at sag) with the shock's free length of the
 * constrained bike's statics (models/single_pivot.yaml, moving legs), and that bike's
 * velocities at 84 rpm (the hub at 8.796 rad/s x 38/14 x 0.33 m = 7.88 m/s, the crank's
 * rate) projected onto the free-running model's constraints. The runs are direct backend
 * loops (the same initial state on every engine, the loads of sim/mechanics.c applied by
 * each).
 *
 *  - Agreement (models/single_pivot_free.yaml: 6 % grade, drag, rolling resistance): ODE at
 *    its default step (1 ms) and MuJoCo at its own (0.5 ms) over 2 s (the bike slowing
 *    from 7.9 m/s: the rider's 370 W do not hold that speed on the grade), means over the
 *    last 0.5 s of the chain tension, the forward speed and the damper power. With a
 *    fixed gear (the chain two-sided, as the natural solver holds it) against the natural
 *    solver at 0.125 ms: tolerances 3x the agreement measured (printed by the test;
 *    docs/engines.md), ODE 6e-4 / 3e-5 / 2e-3, MuJoCo 2.5e-4 / 2e-5 / 3e-4, of the order of
 *    the engines' agreement on the constrained bike (test_ode.c, test_mujoco.c). With the
 *    freewheel (the model's own), which the two engines hold one-sided and the natural
 *    solver does not (it reports the negative tension instead), MuJoCo against ODE: each
 *    finds the release and the engagement within a step, so they differ at first order
 *    in the step (measured 3.7e-3, 5e-5 and 4.8e-3; tolerances 1.2e-2, 2e-4, 1.5e-2). A wrong
 *    sign or lever arm of the chain's row, a lagging tension or a missing resistance
 *    moves these by far more (a 2 % error of the row's gradient fails four checks).
 *  - compare (bob_compare_run) on the free-running model: a row per engine, each measured
 *    over its run's last crank revolution, its cadence near the start's 84 rpm and its
 *    speed, tension, damper power and cadence within 1e-3, 1e-2, 2e-2 and 2e-3 of the
 *    natural solver's.
 *  - Rigid bike (tests/models/rigid_free_bike.yaml: a hardtail, no legs, the crank of
 *    1e-3 kg and 1e-6 kg m^2, i.e. no inertia): the crank's torque balance leaves
 *    T(theta) = w_ring lambda, so the chain's tension equals T(theta) / w_ring at every
 *    sample (the rider's torque of the crank's current angle) on each engine, within
 *    1.2e-3 of the mean tension T0 / w_ring (w_ring = N p / (2 pi), the ring's wrapping
 *    radius in the chain relation, 0.1 % below its pitch radius; measured 2.1e-5 natural, 4.0e-4
 * ODE, 1.0e-4 MuJoCo: the engines' tension is a force of the step's start extrapolated to its end,
 *    while T changes by ~3 % of T0 per step). The chain is a fixed gear there: T >= 0
 *    never asks it to push, and MuJoCo cannot hold a freewheel on a crank without inertia
 *    (docs/engines.md).
 *  - Energy balance on each engine: E(t) - E(0) = the rider's work + the drag's and the
 *    rolling resistance's (negative) work - the damper's dissipation, the powers
 *    integrated by the trapezoidal rule, within 1e-3 of the largest work term over the
 *    run (ODE's and MuJoCo's schemes conserve it to their order; a resistance applied but
 *    not booked, or booked and not applied, breaks it by 10 % or more).
 *  - The slack case: downhill (-12 % grade, no pedalling torque) the wheel overruns the
 *    crank; with the freewheel ODE and MuJoCo report the chain slack (the flag set) for
 *    most of the run and never a negative tension, and the natural solver reports the
 *    negative tension it holds; with a fixed gear every engine's tension goes negative
 *    (the chain pushes) and is never reported slack.
 *
 * Without MuJoCo in the build its checks are skipped with a message (the ODE ones run).
 */
#include "compare.h"
#include "mechanics.h"
#include "model_file.h"
#include "mujoco_backend.h"
#include "natural.h"
#include "ode_backend.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The free model mf's start: assembled from its drawing (at sag) with the constrained
 * bike's statics' free length of the shock, and the constrained bike's hub speed and
 * crank rate at 84 rpm projected onto mf's constraints. */
static int free_start(bob_model *mf, bob_initial *init)
{
    bob_error err = {0};
    bob_model *mc = test_load("models/single_pivot.yaml", 0, NULL, 0);
    bob_initial eq = {0};
    if (bob_natural_equilibrium(mc, &eq, &err) != BOB_OK) {
        fprintf(stderr, "constrained equilibrium: %s\n", err.msg);
        bob_model_free(mc);
        return 0;
    }
    for (int k = 0; k < mf->nsprings && k < mc->nsprings; k++) {
        mf->springs[k].free_length = mc->springs[k].free_length;
        mf->springs[k].sag_length = 0;
    }
    /* the drawing is at sag: the free model assembled from it, with its own chain */
    bob_status st = bob_natural_assemble(mf, init, &err);
    int hub = mf->wheels[0].hub, theta = bob_model_find_coord(mf, "theta");
    int np = mf->npoints;
    mf->nvel = 2;
    mf->vel_q[0] = 2 * hub;
    mf->vel_value[0] = eq.vel[2 * hub];
    mf->vel_q[1] = 2 * np + theta;
    mf->vel_value[1] = eq.qd[2 * np + theta];
    if (st == BOB_OK) st = bob_natural_set_velocities(mf, init, &err);
    bob_initial_free(&eq);
    bob_model_free(mc);
    if (st != BOB_OK) fprintf(stderr, "free-running velocities: %s\n", err.msg);
    return st == BOB_OK;
}

/* What a run gives. */
typedef struct summary {
    double tension, speed, damper; /* means over the averaging window: N, m/s, W */
    double energy_error, work;     /* J: the largest balance error, the largest work term */
    double tension_error;          /* N: largest |lambda - T(theta) / r_ring| (rigid check) */
    double min_tension;            /* N */
    int slack_samples, samples;    /* samples reported slack, samples in all */
    double violation;              /* m: largest constraint residual */
} summary;

/* Runs be on m from init for duration s at step dt; means over the last window s. */
static int run(const bob_model *m, const bob_initial *init, const bob_backend_ops *be, double dt,
               double duration, double window, summary *out)
{
    memset(out, 0, sizeof *out);
    out->min_tension = INFINITY;
    bob_error err = {0};
    void *ctx = NULL;
    if (be->create(m, init, dt, &ctx, &err) != BOB_OK) {
        fprintf(stderr, "%s: %s\n", be->name, err.msg);
        return 0;
    }
    long n = lround(duration / dt), from = n - lround(window / dt);
    const bob_chain *ch = &m->chains[0]; /* the wrapping radius N p / (2 pi) */
    double r_ring = ch->ring_teeth ? ch->ring_teeth * ch->pitch / (2 * M_PI) : ch->ring_radius;
    int hub = m->wheels[0].hub, rider = m->chains[0].torque;
    double e0 = 0, work = 0, prev = 0, wrider = 0, wres = 0, wdamp = 0;
    double prev_parts[3] = {0, 0, 0};
    int ok = 1, navg = 0;
    for (long i = 0; i <= n; i++) {
        if (i > 0 && be->step(ctx, &err) != BOB_OK) {
            fprintf(stderr, "%s: %s\n", be->name, err.msg);
            ok = 0;
            break;
        }
        bob_backend_state st;
        be->state(ctx, &st);
        bob_energy e = bob_energy_eval(m, st.pos, st.vel, st.t);
        double drag, rolling;
        bob_resistance_power(m, st.pos, st.vel, st.wheel_load, &drag, &rolling);
        double parts[3] = {e.applied_power + st.driver_power, drag + rolling, -e.damper_power};
        double p = parts[0] + parts[1] + parts[2], energy = e.kinetic + e.gravity + e.spring;
        if (i == 0) {
            e0 = energy;
        } else {
            work += 0.5 * dt * (p + prev);
            wrider += 0.5 * dt * (parts[0] + prev_parts[0]);
            wres += 0.5 * dt * (parts[1] + prev_parts[1]);
            wdamp += 0.5 * dt * (parts[2] + prev_parts[2]);
        }
        prev = p;
        memcpy(prev_parts, parts, sizeof parts);
        out->energy_error = fmax(out->energy_error, fabs(energy - e0 - work));
        out->work = fmax(out->work, fmax(fabs(wrider), fmax(fabs(wres), fabs(wdamp))));
        out->violation = fmax(out->violation, st.violation);
        double lambda = st.chain_tension ? st.chain_tension[0] : NAN;
        double torque = bob_torque_now(m, rider, st.pos, st.vel, st.t);
        out->tension_error =
            isnan(lambda) ? INFINITY : fmax(out->tension_error, fabs(lambda - torque / r_ring));
        out->min_tension = fmin(out->min_tension, lambda);
        out->slack_samples += st.chain_slack;
        out->samples++;
        if (i >= from) {
            out->tension += lambda;
            out->speed += st.vel[2 * hub];
            out->damper += e.damper_power;
            navg++;
        }
    }
    be->destroy(ctx);
    if (navg) {
        out->tension /= navg;
        out->speed /= navg;
        out->damper /= navg;
    }
    return ok;
}

static int have_mujoco(void)
{
    if (bob_mujoco_available()) return 1;
    printf("MuJoCo checks skipped: %s\n", bob_mujoco_absent_reason());
    return 0;
}

/* ---- the engines against the natural solver ---------------------------------------- */

/* Means of run a against b: tension, speed and damper power within tol[0..2]. */
static void agree(const char *what, const summary *a, const summary *b, const double tol[3])
{
    printf("%s: tension %.4f / %.4f N (%.2e), speed %.6f / %.6f m/s (%.2e), damper power "
           "%.5f / %.5f W (%.2e)\n",
           what, a->tension, b->tension, a->tension / b->tension - 1, a->speed, b->speed,
           a->speed / b->speed - 1, a->damper, b->damper, a->damper / b->damper - 1);
    CHECK(fabs(a->tension / b->tension - 1) < tol[0], "%s: tension %.4f vs %.4f N", what,
          a->tension, b->tension);
    CHECK(fabs(a->speed / b->speed - 1) < tol[1], "%s: speed %.6f vs %.6f m/s", what, a->speed,
          b->speed);
    CHECK(fabs(a->damper / b->damper - 1) < tol[2], "%s: damper power %.5f vs %.5f W", what,
          a->damper, b->damper);
}

static void agreement(void)
{
    const double duration = 2.0, window = 0.5;
    for (int freewheel = 0; freewheel <= 1; freewheel++) {
        bob_model *m = test_load("models/single_pivot_free.yaml", -1, NULL, 0);
        m->chains[0].freewheel = freewheel;
        bob_initial init = {0};
        if (!free_start(m, &init)) {
            CHECK(0, "free-running start");
            bob_model_free(m);
            return;
        }
        summary ref, ode, mj;
        int okr =
            !freewheel && run(m, &init, &bob_backend_natural, 1.25e-4, duration, window, &ref);
        CHECK(freewheel || okr, "natural run");
        int oko = run(m, &init, &bob_backend_ode, BOB_ODE_DEFAULT_DT, duration, window, &ode);
        CHECK(oko, "ODE run");
        int okm = have_mujoco() &&
                  run(m, &init, &bob_backend_mujoco, BOB_MUJOCO_DEFAULT_DT, duration, window, &mj);
        CHECK(okm || !bob_mujoco_available(), "MuJoCo run");
        if (!freewheel) {
            /* the same model on the three engines (3x the agreement measured) */
            if (okr && oko)
                agree("fixed gear, ODE at 1 ms against natural at 0.125 ms", &ode, &ref,
                      (double[3]){6e-4, 3e-5, 2e-3});
            if (okr && okm)
                agree("fixed gear, MuJoCo at 0.5 ms against natural", &mj, &ref,
                      (double[3]){2.5e-4, 2e-5, 3e-4});
        } else if (oko && okm) {
            /* the freewheel, engine against engine: each finds the release and the engagement
             * within a step (ODE's complementarity, MuJoCo's limit row made at the step's
             * start), so their tensions differ at first order in the step */
            agree("freewheel, MuJoCo at 0.5 ms against ODE at 1 ms", &mj, &ode,
                  (double[3]){1.2e-2, 2e-4, 1.5e-2});
            CHECK(ode.slack_samples > 0 && mj.slack_samples > 0,
                  "freewheel: the engines report slack (%d, %d samples)", ode.slack_samples,
                  mj.slack_samples);
        }
        /* the energy balance of each engine over the run */
        const summary *runs[2] = {&ode, &mj};
        const char *names[2] = {"ODE", "MuJoCo"};
        int ok[2] = {oko, okm};
        for (int b = 0; b < 2; b++) {
            if (!ok[b]) continue;
            printf("%s, %s: energy balance error %.3e of %.4g J, largest residual %.2e m\n",
                   freewheel ? "freewheel" : "fixed gear", names[b], runs[b]->energy_error,
                   runs[b]->work, runs[b]->violation);
            CHECK(runs[b]->work > 100 && runs[b]->energy_error < 1e-3 * runs[b]->work,
                  "%s: energy balance error %.3g of %.3g J", names[b], runs[b]->energy_error,
                  runs[b]->work);
        }
        bob_initial_free(&init);
        bob_model_free(m);
    }
}

/* ---- the rigid bike: tension = T / r_ring ------------------------------------------ */

static void rigid(void)
{
    bob_model *m = test_load("tests/models/rigid_free_bike.yaml", -1, NULL, 0);
    bob_initial init = {0};
    bob_error err = {0};
    if (bob_natural_assemble(m, &init, &err) != BOB_OK ||
        bob_natural_set_velocities(m, &init, &err) != BOB_OK) {
        CHECK(0, "rigid bike's start: %s", err.msg);
        bob_model_free(m);
        return;
    }
    const bob_chain *ch = &m->chains[0];
    double w_ring = ch->ring_teeth * ch->pitch / (2 * M_PI); /* m: the wrapping radius */
    double mean = m->torques[ch->torque].mean / w_ring;      /* N */
    const bob_backend_ops *be[3] = {&bob_backend_natural, &bob_backend_ode, &bob_backend_mujoco};
    double dts[3] = {1e-3, BOB_ODE_DEFAULT_DT, BOB_MUJOCO_DEFAULT_DT};
    for (int b = 0; b < 3; b++) {
        if (b == 2 && !have_mujoco()) break;
        summary s;
        int ok = run(m, &init, be[b], dts[b], 1.0, 0.5, &s);
        CHECK(ok, "rigid bike on %s", be[b]->name);
        if (!ok) continue;
        printf("rigid bike on %s: tension off T / r_ring by at most %.3e of T0 / r_ring = %.1f N "
               "(mean tension %.2f N, speed %.4f m/s)\n",
               be[b]->name, s.tension_error / mean, mean, s.tension, s.speed);
        CHECK(s.tension_error < 1.2e-3 * mean, "rigid bike on %s: tension off T / r_ring by %.3g N",
              be[b]->name, s.tension_error);
    }
    bob_initial_free(&init);
    bob_model_free(m);
}

/* ---- the slack chain ---------------------------------------------------------------- */

static void slack(void)
{
    bob_override ov[2] = {{"grade", -12}, {"torque", 0}};
    const bob_backend_ops *be[3] = {&bob_backend_natural, &bob_backend_ode, &bob_backend_mujoco};
    double dts[3] = {1e-3, BOB_ODE_DEFAULT_DT, BOB_MUJOCO_DEFAULT_DT};
    for (int freewheel = 1; freewheel >= 0; freewheel--) {
        bob_model *m = test_load("models/single_pivot_free.yaml", -1, ov, 2);
        m->chains[0].freewheel = freewheel;
        bob_initial init = {0};
        if (!free_start(m, &init)) {
            CHECK(0, "free-running start");
            bob_model_free(m);
            return;
        }
        for (int b = 0; b < 3; b++) {
            if (b == 2 && !have_mujoco()) break;
            summary s;
            int ok = run(m, &init, be[b], dts[b], 1.0, 0.5, &s);
            CHECK(ok, "downhill on %s", be[b]->name);
            if (!ok) continue;
            printf("downhill, %s, on %s: slack at %d of %d samples, smallest tension %.3g N\n",
                   freewheel ? "freewheel" : "fixed gear", be[b]->name, s.slack_samples, s.samples,
                   s.min_tension);
            if (freewheel && b == 0) {
                /* the natural solver keeps the row and reports the negative tension: the
                 * would-be slack is reported, not hidden */
                CHECK(s.min_tension < -1 || s.slack_samples > s.samples / 2,
                      "natural: the overrunning chain neither slack nor pushing (%.3g N)",
                      s.min_tension);
            } else if (freewheel) {
                CHECK(s.slack_samples > s.samples / 2,
                      "%s: the overrunning chain reported slack at only %d of %d samples",
                      be[b]->name, s.slack_samples, s.samples);
                CHECK(s.min_tension >= 0, "%s: a freewheeling chain pushed (%.3g N)", be[b]->name,
                      s.min_tension);
            } else {
                CHECK(s.slack_samples == 0, "%s: a fixed gear reported slack", be[b]->name);
                CHECK(s.min_tension < -1, "%s: the fixed gear's chain never pushed (%.3g N)",
                      be[b]->name, s.min_tension);
            }
        }
        bob_initial_free(&init);
        bob_model_free(m);
    }
}

/* ---- compare: the free-running rows ------------------------------------------------ */

static void compare_rows(void)
{
    bob_model *m = test_load("models/single_pivot_free.yaml", -1, NULL, 0);
    bob_compare_options co = bob_default_compare_options();
    double dts[1] = {1e-3};
    const bob_backend_ops *bes[3] = {&bob_backend_natural, &bob_backend_ode, &bob_backend_mujoco};
    co.dts = dts;
    co.ndts = 1;
    co.run.duration = 1.0;
    co.backends = bes;
    co.nbackends = bob_mujoco_available() ? 3 : 2;
    bob_compare c;
    bob_error err = {0};
    bob_status st = bob_compare_run(m, &co, &c, &err);
    CHECK(st == BOB_OK, "compare on the free-running bike: %s", err.msg);
    if (st == BOB_OK) {
        CHECK(c.free_running && c.nrows == co.nbackends, "compare: free-running rows");
        for (int i = 0; i < c.nrows; i++) {
            const bob_compare_row *r = &c.rows[i];
            CHECK(r->status == BOB_OK, "compare on %s: %s", r->backend, r->error);
            if (r->status != BOB_OK) continue;
            /* the last crank revolution of a 1 s run from 84 rpm: a cadence near it */
            CHECK(r->free.cadence > 70 && r->free.cadence < 90, "compare on %s: cadence %.3f rpm",
                  r->backend, r->free.cadence);
            CHECK(fabs(r->speed_error) < 1e-3 && fabs(r->tension_error) < 1e-2 &&
                      fabs(r->power_error) < 2e-2 && fabs(r->cadence_error) < 2e-3,
                  "compare on %s: speed %.3g, tension %.3g, power %.3g, cadence %.3g off natural's",
                  r->backend, r->speed_error, r->tension_error, r->power_error, r->cadence_error);
        }
        bob_compare_free(&c);
    }
    bob_model_free(m);
}

int main(void)
{
    compare_rows();
    agreement();
    rigid();
    slack();
    return test_finish("test_free_engines");
}
