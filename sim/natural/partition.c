/* bobsim natural coordinates: the solver state, the rank decision and the partition into
 * dependent and independent coordinates, and the sparse LU of the dependent block. */
#include "natural/internal.h"

#include "mechanics.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bob_solver_path solver_path = BOB_PATH_FAST;

void bob_natural_set_path(bob_solver_path path)
{
    solver_path = path == BOB_PATH_REFERENCE ? BOB_PATH_REFERENCE : BOB_PATH_FAST;
}

bob_solver_path bob_natural_path(void)
{
    return solver_path;
}

/* ---- rank, partition ---------------------------------------------------------------- */

/* Rank of the nr x nc column-major matrix A by QR with column pivoting; if perm is given,
 * it receives the pivot order (0-based). A is overwritten. */
int nat_qr_rank(double *A, int nr, int nc, int *perm)
{
    int *jpvt = calloc((size_t)nc, sizeof *jpvt);
    double *tau = malloc(sizeof *tau * (size_t)(nr < nc ? nr : nc) + sizeof *tau);
    int rank = -1;
    if (jpvt && tau && LAPACKE_dgeqp3(LAPACK_COL_MAJOR, nr, nc, A, nr, jpvt, tau) == 0) {
        int kmax = nr < nc ? nr : nc;
        double r0 = kmax > 0 ? fabs(A[0]) : 0;
        rank = 0;
        for (int k = 0; k < kmax; k++)
            if (fabs(A[k + (size_t)k * nr]) > 1e-9 * r0) rank++;
        if (perm)
            for (int k = 0; k < nc; k++)
                perm[k] = jpvt[k] - 1;
    }
    free(jpvt);
    free(tau);
    return rank;
}

void nat_free(nat *s)
{
    if (!s) return;
    nat_sys_free(s->sys);
    free(s->rows);
    free(s->dep);
    free(s->ind);
    free(s->q);
    free(s->qd);
    free(s->qdd);
    free(s->phi);
    free(s->jac);
    free(s->phit);
    free(s->gamma);
    if (s->num) klu_free_numeric(&s->num, &s->klu);
    if (s->sym) klu_free_symbolic(&s->sym, &s->klu);
    nat_flu_free(&s->flu);
    free(s->Ap);
    free(s->Ai);
    free(s->Ax);
    free(s->map);
    free(s->R);
    free(s->a0);
    free(s->Q);
    free(s->MR);
    free(s->rhs);
    free(s->loads);
    free(s->z0);
    free(s->zd0);
    free(s->zdd0);
    free(s->tangent);
    free(s->tlu);
    free(s->tpiv);
    free(s->pos);
    free(s->vel);
    free(s->save);
    free(s->qdd_prev);
    free(s->wheel_load);
    free(s->wheel_k);
    free(s->link_torque);
    free(s->chain_tension);
    free(s->row_k);
    free(s);
}

nat *nat_new_drawn(const bob_model *m)
{
    double *qa = malloc(sizeof *qa * (size_t)bob_model_ncoordinates(m) + sizeof *qa);
    if (!qa) return NULL;
    nat_approximate_q(m, qa);
    nat *s = nat_new(m, qa);
    free(qa);
    return s;
}

nat *nat_new(const bob_model *m, const double *q_approx)
{
    nat *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->m = m;
    s->fast = solver_path == BOB_PATH_FAST;
    s->sys = nat_sys_build(m, q_approx);
    if (!s->sys) {
        nat_free(s);
        return NULL;
    }
    int n = s->n = s->sys->n, nr = s->nr = s->sys->nrows;
    int big = (n > nr ? n : nr) + 1;
    s->rows = calloc((size_t)nr + 1, sizeof *s->rows);
    s->dep = calloc((size_t)n + 1, sizeof *s->dep);
    s->ind = calloc((size_t)n + 1, sizeof *s->ind);
    s->q = calloc((size_t)n, sizeof *s->q);
    s->qd = calloc((size_t)n, sizeof *s->qd);
    s->qdd = calloc((size_t)n, sizeof *s->qdd);
    s->phi = calloc((size_t)nr + 1, sizeof *s->phi);
    s->jac = calloc((size_t)nr * n + 1, sizeof *s->jac);
    s->phit = calloc((size_t)nr + 1, sizeof *s->phit);
    s->gamma = calloc((size_t)nr + 1, sizeof *s->gamma);
    klu_defaults(&s->klu);
    s->klu.scale = -1; /* entries are O(1) in m and rad: no row scaling (nor its checks) */
    s->Ap = calloc((size_t)n + 2, sizeof *s->Ap);
    s->Ai = calloc((size_t)n * n + 1, sizeof *s->Ai);
    s->Ax = calloc((size_t)n * n + 1, sizeof *s->Ax);
    s->map = calloc((size_t)n * n + 1, sizeof *s->map);
    s->R = calloc((size_t)n * n + 1, sizeof *s->R);
    s->a0 = calloc((size_t)n, sizeof *s->a0);
    s->Q = calloc((size_t)n, sizeof *s->Q);
    s->MR = calloc((size_t)n * n + 1, sizeof *s->MR);
    s->rhs = calloc((size_t)big * (n + 1), sizeof *s->rhs);
    s->loads = calloc((size_t)bob_loads_max(m) + 1, sizeof *s->loads);
    s->z0 = calloc((size_t)n + 1, sizeof *s->z0);
    s->zd0 = calloc((size_t)n + 1, sizeof *s->zd0);
    s->zdd0 = calloc((size_t)n + 1, sizeof *s->zdd0);
    s->tangent = calloc((size_t)n * n + 1, sizeof *s->tangent);
    s->tlu = calloc((size_t)n * n + 1, sizeof *s->tlu);
    s->tpiv = calloc((size_t)n + 1, sizeof *s->tpiv);
    s->pos = calloc((size_t)2 * m->npoints, sizeof *s->pos);
    s->vel = calloc((size_t)2 * m->npoints, sizeof *s->vel);
    s->save = calloc((size_t)3 * n + 1, sizeof *s->save);
    s->wheel_load = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_load);
    s->wheel_k = calloc((size_t)m->nwheels + 1, sizeof *s->wheel_k);
    s->link_torque = calloc((size_t)m->nlinks + 1, sizeof *s->link_torque);
    s->chain_tension = calloc((size_t)m->nchains + 1, sizeof *s->chain_tension);
    s->row_k = calloc((size_t)nr + 1, sizeof *s->row_k);
    s->qdd_prev = calloc((size_t)n + 1, sizeof *s->qdd_prev);
    if (!s->rows || !s->dep || !s->ind || !s->q || !s->qd || !s->qdd || !s->phi || !s->jac ||
        !s->phit || !s->gamma || !s->Ap || !s->Ai || !s->Ax || !s->map || !s->R || !s->a0 ||
        !s->Q || !s->MR || !s->rhs || !s->loads || !s->z0 || !s->zd0 || !s->zdd0 || !s->tangent ||
        !s->tlu || !s->tpiv || !s->pos || !s->vel || !s->save || !s->qdd_prev || !s->wheel_load ||
        !s->wheel_k || !s->link_torque || !s->row_k || !s->chain_tension) {
        nat_free(s);
        return NULL;
    }
    memcpy(s->q, q_approx, sizeof *s->q * (size_t)n);
    return s;
}

/* Chooses the constraint rows (independent ones) and the coordinate partition at s->q. */
bob_status nat_partition(nat *s, bob_error *err)
{
    const bob_model *m = s->m;
    int n = s->n, nr = s->nr;
    nat_sys_eval(s->sys, s->q, NULL, s->t, NULL, s->jac, NULL, NULL);
    /* independent rows: QR with pivoting of J^T */
    double *jt = malloc(sizeof *jt * (size_t)n * nr + sizeof *jt);
    int *perm = malloc(sizeof *perm * (size_t)(n > nr ? n : nr) + sizeof *perm);
    if (!jt || !perm) {
        free(jt);
        free(perm);
        bob_error_set(err, m, NULL, "out of memory");
        return BOB_ERR_INTERNAL;
    }
    for (int r = 0; r < nr; r++)
        for (int c = 0; c < n; c++)
            jt[c + (size_t)r * n] = s->jac[r + (size_t)c * nr];
    int rank = nat_qr_rank(jt, n, nr, perm);
    if (rank < 0) {
        free(jt);
        free(perm);
        bob_error_set(err, m, NULL, "LAPACK failed in the rank decision");
        return BOB_ERR_INTERNAL;
    }
    s->nd = rank;
    s->f = n - rank;
    for (int k = 0; k < rank; k++)
        s->rows[k] = perm[k];
    /* sort rows for a stable layout */
    for (int a = 1; a < rank; a++)
        for (int b = a; b > 0 && s->rows[b] < s->rows[b - 1]; b--) {
            int tmp = s->rows[b];
            s->rows[b] = s->rows[b - 1];
            s->rows[b - 1] = tmp;
        }
    int *is_ind = calloc((size_t)n, sizeof *is_ind);
    if (!is_ind) {
        free(jt);
        free(perm);
        return BOB_ERR_INTERNAL;
    }
    if (m->nindep > 0 && !s->auto_partition) {
        if (m->nindep != s->f) {
            bob_error_set(err, m, NULL,
                          "independent: the model has %d degree(s) of freedom with its driver, "
                          "but %d independent coordinate(s) are named",
                          s->f, m->nindep);
            free(jt);
            free(perm);
            free(is_ind);
            return BOB_ERR_INPUT;
        }
        for (int k = 0; k < s->f; k++)
            is_ind[m->indep[k]] = 1;
    } else {
        /* dependent coordinates: pivot columns of QR of the selected rows */
        double *js = jt;
        for (int c = 0; c < n; c++)
            for (int k = 0; k < rank; k++)
                js[k + (size_t)c * rank] = s->jac[s->rows[k] + (size_t)c * nr];
        nat_qr_rank(js, rank, n, perm);
        for (int c = 0; c < n; c++)
            is_ind[c] = 1;
        for (int k = 0; k < rank; k++)
            is_ind[perm[k]] = 0;
        s->auto_partition = 1;
    }
    if (s->f > 8) {
        bob_error_set(err, m, NULL,
                      "the model has %d degrees of freedom with its driver; at most 8 are "
                      "supported",
                      s->f);
        free(jt);
        free(perm);
        free(is_ind);
        return BOB_ERR_INPUT;
    }
    int nd = 0, nf = 0;
    for (int c = 0; c < n; c++) {
        if (is_ind[c])
            s->ind[nf++] = c;
        else
            s->dep[nd++] = c;
    }
    free(jt);
    free(perm);
    free(is_ind);
    s->have_tangent = 0;
    for (int w = 0; w < m->nwheels; w++) {
        s->wheel_k[w] = -1;
        for (int k = 0; k < s->nd; k++)
            if (s->rows[k] == s->sys->wheel_rows[w]) s->wheel_k[w] = k;
    }
    for (int r = 0; r < s->nr; r++)
        s->row_k[r] = -1;
    for (int k = 0; k < s->nd; k++)
        s->row_k[s->rows[k]] = k;
    {
    }
    if (!nat_analyze_dependent(s)) {
        bob_error_set(err, m, NULL, "the constraint Jacobian's dependent block is singular");
        return BOB_ERR_ASSEMBLY;
    }
    return BOB_OK;
}

/* Sparsity pattern of Phi_d for the current partition, and KLU's symbolic analysis of it.
 * The pattern is the union of the non-zeros at the current configuration and at a
 * perturbed one, so that entries that happen to vanish here are kept. */
int nat_analyze_dependent(nat *s)
{
    int nd = s->nd, nr = s->nr, n = s->n;
    if (s->num) klu_free_numeric(&s->num, &s->klu);
    if (s->sym) klu_free_symbolic(&s->sym, &s->klu);
    nat_flu_free(&s->flu);
    s->pivot_partition = -1; /* the next factorization's */
    s->nnz = 0;
    if (nd == 0) return 1;
    double *q2 = malloc(sizeof *q2 * (size_t)n), *j2 = calloc((size_t)nr * n, sizeof *j2);
    if (!q2 || !j2) {
        free(q2);
        free(j2);
        return 0;
    }
    for (int i = 0; i < n; i++)
        q2[i] = s->q[i] + 1e-3 * sin(1.0 + 7.0 * i);
    nat_sys_eval(s->sys, s->q, NULL, s->t, NULL, s->jac, NULL, NULL);
    nat_sys_eval(s->sys, q2, NULL, s->t + 0.1, NULL, j2, NULL, NULL);
    int nnz = 0;
    for (int c = 0; c < nd; c++) {
        s->Ap[c] = nnz;
        for (int k = 0; k < nd; k++) {
            size_t at = s->rows[k] + (size_t)s->dep[c] * nr;
            if (s->jac[at] != 0 || j2[at] != 0) {
                s->Ai[nnz] = k;
                s->map[nnz] = at;
                nnz++;
            }
        }
    }
    s->Ap[nd] = nnz;
    s->nnz = nnz;
    free(q2);
    free(j2);
    s->sym = klu_analyze(nd, s->Ap, s->Ai, &s->klu);
    return s->sym != NULL;
}

/* Compiles the fixed-order LU on the pivot order of KLU's numeric factorization s->num. */
static int compile_flu(nat *s)
{
    int nd = s->nd, ok = 0;
    int *P = malloc(sizeof *P * (size_t)nd * 2 + 1);
    if (P && klu_extract(s->num, s->sym, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, P,
                         P + nd, NULL, NULL, &s->klu))
        ok = nat_flu_compile(&s->flu, nd, s->Ap, s->Ai, P, P + nd);
    free(P);
    return ok;
}

/* Gathers Phi_d (selected rows, dependent columns) from s->jac and factors it: a
 * refactorization with the previous pivot order while that stays well conditioned, a
 * fresh factorization by KLU (partial pivoting) otherwise. The refactorization is the
 * compiled fixed-order LU (fixed_lu.c) on the fast path, klu_refactor on the reference
 * one; both keep the order while the smallest over the largest pivot stays above 1e-8.
 * Returns 0 when Phi_d is (near) singular. */
int nat_factor_dependent(nat *s)
{
    int nd = s->nd;
    s->stats.factorizations++;
    if (nd == 0) return 1;
    if (!s->sym && !nat_analyze_dependent(s)) return 0;
    for (int k = 0; k < s->nnz; k++)
        s->Ax[k] = s->jac[s->map[k]];
    if (s->fast) {
        if (s->flu.valid) {
            s->pivot_ratio = nat_flu_factor(&s->flu, s->Ax);
            if (s->pivot_partition < 0) s->pivot_partition = s->pivot_ratio;
            if (s->pivot_ratio > 1e-8) return 1;
        }
        if (s->num) klu_free_numeric(&s->num, &s->klu);
        s->num = klu_factor(s->Ap, s->Ai, s->Ax, s->sym, &s->klu);
        if (!s->num || !compile_flu(s)) return 0;
        /* the same factors as KLU's, up to rounding: the order is KLU's */
        s->pivot_ratio = nat_flu_factor(&s->flu, s->Ax);
        if (s->pivot_partition < 0) s->pivot_partition = s->pivot_ratio;
        return s->pivot_ratio > 1e-10;
    }
    int ok = 0;
    if (s->num && klu_refactor(s->Ap, s->Ai, s->Ax, s->sym, s->num, &s->klu) &&
        klu_rcond(s->sym, s->num, &s->klu) && s->klu.rcond > 1e-8)
        ok = 1;
    if (!ok) {
        if (s->num) klu_free_numeric(&s->num, &s->klu);
        s->num = klu_factor(s->Ap, s->Ai, s->Ax, s->sym, &s->klu);
        if (!s->num || !klu_rcond(s->sym, s->num, &s->klu)) return 0;
    }
    /* KLU's rcond: smallest over largest diagonal entry of U */
    s->pivot_ratio = s->klu.rcond;
    if (s->pivot_partition < 0) s->pivot_partition = s->pivot_ratio;
    return s->pivot_ratio > 1e-10;
}

void nat_solve_dependent(nat *s, double *b, int nrhs)
{
    if (s->nd == 0) return;
    if (s->fast)
        nat_flu_solve(&s->flu, b, nrhs);
    else
        klu_solve(s->sym, s->num, s->nd, nrhs, b, &s->klu);
}

void nat_solve_dependent_transposed(nat *s, double *b)
{
    if (s->nd == 0) return;
    if (s->fast)
        nat_flu_solve_transposed(&s->flu, b);
    else
        klu_tsolve(s->sym, s->num, s->nd, 1, b, &s->klu);
}
