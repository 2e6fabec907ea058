/* Suspension kinematics (bike/bike.c) against geometry known in closed form:
 * - single pivot: the swing arm's instant centre is its main pivot, and the axle moves on
 *   a circle about it (radius: the pivot-axle distance);
 * - four-bar: the rear triangle's instant centre is the intersection of the lines of its
 *   two links to the frame (chain stay 16-7, rocker 17-8), the Kennedy-Aronhold theorem;
 * - the leverage ratio integrated over the stroke gives the wheel travel;
 * - with the pivot at the chainring's centre the chain's span keeps its length and turns
 *   with the swing arm: the path between ring and cog (neither turning relative to the
 *   frame) grows by (r1 - r2) times the swing arm's rotation;
 * - the purpose-built pivot bike: instant centre, anti-squat, chain growth and kickback
 *   by hand from their definitions.
 * - the designer's single pivot (tests/models/kinem_single_pivot.yaml): leverage ratio,
 *   its slope, the wheel force and wheel rate of its linear spring (the second derivative
 *   of the spring's energy over the travel), the sag as % of travel, all in closed form
 *   in the swing arm's angle; anti-rise with the caliper on the swing arm (the line from
 *   the contact patch through the pivot); anti-squat per gear (the chain-line construction
 *   with each cog's pitch radius);
 * - the four-bar's anti-rise with the caliper on the chain stay: the chain stay's turn
 *   over the rear triangle's from the Horst pivot's velocity (Kennedy-Aronhold), then the
 *   brake's line construction; on the rear triangle: the line through the instant centre;
 * - both constructions by virtual work, independently: the braking loads (contact force
 *   at the axle, its moment about the axle on the caliper's body) and the driving loads
 *   (chain pull and contact force in moment balance about the axle) do no work in the
 *   suspension's motion when the contact force lies along the anti-rise / anti-squat line.
 * - one sweep of the stroke through the sag length (assembled once) against its two halves
 *   swept separately: the same configurations to 1e-11 m, also when the upper half goes
 *   beyond the linkage's reach.
 * Every expected value is analytic (a geometric construction done here); the printed
 * anti-squat and chain-growth figures of the reference bikes are reports, not checks.
 */
#include "bike.h"
#include "mechanics.h"
#include "model_file.h"
#include "natural.h"
#include "testutil.h"

#include <math.h>
#include <stdlib.h>

#define N 21

static double param(const bob_model *m, const char *name)
{
    return m->params[bob_model_find_param(m, name)].value;
}

/* Frame-local position of point name, as drawn (the frame's local coordinates). */
static void frame_local_point(const bob_model *m, const char *body, const char *name, double p[2])
{
    const bob_body *b = &m->bodies[bob_model_find_body(m, body)];
    int pt = bob_model_find_point(m, name);
    for (int k = 0; k < b->npoints; k++)
        if (b->point[k] == pt) {
            p[0] = b->local[k][0];
            p[1] = b->local[k][1];
        }
}

static void check_single_pivot(void)
{
    bob_model *m = test_load("models/single_pivot.yaml", -1, NULL, 0);
    bob_bike_kin k[N];
    bob_error err = {0};
    double lo = param(m, "shock_length_min"), hi = param(m, "shock_length_max");
    CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
    double pivot[2], axle0[2];
    frame_local_point(m, "frame", "7", pivot);
    frame_local_point(m, "rear_triangle", "5", axle0); /* in the same frame-local axes */
    double radius = hypot(axle0[0] - pivot[0], axle0[1] - pivot[1]);
    double worst_ic = 0, worst_r = 0, integral = 0;
    for (int i = 0; i < N; i++) {
        worst_ic = fmax(worst_ic, hypot(k[i].ic[0] - pivot[0], k[i].ic[1] - pivot[1]));
        worst_r =
            fmax(worst_r, fabs(hypot(k[i].axle[0] - pivot[0], k[i].axle[1] - pivot[1]) - radius));
        if (i > 0) integral += 0.5 * (k[i].leverage + k[i - 1].leverage) * (k[i].s - k[i - 1].s);
    }
    CHECK(worst_ic < 1e-6, "single pivot: instant centre %g m from the pivot", worst_ic);
    CHECK(worst_r < 1e-9, "single pivot: axle %g m off its circle", worst_r);
    CHECK_NEAR(integral, k[0].travel, 1e-4 * k[0].travel, "integral of the leverage ratio (m)");
    printf("single pivot: travel %.2f mm, leverage %.3f-%.3f, anti-squat at sag %.1f %%, "
           "chain growth %.2f mm\n",
           k[0].travel * 1e3, k[N - 1].leverage, k[0].leverage, k[N / 2].anti_squat,
           k[0].chain_growth * 1e3);
    bob_model_free(m);

    /* the pivot at the bottom bracket's centre: the chain's path cannot change */
    bob_override at_bb = {"pivot_height", 0.05};
    m = test_load("models/single_pivot.yaml", -1, &at_bb, 1);
    /* move point 7 onto the bottom bracket: frame and swing arm both give its local y */
    for (int b = 0; b < m->nbodies; b++)
        for (int j = 0; j < m->bodies[b].npoints; j++)
            if (m->bodies[b].point[j] == bob_model_find_point(m, "7")) {
                m->bodies[b].local[j][0] = 0;
                m->bodies[b].local[j][1] = 0;
            }
    int p7 = bob_model_find_point(m, "7"), p10 = bob_model_find_point(m, "10");
    m->points[p7].x = m->points[p10].x;
    m->points[p7].y = m->points[p10].y;
    int done = bob_bike_kinematics(m, lo, hi, N, k, &err);
    CHECK(done == N, "pivot at the bottom bracket: %s", err.msg);
    /* the span keeps its length and turns with the swing arm, so the path between fixed
     * points of ring and cog changes by (r1 - r2) times the swing arm's rotation */
    const bob_chain *ch = &m->chains[0];
    double worst = 0;
    for (int i = 0; i < done; i++) {
        double turn = atan2(k[i].axle[1], k[i].axle[0]) - atan2(k[N - 1].axle[1], k[N - 1].axle[0]);
        worst = fmax(worst, fabs(k[i].chain_growth - (ch->ring_radius - ch->cog_radius) * turn));
    }
    CHECK(done == N && worst < 1e-9, "pivot at the bottom bracket: chain growth off by %g m",
          worst);
    /* and its rate: the axle at frame-local x turns the arm by d travel / x, so
     * d growth / d travel = (r1 - r2) / x; the kickback rate is that over r1 (deg/m) */
    double worst_gr = 0, worst_kr = 0;
    for (int i = 0; i < done; i++) {
        double rate = (ch->ring_radius - ch->cog_radius) / k[i].axle[0];
        worst_gr = fmax(worst_gr, fabs(k[i].growth_rate - rate));
        worst_kr = fmax(worst_kr, fabs(k[i].kickback_rate - rate / ch->ring_radius * 180 / M_PI));
    }
    CHECK(worst_gr < 1e-7 && worst_kr < 1e-4,
          "pivot at the bottom bracket: growth rate off by %g, kickback rate by %g deg/m", worst_gr,
          worst_kr);
    bob_model_free(m);
}

static void check_four_bar(void)
{
    bob_model *m = test_load("models/four_bar.yaml", -1, NULL, 0);
    bob_bike_kin k[N];
    bob_error err = {0};
    double lo = param(m, "shock_length_min"), hi = param(m, "shock_length_max");
    CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
    /* positions of 7 and 8 from a sweep, frame-local, to draw the two link lines */
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double s[N], travel[N], *pos = malloc(sizeof *pos * N * 2 * m->npoints);
    int ok[N];
    for (int i = 0; i < N; i++)
        s[i] = k[i].s;
    bob_bike_sweep(m, &r, s, N, travel, ok, pos, NULL, &err);
    double p16[2], p17[2];
    frame_local_point(m, "frame", "16", p16);
    frame_local_point(m, "frame", "17", p17);
    double worst = 0;
    for (int i = 0; i < N; i++) {
        const double *pk = &pos[(size_t)i * 2 * m->npoints];
        double p7[2], p8[2];
        bob_bike_frame_local(m, &r, pk, &pk[2 * bob_model_find_point(m, "7")], p7);
        bob_bike_frame_local(m, &r, pk, &pk[2 * bob_model_find_point(m, "8")], p8);
        /* intersection of 16-7 and 17-8 */
        double d1[2] = {p7[0] - p16[0], p7[1] - p16[1]}, d2[2] = {p8[0] - p17[0], p8[1] - p17[1]};
        double den = d1[0] * d2[1] - d1[1] * d2[0];
        double t = ((p17[0] - p16[0]) * d2[1] - (p17[1] - p16[1]) * d2[0]) / den;
        double x[2] = {p16[0] + t * d1[0], p16[1] + t * d1[1]};
        /* the instant centre comes from the exact tangent of the motion, stepped 1e-7 m of
         * shock length along it: first order in that step, so ~1e-6 relative */
        worst = fmax(worst, hypot(k[i].ic[0] - x[0], k[i].ic[1] - x[1]) / hypot(x[0], x[1]));
    }
    CHECK(worst < 1e-5, "four-bar: instant centre off the links' intersection by %g (rel.)", worst);
    printf("four-bar: instant centre within %.2e (relative) of the links' intersection; "
           "leverage %.3f-%.3f, anti-squat at sag %.1f %%, chain growth %.2f mm\n",
           worst, k[0].leverage, k[N - 1].leverage, k[N / 2].anti_squat, k[0].chain_growth * 1e3);
    free(pos);
    bob_model_free(m);
}

/* The purpose-built pivot bike (models/validation/pivot_bike.yaml), every quantity by
 * hand from the documented definitions (analytic constructions on the swept positions):
 *  - instant centre: the main pivot P itself (frame-local (0, pivot_height));
 *  - anti-squat: the chain's upper run (the open common tangent of ring and cog, drawn
 *    here as the normal n at angle phi +- acos((r1 - r2) / |d|) from the centre line d,
 *    the upper one), its intersection X with the line from the axle through P, the line
 *    from the rear contact patch (axle x, road y = 0) through X; its height at the front
 *    axle over the height of the centre of mass of all bodies, in %;
 *  - chain growth: the upper path between material points of ring and cog that do not
 *    turn relative to the frame: the span |T1 T2| plus the wrap r1 g on the ring less the
 *    unwrap r2 g on the cog, g the normal's angle in the frame; relative to full
 *    extension;
 *  - kickback: the crank rotation that takes up that growth, growth / r1, in degrees. */
static void check_pivot_bike(void)
{
    bob_model *m = test_load("models/validation/pivot_bike.yaml", -1, NULL, 0);
    bob_bike_kin k[N];
    bob_error err = {0};
    const double lo = 0.14, hi = 0.19, hp = param(m, "pivot_height");
    CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double s[N], travel[N], *pos = malloc(sizeof *pos * N * 2 * m->npoints);
    int ok[N];
    for (int i = 0; i < N; i++)
        s[i] = k[i].s;
    CHECK(bob_bike_sweep(m, &r, s, N, travel, ok, pos, NULL, &err) == N, "%s", err.msg);
    const bob_chain *ch = &m->chains[0];
    int P = bob_model_find_point(m, "P"), R = bob_model_find_point(m, "R");
    int F = bob_model_find_point(m, "F"), B = bob_model_find_point(m, "B");
    double path[N], worst_ic = 0, worst_as = 0, worst_cg = 0, worst_kb = 0, as_mid = NAN;
    for (int i = 0; i < N; i++) {
        const double *q = &pos[(size_t)i * 2 * m->npoints];
        worst_ic = fmax(worst_ic, hypot(k[i].ic[0], k[i].ic[1] - hp));
        /* the upper run */
        const double *c1 = &q[2 * B], *c2 = &q[2 * R];
        double r1 = ch->ring_radius, r2 = ch->cog_radius;
        double dx = c2[0] - c1[0], dy = c2[1] - c1[1], dist = hypot(dx, dy);
        double phi = atan2(dy, dx), al = acos((r1 - r2) / dist);
        double na = phi + al, nb = phi - al, ang = sin(na) > sin(nb) ? na : nb;
        double n[2] = {cos(ang), sin(ang)};
        double t1[2] = {c1[0] + r1 * n[0], c1[1] + r1 * n[1]};
        double t2[2] = {c2[0] + r2 * n[0], c2[1] + r2 * n[1]};
        /* X: t1 + a (t2 - t1) = hub + b (P - hub) */
        const double *hub = &q[2 * R], *piv = &q[2 * P], *front = &q[2 * F];
        double u[2] = {t2[0] - t1[0], t2[1] - t1[1]}, v[2] = {piv[0] - hub[0], piv[1] - hub[1]};
        double den = u[0] * (-v[1]) - u[1] * (-v[0]);
        double a = ((hub[0] - t1[0]) * (-v[1]) - (hub[1] - t1[1]) * (-v[0])) / den;
        double X[2] = {t1[0] + a * u[0], t1[1] + a * u[1]};
        double height = X[1] / (X[0] - hub[0]) * (front[0] - hub[0]); /* from (hub x, 0) */
        double mass = 0, my = 0;
        for (int b = 0; b < m->nbodies; b++) {
            bob_pose ps = bob_body_pose(m, b, q);
            double g[2];
            bob_pose_apply(&ps, m->bodies[b].com, g);
            mass += m->bodies[b].mass;
            my += m->bodies[b].mass * g[1];
        }
        double as = 100 * height / (my / mass);
        worst_as = fmax(worst_as, fabs(k[i].anti_squat - as));
        if (i == N / 2) as_mid = as;
        /* the normal's angle in the frame */
        bob_pose fp = bob_body_pose(m, r.frame, q);
        double g = atan2(-fp.s * n[0] + fp.c * n[1], fp.c * n[0] + fp.s * n[1]);
        path[i] = hypot(u[0], u[1]) + r1 * g - r2 * g;
    }
    for (int i = 0; i < N; i++) {
        double growth = path[i] - path[N - 1];
        worst_cg = fmax(worst_cg, fabs(k[i].chain_growth - growth));
        worst_kb = fmax(worst_kb, fabs(k[i].kickback - growth / ch->ring_radius * 180 / M_PI));
    }
    printf("pivot bike by hand: instant centre %.2e m from P, anti-squat %.2e %% off (%.2f %% "
           "at s = %.4f m), chain growth %.2e m off (%.3f mm at full compression), kickback "
           "%.2e deg off\n",
           worst_ic, worst_as, as_mid, k[N / 2].s, worst_cg, k[0].chain_growth * 1e3, worst_kb);
    CHECK(worst_ic < 1e-6, "pivot bike: instant centre %g m from the pivot", worst_ic);
    CHECK(worst_as < 1e-3, "pivot bike: anti-squat off the construction by %g %%", worst_as);
    CHECK(worst_cg < 1e-9, "pivot bike: chain growth off by %g m", worst_cg);
    CHECK(worst_kb < 1e-7, "pivot bike: kickback off by %g deg", worst_kb);
    /* the construction is not degenerate: the chain pulls the axle's line, the growth and
     * the anti-squat are sizeable */
    CHECK(as_mid > 50 && k[0].chain_growth > 0.005, "degenerate case: %g %%, %g m", as_mid,
          k[0].chain_growth);
    /* the central-difference leverage ratio (bob_bike_leverage) agrees with the exact
     * tangent's at mid-stroke: d travel / d s, O(h^2) = 1e-8 apart, opposite in sign
     * (the travel rises as the shock shortens) */
    double lr;
    CHECK(bob_bike_leverage(m, &r, k[N / 2].s, 1e-4, &lr, NULL, &err) == BOB_OK, "%s", err.msg);
    CHECK_NEAR(-lr, k[N / 2].leverage, 1e-6 * k[N / 2].leverage,
               "pivot bike: central-difference leverage ratio at mid-stroke");
    free(pos);
    bob_model_free(m);
}

/* Anti-squat by hand: the chain's upper run for ring and cog radii r1, r2 (the open common
 * tangent, its normal at angle phi +- acos((r1 - r2) / |d|) from the centre line d, the
 * upper one), its intersection X with the line from the axle through the instant centre
 * icw (world), the line from the contact patch (axle x, road y = 0) through X; its height
 * at the front axle over the centre of mass's height, in %. */
static double hand_anti_squat(const bob_model *m, const double *q, double r1, double r2,
                              const double *bb, const double *hub, const double *front,
                              const double icw[2])
{
    double dx = hub[0] - bb[0], dy = hub[1] - bb[1], dist = hypot(dx, dy);
    double phi = atan2(dy, dx), al = acos((r1 - r2) / dist);
    double na = phi + al, nb = phi - al, ang = sin(na) > sin(nb) ? na : nb;
    double n[2] = {cos(ang), sin(ang)};
    double t1[2] = {bb[0] + r1 * n[0], bb[1] + r1 * n[1]};
    double t2[2] = {hub[0] + r2 * n[0], hub[1] + r2 * n[1]};
    double u[2] = {t2[0] - t1[0], t2[1] - t1[1]}, v[2] = {icw[0] - hub[0], icw[1] - hub[1]};
    double den = u[0] * (-v[1]) - u[1] * (-v[0]);
    double a = ((hub[0] - t1[0]) * (-v[1]) - (hub[1] - t1[1]) * (-v[0])) / den;
    double X[2] = {t1[0] + a * u[0], t1[1] + a * u[1]};
    double height = X[1] / (X[0] - hub[0]) * (front[0] - hub[0]);
    double com[2];
    bob_model_com(m, q, com);
    return 100 * height / com[1];
}

/* Height at the front axle of the line from the contact patch under the axle through z
 * (world), over the centre of mass's height, in %: the anti-rise of a line through z. */
static double line_height_pct(const bob_model *m, const double *q, const double *hub,
                              const double *front, const double z[2])
{
    double com[2];
    bob_model_com(m, q, com);
    return 100 * z[1] / (z[0] - hub[0]) * (front[0] - hub[0]) / com[1];
}

/* The designer's single pivot: every curve in closed form in the swing arm's angle. */
static void check_designer_pivot(void)
{
    bob_model *m = test_load("tests/models/kinem_single_pivot.yaml", -1, NULL, 0);
    CHECK(m->brake_body == bob_model_find_body(m, "swing_arm"), "brake: swing_arm");
    bob_initial init = {0};
    bob_error err = {0};
    CHECK(bob_natural_equilibrium(m, &init, &err) == BOB_OK, "statics: %s", err.msg);
    bob_initial_free(&init);
    const bob_spring *sp = &m->springs[m->shock];
    const double kspring = sp->rate, L0 = sp->free_length;
    const double lo = param(m, "shock_length_min"), hi = param(m, "shock_length_max");
    bob_bike_kin k[N];
    CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
    double P[2], R0[2], E0[2], F[2];
    frame_local_point(m, "frame", "P", P);
    frame_local_point(m, "swing_arm", "R", R0);
    frame_local_point(m, "swing_arm", "E1", E0);
    frame_local_point(m, "frame", "E2", F);
    double worst_s = 0, worst_lr = 0, worst_slope = 0, worst_fw = 0, worst_kw = 0, kw_sag = 0;
    for (int i = 0; i < N; i++) {
        double phi =
            atan2(k[i].axle[1] - P[1], k[i].axle[0] - P[0]) - atan2(R0[1] - P[1], R0[0] - P[0]);
        double c = cos(phi), sn = sin(phi);
        double a[2] = {c * (R0[0] - P[0]) - sn * (R0[1] - P[1]),
                       sn * (R0[0] - P[0]) + c * (R0[1] - P[1])};
        double e[2] = {c * (E0[0] - P[0]) - sn * (E0[1] - P[1]),
                       sn * (E0[0] - P[0]) + c * (E0[1] - P[1])};
        double y1 = a[0], y2 = -a[1]; /* dy/dphi, d2y/dphi2 */
        double E1[2] = {-e[1], e[0]}, E2[2] = {-e[0], -e[1]};
        double u[2] = {P[0] + e[0] - F[0], P[1] + e[1] - F[1]}, s = hypot(u[0], u[1]);
        double s1 = (u[0] * E1[0] + u[1] * E1[1]) / s;
        double s2 = (E1[0] * E1[0] + E1[1] * E1[1] + u[0] * E2[0] + u[1] * E2[1] - s1 * s1) / s;
        double ys = y1 / s1, dys = (y2 * s1 - y1 * s2) / (s1 * s1); /* d ys / d phi */
        double slope = copysign(1.0, ys) * dys / y1;
        /* the spring's energy U = k (L0 - s)^2 / 2: wheel force dU/dy, wheel rate d2U/dy2 */
        double fw = -kspring * (L0 - s) * s1 / y1;
        double dfw = -kspring * (-s1 * s1 / y1 + (L0 - s) * (s2 * y1 - s1 * y2) / (y1 * y1));
        double kw = dfw / y1;
        worst_s = fmax(worst_s, fabs(s - k[i].s));
        worst_lr = fmax(worst_lr, fabs(k[i].leverage - fabs(ys)));
        worst_slope = fmax(worst_slope, fabs(k[i].leverage_slope - slope));
        worst_fw = fmax(worst_fw, fabs(k[i].wheel_force - fw) / fabs(fw));
        worst_kw = fmax(worst_kw, fabs(k[i].wheel_rate - kw) / kw);
        if (i == N / 2) kw_sag = kw;
    }
    printf("designer's pivot: shock length %.1e m, leverage %.1e, its slope %.1e 1/m, wheel "
           "force %.1e (rel.), wheel rate %.1e (rel.; %.2f N/mm at mid-stroke) off the closed "
           "forms\n",
           worst_s, worst_lr, worst_slope, worst_fw, worst_kw, kw_sag * 1e-3);
    CHECK(worst_s < 1e-9, "designer's pivot: the angle does not give the shock length: %g m",
          worst_s);
    CHECK(worst_lr < 1e-6, "designer's pivot: leverage off by %g", worst_lr);
    CHECK(worst_slope < 1e-4, "designer's pivot: leverage slope off by %g 1/m", worst_slope);
    CHECK(worst_fw < 1e-6, "designer's pivot: wheel force off by %g (rel.)", worst_fw);
    CHECK(worst_kw < 1e-5, "designer's pivot: wheel rate off by %g (rel.)", worst_kw);
    /* the curves are not degenerate: the leverage falls by several % over the travel */
    CHECK(k[N - 1].leverage - k[0].leverage > 0.1, "degenerate leverage %g..%g", k[N - 1].leverage,
          k[0].leverage);

    /* the sag: the angle at the sag length by the law of cosines about P */
    double d[2] = {F[0] - P[0], F[1] - P[1]}, e0[2] = {E0[0] - P[0], E0[1] - P[1]};
    double ld = hypot(d[0], d[1]), le = hypot(e0[0], e0[1]), beta = atan2(d[1], d[0]);
    double alpha0 = atan2(e0[1], e0[0]), y_at[3], sv[3] = {lo, sp->sag_length, hi};
    for (int j = 0; j < 3; j++) {
        double gam = acos((ld * ld + le * le - sv[j] * sv[j]) / (2 * ld * le));
        double phi = beta + copysign(gam, remainder(alpha0 - beta, 2 * M_PI)) - alpha0;
        y_at[j] = P[1] + sin(phi) * (R0[0] - P[0]) + cos(phi) * (R0[1] - P[1]);
    }
    double sag_travel, sag_pct;
    CHECK(bob_bike_sag(m, lo, hi, &sag_travel, &sag_pct, &err) == BOB_OK, "%s", err.msg);
    double want_pct = 100 * (y_at[1] - y_at[2]) / (y_at[0] - y_at[2]);
    printf("designer's pivot: sag %.3f mm of travel = %.3f %% (law of cosines: %.3f %%)\n",
           sag_travel * 1e3, sag_pct, want_pct);
    CHECK_NEAR(sag_travel, y_at[1] - y_at[2], 1e-9, "sag travel (m)");
    CHECK_NEAR(sag_pct, want_pct, 1e-6, "sag (% of travel)");

    /* anti-rise (caliper on the swing arm) and anti-squat per cog, on the swept positions */
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double s[N], travel[N], *pos = malloc(sizeof *pos * N * 2 * m->npoints);
    int ok[N];
    for (int i = 0; i < N; i++)
        s[i] = k[i].s;
    CHECK(bob_bike_sweep(m, &r, s, N, travel, ok, pos, NULL, &err) == N, "%s", err.msg);
    int pP = bob_model_find_point(m, "P"), pR = bob_model_find_point(m, "R");
    int pF = bob_model_find_point(m, "F"), pB = bob_model_find_point(m, "B");
    double worst_ar = 0;
    for (int i = 0; i < N; i++) {
        const double *q = &pos[(size_t)i * 2 * m->npoints];
        double want = line_height_pct(m, q, &q[2 * pR], &q[2 * pF], &q[2 * pP]);
        worst_ar = fmax(worst_ar, fabs(k[i].anti_rise - want));
    }
    printf("designer's pivot: anti-rise %.2e %% off the line through the pivot (%.2f %% at "
           "mid-stroke)\n",
           worst_ar, k[N / 2].anti_rise);
    /* the instant centre comes from a central step of 1e-7 m along the exact tangent:
     * ~1e-9 relative, so ~1e-7 % here */
    CHECK(worst_ar < 1e-5, "designer's pivot: anti-rise off by %g %%", worst_ar);
    const bob_chain *ch = &m->chains[0];
    const int cogs[] = {11, 42};
    for (int c = 0; c < 2; c++) {
        bob_bike_kin_options o = bob_bike_default_kin_options();
        o.cog_radius = bob_sprocket_radius(cogs[c], ch->pitch);
        bob_bike_kin g[N];
        CHECK(bob_bike_kinematics_with(m, lo, hi, N, &o, g, &err) == N, "%s", err.msg);
        double worst_as = 0;
        for (int i = 0; i < N; i++) {
            const double *q = &pos[(size_t)i * 2 * m->npoints];
            double want = hand_anti_squat(m, q, ch->ring_radius, o.cog_radius, &q[2 * pB],
                                          &q[2 * pR], &q[2 * pF], &q[2 * pP]);
            worst_as = fmax(worst_as, fabs(g[i].anti_squat - want));
        }
        printf("designer's pivot, %dx%d: anti-squat %.2e %% off the construction (%.1f %% at "
               "mid-stroke)\n",
               ch->ring_teeth, cogs[c], worst_as, g[N / 2].anti_squat);
        CHECK(worst_as < 1e-5, "designer's pivot %dT: anti-squat off by %g %%", cogs[c], worst_as);
        /* the cog matters: 11 and 42 teeth differ by more than 5 % at mid-stroke */
        CHECK(fabs(g[N / 2].anti_squat - k[N / 2].anti_squat) > 5, "%dT as the 21T: %g %%", cogs[c],
              g[N / 2].anti_squat);
    }
    free(pos);
    bob_model_free(m);
}

/* The four-bar's anti-rise with the caliper on the chain stay and on the rear triangle. */
static void check_four_bar_brake(void)
{
    bob_model *m = test_load("models/four_bar.yaml", -1, NULL, 0);
    bob_error err = {0};
    double lo = param(m, "shock_length_min"), hi = param(m, "shock_length_max");
    bob_bike_kin_options on_stay = bob_bike_default_kin_options(), on_rt = on_stay;
    on_stay.brake_body = bob_model_find_body(m, "chain_stay");
    on_rt.brake_body = bob_model_find_body(m, "rear_triangle");
    bob_bike_kin ks[N], kr[N], kd[N];
    CHECK(bob_bike_kinematics_with(m, lo, hi, N, &on_stay, ks, &err) == N, "%s", err.msg);
    CHECK(bob_bike_kinematics_with(m, lo, hi, N, &on_rt, kr, &err) == N, "%s", err.msg);
    CHECK(bob_bike_kinematics(m, lo, hi, N, kd, &err) == N, "%s", err.msg);
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    double s[N], travel[N], *pos = malloc(sizeof *pos * N * 2 * m->npoints);
    int ok[N];
    for (int i = 0; i < N; i++)
        s[i] = ks[i].s;
    CHECK(bob_bike_sweep(m, &r, s, N, travel, ok, pos, NULL, &err) == N, "%s", err.msg);
    double p16[2];
    frame_local_point(m, "frame", "16", p16);
    int p5 = bob_model_find_point(m, "5"), p2 = bob_model_find_point(m, "2");
    int p7 = bob_model_find_point(m, "7");
    double worst_stay = 0, worst_rt = 0, worst_default = 0;
    for (int i = 0; i < N; i++) {
        const double *q = &pos[(size_t)i * 2 * m->npoints];
        /* the Horst pivot 7 moves the same on the chain stay (about 16) and on the rear
         * triangle (about its instant centre I, on the line 16-7): w_stay (7 - 16) =
         * w_rt (7 - I), so k = w_stay / w_rt = (7 - I).(7 - 16) / |7 - 16|^2 */
        double a7[2];
        bob_bike_frame_local(m, &r, q, &q[2 * p7], a7);
        double d716[2] = {a7[0] - p16[0], a7[1] - p16[1]};
        double d7i[2] = {a7[0] - ks[i].ic[0], a7[1] - ks[i].ic[1]};
        double kk = (d7i[0] * d716[0] + d7i[1] * d716[1]) / (d716[0] * d716[0] + d716[1] * d716[1]);
        bob_pose fp = bob_body_pose(m, r.frame, q);
        double icw[2];
        bob_pose_apply(&fp, ks[i].ic, icw);
        double z[2] = {icw[0], icw[1] - (1 - kk) * q[2 * p5 + 1]};
        double want = line_height_pct(m, q, &q[2 * p5], &q[2 * p2], z);
        worst_stay = fmax(worst_stay, fabs(ks[i].anti_rise - want));
        want = line_height_pct(m, q, &q[2 * p5], &q[2 * p2], icw);
        worst_rt = fmax(worst_rt, fabs(kr[i].anti_rise - want));
        worst_default = fmax(worst_default, fabs(kd[i].anti_rise - kr[i].anti_rise));
    }
    printf("four-bar: anti-rise on the chain stay %.2e %% off the construction (%.1f %% at "
           "mid-stroke), on the rear triangle %.2e %% off (%.1f %%)\n",
           worst_stay, ks[N / 2].anti_rise, worst_rt, kr[N / 2].anti_rise);
    CHECK(worst_stay < 1e-5, "four-bar, caliper on the chain stay: off by %g %%", worst_stay);
    CHECK(worst_rt < 1e-5, "four-bar, caliper on the rear triangle: off by %g %%", worst_rt);
    CHECK(worst_default == 0, "the default caliper is the axle's carrier (%g)", worst_default);
    CHECK(fabs(ks[N / 2].anti_rise - kr[N / 2].anti_rise) > 5, "the mount does not matter");
    /* virtual work, independently of the construction: a contact force F on the rear
     * wheel (braking force and load transfer) goes to the axle's carrier at the axle, and
     * its moment about the axle, R Fx, to the caliper's body; their power in the
     * suspension's motion relative to the frame vanishes for F along the anti-rise line
     * (slope anti-rise x h_com / wheelbase from the contact patch) */
    double *rates = malloc(sizeof *rates * N * 2 * m->npoints);
    CHECK(bob_bike_sweep(m, &r, s, N, travel, ok, pos, rates, &err) == N, "%s", err.msg);
    double worst_vw[2] = {0, 0};
    for (int mount = 0; mount < 2; mount++)
        for (int i = 0; i < N; i++) {
            const double *q = &pos[(size_t)i * 2 * m->npoints];
            const double *dq = &rates[(size_t)i * 2 * m->npoints];
            const double *hub = &q[2 * p5];
            double vf[2], com[2];
            bob_body_point_velocity(m, r.frame, q, dq, hub, vf);
            double v[2] = {dq[2 * p5] - vf[0], dq[2 * p5 + 1] - vf[1]};
            int caliper = mount ? on_rt.brake_body : on_stay.brake_body;
            double w = bob_body_omega(m, caliper, q, dq) - bob_body_omega(m, r.frame, q, dq);
            bob_model_com(m, q, com);
            double ar = mount ? kr[i].anti_rise : ks[i].anti_rise;
            double slope = ar / 100 * com[1] / (q[2 * p2] - hub[0]);
            double power = v[0] + slope * v[1] + hub[1] * w;     /* F = (1, slope) */
            double scale = fabs(v[0] + hub[1] * w) + fabs(v[1]); /* F = (1, 0), (0, 1) */
            worst_vw[mount] = fmax(worst_vw[mount], fabs(power) / scale);
        }
    printf("four-bar: the braking loads' virtual power along the anti-rise line, relative: "
           "%.1e (caliper on the chain stay), %.1e (on the rear triangle)\n",
           worst_vw[0], worst_vw[1]);
    CHECK(worst_vw[0] < 1e-6 && worst_vw[1] < 1e-6, "virtual work: %g, %g", worst_vw[0],
          worst_vw[1]);
    /* and for anti-squat in 38x14: the chain's pull T along the upper run on the cog and
     * the contact force F, in moment balance about the axle (the wheel turns freely on
     * its carrier), reach the carrier at the axle; their power vanishes for F along the
     * anti-squat line */
    const bob_chain *ch = &m->chains[0];
    double worst_as = 0;
    for (int i = 0; i < N; i++) {
        const double *q = &pos[(size_t)i * 2 * m->npoints];
        const double *dq = &rates[(size_t)i * 2 * m->npoints];
        const double *hub = &q[2 * p5];
        double vf[2], com[2], t1[2], t2[2];
        bob_body_point_velocity(m, r.frame, q, dq, hub, vf);
        double v[2] = {dq[2 * p5] - vf[0], dq[2 * p5 + 1] - vf[1]};
        bob_upper_tangent(&q[2 * ch->ring_centre], ch->ring_radius, hub, ch->cog_radius, t1, t2);
        double len = hypot(t1[0] - t2[0], t1[1] - t2[1]);
        double u[2] = {(t1[0] - t2[0]) / len, (t1[1] - t2[1]) / len};
        bob_model_com(m, q, com);
        double slope = kd[i].anti_squat / 100 * com[1] / (q[2 * p2] - hub[0]);
        /* F = (1, slope) at the contact: moment R about the axle; T u balances it */
        double arm = (t2[0] - hub[0]) * u[1] - (t2[1] - hub[1]) * u[0];
        double T = -hub[1] / arm;
        double power = (T * u[0] + 1) * v[0] + (T * u[1] + slope) * v[1];
        double scale = fabs(T * (u[0] * v[0] + u[1] * v[1])) + fabs(v[0]) + fabs(slope * v[1]);
        worst_as = fmax(worst_as, fabs(power) / scale);
    }
    printf("four-bar: the driving loads' virtual power along the anti-squat line, relative: "
           "%.1e\n",
           worst_as);
    CHECK(worst_as < 1e-6, "virtual work, anti-squat: %g", worst_as);
    free(rates);
    /* the model file's choice (`brake: chain_stay`) is the option's */
    m->brake_body = on_stay.brake_body;
    CHECK(bob_bike_kinematics(m, lo, hi, N, kd, &err) == N, "%s", err.msg);
    CHECK(kd[N / 2].anti_rise == ks[N / 2].anti_rise, "brake_body: %g, not %g %%",
          kd[N / 2].anti_rise, ks[N / 2].anti_rise);
    m->brake_body = -1;
    /* a caliper on the frame or the wheel is refused */
    bob_bike_kin_options bad = bob_bike_default_kin_options();
    bad.brake_body = r.frame;
    CHECK(bob_bike_kinematics_with(m, lo, hi, N, &bad, ks, &err) == -1, "caliper on the frame");
    free(pos);
    bob_model_free(m);
}

/* The swing arm's angle phi from the axle's frame-local position, and in closed form the
 * shock length s, d travel / d phi (y1), d2 travel / d phi2 (y2), ds/dphi (s1) and
 * d2s/dphi2 (s2) of the designer's pivot (P the pivot, R0 and E0 the axle and the arm's
 * shock eye as drawn, F the frame's eye; all frame-local). */
static void pivot_closed_form(const double P[2], const double R0[2], const double E0[2],
                              const double F[2], const double axle[2], double *s, double *y1,
                              double *y2, double *s1, double *s2)
{
    double phi = atan2(axle[1] - P[1], axle[0] - P[0]) - atan2(R0[1] - P[1], R0[0] - P[0]);
    double c = cos(phi), sn = sin(phi);
    double a[2] = {c * (R0[0] - P[0]) - sn * (R0[1] - P[1]),
                   sn * (R0[0] - P[0]) + c * (R0[1] - P[1])};
    double e[2] = {c * (E0[0] - P[0]) - sn * (E0[1] - P[1]),
                   sn * (E0[0] - P[0]) + c * (E0[1] - P[1])};
    double Ed[2] = {-e[1], e[0]}, Edd[2] = {-e[0], -e[1]};
    double u[2] = {P[0] + e[0] - F[0], P[1] + e[1] - F[1]};
    *s = hypot(u[0], u[1]);
    *y1 = a[0];
    *y2 = -a[1];
    *s1 = (u[0] * Ed[0] + u[1] * Ed[1]) / *s;
    *s2 = (Ed[0] * Ed[0] + Ed[1] * Ed[1] + u[0] * Edd[0] + u[1] * Edd[1] - *s1 * *s1) / *s;
}

/* The shock's compression force F (N) and dF/ds (N/m) at length s by the laws as
 * docs/model-format.md states them (no bumpers): progressive F = rate (c + P c^2 / (2 S)),
 * c = free length - s > 0; air F = A (p - p_atm), p = (p0 + p_atm) (V0 / (V0 - A c))^n,
 * c = length_max - s, no negative chamber. */
static void law_closed_form(const bob_spring *sp, double s, double *f, double *fp)
{
    if (sp->law == BOB_SPRING_AIR) {
        const double patm = 101325;
        double c = sp->length_max - s, V = sp->air_volume - sp->air_area * c;
        double p = (sp->air_pressure + patm) * pow(sp->air_volume / V, sp->air_exponent);
        *f = sp->air_area * (p - patm);
        *fp = -sp->air_area * sp->air_area * sp->air_exponent * p / V;
        return;
    }
    double c = sp->free_length - s, S = sp->length_max - sp->length_min;
    double P = sp->law == BOB_SPRING_PROGRESSIVE && c > 0 ? sp->progression : 0;
    *f = sp->rate * (c + P * c * c / (2 * S));
    *fp = -sp->rate * (1 + P * c / S);
}

/* The wheel force and rate of the designer's pivot with a progressive coil and an air
 * spring (the statics set the free length or the pressure for the sag): the wheel force
 * -F s1 / y1 (virtual work) and its derivative over the travel, in closed form. */
static void check_designer_springs(void)
{
    bob_model *m = test_load("tests/models/kinem_single_pivot.yaml", -1, NULL, 0);
    const double lo = param(m, "shock_length_min"), hi = param(m, "shock_length_max");
    double P[2], R0[2], E0[2], F[2];
    frame_local_point(m, "frame", "P", P);
    frame_local_point(m, "swing_arm", "R", R0);
    frame_local_point(m, "swing_arm", "E1", E0);
    frame_local_point(m, "frame", "E2", F);
    bob_spring *sp = &m->springs[m->shock];
    sp->length_min = lo;
    sp->length_max = hi;
    sp->bumper_rate = 0;
    const char *name[] = {"progressive coil", "air spring"};
    for (int law = 0; law < 2; law++) {
        if (law == 0) {
            sp->law = BOB_SPRING_PROGRESSIVE;
            sp->progression = 0.6;
        } else {
            sp->law = BOB_SPRING_AIR;
            sp->air_volume = 1.2e-4; /* m^3 */
            sp->air_area = 6e-4;     /* m^2 */
            sp->air_exponent = 1.4;
            sp->air_negative_volume = 0;
            sp->air_pressure = 1e6; /* Pa: the first guess, the statics set it */
        }
        bob_initial init = {0};
        bob_error err = {0};
        CHECK(bob_natural_equilibrium(m, &init, &err) == BOB_OK, "%s statics: %s", name[law],
              err.msg);
        bob_initial_free(&init);
        bob_bike_kin k[N];
        CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
        double worst_fw = 0, worst_kw = 0, worst_f = 0, kw_lo = NAN, kw_hi = NAN;
        for (int i = 0; i < N; i++) {
            double s, y1, y2, s1, s2, f, fp;
            pivot_closed_form(P, R0, E0, F, k[i].axle, &s, &y1, &y2, &s1, &s2);
            law_closed_form(sp, s, &f, &fp);
            double fw = -f * s1 / y1;
            double dfw = -(fp * s1 * s1 + f * s2) / y1 + f * s1 * y2 / (y1 * y1);
            double kw = dfw / y1;
            worst_f = fmax(worst_f, fabs(k[i].shock_force - f) / fabs(f));
            worst_fw = fmax(worst_fw, fabs(k[i].wheel_force - fw) / fabs(fw));
            worst_kw = fmax(worst_kw, fabs(k[i].wheel_rate - kw) / kw);
            if (i == 0) kw_hi = kw;
            if (i == N - 1) kw_lo = kw;
        }
        printf("designer's pivot, %s: spring force %.1e, wheel force %.1e, wheel rate %.1e "
               "(rel.) off the closed forms; wheel rate %.2f to %.2f N/mm over the travel\n",
               name[law], worst_f, worst_fw, worst_kw, kw_lo * 1e-3, kw_hi * 1e-3);
        CHECK(worst_f < 1e-9, "%s: spring force off by %g (rel.)", name[law], worst_f);
        CHECK(worst_fw < 1e-6, "%s: wheel force off by %g (rel.)", name[law], worst_fw);
        CHECK(worst_kw < 1e-5, "%s: wheel rate off by %g (rel.)", name[law], worst_kw);
        /* both laws are progressive: the wheel rate rises by more than the linear
         * spring's (whose leverage alone gives ~15 %) */
        CHECK(kw_hi > 1.3 * kw_lo, "%s: the wheel rate rises only %g to %g", name[law], kw_lo,
              kw_hi);
    }
    /* the linear spring with its bottom-out bumper 3 mm inside the swept stroke: beyond it
     * the force gains kb d (1 + d / db) and the rate kb (1 + 2 d / db), d the penetration */
    sp->law = BOB_SPRING_LINEAR;
    sp->bumper_rate = 5e5;    /* N/m */
    sp->bumper_depth = 0.002; /* m */
    sp->length_min = lo + 0.003;
    bob_initial init = {0};
    bob_error err = {0};
    CHECK(bob_natural_equilibrium(m, &init, &err) == BOB_OK, "bumper statics: %s", err.msg);
    bob_initial_free(&init);
    bob_bike_kin k[N];
    CHECK(bob_bike_kinematics(m, lo, hi, N, k, &err) == N, "%s", err.msg);
    double worst_f = 0, worst_kw = 0;
    int engaged = 0;
    for (int i = 0; i < N; i++) {
        double s, y1, y2, s1, s2, f, fp;
        pivot_closed_form(P, R0, E0, F, k[i].axle, &s, &y1, &y2, &s1, &s2);
        law_closed_form(sp, s, &f, &fp);
        double d = sp->length_min - s;
        if (fabs(d) < 1e-6) continue; /* at the bumper's contact the rate is one-sided */
        if (d > 0) {
            f += sp->bumper_rate * d * (1 + d / sp->bumper_depth);
            fp -= sp->bumper_rate * (1 + 2 * d / sp->bumper_depth);
            engaged++;
        }
        double dfw = -(fp * s1 * s1 + f * s2) / y1 + f * s1 * y2 / (y1 * y1);
        worst_f = fmax(worst_f, fabs(k[i].shock_force - f) / fabs(f));
        worst_kw = fmax(worst_kw, fabs(k[i].wheel_rate - dfw / y1) / (dfw / y1));
    }
    printf("designer's pivot, linear with a bottom-out bumper (%d positions on it): spring "
           "force %.1e, wheel rate %.1e (rel.) off; wheel rate at full compression %.1f N/mm\n",
           engaged, worst_f, worst_kw, k[0].wheel_rate * 1e-3);
    CHECK(engaged >= 2, "the bumper is reached at %d positions", engaged);
    CHECK(worst_f < 1e-9 && worst_kw < 1e-5, "bumper: force off by %g, rate by %g (rel.)", worst_f,
          worst_kw);
    bob_model_free(m);
}

/* bob_bike_sweep assembles the linkage once and walks out above the sag length, back and
 * on below it; each half swept on its own (from a fresh assembly) must give the same
 * configurations, to the position problem's 1e-12: the same branch, the same points. A
 * sweep whose upper values do not assemble (beyond the shock's reach) still gives the
 * lower half, and the values that do assemble above. */
static void check_sweep_halves(const char *path)
{
    bob_model *m = test_load(path, 1, NULL, 0);
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    size_t np = 2 * (size_t)m->npoints;
    double s[N], lo[N], hi[N], travel[N], t1[N], t2[N];
    double *pos = malloc(sizeof *pos * np * N), *p1 = malloc(sizeof *p1 * np * N),
           *p2 = malloc(sizeof *p2 * np * N);
    int ok[N], o1[N], o2[N], nlo = 0, nhi = 0;
    bob_error err = {0};
    for (int k = 0; k < N; k++) {
        s[k] = r.s_sag * (0.9 + 0.2 * k / (N - 1)); /* +-10 % about the sag length */
        if (s[k] < r.s_sag)
            lo[nlo++] = s[k];
        else
            hi[nhi++] = s[k];
    }
    int done = bob_bike_sweep(m, &r, s, N, travel, ok, pos, NULL, &err);
    int d1 = bob_bike_sweep(m, &r, lo, nlo, t1, o1, p1, NULL, &err);
    int d2 = bob_bike_sweep(m, &r, hi, nhi, t2, o2, p2, NULL, &err);
    CHECK(done == N && d1 == nlo && d2 == nhi, "%s: sweeps %d/%d, %d/%d, %d/%d", path, done, N, d1,
          nlo, d2, nhi);
    double dmax = 0;
    for (int k = 0; k < N; k++) {
        const double *q = k < nlo ? &p1[(size_t)k * np] : &p2[(size_t)(k - nlo) * np];
        for (size_t c = 0; c < np; c++)
            dmax = fmax(dmax, fabs(pos[(size_t)k * np + c] - q[c]));
    }
    CHECK(dmax < 1e-11, "%s: one sweep against its halves: %.3g m", path, dmax);
    /* the upper end far beyond reach: the way out stops, the lower half is still swept */
    double s2[N];
    for (int k = 0; k < N; k++)
        s2[k] = k < nlo ? lo[k] : r.s_sag * (1 + 2.0 * (k - nlo + 1));
    int done2 = bob_bike_sweep(m, &r, s2, N, travel, ok, pos, NULL, &err);
    int lower = 0;
    for (int k = 0; k < nlo; k++)
        lower += ok[k];
    CHECK(lower == nlo && done2 >= nlo && done2 < N,
          "%s: beyond reach %d of %d swept, %d of %d below the sag length", path, done2, N, lower,
          nlo);
    double dlow = 0;
    for (int k = 0; k < nlo; k++)
        for (size_t c = 0; c < np; c++)
            dlow = fmax(dlow, fabs(pos[(size_t)k * np + c] - p1[(size_t)k * np + c]));
    CHECK(dlow < 1e-11, "%s: the lower half beside an unreachable upper one: %.3g m", path, dlow);
    printf("%s: one sweep against its halves %.2e m; beyond reach %d of %d, lower half %.2e m\n",
           path, dmax, done2, N, dlow);
    free(pos), free(p1), free(p2);
    bob_model_free(m);
}

int main(void)
{
    check_single_pivot();
    check_four_bar();
    check_pivot_bike();
    check_designer_pivot();
    check_four_bar_brake();
    check_designer_springs();
    check_sweep_halves("models/single_pivot.yaml");
    check_sweep_halves("models/four_bar.yaml");
    return test_finish("test_kinematics");
}
