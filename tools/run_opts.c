/* bobsim: the options every command that runs a model shares (see run_opts.h). */
#include "run_opts.h"

#include "bob_limits.h"
#include "cli.h"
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
    static const char *const valued[] = {
        "--legs",         "--gear", "--cadence",     "--torque",   "--grade", "--param",
        "--backend",      "--dt",   "--revolutions", "--duration", "--start", "--steady-tol",
        "--theta-origin", NULL};
    int known = 0;
    for (int k = 0; valued[k]; k++)
        known |= strcmp(a, valued[k]) == 0;
    if (!known) return 0;
    if (*i + 1 >= argc) {
        *status = bob_cli_fail(2, "option %s needs a value", a);
        return 1;
    }
    const char *v = argv[++*i];
    double num;
    if (strcmp(a, "--legs") == 0) {
        if (strcmp(v, "fixed") && strcmp(v, "moving"))
            *status = bob_cli_fail(2, "--legs must be fixed or moving (is '%s')", v);
        o->legs = v;
    } else if (strcmp(a, "--gear") == 0) {
        if (strcmp(v, "relative") && strcmp(v, "absolute"))
            *status = bob_cli_fail(2, "--gear must be relative or absolute (is '%s')", v);
        o->gear = strcmp(v, "absolute") == 0;
    } else if (strcmp(a, "--theta-origin") == 0) {
        if (strcmp(v, "top") && strcmp(v, "horizontal"))
            *status = bob_cli_fail(2, "--theta-origin must be top or horizontal (is '%s')", v);
        o->theta_origin = strcmp(v, "horizontal") == 0;
    } else if (strcmp(a, "--cadence") == 0) {
        if (bob_cli_number(v, BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM, &o->cadence))
            *status = bob_cli_fail(2, "--cadence must be a number in [%g, %g] rpm (is '%s')",
                                   BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM, v);
    } else if (strcmp(a, "--torque") == 0) {
        if (bob_cli_number(v, 0, 1000, &o->torque))
            *status = bob_cli_fail(2, "--torque must be a number in [0, 1000] N m (is '%s')", v);
    } else if (strcmp(a, "--grade") == 0) {
        if (bob_cli_number(v, -50, 50, &o->grade))
            *status = bob_cli_fail(2, "--grade must be a number in [-50, 50] %% (is '%s')", v);
    } else if (strcmp(a, "--revolutions") == 0) {
        if (bob_cli_number(v, 1, BOB_MAX_REVOLUTIONS, &num) || num != floor(num))
            *status = bob_cli_fail(2, "--revolutions must be a whole number from 1 to %d (is '%s')",
                                   BOB_MAX_REVOLUTIONS, v);
        else
            o->revolutions = (int)num;
        o->revolutions_given = 1;
    } else if (strcmp(a, "--duration") == 0) {
        o->duration_given = 1;
        if (bob_cli_number(v, 1e-9, BOB_MAX_DURATION, &o->duration))
            *status = bob_cli_fail(2, "--duration must be a number in (0, %g] s (is '%s')",
                                   BOB_MAX_DURATION, v);
    } else if (strcmp(a, "--dt") == 0) {
        if (bob_cli_number(v, BOB_MIN_DT, BOB_MAX_DT, &o->dt))
            *status = bob_cli_fail(2, "--dt must be a number in [%g, %g] s (is '%s')", BOB_MIN_DT,
                                   BOB_MAX_DT, v);
    } else if (strcmp(a, "--backend") == 0) {
        if (!bob_cli_backend(v, "--backend")) *status = 2;
        o->backend = v;
    } else if (strcmp(a, "--start") == 0) {
        if (strcmp(v, "equilibrium") == 0)
            o->start = BOB_START_EQUILIBRIUM;
        else if (strcmp(v, "assembled") == 0)
            o->start = BOB_START_ASSEMBLED;
        else
            *status = bob_cli_fail(2, "--start must be equilibrium or assembled (is '%s')", v);
    } else if (strcmp(a, "--steady-tol") == 0) {
        if (bob_cli_number(v, 1e-12, 0.1, &o->steady_tol))
            *status = bob_cli_fail(2, "--steady-tol must be a number in (0, 0.1] (is '%s')", v);
    } else if (strcmp(a, "--param") == 0) {
        const char *eq = strchr(v, '=');
        double value;
        if (!eq || eq == v || (size_t)(eq - v) >= BOB_NAME_MAX)
            *status = bob_cli_fail(2, "--param takes NAME=VALUE (is '%s')", v);
        else if (o->nparams == BOB_RUN_OPTS_MAX_PARAMS)
            *status = bob_cli_fail(2, "at most %d --param options", BOB_RUN_OPTS_MAX_PARAMS);
        else if (bob_cli_number(eq + 1, -INFINITY, INFINITY, &value))
            *status = bob_cli_fail(2, "--param %s: the value is not a number", v);
        else {
            char *name = o->param_names[o->nparams];
            memcpy(name, v, (size_t)(eq - v));
            name[eq - v] = 0;
            o->params[o->nparams++] = (bob_override){name, value};
        }
    }
    return 1;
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
