cmake_minimum_required(VERSION 3.20)
project(bobsim VERSION 0.2.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BOB_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

# Reproducible floating point: no contraction into FMA, never -ffast-math.
add_compile_options(-Wall -Wextra -ffp-contract=off)
# _DEFAULT_SOURCE: POSIX plus M_PI; long messages are cut on purpose at bob_error size.
add_compile_definitions(_DEFAULT_SOURCE)
add_compile_options(-Wno-format-truncation)
if(BOB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
find_package(NLopt 2.7 CONFIG REQUIRED)
# SuiteSparse KLU (Debian's libsuitesparse-dev ships no CMake or pkg-config files)
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
# GSL (Debian libgsl-dev): the quasi-random sequences and random permutations of the
# ensembles (explore, uq, optimize --multistart).
find_package(GSL REQUIRED)
# MPI (Debian libopenmpi-dev, openmpi-bin) is optional: without it the ensembles run in
# one process and the MPI tests skip.
option(BOB_MPI "Use MPI for the ensembles when it is found" ON)
if(BOB_MPI)
  find_package(MPI COMPONENTS C QUIET)
endif()
set(BOB_MPI_PC_REQUIRES)
if(MPI_C_FOUND)
  message(STATUS "MPI ${MPI_C_VERSION}: ensembles run on mpirun / srun")
  set(BOB_MPI_LIB MPI::MPI_C)
  pkg_check_modules(OMPI_C QUIET ompi-c)
  if(OMPI_C_FOUND)
    set(BOB_MPI_PC_REQUIRES ompi-c)
  endif()
else()
  message(STATUS "MPI not found: ensembles run serially and the MPI tests skip")
  set(BOB_MPI_LIB)
endif()
# MuJoCo (Debian libmujoco-dev) is optional: without it the MuJoCo backend refuses to run
# (exit 2, with the reason recorded here) and its tests skip. Debian's mujocoConfig.cmake
# needs OpenGL's development files (libgl-dev, libopengl-dev: tools/setup.sh installs them).
option(BOB_WITH_MUJOCO "Build the MuJoCo backend when MuJoCo is found" ON)
if(BOB_WITH_MUJOCO)
  find_package(mujoco CONFIG QUIET)
endif()
if(mujoco_FOUND)
  # Debian's mujoco::mujoco (2.2.2) lists /usr/include/libqhull_r/ among its include
  # directories, which only libqhull-dev provides and bobsim does not need: keep the
  # directories that exist (CMake refuses to generate otherwise).
  get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_mj_keep)
  foreach(_d IN LISTS _mj_inc)
    if(EXISTS "${_d}")
      list(APPEND _mj_keep "${_d}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_keep}")
  set(BOB_MUJOCO_LIB mujoco::mujoco)
  set(BOB_MUJOCO_PC_LIBS -lmujoco)
  set(BOB_ENGINES_SUMMARY "natural (rmatrix, ali3p, ali3p4), ode, mujoco (MuJoCo ${mujoco_VERSION})")
  set(BOB_MUJOCO_ABSENT "")
else()
  if(NOT BOB_WITH_MUJOCO)
    set(BOB_MUJOCO_ABSENT "bobsim was configured with -DBOB_WITH_MUJOCO=OFF")
  elseif(mujoco_DIR AND EXISTS "${mujoco_DIR}/mujocoConfig.cmake")
    # the package is there but one of its dependencies is not (OpenGL on Debian)
    string(REGEX REPLACE "[\n;\"\\]" " " _mj_why "${mujoco_NOT_FOUND_MESSAGE}")
    string(STRIP "${_mj_why}" _mj_why)
    set(BOB_MUJOCO_ABSENT "MuJoCo's CMake package was found but not what it needs (${_mj_why}): install libgl-dev and libopengl-dev (bash tools/setup.sh does) and rebuild")
  else()
    set(BOB_MUJOCO_ABSENT "no MuJoCo CMake package was found when bobsim was configured: install libmujoco-dev, libgl-dev and libopengl-dev (bash tools/setup.sh does) and rebuild")
  endif()
  set(BOB_MUJOCO_LIB)
  set(BOB_MUJOCO_PC_LIBS)
  set(BOB_ENGINES_SUMMARY "natural (rmatrix, ali3p, ali3p4), ode; not built: mujoco")
endif()
message(STATUS "bobsim engines: ${BOB_ENGINES_SUMMARY}")
if(BOB_MUJOCO_ABSENT)
  message(STATUS "bobsim engines: mujoco is left out and its tests skip: ${BOB_MUJOCO_ABSENT}")
endif()

# LAPACK in the programs. Debian's shared liblapack.so.3 is linked with BIND_NOW and pulls
# libblas, libgfortran and libquadmath: the dynamic loader resolves several thousand of
# their symbols before main, about 3.4 M instructions of every bobsim process (an empty
# program linked with -llapacke, under callgrind; docs/performance.md, "Startup"). The
# programs built here (tools, tests) link the static archives of the same Debian packages
# instead (liblapacke-dev, liblapack-dev, libblas-dev; libgfortran.a comes with the
# gfortran that libopenmpi-dev installs): the linker keeps the few routines bobsim calls
# (dgelsd, dgeev, dgesv, ...), resolved at link time. The shared libbobsim keeps the shared
# LAPACK. Without the archives (or with -DBOB_STATIC_LAPACK=OFF) the programs link it
# dynamically as before.
option(BOB_STATIC_LAPACK "Link LAPACK statically into the programs when its archives are found" ON)
set(BOB_PROGRAM_LAPACK PkgConfig::LAPACKE)
if(BOB_STATIC_LAPACK AND NOT BOB_SANITIZE)
  find_library(BOB_LAPACKE_ARCHIVE NAMES liblapacke.a)
  find_library(BOB_LAPACK_ARCHIVE NAMES liblapack.a)
  find_library(BOB_BLAS_ARCHIVE NAMES libblas.a)
  set(_bob_fortran_archives)
  foreach(_a libgfortran.a libquadmath.a)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=${_a}
                    OUTPUT_VARIABLE _p OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(IS_ABSOLUTE "${_p}" AND EXISTS "${_p}")
      list(APPEND _bob_fortran_archives "${_p}")
    endif()
  endforeach()
  list(LENGTH _bob_fortran_archives _bob_nfortran)
  if(BOB_LAPACKE_ARCHIVE AND BOB_LAPACK_ARCHIVE AND BOB_BLAS_ARCHIVE AND _bob_nfortran EQUAL 2)
    set(BOB_PROGRAM_LAPACK ${BOB_LAPACKE_ARCHIVE} ${BOB_LAPACK_ARCHIVE} ${BOB_BLAS_ARCHIVE}
                           ${_bob_fortran_archives})
    message(STATUS "LAPACK: static in the programs (${BOB_LAPACK_ARCHIVE})")
  else()
    message(STATUS "LAPACK: shared in the programs (static archives not found)")
  endif()
endif()
# Every program and library records only the shared libraries it calls.
add_link_options(LINKER:--as-needed)

include(GNUInstallDirs)

# The ODE and MuJoCo backends as modules loaded on first use (sim/engine_module.h): the
# library and the programs do not link either engine, so that a process that uses one
# engine only does not map and relocate the others' libraries at its start. The modules
# are installed in LIBDIR/bobsim and, in the build tree, built into the same place below
# the build directory. OFF: both engines linked into the library, as before (the sanitizer
# build does so).
option(BOB_ENGINE_MODULES "Build the ODE and MuJoCo backends as modules loaded on first use" ON)
if(BOB_SANITIZE)
  set(BOB_ENGINE_MODULES OFF)
endif()
set(BOB_MODULE_DIR_REL ${CMAKE_INSTALL_LIBDIR}/bobsim)
set(BOB_ENGINE_LIBS PkgConfig::ODE ${BOB_MUJOCO_LIB} ${BOB_MPI_LIB})
if(BOB_ENGINE_MODULES)
  set(BOB_ENGINE_LIBS)
  message(STATUS "bobsim engines: ODE and MuJoCo (when built) as modules in ${BOB_MODULE_DIR_REL}")
endif()

# The library: the sources of sim/ (the model, the solvers and backends, the bike's
# geometry) and optim/ (NLopt), compiled once and linked as a shared library with a
# version and soname and as a static one. Its public headers are include/bobsim/
# (<bobsim/bobsim.h>); the tools and tests link the static library.
add_library(bobsim_obj OBJECT)
set_target_properties(bobsim_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(bobsim_obj
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/bobsim>
         $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${PROJECT_SOURCE_DIR}/sim ${KLU_INCLUDE_DIR})
target_link_libraries(bobsim_obj PUBLIC PkgConfig::FYAML PkgConfig::LAPACKE ${KLU_LIBRARY}
                                        ${BOB_ENGINE_LIBS} NLopt::nlopt
                                        GSL::gsl m)
if(MPI_C_FOUND)
  target_compile_definitions(bobsim_obj PRIVATE BOB_HAVE_MPI=1)
endif()
if(mujoco_FOUND)
  target_compile_definitions(bobsim_obj PRIVATE BOB_HAVE_MUJOCO=1)
endif()
# what bob_version and bob_mujoco_absent_reason report
target_compile_definitions(bobsim_obj PRIVATE BOB_VERSION_TEXT="${PROJECT_VERSION}"
                                              BOB_MUJOCO_ABSENT_TEXT="${BOB_MUJOCO_ABSENT}")
if(BOB_ENGINE_MODULES)
  file(RELATIVE_PATH _bob_from_bindir "/p/${CMAKE_INSTALL_BINDIR}" "/p/${BOB_MODULE_DIR_REL}")
  target_compile_definitions(bobsim_obj PRIVATE BOB_ENGINE_MODULES=1
    BOB_MODULE_FROM_BINDIR="${_bob_from_bindir}" BOB_MODULE_FROM_LIBDIR="bobsim"
    BOB_MODULE_FROM_BUILDROOT="${BOB_MODULE_DIR_REL}"
    BOB_MODULE_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/bobsim")
endif()
add_subdirectory(sim)
add_subdirectory(optim)
add_subdirectory(bike)
add_subdirectory(ensemble)

add_library(bobsim SHARED $<TARGET_OBJECTS:bobsim_obj>)
add_library(bobsim_static STATIC $<TARGET_OBJECTS:bobsim_obj>)
set_target_properties(bobsim PROPERTIES VERSION ${PROJECT_VERSION}
                                        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(bobsim_static PROPERTIES OUTPUT_NAME bobsim)
foreach(lib bobsim bobsim_static)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/bobsim>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(bobsim PRIVATE PkgConfig::FYAML PkgConfig::LAPACKE ${KLU_LIBRARY}
                                     ${BOB_ENGINE_LIBS} NLopt::nlopt
                                     GSL::gsl m)
target_link_libraries(bobsim_static PUBLIC PkgConfig::FYAML ${BOB_PROGRAM_LAPACK} ${KLU_LIBRARY}
                                           ${BOB_ENGINE_LIBS} NLopt::nlopt
                                           GSL::gsl m)
if(BOB_ENGINE_MODULES)
  # A module calls back into the library (the model, the force elements, the messages): a
  # program linked with the static library exports the library's names for it.
  # The whole archive, so that what only a module calls (bob_backend_inertia, ...) is there.
  file(WRITE ${PROJECT_BINARY_DIR}/bobsim_exports.list "{ bob_*; };\n")
  target_link_options(bobsim_static INTERFACE
    "LINKER:--dynamic-list=${PROJECT_BINARY_DIR}/bobsim_exports.list"
    "LINKER:--whole-archive" "$<TARGET_FILE:bobsim_static>" "LINKER:--no-whole-archive")
  # the modules: the backend's source, the entry (sim/engine_entry.c), the engine
  set(_bob_modules ode)
  set(_bob_module_src_ode sim/ode_backend.c sim/engine_entry.c)
  if(mujoco_FOUND)
    list(APPEND _bob_modules mujoco)
    set(_bob_module_src_mujoco sim/mujoco_backend.c sim/engine_entry.c)
  endif()
  if(MPI_C_FOUND)
    list(APPEND _bob_modules mpi)
    set(_bob_module_src_mpi ensemble/mpi_module.c)
  endif()
  foreach(_e IN LISTS _bob_modules)
    add_library(bobsim_${_e} MODULE ${_bob_module_src_${_e}})
    string(TOUPPER ${_e} _E)
    file(WRITE ${PROJECT_BINARY_DIR}/bobsim_${_e}.map
         "{ global: bob_engine_entry_${_e}; local: *; };\n")
    set_target_properties(bobsim_${_e} PROPERTIES PREFIX "" OUTPUT_NAME bobsim-${_e}
      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${BOB_MODULE_DIR_REL}
      LINK_DEPENDS ${PROJECT_BINARY_DIR}/bobsim_${_e}.map)
    target_include_directories(bobsim_${_e} PRIVATE ${PROJECT_SOURCE_DIR}/include/bobsim
                               ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/sim)
    target_compile_definitions(bobsim_${_e} PRIVATE BOB_MODULE_${_E}=1
                               BOB_VERSION_TEXT="${PROJECT_VERSION}")
    target_link_options(bobsim_${_e} PRIVATE
      "LINKER:--version-script=${PROJECT_BINARY_DIR}/bobsim_${_e}.map")
    install(TARGETS bobsim_${_e} LIBRARY DESTINATION ${BOB_MODULE_DIR_REL})
  endforeach()
  target_link_libraries(bobsim_ode PRIVATE PkgConfig::ODE m)
  if(mujoco_FOUND)
    target_compile_definitions(bobsim_mujoco PRIVATE BOB_HAVE_MUJOCO=1)
    target_link_libraries(bobsim_mujoco PRIVATE mujoco::mujoco m)
  endif()
  if(MPI_C_FOUND)
    target_link_libraries(bobsim_mpi PRIVATE MPI::MPI_C)
  endif()
  # the library and the programs need their modules built beside them
  foreach(_e IN LISTS _bob_modules)
    add_dependencies(bobsim bobsim_${_e})
    add_dependencies(bobsim_static bobsim_${_e})
  endforeach()
  set(BOB_PC_ENGINE_REQUIRES)
  set(BOB_PC_ENGINE_LIBS -rdynamic)
  set(BOB_MPI_PC_REQUIRES)
else()
  set(BOB_PC_ENGINE_REQUIRES ode)
  set(BOB_PC_ENGINE_LIBS ${BOB_MUJOCO_PC_LIBS})
endif()
# the names the tools and tests link (the static library, its internal headers too)
add_library(bobsim_core INTERFACE)
target_link_libraries(bobsim_core INTERFACE bobsim_static)
target_include_directories(bobsim_core INTERFACE ${PROJECT_SOURCE_DIR}/sim)
add_library(bobsim_optim INTERFACE)
target_link_libraries(bobsim_optim INTERFACE bobsim_core)

add_subdirectory(tools)

# Installation: the libraries, the public headers, the command-line tools, the reference
# models and the documentation; a pkg-config file and a CMake package (bobsim::bobsim).
install(TARGETS bobsim EXPORT bobsimTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS bobsim_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/bobsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(TARGETS bobsim_cli bench calibrate match_shock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/bobsim/models)
# the documentation keeps the repository's layout under DOCDIR (README.md beside docs/ and
# examples/), so that the README's paths hold in the installation too
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY examples DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# bobsim.pc finds its prefix from where it is installed (relocatable: ${pcfiledir})
file(RELATIVE_PATH BOB_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(tools/bobsim.pc.in ${PROJECT_BINARY_DIR}/bobsim.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/bobsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
include(CMakePackageConfigHelpers)
install(EXPORT bobsimTargets NAMESPACE bobsim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bobsim)
configure_package_config_file(tools/bobsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/bobsimConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bobsim)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bobsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bobsimConfig.cmake ${PROJECT_BINARY_DIR}/bobsimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bobsim)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  # the tests build the C++ example against the shared library (g++ is in build-essential)
  enable_language(CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  enable_testing()
  add_subdirectory(tests)
endif()
