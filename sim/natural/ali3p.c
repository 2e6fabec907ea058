/* bobsim natural coordinates: the index-3 augmented Lagrangian with projections (ALI3-P).
 *
 * The second integrator of the natural-coordinate formulation, beside the R-matrix
 * method (rmatrix.c). It needs no independent coordinates, so it goes through singular
 * positions (where the Jacobian loses rank, e.g. a chain of parallelograms lying flat) and
 * takes redundant constraints as they come. (Bayo, Garcia de Jalon and Serna 1988; Bayo
 * and Ledesma 1996; Cuadrado, Cardenal and Bayo 1997; Cuadrado, Dopico, Gonzalez and
 * Naya 2004.)
 *
 * Unknowns: all natural coordinates q (n), the same constraints Phi(q, t) = 0 and the
 * same constant mass matrix M as the R-matrix method (constraints.c).
 *
 * Equations of motion, index 3, augmented Lagrangian form:
 *   M q'' + Phi_q^T (lambda* + alpha Phi) = Q(q, q', t),
 *   lambda*_{i+1} = lambda*_i + alpha Phi_{i+1}      (iterated within each step)
 * so that at convergence lambda = lambda* + alpha Phi are the Lagrange multipliers and
 * Phi -> 0 without ever inverting Phi_q: a rank-deficient Jacobian only makes the
 * multipliers non-unique, not the motion.
 *
 * Integrator: the trapezoidal rule on all coordinates. The unknown of a step is its
 * increment d = q_{n+1} - q_n (not q_{n+1}, whose size would cost the accelerations four
 * digits at h = 1e-4 s):
 *   q'_{n+1}  = 2/h d - q'_n,   q''_{n+1} = 4/h^2 d - 4/h q'_n - q''_n
 * and the equations become f(d) = h^2/4 (M q'' + Phi_q^T (lambda* + alpha Phi) - Q) = 0,
 * solved by Newton's method from the predictor d = h q'_n + h^2/2 q''_n with the tangent
 *   A = M + h^2/4 alpha Phi_q^T Phi_q + h^2/4 sum_r lambda_r Phi_r,qq
 * formed once a step at the predictor (the last term, the multipliers' geometric
 * stiffness, for bars and distances, whose Hessians are constant; the damping and
 * stiffness terms h/2 C + h^2/4 K and the angle relations' Hessians are left out, which
 * slows Newton and never changes the solution). A is symmetric and positive definite
 * whenever M is definite on the directions the constraints leave free, whatever the rank
 * of Phi_q; it is sparse with a fixed pattern (M's plus that of Phi_q^T Phi_q) and
 * factored by KLU once a step.
 * Newton stops when its correction moves q'' by less than 1e-9 m/s^2 or reaches the
 * coordinates' round-off. Near a singular position the multipliers' iteration converges
 * only linearly, at the rate 1 / (1 + beta sigma^2 / m) in the direction of a small
 * singular value sigma of Phi_q (0.978 an iteration in the steps next to A02's flat
 * positions): a step not converged after 8 iterations raises its penalty tenfold (and
 * refactors its tangent), up to three times. Stopping such steps on a small residual
 * instead lost 0.6-1e-8 J at every flat passage of A02 N = 2, whatever the step, and that
 * loss, not the truncation error, limited the accuracy below 5e-5 s. After 30 iterations
 * a small residual is still accepted.
 *
 * Projections: the converged q satisfies Phi = 0 but q', q'' from the trapezoidal rule
 * satisfy Phi' = 0 and Phi'' = 0 only approximately. They are projected, mass-orthogonally,
 * onto the constraint manifold:
 *   (M + beta Phi_q^T Phi_q) q'  = M q'*  - beta Phi_q^T Phi_t
 *   (M + beta Phi_q^T Phi_q) q'' = M q''* - beta Phi_q^T gamma   (gamma = Phi'' - Phi_q q'')
 * with beta = h^2/4 alpha, which minimize (x - x*)^T M (x - x*) + beta |Phi_q x + b|^2.
 * They use the step's factorization and three passes of iterative refinement against the
 * exact matrix at the converged q: without them the solves' round-off (the matrix's
 * condition number grows with the penalty) drifts the energy by a fixed amount a step.
 *
 * Start: the consistent accelerations and multipliers at t = 0 by the same augmented
 * Lagrangian iteration on M q'' + Phi_q^T lambda = Q, Phi_q q'' = -gamma.
 *
 * Penalty: alpha such that h^2/4 alpha |Phi_q|^2 = 1e6 times the largest diagonal entry of
 * M (|Phi_q| its largest entry). Larger penalties converge faster at singular positions
 * but make the multipliers noisy (alpha times the residual's round-off); at 1e6 the
 * A02 N-four-bar keeps its accuracy and the bike's gear reaction matches the R-matrix
 * method's within 2 N m.
 *
 * Fourth-order attempt, third order obtained (ALI3-P4, backend "ali3p4", model key
 * integrator: ali3p4): each step of dt is three ALI3-P steps of g1 dt, g2 dt, g1 dt with
 * g1 = 1 / (2 - 2^(1/3)), g2 = 1 - 2 g1 = -1.70 (the triple jump of Yoshida 1990 and
 * Suzuki), each with the penalty alpha0 / g^2 (the same beta = h^2/4 alpha, the same
 * conditioning), the last one ending exactly on t0 + dt. For a one-step method of order 2
 * with local error C3 h^3 + C4 h^4 + ..., the composition's local error is
 * (2 g1^3 + g2^3) C3 h^3 + (2 g1^4 + g2^4) C4 h^4 + ...; the first bracket is zero, the
 * second never is (a sum of fourth powers; so no composition of one non-symmetric
 * second-order step with real sub-steps reaches order 4, and order 3 needs a negative
 * sub-step). C4 vanishes for a symmetric step; the projected ALI3-P step is not
 * symmetric (its start uses the consistent multipliers and accelerations, its end the
 * multipliers that close the positions and then projects the velocities, which the
 * reversed step does not undo), so the composition is third order. Measured: A01 2.58,
 * 3.54, 4.44, 5.35 digits at 4, 2, 1, 0.5 ms (error ratio 8.0-8.1); A03 2.85, 3.74, 4.54,
 * 5.28 at 40, 20, 10, 5 us; A02 N = 2 4.37, 5.49, 6.19, 7.22 at 400, 200, 100, 50 us
 * (ratios 13, 5.0, 10.6: passing the flat positions with a negative sub-step makes its
 * error less regular), at three times the cost of an ALI3-P step. A fourth-order
 * composition needs a symmetric base step, e.g. the trapezoidal rule with constraint
 * impulses at both ends (q1 = q0 + h/2 (q0' + q1'), M (q1' - q0') = h/2 (Q0 + Q1) -
 * Phi_q0^T nu0 - Phi_q1^T nu1 with Phi = 0 and Phi' = 0 at q1); its impulse along
 * Phi_q(q0) cannot close the positions where Phi_q(q0) has lost rank (SHAKE's failure
 * at singular positions), which is the case ALI3-P is for; not done.
 *
 * Other routes to order 4, measured and not adopted (A02 N = 2 at 4, 2, 1, 0.5e-4 s
 * unless stated; ALI3-P4 as above for comparison):
 * - The triple jump of the unprojected step (the trapezoidal rule on (q, q', q'') with
 *   Phi(q1) = 0 closed by the augmented Lagrangian, no projections): as a map on
 *   (q, q', q'') its equations are symmetric under (0 <-> 1, h -> -h), yet the
 *   composition is second order (A01: 2.64, 3.24, 3.84 digits at 4, 2, 1 ms) and on A02
 *   it fails at the flat position at 3.17 s (2e-4 and 1e-4 s). Its local error is not
 *   O(h^3): the velocity's component along the constraint normals is reflected each
 *   step (q1' = 2/h d - q0' with d's normal part pinned by Phi(q1) = 0), which is the
 *   index-3 trapezoidal rule's oscillation; the global error is second order only by
 *   cancellation between consecutive steps, which a composition does not preserve.
 * - A symmetric projection (Hairer 2000) of the velocities: q0' + M^-1 Phi_q0^T mu at
 *   the start, the same mu along Phi_q1^T at the end. By the same reflection a
 *   perturbation along the start's normals comes out of the index-3 step reversed, and
 *   the end correction adds it back: the end's velocity residual depends on mu only at
 *   O(h), so mu = O(h) and the start is moved by O(h); not implemented (the core needs a
 *   step that carries normal velocity perturbations through, i.e. an ODE integrator on
 *   (q, q') with its own position and velocity projection, a different method).
 * - Local extrapolation of ALI3-P to order 4 (one step of h, two of h/2, three of h/3,
 *   weights 1/12, -4/3, 9/4 cancelling the h^3 and h^4 terms of an expansion in all
 *   powers, then the velocity and acceleration projections; 6 ALI3-P steps a step):
 *   A01 7.46, 9.06 digits at 4, 2 ms (against 2.58, 3.54); A03 5.92, 6.56, 7.23 at 40,
 *   20, 10 us (second order there, 3 digits above ALI3-P); but A02 N = 2 3.44, 4.34,
 *   5.46, 7.03 digits (dE 9.8e-4 ... 3.9e-7 J), worse than ALI3-P4 up to 5e-5 s: the
 *   five steps around each flat position lose 1.3e-8 to 9.7e-8 J each at 1e-4 s (no
 *   ALI3-P step changes the energy by 1e-8 J there), because there B0 lies within a
 *   few steps' travel of the singular position and the local error has no expansion
 *   in h (its coefficients grow with inverse powers of the Jacobian's small singular
 *   value), which the extrapolation amplifies. Taking the finest of the three runs
 *   instead in the steps whose Newton needed a raised penalty made it worse still
 *   (3.71 digits at 1e-4 s).
 * - A different core, measured and not adopted: the projected classical RK4 on y = (q, q')
 *   with the index-1 augmented Lagrangian accelerations (Bayo, Garcia de Jalon and Serna
 *   1988): at each stage (M + beta Phi_q^T Phi_q) q'' = Q - Phi_q^T lambda* - beta Phi_q^T
 *   gamma with lambda* += beta (Phi_q q'' + gamma) to convergence (warm started, the matrix
 *   refactored at each stage's q), then after the step the positions projected
 *   mass-orthogonally onto Phi = 0 (Newton on (M + beta Phi_q^T Phi_q) dq = -Phi_q^T (mu +
 *   beta Phi) - M (q - q*), mu += beta Phi) and the velocities as ALI3-P projects them
 *   (above); four factorizations a step, no Baumgarte terms. Away from singular positions
 *   it is what it should be: A01 6.11, 7.04, 8.17, 9.31 digits at 8, 4, 2, 1 ms (error
 *   ratio 8.5-14 per halving, 3.3 us a step); A03 6.93, 8.31, 9.35 at 40, 20, 10 us (37 us
 *   a step); but on A02 N = 2 the flat passages decide, and erratically: 5.26, 6.36, 7.82,
 *   7.16 digits at 4, 2, 1, 0.5e-4 s (6 us a step), with energy changes of 0.4-1.1e-8 J in
 *   the step that crosses each flat position at 1e-4 s. Raising the penalty in slow stages
 *   (tenfold up to 3, 5, 6, 8 times, as al_substep does) makes the passages exact when no
 *   stage falls close to one (9.64 digits at 4e-4 s; at 1e-4 s the largest energy change in
 *   a step over the first four passages 1.3e-11 J) and ruins the run when one does (4.06
 *   and 5.16 digits at 2e-4 s: a stage 1.5e-6 m from the flat position at 6.542 s, the
 *   energy off by 2.5e-6 J after it); capping the iteration (8, 20, 50 passes) or scaling
 *   the penalty with 1/h^2 gave 4.2 to 8.7 digits with no trend in h, the energy error
 *   falling by 2.5-5.7 per halving. The reason is the index-1 form itself: near the flat
 *   position the Jacobian's small singular value sigma ~ |t - t_s| and the acceleration
 *   equation along it reads sigma eps'' = -gamma_u, with gamma_u linear in the relative
 *   crank rate eps' that the true motion keeps at zero; so eps'' ~ -2 eps' / (t - t_s), a
 *   mode growing as 1 / (t - t_s)^2 before the passage, whose rate 2 / |t - t_s| exceeds
 *   RK4's stability bound within about h of it. Any drift in eps (the position projection's
 *   tolerance over sigma) and eps' (which an exact velocity projection makes eps' ~ eps /
 *   |t - t_s|) is amplified by it; measured at 2e-4 s (B1 minus B0, vertical velocity):
 *   5e-9 m/s at the stage 1.5e-6 m from the flat position, 3e-6 m/s at the next stage, 5e-3
 *   m/s at the end of the step. Enforcing the constraint along sigma only weakly (a penalty
 *   that does not converge there) tames the mode but leaves an error per passage that does
 *   not fall as h^4: with beta growing as 1/h^2 (four times ALI3-P's h^2/4 alpha at 1e-4 s) and
 *   three passes of the iteration (accelerations and positions), the passages are regular
 *   but the method second order (4.90, 5.49, 6.08, 6.65 digits at 4, 2, 1, 0.5e-4 s).
 *   ALI3-P has no such term: its penalty acts on Phi itself, a stiffness alpha sigma^2
 *   along eps that vanishes smoothly at the flat position. A fourth-order core for these
 *   problems needs the index-3 (position-level) treatment of the constraint near rank loss.
 *
 * Reactions: the multipliers lambda give the road's normal force on a wheel, N = -lambda
 * of its y_hub = R row, and the reaction torques of the angle relations, as in the
 * R-matrix method.
 */
#include "natural/internal.h"

#include "mechanics.h"

#include <klu.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define AL_MAXIT 60
#define AL_REFINE 3           /* refinement passes of the projections */
#define AL_TOL_ACC 1e-9       /* m/s^2: Newton stops when its correction moves q'' by less */
#define AL_TOL_ROUND 4e-16    /* ... or the correction is at the coordinates' round-off */
#define AL_TOL_STALL 1e-13    /* ... or it stalls (halves no more) below this, relative */
#define AL_PHI_TOL 1e-11      /* largest constraint residual (m, rad) at convergence */
#define AL_TOL_SLOW 1e-9      /* relative correction accepted late (singular positions) */
#define AL_PHI_TOL_SLOW 1e-10 /* constraint residual accepted late */
#define AL_PENALTY 1e6        /* h^2/4 alpha |Phi_q|^2 over the largest diagonal entry of M */
#define AL_BOOST 10           /* the penalty's rise in a step that converges slowly ... */
#define AL_BOOST_AT 8         /* ... after this many iterations ... */
#define AL_BOOST_EVERY 4      /* ... and again every this many ... */
#define AL_BOOST_MAX 3        /* ... at most this many times (1e3) */

typedef struct al {
    nat *s; /* the shared system: q, qd, qdd, t, h, phi, jac, phit, gamma, Q, loads */
    int n, nr;
    double alpha;   /* penalty of the current (sub-)step (force per constraint residual) */
    double alpha0;  /* penalty of a step of dt: a sub-step of g dt takes alpha0 / g^2 */
    int nsub;       /* sub-steps of a step: 1 (ALI3-P) or 3 (the triple jump, ALI3-P4) */
    double g[3];    /* their fractions of dt (sum 1) */
    double *lambda; /* nr: multipliers lambda* */
    double *f, *dq; /* n */
    double *q0, *qd0, *qdd0, *d, *tmp, *tmp2; /* n, n, n, n (the step's increment), n, nr */
    /* sparse A: compressed columns; M's entries and the pairs of each row's columns */
    int *Ap, *Ai, nnz;
    double *Ax;
    int *mslot;         /* per entry of M (sys->Mx): its slot in Ax */
    int *rowp, *rowcol; /* per constraint row: its columns (rowp[r] .. rowp[r+1]) */
    int *pairslot;      /* per row, per (a, b) pair of its columns: slot in Ax */
    int *pairp;         /* per row: start of its pairs */
    klu_common klu;
    klu_symbolic *sym;
    klu_numeric *num;
    double dt; /* s: the step */
    double violation, driver_power;
    double *wheel_load, *link_torque;
    bob_solver_stats stats;
} al;

static void al_free(al *a)
{
    if (!a) return;
    if (a->num) klu_free_numeric(&a->num, &a->klu);
    if (a->sym) klu_free_symbolic(&a->sym, &a->klu);
    nat_free(a->s);
    free(a->lambda);
    free(a->f);
    free(a->dq);
    free(a->q0);
    free(a->qd0);
    free(a->qdd0);
    free(a->d);
    free(a->tmp);
    free(a->tmp2);
    free(a->Ap);
    free(a->Ai);
    free(a->Ax);
    free(a->mslot);
    free(a->rowp);
    free(a->rowcol);
    free(a->pairslot);
    free(a->pairp);
    free(a->wheel_load);
    free(a->link_torque);
    free(a);
}

static int cmp_int(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

/* The pattern of A = M + Phi_q^T Phi_q and the slots each contribution goes to. */
static int build_pattern(al *a)
{
    const nat_sys *sys = a->s->sys;
    int n = a->n, nr = a->nr;
    /* columns of each row, from the entries the constraints write */
    int *cnt = calloc((size_t)nr + 1, sizeof *cnt);
    a->rowp = calloc((size_t)nr + 1, sizeof *a->rowp);
    a->rowcol = malloc(sizeof *a->rowcol * (size_t)(sys->nwritten + 1));
    if (!cnt || !a->rowp || !a->rowcol) {
        free(cnt);
        return 0;
    }
    for (int k = 0; k < sys->nwritten; k++)
        cnt[sys->written[k] % (size_t)nr]++;
    for (int r = 0; r < nr; r++)
        a->rowp[r + 1] = a->rowp[r] + cnt[r];
    memset(cnt, 0, sizeof *cnt * (size_t)nr);
    for (int k = 0; k < sys->nwritten; k++) {
        int r = (int)(sys->written[k] % (size_t)nr), c = (int)(sys->written[k] / (size_t)nr);
        a->rowcol[a->rowp[r] + cnt[r]++] = c;
    }
    /* sort and deduplicate each row's columns */
    int w = 0;
    for (int r = 0; r < nr; r++) {
        int b = a->rowp[r], e = a->rowp[r + 1];
        qsort(&a->rowcol[b], (size_t)(e - b), sizeof *a->rowcol, cmp_int);
        a->rowp[r] = w;
        for (int k = b; k < e; k++)
            if (k == b || a->rowcol[k] != a->rowcol[k - 1]) a->rowcol[w++] = a->rowcol[k];
    }
    a->rowp[nr] = w;
    free(cnt);
    /* dense marker of the pattern (n x n bits as chars), then compressed columns */
    char *mark = calloc((size_t)n * n, 1);
    if (!mark) return 0;
    for (int c = 0; c < n; c++) {
        mark[c + (size_t)c * n] = 1; /* the diagonal always: massless coordinates */
        for (int k = sys->Mp[c]; k < sys->Mp[c + 1]; k++)
            mark[sys->Mi[k] + (size_t)c * n] = 1;
    }
    for (int r = 0; r < nr; r++)
        for (int x = a->rowp[r]; x < a->rowp[r + 1]; x++)
            for (int y = a->rowp[r]; y < a->rowp[r + 1]; y++)
                mark[a->rowcol[x] + (size_t)a->rowcol[y] * n] = 1;
    int nnz = 0;
    for (size_t k = 0; k < (size_t)n * n; k++)
        nnz += mark[k];
    a->Ap = malloc(sizeof *a->Ap * (size_t)(n + 1));
    a->Ai = malloc(sizeof *a->Ai * (size_t)nnz);
    a->Ax = malloc(sizeof *a->Ax * (size_t)nnz);
    int *slot = malloc(sizeof *slot * (size_t)n * n);
    if (!a->Ap || !a->Ai || !a->Ax || !slot) {
        free(mark);
        free(slot);
        return 0;
    }
    nnz = 0;
    for (int c = 0; c < n; c++) {
        a->Ap[c] = nnz;
        for (int r = 0; r < n; r++)
            if (mark[r + (size_t)c * n]) {
                slot[r + (size_t)c * n] = nnz;
                a->Ai[nnz++] = r;
            }
    }
    a->Ap[n] = nnz;
    a->nnz = nnz;
    free(mark);
    a->mslot = malloc(sizeof *a->mslot * (size_t)(sys->Mp[n] + 1));
    a->pairp = malloc(sizeof *a->pairp * (size_t)(nr + 1));
    int npairs = 0;
    for (int r = 0; r < nr; r++) {
        int k = a->rowp[r + 1] - a->rowp[r];
        npairs += k * k;
    }
    a->pairslot = malloc(sizeof *a->pairslot * (size_t)(npairs + 1));
    if (!a->mslot || !a->pairp || !a->pairslot) {
        free(slot);
        return 0;
    }
    for (int c = 0; c < n; c++)
        for (int k = sys->Mp[c]; k < sys->Mp[c + 1]; k++)
            a->mslot[k] = slot[sys->Mi[k] + (size_t)c * n];
    npairs = 0;
    for (int r = 0; r < nr; r++) {
        a->pairp[r] = npairs;
        for (int x = a->rowp[r]; x < a->rowp[r + 1]; x++)
            for (int y = a->rowp[r]; y < a->rowp[r + 1]; y++)
                a->pairslot[npairs++] = slot[a->rowcol[x] + (size_t)a->rowcol[y] * n];
    }
    a->pairp[nr] = npairs;
    free(slot);
    a->sym = klu_analyze(n, a->Ap, a->Ai, &a->klu);
    return a->sym != NULL;
}

/* A[r][c] += v (the entry is in A's pattern: a pair of one constraint row's columns). */
static void add_at(al *a, int r, int c, double v)
{
    int lo = a->Ap[c], hi = a->Ap[c + 1] - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (a->Ai[mid] == r) {
            a->Ax[mid] += v;
            return;
        }
        if (a->Ai[mid] < r)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
}

/* A = M + beta Phi_q^T Phi_q + h^2/4 sum_r lambda_r Phi_r,qq with the Jacobian in s->jac,
 * factored; without the last term (geometric = 0) for the mass-orthogonal projections. */
static int factor_leading(al *a, double beta, int geometric)
{
    const nat_sys *sys = a->s->sys;
    int n = a->n, nr = a->nr;
    const double *J = a->s->jac;
    memset(a->Ax, 0, sizeof *a->Ax * (size_t)a->nnz);
    for (int k = 0; k < sys->Mp[n]; k++)
        a->Ax[a->mslot[k]] += sys->Mx[k];
    for (int r = 0; r < nr; r++) {
        int p = a->pairp[r];
        for (int x = a->rowp[r]; x < a->rowp[r + 1]; x++) {
            double jx = J[r + (size_t)a->rowcol[x] * nr];
            for (int y = a->rowp[r]; y < a->rowp[r + 1]; y++, p++)
                a->Ax[a->pairslot[p]] += beta * jx * J[r + (size_t)a->rowcol[y] * nr];
        }
    }
    /* the constraints' second derivatives weighted by the multipliers: the geometric
     * stiffness sum_r lambda_r Phi_r,qq of the bars and distances (constant Hessians);
     * the angle relations' are left out */
    double w = 0.25 * a->s->h * a->s->h;
    for (int ci = 0; geometric && ci < sys->ncons; ci++) {
        const cons *c = &sys->c[ci];
        int p0, p1;
        if (c->kind == C_BAR) {
            p0 = c->i;
            p1 = c->j;
        } else if (c->kind == C_DISTANCE) {
            p0 = c->va;
            p1 = c->vb;
            add_at(a, c->qk, c->qk, -2.0 * w * a->lambda[c->row]);
        } else {
            continue;
        }
        double v = 2.0 * w * a->lambda[c->row];
        for (int d = 0; d < 2; d++) {
            int x0 = 2 * p0 + d, x1 = 2 * p1 + d;
            add_at(a, x0, x0, v);
            add_at(a, x1, x1, v);
            add_at(a, x0, x1, -v);
            add_at(a, x1, x0, -v);
        }
    }
    a->stats.factorizations++;
    if (a->num && klu_refactor(a->Ap, a->Ai, a->Ax, a->sym, a->num, &a->klu) &&
        klu_rcond(a->sym, a->num, &a->klu) && a->klu.rcond > 1e-14)
        return 1;
    if (a->num) klu_free_numeric(&a->num, &a->klu);
    a->num = klu_factor(a->Ap, a->Ai, a->Ax, a->sym, &a->klu);
    return a->num != NULL;
}

/* y += beta Phi_q^T x (x: nr) with the Jacobian in s->jac. */
static void jt_times(const al *a, const double *x, double beta, double *y)
{
    int nr = a->nr;
    const double *J = a->s->jac;
    for (int r = 0; r < nr; r++) {
        if (x[r] == 0) continue;
        for (int k = a->rowp[r]; k < a->rowp[r + 1]; k++) {
            int c = a->rowcol[k];
            y[c] += beta * J[r + (size_t)c * nr] * x[r];
        }
    }
}

/* y = Phi_q x (y: nr). */
static void j_times(const al *a, const double *x, double *y)
{
    int nr = a->nr;
    const double *J = a->s->jac;
    for (int r = 0; r < nr; r++) {
        double v = 0;
        for (int k = a->rowp[r]; k < a->rowp[r + 1]; k++) {
            int c = a->rowcol[k];
            v += J[r + (size_t)c * nr] * x[c];
        }
        y[r] = v;
    }
}

/* Mass-orthogonal projection of x (velocities or accelerations) onto Phi_q x + b = 0,
 * A x = M x* - beta Phi_q^T b with A = M + beta Phi_q^T Phi_q at the current Jacobian.
 * The factorization at hand (the step's tangent, at the predictor) is only close to A,
 * and A's condition number grows with the penalty, so the solve is refined AL_REFINE
 * times against the exact residual: without the refinement its round-off, one solve
 * every step, drifts the energy in proportion to the penalty and the number of steps. */
static void project(al *a, double *x, const double *b, double beta)
{
    int n = a->n;
    double *rhs = a->f, *ax = a->dq, *jx = a->tmp2;
    nat_mass_times(a->s, x, rhs);
    jt_times(a, b, -beta, rhs);
    memcpy(a->tmp, rhs, sizeof *rhs * (size_t)n);
    klu_solve(a->sym, a->num, n, 1, a->tmp, &a->klu);
    memcpy(x, a->tmp, sizeof *x * (size_t)n);
    for (int pass = 0; pass < AL_REFINE; pass++) {
        nat_mass_times(a->s, x, ax);
        j_times(a, x, jx);
        jt_times(a, jx, beta, ax);
        for (int c = 0; c < n; c++)
            a->tmp[c] = rhs[c] - ax[c];
        klu_solve(a->sym, a->num, n, 1, a->tmp, &a->klu);
        for (int c = 0; c < n; c++)
            x[c] += a->tmp[c];
    }
}

/* Accelerations and multipliers at (s->q, s->qd, s->t) by the augmented Lagrangian
 * iteration on M q'' + Phi_q^T lambda = Q, Phi_q q'' = -gamma (A factored with beta). */
static bob_status consistent_accelerations(al *a, double beta)
{
    nat *s = a->s;
    int n = a->n, nr = a->nr;
    nat_sys_eval(s->sys, s->q, s->qd, s->t, NULL, NULL, NULL, s->gamma);
    nat_generalized_forces(s);
    double *r2 = malloc(sizeof *r2 * (size_t)(nr + 1));
    if (!r2) return BOB_ERR_INTERNAL;
    for (int it = 0; it < 100; it++) {
        /* A q'' = Q - Phi_q^T lambda - beta Phi_q^T gamma */
        memcpy(a->tmp, s->Q, sizeof *a->tmp * (size_t)n);
        jt_times(a, a->lambda, -1.0, a->tmp);
        jt_times(a, s->gamma, -beta, a->tmp);
        klu_solve(a->sym, a->num, n, 1, a->tmp, &a->klu);
        memcpy(s->qdd, a->tmp, sizeof *s->qdd * (size_t)n);
        j_times(a, s->qdd, r2);
        double miss = 0, scale = 0;
        for (int r = 0; r < nr; r++) {
            r2[r] += s->gamma[r];
            a->lambda[r] += beta * r2[r];
            miss = fmax(miss, fabs(r2[r]));
            scale = fmax(scale, fabs(s->gamma[r]));
        }
        for (int c = 0; c < n; c++)
            scale = fmax(scale, fabs(s->qdd[c]) * 1e-3);
        if (!(miss <= 1e-12 * fmax(scale, 1.0))) continue;
        free(r2);
        return BOB_OK;
    }
    free(r2);
    return BOB_ERR_DIVERGED;
}

/* Reactions from the multipliers: the wheels' normal loads and the angle relations'
 * torques (as the R-matrix method reports them). */
static void reactions(al *a)
{
    nat *s = a->s;
    const bob_model *m = s->m;
    for (int w = 0; w < m->nwheels; w++)
        a->wheel_load[w] = -a->lambda[s->sys->wheel_rows[w]];
    for (int l = 0; l < m->nlinks; l++) {
        const cons *c = &s->sys->c[s->sys->link_cons[l]];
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
        a->link_torque[l] = -a->lambda[c->row] * (w[0] * v[0] + w[1] * v[1]);
    }
}

/* Power of the rheonomic constraints: q' . (M q'' - Q). */
static double driver_power(al *a)
{
    nat *s = a->s;
    nat_mass_times(s, s->qdd, a->tmp);
    double p = 0;
    for (int r = 0; r < a->n; r++)
        p += s->qd[r] * (a->tmp[r] - s->Q[r]);
    return p;
}

static bob_status al_create_with(const bob_model *m, const bob_initial *init, double dt,
                                 int composed, void **ctx, bob_error *err)
{
    *ctx = NULL;
    if (!(dt > 0) || !isfinite(dt)) {
        bob_error_set(err, m, NULL, "time step must be > 0 s");
        return BOB_ERR_INPUT;
    }
    int n = bob_model_ncoordinates(m);
    al *a = calloc(1, sizeof *a);
    if (!a) return BOB_ERR_INTERNAL;
    a->s = nat_new_drawn(m);
    if (!a->s) {
        al_free(a);
        return BOB_ERR_INTERNAL;
    }
    nat *s = a->s;
    a->n = n;
    a->nr = s->nr;
    int nr = a->nr;
    klu_defaults(&a->klu);
    a->klu.scale = -1; /* no row scaling: the refinement of the projections takes care */
    a->lambda = calloc((size_t)nr + 1, sizeof *a->lambda);
    a->f = calloc((size_t)n + 1, sizeof *a->f);
    a->dq = calloc((size_t)n + 1, sizeof *a->dq);
    a->q0 = calloc((size_t)n + 1, sizeof *a->q0);
    a->qd0 = calloc((size_t)n + 1, sizeof *a->qd0);
    a->qdd0 = calloc((size_t)n + 1, sizeof *a->qdd0);
    a->d = calloc((size_t)n + 1, sizeof *a->d);
    a->tmp = calloc((size_t)n + 1, sizeof *a->tmp);
    a->tmp2 = calloc((size_t)nr + 1, sizeof *a->tmp2);
    a->wheel_load = calloc((size_t)m->nwheels + 1, sizeof *a->wheel_load);
    a->link_torque = calloc((size_t)m->nlinks + 1, sizeof *a->link_torque);
    if (!a->lambda || !a->f || !a->dq || !a->q0 || !a->qd0 || !a->qdd0 || !a->d || !a->tmp2 ||
        !a->tmp || !a->wheel_load || !a->link_torque || !build_pattern(a)) {
        al_free(a);
        bob_error_set(err, m, NULL, "out of memory");
        return BOB_ERR_INTERNAL;
    }
    memcpy(s->q, init->q, sizeof *s->q * (size_t)n);
    memcpy(s->qd, init->qd, sizeof *s->qd * (size_t)n);
    s->h = dt;
    s->t = 0;
    a->dt = dt;
    if (composed) {
        /* the triple jump: g1 = 1 / (2 - 2^(1/3)), g2 = 1 - 2 g1 (negative) */
        a->nsub = 3;
        a->g[0] = a->g[2] = 1.0 / (2.0 - cbrt(2.0));
        a->g[1] = 1.0 - 2.0 * a->g[0];
    } else {
        a->nsub = 1;
        a->g[0] = 1.0;
    }
    s->load_set = BOB_LOADS_ALL;
    nat_sys_eval(s->sys, s->q, NULL, s->t, s->phi, s->jac, s->phit, NULL);
    /* penalty: h^2/4 alpha |Phi_q|^2 = AL_PENALTY max diag M */
    double mmax = 0, jmax = 0;
    for (int c = 0; c < n; c++)
        for (int k = s->sys->Mp[c]; k < s->sys->Mp[c + 1]; k++)
            if (s->sys->Mi[k] == c) mmax = fmax(mmax, s->sys->Mx[k]);
    for (int k = 0; k < s->sys->nwritten; k++)
        jmax = fmax(jmax, fabs(s->jac[s->sys->written[k]]));
    if (!(mmax > 0) || !(jmax > 0)) {
        bob_error_set(err, m, NULL, "the mechanism has no mass or no constraints to integrate");
        al_free(a);
        return BOB_ERR_INPUT;
    }
    double beta = AL_PENALTY * mmax / (jmax * jmax); /* h^2/4 alpha */
    a->alpha = 4.0 * beta / (dt * dt);
    a->alpha0 = a->alpha;
    bob_status st = factor_leading(a, beta, 0) ? BOB_OK : BOB_ERR_INTERNAL;
    if (st == BOB_OK) {
        /* make the given velocities consistent (they should be already) */
        project(a, s->qd, s->phit, beta);
        st = consistent_accelerations(a, beta);
    }
    if (st != BOB_OK) {
        bob_error_set(err, m, NULL,
                      "cannot start the augmented Lagrangian integrator: no consistent "
                      "accelerations at t = 0");
        al_free(a);
        return st;
    }
    nat_generalized_forces(s);
    a->violation = nat_max_abs(s->phi, nr);
    a->driver_power = driver_power(a);
    reactions(a);
    *ctx = a;
    return BOB_OK;
}

/* One ALI3-P step of h (s; negative in the triple jump's middle sub-step) from s->t to
 * t1 (= s->t + h, given exactly so that a composed step ends on its grid time), with the
 * penalty alpha0 / g^2, g = h / dt: the same beta = h^2/4 alpha, the same conditioning of
 * the tangent, whatever the sub-step. */
static bob_status al_substep(al *a, double h, double g, double t1, bob_error *err)
{
    nat *s = a->s;
    int n = a->n, nr = a->nr;
    s->h = h;
    a->alpha = g == 1.0 ? a->alpha0 : a->alpha0 / (g * g);
    double beta = 0.25 * h * h * a->alpha;
    memcpy(a->q0, s->q, sizeof *a->q0 * (size_t)n);
    memcpy(a->qd0, s->qd, sizeof *a->qd0 * (size_t)n);
    memcpy(a->qdd0, s->qdd, sizeof *a->qdd0 * (size_t)n);
    /* the unknown is the step's increment d = q1 - q0, not q1: q'' = 4/h^2 d - 4/h q0' -
     * q0'' then loses no digits to q's size */
    double *d = a->d, scale = 1.0, prev = INFINITY;
    for (int c = 0; c < n; c++) {
        d[c] = h * a->qd0[c] + 0.5 * h * h * a->qdd0[c]; /* predictor */
        scale = fmax(scale, fabs(a->q0[c]));
    }
    s->t = t1;
    bob_status st = BOB_ERR_DIVERGED;
    int nboost = 0;
    for (int it = 0; it < AL_MAXIT; it++) {
        for (int c = 0; c < n; c++) {
            s->q[c] = a->q0[c] + d[c];
            s->qd[c] = 2.0 / h * d[c] - a->qd0[c];
            s->qdd[c] = 4.0 / (h * h) * d[c] - 4.0 / h * a->qd0[c] - a->qdd0[c];
        }
        nat_sys_eval(s->sys, s->q, NULL, s->t, s->phi, s->jac, s->phit, NULL);
        nat_generalized_forces(s);
        /* the multipliers' update with the residual at the new iterate */
        if (it > 0)
            for (int r = 0; r < nr; r++)
                a->lambda[r] += a->alpha * s->phi[r];
        if (it == 0 && !factor_leading(a, beta, 1)) { /* the tangent, at the predictor */
            st = BOB_ERR_DIVERGED;
            break;
        }
        /* f = h^2/4 (M q'' - Q) + Phi_q^T (h^2/4 lambda* + beta Phi) */
        nat_mass_times(s, s->qdd, a->f);
        for (int c = 0; c < n; c++)
            a->f[c] = 0.25 * h * h * (a->f[c] - s->Q[c]);
        jt_times(a, a->lambda, 0.25 * h * h, a->f);
        jt_times(a, s->phi, beta, a->f);
        for (int c = 0; c < n; c++)
            a->dq[c] = -a->f[c];
        klu_solve(a->sym, a->num, n, 1, a->dq, &a->klu);
        double size = nat_max_abs(a->dq, n), miss = nat_max_abs(s->phi, nr);
        for (int c = 0; c < n; c++)
            d[c] += a->dq[c];
        a->stats.newton_iterations++;
        if (!isfinite(size)) break;
        /* converged: the correction's acceleration 4/h^2 size is below AL_TOL_ACC, or the
         * correction is at the round-off of the coordinates and stalls there */
        if ((size <= AL_TOL_ACC * 0.25 * h * h || size <= AL_TOL_ROUND * scale ||
             (it >= 2 && size > 0.5 * prev && size <= AL_TOL_STALL * scale)) &&
            miss <= AL_PHI_TOL) {
            st = BOB_OK;
            break;
        }
        /* at a singular position the residual in the directions the Jacobian no longer
         * spans falls only slowly (second order in the correction): after half the
         * iterations, a correction and residual this small are accepted */
        if (it >= AL_MAXIT / 2 && size <= AL_TOL_SLOW * scale && miss <= AL_PHI_TOL_SLOW) {
            st = BOB_OK;
            break;
        }
        /* not converged after AL_BOOST_AT iterations: the multipliers' iteration converges
         * at the rate 1 / (1 + beta sigma^2 / m) in a direction where the Jacobian's
         * singular value sigma is small (near a singular position), so the penalty of
         * this step is raised AL_BOOST times, every AL_BOOST_EVERY iterations, at most
         * AL_BOOST_MAX times, and the tangent refactored at the current iterate */
        if (it == AL_BOOST_AT + nboost * AL_BOOST_EVERY && nboost < AL_BOOST_MAX) {
            beta *= AL_BOOST;
            a->alpha *= AL_BOOST;
            nboost++;
            if (!factor_leading(a, beta, 1)) break;
        }
        prev = size;
    }
    if (st == BOB_OK) {
        /* the state at the converged q: Jacobian, forces, then the projections */
        for (int c = 0; c < n; c++) {
            s->q[c] = a->q0[c] + d[c];
            s->qd[c] = 2.0 / h * d[c] - a->qd0[c];
            s->qdd[c] = 4.0 / (h * h) * d[c] - 4.0 / h * a->qd0[c] - a->qdd0[c];
        }
        nat_sys_eval(s->sys, s->q, NULL, s->t, s->phi, s->jac, s->phit, NULL);
        for (int r = 0; r < nr; r++)
            a->lambda[r] += a->alpha * s->phi[r];
        /* the projections solve with the step's tangent (factored at the predictor) and
         * refine against the exact A = M + beta Phi_q^T Phi_q at the converged q: one
         * factorization a step */
    }
    if (st == BOB_OK) {
        project(a, s->qd, s->phit, beta);
        nat_sys_eval(s->sys, s->q, s->qd, s->t, NULL, NULL, NULL, s->gamma);
        project(a, s->qdd, s->gamma, beta);
        nat_generalized_forces(s);
        a->violation = nat_max_abs(s->phi, nr);
        a->driver_power = driver_power(a);
        reactions(a);
        for (int c = 0; c < n; c++)
            if (!isfinite(s->q[c]) || !isfinite(s->qd[c]) || !isfinite(s->qdd[c]))
                st = BOB_ERR_DIVERGED;
    }
    if (st != BOB_OK) {
        bob_error_set(err, s->m, NULL,
                      "augmented Lagrangian integrator failed at t = %.6f s (the step did not "
                      "converge or left finite values)",
                      t1);
        return BOB_ERR_DIVERGED;
    }
    return BOB_OK;
}

/* One step of dt: one ALI3-P step, or the triple jump's three sub-steps g1 dt, g2 dt,
 * g1 dt (the last one ends exactly on t0 + dt). */
static bob_status al_step(void *ctx, bob_error *err)
{
    al *a = ctx;
    nat *s = a->s;
    double dt = a->dt, t0 = s->t, t = t0;
    for (int k = 0; k < a->nsub; k++) {
        double t1 = k + 1 == a->nsub ? t0 + dt : t + a->g[k] * dt;
        bob_status st = al_substep(a, a->g[k] * dt, a->g[k], t1, err);
        if (st != BOB_OK) return st;
        t = t1;
    }
    s->h = dt;
    a->stats.steps++;
    return BOB_OK;
}

static bob_status al_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                            bob_error *err)
{
    return al_create_with(m, init, dt, 0, ctx, err);
}

static bob_status al_create4(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                             bob_error *err)
{
    return al_create_with(m, init, dt, 1, ctx, err);
}

static void al_state(const void *ctx, bob_backend_state *out)
{
    al *a = (al *)ctx;
    nat *s = a->s;
    nat_split_state(s->m, s->q, s->qd, s->pos, s->vel);
    out->t = s->t;
    out->pos = s->pos;
    out->vel = s->vel;
    out->violation = a->violation;
    out->driver_power = a->driver_power;
    out->wheel_load = s->m->nwheels ? a->wheel_load : NULL;
    out->link_torque = s->m->nlinks ? a->link_torque : NULL;
    out->chain_tension = NULL;
    out->chain_slack = 0;
}

static void al_stats(const void *ctx, bob_solver_stats *out)
{
    const al *a = ctx;
    *out = a->stats;
    out->method = a->nsub == 1 ? 2 : 3;
}

static void al_destroy(void *ctx)
{
    al_free(ctx);
}

const bob_backend_ops bob_backend_ali3p = {
    .name = "ali3p",
    .create = al_create,
    .step = al_step,
    .state = al_state,
    .stats = al_stats,
    .destroy = al_destroy,
};

const bob_backend_ops bob_backend_ali3p4 = {
    .name = "ali3p4",
    .create = al_create4,
    .step = al_step,
    .state = al_state,
    .stats = al_stats,
    .destroy = al_destroy,
};
