/* bobsim: the chain constraint's row for the rigid-body engines (see engine_chain.h). */
#include "engine_chain.h"

#include <math.h>

int bob_chain_rows_count(const bob_model *m)
{
    int n = 0;
    for (int k = 0; m && k < m->nchains; k++)
        n += m->chains[k].model == BOB_CHAIN_CONSTRAINT;
    return n;
}

int bob_chain_row_eval(const bob_model *m, const double *pos, double phi_ring, double phi_cog,
                       bob_chain_row *row)
{
    const bob_chain *c = &m->chains[row->chain];
    const double *cr = &pos[2 * c->ring_centre], *cc = &pos[2 * c->cog_centre];
    double d[2] = {cc[0] - cr[0], cc[1] - cr[1]};
    double D = hypot(d[0], d[1]), k = c->ring_radius - c->cog_radius;
    if (!(D > fabs(k))) return 0;
    double L = sqrt(D * D - k * k), e[2] = {d[0] / D, d[1] / D};
    double ga[2] = {-d[1] / (D * D), d[0] / (D * D)}; /* grad atan2(d) */
    double fD = row->sigma * k / (D * L), LD = D / L, kw = row->w_ring - row->w_cog;
    double nu = atan2(d[1], d[0]) + row->sigma * acos(k / D);
    nu += 2 * M_PI * round((row->nu - nu) / (2 * M_PI)); /* unwrapped near the last */
    row->nu = nu;
    row->length = L;
    for (int i = 0; i < 2; i++)
        row->g[i] = kw * (ga[i] + fD * e[i]) + LD * e[i];
    double g2 = row->g[0] * row->g[0] + row->g[1] * row->g[1];
    /* the line along G whose moment arm about the ring's centre is w_r / |G|:
     * (p - c_ring) x G = w_r */
    row->p[0] = cr[0] + row->w_ring / g2 * row->g[1];
    row->p[1] = cr[1] - row->w_ring / g2 * row->g[0];
    row->phi = kw * nu + L - row->w_ring * phi_ring + row->w_cog * phi_cog - row->c0;
    return 1;
}

bob_status bob_chain_row_init(const bob_model *m, int k, const double *pos, double phi_ring,
                              double phi_cog, bob_chain_row *row, const char *who, bob_error *err)
{
    const bob_chain *c = &m->chains[k];
    row->chain = k;
    row->c0 = 0;
    /* the wrapping radii and the upper branch, as the natural solver takes them */
    row->w_ring = c->ring_teeth ? c->ring_teeth * c->pitch / (2 * M_PI) : c->ring_radius;
    row->w_cog = c->cog_teeth ? c->cog_teeth * c->pitch / (2 * M_PI) : c->cog_radius;
    const double *cr = &pos[2 * c->ring_centre], *cc = &pos[2 * c->cog_centre];
    double d[2] = {cc[0] - cr[0], cc[1] - cr[1]};
    double D = hypot(d[0], d[1]), kk = c->ring_radius - c->cog_radius;
    double eps = atan2(d[1], d[0]), beta = D > fabs(kk) ? acos(kk / D) : 0.5 * M_PI;
    row->sigma = sin(eps + beta) >= sin(eps - beta) ? 1.0 : -1.0;
    row->nu = eps + row->sigma * beta;
    if (!bob_chain_row_eval(m, pos, phi_ring, phi_cog, row)) {
        bob_error_set(err, m, &c->src,
                      "%s: chain: the sprockets overlap, so the chain has no upper run", who);
        return BOB_ERR_INPUT;
    }
    row->c0 = row->phi; /* the start satisfies it */
    row->phi = 0;
    return BOB_OK;
}
