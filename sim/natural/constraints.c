/* bobsim natural coordinates: the constraint kinds (residual, Jacobian, Phi_t, gamma), the
 * constant mass matrix and the system built from a model. The formulation is described in
 * sim/natural/internal.h. */
#include "nullarg.h"
#include "natural/internal.h"

#include "mechanics.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const nat_cons_name[] = {"bar",
                                     "tied point",
                                     "fixed point",
                                     "angle",
                                     "distance",
                                     "rolling (height)",
                                     "rolling (no slip)",
                                     "driver",
                                     "slider",
                                     "chain"};

/* The columns of q that constraint c's rows can touch; returns their count (<= 8). */
static int cons_columns(const cons *c, int *cols)
{
    int n = 0;
#define PT(p) (cols[n++] = 2 * (p), cols[n++] = 2 * (p) + 1)
    switch (c->kind) {
    case C_BAR:
        PT(c->i);
        PT(c->j);
        break;
    case C_TIED:
        PT(c->i);
        PT(c->j);
        PT(c->k);
        break;
    case C_FIXED:
        PT(c->k);
        break;
    case C_ANGLE:
        PT(c->va);
        PT(c->vb);
        if (c->i >= 0) {
            PT(c->i);
            PT(c->j);
        }
        if (c->qk >= 0) cols[n++] = c->qk;
        break;
    case C_DISTANCE:
        PT(c->va);
        PT(c->vb);
        cols[n++] = c->qk;
        break;
    case C_ROLL_Y:
        cols[n++] = 2 * c->i + 1;
        break;
    case C_ROLL_X:
        cols[n++] = 2 * c->i;
        cols[n++] = c->qk;
        break;
    case C_DRIVER:
        cols[n++] = c->qk;
        break;
    case C_ON_LINE:
        PT(c->i);
        PT(c->j);
        PT(c->k);
        break;
    case C_CHAIN:
        break; /* nat_sys_build asks nat_chain_columns */
    }
#undef PT
    return n;
}

/* ---- building the constraint system ----------------------------------------------- */

double nat_angle_of(double x, double y)
{
    return atan2(y, x);
}

double nat_wrap_pi(double a)
{
    while (a > M_PI)
        a -= 2 * M_PI;
    while (a <= -M_PI)
        a += 2 * M_PI;
    return a;
}

/* Axis of body (or the ground) at local angle axis, as (points i, j, E) with
 * axis direction = E * (r_j - r_i) as complex numbers; i = -1 for the ground. */
void nat_axis_of(const bob_model *m, int body, double axis, int *i, int *j, double e[2])
{
    if (body == BOB_GROUND) {
        *i = *j = -1;
        e[0] = cos(axis);
        e[1] = sin(axis);
        return;
    }
    const bob_body *b = &m->bodies[body];
    double lx = b->local[1][0] - b->local[0][0], ly = b->local[1][1] - b->local[0][1];
    double l2 = lx * lx + ly * ly;
    /* local x axis = conj(l) u / |l|^2, rotated by axis */
    double ca = cos(axis), sa = sin(axis);
    e[0] = (ca * lx + sa * ly) / l2;
    e[1] = (sa * lx - ca * ly) / l2;
    *i = b->point[0];
    *j = b->point[1];
}

/* Direction (rad) of an axis in configuration q. */
double nat_axis_angle(const cons *c, const double *q)
{
    if (c->i < 0) return nat_angle_of(c->e[0], c->e[1]);
    double ux = q[2 * c->j] - q[2 * c->i], uy = q[2 * c->j + 1] - q[2 * c->i + 1];
    return nat_angle_of(c->e[0] * ux - c->e[1] * uy, c->e[0] * uy + c->e[1] * ux);
}

double nat_vector_angle(const double *q, int a, int b)
{
    return nat_angle_of(q[2 * b] - q[2 * a], q[2 * b + 1] - q[2 * a + 1]);
}

static cons *add_cons(nat_sys *s, cons_kind kind, const bob_src *src, const char *owner)
{
    cons *c = &s->c[s->ncons++];
    memset(c, 0, sizeof *c);
    c->kind = kind;
    c->row = s->nrows;
    c->qk = -1;
    c->src = src;
    c->owner = owner;
    s->nrows += (kind == C_TIED || kind == C_FIXED) ? 2 : 1;
    return c;
}

/* Approximate coordinates: points as drawn, extra coordinates measured from them. */
void nat_approximate_q(const bob_model *m, double *q)
{
    for (int p = 0; p < m->npoints; p++) {
        q[2 * p] = m->points[p].x;
        q[2 * p + 1] = m->points[p].y;
    }
    for (int k = 0; k < m->ncoords; k++) {
        const bob_coord *co = &m->coords[k];
        double *v = &q[2 * m->npoints + k];
        if (co->kind == BOB_COORD_DISTANCE) {
            *v = hypot(q[2 * co->b] - q[2 * co->a], q[2 * co->b + 1] - q[2 * co->a + 1]);
        } else {
            cons tmp = {0};
            nat_axis_of(m, co->ref_body, co->axis, &tmp.i, &tmp.j, tmp.e);
            *v = co->sense *
                 nat_wrap_pi(nat_vector_angle(q, co->a, co->b) - nat_axis_angle(&tmp, q));
        }
    }
    if (m->ndrivers) {
        /* the driven coordinate at its start value; another angle of the same vector (an
         * absolute gear's input) turns with it, so that a gear's offset, taken from the
         * drawing, pairs the drawn wheel with the crank where the driver puts it */
        int dk = m->drivers[0].coord;
        double *dv = &q[2 * m->npoints + dk], shift = bob_model_driver_value(m, 0.0) - *dv;
        *dv += shift;
        const bob_coord *dc = &m->coords[dk];
        for (int k = 0; k < m->ncoords; k++) {
            const bob_coord *co = &m->coords[k];
            if (k != dk && co->kind == BOB_COORD_ANGLE && co->a == dc->a && co->b == dc->b)
                q[2 * m->npoints + k] += co->sense * dc->sense * shift;
        }
    }
}

void nat_sys_free(nat_sys *s)
{
    if (!s) return;
    free(s->c);
    free(s->mass);
    free(s->Mp);
    free(s->Mi);
    free(s->Mx);
    free(s->written);
    free(s->wheel_rows);
    free(s->link_cons);
    free(s->chains);
    free(s->chain_rows);
    free(s);
}

/* The 4x4 mass matrix of body b over the x, y of its two basis points: blk[r][c] for the
 * coordinates idx[0..3] (x_i, y_i, x_j, y_j) of q. */
void nat_body_mass(const bob_model *m, int body, double blk[4][4], int idx[4])
{
    const bob_body *b = &m->bodies[body];
    double lx = b->local[1][0] - b->local[0][0], ly = b->local[1][1] - b->local[0][1];
    double L2 = lx * lx + ly * ly, L = sqrt(L2);
    double gx = b->com[0] - b->local[0][0], gy = b->com[1] - b->local[0][1];
    double X = (gx * lx + gy * ly) / L, Y = (-gx * ly + gy * lx) / L; /* com in basis frame */
    double Ii = b->inertia + b->mass * (X * X + Y * Y);               /* about point i */
    double mii = b->mass - 2 * b->mass * X / L + Ii / L2, mjj = Ii / L2;
    double mij = b->mass * X / L - Ii / L2, rij = b->mass * Y / L;
    int xi = 2 * b->point[0], xj = 2 * b->point[1];
    idx[0] = xi, idx[1] = xi + 1, idx[2] = xj, idx[3] = xj + 1;
    memset(blk, 0, sizeof(double[4][4]));
    blk[0][0] = blk[1][1] = mii;
    blk[2][2] = blk[3][3] = mjj;
    /* M_ij = mij I + rij R90, R90 = [[0, -1], [1, 0]]; M_ji = its transpose */
    double ij[2][2] = {{mij, -rij}, {rij, mij}};
    for (int r = 0; r < 2; r++)
        for (int c = 0; c < 2; c++) {
            blk[r][2 + c] = ij[r][c];
            blk[2 + c][r] = ij[r][c];
        }
}

/* Adds the 4x4 mass matrix of body b to M. */
static void add_body_mass(const bob_model *m, int body, double *M, int n)
{
    double blk[4][4];
    int idx[4];
    nat_body_mass(m, body, blk, idx);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            M[idx[r] + (size_t)idx[c] * n] += blk[r][c];
}

nat_sys *nat_sys_build(const bob_model *m, const double *q_approx)
{
    nat_sys *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->m = m;
    s->n = bob_model_ncoordinates(m);
    int maxc = m->npoints + m->nbodies * BOB_BODY_MAX_POINTS + m->ncoords + 2 * m->nwheels +
               m->nlinks + m->ndrivers + 2 * m->nsliders + m->nchains + 1;
    s->c = calloc((size_t)maxc, sizeof *s->c);
    s->wheel_rows = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_rows);
    s->link_cons = calloc((size_t)m->nlinks + 1, sizeof *s->link_cons);
    s->mass = calloc((size_t)s->n * s->n, sizeof *s->mass);
    s->chains = calloc((size_t)m->nchains + 1, sizeof *s->chains);
    s->chain_rows = calloc((size_t)m->nchains + 1, sizeof *s->chain_rows);
    if (!s->c || !s->mass || !s->wheel_rows || !s->link_cons || !s->chains || !s->chain_rows) {
        nat_sys_free(s);
        return NULL;
    }
    int np = m->npoints;
    for (int b = 0; b < m->nbodies; b++) {
        const bob_body *bd = &m->bodies[b];
        int i = bd->point[0], j = bd->point[1];
        double lx = bd->local[1][0] - bd->local[0][0], ly = bd->local[1][1] - bd->local[0][1];
        double L2 = lx * lx + ly * ly;
        if (!(m->points[i].fixed && m->points[j].fixed)) {
            cons *c = add_cons(s, C_BAR, &bd->src, bd->name);
            c->i = i;
            c->j = j;
            c->a = L2;
        }
        for (int k = 2; k < bd->npoints; k++) {
            double dx = bd->local[k][0] - bd->local[0][0], dy = bd->local[k][1] - bd->local[0][1];
            cons *c = add_cons(s, C_TIED, &bd->src, bd->name);
            c->i = i;
            c->j = j;
            c->k = bd->point[k];
            c->a = (dx * lx + dy * ly) / L2;
            c->b = (-dx * ly + dy * lx) / L2;
        }
        add_body_mass(m, b, s->mass, s->n);
    }
    for (int p = 0; p < np; p++) {
        if (!m->points[p].fixed) continue;
        cons *c = add_cons(s, C_FIXED, &m->points[p].src, m->points[p].name);
        c->k = p;
        c->a = m->points[p].x;
        c->b = m->points[p].y;
    }
    for (int k = 0; k < m->ncoords; k++) {
        const bob_coord *co = &m->coords[k];
        cons *c =
            add_cons(s, co->kind == BOB_COORD_DISTANCE ? C_DISTANCE : C_ANGLE, &co->src, co->name);
        c->va = co->a;
        c->vb = co->b;
        c->qk = 2 * np + k;
        if (co->kind == BOB_COORD_ANGLE) {
            nat_axis_of(m, co->ref_body, co->axis, &c->i, &c->j, c->e);
            c->cq = co->sense;
        }
    }
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        const bob_coord *co = &m->coords[wh->coord];
        cons *cy = add_cons(s, C_ROLL_Y, &wh->src, wh->name);
        s->wheel_rows[w] = cy->row;
        cy->i = wh->hub;
        cy->a = wh->radius;
        cons *cx = add_cons(s, C_ROLL_X, &wh->src, wh->name);
        cx->i = wh->hub;
        cx->qk = 2 * np + wh->coord;
        cx->cq = wh->radius * co->sense;
        cx->b = q_approx[2 * wh->hub] + cx->cq * q_approx[cx->qk];
    }
    for (int l = 0; l < m->nlinks; l++) {
        const bob_angle_link *lk = &m->links[l];
        s->link_cons[l] = s->ncons;
        cons *c = add_cons(s, C_ANGLE, &lk->src, lk->name);
        c->va = lk->a;
        c->vb = lk->b;
        nat_axis_of(m, lk->ref_body, 0.0, &c->i, &c->j, c->e);
        double ratio = lk->coord >= 0 ? lk->ratio : 0.0;
        double qv = lk->coord >= 0 ? q_approx[2 * np + lk->coord] : 0.0;
        double offset = lk->offset;
        if (isnan(offset))
            offset = lk->sense * nat_wrap_pi(nat_vector_angle(q_approx, lk->a, lk->b) -
                                             nat_axis_angle(c, q_approx)) -
                     ratio * qv;
        c->beta0 = lk->sense * offset;
        if (lk->coord >= 0) {
            c->qk = 2 * np + lk->coord;
            c->cq = lk->sense * ratio;
        }
    }
    for (int k = 0; k < m->nsliders; k++) {
        const bob_slider *sl = &m->sliders[k];
        const bob_body *bd = &m->bodies[sl->body];
        double ux = q_approx[2 * sl->line_b] - q_approx[2 * sl->line_a];
        double uy = q_approx[2 * sl->line_b + 1] - q_approx[2 * sl->line_a + 1];
        double len = hypot(ux, uy);
        cons *on = add_cons(s, C_ON_LINE, &sl->src, sl->name);
        on->i = sl->line_a;
        on->j = sl->line_b;
        on->k = sl->point;
        on->a = len;
        /* the body's basis vector keeps its drawn angle from the line: w = Rot(beta0) u / |u| */
        cons *c = add_cons(s, C_ANGLE, &sl->src, sl->name);
        c->va = bd->point[0];
        c->vb = bd->point[1];
        c->i = sl->line_a;
        c->j = sl->line_b;
        c->e[0] = 1.0 / len;
        c->e[1] = 0.0;
        c->beta0 = nat_wrap_pi(nat_vector_angle(q_approx, c->va, c->vb) - atan2(uy, ux));
    }
    for (int d = 0; d < m->ndrivers; d++) {
        const bob_driver *dr = &m->drivers[d];
        cons *c = add_cons(s, C_DRIVER, &dr->src, "driver");
        c->qk = 2 * np + dr->coord;
        c->beta0 = dr->origin + dr->initial;
        c->omega = dr->hold ? 0.0 : dr->speed;
    }
    for (int k = 0; k < m->nchains; k++) {
        s->chain_rows[k] = -1;
        if (m->chains[k].model != BOB_CHAIN_CONSTRAINT) continue;
        cons *c = add_cons(s, C_CHAIN, &m->chains[k].src, "chain");
        c->chain = s->nchains;
        s->chain_rows[k] = c->row;
        nat_chain_setup(m, k, q_approx, &s->chains[s->nchains++]);
    }
    s->written = malloc(sizeof *s->written * (size_t)(16 * s->ncons + 1));
    if (!s->written) {
        nat_sys_free(s);
        return NULL;
    }
    for (int ci = 0; ci < s->ncons; ci++) {
        const cons *c = &s->c[ci];
        int cols[16], nc = c->kind == C_CHAIN ? nat_chain_columns(&s->chains[c->chain], cols)
                                              : cons_columns(c, cols);
        int rows = (c->kind == C_TIED || c->kind == C_FIXED) ? 2 : 1;
        for (int k = 0; k < nc; k++)
            for (int r = 0; r < rows; r++)
                s->written[s->nwritten++] = c->row + r + (size_t)cols[k] * s->nrows;
    }
    int n = s->n, nnz = 0;
    for (size_t k = 0; k < (size_t)n * n; k++)
        nnz += s->mass[k] != 0;
    s->Mp = malloc(sizeof *s->Mp * (size_t)(n + 1));
    s->Mi = malloc(sizeof *s->Mi * (size_t)nnz + sizeof *s->Mi);
    s->Mx = malloc(sizeof *s->Mx * (size_t)nnz + sizeof *s->Mx);
    if (!s->Mp || !s->Mi || !s->Mx) {
        nat_sys_free(s);
        return NULL;
    }
    nnz = 0;
    for (int c = 0; c < n; c++) {
        s->Mp[c] = nnz;
        for (int r = 0; r < n; r++)
            if (s->mass[r + (size_t)c * n] != 0) {
                s->Mi[nnz] = r;
                s->Mx[nnz++] = s->mass[r + (size_t)c * n];
            }
    }
    s->Mp[n] = nnz;
    return s;
}

nat_sys *nat_sys_build_drawn(const bob_model *m)
{
    double *qa = malloc(sizeof *qa * (size_t)bob_model_ncoordinates(m) + sizeof *qa);
    if (!qa) return NULL;
    nat_approximate_q(m, qa);
    nat_sys *s = nat_sys_build(m, qa);
    free(qa);
    return s;
}

/* ---- evaluating the constraint system --------------------------------------------- */

void nat_cmul(const double a[2], const double b[2], double out[2])
{
    double re = a[0] * b[0] - a[1] * b[1], im = a[0] * b[1] + a[1] * b[0];
    out[0] = re;
    out[1] = im;
}

/* Fills any of phi (nrows), jac (nrows x n, column-major, zeroed here), phit (nrows) and
 * gamma (nrows, needs qd) at (q, qd, t). */
void nat_sys_eval(const nat_sys *s, const double *q, const double *qd, double t, double *phi,
                  double *jac, double *phit, double *gamma)
{
    const int nr = s->nrows;
    /* zero only the entries the constraints write: the rest of jac stays zero */
    if (jac)
        for (int k = 0; k < s->nwritten; k++)
            jac[s->written[k]] = 0;
#define J(r, col) jac[(r) + (size_t)(col)*nr]
    for (int ci = 0; ci < s->ncons; ci++) {
        const cons *c = &s->c[ci];
        const int r = c->row;
        switch (c->kind) {
        case C_BAR: {
            double ux = q[2 * c->j] - q[2 * c->i], uy = q[2 * c->j + 1] - q[2 * c->i + 1];
            if (phi) phi[r] = ux * ux + uy * uy - c->a;
            if (jac) {
                J(r, 2 * c->j) += 2 * ux;
                J(r, 2 * c->j + 1) += 2 * uy;
                J(r, 2 * c->i) -= 2 * ux;
                J(r, 2 * c->i + 1) -= 2 * uy;
            }
            if (phit) phit[r] = 0;
            if (gamma) {
                double dux = qd[2 * c->j] - qd[2 * c->i], duy = qd[2 * c->j + 1] - qd[2 * c->i + 1];
                gamma[r] = 2 * (dux * dux + duy * duy);
            }
            break;
        }
        case C_TIED: {
            int xi = 2 * c->i, xj = 2 * c->j, xk = 2 * c->k;
            double a = c->a, b = c->b;
            if (phi) {
                phi[r] = q[xk] - (1 - a) * q[xi] - a * q[xj] + b * (q[xj + 1] - q[xi + 1]);
                phi[r + 1] = q[xk + 1] - (1 - a) * q[xi + 1] - a * q[xj + 1] - b * (q[xj] - q[xi]);
            }
            if (jac) {
                J(r, xk) += 1;
                J(r, xi) -= 1 - a;
                J(r, xj) -= a;
                J(r, xj + 1) += b;
                J(r, xi + 1) -= b;
                J(r + 1, xk + 1) += 1;
                J(r + 1, xi + 1) -= 1 - a;
                J(r + 1, xj + 1) -= a;
                J(r + 1, xj) -= b;
                J(r + 1, xi) += b;
            }
            if (phit) phit[r] = phit[r + 1] = 0;
            if (gamma) gamma[r] = gamma[r + 1] = 0;
            break;
        }
        case C_FIXED: {
            int xk = 2 * c->k;
            if (phi) {
                phi[r] = q[xk] - c->a;
                phi[r + 1] = q[xk + 1] - c->b;
            }
            if (jac) {
                J(r, xk) += 1;
                J(r + 1, xk + 1) += 1;
            }
            if (phit) phit[r] = phit[r + 1] = 0;
            if (gamma) gamma[r] = gamma[r + 1] = 0;
            break;
        }
        case C_ANGLE: {
            double beta = c->beta0 + c->omega * t + (c->qk >= 0 ? c->cq * q[c->qk] : 0.0);
            double rot[2] = {cos(beta), sin(beta)}, g[2], w[2];
            double u[2] = {1.0, 0.0}, du[2] = {0.0, 0.0};
            if (c->i >= 0) {
                u[0] = q[2 * c->j] - q[2 * c->i];
                u[1] = q[2 * c->j + 1] - q[2 * c->i + 1];
                if (qd) {
                    du[0] = qd[2 * c->j] - qd[2 * c->i];
                    du[1] = qd[2 * c->j + 1] - qd[2 * c->i + 1];
                }
            }
            nat_cmul(rot, c->e, g);
            nat_cmul(g, u, w);
            double v[2] = {q[2 * c->vb] - q[2 * c->va], q[2 * c->vb + 1] - q[2 * c->va + 1]};
            double wv = w[0] * v[0] + w[1] * v[1];
            if (phi) phi[r] = w[0] * v[1] - w[1] * v[0];
            if (jac) {
                J(r, 2 * c->vb) += -w[1];
                J(r, 2 * c->vb + 1) += w[0];
                J(r, 2 * c->va) -= -w[1];
                J(r, 2 * c->va + 1) -= w[0];
                if (c->i >= 0) {
                    double gu0 = g[0] * v[1] - g[1] * v[0], gu1 = -g[1] * v[1] - g[0] * v[0];
                    J(r, 2 * c->j) += gu0;
                    J(r, 2 * c->j + 1) += gu1;
                    J(r, 2 * c->i) -= gu0;
                    J(r, 2 * c->i + 1) -= gu1;
                }
                if (c->qk >= 0) J(r, c->qk) += -c->cq * wv;
            }
            if (phit) phit[r] = -c->omega * wv;
            if (gamma) {
                double bd = c->omega + (c->qk >= 0 ? c->cq * qd[c->qk] : 0.0);
                double gdu[2];
                nat_cmul(g, du, gdu);
                double dw[2] = {gdu[0] - bd * w[1], gdu[1] + bd * w[0]};
                double ddw[2] = {-2 * bd * gdu[1] - bd * bd * w[0],
                                 2 * bd * gdu[0] - bd * bd * w[1]};
                double dv[2] = {qd[2 * c->vb] - qd[2 * c->va],
                                qd[2 * c->vb + 1] - qd[2 * c->va + 1]};
                gamma[r] = (ddw[0] * v[1] - ddw[1] * v[0]) + 2 * (dw[0] * dv[1] - dw[1] * dv[0]);
            }
            break;
        }
        case C_DISTANCE: {
            double v[2] = {q[2 * c->vb] - q[2 * c->va], q[2 * c->vb + 1] - q[2 * c->va + 1]};
            double sv = q[c->qk];
            if (phi) phi[r] = v[0] * v[0] + v[1] * v[1] - sv * sv;
            if (jac) {
                J(r, 2 * c->vb) += 2 * v[0];
                J(r, 2 * c->vb + 1) += 2 * v[1];
                J(r, 2 * c->va) -= 2 * v[0];
                J(r, 2 * c->va + 1) -= 2 * v[1];
                J(r, c->qk) -= 2 * sv;
            }
            if (phit) phit[r] = 0;
            if (gamma) {
                double dv[2] = {qd[2 * c->vb] - qd[2 * c->va],
                                qd[2 * c->vb + 1] - qd[2 * c->va + 1]};
                gamma[r] = 2 * (dv[0] * dv[0] + dv[1] * dv[1]) - 2 * qd[c->qk] * qd[c->qk];
            }
            break;
        }
        case C_ROLL_Y:
            if (phi) phi[r] = q[2 * c->i + 1] - c->a;
            if (jac) J(r, 2 * c->i + 1) += 1;
            if (phit) phit[r] = 0;
            if (gamma) gamma[r] = 0;
            break;
        case C_ROLL_X:
            if (phi) phi[r] = q[2 * c->i] + c->cq * q[c->qk] - c->b;
            if (jac) {
                J(r, 2 * c->i) += 1;
                J(r, c->qk) += c->cq;
            }
            if (phit) phit[r] = 0;
            if (gamma) gamma[r] = 0;
            break;
        case C_DRIVER:
            if (phi) phi[r] = q[c->qk] - c->beta0 - c->omega * t;
            if (jac) J(r, c->qk) += 1;
            if (phit) phit[r] = -c->omega;
            if (gamma) gamma[r] = 0;
            break;
        case C_ON_LINE: {
            int xi = 2 * c->i, xj = 2 * c->j, xk = 2 * c->k;
            double u[2] = {q[xj] - q[xi], q[xj + 1] - q[xi + 1]};
            double w[2] = {q[xk] - q[xi], q[xk + 1] - q[xi + 1]};
            if (phi) phi[r] = u[0] * w[1] - u[1] * w[0];
            if (jac) {
                J(r, xj) += w[1];
                J(r, xj + 1) -= w[0];
                J(r, xk) -= u[1];
                J(r, xk + 1) += u[0];
                J(r, xi) += u[1] - w[1];
                J(r, xi + 1) += w[0] - u[0];
            }
            if (phit) phit[r] = 0;
            if (gamma) {
                double du[2] = {qd[xj] - qd[xi], qd[xj + 1] - qd[xi + 1]};
                double dw[2] = {qd[xk] - qd[xi], qd[xk + 1] - qd[xi + 1]};
                gamma[r] = 2 * (du[0] * dw[1] - du[1] * dw[0]);
            }
            break;
        }
        case C_CHAIN: {
            const nat_chain *ch = &s->chains[c->chain];
            int cols[16], nc = nat_chain_columns(ch, cols);
            double row[16] = {0}, ph = NAN, ga = 0;
            nat_chain_eval(ch, q, qd, phi ? &ph : NULL, jac ? row : NULL, gamma ? &ga : NULL);
            if (phi) phi[r] = ph;
            if (jac)
                for (int k = 0; k < nc; k++)
                    J(r, cols[k]) += row[k];
            if (phit) phit[r] = 0;
            if (gamma) gamma[r] = ga;
            break;
        }
        }
    }
#undef J
}

/* The constraint (and its residual, in m or rad) that misses most at q. */
const cons *nat_worst_constraint(const nat_sys *s, const double *q, double t, double *miss)
{
    double *phi = malloc(sizeof *phi * (size_t)s->nrows);
    const cons *worst = NULL;
    *miss = 0;
    if (!phi) return NULL;
    nat_sys_eval(s, q, NULL, t, phi, NULL, NULL, NULL);
    for (int ci = 0; ci < s->ncons; ci++) {
        const cons *c = &s->c[ci];
        double r = fabs(phi[c->row]);
        if (c->kind == C_TIED || c->kind == C_FIXED) r = hypot(phi[c->row], phi[c->row + 1]);
        if (c->kind == C_BAR) r = fabs(sqrt(fabs(phi[c->row] + c->a)) - sqrt(c->a));
        if (c->kind == C_ON_LINE) r = fabs(phi[c->row]) / c->a; /* the point's distance, m */
        if (r > *miss) {
            *miss = r;
            worst = c;
        }
    }
    free(phi);
    return worst;
}

double nat_max_abs(const double *x, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++) {
        double a = fabs(x[i]);
        if (!(a <= m)) m = a; /* NaN propagates as the maximum */
    }
    return m;
}

bob_status bob_natural_constraints(const bob_model *m, const double *q, double t, double *phi,
                                   double *jac, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_natural_constraints", "m");
    if (!q) return bob_null_arg(err, "bob_natural_constraints", "q");
    if (!phi) return bob_null_arg(err, "bob_natural_constraints", "phi");
    bob_status st = bob_model_check(m, err);
    if (st != BOB_OK) return st;
    int n = bob_model_ncoordinates(m);
    nat_sys *sys = nat_sys_build_drawn(m);
    if (!sys) return BOB_ERR_INTERNAL;
    if (jac) memset(jac, 0, sizeof *jac * (size_t)sys->nrows * n);
    nat_sys_eval(sys, q, NULL, t, phi, jac, NULL, NULL);
    nat_sys_free(sys);
    return BOB_OK;
}
