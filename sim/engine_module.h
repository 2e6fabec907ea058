/* bobsim: the ODE and MuJoCo engines as modules loaded on first use (internal).
 *
 * Why. Every shared library a program is linked with is mapped and relocated by the
 * dynamic loader before main, whether the program calls it or not. ODE (with libstdc++
 * and libccd) and MuJoCo (with libstdc++, lodepng, qhull and tinyxml2) cost about 3 M
 * instructions each in a process that uses neither (docs/performance.md, "Startup"). So
 * each of the two backends is a separate shared object, a module (bobsim-ode.so,
 * bobsim-mujoco.so: sim/ode_backend.c and sim/mujoco_backend.c with the entry of
 * sim/engine_entry.c), linked with its engine, and the library itself links neither
 * engine: the public functions of ode_backend.h and mujoco_backend.h in the library
 * (sim/engine_module.c) load the module on their first call, with dlopen, and forward to
 * it.
 *
 * A module exports one symbol, bob_engine_entry_ode or bob_engine_entry_mujoco, which
 * returns its table below; everything else in it is local (a linker version script), so
 * its definitions of the public names never meet the library's. What the module calls in
 * the library (the model, the force elements, the error messages) it finds in the
 * program that loaded it: a program linked with the static library exports those symbols
 * (-rdynamic); the shared library makes itself global (RTLD_GLOBAL) before the first
 * dlopen. There is one copy of the library's state, whichever loads the module.
 *
 * Where. The directory BOBSIM_MODULE_DIR when that variable is set (and only there);
 * else, beside the object the library is in (the program, or libbobsim.so), tried in
 * order: its directory's BOB_MODULE_FROM_BINDIR (an installed program: ../lib/<arch>/bobsim),
 * BOB_MODULE_FROM_LIBDIR (an installed libbobsim.so: bobsim), BOB_MODULE_FROM_BUILDROOT (the
 * build tree's libbobsim.so: lib/<arch>/bobsim), and last the installation's own
 * directory (CMAKE_INSTALL_FULL_LIBDIR/bobsim, for a program elsewhere linked with the
 * static library). A module is accepted only if it was built with the same version and
 * table layout as the library.
 */
#ifndef BOB_ENGINE_MODULE_H
#define BOB_ENGINE_MODULE_H

#include "mujoco_backend.h"
#include "ode_backend.h"

#include <stddef.h>

/* Raised whenever a table below changes. */
#define BOB_ENGINE_ABI 1

typedef struct bob_ode_module {
    int abi;             /* BOB_ENGINE_ABI */
    size_t size;         /* sizeof(bob_ode_module) */
    const char *version; /* the bobsim version it was built with */
    const bob_backend_ops *ops;
    bob_ode_options (*default_options)(void);
    bob_status (*check_options)(const bob_ode_options *o, bob_error *err);
    bob_status (*set_options)(const bob_ode_options *o, bob_error *err);
    bob_ode_options (*get_options)(void);
    bob_status (*parse_option)(bob_ode_options *o, const char *name, const char *value,
                               bob_error *err);
    bob_status (*check_work)(const bob_model *m, long steps, bob_error *err);
    int (*trap_selftest)(char *msg, size_t size);
    int (*step_trap_selftest)(char *msg, size_t size);
} bob_ode_module;

typedef struct bob_mujoco_module {
    int abi;
    size_t size;
    const char *version;
    const bob_backend_ops *ops;
    bob_mujoco_options (*default_options)(void);
    bob_status (*check_options)(const bob_mujoco_options *o, double dt, bob_error *err);
    bob_status (*set_options)(const bob_mujoco_options *o, bob_error *err);
    bob_mujoco_options (*get_options)(void);
    bob_status (*parse_option)(bob_mujoco_options *o, const char *name, const char *value,
                               bob_error *err);
    bob_status (*mjcf)(const bob_model *m, const bob_initial *init, double dt,
                       const bob_mujoco_options *o, char **xml, bob_error *err);
    bob_status (*create_from_file)(const bob_model *m, const bob_initial *init, double dt,
                                   const char *path, void **ctx, bob_error *err);
    void (*drift)(const void *ctx, double *angle, double *slip);
} bob_mujoco_module;

/* MPI for the ensembles (ensemble/ensemble.c), as a module too (bobsim-mpi.so,
 * ensemble/mpi_module.c): OpenMPI's libraries cost about 2.6 M instructions of dynamic
 * linking in every process, and only a process started by an MPI launcher calls them. The
 * operations are those of the ensemble driver, on MPI_COMM_WORLD, rank 0 the root. */
typedef struct bob_mpi_module {
    int abi;
    size_t size;
    const char *version;
    /* MPI_Init_thread (MPI_THREAD_SINGLE), the rank and the size; 0 on success */
    int (*init)(int *argc, char ***argv, int *rank, int *size);
    /* rank 0's status to every rank, then MPI_Finalize; returns that status */
    int (*finish)(int status);
    int (*max_int)(int value);     /* MPI_Allreduce, MPI_MAX */
    void (*wait_all)(void);        /* MPI_Ibarrier, waited for with 1 ms naps */
    void (*bcast_int)(int *value); /* from rank 0 */
    void (*bcast_bytes)(unsigned char *p, int n);
    /* the shared task counter (a window of one long on rank 0, locked for all) */
    void *(*counter_open)(int root);
    long (*counter_take)(void *counter, long chunk); /* MPI_Fetch_and_op, MPI_SUM */
    void (*counter_close)(void *counter);
    double (*sum_double)(double value);         /* MPI_Reduce to rank 0 (0 elsewhere) */
    void (*gather_long)(long value, long *all); /* all: size entries on rank 0 */
    void (*gatherv_bytes)(const unsigned char *mine, int n, unsigned char *all, const int *counts,
                          const int *displs);
} bob_mpi_module;

typedef enum bob_engine_id {
    BOB_ENGINE_ODE = 0,
    BOB_ENGINE_MUJOCO = 1,
    BOB_ENGINE_MPI = 2
} bob_engine_id;

/* 1 when this library loads the engine as a module (built with BOB_ENGINE_MODULES), 0 when
 * the engine is linked in (or, MuJoCo and MPI, not built at all). */
int bob_engine_is_module(bob_engine_id engine);

/* Loads the engine's module (once; later calls return the first answer). BOB_OK, or
 * BOB_ERR_INPUT with a message naming the module, where it was looked for and why it
 * was refused. Always BOB_OK when the engine is not a module. */
bob_status bob_engine_load(bob_engine_id engine, bob_error *err);

/* The entries a module exports. */
const bob_ode_module *bob_engine_entry_ode(void);
const bob_mujoco_module *bob_engine_entry_mujoco(void);
const bob_mpi_module *bob_engine_entry_mpi(void);

/* The MPI module's table once bob_engine_load(BOB_ENGINE_MPI) succeeded, else NULL. */
const bob_mpi_module *bob_engine_mpi(void);

#endif
