/* bobsim: the ensemble driver (ensemble.h), serial or on MPI.
 *
 * Method. The tasks still to do (all, or those a resumed checkpoint lacks) are listed in
 * the same order on every rank. A counter in an MPI window on rank 0 says how far the list
 * has been handed out; a free rank takes the next chunk with one MPI_Fetch_and_op (a
 * passive-target atomic add, no rank waits on another's loop), runs it, appends each
 * result to the checkpoint, and comes back. Rank 0 works like the others. When the list
 * is used up, the results are gathered on rank 0 (MPI_Gatherv of fixed-size records) and
 * put in task order. The order of the results, and what they hold, depends on the task
 * index only, never on which rank ran a task or when: the gathered table is the serial
 * one bit for bit.
 *
 * Chunk size: automatic chunks are ntodo / (8 ranks), from 1 to 16 tasks, so that the last
 * chunks are short against a run (load balance) and the counter is touched once every few
 * tasks (it costs a few microseconds on one node, a network round trip on a cluster).
 *
 * Records are of one size for all tasks (nvalues); a task that gives a variable number of
 * results (calibrate: the designs of its candidate set) uses a record large enough for
 * the most it can give, the values it does not use NAN.
 *
 * Checkpoint lines: "index,status,v1,...,vn,\"reason\"", the numbers as %.17g (they read
 * back to the same bits), one write(2) each; a line without its newline (a machine that
 * died mid-write) is ignored on resume, anything else malformed is an error naming the
 * file and line.
 */
#include "ensemble.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "engine_module.h"

/* MPI's operations (ensemble/mpi_module.c, a module loaded only under an MPI launcher);
 * NULL in a serial run. */
static const bob_mpi_module *mpi = NULL;
static int ens_rank = 0, ens_size = 1, ens_mpi = 0;

int bob_ens_have_mpi(void)
{
#ifdef BOB_HAVE_MPI
    return 1;
#else
    return 0;
#endif
}

/* Started by an MPI launcher: Open MPI's mpirun, MPICH's hydra, PMI / PMIx (srun). */
static int launched_by_mpi(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK",
                                       "MPI_LOCALNRANKS"};
    for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
        if (getenv(vars[i])) return 1;
    return 0;
}

int bob_ens_init(int *argc, char ***argv)
{
#ifdef BOB_HAVE_MPI
    if (launched_by_mpi()) {
        bob_error e = {{0}};
        const bob_mpi_module *t =
            bob_engine_load(BOB_ENGINE_MPI, &e) == BOB_OK ? bob_engine_mpi() : NULL;
        if (!t) fprintf(stderr, "bobsim: warning: started by an MPI launcher, but %s\n", e.msg);
        if (t && t->init(argc, argv, &ens_rank, &ens_size) == 0) {
            mpi = t;
            ens_mpi = 1;
            if (ens_rank != 0) {
                fflush(stdout);
                int fd = open("/dev/null", O_WRONLY);
                if (fd >= 0) {
                    dup2(fd, 1);
                    close(fd);
                }
            }
        }
    }
#else
    (void)argc;
    (void)argv;
#endif
    return ens_size;
}

int bob_ens_finish(int status)
{
#ifdef BOB_HAVE_MPI
    if (ens_mpi) {
        fflush(stdout);
        fflush(stderr);
        status = mpi->finish(status);
        ens_mpi = 0;
    }
#endif
    return status;
}

int bob_ens_rank(void)
{
    return ens_rank;
}

int bob_ens_size(void)
{
    return ens_size;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* CPU time of this process (s): a task's cost without the waits of a shared machine. */
static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* FNV-1a, 64 bits: the signature's hash on the checkpoint's first line. */
static uint64_t fnv1a(const char *s)
{
    uint64_t h = 1469598103934665603ULL;
    for (; s && *s; s++) {
        h ^= (unsigned char)*s;
        h *= 1099511628211ULL;
    }
    return h;
}

/* One result as it travels between ranks: index, status, values, reason. */
typedef struct record_view {
    long *index;
    int *status;
    double *values;
    char *msg;
} record_view;

static size_t record_size(int nvalues)
{
    return sizeof(long) + sizeof(double) + sizeof(double) * (size_t)nvalues + BOB_ENS_MSG;
}

static record_view record_at(unsigned char *base, size_t k, int nvalues)
{
    unsigned char *p = base + k * record_size(nvalues);
    record_view v;
    v.index = (long *)p;
    v.status = (int *)(p + sizeof(long));
    v.values = (double *)(p + sizeof(long) + sizeof(double));
    v.msg = (char *)(p + sizeof(long) + sizeof(double) + sizeof(double) * (size_t)nvalues);
    return v;
}

/* The checkpoint line of one result, written with one write(2). */
static size_t line_capacity(int nv)
{
    return (size_t)nv * 26 + 2 * BOB_ENS_MSG + 128;
}

static int checkpoint_append(int fd, long index, int status, const double *v, int nv,
                             const char *msg)
{
    /* a record of up to BOB_ENS_MAX_VALUES values: its line is malloc'ed (a few MB at most) */
    size_t cap = line_capacity(nv);
    char *line = malloc(cap);
    if (!line) return -1;
    size_t len = (size_t)snprintf(line, cap, "%ld,%d", index, status);
    for (int j = 0; j < nv; j++)
        len += (size_t)snprintf(line + len, cap - len, ",%.17g", v[j]);
    line[len++] = ',';
    line[len++] = '"';
    for (const char *c = msg; *c && len + 4 < cap; c++) {
        if (*c == '"') line[len++] = '"';
        line[len++] = (*c == '\n' || *c == '\r') ? ' ' : *c;
    }
    line[len++] = '"';
    line[len++] = '\n';
    ssize_t w = write(fd, line, len);
    free(line);
    return w == (ssize_t)len ? 0 : -1;
}

/* Strict number of a checkpoint field: the whole text up to the next comma. */
static int field_number(const char **p, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(*p, &end);
    if (end == *p || (*end != ',' && *end != '\n')) return -1;
    *p = end;
    return 0;
}

/* Reads the checkpoint into have[] and the result arrays. 0, or -1 with err set. */
static int checkpoint_read(const char *path, const char *header, const bob_ens_options *o,
                           unsigned char *have, bob_ens_result *r, bob_error *err)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        if (errno == ENOENT) return 0; /* nothing done yet */
        snprintf(err->msg, sizeof err->msg, "%s: cannot read the checkpoint: %s", path,
                 strerror(errno));
        return -1;
    }
    size_t cap = line_capacity(o->nvalues);
    char *line = malloc(cap);
    double *v = malloc(sizeof *v * ((size_t)o->nvalues + 1));
    if (!line || !v) {
        free(line);
        free(v);
        fclose(f);
        snprintf(err->msg, sizeof err->msg, "%s: out of memory", path);
        return -1;
    }
    long lineno = 0, whole = 0; /* bytes of whole lines */
    int rc = 0, cut = 0;
    while (fgets(line, (int)cap, f)) {
        lineno++;
        size_t len = strlen(line);
        if (len == 0 || line[len - 1] != '\n') {
            if (feof(f)) { /* the last line cut short: that task is run again */
                cut = 1;
                break;
            }
            snprintf(err->msg, sizeof err->msg, "%s:%ld: line too long for a checkpoint", path,
                     lineno);
            rc = -1;
            break;
        }
        if (lineno == 1) {
            if (strcmp(line, header) != 0) {
                snprintf(err->msg, sizeof err->msg,
                         "%s:1: the checkpoint is of another run (other command, options or "
                         "model file); remove it or run without --resume",
                         path);
                rc = -1;
                break;
            }
            whole = ftell(f);
            continue;
        }
        const char *p = line;
        double idx, st;
        if (field_number(&p, &idx) || *p != ',' || idx != floor(idx) || idx < 0 ||
            idx >= (double)o->ntasks) {
            snprintf(err->msg, sizeof err->msg, "%s:%ld: field 'index': not a task of this run",
                     path, lineno);
            rc = -1;
            break;
        }
        p++;
        if (field_number(&p, &st) || *p != ',' || st != floor(st) || st < 0 || st > 255) {
            snprintf(err->msg, sizeof err->msg, "%s:%ld: field 'status': not a status", path,
                     lineno);
            rc = -1;
            break;
        }
        p++;
        long k = (long)idx;
        int bad = 0;
        for (int j = 0; j < o->nvalues && !bad; j++) {
            if (field_number(&p, &v[j]) || *p != ',')
                bad = 1;
            else
                p++;
        }
        char msg[BOB_ENS_MSG] = "";
        if (!bad && *p == '"') {
            size_t m = 0;
            for (p++; *p && !bad; p++) {
                if (*p == '"') {
                    if (p[1] == '"')
                        p++;
                    else
                        break;
                }
                if (m + 1 < sizeof msg) msg[m++] = *p;
            }
            msg[m] = 0;
            if (*p != '"' || p[1] != '\n') bad = 1;
        } else {
            bad = 1;
        }
        if (bad) {
            snprintf(err->msg, sizeof err->msg,
                     "%s:%ld: field 'values': expected %d numbers and a quoted reason", path,
                     lineno, o->nvalues);
            rc = -1;
            break;
        }
        whole = ftell(f);
        if (have[k]) continue; /* a task recorded twice: the first is kept */
        have[k] = 1;
        if (r->status) {
            r->status[k] = (int)st;
            memcpy(&r->values[(size_t)k * (size_t)o->nvalues], v, sizeof(double) * o->nvalues);
            memcpy(r->msg[k], msg, sizeof msg);
        }
    }
    free(line);
    free(v);
    fclose(f);
    /* the cut line goes, so that the next append starts a line of its own */
    if (rc == 0 && cut && truncate(path, whole) != 0) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot cut its last, partial line: %s", path,
                 strerror(errno));
        rc = -1;
    }
    return rc;
}

void bob_ens_checkpoint_remove(const char *checkpoint)
{
    if (checkpoint && ens_rank == 0) unlink(checkpoint);
}

void bob_ens_result_free(bob_ens_result *r)
{
    if (!r) return;
    free(r->status);
    free(r->values);
    free(r->msg);
    r->status = NULL;
    r->values = NULL;
    r->msg = NULL;
}

/* Every rank's verdict: the worst (largest) status. */
static int agree(int st)
{
#ifdef BOB_HAVE_MPI
    if (ens_mpi) return mpi->max_int(st);
#endif
    return st;
}

/* A rank out of tasks waits for the others without spinning: an MPI progress loop would
 * take a core from a rank still working when the machine has fewer cores than ranks
 * (oversubscribed, or shared with other work). */
static void wait_for_all(void)
{
#ifdef BOB_HAVE_MPI
    if (ens_mpi) mpi->wait_all();
#endif
}

bob_status bob_ens_run(const bob_ens_options *o, bob_ens_task_fn fn, void *ctx, bob_ens_result *out,
                       bob_error *err)
{
    bob_error ignored;
    if (!err) err = &ignored;
    if (!o || !fn || !out) {
        snprintf(err->msg, sizeof err->msg, "bob_ens_run: %s is NULL",
                 !o    ? "o"
                 : !fn ? "fn"
                       : "out");
        if (out) memset(out, 0, sizeof *out);
        return BOB_ERR_INPUT;
    }
    memset(out, 0, sizeof *out);
    out->ntasks = o->ntasks;
    out->nvalues = o->nvalues;
    out->ranks = ens_size;
    if (o->ntasks < 0 || o->nvalues < 0 || o->nvalues > BOB_ENS_MAX_VALUES || o->chunk < 0) {
        snprintf(err->msg, sizeof err->msg, "ensemble: bad task count or value count");
        return BOB_ERR_INPUT;
    }
    const int nv = o->nvalues;
    const long n = o->ntasks;
    const int root = ens_rank == 0;
    double t0 = now_seconds();
    unsigned char *have = calloc((size_t)n + 1, 1);
    if (!have) {
        snprintf(err->msg, sizeof err->msg, "ensemble: out of memory");
        return BOB_ERR_INTERNAL;
    }
    if (root) {
        out->status = malloc(sizeof *out->status * ((size_t)n + 1));
        out->values = malloc(sizeof *out->values * ((size_t)n * nv + 1));
        out->msg = calloc((size_t)n + 1, sizeof *out->msg);
        if (!out->status || !out->values || !out->msg) {
            free(have);
            bob_ens_result_free(out);
            snprintf(err->msg, sizeof err->msg, "ensemble: out of memory for %ld results", n);
            return BOB_ERR_INTERNAL;
        }
        for (long k = 0; k < n; k++)
            out->status[k] = -1;
        for (size_t k = 0; k < (size_t)n * nv; k++)
            out->values[k] = NAN;
    }
    /* the checkpoint: rank 0 reads (resume) or starts it, and tells the others */
    char header[96];
    snprintf(header, sizeof header, "# bobsim checkpoint 1 %016llx %ld %d\n",
             (unsigned long long)fnv1a(o->signature), n, nv);
    int st = BOB_OK;
    if (root && o->checkpoint) {
        if (o->resume && checkpoint_read(o->checkpoint, header, o, have, out, err) != 0)
            st = BOB_ERR_INPUT;
        int any = 0;
        for (long k = 0; k < n && !any; k++)
            any = have[k];
        if (st == BOB_OK && !any) { /* a new checkpoint with its header */
            int fd = open(o->checkpoint, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
            if (fd < 0 || write(fd, header, strlen(header)) != (ssize_t)strlen(header) ||
                fsync(fd) != 0) {
                snprintf(err->msg, sizeof err->msg, "%s: cannot write the checkpoint: %s",
                         o->checkpoint, strerror(errno));
                st = BOB_ERR_OUTPUT;
            }
            if (fd >= 0) close(fd);
        }
    }
#ifdef BOB_HAVE_MPI
    if (ens_mpi) {
        mpi->bcast_int(&st);
        if (st == BOB_OK) mpi->bcast_bytes(have, (int)n);
    }
#endif
    if (st != BOB_OK) {
        if (!root) snprintf(err->msg, sizeof err->msg, "ensemble: rank 0 failed");
        free(have);
        bob_ens_result_free(out);
        return (bob_status)st;
    }
    long ntodo = 0;
    for (long k = 0; k < n; k++)
        ntodo += !have[k];
    long *todo = malloc(sizeof *todo * ((size_t)ntodo + 1));
    if (!todo) {
        free(have);
        bob_ens_result_free(out);
        snprintf(err->msg, sizeof err->msg, "ensemble: out of memory");
        return BOB_ERR_INTERNAL;
    }
    ntodo = 0;
    for (long k = 0; k < n; k++)
        if (!have[k]) todo[ntodo++] = k;
    out->resumed = n - ntodo;
    int fd = -1;
    if (o->checkpoint) {
        fd = open(o->checkpoint, O_WRONLY | O_APPEND | O_CLOEXEC);
        if (fd < 0) st = BOB_ERR_OUTPUT;
        if ((st = agree(st)) != BOB_OK) {
            snprintf(err->msg, sizeof err->msg, "%s: cannot append to the checkpoint: %s",
                     o->checkpoint, strerror(errno));
            if (fd >= 0) close(fd);
            free(todo);
            free(have);
            bob_ens_result_free(out);
            return BOB_ERR_OUTPUT;
        }
    }
    long chunk = o->chunk;
    if (chunk == 0) {
        chunk = ntodo / (8L * ens_size);
        chunk = chunk < 1 ? 1 : chunk > 16 ? 16 : chunk;
    }
    /* this rank's results, grown as it goes */
    size_t rsz = record_size(nv), cap = ntodo < 64 ? (size_t)ntodo + 1 : 64, mine = 0;
    unsigned char *local = malloc(rsz * cap);
    if (!local) st = BOB_ERR_INTERNAL;
#ifdef BOB_HAVE_MPI
    void *counter = NULL;
    if (ens_mpi) counter = mpi->counter_open(root);
#endif
    long next_serial = 0;
    double busy = 0, cpu = 0, last_print = t0, last_sync = t0;
    int write_bad = 0, stopped = 0;
    while (st == BOB_OK) {
        if (o->stop && *o->stop) {
            stopped = 1;
            break;
        }
        long first;
#ifdef BOB_HAVE_MPI
        if (ens_mpi)
            first = mpi->counter_take(counter, chunk);
        else
#endif
        {
            first = next_serial;
            next_serial += chunk;
        }
        if (first >= ntodo) break;
        long last = first + chunk < ntodo ? first + chunk : ntodo;
        for (long t = first; t < last; t++) {
            if (mine == cap) {
                unsigned char *bigger = realloc(local, rsz * cap * 2);
                if (!bigger) {
                    st = BOB_ERR_INTERNAL;
                    break;
                }
                local = bigger;
                cap *= 2;
            }
            record_view v = record_at(local, mine, nv);
            memset(local + mine * rsz, 0, rsz);
            *v.index = todo[t];
            for (int j = 0; j < nv; j++)
                v.values[j] = NAN;
            /* the CPU clock read inside the wall-clock window: reading it updates the
             * scheduler's accounting, which on a busy machine is where a preemption lands */
            double ts = now_seconds(), cs = cpu_seconds();
            int s = fn(ctx, todo[t], v.values, v.msg, BOB_ENS_MSG);
            cpu += cpu_seconds() - cs;
            busy += now_seconds() - ts;
            if (s == BOB_ENS_CUT) { /* stopped inside: no result, run again on resume */
                stopped = 1;
                continue;
            }
            *v.status = s < 0 ? BOB_ERR_INTERNAL : s;
            v.msg[BOB_ENS_MSG - 1] = 0;
            if (s != BOB_OK && !v.msg[0]) snprintf(v.msg, BOB_ENS_MSG, "failed with status %d", s);
            mine++;
            if (fd >= 0 && checkpoint_append(fd, todo[t], *v.status, v.values, nv, v.msg) != 0)
                write_bad = 1;
            /* rank 0's progress line: the tasks handed out so far */
            if (root && o->progress) {
                double now = now_seconds();
                if (now - last_print >= 2.0) {
                    last_print = now;
                    fprintf(o->progress, "bobsim %s: %ld of %ld tasks handed out, %.1f s\n",
                            o->label ? o->label : "ensemble", out->resumed + last, n, now - t0);
                    fflush(o->progress);
                }
            }
        }
        /* durable at most a second behind (a killed process loses nothing written;
         * fsync guards against the machine going down, at ~10 ms a call) */
        if (fd >= 0 && now_seconds() - last_sync >= 1.0) {
            if (fsync(fd) != 0) write_bad = 1;
            last_sync = now_seconds();
        }
    }
    if (fd >= 0 && fsync(fd) != 0) write_bad = 1;
    wait_for_all();
#ifdef BOB_HAVE_MPI
    if (ens_mpi) mpi->counter_close(counter);
#endif
    if (fd >= 0) close(fd);
    st = agree(st);
    int bad = agree(write_bad);
    stopped = agree(stopped);
    out->stopped = stopped;
    if (st == BOB_OK && bad) {
        snprintf(err->msg, sizeof err->msg, "%s: cannot append to the checkpoint", o->checkpoint);
        st = BOB_ERR_OUTPUT;
    }
    /* the gather: rank 0 receives every rank's records */
    double tg = now_seconds();
    unsigned char *all = NULL;
    size_t nall = mine;
    out->busy_seconds = busy;
    out->cpu_seconds = cpu;
    if (st == BOB_OK) {
#ifdef BOB_HAVE_MPI
        if (ens_mpi) {
            out->busy_seconds = mpi->sum_double(busy);
            out->cpu_seconds = mpi->sum_double(cpu);
            long cnt = (long)mine, *cnts = NULL;
            int *bytes = NULL, *displs = NULL;
            if (root) {
                cnts = malloc(sizeof *cnts * ens_size);
                bytes = malloc(sizeof *bytes * ens_size);
                displs = malloc(sizeof *displs * ens_size);
            }
            mpi->gather_long(cnt, cnts);
            int ok = 1;
            if (root) {
                nall = 0;
                for (int r = 0; r < ens_size; r++) {
                    if ((double)(nall + cnts[r]) * rsz > 2147483647.0) ok = 0;
                    displs[r] = (int)(nall * rsz);
                    bytes[r] = (int)(cnts[r] * rsz);
                    nall += cnts[r];
                }
                all = ok ? malloc(rsz * (nall + 1)) : NULL;
                if (!all) ok = 0;
            }
            mpi->bcast_int(&ok);
            if (ok)
                mpi->gatherv_bytes(local, (int)(mine * rsz), all, bytes, displs);
            else {
                snprintf(err->msg, sizeof err->msg,
                         "ensemble: the results (%ld tasks) are too many to gather at once", n);
                st = BOB_ERR_INTERNAL;
            }
            free(cnts);
            free(bytes);
            free(displs);
        } else
#endif
        {
            all = local;
            local = NULL;
        }
    }
    if (st == BOB_OK && root) {
        for (size_t k = 0; k < nall; k++) {
            record_view v = record_at(all, k, nv);
            long i = *v.index;
            out->status[i] = *v.status;
            memcpy(&out->values[(size_t)i * nv], v.values, sizeof(double) * nv);
            memcpy(out->msg[i], v.msg, BOB_ENS_MSG);
        }
        for (long k = 0; k < n; k++) {
            if (out->status[k] < 0) continue;
            out->done++;
            if (out->status[k] != BOB_OK) out->failed++;
        }
    }
    out->gather_seconds = now_seconds() - tg;
    out->wall_seconds = now_seconds() - t0;
    free(all);
    free(local);
    free(todo);
    free(have);
    if (st != BOB_OK) bob_ens_result_free(out);
    return (bob_status)st;
}
