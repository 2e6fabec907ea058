/* bobsim: one simulation run, from the initial state to the measurements, on any backend. */
#ifndef BOB_RUN_H
#define BOB_RUN_H

#include "backend.h"
#include "measure.h"
#include "model.h"

#include <signal.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The most samples a run keeps whole states of (keep_states), and the most numbers they
 * hold (4 per point and sample: 2^25 doubles, 256 MiB). */
#define BOB_MAX_KEPT_STATES 200000
#define BOB_MAX_KEPT_VALUES (1L << 25)

typedef enum bob_start {
    BOB_START_AUTO = 0,    /* static equilibrium if the model has a spring, else as assembled */
    BOB_START_EQUILIBRIUM, /* static equilibrium under gravity and springs */
    BOB_START_ASSEMBLED,   /* the nearest consistent configuration to the drawing, at rest */
} bob_start;

typedef struct bob_run_options {
    const bob_backend_ops *backend; /* default: natural */
    double dt;                      /* s (requested; see bob_run.dt) */
    int revolutions;                /* crank revolutions simulated, with a driver */
    double duration;                /* s, without a driver */
    bob_start start;
    const bob_initial *initial; /* NULL: the start state as start says; else the run starts
                                   from this state at t = 0 (e.g. a periodic state) */
    double s_eq;       /* with initial: the static shock length d(t) is measured from (m) */
    int steady;        /* 1: the periodic steady state by shooting instead of the revolutions */
    double steady_tol; /* shooting: largest residual of the period map, relative to
                          the motion over a period (-) */
    int steady_max_periods; /* shooting: most periods integrated before giving up */
    double match_cadence;   /* free-running steady state (a chain constraint): 0, the
                               period is an unknown (the cadence an output); > 0 (rpm), the
                               mean cadence is this and the grade is solved for instead */
    int keep_states;        /* 1: keep every step's point positions and velocities
                               (bob_run.states); at most BOB_MAX_KEPT_STATES samples
                               and BOB_MAX_KEPT_VALUES numbers */
} bob_run_options;

bob_run_options bob_default_run_options(void);

/* The free-running variant's periodic steady state (a chain constraint, a free crank),
 * over its period, one crank revolution (docs/free-running.md). */
typedef struct bob_free_metrics {
    int known;                   /* 1 for a free-running steady state */
    double period;               /* s: one crank revolution (the shooting's unknown, or set
                                    by match_cadence) */
    double cadence;              /* rpm: 60 / period */
    double grade;                /* %: the grade (solved for with match_cadence) */
    double mean_speed;           /* m/s: the first hub's distance over the period / period */
    double speed_min, speed_max; /* m/s: the centre of mass's forward speed within the
                                    period (the hubs' differ by the frame's pitching) */
    double crank_min, crank_max; /* rpm: the crank's speed within the period */
    double speed_fluctuation;    /* (max - min) / mean of the speed (-) */
    double cadence_fluctuation;  /* (max - min) / mean of the crank's speed (-) */
    double tension_mean, tension_min, tension_max; /* N: the chain's tension */
    int slack_samples;                /* samples of the period where the chain was slack or its
                                         tension negative */
    double rider_power;               /* W: the rider's work over the period / period */
    double damper_power;              /* W: all dampers' */
    double drag_power, rolling_power; /* W (>= 0): taken by the resistances */
    double damper_share;              /* damper_power / rider_power (-) */
} bob_free_metrics;

typedef struct bob_run {
    double dt;         /* s actually used: a revolution is a whole number of steps */
    int steps_per_rev; /* 0 without a driver */
    int nsamples;      /* steps + 1 */
    bob_sample *samples;
    bob_initial initial;     /* the start state (steady: the periodic state at t = 0) */
    bob_initial equilibrium; /* the static equilibrium (or assembly) the run began from */
    double s_eq;             /* static length of the measured spring-damper (m) */
    bob_metrics metrics;     /* over the last revolution (zero without driver or shock) */
    double speed;            /* mean forward speed of the first wheel's hub, last rev (m/s) */
    double implied_speed;    /* driver speed x gear ratio x wheel radius (m/s), 0 if none */
    double max_violation;    /* over the run */
    double energy_error;     /* J: max |E(t) - E(0) - work in + dissipated| */
    double work_scale;       /* J: the largest of the work terms, to judge energy_error by */
    double min_wheel_load;   /* N: the smallest normal force of the road on a wheel over the
                                run; negative: the road had to pull (the wheel would lift
                                off); NAN when the backend does not report it */
    int min_wheel;           /* the wheel it was on, -1 */
    double min_wheel_t;      /* s: when */
    bob_solver_stats stats;
    double wall_seconds;           /* integration only */
    double *final_pos, *final_vel; /* 2 npoints each: the state after the last step */
    double *states; /* with keep_states: nsamples x 4 npoints, each sample's positions
                       (2 npoints) then velocities (2 npoints); NULL otherwise */
    /* with steady: the shooting's account (the samples are the periodic revolution) */
    int steady_periods;     /* periods integrated, the accepted one included */
    double steady_residual; /* residual of the period map at the accepted state (-) */
    double steady_seconds;  /* wall time of the whole shooting (s) */
    bob_free_metrics free;  /* the free-running variant's steady state (known 0 otherwise) */
} bob_run;

/* The free-running metrics (r->free) and the measurements (r->metrics, r->speed) of the
 * last crank revolution of a run of a free-running model (r->steps_per_rev becomes its
 * steps). BOB_ERR_DIVERGED when the crank did not turn once. */
bob_status bob_run_free_revolution(const bob_model *m, bob_run *r, bob_error *err);

/* Runs m (may be updated: sag lengths resolve to free lengths) and measures.
 *
 * Periodic steady state (opt->steady). A bike pedalled at constant cadence is periodic in
 * time with the crank's period T; its steady motion is the fixed point x = P(x) of the
 * period map P, which integrates the independent state x = (z, z') of the
 * natural-coordinate formulation over one period on the chosen backend. Shooting solves
 * P(x) - x = 0 by Newton's method: the first Jacobian is the monodromy of the system
 * linearized at the start state (exp(A T), A = [[0, I], [K, C]]), later ones Broyden
 * updates from the periods already run. Each iteration integrates one period from the
 * consistent state that the position and velocity problems give for x; the state is
 * accepted when |P(x) - x| is within steady_tol of the motion's size over the period
 * (for each component of z and z': its range over the period), and its period is
 * measured as the revolution. On the natural solver's fast path (bob_natural_set_path,
 * the default) the first period starts from the periodic response of the reduced
 * dynamics linearized at the static equilibrium (harmonic balance on the linear system,
 * the forcing sampled 24 times a period) and the first Jacobian is the monodromy of the
 * trapezoidal rule's own variational equation along that period; on the reference path
 * it starts from static equilibrium, so that the first iteration is the study's first
 * revolution. A period that fails from a Newton iterate (a full step can throw the state
 * into a bumper) is run again from the step halved back, up to 10 times. When Newton
 * fails, or converges to an unstable orbit (multipliers, the eigenvalues of Broyden's
 * approximation of the monodromy, beyond 1.02 in modulus: with the bumpers a lightly
 * damped shock can have several periodic motions), the shooting integrates on from the
 * end of the first period, period after period, to the orbit the bike settles to, within
 * 2 steady_max_periods periods in all; otherwise BOB_ERR_DIVERGED, "no periodic steady
 * state found". */
bob_status bob_simulate(bob_model *m, const bob_run_options *opt, bob_run *out, bob_error *err);

/* The measured spring-damper's stroke over a run: the shortest and longest length it
 * reached (every sample, the start's transient included) against its range [length_min,
 * length_max], and how far beyond (0 inside). known 0: the model has no shock or its
 * shock no range. */
typedef struct bob_stroke {
    int known;
    double min, max;             /* m: reached */
    double range_min, range_max; /* m: the shock's fully compressed and extended lengths
                                    (0: that end not given) */
    double below, above;         /* m beyond: range_min - min, max - range_max (>= 0) */
} bob_stroke;

bob_stroke bob_run_stroke(const bob_model *m, const bob_run *r);

/* Checks opt's step and step count for m (the limits of bob_simulate's revolutions or
 * duration, BOB_MAX_STEPS) without running anything: BOB_OK or BOB_ERR_INPUT with the
 * message bob_simulate would give. For a command that runs several runs, before the
 * first. */
bob_status bob_run_check_steps(const bob_model *m, const bob_run_options *opt, bob_error *err);

/* Interruption. flag (a signal handler's, process-wide; NULL: none, the default) is read
 * before every step of bob_simulate (the steady state's shooting included) and of
 * bob_benchmark_run: once it is non-zero they stop and return BOB_INTERRUPTED_INT when it
 * holds SIGINT's number, else BOB_INTERRUPTED_TERM, with "interrupted at t = ..." in the
 * error. */
void bob_set_interrupt_flag(const volatile sig_atomic_t *flag);
/* 0, or the status an interrupted run returns now (err gets the message at time t). */
bob_status bob_check_interrupt(const bob_model *m, double t, bob_error *err);
void bob_run_free(bob_run *r);

#ifdef __cplusplus
}
#endif

#endif
