# The ensemble driver (serial, or on MPI when built with it), its samples (GSL) and
# summaries: sources of the bobsim library.
target_sources(bobsim_obj PRIVATE ensemble.c sample.c explore.c)
# MPI's calls: in the library when the engines are linked in, else the module bobsim-mpi.so
# (made at the top level; sim/engine_module.h)
if(MPI_C_FOUND AND NOT BOB_ENGINE_MODULES)
  target_sources(bobsim_obj PRIVATE mpi_module.c)
endif()
