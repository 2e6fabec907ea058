/* bobsim: ensembles of independent evaluations (sweeps, design-space maps, uncertainty,
 * multistart), serial or on MPI.
 *
 * An ensemble is ntasks evaluations of one function, each given its task index and giving
 * nvalues numbers, a status and (when it failed) a reason. bob_ens_run hands the tasks out
 * in chunks from a shared counter (an MPI one-sided window on rank 0: each rank takes its
 * next chunk when it is free, so costly and cheap tasks even out), gathers every result
 * on rank 0 and returns them ordered by task index: the results, and so any file made
 * from them, are the same whatever the number of ranks. A failed task is a result like
 * any other (its status and reason); it never stops the run.
 *
 * Checkpoint: with a checkpoint path, every finished task is appended to it as one line
 * (one write(2) each, the file fsync'd once a second and at the end) by the rank that
 * ran it; with resume, the tasks already in it are not run again. Its first line identifies the run
 * (a hash of a signature the caller gives: the command and its inputs), and a checkpoint
 * of another run is refused. Appends from several ranks need a file system on which
 * O_APPEND writes do not interleave (a local disk, or one shared file system of the
 * cluster that honours it; NFS does not).
 *
 * MPI is used when bobsim was built with it and the program was started by an MPI
 * launcher (mpirun, mpiexec, srun); otherwise everything runs in the one process.
 */
#ifndef BOB_ENSEMBLE_H
#define BOB_ENSEMBLE_H

#include "model.h"
#include "optimize.h"

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* values of one task's record (all tasks' records have one size: a task with a variable
 * number of results takes a record for the most it can give, the rest NAN) */
#define BOB_ENS_MAX_VALUES 131072
#define BOB_ENS_MSG 160 /* bytes of a failed task's reason (longer ones are cut) */

/* Starts MPI when launched by an MPI launcher (and bobsim has MPI); ranks other than 0
 * send their standard output to /dev/null. Call once, before anything else. Returns the
 * number of ranks (1 without MPI). */
int bob_ens_init(int *argc, char ***argv);
/* Ends MPI: every rank returns rank 0's status (so mpirun's exit status is the command's).
 * Without MPI returns status. */
int bob_ens_finish(int status);
int bob_ens_rank(void); /* 0 without MPI */
int bob_ens_size(void); /* 1 without MPI */
/* 1 when bobsim was built with MPI. */
int bob_ens_have_mpi(void);

/* One task: evaluates task index into values[nvalues] (pre-set to NAN) and returns its
 * status (or BOB_ENS_CUT); on failure writes the reason into msg (size bytes, pre-zeroed),
 * on success it may leave a note there. */
/* A task stopped inside by the stop flag (a long task that polls it) returns this: it
 * has no result, is not written to the checkpoint, and a resumed run runs it again. */
#define BOB_ENS_CUT (-2)

typedef bob_status (*bob_ens_task_fn)(void *ctx, long index, double *values, char *msg,
                                      size_t size);

typedef struct bob_ens_options {
    long ntasks;
    int nvalues;              /* 0 to BOB_ENS_MAX_VALUES */
    int chunk;                /* tasks a rank takes at once; 0: automatic */
    const char *checkpoint;   /* NULL: none */
    int resume;               /* 1: keep and skip the tasks the checkpoint has */
    const char *signature;    /* identifies the run in the checkpoint */
    const volatile int *stop; /* polled between tasks: non-zero stops taking new ones (the
                                 task running finishes, or returns BOB_ENS_CUT) */
    FILE *progress;           /* rank 0's progress lines, NULL: none */
    const char *label;        /* for the progress lines, e.g. "explore" */
} bob_ens_options;

typedef struct bob_ens_result {
    long ntasks;
    int nvalues;
    /* rank 0: every task's status (-1: not run, the run was stopped), values (ntasks x
     * nvalues) and reason; other ranks: NULL */
    int *status;
    double *values;
    char (*msg)[BOB_ENS_MSG];
    long done;    /* tasks with a result */
    long failed;  /* of which failed */
    long resumed; /* of which read from the checkpoint */
    int ranks;
    int stopped;         /* the stop flag ended the run early */
    double wall_seconds; /* of the distribution and gather */
    double busy_seconds; /* summed over ranks: wall time inside tasks */
    double cpu_seconds;  /* summed over ranks: CPU time inside tasks */
    double gather_seconds;
} bob_ens_result;

/* Runs the ensemble (collective: every rank calls it with the same options). BOB_OK, or
 * BOB_ERR_INPUT for a bad option or a checkpoint that is not this run's (err says which,
 * with the file and line), BOB_ERR_OUTPUT when the checkpoint cannot be written. */
bob_status bob_ens_run(const bob_ens_options *o, bob_ens_task_fn fn, void *ctx, bob_ens_result *out,
                       bob_error *err);
void bob_ens_result_free(bob_ens_result *r);

/* Removes a finished run's checkpoint (rank 0; no-op elsewhere or for NULL). */
void bob_ens_checkpoint_remove(const char *checkpoint);

/* ---- samples --------------------------------------------------------------------- */

typedef enum bob_ens_design {
    BOB_ENS_SOBOL = 0, /* GSL's gsl_qrng_sobol (up to 40 dimensions), its first point
                          (the origin) left out */
    BOB_ENS_HALTON,    /* gsl_qrng_halton (up to 1229 dimensions), the origin left out */
    BOB_ENS_LHS,       /* Latin hypercube: each dimension's n cells in a random order
                          (gsl_ran_shuffle on MT19937 with the seed), a uniform point in
                          each cell */
} bob_ens_design;

/* 0 and the design for "sobol", "halton", "lhs"; -1 otherwise. */
int bob_ens_design_parse(const char *name, bob_ens_design *out);
const char *bob_ens_design_name(bob_ens_design d);

/* n points of the unit cube (0,1)^dim into u (n x dim, row-major); the same on every rank
 * and every run with the same seed. BOB_ERR_INPUT when dim is beyond the design's. */
bob_status bob_ens_sample(bob_ens_design d, int dim, long n, unsigned long seed, double *u,
                          bob_error *err);

/* ---- distributions of uncertain inputs (uq) --------------------------------------- */

typedef enum bob_ens_dist_kind { BOB_DIST_UNIFORM = 0, BOB_DIST_NORMAL } bob_ens_dist_kind;

typedef struct bob_ens_dist {
    bob_ens_dist_kind kind;
    double a, b; /* uniform: lowest and highest value; normal: mean and standard deviation */
} bob_ens_dist;

/* Parses a distribution: "uniform:LO:HI", "normal:MEAN:SD" (absolute) or "uniform:R%"
 * (nominal (1 +- R/100)), "normal:S%" (mean nominal, standard deviation S % of it).
 * Numbers are parsed strictly. 0, or -1 with why. */
int bob_ens_dist_parse(const char *text, double nominal, bob_ens_dist *d, char *why, size_t size);
/* The value at probability u in (0, 1): the inverse distribution function (GSL's
 * gsl_cdf_ugaussian_Pinv for the normal). */
double bob_ens_dist_value(const bob_ens_dist *d, double u);
double bob_ens_dist_mean(const bob_ens_dist *d);
double bob_ens_dist_sd(const bob_ens_dist *d);

/* ---- summaries ------------------------------------------------------------------- */

/* Pareto front of n points minimizing both f1 and f2 (points with use[i] == 0 or a
 * non-finite value are left out): front[i] = 1 for the points no other point dominates
 * (no worse in both, better in one; of equal points the first). Returns their number. */
long bob_ens_pareto(long n, const double *f1, const double *f2, const int *use, int *front);

/* Standardized regression coefficients of y on the k columns of x (n x k, row-major),
 * the rows with use[i] != 0: beta[j] = b_j sd(x_j) / sd(y) of the least-squares fit, and
 * its r2. BOB_ERR_INPUT when fewer than k + 2 rows or a constant column. */
bob_status bob_ens_src(long n, int k, const double *x, const double *y, const int *use,
                       double *beta, double *r2, bob_error *err);

/* The q-quantile (0..1) of sorted[0..n-1] with linear interpolation between order
 * statistics (Hyndman and Fan's type 7, R's default). */
double bob_ens_quantile(const double *sorted, long n, double q);

/* Pearson correlation of a and b (stride sa, sb) over the n entries with use[i] (may be
 * NULL: all); NAN when a column is constant or fewer than 3 entries. */
double bob_ens_correlation(long n, const double *a, int sa, const double *b, int sb,
                           const int *use);

/* ---- a design space sampled (explore) -------------------------------------------- */

typedef struct bob_explore_options {
    long samples;
    bob_ens_design design;
    unsigned long seed;     /* of the Latin hypercube */
    const char *checkpoint; /* as bob_ens_options */
    int resume;
    const char *signature;
    const volatile int *stop;
    FILE *progress;
} bob_explore_options;

/* Sample k's design x: lower + u_k (upper - lower) in every variable. Each sample's
 * values (ens.values, rank 0): the objective, the constraints, the extras. */
typedef struct bob_explore_result {
    bob_ens_result ens;
    long n;
    int nvars;
    double *x;     /* n x nvars designs (every rank) */
    int *feasible; /* n (rank 0): succeeded and every constraint <= cons_tol */
    long nfeasible;
} bob_explore_result;

/* Evaluates the samples of p's design space with p->evaluate (collective). */
bob_status bob_explore_run(const bob_opt_problem *p, const bob_explore_options *o, double cons_tol,
                           bob_explore_result *r, bob_error *err);
void bob_explore_result_free(bob_explore_result *r);
/* Sample k's objective, constraint i, extra i (rank 0). */
double bob_explore_objective(const bob_opt_problem *p, const bob_explore_result *r, long k);
double bob_explore_con(const bob_opt_problem *p, const bob_explore_result *r, long k, int i);
double bob_explore_extra(const bob_opt_problem *p, const bob_explore_result *r, long k, int i);

#ifdef __cplusplus
}
#endif

#endif
