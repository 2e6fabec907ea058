/* bobsim: the entry of an engine module (engine_module.h): the table of the backend's
 * public functions, compiled into bobsim-ode.so with BOB_MODULE_ODE and into
 * bobsim-mujoco.so with BOB_MODULE_MUJOCO. Nothing else of a module is exported. */
#include "engine_module.h"

#ifndef BOB_VERSION_TEXT
#define BOB_VERSION_TEXT "unknown"
#endif

#ifdef BOB_MODULE_ODE
const bob_ode_module *bob_engine_entry_ode(void)
{
    static const bob_ode_module table = {
        .abi = BOB_ENGINE_ABI,
        .size = sizeof(bob_ode_module),
        .version = BOB_VERSION_TEXT,
        .ops = &bob_backend_ode,
        .default_options = bob_ode_default_options,
        .check_options = bob_ode_check_options,
        .set_options = bob_ode_set_options,
        .get_options = bob_ode_get_options,
        .parse_option = bob_ode_parse_option,
        .check_work = bob_ode_check_work,
        .trap_selftest = bob_ode_trap_selftest,
        .step_trap_selftest = bob_ode_step_trap_selftest,
    };
    return &table;
}
#endif

#ifdef BOB_MODULE_MUJOCO
const bob_mujoco_module *bob_engine_entry_mujoco(void)
{
    static const bob_mujoco_module table = {
        .abi = BOB_ENGINE_ABI,
        .size = sizeof(bob_mujoco_module),
        .version = BOB_VERSION_TEXT,
        .ops = &bob_backend_mujoco,
        .default_options = bob_mujoco_default_options,
        .check_options = bob_mujoco_check_options,
        .set_options = bob_mujoco_set_options,
        .get_options = bob_mujoco_get_options,
        .parse_option = bob_mujoco_parse_option,
        .mjcf = bob_mujoco_mjcf,
        .create_from_file = bob_mujoco_create_from_file,
        .drift = bob_mujoco_drift,
    };
    return &table;
}
#endif
