/* bobsim: the ensemble driver's MPI operations (sim/engine_module.h, bob_mpi_module), the
 * only code of bobsim that calls MPI. Built as the module bobsim-mpi.so, loaded by
 * bob_ens_init when the process was started by an MPI launcher, or linked into the library
 * when the engines are not modules. Every operation is on MPI_COMM_WORLD with rank 0 as
 * the root; the method of the driver is at the top of ensemble/ensemble.c. */
#include "engine_module.h"

#include <mpi.h>
#include <stdlib.h>
#include <time.h>

#ifndef BOB_VERSION_TEXT
#define BOB_VERSION_TEXT "unknown"
#endif

static int mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    int provided;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_SINGLE, &provided) != MPI_SUCCESS) return -1;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return 0;
}

static int mpi_finish(int status)
{
    MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    return status;
}

static int mpi_max_int(int value)
{
    int all;
    MPI_Allreduce(&value, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return all;
}

/* Without spinning: an MPI progress loop would take a core from a rank still working when
 * the machine has fewer cores than ranks. */
static void mpi_wait_all(void)
{
    MPI_Request req;
    int done = 0;
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    const struct timespec nap = {0, 1000000}; /* 1 ms */
    while (MPI_Test(&req, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done)
        nanosleep(&nap, NULL);
}

static void mpi_bcast_int(int *value)
{
    MPI_Bcast(value, 1, MPI_INT, 0, MPI_COMM_WORLD);
}

static void mpi_bcast_bytes(unsigned char *p, int n)
{
    MPI_Bcast(p, n, MPI_UNSIGNED_CHAR, 0, MPI_COMM_WORLD);
}

typedef struct mpi_counter {
    MPI_Win win;
    long *value;
} mpi_counter;

static void *mpi_counter_open(int root)
{
    mpi_counter *c = malloc(sizeof *c);
    if (!c) MPI_Abort(MPI_COMM_WORLD, 5);
    c->win = MPI_WIN_NULL;
    c->value = NULL;
    MPI_Win_allocate(root ? (MPI_Aint)sizeof(long) : 0, sizeof(long), MPI_INFO_NULL, MPI_COMM_WORLD,
                     &c->value, &c->win);
    if (root) *c->value = 0;
    MPI_Barrier(MPI_COMM_WORLD);
    MPI_Win_lock_all(0, c->win);
    return c;
}

static long mpi_counter_take(void *counter, long chunk)
{
    mpi_counter *c = counter;
    long first;
    MPI_Fetch_and_op(&chunk, &first, MPI_LONG, 0, 0, MPI_SUM, c->win);
    MPI_Win_flush(0, c->win);
    return first;
}

static void mpi_counter_close(void *counter)
{
    mpi_counter *c = counter;
    MPI_Win_unlock_all(c->win);
    MPI_Win_free(&c->win);
    free(c);
}

static double mpi_sum_double(double value)
{
    double all = 0;
    MPI_Reduce(&value, &all, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
    return all;
}

static void mpi_gather_long(long value, long *all)
{
    MPI_Gather(&value, 1, MPI_LONG, all, 1, MPI_LONG, 0, MPI_COMM_WORLD);
}

static void mpi_gatherv_bytes(const unsigned char *mine, int n, unsigned char *all,
                              const int *counts, const int *displs)
{
    MPI_Gatherv(mine, n, MPI_BYTE, all, counts, displs, MPI_BYTE, 0, MPI_COMM_WORLD);
}

const bob_mpi_module *bob_engine_entry_mpi(void)
{
    static const bob_mpi_module table = {
        .abi = BOB_ENGINE_ABI,
        .size = sizeof(bob_mpi_module),
        .version = BOB_VERSION_TEXT,
        .init = mpi_init,
        .finish = mpi_finish,
        .max_int = mpi_max_int,
        .wait_all = mpi_wait_all,
        .bcast_int = mpi_bcast_int,
        .bcast_bytes = mpi_bcast_bytes,
        .counter_open = mpi_counter_open,
        .counter_take = mpi_counter_take,
        .counter_close = mpi_counter_close,
        .sum_double = mpi_sum_double,
        .gather_long = mpi_gather_long,
        .gatherv_bytes = mpi_gatherv_bytes,
    };
    return &table;
}
