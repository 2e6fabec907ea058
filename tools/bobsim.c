/* bobsim: the command line.
 *
 *   bobsim simulate MODEL [options]   one run: measurements table, time series as CSV
 *   bobsim info MODEL                 coordinates, constraints, degrees of freedom
 *   bobsim sweep MODEL --param N=A:B:K ...  runs over ranges of parameters (sweep_cmd.c)
 *   bobsim explore MODEL --samples N  quasi-random designs (explore_cmd.c)
 *   bobsim uq MODEL --vary N=DIST     uncertainty propagation (uq_cmd.c)
 *   bobsim validate                   reference cases with known answers: pass or fail
 *   bobsim kinematics MODEL           leverage ratio, anti-squat, axle path, chain growth
 *   bobsim optimize MODEL --out FILE  NLopt over the bounded parameters (optimize_cmd.c)
 *   bobsim modes MODEL                linear modes about static equilibrium, frequency response
 *
 * Exit status: the table in README.md (0 success, 1 optimize found no feasible design,
 * 2 input error, 3 cannot assemble, 4 diverged, 5 internal failure, 6 no static
 * equilibrium, 7 output error, 130 / 143 interrupted by SIGINT / SIGTERM).
 */
#include "cli.h"
#include "opt_table.h"
#include "ensemble.h"
#include "excitation_out.h"
#include "outfile.h"
#include "run_opts.h"
#include "mujoco_opts.h"
#include "backend.h"
#include "bob_limits.h"
#include "model_file.h"
#include "modes.h"
#include "natural.h"
#include "mujoco_backend.h"
#include "mujoco_opts.h"
#include "ode_backend.h"
#include "run.h"
#include "spring.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_PARAMS BOB_RUN_OPTS_MAX_PARAMS

int bob_cmd_validate(int argc, char **argv);   /* tools/validate_cmd.c */
int bob_cmd_kinematics(int argc, char **argv); /* tools/kinematics_cmd.c */

int bob_cmd_optimize(int argc, char **argv); /* tools/optimize_cmd.c */

int bob_cmd_compare(int argc, char **argv);   /* tools/compare_cmd.c */
int bob_cmd_draw(int argc, char **argv);      /* tools/draw_cmd.c */
int bob_cmd_animate(int argc, char **argv);   /* tools/draw_cmd.c */
int bob_cmd_benchmark(int argc, char **argv); /* tools/benchmark_cmd.c */
/* the ensembles (serial, or on MPI under mpirun / srun): tools/sweep_cmd.c, explore_cmd.c,
 * uq_cmd.c; optimize --multistart in optimize_cmd.c */
int bob_cmd_sweep(int argc, char **argv);
int bob_cmd_explore(int argc, char **argv);
int bob_cmd_uq(int argc, char **argv);

/* Options shared by the commands that run a model (tools/run_opts.h). */
typedef bob_run_opts cli;
#define step_of bob_run_opts_dt
#define run_options_of bob_run_opts_run
#define load_model bob_run_opts_load

static void usage_simulate(FILE *to)
{
    fprintf(to, "usage: bobsim simulate MODEL [options]\n"
                "Simulates MODEL from static equilibrium and measures the last crank revolution\n"
                "(with --steady: the periodic steady state, the study's 4-revolution protocol\n"
                "printed beside it). Options:\n");
    bob_run_opts_help(to);
    fprintf(to, "  --csv FILE            the time series: t and the constraint violation, with a\n"
                "                        driver its phase theta, with a shock s, d, ds/dt and the\n"
                "                        damper power, with a gear and a chain their torques on\n"
                "                        the wheel (columns only for what the model has)\n"
                "  --states FILE         the whole state at every step: t, every point's x, y,\n"
                "                        vx, vy, every extra coordinate and its rate, every\n"
                "                        spring-damper's length, force and power, kinetic and\n"
                "                        potential energy (columns named from the model file)\n"
                "  --excitation          the shares of the generalized force on the shock's\n"
                "                        coordinate over the measured revolution (chain, gear\n"
                "                        reaction, gravity, torques, springs, each body's inertia):\n"
                "                        mean, amplitude and phase of the forcing harmonic\n");
}

/* What a command takes beyond the common options (parse_run_options). */
enum { TAKES_CSV = 1, TAKES_STATES = 2, TAKES_EXCITATION = 4 };

/* Parses the common options for command (its name), which does not use the groups in
 * unused (refused with why) and takes --csv / --states / --excitation as takes says. */
static int parse_run_options(int argc, char **argv, cli *c, const char *command, unsigned unused,
                             const char *why, int takes)
{
    bob_run_opts_init(c);
    c->command = command;
    c->unused = unused;
    c->unused_why = why;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int st;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage_simulate(stdout);
            exit(0);
        }
        if (bob_run_opts_parse(c, argc, argv, &i, &st)) {
            if (st) return st;
        } else if (strcmp(a, "--excitation") == 0 && (takes & TAKES_EXCITATION)) {
            c->excitation = 1;
        } else if ((strcmp(a, "--csv") == 0 && (takes & TAKES_CSV)) ||
                   (strcmp(a, "--states") == 0 && (takes & TAKES_STATES))) {
            if (!v) return bob_cli_fail(2, "option %s needs a value", a);
            if (a[2] == 'c')
                c->csv = v;
            else
                c->states = v;
            i++;
        } else if (a[0] == '-') {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", a);
        } else {
            if (c->model) return bob_cli_fail(2, "unexpected argument '%s'", a);
            c->model = a;
        }
    }
    if (!c->model) return bob_cli_fail(2, "no model file given (see --help)%s", "");
    return 0;
}

/* Writes the time series to path through a temporary file, so that a failure leaves no
 * half-written output. Its columns follow what the model has: the driver's phase with a
 * driver, the shock's length, travel, rate and power with a shock, the gear's and the
 * chain's torques on the wheel with a gear and a chain; time and violation always. */
static int write_series(const char *path, const bob_model *m, const bob_run *r)
{
    char tmp[1024];
    FILE *f = bob_cli_create(path, tmp, sizeof tmp);
    if (!f) return BOB_ERR_OUTPUT;
    double c = m->shock >= 0 ? m->springs[m->shock].damping : 0;
    int driver = m->ndrivers > 0, shock = m->shock >= 0, chain = m->nchains > 0, gear = 0;
    int free_run = bob_model_free_running(m),
        crank = !driver && r->nsamples > 0 && isfinite(r->samples[0].crank_angle);
    for (int l = 0; l < m->nlinks; l++)
        gear |= m->links[l].coord >= 0 && m->links[l].ratio != 0;
    fprintf(f, "t_s%s%s,violation%s%s%s\n", driver || crank ? ",theta_deg" : "",
            shock ? ",s_m,d_m,ds_dt_m_s,damper_power_W" : "", gear ? ",gear_torque_Nm" : "",
            chain && !free_run ? ",chain_torque_Nm" : "",
            free_run ? ",tension_N,slack,crank_rpm,speed_m_s,drag_power_W,rolling_power_W" : "");
    for (int i = 0; i < r->nsamples; i++) {
        int stop = bob_cli_write_interrupted(f, tmp, path);
        if (stop) return stop;
        const bob_sample *s = &r->samples[i];
        fprintf(f, "%.6f", s->t);
        if (driver || crank) fprintf(f, ",%.4f", s->phase * 180 / M_PI);
        if (shock)
            fprintf(f, ",%.9f,%.9f,%.9f,%.6f", s->s, s->s - r->s_eq, s->sd, c * s->sd * s->sd);
        fprintf(f, ",%.3e", s->violation);
        if (gear) fprintf(f, ",%.6f", s->gear_torque);
        if (chain && !free_run) fprintf(f, ",%.6f", s->chain_torque);
        if (free_run)
            fprintf(f, ",%.6f,%d,%.6f,%.6f,%.6f,%.6f", s->chain_tension, s->chain_slack,
                    s->crank_rate * 60 / (2 * M_PI), s->speed, s->drag_power, s->rolling_power);
        fputc('\n', f);
    }
    return bob_cli_commit(f, tmp, path);
}

/* Writes every step's whole state (see usage_simulate) through a temporary file. */
static int write_states(const char *path, const bob_model *m, const bob_run *r)
{
    char tmp[1024];
    FILE *f = bob_cli_create(path, tmp, sizeof tmp);
    if (!f) return BOB_ERR_OUTPUT;
    int np = m->npoints, nc = m->ncoords;
    fprintf(f, "t_s");
    for (int p = 0; p < np; p++) {
        const char *n = m->points[p].name;
        static const char *const what[4] = {"x_m", "y_m", "vx_m_s", "vy_m_s"};
        for (int k = 0; k < 4; k++) {
            fputc(',', f);
            bob_cli_csv_fieldf(f, "%s_%s", n, what[k]);
        }
    }
    for (int k = 0; k < nc; k++) {
        const char *n = m->coords[k].name, *u = m->coords[k].kind == BOB_COORD_ANGLE ? "rad" : "m";
        fputc(',', f);
        bob_cli_csv_fieldf(f, "%s_%s", n, u);
        fputc(',', f);
        bob_cli_csv_fieldf(f, "%s_rate_%s_s", n, u);
    }
    for (int k = 0; k < m->nsprings; k++) {
        const char *n = m->springs[k].name;
        static const char *const what[3] = {"length_m", "force_N", "power_W"};
        for (int j = 0; j < 3; j++) {
            fputc(',', f);
            bob_cli_csv_fieldf(f, "%s_%s", n, what[j]);
        }
    }
    fprintf(f, ",kinetic_J,potential_J\n");
    double *c = calloc((size_t)nc + 1, sizeof *c), *cd = calloc((size_t)nc + 1, sizeof *cd);
    if (!c || !cd) {
        free(c);
        free(cd);
        fclose(f);
        remove(tmp);
        return BOB_ERR_INTERNAL;
    }
    for (int k = 0; k < nc; k++) /* the first row's angles from the start state */
        c[k] = r->initial.q ? r->initial.q[2 * np + k] : 0.0;
    for (int i = 0; i < r->nsamples; i++) {
        int stop = bob_cli_write_interrupted(f, tmp, path);
        if (stop) {
            free(c);
            free(cd);
            return stop;
        }
        const double *pos = r->states + (size_t)i * 4 * np, *vel = pos + 2 * np;
        fprintf(f, "%.9g", r->samples[i].t);
        for (int p = 0; p < np; p++)
            fprintf(f, ",%.9g,%.9g,%.9g,%.9g", pos[2 * p], pos[2 * p + 1], vel[2 * p],
                    vel[2 * p + 1]);
        bob_natural_extra_coordinates(m, pos, vel, c, c, cd);
        for (int k = 0; k < nc; k++)
            fprintf(f, ",%.9g,%.9g", c[k], cd[k]);
        for (int k = 0; k < m->nsprings; k++) {
            const bob_spring *sp = &m->springs[k];
            double len, rate;
            bob_spring_state(m, k, pos, vel, &len, &rate);
            bob_spring_tension t = bob_spring_tension_at(sp, len, rate);
            double force = t.elastic + t.bumper + t.damping;
            fprintf(f, ",%.9g,%.9g,%.9g", len, force, sp->damping * rate * rate);
        }
        bob_energy e = bob_energy_eval(m, pos, vel, r->samples[i].t);
        fprintf(f, ",%.9g,%.9g\n", e.kinetic, e.gravity + e.spring);
    }
    free(c);
    free(cd);
    return bob_cli_commit(f, tmp, path);
}

/* A row of --steady's table: the steady value, the protocol's, and the protocol's relative
 * difference (%), or "n/a" with the reason when the steady value is 0 (a relative
 * difference to 0 is not defined) or a value is not finite. */
static void print_difference(const char *what, double steady, double proto, const char *fmt)
{
    printf("%-34s ", what);
    printf(fmt, steady);
    putchar(' ');
    printf(fmt, proto);
    double d = 100 * (proto - steady) / fabs(steady);
    if (isfinite(d))
        printf(" %+11.2f %%\n", d);
    else if (steady == 0)
        printf(" n/a (relative to a steady value of 0)\n");
    else
        printf(" n/a (a value is not finite)\n");
}

/* The free-running steady state's account (bob_free_metrics). */
static void print_free_steady(const bob_model *m, const bob_run *r)
{
    const bob_free_metrics *fm = &r->free;
    printf("%-34s %14s\n", "free-running steady state", "value");
    printf("%-34s %14.3f\n", "period, one crank turn (s)", fm->period);
    printf("%-34s %14.3f\n", "mean cadence (rpm)", fm->cadence);
    printf("%-34s %14.3f\n", "grade (%)", fm->grade);
    printf("%-34s %14.4f\n", "mean speed (m/s)", fm->mean_speed);
    printf("%-34s %6.3f to %6.3f\n", "speed within the turn (m/s)", fm->speed_min, fm->speed_max);
    printf("%-34s %14.3f\n", "speed fluctuation (%)", 100 * fm->speed_fluctuation);
    printf("%-34s %6.2f to %6.2f\n", "crank speed within the turn (rpm)", fm->crank_min,
           fm->crank_max);
    printf("%-34s %14.3f\n", "cadence fluctuation (%)", 100 * fm->cadence_fluctuation);
    printf("%-34s %14.1f\n", "chain tension, mean (N)", fm->tension_mean);
    printf("%-34s %6.1f to %6.1f\n", "chain tension, range (N)", fm->tension_min, fm->tension_max);
    printf("%-34s %14d\n", "samples slack or in compression", fm->slack_samples);
    printf("%-34s %14.3f\n", "rider's power (W)", fm->rider_power);
    printf("%-34s %14.4f\n", "damper power (W)", fm->damper_power);
    printf("%-34s %14.3f\n", "drag power (W)", fm->drag_power);
    printf("%-34s %14.3f\n", "rolling resistance power (W)", fm->rolling_power);
    printf("%-34s %14.4f\n", "rider's work lost in the damper (%)", 100 * fm->damper_share);
    if (m->shock >= 0) {
        printf("%-34s %14.3f\n", "mean (mm)", r->metrics.mean * 1e3);
        printf("%-34s %14.3f\n", "amplitude (mm)", r->metrics.amplitude * 1e3);
        printf("%-34s %14.2f\n", "phase lag (crank deg)", r->metrics.phase_lag_crank_deg);
    }
    printf("%-34s %14.2f\n", "wall time to the answer (ms)", r->steady_seconds * 1e3);
    if (fm->slack_samples && fm->tension_min < 0)
        fprintf(stderr,
                "bobsim: warning: the chain's tension is negative in %d samples of the turn "
                "(smallest %.1f N)\n",
                fm->slack_samples, fm->tension_min);
    else if (fm->slack_samples) /* ODE's and MuJoCo's freewheel overran */
        fprintf(stderr,
                "bobsim: warning: the chain is slack (the freewheel overruns) in %d samples of "
                "the turn\n",
                fm->slack_samples);
}

static int cmd_simulate(int argc, char **argv)
{
    cli c;
    int st = parse_run_options(argc, argv, &c, "simulate", 0, NULL,
                               TAKES_CSV | TAKES_STATES | TAKES_EXCITATION);
    if (st) return st;
    const char *outs[] = {c.csv, c.states}, *ins[] = {c.model};
    if ((st = bob_cli_check_outputs(outs, 2, ins, 1))) return st;
    bob_model *m;
    if ((st = load_model(&c, &m)) != BOB_OK) return st;
    bob_cli_stop_runs_on_signal(); /* an interrupted run leaves no output */
    bob_run_options o = run_options_of(&c);
    o.keep_states = c.states != NULL || c.excitation;
    bob_run r, proto = {0};
    bob_error err = {0};
    bob_run_options po = o; /* with --steady, the study's protocol beside the steady state */
    po.steady = 0;
    po.revolutions = 4;
    /* a free crank has no protocol of revolutions: its steady state stands alone */
    int free_steady = c.steady && bob_model_free_running(m) && !m->ndrivers;
    /* both runs' step counts before either runs */
    st = free_steady ? BOB_OK : bob_run_check_steps(m, &o, &err);
    if (st == BOB_OK && c.steady && !free_steady) st = bob_run_check_steps(m, &po, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_model_free(m);
        return st;
    }
    st = bob_simulate(m, &o, &r, &err);
    if (st == BOB_OK && c.steady && !free_steady) {
        st = bob_simulate(m, &po, &proto, &err);
        if (st != BOB_OK) bob_run_free(&r);
    }
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_model_free(m);
        return st;
    }
    if ((c.csv && (st = write_series(c.csv, m, &r)) != BOB_OK) ||
        (c.states && (st = write_states(c.states, m, &r)) != BOB_OK) ||
        (st = bob_mujoco_cli_export(c.model, m, &r)) != BOB_OK) {
        bob_run_free(&r);
        bob_run_free(&proto);
        bob_model_free(m);
        return st;
    }
    printf("# bobsim simulate %s (%s)\n", c.model, m->name);
    if (r.initial.velocity_removed > 0)
        printf("# the initial velocities given were not consistent with the constraints: the "
               "velocity projection removed %.3g of them (their norm, m/s and rad/s)\n",
               r.initial.velocity_removed);
    char conditions[300];
    bob_cli_conditions(m, conditions, sizeof conditions);
    printf("# backend %s%s%s", o.backend->name, conditions[0] ? ", " : "", conditions);
    if (m->ndrivers && m->drivers[0].theta_origin != BOB_THETA_COORDINATE)
        printf(", theta origin %s",
               m->drivers[0].theta_origin == BOB_THETA_HORIZONTAL ? "horizontal" : "top");
    printf("\n");
    if (c.steady)
        printf("# periodic steady state: %d periods of shooting, residual %.2e (tolerance %.1e), "
               "dt %.4f ms (%d steps per revolution)\n",
               r.steady_periods, r.steady_residual, o.steady_tol, r.dt * 1e3, r.steps_per_rev);
    else if (r.steps_per_rev)
        printf("# %d revolutions, dt %.4f ms (%d steps per revolution); last revolution measured\n",
               c.revolutions, r.dt * 1e3, r.steps_per_rev);
    else
        printf("# %.3f s, dt %.4f ms\n", r.dt * (r.nsamples - 1), r.dt * 1e3);
    if (free_steady) print_free_steady(m, &r);
    if (m->shock >= 0 && r.steps_per_rev && c.steady && !free_steady) {
        const bob_metrics *a = &r.metrics, *b = &proto.metrics;
        printf("%-34s %14s %14s %12s\n", "quantity", "steady", "4-rev protocol", "difference");
        print_difference("mean (mm)", a->mean * 1e3, b->mean * 1e3, "%14.3f");
        print_difference("amplitude (mm)", a->amplitude * 1e3, b->amplitude * 1e3, "%14.3f");
        printf("%-34s %14.2f %14.2f %+9.2f deg\n", "phase lag (forcing deg)", a->phase_lag_deg,
               b->phase_lag_deg, b->phase_lag_deg - a->phase_lag_deg);
        printf("%-34s %14.2f %14.2f %+9.2f deg\n", "phase lag (crank deg)", a->phase_lag_crank_deg,
               b->phase_lag_crank_deg, b->phase_lag_crank_deg - a->phase_lag_crank_deg);
        print_difference("damper power (W)", a->damper_power, b->damper_power, "%14.4f");
        printf("%-34s %14.2f %14.2f\n", "wall time to the answer (ms)", r.steady_seconds * 1e3,
               proto.wall_seconds * 1e3);
        printf(
            "# wall time to the answer: steady, the whole shooting (%d periods); protocol, the\n"
            "# integration of its %d revolutions; below, the shooting's final integration alone\n",
            r.steady_periods, c.revolutions);
    }
    printf("%-34s %14s\n", "quantity", "value");
    if (m->shock >= 0 && r.steps_per_rev && !c.steady) {
        printf("%-34s %14.3f\n", "mean (mm)", r.metrics.mean * 1e3);
        printf("%-34s %14.3f\n", "amplitude (mm)", r.metrics.amplitude * 1e3);
        printf("%-34s %14.2f\n", "phase lag (forcing deg)", r.metrics.phase_lag_deg);
        printf("%-34s %14.2f\n", "phase lag (crank deg)", r.metrics.phase_lag_crank_deg);
        printf("%-34s %14.4f\n", "damper power (W)", r.metrics.damper_power);
    }
    if (m->shock >= 0) printf("%-34s %14.3f\n", "static shock length (mm)", r.s_eq * 1e3);
    bob_stroke stroke = bob_run_stroke(m, &r);
    if (stroke.known) {
        printf("%-34s %6.2f to %6.2f\n", "shock length reached (mm)", stroke.min * 1e3,
               stroke.max * 1e3);
        printf("%-34s %6.2f to %6.2f\n", "shock's stroke (mm)", stroke.range_min * 1e3,
               stroke.range_max * 1e3);
        printf("%-34s %14.3f\n", "beyond full extension (mm)", stroke.above * 1e3);
        printf("%-34s %14.3f\n", "beyond full compression (mm)", stroke.below * 1e3);
        bob_run_opts_stroke_warning(m, &stroke, "");
    }
    if (r.steps_per_rev && m->nchains) { /* the torques on the rear wheel, last revolution */
        double glo = INFINITY, ghi = -INFINITY, clo = INFINITY, chi = -INFINITY;
        int gear = -1;
        for (int l = 0; l < m->nlinks && gear < 0; l++)
            if (m->links[l].coord >= 0 && m->links[l].ratio != 0) gear = l;
        for (int i = r.nsamples - 1 - r.steps_per_rev; i < r.nsamples; i++) {
            glo = fmin(glo, r.samples[i].gear_torque);
            ghi = fmax(ghi, r.samples[i].gear_torque);
            clo = fmin(clo, r.samples[i].chain_torque);
            chi = fmax(chi, r.samples[i].chain_torque);
        }
        printf("%-34s %6.1f to %5.1f\n", "chain torque on the wheel (N m)", clo, chi);
        if (gear >= 0 && isfinite(glo)) {
            printf("%-34s %6.1f to %5.1f\n", "gear reaction on the wheel (N m)", glo, ghi);
            if (m->links[gear].ref_body != BOB_GROUND)
                printf("%-34s %6.1f to %5.1f  (%s)\n", "gear reaction on its carrier (N m)", -ghi,
                       -glo, m->bodies[m->links[gear].ref_body].name);
            else
                printf("%-34s %14s\n", "gear reaction on its carrier (N m)", "none (absolute)");
        }
    }
    if (r.steps_per_rev && m->nwheels) {
        printf("%-34s %14.3f\n", "speed, simulated (m/s)", r.speed);
        printf("%-34s %14.3f\n", "speed implied by the gearing (m/s)", r.implied_speed);
    }
    if (!isnan(r.min_wheel_load)) {
        printf("%-34s %14.1f\n", "smallest wheel load (N)", r.min_wheel_load);
        if (r.min_wheel_load < 0)
            fprintf(stderr,
                    "bobsim: warning: wheel '%s' would lift off at t = %.4f s: the road pulls "
                    "it down with %.1f N (the natural solver's road holds wheels down; ODE's "
                    "does not)\n",
                    m->wheels[r.min_wheel].name, r.min_wheel_t, -r.min_wheel_load);
    }
    printf("%-34s %14ld\n", "steps", r.stats.steps);
    printf("%-34s %14ld\n", "integrator Newton iterations", r.stats.newton_iterations);
    printf("%-34s %14ld\n", "position Newton iterations", r.stats.position_iterations);
    printf("%-34s %14ld\n", "Jacobian factorizations", r.stats.factorizations);
    printf("%-34s %14.2e\n", "max constraint violation", r.max_violation);
    printf("%-34s %14.3e\n", "energy balance error (J)", r.energy_error);
    printf("%-34s %14.3e\n", "largest work term (J)", r.work_scale);
    if (c.steady) /* the last integration of the shooting (the accepted period, on natural) */
        printf("%-34s %14.2f\n", "wall time, final integration (ms)", r.wall_seconds * 1e3);
    else
        printf("%-34s %14.2f\n", "wall time (ms)", r.wall_seconds * 1e3);
    if (c.excitation && r.steps_per_rev && r.states) {
        int first = r.nsamples - 1 - r.steps_per_rev;
        double *t = malloc(sizeof *t * (size_t)r.steps_per_rev);
        if (!t) st = BOB_ERR_INTERNAL;
        for (int i = 0; t && i < r.steps_per_rev; i++)
            t[i] = r.samples[first + i].t;
        char what[128];
        snprintf(what, sizeof what, "the %s revolution on %s", c.steady ? "periodic" : "last",
                 o.backend->name);
        if (t)
            st = bob_cli_print_excitation(m, &r.initial, r.steps_per_rev, t,
                                          r.states + (size_t)first * 4 * m->npoints, what);
        free(t);
    } else if (c.excitation) {
        fprintf(stderr, "bobsim: --excitation needs a driven model (a crank revolution)\n");
        st = BOB_ERR_INPUT;
    }
    if (c.csv) printf("# time series written to %s\n", c.csv);
    if (c.states) printf("# states written to %s\n", c.states);
    bob_run_free(&r);
    bob_run_free(&proto);
    bob_model_free(m);
    return st;
}

static int cmd_info(int argc, char **argv)
{
    for (int i = 0; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: bobsim info MODEL [options]\n"
                   "Prints MODEL's size (bodies, points, coordinates, constraints, rank, degrees\n"
                   "of freedom), every body's mass, inertia and centre of mass with the total\n"
                   "mass, and every parameter with its bounds, unit, design mark and doc.\n"
                   "Options (they change what is loaded; info runs nothing, so it takes no\n"
                   "backend, step, run or steady-state option):\n");
            bob_run_opts_help_for(stdout, BOB_RO_NO_RUN);
            return 0;
        }
    cli c;
    int st = parse_run_options(argc, argv, &c, "info", BOB_RO_NO_RUN,
                               "info describes the model as loaded and runs nothing", 0);
    if (st) return st;
    bob_model *m;
    if ((st = load_model(&c, &m)) != BOB_OK) return st;
    bob_constraint_info info;
    bob_error err = {0};
    st = bob_natural_info(m, &info, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_model_free(m);
        return st;
    }
    printf("# bobsim info %s (%s)\n", c.model, m->name);
    printf("%-40s %8d\n", "bodies", m->nbodies);
    printf("%-40s %8d\n", "points", m->npoints);
    printf("%-40s %8d\n", "coordinates", info.ncoordinates);
    printf("%-40s %8d\n", "constraint equations", info.nequations);
    printf("%-40s %8d\n", "rank of the constraint Jacobian", info.rank);
    if (m->ndrivers) {
        printf("%-40s %8d\n", "degrees of freedom without the driver", info.dof_free);
        printf("%-40s %8d\n", "degrees of freedom with the driver", info.dof);
    } else {
        printf("%-40s %8d\n", "degrees of freedom", info.dof);
    }
    double total = 0;
    printf("\n%-24s %10s %12s %22s\n", "body", "mass (kg)", "I_G (kg m^2)",
           "centre of mass (local, m)");
    for (int b = 0; b < m->nbodies; b++) {
        const bob_body *bd = &m->bodies[b];
        printf("%-24s %10.4f %12.6f %10.4f %10.4f\n", bd->name, bd->mass, bd->inertia, bd->com[0],
               bd->com[1]);
        total += bd->mass;
    }
    printf("%-24s %10.4f\n", "total", total);
    if (m->nparams) {
        printf("\n%-18s %12s %12s %12s %-6s %-6s %s\n", "parameter", "value", "min", "max", "unit",
               "design", "doc");
        for (int k = 0; k < m->nparams; k++) {
            const bob_param *p = &m->params[k];
            char lo[24] = "-", hi[24] = "-";
            if (!isnan(p->lower)) snprintf(lo, sizeof lo, "%.6g", p->lower);
            if (!isnan(p->upper)) snprintf(hi, sizeof hi, "%.6g", p->upper);
            printf("%-18s %12.6g %12s %12s %-6s %-6s %s\n", p->name, p->value, lo, hi,
                   p->unit[0] ? p->unit : "-", p->design ? "yes" : "-", p->doc);
        }
    }
    bob_model_free(m);
    return 0;
}

static void usage_modes(FILE *to)
{
    fprintf(to,
            "usage: bobsim modes MODEL [options]\n"
            "Linearizes MODEL about its static equilibrium (the crank, if driven, held at its\n"
            "initial angle) and prints each mode: natural frequency, damping ratio, shape\n"
            "(the independent coordinates, the bodies' shares of its kinetic energy, the\n"
            "shock's stroke and its share of the potential energy); then the shock's linear\n"
            "response to the pedalling torque's harmonic at the model's cadence.\n"
            "  --legs, --cadence, --torque, --grade, --param   as for simulate\n"
            "  --frf FROM:TO:N   the response against cadence, N cadences from FROM to TO rpm\n"
            "                    (table; with --csv and --plot also as CSV and a plot)\n"
            "  --csv FILE        with --frf: the response as CSV\n"
            "  --plot FILE.png   with --frf: amplitude and phase against cadence (gnuplot)\n"
            "  --excitation      the shares of the generalized force on the shock's coordinate\n"
            "                    with the suspension held at equilibrium over one revolution\n");
}

/* Name of q's index at in m: a point's x or y, or an extra coordinate. */
static void q_name(const bob_model *m, int at, char *out, size_t size)
{
    if (at < 2 * m->npoints)
        snprintf(out, size, "%s.%c", m->points[at / 2].name, at % 2 ? 'y' : 'x');
    else
        snprintf(out, size, "%s", m->coords[at - 2 * m->npoints].name);
}

/* modes --frf FROM:TO:N (rpm) */
typedef struct frf_range {
    double from, to;
    int n;
} frf_range;

static int frf_value(void *ctx, const char *name, const char *v)
{
    (void)name;
    frf_range *r = ctx;
    char tail[64];
    double count;
    if (sscanf(v, "%lf:%lf:%lf%63s", &r->from, &r->to, &count, tail) != 3 || !(r->from > 0) ||
        !(r->to > r->from) || r->to > 300 || count != floor(count) || count < 2 || count > 10000)
        return bob_cli_fail(2,
                            "--frf takes FROM:TO:N rpm with 0 < FROM < TO <= 300 and "
                            "2 <= N <= 10000 (is '%s')",
                            v);
    r->n = (int)count;
    return 0;
}

static int cmd_modes(int argc, char **argv)
{
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return BOB_ERR_INTERNAL;
    int nrest = 0, opt_st = 0;
    frf_range frf = {0, 0, 0};
    const char *plot = NULL;
    /* modes' own options, when a value follows (else they are the run options') */
    const bob_opt table[] = {
        {.name = "--frf", .kind = BOB_OPT_CUSTOM, .custom = frf_value, .ctx = &frf},
        {.name = "--plot", .kind = BOB_OPT_TEXT, .to = &plot},
    };
    for (int i = 0; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage_modes(stdout);
            free(rest);
            return 0;
        } else if (v && bob_opt_parse(table, (int)(sizeof table / sizeof table[0]), argc, argv, &i,
                                      &opt_st)) {
            if (opt_st) {
                free(rest);
                return opt_st;
            }
        } else {
            rest[nrest++] = argv[i];
        }
    }
    double from = frf.from, to = frf.to;
    int nfrf = frf.n;
    cli c;
    int st = parse_run_options(nrest, rest, &c, "modes", BOB_RO_NO_RUN,
                               "the modes are the linear analysis about static equilibrium on the "
                               "natural-coordinate formulation: no run, backend or step",
                               TAKES_CSV | TAKES_EXCITATION);
    free(rest);
    if (st) return st;
    if ((c.csv || plot) && !nfrf) return bob_cli_fail(2, "--csv and --plot go with --frf%s", "");
    const char *outs[2] = {c.csv, plot}, *ins[1] = {c.model};
    if (bob_cli_check_outputs(outs, 2, ins, 1) != 0) return BOB_ERR_OUTPUT;
    bob_model *m;
    if ((st = load_model(&c, &m)) != BOB_OK) return st;
    bob_modes md;
    bob_error err = {0};
    st = bob_modes_compute(m, &md, &err);
    if (st != BOB_OK) {
        fprintf(stderr, "bobsim: %s\n", err.msg);
        bob_model_free(m);
        return st;
    }
    double rpm = m->ndrivers ? m->drivers[0].speed * 60 / (2 * M_PI) : 0;
    printf("# bobsim modes %s (%s)\n", c.model, m->name);
    printf("# linearized about static equilibrium%s; %d independent coordinate(s):",
           m->ndrivers ? ", the crank held at its initial angle" : "", md.f);
    for (int k = 0; k < md.f; k++) {
        char name[2 * BOB_NAME_MAX];
        q_name(m, md.coord[k], name, sizeof name);
        printf(" %s", name);
    }
    printf("\n");
    if (m->shock >= 0) printf("# static shock length %.3f mm\n", md.s_eq * 1e3);
    int shock = m->shock >= 0; /* the shock's columns only where there is one */
    printf("%4s %12s %12s %14s", "mode", "freq (Hz)", "damped (Hz)", "damping ratio");
    if (shock) printf(" %16s %14s", "shock stroke", "shock PE share");
    printf("\n");
    for (int k = 0; k < md.nmodes; k++) {
        const bob_mode *mo = &md.mode[k];
        printf("%4d %12.4f %12.4f %14.4f", k + 1, mo->freq_hz, mo->damped_hz, mo->zeta + 0.0);
        if (shock) printf(" %16.4g %14.3f", mo->shock_stroke, mo->shock_energy);
        printf("\n");
        printf("     shape:");
        for (int r = 0; r < md.f; r++) {
            char name[2 * BOB_NAME_MAX];
            q_name(m, md.coord[r], name, sizeof name);
            double deg = round(mo->shape_deg[r]); /* -0 and +0 print alike */
            printf(" %s %.3f (%+.0f deg)", name, mo->shape[r], deg == 0 ? 0.0 : deg);
        }
        printf("\n     kinetic energy:");
        int order[64], nb = m->nbodies < 64 ? m->nbodies : 64;
        for (int b = 0; b < nb; b++)
            order[b] = b;
        for (int a = 1; a < nb; a++) /* largest share first */
            for (int b = a; b > 0 && mo->body_energy[order[b]] > mo->body_energy[order[b - 1]];
                 b--) {
                int t = order[b];
                order[b] = order[b - 1];
                order[b - 1] = t;
            }
        for (int b = 0; b < nb && b < 6 && mo->body_energy[order[b]] >= 0.01; b++)
            printf(" %s %.0f %%", m->bodies[order[b]].name, 100 * mo->body_energy[order[b]]);
        printf("\n");
    }
    if (m->ntorques && m->shock >= 0) {
        double w = md.harmonic * (m->ndrivers ? m->drivers[0].speed : 0), re, im;
        bob_modes_response(&md, w, &re, &im);
        double lag = bob_modes_phase_lag(&md, w);
        printf("# shock response to the torque (linear): static %.5f mm per N m",
               md.static_per_nm * 1e3);
        if (m->ndrivers && md.harmonic == 0)
            printf("; the torque has no harmonic (harmonic 0: a steady torque), so no forcing "
                   "frequency and no phase: n/a");
        else if (m->ndrivers)
            printf("; at %.1f rpm (forcing %.3f Hz) %.5f mm per N m of the harmonic, phase lag "
                   "%.1f deg of the forcing cycle = %.1f crank deg",
                   rpm, w / (2 * M_PI), hypot(re, im) * 1e3, lag, lag / md.harmonic);
        printf("\n");
    }
    if (c.excitation) {
        bob_initial eq = {0};
        st = bob_natural_equilibrium(m, &eq, &err);
        if (st != BOB_OK)
            fprintf(stderr, "bobsim: %s\n", err.msg);
        else
            st = bob_cli_print_excitation_static(m, &eq, 360);
        bob_initial_free(&eq);
        if (st != BOB_OK) {
            bob_modes_free(&md);
            bob_model_free(m);
            return st;
        }
    }
    if (nfrf && !(m->ntorques && m->shock >= 0)) {
        bob_modes_free(&md);
        bob_model_free(m);
        return bob_cli_fail(2, "%s: --frf needs a pedalling torque and a shock", c.model);
    }
    if (nfrf && plot && md.harmonic == 0) {
        bob_modes_free(&md);
        bob_model_free(m);
        return bob_cli_fail(2,
                            "%s: --plot: the torque has no harmonic (harmonic 0), so its "
                            "response has no phase to plot",
                            c.model);
    }
    if (nfrf) {
        char tmp[1024];
        FILE *csv = NULL;
        if (c.csv && !(csv = bob_cli_create(c.csv, tmp, sizeof tmp))) {
            bob_modes_free(&md);
            bob_model_free(m);
            return BOB_ERR_OUTPUT;
        }
        double *rows = malloc(sizeof *rows * 5 * (size_t)nfrf);
        if (!rows) {
            if (csv) bob_outfile_discard(csv, tmp);
            bob_modes_free(&md);
            bob_model_free(m);
            return BOB_ERR_INTERNAL;
        }
        printf("%10s %12s %18s %18s %14s\n", "rpm", "forcing (Hz)", "amplitude (mm/Nm)",
               "phase (forcing deg)", "phase (crank deg)");
        if (csv)
            fprintf(csv, "cadence_rpm,forcing_Hz,amplitude_mm_per_Nm,phase_lag_forcing_deg,"
                         "phase_lag_crank_deg\n");
        for (int k = 0; k < nfrf; k++) {
            double r = from + (to - from) * k / (nfrf - 1), re, im;
            double w = md.harmonic * r * 2 * M_PI / 60;
            bob_modes_response(&md, w, &re, &im);
            double lag = bob_modes_phase_lag(&md, w);
            double *row = &rows[5 * k];
            row[0] = r;
            row[1] = w / (2 * M_PI);
            row[2] = hypot(re, im) * 1e3;
            row[3] = lag;
            row[4] = md.harmonic ? lag / md.harmonic : NAN;
            if (md.harmonic == 0) { /* a steady torque: no forcing cycle, no phase */
                if (k == 0)
                    printf("# the torque has no harmonic (harmonic 0): the response is the static "
                           "one at every cadence and has no phase (n/a)\n");
                printf("%10.2f %12.4f %18.6f %18s %14s\n", row[0], row[1], row[2], "n/a", "n/a");
                if (csv) fprintf(csv, "%.6g,%.6g,%.8g,n/a,n/a\n", row[0], row[1], row[2]);
                continue;
            }
            printf("%10.2f %12.4f %18.6f %18.2f %14.2f\n", row[0], row[1], row[2], row[3], row[4]);
            if (csv)
                fprintf(csv, "%.6g,%.6g,%.8g,%.4f,%.4f\n", row[0], row[1], row[2], row[3], row[4]);
        }
        if (csv && bob_cli_commit(csv, tmp, c.csv) != 0) st = BOB_ERR_OUTPUT;
        if (plot && st == BOB_OK) {
            bob_plot pl;
            if (bob_plot_open(&pl, plot, 800, 600) != 0) {
                st = BOB_ERR_OUTPUT;
            } else {
                FILE *gp = pl.gp;
                fprintf(gp, "set multiplot layout 2,1 title ");
                char title[512];
                snprintf(title, sizeof title, "%s: linear shock response to the torque harmonic",
                         m->name);
                bob_plot_quote(gp, title);
                fprintf(gp, "\nset grid\nset xlabel 'cadence (rpm)'\nset ylabel 'amplitude "
                            "(mm per N m)'\nunset key\n");
                fprintf(gp, "plot '-' using 1:2 with lines lw 2\n");
                for (int k = 0; k < nfrf; k++)
                    fprintf(gp, "%.9g %.9g\n", rows[5 * k], rows[5 * k + 2]);
                fprintf(gp, "e\nset ylabel 'phase lag (forcing deg)'\nset yrange [-10:190]\n"
                            "plot '-' using 1:2 with lines lw 2\n");
                for (int k = 0; k < nfrf; k++)
                    fprintf(gp, "%.9g %.9g\n", rows[5 * k], rows[5 * k + 3]);
                fprintf(gp, "e\nunset multiplot\n");
                if (bob_plot_close(&pl) != 0) st = BOB_ERR_OUTPUT;
            }
        }
        free(rows);
    }
    bob_modes_free(&md);
    bob_model_free(m);
    return st;
}

static void usage_sensitivity(FILE *to)
{
    fprintf(to, "usage: bobsim sensitivity MODEL [options]\n"
                "Logarithmic sensitivities of the periodic steady state to every parameter p of\n"
                "the model file, by central differences p (1 +- h): d ln(power) / d ln(p), the\n"
                "same for |mean| and amplitude, and d(phase lag) / d ln(p) in forcing degrees.\n"
                "Sorted by the size of the power's sensitivity.\n"
                "  run options as for simulate (--legs, --gear, --param, --backend, --dt, ...;\n"
                "  not --steady: the steady state is always used; not --export-mjcf)\n"
                "  --rel H      relative step h, (0, 0.2] (default 0.01)\n"
                "  --csv FILE   the table as CSV\n");
}

typedef struct sens_row {
    char name[BOB_NAME_MAX];
    double value, power, mean, amplitude, phase; /* the four sensitivities */
    int up, down; /* 1: p (1 + h), p (1 - h) within the bounds and run */
} sens_row;

static int by_power_sensitivity(const void *a, const void *b)
{
    double x = fabs(((const sens_row *)a)->power), y = fabs(((const sens_row *)b)->power);
    return (x < y) - (x > y);
}

/* Steady-state metrics of the command line's model with parameter name = value. */
static int sens_point(const cli *c, const char *name, double value, bob_metrics *out)
{
    cli point = *c;
    if (name) {
        if (point.nparams == MAX_PARAMS) return bob_cli_fail(2, "too many --param options%s", "");
        point.params[point.nparams++] = (bob_override){name, value};
    }
    bob_model *m;
    int st = load_model(&point, &m);
    if (st != BOB_OK) return st;
    bob_run_options o = run_options_of(&point);
    bob_run r;
    bob_error err = {0};
    st = bob_simulate(m, &o, &r, &err);
    if (st != BOB_OK) {
        if (name)
            fprintf(stderr, "bobsim: sensitivity: the run with %s = %g: %s\n", name, value,
                    err.msg);
        else
            fprintf(stderr, "bobsim: sensitivity: the base run (the model as given): %s\n",
                    err.msg);
    } else {
        *out = r.metrics;
        char context[2 * BOB_NAME_MAX + 32];
        snprintf(context, sizeof context, "%s = %g", name ? name : "(base)", value);
        bob_stroke stroke = bob_run_stroke(m, &r);
        bob_run_opts_stroke_warning(m, &stroke, context);
        bob_run_free(&r);
    }
    bob_model_free(m);
    return st;
}

static int cmd_sensitivity(int argc, char **argv)
{
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return BOB_ERR_INTERNAL;
    int nrest = 0, opt_st = 0;
    double h = 0.01;
    /* sensitivity's own option, when a value follows (else it is the run options') */
    const bob_opt table[] = {
        {.name = "--rel",
         .kind = BOB_OPT_NUMBER,
         .to = &h,
         .lo = 1e-6,
         .hi = 0.2,
         .bad = "--rel must be a number in (0, 0.2] (is '{v}')"},
    };
    for (int i = 0; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage_sensitivity(stdout);
            free(rest);
            return 0;
        } else if (v && bob_opt_parse(table, 1, argc, argv, &i, &opt_st)) {
            if (opt_st) {
                free(rest);
                return opt_st;
            }
        } else {
            rest[nrest++] = argv[i];
        }
    }
    cli c;
    int st = parse_run_options(nrest, rest, &c, "sensitivity", BOB_RO_STEADY | BOB_RO_EXPORT,
                               "sensitivity always uses the periodic steady state and writes no "
                               "MJCF",
                               TAKES_CSV);
    free(rest);
    if (st) return st;
    c.steady = 1;
    const char *outs[1] = {c.csv}, *ins[1] = {c.model};
    if (bob_cli_check_outputs(outs, 1, ins, 1) != 0) return BOB_ERR_OUTPUT;
    bob_model *m;
    if ((st = load_model(&c, &m)) != BOB_OK) return st;
    int np = m->nparams;
    sens_row *rows = calloc((size_t)np + 1, sizeof *rows);
    if (!rows) {
        bob_model_free(m);
        return BOB_ERR_INTERNAL;
    }
    int n = 0;
    for (int k = 0; k < np; k++) {
        int given = 0; /* set on the command line: held */
        for (int q = 0; q < c.nparams; q++)
            given |= strcmp(c.params[q].name, m->params[k].name) == 0;
        if (given || m->params[k].value == 0) continue;
        snprintf(rows[n].name, sizeof rows[n].name, "%s", m->params[k].name);
        double v = m->params[k].value;
        /* a side beyond the parameter's bounds is left out: a one-sided difference */
        rows[n].up = !(v * (1 + h) > m->params[k].upper) && !(v * (1 + h) < m->params[k].lower);
        rows[n].down = !(v * (1 - h) > m->params[k].upper) && !(v * (1 - h) < m->params[k].lower);
        rows[n++].value = v;
    }
    char model_name[sizeof m->name];
    snprintf(model_name, sizeof model_name, "%s", m->name);
    bob_model_free(m);
    bob_metrics base;
    if ((st = sens_point(&c, NULL, 0, &base)) != BOB_OK) {
        free(rows);
        return st;
    }
    for (int k = 0; k < n && st == BOB_OK; k++) {
        bob_metrics up = base, down = base;
        double dl = (rows[k].up ? log1p(h) : 0) - (rows[k].down ? log1p(-h) : 0);
        if (rows[k].up) st = sens_point(&c, rows[k].name, rows[k].value * (1 + h), &up);
        if (st == BOB_OK && rows[k].down)
            st = sens_point(&c, rows[k].name, rows[k].value * (1 - h), &down);
        if (st != BOB_OK) break;
        rows[k].power = (log(up.damper_power) - log(down.damper_power)) / dl;
        rows[k].mean = (log(fabs(up.mean)) - log(fabs(down.mean))) / dl;
        rows[k].amplitude = (log(up.amplitude) - log(down.amplitude)) / dl;
        double dphi = up.phase_lag_deg - down.phase_lag_deg;
        dphi -= 360 * round(dphi / 360);
        rows[k].phase = dphi / dl;
        if (isatty(2)) fprintf(stderr, "\rbobsim sensitivity: %d/%d", k + 1, n);
    }
    if (isatty(2)) fprintf(stderr, "\n");
    if (st != BOB_OK) {
        free(rows);
        return st;
    }
    qsort(rows, (size_t)n, sizeof *rows, by_power_sensitivity);
    char tmp[1024];
    FILE *csv = NULL;
    if (c.csv && !(csv = bob_cli_create(c.csv, tmp, sizeof tmp))) {
        free(rows);
        return BOB_ERR_INPUT;
    }
    printf("# bobsim sensitivity %s (%s): periodic steady state, central differences p (1 +- "
           "%g)\n",
           c.model, model_name, h);
    printf("# at the model's values: power %.4f W, mean %.3f mm, amplitude %.3f mm, phase lag "
           "%.2f forcing deg (%.2f crank deg)\n",
           base.damper_power, base.mean * 1e3, base.amplitude * 1e3, base.phase_lag_deg,
           base.phase_lag_crank_deg);
    printf("%-18s %12s %14s %14s %14s %16s\n", "parameter", "value", "dln(power)", "dln|mean|",
           "dln(ampl.)", "dphase (deg)");
    if (csv)
        fprintf(csv, "parameter,value,dlnpower_dlnp,dlnabsmean_dlnp,dlnamplitude_dlnp,"
                     "dphase_deg_dlnp\n");
    for (int k = 0; k < n; k++) {
        const sens_row *r = &rows[k];
        printf("%-18s %12.6g %14.4f %14.4f %14.4f %16.3f%s\n", r->name, r->value, r->power, r->mean,
               r->amplitude, r->phase,
               r->up && r->down ? ""
               : r->up          ? "  (one-sided: at its lower bound)"
                                : "  (one-sided: at its upper bound)");
        if (csv)
            fprintf(csv, "%s,%.9g,%.6f,%.6f,%.6f,%.5f\n", r->name, r->value, r->power, r->mean,
                    r->amplitude, r->phase);
    }
    free(rows);
    if (csv && bob_cli_commit(csv, tmp, c.csv) != 0) return BOB_ERR_OUTPUT;
    return 0;
}

static void usage(FILE *to)
{
    fprintf(to,
            "usage: bobsim COMMAND MODEL [options]\n"
            "commands:\n"
            "  simulate   one run from static equilibrium; table and CSV time series\n"
            "  info       coordinates, constraints and degrees of freedom of a model\n"
            "  sweep      runs over ranges of parameters (cadence, torque, grade, ...), their product\n"
            "  explore    quasi-random designs: feasible set, Pareto fronts, what matters\n"
            "  uq         uncertain parameters propagated to power, mean, amplitude, phase\n"
            "  validate   every reference case with a known answer: pass or fail\n"
            "  benchmark  the IFToMM planar benchmark problems: digits, energy, CPU time\n"
            "  kinematics leverage ratio, anti-squat, axle path over the shock's stroke\n"
            "  optimize   NLopt over the model's bounded parameters; optimum model file\n"
            "  compare    the backends (natural, ode, mujoco) over a list of steps, side by side\n"
            "  modes      linear modes about static equilibrium; frequency response\n"
            "  draw       a picture of the mechanism (SVG, PNG); --vs overlays another\n"
            "  animate    one crank revolution of a run as an animated GIF (or SVG)\n"
            "  sensitivity  d ln(power) / d ln(p) for every parameter, on the steady state\n"
            "`bobsim COMMAND --help` describes a command's options; `bobsim --version`\n"
            "the version and the engines this bobsim was built with.\n");
}

/* The version, the engines built in (and why one is not), the licence. */
static int print_version(void)
{
    printf("bobsim %s\n", bob_version());
    printf("engines: natural (rmatrix, ali3p, ali3p4), ode%s\n",
           bob_mujoco_available() ? ", mujoco" : "");
    if (!bob_mujoco_available()) printf("not built: mujoco: %s\n", bob_mujoco_absent_reason());
    printf("licence: MIT (LICENSE)\n");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        if (argc > 2) return bob_cli_fail(2, "--version takes no arguments");
        return print_version();
    }
    if (strcmp(cmd, "simulate") == 0) return cmd_simulate(argc - 2, argv + 2);
    if (strcmp(cmd, "info") == 0) return cmd_info(argc - 2, argv + 2);
    /* the ensemble commands start MPI when launched by mpirun or srun */
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } ensembles[] = {{"sweep", bob_cmd_sweep},
                     {"explore", bob_cmd_explore},
                     {"uq", bob_cmd_uq},
                     {"optimize", bob_cmd_optimize}};
    for (size_t k = 0; k < sizeof ensembles / sizeof ensembles[0]; k++)
        if (strcmp(cmd, ensembles[k].name) == 0) {
            bob_ens_init(&argc, &argv);
            return bob_ens_finish(ensembles[k].run(argc - 2, argv + 2));
        }
    if (strcmp(cmd, "validate") == 0) return bob_cmd_validate(argc - 2, argv + 2);
    if (strcmp(cmd, "kinematics") == 0) return bob_cmd_kinematics(argc - 2, argv + 2);
    if (strcmp(cmd, "compare") == 0) return bob_cmd_compare(argc - 2, argv + 2);
    if (strcmp(cmd, "benchmark") == 0) return bob_cmd_benchmark(argc - 2, argv + 2);
    if (strcmp(cmd, "modes") == 0) return cmd_modes(argc - 2, argv + 2);
    if (strcmp(cmd, "draw") == 0) return bob_cmd_draw(argc - 2, argv + 2);
    if (strcmp(cmd, "animate") == 0) return bob_cmd_animate(argc - 2, argv + 2);
    if (strcmp(cmd, "sensitivity") == 0) return cmd_sensitivity(argc - 2, argv + 2);
    fprintf(stderr, "bobsim: unknown command '%s'\n", cmd);
    usage(stderr);
    return 2;
}
