/* tools/calibrate: identification of a bike's unknown parameters from the study's fixed-leg
 * result (the single-pivot bike's row: mean -6.61 mm, a compression; amplitude 7.61 mm;
 * phase lag 91 deg; damper power 10.3 W).
 *
 * Method. The cost is the weighted sum of squared relative residuals of the four numbers,
 * each measured as the study did (4 crank revolutions from static equilibrium, the last
 * one measured; fixed legs) at a converged step. The mean is compared with its sign. The
 * phase lag is read in crank degrees (91 crank degrees: a response well above its mode)
 * or, with --phase forcing, in degrees of the 2-theta forcing cycle (91: resonance).
 * The cost has several valleys, so NLopt's BOBYQA starts N times (--starts): from the
 * model's own values and from N - 1 points of a Halton sequence over the parameters'
 * bounds (deterministic);
 * every local optimum is listed with its modes (frequency, damping ratio), its steady
 * state, and whether it meets |mean|, amplitude and power within 10 %.
 *
 *   calibrate MODEL [--vars A,B,...] [--gear relative|absolute] [--theta-origin top|horizontal]
 *             [--phase crank|forcing]
 *             [--weights Wm,Wa,Wp,WP] [--starts N] [--max-evals N] [--dt S] [--csv FILE]
 *             [--set FILE] [--resume]
 *
 * --gear both and --theta-origin both fit every combination of the two (the
 * identification over the modelling options, tools/identify.sh), one block of output each.
 *
 * The starts are the tasks of bobsim's ensemble driver (bobsim/ensemble.h), one task per
 * combination and start: serial, or spread over the ranks of an MPI job (mpirun -np N
 * calibrate ...) with the same output byte for byte, the results gathered in task order.
 * A start's record is of fixed size: its optimum and checks, then its candidate set
 * (the designs it evaluated that meet the row within 10 %), room for one design per
 * evaluation (--max-evals), the unused room NAN. With --csv FILE each finished start is
 * appended to FILE.part, and --resume runs only the starts it lacks.
 *
 * Its command line and outputs follow bobsim's rules (tools/cli.c): numbers are parsed
 * strictly, the outputs are checked before the run (not an input, a regular file or
 * absent, in a directory that takes a new file, not a symbolic link) and written whole
 * through a temporary file; SIGINT or SIGTERM stops the run after the evaluation in
 * progress (the start it cuts short is not an optimum: it stays out of the checkpoint and
 * a resumed run runs it again), the optima found so far are printed and written, and the
 * exit status is 130 or 143.
 */
#include "bike.h"
#include "bob_limits.h"
#include "cli.h"
#include "ens_cli.h"
#include "ensemble.h"
#include "model_file.h"
#include "modes.h"
#include "outfile.h"
#include "run.h"

#include <math.h>
#include <nlopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_VARS 8
#define MAX_STARTS 64

static const double target_mean = -6.61e-3, target_amp = 7.61e-3, target_phase = 91.0,
                    target_power = 10.3;

typedef struct fit {
    const char *path;
    char names[MAX_VARS][64];
    int n;
    int gear;                  /* -1 as the file, 0 relative, 1 absolute */
    int theta_origin;          /* -1 as the file, 0 top, 1 horizontal */
    int phase_forcing;         /* 1: the phase read in forcing degrees */
    double weight[4];          /* mean, amplitude, phase, power */
    double dt;                 /* s */
    double lr_lo, lr_hi;       /* leverage-ratio window at sag (-); 0, 0: none */
    int sag_follows;           /* --sag-follows-mount: the sag length is the drawn eye distance */
    double sag0, lmax0, lmin0; /* the file's shock_sag, shock_length_max, _min (m) */
} fit;

/* One local optimization (a task): its evaluations, its candidate set (every evaluation
 * within 10 % on |mean|, amplitude and power, and the leverage window), written into the
 * task's record as it goes, and the evaluations whose run left the shock's stroke. */
typedef struct search {
    const fit *f;
    nlopt_opt opt; /* stopped on SIGINT / SIGTERM */
    long evals, outside;
    int ncand, maxcand;
    double *cand; /* maxcand x (n + 1): x, then the cost */
} search;

/* The record of one start (task values): */
enum {
    R_VALID,                  /* 1: a local optimum (the rest is set); 0: the start failed */
    R_EVALS,                  /* evaluations */
    R_OUTSIDE,                /* of which left the shock's stroke */
    R_COST,                   /* the optimum's cost */
    R_X,                      /* MAX_VARS: the optimum (n used) */
    R_PROTO = R_X + MAX_VARS, /* the study's protocol: mean (m), amplitude (m), phase
                                 (forcing deg), phase (crank deg), power (W) */
    R_STEADY = R_PROTO + 5,   /* the steady state: the same five */
    R_FREQ = R_STEADY + 5,    /* the suspension mode (Hz), its damping ratio */
    R_ZETA,
    R_LEVERAGE, /* at sag */
    R_WITHIN,   /* meets the row within 10 % (and the leverage window) */
    R_STROKE_KNOWN,
    R_ABOVE, /* the protocol run beyond full extension, beyond full compression (m) */
    R_BELOW,
    R_NCAND,
    R_CAND /* max-evals x (n + 1): the candidate set, NAN beyond R_NCAND designs */
};

typedef struct outcome {
    double x[MAX_VARS];
    double cost;
    bob_metrics proto, steady;
    double freq_hz, zeta, leverage;
    int ok; /* meets |mean|, amplitude and power within 10 % */
    int stroke_known;
    double above, below; /* m beyond the stroke's ends, the protocol run */
} outcome;

/* What every task needs: the combinations, the starts and the parameters' bounds. */
typedef struct calib {
    fit base;
    int ncombo, combo_gear[4], combo_origin[4];
    long starts, max_evals;
    double x0[MAX_VARS], lb[MAX_VARS], ub[MAX_VARS], step[MAX_VARS];
} calib;

static int within(const bob_metrics *r)
{
    return r->mean < 0 && fabs(r->mean / target_mean - 1) <= 0.1 &&
           fabs(r->amplitude / target_amp - 1) <= 0.1 &&
           fabs(r->damper_power / target_power - 1) <= 0.1;
}

/* The distance (m) between the shock's eyes where their bodies' local coordinates put
 * them, all bodies drawn in the frame's reference attitude (the bike models draw the
 * swing arm in frame-local coordinates); NAN when an eye is on more or fewer than one
 * body. */
static double drawn_eye_distance(const bob_model *m)
{
    if (m->shock < 0) return NAN;
    const bob_spring *sp = &m->springs[m->shock];
    const double *at[2] = {NULL, NULL};
    int found[2] = {0, 0}, eye[2] = {sp->a, sp->b};
    for (int b = 0; b < m->nbodies; b++)
        for (int e = 0; e < 2; e++) {
            int k = bob_body_point_slot(&m->bodies[b], eye[e]);
            if (k >= 0) {
                found[e]++;
                at[e] = m->bodies[b].local[k];
            }
        }
    if (found[0] != 1 || found[1] != 1) return NAN;
    return hypot(at[1][0] - at[0][0], at[1][1] - at[0][1]);
}

/* The model at design x; with sag_follows, the sag length (and the stroke's ends with it)
 * set to the drawn eye distance, so that the bike sits at sag in the drawn attitude
 * whatever the shock's mount. */
static bob_model *load(const fit *f, const double *x, int hold)
{
    bob_override ov[MAX_VARS + 3];
    for (int i = 0; i < f->n; i++)
        ov[i] = (bob_override){f->names[i], x[i]};
    bob_load_options lo = bob_default_load_options();
    lo.overrides = ov;
    lo.noverrides = f->n;
    lo.hold_driver = hold;
    lo.gear_angles = f->gear;
    lo.theta_origin = f->theta_origin;
    bob_model *m;
    bob_error err = {0};
    if (bob_model_load(f->path, &lo, &m, &err) != BOB_OK) return NULL;
    if (!f->sag_follows) return m;
    double sag = drawn_eye_distance(m);
    bob_model_free(m);
    if (!isfinite(sag)) return NULL;
    ov[f->n] = (bob_override){"shock_sag", sag};
    ov[f->n + 1] = (bob_override){"shock_length_max", sag + (f->lmax0 - f->sag0)};
    ov[f->n + 2] = (bob_override){"shock_length_min", sag - (f->sag0 - f->lmin0)};
    lo.noverrides = f->n + 3;
    if (bob_model_load(f->path, &lo, &m, &err) != BOB_OK) return NULL;
    return m;
}

/* Prints the derived parameters of design x (with sag_follows) as NAME=VALUE words. */
static void print_derived(const fit *f, const double *x, FILE *to)
{
    if (!f->sag_follows) return;
    bob_model *m = load(f, x, 1);
    if (!m) return;
    double sag = m->params[bob_model_find_param(m, "shock_sag")].value;
    fprintf(to, " shock_sag=%.6g shock_length_max=%.6g shock_length_min=%.6g", sag,
            sag + (f->lmax0 - f->sag0), sag - (f->sag0 - f->lmin0));
    bob_model_free(m);
}

/* Fixed-leg metrics of design x: the study's protocol, or the steady state. */
static int run_fixed(const fit *f, const double *x, int steady, bob_metrics *out,
                     bob_stroke *stroke)
{
    bob_model *m = load(f, x, 1);
    if (!m) return -1;
    bob_run_options o = bob_default_run_options();
    o.dt = f->dt;
    o.steady = steady;
    bob_run r;
    bob_error err = {0};
    int st = bob_simulate(m, &o, &r, &err);
    if (st == BOB_OK) {
        *out = r.metrics;
        if (stroke) *stroke = bob_run_stroke(m, &r);
    }
    bob_run_free(&r);
    bob_model_free(m);
    return st == BOB_OK ? 0 : -1;
}

/* The leverage ratio |d travel / d s| at the sag length of design x (NAN if it fails). */
static double leverage_of(const fit *f, const double *x)
{
    bob_model *m = load(f, x, 1);
    if (!m) return NAN;
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double lr = NAN;
    bob_error err = {0};
    if (r.s_sag > 0 && bob_bike_leverage(m, &r, r.s_sag, 1e-4, &lr, NULL, &err) != BOB_OK) lr = NAN;
    bob_model_free(m);
    return fabs(lr);
}

static double phase_of(const fit *f, const bob_metrics *r)
{
    return f->phase_forcing ? r->phase_lag_deg : r->phase_lag_crank_deg;
}

static double cost_of(const fit *f, const bob_metrics *r)
{
    double e[4] = {(r->mean - target_mean) / fabs(target_mean), r->amplitude / target_amp - 1,
                   (phase_of(f, r) - target_phase) / target_phase,
                   r->damper_power / target_power - 1};
    double c = 0;
    for (int i = 0; i < 4; i++)
        c += f->weight[i] * e[i] * e[i];
    return c;
}

static double objective(unsigned n, const double *x, double *grad, void *data)
{
    (void)n, (void)grad;
    search *sr = data;
    const fit *f = sr->f;
    if (bob_cli_signal) {
        nlopt_force_stop(sr->opt);
        return 1e3;
    }
    sr->evals++;
    bob_metrics r;
    bob_stroke sk = {0};
    if (run_fixed(f, x, 0, &r, &sk) != 0) return 1e3; /* worse than any design that runs */
    if (sk.known && (sk.above > 0 || sk.below > 0)) sr->outside++;
    double c = cost_of(f, &r);
    int lr_ok = 1;
    if (f->lr_hi > 0) { /* outside the window: a penalty growing with the distance */
        double lr = leverage_of(f, x);
        if (!isfinite(lr)) return 1e3;
        double out = lr < f->lr_lo ? f->lr_lo - lr : lr > f->lr_hi ? lr - f->lr_hi : 0;
        c += 100 * out * out;
        lr_ok = out == 0;
    }
    if (lr_ok && within(&r) && sr->ncand < sr->maxcand) {
        double *row = &sr->cand[(size_t)sr->ncand++ * (f->n + 1)];
        memcpy(row, x, sizeof *x * (size_t)f->n);
        row[f->n] = c;
    }
    return c;
}

static double halton(int index, int base)
{
    double r = 0, fr = 1;
    for (int i = index; i > 0; i /= base) {
        fr /= base;
        r += fr * (i % base);
    }
    return r;
}

static void usage(FILE *to)
{
    fprintf(to,
            "usage: calibrate MODEL [options]\n"
            "Fits the named bounded parameters of MODEL so that its fixed-leg run meets the\n"
            "study's row (mean -6.61 mm, amplitude 7.61 mm, phase lag 91 deg, power 10.3 W).\n"
            "  --vars A,B,...        parameters to fit (default shock_rate,shock_damping,\n"
            "                        pivot_height); each needs min and max in the file\n"
            "  --gear relative|absolute|both  the gear relation (default: as the file says)\n"
            "  --theta-origin top|horizontal|both  the crank angle's origin (default: as the\n"
            "                        file)\n"
            "  --phase crank|forcing the phase lag's reading (default crank degrees)\n"
            "  --weights Wm,Wa,Wp,WP weights of the squared residuals (default 1,1,1,1)\n"
            "  --starts N            local optimizations, 1-%d (default 8): from the model's\n"
            "                        values and from N - 1 Halton points over the bounds\n"
            "  --max-evals N         evaluations per start (default 150)\n"
            "  --dt S                step (default 0.002 s, converged to 0.1 %% in power)\n"
            "  --leverage LO:HI      keep the leverage ratio at sag within [LO, HI] (a penalty)\n"
            "  --sag-follows-mount   set shock_sag to the shock's eye distance as drawn (and\n"
            "                        shock_length_max / _min with it), so that the bike sits at\n"
            "                        sag in its drawn attitude whatever the mount\n"
            "  --csv FILE            every local optimum as CSV\n"
            "  --set FILE            the candidate set: every evaluated design within 10 %% on\n"
            "                        mean, amplitude and power (and the leverage window), CSV\n"
            "  --resume              go on from FILE.part of a stopped run (with --csv FILE)\n"
            "--gear both and --theta-origin both fit every combination, one block each. The\n"
            "starts run on every MPI rank when started by mpirun or srun, with the same output\n"
            "(built with MPI: %s).\n",
            MAX_STARTS, bob_ens_have_mpi() ? "yes" : "no");
}

static int by_cost(const void *a, const void *b)
{
    double x = ((const outcome *)a)->cost, y = ((const outcome *)b)->cost;
    return (x > y) - (x < y);
}

/* "Wm,Wa,Wp,WP": four finite weights >= 0, not all zero. */
static int parse_weights(const char *v, double *w)
{
    double sum = 0;
    if (bob_cli_number_list(v, 0, 1e6, w, 4) != 4) return -1;
    for (int i = 0; i < 4; i++)
        sum += w[i];
    return sum > 0 ? 0 : -1;
}

static const int primes[MAX_VARS] = {2, 3, 5, 7, 11, 13, 17, 19};

static const char *gear_word(int g)
{
    return g < 0 ? "as the file" : g ? "absolute" : "relative";
}

static const char *origin_word(int o)
{
    return o < 0 ? "as the file" : o ? "horizontal" : "top";
}

/* Task t: start t % starts of combination t / starts; its record (R_*). */
static bob_status start_task(void *ctx, long t, double *v, char *msg, size_t size)
{
    const calib *cb = ctx;
    int c = (int)(t / cb->starts);
    long s = t % cb->starts;
    fit f = cb->base;
    f.gear = cb->combo_gear[c];
    f.theta_origin = cb->combo_origin[c];
    double x[MAX_VARS];
    /* start 0: the model's values; then starts - 1 Halton points */
    for (int i = 0; i < f.n; i++)
        x[i] = s == 0 ? cb->x0[i] : cb->lb[i] + (cb->ub[i] - cb->lb[i]) * halton((int)s, primes[i]);
    search sr = {.f = &f, .maxcand = (int)cb->max_evals, .cand = &v[R_CAND]};
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, (unsigned)f.n);
    if (!opt || nlopt_set_lower_bounds(opt, cb->lb) < 0 ||
        nlopt_set_upper_bounds(opt, cb->ub) < 0 || nlopt_set_initial_step(opt, cb->step) < 0 ||
        nlopt_set_min_objective(opt, objective, &sr) < 0 || nlopt_set_xtol_rel(opt, 1e-5) < 0 ||
        nlopt_set_maxeval(opt, (int)cb->max_evals) < 0) {
        if (opt) nlopt_destroy(opt);
        snprintf(msg, size, "NLopt set-up failed");
        return BOB_ERR_INTERNAL;
    }
    double cost;
    sr.opt = opt;
    nlopt_result r = nlopt_optimize(opt, x, &cost);
    nlopt_destroy(opt);
    if (bob_cli_signal) return BOB_ENS_CUT; /* cut short: not an optimum */
    fprintf(stderr, "calibrate: start %ld/%ld%s%s%s%s done, %ld evaluations\n", s + 1, cb->starts,
            cb->ncombo > 1 ? " of gear " : "", cb->ncombo > 1 ? gear_word(f.gear) : "",
            cb->ncombo > 1 ? ", origin " : "", cb->ncombo > 1 ? origin_word(f.theta_origin) : "",
            sr.evals);
    v[R_VALID] = 0;
    v[R_EVALS] = (double)sr.evals;
    v[R_OUTSIDE] = (double)sr.outside;
    v[R_NCAND] = sr.ncand;
    if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED) {
        snprintf(msg, size, "NLopt ended with code %d", (int)r);
        return BOB_OK;
    }
    bob_metrics proto, steady;
    bob_stroke sk = {0};
    if (run_fixed(&f, x, 0, &proto, &sk) != 0 || run_fixed(&f, x, 1, &steady, NULL) != 0) {
        snprintf(msg, size, "the optimum's run failed");
        return BOB_OK;
    }
    v[R_VALID] = 1;
    v[R_COST] = cost;
    for (int i = 0; i < f.n; i++)
        v[R_X + i] = x[i];
    const bob_metrics *both[2] = {&proto, &steady};
    for (int k = 0; k < 2; k++) {
        double *w = &v[k ? R_STEADY : R_PROTO];
        w[0] = both[k]->mean;
        w[1] = both[k]->amplitude;
        w[2] = both[k]->phase_lag_deg;
        w[3] = both[k]->phase_lag_crank_deg;
        w[4] = both[k]->damper_power;
    }
    double lev = leverage_of(&f, x);
    v[R_LEVERAGE] = lev;
    v[R_WITHIN] = within(&proto) && (f.lr_hi == 0 || (lev >= f.lr_lo && lev <= f.lr_hi));
    v[R_FREQ] = v[R_ZETA] = 0;
    bob_model *mm = load(&f, x, 1);
    bob_modes md;
    bob_error err = {0};
    if (mm && bob_modes_compute(mm, &md, &err) == BOB_OK) {
        for (int k = 0; k < md.nmodes; k++)
            if (md.mode[k].oscillatory) {
                v[R_FREQ] = md.mode[k].freq_hz;
                v[R_ZETA] = md.mode[k].zeta;
                break;
            }
        bob_modes_free(&md);
    }
    bob_model_free(mm);
    v[R_STROKE_KNOWN] = sk.known;
    v[R_ABOVE] = sk.above;
    v[R_BELOW] = sk.below;
    return BOB_OK;
}

/* A record's metrics back (mean, amplitude, both phases, power). */
static bob_metrics metrics_of(const double *w)
{
    bob_metrics m;
    memset(&m, 0, sizeof m);
    m.mean = w[0];
    m.amplitude = w[1];
    m.phase_lag_deg = w[2];
    m.phase_lag_crank_deg = w[3];
    m.damper_power = w[4];
    return m;
}

/* "relative|absolute|both" (both: 2), "top|horizontal|both". 0, or -1. */
static int parse_choice(const char *v, const char *zero, const char *one, int *out)
{
    if (strcmp(v, zero) == 0)
        *out = 0;
    else if (strcmp(v, one) == 0)
        *out = 1;
    else if (strcmp(v, "both") == 0)
        *out = 2;
    else
        return -1;
    return 0;
}

/* An output not to be written: its temporary file goes. */
static void discard(FILE *f, const char *tmp)
{
    fclose(f);
    unlink(tmp);
}

/* The optimum's stroke: "ok", "top+x.x" / "bottom+x.x" (mm beyond), "-" (no range). */
static void stroke_word(const outcome *o, char *out, size_t size)
{
    if (!o->stroke_known)
        snprintf(out, size, "-");
    else if (o->above > 0 || o->below > 0)
        snprintf(out, size, "%s+%.1f", o->above > 0 ? "top" : "bottom",
                 1e3 * (o->above > 0 ? o->above : o->below));
    else
        snprintf(out, size, "ok");
}

static int calibrate_main(int argc, char **argv);

int main(int argc, char **argv)
{
    bob_ens_init(&argc, &argv);
    return bob_ens_finish(calibrate_main(argc, argv));
}

static int calibrate_main(int argc, char **argv)
{
    bob_cli_program = "calibrate";
    calib cb;
    memset(&cb, 0, sizeof cb);
    fit f = {.n = 0, .gear = -1, .theta_origin = -1, .weight = {1, 1, 1, 1}, .dt = 2e-3};
    const char *vars = "shock_rate,shock_damping,pivot_height", *csv = NULL, *setcsv = NULL;
    long starts = 8, max_evals = 150;
    int resume = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        }
        if (strcmp(a, "--sag-follows-mount") == 0) {
            f.sag_follows = 1;
            continue;
        }
        if (strcmp(a, "--resume") == 0) {
            resume = 1;
            continue;
        }
        if (a[0] != '-') {
            if (f.path) return bob_cli_fail(2, "one MODEL only (also '%s'; see --help)", a);
            f.path = a;
            continue;
        }
        if (!v) return bob_cli_fail(2, "%s needs a value", a);
        i++;
        if (strcmp(a, "--vars") == 0) {
            vars = v;
        } else if (strcmp(a, "--gear") == 0) {
            if (parse_choice(v, "relative", "absolute", &f.gear))
                return bob_cli_fail(2, "--gear must be relative, absolute or both (is '%s')", v);
        } else if (strcmp(a, "--theta-origin") == 0) {
            if (parse_choice(v, "top", "horizontal", &f.theta_origin))
                return bob_cli_fail(2, "--theta-origin must be top, horizontal or both (is '%s')",
                                    v);
        } else if (strcmp(a, "--phase") == 0) {
            if (strcmp(v, "crank") && strcmp(v, "forcing"))
                return bob_cli_fail(2, "--phase must be crank or forcing (is '%s')", v);
            f.phase_forcing = strcmp(v, "forcing") == 0;
        } else if (strcmp(a, "--weights") == 0) {
            if (parse_weights(v, f.weight))
                return bob_cli_fail(2,
                                    "--weights must be four numbers in [0, 1e6], not all 0 "
                                    "(is '%s')",
                                    v);
        } else if (strcmp(a, "--starts") == 0) {
            if (bob_cli_integer(v, 1, MAX_STARTS, &starts))
                return bob_cli_fail(2, "--starts must be a whole number in [1, %d] (is '%s')",
                                    MAX_STARTS, v);
        } else if (strcmp(a, "--max-evals") == 0) {
            if (bob_cli_integer(v, 10, 10000, &max_evals))
                return bob_cli_fail(2,
                                    "--max-evals must be a whole number in [10, 10000] (is "
                                    "'%s')",
                                    v);
        } else if (strcmp(a, "--dt") == 0) {
            if (bob_cli_number(v, 1e-4, 0.01, &f.dt))
                return bob_cli_fail(2, "--dt must be a number in [0.0001, 0.01] s (is '%s')", v);
        } else if (strcmp(a, "--csv") == 0) {
            csv = v;
        } else if (strcmp(a, "--set") == 0) {
            setcsv = v;
        } else if (strcmp(a, "--leverage") == 0) {
            double lr[2];
            char text[128];
            const char *colon = strchr(v, ':');
            snprintf(text, sizeof text, "%s", v);
            if (colon && (size_t)(colon - v) < sizeof text) text[colon - v] = ',';
            if (!colon || strlen(v) >= sizeof text ||
                bob_cli_number_list(text, 1e-3, 1e3, lr, 2) != 2 || !(lr[1] > lr[0]))
                return bob_cli_fail(2,
                                    "--leverage must be LO:HI with 0.001 <= LO < HI <= 1000 "
                                    "(is '%s')",
                                    v);
            f.lr_lo = lr[0];
            f.lr_hi = lr[1];
        } else {
            return bob_cli_fail(2, "unknown option '%s' (see --help)", a);
        }
    }
    if (!f.path) return usage(stderr), 2;
    char list[512];
    if (strlen(vars) >= sizeof list) return bob_cli_fail(2, "--vars: too long");
    snprintf(list, sizeof list, "%s", vars);
    for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
        if (f.n == MAX_VARS) return bob_cli_fail(2, "--vars: at most %d parameters", MAX_VARS);
        if (strlen(tok) >= sizeof f.names[0])
            return bob_cli_fail(2, "--vars: '%s' is too long", tok);
        for (int k = 0; k < f.n; k++)
            if (strcmp(f.names[k], tok) == 0)
                return bob_cli_fail(2, "--vars: '%s' is named twice", tok);
        snprintf(f.names[f.n++], sizeof f.names[0], "%s", tok);
    }
    if (f.n == 0) return bob_cli_fail(2, "--vars: no parameter named");
    if (resume && !csv) return bob_cli_fail(2, "--resume needs --csv FILE%s", "");
    char part[BOB_PATH_MAX + 8];
    const char *checkpoint = bob_ens_cli_checkpoint(csv, part, sizeof part);
    const char *outs[3] = {csv, setcsv, checkpoint}, *ins[1] = {f.path};
    int out_st = bob_cli_check_outputs(outs, 3, ins, 1);
    if (out_st) return out_st;
    bob_load_options lo = bob_default_load_options();
    bob_model *m;
    bob_error err = {0};
    bob_status load_st = bob_model_load(f.path, &lo, &m, &err);
    if (load_st != BOB_OK) return bob_cli_fail(load_st, "%s", err.msg);
    if (f.sag_follows) {
        int ks = bob_model_find_param(m, "shock_sag"),
            kx = bob_model_find_param(m, "shock_length_max"),
            kn = bob_model_find_param(m, "shock_length_min");
        if (ks < 0 || kx < 0 || kn < 0 || !isfinite(drawn_eye_distance(m))) {
            fprintf(stderr,
                    "calibrate: %s: --sag-follows-mount needs parameters shock_sag, "
                    "shock_length_max and shock_length_min and a shock whose eyes are on one "
                    "body each\n",
                    f.path);
            bob_model_free(m);
            return 2;
        }
        f.sag0 = m->params[ks].value;
        f.lmax0 = m->params[kx].value;
        f.lmin0 = m->params[kn].value;
    }
    for (int i = 0; i < f.n; i++) {
        int k = bob_model_find_param(m, f.names[i]);
        if (k < 0 || isnan(m->params[k].lower) || isnan(m->params[k].upper)) {
            bob_model_free(m);
            return bob_cli_fail(2, "%s: --vars: needs a bounded parameter '%s'", f.path,
                                f.names[i]);
        }
        cb.x0[i] = m->params[k].value;
        cb.lb[i] = m->params[k].lower;
        cb.ub[i] = m->params[k].upper;
        cb.step[i] = 0.05 * (cb.ub[i] - cb.lb[i]);
    }
    bob_model_free(m);
    /* the combinations: gear (slowest) x origin */
    int gears[2], ng = 0, origins[2], no = 0;
    if (f.gear == 2)
        gears[ng++] = 0, gears[ng++] = 1;
    else
        gears[ng++] = f.gear;
    if (f.theta_origin == 2)
        origins[no++] = 0, origins[no++] = 1;
    else
        origins[no++] = f.theta_origin;
    for (int g = 0; g < ng; g++)
        for (int o = 0; o < no; o++) {
            cb.combo_gear[cb.ncombo] = gears[g];
            cb.combo_origin[cb.ncombo++] = origins[o];
        }
    cb.base = f;
    cb.starts = starts;
    cb.max_evals = max_evals;

    /* the starts on the ensemble driver */
    bob_cli_catch_signals();
    char *sig = bob_ens_cli_signature("calibrate", argc - 1, argv + 1, f.path);
    bob_ens_options eo = {0};
    eo.ntasks = cb.ncombo * starts;
    eo.nvalues = R_CAND + (int)max_evals * (f.n + 1);
    eo.checkpoint = checkpoint;
    eo.resume = resume;
    eo.signature = sig;
    eo.stop = (const volatile int *)&bob_cli_signal;
    eo.label = "calibrate";
    bob_ens_result er;
    bob_status est = bob_ens_run(&eo, start_task, &cb, &er, &err);
    free(sig);
    if (est != BOB_OK) {
        if (bob_ens_rank() == 0) fprintf(stderr, "calibrate: %s\n", err.msg);
        return est;
    }
    if (bob_ens_rank() != 0) return bob_cli_interrupt_status();
    bob_ens_cli_report("calibrate", &er, 0);
    int interrupted = bob_cli_interrupt_status();

    char tmp[BOB_PATH_MAX], settmp[BOB_PATH_MAX];
    FILE *out = csv ? bob_cli_create(csv, tmp, sizeof tmp) : NULL;
    FILE *sf = setcsv ? bob_cli_create(setcsv, settmp, sizeof settmp) : NULL;
    int status = (csv && !out) || (setcsv && !sf) ? BOB_ERR_OUTPUT : 0;
    if (status) {
        if (out) discard(out, tmp);
        if (sf) discard(sf, settmp);
        bob_ens_result_free(&er);
        return status;
    }
    const int multi = cb.ncombo > 1;
    FILE *heads[2] = {out, sf};
    for (int h = 0; h < 2; h++) {
        if (!heads[h]) continue;
        if (multi) fprintf(heads[h], "gear,theta_origin,");
        for (int i = 0; i < f.n; i++) {
            bob_cli_csv_field(heads[h], f.names[i]);
            fputc(',', heads[h]);
        }
    }
    if (out)
        fprintf(out, "cost,mean_mm,amplitude_mm,phase_forcing_deg,phase_crank_deg,power_W,"
                     "steady_mean_mm,steady_amplitude_mm,steady_phase_forcing_deg,steady_power_W,"
                     "mode_Hz,zeta,within_10pct,beyond_extension_mm,beyond_compression_mm\n");
    if (sf) fprintf(sf, "cost\n");
    outcome *res = calloc((size_t)starts, sizeof *res);
    if (!res) {
        if (out) discard(out, tmp);
        if (sf) discard(sf, settmp);
        bob_ens_result_free(&er);
        return bob_cli_fail(5, "out of memory");
    }
    const int nv = er.nvalues;
    for (int c = 0; c < cb.ncombo; c++) {
        fit fc = f;
        fc.gear = cb.combo_gear[c];
        fc.theta_origin = cb.combo_origin[c];
        int nres = 0, done = 0, ncand = 0;
        long evals = 0, outside = 0;
        for (long s = 0; s < starts; s++) {
            long t = c * starts + s;
            if (er.status[t] < 0) continue; /* not run: the run was stopped */
            done++;
            const double *v = &er.values[(size_t)t * nv];
            if (er.status[t] != BOB_OK) continue;
            evals += (long)v[R_EVALS];
            outside += (long)v[R_OUTSIDE];
            ncand += (int)v[R_NCAND];
            if (v[R_VALID] != 1) continue;
            outcome *o = &res[nres];
            memset(o, 0, sizeof *o);
            for (int i = 0; i < f.n; i++)
                o->x[i] = v[R_X + i];
            o->cost = v[R_COST];
            o->proto = metrics_of(&v[R_PROTO]);
            o->steady = metrics_of(&v[R_STEADY]);
            o->freq_hz = v[R_FREQ];
            o->zeta = v[R_ZETA];
            o->leverage = v[R_LEVERAGE];
            o->ok = v[R_WITHIN] != 0;
            o->stroke_known = v[R_STROKE_KNOWN] != 0;
            o->above = v[R_ABOVE];
            o->below = v[R_BELOW];
            /* the same optimum from another start is listed once */
            int dup = 0;
            for (int q = 0; q < nres && !dup; q++) {
                double d = 0;
                for (int i = 0; i < f.n; i++)
                    d = fmax(d, fabs(res[q].x[i] - o->x[i]) / (cb.ub[i] - cb.lb[i]));
                dup = d < 1e-3;
            }
            if (!dup) nres++;
        }
        qsort(res, (size_t)nres, sizeof *res, by_cost);
        printf("# calibrate %s: fixed legs, gear %s, theta origin %s, phase read in %s degrees, "
               "dt %g s, weights %g,%g,%g,%g; %d starts, %ld evaluations",
               f.path, gear_word(fc.gear), origin_word(fc.theta_origin),
               f.phase_forcing ? "forcing" : "crank", f.dt, f.weight[0], f.weight[1], f.weight[2],
               f.weight[3], done, evals);
        if (f.lr_hi > 0) printf("; leverage ratio %g to %g", f.lr_lo, f.lr_hi);
        printf("\n");
        if (interrupted)
            printf("# interrupted by signal %d after %d of %ld starts: the optima so far\n",
                   (int)bob_cli_signal, done, starts);
        printf("# the study: mean -6.61 mm, amplitude 7.61 mm, phase 91 deg, power 10.3 W\n");
        for (int q = 0; q < nres; q++) {
            const outcome *o = &res[q];
            printf("%2d %s", q + 1, o->ok ? "[within 10 %]" : "             ");
            for (int i = 0; i < f.n; i++)
                printf(" %s=%.6g", f.names[i], o->x[i]);
            print_derived(&fc, o->x, stdout);
            char word[64];
            stroke_word(o, word, sizeof word);
            printf("\n   cost %.4g | protocol: mean %.3f mm, ampl. %.3f mm, phase %.1f forcing / "
                   "%.1f crank deg, power %.3f W | steady: mean %.3f, ampl. %.3f, phase %.1f / "
                   "%.1f, power %.3f W | mode %.3f Hz, zeta %.3f | leverage %.3f | stroke %s\n",
                   o->cost, o->proto.mean * 1e3, o->proto.amplitude * 1e3, o->proto.phase_lag_deg,
                   o->proto.phase_lag_crank_deg, o->proto.damper_power, o->steady.mean * 1e3,
                   o->steady.amplitude * 1e3, o->steady.phase_lag_deg,
                   o->steady.phase_lag_crank_deg, o->steady.damper_power, o->freq_hz, o->zeta,
                   o->leverage, word);
            if (o->above > 0 || o->below > 0)
                fprintf(stderr,
                        "calibrate: warning: gear %s, origin %s: optimum %d leaves the shock's "
                        "stroke in the protocol run: %.2f mm beyond full extension, %.2f mm "
                        "beyond full compression (the bumpers hold it)\n",
                        gear_word(fc.gear), origin_word(fc.theta_origin), q + 1, o->above * 1e3,
                        o->below * 1e3);
            if (out) {
                if (multi) fprintf(out, "%s,%s,", gear_word(fc.gear), origin_word(fc.theta_origin));
                for (int i = 0; i < f.n; i++)
                    fprintf(out, "%.9g,", o->x[i]);
                fprintf(
                    out,
                    "%.6g,%.5f,%.5f,%.3f,%.3f,%.5f,%.5f,%.5f,%.3f,%.5f,%.5f,%.5f,%d,%.4f,%.4f\n",
                    o->cost, o->proto.mean * 1e3, o->proto.amplitude * 1e3, o->proto.phase_lag_deg,
                    o->proto.phase_lag_crank_deg, o->proto.damper_power, o->steady.mean * 1e3,
                    o->steady.amplitude * 1e3, o->steady.phase_lag_deg, o->steady.damper_power,
                    o->freq_hz, o->zeta, o->ok, o->above * 1e3, o->below * 1e3);
            }
        }
        if (outside)
            printf("# %ld of %ld evaluations left the shock's stroke (the bumpers held it)\n",
                   outside, evals);
        printf("# candidate set: %d evaluated designs within 10 %% on mean, amplitude and "
               "power%s\n",
               ncand, f.lr_hi > 0 ? " and within the leverage window" : "");
        if (ncand) {
            for (int i = 0; i < f.n; i++) {
                double lo_i = INFINITY, hi_i = -INFINITY;
                for (long s = 0; s < starts; s++) {
                    long t = c * starts + s;
                    if (er.status[t] != BOB_OK) continue;
                    const double *v = &er.values[(size_t)t * nv];
                    for (int k = 0; k < (int)v[R_NCAND]; k++) {
                        double x = v[R_CAND + (size_t)k * (f.n + 1) + i];
                        lo_i = fmin(lo_i, x);
                        hi_i = fmax(hi_i, x);
                    }
                }
                printf("#   %-16s %.6g to %.6g\n", f.names[i], lo_i, hi_i);
            }
        }
        for (long s = 0; sf && s < starts; s++) {
            long t = c * starts + s;
            if (er.status[t] != BOB_OK) continue;
            const double *v = &er.values[(size_t)t * nv];
            for (int k = 0; k < (int)v[R_NCAND]; k++) {
                const double *row = &v[R_CAND + (size_t)k * (f.n + 1)];
                if (multi) fprintf(sf, "%s,%s,", gear_word(fc.gear), origin_word(fc.theta_origin));
                for (int i = 0; i < f.n; i++)
                    fprintf(sf, "%.9g,", row[i]);
                fprintf(sf, "%.6g\n", row[f.n]);
            }
        }
    }
    free(res);
    if (out && bob_cli_commit(out, tmp, csv)) status = BOB_ERR_OUTPUT;
    if (sf) {
        if (status)
            discard(sf, settmp);
        else if (bob_cli_commit(sf, settmp, setcsv))
            status = BOB_ERR_OUTPUT;
    }
    if (!status) bob_ens_cli_finish_checkpoint("calibrate", &er, checkpoint);
    bob_ens_result_free(&er);
    return status ? status : interrupted;
}
