# what every program here shares (cli.c): the strict number parser, the output checks,
# the safe writing of outputs, the plots and the signal handling; the option tables' parser
# (opt_table.c)
add_library(bobsim_cli_common STATIC cli.c opt_table.c)
target_link_libraries(bobsim_cli_common PUBLIC bobsim_core)
# the command (its target is bobsim_cli, the library being bobsim; the program is bobsim)
add_executable(bobsim_cli bobsim.c benchmark_cmd.c run_opts.c compare_cmd.c draw_cmd.c excitation_out.c
                          kinematics_cmd.c mujoco_opts.c ode_opts.c optimize_cmd.c validate_cmd.c
                          sweep_cmd.c explore_cmd.c uq_cmd.c ens_cli.c design_opts.c
                          multistart_cmd.c)
set_target_properties(bobsim_cli PROPERTIES OUTPUT_NAME bobsim)
target_link_libraries(bobsim_cli PRIVATE bobsim_cli_common bobsim_core bobsim_optim)
add_executable(bench bench.c)
target_link_libraries(bench PRIVATE bobsim_cli_common bobsim_core bobsim_optim)
add_executable(calibrate calibrate.c ens_cli.c)
target_link_libraries(calibrate PRIVATE bobsim_cli_common bobsim_core NLopt::nlopt)
add_executable(match_shock match_shock.c)
target_link_libraries(match_shock PRIVATE bobsim_cli_common bobsim_core)
