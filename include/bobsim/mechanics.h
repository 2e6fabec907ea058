/* bobsim: mechanics shared by both backends and by the measurements.
 *
 * Everything here works on the solver-independent state: the global positions and
 * velocities of the model's points (2 numbers each, point p at [2p], [2p + 1]). A
 * backend reports that state; the force elements (gravity, spring-dampers, pedalling
 * torques, the chain force) are evaluated here once, as loads on bodies, and each
 * backend applies them in its own way; energies and powers are measured here too, so
 * that comparing backends compares their dynamics and not two implementations of the
 * same force law.
 */
#ifndef BOB_MECHANICS_H
#define BOB_MECHANICS_H

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Pose of a body: global = origin + rot * local, rot = [[c, -s], [s, c]]. */
typedef struct bob_pose {
    double origin[2]; /* m */
    double c, s;      /* cosine and sine of the body's rotation (-) */
} bob_pose;

/* The force element a load comes from. */
typedef enum bob_load_kind {
    BOB_LOAD_GRAVITY = 0, /* a body's weight (element: the body) */
    BOB_LOAD_SPRING,      /* a spring-damper's pull at one of its points (element: the spring) */
    BOB_LOAD_TORQUE,      /* a pedalling torque or its reaction (element: the torque) */
    BOB_LOAD_CHAIN,       /* the chain's pull on the ring or the cog (element: the chain) */
    BOB_LOAD_DRAG,        /* the aerodynamic drag (element: its body) */
    BOB_LOAD_ROLLING,     /* a wheel's rolling resistance (element: the wheel) */
} bob_load_kind;

/* A load on one body: force f applied at the global point p, plus a pure torque. */
typedef struct bob_load {
    int body;
    bob_load_kind kind; /* the element it comes from, for the excitation's bookkeeping */
    int element;        /* index of that element in its array of the model */
    double p[2];        /* application point, global (m) */
    double f[2];        /* force (N) */
    double torque;      /* N m, counter-clockwise */
} bob_load;

/* Which force elements to include. */
typedef enum bob_load_set {
    BOB_LOADS_ALL = 0,     /* the dynamics */
    BOB_LOADS_STATIC = 1,  /* gravity and springs only: the rider at rest, no pedalling */
    BOB_LOADS_PASSIVE = 2, /* gravity, springs and dampers: no pedalling */
} bob_load_set;

bob_pose bob_body_pose(const bob_model *m, int body, const double *pos);
void bob_pose_apply(const bob_pose *pose, const double local[2], double global[2]);

/* Angular velocity of a body (rad/s, counter-clockwise) from its basis points. */
double bob_body_omega(const bob_model *m, int body, const double *pos, const double *vel);

/* Velocity (m/s) of the body-fixed material point now at global position p. */
void bob_body_point_velocity(const bob_model *m, int body, const double *pos, const double *vel,
                             const double p[2], double v[2]);

/* Upper common tangent of two circles (centres c1, c2; radii r1, r2): tangent points
 * t1 on circle 1, t2 on circle 2. Returns 0 if the circles overlap too much for one. */
int bob_upper_tangent(const double c1[2], double r1, const double c2[2], double r2, double t1[2],
                      double t2[2]);

/* Torque (N m, counter-clockwise) of chain k's pull on the cog's body about the cog
 * centre at time t; 0 when there is no upper run. */
double bob_chain_cog_torque(const bob_model *m, int k, const double *pos, double t);

/* Pedalling torque k's magnitude (N m) now: of time for a torque without an angle
 * coordinate, else of the crank's current angle (and rate) read from the point state. */
double bob_torque_now(const bob_model *m, int k, const double *pos, const double *vel, double t);

/* The crank angle theta (rad, in (-pi, pi] less the origin, from the first torque with an
 * angle coordinate: the free-running rider) and its rate (rad/s, in *rate if not NULL);
 * NAN without such a torque. */
double bob_crank_angle(const bob_model *m, const double *pos, const double *vel, double *rate);

/* Upper bound on the number of loads bob_loads_eval writes. */
int bob_loads_max(const bob_model *m);

/* Evaluates the force elements at time t into loads[], returns their count. The
 * resistances (bob_resistance) are in BOB_LOADS_ALL: the drag always, the rolling
 * resistance only through bob_loads_eval_rolling, which knows the wheels' loads. */
int bob_loads_eval(const bob_model *m, const double *pos, const double *vel, double t,
                   bob_load_set set, bob_load *loads);

/* bob_loads_eval with the road's normal load on each wheel (N, > 0 pushing; the
 * backend's, per wheel; NULL: no rolling resistance), for the rolling resistance. */
int bob_loads_eval_rolling(const bob_model *m, const double *pos, const double *vel, double t,
                           bob_load_set set, const double *wheel_load, bob_load *loads);

/* The power (W, <= 0: what they take from the motion) of the aerodynamic drag and of the
 * rolling resistance (wheel_load as above; NULL: 0) in a state. */
void bob_resistance_power(const bob_model *m, const double *pos, const double *vel,
                          const double *wheel_load, double *drag, double *rolling);

/* Length (m) and rate of change (m/s) of spring k. */
void bob_spring_state(const bob_model *m, int k, const double *pos, const double *vel,
                      double *length, double *rate);

/* Kinetic energy (J) of body b for point velocities vel at positions pos. */
double bob_body_kinetic(const bob_model *m, int b, const double *pos, const double *vel);

/* The centre of mass of the whole model (m) at positions pos; returns the total mass (kg). */
double bob_model_com(const bob_model *m, const double *pos, double com[2]);

/* Energies (J) and powers (W) of a state. */
typedef struct bob_energy {
    double kinetic;       /* J */
    double gravity;       /* J: potential energy of gravity */
    double spring;        /* J: elastic energy of the springs */
    double damper_power;  /* W: dissipated by the dampers, >= 0 */
    double applied_power; /* W: delivered by pedalling torques and the chain force */
} bob_energy;

bob_energy bob_energy_eval(const bob_model *m, const double *pos, const double *vel, double t);

#ifdef __cplusplus
}
#endif

#endif
