# The generic mechanism engine: sources of the bobsim library (its
# target, bobsim_obj, is made at the top level).
target_sources(bobsim_obj PRIVATE
  model.c
  bob_limits.c
  outfile.c
  model_file.c
  mechanics.c
  spring.c
  natural/constraints.c
  natural/chain.c
  natural/partition.c
  natural/fixed_lu.c
  natural/position.c
  natural/rmatrix.c
  natural/ali3p.c
  natural/backend.c
  natural/sweep.c
  natural/reduced.c
  natural/excitation.c
  measure.c
  run.c
  backend_check.c
  engine_chain.c
  engine_module.c
  compare.c
  benchmark.c
  modes.c
)
# The engines: linked in, or each a module of its own (engine_module.h; the targets are
# made at the top level).
if(NOT BOB_ENGINE_MODULES)
  target_sources(bobsim_obj PRIVATE ode_backend.c mujoco_backend.c)
elseif(NOT mujoco_FOUND)
  # without MuJoCo its backend is only text (the MJCF) and a refusal: in the library
  target_sources(bobsim_obj PRIVATE mujoco_backend.c)
endif()
