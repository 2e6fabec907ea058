/* bobsim: the ODE backend.
 *
 * Bodies. Every model body becomes one ODE body placed at its centre of mass, rotated by
 * the angle of its pose (bob_body_pose on the initial point positions), with its mass,
 * its inertia about the centre of mass as I_zz and the same value for I_xx and I_yy
 * (never used: the motion stays planar). Initial linear and angular velocities come from
 * the initial point velocities. Gravity is not ODE's: the world's gravity is zero and
 * every load of sim/mechanics.c (gravity on the grade, spring-dampers, pedalling torques,
 * the chain force along its current upper run) is evaluated once per step from the
 * current point positions and velocities and applied with dBodyAddForceAtPos and
 * dBodyAddTorque, so both backends see the same force laws, evaluated explicitly at the
 * start of each ODE step.
 *
 * Joints. A point shared by bodies B1..Bk becomes hinges (axis z) B1-B2, B2-B3, ...; a
 * fixed point becomes a hinge from each of its bodies to the world. One Plane2D joint on
 * the heaviest body of each connected group of bodies that is not hinged to the world
 * keeps the model in the plane; after each step every body's out-of-plane position,
 * velocity and rotation (quaternion x, y parts and omega_x, omega_y) are reset to zero, as
 * in ODE's own plane2d demo, so round-off never grows out of the plane.
 *
 * Sliders. A prismatic joint becomes an ODE slider joint (dJointCreateSlider) between the
 * sliding body and its guide (or the world), its axis along the guide's line; ODE's
 * slider keeps the relative orientation the bodies have when it is attached, which is
 * the drawn one, as in the model. It joins the bodies' groups like a hinge (a slider on
 * the world grounds its group).
 *
 * Prescribed relative angles. The driver (theta = theta0 + omega t, or held at theta0),
 * a gear whose input is the driver's coordinate (its relative angle is then prescribed
 * as well: offset + ratio theta(t)) and a fixed relative angle (ratio 0) each become a
 * one-axis angular motor (dJointCreateAMotor, user mode, axis z, FMax = dInfinity)
 * between the body carrying the relation's vector and its reference body (or the world).
 * Each step the motor's target velocity is w_des + k (alpha_des(t) - alpha(t)) / h, with
 * alpha the unwrapped relative angle of the two bodies and k = 1: with ODE's exact
 * finite-rotation update (dBodySetFiniteRotationMode) the angle reaches its target at
 * the end of the step, up to the motor row's CFM softness, so there is no drift.
 * Relations that cannot be expressed so (a gear on a coordinate that is not driven, an
 * angle relation on a distance coordinate, a vector not fixed on one body) are refused
 * with BOB_ERR_INPUT.
 *
 * Rolling. Each wheel gets, every step, a dContact made by hand between the wheel and
 * the world under its hub: normal +y, depth R - y_hub, friction direction 1 along x with
 * mu = dInfinity (no slip) and direction 2 frictionless (mu2 = 0: z is the plane's job).
 * The friction row's target velocity (dContactMotion1) feeds back the slip
 * x_hub + R phi - c0 with gain 1, so the no-slip condition holds in position, not only
 * in velocity. The normal row is one-sided, unlike the natural solver's y_hub = R: a
 * wheel could lift off; it never does in the reference runs (docs).
 *
 * The chain of the free-running variant (sim/engine_chain.h: one holonomic relation Phi of
 * the sprockets' rotations and the upper run's length and direction, whose row is that of
 * a tension along one line parallel to its gradient G). ODE has no joint for it (its
 * transmission joint ignores the run's change of length and direction and leaves the
 * plane), so it is a contact joint made each step between the crank and the rear wheel
 * at a point of that line, its rows along n = G / |G|: with the freewheel the normal row,
 * depth Phi / |G|, one-sided (it pulls the ring along n and the cog against it and never
 * pushes), corrected within the step (soft ERP 1, the world's CFM); with a fixed gear the
 * first friction row along n, unbounded, its target velocity Phi / (|G| h) (the normal
 * row along z, idle in the plane). The row's reaction (dJointSetFeedback) over |G| is the
 * chain's tension. In a step in which it carried none, the freewheel takes up the slack
 * (C0 moves by Phi < 0): the cog overruns on its hub and the chain engages again as soon
 * as the crank catches up, with no slack remembered. The rolling contacts' normal
 * reactions are the road's loads, which the rolling resistance takes.
 *
 * Stepping. dWorldStep (the direct Dantzig LCP solver), fixed step h, by default;
 * bob_ode_options (--ode-stepper quick) chooses dWorldQuickStep, ODE's projected SOR,
 * whose cost grows about linearly with the bodies where dWorldStep's grows as their
 * cube, but which does not keep the accuracy (measured, docs/ode-backend.md: the bike
 * does not run at 20-200 iterations and needs 1000, at 34 times dWorldStep's cost; the
 * N-four-bar loses 0.7 digits at 200 iterations, 1.6 and a hundredfold in energy at 20). ODE's
 * scheme is symplectic Euler: new velocities v1 from the constraint-projected impulse of the
 * forces at the start of the step, then positions x1 = x0 + h v1. Read as leapfrog, v1 is the
 * velocity of the step's midpoint, and the scheme is second order for forces that depend on
 * positions and time, but only first order if a damper sees ODE's velocity as that of the step's
 * start (measured: the phase lag then ran 0.5 deg behind at 1 ms, halving with the step). So this
 * layer reports, and gives the dampers, the velocity extrapolated to the step's end, v(t1) = v1 +
 * (v1 - v0) / 2, on each body (centre of mass and omega; the points' velocities follow at the end
 * pose: extrapolating point velocities instead is off by h/2 omega^2 r, first order). The
 * motors' torques are constraint forces, which this scheme applies at the whole steps: the
 * torque of a step is that of its start, so the motors' power is extrapolated a whole step
 * to the step's end, 2 P(t0) - P(t0 - h) (read as the midpoint's it lagged half a step).
 * s(t), phase, amplitude and damper power then converge at second order (the tables in
 * docs/ode-backend.md), and so do the N-four-bar's velocities, the driver's power and the
 * energy balance, but for a transient of the first two steps: the first step holds the
 * joints at velocity level at the start configuration, without their centripetal part,
 * which the joints' drift and its ERP correction supply from the second step on (the bike
 * with moving legs: a jump of 0.25 J at 1 ms, first order, then second order). The default
 * step is in ode_backend.h. ERP = 0.8:
 * most of a joint's position error is corrected in the next step. The starting state is exact and
 * the drift per step is O(h^2), so the gaps stay tiny at any ERP, but they scale as 1 / ERP: on the
 * single-pivot bike at 1 ms, moving legs, the largest gap is 2.9e-5 m at ERP 0.2 and 7e-6 m at 0.8,
 * with damper power, amplitude and phase unchanged to 0.02 %; at 8 ms steps ERP 0.2 lets the joints
 * come apart, 0.8 does not. CFM = 1e-12: hard constraints (the residual velocity CFM lambda is
 * ~1e-9 m/s for a 1 kN joint force), with just enough regularization for the redundant out-of-plane
 * rows that every closed planar loop of z-hinges has. ODE's double-precision default, 1e-10, cost
 * the N-four-bar its second order: ODE adds CFM/h to the constraint matrix's diagonal, which
 * distorts the forces near a flat (singular) position, more at smaller steps (A02 N = 2: 3.67
 * / 4.32 / 4.77 digits at 4e-4 / 2e-4 / 1e-4 s with 1e-10, 3.69 / 4.41 / 5.07 with 1e-12); the
 * bikes' results are the same to all printed digits for 1e-10 to 1e-14. ERP, CFM and QuickStep's
 * iterations and SOR factor are run options (bob_ode_options); their ranges are checked before a
 * world is built.
 *
 * Safety. ODE aborts the process on bad input or a NaN in its state (Debian builds keep
 * its assertions). Everything is validated before ODE sees it (finite state, positive
 * masses and inertias, no hinge between a body and itself, no two hinges between the
 * same bodies at coincident anchors, finite loads and motor targets before each step),
 * and the state is checked after each step (finite, joints still together, motors on
 * target, wheel on the road): a failure is an error naming the time and the cause.
 *
 * Reported: point positions from the bodies' poses, point velocities from the bodies'
 * velocities (extrapolated, above); violation = the largest gap between points that
 * should coincide (a shared point as seen from each of its bodies, a fixed point from its
 * place), a slider's point off its line, the hub's height error and slip (m);
 * driver_power = the sum over the motors of their torque (dJointSetFeedback) times the
 * relative angular velocity (W, extrapolated); the chains' tensions and (free-running, or
 * with rolling resistance) the road's loads, forces of the step's start extrapolated a
 * whole step to its end like the motors' power (a freewheeling chain's never below 0).
 */
#include "nullarg.h"
#include "ode_backend.h"

#include "bob_limits.h"
#include "backend_check.h"
#include "engine_chain.h"
#include "mechanics.h"

#include <math.h>
#include <ode/ode.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(dReal) == sizeof(double), "bobsim needs ODE built in double precision");

/* Angle feedback gain of the motors and of the slip feedback (-). */
#define MOTOR_GAIN 1.0
#define SLIP_GAIN 1.0
/* Limits beyond which a step is a failure. */
#define MAX_LIFT 1e-4         /* m: a hub this far above its rolling height has lifted off */
#define MAX_GAP 1e-3          /* m: joints coming apart */
#define MAX_ANGLE_ERROR 1e-3  /* rad: a motor off its target */
#define MAX_TURN 1.0          /* rad: a body turning this much in one step */
#define MAX_STEP_TRAVEL 100.0 /* m: a body moving this far in one step */

/* A prescribed relative angle: phi[body1] - phi[body2] = rel0 + rate t (phi ccw). */
typedef struct ode_motor {
    char what[BOB_NAME_MAX + 16];
    int body1, body2; /* model bodies; body2 may be BOB_GROUND */
    double rel0;      /* rad */
    double rate;      /* rad/s */
    dJointID joint;
    dJointFeedback fb;
} ode_motor;

/* A chain constraint (the free-running variant): its row, rebuilt every step. */
typedef struct ode_chain {
    bob_chain_row row;
    double n[2], gnorm; /* the row's unit direction and |G| in the last step */
    dJointFeedback fb;
    double lambda;       /* N: the row's tension in the last step (the force of its start) */
    double lambda_prev;  /* N: the step before */
    double tension;      /* N: reported at t (extrapolated to the step's end) */
    int taut, taut_prev; /* 1: the row carried tension in the last step / the one before */
} ode_chain;

typedef struct ode_ctx {
    const bob_model *m;
    dWorldID world;
    dJointGroupID contacts;
    dBodyID *body;     /* nbodies */
    double *phi, *raw; /* unwrapped and raw body angles (rad) */
    double *offset;    /* 2 per (body, point): point minus com, body-local (m) */
    int *point_body;   /* owner body of each point (-1: ground) */
    int *point_slot;   /* the point's index in its owner's list */
    double *slip0;     /* per wheel: x_hub + R phi at t = 0 (m) */
    ode_motor *motor;
    int nmotors;
    double *slider_rel0;  /* per slider: the body's angle minus the guide's at the start (rad) */
    double *pos, *vel;    /* 2 npoints: reported state at t (m, m/s) */
    double *vraw, *vprev; /* 3 nbodies: ODE's body velocities (vx, vy m/s; omega_z rad/s)
                           * after this and the last step */
    bob_load *loads;
    double t, h; /* s */
    long steps;
    double violation;    /* m */
    double driver_power; /* W: at t, extrapolated like the velocities */
    double power_raw;    /* W: the motors' power over the last step */
    double angle_error;  /* rad: largest motor error after the last step */
    int broken;          /* 1: an ODE error abandoned the world (no further steps) */
    bob_ode_options opt; /* the settings at create */
    dThreadingImplementationID threading; /* the world's own (self-threaded) job queue */
    ode_chain *chain;                     /* the chain constraints */
    int nchain;
    double *chain_tension;    /* per model chain: N, reported (0 for a chain that is a force) */
    int *chain_taut;          /* per model chain: 1 the chain pulls, 0 it is slack (freewheeling) */
    dJointFeedback *wheel_fb; /* per wheel: the rolling contact's reaction in the last step */
    double *wheel_raw;        /* per wheel: the road's normal load in the last step (N) */
    double *wheel_load;       /* per wheel: reported at t (extrapolated), free-running only */
} ode_ctx;

/* ---- options ------------------------------------------------------------------------- */

bob_ode_options bob_ode_default_options(void)
{
    bob_ode_options o;
    o.stepper = BOB_ODE_WORLD;
    o.iterations = 20; /* ODE's defaults for QuickStep */
    o.sor_w = 1.3;
    o.erp = BOB_ODE_ERP;
    o.cfm = BOB_ODE_CFM;
    return o;
}

static bob_ode_options current_options;
static int current_set = 0;

bob_ode_options bob_ode_get_options(void)
{
    return current_set ? current_options : bob_ode_default_options();
}

bob_status bob_ode_check_options(const bob_ode_options *o, bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_ode_check_options", "o");
    if (o->stepper != BOB_ODE_WORLD && o->stepper != BOB_ODE_QUICK) {
        bob_error_set(err, NULL, NULL, "ODE backend: stepper must be world or quick");
        return BOB_ERR_INPUT;
    }
    if (o->iterations < 1 || o->iterations > 100000) {
        bob_error_set(err, NULL, NULL,
                      "ODE backend: iterations must be a whole number from 1 to 100000 (is %d)",
                      o->iterations);
        return BOB_ERR_INPUT;
    }
    if (!(o->sor_w > 0) || !(o->sor_w < 2)) {
        bob_error_set(err, NULL, NULL,
                      "ODE backend: sor-w (QuickStep's over-relaxation) must be in (0, 2) (is %g)",
                      o->sor_w);
        return BOB_ERR_INPUT;
    }
    if (!(o->erp > 0) || !(o->erp <= 1)) {
        bob_error_set(err, NULL, NULL, "ODE backend: erp must be in (0, 1] (is %g)", o->erp);
        return BOB_ERR_INPUT;
    }
    if (!(o->cfm >= 1e-14) || !(o->cfm <= 1)) {
        bob_error_set(err, NULL, NULL, "ODE backend: cfm must be in [1e-14, 1] (is %g)", o->cfm);
        return BOB_ERR_INPUT;
    }
    return BOB_OK;
}

bob_status bob_ode_set_options(const bob_ode_options *o, bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_ode_set_options", "o");
    bob_status st = bob_ode_check_options(o, err);
    if (st != BOB_OK) return st;
    current_options = *o;
    current_set = 1;
    return BOB_OK;
}

/* One finite number filling all of text; 0 when it is one. */
static int parse_number(const char *text, double *out)
{
    char *end;
    if (!*text) return -1;
    *out = strtod(text, &end);
    return *end || end == text || !isfinite(*out) ? -1 : 0;
}

bob_status bob_ode_parse_option(bob_ode_options *o, const char *name, const char *value,
                                bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_ode_parse_option", "o");
    if (!name) return bob_null_arg(err, "bob_ode_parse_option", "name");
    if (!value) return bob_null_arg(err, "bob_ode_parse_option", "value");
    double v;
    const char *want;
    if (strcmp(name, "stepper") == 0) {
        want = "world or quick";
        if (strcmp(value, "world") == 0)
            o->stepper = BOB_ODE_WORLD;
        else if (strcmp(value, "quick") == 0)
            o->stepper = BOB_ODE_QUICK;
        else
            goto bad;
    } else if (strcmp(name, "iterations") == 0) {
        want = "a whole number from 1 to 100000";
        if (parse_number(value, &v) || v != floor(v) || v < 1 || v > 100000) goto bad;
        o->iterations = (int)v;
    } else if (strcmp(name, "sor-w") == 0 || strcmp(name, "erp") == 0 || strcmp(name, "cfm") == 0) {
        want = "a number";
        if (parse_number(value, &v)) goto bad;
        if (name[0] == 's')
            o->sor_w = v;
        else if (name[0] == 'e')
            o->erp = v;
        else
            o->cfm = v;
    } else {
        bob_error_set(err, NULL, NULL, "ODE backend: unknown setting '%s'", name);
        return BOB_ERR_INPUT;
    }
    return bob_ode_check_options(o, err);
bad:
    bob_error_set(err, NULL, NULL, "ODE backend: bad value '%s' for %s (must be %s)", value, name,
                  want);
    return BOB_ERR_INPUT;
}

/* ---- ODE process state ------------------------------------------------------------- */

static char ode_last_message[256];

static void ode_message(int num, const char *msg, va_list ap)
{
    (void)num;
    vsnprintf(ode_last_message, sizeof ode_last_message, msg, ap);
}

/* ODE calls its error and debug handlers on a failed check and abort()s when they
 * return. While ODE works for this backend (building a world, a step) a guard is set: the
 * handler keeps the message and jumps back to the guard (a documented non-local exit,
 * docs/ode-backend.md), which abandons that world: the context is marked broken, and
 * destroying it frees what it holds. Without a guard (ODE called from elsewhere) the
 * handler prints and ODE aborts, as before. */
static jmp_buf *ode_guard;

static void ode_fatal(int num, const char *msg, va_list ap)
{
    vsnprintf(ode_last_message, sizeof ode_last_message, msg, ap);
    if (ode_guard) {
        jmp_buf *to = ode_guard;
        ode_guard = NULL;
        longjmp(*to, num ? num : 1);
    }
    fprintf(stderr, "bobsim: ODE internal error %d: %s\n", num, ode_last_message);
}

static int ode_ready(void)
{
    static int state = 0; /* 0: not tried, 1: ready, -1: failed */
    if (state == 0) {
        dSetMessageHandler(ode_message);
        dSetErrorHandler(ode_fatal);
        dSetDebugHandler(ode_fatal);
        state = dInitODE2(0) && dCheckConfiguration("ODE_double_precision") ? 1 : -1;
        if (state == 1) atexit(dCloseODE);
    }
    return state == 1;
}

/* dWorldStep solves one dense system for each island of joined bodies, whose cost grows
 * as the cube of its bodies: 8.4 ms of CPU per step for the 81 bodies of A02 with N = 40
 * (`bobsim simulate models/benchmarks/A02_nfourbar_N40.yaml --backend ode --duration 0.2`),
 * 1.6e-8 s x bodies^3, and 0.33 s per step for the 241 bodies of N = 120 (2.4e-8 s x
 * bodies^3; `python3 tools/benchmark_models.py --write 120 10 n120.yaml`, then
 * `--duration 0.3`), on a shared 2-core x86-64 machine. A run whose steps x bodies^3
 * exceed BOB_ODE_MAX_WORK (160 to 240 s of CPU at those rates) is refused before it
 * starts; QuickStep (--ode-stepper quick), whose cost grows about linearly, is not
 * limited. */
bob_status bob_ode_check_work(const bob_model *m, long steps, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_ode_check_work", "m");
    bob_ode_options o = bob_ode_get_options();
    double nb = m->nbodies, work = (double)steps * nb * nb * nb;
    if (o.stepper != BOB_ODE_WORLD || work <= BOB_ODE_MAX_WORK) return BOB_OK;
    bob_error_set(err, m, NULL,
                  "ODE backend: %ld steps of %d bodies are too much work for dWorldStep "
                  "(steps x bodies^3 = %.3g, the limit is %.3g: its cost grows as the cube of "
                  "the bodies, about %.0f s of CPU at 2.4e-8 s per step and body^3): use fewer "
                  "steps, the natural backend, or --ode-stepper quick",
                  steps, m->nbodies, work, BOB_ODE_MAX_WORK, work * 2.4e-8);
    return BOB_ERR_INPUT;
}

/* ---- helpers ------------------------------------------------------------------------ */

static double wrap_pi(double a)
{
    while (a > M_PI)
        a -= 2 * M_PI;
    while (a <= -M_PI)
        a += 2 * M_PI;
    return a;
}

static double body_angle_raw(dBodyID b)
{
    const dReal *R = dBodyGetRotation(b);
    return atan2(R[4], R[0]);
}

/* Global position of slot k of body b from the ODE state, and (v not NULL) its velocity
 * for the body velocity bv = (vx, vy, omega_z) at that pose. */
static void body_point(const ode_ctx *s, int b, int k, double p[2], double v[2], const double bv[3])
{
    const dReal *x = dBodyGetPosition(s->body[b]), *R = dBodyGetRotation(s->body[b]);
    const double *o = &s->offset[2 * (b * BOB_BODY_MAX_POINTS + k)];
    double rx = R[0] * o[0] + R[1] * o[1], ry = R[4] * o[0] + R[5] * o[1];
    p[0] = x[0] + rx;
    p[1] = x[1] + ry;
    if (v) {
        v[0] = bv[0] - bv[2] * ry;
        v[1] = bv[1] + bv[2] * rx;
    }
}

/* Point states from the bodies; the largest constraint gap into s->violation. ODE's
 * body velocities after a step (centre of mass and omega) are the chord velocities of
 * that step (x1 = x0 + h v1), i.e. second-order accurate at the step's midpoint; the
 * body velocity at the step's end is extrapolated to it, v(t) = v1 + (v1 - v0) / 2,
 * second order too, and the points' velocities (reported, and used by the
 * velocity-dependent loads, the dampers) follow from it at the end pose. (Extrapolating
 * the point velocities v1 + omega1 x r(t1) instead, with the midpoint's omega on the end
 * pose's arm, is off by h/2 omega^2 r: first order.) At t = 0 it is the initial
 * velocity. */
static void read_state(ode_ctx *s)
{
    const bob_model *m = s->m;
    int nb = m->nbodies;
    memcpy(s->vprev, s->vraw, sizeof *s->vraw * (size_t)(3 * nb));
    for (int b = 0; b < nb; b++) {
        const dReal *lv = dBodyGetLinearVel(s->body[b]), *av = dBodyGetAngularVel(s->body[b]);
        s->vraw[3 * b] = lv[0];
        s->vraw[3 * b + 1] = lv[1];
        s->vraw[3 * b + 2] = av[2];
    }
    for (int p = 0; p < m->npoints; p++) {
        int b = s->point_body[p];
        if (b < 0) {
            s->pos[2 * p] = m->points[p].x;
            s->pos[2 * p + 1] = m->points[p].y;
            s->vel[2 * p] = s->vel[2 * p + 1] = 0.0;
        } else {
            double bv[3];
            for (int k = 0; k < 3; k++) {
                double v1 = s->vraw[3 * b + k], v0 = s->vprev[3 * b + k];
                bv[k] = s->steps > 0 ? v1 + 0.5 * (v1 - v0) : v1;
            }
            body_point(s, b, s->point_slot[p], &s->pos[2 * p], &s->vel[2 * p], bv);
        }
    }
    double gap = 0;
    for (int b = 0; b < m->nbodies; b++) {
        for (int k = 0; k < m->bodies[b].npoints; k++) {
            int p = m->bodies[b].point[k];
            double q[2];
            body_point(s, b, k, q, NULL, NULL);
            const double *ref = &s->pos[2 * p];
            double fx[2] = {m->points[p].x, m->points[p].y};
            if (m->points[p].fixed) ref = fx;
            gap = fmax(gap, hypot(q[0] - ref[0], q[1] - ref[1]));
        }
    }
    for (int k = 0; k < m->nsliders; k++) { /* the slider's point off its line */
        const bob_slider *sl = &m->sliders[k];
        const double *a = &s->pos[2 * sl->line_a], *b = &s->pos[2 * sl->line_b];
        const double *p = &s->pos[2 * sl->point];
        double ux = b[0] - a[0], uy = b[1] - a[1];
        gap = fmax(gap, fabs(ux * (p[1] - a[1]) - uy * (p[0] - a[0])) / hypot(ux, uy));
    }
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        gap = fmax(gap, fabs(s->pos[2 * wh->hub + 1] - wh->radius));
        gap = fmax(gap, fabs(s->pos[2 * wh->hub] + wh->radius * s->phi[wh->body] - s->slip0[w]));
    }
    s->violation = gap;
}

/* Threading implementations of abandoned worlds. An ODE error inside a step leaves that
 * step's jobs queued in the world's threading implementation; freeing it then fails ODE's
 * check of an empty queue, and ODE aborts (after any handler) even inside a guard. Each
 * world therefore has its own implementation: after an error it is not freed but kept
 * here (a few hundred bytes per failed run, reachable until the process ends), and the
 * world itself, its bodies and joints are destroyed normally. */
typedef struct ode_abandoned {
    dThreadingImplementationID impl;
    struct ode_abandoned *next;
} ode_abandoned;
static ode_abandoned *abandoned_threading;

/* A world with its own threading implementation (NULL when ODE cannot make them). */
static dWorldID world_create(dThreadingImplementationID *threading)
{
    dWorldID w = dWorldCreate();
    *threading = dThreadingAllocateSelfThreadedImplementation();
    if (!w || !*threading) {
        if (w) dWorldDestroy(w);
        if (*threading) dThreadingFreeImplementation(*threading);
        *threading = NULL;
        return NULL;
    }
    dWorldSetStepThreadingImplementation(w, dThreadingImplementationGetFunctions(*threading),
                                         *threading);
    return w;
}

/* Destroys a world (its bodies and joints); its threading implementation is freed, or
 * kept when an ODE error abandoned the world (broken). */
static void world_destroy(dWorldID w, dThreadingImplementationID threading, int broken)
{
    if (w) dWorldDestroy(w);
    if (!threading) return;
    if (!broken) {
        dThreadingFreeImplementation(threading);
        return;
    }
    ode_abandoned *a = malloc(sizeof *a);
    if (!a) return; /* out of memory: left unreferenced */
    a->impl = threading;
    a->next = abandoned_threading;
    abandoned_threading = a;
}

static void ctx_free(ode_ctx *s)
{
    if (!s) return;
    if (s->contacts) dJointGroupDestroy(s->contacts);
    world_destroy(s->world, s->threading, s->broken);
    free(s->body);
    free(s->phi);
    free(s->raw);
    free(s->offset);
    free(s->point_body);
    free(s->point_slot);
    free(s->slip0);
    free(s->motor);
    free(s->slider_rel0);
    free(s->pos);
    free(s->vel);
    free(s->vraw);
    free(s->vprev);
    free(s->loads);
    free(s->chain);
    free(s->chain_tension);
    free(s->chain_taut);
    free(s->wheel_fb);
    free(s->wheel_raw);
    free(s->wheel_load);
    free(s);
}

/* ---- validation --------------------------------------------------------------------- */

/* Everything ODE would abort on, and everything the backend cannot represent. */
static bob_status validate(const bob_model *m, const bob_initial *init, double dt, bob_error *err)
{
    bob_status checked = bob_backend_check_input(m, init, dt, "ODE backend", err);
    if (checked != BOB_OK) return checked;
    for (int b = 0; b < m->nbodies; b++) {
        const bob_body *bd = &m->bodies[b];
        /* two hinges between the same two bodies at coincident anchors are degenerate */
        for (int c = b + 1; c < m->nbodies; c++) {
            for (int k = 0; k < bd->npoints; k++) {
                int p = bd->point[k];
                if (bob_body_point_slot(&m->bodies[c], p) < 0) continue;
                for (int l = k + 1; l < bd->npoints; l++) {
                    int q = bd->point[l];
                    if (bob_body_point_slot(&m->bodies[c], q) < 0) continue;
                    double d = hypot(init->pos[2 * p] - init->pos[2 * q],
                                     init->pos[2 * p + 1] - init->pos[2 * q + 1]);
                    if (!(d > 1e-9)) {
                        bob_error_set(err, m, &bd->src,
                                      "ODE backend: bodies '%s' and '%s' are joined at points "
                                      "'%s' and '%s', which coincide",
                                      bd->name, m->bodies[c].name, m->points[p].name,
                                      m->points[q].name);
                        return BOB_ERR_INPUT;
                    }
                }
            }
        }
    }
    /* the magnitudes (masses, rates, loads, ...) before ODE sees them */
    return bob_model_check_limits(m, err);
}

/* ---- building ------------------------------------------------------------------------ */

static dBodyID ode_body(const ode_ctx *s, int b)
{
    return b == BOB_GROUND ? 0 : s->body[b];
}

static void add_hinge(ode_ctx *s, int b1, int b2, const double p[2])
{
    dJointID j = dJointCreateHinge(s->world, 0);
    dJointAttach(j, ode_body(s, b1), ode_body(s, b2));
    dJointSetHingeAnchor(j, p[0], p[1], 0.0);
    dJointSetHingeAxis(j, 0.0, 0.0, 1.0);
}

/* Adds a motor holding the angle of vector a->b (on a body) relative to ref_body (or the
 * ground) at its initial value + rate t. */
static bob_status add_motor(ode_ctx *s, const char *kind, const char *name, const bob_src *src,
                            int a, int b, int ref_body, double rate, bob_error *err)
{
    const bob_model *m = s->m;
    int body = bob_body_of_vector(m, a, b, ref_body);
    if (body < 0) {
        bob_error_set(err, m, src,
                      "ODE backend: %s '%s': the vector %s->%s is not fixed on a body other "
                      "than its reference, so no motor can prescribe its angle",
                      kind, name, m->points[a].name, m->points[b].name);
        return BOB_ERR_INPUT;
    }
    ode_motor *mo = &s->motor[s->nmotors++];
    snprintf(mo->what, sizeof mo->what, "%s '%s'", kind, name);
    mo->body1 = body;
    mo->body2 = ref_body;
    mo->rel0 = s->phi[body] - (ref_body == BOB_GROUND ? 0.0 : s->phi[ref_body]);
    mo->rate = rate;
    mo->joint = dJointCreateAMotor(s->world, 0);
    dJointAttach(mo->joint, ode_body(s, body), ode_body(s, ref_body));
    dJointSetAMotorMode(mo->joint, dAMotorUser);
    dJointSetAMotorNumAxes(mo->joint, 1);
    dJointSetAMotorAxis(mo->joint, 0, 0, 0.0, 0.0, 1.0);
    dJointSetAMotorParam(mo->joint, dParamFMax, dInfinity);
    dJointSetAMotorParam(mo->joint, dParamVel, rate);
    dJointSetFeedback(mo->joint, &mo->fb);
    return BOB_OK;
}

/* The driver's and the angle relations' motors. */
static bob_status add_motors(ode_ctx *s, bob_error *err)
{
    const bob_model *m = s->m;
    const bob_driver *dr = m->ndrivers ? &m->drivers[0] : NULL;
    double theta_rate = dr && !dr->hold ? dr->speed : 0.0; /* rad/s */
    bob_status st;
    if (dr) {
        const bob_coord *co = &m->coords[dr->coord];
        if (co->kind != BOB_COORD_ANGLE) {
            bob_error_set(err, m, &dr->src,
                          "ODE backend: the driver's coordinate '%s' is not an angle; only an "
                          "angle can be prescribed by a motor",
                          co->name);
            return BOB_ERR_INPUT;
        }
        st = add_motor(s, "driver on", co->name, &dr->src, co->a, co->b, co->ref_body,
                       co->sense * theta_rate, err);
        if (st != BOB_OK) return st;
    }
    for (int l = 0; l < m->nlinks; l++) {
        const bob_angle_link *lk = &m->links[l];
        double rate = 0.0; /* a fixed relative angle */
        if (lk->coord >= 0 && lk->ratio != 0) {
            const bob_coord *co = &m->coords[lk->coord];
            if (co->kind != BOB_COORD_ANGLE) {
                bob_error_set(err, m, &lk->src,
                              "ODE backend: angle relation '%s' takes the distance coordinate "
                              "'%s' as input; the ODE backend has no joint for that",
                              lk->name, co->name);
                return BOB_ERR_INPUT;
            }
            if (!dr || dr->coord != lk->coord) {
                bob_error_set(err, m, &lk->src,
                              "ODE backend: angle relation '%s' is a gear on coordinate '%s', "
                              "which no driver prescribes; the ODE backend can only take a gear "
                              "on the driver's coordinate",
                              lk->name, co->name);
                return BOB_ERR_INPUT;
            }
            rate = lk->ratio * theta_rate;
        }
        st = add_motor(s, "angle relation", lk->name, &lk->src, lk->a, lk->b, lk->ref_body,
                       lk->sense * rate, err);
        if (st != BOB_OK) return st;
    }
    return BOB_OK;
}

/* Union-find root of body b. */
static int root_of(int *parent, int b)
{
    while (parent[b] != b)
        b = parent[b] = parent[parent[b]];
    return b;
}

static bob_status build(ode_ctx *s, const bob_initial *init, bob_error *err)
{
    const bob_model *m = s->m;
    int nb = m->nbodies, np = m->npoints;
    s->world = world_create(&s->threading);
    s->contacts = dJointGroupCreate(0);
    if (!s->world || !s->contacts) return BOB_ERR_INTERNAL;
    dWorldSetGravity(s->world, 0, 0, 0);
    dWorldSetERP(s->world, s->opt.erp);
    dWorldSetCFM(s->world, s->opt.cfm);
    dWorldSetQuickStepNumIterations(s->world, s->opt.iterations);
    dWorldSetQuickStepW(s->world, s->opt.sor_w);
    for (int b = 0; b < nb; b++) {
        const bob_body *bd = &m->bodies[b];
        bob_pose pose = bob_body_pose(m, b, init->pos);
        double com[2], v[2];
        bob_pose_apply(&pose, bd->com, com);
        bob_body_point_velocity(m, b, init->pos, init->vel, com, v);
        double w = bob_body_omega(m, b, init->pos, init->vel);
        double angle = atan2(pose.s, pose.c);
        dBodyID body = dBodyCreate(s->world);
        dMass mass;
        dMassSetZero(&mass);
        double inertia = bob_backend_inertia(m, b); /* kg m^2 */
        dMassSetParameters(&mass, bd->mass, 0, 0, 0, inertia, inertia, inertia, 0, 0, 0);
        dBodySetMass(body, &mass);
        dBodySetPosition(body, com[0], com[1], 0.0);
        dQuaternion q = {cos(angle / 2), 0.0, 0.0, sin(angle / 2)};
        dBodySetQuaternion(body, q);
        dBodySetLinearVel(body, v[0], v[1], 0.0);
        dBodySetAngularVel(body, 0.0, 0.0, w);
        dBodySetFiniteRotationMode(body, 1);
        dBodySetFiniteRotationAxis(body, 0.0, 0.0, 0.0);
        dBodySetGyroscopicMode(body, 0);
        s->body[b] = body;
        s->raw[b] = body_angle_raw(body);
        s->phi[b] = angle;
        for (int k = 0; k < bd->npoints; k++) {
            double *o = &s->offset[2 * (b * BOB_BODY_MAX_POINTS + k)];
            o[0] = bd->local[k][0] - bd->com[0];
            o[1] = bd->local[k][1] - bd->com[1];
        }
    }
    for (int p = 0; p < np; p++) {
        s->point_body[p] = bob_model_body_of_point(m, p);
        s->point_slot[p] =
            s->point_body[p] >= 0 ? bob_body_point_slot(&m->bodies[s->point_body[p]], p) : -1;
    }
    /* hinges at shared and fixed points; groups of bodies for the planar joints */
    int *parent = malloc(sizeof *parent * (size_t)nb);
    int *grounded = calloc((size_t)nb, sizeof *grounded);
    if (!parent || !grounded) {
        free(parent);
        free(grounded);
        return BOB_ERR_INTERNAL;
    }
    for (int b = 0; b < nb; b++)
        parent[b] = b;
    for (int p = 0; p < np; p++) {
        const double *at = &init->pos[2 * p];
        double fixed_at[2] = {m->points[p].x, m->points[p].y};
        int prev = -1;
        for (int b = 0; b < nb; b++) {
            if (bob_body_point_slot(&m->bodies[b], p) < 0) continue;
            if (m->points[p].fixed) {
                add_hinge(s, b, BOB_GROUND, fixed_at);
                grounded[b] = 1;
            } else if (prev >= 0) {
                add_hinge(s, prev, b, at);
                parent[root_of(parent, b)] = root_of(parent, prev);
            }
            prev = b;
        }
    }
    for (int k = 0; k < m->nsliders; k++) {
        const bob_slider *sl = &m->sliders[k];
        double ux = init->pos[2 * sl->line_b] - init->pos[2 * sl->line_a];
        double uy = init->pos[2 * sl->line_b + 1] - init->pos[2 * sl->line_a + 1];
        double len = hypot(ux, uy);
        dJointID j = dJointCreateSlider(s->world, 0);
        dJointAttach(j, s->body[sl->body], ode_body(s, sl->guide));
        dJointSetSliderAxis(j, ux / len, uy / len, 0.0);
        s->slider_rel0[k] = s->phi[sl->body] - (sl->guide == BOB_GROUND ? 0.0 : s->phi[sl->guide]);
        if (sl->guide == BOB_GROUND)
            grounded[sl->body] = 1;
        else
            parent[root_of(parent, sl->body)] = root_of(parent, sl->guide);
    }
    for (int b = 0; b < nb; b++)
        if (grounded[b]) grounded[root_of(parent, b)] = 1;
    for (int r = 0; r < nb; r++) {
        if (root_of(parent, r) != r || grounded[r]) continue;
        int heaviest = r;
        for (int b = 0; b < nb; b++)
            if (root_of(parent, b) == r && m->bodies[b].mass > m->bodies[heaviest].mass)
                heaviest = b;
        dJointID j = dJointCreatePlane2D(s->world, 0);
        dJointAttach(j, s->body[heaviest], 0);
    }
    free(parent);
    free(grounded);
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        s->slip0[w] = init->pos[2 * wh->hub] + wh->radius * s->phi[wh->body];
    }
    for (int k = 0; k < m->nchains; k++) {
        const bob_chain *c = &m->chains[k];
        s->chain_taut[k] = 1;
        s->chain_tension[k] = NAN; /* a prescribed chain force */
        if (c->model != BOB_CHAIN_CONSTRAINT) continue;
        ode_chain *ch = &s->chain[s->nchain++];
        bob_status st = bob_chain_row_init(m, k, init->pos, s->phi[c->ring_body],
                                           s->phi[c->cog_body], &ch->row, "ODE backend", err);
        if (st != BOB_OK) return st;
        ch->taut = ch->taut_prev = 1;
    }
    return add_motors(s, err);
}

static bob_status ode_step(void *ctx, bob_error *err);

/* The leapfrog start. Read as leapfrog, the velocity ODE carries is that of the half
 * step before the current time; starting it with v(0) is an O(h) error, h/2 a(0), in the
 * initial condition (a time shift of half a step: first order in phase on any motion
 * that starts with an acceleration). A trial step from the initial state gives
 * h a(0) = v1 - v0 for every body; the world is then put back and started with
 * v(-h/2) = v0 - (v1 - v0) / 2, the reported state at t = 0 staying the initial one. */
static bob_status half_kick_pass(ode_ctx *s, double back, bob_error *err)
{
    const bob_model *m = s->m;
    int nb = m->nbodies, n2 = 2 * m->npoints;
    double *save = malloc(sizeof *save * ((size_t)nb * 15 + (size_t)n2 * 2 + 1));
    if (!save) return BOB_ERR_INTERNAL;
    for (int b = 0; b < nb; b++) {
        double *x = &save[15 * b];
        const dReal *p = dBodyGetPosition(s->body[b]), *q = dBodyGetQuaternion(s->body[b]);
        const dReal *v = dBodyGetLinearVel(s->body[b]), *w = dBodyGetAngularVel(s->body[b]);
        for (int k = 0; k < 3; k++)
            x[k] = p[k], x[7 + k] = v[k], x[10 + k] = w[k];
        for (int k = 0; k < 4; k++)
            x[3 + k] = q[k];
        x[13] = s->phi[b];
        x[14] = s->raw[b];
    }
    memcpy(&save[15 * nb], s->vel, sizeof *save * (size_t)n2);
    memcpy(&save[15 * nb + n2], s->pos, sizeof *save * (size_t)n2);
    double t = s->t, violation = s->violation;
    ode_chain *rows = malloc(sizeof *rows * ((size_t)s->nchain + 1));
    if (!rows) {
        free(save);
        return BOB_ERR_INTERNAL;
    }
    memcpy(rows, s->chain, sizeof *rows * (size_t)s->nchain);
    bob_status st = ode_step(s, err);
    if (st == BOB_OK) {
        /* the chains' rows as at t = 0, their tensions and the road's loads the trial
         * step's, those of t = 0 */
        for (int i = 0; i < s->nchain; i++) {
            ode_chain *ch = &s->chain[i];
            ch->row = rows[i].row;
            ch->taut_prev = ch->taut;
            ch->lambda_prev = ch->lambda;
            ch->tension = ch->lambda;
            s->chain_tension[ch->row.chain] = ch->tension;
        }
        for (int w = 0; w < m->nwheels; w++)
            s->wheel_load[w] = s->wheel_raw[w];
        for (int b = 0; b < nb; b++) {
            const double *x = &save[15 * b];
            const dReal *v = dBodyGetLinearVel(s->body[b]), *w = dBodyGetAngularVel(s->body[b]);
            double v1[3] = {v[0], v[1], v[2]}, w1[3] = {w[0], w[1], w[2]};
            dBodySetPosition(s->body[b], x[0], x[1], x[2]);
            dQuaternion q = {x[3], x[4], x[5], x[6]};
            dBodySetQuaternion(s->body[b], q);
            dBodySetLinearVel(s->body[b], x[7] - back * (v1[0] - x[7]),
                              x[8] - back * (v1[1] - x[8]), 0.0);
            dBodySetAngularVel(s->body[b], 0.0, 0.0, x[12] - back * (w1[2] - x[12]));
            s->phi[b] = x[13];
            s->raw[b] = x[14];
        }
        s->t = t;
        s->steps = 0;
        read_state(s); /* vraw: the half step's velocities, for the extrapolation */
        memcpy(s->vel, &save[15 * nb], sizeof *save * (size_t)n2);
        memcpy(s->pos, &save[15 * nb + n2], sizeof *save * (size_t)n2);
        s->violation = violation;
        /* the trial step's motor power is that of its start, t = 0 (the power before it
         * was only a placeholder) */
        s->driver_power = s->power_raw;
    }
    free(rows);
    free(save);
    return st;
}

/* The rolling resistance takes the road's normal loads of the step's start, which the
 * start does not know: trial steps that go back to the start (back = 0) give them (each
 * takes the loads of the one before; three leave ~crr^3 of the first's error, as in the
 * natural solver's start), then the half-kick's own. */
static bob_status half_kick(ode_ctx *s, bob_error *err)
{
    for (int pass = 0; pass < 3 && s->m->resistance.crr > 0; pass++) {
        bob_status st = half_kick_pass(s, 0.0, err);
        if (st != BOB_OK) return st;
    }
    return half_kick_pass(s, 0.5, err);
}

static bob_status ode_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                             bob_error *err)
{
    *ctx = NULL;
    bob_status st = validate(m, init, dt, err);
    if (st != BOB_OK) return st;
    bob_ode_options opt = bob_ode_get_options();
    if ((st = bob_ode_check_options(&opt, err)) != BOB_OK) return st;
    if (!ode_ready()) {
        bob_error_set(err, m, NULL,
                      "ODE backend: ODE cannot start (needs a double-precision "
                      "build of ODE 0.16)");
        return BOB_ERR_INTERNAL;
    }
    ode_ctx *s = calloc(1, sizeof *s);
    if (!s) return BOB_ERR_INTERNAL;
    int nb = m->nbodies, np = m->npoints;
    s->m = m;
    s->h = dt;
    s->opt = opt;
    s->body = calloc((size_t)nb, sizeof *s->body);
    s->phi = calloc((size_t)nb, sizeof *s->phi);
    s->raw = calloc((size_t)nb, sizeof *s->raw);
    s->offset = calloc((size_t)nb * BOB_BODY_MAX_POINTS * 2, sizeof *s->offset);
    s->point_body = calloc((size_t)np, sizeof *s->point_body);
    s->point_slot = calloc((size_t)np, sizeof *s->point_slot);
    s->slip0 = calloc((size_t)m->nwheels + 1, sizeof *s->slip0);
    s->motor = calloc((size_t)m->nlinks + 2, sizeof *s->motor);
    s->slider_rel0 = calloc((size_t)m->nsliders + 1, sizeof *s->slider_rel0);
    s->pos = calloc((size_t)np * 2, sizeof *s->pos);
    s->vel = calloc((size_t)np * 2, sizeof *s->vel);
    s->vraw = calloc((size_t)nb * 3, sizeof *s->vraw);
    s->vprev = calloc((size_t)nb * 3, sizeof *s->vprev);
    s->loads = calloc((size_t)bob_loads_max(m) + 1, sizeof *s->loads);
    s->chain = calloc((size_t)m->nchains + 1, sizeof *s->chain);
    s->chain_tension = calloc((size_t)m->nchains + 1, sizeof *s->chain_tension);
    s->chain_taut = calloc((size_t)m->nchains + 1, sizeof *s->chain_taut);
    s->wheel_fb = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_fb);
    s->wheel_raw = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_raw);
    s->wheel_load = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_load);
    if (!s->body || !s->phi || !s->raw || !s->offset || !s->point_body || !s->point_slot ||
        !s->slip0 || !s->motor || !s->slider_rel0 || !s->pos || !s->vel || !s->vraw || !s->vprev ||
        !s->loads || !s->chain || !s->chain_tension || !s->chain_taut || !s->wheel_fb ||
        !s->wheel_raw || !s->wheel_load) {
        ctx_free(s);
        bob_error_set(err, m, NULL, "ODE backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    jmp_buf env;
    if (setjmp(env)) {
        ode_guard = NULL;
        bob_error_set(err, m, NULL, "ODE backend: ODE refused the model: %s", ode_last_message);
        ctx_free(s);
        return BOB_ERR_INPUT;
    }
    ode_guard = &env;
    st = build(s, init, err);
    ode_guard = NULL;
    if (st != BOB_OK) {
        if (st == BOB_ERR_INTERNAL && !err->msg[0])
            bob_error_set(err, m, NULL, "ODE backend: cannot create the ODE world");
        ctx_free(s);
        return st;
    }
    read_state(s);
    ode_last_message[0] = 0;
    if ((st = half_kick(s, err)) != BOB_OK) {
        ctx_free(s);
        return st;
    }
    *ctx = s;
    return BOB_OK;
}

/* ---- stepping ------------------------------------------------------------------------ */

static bob_status fail_at(ode_ctx *s, bob_error *err, bob_status st, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static bob_status fail_at(ode_ctx *s, bob_error *err, bob_status st, const char *fmt, ...)
{
    char cause[BOB_MSG_MAX / 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cause, sizeof cause, fmt, ap);
    va_end(ap);
    if (ode_last_message[0])
        bob_error_set(err, s->m, NULL,
                      "ODE backend failed at t = %.6f s: %s (last ODE message: %s)", s->t + s->h,
                      cause, ode_last_message);
    else
        bob_error_set(err, s->m, NULL, "ODE backend failed at t = %.6f s: %s", s->t + s->h, cause);
    return st;
}

/* Zeroes what is out of the plane (position z, quaternion x and y, omega x and y). */
static void flatten(dBodyID b)
{
    const dReal *p = dBodyGetPosition(b), *q = dBodyGetQuaternion(b);
    const dReal *v = dBodyGetLinearVel(b), *w = dBodyGetAngularVel(b);
    dBodySetPosition(b, p[0], p[1], 0.0);
    double n = hypot(q[0], q[3]);
    if (n > 0) {
        dQuaternion f = {q[0] / n, 0.0, 0.0, q[3] / n};
        dBodySetQuaternion(b, f);
    }
    dBodySetLinearVel(b, v[0], v[1], 0.0);
    dBodySetAngularVel(b, 0.0, 0.0, w[2]);
}

/* After a step: the chains' tensions (the rows' reactions, forces of the step's start,
 * extrapolated a whole step to its end like the motors' power while the chain stays taut),
 * the freewheel taking up a slack run, the chain's residual in the violation, and the
 * road's normal loads (the rolling contacts' reactions, extrapolated the same way). 0 when
 * a chain has no upper run. */
static int chain_update(ode_ctx *s)
{
    const bob_model *m = s->m;
    for (int w = 0; w < m->nwheels; w++) {
        double n = s->wheel_fb[w].f1[1]; /* N: the road's push on the wheel */
        s->wheel_load[w] = s->steps > 1 ? 2 * n - s->wheel_raw[w] : n;
        s->wheel_raw[w] = n;
    }
    for (int i = 0; i < s->nchain; i++) {
        ode_chain *ch = &s->chain[i];
        const bob_chain *ck = &m->chains[ch->row.chain];
        /* the contact's force on the ring along n is |G| lambda */
        double lam = (ch->fb.f1[0] * ch->n[0] + ch->fb.f1[1] * ch->n[1]) / ch->gnorm;
        ch->lambda_prev = ch->lambda;
        ch->taut_prev = ch->taut;
        ch->lambda = lam;
        ch->taut = !ck->freewheel || lam > 0;
        if (!bob_chain_row_eval(m, s->pos, s->phi[ck->ring_body], s->phi[ck->cog_body], &ch->row))
            return 0;
        if (ck->freewheel && !ch->taut && ch->row.phi < 0) {
            ch->row.c0 += ch->row.phi; /* the cog overran: the freewheel takes the slack up */
            ch->row.phi = 0;
        }
        int both = ch->taut && ch->taut_prev && s->steps > 1;
        ch->tension = both ? 2 * lam - ch->lambda_prev : lam;
        if (ck->freewheel) ch->tension = fmax(ch->tension, 0.0); /* overshoot at a release */
        s->chain_tension[ch->row.chain] = ch->tension;
        s->chain_taut[ch->row.chain] = ch->taut;
        double gap = ck->freewheel ? fmax(ch->row.phi, 0.0) : fabs(ch->row.phi);
        s->violation = fmax(s->violation, gap);
    }
    return 1;
}

static bob_status ode_step_guarded(void *ctx, bob_error *err)
{
    ode_ctx *s = ctx;
    const bob_model *m = s->m;
    double h = s->h, t = s->t;
    /* a body spinning so fast that it would turn more than MAX_TURN in the step is refused
     * before ODE sees it (ODE's rotation update fails on such rates and aborts) */
    for (int b = 0; b < m->nbodies; b++) {
        const dReal *w = dBodyGetAngularVel(s->body[b]), *v = dBodyGetLinearVel(s->body[b]);
        if (!(fabs(w[2]) * h <= MAX_TURN) || !(hypot(v[0], v[1]) * h <= MAX_STEP_TRAVEL))
            return fail_at(s, err, BOB_ERR_DIVERGED,
                           "body '%s' moves too fast for the step (%.3g rad/s, %.3g m/s)",
                           m->bodies[b].name, fabs(w[2]), hypot(v[0], v[1]));
    }
    /* the loads at the start of the step */
    /* the rolling resistance with the road's loads now (those reported at t) */
    int nl = bob_loads_eval_rolling(m, s->pos, s->vel, t, BOB_LOADS_ALL,
                                    m->resistance.crr > 0 ? s->wheel_load : NULL, s->loads);
    for (int i = 0; i < nl; i++) {
        const bob_load *l = &s->loads[i];
        if (!isfinite(l->f[0]) || !isfinite(l->f[1]) || !isfinite(l->torque) ||
            !isfinite(l->p[0]) || !isfinite(l->p[1]))
            return fail_at(s, err, BOB_ERR_DIVERGED, "a load on body '%s' is not finite",
                           l->body >= 0 ? m->bodies[l->body].name : "ground");
        if (l->body < 0) continue; /* on the ground: nothing moves */
        dBodyID b = s->body[l->body];
        if (l->f[0] != 0 || l->f[1] != 0)
            dBodyAddForceAtPos(b, l->f[0], l->f[1], 0.0, l->p[0], l->p[1], 0.0);
        if (l->torque != 0) dBodyAddTorque(b, 0.0, 0.0, l->torque);
    }
    /* motor targets: reach alpha_des at the end of the step */
    for (int k = 0; k < s->nmotors; k++) {
        ode_motor *mo = &s->motor[k];
        double rel = s->phi[mo->body1] - (mo->body2 == BOB_GROUND ? 0.0 : s->phi[mo->body2]);
        double target = mo->rel0 + mo->rate * t;
        double vel = mo->rate + MOTOR_GAIN * (target - rel) / h;
        if (!isfinite(vel))
            return fail_at(s, err, BOB_ERR_DIVERGED, "the %s has a non-finite target", mo->what);
        dJointSetAMotorParam(mo->joint, dParamVel, vel);
    }
    /* rolling contacts under the hubs */
    dJointGroupEmpty(s->contacts);
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        double x = s->pos[2 * wh->hub], y = s->pos[2 * wh->hub + 1];
        double slip = x + wh->radius * s->phi[wh->body] - s->slip0[w];
        dContact c;
        memset(&c, 0, sizeof c);
        c.surface.mode = dContactFDir1 | dContactMu2 | dContactMotion1;
        c.surface.mu = dInfinity;
        c.surface.mu2 = 0.0;
        c.surface.motion1 = -SLIP_GAIN * slip / h;
        c.geom.pos[0] = x;
        c.geom.pos[1] = y - wh->radius;
        c.geom.normal[1] = 1.0;
        c.geom.depth = wh->radius - y;
        c.fdir1[0] = 1.0;
        if (!isfinite(c.geom.depth) || !isfinite(c.surface.motion1) || !isfinite(x))
            return fail_at(s, err, BOB_ERR_DIVERGED, "wheel '%s' has a non-finite contact",
                           wh->name);
        dJointID j = dJointCreateContact(s->world, s->contacts, &c);
        dJointAttach(j, s->body[wh->body], 0);
        dJointSetFeedback(j, &s->wheel_fb[w]);
    }
    /* the chain constraints: one row each, a force along G through the line point p */
    for (int i = 0; i < s->nchain; i++) {
        ode_chain *ch = &s->chain[i];
        const bob_chain *ck = &m->chains[ch->row.chain];
        if (!bob_chain_row_eval(m, s->pos, s->phi[ck->ring_body], s->phi[ck->cog_body], &ch->row))
            return fail_at(s, err, BOB_ERR_DIVERGED, "the chain's sprockets overlap");
        const bob_chain_row *r = &ch->row;
        /* the row: a force along G through the line point p, of unit direction n = G / |G|
         * (the row is Phi's divided by |G|) */
        double gn = hypot(r->g[0], r->g[1]), n[2] = {r->g[0] / gn, r->g[1] / gn};
        dContact c;
        memset(&c, 0, sizeof c);
        c.geom.pos[0] = r->p[0];
        c.geom.pos[1] = r->p[1];
        if (ck->freewheel) {
            /* the normal row: one-sided, it pulls the ring along +n (body 1) and the cog
             * along -n, never pushes; its depth is the stretch Phi / |G|, corrected in one
             * step */
            c.surface.mode = dContactSoftERP | dContactSoftCFM;
            c.surface.mu = 0.0;
            c.surface.soft_erp = MOTOR_GAIN;
            c.surface.soft_cfm = s->opt.cfm;
            c.geom.normal[0] = n[0];
            c.geom.normal[1] = n[1];
            c.geom.depth = r->phi / gn;
        } else {
            /* a fixed gear: the friction row along n, unbounded (mu infinite), its target
             * velocity the feedback of Phi; the normal row along z is idle (planar motion) */
            c.surface.mode = dContactFDir1 | dContactMu2 | dContactMotion1;
            c.surface.mu = dInfinity;
            c.surface.mu2 = 0.0;
            c.surface.motion1 = MOTOR_GAIN * r->phi / (gn * h);
            c.geom.normal[2] = 1.0;
            c.fdir1[0] = n[0];
            c.fdir1[1] = n[1];
        }
        ch->gnorm = gn;
        ch->n[0] = n[0];
        ch->n[1] = n[1];
        if (!isfinite(r->phi) || !isfinite(r->p[0]) || !isfinite(r->p[1]) || !isfinite(gn))
            return fail_at(s, err, BOB_ERR_DIVERGED, "the chain's row is not finite");
        dJointID j = dJointCreateContact(s->world, s->contacts, &c);
        dJointAttach(j, s->body[ck->ring_body], s->body[ck->cog_body]);
        dJointSetFeedback(j, &ch->fb);
    }
    int stepped =
        s->opt.stepper == BOB_ODE_QUICK ? dWorldQuickStep(s->world, h) : dWorldStep(s->world, h);
    if (!stepped) return fail_at(s, err, BOB_ERR_INTERNAL, "the ODE step failed (out of memory)");
    /* check the new state before anything else reads it */
    for (int b = 0; b < m->nbodies; b++) {
        dBodyID body = s->body[b];
        const dReal *p = dBodyGetPosition(body), *q = dBodyGetQuaternion(body);
        const dReal *v = dBodyGetLinearVel(body), *w = dBodyGetAngularVel(body);
        if (!bob_all_finite(p, 3) || !bob_all_finite(q, 4) || !bob_all_finite(v, 3) ||
            !bob_all_finite(w, 3))
            return fail_at(s, err, BOB_ERR_DIVERGED, "body '%s' has a non-finite state",
                           m->bodies[b].name);
        flatten(body);
        double raw = body_angle_raw(body), turn = wrap_pi(raw - s->raw[b]);
        if (fabs(turn) > MAX_TURN)
            return fail_at(s, err, BOB_ERR_DIVERGED,
                           "body '%s' turned %.3g rad in one step (use a smaller step)",
                           m->bodies[b].name, fabs(turn));
        s->raw[b] = raw;
        s->phi[b] += turn;
    }
    s->t = t + h;
    s->steps++;
    read_state(s);
    if ((s->nchain > 0 || m->resistance.crr > 0) && !chain_update(s))
        return fail_at(s, err, BOB_ERR_DIVERGED, "the chain's sprockets overlap");
    for (int w = 0; w < m->nwheels; w++) {
        double lift = s->pos[2 * m->wheels[w].hub + 1] - m->wheels[w].radius;
        if (lift > MAX_LIFT)
            return fail_at(s, err, BOB_ERR_DIVERGED,
                           "wheel '%s' lifted off the road (hub %.3g mm above its rolling "
                           "height): ODE's road can push but not pull, while the natural "
                           "solver's holds the wheel down",
                           m->wheels[w].name, lift * 1e3);
    }
    if (!(s->violation <= MAX_GAP))
        return fail_at(s, err, BOB_ERR_DIVERGED,
                       "the joints came apart (largest gap %.3g m; the step is too large or "
                       "the mechanism locked)",
                       s->violation);
    double power = 0, worst = 0;
    for (int k = 0; k < s->nmotors; k++) {
        ode_motor *mo = &s->motor[k];
        double w1 = dBodyGetAngularVel(s->body[mo->body1])[2];
        double w2 = mo->body2 == BOB_GROUND ? 0.0 : dBodyGetAngularVel(s->body[mo->body2])[2];
        power += mo->fb.t1[2] * w1 + (mo->body2 == BOB_GROUND ? 0.0 : mo->fb.t2[2] * w2);
        double rel = s->phi[mo->body1] - (mo->body2 == BOB_GROUND ? 0.0 : s->phi[mo->body2]);
        double e = fabs(rel - mo->rel0 - mo->rate * s->t);
        worst = fmax(worst, e);
        if (!(e <= MAX_ANGLE_ERROR))
            return fail_at(s, err, BOB_ERR_DIVERGED, "the %s is %.3g rad off its target", mo->what,
                           e);
    }
    for (int k = 0; k < m->nsliders; k++) {
        const bob_slider *sl = &m->sliders[k];
        double rel = s->phi[sl->body] - (sl->guide == BOB_GROUND ? 0.0 : s->phi[sl->guide]);
        double e = fabs(rel - s->slider_rel0[k]);
        worst = fmax(worst, e);
        if (!(e <= MAX_ANGLE_ERROR))
            return fail_at(s, err, BOB_ERR_DIVERGED, "slider '%s' turned %.3g rad on its guide",
                           sl->name, e);
    }
    /* the motors' torques of this step are the constraint forces of its start (symplectic
     * Euler read as leapfrog: forces at the whole steps, velocities at the half steps), with
     * the relative rates of its midpoint: extrapolate a whole step to its end */
    s->driver_power = s->steps > 1 ? 2 * power - s->power_raw : power;
    s->power_raw = power;
    s->angle_error = worst;
    return BOB_OK;
}

static bob_status ode_step(void *ctx, bob_error *err)
{
    ode_ctx *s = ctx;
    if (s->broken) {
        bob_error_set(err, s->m, NULL, "ODE backend: the world was abandoned after an ODE error");
        return BOB_ERR_DIVERGED;
    }
    jmp_buf env;
    if (setjmp(env)) {
        ode_guard = NULL;
        s->broken = 1;
        bob_error_set(err, s->m, NULL, "ODE backend: ODE failed at t = %.6f s: %s", s->t + s->h,
                      ode_last_message);
        return BOB_ERR_DIVERGED;
    }
    ode_guard = &env;
    bob_status st = ode_step_guarded(ctx, err);
    ode_guard = NULL;
    return st;
}

int bob_ode_trap_selftest(char *msg, size_t size)
{
    if (!msg) return -1;
    if (!ode_ready()) return -1;
    jmp_buf env;
    dWorldID w = dWorldCreate();
    dBodyID b = dBodyCreate(w);
    int trapped = 0;
    if (setjmp(env)) {
        trapped = 1;
    } else {
        ode_guard = &env;
        dMass mass;
        dMassSetZero(&mass);
        mass.mass = -1; /* ODE checks a mass before taking it: its debug handler fires */
        dBodySetMass(b, &mass);
    }
    ode_guard = NULL;
    snprintf(msg, size, "%s", trapped ? ode_last_message : "");
    dWorldDestroy(w);
    return trapped;
}

int bob_ode_step_trap_selftest(char *msg, size_t size)
{
    if (!msg) return -1;
    if (!ode_ready()) return -1;
    dThreadingImplementationID threading;
    dWorldID w = world_create(&threading);
    if (!w) return -1;
    dBodyID b = dBodyCreate(w);
    dBodySetAngularVel(b, 0, 0, 1e200); /* rad/s: the rotation update cannot normalize */
    int trapped = 0;
    jmp_buf env;
    if (setjmp(env)) {
        trapped = 1;
    } else {
        ode_guard = &env;
        dWorldStep(w, 1e-3);
    }
    ode_guard = NULL;
    snprintf(msg, size, "%s", trapped ? ode_last_message : "");
    world_destroy(w, threading, trapped);
    return trapped;
}

static void ode_state(const void *ctx, bob_backend_state *out)
{
    const ode_ctx *s = ctx;
    out->t = s->t;
    out->pos = s->pos;
    out->vel = s->vel;
    out->violation = s->violation;
    out->driver_power = s->driver_power;
    /* the road's loads (the rolling contacts' reactions) in the free-running variant, which
     * needs them for the rolling resistance; otherwise none (a lift-off stops the run) */
    out->wheel_load =
        bob_model_free_running(s->m) || s->m->resistance.crr > 0 ? s->wheel_load : NULL;
    out->link_torque = NULL;
    out->chain_tension = s->nchain ? s->chain_tension : NULL;
    out->chain_slack = 0;
    for (int k = 0; k < s->m->nchains; k++)
        out->chain_slack |= !s->chain_taut[k];
}

static void ode_stats(const void *ctx, bob_solver_stats *out)
{
    const ode_ctx *s = ctx;
    memset(out, 0, sizeof *out);
    out->steps = s->steps;
}

static void ode_destroy(void *ctx)
{
    ctx_free(ctx);
}

const bob_backend_ops bob_backend_ode = {
    .name = "ode",
    .create = ode_create,
    .step = ode_step,
    .state = ode_state,
    .stats = ode_stats,
    .destroy = ode_destroy,
};
