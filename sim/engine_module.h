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

typedef enum bob_engine_id { BOB_ENGINE_ODE = 0, BOB_ENGINE_MUJOCO = 1 } bob_engine_id;

/* 1 when this library loads the engine as a module (built with BOB_ENGINE_MODULES), 0 when
 * the engine is linked in (or, MuJoCo, not built at all). */
int bob_engine_is_module(bob_engine_id engine);

/* Loads the engine's module (once; later calls return the first answer). BOB_OK, or
 * BOB_ERR_INPUT with a message naming the module, where it was looked for and why it
 * was refused. Always BOB_OK when the engine is not a module. */
bob_status bob_engine_load(bob_engine_id engine, bob_error *err);

/* The entries a module exports. */
const bob_ode_module *bob_engine_entry_ode(void);
const bob_mujoco_module *bob_engine_entry_mujoco(void);

#endif
