/* bobsim natural coordinates: the position, velocity and acceleration problems, the
 * generalized forces, the assembly and the statics. */
#include "nullarg.h"
#include "natural/internal.h"

#include "mechanics.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define POS_TOL 1e-12
#define POS_MAXIT 25

/* Position problem: solves for the dependent coordinates at s->t with the independent
 * ones as they are in s->q; leaves Phi_d factored at the solution and s->jac, s->phit
 * current. */
bob_status nat_solve_position(nat *s)
{
    for (int it = 0; it < POS_MAXIT; it++) {
        nat_sys_eval(s->sys, s->q, NULL, s->t, s->phi, s->jac, s->phit, NULL);
        double res = 0;
        for (int k = 0; k < s->nd; k++) {
            double a = fabs(s->phi[s->rows[k]]);
            if (!(a <= res)) res = a;
        }
        if (!isfinite(res)) return BOB_ERR_DIVERGED;
        if (!nat_factor_dependent(s)) return BOB_ERR_ASSEMBLY;
        if (res < POS_TOL) {
            s->violation = nat_max_abs(s->phi, s->nr);
            return BOB_OK;
        }
        s->stats.position_iterations++;
        for (int k = 0; k < s->nd; k++)
            s->rhs[k] = -s->phi[s->rows[k]];
        nat_solve_dependent(s, s->rhs, 1);
        for (int k = 0; k < s->nd; k++)
            s->q[s->dep[k]] += s->rhs[k];
        if (s->position_once && res <= 1e-4 && s->pivot_ratio >= 0.3 * s->pivot_partition) {
            /* only well inside Newton's quadratic range and away from a singular position
             * (Phi_d's pivot ratio within a factor 0.3 of its value when the partition was
             * chosen); otherwise solved exactly, so that a step towards a singular
             * position goes as on the reference path */
            s->position_inexact = 1;
            /* one Newton correction only: the configuration is then accurate to the square
             * of the start's error, but s->jac, s->phit and the factors stay those of the
             * start (see try_step) */
            s->violation = res;
            return BOB_OK;
        }
    }
    return BOB_ERR_ASSEMBLY;
}

void nat_split_state(const bob_model *m, const double *q, const double *qd, double *pos,
                     double *vel)
{
    memcpy(pos, q, sizeof *pos * 2 * (size_t)m->npoints);
    memcpy(vel, qd, sizeof *vel * 2 * (size_t)m->npoints);
}

/* Generalized forces Q of the loads at (q, qd, t). */
int nat_load_forces(const bob_model *m, const double *q, const bob_load *l, int idx[4],
                    double val[4])
{
    if (l->body < 0) return 0;
    const bob_body *b = &m->bodies[l->body];
    int xi = 2 * b->point[0], xj = 2 * b->point[1];
    double u[2] = {q[xj] - q[xi], q[xj + 1] - q[xi + 1]};
    double u2 = u[0] * u[0] + u[1] * u[1];
    double d[2] = {l->p[0] - q[xi], l->p[1] - q[xi + 1]};
    double a = (d[0] * u[0] + d[1] * u[1]) / u2, bb = (-d[0] * u[1] + d[1] * u[0]) / u2;
    double rf[2] = {-l->f[1], l->f[0]}; /* R90 f */
    idx[0] = xi, idx[1] = xi + 1, idx[2] = xj, idx[3] = xj + 1;
    val[0] = (1 - a) * l->f[0] + bb * rf[0];
    val[1] = (1 - a) * l->f[1] + bb * rf[1];
    val[2] = a * l->f[0] - bb * rf[0];
    val[3] = a * l->f[1] - bb * rf[1];
    if (l->torque != 0) {
        double fx = -l->torque * u[1] / u2, fy = l->torque * u[0] / u2;
        val[2] += fx;
        val[3] += fy;
        val[0] -= fx;
        val[1] -= fy;
    }
    return 4;
}

void nat_generalized_forces(nat *s)
{
    const bob_model *m = s->m;
    memset(s->Q, 0, sizeof *s->Q * (size_t)s->n);
    nat_split_state(m, s->q, s->qd, s->pos, s->vel);
    /* the rolling resistance takes the wheels' loads of the last evaluation that found
     * them (they depend on this one's accelerations) */
    int nl = bob_loads_eval_rolling(m, s->pos, s->vel, s->t, s->load_set, s->wheel_load, s->loads);
    for (int k = 0; k < nl; k++) {
        int idx[4];
        double val[4];
        int nv = nat_load_forces(m, s->q, &s->loads[k], idx, val);
        for (int e = 0; e < nv; e++)
            s->Q[idx[e]] += val[e];
    }
}

/* Velocity problem (given the independent rates in s->qd) and the matrix R. */
void nat_solve_velocity(nat *s)
{
    int nd = s->nd, f = s->f, nr = s->nr;
    /* s->jac and s->phit are those of the position problem's solution */
    /* one solve, 1 + f right-hand sides: column 0 the velocity problem
     * Phi_d qd_d = -Phi_t - Phi_z zd, columns 1..f the projection Phi_d R_d = -Phi_z */
    double *b = s->rhs;
    for (int k = 0; k < nd; k++) {
        double r = -s->phit[s->rows[k]];
        for (int c = 0; c < f; c++) {
            double jz = s->jac[s->rows[k] + (size_t)s->ind[c] * nr];
            r -= jz * s->qd[s->ind[c]];
            b[k + (size_t)(c + 1) * nd] = -jz;
        }
        b[k] = r;
    }
    nat_solve_dependent(s, b, 1 + f);
    for (int k = 0; k < nd; k++)
        s->qd[s->dep[k]] = b[k];
    memset(s->R, 0, sizeof *s->R * (size_t)s->n * f);
    for (int c = 0; c < f; c++) {
        for (int k = 0; k < nd; k++)
            s->R[s->dep[k] + (size_t)c * s->n] = b[k + (size_t)(c + 1) * nd];
        s->R[s->ind[c] + (size_t)c * s->n] = 1.0;
    }
}

/* Acceleration problem with z'' = 0: a0. */
void nat_solve_a0(nat *s)
{
    nat_sys_eval(s->sys, s->q, s->qd, s->t, NULL, NULL, NULL, s->gamma);
    for (int k = 0; k < s->nd; k++)
        s->rhs[k] = -s->gamma[s->rows[k]];
    nat_solve_dependent(s, s->rhs, 1);
    memset(s->a0, 0, sizeof *s->a0 * (size_t)s->n);
    for (int k = 0; k < s->nd; k++)
        s->a0[s->dep[k]] = s->rhs[k];
}

/* M * x for an n-vector x. */
void nat_mass_times(const nat *s, const double *x, double *y)
{
    const nat_sys *sys = s->sys;
    for (int r = 0; r < s->n; r++)
        y[r] = 0;
    for (int c = 0; c < s->n; c++) {
        if (x[c] == 0) continue;
        for (int k = sys->Mp[c]; k < sys->Mp[c + 1]; k++)
            y[sys->Mi[k]] += sys->Mx[k] * x[c];
    }
}

/* ---- assembly and statics ------------------------------------------------------------- */

/* The minimum-norm correction dq = J^T (J J^T)^-1 (-phi) of a Gauss-Newton step on
 * phi(q) = 0, J = dphi/dq (nr x n, column-major, ~4 non-zeros a row), by a dense Cholesky
 * factorization of the nr x nr Gram matrix G = J J^T formed from J's non-zeros. It is the
 * least-squares solution that LAPACK's dgelsd computes by SVD when J has full row rank,
 * at a twentieth of the cost (a 39 x 40 Jacobian: G's Cholesky is ~10 k multiply-adds,
 * dgelsd ~2 M instructions). Returns 0, leaving dq unset, when J is rank deficient or
 * nearly so: a Cholesky pivot below 1e-12 of G's largest diagonal entry (J's condition
 * number above ~1e6, where forming G would lose more than ~1e-4 of the correction); the
 * caller then takes the SVD. G is nr x (nr + 1) of workspace. */
static int min_norm_step(int nr, int n, const double *J, const double *phi, double *G, double *dq)
{
    memset(G, 0, sizeof *G * (size_t)nr * nr);
    for (int c = 0; c < n; c++) { /* G += J(:, c) J(:, c)^T over the column's non-zeros */
        const double *col = J + (size_t)c * nr;
        int rows[64], k = 0;
        for (int r = 0; r < nr; r++)
            if (col[r] != 0) {
                if (k == 64) return 0; /* a denser column than constraints make: the SVD */
                rows[k++] = r;
            }
        for (int a = 0; a < k; a++)
            for (int b = 0; b <= a; b++)
                G[rows[a] + (size_t)rows[b] * nr] += col[rows[a]] * col[rows[b]];
    }
    double top = 0;
    for (int r = 0; r < nr; r++)
        top = fmax(top, G[r + (size_t)r * nr]);
    if (!(top > 0)) return 0;
    for (int k = 0; k < nr; k++) { /* G = L L^T in the lower triangle */
        double d = G[k + (size_t)k * nr];
        for (int j = 0; j < k; j++)
            d -= G[k + (size_t)j * nr] * G[k + (size_t)j * nr];
        if (!(d > 1e-12 * top)) return 0;
        double l = sqrt(d);
        G[k + (size_t)k * nr] = l;
        for (int i = k + 1; i < nr; i++) {
            double v = G[i + (size_t)k * nr];
            for (int j = 0; j < k; j++)
                v -= G[i + (size_t)j * nr] * G[k + (size_t)j * nr];
            G[i + (size_t)k * nr] = v / l;
        }
    }
    double *y = G + (size_t)nr * nr;
    for (int i = 0; i < nr; i++) { /* L y = -phi */
        double v = -phi[i];
        for (int j = 0; j < i; j++)
            v -= G[i + (size_t)j * nr] * y[j];
        y[i] = v / G[i + (size_t)i * nr];
    }
    for (int i = nr - 1; i >= 0; i--) { /* L^T y = y */
        double v = y[i];
        for (int j = i + 1; j < nr; j++)
            v -= G[j + (size_t)i * nr] * y[j];
        y[i] = v / G[i + (size_t)i * nr];
    }
    for (int c = 0; c < n; c++) { /* dq = J^T y */
        const double *col = J + (size_t)c * nr;
        double v = 0;
        for (int r = 0; r < nr; r++)
            if (col[r] != 0) v += col[r] * y[r];
        dq[c] = v;
    }
    return 1;
}

/* Nearest consistent configuration to s->q at s->t: Gauss-Newton with minimum-norm
 * corrections, all coordinates free. The reference path takes each correction from LAPACK's
 * least squares by SVD (dgelsd); the fast path from the Gram matrix's Cholesky factors
 * (min_norm_step), the same correction when the Jacobian has full row rank, and the SVD
 * otherwise. */
bob_status nat_assemble(nat *s, bob_error *err)
{
    int n = s->n, nr = s->nr;
    double *A = malloc(sizeof *A * (size_t)nr * n + sizeof *A);
    double *b = calloc((size_t)(n > nr ? n : nr) + 1, sizeof *b);
    double *sv = malloc(sizeof *sv * (size_t)(n < nr ? n : nr) + sizeof *sv);
    double *G = s->fast ? malloc(sizeof *G * (size_t)nr * (nr + 1) + sizeof *G) : NULL;
    bob_status st = BOB_ERR_ASSEMBLY;
    double prev = INFINITY;
    for (int it = 0; A && b && sv && (G || !s->fast) && it < 60; it++) {
        nat_sys_eval(s->sys, s->q, NULL, s->t, s->phi, s->jac, NULL, NULL);
        double res = nat_max_abs(s->phi, nr);
        if (!isfinite(res)) break;
        if (res < POS_TOL) {
            st = BOB_OK;
            break;
        }
        if (it > 10 && res > 0.5 * prev) break; /* stalled: no consistent configuration */
        prev = res;
        if (G && min_norm_step(nr, n, s->jac, s->phi, G, b)) {
            for (int c = 0; c < n; c++)
                s->q[c] += b[c];
            continue;
        }
        memcpy(A, s->jac, sizeof *A * (size_t)nr * n);
        for (int r = 0; r < nr; r++)
            b[r] = -s->phi[r];
        int rank;
        if (LAPACKE_dgelsd(LAPACK_COL_MAJOR, nr, n, 1, A, nr, b, n > nr ? n : nr, sv, 1e-10,
                           &rank) != 0)
            break;
        for (int c = 0; c < n; c++)
            s->q[c] += b[c];
    }
    if (st != BOB_OK) {
        double miss = 0;
        const cons *w = nat_worst_constraint(s->sys, s->q, s->t, &miss);
        if (w)
            bob_error_set(err, s->m, w->src,
                          "the linkage cannot assemble: %s constraint of '%s' misses by %.3g",
                          nat_cons_name[w->kind], w->owner, miss);
        else
            bob_error_set(err, s->m, NULL, "the linkage cannot assemble");
    }
    free(A);
    free(b);
    free(sv);
    free(G);
    return st;
}

/* Assembled solver at t = 0 from the model's approximate positions, partitioned. */
bob_status nat_start(const bob_model *m, nat **out, bob_error *err)
{
    *out = NULL;
    bob_status st = bob_model_check(m, err);
    if (st != BOB_OK) return st;
    nat *s = nat_new_drawn(m);
    if (!s) {
        bob_error_set(err, m, NULL, "out of memory");
        return BOB_ERR_INTERNAL;
    }
    st = nat_assemble(s, err);
    if (st == BOB_OK) st = nat_partition(s, err);
    if (st == BOB_OK) nat_sys_eval(s->sys, s->q, NULL, s->t, NULL, s->jac, NULL, NULL);
    if (st == BOB_OK && !nat_factor_dependent(s)) {
        bob_error_set(err, m, NULL,
                      "independent: the named independent coordinates do not determine the "
                      "others at the assembled position");
        st = BOB_ERR_INPUT;
    }
    if (st != BOB_OK) {
        nat_free(s);
        return st;
    }
    *out = s;
    return BOB_OK;
}

/* The statics' unknown for a spring with a sag length: its free length (m), or for an air
 * spring its gauge pressure in units of AIR_PRESSURE_UNIT (so that one step cap suits
 * both). */
#define AIR_PRESSURE_UNIT 1e7 /* Pa */

static void set_preload(bob_spring *sp, double x)
{
    if (sp->law == BOB_SPRING_AIR)
        sp->air_pressure = x * AIR_PRESSURE_UNIT;
    else
        sp->free_length = x;
}

/* The first guess: a free length a little longer than the sag length; for an air spring
 * the pressure it was given (or 10 bar). */
static double preload_guess(const bob_spring *sp)
{
    if (sp->law == BOB_SPRING_AIR)
        return (sp->air_pressure > 0 ? sp->air_pressure : 1e6) / AIR_PRESSURE_UNIT;
    return sp->sag_length * 1.2;
}

/* 1 when the statics hold coordinate qi where it is: in a free-running model (a chain
 * constraint) the sprockets' angles, the rider standing on the pedals with the bike held,
 * as the constrained model's statics hold its driven crank. */
static int statics_held(const bob_model *m, int qi)
{
    for (int k = 0; k < m->nchains; k++) {
        const bob_chain *c = &m->chains[k];
        if (c->model != BOB_CHAIN_CONSTRAINT) continue;
        if (qi == 2 * m->npoints + c->ring_coord || qi == 2 * m->npoints + c->cog_coord) return 1;
    }
    return 0;
}

/* Reduced static forces g = R^T Q (gravity and springs) at independent coordinates z,
 * followed by the sag-length residuals of the springs that have one. */
static bob_status static_residual(nat *s, const double *x, double *g)
{
    bob_model *m = (bob_model *)s->m;
    int f = s->f, k = 0;
    for (int c = 0; c < f; c++) {
        s->q[s->ind[c]] = x[c];
        s->qd[s->ind[c]] = 0;
    }
    for (int sp = 0; sp < m->nsprings; sp++)
        if (m->springs[sp].sag_length > 0) set_preload(&m->springs[sp], x[f + k++]);
    bob_status st = nat_solve_position(s);
    if (st != BOB_OK) return st;
    nat_solve_velocity(s);
    nat_generalized_forces(s);
    for (int a = 0; a < f; a++) {
        double v = 0;
        for (int r = 0; r < s->n; r++)
            v += s->R[r + (size_t)a * s->n] * s->Q[r];
        g[a] = statics_held(m, s->ind[a]) ? 0.0 : v;
    }
    k = 0;
    for (int sp = 0; sp < m->nsprings; sp++) {
        if (!(m->springs[sp].sag_length > 0)) continue;
        double len, rate;
        nat_split_state(m, s->q, s->qd, s->pos, s->vel);
        bob_spring_state(m, sp, s->pos, s->vel, &len, &rate);
        g[f + k++] = len - m->springs[sp].sag_length;
    }
    return BOB_OK;
}

/* Newton on the static residual with a finite-difference Jacobian, globalized.
 *
 * Without sag lengths to solve for, the residual g = R^T Q is the reduced static force,
 * minus the gradient of the potential energy V in the independent coordinates, and a
 * stable equilibrium is a minimum of V. A Newton step dx is taken only where it goes
 * downhill in V (g . dx > 0): where the Jacobian is singular (a pendulum drawn
 * horizontally: dg/dz = 0 there; a neutral coordinate with no force at all takes the
 * least-squares step's zero instead) or indefinite (between a minimum and a maximum of V,
 * where Newton heads for the maximum, the pendulum standing upright), the step follows
 * the force g itself instead, as the mechanism would fall from rest. Every step is at
 * most STATICS_CAP (m or rad) in any coordinate, which keeps the linkage assembled, and
 * is halved (up to STATICS_HALVINGS times) where the position does not assemble. With
 * sag lengths among the unknowns the system is no gradient, and only the singular case
 * falls back to the force's direction. */
#define STATICS_CAP 0.02
#define STATICS_MAXIT 300
#define STATICS_HALVINGS 12
static bob_status statics(nat *s, bob_error *err)
{
    bob_model *m = (bob_model *)s->m;
    int f = s->f, ns = 0;
    for (int sp = 0; sp < m->nsprings; sp++)
        if (m->springs[sp].sag_length > 0) ns++;
    int nx = f + ns;
    if (nx == 0) return BOB_OK;
    if (nx > 8) {
        bob_error_set(err, m, NULL, "statics: more than 8 unknowns is not supported");
        return BOB_ERR_INPUT;
    }
    double x[8], g[8], gp[8], jac[64], dx[8], xt[8];
    int k = 0;
    for (int c = 0; c < f; c++)
        x[c] = s->q[s->ind[c]];
    for (int sp = 0; sp < m->nsprings; sp++)
        if (m->springs[sp].sag_length > 0) x[f + k++] = preload_guess(&m->springs[sp]);
    double *q_ok = malloc(sizeof *q_ok * (size_t)s->n); /* the last assembled position */
    if (!q_ok) {
        bob_error_set(err, m, NULL, "out of memory");
        return BOB_ERR_INTERNAL;
    }
    bob_status st = static_residual(s, x, g);
    for (int it = 0; st == BOB_OK && it < STATICS_MAXIT; it++) {
        for (int c = 0; c < nx; c++) {
            double save = x[c], dh = 1e-7 * (fabs(save) > 1 ? fabs(save) : 1.0);
            x[c] = save + dh;
            if ((st = static_residual(s, x, gp)) != BOB_OK) break;
            for (int r = 0; r < nx; r++)
                jac[r + c * nx] = (gp[r] - g[r]) / dh;
            x[c] = save;
        }
        if (st != BOB_OK) break;
        int newton = 1;
        for (int r = 0; r < nx; r++)
            dx[r] = -g[r];
        /* the least-squares (minimum-norm) Newton step: a neutral coordinate (no force
         * at any value, a zero column of the Jacobian) takes no step instead of making
         * the system singular */
        double sv[8];
        int rank = 0;
        if (LAPACKE_dgelsd(LAPACK_COL_MAJOR, nx, nx, 1, jac, nx, dx, nx, sv, 1e-10, &rank) != 0 ||
            rank == 0)
            newton = 0;
        for (int r = 0; newton && r < nx; r++)
            if (!isfinite(dx[r])) newton = 0;
        double step = 0;
        for (int r = 0; r < nx; r++)
            step = fmax(step, fabs(dx[r]));
        if (newton && step < 1e-12) { /* converged */
            for (int r = 0; r < nx; r++)
                x[r] += dx[r];
            st = static_residual(s, x, g);
            /* a least-squares step also stops where a sag length cannot be reached (at
             * the longest or shortest the linkage allows): that is no equilibrium */
            for (int r = f; st == BOB_OK && r < nx; r++)
                if (!(fabs(g[r]) <= 1e-9)) st = BOB_ERR_EQUILIBRIUM;
            if (st == BOB_OK) {
                free(q_ok);
                return BOB_OK;
            }
            break;
        }
        if (newton && ns == 0) {
            double downhill = 0;
            for (int r = 0; r < f; r++)
                downhill += g[r] * dx[r];
            if (!(downhill > 0)) newton = 0;
        }
        if (!newton) { /* along the static force (the sag lengths held) */
            step = 0;
            for (int r = 0; r < nx; r++) {
                dx[r] = r < f ? g[r] : 0.0;
                step = fmax(step, fabs(dx[r]));
            }
        }
        if (!(step > 0)) { /* no force at all (and a singular Jacobian): at equilibrium */
            if (ns == 0) {
                free(q_ok);
                return BOB_OK;
            }
            break;
        }
        double scale =
            newton ? (step > STATICS_CAP ? STATICS_CAP / step : 1.0) : STATICS_CAP / step;
        memcpy(q_ok, s->q, sizeof *q_ok * (size_t)s->n);
        for (int h = 0; h <= STATICS_HALVINGS; h++, scale *= 0.5) {
            for (int r = 0; r < nx; r++)
                xt[r] = x[r] + scale * dx[r];
            st = static_residual(s, xt, g);
            if (st == BOB_OK || st == BOB_ERR_INTERNAL) break;
            memcpy(s->q, q_ok, sizeof *q_ok * (size_t)s->n); /* retry from assembled */
        }
        if (st != BOB_OK) break;
        memcpy(x, xt, sizeof *x * (size_t)nx);
    }
    free(q_ok);
    if (st != BOB_ERR_INTERNAL) st = BOB_ERR_EQUILIBRIUM;
    /* the words of the model: a suspension only where there are wheels and a shock */
    if (m->nwheels > 0 && m->shock >= 0)
        bob_error_set(err, m, NULL,
                      "no static equilibrium found (the suspension bottoms out, tops out or the "
                      "linkage locks before the springs balance the weight)");
    else
        bob_error_set(err, m, NULL,
                      "no static equilibrium found (the linkage locks or reaches a singular "
                      "position before the %s balance; 'start: assembled' starts it as drawn "
                      "instead)",
                      m->nsprings ? "springs and gravity" : "loads");
    return st;
}

/* The statics, first without the springs' end-stop bumpers and then with them from that
 * solution: a bumper's stiff, kinked force would stall Newton's method on the way from the
 * drawing (which may lie beyond a stroke) to an equilibrium inside it. The second solve
 * ends at once when the first equilibrium is inside every stroke. */
static bob_status statics_with_bumpers(nat *s, bob_error *err)
{
    bob_model *m = (bob_model *)s->m;
    int any = 0;
    for (int k = 0; k < m->nsprings; k++)
        any |= m->springs[k].bumper_rate > 0;
    if (!any) return statics(s, err);
    double *saved = malloc(sizeof *saved * (size_t)m->nsprings);
    if (!saved) return BOB_ERR_INTERNAL;
    for (int k = 0; k < m->nsprings; k++) {
        saved[k] = m->springs[k].bumper_rate;
        m->springs[k].bumper_rate = 0;
    }
    bob_status st = statics(s, err);
    for (int k = 0; k < m->nsprings; k++)
        m->springs[k].bumper_rate = saved[k];
    free(saved);
    if (st != BOB_OK) return st;
    return statics(s, err);
}

void nat_fill_initial(const nat *s, bob_initial *out)
{
    const bob_model *m = s->m;
    out->npoints = m->npoints;
    out->nq = s->n;
    out->pos = malloc(sizeof *out->pos * 2 * (size_t)m->npoints);
    out->vel = malloc(sizeof *out->vel * 2 * (size_t)m->npoints);
    out->q = malloc(sizeof *out->q * (size_t)s->n);
    out->qd = malloc(sizeof *out->qd * (size_t)s->n);
    if (!out->pos || !out->vel || !out->q || !out->qd) return;
    memcpy(out->q, s->q, sizeof *out->q * (size_t)s->n);
    memcpy(out->qd, s->qd, sizeof *out->qd * (size_t)s->n);
    nat_split_state(m, s->q, s->qd, out->pos, out->vel);
}

void bob_initial_free(bob_initial *init)
{
    if (!init) return;
    free(init->pos);
    free(init->vel);
    free(init->q);
    free(init->qd);
    memset(init, 0, sizeof *init);
}

bob_status bob_initial_copy(const bob_initial *from, bob_initial *to)
{
    if (!from || !to) return BOB_ERR_INPUT;
    memset(to, 0, sizeof *to);
    int np = from->npoints;
    size_t n = (size_t)from->nq;
    to->npoints = np;
    to->nq = from->nq;
    to->static_equilibrium = from->static_equilibrium;
    to->velocity_removed = from->velocity_removed;
    to->pos = malloc(sizeof *to->pos * 2 * (size_t)np + 1);
    to->vel = malloc(sizeof *to->vel * 2 * (size_t)np + 1);
    to->q = malloc(sizeof *to->q * n + 1);
    to->qd = malloc(sizeof *to->qd * n + 1);
    if (!to->pos || !to->vel || !to->q || !to->qd) {
        bob_initial_free(to);
        return BOB_ERR_INTERNAL;
    }
    memcpy(to->pos, from->pos, sizeof *to->pos * 2 * (size_t)np);
    memcpy(to->vel, from->vel, sizeof *to->vel * 2 * (size_t)np);
    memcpy(to->q, from->q, sizeof *to->q * n);
    memcpy(to->qd, from->qd, sizeof *to->qd * n);
    return BOB_OK;
}

static bob_status finish_initial(nat *s, bob_initial *out, int static_eq)
{
    memset(out, 0, sizeof *out);
    for (int c = 0; c < s->f; c++)
        s->qd[s->ind[c]] = 0;
    bob_status st = nat_solve_position(s);
    if (st == BOB_OK) nat_solve_velocity(s);
    if (st != BOB_OK) return st;
    nat_fill_initial(s, out);
    out->static_equilibrium = static_eq;
    if (!out->pos || !out->vel || !out->q || !out->qd) {
        bob_initial_free(out);
        return BOB_ERR_INTERNAL;
    }
    return BOB_OK;
}

bob_status bob_natural_assemble(const bob_model *m, bob_initial *out, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_natural_assemble", "m");
    if (!out) return bob_null_arg(err, "bob_natural_assemble", "out");
    nat *s;
    memset(out, 0, sizeof *out);
    bob_status st = nat_start(m, &s, err);
    if (st != BOB_OK) return st;
    st = finish_initial(s, out, 0);
    if (st != BOB_OK) bob_error_set(err, m, NULL, "the assembled linkage is singular");
    nat_free(s);
    return st;
}

bob_status bob_natural_equilibrium(bob_model *m, bob_initial *out, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_natural_equilibrium", "m");
    if (!out) return bob_null_arg(err, "bob_natural_equilibrium", "out");
    nat *s;
    memset(out, 0, sizeof *out);
    bob_status st = nat_start(m, &s, err);
    if (st != BOB_OK) return st;
    s->load_set = BOB_LOADS_STATIC;
    st = statics_with_bumpers(s, err);
    if (st == BOB_OK) {
        st = finish_initial(s, out, 1);
        if (st != BOB_OK) {
            bob_error_set(err, m, NULL,
                          "no static equilibrium found: the equilibrium position "
                          "is singular");
            if (st != BOB_ERR_INTERNAL) st = BOB_ERR_EQUILIBRIUM;
        }
    }
    nat_free(s);
    return st;
}

bob_status bob_natural_info(const bob_model *m, bob_constraint_info *info, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_natural_info", "m");
    if (!info) return bob_null_arg(err, "bob_natural_info", "info");
    nat *s;
    memset(info, 0, sizeof *info);
    bob_status st = nat_start(m, &s, err);
    if (st != BOB_OK) return st;
    int n = s->n, nr = s->nr;
    info->ncoordinates = n;
    info->nequations = nr;
    info->rank = s->nd;
    info->dof = s->f;
    /* without the driver rows */
    double *A = malloc(sizeof *A * (size_t)nr * n + sizeof *A);
    if (!A) {
        nat_free(s);
        return BOB_ERR_INTERNAL;
    }
    nat_sys_eval(s->sys, s->q, NULL, 0.0, NULL, s->jac, NULL, NULL);
    int keep = 0;
    for (int ci = 0; ci < s->sys->ncons; ci++) {
        const cons *c = &s->sys->c[ci];
        if (c->kind == C_DRIVER) continue;
        int rows = (c->kind == C_TIED || c->kind == C_FIXED) ? 2 : 1;
        for (int r = 0; r < rows; r++, keep++)
            for (int col = 0; col < n; col++)
                A[keep + (size_t)col * nr] = s->jac[c->row + r + (size_t)col * nr];
    }
    /* compact to keep rows (leading dimension keep) */
    for (int col = 0; col < n; col++)
        memmove(&A[(size_t)col * keep], &A[(size_t)col * nr], sizeof *A * (size_t)keep);
    int rank = keep > 0 ? nat_qr_rank(A, keep, n, NULL) : 0;
    info->dof_free = n - rank;
    free(A);
    nat_free(s);
    return BOB_OK;
}

bob_status bob_natural_set_velocities(const bob_model *m, bob_initial *init, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_natural_set_velocities", "m");
    if (!init) return bob_null_arg(err, "bob_natural_set_velocities", "init");
    init->velocity_removed = 0;
    if (m->nvel == 0) return BOB_OK;
    int n = bob_model_ncoordinates(m);
    if (init->nq != n) {
        bob_error_set(err, m, NULL, "initial velocities: the state does not fit the model");
        return BOB_ERR_INPUT;
    }
    nat *s = nat_new_drawn(m);
    if (!s) return BOB_ERR_INTERNAL;
    memcpy(s->q, init->q, sizeof *s->q * (size_t)n);
    s->t = 0;
    bob_status st = nat_partition(s, err);
    if (st == BOB_OK && (st = nat_solve_position(s)) != BOB_OK)
        bob_error_set(err, m, NULL, "initial velocities: the start position is singular");
    if (st != BOB_OK) {
        nat_free(s);
        return st;
    }
    /* q' = S + R z': S is the driver's part (z' = 0), R the projection */
    for (int c = 0; c < s->f; c++)
        s->qd[s->ind[c]] = 0;
    nat_solve_velocity(s);
    int f = s->f, k = m->nvel, ld = k > f ? k : f;
    double A[BOB_MAX_INIT_VEL * 8], b[BOB_MAX_INIT_VEL > 8 ? BOB_MAX_INIT_VEL : 8] = {0};
    double sv[8];
    for (int r = 0; r < k; r++) {
        b[r] = m->vel_value[r] - s->qd[m->vel_q[r]];
        for (int c = 0; c < f; c++)
            A[r + (size_t)c * k] = s->R[m->vel_q[r] + (size_t)c * n];
    }
    int rank = 0;
    if (f > 0 && LAPACKE_dgelsd(LAPACK_COL_MAJOR, k, f, 1, A, k, b, ld, sv, 1e-10, &rank) != 0) {
        nat_free(s);
        bob_error_set(err, m, NULL, "initial velocities: LAPACK failed in the projection");
        return BOB_ERR_INTERNAL;
    }
    for (int r = 0; r < n; r++)
        for (int c = 0; c < f; c++)
            s->qd[r] += s->R[r + (size_t)c * n] * b[c];
    double removed = 0;
    for (int r = 0; r < k; r++)
        removed = fmax(removed, fabs(m->vel_value[r] - s->qd[m->vel_q[r]]));
    memcpy(init->qd, s->qd, sizeof *init->qd * (size_t)n);
    memcpy(init->vel, s->qd, sizeof *init->vel * 2 * (size_t)m->npoints);
    init->velocity_removed = removed;
    nat_free(s);
    return BOB_OK;
}
