/* bobsim: loading the ODE and MuJoCo modules on first use, and the library's public
 * functions of ode_backend.h and mujoco_backend.h that forward to them (the method and the
 * search order: engine_module.h). The public functions check their arguments in the
 * module, with the messages they have when the engine is linked in.
 *
 * Without BOB_ENGINE_MODULES the engines are linked into the library (ode_backend.c and
 * mujoco_backend.c are compiled into it) and this file only answers that they are.
 */
#define _GNU_SOURCE /* dladdr1, struct link_map */
#include "engine_module.h"

#include <dlfcn.h>
#include <limits.h>
#include <link.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef BOB_VERSION_TEXT
#define BOB_VERSION_TEXT "unknown"
#endif

#if defined(BOB_ENGINE_MODULES) && defined(BOB_HAVE_MUJOCO)
#define BOB_MUJOCO_MODULE 1
#endif

int bob_engine_is_module(bob_engine_id engine)
{
#ifdef BOB_ENGINE_MODULES
    if (engine == BOB_ENGINE_ODE) return 1;
#ifdef BOB_MUJOCO_MODULE
    if (engine == BOB_ENGINE_MUJOCO) return 1;
#endif
#ifdef BOB_HAVE_MPI
    if (engine == BOB_ENGINE_MPI) return 1;
#endif
#else
    (void)engine;
#endif
    return 0;
}

#ifndef BOB_ENGINE_MODULES

bob_status bob_engine_load(bob_engine_id engine, bob_error *err)
{
    (void)engine;
    (void)err;
    return BOB_OK;
}

/* MPI linked in (when built with it): ensemble/mpi_module.c is part of the library. */
const bob_mpi_module *bob_engine_mpi(void)
{
#ifdef BOB_HAVE_MPI
    return bob_engine_entry_mpi();
#else
    return NULL;
#endif
}

#else

#ifndef BOB_MODULE_FROM_BINDIR
#define BOB_MODULE_FROM_BINDIR "../lib/bobsim"
#endif
#ifndef BOB_MODULE_FROM_LIBDIR
#define BOB_MODULE_FROM_LIBDIR "bobsim"
#endif
#ifndef BOB_MODULE_FROM_BUILDROOT
#define BOB_MODULE_FROM_BUILDROOT "lib/bobsim"
#endif
#ifndef BOB_MODULE_INSTALL_DIR
#define BOB_MODULE_INSTALL_DIR "/usr/local/lib/bobsim"
#endif

static const char *const module_file[3] = {"bobsim-ode.so", "bobsim-mujoco.so", "bobsim-mpi.so"};
static const char *const module_entry[3] = {"bob_engine_entry_ode", "bob_engine_entry_mujoco",
                                            "bob_engine_entry_mpi"};
static const char *const engine_title[3] = {"ODE", "MuJoCo", "MPI"};
static const size_t table_size[3] = {sizeof(bob_ode_module), sizeof(bob_mujoco_module),
                                     sizeof(bob_mpi_module)};

/* The fields every table begins with. */
typedef struct module_head {
    int abi;
    size_t size;
    const char *version;
} module_head;

typedef struct engine_slot {
    int tried;
    bob_status status;
    const void *table;
    char msg[BOB_MSG_MAX];
} engine_slot;

static engine_slot slots[3];

/* The directory of the object this code is in: the program (from /proc/self/exe) or the
 * shared library (its path as the loader opened it, also in object); *shared tells which.
 * 0 on success. */
static int own_directory(char *dir, size_t size, int *shared, char *object, size_t osize)
{
    Dl_info info;
    struct link_map *map = NULL;
    char path[PATH_MAX];
    if (!dladdr1((void *)&bob_engine_is_module, &info, (void **)&map, RTLD_DL_LINKMAP) || !map)
        return -1;
    *shared = map->l_name && map->l_name[0];
    object[0] = 0;
    if (*shared) {
        if (!realpath(map->l_name, path)) return -1;
        snprintf(object, osize, "%s", map->l_name);
    } else {
        ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
        if (n <= 0) return -1;
        path[n] = 0;
    }
    char *slash = strrchr(path, '/');
    if (!slash) return -1;
    *slash = 0;
    if (strlen(path) >= size) return -1;
    snprintf(dir, size, "%s", path);
    return 0;
}

/* Tries dir/file: 1 loaded and accepted (the slot's table set), 0 not there, -1 there but
 * refused (why says why). */
static int try_module(bob_engine_id engine, const char *dir, char *why, size_t wsize)
{
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, module_file[engine]);
    if (access(path, F_OK) != 0) return 0;
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char *e = dlerror();
        snprintf(why, wsize, "%s", e ? e : path);
        return -1;
    }
    const void *(*entry)(void) = (const void *(*)(void))dlsym(handle, module_entry[engine]);
    const void *table = entry ? entry() : NULL;
    const module_head *head = table;
    int abi = head ? head->abi : -1;
    size_t tsize = head ? head->size : 0;
    const char *version = head ? head->version : NULL;
    size_t want = table_size[engine];
    if (!table || abi != BOB_ENGINE_ABI || tsize != want || !version ||
        strcmp(version, BOB_VERSION_TEXT) != 0) {
        snprintf(why, wsize, "%s is not a module of bobsim %s (%s %s)", path, BOB_VERSION_TEXT,
                 version ? "it is of" : "no entry", version ? version : module_entry[engine]);
        dlclose(handle);
        return -1;
    }
    slots[engine].table = table; /* never closed: the engine's state lives to the end */
    return 1;
}

/* try_module on dir; keeps the first refusal in why and the directories without the
 * module in looked. */
static int try_dir(bob_engine_id engine, const char *dir, char *why, size_t wsize, char *looked,
                   size_t lsize)
{
    char w[BOB_MSG_MAX] = "";
    int r = try_module(engine, dir, w, sizeof w);
    if (r < 0 && !why[0]) snprintf(why, wsize, "%s", w);
    if (r == 0 && strlen(looked) + strlen(dir) + 3 < lsize)
        snprintf(looked + strlen(looked), lsize - strlen(looked), "%s%s", looked[0] ? ", " : "",
                 dir);
    return r;
}

static void load_engine(bob_engine_id engine)
{
    engine_slot *s = &slots[engine];
    char why[BOB_MSG_MAX] = "";
    char looked[BOB_MSG_MAX] = "";
    const char *env = getenv("BOBSIM_MODULE_DIR");
    if (env && env[0]) {
        if (try_dir(engine, env, why, sizeof why, looked, sizeof looked) == 1) return;
    } else {
        char dir[PATH_MAX], object[PATH_MAX];
        int shared = 0;
        if (own_directory(dir, sizeof dir, &shared, object, sizeof object) == 0) {
            /* the module finds what it calls in the library: make a shared library global */
            if (shared) dlopen(object, RTLD_LAZY | RTLD_NOLOAD | RTLD_GLOBAL);
            const char *rel[3] = {BOB_MODULE_FROM_BINDIR, BOB_MODULE_FROM_LIBDIR,
                                  BOB_MODULE_FROM_BUILDROOT};
            for (int i = 0; i < 3; i++) {
                char cand[PATH_MAX + 64], real[PATH_MAX];
                snprintf(cand, sizeof cand, "%s/%s", dir, rel[i]);
                if (!realpath(cand, real)) continue;
                if (try_dir(engine, real, why, sizeof why, looked, sizeof looked) == 1) return;
            }
        }
        if (try_dir(engine, BOB_MODULE_INSTALL_DIR, why, sizeof why, looked, sizeof looked) == 1)
            return;
    }
    if (!why[0]) snprintf(why, sizeof why, "not found in %s", looked);
    s->status = BOB_ERR_INPUT;
    snprintf(s->msg, sizeof s->msg,
             "the %s engine's module %s cannot be loaded: %s (reinstall bobsim, or set "
             "BOBSIM_MODULE_DIR to the directory that holds it)",
             engine_title[engine], module_file[engine], why);
}

bob_status bob_engine_load(bob_engine_id engine, bob_error *err)
{
    if (engine != BOB_ENGINE_ODE && engine != BOB_ENGINE_MUJOCO && engine != BOB_ENGINE_MPI) {
        bob_error_set(err, NULL, NULL, "bob_engine_load: no engine %d", (int)engine);
        return BOB_ERR_INPUT;
    }
    if (!bob_engine_is_module(engine)) return BOB_OK;
    engine_slot *s = &slots[engine];
    if (!s->tried) {
        s->tried = 1;
        s->status = BOB_OK;
        load_engine(engine);
    }
    if (s->status != BOB_OK) bob_error_set(err, NULL, NULL, "%s", s->msg);
    return s->status;
}

const bob_mpi_module *bob_engine_mpi(void)
{
    return slots[BOB_ENGINE_MPI].tried && slots[BOB_ENGINE_MPI].status == BOB_OK
               ? slots[BOB_ENGINE_MPI].table
               : NULL;
}

/* ---- ODE ------------------------------------------------------------------------------ */

static const bob_ode_module *ode_table(bob_error *err)
{
    return bob_engine_load(BOB_ENGINE_ODE, err) == BOB_OK ? slots[BOB_ENGINE_ODE].table : NULL;
}

/* Without its module ODE has no settings: a zeroed one, which no check accepts. */
bob_ode_options bob_ode_default_options(void)
{
    const bob_ode_module *t = ode_table(NULL);
    if (t) return t->default_options();
    bob_ode_options none;
    memset(&none, 0, sizeof none);
    return none;
}

bob_ode_options bob_ode_get_options(void)
{
    const bob_ode_module *t = ode_table(NULL);
    return t ? t->get_options() : bob_ode_default_options();
}

bob_status bob_ode_check_options(const bob_ode_options *o, bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    return t ? t->check_options(o, err) : BOB_ERR_INPUT;
}

bob_status bob_ode_set_options(const bob_ode_options *o, bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    return t ? t->set_options(o, err) : BOB_ERR_INPUT;
}

bob_status bob_ode_parse_option(bob_ode_options *o, const char *name, const char *value,
                                bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    return t ? t->parse_option(o, name, value, err) : BOB_ERR_INPUT;
}

bob_status bob_ode_check_work(const bob_model *m, long steps, bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    return t ? t->check_work(m, steps, err) : BOB_ERR_INPUT;
}

int bob_ode_trap_selftest(char *msg, size_t size)
{
    const bob_ode_module *t = ode_table(NULL);
    return t ? t->trap_selftest(msg, size) : -1;
}

int bob_ode_step_trap_selftest(char *msg, size_t size)
{
    const bob_ode_module *t = ode_table(NULL);
    return t ? t->step_trap_selftest(msg, size) : -1;
}

/* The backend: create loads the module; the other calls come with a context that create
 * made, so the module is there (whatever they are given is passed on). */
static bob_status ode_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                             bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    if (!t && ctx) *ctx = NULL;
    return t ? t->ops->create(m, init, dt, ctx, err) : BOB_ERR_INPUT;
}

static bob_status ode_step(void *ctx, bob_error *err)
{
    const bob_ode_module *t = ode_table(err);
    return t ? t->ops->step(ctx, err) : BOB_ERR_INPUT;
}

static void ode_state(const void *ctx, bob_backend_state *out)
{
    const bob_ode_module *t = ode_table(NULL);
    if (t)
        t->ops->state(ctx, out);
    else if (out)
        memset(out, 0, sizeof *out);
}

static void ode_stats(const void *ctx, bob_solver_stats *out)
{
    const bob_ode_module *t = ode_table(NULL);
    if (t)
        t->ops->stats(ctx, out);
    else if (out)
        memset(out, 0, sizeof *out);
}

static void ode_destroy(void *ctx)
{
    const bob_ode_module *t = ode_table(NULL);
    if (t) t->ops->destroy(ctx);
}

const bob_backend_ops bob_backend_ode = {
    .name = "ode",
    .create = ode_create,
    .step = ode_step,
    .state = ode_state,
    .stats = ode_stats,
    .destroy = ode_destroy,
};

/* ---- MuJoCo --------------------------------------------------------------------------- */

#ifdef BOB_MUJOCO_MODULE

static const bob_mujoco_module *mujoco_table(bob_error *err)
{
    return bob_engine_load(BOB_ENGINE_MUJOCO, err) == BOB_OK ? slots[BOB_ENGINE_MUJOCO].table
                                                             : NULL;
}

int bob_mujoco_available(void)
{
    return mujoco_table(NULL) != NULL;
}

const char *bob_mujoco_absent_reason(void)
{
    return mujoco_table(NULL) ? NULL : slots[BOB_ENGINE_MUJOCO].msg;
}

bob_mujoco_options bob_mujoco_default_options(void)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    if (t) return t->default_options();
    bob_mujoco_options none;
    memset(&none, 0, sizeof none);
    return none;
}

bob_mujoco_options bob_mujoco_get_options(void)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    return t ? t->get_options() : bob_mujoco_default_options();
}

bob_status bob_mujoco_check_options(const bob_mujoco_options *o, double dt, bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    return t ? t->check_options(o, dt, err) : BOB_ERR_INPUT;
}

bob_status bob_mujoco_set_options(const bob_mujoco_options *o, bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    return t ? t->set_options(o, err) : BOB_ERR_INPUT;
}

bob_status bob_mujoco_parse_option(bob_mujoco_options *o, const char *name, const char *value,
                                   bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    return t ? t->parse_option(o, name, value, err) : BOB_ERR_INPUT;
}

bob_status bob_mujoco_mjcf(const bob_model *m, const bob_initial *init, double dt,
                           const bob_mujoco_options *o, char **xml, bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    if (!t && xml) *xml = NULL;
    return t ? t->mjcf(m, init, dt, o, xml, err) : BOB_ERR_INPUT;
}

bob_status bob_mujoco_create_from_file(const bob_model *m, const bob_initial *init, double dt,
                                       const char *path, void **ctx, bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    if (!t && ctx) *ctx = NULL;
    return t ? t->create_from_file(m, init, dt, path, ctx, err) : BOB_ERR_INPUT;
}

void bob_mujoco_drift(const void *ctx, double *angle, double *slip)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    if (t) {
        t->drift(ctx, angle, slip);
        return;
    }
    if (angle) *angle = NAN;
    if (slip) *slip = NAN;
}

static bob_status mujoco_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                                bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    if (!t && ctx) *ctx = NULL;
    return t ? t->ops->create(m, init, dt, ctx, err) : BOB_ERR_INPUT;
}

static bob_status mujoco_step(void *ctx, bob_error *err)
{
    const bob_mujoco_module *t = mujoco_table(err);
    return t ? t->ops->step(ctx, err) : BOB_ERR_INPUT;
}

static void mujoco_state(const void *ctx, bob_backend_state *out)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    if (t)
        t->ops->state(ctx, out);
    else if (out)
        memset(out, 0, sizeof *out);
}

static void mujoco_stats(const void *ctx, bob_solver_stats *out)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    if (t)
        t->ops->stats(ctx, out);
    else if (out)
        memset(out, 0, sizeof *out);
}

static void mujoco_destroy(void *ctx)
{
    const bob_mujoco_module *t = mujoco_table(NULL);
    if (t) t->ops->destroy(ctx);
}

const bob_backend_ops bob_backend_mujoco = {
    .name = "mujoco",
    .create = mujoco_create,
    .step = mujoco_step,
    .state = mujoco_state,
    .stats = mujoco_stats,
    .destroy = mujoco_destroy,
};

#endif /* BOB_MUJOCO_MODULE */

#endif /* BOB_ENGINE_MODULES */
