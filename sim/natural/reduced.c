/* bobsim natural coordinates: the reduced dynamics of the R-matrix method, for
 * linearization (modes) and shooting (periodic steady states). */
#include "nullarg.h"
#include "natural/internal.h"

#include "benchmark.h"

#include "mechanics.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the reduced dynamics, for linearization and shooting ------------------------------ */

bob_status bob_reduced_new(const bob_model *m, const bob_initial *at, bob_load_set set,
                           bob_reduced **out, bob_error *err)
{
    if (out) *out = NULL;
    if (!m) return bob_null_arg(err, "bob_reduced_new", "m");
    if (!at) return bob_null_arg(err, "bob_reduced_new", "at");
    if (!out) return bob_null_arg(err, "bob_reduced_new", "out");
    *out = NULL;
    int n = bob_model_ncoordinates(m);
    if (at->nq != n) {
        bob_error_set(err, m, NULL, "reduced dynamics: the state does not fit the model");
        return BOB_ERR_INPUT;
    }
    bob_reduced *r = calloc(1, sizeof *r);
    if (!r) return BOB_ERR_INTERNAL;
    r->s = nat_new_drawn(m);
    if (!r->s) {
        free(r);
        return BOB_ERR_INTERNAL;
    }
    nat *s = r->s;
    memcpy(s->q, at->q, sizeof *s->q * (size_t)n);
    memcpy(s->qd, at->qd, sizeof *s->qd * (size_t)n);
    s->t = 0;
    s->load_set = set;
    s->max_f = NAT_MAX_REDUCED;
    bob_status st = nat_partition(s, err);
    if (st == BOB_OK && (st = nat_solve_position(s)) != BOB_OK)
        bob_error_set(err, m, NULL, "reduced dynamics: the state does not assemble");
    if (st != BOB_OK) {
        bob_reduced_free(r);
        return st;
    }
    *out = r;
    return BOB_OK;
}

void bob_reduced_free(bob_reduced *r)
{
    if (!r) return;
    nat_free(r->s);
    free(r);
}

int bob_reduced_dim(const bob_reduced *r)
{
    if (!r) return -1;
    return r->s->f;
}

int bob_reduced_coordinate(const bob_reduced *r, int k)
{
    if (!r) return -1;
    return r->s->ind[k];
}

bob_status bob_reduced_accel(bob_reduced *r, const double *z, const double *zd, double t,
                             double *zdd)
{
    if (!r || !z || !zd || !zdd) return BOB_ERR_INPUT;
    r->s->t = t;
    return nat_evaluate_at(r->s, z, zd, zdd);
}

bob_status bob_reduced_state(bob_reduced *r, const double *z, const double *zd, double t,
                             bob_initial *out, bob_error *err)
{
    if (!r) return bob_null_arg(err, "bob_reduced_state", "r");
    if (!z) return bob_null_arg(err, "bob_reduced_state", "z");
    if (!zd) return bob_null_arg(err, "bob_reduced_state", "zd");
    if (!out) return bob_null_arg(err, "bob_reduced_state", "out");
    nat *s = r->s;
    memset(out, 0, sizeof *out);
    s->t = t;
    for (int c = 0; c < s->f; c++) {
        s->q[s->ind[c]] = z[c];
        s->qd[s->ind[c]] = zd[c];
    }
    bob_status st = nat_solve_position(s);
    if (st != BOB_OK) {
        bob_error_set(err, s->m, NULL,
                      "the linkage does not assemble at the requested independent coordinates");
        return st;
    }
    nat_solve_velocity(s);
    nat_fill_initial(s, out);
    if (!out->pos || !out->vel || !out->q || !out->qd) {
        bob_initial_free(out);
        return BOB_ERR_INTERNAL;
    }
    return BOB_OK;
}

/* Angle (rad) and rate (rad/s) of extra angle coordinate k from point positions and
 * velocities, unwrapped to the branch nearest near (rad). */
static void coord_angle(const bob_model *m, int k, const double *pos, const double *vel,
                        double near, double *angle, double *rate)
{
    const bob_coord *co = &m->coords[k];
    cons tmp = {0};
    nat_axis_of(m, co->ref_body, co->axis, &tmp.i, &tmp.j, tmp.e);
    double vx = pos[2 * co->b] - pos[2 * co->a], vy = pos[2 * co->b + 1] - pos[2 * co->a + 1];
    double wx = vel[2 * co->b] - vel[2 * co->a], wy = vel[2 * co->b + 1] - vel[2 * co->a + 1];
    double a =
        co->sense * nat_wrap_pi(nat_vector_angle(pos, co->a, co->b) - nat_axis_angle(&tmp, pos));
    *angle = a + 2 * M_PI * round((near - a) / (2 * M_PI));
    double w = (vx * wy - vy * wx) / (vx * vx + vy * vy);
    if (tmp.i >= 0) {
        double ux = pos[2 * tmp.j] - pos[2 * tmp.i], uy = pos[2 * tmp.j + 1] - pos[2 * tmp.i + 1];
        double dux = vel[2 * tmp.j] - vel[2 * tmp.i], duy = vel[2 * tmp.j + 1] - vel[2 * tmp.i + 1];
        w -= (ux * duy - uy * dux) / (ux * ux + uy * uy);
    }
    *rate = co->sense * w;
}

/* Extra coordinate k (a distance, m, or an angle, rad, on the branch nearest near) and
 * its rate from point positions and velocities. */
static void coord_value(const bob_model *m, int k, const double *pos, const double *vel,
                        double near, double *value, double *rate)
{
    const bob_coord *co = &m->coords[k];
    if (co->kind != BOB_COORD_DISTANCE) {
        coord_angle(m, k, pos, vel, near, value, rate);
        return;
    }
    double dx = pos[2 * co->b] - pos[2 * co->a], dy = pos[2 * co->b + 1] - pos[2 * co->a + 1];
    double vx = vel[2 * co->b] - vel[2 * co->a], vy = vel[2 * co->b + 1] - vel[2 * co->a + 1];
    *value = hypot(dx, dy);
    *rate = *value > 0 ? (dx * vx + dy * vy) / *value : 0.0;
}

void bob_natural_coordinate(const bob_model *m, int k, const double *pos, const double *vel,
                            double near, double *value, double *rate)
{
    if (!m || !pos || !vel || !value || !rate) return;
    const bob_coord *co = &m->coords[k];
    if (co->kind == BOB_COORD_DISTANCE) {
        double dx = pos[2 * co->b] - pos[2 * co->a], dy = pos[2 * co->b + 1] - pos[2 * co->a + 1];
        double vx = vel[2 * co->b] - vel[2 * co->a], vy = vel[2 * co->b + 1] - vel[2 * co->a + 1];
        *value = hypot(dx, dy);
        *rate = *value > 0 ? (dx * vx + dy * vy) / *value : 0.0;
        return;
    }
    coord_angle(m, k, pos, vel, near, value, rate);
}

void bob_reduced_project(const bob_reduced *r, const double *pos, const double *vel, double *z,
                         double *zd)
{
    if (!r || !pos || !vel || !z || !zd) return;
    const nat *s = r->s;
    const bob_model *m = s->m;
    int np = m->npoints;
    for (int c = 0; c < s->f; c++) {
        int at = s->ind[c];
        if (at < 2 * np) {
            z[c] = pos[at];
            zd[c] = vel[at];
            continue;
        }
        coord_value(m, at - 2 * np, pos, vel, s->q[at], &z[c], &zd[c]);
    }
}

void bob_reduced_start_from(bob_reduced *r, const double *pos)
{
    if (!r || !pos) return;
    nat *s = r->s;
    const bob_model *m = s->m;
    int np = m->npoints;
    memcpy(s->q, pos, sizeof *s->q * 2 * (size_t)np);
    for (int k = 0; k < m->ncoords; k++) {
        double rate;
        coord_value(m, k, pos, s->vel, s->q[2 * np + k], &s->q[2 * np + k], &rate);
    }
}

void bob_natural_extra_coordinates(const bob_model *m, const double *pos, const double *vel,
                                   const double *near, double *c, double *cd)
{
    if (!m || !pos || !vel || !c || !cd) return;
    for (int k = 0; k < m->ncoords; k++)
        coord_value(m, k, pos, vel, near ? near[k] : 0.0, &c[k], &cd[k]);
}
