# Each test program states the physics it checks; see the comment at its top.
function(bob_test name)
  add_executable(${name} ${name}.c testutil.c)
  target_link_libraries(${name} PRIVATE bobsim_core)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

bob_test(test_model_file)
bob_test(test_natural)
bob_test(test_excitation)
bob_test(test_spring)
bob_test(test_bike)
bob_test(test_ode)
bob_test(test_kinematics)
bob_test(test_origin)
# The free-running variant: chain constraint, energy, power balance, tension, slack, flywheel.
bob_test(test_free)
# The MuJoCo backend (skipped, exit 77, when bobsim is built without MuJoCo).
bob_test(test_mujoco)
set_tests_properties(test_mujoco PROPERTIES SKIP_RETURN_CODE 77)
# The free-running variant on ODE and MuJoCo against the natural solver and closed forms.
bob_test(test_free_engines)
add_test(NAME mujoco_cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mujoco_cli.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(mujoco_cli PROPERTIES SKIP_RETURN_CODE 77)
# The engines built (bobsim --version), a requested engine that is absent (exit 2 with
# the reason), compare when every run of a backend failed.
add_test(NAME engines COMMAND bash ${PROJECT_SOURCE_DIR}/tests/engines.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
bob_test(test_benchmarks)
bob_test(test_slider)
bob_test(test_paths)
# Each candidate bike of docs/fidelity.md against the command printed beside it.
add_test(NAME fidelity_doc COMMAND bash ${PROJECT_SOURCE_DIR}/tests/fidelity_doc.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# simulate --states: the whole state at every step against the solver's own.
add_executable(test_states test_states.c testutil.c)
target_link_libraries(test_states PRIVATE bobsim_core)
add_test(NAME test_states COMMAND test_states $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Modes, the periodic steady state and the sensitivities (it runs the bobsim command too).
add_executable(test_fidelity test_fidelity.c testutil.c)
target_link_libraries(test_fidelity PRIVATE bobsim_core)
add_test(NAME test_fidelity COMMAND test_fidelity $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The command line on bad input (exit status, message, no half-written output).
add_test(NAME cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Design optimization with NLopt.
bob_test(test_optimize)
target_link_libraries(test_optimize PRIVATE bobsim_optim)

# Every reference case with a known answer (bobsim validate).
add_test(NAME validate COMMAND $<TARGET_FILE:bobsim_cli> validate WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The command line's output by content: exit statuses, sweep row = simulate run,
# determinism on both backends, the CSV columns and values.
add_test(NAME cli_content COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli_content.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# Hostile input: every file of tests/hostile/cases.tsv on both backends, its exit status
# and the field its message names.
add_test(NAME hostile COMMAND bash ${PROJECT_SOURCE_DIR}/tests/hostile/run.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# The reproducers of past crashes, injections and destroyed files; outputs that are
# inputs; interrupted optimize and sweep; the exit-status table of README.md.
add_test(NAME robust COMMAND bash ${PROJECT_SOURCE_DIR}/tests/robust.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# alone: its interruptions are timed (a signal after 1 s), and run beside other tests it has
# lost its scratch directory mid-run (cause not yet found)
set_tests_properties(robust PROPERTIES RUN_SERIAL TRUE)

# Every public function with NULL pointers: a status, -1, NAN, NULL or nothing, no crash;
# and that every function of the headers is covered.
bob_test(test_null)
target_link_libraries(test_null PRIVATE bobsim_optim)
add_test(NAME null_coverage COMMAND bash ${PROJECT_SOURCE_DIR}/tests/null_coverage.sh
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The library's guards: ODE's error handler, strict numbers, step limits, safe outputs.
bob_test(test_hostile)

# The fuzz target (tests/fuzz/fuzz_model.c: the loader, the statics and every engine's
# first steps; tools/fuzz.sh runs a campaign with afl-fuzz):
# here it replays the seed corpus, the hostile files and every past crash. Under the
# sanitizer build (-DBOB_SANITIZE=ON) any ASan or UBSan report fails it.
add_executable(fuzz_model fuzz/fuzz_model.c)
target_link_libraries(fuzz_model PRIVATE bobsim_core)
add_test(NAME fuzz_replay
         COMMAND fuzz_model models models/benchmarks models/validation tests/bad tests/geometry tests/fuzz/corpus
                 tests/fuzz/crashes
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz_replay PROPERTIES ENVIRONMENT
                     "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1;ASAN_OPTIONS=abort_on_error=0:detect_leaks=1")

# The installed library: cmake --install into a temporary prefix, the example built
# through pkg-config and through find_package(bobsim), and run.
add_test(NAME install COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install.sh ${PROJECT_BINARY_DIR}
         $<TARGET_FILE:bobsim_cli> WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# C++ against the shared library: examples/cadence_sweep.cpp compiled as C++17 (the public
# headers' extern "C" guards make it link) and run; its damper powers are the bobsim
# command's for the same runs.
add_executable(cadence_sweep ${PROJECT_SOURCE_DIR}/examples/cadence_sweep.cpp)
target_compile_options(cadence_sweep PRIVATE -Werror)
target_link_libraries(cadence_sweep PRIVATE bobsim)
add_test(NAME cxx_example COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cxx_example.sh
         $<TARGET_FILE:cadence_sweep> $<TARGET_FILE:bobsim_cli> WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# bobsim draw and animate: valid SVG (xmllint), PNG and GIF files of the sizes asked for.
add_test(NAME draw COMMAND bash ${PROJECT_SOURCE_DIR}/tests/draw.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The numbers the docs quote beside a check marker are what the commands print.
add_test(NAME doc_numbers COMMAND bash ${PROJECT_SOURCE_DIR}/tests/doc_numbers.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# tools/plot_reference.sh remakes every picture of docs/img/, and only into out/img/ unless
# asked to replace the committed ones.
add_test(NAME plot_coverage COMMAND bash ${PROJECT_SOURCE_DIR}/tests/plot_coverage.sh
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# compare on any mechanism: point trajectories, second order on both solvers.
add_test(NAME compare_any COMMAND bash ${PROJECT_SOURCE_DIR}/tests/compare_any.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The Python bindings (python/): installed library, pip build, pytest, examples; skipped
# (exit 77) without Python 3, numpy, cffi and pytest.
add_test(NAME python COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python.sh ${PROJECT_BINARY_DIR} $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python PROPERTIES SKIP_RETURN_CODE 77)

# Modes on more than one degree of freedom, statics from a horizontal start, --frf end to end.
add_executable(test_linear test_linear.c testutil.c)
target_link_libraries(test_linear PRIVATE bobsim_core)
add_test(NAME test_linear COMMAND test_linear $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The periodic steady state against physics on every engine, its singular fallback, and
# the sensitivities against two-run differences.
add_executable(test_shooting test_shooting.c testutil.c)
target_link_libraries(test_shooting PRIVATE bobsim_core)
add_test(NAME test_shooting COMMAND test_shooting $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# ALI3-P's reactions and Newton count, the loader's masses and velocities, the angle of a
# vector between two bodies, benchmark digits.
bob_test(test_features)

# Output content: --states spring columns and energies, kinematics CSV = table, draw's data
# and SVG against the states and the geometry.
add_test(NAME outputs COMMAND bash ${PROJECT_SOURCE_DIR}/tests/outputs.sh $<TARGET_FILE:bobsim_cli>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# draw's SVG parsed as SVG (xml.etree): its own transform from metres worked out from its
# axes, the joints, bodies, wheels, shock, chain run, instant centre and anti-squat line
# against the states, the kinematics and the model (Debian's python3 with python3-yaml).
find_program(BOB_PYTHON3 python3 HINTS /usr/bin)
if(NOT BOB_PYTHON3)
  set(BOB_PYTHON3 python3)
endif()
add_test(NAME draw_svg COMMAND ${BOB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/draw_svg.py
         $<TARGET_FILE:bobsim_cli> WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The ensemble driver in one process: explore on a toy problem with a known Pareto front,
# uq of a linear model against its analytic mean and variance, checkpoint and resume.
bob_test(test_ensemble)
# The ensemble commands: np 2 byte-identical to serial (skipped without MPI), a killed run
# resumed, a design that cannot assemble as a failed row.
add_test(NAME ensemble COMMAND bash ${PROJECT_SOURCE_DIR}/tests/ensemble.sh $<TARGET_FILE:bobsim_cli>
         "${MPI_C_FOUND}" "${MPIEXEC_EXECUTABLE}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
