/* bobsim: one simulation run on a backend, with the bookkeeping done once, here. */
#include "nullarg.h"
#include "run.h"

#include "bob_limits.h"
#include "mechanics.h"
#include "natural.h"
#include "mujoco_backend.h"
#include "ode_backend.h"

#include <lapacke.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

bob_run_options bob_default_run_options(void)
{
    bob_run_options o = {0};
    o.backend = &bob_backend_natural;
    o.dt = 5e-3;
    o.revolutions = 4;
    o.duration = 1.0;
    o.start = BOB_START_AUTO;
    o.steady_tol = 1e-3;
    o.steady_max_periods = 40;
    return o;
}

void bob_run_free(bob_run *r)
{
    if (!r) return;
    free(r->samples);
    free(r->final_pos);
    free(r->final_vel);
    free(r->states);
    bob_initial_free(&r->initial);
    bob_initial_free(&r->equilibrium);
    memset(r, 0, sizeof *r);
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void record(const bob_model *m, const bob_backend_state *st, bob_sample *out)
{
    out->t = st->t;
    out->phase = bob_model_phase(m, st->t);
    out->violation = st->violation;
    out->driver_power = st->driver_power;
    bob_energy e = bob_energy_eval(m, st->pos, st->vel, st->t);
    out->energy = e.kinetic + e.gravity + e.spring;
    out->damper_power = e.damper_power;
    out->applied_power = e.applied_power;
    out->s = out->sd = 0;
    if (m->shock >= 0) bob_spring_state(m, m->shock, st->pos, st->vel, &out->s, &out->sd);
    out->hub_x = m->nwheels ? st->pos[2 * m->wheels[0].hub] : 0.0;
    out->gear_torque = NAN;
    for (int l = 0; l < m->nlinks; l++)
        if (m->links[l].coord >= 0 && m->links[l].ratio != 0) {
            if (st->link_torque) out->gear_torque = st->link_torque[l];
            break;
        }
    out->chain_torque = m->nchains ? bob_chain_cog_torque(m, 0, st->pos, st->t) : 0.0;
    out->chain_tension = m->nchains && st->chain_tension ? st->chain_tension[0] : NAN;
    out->chain_slack = st->chain_slack;
    bob_resistance_power(m, st->pos, st->vel, st->wheel_load, &out->drag_power,
                         &out->rolling_power);
    out->crank_angle = bob_crank_angle(m, st->pos, st->vel, &out->crank_rate);
    /* a free crank: the forcing phase is its angle (the torque follows it) */
    if (!m->ndrivers && isfinite(out->crank_angle)) out->phase = out->crank_angle;
    out->speed = m->nwheels ? st->vel[2 * m->wheels[0].hub] : 0.0;
    double mass = 0, momentum = 0;
    for (int b = 0; b < m->nbodies; b++) {
        bob_pose pose = bob_body_pose(m, b, st->pos);
        double c[2], v[2];
        bob_pose_apply(&pose, m->bodies[b].com, c);
        bob_body_point_velocity(m, b, st->pos, st->vel, c, v);
        mass += m->bodies[b].mass;
        momentum += m->bodies[b].mass * v[0];
    }
    out->com_speed = mass > 0 ? momentum / mass : 0.0;
}

/* Keeps the smallest road load on a wheel. */
static void track_wheels(const bob_model *m, const bob_backend_state *st, bob_run *r)
{
    if (!st->wheel_load) return;
    for (int w = 0; w < m->nwheels; w++)
        if (isnan(r->min_wheel_load) || st->wheel_load[w] < r->min_wheel_load) {
            r->min_wheel_load = st->wheel_load[w];
            r->min_wheel = w;
            r->min_wheel_t = st->t;
        }
}

/* Speed the driver implies through a gear on its coordinate and the first wheel. */
static double implied_speed(const bob_model *m)
{
    if (!m->ndrivers || !m->nwheels) return 0.0;
    const bob_coord *dc = &m->coords[m->drivers[0].coord];
    for (int l = 0; l < m->nlinks; l++) {
        int in = m->links[l].coord;
        if (in < 0) continue;
        const bob_coord *c = &m->coords[in];
        int twin = m->links[l].absolute && c->a == dc->a && c->b == dc->b; /* its absolute form */
        if (in == m->drivers[0].coord || twin)
            return fabs(m->drivers[0].speed * m->links[l].ratio) * m->wheels[0].radius;
    }
    return 0.0;
}

/* Energy balance: E(t) - E(0) = W_driver + W_applied - W_damper, powers integrated with
 * the trapezoidal rule. */
static void energy_balance(bob_run *r)
{
    double wd = 0, wa = 0, wc = 0, err = 0, scale = 0;
    const bob_sample *s = r->samples;
    for (int i = 1; i < r->nsamples; i++) {
        double h = s[i].t - s[i - 1].t;
        wd += 0.5 * h * (s[i].driver_power + s[i - 1].driver_power);
        wa += 0.5 * h * (s[i].applied_power + s[i - 1].applied_power);
        wa += 0.5 * h * (s[i].drag_power + s[i - 1].drag_power); /* the resistances' */
        wa += 0.5 * h * (s[i].rolling_power + s[i - 1].rolling_power);
        wc += 0.5 * h * (s[i].damper_power + s[i - 1].damper_power);
        double e = s[i].energy - s[0].energy - (wd + wa - wc);
        err = fmax(err, fabs(e));
        scale = fmax(
            scale, fmax(fabs(wd), fmax(fabs(wa), fmax(fabs(wc), fabs(s[i].energy - s[0].energy)))));
    }
    r->energy_error = err;
    r->work_scale = scale;
}

/* Steps and the step size for the run: a revolution is a whole number of steps. */
static bob_status plan_steps(const bob_model *m, const bob_run_options *opt, int revolutions,
                             bob_run *out, long *steps, bob_error *err)
{
    if (!(opt->dt >= BOB_MIN_DT && opt->dt <= BOB_MAX_DT)) {
        bob_error_set(err, m, NULL, "--dt must be in [%g, %g] s (is %g)", BOB_MIN_DT, BOB_MAX_DT,
                      opt->dt);
        return BOB_ERR_INPUT;
    }
    double n;
    if (m->ndrivers && m->drivers[0].speed != 0) {
        if (revolutions < 1 || revolutions > BOB_MAX_REVOLUTIONS) {
            bob_error_set(err, m, NULL, "--revolutions must be 1 to %d (is %d)",
                          BOB_MAX_REVOLUTIONS, revolutions);
            return BOB_ERR_INPUT;
        }
        double period = 2 * M_PI / fabs(m->drivers[0].speed);
        double per = ceil(period / opt->dt - 1e-9);
        if (!(per >= 1 && per * revolutions <= (double)BOB_MAX_STEPS)) {
            bob_error_set(err, m, NULL,
                          "too many steps (%.3g: %d revolutions of %.3g s at dt %g s; the limit "
                          "is %ld): use a larger --dt or fewer --revolutions",
                          per * revolutions, revolutions, period, opt->dt, (long)BOB_MAX_STEPS);
            return BOB_ERR_INPUT;
        }
        out->steps_per_rev = (int)per;
        out->dt = period / per;
        n = per * revolutions;
    } else {
        if (!(opt->duration > 0) || !(opt->duration <= BOB_MAX_DURATION)) {
            bob_error_set(err, m, NULL, "--duration must be in (0, %g] s", BOB_MAX_DURATION);
            return BOB_ERR_INPUT;
        }
        n = ceil(opt->duration / opt->dt - 1e-9);
        if (!(n >= 1 && n <= (double)BOB_MAX_STEPS)) {
            bob_error_set(err, m, NULL,
                          "too many steps (%.3g; the limit is %ld): use a larger --dt", n,
                          (long)BOB_MAX_STEPS);
            return BOB_ERR_INPUT;
        }
        out->dt = opt->duration / n;
    }
    *steps = (long)n;
    return BOB_OK;
}

/* The start state: opt->initial, or static equilibrium / assembly as opt->start says;
 * and the shock's static length. */
static bob_status start_state(bob_model *m, const bob_run_options *opt, bob_initial *init,
                              double *s_eq, bob_error *err)
{
    *s_eq = 0;
    if (opt->initial) {
        if (bob_initial_copy(opt->initial, init) != BOB_OK) {
            bob_error_set(err, m, NULL, "out of memory");
            return BOB_ERR_INTERNAL;
        }
        *s_eq = opt->s_eq;
        return BOB_OK;
    }
    bob_start start = opt->start;
    if (start == BOB_START_AUTO) start = (bob_start)m->start; /* the model file's choice */
    if (start == BOB_START_AUTO) start = m->nsprings ? BOB_START_EQUILIBRIUM : BOB_START_ASSEMBLED;
    if (start == BOB_START_ASSEMBLED) {
        /* a spring given by its sag length gets its free length from the statics first,
         * so that the run starts as drawn with the springs the model means */
        int sag = 0;
        for (int k = 0; k < m->nsprings; k++)
            sag |= m->springs[k].sag_length > 0;
        if (sag) {
            bob_initial eq;
            bob_status st = bob_natural_equilibrium(m, &eq, err);
            if (st != BOB_OK) return st;
            bob_initial_free(&eq);
        }
    }
    bob_status st = start == BOB_START_EQUILIBRIUM ? bob_natural_equilibrium(m, init, err)
                                                   : bob_natural_assemble(m, init, err);
    if (st == BOB_OK) st = bob_natural_set_velocities(m, init, err);
    if (st == BOB_OK && m->shock >= 0) {
        double rate;
        bob_spring_state(m, m->shock, init->pos, init->vel, s_eq, &rate);
    }
    return st;
}

/* Observes each state a backend reports (the start state included). */
typedef void (*observer)(void *user, const bob_backend_state *st);

/* Integrates out->initial for steps steps of out->dt on be into out's samples, final state,
 * violation, wheel loads, stats and wall time. */
static bob_status integrate(bob_model *m, const bob_backend_ops *be, long steps, observer obs,
                            void *user, int keep, bob_run *out, bob_error *err)
{
    size_t np2 = 2 * (size_t)m->npoints;
    free(out->states);
    out->states = NULL;
    if (keep) {
        if (steps + 1 > BOB_MAX_KEPT_STATES) {
            bob_error_set(err, m, NULL,
                          "whole states are kept for at most %d samples (the run has %ld): use "
                          "a larger --dt or fewer revolutions",
                          BOB_MAX_KEPT_STATES, steps + 1);
            return BOB_ERR_INPUT;
        }
        if ((double)(steps + 1) * 2.0 * (double)np2 > (double)BOB_MAX_KEPT_VALUES) {
            bob_error_set(err, m, NULL,
                          "whole states are kept for at most %ld numbers (%ld MiB; the run has "
                          "%ld samples of %zu numbers): use a larger --dt or fewer revolutions",
                          (long)BOB_MAX_KEPT_VALUES, (long)(BOB_MAX_KEPT_VALUES >> 17), steps + 1,
                          2 * np2);
            return BOB_ERR_INPUT;
        }
        out->states = malloc(sizeof *out->states * 2 * np2 * (size_t)(steps + 1) + 1);
        if (!out->states) {
            bob_error_set(err, m, NULL, "out of memory for the states");
            return BOB_ERR_INTERNAL;
        }
    }
    free(out->samples);
    out->samples = calloc((size_t)steps + 1, sizeof *out->samples);
    if (!out->final_pos) out->final_pos = malloc(sizeof *out->final_pos * np2 + 1);
    if (!out->final_vel) out->final_vel = malloc(sizeof *out->final_vel * np2 + 1);
    if (!out->samples || !out->final_pos || !out->final_vel) {
        bob_error_set(err, m, NULL, "out of memory for %ld samples", steps + 1);
        return BOB_ERR_INTERNAL;
    }
    void *ctx = NULL;
    bob_status st = be == &bob_backend_ode ? bob_ode_check_work(m, steps, err) : BOB_OK;
    if (st != BOB_OK) return st;
    st = be->create(m, &out->initial, out->dt, &ctx, err);
    if (st != BOB_OK) return st;
    bob_backend_state bs;
    be->state(ctx, &bs);
    record(m, &bs, &out->samples[0]);
    if (out->states) {
        memcpy(out->states, bs.pos, sizeof *out->states * np2);
        memcpy(out->states + np2, bs.vel, sizeof *out->states * np2);
    }
    if (obs) obs(user, &bs);
    out->max_violation = 0;
    out->min_wheel_load = NAN;
    out->min_wheel = -1;
    track_wheels(m, &bs, out);
    double t0 = now_seconds();
    for (long i = 1; i <= steps; i++) {
        if ((st = bob_check_interrupt(m, bs.t, err)) != BOB_OK) break;
        st = be->step(ctx, err);
        if (st != BOB_OK) break;
        be->state(ctx, &bs);
        record(m, &bs, &out->samples[i]);
        if (out->states) {
            memcpy(out->states + 2 * np2 * (size_t)i, bs.pos, sizeof *out->states * np2);
            memcpy(out->states + 2 * np2 * (size_t)i + np2, bs.vel, sizeof *out->states * np2);
        }
        if (obs) obs(user, &bs);
        track_wheels(m, &bs, out);
        out->max_violation = fmax(out->max_violation, bs.violation);
    }
    out->wall_seconds = now_seconds() - t0;
    if (st == BOB_OK) {
        memcpy(out->final_pos, bs.pos, sizeof *out->final_pos * np2);
        memcpy(out->final_vel, bs.vel, sizeof *out->final_vel * np2);
        out->nsamples = (int)steps + 1;
    }
    be->stats(ctx, &out->stats);
    be->destroy(ctx);
    return st;
}

bob_status bob_run_check_steps(const bob_model *m, const bob_run_options *opt, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_run_check_steps", "m");
    if (!opt) return bob_null_arg(err, "bob_run_check_steps", "opt");
    bob_run scratch;
    long steps;
    memset(&scratch, 0, sizeof scratch);
    return plan_steps(m, opt, opt->steady ? 1 : opt->revolutions, &scratch, &steps, err);
}

static const volatile sig_atomic_t *interrupt_flag;

void bob_set_interrupt_flag(const volatile sig_atomic_t *flag)
{
    interrupt_flag = flag;
}

bob_status bob_check_interrupt(const bob_model *m, double t, bob_error *err)
{
    int sig = interrupt_flag ? *interrupt_flag : 0;
    if (!sig) return BOB_OK;
    bob_error_set(err, m, NULL, "interrupted by signal %d at t = %.6f s", sig, t);
    return sig == SIGINT ? BOB_INTERRUPTED_INT : BOB_INTERRUPTED_TERM;
}

/* The measurements over the last revolution, the energy balance and the speeds. */
static void finish(const bob_model *m, bob_run *out)
{
    energy_balance(out);
    out->implied_speed = implied_speed(m);
    int per = out->steps_per_rev, steps = out->nsamples - 1;
    if (per > 0 && steps >= per) {
        int first = steps - per;
        double c = m->shock >= 0 ? m->springs[m->shock].damping : 0.0;
        int harmonic = m->ntorques ? m->torques[0].harmonic : 2;
        if (m->shock >= 0)
            out->metrics = bob_measure(out->samples, first, per, out->s_eq, c, harmonic);
        out->speed = (out->samples[steps].hub_x - out->samples[first].hub_x) /
                     (out->samples[steps].t - out->samples[first].t);
    }
}

/* ---- the periodic steady state by shooting (see run.h) -------------------------------- */

#define SHOOT_TANGENTS 24 /* tangents sampled along the first period, for the monodromy */
/* an orbit is taken as unstable when its largest multiplier's modulus (Broyden's estimate)
 * exceeds this: an undamped bike's lie on the unit circle (1.0008 and 1.0032 estimated at
 * 10 and 20 N m), the orbits met with the bumpers estimated at 1.06 to 1.38 */
#define SHOOT_UNSTABLE 1.02

typedef struct shoot_watch {
    bob_reduced *r;   /* projects the states */
    bob_reduced *tan; /* evaluates the tangents (its own configuration follows the run) */
    int f;
    double lo[16], hi[16]; /* range of z, z' over the period */
    /* along the first period: K, C every stride steps, at times t (s) */
    int stride, calls, ntan;
    double t[SHOOT_TANGENTS + 2], K[SHOOT_TANGENTS + 2][64], C[SHOOT_TANGENTS + 2][64];
    bob_status st;
} shoot_watch;

static bob_status tangent_of(bob_reduced *r, const double *x, double t, double *K, double *C);

static void watch_state(void *user, const bob_backend_state *st)
{
    shoot_watch *w = user;
    double x[16];
    bob_reduced_project(w->r, st->pos, st->vel, x, x + w->f);
    for (int k = 0; k < 2 * w->f; k++) {
        w->lo[k] = fmin(w->lo[k], x[k]);
        w->hi[k] = fmax(w->hi[k], x[k]);
    }
    if (w->stride > 0 && w->calls++ % w->stride == 0 && w->ntan < SHOOT_TANGENTS + 2 &&
        w->st == BOB_OK) {
        w->t[w->ntan] = st->t;
        /* the fast path starts the tangent's position problems from the run's state (the
         * reference, from the last tangent's, some steps back) */
        if (bob_natural_path() == BOB_PATH_FAST) bob_reduced_start_from(w->tan, st->pos);
        w->st = tangent_of(w->tan, x, st->t, w->K[w->ntan], w->C[w->ntan]);
        w->ntan++;
    }
}

/* Monodromy of the linear variational equation x' = A(t) x, A = [[0, I], [K(t), C(t)]]
 * (n = 2f) over [t_0, t_last], K and C interpolated linearly between the sampled times,
 * by the classical Runge-Kutta rule with a step far below the system's time scales. */
static void linear_monodromy(const shoot_watch *w, double *phi)
{
    int f = w->f, n = 2 * f, nt = w->ntan;
    double T = w->t[nt - 1] - w->t[0], norm = 0;
    for (int j = 0; j < nt; j++)
        for (int a = 0; a < f * f; a++)
            norm = fmax(norm, fabs(w->K[j][a]) + fabs(w->C[j][a]));
    int steps = (int)fmin(1e5, fmax(200.0, ceil(T * sqrt(norm + 1.0) * 50)));
    double h = T / steps;
    memset(phi, 0, sizeof *phi * (size_t)n * n);
    for (int k = 0; k < n; k++)
        phi[k + k * n] = 1.0;
    double k1[256], k2[256], k3[256], k4[256], y[256];
    double *stage[4] = {k1, k2, k3, k4};
    for (int s = 0; s < steps; s++) {
        double ts[4] = {s * h, (s + 0.5) * h, (s + 0.5) * h, (s + 1) * h};
        for (int q = 0; q < 4; q++) {
            const double *from = q == 0 ? phi : y;
            /* A at ts[q]: linear between the sampled tangents */
            double tt = w->t[0] + ts[q], K[64], C[64];
            int j = 0;
            while (j < nt - 2 && w->t[j + 1] < tt)
                j++;
            double span = w->t[j + 1] - w->t[j], a = span > 0 ? (tt - w->t[j]) / span : 0.0;
            a = fmin(1.0, fmax(0.0, a));
            for (int e = 0; e < f * f; e++) {
                K[e] = (1 - a) * w->K[j][e] + a * w->K[j + 1][e];
                C[e] = (1 - a) * w->C[j][e] + a * w->C[j + 1][e];
            }
            double *out = stage[q];
            for (int c = 0; c < n; c++)
                for (int r = 0; r < f; r++) {
                    out[r + c * n] = from[f + r + c * n];
                    double acc = 0;
                    for (int b = 0; b < f; b++)
                        acc += K[r + b * f] * from[b + c * n] + C[r + b * f] * from[f + b + c * n];
                    out[f + r + c * n] = acc;
                }
            if (q < 3) {
                double frac = q == 2 ? 1.0 : 0.5;
                for (int e = 0; e < n * n; e++)
                    y[e] = phi[e] + frac * h * out[e];
            }
        }
        for (int e = 0; e < n * n; e++)
            phi[e] += h / 6 * (k1[e] + 2 * k2[e] + 2 * k3[e] + k4[e]);
    }
}

/* K, C at time tt (s): linear between the sampled tangents. */
static void tangent_at(const shoot_watch *w, double tt, double *K, double *C)
{
    int f = w->f, nt = w->ntan, j = 0;
    while (j < nt - 2 && w->t[j + 1] < tt)
        j++;
    double span = w->t[j + 1] - w->t[j], a = span > 0 ? (tt - w->t[j]) / span : 0.0;
    a = fmin(1.0, fmax(0.0, a));
    for (int e = 0; e < f * f; e++) {
        K[e] = (1 - a) * w->K[j][e] + a * w->K[j + 1][e];
        C[e] = (1 - a) * w->C[j][e] + a * w->C[j + 1][e];
    }
}

/* The fast path's monodromy: that of the integrator's own period map, the trapezoidal
 * rule's variational equation over the period's steps of h (s),
 *   dz1 = dz0 + h dz0' + h^2/4 (da0 + da1),  dz1' = dz0' + h/2 (da0 + da1),
 *   da = K dz + C dz'  (K, C between the sampled tangents),
 * one 2f x 2f solve a step. The continuous system's monodromy (linear_monodromy) differs
 * from the discrete map's by the rule's error, ~(w h)^2 / 12 of it; Newton with it then
 * converges linearly at that rate (3e-3 on the bikes at 5 ms). */
static void discrete_monodromy(const shoot_watch *w, int steps, double h, double *phi)
{
    int f = w->f, n = 2 * f;
    memset(phi, 0, sizeof *phi * (size_t)n * n);
    for (int k = 0; k < n; k++)
        phi[k + k * n] = 1.0;
    double K0[64], C0[64], K1[64], C1[64];
    tangent_at(w, w->t[0], K0, C0);
    for (int st = 0; st < steps; st++) {
        tangent_at(w, w->t[0] + (st + 1) * h, K1, C1);
        double A[256], rhs[256];
        int ipiv[16];
        for (int c = 0; c < n; c++)
            for (int r = 0; r < f; r++) {
                double a0 = 0;
                for (int b = 0; b < f; b++)
                    a0 += K0[r + b * f] * phi[b + c * n] + C0[r + b * f] * phi[f + b + c * n];
                rhs[r + c * n] = phi[r + c * n] + h * phi[f + r + c * n] + h * h / 4 * a0;
                rhs[f + r + c * n] = phi[f + r + c * n] + h / 2 * a0;
            }
        for (int r = 0; r < f; r++)
            for (int b = 0; b < f; b++) {
                double id = r == b ? 1.0 : 0.0;
                A[r + b * n] = id - h * h / 4 * K1[r + b * f];
                A[r + (f + b) * n] = -h * h / 4 * C1[r + b * f];
                A[f + r + b * n] = -h / 2 * K1[r + b * f];
                A[f + r + (f + b) * n] = id - h / 2 * C1[r + b * f];
            }
        if (LAPACKE_dgesv(LAPACK_COL_MAJOR, n, n, A, n, ipiv, rhs, n) != 0) return;
        memcpy(phi, rhs, sizeof *phi * (size_t)n * n);
        memcpy(K0, K1, sizeof K0);
        memcpy(C0, C1, sizeof C0);
    }
}

/* K = dz''/dz and C = dz''/dz' at (z, z', t) by central differences. */
static bob_status tangent_of(bob_reduced *r, const double *x, double t, double *K, double *C)
{
    int f = bob_reduced_dim(r);
    double z[8], zd[8], ap[8], am[8];
    for (int c = 0; c < f; c++) {
        for (int pass = 0; pass < 2; pass++) {
            memcpy(z, x, sizeof *z * (size_t)f);
            memcpy(zd, x + f, sizeof *zd * (size_t)f);
            double *v = pass ? zd : z, base = v[c];
            double h = pass ? 1e-4 * fmax(1.0, fabs(base)) : 1e-6 * fmax(1.0, fabs(base));
            v[c] = base + h;
            bob_status st = bob_reduced_accel(r, z, zd, t, ap);
            if (st != BOB_OK) return st;
            v[c] = base - h;
            if ((st = bob_reduced_accel(r, z, zd, t, am)) != BOB_OK) return st;
            for (int q = 0; q < f; q++)
                (pass ? C : K)[q + c * f] = (ap[q] - am[q]) / (2 * h);
        }
    }
    return BOB_OK;
}

static bob_status simulate_steady(bob_model *m, const bob_run_options *opt, bob_run *out,
                                  bob_error *err);

#define LINEAR_SAMPLES 24 /* forcing samples over a period for the linear start: harmonics 0-11 */

/* The fast path's start of the shooting: the periodic response of the reduced dynamics
 * linearized about the static equilibrium x_eq = (z_eq, 0),
 *   z'' = K (z - z_eq) + C z' + F(t),   F(t) = z''(z_eq, 0, t),
 * with K, C the tangent at t = 0 (tangent_of) and the forcing F, the accelerations at the
 * equilibrium's configuration as the driver turns (the torque's harmonics, the moving legs'
 * inertia), sampled at LINEAR_SAMPLES times over the period T = 2 pi / omega. Harmonic
 * balance on this linear system is exact harmonic by harmonic: with
 * F = A_0 + sum_k (A_k cos k w t + B_k sin k w t), the response
 * z = z_eq + Z_0 + sum_k (P_k cos k w t + Q_k sin k w t) has -K Z_0 = A_0 and
 *   [-(k w)^2 - K, -k w C; k w C, -(k w)^2 - K] [P_k; Q_k] = [A_k; B_k],
 * and the start is its value at t = 0: z = z_eq + Z_0 + sum P_k, z' = sum k w Q_k. The
 * shooting's first period then runs near the periodic orbit instead of along the start
 * transient from rest, so the monodromy sampled along it, and the Newton step it gives,
 * are those of the orbit: on the bikes the second period meets the tolerance (from rest,
 * the third). x (2f) receives the start; non-zero when the linear system is singular or
 * an evaluation failed (the caller then starts from the equilibrium). */
static int linear_start(bob_reduced *r, const double *xeq, double period, double *x)
{
    int f = bob_reduced_dim(r), n = 2 * f;
    double K[64], C[64], F[LINEAR_SAMPLES][8];
    if (tangent_of(r, xeq, 0.0, K, C) != BOB_OK) return 1;
    for (int j = 0; j < LINEAR_SAMPLES; j++)
        if (bob_reduced_accel(r, xeq, xeq + f, period * j / LINEAR_SAMPLES, F[j]) != BOB_OK)
            return 1;
    double w = 2 * M_PI / period;
    for (int k = 0; k < n; k++)
        x[k] = xeq[k];
    for (int h = 0; h < LINEAR_SAMPLES / 2; h++) {
        double rhs[16], A[256];
        int ipiv[16], dim = h ? n : f;
        memset(rhs, 0, sizeof rhs);
        for (int j = 0; j < LINEAR_SAMPLES; j++) {
            double ph = 2 * M_PI * h * j / LINEAR_SAMPLES, c = cos(ph), sn = sin(ph);
            for (int q = 0; q < f; q++) {
                rhs[q] += (h ? 2.0 : 1.0) / LINEAR_SAMPLES * F[j][q] * c;
                if (h) rhs[f + q] += 2.0 / LINEAR_SAMPLES * F[j][q] * sn;
            }
        }
        double kw = h * w;
        for (int a = 0; a < dim; a++)
            for (int b = 0; b < dim; b++) {
                int ra = a % f, rb = b % f, ba = a / f, bb = b / f;
                double v = ba == bb ? -K[ra + rb * f] - (ra == rb ? kw * kw : 0.0)
                                    : (ba ? kw : -kw) * C[ra + rb * f];
                A[a + b * dim] = v;
            }
        if (LAPACKE_dgesv(LAPACK_COL_MAJOR, dim, 1, A, dim, ipiv, rhs, dim) != 0) return 1;
        for (int q = 0; q < f; q++) {
            x[q] += rhs[q];
            if (h) x[f + q] += kw * rhs[f + q];
        }
    }
    for (int k = 0; k < n; k++)
        if (!isfinite(x[k])) return 1;
    return 0;
}

/* Records the projected state once, at the step `at`. */
typedef struct period_mark {
    const bob_reduced *r;
    long at, calls;
    int f;
    double x[16];
} period_mark;

static void mark_state(void *user, const bob_backend_state *st)
{
    period_mark *p = user;
    if (p->calls++ == p->at) bob_reduced_project(p->r, st->pos, st->vel, p->x, p->x + p->f);
}

/* Another backend's steady state: the natural solver's periodic state (shooting), then
 * the backend's own stepping from there, uninterrupted over STEADY_SETTLE periods, of
 * which the last is measured; the residual is that of the backend's own period map over
 * the last period. (Restarting the backend every period would add its start-up step to
 * the period map.) */
#define STEADY_SETTLE 3
static bob_status steady_other_backend(bob_model *m, const bob_run_options *opt,
                                       const bob_backend_ops *be, bob_run *out, bob_error *err)
{
    bob_run_options no = *opt;
    no.backend = &bob_backend_natural;
    bob_run nat;
    double t0 = now_seconds();
    bob_status st = simulate_steady(m, &no, &nat, err);
    if (st != BOB_OK) return st;
    bob_reduced *r = NULL;
    bob_initial start;
    double s_eq = nat.s_eq;
    bob_initial eq;
    st = bob_initial_copy(&nat.initial, &start);
    if (st == BOB_OK) st = bob_initial_copy(&nat.equilibrium, &eq);
    int periods = nat.steady_periods;
    bob_run_free(&nat);
    if (st == BOB_OK) st = bob_reduced_new(m, &start, BOB_LOADS_ALL, &r, err);
    /* more periods while the backend's own period map has not settled to the tolerance */
    for (int settle = STEADY_SETTLE; st == BOB_OK; settle *= 2) {
        long steps;
        bob_run_free(out);
        if ((st = plan_steps(m, opt, settle, out, &steps, err)) != BOB_OK) break;
        if ((st = bob_initial_copy(&start, &out->initial)) != BOB_OK) break;
        out->s_eq = s_eq;
        int f = bob_reduced_dim(r);
        period_mark mark = {.r = r, .at = steps - out->steps_per_rev, .f = f};
        if ((st = integrate(m, be, steps, mark_state, &mark, opt->keep_states, out, err)) != BOB_OK)
            break;
        double x[16], lo[16], hi[16], residual = 0;
        bob_reduced_project(r, out->final_pos, out->final_vel, x, x + f);
        for (int k = 0; k < 2 * f; k++) {
            lo[k] = INFINITY;
            hi[k] = -INFINITY;
        }
        for (long i = mark.at; i <= steps; i++) { /* the shock's range over the period */
            lo[0] = fmin(lo[0], out->samples[i].s);
            hi[0] = fmax(hi[0], out->samples[i].s);
            lo[f] = fmin(lo[f], out->samples[i].sd);
            hi[f] = fmax(hi[f], out->samples[i].sd);
        }
        for (int k = 0; k < 2 * f; k++) {
            double size = hi[k] > lo[k] ? hi[k] - lo[k] : 1e-9 * fmax(1.0, fabs(x[k]));
            residual = fmax(residual, fabs(x[k] - mark.x[k]) / size);
        }
        out->steady_residual = residual;
        out->steady_periods = periods + settle;
        if (residual <= opt->steady_tol) {
            finish(m, out);
            st = bob_initial_copy(&eq, &out->equilibrium);
            break;
        }
        if (2 * settle > opt->steady_max_periods) {
            bob_error_set(err, m, NULL,
                          "no periodic steady state on %s in %d periods (residual %.3g, "
                          "tolerance %.3g)",
                          be->name, settle, residual, opt->steady_tol);
            st = BOB_ERR_DIVERGED;
        }
    }
    bob_initial_free(&start);
    bob_initial_free(&eq);
    out->steady_seconds = now_seconds() - t0;
    bob_reduced_free(r);
    return st;
}

/* The spectral radius of B + I (n x n, column-major): the largest modulus of the period
 * map's multipliers when B approximates d(P(x) - x)/dx; 0 if LAPACK fails. */
static double monodromy_radius(const double *B, int n)
{
    double mono[256], wr[16], wi[16], rho = 0;
    for (int a = 0; a < n * n; a++)
        mono[a] = B[a] + (a % (n + 1) == 0 ? 1.0 : 0.0);
    if (LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, mono, n, wr, wi, NULL, 1, NULL, 1) != 0)
        return 0;
    for (int k = 0; k < n; k++)
        rho = fmax(rho, hypot(wr[k], wi[k]));
    return rho;
}

/* ---- the free-running variant's steady state (a chain constraint, a free crank) ------- */

/* The free-running bike is autonomous: its forcing follows the crank's angle, not time, so
 * its periodic orbit has an unknown period T (one crank revolution). Shooting on the
 * reduced state x = (z, z') of the independent coordinates (the crank angle theta among
 * them), with the phase condition theta(0) = theta_0 (the start's crank angle): the
 * unknowns u are the other 2f - 1 components of x, and the period is the time the crank
 * takes to turn once from there, the return time to the section theta = theta_0 + 2 pi
 * (found within the step by cubic Hermite interpolation of theta, the state there by
 * Hermite interpolation of z and quadratic interpolation of z'). The residual is
 * G(u) = x(T) - x(0) without theta. Solving for T through the section rather than as a
 * free unknown keeps the Newton iteration away from the crank's within-stroke
 * acceleration, which makes x(T) oscillate with T. With match_cadence the period is given
 * (T = 60 / cadence) and the grade is a further unknown, its equation T(u) = the given T:
 * the grade at which the rider's torque turns the crank at that mean cadence. Newton's
 * method, its first Jacobian by forward differences (one return per unknown), later ones
 * Broyden updates; the state is accepted when every component of G is within steady_tol
 * of that component's range over the period (the return time: of the period), as for
 * the constrained model. The accepted orbit is integrated once more over exactly its
 * period, in N = T / dt (rounded) steps of T / N, for the samples and the measurements. */

typedef struct free_shoot {
    bob_model *m;
    const bob_backend_ops *be;
    bob_reduced *r;
    int f, crank; /* dimension, the crank angle's place among z */
    double dt;    /* s */
    int match;    /* 1: the grade (percent) is an unknown, the period given */
    double period, theta0;
    long steps; /* of the last return */
} free_shoot;

/* x from u (theta_0 in its place). */
static void free_unpack(const free_shoot *fs, const double *u, double *x)
{
    int n = 2 * fs->f, k = 0;
    for (int c = 0; c < n; c++)
        x[c] = c == fs->crank ? fs->theta0 : u[k++];
}

/* The return from u to the section: G(u) into g and the scales of its components (their
 * ranges over the period) into range; *T the return time. */
static bob_status free_return(free_shoot *fs, const double *u, double *g, double *range, double *T,
                              bob_error *err)
{
    int f = fs->f, n = 2 * f, nu = fs->match ? n : n - 1;
    double x[16];
    free_unpack(fs, u, x);
    if (fs->match) { /* the grade, and the springs' sag at it, as the statics give it */
        bob_status st = bob_model_set_operating(fs->m, NAN, NAN, u[n - 1], err);
        if (st != BOB_OK) return st;
        bob_initial eq;
        if ((st = bob_natural_equilibrium(fs->m, &eq, err)) != BOB_OK) return st;
        bob_initial_free(&eq);
    }
    bob_initial init;
    bob_status st = bob_reduced_state(fs->r, x, x + f, 0.0, &init, err);
    if (st != BOB_OK) return st;
    void *ctx = NULL;
    st = fs->be->create(fs->m, &init, fs->dt, &ctx, err);
    bob_initial_free(&init);
    if (st != BOB_OK) return st;
    double target = fs->theta0 + 2 * M_PI, lo[16], hi[16];
    double xs[3][16], ts[3]; /* the last three states */
    long max_steps = (long)ceil(20.0 * fs->period / fs->dt) + 10;
    bob_backend_state bs;
    fs->be->state(ctx, &bs);
    bob_reduced_project(fs->r, bs.pos, bs.vel, xs[2], xs[2] + f);
    ts[2] = bs.t;
    memcpy(xs[1], xs[2], sizeof xs[1]);
    ts[1] = ts[2];
    for (int c = 0; c < n; c++)
        lo[c] = hi[c] = xs[2][c];
    long k;
    int crossed = 0;
    for (k = 1; k <= max_steps && st == BOB_OK; k++) {
        if ((st = bob_check_interrupt(fs->m, bs.t, err)) != BOB_OK) break;
        if ((st = fs->be->step(ctx, err)) != BOB_OK) break;
        fs->be->state(ctx, &bs);
        memcpy(xs[0], xs[1], sizeof xs[0]);
        memcpy(xs[1], xs[2], sizeof xs[1]);
        ts[0] = ts[1];
        ts[1] = ts[2];
        bob_reduced_project(fs->r, bs.pos, bs.vel, xs[2], xs[2] + f);
        ts[2] = bs.t;
        /* the projection reads angles near the reduced system's own state: unwrap the
         * crank's, which turns once */
        double turn = xs[2][fs->crank] - xs[1][fs->crank];
        xs[2][fs->crank] -= 2 * M_PI * floor(turn / (2 * M_PI) + 0.5);
        for (int c = 0; c < n; c++) {
            lo[c] = fmin(lo[c], xs[2][c]);
            hi[c] = fmax(hi[c], xs[2][c]);
        }
        if (xs[2][fs->crank] >= target) {
            crossed = 1;
            break;
        }
    }
    fs->be->destroy(ctx);
    if (st != BOB_OK) return st;
    if (!crossed || k < 3) {
        bob_error_set(err, fs->m, NULL,
                      "free-running steady state: the crank did not turn once in %.3g s (the "
                      "rider's torque cannot keep it turning)",
                      max_steps * fs->dt);
        return BOB_ERR_DIVERGED;
    }
    fs->steps = k;
    /* the crossing within the last step: cubic Hermite of theta on [t1, t2], by bisection */
    double h = ts[2] - ts[1], a = 0, b = 1, s = 0.5;
    const double *p1 = xs[1], *p2 = xs[2];
    for (int it = 0; it < 60; it++) {
        s = 0.5 * (a + b);
        double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
        double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
        double th = h00 * p1[fs->crank] + h10 * h * p1[f + fs->crank] + h01 * p2[fs->crank] +
                    h11 * h * p2[f + fs->crank];
        if (th < target)
            a = s;
        else
            b = s;
    }
    double tc = ts[1] + s * h, xc[16];
    double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    for (int c = 0; c < f; c++)
        xc[c] = h00 * p1[c] + h10 * h * p1[f + c] + h01 * p2[c] + h11 * h * p2[f + c];
    for (int c = f; c < n; c++) { /* quadratic through the last three */
        double l0 = (tc - ts[1]) * (tc - ts[2]) / ((ts[0] - ts[1]) * (ts[0] - ts[2]));
        double l1 = (tc - ts[0]) * (tc - ts[2]) / ((ts[1] - ts[0]) * (ts[1] - ts[2]));
        double l2 = (tc - ts[0]) * (tc - ts[1]) / ((ts[2] - ts[0]) * (ts[2] - ts[1]));
        xc[c] = l0 * xs[0][c] + l1 * xs[1][c] + l2 * xs[2][c];
    }
    *T = tc;
    int j = 0;
    for (int c = 0; c < n; c++) {
        if (c == fs->crank) continue;
        g[j] = xc[c] - x[c];
        range[j] = fmax(hi[c] - lo[c], 1e-9 * fmax(1.0, fabs(x[c])));
        j++;
    }
    if (fs->match) {
        g[nu - 1] = tc - fs->period;
        range[nu - 1] = fs->period;
    }
    return BOB_OK;
}

/* The free-running metrics of the period in out: samples from .. steps (the whole run, or
 * its last crank revolution). */
static void free_metrics(const bob_model *m, bob_run *out, long from)
{
    bob_free_metrics *fm = &out->free;
    const bob_sample *s = out->samples + from;
    long N = out->nsamples - 1 - from;
    double T = s[N].t - s[0].t;
    memset(fm, 0, sizeof *fm);
    fm->known = 1;
    fm->period = T;
    fm->cadence = 60.0 / T;
    fm->grade = 100 * m->grade;
    fm->mean_speed = (s[N].hub_x - s[0].hub_x) / T;
    fm->speed_min = fm->crank_min = fm->tension_min = INFINITY;
    fm->speed_max = fm->crank_max = fm->tension_max = -INFINITY;
    double wr = 0, wd = 0, wdr = 0, wro = 0, wt = 0, crank_mean = 0;
    for (long i = 0; i <= N; i++) {
        fm->speed_min = fmin(fm->speed_min, s[i].com_speed);
        fm->speed_max = fmax(fm->speed_max, s[i].com_speed);
        double rpm = s[i].crank_rate * 60 / (2 * M_PI);
        fm->crank_min = fmin(fm->crank_min, rpm);
        fm->crank_max = fmax(fm->crank_max, rpm);
        fm->tension_min = fmin(fm->tension_min, s[i].chain_tension);
        fm->tension_max = fmax(fm->tension_max, s[i].chain_tension);
        if (i < N && (s[i].chain_slack || s[i].chain_tension < 0)) fm->slack_samples++;
        if (i == 0) continue;
        double h = s[i].t - s[i - 1].t;
        wr += 0.5 * h * (s[i].applied_power + s[i - 1].applied_power);
        wd += 0.5 * h * (s[i].damper_power + s[i - 1].damper_power);
        wdr -= 0.5 * h * (s[i].drag_power + s[i - 1].drag_power);
        wro -= 0.5 * h * (s[i].rolling_power + s[i - 1].rolling_power);
        wt += 0.5 * h * (s[i].chain_tension + s[i - 1].chain_tension);
        crank_mean += 0.5 * h * (s[i].crank_rate + s[i - 1].crank_rate);
    }
    crank_mean *= 60 / (2 * M_PI) / T;
    fm->rider_power = wr / T;
    fm->damper_power = wd / T;
    fm->drag_power = wdr / T;
    fm->rolling_power = wro / T;
    fm->tension_mean = wt / T;
    fm->damper_share = fm->rider_power > 0 ? fm->damper_power / fm->rider_power : NAN;
    fm->speed_fluctuation = (fm->speed_max - fm->speed_min) / fm->mean_speed;
    fm->cadence_fluctuation = (fm->crank_max - fm->crank_min) / crank_mean;
}

/* Broyden's rank-one update of a shooting Jacobian B (n x n, column-major) after the step
 * from xprev to x changed the residual from gprev to g: B += (dg - B dx) dx^T / dx^T dx. */
static void broyden_update(double *B, int n, const double *x, const double *xprev, const double *g,
                           const double *gprev)
{
    double dx[16], dg[16], dd = 0;
    for (int k = 0; k < n; k++) {
        dx[k] = x[k] - xprev[k];
        dg[k] = g[k] - gprev[k];
        dd += dx[k] * dx[k];
    }
    for (int a = 0; dd > 0 && a < n; a++) {
        double bdx = 0;
        for (int b = 0; b < n; b++)
            bdx += B[a + b * n] * dx[b];
        for (int b = 0; b < n; b++)
            B[a + b * n] += (dg[a] - bdx) * dx[b] / dd;
    }
}

static bob_status simulate_steady_free(bob_model *m, const bob_run_options *opt, bob_run *out,
                                       bob_error *err)
{
    const bob_backend_ops *be = opt->backend ? opt->backend : &bob_backend_natural;
    if (be != &bob_backend_natural && be != &bob_backend_rmatrix) {
        bob_error_set(err, m, NULL,
                      "the free-running steady state runs on the natural solver (--backend "
                      "natural); %s has no chain constraint here",
                      be->name);
        return BOB_ERR_INPUT;
    }
    if (!(opt->dt >= BOB_MIN_DT && opt->dt <= BOB_MAX_DT)) {
        bob_error_set(err, m, NULL, "--dt must be in [%g, %g] s (is %g)", BOB_MIN_DT, BOB_MAX_DT,
                      opt->dt);
        return BOB_ERR_INPUT;
    }
    int crank_coord = -1;
    for (int k = 0; k < m->ntorques && crank_coord < 0; k++)
        crank_coord = m->torques[k].coord;
    if (crank_coord < 0) {
        bob_error_set(err, m, NULL,
                      "--steady of a free-running model needs a torque that follows the crank "
                      "(torques: angle)");
        return BOB_ERR_INPUT;
    }
    bob_initial eq;
    bob_status st = start_state(m, opt, &eq, &out->s_eq, err);
    if (st != BOB_OK) return st;
    free_shoot fs = {.m = m, .be = be, .match = opt->match_cadence > 0, .dt = opt->dt};
    if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &fs.r, err)) != BOB_OK) {
        bob_initial_free(&eq);
        return st;
    }
    fs.f = bob_reduced_dim(fs.r);
    fs.crank = -1;
    for (int c = 0; c < fs.f; c++)
        if (bob_reduced_coordinate(fs.r, c) == 2 * m->npoints + crank_coord) fs.crank = c;
    int f = fs.f, n = 2 * f, nu = fs.match ? n : n - 1;
    double x[16], u[16], g[16], range[16], uprev[16], gprev[16], B[256], T = 0;
    if (fs.crank < 0 || f > 8) {
        bob_error_set(err, m, NULL,
                      "--steady of a free-running model needs the crank angle '%s' among the "
                      "independent coordinates (independent: in the model file)",
                      m->coords[crank_coord].name);
        st = BOB_ERR_INPUT;
    }
    double t0 = now_seconds(), residual = INFINITY;
    long total_steps = 0;
    int periods = 0;
    if (st == BOB_OK) {
        bob_reduced_project(fs.r, eq.pos, eq.vel, x, x + f);
        fs.theta0 = x[fs.crank];
        double rate = x[f + fs.crank];
        if (fs.match) {
            fs.period = 60.0 / opt->match_cadence;
            x[f + fs.crank] = 2 * M_PI / fs.period; /* start at the cadence */
        } else if (!(rate > 0.1)) {
            bob_error_set(err, m, NULL,
                          "--steady of a free-running model starts from the crank turning "
                          "forward: give its rate (initial_velocity: {%s: ...} in rad/s, > 0)",
                          m->coords[crank_coord].name);
            st = BOB_ERR_INPUT;
        } else {
            fs.period = 2 * M_PI / rate;
        }
        int k = 0;
        for (int c = 0; c < n; c++)
            if (c != fs.crank) u[k++] = x[c];
        if (fs.match) u[n - 1] = 100 * m->grade;
    }
    int have_jacobian = 0;
    while (st == BOB_OK && periods < opt->steady_max_periods) {
        st = free_return(&fs, u, g, range, &T, err);
        periods++;
        total_steps += fs.steps;
        if (st != BOB_OK) break;
        residual = 0;
        for (int c = 0; c < nu; c++)
            residual = fmax(residual, fabs(g[c]) / range[c]);
        if (residual <= opt->steady_tol) break;
        if (!have_jacobian) { /* forward differences, one return per unknown */
            double scale[16];
            memcpy(scale, range, sizeof scale);
            for (int j = 0; j < nu && st == BOB_OK; j++) {
                double up[16], gp[16], rp[16], Tp;
                memcpy(up, u, sizeof *u * (size_t)nu);
                double du = fs.match && j == nu - 1 ? 0.01 : 1e-4 * scale[j];
                up[j] += du;
                st = free_return(&fs, up, gp, rp, &Tp, err);
                periods++;
                total_steps += fs.steps;
                for (int a = 0; a < nu && st == BOB_OK; a++)
                    B[a + (size_t)j * nu] = (gp[a] - g[a]) / du;
            }
            if (st != BOB_OK) break;
            have_jacobian = 1;
        } else {
            broyden_update(B, nu, u, uprev, g, gprev);
        }
        memcpy(uprev, u, sizeof *u * (size_t)nu);
        memcpy(gprev, g, sizeof *g * (size_t)nu);
        double lu[256], step[16];
        int ipiv[16];
        memcpy(lu, B, sizeof *lu * (size_t)nu * nu);
        for (int k = 0; k < nu; k++)
            step[k] = -g[k];
        if (LAPACKE_dgesv(LAPACK_COL_MAJOR, nu, 1, lu, nu, ipiv, step, nu) != 0) {
            bob_error_set(err, m, NULL, "free-running steady state: a singular Jacobian");
            st = BOB_ERR_DIVERGED;
            break;
        }
        /* the crank's rate and the grade move at most 30 % and 3 points a step */
        double shrink = 1, w = u[f + fs.crank - 1];
        if (fabs(step[f + fs.crank - 1]) > 0.3 * fabs(w))
            shrink = 0.3 * fabs(w) / fabs(step[f + fs.crank - 1]);
        if (fs.match && fabs(step[nu - 1]) > 3) shrink = fmin(shrink, 3 / fabs(step[nu - 1]));
        for (int k = 0; k < nu; k++)
            u[k] += shrink * step[k];
    }
    if (st == BOB_OK && !(residual <= opt->steady_tol)) {
        bob_error_set(err, m, NULL,
                      "no periodic steady state found in %d periods (residual %.3g, tolerance "
                      "%.3g): the rider's torque may not keep the crank turning",
                      periods, residual, opt->steady_tol);
        st = BOB_ERR_DIVERGED;
    }
    /* with the grade solved for, the static equilibrium d(t) is measured from is that
     * grade's */
    if (st == BOB_OK && fs.match) {
        bob_initial eq2;
        bob_status se = start_state(m, opt, &eq2, &out->s_eq, err);
        if (se == BOB_OK) {
            bob_initial_free(&eq);
            eq = eq2;
        } else {
            st = se;
        }
    }
    /* the accepted orbit over exactly its period */
    if (st == BOB_OK) {
        long N = lround(T / opt->dt);
        if (N < 8) N = 8;
        free_unpack(&fs, u, x);
        bob_initial_free(&out->initial);
        st = bob_reduced_state(fs.r, x, x + f, 0.0, &out->initial, err);
        out->dt = T / (double)N;
        out->steps_per_rev = (int)N;
        if (st == BOB_OK) st = integrate(m, be, N, NULL, NULL, opt->keep_states, out, err);
        if (st == BOB_OK) {
            total_steps += N;
            periods++;
        }
    }
    out->steady_seconds = now_seconds() - t0;
    out->steady_periods = periods;
    out->steady_residual = residual;
    if (st == BOB_OK) st = bob_initial_copy(&eq, &out->equilibrium);
    bob_reduced_free(fs.r);
    bob_initial_free(&eq);
    if (st != BOB_OK) return st;
    out->stats.steps = total_steps;
    finish(m, out);
    free_metrics(m, out, 0);
    return BOB_OK;
}

/* The first sample of the run's last crank revolution: back from the last sample until the
 * crank (its angle unwrapped from the samples' crank_angle) has turned once; -1 when it
 * has not turned once. */
static long last_revolution(const bob_run *r)
{
    const bob_sample *s = r->samples;
    double turned = 0;
    for (long i = r->nsamples - 1; i > 0; i--) {
        turned += remainder(s[i].crank_angle - s[i - 1].crank_angle, 2 * M_PI);
        if (fabs(turned) >= 2 * M_PI) return i - 1;
    }
    return -1;
}

bob_status bob_run_free_revolution(const bob_model *m, bob_run *r, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_run_free_revolution", "m");
    if (!r) return bob_null_arg(err, "bob_run_free_revolution", "r");
    long from = r->samples && isfinite(r->samples[0].crank_angle) ? last_revolution(r) : -1;
    if (from < 0) {
        bob_error_set(err, m, NULL,
                      "the free-running run did not turn the crank once (a longer --duration, "
                      "or a torque that keeps it turning)");
        return BOB_ERR_DIVERGED;
    }
    r->steps_per_rev = (int)(r->nsamples - 1 - from);
    finish(m, r);
    free_metrics(m, r, from);
    /* the revolution's time from where the crank crossed the angle it ends at, within the
     * step after sample `from` (linear in the unwrapped angle), not in whole steps */
    const bob_sample *s = r->samples;
    long last = r->nsamples - 1;
    double turned = 0;
    for (long i = last; i > from + 1; i--)
        turned += remainder(s[i].crank_angle - s[i - 1].crank_angle, 2 * M_PI);
    double step = remainder(s[from + 1].crank_angle - s[from].crank_angle, 2 * M_PI);
    double need = copysign(2 * M_PI, turned + step) - turned; /* of the step from `from` */
    if (step != 0 && need / step >= 0 && need / step <= 1) {
        double tc = s[from + 1].t - (s[from + 1].t - s[from].t) * need / step;
        r->free.period = s[last].t - tc;
        r->free.cadence = 60.0 / r->free.period;
    }
    return BOB_OK;
}

/* Another engine's free-running steady state. ODE and MuJoCo have no shooting: their
 * steady state is the long-time limit of a run. The natural solver's periodic orbit
 * (shooting, its period T) is the start; the engine steps from it, uninterrupted, over
 * FREE_SETTLE natural periods (a restart would add the engine's start-up step), doubled
 * until the run's last crank revolution is periodic to the tolerance (the change of the
 * shock's length and of the speed over it, relative to their ranges within it), and that
 * revolution is measured. */
#define FREE_SETTLE 4
static bob_status steady_free_other_backend(bob_model *m, const bob_run_options *opt,
                                            const bob_backend_ops *be, bob_run *out, bob_error *err)
{
    bob_run_options no = *opt;
    no.backend = &bob_backend_natural;
    no.dt = fmin(opt->dt, 1e-3); /* s: the natural orbit at the engine's step or finer */
    no.keep_states = 0;
    bob_run nat = {0};
    double t0 = now_seconds();
    bob_status st = simulate_steady_free(m, &no, &nat, err);
    if (st != BOB_OK) return st;
    bob_initial start, eq;
    double s_eq = nat.s_eq, period = nat.free.period;
    int periods = nat.steady_periods;
    st = bob_initial_copy(&nat.initial, &start);
    if (st == BOB_OK && (st = bob_initial_copy(&nat.equilibrium, &eq)) != BOB_OK)
        bob_initial_free(&start);
    bob_run_free(&nat);
    if (st != BOB_OK) return st;
    /* more periods while the last revolution is not periodic to the tolerance */
    for (int settle = FREE_SETTLE; st == BOB_OK; settle *= 2) {
        bob_run_free(out);
        out->dt = opt->dt;
        out->s_eq = s_eq;
        long steps = lround(settle * period / opt->dt);
        if ((st = bob_initial_copy(&start, &out->initial)) != BOB_OK) break;
        if ((st = integrate(m, be, steps, NULL, NULL, opt->keep_states, out, err)) != BOB_OK) break;
        if ((st = bob_run_free_revolution(m, out, err)) != BOB_OK) break;
        /* how far the last revolution is from periodic: the change of the shock's length and
         * of the speed over it (from the crossing, interpolated within its step, to the
         * end), relative to their ranges within it */
        long from = out->nsamples - 1 - out->steps_per_rev, last = out->nsamples - 1;
        const bob_sample *sm = out->samples;
        double a =
            (out->free.period - (sm[last].t - sm[from + 1].t)) / (sm[from + 1].t - sm[from].t);
        a = fmin(fmax(1.0 - a, 0.0), 1.0); /* the crossing's place between from and from + 1 */
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, residual = 0;
        for (long i = from; i <= last; i++) {
            double v[2] = {sm[i].s, sm[i].speed};
            for (int k = 0; k < 2; k++)
                lo[k] = fmin(lo[k], v[k]), hi[k] = fmax(hi[k], v[k]);
        }
        double at[2] = {sm[from].s + a * (sm[from + 1].s - sm[from].s),
                        sm[from].speed + a * (sm[from + 1].speed - sm[from].speed)};
        double d[2] = {sm[last].s - at[0], sm[last].speed - at[1]};
        for (int k = 0; k < 2; k++)
            if (hi[k] > lo[k]) residual = fmax(residual, fabs(d[k]) / (hi[k] - lo[k]));
        out->steady_residual = residual;
        out->steady_periods = periods + settle;
        if (residual <= opt->steady_tol) {
            st = bob_initial_copy(&eq, &out->equilibrium);
            break;
        }
        if (2 * settle > opt->steady_max_periods) {
            bob_error_set(err, m, NULL,
                          "no periodic steady state on %s in %d periods from the natural "
                          "solver's orbit (residual %.3g, tolerance %.3g)",
                          be->name, settle, residual, opt->steady_tol);
            st = BOB_ERR_DIVERGED;
        }
    }
    bob_initial_free(&start);
    bob_initial_free(&eq);
    out->steady_seconds = now_seconds() - t0;
    return st;
}

static bob_status simulate_steady(bob_model *m, const bob_run_options *opt, bob_run *out,
                                  bob_error *err)
{
    memset(out, 0, sizeof *out);
    if (bob_model_free_running(m) && !m->ndrivers) {
        if (!(opt->steady_tol > 0) || opt->steady_tol > 0.1 || opt->steady_max_periods < 2 ||
            opt->steady_max_periods > 1000) {
            bob_error_set(err, m, NULL,
                          "steady state: the tolerance must be in (0, 0.1] and the periods 2 to "
                          "1000");
            return BOB_ERR_INPUT;
        }
        const bob_backend_ops *be = opt->backend ? opt->backend : &bob_backend_natural;
        if (be != &bob_backend_natural && be != &bob_backend_rmatrix)
            return steady_free_other_backend(m, opt, be, out, err);
        return simulate_steady_free(m, opt, out, err);
    }
    if (!m->ndrivers || m->drivers[0].speed == 0) {
        bob_error_set(err, m, NULL,
                      "--steady needs a model with a driver that turns (its period defines "
                      "the steady state)");
        return BOB_ERR_INPUT;
    }
    if (!(opt->steady_tol > 0) || opt->steady_tol > 0.1 || opt->steady_max_periods < 2 ||
        opt->steady_max_periods > 1000) {
        bob_error_set(err, m, NULL,
                      "steady state: the tolerance must be in (0, 0.1] and the periods 2 to 1000");
        return BOB_ERR_INPUT;
    }
    const bob_backend_ops *be = opt->backend ? opt->backend : &bob_backend_natural;
    if (be != &bob_backend_natural) return steady_other_backend(m, opt, be, out, err);
    long steps;
    bob_status st = plan_steps(m, opt, 1, out, &steps, err);
    if (st != BOB_OK) return st;
    bob_initial eq;
    st = start_state(m, opt, &eq, &out->s_eq, err);
    if (st != BOB_OK) return st;
    bob_reduced *r, *tan = NULL;
    st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &r, err);
    if (st != BOB_OK) {
        bob_initial_free(&eq);
        return st;
    }
    if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &tan, err)) != BOB_OK) {
        bob_reduced_free(r);
        bob_initial_free(&eq);
        return st;
    }
    int f = bob_reduced_dim(r), n = 2 * f;
    if (f < 1 || f > 8) {
        bob_reduced_free(tan);
        bob_reduced_free(r);
        bob_initial_free(&eq);
        bob_error_set(err, m, NULL, "steady state: %d degrees of freedom (1 to 8 supported)", f);
        return BOB_ERR_INPUT;
    }
    double period = 2 * M_PI / fabs(m->drivers[0].speed);
    double x[16], px[16], g[16], xprev[16], gprev[16], B[256], phi[256], xlin[16];
    bob_reduced_project(r, eq.pos, eq.vel, x, x + f);
    /* the fast path starts from the linearized periodic response (linear_start), when it
     * gives an assembled state; the reference, from the equilibrium */
    int from_linear = bob_natural_path() == BOB_PATH_FAST && !opt->initial &&
                      linear_start(tan, x, period, xlin) == 0;
    double t0 = now_seconds(), residual = INFINITY;
    long total_steps = 0;
    bob_solver_stats sum = {0};
    int it;
    /* Two attempts. The first is Newton's method (full steps, Broyden updates of the
     * first period's monodromy), which converges in a few periods on a damped bike. When
     * it fails (a period from an iterate fails even halved back 10 times, or no
     * convergence in steady_max_periods), the second integrates on from the end of the
     * first period (from the equilibrium, or on the fast path from the linearized periodic
     * response), period after period, as the bike does (a plain fixed-point iteration of
     * the period map), for the periods left of 2
     * steady_max_periods: slow (the transient's decay per period) but sure to find an
     * attracting orbit, the one the bike settles to. Far from the orbit (a lightly damped
     * shock whose transient reaches the bumpers, where the monodromy's linearization is
     * poor) Newton's steps throw the state out of the stroke, and the periods from there
     * fail or land farther off. The second attempt also follows a first that converged
     * to an unstable orbit (below). */
    int attempt = 0, switched = 0, it_end = 2 * opt->steady_max_periods, have_settle = 0;
    double settle[16]; /* the state at the end of the first period */
    for (it = 0; it < it_end; it++) {
        if (st != BOB_OK || (it == opt->steady_max_periods && attempt == 0)) {
            /* the first attempt failed: the second, on from the first period */
            if (attempt == 1 || !have_settle || st == BOB_ERR_INTERNAL) break;
            attempt = 1;
            switched = it;
            memcpy(x, settle, sizeof *x * (size_t)n);
            err->msg[0] = 0;
            st = BOB_OK;
            bob_reduced_free(r);
            r = NULL;
            if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &r, err)) != BOB_OK) break;
        }
        shoot_watch *w = NULL;
        for (int tries = 0;; tries++) {
            bob_initial_free(&out->initial);
            if (it == 0 && from_linear) {
                st = bob_reduced_state(r, xlin, xlin + f, 0.0, &out->initial, err);
                if (st == BOB_OK) {
                    memcpy(x, xlin, sizeof *x * (size_t)n);
                } else if (st != BOB_ERR_INTERNAL) { /* does not assemble: from the equilibrium */
                    err->msg[0] = 0;
                    bob_reduced_free(r);
                    r = NULL;
                    if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &r, err)) != BOB_OK) break;
                    st = bob_initial_copy(&eq, &out->initial);
                }
            } else if (it == 0) {
                st = bob_initial_copy(&eq, &out->initial);
            } else {
                /* a Newton step that leaves the assembled linkage (a bumper's stiffness,
                 * which the linear monodromy does not know, can ask for one) is halved
                 * back towards the last state, up to 10 times */
                st = bob_reduced_state(r, x, x + f, 0.0, &out->initial, err);
                for (int half = 0; st != BOB_OK && st != BOB_ERR_INTERNAL && half < 10; half++) {
                    for (int k = 0; k < n; k++)
                        x[k] = xprev[k] + 0.5 * (x[k] - xprev[k]);
                    err->msg[0] = 0;
                    /* the failed position problem left its iterate behind: start afresh
                     * from the equilibrium's configuration */
                    bob_reduced_free(r);
                    r = NULL;
                    if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &r, err)) != BOB_OK) break;
                    st = bob_reduced_state(r, x, x + f, 0.0, &out->initial, err);
                }
                if (!r) break;
            }
            if (st != BOB_OK) break;
            w = calloc(1, sizeof *w);
            if (!w) {
                st = BOB_ERR_INTERNAL;
                break;
            }
            w->r = r;
            w->tan = tan;
            w->f = f;
            for (int k = 0; k < n; k++) {
                w->lo[k] = INFINITY;
                w->hi[k] = -INFINITY;
            }
            /* the first period also samples the tangent for the first Jacobian */
            if (it == 0) w->stride = (int)((steps + SHOOT_TANGENTS - 1) / SHOOT_TANGENTS);
            st = integrate(m, be, steps, watch_state, w, opt->keep_states, out, err);
            if (st == BOB_OK || it == 0 || attempt == 1 || st == BOB_ERR_INTERNAL || tries == 10)
                break;
            /* the period from a Newton iterate failed (the linear monodromy does not know
             * the bumpers, and a full step can throw the state deep into an end stop,
             * where the stiff spring makes the first steps fail): a damped Newton step,
             * halved back towards the last state that ran, up to 10 times */
            free(w);
            w = NULL;
            for (int k = 0; k < n; k++)
                x[k] = xprev[k] + 0.5 * (x[k] - xprev[k]);
            err->msg[0] = 0;
            bob_reduced_free(r);
            r = NULL;
            if ((st = bob_reduced_new(m, &eq, BOB_LOADS_ALL, &r, err)) != BOB_OK) break;
        }
        if (!w) {
            if (st == BOB_OK) st = BOB_ERR_INTERNAL;
            if (st != BOB_ERR_INTERNAL && it > 0 && attempt == 0 && have_settle)
                continue; /* to the second attempt */
            if (st == BOB_ERR_ASSEMBLY && it > 0) {
                /* the model assembles (it did at the start); the shooting's iterate does
                 * not: the search diverged, a failed simulation */
                bob_error_set(err, m, NULL,
                              "no periodic steady state found: the shooting's Newton step "
                              "left the positions the linkage can take (after %d periods; "
                              "halved 10 times): the motion may not settle",
                              it);
                st = BOB_ERR_DIVERGED;
            }
            break;
        }
        if (st != BOB_OK && it > 0 && st != BOB_ERR_INTERNAL) {
            free(w);
            if (attempt == 0 && have_settle) continue; /* to the second attempt */
            bob_error_set(err, m, NULL,
                          "no periodic steady state found: the shooting's period %d failed "
                          "from its Newton iterate, halved back 10 times towards the last "
                          "period that ran: the motion may not settle, e.g. a shock with little "
                          "damping driven into "
                          "its bumpers; the run without --steady shows the transient",
                          it + 1);
            break;
        }
        if (st == BOB_OK && it == 0) {
            st = w->st;
            if (st == BOB_OK) { /* the tangent at the period's end, then the monodromy */
                double xe[16];
                bob_reduced_project(r, out->final_pos, out->final_vel, xe, xe + f);
                if (bob_natural_path() == BOB_PATH_FAST)
                    bob_reduced_start_from(tan, out->final_pos);
                w->t[w->ntan] = out->samples[steps].t;
                st = tangent_of(tan, xe, w->t[w->ntan], w->K[w->ntan], w->C[w->ntan]);
                w->ntan++;
            }
            if (st == BOB_OK) {
                if (bob_natural_path() == BOB_PATH_FAST)
                    discrete_monodromy(w, (int)steps, out->dt, phi);
                else
                    linear_monodromy(w, phi);
                for (int a = 0; a < n * n; a++)
                    B[a] = phi[a] - (a % (n + 1) == 0 ? 1.0 : 0.0); /* d(P(x) - x)/dx */
            }
        }
        double lo[16], hi[16];
        memcpy(lo, w->lo, sizeof lo);
        memcpy(hi, w->hi, sizeof hi);
        free(w);
        if (st != BOB_OK) break;
        total_steps += out->stats.steps;
        sum.newton_iterations += out->stats.newton_iterations;
        sum.position_iterations += out->stats.position_iterations;
        sum.factorizations += out->stats.factorizations;
        sum.tangent_updates += out->stats.tangent_updates;
        sum.repartitions += out->stats.repartitions;
        bob_reduced_project(r, out->final_pos, out->final_vel, px, px + f);
        residual = 0;
        for (int k = 0; k < n; k++) {
            g[k] = px[k] - x[k];
            double size = fmax(hi[k] - lo[k], 1e-9 * fmax(1.0, fabs(x[k])));
            residual = fmax(residual, fabs(g[k]) / size);
        }
        /* Newton converges to unstable orbits too (with the bumpers a lightly damped shock
         * can have several periodic motions): one whose multipliers (the eigenvalues of
         * the monodromy, here Broyden's B + I) lie outside the unit circle (beyond
         * SHOOT_UNSTABLE) is not where the bike
         * settles, and the second attempt integrates on to the orbit it does reach */
        if (residual <= opt->steady_tol && attempt == 0 && it > 0 && have_settle &&
            monodromy_radius(B, n) > SHOOT_UNSTABLE) {
            st = BOB_ERR_DIVERGED; /* to the second attempt, at the top of the loop */
            continue;
        }
        if (residual <= opt->steady_tol) break;
        if (it == 0) {
            memcpy(settle, px, sizeof *px * (size_t)n);
            have_settle = 1;
        }
        if (attempt == 1) { /* the plain period step: on from where the period ended */
            memcpy(x, px, sizeof *x * (size_t)n);
            continue;
        }
        if (it > 0) broyden_update(B, n, x, xprev, g, gprev);
        memcpy(xprev, x, sizeof *x * (size_t)n);
        memcpy(gprev, g, sizeof *g * (size_t)n);
        double lu[256], step[16];
        int ipiv[16];
        memcpy(lu, B, sizeof *lu * (size_t)n * n);
        for (int k = 0; k < n; k++)
            step[k] = -g[k];
        if (LAPACKE_dgesv(LAPACK_COL_MAJOR, n, 1, lu, n, ipiv, step, n) != 0) {
            for (int k = 0; k < n; k++) /* singular: a plain period step */
                step[k] = g[k];
        }
        for (int k = 0; k < n; k++)
            x[k] += step[k];
    }
    out->steady_seconds = now_seconds() - t0;
    out->steady_periods = it + (st == BOB_OK && residual <= opt->steady_tol ? 1 : 0);
    out->steady_residual = residual;
    sum.steps = total_steps;
    if (st == BOB_OK) st = bob_initial_copy(&eq, &out->equilibrium);
    bob_reduced_free(tan);
    bob_reduced_free(r);
    bob_initial_free(&eq);
    if (st == BOB_OK && !(residual <= opt->steady_tol)) {
        bob_error_set(err, m, NULL,
                      "no periodic steady state found in %d periods (residual %.3g, tolerance "
                      "%.3g; Newton's steps, then %d periods integrated on from the first "
                      "period): the motion may not settle, or --steady-tol is too tight for the "
                      "step",
                      it, residual, opt->steady_tol, it - switched);
        st = BOB_ERR_DIVERGED;
    }
    if (st != BOB_OK) return st;
    out->stats = sum;
    finish(m, out);
    return BOB_OK;
}

bob_status bob_simulate(bob_model *m, const bob_run_options *opt, bob_run *out, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_simulate", "m");
    if (!opt) return bob_null_arg(err, "bob_simulate", "opt");
    if (!out) return bob_null_arg(err, "bob_simulate", "out");
    memset(out, 0, sizeof *out);
    bob_status st;
    const bob_backend_ops *be = opt->backend ? opt->backend : &bob_backend_natural;
    if (bob_model_free_running(m) && be != &bob_backend_natural && be != &bob_backend_rmatrix &&
        be != &bob_backend_ode && be != &bob_backend_mujoco) {
        /* ALI3-P's resistances are not checked (its energy balance misses): refused, not
         * run wrong; ODE and MuJoCo hold the chain as a row of their own (engine_chain.h) */
        bob_error_set(err, m, NULL,
                      "the chain constraint (chain.model: constraint) runs on the natural "
                      "solver's R-matrix method (--backend natural or rmatrix), ode and mujoco, "
                      "not on %s",
                      be->name);
        return BOB_ERR_INPUT;
    }
    if (opt->steady) {
        st = simulate_steady(m, opt, out, err);
    } else {
        long steps;
        st = plan_steps(m, opt, opt->revolutions, out, &steps, err);
        if (st == BOB_OK && opt->backend == &bob_backend_ode) /* before the statics */
            st = bob_ode_check_work(m, steps, err);
        if (st == BOB_OK) st = start_state(m, opt, &out->initial, &out->s_eq, err);
        if (st == BOB_OK) st = bob_initial_copy(&out->initial, &out->equilibrium);
        if (st == BOB_OK)
            st = integrate(m, opt->backend ? opt->backend : &bob_backend_natural, steps, NULL, NULL,
                           opt->keep_states, out, err);
        if (st == BOB_OK) finish(m, out);
    }
    if (st != BOB_OK) bob_run_free(out);
    return st;
}

const bob_backend_ops *bob_backend_find(const char *name)
{
    if (!name) return NULL;
    static const bob_backend_ops *const all[] = {&bob_backend_natural, &bob_backend_rmatrix,
                                                 &bob_backend_ali3p,   &bob_backend_ali3p4,
                                                 &bob_backend_ode,     &bob_backend_mujoco};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (strcmp(all[i]->name, name) == 0) return all[i];
    return NULL;
}

bob_stroke bob_run_stroke(const bob_model *m, const bob_run *r)
{
    if (!m || !r) return (bob_stroke){0};
    bob_stroke st = {0};
    if (!m || !r || m->shock < 0 || r->nsamples <= 0 || !r->samples) return st;
    const bob_spring *sp = &m->springs[m->shock];
    if (!(sp->length_min > 0) && !(sp->length_max > 0)) return st;
    st.known = 1;
    st.range_min = sp->length_min;
    st.range_max = sp->length_max;
    st.min = INFINITY;
    st.max = -INFINITY;
    for (int i = 0; i < r->nsamples; i++) {
        st.min = fmin(st.min, r->samples[i].s);
        st.max = fmax(st.max, r->samples[i].s);
    }
    if (sp->length_min > 0) st.below = fmax(0.0, sp->length_min - st.min);
    if (sp->length_max > 0) st.above = fmax(0.0, st.max - sp->length_max);
    return st;
}
