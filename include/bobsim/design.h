/* bobsim: the bike-design problem, on the generic optimization engine (optimize.h).
 *
 * A bike-design problem (bob_design) over a model file: the design variables are the
 * file's parameters with bounds (min and max), the objective the damper power of the
 * last crank revolution (bob_simulate), and the constraints what a frame designer
 * insists on, each evaluated and reported by name:
 *   stroke_assembles  the linkage assembles at every shock length of the stroke
 *                     (kinematic sweep from the sag length to both ends of the stroke):
 *                     the share of the sweep's lengths that do not assemble, so a stroke
 *                     that assembles only in part is infeasible (its message names the
 *                     lengths); checked whenever the model has a shock and a stroke,
 *                     whether or not the initial design assembles over all of it
 *   branch            the joints' orientations at sag are those of the initial design
 *                     (no flip to another assembly branch)
 *   leverage_min      the leverage ratio (wheel travel per shock travel) over the stroke
 *                     stays above the initial design's lowest less lever_tol (25 %): no
 *                     toggle, no sign change
 *   leverage_max      ... and below its highest plus lever_tol: no lock-up
 *   wheelbase         at sag, within geometry_tol of the initial design's
 *   bb_height         bottom-bracket height at sag, within geometry_tol of the initial's
 *   shock_at_sag      the static shock length within the stroke
 *   shock_in_motion   the shock length during the whole run within the stroke
 *   suspension_mass   the mass of the suspension links within mass_tol (relative) of
 *                     the initial design's
 *   wheel_travel      the rear wheel's travel over the stroke within travel_tol
 *                     (relative) of the initial design's
 *   regressive_leverage  the leverage ratio does not rise with travel (by more than
 *                     2 % of its lowest value between sweep positions), unless the
 *                     initial design's already does: a wheel rate that does not soften
 *                     as the wheel goes up
 * A constraint the model cannot have (no wheels, no chain, no stroke) is left out; so are
 * leverage_min / _max, wheel_travel and regressive_leverage when the initial design does
 * not assemble over the whole stroke with one sign of the leverage ratio (they compare
 * with its stroke).
 *
 * The bike's geometry (reference points, wheel travel, leverage ratio) is bike.h.
 */
#ifndef BOB_DESIGN_H
#define BOB_DESIGN_H

#include "bike.h"
#include "model_file.h"
#include "optimize.h"

#ifdef __cplusplus
extern "C" {
#endif

/* m: the unit of the constraints shock_at_sag and shock_in_motion (the distance beyond
 * the stroke divided by it, <= 0 inside) */
#define BOB_DESIGN_STROKE_SCALE 0.01

/* The extra quantities the bike problem reports, in this order. */
enum {
    BOB_X_MEAN = 0,   /* mean of d over the last revolution (m) */
    BOB_X_AMPLITUDE,  /* (m) */
    BOB_X_PHASE,      /* phase lag (deg) */
    BOB_X_MASS,       /* suspension-link mass (kg) */
    BOB_X_WHEELBASE,  /* at sag (m) */
    BOB_X_BB_HEIGHT,  /* at sag (m) */
    BOB_X_S_EQ,       /* static shock length (m) */
    BOB_X_LEVERAGE,   /* leverage ratio at sag (-) */
    BOB_X_S_MIN,      /* shortest shock length during the run (m) */
    BOB_X_S_MAX,      /* longest (m) */
    BOB_X_ANTI_SQUAT, /* anti-squat at the static shock length (%, bike.h) */
    BOB_X_COUNT
};

typedef struct bob_design_options {
    int hold_driver;  /* -1 as the file says, 0 moving legs, 1 fixed legs */
    int gear_angles;  /* -1 as the file says, 0 relative, 1 absolute angles */
    int theta_origin; /* -1 as the file says, 0 top, 1 horizontal (bob_theta_origin) */
    double cadence_rpm, torque, grade_percent; /* operating conditions; NAN: as the file */
    const bob_override *fixed;                 /* parameters set for the whole run, not varied (the
                                                  optimum file is written with them); may be NULL */
    int nfixed;                                /* at most 32 */
    const char *backend;                       /* "natural" (default), "ode" */
    double dt;                                 /* s (bob_default_run_options: 0.005) */
    int revolutions;                           /* 4 (with steady 0) */
    int steady;                    /* 1: each evaluation on the periodic steady state (default) */
    const char *vars;              /* comma-separated parameter names; NULL: the parameters the
                                      file marks `design: true` */
    const char *mass_bodies;       /* comma-separated body names; NULL: rear_triangle,
                                      chain_stay, rocker, swing_arm (those present) */
    double geometry_tol;           /* m: wheelbase and BB height tolerance (0.010) */
    double mass_tol;               /* relative suspension-mass tolerance (0.03) */
    double travel_tol;             /* relative rear-wheel travel tolerance (0.05) */
    double lever_tol;              /* relative widening of the initial design's leverage-ratio
                                      range the design may use (0.25) */
    double stroke_min, stroke_max; /* m; NAN: parameters shock_length_min / _max if the
                                      file has them, else no stroke */
    int sweep_points;              /* shock lengths in the stroke sweep (21) */
    int screen; /* 1: a design that already violates a constraint known before the run (the
                   stroke sweep's: stroke_assembles, leverage_min / _max, wheel_travel,
                   regressive_leverage; suspension_mass) by more than 1e-6 is not simulated:
                   it is returned as a success with a NAN objective, NAN for the constraints
                   that need the run and a message "screened: NAME violated before the
                   run" (for maps of the design space, where an infeasible design's power
                   is not needed; never for the optimizer, whose penalty needs it). 0
                   (default): every design is simulated */
} bob_design_options;

bob_design_options bob_default_design_options(void);

typedef struct bob_design bob_design;

/* Loads path, picks the variables and evaluates nothing yet. */
bob_status bob_design_create(const char *path, const bob_design_options *o, bob_design **out,
                             bob_error *err);
void bob_design_free(bob_design *d);

/* The problem (valid while d lives); its evaluate may be called directly. */
const bob_opt_problem *bob_design_problem(const bob_design *d);

/* Writes a copy of the model file with the variables' `value:` set to x, through a
 * temporary file renamed into place, and checks that it loads again; comment (may be
 * NULL) is written at its top. */
bob_status bob_design_write(const bob_design *d, const double *x, const char *path,
                            const char *comment, bob_error *err);

#ifdef __cplusplus
}
#endif

#endif
