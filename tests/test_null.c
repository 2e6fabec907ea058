/* Every public function of the public headers (include/bobsim/) checks its pointers: called with
 * NULL for every pointer argument it returns BOB_ERR_INPUT (a status), -1 (an index or count), NAN
 * (a number), NULL (a pointer) or a zeroed value, or does nothing, and never crashes. The
 * main entry points are also called with one NULL at a time beside valid arguments, and
 * their message names the function and the argument: the docs/api.md example without a
 * model path is bob_model_load(NULL, ...). tests/null_coverage.sh checks that this file
 * calls every function the headers declare (those without pointer arguments are listed
 * at the end). */
#include "bobsim.h"
#include "ensemble.h"
#include "testutil.h"

#include <math.h>
#include <string.h>

static void all_null(void)
{
    bob_error err = {{0}};
    bob_initial_free(NULL);
    CHECK(bob_initial_copy(NULL, NULL) == BOB_ERR_INPUT, "bob_initial_copy with NULL pointers");
    CHECK(bob_backend_find(NULL) == NULL, "bob_backend_find with NULL pointers");
    CHECK(bob_benchmark_run(NULL, NULL, 0, NULL, NULL) == BOB_ERR_INPUT,
          "bob_benchmark_run with NULL pointers");
    bob_natural_coordinate(NULL, 0, NULL, NULL, 0, NULL, NULL);
    bob_bike_refs_find(NULL, NULL);
    bob_bike_frame_local(NULL, NULL, NULL, NULL, NULL);
    CHECK(bob_bike_sweep(NULL, NULL, NULL, 0, NULL, NULL, NULL, NULL, NULL) == -1,
          "bob_bike_sweep with NULL pointers");
    CHECK(isnan(bob_bike_rate(NULL, NULL, NULL, NULL, 0, NULL)),
          "bob_bike_rate with NULL pointers");
    CHECK(bob_bike_leverage(NULL, NULL, 0, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_bike_leverage with NULL pointers");
    CHECK(bob_bike_kinematics(NULL, 0, 0, 0, NULL, NULL) == -1,
          "bob_bike_kinematics with NULL pointers");
    CHECK(bob_parse_decimal(NULL, NULL) == -1, "bob_parse_decimal with NULL pointers");
    CHECK(bob_model_check_limits(NULL, NULL) == BOB_ERR_INPUT,
          "bob_model_check_limits with NULL pointers");
    CHECK(bob_compare_run(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_compare_run with NULL pointers");
    bob_compare_free(NULL);
    bob_curve_difference(NULL, NULL, 0, 0, NULL, NULL);
    CHECK(isnan(bob_run_mean_driver_power(NULL, 0, 0)),
          "bob_run_mean_driver_power with NULL pointers");
    CHECK(bob_design_create(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_design_create with NULL pointers");
    bob_design_free(NULL);
    CHECK(bob_design_problem(NULL) == NULL, "bob_design_problem with NULL pointers");
    CHECK(bob_design_write(NULL, NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_design_write with NULL pointers");
    {
        bob_metrics z = bob_measure(NULL, 0, 0, 0, 0, 0);
        (void)z;
    }
    {
        bob_pose z = bob_body_pose(NULL, 0, NULL);
        (void)z;
    }
    bob_pose_apply(NULL, NULL, NULL);
    CHECK(isnan(bob_body_omega(NULL, 0, NULL, NULL)), "bob_body_omega with NULL pointers");
    bob_body_point_velocity(NULL, 0, NULL, NULL, NULL, NULL);
    CHECK(bob_upper_tangent(NULL, 0, NULL, 0, NULL, NULL) == -1,
          "bob_upper_tangent with NULL pointers");
    CHECK(isnan(bob_chain_cog_torque(NULL, 0, NULL, 0)), "bob_chain_cog_torque with NULL pointers");
    CHECK(bob_loads_max(NULL) == -1, "bob_loads_max with NULL pointers");
    CHECK(bob_loads_eval(NULL, NULL, NULL, 0, 0, NULL) == -1, "bob_loads_eval with NULL pointers");
    bob_spring_state(NULL, 0, NULL, NULL, NULL, NULL);
    CHECK(isnan(bob_body_kinetic(NULL, 0, NULL, NULL)), "bob_body_kinetic with NULL pointers");
    CHECK(isnan(bob_model_com(NULL, NULL, NULL)), "bob_model_com with NULL pointers");
    {
        bob_energy z = bob_energy_eval(NULL, NULL, NULL, 0);
        (void)z;
    }
    bob_model_free(NULL);
    CHECK(bob_model_add_point(NULL, NULL, 0, 0) == -1, "bob_model_add_point with NULL pointers");
    CHECK(bob_model_add_body(NULL, NULL) == -1, "bob_model_add_body with NULL pointers");
    CHECK(bob_model_add_coord(NULL, NULL, 0) == -1, "bob_model_add_coord with NULL pointers");
    CHECK(bob_model_add_wheel(NULL, NULL) == -1, "bob_model_add_wheel with NULL pointers");
    CHECK(bob_model_add_link(NULL, NULL) == -1, "bob_model_add_link with NULL pointers");
    CHECK(bob_model_add_slider(NULL, NULL) == -1, "bob_model_add_slider with NULL pointers");
    CHECK(bob_model_add_driver(NULL) == -1, "bob_model_add_driver with NULL pointers");
    CHECK(bob_model_add_spring(NULL, NULL) == -1, "bob_model_add_spring with NULL pointers");
    CHECK(bob_model_add_torque(NULL, NULL) == -1, "bob_model_add_torque with NULL pointers");
    CHECK(bob_model_add_chain(NULL) == -1, "bob_model_add_chain with NULL pointers");
    CHECK(bob_model_add_param(NULL, NULL, 0) == -1, "bob_model_add_param with NULL pointers");
    CHECK(bob_model_find_point(NULL, NULL) == -1, "bob_model_find_point with NULL pointers");
    CHECK(bob_model_find_body(NULL, NULL) == -1, "bob_model_find_body with NULL pointers");
    CHECK(bob_model_find_coord(NULL, NULL) == -1, "bob_model_find_coord with NULL pointers");
    CHECK(bob_model_find_spring(NULL, NULL) == -1, "bob_model_find_spring with NULL pointers");
    CHECK(bob_model_find_torque(NULL, NULL) == -1, "bob_model_find_torque with NULL pointers");
    CHECK(bob_model_find_param(NULL, NULL) == -1, "bob_model_find_param with NULL pointers");
    CHECK(bob_model_check(NULL, NULL) == BOB_ERR_INPUT, "bob_model_check with NULL pointers");
    CHECK(bob_model_gear_absolute(NULL, 0, NULL) == BOB_ERR_INPUT,
          "bob_model_gear_absolute with NULL pointers");
    CHECK(bob_model_set_operating(NULL, 0, 0, 0, NULL) == BOB_ERR_INPUT,
          "bob_model_set_operating with NULL pointers");
    CHECK(isnan(bob_model_phase(NULL, 0)), "bob_model_phase with NULL pointers");
    CHECK(isnan(bob_model_driver_value(NULL, 0)), "bob_model_driver_value with NULL pointers");
    CHECK(isnan(bob_model_theta_origin_value(NULL, 0, BOB_THETA_TOP)),
          "bob_model_theta_origin_value with NULL pointers");
    CHECK(isnan(bob_model_torque_value(NULL, 0, 0)), "bob_model_torque_value with NULL pointers");
    CHECK(isnan(bob_model_torque_at(NULL, 0, 0, 0, 0)), "bob_model_torque_at with NULL pointers");
    CHECK(bob_model_free_running(NULL) == 0, "bob_model_free_running with NULL pointers");
    CHECK(isnan(bob_torque_now(NULL, 0, NULL, NULL, 0)), "bob_torque_now with NULL pointers");
    {
        double rate = 0;
        CHECK(isnan(bob_crank_angle(NULL, NULL, NULL, &rate)) && isnan(rate),
              "bob_crank_angle with NULL pointers");
        CHECK(bob_loads_eval_rolling(NULL, NULL, NULL, 0, BOB_LOADS_ALL, NULL, NULL) == -1,
              "bob_loads_eval_rolling with NULL pointers");
        double drag = 1, rolling = 1;
        bob_resistance_power(NULL, NULL, NULL, NULL, &drag, &rolling);
        CHECK(drag == 0 && rolling == 0, "bob_resistance_power with NULL pointers");
    }
    CHECK(bob_body_point_slot(NULL, 0) == -1, "bob_body_point_slot with NULL pointers");
    CHECK(bob_model_body_of_point(NULL, 0) == -1, "bob_model_body_of_point with NULL pointers");
    CHECK(bob_bike_kinematics_with(NULL, 0, 0, 0, NULL, NULL, NULL) == -1,
          "bob_bike_kinematics_with with NULL pointers");
    CHECK(bob_bike_sag(NULL, 0, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_bike_sag with NULL pointers");
    CHECK(isnan(bob_bike_shock_force(NULL, 0, NULL)), "bob_bike_shock_force with NULL pointers");
    CHECK(bob_check_interrupt(NULL, 0, NULL) == BOB_OK,
          "bob_check_interrupt: no flag set, no model needed");
    bob_ens_checkpoint_remove(NULL); /* NULL: documented (none, nothing to do) */
    CHECK(isnan(bob_ens_correlation(0, NULL, 0, NULL, 0, NULL)),
          "bob_ens_correlation with NULL pointers");
    CHECK(bob_ens_design_parse(NULL, NULL) == -1, "bob_ens_design_parse with NULL pointers");
    CHECK(isnan(bob_ens_dist_mean(NULL)), "bob_ens_dist_mean with NULL pointers");
    CHECK(bob_ens_dist_parse(NULL, 0, NULL, NULL, 0) == -1,
          "bob_ens_dist_parse with NULL pointers");
    CHECK(isnan(bob_ens_dist_sd(NULL)), "bob_ens_dist_sd with NULL pointers");
    CHECK(isnan(bob_ens_dist_value(NULL, 0)), "bob_ens_dist_value with NULL pointers");
    CHECK(bob_ens_pareto(0, NULL, NULL, NULL, NULL) == -1, "bob_ens_pareto with NULL pointers");
    CHECK(isnan(bob_ens_quantile(NULL, 0, 0)), "bob_ens_quantile with NULL pointers");
    bob_ens_result_free(NULL); /* NULL: documented (none, nothing to do) */
    CHECK(bob_ens_run(NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_ens_run with NULL pointers");
    CHECK(bob_ens_sample(0, 0, 0, 0, NULL, NULL) == BOB_ERR_INPUT,
          "bob_ens_sample with NULL pointers");
    CHECK(bob_ens_src(0, 0, NULL, NULL, NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_ens_src with NULL pointers");
    CHECK(bob_excitation_eval(NULL, 0, NULL, NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_excitation_eval with NULL pointers");
    CHECK(isnan(bob_explore_con(NULL, NULL, 0, 0)), "bob_explore_con with NULL pointers");
    CHECK(isnan(bob_explore_extra(NULL, NULL, 0, 0)), "bob_explore_extra with NULL pointers");
    CHECK(isnan(bob_explore_objective(NULL, NULL, 0)), "bob_explore_objective with NULL pointers");
    bob_explore_result_free(NULL); /* NULL: documented (none, nothing to do) */
    CHECK(bob_explore_run(NULL, NULL, 0, NULL, NULL) == BOB_ERR_INPUT,
          "bob_explore_run with NULL pointers");
    {
        bob_harmonic z = bob_harmonic_of(NULL, NULL, 0, 0);
        (void)z;
    }
    CHECK(isnan(bob_model_driver_value(NULL, 0)), "bob_model_driver_value with NULL pointers");
    CHECK(isnan(bob_model_theta_origin_value(NULL, 0, 0)),
          "bob_model_theta_origin_value with NULL pointers");
    CHECK(bob_ode_step_trap_selftest(NULL, 0) == -1,
          "bob_ode_step_trap_selftest with NULL pointers");
    bob_set_interrupt_flag(NULL); /* NULL: documented (none, nothing to do) */
    CHECK(bob_ode_check_work(NULL, 0, NULL) == BOB_ERR_INPUT,
          "bob_ode_check_work with NULL pointers");
    bob_reduced_start_from(NULL, NULL);
    CHECK(bob_run_check_steps(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_run_check_steps with NULL pointers");
    {
        bob_stroke z = bob_run_stroke(NULL, NULL);
        (void)z;
    }
    CHECK(isnan(bob_spring_energy(NULL, 0)), "bob_spring_energy with NULL pointers");
    CHECK(bob_spring_force_curve(NULL, 0, 0, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_spring_force_curve with NULL pointers");
    CHECK(isnan(bob_spring_stiffness(NULL, 0)), "bob_spring_stiffness with NULL pointers");
    {
        bob_spring_tension z = bob_spring_tension_at(NULL, 0, 0);
        (void)z;
    }
    CHECK(bob_model_ncoordinates(NULL) == 0, "bob_model_ncoordinates with NULL");
    bob_error_set(NULL, NULL, NULL, "%s", "no error to fill"); /* err NULL: nothing */
    bob_error_set(&err, NULL, NULL, NULL);                     /* no format: nothing */
    CHECK(bob_model_load(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_model_load with NULL pointers");
    CHECK(bob_modes_compute(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_modes_compute with NULL pointers");
    bob_modes_free(NULL);
    bob_modes_response(NULL, 0, NULL, NULL);
    {
        bob_spring_tension t = bob_spring_tension_at(NULL, 0.1, 0);
        CHECK(t.elastic == 0 && t.bumper == 0 && t.damping == 0, "bob_spring_tension_at");
        CHECK(isnan(bob_spring_energy(NULL, 0.1)), "bob_spring_energy with NULL pointers");
        CHECK(isnan(bob_spring_stiffness(NULL, 0.1)), "bob_spring_stiffness with NULL pointers");
        CHECK(bob_spring_force_curve(NULL, 0.1, 0.2, 3, NULL, NULL, NULL) == BOB_ERR_INPUT,
              "bob_spring_force_curve with NULL pointers");
        bob_stroke sk = bob_run_stroke(NULL, NULL);
        CHECK(!sk.known, "bob_run_stroke with NULL pointers");
        CHECK(bob_excitation_eval(NULL, 0, NULL, NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
              "bob_excitation_eval with NULL pointers");
        bob_harmonic h = bob_harmonic_of(NULL, NULL, 3, 2);
        CHECK(h.mean == 0 && h.amplitude == 0, "bob_harmonic_of with NULL pointers");
    }
    CHECK(isnan(bob_modes_phase_lag(NULL, 0)), "bob_modes_phase_lag with NULL pointers");
    CHECK(bob_mujoco_check_options(NULL, 0, NULL) == BOB_ERR_INPUT,
          "bob_mujoco_check_options with NULL pointers");
    CHECK(bob_mujoco_set_options(NULL, NULL) == BOB_ERR_INPUT,
          "bob_mujoco_set_options with NULL pointers");
    CHECK(bob_mujoco_parse_option(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_mujoco_parse_option with NULL pointers");
    CHECK(bob_mujoco_mjcf(NULL, NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_mujoco_mjcf with NULL pointers");
    CHECK(bob_mujoco_create_from_file(NULL, NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_mujoco_create_from_file with NULL pointers");
    bob_mujoco_drift(NULL, NULL, NULL);
    CHECK(bob_natural_info(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_natural_info with NULL pointers");
    CHECK(bob_natural_assemble(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_natural_assemble with NULL pointers");
    CHECK(bob_natural_equilibrium(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_natural_equilibrium with NULL pointers");
    CHECK(bob_natural_set_velocities(NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_natural_set_velocities with NULL pointers");
    CHECK(bob_natural_constraints(NULL, NULL, 0, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_natural_constraints with NULL pointers");
    CHECK(bob_natural_sweep(NULL, 0, NULL, 0, NULL, NULL, NULL, NULL) == -1,
          "bob_natural_sweep with NULL pointers");
    bob_natural_extra_coordinates(NULL, NULL, NULL, NULL, NULL, NULL);
    CHECK(bob_reduced_new(NULL, NULL, 0, NULL, NULL) == BOB_ERR_INPUT,
          "bob_reduced_new with NULL pointers");
    bob_reduced_free(NULL);
    CHECK(bob_reduced_dim(NULL) == -1, "bob_reduced_dim with NULL pointers");
    CHECK(bob_reduced_coordinate(NULL, 0) == -1, "bob_reduced_coordinate with NULL pointers");
    CHECK(bob_reduced_accel(NULL, NULL, NULL, 0, NULL) == BOB_ERR_INPUT,
          "bob_reduced_accel with NULL pointers");
    CHECK(bob_reduced_state(NULL, NULL, NULL, 0, NULL, NULL) == BOB_ERR_INPUT,
          "bob_reduced_state with NULL pointers");
    bob_reduced_project(NULL, NULL, NULL, NULL, NULL);
    CHECK(bob_ode_check_options(NULL, NULL) == BOB_ERR_INPUT,
          "bob_ode_check_options with NULL pointers");
    CHECK(bob_ode_set_options(NULL, NULL) == BOB_ERR_INPUT,
          "bob_ode_set_options with NULL pointers");
    CHECK(bob_ode_parse_option(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT,
          "bob_ode_parse_option with NULL pointers");
    CHECK(bob_ode_trap_selftest(NULL, 0) == -1, "bob_ode_trap_selftest with NULL pointers");
    CHECK(bob_opt_algo_parse(NULL, NULL) == -1, "bob_opt_algo_parse with NULL pointers");
    CHECK(bob_opt_run(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT, "bob_opt_run with NULL pointers");
    CHECK(bob_opt_eval_feasible(NULL, NULL, 0) == 0, "bob_opt_eval_feasible with NULL pointers");
    CHECK(bob_simulate(NULL, NULL, NULL, NULL) == BOB_ERR_INPUT, "bob_simulate with NULL pointers");
    bob_run_free(NULL);
}

/* one NULL at a time beside valid arguments; the message names function and argument */
static void one_null(void)
{
    bob_error err = {{0}};
    bob_load_options lo = bob_default_load_options();
    bob_model *m = (bob_model *)1; /* must be reset to NULL on failure */
    CHECK(bob_model_load(NULL, &lo, &m, &err) == BOB_ERR_INPUT, "load without a path");
    CHECK(m == NULL, "load without a path: *out not reset");
    CHECK(strcmp(err.msg, "bob_model_load: path is NULL") == 0, "message '%s'", err.msg);
    CHECK(bob_model_load("models/pendulum.yaml", &lo, NULL, &err) == BOB_ERR_INPUT,
          "load without out");
    CHECK(bob_model_load(NULL, &lo, &m, NULL) == BOB_ERR_INPUT, "load without err");
    /* a NULL load options is the default (documented) */
    CHECK(bob_model_load("models/pendulum.yaml", NULL, &m, &err) == BOB_OK, "load: %s", err.msg);
    if (!m) return;
    bob_run_options o = bob_default_run_options();
    bob_run r;
    CHECK(bob_simulate(m, NULL, &r, &err) == BOB_ERR_INPUT, "simulate without options");
    CHECK(strcmp(err.msg, "bob_simulate: opt is NULL") == 0, "message '%s'", err.msg);
    CHECK(bob_simulate(m, &o, NULL, &err) == BOB_ERR_INPUT, "simulate without out");
    CHECK(bob_simulate(NULL, &o, &r, &err) == BOB_ERR_INPUT, "simulate without model");
    CHECK(strcmp(err.msg, "bob_simulate: m is NULL") == 0, "message '%s'", err.msg);
    bob_modes md;
    CHECK(bob_modes_compute(m, NULL, &err) == BOB_ERR_INPUT, "modes without out");
    CHECK(strcmp(err.msg, "bob_modes_compute: out is NULL") == 0, "message '%s'", err.msg);
    CHECK(bob_modes_compute(NULL, &md, &err) == BOB_ERR_INPUT, "modes without model");
    CHECK(bob_run_free_revolution(m, NULL, &err) == BOB_ERR_INPUT, "free revolution without run");
    CHECK(bob_run_free_revolution(NULL, &r, &err) == BOB_ERR_INPUT &&
              strcmp(err.msg, "bob_run_free_revolution: m is NULL") == 0,
          "free revolution without model: '%s'", err.msg);
    bob_compare_options co = bob_default_compare_options();
    bob_compare c;
    CHECK(bob_compare_run(m, NULL, &c, &err) == BOB_ERR_INPUT, "compare without options");
    CHECK(bob_compare_run(m, &co, NULL, &err) == BOB_ERR_INPUT, "compare without out");
    bob_initial init;
    CHECK(bob_natural_assemble(m, NULL, &err) == BOB_ERR_INPUT, "assemble without out");
    CHECK(bob_natural_assemble(NULL, &init, &err) == BOB_ERR_INPUT, "assemble without model");
    bob_design *d = (bob_design *)1;
    bob_design_options dopt = bob_default_design_options();
    CHECK(bob_design_create(NULL, &dopt, &d, &err) == BOB_ERR_INPUT && d == NULL,
          "design without a path");
    CHECK(strcmp(err.msg, "bob_design_create: path is NULL") == 0, "message '%s'", err.msg);
    CHECK(bob_model_set_operating(NULL, 60, NAN, NAN, &err) == BOB_ERR_INPUT, "operating");
    /* the model is still whole: a run works */
    CHECK(bob_simulate(m, &o, &r, &err) == BOB_OK, "simulate after the refusals: %s", err.msg);
    bob_run_free(&r);
    bob_model_free(m);
    /* every _free takes NULL */
    bob_model_free(NULL);
    bob_run_free(NULL);
    bob_modes_free(NULL);
    bob_compare_free(NULL);
    bob_initial_free(NULL);
    bob_reduced_free(NULL);
    bob_design_free(NULL);
}

/* The ensembles (ensemble.h): every pointer argument NULL. */
static void ensemble_null(void)
{
    bob_error err = {{0}};
    bob_ens_result er;
    CHECK(bob_ens_run(NULL, NULL, NULL, NULL, NULL) == BOB_ERR_INPUT, "bob_ens_run");
    CHECK(bob_ens_run(NULL, NULL, NULL, &er, &err) == BOB_ERR_INPUT &&
              strcmp(err.msg, "bob_ens_run: o is NULL") == 0,
          "bob_ens_run without options: '%s'", err.msg);
    bob_ens_result_free(NULL);
    bob_ens_checkpoint_remove(NULL);
    CHECK(bob_ens_design_parse(NULL, NULL) == -1, "bob_ens_design_parse");
    CHECK(bob_ens_sample(BOB_ENS_SOBOL, 2, 2, 0, NULL, NULL) == BOB_ERR_INPUT, "bob_ens_sample");
    CHECK(bob_ens_pareto(2, NULL, NULL, NULL, NULL) == -1, "bob_ens_pareto");
    CHECK(bob_ens_src(2, 1, NULL, NULL, NULL, NULL, NULL, NULL) == BOB_ERR_INPUT, "bob_ens_src");
    CHECK(isnan(bob_ens_quantile(NULL, 3, 0.5)), "bob_ens_quantile");
    CHECK(isnan(bob_ens_correlation(3, NULL, 1, NULL, 1, NULL)), "bob_ens_correlation");
    CHECK(bob_ens_dist_parse(NULL, 0, NULL, NULL, 0) == -1, "bob_ens_dist_parse");
    CHECK(isnan(bob_ens_dist_value(NULL, 0.5)), "bob_ens_dist_value");
    CHECK(isnan(bob_ens_dist_mean(NULL)), "bob_ens_dist_mean");
    CHECK(isnan(bob_ens_dist_sd(NULL)), "bob_ens_dist_sd");
    CHECK(bob_explore_run(NULL, NULL, 0, NULL, NULL) == BOB_ERR_INPUT, "bob_explore_run");
    bob_explore_result_free(NULL);
    CHECK(isnan(bob_explore_objective(NULL, NULL, 0)), "bob_explore_objective");
    CHECK(isnan(bob_explore_con(NULL, NULL, 0, 0)), "bob_explore_con");
    CHECK(isnan(bob_explore_extra(NULL, NULL, 0, 0)), "bob_explore_extra");
    /* bob_ens_init takes NULL (no arguments for MPI); outside a launcher it starts nothing */
    CHECK(bob_ens_init(NULL, NULL) == 1 && bob_ens_size() == 1 && bob_ens_rank() == 0,
          "bob_ens_init outside an MPI launcher");
    CHECK(bob_ens_finish(3) == 3, "bob_ens_finish returns the status");
}

int main(void)
{
    all_null();
    ensemble_null();
    one_null();
    /* not called here: bob_ens_init and bob_ens_finish (they start and end MPI; NULL
     * argc and argv are allowed, as MPI_Init's). Without pointer arguments (nothing to
     * check): bob_bike_default_kin_options, bob_ens_design_name, bob_ens_have_mpi, bob_ens_rank,
     * bob_ens_size, bob_natural_path, bob_natural_set_path, bob_sprocket_radius,
     * bob_default_compare_options, bob_default_design_options, bob_version, bob_model_new,
     * bob_default_load_options, bob_mujoco_default_options, bob_mujoco_get_options,
     * bob_mujoco_available, bob_mujoco_absent_reason, bob_ode_default_options, bob_ode_get_options,
     * bob_opt_algo_name, bob_default_opt_settings, bob_default_run_options */
    return test_finish("test_null");
}
