/* bobsim: body kinematics from point states, force elements as loads, energies. */
#include "mechanics.h"

#include "spring.h"

#include <math.h>

static double cross2(const double a[2], const double b[2])
{
    return a[0] * b[1] - a[1] * b[0];
}

bob_pose bob_body_pose(const bob_model *m, int body, const double *pos)
{
    if (!m || !pos) return (bob_pose){0};
    const bob_body *b = &m->bodies[body];
    const double *r0 = &pos[2 * b->point[0]], *r1 = &pos[2 * b->point[1]];
    double u[2] = {r1[0] - r0[0], r1[1] - r0[1]};
    double l[2] = {b->local[1][0] - b->local[0][0], b->local[1][1] - b->local[0][1]};
    /* rotation taking l onto u: (u * conj(l)) / (|u| |l|) as complex numbers */
    double re = u[0] * l[0] + u[1] * l[1], im = u[1] * l[0] - u[0] * l[1];
    double norm = hypot(re, im);
    bob_pose pose;
    pose.c = norm > 0 ? re / norm : 1.0;
    pose.s = norm > 0 ? im / norm : 0.0;
    pose.origin[0] = r0[0] - (pose.c * b->local[0][0] - pose.s * b->local[0][1]);
    pose.origin[1] = r0[1] - (pose.s * b->local[0][0] + pose.c * b->local[0][1]);
    return pose;
}

void bob_pose_apply(const bob_pose *pose, const double local[2], double global[2])
{
    if (!pose || !local || !global) return;
    global[0] = pose->origin[0] + pose->c * local[0] - pose->s * local[1];
    global[1] = pose->origin[1] + pose->s * local[0] + pose->c * local[1];
}

double bob_body_omega(const bob_model *m, int body, const double *pos, const double *vel)
{
    if (!m || !pos || !vel) return NAN;
    const bob_body *b = &m->bodies[body];
    int i = b->point[0], j = b->point[1];
    double u[2] = {pos[2 * j] - pos[2 * i], pos[2 * j + 1] - pos[2 * i + 1]};
    double du[2] = {vel[2 * j] - vel[2 * i], vel[2 * j + 1] - vel[2 * i + 1]};
    return cross2(u, du) / (u[0] * u[0] + u[1] * u[1]);
}

void bob_body_point_velocity(const bob_model *m, int body, const double *pos, const double *vel,
                             const double p[2], double v[2])
{
    if (!m || !pos || !vel || !p || !v) return;
    int i = m->bodies[body].point[0];
    double w = bob_body_omega(m, body, pos, vel);
    v[0] = vel[2 * i] - w * (p[1] - pos[2 * i + 1]);
    v[1] = vel[2 * i + 1] + w * (p[0] - pos[2 * i]);
}

int bob_upper_tangent(const double c1[2], double r1, const double c2[2], double r2, double t1[2],
                      double t2[2])
{
    if (!c1 || !c2 || !t1 || !t2) return -1;
    double d[2] = {c2[0] - c1[0], c2[1] - c1[1]};
    double dist = hypot(d[0], d[1]);
    if (!(dist > fabs(r1 - r2))) return 0;
    double e[2] = {d[0] / dist, d[1] / dist};
    double a = (r1 - r2) / dist, b = sqrt(1.0 - a * a);
    /* the normal n of the tangent line satisfies n.d = r1 - r2; of its two solutions
     * a e +- b perp(e), the upper run is the one pointing up */
    double n[2] = {a * e[0] - b * e[1], a * e[1] + b * e[0]};
    double n2[2] = {a * e[0] + b * e[1], a * e[1] - b * e[0]};
    if (n2[1] > n[1]) {
        n[0] = n2[0];
        n[1] = n2[1];
    }
    t1[0] = c1[0] + r1 * n[0];
    t1[1] = c1[1] + r1 * n[1];
    t2[0] = c2[0] + r2 * n[0];
    t2[1] = c2[1] + r2 * n[1];
    return 1;
}

int bob_loads_max(const bob_model *m)
{
    if (!m) return -1;
    return m->nbodies + 2 * m->nsprings + 2 * m->ntorques + 2 * m->nchains + 1 + m->nwheels;
}

/* The drag's force (N, along the road) on its body's centre of mass com, moving at v. */
static double drag_force(const bob_model *m, const double *pos, const double *vel, double com[2],
                         double v[2])
{
    const bob_resistance *r = &m->resistance;
    int b = r->drag_body;
    bob_pose pose = bob_body_pose(m, b, pos);
    bob_pose_apply(&pose, m->bodies[b].com, com);
    bob_body_point_velocity(m, b, pos, vel, com, v);
    double rel = v[0] - r->wind;
    return -0.5 * r->rho * r->cda * rel * fabs(rel);
}

/* The rolling resistance's torque (N m, counter-clockwise) on wheel w under load N: it
 * opposes the rolling, its sign that of the hub's forward speed, smoothed within
 * ROLL_SPEED_EPS of standstill (a sign function would make the dynamics discontinuous). */
#define ROLL_SPEED_EPS 0.01 /* m/s */
static double rolling_torque(const bob_model *m, int w, const double *vel, double N)
{
    const bob_wheel *wh = &m->wheels[w];
    double v = vel[2 * wh->hub];
    double load = N > 0 ? N : 0.0; /* a lifted wheel rolls freely */
    return m->resistance.crr * load * wh->radius * v /
           sqrt(v * v + ROLL_SPEED_EPS * ROLL_SPEED_EPS);
}

void bob_resistance_power(const bob_model *m, const double *pos, const double *vel,
                          const double *wheel_load, double *drag, double *rolling)
{
    if (drag) *drag = 0;
    if (rolling) *rolling = 0;
    if (!m || !pos || !vel) return;
    if (drag && m->resistance.drag_body >= 0) {
        double com[2], v[2];
        *drag = drag_force(m, pos, vel, com, v) * v[0];
    }
    if (rolling && wheel_load && m->resistance.crr > 0)
        for (int w = 0; w < m->nwheels; w++)
            *rolling += rolling_torque(m, w, vel, wheel_load[w]) *
                        bob_body_omega(m, m->wheels[w].body, pos, vel);
}

void bob_spring_state(const bob_model *m, int k, const double *pos, const double *vel,
                      double *length, double *rate)
{
    if (!m || !pos || !vel || !length || !rate) return;
    const bob_spring *s = &m->springs[k];
    double d[2] = {pos[2 * s->b] - pos[2 * s->a], pos[2 * s->b + 1] - pos[2 * s->a + 1]};
    double dv[2] = {vel[2 * s->b] - vel[2 * s->a], vel[2 * s->b + 1] - vel[2 * s->a + 1]};
    double len = hypot(d[0], d[1]);
    *length = len;
    *rate = len > 0 ? (d[0] * dv[0] + d[1] * dv[1]) / len : 0.0;
}

/* The chain force of chain k at time t: tangent points and the force on the ring (the
 * cog gets its opposite). Returns 0 when the sprockets overlap. */
static int chain_force(const bob_model *m, int k, const double *pos, double t, double t1[2],
                       double t2[2], double f[2])
{
    const bob_chain *c = &m->chains[k];
    if (c->model == BOB_CHAIN_CONSTRAINT) return 0; /* its tension is the solver's */
    if (!bob_upper_tangent(&pos[2 * c->ring_centre], c->ring_radius, &pos[2 * c->cog_centre],
                           c->cog_radius, t1, t2))
        return 0;
    double span[2] = {t2[0] - t1[0], t2[1] - t1[1]};
    double len = hypot(span[0], span[1]);
    double tension = fabs(bob_model_torque_value(m, c->torque, t)) / c->ring_radius; /* N */
    f[0] = tension * span[0] / len;
    f[1] = tension * span[1] / len;
    return 1;
}

/* The value (rad) and rate (rad/s) of angle coordinate c from the point state: the
 * vector's direction from its reference axis, wrapped to (-pi, pi] (its multiple of 2 pi
 * is not known here; the torque law is periodic in it). */
static double coord_angle(const bob_model *m, int c, const double *pos, const double *vel,
                          double *rate)
{
    const bob_coord *co = &m->coords[c];
    double v[2] = {pos[2 * co->b] - pos[2 * co->a], pos[2 * co->b + 1] - pos[2 * co->a + 1]};
    double dv[2] = {vel[2 * co->b] - vel[2 * co->a], vel[2 * co->b + 1] - vel[2 * co->a + 1]};
    double axis = co->axis, w_ref = 0;
    if (co->ref_body != BOB_GROUND) {
        bob_pose pose = bob_body_pose(m, co->ref_body, pos);
        axis += atan2(pose.s, pose.c);
        w_ref = bob_body_omega(m, co->ref_body, pos, vel);
    }
    double v2 = v[0] * v[0] + v[1] * v[1];
    *rate = co->sense * ((v2 > 0 ? cross2(v, dv) / v2 : 0.0) - w_ref);
    double a = co->sense * (atan2(v[1], v[0]) - axis);
    a = fmod(a, 2 * M_PI);
    if (a <= -M_PI) a += 2 * M_PI;
    if (a > M_PI) a -= 2 * M_PI;
    return a;
}

double bob_torque_now(const bob_model *m, int k, const double *pos, const double *vel, double t)
{
    if (!m || !pos || !vel) return NAN;
    const bob_torque *tq = &m->torques[k];
    if (tq->coord < 0) return bob_model_torque_value(m, k, t);
    double rate, theta = coord_angle(m, tq->coord, pos, vel, &rate) - tq->origin;
    return bob_model_torque_at(m, k, t, theta, rate);
}

double bob_crank_angle(const bob_model *m, const double *pos, const double *vel, double *rate)
{
    double dummy;
    if (!rate) rate = &dummy;
    *rate = NAN;
    if (!m || !pos || !vel) return NAN;
    for (int k = 0; k < m->ntorques; k++)
        if (m->torques[k].coord >= 0) {
            double a = coord_angle(m, m->torques[k].coord, pos, vel, rate) - m->torques[k].origin;
            return a > M_PI ? a - 2 * M_PI : a <= -M_PI ? a + 2 * M_PI : a;
        }
    return NAN;
}

/* Sense (+1 ccw, -1 cw) of pedalling torque k: a torque on a chain's ring body drives
 * that chain, so it turns opposite to the chain's moment on the ring; others are ccw. */
static double torque_sense(const bob_model *m, int k, const double *pos, double t)
{
    for (int c = 0; c < m->nchains; c++) {
        if (m->chains[c].torque != k || m->chains[c].ring_body != m->torques[k].body) continue;
        double t1[2], t2[2];
        const bob_chain *ch = &m->chains[c];
        (void)t;
        if (!bob_upper_tangent(&pos[2 * ch->ring_centre], ch->ring_radius, &pos[2 * ch->cog_centre],
                               ch->cog_radius, t1, t2))
            return 1.0;
        const double *ctr = &pos[2 * m->chains[c].ring_centre];
        double arm[2] = {t1[0] - ctr[0], t1[1] - ctr[1]};
        double span[2] = {t2[0] - t1[0], t2[1] - t1[1]};
        return cross2(arm, span) > 0 ? -1.0 : 1.0;
    }
    return 1.0;
}

double bob_chain_cog_torque(const bob_model *m, int k, const double *pos, double t)
{
    if (!m || !pos) return NAN;
    double t1[2], t2[2], f[2];
    if (!chain_force(m, k, pos, t, t1, t2, f)) return 0.0;
    const double *c = &pos[2 * m->chains[k].cog_centre];
    double arm[2] = {t2[0] - c[0], t2[1] - c[1]}, pull[2] = {-f[0], -f[1]};
    return cross2(arm, pull);
}

static bob_load *push(bob_load *loads, int *n, int body, bob_load_kind kind, int element)
{
    bob_load *l = &loads[(*n)++];
    l->body = body;
    l->kind = kind;
    l->element = element;
    l->p[0] = l->p[1] = l->f[0] = l->f[1] = l->torque = 0.0;
    return l;
}

int bob_loads_eval(const bob_model *m, const double *pos, const double *vel, double t,
                   bob_load_set set, bob_load *loads)
{
    return bob_loads_eval_rolling(m, pos, vel, t, set, NULL, loads);
}

int bob_loads_eval_rolling(const bob_model *m, const double *pos, const double *vel, double t,
                           bob_load_set set, const double *wheel_load, bob_load *loads)
{
    if (!m || !pos || !vel || !loads) return -1;
    int n = 0;
    for (int b = 0; b < m->nbodies; b++) {
        const bob_body *bd = &m->bodies[b];
        bob_pose pose = bob_body_pose(m, b, pos);
        bob_load *l = push(loads, &n, b, BOB_LOAD_GRAVITY, b);
        bob_pose_apply(&pose, bd->com, l->p);
        l->f[0] = bd->mass * m->gravity[0];
        l->f[1] = bd->mass * m->gravity[1];
    }
    for (int k = 0; k < m->nsprings; k++) {
        const bob_spring *s = &m->springs[k];
        double len, rate;
        bob_spring_state(m, k, pos, vel, &len, &rate);
        if (!(len > 0)) continue;
        bob_spring_tension parts = bob_spring_tension_at(s, len, rate);
        double tension = parts.elastic + parts.bumper;
        if (set != BOB_LOADS_STATIC) tension += parts.damping;
        double e[2] = {(pos[2 * s->b] - pos[2 * s->a]) / len,
                       (pos[2 * s->b + 1] - pos[2 * s->a + 1]) / len};
        bob_load *la = push(loads, &n, bob_model_body_of_point(m, s->a), BOB_LOAD_SPRING, k);
        la->p[0] = pos[2 * s->a];
        la->p[1] = pos[2 * s->a + 1];
        la->f[0] = tension * e[0];
        la->f[1] = tension * e[1];
        bob_load *lb = push(loads, &n, bob_model_body_of_point(m, s->b), BOB_LOAD_SPRING, k);
        lb->p[0] = pos[2 * s->b];
        lb->p[1] = pos[2 * s->b + 1];
        lb->f[0] = -tension * e[0];
        lb->f[1] = -tension * e[1];
    }
    if (set != BOB_LOADS_ALL) return n;
    for (int k = 0; k < m->ntorques; k++) {
        const bob_torque *tq = &m->torques[k];
        double value = torque_sense(m, k, pos, t) * bob_torque_now(m, k, pos, vel, t);
        push(loads, &n, tq->body, BOB_LOAD_TORQUE, k)->torque = value;
        if (tq->reaction_body != BOB_GROUND)
            push(loads, &n, tq->reaction_body, BOB_LOAD_TORQUE, k)->torque = -value;
    }
    for (int k = 0; k < m->nchains; k++) {
        double t1[2], t2[2], f[2];
        if (!chain_force(m, k, pos, t, t1, t2, f)) continue;
        bob_load *lr = push(loads, &n, m->chains[k].ring_body, BOB_LOAD_CHAIN, k);
        lr->p[0] = t1[0];
        lr->p[1] = t1[1];
        lr->f[0] = f[0];
        lr->f[1] = f[1];
        bob_load *lc = push(loads, &n, m->chains[k].cog_body, BOB_LOAD_CHAIN, k);
        lc->p[0] = t2[0];
        lc->p[1] = t2[1];
        lc->f[0] = -f[0];
        lc->f[1] = -f[1];
    }
    if (m->resistance.drag_body >= 0) {
        double com[2], v[2], fx = drag_force(m, pos, vel, com, v);
        bob_load *l =
            push(loads, &n, m->resistance.drag_body, BOB_LOAD_DRAG, m->resistance.drag_body);
        l->p[0] = com[0];
        l->p[1] = com[1];
        l->f[0] = fx;
    }
    if (wheel_load && m->resistance.crr > 0)
        for (int w = 0; w < m->nwheels; w++)
            push(loads, &n, m->wheels[w].body, BOB_LOAD_ROLLING, w)->torque =
                rolling_torque(m, w, vel, wheel_load[w]);
    return n;
}

double bob_body_kinetic(const bob_model *m, int b, const double *pos, const double *vel)
{
    if (!m || !pos || !vel) return NAN;
    const bob_body *bd = &m->bodies[b];
    bob_pose pose = bob_body_pose(m, b, pos);
    double com[2], v[2];
    bob_pose_apply(&pose, bd->com, com);
    bob_body_point_velocity(m, b, pos, vel, com, v);
    double w = bob_body_omega(m, b, pos, vel);
    return 0.5 * bd->mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * bd->inertia * w * w;
}

double bob_model_com(const bob_model *m, const double *pos, double com[2])
{
    if (!m || !pos || !com) return NAN;
    double mass = 0;
    com[0] = com[1] = 0;
    for (int b = 0; b < m->nbodies; b++) {
        bob_pose pose = bob_body_pose(m, b, pos);
        double g[2];
        bob_pose_apply(&pose, m->bodies[b].com, g);
        mass += m->bodies[b].mass;
        com[0] += m->bodies[b].mass * g[0];
        com[1] += m->bodies[b].mass * g[1];
    }
    if (mass > 0) com[0] /= mass, com[1] /= mass;
    return mass;
}

bob_energy bob_energy_eval(const bob_model *m, const double *pos, const double *vel, double t)
{
    if (!m || !pos || !vel) return (bob_energy){0};
    bob_energy e = {0};
    for (int b = 0; b < m->nbodies; b++) {
        const bob_body *bd = &m->bodies[b];
        bob_pose pose = bob_body_pose(m, b, pos);
        double com[2];
        bob_pose_apply(&pose, bd->com, com);
        e.kinetic += bob_body_kinetic(m, b, pos, vel);
        e.gravity -= bd->mass * (m->gravity[0] * com[0] + m->gravity[1] * com[1]);
    }
    for (int k = 0; k < m->nsprings; k++) {
        const bob_spring *s = &m->springs[k];
        double len, rate;
        bob_spring_state(m, k, pos, vel, &len, &rate);
        e.spring += bob_spring_energy(s, len);
        e.damper_power += s->damping * rate * rate;
    }
    for (int k = 0; k < m->ntorques; k++) {
        const bob_torque *tq = &m->torques[k];
        double value = torque_sense(m, k, pos, t) * bob_torque_now(m, k, pos, vel, t);
        double w = bob_body_omega(m, tq->body, pos, vel);
        if (tq->reaction_body != BOB_GROUND) w -= bob_body_omega(m, tq->reaction_body, pos, vel);
        e.applied_power += value * w;
    }
    for (int k = 0; k < m->nchains; k++) {
        double t1[2], t2[2], f[2], v1[2], v2[2];
        if (!chain_force(m, k, pos, t, t1, t2, f)) continue;
        bob_body_point_velocity(m, m->chains[k].ring_body, pos, vel, t1, v1);
        bob_body_point_velocity(m, m->chains[k].cog_body, pos, vel, t2, v2);
        e.applied_power += f[0] * (v1[0] - v2[0]) + f[1] * (v1[1] - v2[1]);
    }
    return e;
}
