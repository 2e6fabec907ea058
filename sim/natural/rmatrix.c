/* bobsim natural coordinates: the R-matrix method (dynamics in independent coordinates,
 * integrated by the trapezoidal rule) and the "natural" backend. */
#include "natural/internal.h"

#include "mechanics.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Reduced dynamics at the current s->q (independent part), s->qd (independent part),
 * s->t: solves position, velocity, acceleration; fills s->qdd. zdd gets z''. */
bob_status nat_evaluate(nat *s, double *zdd)
{
    bob_status st = nat_solve_position(s);
    if (st != BOB_OK) return st;
    nat_solve_velocity(s);
    nat_solve_a0(s);
    nat_generalized_forces(s);
    int n = s->n, f = s->f;
    /* Mbar = R^T M R, Qbar = R^T (Q - M a0) */
    double *Ma0 = s->rhs; /* n */
    nat_mass_times(s, s->a0, Ma0);
    for (int c = 0; c < f; c++)
        nat_mass_times(s, &s->R[(size_t)c * n], &s->MR[(size_t)c * n]);
    double mbar[64], qbar[8] = {0};
    for (int a = 0; a < f; a++) {
        double qa = 0;
        for (int r = 0; r < n; r++)
            qa += s->R[r + (size_t)a * n] * (s->Q[r] - Ma0[r]);
        qbar[a] = qa;
        for (int b = 0; b < f; b++) {
            double v = 0;
            for (int r = 0; r < n; r++)
                v += s->R[r + (size_t)a * n] * s->MR[r + (size_t)b * n];
            mbar[a + b * f] = v;
        }
    }
    if (f > 0) {
        int ipiv[8];
        if (LAPACKE_dgesv_work(LAPACK_COL_MAJOR, f, 1, mbar, f, ipiv, qbar, f) != 0)
            return BOB_ERR_DIVERGED;
    }
    for (int r = 0; r < n; r++) {
        double a = s->a0[r];
        for (int c = 0; c < f; c++)
            a += s->R[r + (size_t)c * n] * qbar[c];
        s->qdd[r] = a;
    }
    for (int c = 0; c < f; c++)
        zdd[c] = qbar[c];
    /* power of the rheonomic constraints: qd . (M qdd - Q) */
    double *Mqdd = s->MR; /* reuse: R is no longer needed */
    nat_mass_times(s, s->qdd, Mqdd);
    double p = 0;
    for (int r = 0; r < n; r++)
        p += s->qd[r] * (Mqdd[r] - s->Q[r]);
    s->driver_power = p;
    for (int r = 0; r < n; r++)
        if (!isfinite(s->qdd[r]) || !isfinite(s->qd[r])) return BOB_ERR_DIVERGED;
    return BOB_OK;
}

/* Sets the independent coordinates and rates and evaluates. */
bob_status nat_evaluate_at(nat *s, const double *z, const double *zd, double *zdd)
{
    for (int c = 0; c < s->f; c++) {
        s->q[s->ind[c]] = z[c];
        s->qd[s->ind[c]] = zd[c];
    }
    return nat_evaluate(s, zdd);
}

/* ---- the backend ------------------------------------------------------------------------ */

static bob_status nat_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                             bob_error *err)
{
    *ctx = NULL;
    if (!(dt > 0) || !isfinite(dt)) {
        bob_error_set(err, m, NULL, "time step must be > 0 s");
        return BOB_ERR_INPUT;
    }
    int n = bob_model_ncoordinates(m);
    nat *s = nat_new_drawn(m);
    if (!s) return BOB_ERR_INTERNAL;
    memcpy(s->q, init->q, sizeof *s->q * (size_t)n);
    memcpy(s->qd, init->qd, sizeof *s->qd * (size_t)n);
    s->h = dt;
    s->t = 0;
    bob_status st = nat_partition(s, err);
    double zdd[8];
    if (st == BOB_OK) st = nat_evaluate(s, zdd);
    if (st == BOB_OK) nat_wheel_loads(s);
    /* the rolling resistance's loads: the start's accelerations with their own (a fixed
     * point, contracting by ~crr: three passes leave ~1e-6 of the first's error) */
    for (int pass = 0; pass < 3 && st == BOB_OK && m->resistance.crr > 0; pass++) {
        st = nat_evaluate(s, zdd);
        if (st == BOB_OK) nat_wheel_loads(s);
    }
    if (st != BOB_OK) {
        if (!err->msg[0]) bob_error_set(err, m, NULL, "cannot start the natural-coordinate solver");
        nat_free(s);
        return st;
    }
    *ctx = s;
    return BOB_OK;
}

/* Tangent of the trapezoidal residual g(z1) = z1''(trapezoid) - z''(z1, z1'(z1)) by finite
 * differences around (z, zd): dg/dz = 4/h^2 I - K - 2/h C. */
static bob_status form_tangent(nat *s, const double *z, const double *zd)
{
    int f = s->f;
    double h = s->h, base[8], pert[8], zp[8], zdp[8];
    bob_status st = nat_evaluate_at(s, z, zd, base);
    if (st != BOB_OK) return st;
    for (int c = 0; c < f; c++) {
        memcpy(zp, z, sizeof *zp * (size_t)f);
        memcpy(zdp, zd, sizeof *zdp * (size_t)f);
        double dz = 1e-7 * fmax(1.0, fabs(z[c]));
        zp[c] += dz;
        if ((st = nat_evaluate_at(s, zp, zd, pert)) != BOB_OK) return st;
        for (int r = 0; r < f; r++)
            s->tangent[r + c * f] = -(pert[r] - base[r]) / dz;
        double dzd = 1e-6 * fmax(1.0, fabs(zd[c]));
        zdp[c] += dzd;
        if ((st = nat_evaluate_at(s, z, zdp, pert)) != BOB_OK) return st;
        for (int r = 0; r < f; r++)
            s->tangent[r + c * f] -= 2.0 / h * (pert[r] - base[r]) / dzd;
        s->tangent[c + c * f] += 4.0 / (h * h);
    }
    memcpy(s->tlu, s->tangent, sizeof *s->tlu * (size_t)f * f);
    if (LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, f, f, s->tlu, f, s->tpiv) != 0)
        return BOB_ERR_DIVERGED;
    s->have_tangent = 1;
    s->stats.tangent_updates++;
    return BOB_OK;
}

#define STEP_MAXIT 10

/* One trapezoidal step from the state in s; on failure s is left at the step's start. */
static bob_status try_step(nat *s, const double *q0, const double *qd0, const double *qdd0,
                           int *iterations)
{
    int n = s->n, f = s->f;
    double h = s->h, t0 = s->t;
    double z0[8], zd0[8], zdd0[8], z[8], zd[8], zdd[8], g[8];
    for (int c = 0; c < f; c++) {
        z0[c] = q0[s->ind[c]];
        zd0[c] = qd0[s->ind[c]];
        zdd0[c] = qdd0[s->ind[c]];
    }
    /* predictor on all coordinates, a good start for every Newton iteration below: the
     * trapezoidal update with the acceleration extrapolated from the last two steps */
    for (int r = 0; r < n; r++) {
        double a1 = s->have_prev ? 2 * qdd0[r] - s->qdd_prev[r] : qdd0[r];
        s->q[r] = q0[r] + h * qd0[r] + 0.25 * h * h * (qdd0[r] + a1);
    }
    if (s->fast && s->have_prev) {
        /* fast path: the dependent coordinates from their Taylor series to the third
         * derivative (the trapezoidal form above over-weights it: h^3/4 for h^3/6),
         * moved through R (of the last evaluation, at the step's start) to the predicted
         * independent coordinates; the position Newton then starts O(h^4) from its
         * solution */
        double dzp[8];
        for (int c = 0; c < f; c++) {
            int r = s->ind[c];
            double taylor = q0[r] + h * qd0[r] + 0.5 * h * h * qdd0[r] +
                            h * h / 6.0 * (qdd0[r] - s->qdd_prev[r]);
            dzp[c] = s->q[r] - taylor;
        }
        for (int k = 0; k < s->nd; k++) {
            int r = s->dep[k];
            double v = q0[r] + h * qd0[r] + 0.5 * h * h * qdd0[r] +
                       h * h / 6.0 * (qdd0[r] - s->qdd_prev[r]);
            for (int c = 0; c < f; c++)
                v += s->R[r + (size_t)c * n] * dzp[c];
            s->q[r] = v;
        }
    }
    s->t = t0 + h;
    for (int c = 0; c < f; c++)
        z[c] = s->q[s->ind[c]];
    bob_status st;
    if (f == 0) {
        st = nat_evaluate(s, zdd);
        *iterations = 1;
        return st;
    }
    if (!s->have_tangent) {
        for (int c = 0; c < f; c++)
            zd[c] = zd0[c] + h * zdd0[c];
        if ((st = form_tangent(s, z, zd)) != BOB_OK) return st;
    }
    double prev_size = INFINITY;
    for (int it = 0; it < STEP_MAXIT; it++) {
        for (int c = 0; c < f; c++) {
            zd[c] = 2.0 / h * (z[c] - z0[c]) - zd0[c];
            g[c] = 4.0 / (h * h) * (z[c] - z0[c] - h * zd0[c]) - zdd0[c];
        }
        /* fast path: the step's first evaluation (at the predictor) only steers the
         * iteration, so its position problem takes one Newton correction and its velocity
         * and acceleration problems the Jacobian of the predictor (relative error ~ the
         * predictor's, 1e-5, on a correction of ~1e-7 m); it is never accepted (unless
         * the predictor met the constraints already, and nothing was cut short), so every
         * accepted evaluation is exact */
        s->position_once = s->fast && it == 0;
        s->position_inexact = 0;
        st = nat_evaluate_at(s, z, zd, zdd);
        s->position_once = 0;
        if (st != BOB_OK) return st;
        /* the rolling resistance's normal loads follow the iteration: each evaluation takes
         * those of the one before, so that the accepted one has its own to the Newton
         * tolerance (the loads depend on the accelerations being solved for) */
        if (s->m->resistance.crr > 0) nat_wheel_loads(s);
        double dz[8], size = 0, scale = 0;
        for (int c = 0; c < f; c++)
            dz[c] = -(g[c] - zdd[c]);
        LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'N', f, 1, s->tlu, f, s->tpiv, dz, f);
        for (int c = 0; c < f; c++) {
            size = fmax(size, fabs(dz[c]));
            scale = fmax(scale, fabs(z[c]));
        }
        *iterations = it + 1;
        double tol = 1e-12 + 1e-10 * scale;
        /* fast path: the error left after this correction, estimated from the observed
         * contraction rho = |dz_k| / |dz_k-1| of the (simplified) Newton iteration as
         * rho / (1 - rho) |dz_k|, held 10 times below the tolerance the reference path
         * puts on the correction itself; typically rho ~ 3e-4 to 4e-3, so the second evaluation
         * of a step suffices where the reference needs a third */
        double rho = size / prev_size;
        int converged = (size <= tol && !s->position_inexact) ||
                        (s->fast && it > 0 && rho < 0.5 && rho / (1 - rho) * size <= 0.1 * tol);
        prev_size = size;
        if (converged) {
            /* apply the last, tiny correction to the independent state exactly and to the
             * dependent one to first order through R, so that z, z', z'' satisfy the
             * trapezoidal recursion and no Newton error accumulates from step to step */
            double dzdd[8];
            for (int c = 0; c < f; c++)
                dzdd[c] = 4.0 / (h * h) * (z[c] + dz[c] - z0[c] - h * zd0[c]) - zdd0[c] - zdd[c];
            for (int r = 0; r < n; r++) {
                double rdz = 0, rdzdd = 0;
                for (int c = 0; c < f; c++) {
                    rdz += s->R[r + (size_t)c * n] * dz[c];
                    rdzdd += s->R[r + (size_t)c * n] * dzdd[c];
                }
                s->q[r] += rdz;
                s->qd[r] += 2.0 / h * rdz;
                s->qdd[r] += rdzdd;
            }
            return BOB_OK;
        }
        for (int c = 0; c < f; c++)
            z[c] += dz[c];
        /* fast path: the dependent coordinates follow to first order (q += R dz, R of the
         * evaluation just made), so the position Newton starts O(dz^2) from its solution
         * instead of O(dz) */
        if (s->fast)
            for (int k = 0; k < s->nd; k++) {
                int r = s->dep[k];
                double rdz = 0;
                for (int c = 0; c < f; c++)
                    rdz += s->R[r + (size_t)c * n] * dz[c];
                s->q[r] += rdz;
            }
    }
    return BOB_ERR_DIVERGED;
}

/* Reactions of the constraints from their multipliers: Phi_d^T lambda = (Q - M q'')_d (the
 * dependent rows of the equations of motion, KLU's transposed solve on the current
 * factorization), so that the constraints add -Phi_q^T lambda to the forces. The road's
 * normal force on a wheel is N = -lambda of y_hub - R = 0. An angle relation
 * cross(w, v) = 0 turns v's body by delta at d Phi = (w . v) delta, so the reaction torque
 * on that body is -lambda (w . v) (counter-clockwise), and the opposite one acts on the
 * body the angle is measured from. */
void nat_wheel_loads(nat *s)
{
    int nd = s->nd;
    double *b = s->rhs, *mq = s->MR;
    nat_mass_times(s, s->qdd, mq);
    for (int k = 0; k < nd; k++)
        b[k] = s->Q[s->dep[k]] - mq[s->dep[k]];
    nat_solve_dependent_transposed(s, b);
    for (int w = 0; w < s->m->nwheels; w++)
        s->wheel_load[w] = s->wheel_k[w] >= 0 ? -b[s->wheel_k[w]] : NAN;
    /* a chain constraint's multiplier is its tension (chain.c) */
    for (int k = 0; k < s->m->nchains; k++) {
        int row = s->sys->chain_rows[k], at = row >= 0 ? s->row_k[row] : -1;
        s->chain_tension[k] = at >= 0 ? b[at] : NAN;
    }
    for (int l = 0; l < s->m->nlinks; l++) {
        const cons *c = &s->sys->c[s->sys->link_cons[l]];
        int k = s->row_k[c->row];
        if (k < 0) {
            s->link_torque[l] = NAN;
            continue;
        }
        /* w = Rot(beta) E u (or E), v = r_vb - r_va */
        double beta = c->beta0 + c->omega * s->t + (c->qk >= 0 ? c->cq * s->q[c->qk] : 0.0);
        double e[2] = {c->e[0], c->e[1]}, w[2];
        if (c->i >= 0) {
            double u[2] = {s->q[2 * c->j] - s->q[2 * c->i],
                           s->q[2 * c->j + 1] - s->q[2 * c->i + 1]};
            nat_cmul(c->e, u, e);
        }
        double rot[2] = {cos(beta), sin(beta)};
        nat_cmul(rot, e, w);
        double v[2] = {s->q[2 * c->vb] - s->q[2 * c->va],
                       s->q[2 * c->vb + 1] - s->q[2 * c->va + 1]};
        s->link_torque[l] = -b[k] * (w[0] * v[0] + w[1] * v[1]);
    }
}

static bob_status nat_step(void *ctx, bob_error *err)
{
    nat *s = ctx;
    int n = s->n;
    double *q0 = s->save, *qd0 = s->save + n, *qdd0 = s->save + 2 * n, t0 = s->t;
    memcpy(q0, s->q, sizeof *q0 * (size_t)n);
    memcpy(qd0, s->qd, sizeof *qd0 * (size_t)n);
    memcpy(qdd0, s->qdd, sizeof *qdd0 * (size_t)n);
    int iterations = 0;
    bob_status st = BOB_ERR_DIVERGED;
    /* attempts: as is; with a fresh tangent; with a fresh partition (automatic choice) */
    for (int attempt = 0; attempt < 3; attempt++) {
        if (attempt > 0) {
            memcpy(s->q, q0, sizeof *q0 * (size_t)n);
            memcpy(s->qd, qd0, sizeof *qd0 * (size_t)n);
            s->t = t0;
            s->have_tangent = 0;
            if (attempt == 2) {
                if (!s->auto_partition) break;
                if (nat_partition(s, err) != BOB_OK) break;
                s->stats.repartitions++;
            }
        }
        st = try_step(s, q0, qd0, qdd0, &iterations);
        s->stats.newton_iterations += iterations;
        if (st == BOB_OK) break;
    }
    if (st == BOB_OK) {
        s->stats.steps++;
        if (iterations > 4) s->have_tangent = 0;
        /* change the independent coordinates before they become a poor choice */
        if (s->auto_partition && s->pivot_ratio < 1e-3) {
            if (nat_partition(s, err) == BOB_OK) {
                s->stats.repartitions++;
                double zdd[8];
                st = nat_evaluate(s, zdd);
            }
        }
    }
    if (st == BOB_OK) nat_wheel_loads(s);
    if (st != BOB_OK)
        bob_error_set(err, s->m, NULL, "natural-coordinate solver failed at t = %.6f s (%s)",
                      t0 + s->h,
                      st == BOB_ERR_ASSEMBLY ? "the linkage reached a singular or impossible "
                                               "position"
                                             : "the step did not converge or left finite values");
    if (st == BOB_ERR_ASSEMBLY) st = BOB_ERR_DIVERGED; /* after the start: a failed run */
    if (st == BOB_OK) {
        memcpy(s->qdd_prev, qdd0, sizeof *qdd0 * (size_t)n);
        s->have_prev = 1;
    }
    return st;
}

static void nat_state(const void *ctx, bob_backend_state *out)
{
    nat *s = (nat *)ctx;
    nat_split_state(s->m, s->q, s->qd, s->pos, s->vel);
    out->t = s->t;
    out->pos = s->pos;
    out->vel = s->vel;
    out->violation = s->violation;
    out->driver_power = s->driver_power;
    out->wheel_load = s->m->nwheels ? s->wheel_load : NULL;
    out->link_torque = s->m->nlinks ? s->link_torque : NULL;
    out->chain_tension = s->m->nchains ? s->chain_tension : NULL;
    out->chain_slack = 0;
}

static void nat_stats(const void *ctx, bob_solver_stats *out)
{
    *out = ((const nat *)ctx)->stats;
    out->method = 1;
}

static void nat_destroy(void *ctx)
{
    nat_free(ctx);
}

const bob_backend_ops bob_backend_rmatrix = {
    .name = "rmatrix",
    .create = nat_create,
    .step = nat_step,
    .state = nat_state,
    .stats = nat_stats,
    .destroy = nat_destroy,
};
