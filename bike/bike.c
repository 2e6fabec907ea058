/* bobsim: bike geometry over the shock's stroke (see bike.h). */
#include "nullarg.h"
#include "bike.h"

#include "mechanics.h"
#include "natural.h"
#include "spring.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int axle_carrier(const bob_model *m, const bob_bike_refs *r);

void bob_bike_refs_find(const bob_model *m, bob_bike_refs *r)
{
    if (!m || !r) return;
    r->frame = r->rear_hub = r->front_hub = r->bb = r->shock_q = -1;
    r->s_sag = 0;
    if (m->ntorques && m->torques[0].reaction_body >= 0)
        r->frame = m->torques[0].reaction_body;
    else
        r->frame = bob_model_find_body(m, "frame");
    if (m->nchains) {
        r->rear_hub = m->chains[0].cog_centre;
        r->bb = m->chains[0].ring_centre;
    } else if (m->nwheels) {
        r->rear_hub = m->wheels[m->nwheels - 1].hub;
    }
    for (int w = 0; w < m->nwheels; w++)
        if (m->wheels[w].hub != r->rear_hub && r->front_hub < 0) r->front_hub = m->wheels[w].hub;
    if (m->shock >= 0) {
        const bob_spring *sp = &m->springs[m->shock];
        for (int c = 0; c < m->ncoords; c++) {
            const bob_coord *co = &m->coords[c];
            if (co->kind == BOB_COORD_DISTANCE &&
                ((co->a == sp->a && co->b == sp->b) || (co->a == sp->b && co->b == sp->a)))
                r->shock_q = 2 * m->npoints + c;
        }
        r->s_sag = sp->sag_length > 0 ? sp->sag_length : 0;
    }
    r->carrier = r->rear_hub >= 0 ? axle_carrier(m, r) : -1;
}

void bob_bike_frame_local(const bob_model *m, const bob_bike_refs *r, const double *pos,
                          const double p[2], double local[2])
{
    if (!m || !r || !pos || !p || !local) return;
    if (r->frame < 0) {
        local[0] = p[0];
        local[1] = p[1];
        return;
    }
    bob_pose ps = bob_body_pose(m, r->frame, pos);
    double dx = p[0] - ps.origin[0], dy = p[1] - ps.origin[1];
    local[0] = ps.c * dx + ps.s * dy;
    local[1] = -ps.s * dx + ps.c * dy;
}

/* One direction of a sweep: values[0] is the start (the sag length), then the targets;
 * slot[k] is the place of values[k]'s results in the outputs, -1 for none. */
static int sweep_half(const bob_model *m, const bob_bike_refs *r, const double *values, int n,
                      const int *slot, double *travel, int *ok, double *pos, double *rates,
                      bob_error *err)
{
    size_t np = 2 * (size_t)m->npoints;
    double *buf = malloc(sizeof *buf * np * (size_t)n);
    double *rbuf = rates ? malloc(sizeof *rbuf * np * (size_t)n) : NULL;
    int *okb = malloc(sizeof *okb * (size_t)n);
    if (!buf || !okb || (rates && !rbuf)) {
        free(buf);
        free(rbuf);
        free(okb);
        bob_error_set(err, m, NULL, "sweep: out of memory");
        return 0;
    }
    bob_natural_sweep(m, r->shock_q, values, n, buf, rbuf, okb, err);
    int done = 0;
    for (int k = 1; k < n; k++) {
        int j = slot[k];
        if (j < 0) continue; /* a value passed on the way (bob_bike_sweep) */
        ok[j] = okb[k];
        if (!okb[k]) continue;
        done++;
        const double *pk = &buf[(size_t)k * np];
        double local[2];
        bob_bike_frame_local(m, r, pk, &pk[2 * r->rear_hub], local);
        travel[j] = local[1];
        if (pos) memcpy(&pos[(size_t)j * np], pk, sizeof *pos * np);
        if (rates) memcpy(&rates[(size_t)j * np], &rbuf[(size_t)k * np], sizeof *rates * np);
    }
    free(buf);
    free(rbuf);
    free(okb);
    return done;
}

int bob_bike_sweep(const bob_model *m, const bob_bike_refs *r, const double *s, int n,
                   double *travel, int *ok, double *pos, double *rates, bob_error *err)
{
    if (!m || !r || !s || !travel || !ok) return -1;
    for (int k = 0; k < n; k++) {
        ok[k] = 0;
        travel[k] = NAN;
    }
    if (r->shock_q < 0 || r->rear_hub < 0 || n < 1) {
        bob_error_set(err, m, NULL, "sweep: the model has no shock-length coordinate");
        return 0;
    }
    double split = r->s_sag > 0 ? r->s_sag : s[n / 2];
    double *values = malloc(sizeof *values * (size_t)(n + 1));
    int *slot = malloc(sizeof *slot * (size_t)(n + 1));
    if (!values || !slot) {
        free(values);
        free(slot);
        bob_error_set(err, m, NULL, "sweep: out of memory");
        return 0;
    }
    int done = 0, up = 1, down = 0;
    values[0] = split;
    slot[0] = -1;
    for (int k = 0; k < n; k++)
        if (s[k] >= split) {
            values[up] = s[k];
            slot[up++] = k;
        }
    for (int k = 0; k < n; k++)
        down += s[k] < split;
    if (up > 1 && down > 0) {
        /* both directions in one natural sweep, so that the linkage is assembled from its
         * drawing once: out to the last value above the split, back through the same values
         * to the split (on the branch it left) and on below it; when the way out stops
         * short, the lower half runs on its own as before */
        int total = 2 * up + down - 1;
        double *all = malloc(sizeof *all * (size_t)total);
        int *aslot = malloc(sizeof *aslot * (size_t)total), cnt = 0;
        if (all && aslot) {
            for (int k = 0; k < up; k++) /* split, then the values above it */
                all[cnt] = values[k], aslot[cnt++] = slot[k];
            for (int k = up - 2; k >= 1; k--) /* back, results unused */
                all[cnt] = values[k], aslot[cnt++] = -1;
            all[cnt] = split, aslot[cnt++] = -1;
            for (int k = n - 1; k >= 0; k--)
                if (s[k] < split) all[cnt] = s[k], aslot[cnt++] = k;
            int got = sweep_half(m, r, all, cnt, aslot, travel, ok, pos, rates, err);
            int whole = 1;
            for (int k = 1; k < up; k++)
                whole &= ok[slot[k]];
            free(all);
            free(aslot);
            if (whole) {
                free(values);
                free(slot);
                return got;
            }
            /* the way out stopped (nothing below the split was reached): keep the upper
             * half's results, and sweep the lower half afresh */
            done = got;
            up = 1;
        } else {
            free(all);
            free(aslot);
        }
    }
    if (up > 1) done += sweep_half(m, r, values, up, slot, travel, ok, pos, rates, err);
    int cnt = 1;
    for (int k = n - 1; k >= 0; k--)
        if (s[k] < split) {
            values[cnt] = s[k];
            slot[cnt++] = k;
        }
    if (cnt > 1) done += sweep_half(m, r, values, cnt, slot, travel, ok, pos, rates, err);
    free(values);
    free(slot);
    return done;
}

bob_status bob_bike_leverage(const bob_model *m, const bob_bike_refs *r, double s, double h,
                             double *leverage, double *travel, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_bike_leverage", "m");
    if (!r) return bob_null_arg(err, "bob_bike_leverage", "r");
    if (!leverage) return bob_null_arg(err, "bob_bike_leverage", "leverage");
    double v[3] = {s - h, s, s + h}, t[3];
    int ok[3];
    bob_bike_refs rr = *r;
    rr.s_sag = s;
    bob_bike_sweep(m, &rr, v, 3, t, ok, NULL, NULL, err);
    if (!ok[0] || !ok[1] || !ok[2]) {
        bob_error_set(err, m, NULL, "the linkage does not assemble at shock length %.4f m", s);
        return BOB_ERR_ASSEMBLY;
    }
    *leverage = (t[2] - t[0]) / (2 * h);
    if (travel) *travel = t[1];
    return BOB_OK;
}

/* The body carrying the rear axle besides the rear wheel (the swing arm, the rear
 * triangle), -1 if none. */
static int axle_carrier(const bob_model *m, const bob_bike_refs *r)
{
    int wheel = m->nchains ? m->chains[0].cog_body : -1;
    for (int b = 0; b < m->nbodies; b++) {
        if (b == wheel || b == r->frame) continue;
        for (int k = 0; k < m->bodies[b].npoints; k++)
            if (m->bodies[b].point[k] == r->rear_hub) return b;
    }
    return -1;
}

/* Angle (rad) of a global direction d in body b's local frame. */
static double local_angle(const bob_model *m, int b, const double *pos, const double d[2])
{
    bob_pose p = bob_body_pose(m, b, pos);
    return atan2(-p.s * d[0] + p.c * d[1], p.c * d[0] + p.s * d[1]);
}

/* Height of the system's centre of mass (m, world). */
static double com_height(const bob_model *m, const double *pos)
{
    double com[2];
    bob_model_com(m, pos, com);
    return com[1];
}

/* Intersection of the lines p1-p2 and q1-q2; 0 if parallel. */
static int intersect(const double p1[2], const double p2[2], const double q1[2], const double q2[2],
                     double x[2])
{
    double d1[2] = {p2[0] - p1[0], p2[1] - p1[1]}, d2[2] = {q2[0] - q1[0], q2[1] - q1[1]};
    double den = d1[0] * d2[1] - d1[1] * d2[0];
    if (!(fabs(den) > 1e-14)) return 0;
    double t = ((q1[0] - p1[0]) * d2[1] - (q1[1] - p1[1]) * d2[0]) / den;
    x[0] = p1[0] + t * d1[0];
    x[1] = p1[1] + t * d1[1];
    return 1;
}

/* Frame-local position of global point p of configuration pos + eps rates. */
static void moved_local(const bob_model *m, const bob_bike_refs *r, const double *pos,
                        const double *rates, double eps, int point, double *work, double out[2])
{
    size_t np = 2 * (size_t)m->npoints;
    for (size_t i = 0; i < np; i++)
        work[i] = pos[i] + eps * rates[i];
    bob_bike_frame_local(m, r, work, &work[2 * point], out);
}

double bob_bike_rate(const bob_model *m, const bob_bike_refs *r, const double *pos,
                     const double *rates, int point, double *work)
{
    if (!m || !r || !pos || !rates || !work) return NAN;
    const double eps = 1e-7; /* along the exact tangent of the motion */
    double a[2], b[2];
    bob_bike_frame_local(m, r, pos, &pos[2 * point], a);
    moved_local(m, r, pos, rates, eps, point, work, b);
    return (b[1] - a[1]) / eps;
}

bob_bike_kin_options bob_bike_default_kin_options(void)
{
    return (bob_bike_kin_options){.ring_radius = 0, .cog_radius = 0, .brake_body = -1};
}

double bob_bike_shock_force(const bob_model *m, double s, double *dfds)
{
    if (!m || m->shock < 0) return NAN;
    /* the spring's law and its end-stop bumpers (spring.h): compression force
     * -(elastic + bumper tension), its slope the law's local stiffness */
    const bob_spring *sp = &m->springs[m->shock];
    const double h = 1e-6; /* m: the central difference of the slope */
    bob_spring_tension t = bob_spring_tension_at(sp, s, 0);
    if (dfds) {
        /* the law's slope, and the bumper's only where it is engaged: at the end of the
         * stroke itself (where a sweep usually ends) the rate is the law's alone */
        bob_spring_tension a = bob_spring_tension_at(sp, s - h, 0);
        bob_spring_tension b = bob_spring_tension_at(sp, s + h, 0);
        *dfds = -(b.elastic - a.elastic) / (2 * h);
        if (t.bumper != 0) *dfds -= (b.bumper - a.bumper) / (2 * h);
    }
    return -(t.elastic + t.bumper);
}

/* Normal angle g (rad, in the frame; unwrapped to near `near`) of the chain's upper run
 * and the path between material points of ring and cog that do not turn relative to the
 * frame: span + (r1 - r2) g (m). The tangent points into t1, t2 (may be NULL). */
static double chain_path(const bob_model *m, const bob_bike_refs *r, const double *pk, double r1,
                         double r2, double near, int unwrap, double *g_out, double t1[2],
                         double t2[2])
{
    const bob_chain *ch = &m->chains[0];
    double a[2], b[2];
    if (!t1) t1 = a;
    if (!t2) t2 = b;
    bob_upper_tangent(&pk[2 * ch->ring_centre], r1, &pk[2 * ch->cog_centre], r2, t1, t2);
    double nrm[2] = {t1[0] - pk[2 * ch->ring_centre], t1[1] - pk[2 * ch->ring_centre + 1]};
    double g = local_angle(m, r->frame, pk, nrm);
    if (unwrap) {
        while (g - near > M_PI)
            g -= 2 * M_PI;
        while (g - near < -M_PI)
            g += 2 * M_PI;
    }
    *g_out = g;
    return hypot(t2[0] - t1[0], t2[1] - t1[1]) + (r1 - r2) * g;
}

/* Rotation rate (rad per m of shock length) of body b relative to the frame. */
static double relative_turn(const bob_model *m, const bob_bike_refs *r, int b, const double *pk,
                            const double *rk)
{
    return bob_body_omega(m, b, pk, rk) - bob_body_omega(m, r->frame, pk, rk);
}

int bob_bike_kinematics_with(const bob_model *m, double s_min, double s_max, int n,
                             const bob_bike_kin_options *opt, bob_bike_kin *out, bob_error *err)
{
    if (!m || !out) return -1;
    bob_bike_kin_options o = opt ? *opt : bob_bike_default_kin_options();
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    int carrier = r.carrier;
    if (n < 3 || !(s_max > s_min) || r.frame < 0 || r.rear_hub < 0 || r.front_hub < 0 ||
        carrier < 0 || !m->nchains || r.shock_q < 0) {
        bob_error_set(err, m, NULL,
                      "kinematics needs a bike: a frame (the pedalling torque's reaction body), "
                      "a chain, two wheels, an axle carrier and a shock, and 3 or more "
                      "positions over a stroke");
        return -1;
    }
    int brake = o.brake_body >= 0 ? o.brake_body : m->brake_body >= 0 ? m->brake_body : carrier;
    if (brake >= m->nbodies || brake == r.frame || (m->nchains && brake == m->chains[0].cog_body)) {
        bob_error_set(err, m, NULL,
                      "the brake's caliper must be on a suspension body (not the frame or the "
                      "wheel)");
        return -1;
    }
    const bob_chain *ch = &m->chains[0];
    double r1 = o.ring_radius > 0 ? o.ring_radius : ch->ring_radius;
    double r2 = o.cog_radius > 0 ? o.cog_radius : ch->cog_radius;
    const double h = 1e-5; /* m of shock length: the neighbours for the leverage's slope */
    size_t np = 2 * (size_t)m->npoints, n3 = 3 * (size_t)n;
    double *s = malloc(sizeof *s * n3), *travel = malloc(sizeof *travel * n3);
    double *pos = malloc(sizeof *pos * np * n3), *rates = malloc(sizeof *rates * np * n3);
    double *path = malloc(sizeof *path * (size_t)n), *work = malloc(sizeof *work * np);
    int *ok = malloc(sizeof *ok * n3);
    if (!s || !travel || !pos || !rates || !path || !work || !ok) {
        free(s), free(travel), free(pos), free(rates), free(path), free(work), free(ok);
        bob_error_set(err, m, NULL, "kinematics: out of memory");
        return 0;
    }
    /* each position k at 3k + 1, its neighbours s -+ h at 3k and 3k + 2 (ascending) */
    for (int k = 0; k < n; k++) {
        double sk = s_min + (s_max - s_min) * k / (n - 1);
        s[3 * k] = sk - h;
        s[3 * k + 1] = sk;
        s[3 * k + 2] = sk + h;
    }
    int done = bob_bike_sweep(m, &r, s, 3 * n, travel, ok, pos, rates, err) == 3 * n;
    const double eps = 1e-7; /* m of shock length along the exact tangent of the motion */
    double prev = 0;
    for (int k = 0; k < n && done; k++) {
        const double *pk = &pos[(3 * (size_t)k + 1) * np], *rk = &rates[(3 * (size_t)k + 1) * np];
        bob_bike_kin *kin = &out[k];
        kin->s = s[3 * k + 1];
        bob_bike_frame_local(m, &r, pk, &pk[2 * r.rear_hub], kin->axle);
        /* signed d travel / d s here and at the neighbours: the leverage and its slope */
        double ys = bob_bike_rate(m, &r, pk, rk, r.rear_hub, work);
        double ys_lo = bob_bike_rate(m, &r, &pos[3 * (size_t)k * np], &rates[3 * (size_t)k * np],
                                     r.rear_hub, work);
        double ys_hi = bob_bike_rate(m, &r, &pos[(3 * (size_t)k + 2) * np],
                                     &rates[(3 * (size_t)k + 2) * np], r.rear_hub, work);
        double yss = (ys_hi - ys_lo) / (2 * h);
        kin->leverage = fabs(ys);
        kin->leverage_slope = copysign(1.0, ys) * yss / ys; /* d |ys| / d travel */
        /* the carrier's motion relative to the frame: velocity v_A of its first basis point
         * and rotation rate w, both per unit shock length; the instant centre is the point
         * of zero velocity, A + R90 v_A / w */
        int c0 = m->bodies[carrier].point[0];
        double a0[2], a1[2], am[2];
        moved_local(m, &r, pk, rk, 0, c0, work, a0);
        moved_local(m, &r, pk, rk, eps, c0, work, a1);
        moved_local(m, &r, pk, rk, -eps, c0, work, am);
        double w = relative_turn(m, &r, carrier, pk, rk);
        double va[2] = {(a1[0] - am[0]) / (2 * eps), (a1[1] - am[1]) / (2 * eps)};
        if (fabs(w) > 1e-9) {
            kin->ic[0] = a0[0] - va[1] / w;
            kin->ic[1] = a0[1] + va[0] / w;
        } else {
            kin->ic[0] = kin->ic[1] = NAN;
        }
        /* chain path and its rate along the motion (central, along the exact tangent) */
        double t1[2], t2[2], g, gp, gm;
        path[k] = chain_path(m, &r, pk, r1, r2, prev, k > 0, &g, t1, t2);
        prev = g;
        for (size_t i = 0; i < np; i++)
            work[i] = pk[i] + eps * rk[i];
        double p_hi = chain_path(m, &r, work, r1, r2, g, 1, &gp, NULL, NULL);
        for (size_t i = 0; i < np; i++)
            work[i] = pk[i] - eps * rk[i];
        double p_lo = chain_path(m, &r, work, r1, r2, g, 1, &gm, NULL, NULL);
        kin->growth_rate = (p_hi - p_lo) / (2 * eps) / ys;
        kin->kickback_rate = kin->growth_rate / r1 * 180 / M_PI;
        /* the shock's force, the wheel's force and rate (virtual work, frame-local y) */
        double dfds, fs = bob_bike_shock_force(m, kin->s, &dfds);
        kin->shock_force = fs;
        kin->wheel_force = -fs / ys;
        kin->wheel_rate = -(dfds * ys - fs * yss) / (ys * ys * ys);
        /* anti-squat and anti-rise, in the road frame: the rear contact C under the axle */
        kin->anti_squat = kin->anti_rise = NAN;
        if (isnan(kin->ic[0])) continue;
        bob_pose fp = bob_body_pose(m, r.frame, pk);
        double icw[2], x[2];
        bob_pose_apply(&fp, kin->ic, icw);
        const double *hub = &pk[2 * r.rear_hub], *front = &pk[2 * r.front_hub];
        double hcom = com_height(m, pk), wheelbase = front[0] - hub[0];
        /* anti-rise: the line from C through Z = IC - (1 - k) (hub - C), k the caliper
         * body's turn over the carrier's (k = 1: the carrier, Z = IC; k = 0: the frame,
         * the line parallel to axle-IC) */
        double kk = relative_turn(m, &r, brake, pk, rk) / w;
        double z[2] = {icw[0], icw[1] - (1 - kk) * hub[1]};
        if (z[0] != hub[0]) kin->anti_rise = 100 * z[1] / (z[0] - hub[0]) * wheelbase / hcom;
        if (!intersect(t1, t2, hub, icw, x) || !(x[0] != hub[0])) continue;
        double slope = x[1] / (x[0] - hub[0]);
        kin->anti_squat = 100 * slope * wheelbase / hcom;
    }
    for (int k = 0; k < n && done; k++) {
        out[k].travel = out[k].axle[1] - out[n - 1].axle[1];
        out[k].chain_growth = path[k] - path[n - 1];
        out[k].kickback = out[k].chain_growth / r1 * 180 / M_PI;
    }
    free(s), free(travel), free(pos), free(rates), free(path), free(work), free(ok);
    return done ? n : 0;
}

int bob_bike_kinematics(const bob_model *m, double s_min, double s_max, int n, bob_bike_kin *out,
                        bob_error *err)
{
    return bob_bike_kinematics_with(m, s_min, s_max, n, NULL, out, err);
}

bob_status bob_bike_sag(const bob_model *m, double s_min, double s_max, double *travel,
                        double *percent, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_bike_sag", "m");
    if (!travel) return bob_null_arg(err, "bob_bike_sag", "travel");
    if (!percent) return bob_null_arg(err, "bob_bike_sag", "percent");
    bob_bike_refs r;
    bob_bike_refs_find(m, &r);
    if (!(r.s_sag > 0) || !(s_min < r.s_sag && r.s_sag < s_max)) {
        bob_error_set(err, m, NULL, "the sag needs a shock with a sag length inside the stroke");
        return BOB_ERR_INPUT;
    }
    double v[3] = {s_min, r.s_sag, s_max}, y[3];
    int ok[3];
    bob_bike_sweep(m, &r, v, 3, y, ok, NULL, NULL, err);
    if (!ok[0] || !ok[1] || !ok[2]) {
        bob_error_set(err, m, NULL, "the linkage does not assemble over the stroke");
        return BOB_ERR_ASSEMBLY;
    }
    *travel = y[1] - y[2];
    *percent = 100 * (y[1] - y[2]) / (y[0] - y[2]);
    return BOB_OK;
}
