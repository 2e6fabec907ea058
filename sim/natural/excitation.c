/* bobsim natural coordinates: the excitation's bookkeeping (the definition is in
 * include/bobsim/excitation.h and docs/method.md).
 *
 * Method. At a state the reduced dynamics is evaluated (position, velocity and
 * acceleration problems: q, q', q'' = R z'' + a0, R, the loads), the multipliers come
 * from Phi_d^T lambda = (Q - M q'')_d (so that Phi_q^T lambda = Q - M q'' in every
 * coordinate), and the virtual displacement dq solves one square system: the constraint
 * rows the solver uses, a gear relation's row replaced by "the angle of its driven vector
 * does not change", and dz = e_k. Each share is then a dot product with dq: a load's
 * generalized forces (the same mapping the solver uses), a body's mass block times a0, a
 * gear's multiplier times its Jacobian row. The shares sum to dq^T M R z'' to round-off
 * because the equations of motion hold in every coordinate.
 */
#include "nullarg.h"
#include "natural/internal.h"

#include "excitation.h"
#include "mechanics.h"
#include "nullarg.h"
#include "spring.h"

#include <klu.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 1 when angle relation l is a gear (an input coordinate with a non-zero ratio). */
static int is_gear(const bob_model *m, int l)
{
    return m->links[l].coord >= 0 && m->links[l].ratio != 0;
}

static bob_share *add_share(bob_excitation *out, bob_share_kind kind, int element, const char *name)
{
    if (out->nshares == BOB_EXCITATION_MAX_SHARES) return NULL;
    bob_share *sh = &out->share[out->nshares++];
    sh->kind = kind;
    sh->element = element;
    snprintf(sh->name, sizeof sh->name, "%s", name);
    sh->value = 0;
    return sh;
}

/* Finds or makes the share of (kind, element). */
static bob_share *share_of(bob_excitation *out, const bob_model *m, bob_share_kind kind,
                           int element)
{
    for (int i = 0; i < out->nshares; i++)
        if (out->share[i].kind == kind && out->share[i].element == element) return &out->share[i];
    char name[2 * BOB_NAME_MAX];
    switch (kind) {
    case BOB_SHARE_GRAVITY:
        snprintf(name, sizeof name, "gravity");
        break;
    case BOB_SHARE_SPRING:
        snprintf(name, sizeof name, "spring %s", m->springs[element].name);
        break;
    case BOB_SHARE_DAMPER:
        snprintf(name, sizeof name, "damper %s", m->springs[element].name);
        break;
    case BOB_SHARE_BUMPER:
        snprintf(name, sizeof name, "bumpers %s", m->springs[element].name);
        break;
    case BOB_SHARE_TORQUE:
        snprintf(name, sizeof name, "torque %s", m->torques[element].name);
        break;
    case BOB_SHARE_CHAIN:
        snprintf(name, sizeof name, m->nchains > 1 ? "chain %d" : "chain", element);
        break;
    case BOB_SHARE_GEAR:
        snprintf(name, sizeof name, "reaction of %s", m->links[element].name);
        break;
    case BOB_SHARE_INERTIA:
        snprintf(name, sizeof name, "inertia %s", m->bodies[element].name);
        break;
    }
    return add_share(out, kind, element, name);
}

/* The virtual displacement dq (n) for independent coordinate k: the rows used but the
 * gears', a held angle per gear, dz = e_k. Returns 0 when singular. */
static int displacement(nat *s, int k, double *dq, int *gears_cut)
{
    const bob_model *m = s->m;
    int n = s->n, nr = s->nr, row = 0;
    double *A = calloc((size_t)n * n, sizeof *A);
    int *piv = calloc((size_t)n, sizeof *piv);
    if (!A || !piv) {
        free(A);
        free(piv);
        return 0;
    }
    *gears_cut = 0;
    for (int u = 0; u < s->nd; u++) {
        int r = s->rows[u], gear = -1;
        for (int l = 0; l < m->nlinks && gear < 0; l++)
            if (is_gear(m, l) && s->sys->c[s->sys->link_cons[l]].row == r) gear = l;
        if (gear < 0) {
            for (int c = 0; c < n; c++)
                A[row + (size_t)c * n] = s->jac[r + (size_t)c * nr];
        } else {
            /* the driven vector va -> vb keeps its angle: cross(v, dv) = 0 */
            const cons *c = &s->sys->c[s->sys->link_cons[gear]];
            double vx = s->q[2 * c->vb] - s->q[2 * c->va],
                   vy = s->q[2 * c->vb + 1] - s->q[2 * c->va + 1];
            A[row + (size_t)(2 * c->vb) * n] += -vy;
            A[row + (size_t)(2 * c->vb + 1) * n] += vx;
            A[row + (size_t)(2 * c->va) * n] += vy;
            A[row + (size_t)(2 * c->va + 1) * n] += -vx;
            (*gears_cut)++;
        }
        dq[row++] = 0;
    }
    for (int c = 0; c < s->f; c++) {
        A[row + (size_t)s->ind[c] * n] = 1.0;
        dq[row++] = c == k ? 1.0 : 0.0;
    }
    int ok = row == n && LAPACKE_dgesv_work(LAPACK_COL_MAJOR, n, 1, A, n, piv, dq, n) == 0;
    for (int r = 0; ok && r < n; r++)
        ok = isfinite(dq[r]);
    free(A);
    free(piv);
    return ok;
}

bob_status bob_excitation_eval(bob_reduced *r, int k, const double *pos, const double *vel,
                               double t, bob_excitation *out, double *disp, bob_error *err)
{
    if (!r) return bob_null_arg(err, "bob_excitation_eval", "r");
    if (!pos) return bob_null_arg(err, "bob_excitation_eval", "pos");
    if (!vel) return bob_null_arg(err, "bob_excitation_eval", "vel");
    if (!out) return bob_null_arg(err, "bob_excitation_eval", "out");
    bob_error scratch = {{0}};
    if (!err) err = &scratch;
    nat *s = r->s;
    const bob_model *m = s->m;
    int n = s->n, f = s->f;
    memset(out, 0, sizeof *out);
    if (k < 0 || k >= f || s->load_set != BOB_LOADS_ALL) {
        bob_error_set(err, m, NULL, "excitation: no independent coordinate %d, or not all loads",
                      k);
        return BOB_ERR_INPUT;
    }
    double z[8], zd[8], zdd[8];
    bob_reduced_project(r, pos, vel, z, zd);
    s->t = t;
    bob_status st = nat_evaluate_at(s, z, zd, zdd);
    if (st != BOB_OK) {
        bob_error_set(err, m, NULL, "excitation: the state does not assemble at t = %g s", t);
        return st;
    }
    /* nat_evaluate leaves R, a0, Q, q'' of this state; s->MR is its scratch */
    double *dq = calloc((size_t)n, sizeof *dq), *lam = calloc((size_t)s->nd + 1, sizeof *lam);
    double *Mq = calloc((size_t)n, sizeof *Mq), *Ma0 = calloc((size_t)n, sizeof *Ma0);
    if (!dq || !lam || !Mq || !Ma0) {
        st = BOB_ERR_INTERNAL;
        goto done;
    }
    /* multipliers: Phi_d^T lambda = (Q - M q'')_d */
    nat_mass_times(s, s->qdd, Mq);
    for (int u = 0; u < s->nd; u++)
        lam[u] = s->Q[s->dep[u]] - Mq[s->dep[u]];
    nat_solve_dependent_transposed(s, lam);
    if (!displacement(s, k, dq, &out->gears_cut)) {
        bob_error_set(err, m, NULL,
                      "excitation: the virtual displacement with the gears cut is "
                      "not unique at t = %g s",
                      t);
        st = BOB_ERR_INTERNAL;
        goto done;
    }
    /* total dq^T M (q'' - a0) and the solver's R_k^T (Q - M a0) */
    nat_mass_times(s, s->a0, Ma0);
    double total = 0, reduced = 0;
    for (int i = 0; i < n; i++) {
        total += dq[i] * (Mq[i] - Ma0[i]);
        reduced += s->R[i + (size_t)k * n] * (s->Q[i] - Ma0[i]);
    }
    out->total = total;
    out->reduced = reduced;
    /* every share, in a fixed order (the same at every state) */
    share_of(out, m, BOB_SHARE_GRAVITY, -1);
    for (int e = 0; e < m->nsprings; e++) {
        share_of(out, m, BOB_SHARE_SPRING, e);
        share_of(out, m, BOB_SHARE_DAMPER, e);
        if (m->springs[e].bumper_rate > 0) share_of(out, m, BOB_SHARE_BUMPER, e);
    }
    for (int e = 0; e < m->ntorques; e++)
        share_of(out, m, BOB_SHARE_TORQUE, e);
    for (int e = 0; e < m->nchains; e++)
        share_of(out, m, BOB_SHARE_CHAIN, e);
    for (int l = 0; l < m->nlinks; l++)
        if (is_gear(m, l)) share_of(out, m, BOB_SHARE_GEAR, l);
    for (int b = 0; b < m->nbodies; b++)
        share_of(out, m, BOB_SHARE_INERTIA, b);
    /* the force elements, load by load */
    int nl = bob_loads_eval(m, s->pos, s->vel, s->t, BOB_LOADS_ALL, s->loads);
    for (int i = 0; i < nl; i++) {
        const bob_load *l = &s->loads[i];
        int idx[4];
        double val[4], w = 0;
        int nv = nat_load_forces(m, s->q, l, idx, val);
        for (int e = 0; e < nv; e++)
            w += val[e] * dq[idx[e]];
        bob_share *sh = NULL;
        switch (l->kind) {
        case BOB_LOAD_GRAVITY:
            sh = share_of(out, m, BOB_SHARE_GRAVITY, -1);
            break;
        case BOB_LOAD_TORQUE:
            sh = share_of(out, m, BOB_SHARE_TORQUE, l->element);
            break;
        case BOB_LOAD_CHAIN:
            sh = share_of(out, m, BOB_SHARE_CHAIN, l->element);
            break;
        case BOB_LOAD_DRAG:
        case BOB_LOAD_ROLLING:
            break; /* the free-running variant's resistances: not in the excitation's account */
        case BOB_LOAD_SPRING: {
            /* elastic and damping parts of one tension, in proportion */
            double len, rate;
            bob_spring_state(m, l->element, s->pos, s->vel, &len, &rate);
            bob_spring_tension tn = bob_spring_tension_at(&m->springs[l->element], len, rate);
            double tension = tn.elastic + tn.bumper + tn.damping;
            bob_share *se = share_of(out, m, BOB_SHARE_SPRING, l->element);
            bob_share *sd = share_of(out, m, BOB_SHARE_DAMPER, l->element);
            bob_share *sb = m->springs[l->element].bumper_rate > 0
                                ? share_of(out, m, BOB_SHARE_BUMPER, l->element)
                                : se;
            if (se && sb && sd && tension != 0) {
                se->value += tn.elastic / tension * w;
                sb->value += tn.bumper / tension * w;
                sd->value += tn.damping / tension * w;
            } else if (se) {
                se->value += w;
            }
            continue;
        }
        }
        if (sh) sh->value += w;
    }
    /* the gears' reactions: -lambda_g Phi_g,q dq */
    for (int l = 0; l < m->nlinks; l++) {
        if (!is_gear(m, l)) continue;
        int row = s->sys->c[s->sys->link_cons[l]].row, u = s->row_k[row];
        if (u < 0) continue;
        double w = 0;
        for (int i = 0; i < n; i++)
            w += s->jac[row + (size_t)i * s->nr] * dq[i];
        bob_share *sh = share_of(out, m, BOB_SHARE_GEAR, l);
        if (sh) sh->value += -lam[u] * w;
    }
    /* the bodies' inertia loads -M_b a0 */
    for (int b = 0; b < m->nbodies; b++) {
        double blk[4][4], w = 0;
        int idx[4];
        nat_body_mass(m, b, blk, idx);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                w += dq[idx[i]] * blk[i][j] * s->a0[idx[j]];
        bob_share *sh = share_of(out, m, BOB_SHARE_INERTIA, b);
        if (sh) sh->value = -w;
    }
    if (disp) memcpy(disp, dq, sizeof *dq * (size_t)n);
done:
    free(dq);
    free(lam);
    free(Mq);
    free(Ma0);
    return st;
}

bob_harmonic bob_harmonic_of(const double *x, const double *psi, int count, int harmonic)
{
    bob_harmonic h = {0};
    if (!x || !psi || count <= 0) return h;
    double sum = 0, re = 0, im = 0;
    for (int i = 0; i < count; i++)
        sum += x[i];
    h.mean = sum / count;
    for (int i = 0; i < count; i++) {
        re += (x[i] - h.mean) * cos(harmonic * psi[i]);
        im += (x[i] - h.mean) * sin(harmonic * psi[i]);
    }
    /* x - mean ~ A cos(k psi - phi) = A cos phi cos k psi + A sin phi sin k psi */
    h.amplitude = 2 * hypot(re, im) / count;
    double phi = atan2(im, re), lead = M_PI - phi;
    while (lead > M_PI)
        lead -= 2 * M_PI;
    while (lead <= -M_PI)
        lead += 2 * M_PI;
    h.phase_deg = phi * 180 / M_PI;
    h.lead_deg = lead * 180 / M_PI;
    return h;
}
