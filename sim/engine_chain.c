/* bobsim: the chain constraint's row for the rigid-body engines (see engine_chain.h). */
#include "engine_chain.h"

#include "mechanics.h"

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
    double t1[2], t2[2];
    if (bob_upper_tangent(cr, c->ring_radius, cc, c->cog_radius, t1, t2) != 1) return 0;
    double span[2] = {t2[0] - t1[0], t2[1] - t1[1]};
    double len = hypot(span[0], span[1]);
    if (!(len > 0)) return 0;
    double nu = atan2(t1[1] - cr[1], t1[0] - cr[0]);
    nu += 2 * M_PI * round((row->nu - nu) / (2 * M_PI)); /* unwrapped near the last */
    row->nu = nu;
    row->length = len;
    for (int i = 0; i < 2; i++) {
        row->t1[i] = t1[i];
        row->t2[i] = t2[i];
        row->e[i] = span[i] / len;
    }
    row->phi = (c->ring_radius - c->cog_radius) * nu + len - c->ring_radius * phi_ring +
               c->cog_radius * phi_cog - row->c0;
    return 1;
}

bob_status bob_chain_row_init(const bob_model *m, int k, const double *pos, double phi_ring,
                              double phi_cog, bob_chain_row *row, const char *who, bob_error *err)
{
    const bob_chain *c = &m->chains[k];
    row->chain = k;
    row->c0 = 0;
    row->nu = M_PI / 2;
    if (!bob_chain_row_eval(m, pos, phi_ring, phi_cog, row)) {
        bob_error_set(err, m, &c->src,
                      "%s: chain: the sprockets overlap, so the chain has no upper run", who);
        return BOB_ERR_INPUT;
    }
    /* the relation's signs hold with the run going from the ring's top back to the cog's:
     * e is the normal turned a quarter counter-clockwise */
    double n[2] = {cos(row->nu), sin(row->nu)};
    if (!(row->e[0] * -n[1] + row->e[1] * n[0] > 0)) {
        bob_error_set(err, m, &c->src,
                      "%s: chain: the cog must be behind the chainring (the upper run leaving the "
                      "ring's top backwards) for the chain constraint",
                      who);
        return BOB_ERR_INPUT;
    }
    row->c0 = row->phi; /* the start satisfies it */
    row->phi = 0;
    return BOB_OK;
}
