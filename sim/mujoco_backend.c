/* bobsim: the MuJoCo backend.
 *
 * Tree. MuJoCo works in generalized coordinates on a kinematic tree, so the model's
 * bodies are arranged in one: every wheel is a root body with its frame at the hub, a
 * slide joint along x and a hinge about z (no slide in y: the hub stays at its rolling
 * height exactly, by construction); then every body sliding on the ground (a slider
 * whose guide is the ground) is a root with one slide joint along the guide's line and no
 * hinge; a body carrying a fixed point that is not yet in the tree becomes a root with a
 * hinge at that point; any group of bodies left becomes a root at its heaviest body with
 * slides along x and y and a hinge about z. From the roots the tree grows breadth-first:
 * a body sharing a point with a body already in it becomes its child, joined by a hinge
 * about z at the shared point.
 *
 * Sliders. A slider between two bodies is a tree edge: a slide joint along the guide's
 * line and no hinge, so the point stays on the line and the body keeps its angle on the
 * guide exactly, by construction. The joint is symmetric (the guide translates along the
 * same axis relative to the body), so either body may be the parent; whenever a body is
 * placed in the tree, every body joined to it through a chain of sliders is placed at
 * once as slide children (before any hinge child), so a slider is a tree edge unless it
 * closes a loop of sliders and roots: two sliders of one body on the ground (the
 * carriage on two rails), a closed chain of sliders, a wheel sliding on the ground or a
 * chain of sliders between two wheels. Such a slider is refused: MuJoCo has no
 * point-on-line equality, and a loop made of the slider's own constraints (an auxiliary
 * body on a slide plus a connect and a tendon equality) would add a small mass of its
 * own; the natural and the ODE backends take these models. The slider-crank's piston,
 * sliding on the ground, is a root, the rod its hinge child and the crank the rod's, and
 * the loop closes at the crank's fixed pivot by a connect equality. A slide adds nothing
 * to an angle, so the angle tendons below sum only the hinges of a path.
 *
 * At the start every body frame is parallel to the world (its origin at the centre of
 * mass, a wheel's at its hub), so every joint's value is 0 at the initial state and a
 * body's angle is its initial angle plus the sum of the hinges from its root. The initial
 * rates are the bodies' (the slide's: the velocity of the frame origin relative to the
 * parent's material point there, along the axis).
 *
 * Equalities (soft in MuJoCo, with one solref/solimp for all):
 *  - Loop closures: every shared point the tree does not join (the front hub on the frame,
 *    the legs' loops, the four-bar's fourth joint) and every further fixed point is a
 *    `connect` equality (3 rows; the z row is redundant and regularized away).
 *  - Rolling without slip: x_hub + R phi = const, a `joint` equality between the wheel's
 *    slide and its hinge (Delta x = -R Delta phi). With y fixed by the tree this is exact
 *    in the kinematics apart from the equality's softness.
 *  - Angle relations (gears, fixed relative angles): each angle (of a vector on a body,
 *    measured from another body or the ground) is a fixed tendon summing the hinges of the
 *    two bodies' paths (+1 / -1), and the relation sense_l Delta(angle) = ratio x sense_c
 *    Delta(input) is a `tendon` equality with a linear polynomial; a fixed relative angle
 *    is a tendon held at 0.
 *  - The driver: the driven angle's tendon follows a clock, a separate body with a hinge
 *    of inertia 1e12 kg m^2 started at the driver's speed (0 with fixed legs): a tendon
 *    equality tendon = sense x clock. Because the target moves with the clock, the
 *    constraint's velocity error is measured against the driver's speed, so the soft
 *    equality does not lag (a `joint` equality to a constant target moved each step would
 *    lag by 2 x timeconst x speed). The torques on the clock change its speed by < 1e-10
 *    rad/s over a run; its reaction gives the driver's power.
 *
 * The chain of the free-running variant (sim/engine_chain.h: one holonomic relation Phi of
 * the sprockets' rotations and the upper run's length and direction). MuJoCo's spatial
 * tendons cannot give the common tangent of two sprockets (a wrapping geom must sit
 * between two sites) nor follow the sprockets' rotations, so the chain is a fixed tendon
 * over every joint of the tree whose coefficients bobsim sets before each step to the
 * gradient of Phi in the joint coordinates (G on the sprocket centres' translational
 * Jacobians, the wrapping radii on the bodies' rotational ones, mj_jac), with the offset
 * of its equality (a fixed gear) or its upper limit (a freewheel: one-sided, the tension
 * >= 0) set so that the row's residual is Phi itself: a custom constraint row, linearized
 * at the step's start like every MuJoCo constraint, with the equalities' softness. Its
 * inverse weight, which scales MuJoCo's regularization and which MuJoCo computed with
 * coefficients 0, is J M^-1 J^T at the start. The row's force (efc_force) is the tension;
 * the freewheel takes up the slack as in the ODE backend. The road's loads (for the
 * rolling resistance): in this variant (or with rolling resistance) each wheel root has
 * a slide in y too, held at 0 by a joint equality whose force is the load.
 *
 * Loads. MuJoCo's gravity is off; every load of sim/mechanics.c (gravity on the grade,
 * springs, dampers, pedalling torques, the chain force) is evaluated at the step's start
 * from the reported state and applied through xfrc_applied (force at the body's centre of
 * mass and the torque of its offset). With the Euler and implicit integrators MuJoCo's
 * update is symplectic Euler like ODE's (v1 from the start's forces, x1 = x0 + h v1) in
 * the joint coordinates; read as leapfrog, qvel is the rate of the half step before the
 * current time. So (as in the ODE backend) the run starts half a step back, qvel(-h/2) =
 * qvel(0) - h/2 qddot(0) from a trial step (half_kick: starting with qvel(0) is a time
 * shift of half a step, a first-order error in any motion that starts with an
 * acceleration), and the velocity reported and given to the dampers is that of the
 * joint rates extrapolated to the step's end, qvel1 + (qvel1 - qvel0) / 2, put on the
 * end pose (read_state: extrapolating the points' velocities instead is off by h/2
 * omega^2 r). The clock's reaction, the driver's power, is a constraint force of the
 * step's start, so it is extrapolated a whole step, 2 P(t0) - P(t0 - h) (read as the
 * midpoint's it lagged half a step). The scheme is then second order in the free motion (the collar
 * on a turned rod follows the Stoermer-Verlet solution); on the bikes and the benchmark mechanisms
 * the soft equalities' error dominates (mostly the impedance: dmin = 0.99 applies 99 % of a
 * constraint's force; docs/engines.md). With RK4 the velocity is MuJoCo's own (the loads are still
 * held over the step: first order in the loads).
 *
 * Safety. MuJoCo's default error handler exits the process; this backend installs one
 * that jumps back to the call (the model is then abandoned), validates the model and the
 * settings before MuJoCo sees them, and after every step checks MuJoCo's warnings (bad
 * qpos / qvel / qacc make it reset the state silently), finite values, the joints' gaps
 * (a slider's point off its line, measured from the sites, counts as one) and the
 * equalities' residuals (with each slider's body angle from its line, kept by the tree:
 * a change would be a bug); a failure names the time and the cause.
 */
#include "nullarg.h"
#include "mujoco_backend.h"

#include "bob_limits.h"
#include "backend_check.h"
#include "engine_chain.h"
#include "mechanics.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef BOB_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif

/* Limits beyond which a step is a failure. */
#define MAX_GAP 1e-3         /* m: joints coming apart */
#define MAX_ANGLE_ERROR 1e-2 /* rad: an angle relation or the driver this far off */
#define CLOCK_INERTIA 1e12   /* kg m^2 */

/* ---- options ------------------------------------------------------------------------- */

bob_mujoco_options bob_mujoco_default_options(void)
{
    bob_mujoco_options o;
    o.integrator = BOB_MJ_EULER;
    o.solver = BOB_MJ_NEWTON;
    o.iterations = 100;
    o.tolerance = 1e-10;
    o.solref[0] = 0.0; /* 2 x the step */
    o.solref[1] = 1.0;
    o.solimp[0] = 0.99;
    o.solimp[1] = 0.999;
    o.solimp[2] = 0.001;
    o.solimp[3] = 0.5;
    o.solimp[4] = 2.0;
    return o;
}

static bob_mujoco_options current_options;
static int current_set = 0;

bob_mujoco_options bob_mujoco_get_options(void)
{
    return current_set ? current_options : bob_mujoco_default_options();
}

bob_status bob_mujoco_check_options(const bob_mujoco_options *o, double dt, bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_mujoco_check_options", "o");
    if (o->integrator < BOB_MJ_EULER || o->integrator > BOB_MJ_IMPLICIT) {
        bob_error_set(err, NULL, NULL, "MuJoCo backend: integrator must be euler, rk4 or implicit");
        return BOB_ERR_INPUT;
    }
    if (o->solver < BOB_MJ_PGS || o->solver > BOB_MJ_NEWTON) {
        bob_error_set(err, NULL, NULL, "MuJoCo backend: solver must be pgs, cg or newton");
        return BOB_ERR_INPUT;
    }
    if (o->iterations < 1 || o->iterations > 100000) {
        bob_error_set(err, NULL, NULL,
                      "MuJoCo backend: iterations must be between 1 and 100000 (is %d)",
                      o->iterations);
        return BOB_ERR_INPUT;
    }
    if (!(o->tolerance >= 0) || !(o->tolerance < 1)) {
        bob_error_set(err, NULL, NULL, "MuJoCo backend: tolerance must be in [0, 1) (is %g)",
                      o->tolerance);
        return BOB_ERR_INPUT;
    }
    if (!(o->solref[0] >= 0) || !(o->solref[0] <= 10) || !(o->solref[1] > 0) ||
        !(o->solref[1] <= 100)) {
        bob_error_set(err, NULL, NULL,
                      "MuJoCo backend: solref must be a time constant in [0, 10] s (0: twice "
                      "the step) and a damping ratio in (0, 100] (is %g, %g; MuJoCo's negative "
                      "direct form is not accepted)",
                      o->solref[0], o->solref[1]);
        return BOB_ERR_INPUT;
    }
    if (dt > 0 && o->solref[0] > 0 && o->solref[0] < 2 * dt) {
        bob_error_set(err, NULL, NULL,
                      "MuJoCo backend: solref time constant %g s is below twice the step (%g s); "
                      "MuJoCo would silently raise it to %g s (use 0 for that)",
                      o->solref[0], dt, 2 * dt);
        return BOB_ERR_INPUT;
    }
    const double *s = o->solimp;
    if (!(s[0] > 0) || !(s[1] < 1) || !(s[0] <= s[1]) || !(s[2] > 0) || !(s[2] <= 10) ||
        !(s[3] > 0) || !(s[3] < 1) || !(s[4] >= 1) || !(s[4] <= 100)) {
        bob_error_set(err, NULL, NULL,
                      "MuJoCo backend: solimp must be dmin, dmax with 0 < dmin <= dmax < 1, a "
                      "width in (0, 10], a midpoint in (0, 1) and a power in [1, 100] (is %g, "
                      "%g, %g, %g, %g)",
                      s[0], s[1], s[2], s[3], s[4]);
        return BOB_ERR_INPUT;
    }
    return BOB_OK;
}

bob_status bob_mujoco_set_options(const bob_mujoco_options *o, bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_mujoco_set_options", "o");
    bob_status st = bob_mujoco_check_options(o, 0, err);
    if (st != BOB_OK) return st;
    current_options = *o;
    current_set = 1;
    return BOB_OK;
}

/* Parses n comma-separated finite numbers (between nmin and nmax of them); count or -1. */
static int parse_list(const char *text, double *out, int nmin, int nmax)
{
    int n = 0;
    const char *p = text;
    while (*p) {
        if (n == nmax) return -1;
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v)) return -1;
        out[n++] = v;
        if (*end == ',') {
            p = end + 1;
            if (!*p) return -1;
        } else if (*end) {
            return -1;
        } else {
            p = end;
        }
    }
    return n >= nmin ? n : -1;
}

bob_status bob_mujoco_parse_option(bob_mujoco_options *o, const char *name, const char *value,
                                   bob_error *err)
{
    if (!o) return bob_null_arg(err, "bob_mujoco_parse_option", "o");
    if (!name) return bob_null_arg(err, "bob_mujoco_parse_option", "name");
    if (!value) return bob_null_arg(err, "bob_mujoco_parse_option", "value");
    double v[5];
    if (strcmp(name, "integrator") == 0) {
        if (strcmp(value, "euler") == 0)
            o->integrator = BOB_MJ_EULER;
        else if (strcmp(value, "rk4") == 0)
            o->integrator = BOB_MJ_RK4;
        else if (strcmp(value, "implicit") == 0)
            o->integrator = BOB_MJ_IMPLICIT;
        else
            goto bad;
    } else if (strcmp(name, "solver") == 0) {
        if (strcmp(value, "pgs") == 0)
            o->solver = BOB_MJ_PGS;
        else if (strcmp(value, "cg") == 0)
            o->solver = BOB_MJ_CG;
        else if (strcmp(value, "newton") == 0)
            o->solver = BOB_MJ_NEWTON;
        else
            goto bad;
    } else if (strcmp(name, "iterations") == 0) {
        if (parse_list(value, v, 1, 1) != 1 || v[0] != floor(v[0]) || v[0] < 1 || v[0] > 100000)
            goto bad;
        o->iterations = (int)v[0];
    } else if (strcmp(name, "tolerance") == 0) {
        if (parse_list(value, v, 1, 1) != 1) goto bad;
        o->tolerance = v[0];
    } else if (strcmp(name, "solref") == 0) {
        if (parse_list(value, v, 2, 2) != 2) goto bad;
        o->solref[0] = v[0];
        o->solref[1] = v[1];
    } else if (strcmp(name, "solimp") == 0) {
        int n = parse_list(value, v, 3, 5);
        if (n != 3 && n != 5) goto bad;
        for (int i = 0; i < n; i++)
            o->solimp[i] = v[i];
    } else {
        bob_error_set(err, NULL, NULL, "MuJoCo backend: unknown setting '%s'", name);
        return BOB_ERR_INPUT;
    }
    return bob_mujoco_check_options(o, 0, err);
bad:
    bob_error_set(err, NULL, NULL, "MuJoCo backend: bad value '%s' for %s (%s)", value, name,
                  strcmp(name, "integrator") == 0   ? "euler, rk4 or implicit"
                  : strcmp(name, "solver") == 0     ? "pgs, cg or newton"
                  : strcmp(name, "iterations") == 0 ? "a whole number from 1 to 100000"
                  : strcmp(name, "tolerance") == 0  ? "a number"
                  : strcmp(name, "solref") == 0     ? "TIMECONST,DAMPRATIO"
                                                    : "DMIN,DMAX,WIDTH[,MIDPOINT,POWER]");
    return BOB_ERR_INPUT;
}

/* ---- the plan: tree, closures, tendons (no MuJoCo needed) --------------------------- */

/* How a body joins the tree: a child hinged to its parent at a shared point, a child
 * sliding on (or guiding) its parent through a slider, a wheel root, a root hinged at a
 * fixed point, a root sliding on the ground, a planar root. */
enum { KIND_CHILD = 0, KIND_SLIDE, KIND_WHEEL, KIND_FIXED, KIND_GSLIDE, KIND_PLANAR };

/* 1: the body has a hinge about z (every kind but the two slides). */
static int has_hinge(int kind)
{
    return kind != KIND_SLIDE && kind != KIND_GSLIDE;
}

#define MAX_BODIES BOB_MAX_BODIES  /* the model's own limit (bob_limits.h) */
#define MAX_TERMS (2 * MAX_BODIES) /* a tendon's hinges: at most every body, twice */

typedef struct bm_tendon {
    char what[BOB_NAME_MAX + 24];
    int nterms;
    int body[MAX_TERMS]; /* the hinge of this body */
    double coef[MAX_TERMS];
} bm_tendon;

typedef struct bm_closure {
    int b1, b2; /* b2 may be BOB_GROUND */
    int point;
} bm_closure;

typedef struct bm_plan {
    int nb;
    int *parent, *kind, *jpoint, *wheel; /* per body */
    int *slider;                         /* per body: the slider of its slide joint, -1 */
    double *axis;                        /* 2 per body: the slide's unit axis (world, start) */
    int *order;                          /* bodies in breadth-first order */
    double *origin;                      /* 2 per body: frame origin at the start (m) */
    double *phi0;                        /* body angles at the start (rad) */
    double *qvel; /* 3 per body: slide x (or along the slider's axis), slide y, hinge rates */
    bm_closure *closure;
    int nclosures;
    bm_tendon *tendon; /* per link, then the driver's */
    int ntendons;
    double *tendon_ratio; /* per link: the polynomial's linear coefficient; -1 input */
    int *tendon_input;    /* per link: the tendon index of its input, -1 none */
    int *tendon_self;     /* per link: the tendon index of its own angle */
    int driver_tendon;    /* -1: no driver */
    double driver_sense;  /* tendon = driver_sense x clock */
    double clock_speed;   /* rad/s */
    int road_loads;       /* 1 (the free-running variant, or rolling resistance): the wheels get a
                             slide in y too, held by an equality whose force is the road's normal
                             load, which the rolling resistance takes */
} bm_plan;

static void plan_free(bm_plan *p)
{
    free(p->parent);
    free(p->kind);
    free(p->jpoint);
    free(p->wheel);
    free(p->slider);
    free(p->axis);
    free(p->order);
    free(p->origin);
    free(p->phi0);
    free(p->qvel);
    free(p->closure);
    free(p->tendon);
    free(p->tendon_ratio);
    free(p->tendon_input);
    free(p->tendon_self);
    memset(p, 0, sizeof *p);
}

static bob_status validate(const bob_model *m, const bob_initial *init, double dt, bob_error *err)
{
    bob_status checked = bob_backend_check_input(m, init, dt, "MuJoCo backend", err);
    if (checked != BOB_OK) return checked;
    if (m->nbodies > MAX_BODIES) {
        bob_error_set(err, m, NULL, "MuJoCo backend: at most %d bodies (the model has %d)",
                      MAX_BODIES, m->nbodies);
        return BOB_ERR_INPUT;
    }
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        for (int v = 0; v < w; v++)
            if (m->wheels[v].body == wh->body) {
                bob_error_set(err, m, &wh->src,
                              "MuJoCo backend: wheel '%s' is on the same body as wheel '%s'",
                              wh->name, m->wheels[v].name);
                return BOB_ERR_INPUT;
            }
        for (int k = 0; k < m->bodies[wh->body].npoints; k++)
            if (m->points[m->bodies[wh->body].point[k]].fixed) {
                bob_error_set(err, m, &wh->src,
                              "MuJoCo backend: wheel '%s' is on a body with a fixed point",
                              wh->name);
                return BOB_ERR_INPUT;
            }
    }
    return bob_model_check_limits(m, err);
}

/* Adds the hinges of b's path from its root to t with sign sgn (a slide turns nothing). */
static void tendon_add_path(const bm_plan *p, bm_tendon *t, int b, double sgn)
{
    for (; b >= 0; b = p->parent[b]) {
        if (!has_hinge(p->kind[b])) continue;
        int k;
        for (k = 0; k < t->nterms; k++)
            if (t->body[k] == b) break;
        if (k == t->nterms) {
            t->body[k] = b;
            t->coef[k] = 0;
            t->nterms++;
        }
        t->coef[k] += sgn;
    }
}

/* The tendon of "angle of a vector on body (carrying a->b, not ref) from ref". */
static bob_status angle_tendon(const bob_model *m, bm_plan *p, const char *kind, const char *name,
                               const bob_src *src, int a, int b, int ref, bm_tendon *t,
                               bob_error *err)
{
    int body = bob_body_of_vector(m, a, b, ref);
    if (body < 0) {
        bob_error_set(err, m, src,
                      "MuJoCo backend: %s '%s': the vector %s->%s is not fixed on a body other "
                      "than its reference",
                      kind, name, m->points[a].name, m->points[b].name);
        return BOB_ERR_INPUT;
    }
    memset(t, 0, sizeof *t);
    snprintf(t->what, sizeof t->what, "%s '%s'", kind, name);
    tendon_add_path(p, t, body, 1.0);
    if (ref != BOB_GROUND) tendon_add_path(p, t, ref, -1.0);
    int n = 0;
    for (int k = 0; k < t->nterms; k++)
        if (t->coef[k] != 0) {
            t->body[n] = t->body[k];
            t->coef[n++] = t->coef[k];
        }
    t->nterms = n;
    if (n == 0) {
        bob_error_set(err, m, src,
                      "MuJoCo backend: %s '%s' cannot change: it measures a body from itself, or "
                      "from a body (or the ground) it slides on without turning",
                      kind, name);
        return BOB_ERR_INPUT;
    }
    return BOB_OK;
}

/* The unit direction of slider sl's line at the start (world; every frame is parallel
 * to the world then); a line on the ground runs through the exact fixed points. */
static void slider_axis(const bob_model *m, const bob_initial *init, const bob_slider *sl,
                        double u[2])
{
    const bob_point *a = &m->points[sl->line_a], *b = &m->points[sl->line_b];
    double ux = b->x - a->x, uy = b->y - a->y;
    if (sl->guide != BOB_GROUND) {
        ux = init->pos[2 * sl->line_b] - init->pos[2 * sl->line_a];
        uy = init->pos[2 * sl->line_b + 1] - init->pos[2 * sl->line_a + 1];
    }
    double len = hypot(ux, uy);
    u[0] = ux / len;
    u[1] = uy / len;
}

/* Places in the tree, as slide children, every body joined to `start` (just placed)
 * through a chain of sliders between bodies: a slider is symmetric (the guide slides on
 * the body as much as the body on the guide, along the same axis, without turning), so
 * either end may be the parent. Bodies already in the tree are left: a slider between
 * two of them stays unused (make_plan refuses it). */
static void absorb(const bob_model *m, const bob_initial *init, bm_plan *p, int *in_tree, int *tail,
                   int start)
{
    int from = *tail;
    for (int i = from - 1; i < *tail; i++) {
        int u = i < from ? start : p->order[i]; /* start, then the bodies it brings */
        for (int k = 0; k < m->nsliders; k++) {
            const bob_slider *sl = &m->sliders[k];
            if (sl->guide == BOB_GROUND) continue;
            int v = sl->body == u ? sl->guide : sl->guide == u ? sl->body : -1;
            if (v < 0 || in_tree[v]) continue;
            in_tree[v] = 1;
            p->parent[v] = u;
            p->jpoint[v] = -1;
            p->kind[v] = KIND_SLIDE;
            p->slider[v] = k;
            slider_axis(m, init, sl, &p->axis[2 * v]);
            p->order[(*tail)++] = v;
        }
    }
}

static bob_status make_plan(const bob_model *m, const bob_initial *init, bm_plan *p, bob_error *err)
{
    int nb = m->nbodies, np = m->npoints;
    memset(p, 0, sizeof *p);
    p->nb = nb;
    p->parent = malloc(sizeof(int) * (size_t)nb);
    p->kind = calloc((size_t)nb, sizeof(int));
    p->jpoint = malloc(sizeof(int) * (size_t)nb);
    p->wheel = malloc(sizeof(int) * (size_t)nb);
    p->slider = malloc(sizeof(int) * (size_t)nb);
    p->axis = calloc((size_t)nb * 2, sizeof(double));
    p->order = malloc(sizeof(int) * (size_t)nb);
    p->origin = calloc((size_t)nb * 2, sizeof(double));
    p->phi0 = calloc((size_t)nb, sizeof(double));
    p->qvel = calloc((size_t)nb * 3, sizeof(double));
    /* closures: at most one per (point, body) pair plus fixed points */
    int maxc = 1;
    for (int b = 0; b < nb; b++)
        maxc += m->bodies[b].npoints;
    p->closure = calloc((size_t)maxc, sizeof *p->closure);
    p->tendon = calloc((size_t)m->nlinks * 2 + 2, sizeof *p->tendon);
    p->tendon_ratio = calloc((size_t)m->nlinks + 1, sizeof(double));
    p->tendon_input = calloc((size_t)m->nlinks + 1, sizeof(int));
    p->tendon_self = calloc((size_t)m->nlinks + 1, sizeof(int));
    int *in_tree = calloc((size_t)nb, sizeof(int));
    if (!p->parent || !p->jpoint || !p->wheel || !p->slider || !p->axis || !p->order ||
        !p->origin || !p->phi0 || !p->qvel || !p->closure || !p->tendon || !p->tendon_ratio ||
        !p->tendon_input || !p->tendon_self || !p->kind || !in_tree) {
        free(in_tree);
        plan_free(p);
        bob_error_set(err, m, NULL, "MuJoCo backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    for (int b = 0; b < nb; b++) {
        p->parent[b] = -1;
        p->jpoint[b] = -1;
        p->wheel[b] = -1;
        p->slider[b] = -1;
        bob_pose pose = bob_body_pose(m, b, init->pos);
        p->phi0[b] = atan2(pose.s, pose.c);
        bob_pose_apply(&pose, m->bodies[b].com, &p->origin[2 * b]);
    }
    int head = 0, tail = 0;
    /* roots: the wheels, then the bodies sliding on the ground; each body placed takes
     * along at once every body joined to it through sliders (absorb), so that a slider is
     * a tree edge whenever the tree can have it as one */
    for (int w = 0; w < m->nwheels; w++) {
        int b = m->wheels[w].body;
        p->kind[b] = KIND_WHEEL;
        p->wheel[b] = w;
        p->origin[2 * b] = init->pos[2 * m->wheels[w].hub];
        p->origin[2 * b + 1] = init->pos[2 * m->wheels[w].hub + 1];
        in_tree[b] = 1;
        p->order[tail++] = b;
    }
    for (int w = 0; w < m->nwheels; w++)
        absorb(m, init, p, in_tree, &tail, m->wheels[w].body);
    for (int k = 0; k < m->nsliders; k++) {
        const bob_slider *sl = &m->sliders[k];
        if (sl->guide != BOB_GROUND || in_tree[sl->body]) continue;
        p->kind[sl->body] = KIND_GSLIDE;
        p->slider[sl->body] = k;
        slider_axis(m, init, sl, &p->axis[2 * sl->body]);
        in_tree[sl->body] = 1;
        p->order[tail++] = sl->body;
        absorb(m, init, p, in_tree, &tail, sl->body);
    }
    for (;;) {
        /* grow breadth-first from what is in the tree */
        while (head < tail) {
            int u = p->order[head++];
            const bob_body *bu = &m->bodies[u];
            for (int k = 0; k < bu->npoints; k++) {
                int pt = bu->point[k];
                if (m->points[pt].fixed) continue;
                for (int v = 0; v < nb; v++) {
                    if (in_tree[v] || bob_body_point_slot(&m->bodies[v], pt) < 0) continue;
                    in_tree[v] = 1;
                    p->parent[v] = u;
                    p->jpoint[v] = pt;
                    p->kind[v] = KIND_CHILD;
                    p->order[tail++] = v;
                    absorb(m, init, p, in_tree, &tail, v);
                }
            }
        }
        if (tail == nb) break;
        /* a new root: a body on a fixed point, else the heaviest body left */
        int root = -1;
        for (int b = 0; b < nb && root < 0; b++) {
            if (in_tree[b]) continue;
            for (int k = 0; k < m->bodies[b].npoints; k++)
                if (m->points[m->bodies[b].point[k]].fixed) {
                    root = b;
                    p->kind[b] = KIND_FIXED;
                    p->jpoint[b] = m->bodies[b].point[k];
                    break;
                }
        }
        if (root < 0) {
            for (int b = 0; b < nb; b++)
                if (!in_tree[b] && (root < 0 || m->bodies[b].mass > m->bodies[root].mass)) root = b;
            p->kind[root] = KIND_PLANAR;
        }
        in_tree[root] = 1;
        p->order[tail++] = root; /* every pass places at least this body: tail grows */
        absorb(m, init, p, in_tree, &tail, root);
    }
    /* every slider must be a tree edge: MuJoCo has no point-on-line equality */
    for (int k = 0; k < m->nsliders; k++) {
        const bob_slider *sl = &m->sliders[k];
        int b = sl->body, g = sl->guide;
        int used = p->slider[b] == k || (g != BOB_GROUND && p->slider[g] == k);
        if (used) continue;
        char why[4 * BOB_NAME_MAX + 128];
        if (p->kind[b] == KIND_WHEEL)
            snprintf(why, sizeof why,
                     "body '%s' is a wheel, a root of MuJoCo's kinematic tree of its own",
                     m->bodies[b].name);
        else if (g == BOB_GROUND)
            snprintf(why, sizeof why,
                     "body '%s' is already joined to the ground by other sliders (or wheels) in "
                     "MuJoCo's kinematic tree",
                     m->bodies[b].name);
        else
            snprintf(why, sizeof why,
                     "body '%s' and its guide '%s' are already joined by other sliders (or wheels) "
                     "in MuJoCo's kinematic tree",
                     m->bodies[b].name, m->bodies[g].name);
        bob_error_set(err, m, &sl->src,
                      "MuJoCo backend: slider '%s' can only close a loop: %s, and MuJoCo has no "
                      "point-on-line equality (use the "
                      "natural or the ODE backend)",
                      sl->name, why);
        free(in_tree);
        plan_free(p);
        return BOB_ERR_INPUT;
    }
    free(in_tree);
    /* closures: bodies sharing a point that the tree does not join there */
    int *grp = malloc(sizeof(int) * (size_t)nb);
    if (!grp) {
        plan_free(p);
        return BOB_ERR_INTERNAL;
    }
    for (int pt = 0; pt < np; pt++) {
        if (m->points[pt].fixed) {
            for (int b = 0; b < nb; b++)
                if (bob_body_point_slot(&m->bodies[b], pt) >= 0 &&
                    !(p->kind[b] == KIND_FIXED && p->jpoint[b] == pt))
                    p->closure[p->nclosures++] = (bm_closure){b, BOB_GROUND, pt};
            continue;
        }
        int first = -1;
        for (int b = 0; b < nb; b++)
            grp[b] = b;
        for (int b = 0; b < nb; b++)
            if (bob_body_point_slot(&m->bodies[b], pt) >= 0 && p->parent[b] >= 0 &&
                p->jpoint[b] == pt) {
                int r = grp[p->parent[b]];
                int old = grp[b];
                for (int c = 0; c < nb; c++)
                    if (grp[c] == old) grp[c] = r;
            }
        for (int b = 0; b < nb; b++) {
            if (bob_body_point_slot(&m->bodies[b], pt) < 0) continue;
            if (first < 0) {
                first = b;
                continue;
            }
            if (grp[b] != grp[first]) {
                p->closure[p->nclosures++] = (bm_closure){first, b, pt};
                int old = grp[b];
                for (int c = 0; c < nb; c++)
                    if (grp[c] == old) grp[c] = grp[first];
            }
        }
    }
    free(grp);
    /* initial joint rates */
    for (int b = 0; b < nb; b++) {
        double w = bob_body_omega(m, b, init->pos, init->vel), v[2];
        bob_body_point_velocity(m, b, init->pos, init->vel, &p->origin[2 * b], v);
        double *q = &p->qvel[3 * b];
        const double *u = &p->axis[2 * b];
        if (p->kind[b] == KIND_CHILD) {
            q[2] = w - bob_body_omega(m, p->parent[b], init->pos, init->vel);
        } else if (p->kind[b] == KIND_SLIDE) {
            /* the body translates on its parent along u: the rate is the velocity of its
             * frame origin relative to the parent's material point there */
            double vp[2];
            bob_body_point_velocity(m, p->parent[b], init->pos, init->vel, &p->origin[2 * b], vp);
            q[0] = (v[0] - vp[0]) * u[0] + (v[1] - vp[1]) * u[1];
        } else if (p->kind[b] == KIND_GSLIDE) {
            q[0] = v[0] * u[0] + v[1] * u[1];
        } else {
            q[0] = v[0];
            q[1] = v[1];
            q[2] = w;
        }
    }
    p->road_loads = bob_model_free_running(m) || m->resistance.crr > 0;
    /* tendons: angle relations, then the driver */
    const bob_driver *dr = m->ndrivers ? &m->drivers[0] : NULL;
    bob_status st;
    p->driver_tendon = -1;
    if (dr) {
        const bob_coord *co = &m->coords[dr->coord];
        if (co->kind != BOB_COORD_ANGLE) {
            bob_error_set(err, m, &dr->src,
                          "MuJoCo backend: the driver's coordinate '%s' is not an angle", co->name);
            plan_free(p);
            return BOB_ERR_INPUT;
        }
        st = angle_tendon(m, p, "driver on", co->name, &dr->src, co->a, co->b, co->ref_body,
                          &p->tendon[p->ntendons], err);
        if (st != BOB_OK) {
            plan_free(p);
            return st;
        }
        p->driver_tendon = p->ntendons++;
        p->driver_sense = co->sense;
        p->clock_speed = dr->hold ? 0.0 : dr->speed;
    }
    for (int l = 0; l < m->nlinks; l++) {
        const bob_angle_link *lk = &m->links[l];
        st = angle_tendon(m, p, "angle relation", lk->name, &lk->src, lk->a, lk->b, lk->ref_body,
                          &p->tendon[p->ntendons], err);
        if (st != BOB_OK) {
            plan_free(p);
            return st;
        }
        p->tendon_self[l] = p->ntendons++;
        p->tendon_input[l] = -1;
        p->tendon_ratio[l] = 0.0;
        if (lk->coord >= 0 && lk->ratio != 0) {
            const bob_coord *co = &m->coords[lk->coord];
            if (co->kind != BOB_COORD_ANGLE) {
                bob_error_set(err, m, &lk->src,
                              "MuJoCo backend: angle relation '%s' takes the distance coordinate "
                              "'%s' as input; the MuJoCo backend has no equality for that",
                              lk->name, co->name);
                plan_free(p);
                return BOB_ERR_INPUT;
            }
            st = angle_tendon(m, p, "input of", lk->name, &lk->src, co->a, co->b, co->ref_body,
                              &p->tendon[p->ntendons], err);
            if (st != BOB_OK) {
                plan_free(p);
                return st;
            }
            p->tendon_input[l] = p->ntendons++;
            p->tendon_ratio[l] = lk->ratio * lk->sense * co->sense;
        }
    }
    return BOB_OK;
}

/* ---- MJCF text --------------------------------------------------------------------- */

typedef struct sbuf {
    char *s;
    size_t n, cap;
    int failed;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->n;
        int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? room : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->failed = 1;
            return;
        }
        if (b->s && (size_t)k < room) {
            b->n += (size_t)k;
            return;
        }
        size_t cap = b->cap ? b->cap * 2 : 8192;
        while (cap < b->n + (size_t)k + 1)
            cap *= 2;
        char *s = realloc(b->s, cap);
        if (!s) {
            b->failed = 1;
            return;
        }
        b->s = s;
        b->cap = cap;
    }
}

/* Element names: an index and the model's name with anything but [A-Za-z0-9_-] as '_'
 * (unique, and nothing to escape in XML). */
static void clean_name(char *out, size_t size, const char *prefix, int index, const char *name)
{
    int n = snprintf(out, size, "%s%d_", prefix, index);
    size_t k = n > 0 ? (size_t)n : 0;
    for (const char *c = name; *c && k + 1 < size; c++) {
        unsigned char u = (unsigned char)*c;
        out[k++] =
            ((u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') || (u >= '0' && u <= '9') || u == '-')
                ? (char)u
                : '_';
    }
    out[k] = 0;
}

#define NAME_SIZE (BOB_NAME_MAX + 32)

static void body_name(const bob_model *m, int b, char *out)
{
    clean_name(out, NAME_SIZE, "b", b, m->bodies[b].name);
}

static void joint_name(const bob_model *m, int b, const char *which, char *out)
{
    char bn[NAME_SIZE];
    body_name(m, b, bn);
    snprintf(out, NAME_SIZE, "%.*s_%s", NAME_SIZE - 8, bn, which);
}

static void site_name(const bob_model *m, int b, int k, char *out)
{
    char pn[NAME_SIZE];
    clean_name(pn, sizeof pn, "", b, m->points[m->bodies[b].point[k]].name);
    snprintf(out, NAME_SIZE, "s%.*s", NAME_SIZE - 4, pn);
}

static void write_body(sbuf *x, const bob_model *m, const bm_plan *p, const bob_initial *init,
                       int b, int depth)
{
    const bob_body *bd = &m->bodies[b];
    char name[NAME_SIZE], jn[NAME_SIZE];
    double ox = p->origin[2 * b], oy = p->origin[2 * b + 1];
    double px = 0, py = 0;
    if (p->parent[b] >= 0) {
        px = p->origin[2 * p->parent[b]];
        py = p->origin[2 * p->parent[b] + 1];
    }
    body_name(m, b, name);
    int ind = 2 * depth + 4;
    sb_printf(x, "%*s<body name=\"%s\" pos=\"%.17g %.17g 0\">\n", ind, "", name, ox - px, oy - py);
    /* centre of mass in the frame (world-aligned at the start) */
    bob_pose pose = bob_body_pose(m, b, init->pos);
    double com[2];
    bob_pose_apply(&pose, bd->com, com);
    double inertia = bob_backend_inertia(m, b); /* kg m^2: a point mass gets a trace */
    sb_printf(
        x,
        "%*s  <inertial pos=\"%.17g %.17g 0\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n",
        ind, "", com[0] - ox, com[1] - oy, bd->mass, inertia, inertia, inertia);
    if (p->kind[b] == KIND_WHEEL || p->kind[b] == KIND_PLANAR) {
        joint_name(m, b, "x", jn);
        sb_printf(x, "%*s  <joint name=\"%s\" type=\"slide\" axis=\"1 0 0\"/>\n", ind, "", jn);
    }
    if (p->kind[b] == KIND_PLANAR || (p->kind[b] == KIND_WHEEL && p->road_loads)) {
        joint_name(m, b, "y", jn);
        sb_printf(x, "%*s  <joint name=\"%s\" type=\"slide\" axis=\"0 1 0\"/>\n", ind, "", jn);
    }
    if (p->kind[b] == KIND_SLIDE || p->kind[b] == KIND_GSLIDE) {
        /* a slider: one slide along the guide's line, no hinge (no turning on the guide) */
        joint_name(m, b, "s", jn);
        sb_printf(x, "%*s  <joint name=\"%s\" type=\"slide\" axis=\"%.17g %.17g 0\"/>\n", ind, "",
                  jn, p->axis[2 * b], p->axis[2 * b + 1]);
    }
    double jx = 0, jy = 0;
    if (p->jpoint[b] >= 0) {
        int pt = p->jpoint[b];
        double at[2] = {init->pos[2 * pt], init->pos[2 * pt + 1]};
        if (m->points[pt].fixed) {
            at[0] = m->points[pt].x;
            at[1] = m->points[pt].y;
        }
        jx = at[0] - ox;
        jy = at[1] - oy;
    }
    if (has_hinge(p->kind[b])) {
        joint_name(m, b, "rz", jn);
        sb_printf(x,
                  "%*s  <joint name=\"%s\" type=\"hinge\" axis=\"0 0 1\" pos=\"%.17g %.17g 0\"/>\n",
                  ind, "", jn, jx, jy);
    }
    for (int k = 0; k < bd->npoints; k++) {
        int pt = bd->point[k];
        double g[2];
        bob_pose_apply(&pose, bd->local[k], g);
        site_name(m, b, k, jn);
        sb_printf(x, "%*s  <site name=\"%s\" pos=\"%.17g %.17g 0\" size=\"0.01\"/>\n", ind, "", jn,
                  g[0] - ox, g[1] - oy);
        (void)pt;
    }
    /* what the viewer draws: a capsule from the first point to each other one, a disc for
     * a wheel (no mass, no collisions) */
    double a[2];
    bob_pose_apply(&pose, bd->local[0], a);
    for (int k = 1; k < bd->npoints; k++) {
        double g[2];
        bob_pose_apply(&pose, bd->local[k], g);
        if (hypot(g[0] - a[0], g[1] - a[1]) < 1e-6) continue;
        sb_printf(x,
                  "%*s  <geom type=\"capsule\" size=\"0.01\" fromto=\"%.9g %.9g 0 %.9g %.9g 0\" "
                  "contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n",
                  ind, "", a[0] - ox, a[1] - oy, g[0] - ox, g[1] - oy);
    }
    if (p->wheel[b] >= 0)
        sb_printf(x,
                  "%*s  <geom type=\"cylinder\" size=\"%.9g 0.01\" contype=\"0\" conaffinity=\"0\" "
                  "mass=\"0\" rgba=\"0.2 0.2 0.2 0.5\"/>\n",
                  ind, "", m->wheels[p->wheel[b]].radius);
    for (int c = 0; c < m->nbodies; c++)
        if (p->parent[c] == b) write_body(x, m, p, init, c, depth + 1);
    sb_printf(x, "%*s</body>\n", ind, "");
}

static const char *integrator_name(int i)
{
    return i == BOB_MJ_RK4 ? "RK4" : i == BOB_MJ_IMPLICIT ? "implicit" : "Euler";
}

static const char *solver_name(int i)
{
    return i == BOB_MJ_PGS ? "PGS" : i == BOB_MJ_CG ? "CG" : "Newton";
}

static void write_tendon(sbuf *x, const bob_model *m, const bm_tendon *t, int index)
{
    char jn[NAME_SIZE];
    sb_printf(x, "    <fixed name=\"t%d\">\n", index);
    for (int k = 0; k < t->nterms; k++) {
        joint_name(m, t->body[k], "rz", jn);
        sb_printf(x, "      <joint joint=\"%s\" coef=\"%.17g\"/>\n", jn, t->coef[k]);
    }
    sb_printf(x, "    </fixed>\n");
}

/* The tendon of chain k's constraint: a fixed tendon over every joint of the tree, whose
 * coefficients (0 here) bobsim sets before each step to the gradient of the chain's
 * relation Phi (sim/engine_chain.h), and the offset of its equality (a fixed gear) or its
 * upper limit (a freewheel: one-sided, the tension >= 0) so that the row's residual is
 * Phi. The limit has the equalities' softness and a margin of 1e-9 m, so that a run taken
 * up by the freewheel (Phi = 0) engages as soon as it would stretch. */
static void write_chain_tendon(sbuf *x, const bob_model *m, const bm_plan *p, int k,
                               const char *solref, const char *solimp)
{
    char jn[NAME_SIZE];
    if (m->chains[k].freewheel)
        sb_printf(x,
                  "    <fixed name=\"tchain%d\" limited=\"true\" range=\"-1000 1000\" "
                  "margin=\"1e-9\" solreflimit=\"%s\" solimplimit=\"%s\">\n",
                  k, solref, solimp);
    else
        sb_printf(x, "    <fixed name=\"tchain%d\">\n", k);
    for (int b = 0; b < m->nbodies; b++) {
        const char *which[4] = {"x", "y", "s", "rz"};
        int has[4] = {p->kind[b] == KIND_WHEEL || p->kind[b] == KIND_PLANAR,
                      p->kind[b] == KIND_PLANAR || (p->kind[b] == KIND_WHEEL && p->road_loads),
                      p->kind[b] == KIND_SLIDE || p->kind[b] == KIND_GSLIDE, has_hinge(p->kind[b])};
        for (int j = 0; j < 4; j++) {
            if (!has[j]) continue;
            joint_name(m, b, which[j], jn);
            sb_printf(x, "      <joint joint=\"%s\" coef=\"0\"/>\n", jn);
        }
    }
    sb_printf(x, "    </fixed>\n");
}

static bob_status plan_mjcf(const bob_model *m, const bob_initial *init, double dt,
                            const bob_mujoco_options *o, const bm_plan *p, char **xml,
                            bob_error *err)
{
    sbuf x = {0};
    double tc = o->solref[0] > 0 ? o->solref[0] : 2 * dt;
    char solref[64], solimp[160];
    snprintf(solref, sizeof solref, "%.17g %.17g", tc, o->solref[1]);
    snprintf(solimp, sizeof solimp, "%.17g %.17g %.17g %.17g %.17g", o->solimp[0], o->solimp[1],
             o->solimp[2], o->solimp[3], o->solimp[4]);
    sb_printf(&x,
              "<!-- bobsim: %s. The loads (gravity on the grade, springs, dampers, pedalling "
              "torques, chain force) are applied by bobsim each step; this file alone has "
              "no gravity and no force elements. -->\n",
              "MuJoCo model of a planar mechanism");
    if (bob_chain_rows_count(m) > 0)
        sb_printf(&x,
                  "<!-- The chain constraints (tendons tchainK) have coefficients 0 here: bobsim "
                  "sets them, and their equality's offset or their limit, before every step "
                  "to the chain relation's gradient at the current state; without bobsim this "
                  "file does not hold the chain. -->\n");
    sb_printf(&x, "<mujoco model=\"bobsim\">\n");
    sb_printf(
        &x, "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>\n");
    sb_printf(&x,
              "  <option timestep=\"%.17g\" gravity=\"0 0 0\" integrator=\"%s\" solver=\"%s\" "
              "iterations=\"%d\" tolerance=\"%.17g\" jacobian=\"dense\">\n"
              "    <flag contact=\"disable\" refsafe=\"enable\"/>\n  </option>\n",
              dt, integrator_name(o->integrator), solver_name(o->solver), o->iterations,
              o->tolerance);
    sb_printf(&x, "  <size njmax=\"%d\" nconmax=\"1\"/>\n",
              3 * p->nclosures + 3 * m->nwheels + p->ntendons + m->nchains + 16);
    sb_printf(&x, "  <default>\n    <equality solref=\"%s\" solimp=\"%s\"/>\n  </default>\n",
              solref, solimp);
    sb_printf(&x, "  <worldbody>\n");
    for (int b = 0; b < m->nbodies; b++)
        if (p->parent[b] < 0) write_body(&x, m, p, init, b, 0);
    if (p->driver_tendon >= 0)
        sb_printf(
            &x,
            "    <body name=\"clock\">\n      <inertial pos=\"0 0 0\" mass=\"1\" "
            "diaginertia=\"%g %g %g\"/>\n      <joint name=\"clock\" type=\"hinge\" axis=\"0 0 "
            "1\"/>\n    </body>\n",
            CLOCK_INERTIA, CLOCK_INERTIA, CLOCK_INERTIA);
    sb_printf(&x, "  </worldbody>\n");
    int nchain = bob_chain_rows_count(m);
    if (p->ntendons > 0 || nchain > 0) {
        sb_printf(&x, "  <tendon>\n");
        for (int t = 0; t < p->ntendons; t++)
            write_tendon(&x, m, &p->tendon[t], t);
        for (int k = 0; k < m->nchains; k++)
            if (m->chains[k].model == BOB_CHAIN_CONSTRAINT)
                write_chain_tendon(&x, m, p, k, solref, solimp);
        if (p->driver_tendon >= 0)
            sb_printf(&x,
                      "    <fixed name=\"tclock\">\n      <joint joint=\"clock\" coef=\"1\"/>\n    "
                      "</fixed>\n");
        sb_printf(&x, "  </tendon>\n");
    }
    sb_printf(&x, "  <equality>\n");
    for (int c = 0; c < p->nclosures; c++) {
        const bm_closure *cl = &p->closure[c];
        char n1[NAME_SIZE], n2[NAME_SIZE];
        body_name(m, cl->b1, n1);
        double at[2] = {init->pos[2 * cl->point], init->pos[2 * cl->point + 1]};
        if (m->points[cl->point].fixed) {
            at[0] = m->points[cl->point].x;
            at[1] = m->points[cl->point].y;
        }
        /* the anchor in body1's frame; MuJoCo finds body2's point at the start */
        double ax = at[0] - p->origin[2 * cl->b1], ay = at[1] - p->origin[2 * cl->b1 + 1];
        if (cl->b2 == BOB_GROUND) {
            sb_printf(&x, "    <connect name=\"c%d\" body1=\"%s\" anchor=\"%.17g %.17g 0\"/>\n", c,
                      n1, ax, ay);
        } else {
            body_name(m, cl->b2, n2);
            sb_printf(&x,
                      "    <connect name=\"c%d\" body1=\"%s\" body2=\"%s\" anchor=\"%.17g %.17g "
                      "0\"/>\n",
                      c, n1, n2, ax, ay);
        }
    }
    for (int w = 0; w < m->nwheels; w++) {
        char jx[NAME_SIZE], jr[NAME_SIZE];
        joint_name(m, m->wheels[w].body, "x", jx);
        joint_name(m, m->wheels[w].body, "rz", jr);
        sb_printf(&x,
                  "    <joint name=\"roll%d\" joint1=\"%s\" joint2=\"%s\" polycoef=\"0 %.17g 0 0 "
                  "0\"/>\n",
                  w, jx, jr, -m->wheels[w].radius);
    }
    if (p->road_loads)
        for (int w = 0; w < m->nwheels; w++) {
            char jy[NAME_SIZE];
            joint_name(m, m->wheels[w].body, "y", jy);
            sb_printf(&x, "    <joint name=\"road%d\" joint1=\"%s\" polycoef=\"0 0 0 0 0\"/>\n", w,
                      jy);
        }
    for (int k = 0; k < m->nchains; k++)
        if (m->chains[k].model == BOB_CHAIN_CONSTRAINT && !m->chains[k].freewheel)
            sb_printf(
                &x, "    <tendon name=\"chain%d\" tendon1=\"tchain%d\" polycoef=\"0 0 0 0 0\"/>\n",
                k, k);
    if (p->driver_tendon >= 0)
        sb_printf(&x,
                  "    <tendon name=\"driver\" tendon1=\"t%d\" tendon2=\"tclock\" polycoef=\"0 "
                  "%.17g 0 0 0\"/>\n",
                  p->driver_tendon, p->driver_sense);
    for (int l = 0; l < m->nlinks; l++) {
        int self = p->tendon_self[l];
        if (p->tendon_input[l] >= 0)
            sb_printf(&x,
                      "    <tendon name=\"link%d\" tendon1=\"t%d\" tendon2=\"t%d\" polycoef=\"0 "
                      "%.17g 0 0 0\"/>\n",
                      l, self, p->tendon_input[l], p->tendon_ratio[l]);
        else
            sb_printf(&x, "    <tendon name=\"link%d\" tendon1=\"t%d\" polycoef=\"0 0 0 0 0\"/>\n",
                      l, self);
    }
    sb_printf(&x, "  </equality>\n</mujoco>\n");
    if (x.failed) {
        free(x.s);
        bob_error_set(err, m, NULL, "MuJoCo backend: out of memory writing the MJCF");
        return BOB_ERR_INTERNAL;
    }
    *xml = x.s;
    return BOB_OK;
}

bob_status bob_mujoco_mjcf(const bob_model *m, const bob_initial *init, double dt,
                           const bob_mujoco_options *o, char **xml, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_mujoco_mjcf", "m");
    if (!init) return bob_null_arg(err, "bob_mujoco_mjcf", "init");
    if (!xml) return bob_null_arg(err, "bob_mujoco_mjcf", "xml");
    *xml = NULL;
    bob_mujoco_options cur = o ? *o : bob_mujoco_get_options();
    bob_status st = bob_mujoco_check_options(&cur, dt, err);
    if (st != BOB_OK) return st;
    st = validate(m, init, dt, err);
    if (st != BOB_OK) return st;
    bm_plan p;
    st = make_plan(m, init, &p, err);
    if (st != BOB_OK) return st;
    st = plan_mjcf(m, init, dt, &cur, &p, xml, err);
    plan_free(&p);
    return st;
}

/* ---- the backend ------------------------------------------------------------------- */

#ifdef BOB_HAVE_MUJOCO

int bob_mujoco_available(void)
{
    return 1;
}

const char *bob_mujoco_absent_reason(void)
{
    return NULL;
}

/* A chain constraint (the free-running variant): its relation's row, set each step. */
typedef struct bm_chain {
    bob_chain_row row;
    int tendon;          /* its fixed tendon's id */
    int eq;              /* its equality's id (a fixed gear), -1: the tendon's limit */
    double lambda;       /* N: the row's tension in the last step (the force of its start) */
    double lambda_prev;  /* N: the step before */
    int taut, taut_prev; /* 1: the row carried tension in the last step / the one before */
} bm_chain;

typedef struct bm_ctx {
    const bob_model *m;
    bm_plan plan;
    mjModel *mm;
    mjData *d;
    int *mbody;                /* per body: MuJoCo body id */
    int *jx, *jy, *jr;         /* per body: qpos address of slide x, y, hinge (-1 none) */
    int *djx, *djr;            /* per body: dof address of slide x and hinge (-1 none) */
    int *js, *djs;             /* per body: qpos and dof address of a slider's slide (-1) */
    double *slider_rel0;       /* per slider: the body's angle from its line at the start */
    int *site;                 /* per (body, slot): site id */
    int *point_body, *point_k; /* owner body of each point and its slot */
    int clock_q, clock_dof;    /* -1: no driver */
    double *slip0;             /* per wheel: x_hub + R phi at the start (m) */
    double *pos, *vel;         /* 2 npoints: reported state at t (m, m/s) */
    double *qprev;             /* nv: MuJoCo's qvel after the last step (the half step before t) */
    double *qwork;             /* nv: scratch (MuJoCo's qvel while the extrapolated one is in) */
    bob_load *loads;
    double t, h;
    long steps, solver_iterations;
    double violation, driver_power, power_raw;
    double max_angle, max_slip; /* residuals over the run (rad, m) */
    double angle_now;           /* rad: the angle equalities' largest residual now */
    int extrapolate;
    int warn0[mjNWARNING];
    int broken;
    bm_chain *chain; /* the chain constraints */
    int nchain;
    double *chain_tension; /* per model chain: N, reported */
    int *chain_taut;       /* per model chain: 1 taut, 0 slack */
    int *road_eq;          /* per wheel: the equality holding its hub's height (free-running) */
    double *wheel_raw;     /* per wheel: the road's normal load in the last step (N) */
    double *wheel_load;    /* per wheel: reported at t (extrapolated) */
    double *jac;           /* 12 nv: scratch for two points' Jacobians */
} bm_ctx;

static char bm_last_message[512];
static jmp_buf *bm_guard;

static void bm_error_handler(const char *msg)
{
    snprintf(bm_last_message, sizeof bm_last_message, "%s", msg);
    if (bm_guard) {
        jmp_buf *to = bm_guard;
        bm_guard = NULL;
        longjmp(*to, 1);
    }
    fprintf(stderr, "bobsim: MuJoCo error: %s\n", msg);
}

static void bm_warning_handler(const char *msg)
{
    snprintf(bm_last_message, sizeof bm_last_message, "%s", msg);
}

static void bm_ready(void)
{
    static int done = 0;
    if (!done) {
        mju_user_error = bm_error_handler;
        mju_user_warning = bm_warning_handler;
        done = 1;
    }
}

static void ctx_free(bm_ctx *s)
{
    if (!s) return;
    if (s->d) mj_deleteData(s->d);
    if (s->mm) mj_deleteModel(s->mm);
    plan_free(&s->plan);
    free(s->mbody);
    free(s->jx);
    free(s->jy);
    free(s->jr);
    free(s->djx);
    free(s->djr);
    free(s->js);
    free(s->djs);
    free(s->slider_rel0);
    free(s->site);
    free(s->point_body);
    free(s->point_k);
    free(s->slip0);
    free(s->pos);
    free(s->vel);
    free(s->qprev);
    free(s->qwork);
    free(s->loads);
    free(s->chain);
    free(s->chain_tension);
    free(s->chain_taut);
    free(s->road_eq);
    free(s->wheel_raw);
    free(s->wheel_load);
    free(s->jac);
    free(s);
}

static double body_phi(const bm_ctx *s, int b)
{
    double phi = s->plan.phi0[b];
    for (int c = b; c >= 0; c = s->plan.parent[c])
        if (s->jr[c] >= 0) phi += s->d->qpos[s->jr[c]];
    return phi;
}

static double tendon_value(const bm_ctx *s, const bm_tendon *t)
{
    double v = 0;
    for (int k = 0; k < t->nterms; k++)
        v += t->coef[k] * s->d->qpos[s->jr[t->body[k]]];
    return v;
}

/* Where MuJoCo has slider k's point (on the sliding body) and its line's two points (on
 * the guide, or the fixed points), after mj_kinematics. */
static void slider_points(const bm_ctx *s, int k, double pt[2], double a[2], double b[2])
{
    const bob_model *m = s->m;
    const bob_slider *sl = &m->sliders[k];
    const double *x = s->d->site_xpos;
    int id = s->site[sl->body * BOB_BODY_MAX_POINTS +
                     bob_body_point_slot(&m->bodies[sl->body], sl->point)];
    pt[0] = x[3 * id];
    pt[1] = x[3 * id + 1];
    int ends[2] = {sl->line_a, sl->line_b};
    double *out[2] = {a, b};
    for (int e = 0; e < 2; e++) {
        if (sl->guide == BOB_GROUND) {
            out[e][0] = m->points[ends[e]].x;
            out[e][1] = m->points[ends[e]].y;
        } else {
            int g = s->site[sl->guide * BOB_BODY_MAX_POINTS +
                            bob_body_point_slot(&m->bodies[sl->guide], ends[e])];
            out[e][0] = x[3 * g];
            out[e][1] = x[3 * g + 1];
        }
    }
}

/* The angle of slider k's body (its basis vector, points 0 -> 1) from its line (rad, in
 * (-pi, pi]), from MuJoCo's sites: the tree keeps it by construction, so a change is a
 * bug, not softness. */
static double slider_angle(const bm_ctx *s, int k)
{
    const bob_slider *sl = &s->m->sliders[k];
    const double *x = s->d->site_xpos;
    int i0 = s->site[sl->body * BOB_BODY_MAX_POINTS],
        i1 = s->site[sl->body * BOB_BODY_MAX_POINTS + 1];
    double pt[2], a[2], b[2];
    slider_points(s, k, pt, a, b);
    double ex = x[3 * i1] - x[3 * i0], ey = x[3 * i1 + 1] - x[3 * i0 + 1];
    double ux = b[0] - a[0], uy = b[1] - a[1];
    return atan2(ux * ey - uy * ex, ux * ex + uy * ey);
}

/* Positions and velocities of the points, gaps and residuals; after mj_kinematics,
 * mj_comPos and mj_comVel on the current qpos, qvel. With the Euler and implicit
 * integrators MuJoCo's qvel after a step is the chord rate of that step in the joint
 * coordinates (qpos1 = qpos0 + h qvel1), second-order accurate at the step's midpoint;
 * the rates at the step's end are extrapolated, qdot(t1) = qvel1 + (qvel1 - qvel0) / 2,
 * second order too, and the points' velocities follow from them at the end pose
 * (J(q1) qdot(t1)). Extrapolating the points' velocities J(q1) qvel1 instead puts the
 * midpoint's rates on the end pose: off by (h/2) dJ/dt qdot, h/2 omega^2 r for a point at
 * r on a turning body, first order. The qvel after the step is kept in qprev (for the
 * next extrapolation) and left in MuJoCo's state. At t = 0 the velocity is the initial
 * one. */
static void read_state(bm_ctx *s)
{
    const bob_model *m = s->m;
    const mjModel *mm = s->mm;
    mjData *d = s->d;
    int nv = mm->nv, ext = s->extrapolate && s->steps > 0;
    if (ext) {
        memcpy(s->qwork, d->qvel, sizeof *d->qvel * (size_t)nv);
        for (int i = 0; i < nv; i++)
            d->qvel[i] = s->qwork[i] + 0.5 * (s->qwork[i] - s->qprev[i]);
        mj_comVel(mm, d);
    }
    for (int p = 0; p < m->npoints; p++) {
        int b = s->point_body[p];
        if (b < 0) {
            s->pos[2 * p] = m->points[p].x;
            s->pos[2 * p + 1] = m->points[p].y;
            s->vel[2 * p] = s->vel[2 * p + 1] = 0;
            continue;
        }
        int id = s->site[b * BOB_BODY_MAX_POINTS + s->point_k[p]];
        double v6[6];
        mj_objectVelocity(mm, d, mjOBJ_SITE, id, v6, 0);
        s->pos[2 * p] = d->site_xpos[3 * id];
        s->pos[2 * p + 1] = d->site_xpos[3 * id + 1];
        s->vel[2 * p] = v6[3];
        s->vel[2 * p + 1] = v6[4];
    }
    if (ext) {
        memcpy(d->qvel, s->qwork, sizeof *d->qvel * (size_t)nv);
        mj_comVel(mm, d);
    }
    memcpy(s->qprev, d->qvel, sizeof *d->qvel * (size_t)nv);
    double gap = 0;
    for (int b = 0; b < m->nbodies; b++)
        for (int k = 0; k < m->bodies[b].npoints; k++) {
            int p = m->bodies[b].point[k];
            int id = s->site[b * BOB_BODY_MAX_POINTS + k];
            const double *q = &s->d->site_xpos[3 * id];
            double ref[2] = {s->pos[2 * p], s->pos[2 * p + 1]};
            if (m->points[p].fixed) {
                ref[0] = m->points[p].x;
                ref[1] = m->points[p].y;
            }
            gap = fmax(gap, hypot(q[0] - ref[0], q[1] - ref[1]));
        }
    for (int k = 0; k < m->nsliders; k++) { /* the slider's point off its line */
        double pt[2], a[2], b[2];
        slider_points(s, k, pt, a, b);
        double ux = b[0] - a[0], uy = b[1] - a[1];
        gap = fmax(gap, fabs(ux * (pt[1] - a[1]) - uy * (pt[0] - a[0])) / hypot(ux, uy));
    }
    double slip = 0;
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        gap = fmax(gap, fabs(s->pos[2 * wh->hub + 1] - wh->radius));
        slip = fmax(slip,
                    fabs(s->pos[2 * wh->hub] + wh->radius * body_phi(s, wh->body) - s->slip0[w]));
    }
    s->violation = fmax(gap, slip);
    s->max_slip = fmax(s->max_slip, slip);
    /* the angle equalities' residuals */
    const bm_plan *pl = &s->plan;
    double ang = 0;
    if (pl->driver_tendon >= 0)
        ang = fabs(tendon_value(s, &pl->tendon[pl->driver_tendon]) -
                   pl->driver_sense * s->d->qpos[s->clock_q]);
    for (int l = 0; l < m->nlinks; l++) {
        double self = tendon_value(s, &pl->tendon[pl->tendon_self[l]]);
        double in =
            pl->tendon_input[l] >= 0 ? tendon_value(s, &pl->tendon[pl->tendon_input[l]]) : 0.0;
        ang = fmax(ang, fabs(self - pl->tendon_ratio[l] * in));
    }
    for (int k = 0; k < m->nsliders; k++) /* a slider's body turning on its guide */
        ang = fmax(ang, fabs(remainder(slider_angle(s, k) - s->slider_rel0[k], 2 * M_PI)));
    s->angle_now = ang;
    s->max_angle = fmax(s->max_angle, ang);
}

static bob_status fail_at(bm_ctx *s, bob_error *err, bob_status st, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static bob_status fail_at(bm_ctx *s, bob_error *err, bob_status st, const char *fmt, ...)
{
    char cause[BOB_MSG_MAX / 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cause, sizeof cause, fmt, ap);
    va_end(ap);
    bob_error_set(err, s->m, NULL, "MuJoCo backend failed at t = %.6f s: %s", s->t + s->h, cause);
    return st;
}

static int find_id(const mjModel *mm, int type, const char *name)
{
    return mj_name2id(mm, type, name);
}

/* Loads the MJCF (text in memory, or a file) and maps the names. */
static bob_status load_model(bm_ctx *s, const char *xml, const char *path, bob_error *err)
{
    const bob_model *m = s->m;
    char msg[512] = "";
    jmp_buf env;
    bm_ready();
    if (setjmp(env)) {
        bm_guard = NULL;
        bob_error_set(err, m, NULL, "MuJoCo backend: MuJoCo refused the model: %s",
                      bm_last_message);
        return BOB_ERR_INPUT;
    }
    bm_guard = &env;
    if (xml) {
        mjVFS *vfs = malloc(sizeof *vfs);
        if (!vfs) {
            bm_guard = NULL;
            return BOB_ERR_INTERNAL;
        }
        mj_defaultVFS(vfs);
        int len = (int)strlen(xml);
        if (mj_makeEmptyFileVFS(vfs, "bobsim.xml", len) == 0) {
            int i = mj_findFileVFS(vfs, "bobsim.xml");
            memcpy(vfs->filedata[i], xml, (size_t)len);
            s->mm = mj_loadXML("bobsim.xml", vfs, msg, sizeof msg);
        }
        mj_deleteVFS(vfs);
        free(vfs);
    } else {
        s->mm = mj_loadXML(path, NULL, msg, sizeof msg);
    }
    if (!s->mm) {
        bm_guard = NULL;
        bob_error_set(err, m, NULL, "MuJoCo backend: MuJoCo cannot load %s: %s",
                      xml ? "the model it was given" : path, msg);
        return BOB_ERR_INPUT;
    }
    s->d = mj_makeData(s->mm);
    bm_guard = NULL;
    if (!s->d) return BOB_ERR_INTERNAL;
    char name[NAME_SIZE];
    for (int b = 0; b < m->nbodies; b++) {
        body_name(m, b, name);
        s->mbody[b] = find_id(s->mm, mjOBJ_BODY, name);
        const char *which[4] = {"x", "y", "rz", "s"};
        int *qa[4] = {s->jx, s->jy, s->jr, s->js};
        for (int k = 0; k < 4; k++) {
            joint_name(m, b, which[k], name);
            int j = find_id(s->mm, mjOBJ_JOINT, name);
            qa[k][b] = j >= 0 ? s->mm->jnt_qposadr[j] : -1;
            if (k == 0) s->djx[b] = j >= 0 ? s->mm->jnt_dofadr[j] : -1;
            if (k == 2) s->djr[b] = j >= 0 ? s->mm->jnt_dofadr[j] : -1;
            if (k == 3) s->djs[b] = j >= 0 ? s->mm->jnt_dofadr[j] : -1;
        }
        for (int k = 0; k < m->bodies[b].npoints; k++) {
            site_name(m, b, k, name);
            s->site[b * BOB_BODY_MAX_POINTS + k] = find_id(s->mm, mjOBJ_SITE, name);
            if (s->site[b * BOB_BODY_MAX_POINTS + k] < 0) s->mbody[b] = -1;
        }
        int kind = s->plan.kind[b];
        int slides = kind == KIND_SLIDE || kind == KIND_GSLIDE;
        if (s->mbody[b] < 0 || (s->jr[b] < 0) != slides || (s->js[b] < 0) == slides ||
            ((kind == KIND_WHEEL || kind == KIND_PLANAR) && s->jx[b] < 0) ||
            (kind == KIND_PLANAR && s->jy[b] < 0)) {
            bob_error_set(err, m, &m->bodies[b].src,
                          "MuJoCo backend: the MJCF lacks the body, joints or sites of '%s'",
                          m->bodies[b].name);
            return BOB_ERR_INPUT;
        }
    }
    s->clock_q = s->clock_dof = -1;
    if (s->plan.driver_tendon >= 0) {
        int j = find_id(s->mm, mjOBJ_JOINT, "clock");
        if (j < 0) {
            bob_error_set(err, m, NULL, "MuJoCo backend: the MJCF lacks the clock joint");
            return BOB_ERR_INPUT;
        }
        s->clock_q = s->mm->jnt_qposadr[j];
        s->clock_dof = s->mm->jnt_dofadr[j];
    }
    return BOB_OK;
}

static bob_status mujoco_step(void *ctx, bob_error *err);
static int chain_rows(bm_ctx *s);

/* The chain constraints and the wheels' road equalities of the free-running variant: their
 * ids, the rows at the start, and each chain tendon's inverse weight at the start (MuJoCo
 * computes it when it compiles, where the coefficients are still 0; it scales the soft
 * constraint's regularization, as for every other row): J M^-1 J^T. */
static bob_status chain_setup(bm_ctx *s, const bob_initial *init, bob_error *err)
{
    const bob_model *m = s->m;
    mjModel *mm = s->mm;
    mjData *d = s->d;
    char name[NAME_SIZE];
    for (int w = 0; w <= m->nwheels; w++)
        s->road_eq[w] = -1;
    if (s->plan.road_loads)
        for (int w = 0; w < m->nwheels; w++) {
            snprintf(name, sizeof name, "road%d", w);
            s->road_eq[w] = find_id(mm, mjOBJ_EQUALITY, name);
            if (s->road_eq[w] < 0) {
                bob_error_set(err, m, NULL, "MuJoCo backend: the MJCF lacks the equality %s", name);
                return BOB_ERR_INPUT;
            }
        }
    for (int k = 0; k < m->nchains; k++) {
        const bob_chain *ck = &m->chains[k];
        s->chain_taut[k] = 1;
        s->chain_tension[k] = NAN; /* a prescribed chain force */
        if (ck->model != BOB_CHAIN_CONSTRAINT) continue;
        bm_chain *ch = &s->chain[s->nchain++];
        snprintf(name, sizeof name, "tchain%d", k);
        ch->tendon = find_id(mm, mjOBJ_TENDON, name);
        snprintf(name, sizeof name, "chain%d", k);
        ch->eq = ck->freewheel ? -1 : find_id(mm, mjOBJ_EQUALITY, name);
        if (ch->tendon < 0 || (!ck->freewheel && ch->eq < 0) ||
            (ck->freewheel && !mm->tendon_limited[ch->tendon])) {
            bob_error_set(err, m, &ck->src,
                          "MuJoCo backend: the MJCF lacks the chain's tendon or its equality");
            return BOB_ERR_INPUT;
        }
        bob_status st =
            bob_chain_row_init(m, k, init->pos, s->plan.phi0[ck->ring_body],
                               s->plan.phi0[ck->cog_body], &ch->row, "MuJoCo backend", err);
        if (st != BOB_OK) return st;
        ch->taut = ch->taut_prev = 1;
    }
    if (!s->nchain) return BOB_OK;
    chain_rows(s);
    mj_fwdPosition(mm, d);
    int nv = mm->nv;
    double *x = s->jac, *jrow = s->jac + nv;
    for (int i = 0; i < s->nchain; i++) {
        int t = s->chain[i].tendon, adr = mm->tendon_adr[t];
        memset(jrow, 0, sizeof *jrow * (size_t)nv);
        for (int w = 0; w < mm->tendon_num[t]; w++)
            jrow[mm->jnt_dofadr[mm->wrap_objid[adr + w]]] = mm->wrap_prm[adr + w];
        mj_solveM(mm, d, x, jrow, 1);
        double iw = 0;
        for (int k = 0; k < nv; k++)
            iw += jrow[k] * x[k];
        mm->tendon_invweight0[t] = iw;
    }
    return BOB_OK;
}

/* The leapfrog start (Euler and implicit). Read as leapfrog, the qvel MuJoCo carries is
 * the joint rates of the half step before the current time; starting it with qdot(0) is
 * an O(h) error, h/2 qddot(0), in the initial condition (a time shift of half a step:
 * first order on any motion that starts with an acceleration). A trial step from the
 * initial state, with the loads at t = 0, gives h qddot(0) = qvel1 - qvel0 for every
 * joint (the clock's included); MuJoCo's state is then put back and started with
 * qvel(-h/2) = qvel0 - (qvel1 - qvel0) / 2, the reported state at t = 0 staying the
 * initial one and qvel(-h/2) the first extrapolation's previous rates. */
static bob_status half_kick_pass(bm_ctx *s, double back, bob_error *err)
{
    const mjModel *mm = s->mm;
    mjData *d = s->d;
    int nq = mm->nq, nv = mm->nv, n2 = 2 * s->m->npoints;
    size_t size = (size_t)nq + 2 * (size_t)nv + 2 * (size_t)n2 + 1;
    double *save = malloc(sizeof *save * size);
    if (!save) {
        bob_error_set(err, s->m, NULL, "MuJoCo backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    double *qpos = save, *qvel = qpos + nq, *warm = qvel + nv, *pos = warm + nv, *vel = pos + n2;
    memcpy(qpos, d->qpos, sizeof *save * (size_t)nq);
    memcpy(qvel, d->qvel, sizeof *save * (size_t)nv);
    memcpy(warm, d->qacc_warmstart, sizeof *save * (size_t)nv);
    memcpy(pos, s->pos, sizeof *save * (size_t)n2);
    memcpy(vel, s->vel, sizeof *save * (size_t)n2);
    double time = d->time, violation = s->violation, angle = s->angle_now;
    bm_chain *rows = malloc(sizeof *rows * ((size_t)s->nchain + 1));
    if (!rows) {
        free(save);
        bob_error_set(err, s->m, NULL, "MuJoCo backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    memcpy(rows, s->chain, sizeof *rows * (size_t)s->nchain);
    bob_status st = mujoco_step(s, err);
    if (st == BOB_OK) {
        /* the chains' rows as at t = 0; their tensions and the road's loads the trial
         * step's, those of t = 0 */
        for (int i = 0; i < s->nchain; i++) {
            bm_chain *ch = &s->chain[i];
            ch->row = rows[i].row;
            ch->taut_prev = ch->taut;
            ch->lambda_prev = ch->lambda;
            s->chain_tension[ch->row.chain] = ch->lambda;
        }
        for (int w = 0; w < s->m->nwheels; w++)
            s->wheel_load[w] = s->wheel_raw[w];
        for (int i = 0; i < nv; i++)
            d->qvel[i] = qvel[i] - back * (d->qvel[i] - qvel[i]);
        memcpy(d->qpos, qpos, sizeof *save * (size_t)nq);
        memcpy(d->qacc_warmstart, warm, sizeof *save * (size_t)nv);
        d->time = time;
        mj_kinematics(mm, d);
        mj_comPos(mm, d);
        mj_comVel(mm, d);
        memcpy(s->qprev, d->qvel, sizeof *save * (size_t)nv);
        memcpy(s->pos, pos, sizeof *save * (size_t)n2);
        memcpy(s->vel, vel, sizeof *save * (size_t)n2);
        s->t = 0;
        s->steps = 0;
        s->solver_iterations = 0;
        s->violation = violation;
        /* the trial step's clock power is that of t = 0 */
        s->driver_power = s->power_raw;
        s->max_angle = s->max_slip = 0;
        s->angle_now = angle;
    }
    free(rows);
    free(save);
    return st;
}

/* The rolling resistance takes the road's normal loads of the step's start, which the
 * start does not know: trial steps that go back to the start (back = 0) give them (each
 * takes the loads of the one before, as in the natural solver's start), then the
 * half-kick's own. */
static bob_status half_kick(bm_ctx *s, bob_error *err)
{
    for (int pass = 0; pass < 3 && s->m->resistance.crr > 0; pass++) {
        bob_status st = half_kick_pass(s, 0.0, err);
        if (st != BOB_OK) return st;
    }
    return half_kick_pass(s, 0.5, err);
}

static bob_status create_common(const bob_model *m, const bob_initial *init, double dt,
                                const char *path, void **ctx, bob_error *err)
{
    *ctx = NULL;
    bob_mujoco_options o = bob_mujoco_get_options();
    bob_status st = bob_mujoco_check_options(&o, dt, err);
    if (st != BOB_OK) return st;
    st = validate(m, init, dt, err);
    if (st != BOB_OK) return st;
    bm_ctx *s = calloc(1, sizeof *s);
    if (!s) return BOB_ERR_INTERNAL;
    s->m = m;
    s->h = dt;
    st = make_plan(m, init, &s->plan, err);
    if (st != BOB_OK) {
        free(s);
        return st;
    }
    int nb = m->nbodies, np = m->npoints;
    s->mbody = calloc((size_t)nb, sizeof(int));
    s->jx = calloc((size_t)nb, sizeof(int));
    s->jy = calloc((size_t)nb, sizeof(int));
    s->jr = calloc((size_t)nb, sizeof(int));
    s->djx = calloc((size_t)nb, sizeof(int));
    s->djr = calloc((size_t)nb, sizeof(int));
    s->js = calloc((size_t)nb, sizeof(int));
    s->djs = calloc((size_t)nb, sizeof(int));
    s->slider_rel0 = calloc((size_t)m->nsliders + 1, sizeof(double));
    s->site = calloc((size_t)nb * BOB_BODY_MAX_POINTS, sizeof(int));
    s->point_body = calloc((size_t)np, sizeof(int));
    s->point_k = calloc((size_t)np, sizeof(int));
    s->slip0 = calloc((size_t)m->nwheels + 1, sizeof(double));
    s->pos = calloc((size_t)np * 2, sizeof(double));
    s->vel = calloc((size_t)np * 2, sizeof(double));
    s->loads = calloc((size_t)bob_loads_max(m) + 1, sizeof *s->loads);
    s->chain = calloc((size_t)m->nchains + 1, sizeof *s->chain);
    s->chain_tension = calloc((size_t)m->nchains + 1, sizeof(double));
    s->chain_taut = calloc((size_t)m->nchains + 1, sizeof(int));
    s->road_eq = calloc((size_t)m->nwheels + 1, sizeof(int));
    s->wheel_raw = calloc((size_t)m->nwheels + 1, sizeof(double));
    s->wheel_load = calloc((size_t)m->nwheels + 1, sizeof(double));
    if (!s->mbody || !s->jx || !s->jy || !s->jr || !s->djx || !s->djr || !s->js || !s->djs ||
        !s->slider_rel0 || !s->site || !s->point_body || !s->point_k || !s->slip0 || !s->pos ||
        !s->vel || !s->loads || !s->chain || !s->chain_tension || !s->chain_taut || !s->road_eq ||
        !s->wheel_raw || !s->wheel_load) {
        ctx_free(s);
        bob_error_set(err, m, NULL, "MuJoCo backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    char *xml = NULL;
    if (!path) {
        st = plan_mjcf(m, init, dt, &o, &s->plan, &xml, err);
        if (st != BOB_OK) {
            ctx_free(s);
            return st;
        }
    }
    st = load_model(s, xml, path, err);
    free(xml);
    if (st != BOB_OK) {
        if (st == BOB_ERR_INTERNAL && !err->msg[0])
            bob_error_set(err, m, NULL, "MuJoCo backend: out of memory");
        ctx_free(s);
        return st;
    }
    s->qprev = calloc((size_t)s->mm->nv + 1, sizeof(double));
    s->qwork = calloc((size_t)s->mm->nv + 1, sizeof(double));
    s->jac = calloc((size_t)s->mm->nv * 12 + 1, sizeof(double));
    if (!s->qprev || !s->qwork || !s->jac) {
        ctx_free(s);
        bob_error_set(err, m, NULL, "MuJoCo backend: out of memory");
        return BOB_ERR_INTERNAL;
    }
    for (int p = 0; p < np; p++) {
        s->point_body[p] = bob_model_body_of_point(m, p);
        s->point_k[p] =
            s->point_body[p] >= 0 ? bob_body_point_slot(&m->bodies[s->point_body[p]], p) : -1;
    }
    /* the start: every joint at 0 (the MJCF is written at the initial state), rates */
    mjData *d = s->d;
    mj_resetData(s->mm, d);
    for (int b = 0; b < nb; b++) {
        const double *q = &s->plan.qvel[3 * b];
        if (s->djx[b] >= 0) d->qvel[s->djx[b]] = q[0];
        if (s->jy[b] >= 0) {
            char name[NAME_SIZE];
            joint_name(m, b, "y", name);
            d->qvel[s->mm->jnt_dofadr[find_id(s->mm, mjOBJ_JOINT, name)]] = q[1];
        }
        if (s->djr[b] >= 0) d->qvel[s->djr[b]] = q[2];
        if (s->djs[b] >= 0) d->qvel[s->djs[b]] = q[0];
    }
    if (s->clock_dof >= 0) d->qvel[s->clock_dof] = s->plan.clock_speed;
    s->extrapolate = o.integrator != BOB_MJ_RK4;
    if (path) s->extrapolate = s->mm->opt.integrator != mjINT_RK4; /* the file's integrator */
    mj_kinematics(s->mm, d);
    mj_comPos(s->mm, d);
    mj_comVel(s->mm, d);
    for (int w = 0; w < m->nwheels; w++) {
        const bob_wheel *wh = &m->wheels[w];
        s->slip0[w] = init->pos[2 * wh->hub] + wh->radius * s->plan.phi0[wh->body];
    }
    for (int k = 0; k < m->nsliders; k++)
        s->slider_rel0[k] = slider_angle(s, k);
    read_state(s); /* the points, which the chains' rows take */
    if ((st = chain_setup(s, init, err)) != BOB_OK) {
        ctx_free(s);
        return st;
    }
    memcpy(s->warn0, (int[mjNWARNING]){0}, sizeof s->warn0);
    for (int i = 0; i < mjNWARNING; i++)
        s->warn0[i] = d->warning[i].number;
    read_state(s);
    s->max_angle = s->max_slip = 0;
    if (s->extrapolate && (st = half_kick(s, err)) != BOB_OK) {
        ctx_free(s);
        return st;
    }
    *ctx = s;
    return BOB_OK;
}

static bob_status mujoco_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                                bob_error *err)
{
    return create_common(m, init, dt, NULL, ctx, err);
}

bob_status bob_mujoco_create_from_file(const bob_model *m, const bob_initial *init, double dt,
                                       const char *path, void **ctx, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_mujoco_create_from_file", "m");
    if (!init) return bob_null_arg(err, "bob_mujoco_create_from_file", "init");
    if (!path) return bob_null_arg(err, "bob_mujoco_create_from_file", "path");
    if (!ctx) return bob_null_arg(err, "bob_mujoco_create_from_file", "ctx");
    return create_common(m, init, dt, path, ctx, err);
}

/* Before a step: each chain's row. The tendon's coefficients become the gradient of Phi
 * in the joint coordinates (the run's direction e on the two tangent points' Jacobians:
 * dPhi/dt = e . (v_cog(t2) - v_ring(t1))), and the offset of its equality, or its upper
 * limit, is set so that the row's residual is Phi itself. 0 when a chain has no run. */
static int chain_rows(bm_ctx *s)
{
    const bob_model *m = s->m;
    mjModel *mm = s->mm;
    const mjData *d = s->d;
    int nv = mm->nv;
    for (int i = 0; i < s->nchain; i++) {
        bm_chain *ch = &s->chain[i];
        const bob_chain *ck = &m->chains[ch->row.chain];
        if (!bob_chain_row_eval(m, s->pos, body_phi(s, ck->ring_body), body_phi(s, ck->cog_body),
                                &ch->row))
            return 0;
        /* grad Phi = G . (J_cog(c_cog) - J_ring(c_ring)) - w_r J_ring,z + w_c J_cog,z */
        const double *cr = &s->pos[2 * ck->ring_centre], *cc = &s->pos[2 * ck->cog_centre];
        mjtNum p1[3] = {cr[0], cr[1], 0}, p2[3] = {cc[0], cc[1], 0};
        mjtNum *j1 = s->jac, *j2 = s->jac + 3 * nv, *r1 = s->jac + 6 * nv, *r2 = s->jac + 9 * nv;
        mj_jac(mm, d, j1, r1, p1, s->mbody[ck->ring_body]);
        mj_jac(mm, d, j2, r2, p2, s->mbody[ck->cog_body]);
        const double *g = ch->row.g;
        int t = ch->tendon, adr = mm->tendon_adr[t];
        double len = 0;
        for (int w = 0; w < mm->tendon_num[t]; w++) {
            int jnt = mm->wrap_objid[adr + w], dof = mm->jnt_dofadr[jnt];
            double c = g[0] * (j2[dof] - j1[dof]) + g[1] * (j2[nv + dof] - j1[nv + dof]) -
                       ch->row.w_ring * r1[2 * nv + dof] + ch->row.w_cog * r2[2 * nv + dof];
            mm->wrap_prm[adr + w] = c;
            len += c * d->qpos[mm->jnt_qposadr[jnt]];
        }
        if (ch->eq >= 0) {
            mm->eq_data[mjNEQDATA * ch->eq] = len - mm->tendon_length0[t] - ch->row.phi;
        } else {
            mm->tendon_range[2 * t + 1] = len - ch->row.phi; /* the limit's distance is -Phi */
            mm->tendon_range[2 * t] = mm->tendon_range[2 * t + 1] - 1000.0;
        }
    }
    return 1;
}

/* The force (efc_force) of the constraint row of the given type and object, 0 if none is
 * active. */
static double efc_force_of(const mjData *d, int type, int id)
{
    for (int i = 0; i < d->nefc; i++)
        if (d->efc_type[i] == type && d->efc_id[i] == id) return d->efc_force[i];
    return 0.0;
}

/* After a step: the chains' tensions and the road's loads (the rows' forces, those of the
 * step's start, extrapolated a whole step to its end while a chain stays taut), the
 * freewheel taking up a slack run, the chain's residual in the violation. 0 when a chain
 * has no run. */
static int chain_update(bm_ctx *s)
{
    const bob_model *m = s->m;
    const mjData *d = s->d;
    for (int w = 0; w < m->nwheels && s->road_eq[0] >= 0; w++) {
        double n = efc_force_of(d, mjCNSTR_EQUALITY, s->road_eq[w]); /* N, > 0 pushing up */
        s->wheel_load[w] = s->extrapolate && s->steps > 1 ? 2 * n - s->wheel_raw[w] : n;
        s->wheel_raw[w] = n;
    }
    for (int i = 0; i < s->nchain; i++) {
        bm_chain *ch = &s->chain[i];
        const bob_chain *ck = &m->chains[ch->row.chain];
        /* the generalized force of the row is -lambda grad Phi: the equality's force is
         * -lambda, the upper limit's (whose Jacobian is -grad Phi) lambda */
        double lam = ch->eq >= 0 ? -efc_force_of(d, mjCNSTR_EQUALITY, ch->eq)
                                 : efc_force_of(d, mjCNSTR_LIMIT_TENDON, ch->tendon);
        ch->lambda_prev = ch->lambda;
        ch->taut_prev = ch->taut;
        ch->lambda = lam;
        ch->taut = !ck->freewheel || lam > 0;
        if (!bob_chain_row_eval(m, s->pos, body_phi(s, ck->ring_body), body_phi(s, ck->cog_body),
                                &ch->row))
            return 0;
        if (ck->freewheel && !ch->taut && ch->row.phi < 0) {
            ch->row.c0 += ch->row.phi; /* the cog overran: the freewheel takes the slack up */
            ch->row.phi = 0;
        }
        int both = ch->taut && ch->taut_prev && s->extrapolate && s->steps > 1;
        s->chain_tension[ch->row.chain] = both ? 2 * lam - ch->lambda_prev : lam;
        if (ck->freewheel) /* the extrapolation's overshoot at a release */
            s->chain_tension[ch->row.chain] = fmax(s->chain_tension[ch->row.chain], 0.0);
        s->chain_taut[ch->row.chain] = ch->taut;
        double gap = ck->freewheel ? fmax(ch->row.phi, 0.0) : fabs(ch->row.phi);
        s->violation = fmax(s->violation, gap);
    }
    return 1;
}

static bob_status step_guarded(bm_ctx *s, bob_error *err)
{
    const bob_model *m = s->m;
    mjData *d = s->d;
    const mjModel *mm = s->mm;
    /* the rolling resistance with the road's loads now (those reported at t) */
    int nl = bob_loads_eval_rolling(m, s->pos, s->vel, s->t, BOB_LOADS_ALL,
                                    m->resistance.crr > 0 ? s->wheel_load : NULL, s->loads);
    memset(d->xfrc_applied, 0, sizeof(mjtNum) * 6 * (size_t)mm->nbody);
    for (int i = 0; i < nl; i++) {
        const bob_load *l = &s->loads[i];
        if (!isfinite(l->f[0]) || !isfinite(l->f[1]) || !isfinite(l->torque) ||
            !isfinite(l->p[0]) || !isfinite(l->p[1]))
            return fail_at(s, err, BOB_ERR_DIVERGED, "a load on body '%s' is not finite",
                           l->body >= 0 ? m->bodies[l->body].name : "ground");
        if (l->body < 0) continue;
        int id = s->mbody[l->body];
        const double *c = &d->xipos[3 * id];
        double *x = &d->xfrc_applied[6 * id];
        x[0] += l->f[0];
        x[1] += l->f[1];
        x[5] += l->torque + (l->p[0] - c[0]) * l->f[1] - (l->p[1] - c[1]) * l->f[0];
    }
    if (s->nchain && !chain_rows(s))
        return fail_at(s, err, BOB_ERR_DIVERGED, "the chain's sprockets overlap");
    mj_step(mm, d);
    s->solver_iterations += d->solver_iter;
    for (int i = 0; i < mjNWARNING; i++)
        if (d->warning[i].number != s->warn0[i])
            return fail_at(s, err, BOB_ERR_DIVERGED, "MuJoCo warned (%s%s%s) and reset its state",
                           i == mjWARN_BADQACC     ? "bad acceleration"
                           : i == mjWARN_BADQVEL   ? "bad velocity"
                           : i == mjWARN_BADQPOS   ? "bad position"
                           : i == mjWARN_CNSTRFULL ? "too many constraints"
                                                   : "warning",
                           bm_last_message[0] ? ": " : "", bm_last_message);
    if (!bob_all_finite(d->qpos, mm->nq) || !bob_all_finite(d->qvel, mm->nv))
        return fail_at(s, err, BOB_ERR_DIVERGED, "the state is not finite");
    mj_kinematics(mm, d);
    mj_comPos(mm, d);
    mj_comVel(mm, d);
    s->t += s->h;
    s->steps++;
    read_state(s);
    if (!chain_update(s)) return fail_at(s, err, BOB_ERR_DIVERGED, "the chain's sprockets overlap");
    if (!(s->violation <= MAX_GAP))
        return fail_at(s, err, BOB_ERR_DIVERGED,
                       "the joints came apart (largest gap %.3g m; the step is too large, the "
                       "equalities too soft or the mechanism locked)",
                       s->violation);
    if (!(s->angle_now <= MAX_ANGLE_ERROR))
        return fail_at(s, err, BOB_ERR_DIVERGED,
                       "an angle relation, the driver or a slider's angle is %.3g rad off its "
                       "target",
                       s->angle_now);
    double power = 0;
    if (s->clock_dof >= 0) power = -d->qfrc_constraint[s->clock_dof] * d->qvel[s->clock_dof];
    /* the clock's reaction of this step is a constraint force of the step's start (forces
     * at the whole steps, velocities at the half steps): extrapolate a whole step */
    s->driver_power = s->extrapolate && s->steps > 1 ? 2 * power - s->power_raw : power;
    s->power_raw = power;
    return BOB_OK;
}

static bob_status mujoco_step(void *ctx, bob_error *err)
{
    bm_ctx *s = ctx;
    if (s->broken) {
        bob_error_set(err, s->m, NULL,
                      "MuJoCo backend: the model was abandoned after a MuJoCo error");
        return BOB_ERR_DIVERGED;
    }
    jmp_buf env;
    if (setjmp(env)) {
        bm_guard = NULL;
        s->broken = 1;
        bob_error_set(err, s->m, NULL, "MuJoCo backend: MuJoCo failed at t = %.6f s: %s",
                      s->t + s->h, bm_last_message);
        return BOB_ERR_DIVERGED;
    }
    bm_guard = &env;
    bm_last_message[0] = 0;
    bob_status st = step_guarded(s, err);
    bm_guard = NULL;
    return st;
}

static void mujoco_state(const void *ctx, bob_backend_state *out)
{
    const bm_ctx *s = ctx;
    out->t = s->t;
    out->pos = s->pos;
    out->vel = s->vel;
    out->violation = s->violation;
    out->driver_power = s->driver_power;
    out->wheel_load = s->road_eq[0] >= 0 ? s->wheel_load : NULL; /* free-running only */
    out->link_torque = NULL;
    out->chain_tension = s->nchain ? s->chain_tension : NULL;
    out->chain_slack = 0;
    for (int k = 0; k < s->m->nchains; k++)
        out->chain_slack |= !s->chain_taut[k];
}

static void mujoco_stats(const void *ctx, bob_solver_stats *out)
{
    const bm_ctx *s = ctx;
    memset(out, 0, sizeof *out);
    out->steps = s->steps;
    out->newton_iterations = s->solver_iterations; /* MuJoCo's constraint solver, all steps */
}

void bob_mujoco_drift(const void *ctx, double *angle, double *slip)
{
    if (!ctx || !angle || !slip) return;
    const bm_ctx *s = ctx;
    *angle = s->max_angle;
    *slip = s->max_slip;
}

static void mujoco_destroy(void *ctx)
{
    ctx_free(ctx);
}

#else /* without MuJoCo */

int bob_mujoco_available(void)
{
    return 0;
}

#ifndef BOB_MUJOCO_ABSENT_TEXT
#define BOB_MUJOCO_ABSENT_TEXT "bobsim was built without MuJoCo"
#endif

const char *bob_mujoco_absent_reason(void)
{
    return BOB_MUJOCO_ABSENT_TEXT[0] ? BOB_MUJOCO_ABSENT_TEXT : "bobsim was built without MuJoCo";
}

static bob_status mujoco_create(const bob_model *m, const bob_initial *init, double dt, void **ctx,
                                bob_error *err)
{
    (void)init;
    (void)dt;
    *ctx = NULL;
    bob_error_set(err, m, NULL, "the mujoco backend is not built: %s", bob_mujoco_absent_reason());
    return BOB_ERR_INPUT;
}

bob_status bob_mujoco_create_from_file(const bob_model *m, const bob_initial *init, double dt,
                                       const char *path, void **ctx, bob_error *err)
{
    (void)path;
    return mujoco_create(m, init, dt, ctx, err);
}

static bob_status mujoco_step(void *ctx, bob_error *err)
{
    (void)ctx;
    bob_error_set(err, NULL, NULL, "MuJoCo backend: not built");
    return BOB_ERR_INTERNAL;
}

static void mujoco_state(const void *ctx, bob_backend_state *out)
{
    (void)ctx;
    memset(out, 0, sizeof *out);
}

static void mujoco_stats(const void *ctx, bob_solver_stats *out)
{
    (void)ctx;
    memset(out, 0, sizeof *out);
}

void bob_mujoco_drift(const void *ctx, double *angle, double *slip)
{
    (void)ctx;
    *angle = *slip = 0;
}

static void mujoco_destroy(void *ctx)
{
    (void)ctx;
}

#endif

const bob_backend_ops bob_backend_mujoco = {
    .name = "mujoco",
    .create = mujoco_create,
    .step = mujoco_step,
    .state = mujoco_state,
    .stats = mujoco_stats,
    .destroy = mujoco_destroy,
};
