/* bobsim: the chain of the free-running variant as the rigid-body engines (ODE, MuJoCo)
 * express it: one constraint row per chain, evaluated here from the engine's state, so
 * that both engines impose the same relation as the natural-coordinate solver.
 *
 * The relation (the natural solver's, sim/natural/chain.c): following the chain from a
 * mark on the ring, around the ring to the upper run's tangent point, along the run and
 * around the cog to a mark on it gives a constant length,
 *
 *     Phi = (w_r - w_c) nu + L - w_r phi_r + w_c phi_c - C0 = 0,
 *
 * phi_r, phi_c the ring's and the cog's bodies' absolute counter-clockwise angles
 * (unwrapped), L the run's length between the pitch circles (radii r) and nu the
 * direction of its normal, nu = atan2(d) + sigma acos((r_r - r_c) / D), d = c_cog -
 * c_ring, D = |d|, sigma the upper run's branch; w = N p / (2 pi) the wrapping radii (a
 * sprocket takes N pitches a turn: the mean ratio is the teeth's). Phi > 0: the run would
 * be stretched; Phi < 0: it is slack.
 *
 * Its rate is dPhi/dt = G . (v_cog_centre - v_ring_centre) - w_r omega_r + w_c omega_c,
 * G = (w_r - w_c) grad(nu) + grad(L) with respect to d. That is the row of a force
 * lambda G along one line (a tension lambda), pulling the ring along +G and the cog
 * along -G, with moments w_r lambda and w_c lambda about the centres: the line at
 * distance w_r / |G| from the ring's centre is at w_c / |G| from the cog's, since
 * d x G = w_r - w_c. With w = r, G is the run's unit vector and the line the run itself.
 * So an engine can impose the relation as one row between the two bodies along G
 * through a point p of that line (ODE: a contact joint), or as a generalized row of
 * these coefficients (MuJoCo: a tendon).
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
    int chain;            /* index into the model's chains */
    double c0;            /* m: the relation's constant (a freewheel moves it) */
    double sigma;         /* +-1: the upper run's branch */
    double w_ring, w_cog; /* m: the wrapping radii */
    double nu;            /* rad: the run's normal direction, unwrapped */
    double length;        /* m: the run's length */
    double g[2];          /* G: the relation's gradient with respect to c_cog - c_ring */
    double p[2];          /* m: a point of the row's line (w_r / |G| from the ring's centre) */
    double phi;           /* m: the residual Phi (> 0 stretched, < 0 slack) */
} bob_chain_row;

/* The chains of m that are constraints (model BOB_CHAIN_CONSTRAINT), in order: how many. */
int bob_chain_rows_count(const bob_model *m);

/* Sets row up for chain k at positions pos and the sprocket bodies' angles phi_ring,
 * phi_cog (rad, ccw) with C0 such that Phi = 0 there. BOB_ERR_INPUT (message naming the
 * chain, who the backend) when the sprockets overlap. */
bob_status bob_chain_row_init(const bob_model *m, int k, const double *pos, double phi_ring,
                              double phi_cog, bob_chain_row *row, const char *who, bob_error *err);

/* The run and Phi at positions pos and angles phi_ring, phi_cog (nu unwrapped near its
 * last value); 0 when the sprockets overlap (row unchanged). */
int bob_chain_row_eval(const bob_model *m, const double *pos, double phi_ring, double phi_cog,
                       bob_chain_row *row);

#endif
