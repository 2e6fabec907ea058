/* bobsim: the bike-design problem's command-line options (design_opts.h). */
#include "design_opts.h"

#include "cli.h"
#include "opt_table.h"
#include "run_opts.h"

#include "backend.h"
#include "bob_limits.h"
#include "ode_backend.h"

#include <math.h>
#include <string.h>

void bob_design_cli_init(bob_design_cli *d)
{
    memset(d, 0, sizeof *d);
    d->o = bob_default_design_options();
}

void bob_design_cli_help(FILE *to)
{
    fprintf(to, "  --vars A,B,...        design variables (default: the file's `design: true`)\n"
                "  --legs fixed|moving   rider model (default as the file says)\n"
                "  --backend natural|ode, --dt S, --revolutions N, --gear relative|absolute\n"
                "  --theta-origin top|horizontal  the crank angle's origin (default: as the file)\n"
                "  --cadence RPM, --torque NM, --grade PCT, --param NAME=VALUE (held)\n"
                "  --protocol            the study's 4 revolutions instead of the steady state\n"
                "  --tol-geometry M, --tol-mass F, --tol-travel F   constraint tolerances\n");
}

static int design_backend(void *ctx, const char *name, const char *v)
{
    (void)name;
    bob_design_options *o = ctx;
    if (!bob_backend_find(v)) return bob_cli_fail(2, "unknown backend '%s'", v);
    o->backend = v;
    return 0;
}

static int design_param(void *ctx, const char *name, const char *v)
{
    (void)name;
    bob_design_cli *d = ctx;
    const char *eq = strchr(v, '=');
    double value;
    if (!eq || eq == v || (size_t)(eq - v) >= BOB_NAME_MAX || d->nfixed == 32 ||
        bob_cli_number(eq + 1, -INFINITY, INFINITY, &value))
        return bob_cli_fail(2, "--param takes NAME=VALUE, at most 32 (is '%s')", v);
    memcpy(d->fixed_names[d->nfixed], v, (size_t)(eq - v));
    d->fixed_names[d->nfixed][eq - v] = 0;
    d->fixed[d->nfixed] = (bob_override){d->fixed_names[d->nfixed], value};
    d->nfixed++;
    return 0;
}

int bob_design_cli_parse(bob_design_cli *d, int argc, char **argv, int *i, int *status)
{
    bob_design_options *o = &d->o;
    const bob_opt table[] = {
        {.name = "--protocol", .kind = BOB_OPT_FLAG, .to = &o->steady, .flag = 0},
        {.name = "--steady", .kind = BOB_OPT_FLAG, .to = &o->steady, .flag = 1},
        {.name = "--cadence",
         .kind = BOB_OPT_NUMBER,
         .to = &o->cadence_rpm,
         .lo = BOB_MIN_CADENCE_RPM,
         .hi = BOB_MAX_CADENCE_RPM,
         .bad = "--cadence must be a number in [{lo}, {hi}] (is '{v}')"},
        {.name = "--torque",
         .kind = BOB_OPT_NUMBER,
         .to = &o->torque,
         .lo = 0,
         .hi = 1000,
         .bad = "--torque must be a number in [{lo}, {hi}] (is '{v}')"},
        {.name = "--grade",
         .kind = BOB_OPT_NUMBER,
         .to = &o->grade_percent,
         .lo = -50,
         .hi = 50,
         .bad = "--grade must be a number in [{lo}, {hi}] (is '{v}')"},
        {.name = "--legs",
         .kind = BOB_OPT_CHOICE,
         .to = &o->hold_driver,
         .choices = "moving|fixed",
         .bad = "--legs must be fixed or moving (is '{v}')"},
        {.name = "--backend", .kind = BOB_OPT_CUSTOM, .custom = design_backend, .ctx = o},
        bob_run_opt_dt(&o->dt, &d->dt_given),
        {.name = "--param", .kind = BOB_OPT_CUSTOM, .custom = design_param, .ctx = d},
        bob_run_opt_theta_origin(&o->theta_origin),
        bob_run_opt_gear(&o->gear_angles),
        {.name = "--revolutions",
         .kind = BOB_OPT_WHOLE,
         .to = &o->revolutions,
         .lo = 2,
         .hi = 100,
         .bad = "--revolutions must be a whole number from {lo} to {hi} (is '{v}')"},
        {.name = "--vars", .kind = BOB_OPT_TEXT, .to = &o->vars},
        {.name = "--tol-geometry",
         .kind = BOB_OPT_NUMBER,
         .to = &o->geometry_tol,
         .lo = 1e-9,
         .hi = 0.1,
         .bad = "--tol-geometry must be a number in (0, 0.1] m (is '{v}')"},
        {.name = "--tol-mass",
         .kind = BOB_OPT_NUMBER,
         .to = &o->mass_tol,
         .lo = 1e-9,
         .hi = 1,
         .bad = "--tol-mass must be a number in (0, 1] (is '{v}')"},
        {.name = "--tol-travel",
         .kind = BOB_OPT_NUMBER,
         .to = &o->travel_tol,
         .lo = 1e-9,
         .hi = 1,
         .bad = "--tol-travel must be a number in (0, 1] (is '{v}')"},
    };
    return bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, i, status);
}

void bob_design_cli_finish(bob_design_cli *d)
{
    if (!d->dt_given && strcmp(d->o.backend, "ode") == 0) d->o.dt = BOB_ODE_DEFAULT_DT;
    d->o.fixed = d->fixed;
    d->o.nfixed = d->nfixed;
}
