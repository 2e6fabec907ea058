/* bobsim: the options every command that runs a model shares (tools/run_opts.c).
 *
 * One set, parsed and applied in one place: --legs, --gear, --theta-origin, --cadence,
 * --torque, --grade, --param, --backend, --dt, --revolutions, --duration, --start, --steady
 * and --steady-tol, --quiet, and the backends' settings (--ode-..., --mujoco-..., --export-mjcf). A
 * command's own loop offers each argument to bob_run_opts_parse first. */
#ifndef BOB_RUN_OPTS_H
#define BOB_RUN_OPTS_H

#include "model_file.h"
#include "opt_table.h"
#include "run.h"

#include <stdio.h>

#define BOB_RUN_OPTS_MAX_PARAMS 32

/* Groups of the common options, for a command that does not use some: it sets them in
 * bob_run_opts.unused (and says why in unused_why), and those options are then refused
 * (exit 2, with the reason) and left out of its --help, never accepted and ignored. The
 * model's options (--legs, --gear, --cadence, --torque, --grade, --param) are always used. */
enum {
    BOB_RO_ENGINE = 1 << 0,     /* --backend, --dt and the engines' settings --ode-*, --mujoco-* */
    BOB_RO_TIME = 1 << 1,       /* --revolutions, --duration, --start */
    BOB_RO_STEADY = 1 << 2,     /* --steady */
    BOB_RO_STEADY_TOL = 1 << 3, /* --steady-tol */
    BOB_RO_EXPORT = 1 << 4,     /* --export-mjcf */
    BOB_RO_QUIET = 1 << 5,      /* --quiet */
    BOB_RO_NO_RUN = BOB_RO_ENGINE | BOB_RO_TIME | BOB_RO_STEADY | BOB_RO_STEADY_TOL |
                    BOB_RO_EXPORT | BOB_RO_QUIET, /* a command that runs nothing */
};

typedef struct bob_run_opts {
    const char *model;             /* the model file (the first plain argument) */
    const char *legs;              /* "fixed", "moving" or NULL: as the file says */
    int gear;                      /* -1 as the model file says, 0 relative, 1 absolute */
    int theta_origin;              /* -1 as the model file says, 0 top, 1 horizontal */
    const char *backend;           /* NULL: natural */
    double cadence, torque, grade; /* rpm, N m, %; NAN: as the model says */
    int revolutions;               /* crank revolutions of a run (4) */
    double dt, duration;           /* s; dt NAN: the backend's default */
    int revolutions_given;         /* 1: --revolutions was given (a turning driver needs it) */
    int duration_given;            /* 1: --duration was given (only without a turning driver) */
    bob_start start;
    int steady;         /* --steady: the periodic steady state */
    double steady_tol;  /* --steady-tol (-) */
    int quiet;          /* --quiet: no progress on stderr (the ensembles print it) */
    const char *csv;    /* the command's --csv output (each command parses its own) */
    const char *states; /* simulate --states: the full state at every step, CSV */
    int excitation;     /* simulate, modes --excitation: the excitation's shares */
    bob_override params[BOB_RUN_OPTS_MAX_PARAMS];
    char param_names[BOB_RUN_OPTS_MAX_PARAMS][BOB_NAME_MAX];
    int nparams;
    unsigned unused;        /* BOB_RO_* groups the command does not use (refused) */
    const char *command;    /* the command's name, for the refusal */
    const char *unused_why; /* why, e.g. "it runs nothing: it draws the static equilibrium" */
} bob_run_opts;

/* Entries of an option table (opt_table.h) that every command taking them shares: --gear
 * relative|absolute and --theta-origin top|horizontal (0 or 1 into *to), --dt S (s, in
 * [BOB_MIN_DT, BOB_MAX_DT]; *given set when seen, may be NULL). */
bob_opt bob_run_opt_gear(int *to);
bob_opt bob_run_opt_theta_origin(int *to);
bob_opt bob_run_opt_dt(double *to, int *given);

/* Defaults: everything as the model file says. */
void bob_run_opts_init(bob_run_opts *o);

/* Offers argv[*i] (and the value after it) to the common options. Returns 1 when it was
 * one (and *i is on its last word), 0 when it is not, or a non-zero exit status (2,
 * after printing why) when it is one with a bad value; 1 is never an error. */
int bob_run_opts_parse(bob_run_opts *o, int argc, char **argv, int *i, int *status);

/* The help text of the common options, for a command's --help; _for leaves out the
 * groups in unused (BOB_RO_*). */
void bob_run_opts_help(FILE *to);
void bob_run_opts_help_for(FILE *to, unsigned unused);

/* Loads the model with the options applied (legs, gear, parameters, cadence, torque,
 * grade); prints why not and returns the status. */
int bob_run_opts_load(const bob_run_opts *o, bob_model **out);
/* The same without printing: err says why. */
int bob_run_opts_load_err(const bob_run_opts *o, bob_model **out, bob_error *err);

/* The run options asked for: step (the backend's default without --dt), revolutions,
 * duration, start, steady state, backend. */
bob_run_options bob_run_opts_run(const bob_run_opts *o);

/* The step (s): --dt, or the backend's default (5 ms natural, 1 ms ODE). */
double bob_run_opts_dt(const bob_run_opts *o);

/* Prints a warning on stderr when a run's shock left its stroke (bob_run_stroke): the
 * lengths reached against the range and by how much; context (may be "") prefixes it.
 * Returns 1 when it did. */
int bob_run_opts_stroke_warning(const bob_model *m, const bob_stroke *stroke, const char *context);

/* A sweep table's word for a stroke: "ok", "top +x.x" (mm beyond full extension),
 * "bottom +x.x" or both; "-" when the shock has no range. */
void bob_run_opts_stroke_word(const bob_stroke *st, char *out, size_t size);

#endif
