/* bobsim natural coordinates: the chain as a holonomic constraint (the free-running
 * variant, chain model `constraint`).
 *
 * The method. The chain's upper run is inextensible and straight: it leaves the
 * chainring and reaches the cog on their upper common tangent. Follow the chain from a
 * mark on the ring, around the ring to the tangent point, along the run (its length L)
 * and around the cog to a mark on it: that length is constant. With phi_r, phi_c the
 * absolute (counter-clockwise) angles of the ring's and the cog's bodies and nu the
 * direction of the run's normal (the tangent points are c + r n(nu) on both circles),
 *
 *     Phi = r_r (nu - phi_r) + r_c (phi_c - nu) + L - C0 = 0   (see w below),
 *
 * the ring taking chain in as it turns clockwise (forward pedalling) and the cog paying
 * it out as the wheel turns clockwise. nu and L depend on the centres only: with
 * d = c_cog - c_ring, D = |d|, k = r_r - r_c,
 *
 *     nu = atan2(d) + sigma acos(k / D),   L = sqrt(D^2 - k^2),
 *
 * sigma = +-1 the branch of the upper run, fixed when the system is built. This is the
 * chain growth: as the suspension moves the centres, L and nu change and the wheel turns
 * relative to the crank. The sprockets' angles come from the model's angle coordinates
 * of vectors on their bodies, phi = A(q) + sense q_k with A the direction of the
 * coordinate's reference axis (atan2 of a body's basis vector, or a constant for the
 * ground), so the row is smooth over any number of turns.
 *
 * The sprockets' circles are their pitch circles (the run's tangent, L, nu), but a
 * sprocket of N teeth takes N pitches p of chain a turn, so the wrapping terms use
 * w = N p / (2 pi), a little more than the pitch radius p / (2 sin(pi / N)): the mean
 * transmission ratio is then exactly the teeth's, as the constrained model's gear
 * relation has it (the chordal action within a pitch is left out). So
 * Phi = w_r (nu - phi_r) + w_c (phi_c - nu) + L - C0, and the tension T / w_r for a
 * torque T on a massless crank.
 *
 * The Jacobian and gamma = Phi'' - Phi_q q'' are analytic. With D' = e.d' (e = d / D)
 * and the non-linear part of D'', (|d'|^2 - D'^2) / D:
 *   atan2(u):   gradient R90 u / |u|^2, gamma -2 cross(u, u') (u.u') / |u|^4
 *   acos(k/D):  f_D = k / (D L), f_DD = -k (L^2 + D^2) / (D^2 L^3)
 *   L(D):       L_D = D / L, L_DD = -k^2 / L^3
 * The solver's multiplier of this row is the run's tension (N, > 0 pulling): the
 * constraint force -lambda Phi_q^T is that of a tension lambda along the run (the
 * gradient of Phi with respect to the cog's centre is the run's unit vector, pointing
 * from the ring to the cog).
 */
#include "natural/internal.h"

#include <math.h>

/* The direction of u (rad) and its gradient; gamma's part with velocity du. */
static double angle_parts(const double u[2], const double du[2], double grad[2], double *gam)
{
    double u2 = u[0] * u[0] + u[1] * u[1];
    grad[0] = -u[1] / u2;
    grad[1] = u[0] / u2;
    if (gam) {
        double cr = u[0] * du[1] - u[1] * du[0], dot = u[0] * du[0] + u[1] * du[1];
        *gam = -2 * cr * dot / (u2 * u2);
    }
    return atan2(u[1], u[0]);
}

/* The reference direction and coordinate of a sprocket's angle coordinate. */
static void sprocket_angle(const bob_model *m, int coord, nat_sprocket *sp)
{
    const bob_coord *co = &m->coords[coord];
    sp->qk = 2 * m->npoints + coord;
    sp->sense = co->sense;
    sp->i = sp->j = -1;
    if (co->ref_body != BOB_GROUND) {
        sp->i = m->bodies[co->ref_body].point[0];
        sp->j = m->bodies[co->ref_body].point[1];
    }
}

/* phi = A(q) + sense q_k (the constant offset dropped), its gradient on the reference's
 * basis points (grad) and gamma's part. */
static double sprocket_phi(const nat_sprocket *sp, const double *q, const double *qd,
                           double grad[2], double *gam)
{
    double a = 0;
    grad[0] = grad[1] = 0;
    if (gam) *gam = 0;
    if (sp->i >= 0) {
        double u[2] = {q[2 * sp->j] - q[2 * sp->i], q[2 * sp->j + 1] - q[2 * sp->i + 1]};
        double du[2] = {0, 0};
        if (qd) {
            du[0] = qd[2 * sp->j] - qd[2 * sp->i];
            du[1] = qd[2 * sp->j + 1] - qd[2 * sp->i + 1];
        }
        a = angle_parts(u, du, grad, gam);
    }
    return a + sp->sense * q[sp->qk];
}

/* The run's geometry: nu, L and the gradient with respect to d = c_cog - c_ring of
 * kw nu + L (kw = w_r - w_c), and gamma's part of it, from positions q and velocities qd
 * (may be NULL). Returns 0 when the circles overlap too much for an upper run. */
static int run_parts(const nat_chain *ch, const double *q, const double *qd, double *nu,
                     double *len, double grad[2], double *gam)
{
    double d[2] = {q[2 * ch->cog] - q[2 * ch->ring], q[2 * ch->cog + 1] - q[2 * ch->ring + 1]};
    double dd[2] = {0, 0};
    if (qd) {
        dd[0] = qd[2 * ch->cog] - qd[2 * ch->ring];
        dd[1] = qd[2 * ch->cog + 1] - qd[2 * ch->ring + 1];
    }
    double D = hypot(d[0], d[1]), k = ch->r_ring - ch->r_cog;
    if (!(D > fabs(k))) return 0;
    double L = sqrt(D * D - k * k), e[2] = {d[0] / D, d[1] / D};
    double ga[2], gam_eps;
    double eps = angle_parts(d, dd, ga, &gam_eps);
    double fD = ch->sigma * k / (D * L), LD = D / L, kw = ch->w_ring - ch->w_cog;
    *nu = eps + ch->sigma * acos(k / D);
    *len = L;
    /* gradient of kw nu + L */
    grad[0] = kw * (ga[0] + fD * e[0]) + LD * e[0];
    grad[1] = kw * (ga[1] + fD * e[1]) + LD * e[1];
    if (gam) {
        double Dd = e[0] * dd[0] + e[1] * dd[1];
        double curv = (dd[0] * dd[0] + dd[1] * dd[1] - Dd * Dd) / D;
        double fDD = -ch->sigma * k * (L * L + D * D) / (D * D * L * L * L);
        double LDD = -k * k / (L * L * L);
        *gam = kw * (gam_eps + fDD * Dd * Dd + fD * curv) + LDD * Dd * Dd + LD * curv;
    }
    return 1;
}

void nat_chain_setup(const bob_model *m, int k, const double *q, nat_chain *ch)
{
    const bob_chain *c = &m->chains[k];
    ch->index = k;
    ch->ring = c->ring_centre;
    ch->cog = c->cog_centre;
    ch->r_ring = c->ring_radius;
    ch->r_cog = c->cog_radius;
    ch->w_ring = c->ring_teeth ? c->ring_teeth * c->pitch / (2 * M_PI) : c->ring_radius;
    ch->w_cog = c->cog_teeth ? c->cog_teeth * c->pitch / (2 * M_PI) : c->cog_radius;
    sprocket_angle(m, c->ring_coord, &ch->ring_angle);
    sprocket_angle(m, c->cog_coord, &ch->cog_angle);
    /* the branch of the upper run: the one whose normal points up */
    double d[2] = {q[2 * ch->cog] - q[2 * ch->ring], q[2 * ch->cog + 1] - q[2 * ch->ring + 1]};
    double D = hypot(d[0], d[1]), kk = ch->r_ring - ch->r_cog;
    double eps = atan2(d[1], d[0]), beta = D > fabs(kk) ? acos(kk / D) : 0.5 * M_PI;
    ch->sigma = sin(eps + beta) >= sin(eps - beta) ? 1.0 : -1.0;
    ch->c0 = 0;
    double phi;
    nat_chain_eval(ch, q, NULL, &phi, NULL, NULL);
    ch->c0 = phi; /* the drawn configuration satisfies it */
}

int nat_chain_columns(const nat_chain *ch, int *cols)
{
    int n = 0;
    cols[n++] = 2 * ch->ring;
    cols[n++] = 2 * ch->ring + 1;
    cols[n++] = 2 * ch->cog;
    cols[n++] = 2 * ch->cog + 1;
    const nat_sprocket *sp[2] = {&ch->ring_angle, &ch->cog_angle};
    for (int s = 0; s < 2; s++) {
        if (sp[s]->i >= 0) {
            cols[n++] = 2 * sp[s]->i;
            cols[n++] = 2 * sp[s]->i + 1;
            cols[n++] = 2 * sp[s]->j;
            cols[n++] = 2 * sp[s]->j + 1;
        }
        cols[n++] = sp[s]->qk;
    }
    return n;
}

int nat_chain_eval(const nat_chain *ch, const double *q, const double *qd, double *phi,
                   double *jrow, double *gamma)
{
    double nu, L, grun[2], gam_run = 0, gr[2], gc[2], gam_r = 0, gam_c = 0;
    if (!run_parts(ch, q, qd, &nu, &L, grun, gamma ? &gam_run : NULL)) {
        if (phi) *phi = NAN;
        return 0;
    }
    double phr = sprocket_phi(&ch->ring_angle, q, qd, gr, gamma ? &gam_r : NULL);
    double phc = sprocket_phi(&ch->cog_angle, q, qd, gc, gamma ? &gam_c : NULL);
    if (phi) *phi = (ch->w_ring - ch->w_cog) * nu + L - ch->w_ring * phr + ch->w_cog * phc - ch->c0;
    if (jrow) { /* jrow(col) += value: the caller's column-major row, stride given by it */
        jrow[0] = -grun[0];
        jrow[1] = -grun[1];
        jrow[2] = grun[0];
        jrow[3] = grun[1];
        int n = 4;
        const nat_sprocket *sp[2] = {&ch->ring_angle, &ch->cog_angle};
        double w[2] = {-ch->w_ring, ch->w_cog};
        const double *g[2] = {gr, gc};
        for (int s = 0; s < 2; s++) {
            if (sp[s]->i >= 0) {
                jrow[n++] = -w[s] * g[s][0];
                jrow[n++] = -w[s] * g[s][1];
                jrow[n++] = w[s] * g[s][0];
                jrow[n++] = w[s] * g[s][1];
            }
            jrow[n++] = w[s] * sp[s]->sense;
        }
    }
    if (gamma) *gamma = gam_run - ch->w_ring * gam_r + ch->w_cog * gam_c;
    return 1;
}

double nat_chain_length_slack(const nat_chain *ch, const double *q)
{
    double phi;
    if (!nat_chain_eval(ch, q, NULL, &phi, NULL, NULL)) return NAN;
    return phi;
}
