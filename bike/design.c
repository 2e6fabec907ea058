/* bobsim: the bike-design problem (design.h) on the generic NLopt engine (optimize.h).
 *
 * The bike problem. Each evaluation loads the model file with the variables as parameter
 * overrides, sweeps the shock length over its stroke (bob_natural_sweep through
 * bob_bike_sweep, from the sag length outwards so it stays on the assembled branch),
 * checks the joints' orientations at sag against the initial design's, simulates from
 * static equilibrium (bob_simulate) and measures. Constraints are scaled so that 1 means
 * "violated by one tolerance" (see the table in design_constraints below).
 */
#include "nullarg.h"
#include "design.h"

#include "bob_limits.h"
#include "natural.h"
#include "outfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum {
    C_STROKE = 0,
    C_BRANCH,
    C_LEVERAGE_MIN,
    C_LEVERAGE_MAX,
    C_WHEELBASE,
    C_BB_HEIGHT,
    C_SHOCK_SAG,
    C_SHOCK_MOTION,
    C_MASS,
    C_TRAVEL,
    C_REGRESSIVE,
    C_COUNT
};

static const char *const con_names[C_COUNT] = {
    "stroke_assembles", "branch",       "leverage_min",       "leverage_max",
    "wheelbase",        "bb_height",    "shock_at_sag",       "shock_in_motion",
    "suspension_mass",  "wheel_travel", "regressive_leverage"};

static const char *const extra_names[BOB_X_COUNT] = {
    "mean_m",      "amplitude_m", "phase_deg",     "suspension_mass_kg",
    "wheelbase_m", "bb_height_m", "s_eq_m",        "leverage",
    "s_min_m",     "s_max_m",     "anti_squat_pct"};

#define STROKE_SCALE BOB_DESIGN_STROKE_SCALE /* m: the shock constraints in units of 10 mm */
#define MAX_SIGNS 64

/* One orientation of the branch signature: sign of cross(u - p, v - p) at sag. */
typedef struct orient {
    int p, u, v;
    int sign;
} orient;

struct bob_design {
    char path[512];     /* the snapshot the evaluations load */
    char original[512]; /* the model file given */
    char *source;       /* its text, as read at creation */
    bob_design_options o;
    const bob_backend_ops *backend;
    bob_opt_problem prob;
    int param[BOB_OPT_MAX_VARS]; /* the variables' parameter indices */
    int con_used[C_COUNT];       /* which constraints apply, by C_* index */
    int con_index[C_COUNT];      /* their index in prob.cons */
    int mass_body[32];           /* the suspension-link bodies (indices) */
    int nmass;
    double wheelbase0;             /* m: the initial design's, at sag */
    double bb0;                    /* m: its bottom-bracket height at sag */
    double mass0;                  /* kg: its suspension-link mass */
    double travel0;                /* m: its rear-wheel travel over the stroke */
    double lever_lo0, lever_hi0;   /* its leverage ratio's range over the stroke */
    int regressive0;               /* its leverage ratio already rises with travel somewhere */
    double lever_sign;             /* sign of its leverage ratio at sag (+-1) */
    double stroke_min, stroke_max; /* m: the shock's eye-to-eye range */
    orient signs[MAX_SIGNS];       /* its branch signature */
    int nsigns;
};

/* A message about the working copy, told about the model file instead. */
static void message_of(const bob_design *d, const char *msg, char *out, size_t size)
{
    size_t n = strlen(d->path);
    const char *at = n ? strstr(msg, d->path) : NULL;
    if (at)
        snprintf(out, size, "%.*s%s%s", (int)(at - msg), msg, d->original, at + n);
    else
        snprintf(out, size, "%s", msg);
}

bob_design_options bob_default_design_options(void)
{
    bob_design_options o = {0};
    o.hold_driver = -1;
    o.gear_angles = -1;
    o.theta_origin = -1;
    o.cadence_rpm = o.torque = o.grade_percent = NAN;
    o.backend = "natural";
    o.dt = bob_default_run_options().dt; /* the project's converged default */
    o.revolutions = 4;
    o.steady = 1;
    o.geometry_tol = 0.010;
    o.mass_tol = 0.03;
    o.travel_tol = 0.05;
    o.lever_tol = 0.25;
    o.stroke_min = o.stroke_max = NAN;
    o.sweep_points = 21;
    return o;
}

static double cross3(const double *pos, int p, int u, int v)
{
    double ax = pos[2 * u] - pos[2 * p], ay = pos[2 * u + 1] - pos[2 * p + 1];
    double bx = pos[2 * v] - pos[2 * p], by = pos[2 * v + 1] - pos[2 * p + 1];
    double la = hypot(ax, ay), lb = hypot(bx, by);
    return la > 0 && lb > 0 ? (ax * by - ay * bx) / (la * lb) : 0.0;
}

/* The branch signature: for every two bodies sharing a point p, the orientation of
 * (another point of the first, another point of the second) seen from p, where it is
 * clearly non-zero (|sin| > 0.1) in the initial design. */
static void branch_signature(bob_design *d, const bob_model *m, const double *pos)
{
    d->nsigns = 0;
    for (int b1 = 0; b1 < m->nbodies; b1++)
        for (int b2 = b1 + 1; b2 < m->nbodies; b2++)
            for (int i = 0; i < m->bodies[b1].npoints; i++)
                for (int j = 0; j < m->bodies[b2].npoints; j++) {
                    int p = m->bodies[b1].point[i];
                    if (p != m->bodies[b2].point[j]) continue;
                    int u = m->bodies[b1].point[i == 0 ? 1 : 0];
                    int v = m->bodies[b2].point[j == 0 ? 1 : 0];
                    double c = cross3(pos, p, u, v);
                    if (fabs(c) > 0.1 && d->nsigns < MAX_SIGNS)
                        d->signs[d->nsigns++] = (orient){p, u, v, c > 0 ? 1 : -1};
                }
}

static int branch_mismatches(const bob_design *d, const double *pos)
{
    int bad = 0;
    for (int k = 0; k < d->nsigns; k++) {
        double c = cross3(pos, d->signs[k].p, d->signs[k].u, d->signs[k].v);
        if (c * d->signs[k].sign <= 0) bad++;
    }
    return bad;
}

static double suspension_mass(const bob_design *d, const bob_model *m)
{
    double mass = 0;
    for (int k = 0; k < d->nmass; k++)
        mass += m->bodies[d->mass_body[k]].mass;
    return mass;
}

static bob_status load_design(const bob_design *d, const double *x, bob_model **m, bob_error *err)
{
    bob_override ov[BOB_OPT_MAX_VARS + 32];
    int n = 0;
    for (int i = 0; i < d->o.nfixed && i < 32; i++)
        ov[n++] = d->o.fixed[i];
    for (int i = 0; i < d->prob.nvars; i++)
        ov[n++] = (bob_override){d->prob.var_names[i], x[i]};
    bob_load_options lo = bob_default_load_options();
    lo.overrides = ov;
    lo.noverrides = n;
    lo.hold_driver = d->o.hold_driver;
    lo.gear_angles = d->o.gear_angles;
    lo.theta_origin = d->o.theta_origin;
    bob_status st = bob_model_load(d->path, &lo, m, err);
    if (st == BOB_OK)
        st = bob_model_set_operating(*m, d->o.cadence_rpm, d->o.torque, d->o.grade_percent, err);
    if (st != BOB_OK && *m) {
        bob_model_free(*m);
        *m = NULL;
    }
    return st;
}

static void set_con(const bob_design *d, bob_opt_eval *e, int c, double v)
{
    if (d->con_used[c]) e->cons[d->con_index[c]] = v;
}

/* Geometry at sag from positions: wheelbase, BB height. */
static void sag_geometry(const bob_model *m, const bob_bike_refs *r, const double *pos,
                         double *wheelbase, double *bb)
{
    *wheelbase = r->front_hub >= 0 && r->rear_hub >= 0
                     ? hypot(pos[2 * r->front_hub] - pos[2 * r->rear_hub],
                             pos[2 * r->front_hub + 1] - pos[2 * r->rear_hub + 1])
                     : NAN;
    *bb = r->bb >= 0 ? pos[2 * r->bb + 1] : NAN;
    (void)m;
}

/* The stroke sweep's findings: leverage ratio range (signed as at the initial design's
 * sag, between neighbouring sweep positions) and the wheel's travel over the stroke. */
typedef struct stroke_scan {
    double lo, hi; /* - */
    double rise;   /* -: largest rise of the leverage ratio with travel between neighbours */
    double travel; /* m, NAN when an end does not assemble */
    double miss_lo, miss_hi; /* m: the shortest and longest shock lengths of the sweep that
                                did not assemble (NAN when all did) */
} stroke_scan;

/* Sweeps the shock over the stroke; returns the positions that assembled. The leverage
 * ratio is exact at each position (the sweep's tangent), so a toggle between positions
 * still shows as the ratio running off towards it. */
static int scan_stroke(const bob_design *d, const bob_model *m, const bob_bike_refs *r,
                       stroke_scan *out, bob_error *err)
{
    int n = d->o.sweep_points;
    size_t np = 2 * (size_t)m->npoints;
    double s[256], travel[256];
    int ok[256];
    double *pos = malloc(sizeof *pos * np * (size_t)n), *rates = malloc(sizeof *rates * np * n),
           *work = malloc(sizeof *work * np);
    out->lo = INFINITY;
    out->hi = -INFINITY;
    out->rise = -INFINITY;
    out->travel = NAN;
    out->miss_lo = out->miss_hi = NAN;
    if (n < 2 || n > 256) {
        free(pos), free(rates), free(work);
        bob_error_set(err, m, NULL, "optimize: 2 to 256 sweep points");
        return 0;
    }
    if (!pos || !rates || !work) {
        free(pos), free(rates), free(work);
        bob_error_set(err, m, NULL, "optimize: out of memory");
        return 0;
    }
    for (int k = 0; k < n; k++)
        s[k] = d->stroke_min + (d->stroke_max - d->stroke_min) * k / (n - 1);
    int done = bob_bike_sweep(m, r, s, n, travel, ok, pos, rates, err);
    double prev = NAN;
    for (int k = 0; k < n; k++) {
        if (!ok[k]) {
            prev = NAN;
            if (isnan(out->miss_lo)) out->miss_lo = s[k];
            out->miss_hi = s[k];
            continue;
        }
        double lr = d->lever_sign * bob_bike_rate(m, r, &pos[(size_t)k * np],
                                                  &rates[(size_t)k * np], r->rear_hub, work);
        out->lo = fmin(out->lo, lr);
        out->hi = fmax(out->hi, lr);
        /* s ascends, so the travel descends: prev (more travel) - lr is the rise */
        if (!isnan(prev)) out->rise = fmax(out->rise, prev - lr);
        prev = lr;
    }
    if (ok[0] && ok[n - 1]) out->travel = fabs(travel[n - 1] - travel[0]);
    free(pos), free(rates), free(work);
    return done;
}

static bob_status design_evaluate(void *ctx, const double *x, bob_opt_eval *e)
{
    bob_design *d = ctx;
    bob_error err = {{0}};
    bob_model *m = NULL;
    for (int k = 0; k < BOB_X_COUNT; k++)
        e->extra[k] = NAN;
    bob_status st = load_design(d, x, &m, &err);
    if (st != BOB_OK) {
        e->status = st;
        e->failure_degree = 2;
        message_of(d, err.msg, e->msg, sizeof e->msg);
        return st;
    }
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    e->extra[BOB_X_MASS] = suspension_mass(d, m);
    /* the stroke sweep */
    if (d->con_used[C_STROKE]) {
        stroke_scan sc;
        int n = d->o.sweep_points, done = scan_stroke(d, m, &r, &sc, &err);
        /* the share of the sweep's shock lengths that do not assemble: a stroke that
         * assembles only in part is infeasible, and the message says where */
        set_con(d, e, C_STROKE, (double)(n - done) / n);
        if (done > 0 && done < n)
            snprintf(e->msg, sizeof e->msg,
                     "stroke_assembles: the linkage does not assemble at %d of %d shock lengths "
                     "of the stroke [%.4g, %.4g] m (from %.4g to %.4g m)",
                     n - done, n, d->stroke_min, d->stroke_max, sc.miss_lo, sc.miss_hi);
        if (d->con_used[C_TRAVEL])
            set_con(d, e, C_TRAVEL,
                    isfinite(sc.travel)
                        ? (fabs(sc.travel / d->travel0 - 1) - d->o.travel_tol) / d->o.travel_tol
                        : 1.0);
        /* no regressive section (the ratio rising with travel) beyond 2 % of it */
        if (d->con_used[C_REGRESSIVE])
            set_con(d, e, C_REGRESSIVE,
                    isfinite(sc.rise) ? sc.rise / (0.02 * d->lever_lo0) - 1 : 1.0);
        /* the leverage ratio's range within lever_tol of the initial design's range */
        double band = d->o.lever_tol;
        set_con(d, e, C_LEVERAGE_MIN,
                isfinite(sc.lo) ? (d->lever_lo0 * (1 - band) - sc.lo) / (band * d->lever_lo0)
                                : 1.0);
        set_con(d, e, C_LEVERAGE_MAX,
                isfinite(sc.hi) ? (sc.hi - d->lever_hi0 * (1 + band)) / (band * d->lever_hi0)
                                : 1.0);
        if (done == 0) {
            e->status = BOB_ERR_ASSEMBLY;
            e->failure_degree = 1;
            message_of(d, err.msg, e->msg, sizeof e->msg);
            bob_model_free(m);
            return e->status;
        }
    }
    if (d->o.screen) { /* infeasible already: no run (see design.h) */
        set_con(d, e, C_MASS,
                (fabs(e->extra[BOB_X_MASS] / d->mass0 - 1) - d->o.mass_tol) / d->o.mass_tol);
        static const int before[] = {C_STROKE, C_LEVERAGE_MIN, C_LEVERAGE_MAX,
                                     C_TRAVEL, C_REGRESSIVE,   C_MASS};
        int violated = -1;
        for (size_t k = 0; k < sizeof before / sizeof before[0] && violated < 0; k++)
            if (d->con_used[before[k]] && e->cons[d->con_index[before[k]]] > 1e-6)
                violated = before[k];
        if (violated >= 0) {
            static const int after[] = {C_BRANCH, C_WHEELBASE, C_BB_HEIGHT, C_SHOCK_SAG,
                                        C_SHOCK_MOTION};
            for (size_t k = 0; k < sizeof after / sizeof after[0]; k++)
                set_con(d, e, after[k], NAN);
            e->objective = NAN;
            snprintf(e->msg, sizeof e->msg, "screened: %s violated before the run",
                     con_names[violated]);
            bob_model_free(m);
            e->status = BOB_OK;
            return BOB_OK;
        }
    }
    /* the simulation, from static equilibrium */
    bob_run_options ro = bob_default_run_options();
    ro.backend = d->backend;
    ro.dt = d->o.dt;
    ro.revolutions = d->o.revolutions;
    ro.steady = d->o.steady;
    bob_run run;
    st = bob_simulate(m, &ro, &run, &err);
    if (st != BOB_OK) {
        e->status = st;
        e->failure_degree = st == BOB_ERR_DIVERGED ? 0.5 : 1;
        message_of(d, err.msg, e->msg, sizeof e->msg);
        bob_model_free(m);
        return st;
    }
    e->objective = run.metrics.damper_power;
    e->extra[BOB_X_MEAN] = run.metrics.mean;
    e->extra[BOB_X_AMPLITUDE] = run.metrics.amplitude;
    e->extra[BOB_X_PHASE] = run.metrics.phase_lag_deg;
    e->extra[BOB_X_S_EQ] = run.s_eq;
    double smin = INFINITY, smax = -INFINITY;
    for (int i = 0; i < run.nsamples; i++) {
        smin = fmin(smin, run.samples[i].s);
        smax = fmax(smax, run.samples[i].s);
    }
    e->extra[BOB_X_S_MIN] = smin;
    e->extra[BOB_X_S_MAX] = smax;
    double wb, bb;
    sag_geometry(m, &r, run.equilibrium.pos, &wb, &bb);
    e->extra[BOB_X_WHEELBASE] = wb;
    e->extra[BOB_X_BB_HEIGHT] = bb;
    set_con(d, e, C_BRANCH, branch_mismatches(d, run.equilibrium.pos));
    double tol = d->o.geometry_tol;
    set_con(d, e, C_WHEELBASE, (fabs(wb - d->wheelbase0) - tol) / tol);
    set_con(d, e, C_BB_HEIGHT, (fabs(bb - d->bb0) - tol) / tol);
    set_con(d, e, C_SHOCK_SAG,
            fmax(d->stroke_min - run.s_eq, run.s_eq - d->stroke_max) / STROKE_SCALE);
    set_con(d, e, C_SHOCK_MOTION, fmax(d->stroke_min - smin, smax - d->stroke_max) / STROKE_SCALE);
    set_con(d, e, C_MASS,
            (fabs(e->extra[BOB_X_MASS] / d->mass0 - 1) - d->o.mass_tol) / d->o.mass_tol);
    if (d->con_used[C_LEVERAGE_MIN] || d->con_used[C_LEVERAGE_MAX]) {
        double lr;
        if (bob_bike_leverage(m, &r, run.s_eq, 1e-4, &lr, NULL, &err) == BOB_OK)
            e->extra[BOB_X_LEVERAGE] = lr;
    }
    /* anti-squat at sag: the kinematics at the static shock length, +-0.1 mm about it */
    bob_bike_kin kin[3];
    if (bob_bike_kinematics(m, run.s_eq - 1e-4, run.s_eq + 1e-4, 3, kin, &err) == 3)
        e->extra[BOB_X_ANTI_SQUAT] = kin[1].anti_squat;
    bob_run_free(&run);
    bob_model_free(m);
    e->status = BOB_OK;
    return BOB_OK;
}

/* Splits a comma-separated list into names, calling fn for each; stops on nonzero. */
static int for_each_name(const char *list, int (*fn)(void *, const char *), void *data)
{
    char name[BOB_NAME_MAX];
    const char *p = list;
    while (*p) {
        const char *q = strchr(p, ',');
        size_t len = q ? (size_t)(q - p) : strlen(p);
        if (len == 0 || len >= sizeof name) return -1;
        memcpy(name, p, len);
        name[len] = 0;
        int rc = fn(data, name);
        if (rc) return rc;
        p += len + (q ? 1 : 0);
        if (q && !*p) return -1;
    }
    return 0;
}

typedef struct pick {
    bob_design *d;
    const bob_model *m;
    bob_error *err;
} pick;

static int add_var(void *data, const char *name)
{
    pick *pk = data;
    bob_design *d = pk->d;
    int k = bob_model_find_param(pk->m, name);
    if (k < 0) {
        bob_error_set(pk->err, pk->m, NULL, "optimize: no parameter '%s'", name);
        return 1;
    }
    const bob_param *par = &pk->m->params[k];
    if (isnan(par->lower) || isnan(par->upper) || !(par->lower < par->upper)) {
        bob_error_set(pk->err, pk->m, &par->src,
                      "optimize: parameter '%s' needs min < max to be a design variable", name);
        return 1;
    }
    if (d->prob.nvars == BOB_OPT_MAX_VARS) {
        bob_error_set(pk->err, pk->m, NULL, "optimize: more than %d design variables",
                      BOB_OPT_MAX_VARS);
        return 1;
    }
    for (int i = 0; i < d->prob.nvars; i++)
        if (d->param[i] == k) {
            bob_error_set(pk->err, pk->m, NULL, "optimize: variable '%s' given twice", name);
            return 1;
        }
    for (int i = 0; i < d->o.nfixed; i++)
        if (strcmp(d->o.fixed[i].name, par->name) == 0) {
            bob_error_set(pk->err, pk->m, NULL,
                          "optimize: '%s' is a design variable and cannot also be set with "
                          "--param",
                          par->name);
            return 1;
        }
    int i = d->prob.nvars++;
    d->param[i] = k;
    snprintf(d->prob.var_names[i], BOB_NAME_MAX, "%s", par->name);
    d->prob.x0[i] = par->value;
    d->prob.lower[i] = par->lower;
    d->prob.upper[i] = par->upper;
    return 0;
}

static int add_mass_body(void *data, const char *name)
{
    pick *pk = data;
    int b = bob_model_find_body(pk->m, name);
    if (b < 0) {
        if (pk->d->o.mass_bodies) { /* given by the user: must exist */
            bob_error_set(pk->err, pk->m, NULL, "optimize: no body '%s'", name);
            return 1;
        }
        return 0;
    }
    if (pk->d->nmass < (int)(sizeof pk->d->mass_body / sizeof pk->d->mass_body[0]))
        pk->d->mass_body[pk->d->nmass++] = b;
    return 0;
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 14, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (len + 1 < cap) break;
        char *grown = realloc(buf, cap * 2);
        if (!grown) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = grown;
        cap *= 2;
    }
    if (buf) buf[len] = 0;
    if (ferror(f)) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

/* The evaluations load a private copy of the model file, so that editing the file
 * during a run changes nothing; d->path becomes the copy's name. */
static bob_status write_snapshot(bob_design *d, bob_error *err)
{
    const char *dir = getenv("TMPDIR");
    char name[512];
    snprintf(name, sizeof name, "%s/bobsim_design_XXXXXX.yaml", dir && dir[0] ? dir : "/tmp");
    int fd = mkstemps(name, 5);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        if (fd >= 0) close(fd);
        bob_error_set(err, NULL, NULL, "%s: cannot write a working copy: %s", name,
                      strerror(errno));
        return BOB_ERR_INTERNAL;
    }
    int bad = fputs(d->source, f) < 0;
    bad |= fclose(f) != 0;
    if (bad) {
        remove(name);
        bob_error_set(err, NULL, NULL, "%s: cannot write a working copy", name);
        return BOB_ERR_INTERNAL;
    }
    snprintf(d->path, sizeof d->path, "%s", name);
    return BOB_OK;
}

bob_status bob_design_create(const char *path, const bob_design_options *o, bob_design **out,
                             bob_error *err)
{
    if (out) *out = NULL;
    if (!path) return bob_null_arg(err, "bob_design_create", "path");
    if (!o) return bob_null_arg(err, "bob_design_create", "o");
    if (!out) return bob_null_arg(err, "bob_design_create", "out");
    *out = NULL;
    if (!(o->dt > 0 && o->dt <= 0.1) || o->revolutions < 1 || o->revolutions > 1000 ||
        !(o->geometry_tol > 0) || !(o->mass_tol > 0) || o->sweep_points < 3 ||
        o->sweep_points > 256) {
        bob_error_set(err, NULL, NULL,
                      "optimize: bad design options (dt in (0, 0.1] s, revolutions 1-1000, "
                      "tolerances > 0, sweep points 3-256)");
        return BOB_ERR_INPUT;
    }
    const bob_backend_ops *be = bob_backend_find(o->backend ? o->backend : "natural");
    if (!be) {
        bob_error_set(err, NULL, NULL, "optimize: unknown backend '%s'", o->backend);
        return BOB_ERR_INPUT;
    }
    bob_design *d = calloc(1, sizeof *d);
    if (!d) {
        bob_error_set(err, NULL, NULL, "optimize: out of memory");
        return BOB_ERR_INTERNAL;
    }
    d->o = *o;
    d->backend = be;
    snprintf(d->path, sizeof d->path, "%s", path);
    snprintf(d->original, sizeof d->original, "%s", path);
    bob_model *m = NULL;
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = o->hold_driver;
    lo.gear_angles = o->gear_angles;
    lo.theta_origin = o->theta_origin;
    lo.overrides = o->fixed;
    lo.noverrides = o->nfixed > 32 ? 32 : o->nfixed;
    bob_status st = bob_model_load(path, &lo, &m, err);
    if (st == BOB_OK)
        st = bob_model_set_operating(m, o->cadence_rpm, o->torque, o->grade_percent, err);
    if (st != BOB_OK) goto fail;
    d->source = read_text(path);
    if (!d->source) {
        bob_error_set(err, m, NULL, "cannot read the model file: %s", strerror(errno));
        st = BOB_ERR_INPUT;
        goto fail;
    }
    if (write_snapshot(d, err) != BOB_OK) {
        st = BOB_ERR_INTERNAL;
        goto fail;
    }
    pick pk = {d, m, err};
    if (o->vars) {
        if (for_each_name(o->vars, add_var, &pk) != 0) {
            if (!err->msg[0])
                bob_error_set(err, m, NULL, "optimize: bad variable list '%s'", o->vars);
            st = BOB_ERR_INPUT;
            goto fail;
        }
    } else {
        for (int k = 0; k < m->nparams; k++)
            if (m->params[k].design && add_var(&pk, m->params[k].name)) {
                st = BOB_ERR_INPUT;
                goto fail;
            }
    }
    if (d->prob.nvars == 0) {
        bob_error_set(err, m, NULL,
                      "optimize: the model marks no design variable: give parameters "
                      "`design: true` (with min and max) in the file, or name them with --vars");
        st = BOB_ERR_INPUT;
        goto fail;
    }
    /* a free-running model (a chain constraint, no driver): its autonomous steady state at
     * the model's grade and torque, the cadence an outcome */
    int free_running = !m->ndrivers && bob_model_free_running(m);
    if (free_running && !o->steady) {
        bob_error_set(err, m, NULL,
                      "optimize: a free-running model is evaluated at its periodic steady "
                      "state (no --protocol: its crank has no prescribed revolutions)");
        st = BOB_ERR_INPUT;
        goto fail;
    }
    if ((!m->ndrivers && !free_running) || m->shock < 0) {
        bob_error_set(err, m, NULL,
                      "optimize: the objective (damper power per crank revolution) needs a "
                      "driver and a shock");
        st = BOB_ERR_INPUT;
        goto fail;
    }
    if (m->ndrivers && m->drivers[0].speed > 0) { /* each evaluation's run within the step limit */
        double per = ceil(2 * M_PI / m->drivers[0].speed / o->dt - 1e-9);
        if (!(o->dt >= BOB_MIN_DT) || !(per * o->revolutions <= (double)BOB_MAX_STEPS)) {
            bob_error_set(err, m, NULL,
                          "optimize: each evaluation would take %.3g steps (dt %g s, %d "
                          "revolutions; the limits are dt >= %g s and %ld steps)",
                          per * o->revolutions, o->dt, o->revolutions, BOB_MIN_DT, BOB_MAX_STEPS);
            st = BOB_ERR_INPUT;
            goto fail;
        }
    }
    const char *mass_list =
        o->mass_bodies ? o->mass_bodies : "rear_triangle,chain_stay,rocker,swing_arm";
    if (for_each_name(mass_list, add_mass_body, &pk) != 0) {
        if (!err->msg[0]) bob_error_set(err, m, NULL, "optimize: bad body list '%s'", mass_list);
        st = BOB_ERR_INPUT;
        goto fail;
    }
    /* the stroke */
    d->stroke_min = o->stroke_min;
    d->stroke_max = o->stroke_max;
    int kmin = bob_model_find_param(m, "shock_length_min"),
        kmax = bob_model_find_param(m, "shock_length_max");
    if (isnan(d->stroke_min) && kmin >= 0) d->stroke_min = m->params[kmin].value;
    if (isnan(d->stroke_max) && kmax >= 0) d->stroke_max = m->params[kmax].value;
    if (m->shock >= 0) { /* else the shock's own range, where its bumpers act */
        const bob_spring *sp = &m->springs[m->shock];
        if (isnan(d->stroke_min) && sp->length_min > 0) d->stroke_min = sp->length_min;
        if (isnan(d->stroke_max) && sp->length_max > 0) d->stroke_max = sp->length_max;
    }
    int have_stroke = isfinite(d->stroke_min) && isfinite(d->stroke_max);
    if (have_stroke && !(0 < d->stroke_min && d->stroke_min < d->stroke_max)) {
        bob_error_set(err, m, NULL, "optimize: the stroke [%g, %g] m is empty", d->stroke_min,
                      d->stroke_max);
        st = BOB_ERR_INPUT;
        goto fail;
    }
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    /* the initial design's reference quantities, at static equilibrium */
    bob_initial init = {0};
    st = bob_natural_equilibrium(m, &init, err);
    if (st != BOB_OK) goto fail;
    sag_geometry(m, &r, init.pos, &d->wheelbase0, &d->bb0);
    branch_signature(d, m, init.pos);
    double s_eq, rate;
    bob_spring_state(m, m->shock, init.pos, init.vel, &s_eq, &rate);
    bob_initial_free(&init);
    d->mass0 = suspension_mass(d, m);
    int have_lever = 0;
    if (r.shock_q >= 0 && r.rear_hub >= 0) {
        double lr;
        bob_bike_refs rr = r;
        if (bob_bike_leverage(m, &rr, s_eq, 1e-4, &lr, NULL, err) == BOB_OK && lr != 0) {
            d->lever_sign = lr > 0 ? 1 : -1;
            have_lever = 1;
        }
    }
    d->travel0 = NAN;
    /* the leverage, travel and regressive constraints compare with the initial design's
     * stroke: only when it assembles over the whole stroke with one sign of the ratio.
     * Whether a design assembles over the stroke is checked whatever the initial design
     * does: one that assembles only in part is infeasible (the initial design too). */
    int sweepable = have_stroke && r.shock_q >= 0 && r.rear_hub >= 0;
    if (have_stroke && have_lever) {
        stroke_scan sc;
        if (scan_stroke(d, m, &r, &sc, err) == d->o.sweep_points && sc.lo > 0) {
            d->travel0 = sc.travel;
            d->lever_lo0 = sc.lo;
            d->lever_hi0 = sc.hi;
            d->regressive0 = sc.rise / (0.02 * sc.lo) - 1 > 0;
        } else {
            have_lever = 0;
        }
    }
    err->msg[0] = 0;
    int use[C_COUNT] = {0};
    use[C_STROKE] = sweepable;
    use[C_LEVERAGE_MIN] = use[C_LEVERAGE_MAX] = have_stroke && have_lever;
    use[C_BRANCH] = d->nsigns > 0;
    use[C_WHEELBASE] = isfinite(d->wheelbase0);
    use[C_BB_HEIGHT] = isfinite(d->bb0);
    use[C_SHOCK_SAG] = use[C_SHOCK_MOTION] = have_stroke;
    use[C_MASS] = d->nmass > 0 && d->mass0 > 0;
    use[C_TRAVEL] = use[C_LEVERAGE_MIN] && d->travel0 > 0;
    use[C_REGRESSIVE] = use[C_LEVERAGE_MIN] && d->travel0 > 0 && !d->regressive0;
    for (int c = 0; c < C_COUNT; c++) {
        d->con_used[c] = use[c];
        if (!use[c]) continue;
        d->con_index[c] = d->prob.ncons;
        snprintf(d->prob.con_names[d->prob.ncons++], BOB_NAME_MAX, "%s", con_names[c]);
    }
    d->prob.nextra = BOB_X_COUNT;
    for (int k = 0; k < BOB_X_COUNT; k++)
        snprintf(d->prob.extra_names[k], BOB_NAME_MAX, "%s", extra_names[k]);
    d->prob.evaluate = design_evaluate;
    d->prob.ctx = d;
    bob_model_free(m);
    *out = d;
    return BOB_OK;
fail:
    bob_model_free(m);
    bob_design_free(d);
    return st;
}

void bob_design_free(bob_design *d)
{
    if (!d) return;
    if (strcmp(d->path, d->original) != 0) remove(d->path);
    free(d->source);
    free(d);
}

const bob_opt_problem *bob_design_problem(const bob_design *d)
{
    if (!d) return NULL;
    return &d->prob;
}

/* Start of line `line` (1-based) in text, NULL past the end. */
static const char *line_start(const char *text, int line)
{
    const char *p = text;
    for (int l = 1; l < line && p; l++) {
        p = strchr(p, '\n');
        if (p) p++;
    }
    return p;
}

static bob_status design_write(const bob_design *d, const double *x, const char *path,
                               const char *comment, bob_error *err)
{
    bob_model *m = NULL;
    bob_status st = load_design(d, x, &m, err);
    if (st != BOB_OK) return st;
    /* the edits: for each variable, the span of its value's number in the source */
    struct edit {
        size_t at, len;
        char text[128];
    } ed[BOB_OPT_MAX_VARS + 32];
    int ne = 0, nfixed = d->o.nfixed > 32 ? 32 : d->o.nfixed;
    for (int i = 0; i < d->prob.nvars + nfixed; i++) {
        int at = i < d->prob.nvars ? d->param[i]
                                   : bob_model_find_param(m, d->o.fixed[i - d->prob.nvars].name);
        double value = i < d->prob.nvars ? x[i] : d->o.fixed[i - d->prob.nvars].value;
        if (at < 0) continue;
        const bob_param *par = &m->params[at];
        const char *ls = line_start(d->source, par->src.line);
        const char *v = ls ? strstr(ls, "value") : NULL;
        /* the key must be within the parameter's mapping: before the next parameter */
        const char *lim = ls ? line_start(d->source, par->src.line + 4) : NULL;
        if (v && lim && v > lim) v = NULL;
        if (v) {
            v += 5;
            while (*v == ' ' || *v == '\t')
                v++;
            if (*v == ':') {
                v++;
                while (*v == ' ' || *v == '\t')
                    v++;
            } else {
                v = NULL;
            }
        }
        if (!v) {
            bob_error_set(err, m, &par->src, "cannot find the value of '%s' to rewrite", par->name);
            bob_model_free(m);
            return BOB_ERR_INPUT;
        }
        size_t len = strcspn(v, ",} \t\r\n#");
        struct edit *e = &ed[ne++];
        e->at = (size_t)(v - d->source);
        e->len = len;
        snprintf(e->text, sizeof e->text, "%.9g", value);
    }
    /* the optimum gets its own name: the top-level `name:` line, when the file has one */
    for (const char *ln = d->source; ln && *ln && ne < BOB_OPT_MAX_VARS + 32;) {
        if (strncmp(ln, "name:", 5) == 0) {
            const char *v = ln + 5;
            while (*v == ' ' || *v == '\t')
                v++;
            struct edit *e = &ed[ne++];
            e->at = (size_t)(v - d->source);
            e->len = strcspn(v, "\r\n#");
            while (e->len > 0 && (v[e->len - 1] == ' ' || v[e->len - 1] == '\t'))
                e->len--;
            snprintf(e->text, sizeof e->text, "%.*s optimum", (int)(e->len < 100 ? e->len : 100),
                     v);
            break;
        }
        ln = strchr(ln, '\n');
        if (ln) ln++;
    }
    bob_model_free(m);
    /* apply in source order */
    for (int i = 1; i < ne; i++)
        for (int j = i; j > 0 && ed[j].at < ed[j - 1].at; j--) {
            struct edit t = ed[j];
            ed[j] = ed[j - 1];
            ed[j - 1] = t;
        }
    char tmp[BOB_PATH_MAX], why[BOB_MSG_MAX];
    FILE *f = bob_outfile_create(path, tmp, why, sizeof why);
    if (!f) {
        bob_error_set(err, NULL, NULL, "%s", why);
        return BOB_ERR_OUTPUT;
    }
    if (comment) {
        for (const char *c = comment; *c;) {
            size_t len = strcspn(c, "\n");
            fprintf(f, "# %.*s\n", (int)len, c);
            c += len + (c[len] == '\n');
        }
    }
    size_t pos = 0;
    for (int i = 0; i < ne; i++) {
        fwrite(d->source + pos, 1, ed[i].at - pos, f);
        fputs(ed[i].text, f);
        pos = ed[i].at + ed[i].len;
    }
    fputs(d->source + pos, f);
    if (bob_outfile_commit(f, tmp, path, why, sizeof why) != 0) {
        bob_error_set(err, NULL, NULL, "%s", why);
        return BOB_ERR_OUTPUT;
    }
    /* it must load again, with the new values */
    bob_load_options lo = bob_default_load_options();
    st = bob_model_load(path, &lo, &m, err);
    if (st != BOB_OK) return st;
    for (int i = 0; i < d->prob.nvars; i++) {
        int k = bob_model_find_param(m, d->prob.var_names[i]);
        if (k < 0 || fabs(m->params[k].value - x[i]) > 1e-8 * fmax(1, fabs(x[i]))) {
            bob_error_set(err, m, NULL, "%s: parameter '%s' did not read back as %.9g", path,
                          d->prob.var_names[i], x[i]);
            bob_model_free(m);
            return BOB_ERR_INTERNAL;
        }
    }
    bob_model_free(m);
    return BOB_OK;
}

bob_status bob_design_write(const bob_design *d, const double *x, const char *path,
                            const char *comment, bob_error *err)
{
    if (!d) return bob_null_arg(err, "bob_design_write", "d");
    if (!x) return bob_null_arg(err, "bob_design_write", "x");
    if (!path) return bob_null_arg(err, "bob_design_write", "path");
    bob_status st = design_write(d, x, path, comment, err);
    if (st != BOB_OK) {
        char msg[BOB_MSG_MAX];
        message_of(d, err->msg, msg, sizeof msg);
        snprintf(err->msg, sizeof err->msg, "%s", msg);
    }
    return st;
}
