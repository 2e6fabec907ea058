/* bobsim: the same model on both backends over a list of steps, side by side.
 *
 * For every backend (natural, ode) and every step, one bob_simulate run from the same
 * initial state (the natural solver's static equilibrium), measured by the same code
 * (include/bobsim/measure.h). A free-running model (a chain constraint, a free crank)
 * has no driver: each run is measured over its last crank revolution (bob_run_free_revolution,
 * the same time interval for all runs from the same start) and its mean speed, cadence,
 * chain tension and damper power set against the reference's; with run.steady the
 * reference is the natural solver's periodic orbit (shooting with the period unknown) and
 * the other engines' steady state is the long-time limit of their run from it. The reference for
 * every difference is the natural-coordinate solver at the smallest step given. The s(theta) curves
 * are compared over the last crank revolution (the whole run without a driver): each run's samples
 * against the reference interpolated in time (cubic Hermite on s and ds/dt, so the runs' different
 * sampling does not count as a difference).
 */
#ifndef BOB_COMPARE_H
#define BOB_COMPARE_H

#include "run.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BOB_COMPARE_MAX_STEPS 16
#define BOB_COMPARE_MAX_BACKENDS 4

typedef struct bob_compare_options {
    const double *dts; /* steps to run (s), at most BOB_COMPARE_MAX_STEPS */
    int ndts;
    bob_run_options run; /* revolutions, duration, start; backend and dt are set per run */
    /* the backends to run, in this order (NULL or 0: natural and ode); natural is added
     * first when missing, since its run at the smallest step is the reference */
    const bob_backend_ops *const *backends;
    int nbackends;
} bob_compare_options;

bob_compare_options bob_default_compare_options(void);

/* One (backend, step) run. */
typedef struct bob_compare_row {
    const char *backend; /* "natural" or "ode" */
    double dt_requested; /* s */
    double dt;           /* s actually used (whole steps per revolution) */
    bob_status status;   /* BOB_OK, or why the run failed (then only error is set) */
    char error[BOB_MSG_MAX];
    bob_metrics metrics;  /* of the last revolution */
    long steps;           /* integration steps */
    double sim_seconds;   /* simulated time (s) */
    double wall_seconds;  /* integration wall time (s) */
    double wall_per_sim;  /* wall seconds per simulated second (-) */
    double max_violation; /* largest constraint residual over the run (m) */
    double energy_error;  /* J: energy balance error over the run */
    double work_scale;    /* J: the largest work term, to judge energy_error by */
    double power_error;   /* damper power relative to the reference's, minus 1 (-) */
    double s_max_diff;    /* m: max |s - s_ref| over the compared interval */
    double s_rms_diff;    /* m: RMS of s - s_ref over the compared interval */
    double pos_max_diff;  /* m: without a shock, the largest distance of any point from its
                             place in the reference run over the compared interval */
    double pos_rms_diff;  /* m: the same, RMS over the points and samples */
    double driver_power;  /* W: mean power of the rheonomic constraints, last revolution */
    bob_stroke stroke;    /* the shock's lengths reached against its stroke */
    /* the free-running variant: the last crank revolution (of the run, or of the steady
     * state), and its differences from the reference's */
    bob_free_metrics free;
    double speed_error;   /* mean speed relative to the reference's, minus 1 (-) */
    double tension_error; /* mean chain tension relative to the reference's, minus 1 (-) */
    double cadence_error; /* mean cadence (60 / the revolution's time) the same way (-) */
} bob_compare_row;

typedef struct bob_compare {
    int nrows;
    bob_compare_row *rows; /* each backend at each step, backend by backend */
    int nbackends;         /* rows are nbackends blocks of nrows / nbackends steps */
    int reference;         /* index of the reference row */
    int has_shock;         /* the model has a measured spring-damper */
    int has_driver;        /* the model has a driver (revolutions) */
    int free_running;      /* the free-running variant (a chain constraint, no driver): the
                              rows' free metrics are of each run's last crank revolution */
} bob_compare;

/* Runs m (sag lengths may resolve to free lengths) on both backends at every step. A
 * failing non-reference run is a row with its status and message; a failing reference
 * run (or bad options) is an error. */
bob_status bob_compare_run(bob_model *m, const bob_compare_options *opt, bob_compare *out,
                           bob_error *err);
void bob_compare_free(bob_compare *c);

/* Difference of run a's s(t) from ref's over [t0, t1] (s): max and RMS of
 * s_a(t_i) - s_ref(t_i) over a's samples in the interval, s_ref interpolated by cubic
 * Hermite on s and ds/dt. Both runs must cover the interval. */
void bob_curve_difference(const bob_run *a, const bob_run *ref, double t0, double t1,
                          double *max_diff, double *rms_diff);

/* Mean driver power (W) of run r over [t0, t1] by the trapezoidal rule. */
double bob_run_mean_driver_power(const bob_run *r, double t0, double t1);

#ifdef __cplusplus
}
#endif

#endif
