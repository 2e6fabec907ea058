/* Design optimization: the generic engine (optim/engine.c) and the bike-design problem
 * (bike/design.c).
 *
 * Checks that:
 *  - the engine finds a known optimum: minimize (x - 0.3)^2 + (y - 0.7)^2 on [0, 1]^2
 *    subject to x + y <= 0.8, whose optimum (0.2, 0.6) lies on the constraint, with every
 *    algorithm (COBYLA and AUGLAG-BOBYQA tightly, the global ISRES and DIRECT-L loosely);
 *  - an infeasible start is handled (from (1, 1), outside the constraint), and so is a
 *    start where the evaluation fails (a region that "cannot assemble"): the failures get
 *    a finite graded penalty, are counted, and the run still ends at the optimum;
 *  - a constraint that cannot be met (x + y >= 3 on [0, 1]^2) is caught at the optimum:
 *    no feasible design, the violated constraint named;
 *  - NLopt's return codes are checked: a broken NLopt set-up (lower bound above upper)
 *    is reported as an error naming NLOPT_INVALID_ARGS, not a silent success; bad
 *    settings and unknown algorithm names are refused;
 *  - the four-bar's link masses follow their lengths (density on bars and on 3-point
 *    bodies, which stand for three bars: mass, centre of mass, inertia);
 *  - the four-bar bike assembles as designed (rear axle ~0.415 m behind the bottom
 *    bracket, shock ~0.22 m), its shock is matched to the single pivot's wheel rate, and a
 *    design that moves the bottom bracket is reported with its constraint violated by name;
 *  - from the Table 7 initial design with moving legs, the default algorithm (COBYLA) with
 *    the default budget finds a feasible design with at least 80 % less damper power; the
 *    optimum written back as a model file loads again and re-simulates to the same power,
 *    and on the ODE backend (when built) the reduction holds too;
 *  - the engine's penalties: a failed evaluation's objective and constraints are the
 *    graded penalty (sign and slope against the distance from the start, on every failed
 *    row of the history), failures are counted, the best design is the lowest feasible,
 *    and NLopt itself ends on the constrained optimum (its constraint tolerance);
 *  - on the purpose-built pivot bike, each design constraint is made active on purpose
 *    (the shock outside its stroke at either end, the swing arm 5 % lighter and heavier,
 *    the pivot higher and lower) and its value equals its definition computed here again
 *    (scale: 1 = violated by one tolerance; both sides of the two-sided ones);
 *  - a stroke that assembles only in part is infeasible, and the optimizer does not return
 *    it: the pivot bike with a stroke whose compressed end the linkage cannot reach at a
 *    low pivot (the shortest length |PE2| - |PE1| in closed form), started there.
 *
 * What the expected values are: the quadratic problems' optima, the penalties and the
 * constraint values are analytic (closed form or the documented definition recomputed);
 * the link masses are analytic (density x length); the four-bar's axle 0.415 m behind
 * the bottom bracket and shock ~0.22 m are published (the study's Table 7 design); the
 * 80 % power reduction is a regression floor (the optimizer's own result, ~91 % at commit
 * 979606c), not validation; the optimum is re-derived by the optimization in this test,
 * not read from models/four_bar_optimum.yaml.
 */
#include "natural.h"
#include "design.h"
#include "testutil.h"

#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- analytic problems -------------------------------------------------------------- */

typedef struct quad {
    double fail_above; /* > 0: evaluations with x > fail_above fail (as a linkage that
                          cannot assemble), degree x - fail_above */
    int impossible;    /* the constraint x + y >= 3 instead of x + y <= 0.8 */
    int calls;
    double last[2]; /* the last design evaluated */
} quad;

static bob_status quad_eval(void *ctx, const double *x, bob_opt_eval *e)
{
    quad *q = ctx;
    q->calls++;
    q->last[0] = x[0];
    q->last[1] = x[1];
    if (q->fail_above > 0 && x[0] > q->fail_above) {
        e->status = BOB_ERR_ASSEMBLY;
        e->failure_degree = x[0] - q->fail_above;
        snprintf(e->msg, sizeof e->msg, "does not assemble");
        return e->status;
    }
    e->objective = (x[0] - 0.3) * (x[0] - 0.3) + (x[1] - 0.7) * (x[1] - 0.7);
    e->cons[0] = q->impossible ? 3 - (x[0] + x[1]) : x[0] + x[1] - 0.8;
    e->extra[0] = x[0] + x[1];
    e->status = BOB_OK;
    return BOB_OK;
}

static bob_opt_problem quad_problem(quad *q, double x0, double y0)
{
    bob_opt_problem p = {0};
    p.nvars = 2;
    snprintf(p.var_names[0], BOB_NAME_MAX, "x");
    snprintf(p.var_names[1], BOB_NAME_MAX, "y");
    p.x0[0] = x0;
    p.x0[1] = y0;
    p.upper[0] = p.upper[1] = 1;
    p.ncons = 1;
    snprintf(p.con_names[0], BOB_NAME_MAX, "sum");
    p.nextra = 1;
    snprintf(p.extra_names[0], BOB_NAME_MAX, "x_plus_y");
    p.evaluate = quad_eval;
    p.ctx = q;
    return p;
}

static void test_known_optimum(void)
{
    static const struct {
        bob_opt_algo algo;
        int evals;
        double tol;
    } cases[] = {
        {BOB_ALGO_COBYLA, 400, 2e-3},
        {BOB_ALGO_AUGLAG, 3000, 5e-3},
        {BOB_ALGO_ISRES, 6000, 5e-2},
        {BOB_ALGO_DIRECT, 3000, 5e-2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        quad q = {0};
        bob_opt_problem p = quad_problem(&q, 0.5, 0.1);
        bob_opt_settings s = bob_default_opt_settings();
        s.algo = cases[i].algo;
        s.max_evals = cases[i].evals;
        s.xtol_rel = 1e-7;
        s.ftol_rel = 0;
        s.cons_tol = 1e-6;
        bob_opt_result r;
        bob_error err = {{0}};
        bob_status st = bob_opt_run(&p, &s, &r, &err);
        const char *name = bob_opt_algo_name(cases[i].algo);
        CHECK(st == BOB_OK, "%s: status %d: %s", name, st, err.msg);
        CHECK(r.nlopt_code > 0, "%s: NLopt code %d (%s)", name, r.nlopt_code, r.nlopt_text);
        CHECK(r.feasible, "%s: no feasible design", name);
        CHECK_NEAR(r.x[0], 0.2, cases[i].tol, name);
        CHECK_NEAR(r.x[1], 0.6, cases[i].tol, name);
        CHECK(r.evals <= cases[i].evals, "%s: %d evaluations over the budget %d", name, r.evals,
              cases[i].evals);
        CHECK(q.calls == r.evals, "%s: %d problem calls for %d evaluations (cache)", name, q.calls,
              r.evals);
        CHECK(r.cache_hits > 0, "%s: the constraint call should hit the cache", name);
        /* NLopt itself ends on the constrained optimum, not only the engine's record of the
         * best feasible design: COBYLA's and AUGLAG's last evaluations lie at (0.2, 0.6).
         * The constraint tolerance handed to NLopt (the engine's cons_tol, 1e-6) does not
         * decide that: given 0.3 or 1 instead, both end at the same point after the same
         * evaluations (measured by breaking it; COBYLA's linear models and AUGLAG's
         * multipliers steer onto the constraint either way). What it does decide is when
         * AUGLAG stops: told the tolerance it stops on xtol after 278 evaluations; told 0 it
         * runs on to an ftol stop after 1001, at the same point
         * (regression of NLopt's behaviour, libnlopt 2.7.1 of Debian, at commit 247b61e) */
        if (cases[i].algo == BOB_ALGO_COBYLA || cases[i].algo == BOB_ALGO_AUGLAG) {
            CHECK_NEAR(q.last[0], 0.2, cases[i].tol, "NLopt's last evaluation x");
            CHECK_NEAR(q.last[1], 0.6, cases[i].tol, "NLopt's last evaluation y");
        }
        if (cases[i].algo == BOB_ALGO_AUGLAG)
            CHECK(r.nlopt_code == NLOPT_XTOL_REACHED && r.evals < 500,
                  "AUGLAG: %s after %d evaluations (the constraint tolerance given to NLopt "
                  "lets it stop on xtol, ~278)",
                  r.nlopt_text, r.evals);
        printf("known optimum, %-7s %5d evaluations: (%.5f, %.5f), %s\n", name, r.evals, r.x[0],
               r.x[1], r.nlopt_text);
    }
}

static void test_infeasible_start(void)
{
    /* outside the constraint */
    quad q = {0};
    bob_opt_problem p = quad_problem(&q, 1.0, 1.0);
    bob_opt_settings s = bob_default_opt_settings();
    s.max_evals = 400;
    s.xtol_rel = 1e-7;
    s.ftol_rel = 0;
    bob_opt_result r;
    bob_error err = {{0}};
    bob_status st = bob_opt_run(&p, &s, &r, &err);
    CHECK(st == BOB_OK, "infeasible start: %s", err.msg);
    CHECK(!bob_opt_eval_feasible(&p, &r.initial, s.cons_tol), "the start should be infeasible");
    CHECK(r.feasible, "infeasible start: no feasible design found");
    CHECK_NEAR(r.x[0], 0.2, 2e-3, "infeasible start x");
    CHECK_NEAR(r.x[1], 0.6, 2e-3, "infeasible start y");
    CHECK(r.infeasible > 0, "infeasible evaluations not counted");

    /* the start fails to evaluate: penalized, counted, and the run goes on */
    quad qf = {.fail_above = 0.9};
    p = quad_problem(&qf, 1.0, 1.0);
    char hist[600];
    CHECK(test_scratch("history.csv", hist, sizeof hist), "no scratch directory");
    s.history = hist;
    st = bob_opt_run(&p, &s, &r, &err);
    CHECK(st == BOB_OK, "failing start: %s", err.msg);
    CHECK(r.initial.status == BOB_ERR_ASSEMBLY, "the start should fail (%d)", r.initial.status);
    CHECK(isfinite(r.initial.objective) && r.initial.objective >= 1e3,
          "failed evaluation: penalty %g should be finite and large", r.initial.objective);
    CHECK(r.failures >= 1, "failures not counted");
    CHECK(r.feasible, "failing start: no feasible design found");
    printf("failing start: %d evaluations (%d failed), (%.5f, %.5f), %s\n", r.evals, r.failures,
           r.x[0], r.x[1], r.nlopt_text);
    CHECK_NEAR(r.x[0], 0.2, 2e-3, "failing start x");
    CHECK_NEAR(r.x[1], 0.6, 2e-3, "failing start y");
    /* a failed evaluation's penalty (analytic, from the engine's definition): objective
     * penalty (1 + degree + distance) and every constraint 1 + degree + distance, degree
     * the problem's (here x - 0.9), distance |x - x0| over the bounds' range: at the start
     * (1, 1) degree 0.1 and distance 0, so 1.1 exactly, a violated constraint */
    CHECK_NEAR(r.initial.cons[0], 1.1, 1e-12, "failed start: its constraint (violated by 1.1)");
    CHECK_NEAR(r.initial.objective, 1100, 1e-9, "failed start: its penalty");
    remove(hist);
    /* a working start (0.5, 0.5) next to a failing region x > 0.55 that COBYLA's first
     * steps (0.15 of the range) reach */
    quad qs = {.fail_above = 0.55};
    p = quad_problem(&qs, 0.5, 0.5);
    st = bob_opt_run(&p, &s, &r, &err);
    CHECK(st == BOB_OK && r.feasible, "failing region: %s", err.msg);
    CHECK_NEAR(r.x[0], 0.2, 2e-3, "failing region x");
    CHECK_NEAR(r.x[1], 0.6, 2e-3, "failing region y");
    /* the history has a header and one row per evaluation; every failed row has the graded
     * penalty, which grows with the distance from the start (slope: the penalty), so it
     * leads back towards the working start; failures are counted; the best feasible design
     * is the lowest feasible row */
    FILE *f = fopen(hist, "r");
    CHECK(f != NULL, "no history written");
    if (f) {
        char line[1024];
        int rows = 0, failed = 0, bad_penalty = 0, far_failed = 0;
        double best_row = INFINITY;
        CHECK(fgets(line, sizeof line, f) && strncmp(line,
                                                     "eval,seconds,status,feasible,x,y,"
                                                     "objective,sum,x_plus_y,message",
                                                     58) == 0,
              "history header: %s", line);
        while (fgets(line, sizeof line, f)) {
            int ev, status, feas;
            double secs, x, y, obj, con;
            rows++;
            if (sscanf(line, "%d,%lf,%d,%d,%lf,%lf,%lf,%lf", &ev, &secs, &status, &feas, &x, &y,
                       &obj, &con) != 8) {
                CHECK(0, "history row %d unreadable: %s", rows, line);
                continue;
            }
            if (feas) best_row = fmin(best_row, obj);
            if (status == 0) continue;
            failed++;
            double dist = hypot(x - 0.5, y - 0.5), grade = 1 + (x - 0.55) + dist;
            if (fabs(obj - 1e3 * grade) > 1e-5 * obj || fabs(con - grade) > 1e-5 * grade)
                bad_penalty++;
            if (dist > 0.05) far_failed++;
        }
        fclose(f);
        CHECK(rows == r.evals, "history: %d rows for %d evaluations", rows, r.evals);
        CHECK(failed == r.failures, "history: %d failed rows, %d failures counted", failed,
              r.failures);
        CHECK(bad_penalty == 0, "%d failed rows without the penalty 1e3 (1 + degree + distance)",
              bad_penalty);
        CHECK(far_failed > 0, "no failed design away from the start: the slope is not checked");
        CHECK(r.best.objective <= best_row * (1 + 1e-8),
              "best %.9g W above the lowest feasible row %.9g", r.best.objective, best_row);
    }
    remove(hist);
}

static void test_violated_at_optimum(void)
{
    quad q = {.impossible = 1};
    bob_opt_problem p = quad_problem(&q, 0.5, 0.5);
    bob_opt_settings s = bob_default_opt_settings();
    s.max_evals = 200;
    bob_opt_result r;
    bob_error err = {{0}};
    bob_status st = bob_opt_run(&p, &s, &r, &err);
    CHECK(st == BOB_OK, "impossible constraint: %s", err.msg);
    CHECK(!r.feasible, "a design meeting x + y >= 3 on [0, 1]^2 was reported");
    CHECK(r.worst_con == 0, "the violated constraint not named (%d)", r.worst_con);
    CHECK(r.best.cons[0] > 0.9, "its value %g should show the violation (>= 1)", r.best.cons[0]);
}

static void break_bounds(void *opt)
{
    nlopt_set_lower_bounds1((nlopt_opt)opt, 2.0); /* above the upper bound 1 */
}

static void test_nlopt_errors(void)
{
    quad q = {0};
    bob_opt_problem p = quad_problem(&q, 0.5, 0.1);
    bob_opt_settings s = bob_default_opt_settings();
    bob_opt_result r;
    bob_error err = {{0}};
    s.tamper = break_bounds;
    bob_status st = bob_opt_run(&p, &s, &r, &err);
    CHECK(st == BOB_ERR_INPUT, "broken bounds: status %d, not an error", st);
    CHECK(strstr(err.msg, "INVALID_ARGS") != NULL, "message should name the code: %s", err.msg);
    CHECK(r.nlopt_code == NLOPT_INVALID_ARGS, "code %d", r.nlopt_code);

    s = bob_default_opt_settings();
    s.max_evals = 0;
    CHECK(bob_opt_run(&p, &s, &r, &err) == BOB_ERR_INPUT, "max_evals 0 accepted");
    s = bob_default_opt_settings();
    s.algo = (bob_opt_algo)99;
    CHECK(bob_opt_run(&p, &s, &r, &err) == BOB_ERR_INPUT, "algorithm 99 accepted");
    s = bob_default_opt_settings();
    s.initial_step = 0;
    CHECK(bob_opt_run(&p, &s, &r, &err) == BOB_ERR_INPUT, "initial step 0 accepted");
    p.lower[0] = 0.6; /* x0 = 0.5 below it */
    s = bob_default_opt_settings();
    CHECK(bob_opt_run(&p, &s, &r, &err) == BOB_ERR_INPUT, "x0 outside the bounds accepted");
    bob_opt_algo a;
    CHECK(bob_opt_algo_parse("neldermead", &a) != 0, "unknown algorithm name accepted");
    CHECK(bob_opt_algo_parse("direct", &a) == 0 && a == BOB_ALGO_DIRECT, "direct not parsed");
}

/* ---- the four-bar bike -------------------------------------------------------------- */

static void test_four_bar_geometry(void)
{
    bob_model *m;
    bob_error err = {{0}};
    bob_load_options lo = bob_default_load_options();
    bob_status st = bob_model_load("models/four_bar.yaml", &lo, &m, &err);
    CHECK(st == BOB_OK, "four_bar.yaml: %s", err.msg);
    if (st != BOB_OK) return;
    CHECK(m->nbodies == 12 && m->npoints == 18, "%d bodies, %d points", m->nbodies, m->npoints);
    CHECK(bob_model_ncoordinates(m) == 40, "%d coordinates", bob_model_ncoordinates(m));
    /* link masses from their lengths: a 3-point body with a density is three bars */
    const bob_body *rt = &m->bodies[bob_model_find_body(m, "rear_triangle")];
    const bob_body *cs = &m->bodies[bob_model_find_body(m, "chain_stay")];
    const bob_body *rk = &m->bodies[bob_model_find_body(m, "rocker")];
    CHECK_NEAR(rt->mass, 1.2 * (0.045 + 0.371 + 0.345), 1e-12, "rear-triangle mass (kg)");
    CHECK_NEAR(cs->mass, 1.6 * 0.373, 1e-12, "chain-stay mass (kg)");
    CHECK_NEAR(rk->mass, 0.8 * (0.115 + 0.075 + 0.170), 1e-12, "rocker mass (kg)");
    {
        /* centre of mass and inertia of the three bars, computed here again */
        double L[3], mid[3][2], cx = 0, cy = 0, tot = 0, in = 0;
        for (int k = 0; k < 3; k++) {
            const double *p0 = rt->local[k], *p1 = rt->local[(k + 1) % 3];
            L[k] = hypot(p1[0] - p0[0], p1[1] - p0[1]);
            mid[k][0] = 0.5 * (p0[0] + p1[0]);
            mid[k][1] = 0.5 * (p0[1] + p1[1]);
            tot += L[k];
            cx += L[k] * mid[k][0];
            cy += L[k] * mid[k][1];
        }
        cx /= tot;
        cy /= tot;
        for (int k = 0; k < 3; k++)
            in += 1.2 * L[k] * (L[k] * L[k] / 12 + pow(mid[k][0] - cx, 2) + pow(mid[k][1] - cy, 2));
        CHECK_NEAR(rt->com[0], cx, 1e-12, "rear-triangle com x (m)");
        CHECK_NEAR(rt->com[1], cy, 1e-12, "rear-triangle com y (m)");
        CHECK_NEAR(rt->inertia, in, 1e-12, "rear-triangle inertia (kg m^2)");
    }
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double lr, y;
    st = bob_bike_leverage(m, &r, r.s_sag, 1e-4, &lr, &y, &err);
    CHECK(st == BOB_OK, "leverage: %s", err.msg);
    CHECK_NEAR(r.s_sag, 0.22, 0.005, "shock eye to eye at sag (m)");
    /* the axle in frame coordinates, at sag */
    double s = r.s_sag, travel;
    int ok;
    double *pos = malloc(sizeof *pos * 2 * (size_t)m->npoints);
    bob_bike_sweep(m, &r, &s, 1, &travel, &ok, pos, NULL, &err);
    CHECK(ok, "sweep at sag: %s", err.msg);
    if (ok) {
        double axle[2], horst[2], p18[2], p17[2];
        int p5 = bob_model_find_point(m, "5"), p7 = bob_model_find_point(m, "7");
        bob_bike_frame_local(m, &r, pos, &pos[2 * p5], axle);
        bob_bike_frame_local(m, &r, pos, &pos[2 * p7], horst);
        bob_bike_frame_local(m, &r, pos, &pos[2 * bob_model_find_point(m, "18")], p18);
        bob_bike_frame_local(m, &r, pos, &pos[2 * bob_model_find_point(m, "17")], p17);
        CHECK_NEAR(axle[0], -0.415, 0.005, "axle behind the BB (m)");
        CHECK(horst[0] > axle[0] && horst[1] < axle[1],
              "Horst pivot (%g, %g) not ahead of and "
              "below the axle (%g, %g)",
              horst[0], horst[1], axle[0], axle[1]);
        CHECK(p18[1] > p17[1], "point 18 not above the rocker pivot");
        printf("four-bar at sag: axle (%.4f, %.4f) m, shock %.4f m, leverage %.4f\n", axle[0],
               axle[1], s, lr);
    }
    free(pos);
    /* matched shock (tools/match_shock): wheel rate and damping at the wheel at sag equal
     * to the single pivot's, within 0.5 % */
    bob_model *sp;
    st = bob_model_load("models/single_pivot.yaml", &lo, &sp, &err);
    CHECK(st == BOB_OK, "single_pivot.yaml: %s", err.msg);
    if (st == BOB_OK) {
        bob_bike_refs rs;
        bob_bike_refs_find(sp, &rs);
        double lrs;
        st = bob_bike_leverage(sp, &rs, rs.s_sag, 1e-4, &lrs, NULL, &err);
        CHECK(st == BOB_OK, "single-pivot leverage: %s", err.msg);
        double kw = m->springs[m->shock].rate / (lr * lr);
        double kws = sp->springs[sp->shock].rate / (lrs * lrs);
        double cw = m->springs[m->shock].damping / (lr * lr);
        double cws = sp->springs[sp->shock].damping / (lrs * lrs);
        CHECK_NEAR(kw, kws, 0.005 * kws, "wheel rate, four-bar vs single pivot (N/m)");
        CHECK_NEAR(cw, cws, 0.005 * cws, "damping at the wheel, four-bar vs single pivot (N s/m)");
        bob_model_free(sp);
    }
    bob_model_free(m);
}

static void test_design_constraint_named(void)
{
    bob_design_options o = bob_default_design_options();
    o.hold_driver = 0;
    o.dt = 5e-3;
    o.revolutions = 3;
    bob_design *d;
    bob_error err = {{0}};
    bob_status st = bob_design_create("models/four_bar.yaml", &o, &d, &err);
    CHECK(st == BOB_OK, "design: %s", err.msg);
    if (st != BOB_OK) return;
    const bob_opt_problem *p = bob_design_problem(d);
    CHECK(p->nvars == 7, "%d design variables (the 7 of Table 7)", p->nvars);
    CHECK(p->ncons == 11, "%d constraints (the 11 of include/bobsim/design.h)", p->ncons);
    bob_opt_eval e0 = {0}, e = {0};
    p->evaluate(p->ctx, p->x0, &e0);
    CHECK(e0.status == BOB_OK && bob_opt_eval_feasible(p, &e0, 1e-6),
          "the initial design should be feasible (%s)", e0.msg);
    /* chain stay at its longest, main pivot at its lowest and furthest back: the bottom
     * bracket and the wheelbase move by more than 10 mm */
    double x[BOB_OPT_MAX_VARS];
    memcpy(x, p->x0, sizeof x);
    int bb = -1, wb = -1;
    for (int i = 0; i < p->ncons; i++) {
        if (strcmp(p->con_names[i], "bb_height") == 0) bb = i;
        if (strcmp(p->con_names[i], "wheelbase") == 0) wb = i;
    }
    for (int i = 0; i < p->nvars; i++) {
        if (strcmp(p->var_names[i], "L7_16") == 0) x[i] = p->upper[i];
        if (strcmp(p->var_names[i], "y16L") == 0) x[i] = p->lower[i];
        if (strcmp(p->var_names[i], "x16L") == 0) x[i] = p->lower[i];
    }
    p->evaluate(p->ctx, x, &e);
    CHECK(bb >= 0 && wb >= 0, "bb_height / wheelbase constraints missing");
    if (bb >= 0 && wb >= 0) {
        CHECK(e.status != BOB_OK || e.cons[bb] > 0 || e.cons[wb] > 0,
              "a design moving the BB by %.1f mm and the wheelbase by %.1f mm passes",
              1e3 * (e.extra[BOB_X_BB_HEIGHT] - e0.extra[BOB_X_BB_HEIGHT]),
              1e3 * (e.extra[BOB_X_WHEELBASE] - e0.extra[BOB_X_WHEELBASE]));
        printf("moved design: bb_height %.3g, wheelbase %.3g (> 0: violated)\n", e.cons[bb],
               e.cons[wb]);
    }
    bob_design_free(d);
}

/* ---- the design constraints, each made active on purpose ------------------------------ */

#define PIVOT_BIKE "models/validation/pivot_bike.yaml"

static int con_of(const bob_opt_problem *p, const char *name)
{
    for (int i = 0; i < p->ncons; i++)
        if (strcmp(p->con_names[i], name) == 0) return i;
    CHECK(0, "no constraint '%s'", name);
    return 0;
}

/* What the constraints measure, computed here again from the model file with the
 * variables as overrides: geometry at static sag, the shock's range during a run, the
 * wheel's travel and the signed leverage ratio over the stroke. */
typedef struct measured {
    double wb, bb, s_eq, smin, smax, travel, lo, hi, rise, mass;
} measured;

static measured measure_design(const bob_opt_problem *p, const double *x,
                               const bob_design_options *o, double lever_sign)
{
    measured r = {0};
    bob_override ov[BOB_OPT_MAX_VARS];
    for (int i = 0; i < p->nvars; i++)
        ov[i] = (bob_override){p->var_names[i], x[i]};
    bob_load_options lo = bob_default_load_options();
    lo.overrides = ov;
    lo.noverrides = p->nvars;
    bob_model *m;
    bob_error err = {{0}};
    if (bob_model_load(PIVOT_BIKE, &lo, &m, &err) != BOB_OK) {
        CHECK(0, "%s", err.msg);
        return r;
    }
    r.mass = m->bodies[bob_model_find_body(m, "swing_arm")].mass;
    int F = bob_model_find_point(m, "F"), R = bob_model_find_point(m, "R");
    int B = bob_model_find_point(m, "B");
    bob_run_options ro = bob_default_run_options();
    ro.dt = o->dt;
    ro.revolutions = o->revolutions;
    ro.steady = o->steady; /* the evaluation the design makes */
    bob_run run;
    if (bob_simulate(m, &ro, &run, &err) != BOB_OK) {
        CHECK(0, "%s", err.msg);
        bob_model_free(m);
        return r;
    }
    const double *q = run.equilibrium.pos; /* at sag */
    r.wb = hypot(q[2 * F] - q[2 * R], q[2 * F + 1] - q[2 * R + 1]);
    r.bb = q[2 * B + 1];
    r.s_eq = run.s_eq;
    r.smin = INFINITY;
    r.smax = -INFINITY;
    for (int i = 0; i < run.nsamples; i++) {
        r.smin = fmin(r.smin, run.samples[i].s);
        r.smax = fmax(r.smax, run.samples[i].s);
    }
    bob_run_free(&run);
    /* the stroke [0.14, 0.19] m at 21 evenly spaced shock lengths */
    enum { N = 21 };
    bob_bike_refs refs;
    bob_bike_refs_find(m, &refs);
    size_t np = 2 * (size_t)m->npoints;
    double sl[N], tr[N], *pos = malloc(sizeof *pos * np * N),
                         *rates = malloc(sizeof *rates * np * N);
    double *work = malloc(sizeof *work * np);
    int ok[N];
    for (int k = 0; k < N; k++)
        sl[k] = 0.14 + (0.19 - 0.14) * k / (N - 1);
    CHECK(bob_bike_sweep(m, &refs, sl, N, tr, ok, pos, rates, &err) == N, "sweep: %s", err.msg);
    r.travel = fabs(tr[N - 1] - tr[0]);
    r.lo = INFINITY;
    r.hi = r.rise = -INFINITY;
    for (int k = 0; k < N; k++) {
        double lr = lever_sign * bob_bike_rate(m, &refs, &pos[k * np], &rates[k * np], R, work);
        r.lo = fmin(r.lo, lr);
        r.hi = fmax(r.hi, lr);
        if (k > 0) {
            double prev = lever_sign * bob_bike_rate(m, &refs, &pos[(k - 1) * np],
                                                     &rates[(k - 1) * np], R, work);
            r.rise = fmax(r.rise, prev - lr); /* s ascends: the travel descends */
        }
    }
    free(pos);
    free(rates);
    free(work);
    bob_model_free(m);
    return r;
}

static void test_design_constraints_scaled(void)
{
    bob_design_options o = bob_default_design_options();
    o.vars = "shock_sag,arm_mass,pivot_height";
    o.dt = 5e-3;
    o.revolutions = 2;
    o.geometry_tol = 0.002; /* m */
    o.travel_tol = 0.02;
    o.lever_tol = 0.02;
    bob_design *d;
    bob_error err = {{0}};
    bob_status st = bob_design_create(PIVOT_BIKE, &o, &d, &err);
    CHECK(st == BOB_OK, "design: %s", err.msg);
    if (st != BOB_OK) return;
    const bob_opt_problem *p = bob_design_problem(d);
    CHECK(p->ncons == 11, "%d constraints", p->ncons);
    int c_wb = con_of(p, "wheelbase"), c_bb = con_of(p, "bb_height"),
        c_sag = con_of(p, "shock_at_sag"), c_mot = con_of(p, "shock_in_motion"),
        c_mass = con_of(p, "suspension_mass"), c_tr = con_of(p, "wheel_travel"),
        c_lo = con_of(p, "leverage_min"), c_hi = con_of(p, "leverage_max"),
        c_reg = con_of(p, "regressive_leverage"), c_str = con_of(p, "stroke_assembles"),
        c_br = con_of(p, "branch");
    /* the compressing shock lifts the axle: the frame-local travel falls as s grows, so
     * the leverage ratio's sign at sag is -1 */
    const double sign = -1;
    bob_opt_eval e0 = {0};
    p->evaluate(p->ctx, p->x0, &e0);
    CHECK(e0.status == BOB_OK, "initial design: %s", e0.msg);
    measured m0 = measure_design(p, p->x0, &o, sign);
    /* analytic at the initial design: each tolerance unused, so -1 (and the shock at sag
     * 0.17 m, 20 mm inside the stroke's nearer end: -2); nothing flips or fails */
    CHECK_NEAR(e0.cons[c_wb], -1, 1e-12, "initial wheelbase constraint");
    CHECK_NEAR(e0.cons[c_bb], -1, 1e-12, "initial bb_height constraint");
    CHECK_NEAR(e0.cons[c_mass], -1, 1e-12, "initial suspension_mass constraint");
    CHECK_NEAR(e0.cons[c_tr], -1, 1e-12, "initial wheel_travel constraint");
    CHECK_NEAR(e0.cons[c_sag], -2, 1e-9, "initial shock_at_sag constraint");
    CHECK_NEAR(e0.cons[c_lo], -1, 1e-12, "initial leverage_min constraint");
    CHECK_NEAR(e0.cons[c_hi], -1, 1e-12, "initial leverage_max constraint");
    CHECK(e0.cons[c_str] == 0 && e0.cons[c_br] == 0, "initial stroke %g, branch %g", e0.cons[c_str],
          e0.cons[c_br]);
    CHECK(m0.lo > 0, "the signed leverage ratio %g should be positive", m0.lo);

    static const struct {
        const char *var;
        double value;
    } moves[] = {
        {"shock_sag", 0.195}, {"shock_sag", 0.135},   {"arm_mass", 1.575},
        {"arm_mass", 1.425},  {"pivot_height", 0.15}, {"pivot_height", 0.09},
    };
    int active_wb[2] = {0}, active_bb[2] = {0}, active_lo = 0, active_hi = 0, active_tr[2] = {0};
    for (size_t k = 0; k < sizeof moves / sizeof moves[0]; k++) {
        double x[BOB_OPT_MAX_VARS];
        memcpy(x, p->x0, sizeof x);
        for (int i = 0; i < p->nvars; i++)
            if (strcmp(p->var_names[i], moves[k].var) == 0) x[i] = moves[k].value;
        bob_opt_eval e = {0};
        p->evaluate(p->ctx, x, &e);
        char what[80];
        snprintf(what, sizeof what, "%s = %g", moves[k].var, moves[k].value);
        CHECK(e.status == BOB_OK, "%s: %s", what, e.msg);
        if (e.status != BOB_OK) continue;
        measured mk = measure_design(p, x, &o, sign);
        double tol = o.geometry_tol;
        /* each constraint: 1 means violated by one tolerance, on either side */
        double wb = (fabs(mk.wb - m0.wb) - tol) / tol, bb = (fabs(mk.bb - m0.bb) - tol) / tol;
        double sag = fmax(0.14 - mk.s_eq, mk.s_eq - 0.19) / 0.01;
        double mot = fmax(0.14 - mk.smin, mk.smax - 0.19) / 0.01;
        double mass = (fabs(mk.mass / m0.mass - 1) - o.mass_tol) / o.mass_tol;
        double tr = (fabs(mk.travel / m0.travel - 1) - o.travel_tol) / o.travel_tol;
        double lo = (m0.lo * (1 - o.lever_tol) - mk.lo) / (o.lever_tol * m0.lo);
        double hi = (mk.hi - m0.hi * (1 + o.lever_tol)) / (o.lever_tol * m0.hi);
        double reg = mk.rise / (0.02 * m0.lo) - 1;
        CHECK_NEAR(e.cons[c_wb], wb, 1e-6, what);
        CHECK_NEAR(e.cons[c_bb], bb, 1e-6, what);
        CHECK_NEAR(e.cons[c_sag], sag, 1e-9, what);
        CHECK_NEAR(e.cons[c_mot], mot, 1e-9, what);
        CHECK_NEAR(e.cons[c_mass], mass, 1e-9, what);
        CHECK_NEAR(e.cons[c_tr], tr, 1e-9, what);
        CHECK_NEAR(e.cons[c_lo], lo, 1e-9, what);
        CHECK_NEAR(e.cons[c_hi], hi, 1e-9, what);
        CHECK_NEAR(e.cons[c_reg], reg, 1e-9, what);
        printf("%-20s wheelbase %+.3f, bb %+.3f, sag %+.3f, motion %+.3f, mass %+.3f, travel "
               "%+.3f, lever min %+.3f max %+.3f, regressive %+.3f\n",
               what, e.cons[c_wb], e.cons[c_bb], e.cons[c_sag], e.cons[c_mot], e.cons[c_mass],
               e.cons[c_tr], e.cons[c_lo], e.cons[c_hi], e.cons[c_reg]);
        /* the designed activity: analytic values where the definition gives them */
        if (k < 2) {
            CHECK_NEAR(e.cons[c_sag], 0.5, 1e-9, "shock 5 mm outside the stroke at sag");
            CHECK(mot > 0.5, "%s: the run's shock travel should leave the stroke further", what);
            CHECK(k == 0 ? mk.smax > 0.19 : mk.smin < 0.14, "%s: the wrong end is active", what);
        }
        if (k == 2 || k == 3) CHECK_NEAR(e.cons[c_mass], 2.0 / 3.0, 1e-9, "mass 5 % off, 3 % tol");
        int up = mk.bb > m0.bb;
        if (wb > 0) active_wb[mk.wb > m0.wb] = 1;
        if (bb > 0) active_bb[up] = 1;
        if (tr > 0) active_tr[mk.travel > m0.travel] = 1;
        if (lo > 0) active_lo = 1;
        if (hi > 0) active_hi = 1;
    }
    /* every constraint was violated at least once, the two-sided ones on both sides */
    CHECK(active_wb[0] && active_wb[1], "wheelbase not violated on both sides (%d %d)",
          active_wb[0], active_wb[1]);
    CHECK(active_bb[0] && active_bb[1], "bb_height not violated on both sides (%d %d)",
          active_bb[0], active_bb[1]);
    CHECK(active_tr[0] && active_tr[1], "wheel_travel not violated on both sides (%d %d)",
          active_tr[0], active_tr[1]);
    CHECK(active_lo && active_hi, "leverage_min %d, leverage_max %d never violated", active_lo,
          active_hi);
    bob_design_free(d);
}

/* A stroke that assembles only in part. The pivot bike with its main pivot lowered to
 * 80 mm and the stroke's compressed end at 66 mm: a single pivot's shock is shortest with
 * its eyes in line with the pivot, |PE2| - |PE1|, where (frame-local, the model file's
 * coordinates) P = (0, h), E1 = (-0.09, 0.22) on the swing arm, E2 = (0.08, 0.30) on the
 * frame; at h = 80 mm that is 67.7 mm, so the linkage assembles at sag (170 mm) but not at
 * full compression. The design is infeasible (1 of the 21 sweep lengths does not assemble:
 * stroke_assembles = 1/21, its message naming the length) although its damper power is the
 * lowest around; the optimizer must leave it for a pivot at or above h_c, where
 * |PE2| - |PE1| = 66 mm (analytic, by bisection), and the design it returns must
 * assemble over the whole stroke (checked here by a sweep of its own). */
static double shortest_shock(double h)
{
    return hypot(0.08, 0.30 - h) - hypot(0.09, 0.22 - h); /* m */
}

static int assembles_over(const char *path, double h, double s_lo, double s_hi, int n)
{
    bob_override ov = {"pivot_height", h};
    bob_model *m = test_load(path, -1, &ov, 1);
    bob_bike_refs refs;
    bob_bike_refs_find(m, &refs);
    double sl[64], tr[64];
    int ok[64];
    for (int k = 0; k < n; k++)
        sl[k] = s_lo + (s_hi - s_lo) * k / (n - 1);
    bob_error err = {{0}};
    int done = bob_bike_sweep(m, &refs, sl, n, tr, ok, NULL, NULL, &err);
    bob_model_free(m);
    return done;
}

static void test_partial_stroke(void)
{
    char path[600];
    CHECK(test_scratch("partial_stroke.yaml", path, sizeof path), "no scratch directory");
    FILE *in = fopen(PIVOT_BIKE, "r"), *out = fopen(path, "w");
    CHECK(in && out, "cannot copy %s", PIVOT_BIKE);
    if (!in || !out) {
        if (in) fclose(in);
        if (out) fclose(out);
        return;
    }
    char line[512];
    int edits = 0;
    while (fgets(line, sizeof line, in)) {
        char *v;
        if ((v = strstr(line, "pivot_height: {value: 0.12,")))
            memcpy(v + strlen("pivot_height: {value: "), "0.08", 4), edits++;
        if ((v = strstr(line, "shock_length_min: {value: 0.140,")))
            memcpy(v + strlen("shock_length_min: {value: "), "0.066", 5), edits++;
        fputs(line, out);
    }
    fclose(in);
    fclose(out);
    CHECK(edits == 2, "%d of the 2 edits of %s made", edits, PIVOT_BIKE);
    const double s_min = 0.066, s_max = 0.19, s_sag = 0.17; /* m */
    double lo = 0.06, hi = 0.18; /* the pivot's bounds; shortest_shock falls with h */
    for (int k = 0; k < 60; k++) {
        double mid = 0.5 * (lo + hi);
        if (shortest_shock(mid) > s_min)
            lo = mid;
        else
            hi = mid;
    }
    double h_c = 0.5 * (lo + hi);
    CHECK(shortest_shock(0.08) > s_min && shortest_shock(0.08) < s_sag, "the design: %g m",
          shortest_shock(0.08));
    /* the geometry itself, without the design problem: at sag yes, fully compressed no */
    CHECK(assembles_over(path, 0.08, s_sag, s_max, 5) == 5, "h = 80 mm should assemble at sag");
    CHECK(assembles_over(path, 0.08, s_min, s_sag, 5) == 4,
          "h = 80 mm should assemble everywhere but at full compression");

    bob_design_options o = bob_default_design_options();
    o.vars = "pivot_height";
    o.dt = 5e-3;
    o.revolutions = 2;
    bob_design *d;
    bob_error err = {{0}};
    bob_status st = bob_design_create(path, &o, &d, &err);
    CHECK(st == BOB_OK, "design: %s", err.msg);
    if (st != BOB_OK) return;
    const bob_opt_problem *p = bob_design_problem(d);
    int c_str = con_of(p, "stroke_assembles");
    /* the leverage and travel constraints compare with the initial design's stroke, which
     * it does not have whole: left out (design.h); the stroke's own constraint is not */
    for (int i = 0; i < p->ncons; i++)
        CHECK(strncmp(p->con_names[i], "leverage", 8) != 0 &&
                  strcmp(p->con_names[i], "wheel_travel") != 0,
              "constraint %s kept", p->con_names[i]);
    bob_opt_eval e0 = {0};
    p->evaluate(p->ctx, p->x0, &e0);
    CHECK(e0.status == BOB_OK, "the partial design is simulated: %s", e0.msg);
    CHECK_NEAR(e0.cons[c_str], 1.0 / 21, 1e-15, "stroke_assembles at h = 80 mm (1 of 21)");
    CHECK(!bob_opt_eval_feasible(p, &e0, 1e-6), "a partly assembling stroke passes as feasible");
    CHECK(strstr(e0.msg, "stroke_assembles") && strstr(e0.msg, "1 of 21") &&
              strstr(e0.msg, "from 0.066 to 0.066 m"),
          "message: '%s'", e0.msg);

    bob_opt_settings s = bob_default_opt_settings();
    s.max_evals = 80;
    bob_opt_result r;
    st = bob_opt_run(p, &s, &r, &err);
    CHECK(st == BOB_OK, "optimize: %s", err.msg);
    CHECK(r.feasible, "no feasible design");
    if (st == BOB_OK && r.feasible) {
        double h = r.x[0];
        printf("partial stroke: start h = 80 mm (%.4f W, stroke_assembles %.4f), optimum h = "
               "%.3f mm (%.4f W), h_c = %.3f mm, %d evaluations (%d infeasible)\n",
               r.initial.objective, r.initial.cons[c_str], 1e3 * h, r.best.objective, 1e3 * h_c,
               r.evals, r.infeasible);
        CHECK(r.best.cons[c_str] == 0, "the optimum's stroke_assembles %g", r.best.cons[c_str]);
        CHECK(h >= h_c - 1e-6, "optimum pivot %.6f m below h_c %.6f m: cannot assemble", h, h_c);
        CHECK(assembles_over(path, h, s_min, s_max, 21) == 21,
              "the optimum does not assemble over the whole stroke");
        /* the partial start is the better design by power: only the constraint keeps the
         * optimizer from it, so it ends on it (the power grows with h above h_c here) */
        CHECK(r.best.objective > r.initial.objective, "optimum %.4f W, start %.4f W",
              r.best.objective, r.initial.objective);
        CHECK(h < h_c + 0.005, "optimum %.1f mm above h_c: the constraint not active",
              1e3 * (h - h_c));
        CHECK(r.infeasible > 0, "no infeasible evaluation counted");
    }
    bob_design_free(d);
    remove(path);
}

static void test_four_bar_optimum(void)
{
    bob_design_options o = bob_default_design_options();
    o.hold_driver = 0; /* moving legs */
    bob_design *d;
    bob_error err = {{0}};
    bob_status st = bob_design_create("models/four_bar.yaml", &o, &d, &err);
    CHECK(st == BOB_OK, "design: %s", err.msg);
    if (st != BOB_OK) return;
    const bob_opt_problem *p = bob_design_problem(d);
    bob_opt_settings s = bob_default_opt_settings(); /* COBYLA, 300 evaluations */
    bob_opt_result r;
    st = bob_opt_run(p, &s, &r, &err);
    CHECK(st == BOB_OK, "optimize: %s", err.msg);
    CHECK(r.feasible, "no feasible design");
    CHECK(r.initial.status == BOB_OK, "initial design: %s", r.initial.msg);
    double reduction = 1 - r.best.objective / r.initial.objective;
    CHECK(reduction >= 0.8, "damper power %.4f W -> %.4f W: only %.1f %% lower",
          r.initial.objective, r.best.objective, 100 * reduction);
    printf("four-bar, moving legs, COBYLA %d evaluations (%d failed), %.1f s: %.4f W -> %.4f W "
           "(-%.1f %%)\n",
           r.evals, r.failures, r.wall_seconds, r.initial.objective, r.best.objective,
           100 * reduction);
    /* written back, loaded again, simulated again */
    char path[600];
    CHECK(test_scratch("optimum.yaml", path, sizeof path), "no scratch directory");
    st = bob_design_write(d, r.x, path, "test optimum", &err);
    CHECK(st == BOB_OK, "write: %s", err.msg);
    bob_model *m;
    bob_load_options lo = bob_default_load_options();
    lo.hold_driver = 0;
    if (st == BOB_OK && bob_model_load(path, &lo, &m, &err) == BOB_OK) {
        bob_run_options ro = bob_default_run_options();
        ro.dt = o.dt;
        ro.steady = o.steady; /* the evaluation the optimizer made */
        bob_run run;
        st = bob_simulate(m, &ro, &run, &err);
        CHECK(st == BOB_OK, "re-simulate: %s", err.msg);
        if (st == BOB_OK) {
            CHECK_NEAR(run.metrics.damper_power, r.best.objective, 1e-9 + 1e-6 * r.best.objective,
                       "re-simulated power (W)");
            bob_run_free(&run);
        }
        /* the reduction holds on the other backend */
        const bob_backend_ops *ode = bob_backend_find("ode");
        bob_model *m0;
        if (ode && bob_model_load("models/four_bar.yaml", &lo, &m0, &err) == BOB_OK) {
            bob_run r0, r1;
            ro.backend = ode;
            bob_status s0 = bob_simulate(m0, &ro, &r0, &err);
            bob_status s1 = s0 == BOB_OK ? bob_simulate(m, &ro, &r1, &err) : s0;
            CHECK(s0 == BOB_OK && s1 == BOB_OK, "ODE backend: %s", err.msg);
            if (s0 == BOB_OK && s1 == BOB_OK) {
                double red = 1 - r1.metrics.damper_power / r0.metrics.damper_power;
                CHECK(red >= 0.8, "ODE backend: %.4f W -> %.4f W, only %.1f %% lower",
                      r0.metrics.damper_power, r1.metrics.damper_power, 100 * red);
                printf("ODE backend: %.4f W -> %.4f W (-%.1f %%)\n", r0.metrics.damper_power,
                       r1.metrics.damper_power, 100 * red);
            }
            if (s0 == BOB_OK) bob_run_free(&r0);
            if (s1 == BOB_OK) bob_run_free(&r1);
            bob_model_free(m0);
        }
        bob_model_free(m);
    } else {
        CHECK(0, "the written optimum does not load: %s", err.msg);
    }
    remove(path);
    bob_design_free(d);
}

/* --quick (for valgrind): everything but the four-bar optimization. */
int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    test_known_optimum();
    test_infeasible_start();
    test_violated_at_optimum();
    test_nlopt_errors();
    test_four_bar_geometry();
    test_design_constraint_named();
    test_design_constraints_scaled();
    test_partial_stroke();
    if (!quick) test_four_bar_optimum();
    return test_finish("test_optimize");
}
