/* bobsim: the measurements of the study, defined once for both backends.
 *
 * d(t) = s(t) - s_eq, the measured spring-damper's length minus its static-equilibrium
 * length (negative: compression). Over the last crank revolution:
 *   mean       mean of d (m)
 *   amplitude  (max d - min d) / 2 (m)
 *   phase lag  lag of the fundamental of the forcing cycle (the 2-theta harmonic) of x
 *              behind that of the pedalling torque, with x = d when the mean is an
 *              extension and x = -d when it is a compression. Reported two ways: in
 *              degrees of the forcing cycle (a slow, spring-dominated response reads
 *              ~0 deg, resonance ~90 deg, a mass-dominated one ~180 deg), and in crank
 *              degrees, the same lag divided by the harmonic (half of it for 2-theta)
 *   power      mean of c (ds/dt)^2 (W)
 */
#ifndef BOB_MEASURE_H
#define BOB_MEASURE_H

#ifdef __cplusplus
extern "C" {
#endif

/* One recorded instant. */
typedef struct bob_sample {
    double t;             /* s */
    double phase;         /* forcing phase psi = theta0 + omega t (rad) */
    double s;             /* measured spring-damper length (m) */
    double sd;            /* its rate (m/s) */
    double damper_power;  /* c sd^2 of all dampers (W) */
    double violation;     /* backend's constraint residual */
    double energy;        /* kinetic + gravity + spring energy (J) */
    double applied_power; /* pedalling torques and chain (W) */
    double driver_power;  /* rheonomic constraints (W) */
    double hub_x;         /* x of the first wheel's hub (m), 0 without wheels */
    double gear_torque;   /* reaction torque of the first gear relation on its wheel (N m,
                             counter-clockwise; NAN: no gear, or the backend does not say) */
    double chain_torque;  /* torque of the chain's pull on the cog's body about the cog
                             centre (N m, counter-clockwise; 0 without a chain) */
    /* the free-running variant (docs/free-running.md) */
    double chain_tension; /* N: a chain constraint's tension (> 0 pulling; NAN: no chain
                             constraint, or the backend does not say) */
    int chain_slack;      /* 1: the freewheeling chain is slack (the cog overruns) */
    double drag_power;    /* W (<= 0): the aerodynamic drag's power */
    double rolling_power; /* W (<= 0): the rolling resistance's */
    double crank_angle;   /* rad: theta of a torque that follows the crank, in (-pi, pi]
                             (NAN without one) */
    double crank_rate;    /* rad/s: its rate */
    double speed;         /* m/s: the first wheel's hub's forward speed (0 without wheels) */
    double com_speed;     /* m/s: the forward speed of the whole model's centre of mass */
} bob_sample;

typedef struct bob_metrics {
    double mean;                /* m */
    double amplitude;           /* m */
    double phase_lag_deg;       /* deg of the forcing cycle, in (-180, 180] */
    double phase_lag_crank_deg; /* the same lag in crank degrees: phase_lag_deg / harmonic */
    double damper_power;        /* W: of the measured damper */
    double min, max;            /* of d (m) */
} bob_metrics;

/* Measures samples[first .. first + count - 1] (one revolution, uniformly spaced in
 * time, the sample at first + count excluded) with static length s_eq (m), damping c
 * (N s/m) and forcing harmonic k (2 for the study). */
bob_metrics bob_measure(const bob_sample *samples, int first, int count, double s_eq,
                        double damping, int harmonic);

#ifdef __cplusplus
}
#endif

#endif
