/* bobsim natural coordinates: the "natural" backend, which runs the model on the
 * integrator it asks for (bob_model.integrator) or, by default, chooses one: the
 * augmented Lagrangian (ali3p.c) when the constraints are redundant at the start (the
 * Jacobian's rank is below its number of rows), the R-matrix method (rmatrix.c)
 * otherwise; ALI3-P4 (ali3p.c: ALI3-P composed to fourth order) when the model names it.
 * Each is also a backend of its own ("rmatrix", "ali3p", "ali3p4"). */
#include "natural/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct chooser {
    const bob_model *m;
    const bob_backend_ops *ops;
    void *ctx;
    int automatic;           /* the R-matrix method by the automatic choice: it may switch */
    double switched_at;      /* s, -1: not switched */
    bob_solver_stats before; /* the R-matrix method's counts up to the switch */
    double pivot_check;      /* check the Jacobian's rank when the LU's pivot ratio falls below */
    double rank0;            /* the Jacobian's rank ratio at the start */
    double r_limit;          /* leave when the R-matrix monitor's |R| exceeds it */
} chooser;

/* The automatic integrator leaves the R-matrix method for ALI3-P when the Jacobian's rank
 * ratio (nat_rank_ratio) has fallen SINGULAR_NEAR times below its value at the start: a
 * singular position is near, where the partition fails (A02's flat positions: the
 * ratio falls linearly to 0 there, the partition's LU pivots with it, 1e-2 of the start
 * about 10 steps of 1e-4 s before). It is checked only when the LU's pivot ratio has
 * fallen as far (cheap, every step), so a model far from a singular position never pays
 * for the QR. */
#define SINGULAR_NEAR 0.02
/* It leaves it too when the largest entry of R between point coordinates (rmatrix.c's
 * monitor) grows R_LIMIT times past its start and past R_LIMIT: independent coordinates
 * that the file names, or the best the solver can choose, approach a turning point (A02
 * with B0.x named, at a flat position), where the R-matrix step's error grows without
 * bound before any one step's energy change shows it. */
#define R_LIMIT 4.0

/* 1 when the constraint Jacobian at q has dependent rows; *dof gets the degrees of
 * freedom (coordinates less the Jacobian's rank). */
static int redundant(const bob_model *m, const double *q, int *dof)
{
    int n = bob_model_ncoordinates(m);
    *dof = 0;
    nat *s = nat_new_drawn(m);
    if (!s) return 0;
    memcpy(s->q, q, sizeof *s->q * (size_t)n);
    nat_sys_eval(s->sys, s->q, NULL, 0.0, NULL, s->jac, NULL, NULL);
    double *A = malloc(sizeof *A * (size_t)s->nr * n + sizeof *A);
    int r = 0;
    if (A) {
        memcpy(A, s->jac, sizeof *A * (size_t)s->nr * n);
        int rank = nat_qr_rank(A, s->nr, n, NULL);
        r = rank >= 0 && rank < s->nr;
        if (rank >= 0) *dof = n - rank;
    }
    free(A);
    nat_free(s);
    return r;
}

static bob_status ch_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                            bob_error *err)
{
    *ctx = NULL;
    chooser *c = calloc(1, sizeof *c);
    if (!c) return BOB_ERR_INTERNAL;
    int method = m->integrator;
    int dof = 0;
    /* automatic: ALI3-P for redundant constraints and for more degrees of freedom than
     * the R-matrix method holds */
    if (method == 0) method = redundant(m, init->q, &dof) || dof > NAT_MAX_REDUCED ? 2 : 1;
    c->m = m;
    c->automatic = m->integrator == 0 && method == 1;
    c->switched_at = -1;
    c->ops = method == 3   ? &bob_backend_ali3p4
             : method == 2 ? &bob_backend_ali3p
                           : &bob_backend_rmatrix;
    bob_status st = c->ops->create(m, init, dt, &c->ctx, err);
    if (st != BOB_OK) {
        free(c);
        return st;
    }
    if (c->automatic) {
        nat *s = c->ctx;
        c->pivot_check = SINGULAR_NEAR * s->pivot_ratio;
        c->rank0 = nat_rank_ratio(s);
        c->r_limit = R_LIMIT * fmax(1.0, s->r_norm);
    }
    *ctx = c;
    return BOB_OK;
}

/* Continues the run on ALI3-P from the R-matrix method's state (consistent: at an
 * accepted step, or at the start of a step it could not take); 0 when it cannot. */
static int switch_to_ali3p(chooser *c)
{
    nat *s = c->ctx;
    void *al = NULL;
    bob_error e2 = {{0}};
    double *lambda = malloc(sizeof *lambda * (size_t)s->nr + sizeof *lambda);
    bob_status st =
        lambda && nat_multipliers(s, lambda)
            ? nat_ali3p_create_at(c->m, s->q, s->qd, s->qdd, lambda, s->t, s->h, &al, &e2)
            : BOB_ERR_INTERNAL;
    free(lambda);
    if (st != BOB_OK) return 0;
    c->switched_at = s->t;
    c->ops->stats(c->ctx, &c->before);
    c->ops->destroy(c->ctx);
    c->ops = &bob_backend_ali3p;
    c->ctx = al;
    return 1;
}

/* The automatic choice: the run leaves the R-matrix method for ALI3-P near a singular
 * position (above), or at a step the R-matrix method cannot take (an energy jump of a
 * conservative model, or a step that does not converge), which ALI3-P then takes again
 * from its start. */
static bob_status ch_step(void *ctx, bob_error *err)
{
    chooser *c = ctx;
    bob_status st = c->ops->step(c->ctx, err);
    if (!c->automatic || c->switched_at >= 0) return st;
    if (st == BOB_OK) {
        nat *s = c->ctx;
        if (s->r_norm > c->r_limit) {
            switch_to_ali3p(c);
        } else if (s->pivot_ratio < c->pivot_check) {
            double rank = nat_rank_ratio(s);
            if (rank >= 0 && rank < SINGULAR_NEAR * c->rank0)
                switch_to_ali3p(c);
            else
                c->pivot_check = SINGULAR_NEAR * s->pivot_ratio;
        }
        return BOB_OK;
    }
    if (!switch_to_ali3p(c)) return st;
    bob_error first = *err;
    memset(err, 0, sizeof *err);
    bob_status st2 = c->ops->step(c->ctx, err);
    if (st2 != BOB_OK) {
        /* the R-matrix method's reason is the informative one */
        *err = first;
        size_t len = strlen(err->msg);
        snprintf(err->msg + len, sizeof err->msg - len, "; ALI3-P from the same state failed too");
    }
    return st2;
}

static void ch_state(const void *ctx, bob_backend_state *out)
{
    const chooser *c = ctx;
    c->ops->state(c->ctx, out);
}

static void ch_stats(const void *ctx, bob_solver_stats *out)
{
    const chooser *c = ctx;
    c->ops->stats(c->ctx, out);
    if (c->switched_at >= 0) {
        out->switched = 1;
        out->switched_at = c->switched_at;
        out->steps += c->before.steps;
        out->newton_iterations += c->before.newton_iterations;
        out->position_iterations += c->before.position_iterations;
        out->factorizations += c->before.factorizations;
        out->tangent_updates += c->before.tangent_updates;
        out->repartitions += c->before.repartitions;
    }
}

static void ch_destroy(void *ctx)
{
    chooser *c = ctx;
    if (!c) return;
    c->ops->destroy(c->ctx);
    free(c);
}

const bob_backend_ops bob_backend_natural = {
    .name = "natural",
    .create = ch_create,
    .step = ch_step,
    .state = ch_state,
    .stats = ch_stats,
    .destroy = ch_destroy,
};
