/* bobsim: the chain of the free-running variant as the rigid-body engines (ODE, MuJoCo)
 * express it: one constraint row per chain, evaluated here from the engine's state, so
 * that both engines impose the same relation as the natural-coordinate solver.
 *
 * The relation (the natural solver's, sim/natural/chain.c): following the chain from a
 * mark on the ring, around the ring to the upper run's tangent point, along the run and
 * around the cog to a mark on it gives a constant length,
 *
 *     Phi = (r_r - r_c) nu + L - r_r phi_r + r_c phi_c - C0 = 0,
 *
 * phi_r, phi_c the ring's and the cog's bodies' absolute counter-clockwise angles
 * (unwrapped), nu the direction of the run's normal (the tangent points are c + r n(nu)),
 * L the run's length. Phi > 0: the run would be stretched; Phi < 0: it is slack.
 *
 * Its rate is exactly the relative velocity, along the run, of the material points of
 * the cog's and the ring's bodies at the tangent points: dPhi/dt = e . (v_cog(t2) -
 * v_ring(t1)), e the run's unit vector from the ring's tangent point t1 towards the cog's
 * t2 (the nu terms cancel: d L = e . d(c_cog - c_ring) - (r_r - r_c) d nu). So the
 * constraint's force is a tension lambda along the run, pulling the ring at t1 along +e
 * and the cog at t2 along -e, and an engine can impose it as one row between the two
 * bodies along e at any point of the run's line (the moments about both bodies are the
 * same anywhere on it).
 *
 * Freewheel. With the chain's freewheel the row is one-sided (lambda >= 0): when the
 * wheel overruns the crank the cog turns forward on its hub; the chain stays taut on the
 * (massless) cog, so no slack accumulates: the engines move C0 by the slack Phi < 0 of
 * every step in which the row carried no tension, and the chain engages again as soon
 * as the crank catches up with the wheel.
 */
#ifndef BOB_ENGINE_CHAIN_H
#define BOB_ENGINE_CHAIN_H

#include "model.h"

/* One chain's upper run and the residual of its relation now. */
typedef struct bob_chain_row {
    int chain;           /* index into the model's chains */
    double c0;           /* m: the relation's constant (a freewheel moves it) */
    double nu;           /* rad: the run's normal direction, unwrapped */
    double t1[2], t2[2]; /* m: the tangent points on the ring's and the cog's circles */
    double e[2];         /* unit vector of the run, from t1 towards t2 */
    double length;       /* m: the run's length */
    double phi;          /* m: the residual Phi (> 0 stretched, < 0 slack) */
} bob_chain_row;

/* The chains of m that are constraints (model BOB_CHAIN_CONSTRAINT), in order: how many. */
int bob_chain_rows_count(const bob_model *m);

/* Sets row up for chain k at positions pos and the sprocket bodies' angles phi_ring,
 * phi_cog (rad, ccw) with C0 such that Phi = 0 there. BOB_ERR_INPUT (message naming the
 * chain) when the sprockets overlap or the cog is not behind the ring along the run. */
bob_status bob_chain_row_init(const bob_model *m, int k, const double *pos, double phi_ring,
                              double phi_cog, bob_chain_row *row, const char *who, bob_error *err);

/* The run and Phi at positions pos and angles phi_ring, phi_cog (nu unwrapped near its
 * last value); 0 when the sprockets overlap (row unchanged). */
int bob_chain_row_eval(const bob_model *m, const double *pos, double phi_ring, double phi_cog,
                       bob_chain_row *row);

#endif
