/* bobsim: the options every command that runs a model shares (see run_opts.h). */
#include "run_opts.h"

#include "bob_limits.h"
#include "cli.h"
#include "opt_table.h"
#include "mujoco_backend.h"
#include "mujoco_opts.h"
#include "ode_backend.h"
#include "ode_opts.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void bob_run_opts_init(bob_run_opts *o)
{
    memset(o, 0, sizeof *o);
    o->cadence = o->torque = o->grade = NAN;
    o->gear = -1;
    o->theta_origin = -1;
    o->revolutions = 4;
    o->dt = NAN;
    o->duration = 1.0;
    o->steady_tol = bob_default_run_options().steady_tol;
}

void bob_run_opts_help(FILE *to)
{
    bob_run_opts_help_for(to, 0);
}

void bob_run_opts_help_for(FILE *to, unsigned unused)
{
    fprintf(to,
            "  --legs fixed|moving   rider's legs fixed to the frame or pedalling (default:\n"
            "                        as the model file says)\n"
            "  --gear relative|absolute\n"
            "                        the gear relation between the rear wheel and the crank:\n"
            "                        relative angles (wheel to its carrier, crank to the\n"
            "                        frame) or absolute ones (both from the road); default:\n"
            "                        as the model file says\n"
            "  --theta-origin top|horizontal\n"
            "                        where the crank angle theta of the torque T0 (1 - cos 2\n"
            "                        theta) and of the fixed-leg pose is 0: the right crank at\n"
            "                        top dead centre, or horizontal and forward (the angle\n"
            "                        from the frame's x axis); default: as the model file says\n"
            "  --cadence RPM         crank speed, [%g, %g] rpm (of a free-running model: the\n"
            "                        steady state's mean cadence, the grade solved for it)\n"
            "  --torque NM           mean crank torque T0, [0, 1000] N m\n"
            "  --grade PERCENT       road grade, [-50, 50] %%\n"
            "  --param NAME=VALUE    set a parameter of the model file (repeatable)\n",
            BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM);
    if (!(unused & BOB_RO_ENGINE))
        fprintf(to,
                "  --backend NAME        natural (default: the R-matrix method, or ALI3-P where "
                "the\n"
                "                        constraints are redundant), rmatrix, ali3p, ali3p4 "
                "(ALI3-P\n"
                "                        composed to fourth order, three sub-steps a step), ode\n"
                "                        or mujoco\n"
                "  --dt S                time step, [%g, %g] s (default 0.005 natural, 0.001\n"
                "                        ode; rounded so that a revolution is a whole number of\n"
                "                        steps); a run has at most %ld steps\n",
                BOB_MIN_DT, BOB_MAX_DT, (long)BOB_MAX_STEPS);
    if (!(unused & BOB_RO_TIME))
        fprintf(to,
                "  --revolutions N       crank revolutions of a run, 1-%d (default 4)\n"
                "  --duration S          simulated time of a model without a turning driver,\n"
                "                        (0, %g] s (default 1 s)\n"
                "  --start equilibrium|assembled\n"
                "                        start from static equilibrium or as assembled "
                "(default:\n"
                "                        equilibrium when the model has a spring-damper)\n",
                BOB_MAX_REVOLUTIONS, BOB_MAX_DURATION);
    if (!(unused & BOB_RO_STEADY))
        fprintf(to, "  --steady              the periodic steady state (shooting on the period "
                    "map)\n"
                    "                        instead of the revolutions from equilibrium\n");
    if (!(unused & BOB_RO_STEADY_TOL))
        fprintf(to, "  --steady-tol X        shooting tolerance: residual of the period map "
                    "relative\n"
                    "                        to the motion over a period, (0, 0.1] (default "
                    "1e-3)\n");
    if (!(unused & BOB_RO_QUIET))
        fprintf(to, "  --quiet               no progress on stderr (sweep's and uq's; the other\n"
                    "                        commands print none)\n");
    if (!(unused & BOB_RO_ENGINE)) {
        bob_ode_cli_help(to);
        bob_mujoco_cli_help(to);
    }
    if (!(unused & BOB_RO_EXPORT)) bob_mujoco_cli_export_help(to);
}

/* The group of common option a (0 for the model's options and for what is not one). */
static unsigned group_of(const char *a)
{
    if (!strcmp(a, "--backend") || !strcmp(a, "--dt") || !strncmp(a, "--ode-", 6) ||
        !strncmp(a, "--mujoco-", 9))
        return BOB_RO_ENGINE;
    if (!strcmp(a, "--revolutions") || !strcmp(a, "--duration") || !strcmp(a, "--start"))
        return BOB_RO_TIME;
    if (!strcmp(a, "--steady")) return BOB_RO_STEADY;
    if (!strcmp(a, "--steady-tol")) return BOB_RO_STEADY_TOL;
    if (!strcmp(a, "--export-mjcf")) return BOB_RO_EXPORT;
    if (!strcmp(a, "--quiet")) return BOB_RO_QUIET;
    return 0;
}

bob_opt bob_run_opt_gear(int *to)
{
    return (bob_opt){.name = "--gear",
                     .kind = BOB_OPT_CHOICE,
                     .to = to,
                     .choices = "relative|absolute",
                     .bad = "--gear must be relative or absolute (is '{v}')"};
}

bob_opt bob_run_opt_theta_origin(int *to)
{
    return (bob_opt){.name = "--theta-origin",
                     .kind = BOB_OPT_CHOICE,
                     .to = to,
                     .choices = "top|horizontal",
                     .bad = "--theta-origin must be top or horizontal (is '{v}')"};
}

bob_opt bob_run_opt_dt(double *to, int *given)
{
    return (bob_opt){.name = "--dt",
                     .kind = BOB_OPT_NUMBER,
                     .to = to,
                     .lo = BOB_MIN_DT,
                     .hi = BOB_MAX_DT,
                     .given = given,
                     .bad = "--dt must be a number in [{lo}, {hi}] s (is '{v}')"};
}

static int run_backend(void *ctx, const char *name, const char *v)
{
    bob_run_opts *o = ctx;
    o->backend = v;
    return bob_cli_backend(v, name) ? 0 : 2;
}

static int run_start(void *ctx, const char *name, const char *v)
{
    (void)name;
    bob_run_opts *o = ctx;
    if (strcmp(v, "equilibrium") == 0)
        o->start = BOB_START_EQUILIBRIUM;
    else if (strcmp(v, "assembled") == 0)
        o->start = BOB_START_ASSEMBLED;
    else
        return bob_cli_fail(2, "--start must be equilibrium or assembled (is '%s')", v);
    return 0;
}

static int run_param(void *ctx, const char *name, const char *v)
{
    (void)name;
    bob_run_opts *o = ctx;
    const char *eq = strchr(v, '=');
    double value;
    if (!eq || eq == v || (size_t)(eq - v) >= BOB_NAME_MAX)
        return bob_cli_fail(2, "--param takes NAME=VALUE (is '%s')", v);
    if (o->nparams == BOB_RUN_OPTS_MAX_PARAMS)
        return bob_cli_fail(2, "at most %d --param options", BOB_RUN_OPTS_MAX_PARAMS);
    if (bob_cli_number(eq + 1, -INFINITY, INFINITY, &value))
        return bob_cli_fail(2, "--param %s: the value is not a number", v);
    char *pname = o->param_names[o->nparams];
    memcpy(pname, v, (size_t)(eq - v));
    pname[eq - v] = 0;
    o->params[o->nparams++] = (bob_override){pname, value};
    return 0;
}

int bob_run_opts_parse(bob_run_opts *o, int argc, char **argv, int *i, int *status)
{
    const char *a = argv[*i];
    *status = 0;
    if (group_of(a) & o->unused) {
        *status =
            bob_cli_fail(2, "%s does not use %s (%s)", o->command ? o->command : "this command", a,
                         o->unused_why ? o->unused_why : "see --help");
        return 1;
    }
    if (strcmp(a, "--quiet") == 0) {
        o->quiet = 1;
        return 1;
    }
    if (strcmp(a, "--steady") == 0) {
        o->steady = 1;
        return 1;
    }
    if (strncmp(a, "--mujoco-", 9) == 0 || strcmp(a, "--export-mjcf") == 0) {
        if (*i + 1 >= argc) {
            *status = bob_cli_fail(2, "option %s needs a value", a);
            return 1;
        }
        int mj = bob_mujoco_cli_arg(a, argv[*i + 1]);
        if (mj == 0) return 0;
        ++*i;
        if (mj < 0) *status = BOB_ERR_INPUT;
        return 1;
    }
    if (strncmp(a, "--ode-", 6) == 0) {
        if (*i + 1 >= argc) {
            *status = bob_cli_fail(2, "option %s needs a value", a);
            return 1;
        }
        int od = bob_ode_cli_arg(a, argv[*i + 1]);
        if (od == 0) return 0;
        ++*i;
        if (od < 0) *status = BOB_ERR_INPUT;
        return 1;
    }
    const bob_opt table[] = {
        {.name = "--legs",
         .kind = BOB_OPT_WORD,
         .to = &o->legs,
         .choices = "fixed|moving",
         .bad = "--legs must be fixed or moving (is '{v}')"},
        bob_run_opt_gear(&o->gear),
        bob_run_opt_theta_origin(&o->theta_origin),
        {.name = "--cadence",
         .kind = BOB_OPT_NUMBER,
         .to = &o->cadence,
         .lo = BOB_MIN_CADENCE_RPM,
         .hi = BOB_MAX_CADENCE_RPM,
         .bad = "--cadence must be a number in [{lo}, {hi}] rpm (is '{v}')"},
        {.name = "--torque",
         .kind = BOB_OPT_NUMBER,
         .to = &o->torque,
         .lo = 0,
         .hi = 1000,
         .bad = "--torque must be a number in [{lo}, {hi}] N m (is '{v}')"},
        {.name = "--grade",
         .kind = BOB_OPT_NUMBER,
         .to = &o->grade,
         .lo = -50,
         .hi = 50,
         .bad = "--grade must be a number in [{lo}, {hi}] % (is '{v}')"},
        {.name = "--revolutions",
         .kind = BOB_OPT_WHOLE,
         .to = &o->revolutions,
         .lo = 1,
         .hi = BOB_MAX_REVOLUTIONS,
         .given = &o->revolutions_given,
         .bad = "--revolutions must be a whole number from {lo} to {hi} (is '{v}')"},
        {.name = "--duration",
         .kind = BOB_OPT_NUMBER,
         .to = &o->duration,
         .lo = 1e-9,
         .hi = BOB_MAX_DURATION,
         .given = &o->duration_given,
         .bad = "--duration must be a number in (0, {hi}] s (is '{v}')"},
        bob_run_opt_dt(&o->dt, NULL),
        {.name = "--backend", .kind = BOB_OPT_CUSTOM, .custom = run_backend, .ctx = o},
        {.name = "--start", .kind = BOB_OPT_CUSTOM, .custom = run_start, .ctx = o},
        {.name = "--steady-tol",
         .kind = BOB_OPT_NUMBER,
         .to = &o->steady_tol,
         .lo = 1e-12,
         .hi = 0.1,
         .bad = "--steady-tol must be a number in (0, 0.1] (is '{v}')"},
        {.name = "--param", .kind = BOB_OPT_CUSTOM, .custom = run_param, .ctx = o},
    };
    return bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, i, status);
}

double bob_run_opts_dt(const bob_run_opts *o)
{
    if (!isnan(o->dt)) return o->dt;
    if (o->backend && strcmp(o->backend, "ode") == 0) return BOB_ODE_DEFAULT_DT;
    if (o->backend && strcmp(o->backend, "mujoco") == 0) return BOB_MUJOCO_DEFAULT_DT;
    return bob_default_run_options().dt;
}

bob_run_options bob_run_opts_run(const bob_run_opts *o)
{
    bob_run_options r = bob_default_run_options();
    r.dt = bob_run_opts_dt(o);
    r.revolutions = o->revolutions;
    r.duration = o->duration;
    r.start = o->start;
    r.steady = o->steady;
    r.steady_tol = o->steady_tol;
    /* a free-running model's --cadence: its steady state's mean cadence (the grade solved) */
    if (isfinite(o->cadence)) r.match_cadence = o->cadence;
    if (o->backend) r.backend = bob_backend_find(o->backend);
    return r;
}

int bob_run_opts_load_err(const bob_run_opts *o, bob_model **out, bob_error *err)
{
    bob_load_options lo = bob_default_load_options();
    lo.overrides = o->params;
    lo.noverrides = o->nparams;
    if (o->legs) lo.hold_driver = strcmp(o->legs, "fixed") == 0;
    lo.gear_angles = o->gear;
    lo.theta_origin = o->theta_origin;
    bob_status st = bob_model_load(o->model, &lo, out, err);
    if (st != BOB_OK) return st;
    /* a free crank has no cadence to set: --cadence is the steady state's mean cadence,
     * at which the grade is solved for (bob_run_options.match_cadence) */
    int free_crank = bob_model_free_running(*out) && !(*out)->ndrivers;
    if (free_crank && isfinite(o->cadence) && !o->steady) {
        snprintf(err->msg, sizeof err->msg,
                 "%s: --cadence of a free-running model (no driver) is the mean cadence of its "
                 "steady state, at which the grade is solved for: it needs --steady",
                 o->model);
        bob_model_free(*out);
        *out = NULL;
        return BOB_ERR_INPUT;
    }
    if (free_crank && isfinite(o->cadence) &&
        !(o->cadence >= BOB_MIN_CADENCE_RPM && o->cadence <= BOB_MAX_CADENCE_RPM)) {
        snprintf(err->msg, sizeof err->msg, "%s: --cadence must be in [%g, %g] rpm (is %g)",
                 o->model, BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM, o->cadence);
        bob_model_free(*out);
        *out = NULL;
        return BOB_ERR_INPUT;
    }
    st = bob_model_set_operating(*out, free_crank ? NAN : o->cadence, o->torque, o->grade, err);
    if (st != BOB_OK) {
        bob_model_free(*out);
        *out = NULL;
        return st;
    }
    /* a run lasts whole crank revolutions with a turning driver, a time without one: the
     * option that does not apply is refused rather than ignored */
    int turning = (*out)->ndrivers && (*out)->drivers[0].speed != 0;
    if ((turning && o->duration_given) || (!turning && o->revolutions_given)) {
        snprintf(err->msg, sizeof err->msg,
                 turning ? "%s: --duration is for models without a turning driver; this "
                           "one's run lasts --revolutions crank revolutions (default 4)"
                         : "%s: --revolutions needs a turning driver; this model's run "
                           "lasts --duration seconds (default 1 s)",
                 o->model);
        bob_model_free(*out);
        *out = NULL;
        return BOB_ERR_INPUT;
    }
    return BOB_OK;
}

int bob_run_opts_stroke_warning(const bob_model *m, const bob_stroke *stroke, const char *context)
{
    bob_stroke st = *stroke;
    if (!st.known || (st.above <= 0 && st.below <= 0)) return 0;
    const char *name = m->springs[m->shock].name;
    if (st.above > 0)
        fprintf(stderr,
                "bobsim: warning: %s%sshock '%s' tops out: it reaches %.2f mm, %.2f mm beyond "
                "its full extension %.2f mm (the top-out bumper holds it)\n",
                context, context[0] ? ": " : "", name, st.max * 1e3, st.above * 1e3,
                st.range_max * 1e3);
    if (st.below > 0)
        fprintf(stderr,
                "bobsim: warning: %s%sshock '%s' bottoms out: it reaches %.2f mm, %.2f mm "
                "beyond its full compression %.2f mm (the bottom-out bumper holds it)\n",
                context, context[0] ? ": " : "", name, st.min * 1e3, st.below * 1e3,
                st.range_min * 1e3);
    return 1;
}

void bob_run_opts_stroke_word(const bob_stroke *st, char *out, size_t size)
{
    if (!st->known)
        snprintf(out, size, "-");
    else if (st->above > 0 && st->below > 0)
        snprintf(out, size, "both+%.1f+%.1f", st->above * 1e3, st->below * 1e3);
    else if (st->above > 0)
        snprintf(out, size, "top+%.1f", st->above * 1e3);
    else if (st->below > 0)
        snprintf(out, size, "bottom+%.1f", st->below * 1e3);
    else
        snprintf(out, size, "ok");
}

int bob_run_opts_load(const bob_run_opts *o, bob_model **out)
{
    bob_error err = {{0}};
    int st = bob_run_opts_load_err(o, out, &err);
    if (st != BOB_OK) fprintf(stderr, "bobsim: %s\n", err.msg);
    return st;
}
