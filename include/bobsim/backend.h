/* bobsim: the one interface both solvers sit behind.
 *
 * A backend integrates a model from a given initial state with a fixed step and reports
 * the solver-independent state (point positions and velocities) after each step, plus
 * what only it can know: its constraint violation and the power its rheonomic
 * constraints (the crank driver and, in ODE, the motors) deliver. Everything measured
 * is computed from that state, outside the backends (include/bobsim/measure.h,
 * include/bobsim/mechanics.h).
 */
#ifndef BOB_BACKEND_H
#define BOB_BACKEND_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The initial state: assembled, usually in static equilibrium; velocities consistent
 * with the driver at t = 0. Owned by whoever filled it (bob_initial_free). */
typedef struct bob_initial {
    int npoints;
    int nq;                  /* natural coordinates: 2 npoints + the model's extra ones */
    double *pos;             /* 2 npoints: point positions (m) */
    double *vel;             /* 2 npoints: point velocities (m/s) */
    double *q;               /* natural coordinates (2 npoints + ncoords) */
    double *qd;              /* their rates */
    int static_equilibrium;  /* 1 when found by the statics, 0 when only assembled */
    double velocity_removed; /* m/s or rad/s: the largest part of the model's named initial
                                velocities that the velocity projection removed (0: all
                                consistent with the constraints, or none named) */
} bob_initial;

void bob_initial_free(bob_initial *init);

/* Deep copy of from into to (BOB_ERR_INTERNAL when out of memory, to then empty). */
bob_status bob_initial_copy(const bob_initial *from, bob_initial *to);

/* What a backend reports after each step. Pointers stay valid until the next step. */
typedef struct bob_backend_state {
    double t;                  /* s */
    const double *pos;         /* 2 npoints (m) */
    const double *vel;         /* 2 npoints (m/s) */
    double violation;          /* largest constraint residual now (m) */
    double driver_power;       /* W delivered by the rheonomic constraints */
    const double *wheel_load;  /* per wheel: the road's normal force on it (N, > 0 pushing);
                                  NULL when the backend does not know it */
    const double *link_torque; /* per angle relation: the reaction torque of its constraint
                                  on the body of its vector (N m, counter-clockwise); the
                                  opposite one acts on the body it is measured from; NULL
                                  when the backend does not know it */
    const double *chain_tension; /* per chain: the tension of a chain constraint (N, > 0
                                    pulling; NAN for a prescribed chain force), NULL when
                                    the backend does not know it */
    int chain_slack;             /* 1: a freewheeling chain is slack now (the cog overruns) */
} bob_backend_state;

typedef struct bob_solver_stats {
    long steps;
    long newton_iterations;   /* integrator iterations (natural: on z; ODE: 0) */
    long position_iterations; /* Newton iterations of the position problem */
    long factorizations;      /* LU factorizations of the constraint Jacobian */
    long tangent_updates;     /* integrator tangent matrices formed */
    long repartitions;        /* changes of the independent coordinates */
    int method;               /* natural coordinates: 1 R-matrix method, 2 augmented
                                 Lagrangian (ALI3-P), 3 its triple jump (ALI3-P4); 0 other
                                 backends */
} bob_solver_stats;

typedef struct bob_backend_ops {
    const char *name;
    /* Builds the backend for model m from init with step dt (s). */
    bob_status (*create)(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                         bob_error *err);
    /* Advances one step; a failure names the time and the cause. */
    bob_status (*step)(void *ctx, bob_error *err);
    void (*state)(const void *ctx, bob_backend_state *out);
    void (*stats)(const void *ctx, bob_solver_stats *out);
    void (*destroy)(void *ctx);
} bob_backend_ops;

/* The natural-coordinate solver with the integrator the model asks for (bob_model.integrator):
 * automatic by default, the augmented Lagrangian when the constraints are redundant at the
 * start, else the R-matrix method. */
extern const bob_backend_ops bob_backend_natural;
/* The same solver with its integrator fixed: the R-matrix method in independent
 * coordinates, and the index-3 augmented Lagrangian with projections (ALI3-P), which needs
 * no independent coordinates and so passes singular positions and redundant constraints. */
extern const bob_backend_ops bob_backend_rmatrix;
extern const bob_backend_ops bob_backend_ali3p;
/* ALI3-P composed into a fourth-order method: each step of dt is three ALI3-P steps of
 * g1 dt, g2 dt, g1 dt, g1 = 1 / (2 - 2^(1/3)), g2 = 1 - 2 g1 < 0 (the "triple jump");
 * three times the cost of a step (sim/natural/ali3p.c). */
extern const bob_backend_ops bob_backend_ali3p4;

/* The backend called name ("natural", "rmatrix", "ali3p", "ali3p4", "ode"), or NULL. */
const bob_backend_ops *bob_backend_find(const char *name);

#ifdef __cplusplus
}
#endif

#endif
