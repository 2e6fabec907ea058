/* bobsim: the backends over a list of steps (see compare.h). */
#include "nullarg.h"
#include "compare.h"

#include "ode_backend.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

bob_compare_options bob_default_compare_options(void)
{
    bob_compare_options o = {0};
    o.run = bob_default_run_options();
    return o;
}

void bob_compare_free(bob_compare *c)
{
    if (!c) return;
    free(c->rows);
    memset(c, 0, sizeof *c);
}

/* s of run r at time t (s), cubic Hermite between the samples around t. */
static double s_at(const bob_run *r, double t)
{
    const bob_sample *s = r->samples;
    int n = r->nsamples;
    if (n < 2) return n ? s[0].s : 0.0;
    double h = r->dt;
    int i = (int)floor((t - s[0].t) / h);
    if (i < 0) i = 0;
    if (i > n - 2) i = n - 2;
    h = s[i + 1].t - s[i].t;
    double u = (t - s[i].t) / h, u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * s[i].s + (u3 - 2 * u2 + u) * h * s[i].sd +
           (-2 * u3 + 3 * u2) * s[i + 1].s + (u3 - u2) * h * s[i + 1].sd;
}

/* As bob_curve_difference, with ref's time shifted: a at t against ref at t - shift. */
static void curve_difference_shifted(const bob_run *a, const bob_run *ref, double t0, double t1,
                                     double shift, double *max_diff, double *rms_diff)
{
    double mx = 0, sum = 0;
    int count = 0;
    double slack = 1e-9 * fmax(1.0, fabs(t1));
    for (int i = 0; i < a->nsamples; i++) {
        double t = a->samples[i].t;
        if (t < t0 - slack || t > t1 + slack) continue;
        double d = a->samples[i].s - s_at(ref, t - shift);
        mx = fmax(mx, fabs(d));
        sum += d * d;
        count++;
    }
    *max_diff = mx;
    *rms_diff = count ? sqrt(sum / count) : 0.0;
}

void bob_curve_difference(const bob_run *a, const bob_run *ref, double t0, double t1,
                          double *max_diff, double *rms_diff)
{
    if (!a || !ref || !max_diff || !rms_diff) return;
    curve_difference_shifted(a, ref, t0, t1, 0.0, max_diff, rms_diff);
}

double bob_run_mean_driver_power(const bob_run *r, double t0, double t1)
{
    if (!r) return NAN;
    double work = 0, span = 0;
    double slack = 1e-9 * fmax(1.0, fabs(t1));
    for (int i = 1; i < r->nsamples; i++) {
        const bob_sample *a = &r->samples[i - 1], *b = &r->samples[i];
        if (a->t < t0 - slack || b->t > t1 + slack) continue;
        work += 0.5 * (b->t - a->t) * (a->driver_power + b->driver_power);
        span += b->t - a->t;
    }
    return span > 0 ? work / span : 0.0;
}

/* The interval compared: the last revolution, or the whole run without a driver. */
static void compared_interval(const bob_run *r, double *t0, double *t1)
{
    *t1 = r->samples[r->nsamples - 1].t;
    *t0 = r->steps_per_rev ? r->samples[r->nsamples - 1 - r->steps_per_rev].t : r->samples[0].t;
}

static void fill_row(bob_compare_row *row, const bob_model *m, const bob_run *r)
{
    row->metrics = r->metrics;
    row->free = r->free;
    row->stroke = bob_run_stroke(m, r);
    row->steps = r->stats.steps;
    row->sim_seconds = r->samples[r->nsamples - 1].t - r->samples[0].t;
    row->wall_seconds = r->wall_seconds;
    row->wall_per_sim = row->sim_seconds > 0 ? r->wall_seconds / row->sim_seconds : 0.0;
    row->max_violation = r->max_violation;
    row->energy_error = r->energy_error;
    row->work_scale = r->work_scale;
    double t0, t1;
    compared_interval(r, &t0, &t1);
    row->driver_power = bob_run_mean_driver_power(r, t0, t1);
}

/* Point trajectories of run a against ref over [t0, t1]: for each of a's samples there,
 * every point's distance from its place in ref at the same time (cubic Hermite on the
 * reference's positions and velocities); the largest and the RMS. Both keep states. */
static void trajectory_difference(const bob_run *a, const bob_run *ref, int np, double t0,
                                  double t1, double *max_diff, double *rms_diff)
{
    double mx = 0, sum = 0, slack = 1e-9 * fmax(1.0, fabs(t1));
    long count = 0;
    size_t stride = 4 * (size_t)np;
    for (int i = 0; i < a->nsamples; i++) {
        double t = a->samples[i].t;
        if (t < t0 - slack || t > t1 + slack) continue;
        int j = (int)floor((t - ref->samples[0].t) / ref->dt);
        if (j < 0) j = 0;
        if (j > ref->nsamples - 2) j = ref->nsamples - 2;
        double h = ref->samples[j + 1].t - ref->samples[j].t, u = (t - ref->samples[j].t) / h;
        double u2 = u * u, u3 = u2 * u;
        const double *p0 = ref->states + j * stride, *p1 = p0 + stride;
        const double *v0 = p0 + 2 * np, *v1 = p1 + 2 * np, *pa = a->states + i * stride;
        for (int q = 0; q < np; q++) {
            double d2 = 0;
            for (int c = 0; c < 2; c++) {
                int k = 2 * q + c;
                double r = (2 * u3 - 3 * u2 + 1) * p0[k] + (u3 - 2 * u2 + u) * h * v0[k] +
                           (-2 * u3 + 3 * u2) * p1[k] + (u3 - u2) * h * v1[k];
                d2 += (pa[k] - r) * (pa[k] - r);
            }
            mx = fmax(mx, sqrt(d2));
            sum += d2;
            count++;
        }
    }
    *max_diff = mx;
    *rms_diff = count ? sqrt(sum / count) : 0.0;
}

bob_status bob_compare_run(bob_model *m, const bob_compare_options *opt, bob_compare *out,
                           bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_compare_run", "m");
    if (!opt) return bob_null_arg(err, "bob_compare_run", "opt");
    if (!out) return bob_null_arg(err, "bob_compare_run", "out");
    memset(out, 0, sizeof *out);
    if (opt->ndts < 1 || opt->ndts > BOB_COMPARE_MAX_STEPS || !opt->dts) {
        bob_error_set(err, m, NULL, "compare: give 1 to %d steps (has %d)", BOB_COMPARE_MAX_STEPS,
                      opt->ndts);
        return BOB_ERR_INPUT;
    }
    int smallest = 0;
    for (int k = 0; k < opt->ndts; k++) {
        if (!(opt->dts[k] > 0) || !(opt->dts[k] <= 0.1)) {
            bob_error_set(err, m, NULL, "compare: step %g s outside (0, 0.1] s", opt->dts[k]);
            return BOB_ERR_INPUT;
        }
        if (opt->dts[k] < opt->dts[smallest]) smallest = k;
    }
    const bob_backend_ops *backends[BOB_COMPARE_MAX_BACKENDS + 1] = {&bob_backend_natural,
                                                                     &bob_backend_ode};
    int nb = 2;
    if (opt->backends && opt->nbackends > 0) {
        if (opt->nbackends > BOB_COMPARE_MAX_BACKENDS) {
            bob_error_set(err, m, NULL, "compare: at most %d backends (has %d)",
                          BOB_COMPARE_MAX_BACKENDS, opt->nbackends);
            return BOB_ERR_INPUT;
        }
        nb = 0;
        int has_natural = 0;
        for (int b = 0; b < opt->nbackends; b++)
            has_natural |= opt->backends[b] == &bob_backend_natural;
        if (!has_natural) backends[nb++] = &bob_backend_natural;
        for (int b = 0; b < opt->nbackends; b++) {
            for (int c = 0; c < b; c++)
                if (opt->backends[c] == opt->backends[b]) {
                    bob_error_set(err, m, NULL, "compare: backend '%s' given twice",
                                  opt->backends[b]->name);
                    return BOB_ERR_INPUT;
                }
            backends[nb++] = opt->backends[b];
        }
    }
    int natural = 0;
    for (int b = 0; b < nb; b++)
        if (backends[b] == &bob_backend_natural) natural = b;
    out->rows = calloc((size_t)nb * opt->ndts, sizeof *out->rows);
    if (!out->rows) {
        bob_error_set(err, m, NULL, "compare: out of memory");
        return BOB_ERR_INTERNAL;
    }
    out->nrows = nb * opt->ndts;
    out->nbackends = nb;
    out->reference = natural * opt->ndts + smallest;
    out->has_shock = m->shock >= 0;
    out->has_driver = m->ndrivers > 0 && m->drivers[0].speed != 0;
    out->free_running = bob_model_free_running(m) && !m->ndrivers;
    bob_run_options ro = opt->run;
    ro.keep_states = !out->has_shock; /* without a shock the point trajectories are compared */
    /* the reference first: every other run is measured against it */
    bob_run ref;
    ro.backend = &bob_backend_natural;
    ro.dt = opt->dts[smallest];
    bob_status st = bob_simulate(m, &ro, &ref, err);
    if (st == BOB_OK && out->free_running && !opt->run.steady)
        st = bob_run_free_revolution(m, &ref, err);
    if (st != BOB_OK) {
        bob_run_free(&ref);
        bob_compare_free(out);
        return st;
    }
    double t0, t1;
    compared_interval(&ref, &t0, &t1);
    double ref_power = ref.metrics.damper_power;
    for (int b = 0; b < nb; b++) {
        for (int k = 0; k < opt->ndts; k++) {
            bob_compare_row *row = &out->rows[b * opt->ndts + k];
            row->backend = backends[b]->name;
            row->dt_requested = opt->dts[k];
            bob_run r;
            const bob_run *use = &ref;
            if (!(b == natural && k == smallest)) {
                ro.backend = backends[b];
                ro.dt = opt->dts[k];
                bob_error e = {0};
                row->status = bob_simulate(m, &ro, &r, &e);
                if (row->status == BOB_OK && out->free_running && !opt->run.steady &&
                    (row->status = bob_run_free_revolution(m, &r, &e)) != BOB_OK)
                    bob_run_free(&r);
                if (row->status != BOB_OK) {
                    memcpy(row->error, e.msg, sizeof row->error);
                    continue;
                }
                use = &r;
            }
            row->dt = use->dt;
            fill_row(row, m, use);
            row->power_error = ref_power != 0 ? use->metrics.damper_power / ref_power - 1.0 : 0.0;
            if (out->free_running) {
                const bob_free_metrics *a = &use->free, *b = &ref.free;
                row->power_error = b->damper_power != 0 ? a->damper_power / b->damper_power - 1 : 0;
                row->speed_error = b->mean_speed != 0 ? a->mean_speed / b->mean_speed - 1 : 0;
                row->tension_error =
                    b->tension_mean != 0 ? a->tension_mean / b->tension_mean - 1 : 0;
                row->cadence_error = b->cadence != 0 ? a->cadence / b->cadence - 1 : 0;
            }
            if (out->has_shock) {
                /* each run's own last revolution; on the steady state the runs end after
                 * different numbers of periods, and the reference is shifted by whole
                 * periods onto the run (the motion is periodic) */
                double a0, a1;
                compared_interval(use, &a0, &a1);
                double shift = opt->run.steady ? a0 - t0 : 0.0;
                if (!opt->run.steady) a0 = t0, a1 = t1;
                curve_difference_shifted(use, &ref, a0, a1, shift, &row->s_max_diff,
                                         &row->s_rms_diff);
            } else if (use->states && ref.states && !opt->run.steady) {
                trajectory_difference(use, &ref, m->npoints, t0, t1, &row->pos_max_diff,
                                      &row->pos_rms_diff);
            }
            if (use != &ref) bob_run_free(&r);
        }
    }
    bob_run_free(&ref);
    return BOB_OK;
}
