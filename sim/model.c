/* bobsim: building, checking and querying the in-memory model. */
#include "nullarg.h"
#include "model.h"

#include "bob_limits.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

bob_model *bob_model_new(void)
{
    bob_model *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->shock = -1;
    m->brake_body = -1;
    m->resistance.drag_body = -1;
    m->gravity[1] = -9.81;
    return m;
}

void bob_model_free(bob_model *m)
{
    if (!m) return;
    free(m->points);
    free(m->bodies);
    free(m->coords);
    free(m->wheels);
    free(m->links);
    free(m->sliders);
    free(m->drivers);
    free(m->springs);
    free(m->torques);
    free(m->chains);
    free(m->params);
    free(m);
}

/* Grows *array (of elements of size elem) by one zeroed element; returns its index. */
#ifndef BOB_VERSION_TEXT
#error "BOB_VERSION_TEXT (the project's version) comes from CMakeLists.txt"
#endif
const char *bob_version(void)
{
    return BOB_VERSION_TEXT;
}

bob_status bob_null_arg(bob_error *err, const char *function, const char *argument)
{
    if (err) snprintf(err->msg, sizeof err->msg, "%s: %s is NULL", function, argument);
    return BOB_ERR_INPUT;
}

static int append(void **array, int *count, size_t elem)
{
    void *grown = realloc(*array, (size_t)(*count + 1) * elem);
    if (!grown) return -1;
    memset((char *)grown + (size_t)*count * elem, 0, elem);
    *array = grown;
    return (*count)++;
}

#define APPEND(m, field, count) append((void **)&(m)->field, &(m)->count, sizeof *(m)->field)

static void copy_name(char *dst, const char *src)
{
    snprintf(dst, BOB_NAME_MAX, "%s", src ? src : "");
}

int bob_model_add_point(bob_model *m, const char *name, double x, double y)
{
    if (!m || !name) return -1;
    int i = APPEND(m, points, npoints);
    if (i < 0) return -1;
    copy_name(m->points[i].name, name);
    m->points[i].x = x;
    m->points[i].y = y;
    return i;
}

int bob_model_add_body(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, bodies, nbodies);
    if (i >= 0) copy_name(m->bodies[i].name, name);
    return i;
}

int bob_model_add_coord(bob_model *m, const char *name, bob_coord_kind kind)
{
    if (!m || !name) return -1;
    int i = APPEND(m, coords, ncoords);
    if (i < 0) return -1;
    copy_name(m->coords[i].name, name);
    m->coords[i].kind = kind;
    m->coords[i].ref_body = BOB_GROUND;
    m->coords[i].sense = 1;
    return i;
}

int bob_model_add_wheel(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, wheels, nwheels);
    if (i >= 0) copy_name(m->wheels[i].name, name);
    return i;
}

int bob_model_add_link(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, links, nlinks);
    if (i < 0) return -1;
    copy_name(m->links[i].name, name);
    m->links[i].ref_body = BOB_GROUND;
    m->links[i].sense = 1;
    m->links[i].coord = -1;
    m->links[i].offset = NAN;
    return i;
}

int bob_model_add_slider(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, sliders, nsliders);
    if (i < 0) return -1;
    copy_name(m->sliders[i].name, name);
    m->sliders[i].guide = BOB_GROUND;
    return i;
}

int bob_model_add_driver(bob_model *m)
{
    if (!m) return -1;
    int i = APPEND(m, drivers, ndrivers);
    if (i >= 0) m->drivers[i].theta_origin = BOB_THETA_COORDINATE;
    return i;
}

int bob_model_add_spring(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, springs, nsprings);
    if (i >= 0) copy_name(m->springs[i].name, name);
    return i;
}

int bob_model_add_torque(bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    int i = APPEND(m, torques, ntorques);
    if (i < 0) return -1;
    copy_name(m->torques[i].name, name);
    m->torques[i].reaction_body = BOB_GROUND;
    m->torques[i].ripple = 1.0;
    m->torques[i].harmonic = 2;
    m->torques[i].coord = -1;
    m->torques[i].theta_origin = BOB_THETA_COORDINATE;
    return i;
}

int bob_model_add_chain(bob_model *m)
{
    if (!m) return -1;
    int i = APPEND(m, chains, nchains);
    if (i >= 0) {
        m->chains[i].torque = -1;
        m->chains[i].ring_coord = m->chains[i].cog_coord = -1;
        m->chains[i].freewheel = 1;
    }
    return i;
}

int bob_model_add_param(bob_model *m, const char *name, double value)
{
    if (!m || !name) return -1;
    int i = APPEND(m, params, nparams);
    if (i < 0) return -1;
    copy_name(m->params[i].name, name);
    m->params[i].value = value;
    m->params[i].lower = NAN;
    m->params[i].upper = NAN;
    return i;
}

#define FIND(array, count, key)                                                                    \
    do {                                                                                           \
        for (int i_ = 0; i_ < (count); i_++)                                                       \
            if (strcmp((array)[i_].name, (key)) == 0) return i_;                                   \
        return -1;                                                                                 \
    } while (0)

int bob_model_find_point(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->points, m->npoints, name);
}
int bob_model_find_body(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->bodies, m->nbodies, name);
}
int bob_model_find_coord(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->coords, m->ncoords, name);
}
int bob_model_find_spring(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->springs, m->nsprings, name);
}
int bob_model_find_torque(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->torques, m->ntorques, name);
}
int bob_model_find_param(const bob_model *m, const char *name)
{
    if (!m || !name) return -1;
    FIND(m->params, m->nparams, name);
}

double bob_sprocket_radius(int teeth, double pitch)
{
    if (teeth < 3 || !(pitch > 0)) return NAN;
    return pitch / (2 * sin(M_PI / teeth));
}

void bob_error_set(bob_error *err, const bob_model *m, const bob_src *src, const char *fmt, ...)
{
    if (!fmt) return;
    if (!err) return;
    char text[BOB_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    const char *path = (m && m->path[0]) ? m->path : "";
    if (src && src->line > 0 && path[0])
        snprintf(err->msg, sizeof err->msg, "%s:%d: %s: %s", path, src->line, src->field, text);
    else if (src && src->field[0])
        snprintf(err->msg, sizeof err->msg, "%s%s%s: %s", path, path[0] ? ": " : "", src->field,
                 text);
    else
        snprintf(err->msg, sizeof err->msg, "%s%s%s", path, path[0] ? ": " : "", text);
}

double bob_model_phase(const bob_model *m, double t)
{
    if (!m) return NAN;
    if (m->ndrivers == 0) return 0.0;
    return m->drivers[0].initial + m->drivers[0].speed * t;
}

double bob_model_driver_value(const bob_model *m, double t)
{
    if (!m) return NAN;
    if (m->ndrivers == 0) return 0.0;
    const bob_driver *d = &m->drivers[0];
    return d->origin + d->initial + (d->hold ? 0.0 : d->speed * t);
}

double bob_model_theta_origin_value(const bob_model *m, int coord, int reading)
{
    if (!m || coord < 0 || coord >= m->ncoords) return NAN;
    if (reading != BOB_THETA_TOP && reading != BOB_THETA_HORIZONTAL) return 0.0;
    const bob_coord *c = &m->coords[coord];
    double direction = reading == BOB_THETA_TOP ? 0.5 * M_PI : 0.0; /* in the reference */
    double v = c->sense * (direction - c->axis);
    v = fmod(v, 2 * M_PI);
    if (v <= -M_PI) v += 2 * M_PI;
    if (v > M_PI) v -= 2 * M_PI;
    return v;
}

double bob_model_torque_value(const bob_model *m, int k, double t)
{
    if (!m) return NAN;
    const bob_torque *tq = &m->torques[k];
    double psi = bob_model_phase(m, t);
    return tq->mean * (1.0 - tq->ripple * cos(tq->harmonic * psi));
}

double bob_model_torque_at(const bob_model *m, int k, double t, double theta, double w)
{
    if (!m) return NAN;
    const bob_torque *tq = &m->torques[k];
    if (tq->coord < 0) return bob_model_torque_value(m, k, t);
    double value = tq->mean * (1.0 - tq->ripple * cos(tq->harmonic * theta));
    if (tq->max_cadence > 0) value *= 1.0 - w / tq->max_cadence;
    return value;
}

int bob_model_free_running(const bob_model *m)
{
    if (!m) return 0;
    for (int k = 0; k < m->nchains; k++)
        if (m->chains[k].model == BOB_CHAIN_CONSTRAINT) return 1;
    return 0;
}

int bob_body_point_slot(const bob_body *b, int p)
{
    if (!b) return -1;
    for (int k = 0; k < b->npoints; k++)
        if (b->point[k] == p) return k;
    return -1;
}

int bob_model_body_of_point(const bob_model *m, int p)
{
    if (!m) return -1;
    for (int b = 0; b < m->nbodies; b++)
        for (int k = 0; k < m->bodies[b].npoints; k++)
            if (m->bodies[b].point[k] == p) return b;
    return -1;
}

static int valid_point(const bob_model *m, int p)
{
    return p >= 0 && p < m->npoints;
}

static int valid_body_or_ground(const bob_model *m, int b)
{
    return b == BOB_GROUND || (b >= 0 && b < m->nbodies);
}

/* Reports the first inconsistency; the loader reports most problems earlier with the
 * exact field, this catches what models built in code get wrong. */
bob_status bob_model_check(const bob_model *m, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_model_check", "m");
    if (m->npoints == 0) {
        bob_error_set(err, m, NULL, "model has no points");
        return BOB_ERR_INPUT;
    }
    for (int i = 0; i < m->npoints; i++) {
        const bob_point *p = &m->points[i];
        if (!isfinite(p->x) || !isfinite(p->y)) {
            bob_error_set(err, m, &p->src, "point '%s' has a non-finite position", p->name);
            return BOB_ERR_INPUT;
        }
        if (bob_model_body_of_point(m, i) < 0 && !p->fixed) {
            bob_error_set(err, m, &p->src, "point '%s' belongs to no body and is not fixed",
                          p->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nbodies; i++) {
        const bob_body *b = &m->bodies[i];
        if (b->npoints < 2 || b->npoints > BOB_BODY_MAX_POINTS) {
            bob_error_set(err, m, &b->src, "body '%s' needs 2 to %d points, has %d", b->name,
                          BOB_BODY_MAX_POINTS, b->npoints);
            return BOB_ERR_INPUT;
        }
        for (int k = 0; k < b->npoints; k++) {
            if (!valid_point(m, b->point[k])) {
                bob_error_set(err, m, &b->src, "body '%s' refers to a missing point", b->name);
                return BOB_ERR_INPUT;
            }
            for (int j = 0; j < k; j++)
                if (b->point[j] == b->point[k]) {
                    bob_error_set(err, m, &b->src, "body '%s' lists point '%s' twice", b->name,
                                  m->points[b->point[k]].name);
                    return BOB_ERR_INPUT;
                }
        }
        double dx = b->local[1][0] - b->local[0][0], dy = b->local[1][1] - b->local[0][1];
        if (!(hypot(dx, dy) > 1e-9)) {
            bob_error_set(err, m, &b->src, "body '%s': its first two points coincide", b->name);
            return BOB_ERR_INPUT;
        }
        if (!(b->mass >= 0) || !isfinite(b->mass)) {
            bob_error_set(err, m, &b->src, "body '%s': mass must be >= 0 kg (is %g)", b->name,
                          b->mass);
            return BOB_ERR_INPUT;
        }
        if (!(b->inertia >= 0) || !isfinite(b->inertia)) {
            bob_error_set(err, m, &b->src, "body '%s': inertia must be >= 0 kg m^2 (is %g)",
                          b->name, b->inertia);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->ncoords; i++) {
        const bob_coord *c = &m->coords[i];
        if (!valid_point(m, c->a) || !valid_point(m, c->b) || c->a == c->b ||
            !valid_body_or_ground(m, c->ref_body) || (c->sense != 1 && c->sense != -1)) {
            bob_error_set(err, m, &c->src, "coordinate '%s' is ill-defined", c->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nwheels; i++) {
        const bob_wheel *w = &m->wheels[i];
        if (w->body < 0 || w->body >= m->nbodies || !valid_point(m, w->hub) || w->coord < 0 ||
            w->coord >= m->ncoords || m->coords[w->coord].kind != BOB_COORD_ANGLE ||
            m->coords[w->coord].ref_body != BOB_GROUND) {
            bob_error_set(err, m, &w->src,
                          "wheel '%s' needs a body, a hub point and an absolute angle", w->name);
            return BOB_ERR_INPUT;
        }
        if (!(w->radius > 0)) {
            bob_error_set(err, m, &w->src, "wheel '%s': radius must be > 0 m", w->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nlinks; i++) {
        const bob_angle_link *l = &m->links[i];
        if (!valid_point(m, l->a) || !valid_point(m, l->b) || l->a == l->b ||
            !valid_body_or_ground(m, l->ref_body) || l->coord >= m->ncoords ||
            (l->sense != 1 && l->sense != -1) || !isfinite(l->ratio)) {
            bob_error_set(err, m, &l->src, "angle relation '%s' is ill-defined", l->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nsliders; i++) {
        const bob_slider *sl = &m->sliders[i];
        if (sl->body < 0 || sl->body >= m->nbodies || !valid_body_or_ground(m, sl->guide) ||
            sl->guide == sl->body || !valid_point(m, sl->point) || !valid_point(m, sl->line_a) ||
            !valid_point(m, sl->line_b) || sl->line_a == sl->line_b) {
            bob_error_set(err, m, &sl->src, "slider '%s' is ill-defined", sl->name);
            return BOB_ERR_INPUT;
        }
        if (bob_body_point_slot(&m->bodies[sl->body], sl->point) < 0) {
            bob_error_set(err, m, &sl->src, "slider '%s': point '%s' is not a point of body '%s'",
                          sl->name, m->points[sl->point].name, m->bodies[sl->body].name);
            return BOB_ERR_INPUT;
        }
        const int ends[2] = {sl->line_a, sl->line_b};
        for (int e = 0; e < 2; e++) {
            const bob_point *pt = &m->points[ends[e]];
            int on_guide = sl->guide == BOB_GROUND
                               ? pt->fixed
                               : bob_body_point_slot(&m->bodies[sl->guide], ends[e]) >= 0;
            if (!on_guide) {
                bob_error_set(err, m, &sl->src, "slider '%s': line point '%s' is not %s", sl->name,
                              pt->name,
                              sl->guide == BOB_GROUND ? "a fixed point (the guide is the ground)"
                                                      : "a point of the guide body");
                return BOB_ERR_INPUT;
            }
        }
        const bob_point *a = &m->points[sl->line_a], *b = &m->points[sl->line_b];
        if (!(hypot(b->x - a->x, b->y - a->y) > 1e-9)) {
            bob_error_set(err, m, &sl->src, "slider '%s': line points '%s' and '%s' coincide",
                          sl->name, a->name, b->name);
            return BOB_ERR_INPUT;
        }
    }
    if (m->ndrivers > 1) {
        bob_error_set(err, m, &m->drivers[1].src, "only one driver is supported");
        return BOB_ERR_INPUT;
    }
    for (int i = 0; i < m->ndrivers; i++) {
        const bob_driver *d = &m->drivers[i];
        if (d->coord < 0 || d->coord >= m->ncoords || !isfinite(d->speed) ||
            !isfinite(d->initial)) {
            bob_error_set(err, m, &d->src, "driver needs a coordinate and finite values");
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nsprings; i++) {
        const bob_spring *s = &m->springs[i];
        if (!valid_point(m, s->a) || !valid_point(m, s->b) || s->a == s->b) {
            bob_error_set(err, m, &s->src, "spring '%s' needs two distinct points", s->name);
            return BOB_ERR_INPUT;
        }
        if (!(s->rate >= 0) || !(s->damping >= 0) || !isfinite(s->rate) || !isfinite(s->damping)) {
            bob_error_set(err, m, &s->src, "spring '%s': rate and damping must be >= 0", s->name);
            return BOB_ERR_INPUT;
        }
        if (s->law == BOB_SPRING_AIR &&
            (!(s->length_max > 0) || !(s->air_volume > 0) || !(s->air_area > 0) ||
             !(s->air_exponent >= 1) || !(s->air_pressure >= 0) ||
             !(s->air_negative_volume >= 0))) {
            bob_error_set(err, m, &s->src,
                          "air spring '%s' needs length_max, volume and piston area > 0, an "
                          "exponent >= 1 and a pressure >= 0",
                          s->name);
            return BOB_ERR_INPUT;
        }
        if (s->law == BOB_SPRING_PROGRESSIVE &&
            (!(s->length_max > s->length_min) || !(s->length_min > 0) || !(s->progression >= 0))) {
            bob_error_set(err, m, &s->src,
                          "progressive spring '%s' needs 0 < length_min < length_max and a "
                          "progression >= 0",
                          s->name);
            return BOB_ERR_INPUT;
        }
        if (!(s->bumper_rate >= 0) || (s->bumper_rate > 0 && !(s->bumper_depth > 0))) {
            bob_error_set(err, m, &s->src, "spring '%s': bumper rate >= 0 and depth > 0", s->name);
            return BOB_ERR_INPUT;
        }
        if (s->law != BOB_SPRING_AIR && !(s->sag_length > 0) && !(s->free_length > 0)) {
            bob_error_set(err, m, &s->src, "spring '%s' needs a free length or a sag length > 0",
                          s->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->ntorques; i++) {
        const bob_torque *t = &m->torques[i];
        if (t->body < 0 || t->body >= m->nbodies || !valid_body_or_ground(m, t->reaction_body) ||
            t->reaction_body == t->body || !isfinite(t->mean) || !isfinite(t->ripple)) {
            bob_error_set(err, m, &t->src, "torque '%s' is ill-defined", t->name);
            return BOB_ERR_INPUT;
        }
        if (t->coord >= m->ncoords || !(t->max_cadence >= 0) || !isfinite(t->max_cadence)) {
            bob_error_set(err, m, &t->src, "torque '%s' is ill-defined", t->name);
            return BOB_ERR_INPUT;
        }
        if (m->ndrivers == 0 && t->ripple != 0 && t->coord < 0) {
            bob_error_set(err, m, &t->src,
                          "torque '%s' varies with the phase but there is no driver", t->name);
            return BOB_ERR_INPUT;
        }
    }
    for (int i = 0; i < m->nchains; i++) {
        const bob_chain *c = &m->chains[i];
        if (c->ring_body < 0 || c->ring_body >= m->nbodies || c->cog_body < 0 ||
            c->cog_body >= m->nbodies || !valid_point(m, c->ring_centre) ||
            !valid_point(m, c->cog_centre) || c->torque < 0 || c->torque >= m->ntorques) {
            bob_error_set(err, m, &c->src, "chain is ill-defined");
            return BOB_ERR_INPUT;
        }
        if (!(c->ring_radius > 0) || !(c->cog_radius > 0)) {
            bob_error_set(err, m, &c->src, "chain: sprocket radii must be > 0 m");
            return BOB_ERR_INPUT;
        }
        if (c->model == BOB_CHAIN_CONSTRAINT &&
            (c->ring_coord < 0 || c->ring_coord >= m->ncoords || c->cog_coord < 0 ||
             c->cog_coord >= m->ncoords || m->coords[c->ring_coord].kind != BOB_COORD_ANGLE ||
             m->coords[c->cog_coord].kind != BOB_COORD_ANGLE)) {
            bob_error_set(err, m, &c->src, "chain: a constraint needs the sprockets' angles");
            return BOB_ERR_INPUT;
        }
    }
    const bob_resistance *rs = &m->resistance;
    if (rs->drag_body >= m->nbodies || !(rs->rho >= 0) || !(rs->cda >= 0) || !(rs->crr >= 0) ||
        !isfinite(rs->rho) || !isfinite(rs->cda) || !isfinite(rs->crr) || !isfinite(rs->wind)) {
        bob_error_set(err, m, &rs->src, "resistance is ill-defined");
        return BOB_ERR_INPUT;
    }
    if (m->shock >= m->nsprings) {
        bob_error_set(err, m, NULL, "the measured shock is not a spring-damper of the model");
        return BOB_ERR_INPUT;
    }
    return bob_model_check_limits(m, err);
}

bob_status bob_model_gear_absolute(bob_model *m, int link, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_model_gear_absolute", "m");
    if (link < 0 || link >= m->nlinks) {
        bob_error_set(err, m, NULL, "no angle relation %d", link);
        return BOB_ERR_INPUT;
    }
    bob_angle_link *l = &m->links[link];
    if (l->absolute) return BOB_OK;
    if (l->coord < 0 || l->ratio == 0 || m->coords[l->coord].kind != BOB_COORD_ANGLE ||
        m->coords[l->coord].ref_body == BOB_GROUND) {
        bob_error_set(err, m, &l->src,
                      "angles: absolute needs a gear: an input angle coordinate measured from a "
                      "body and a ratio");
        return BOB_ERR_INPUT;
    }
    char name[BOB_NAME_MAX + 8];
    snprintf(name, sizeof name, "%s_abs", m->coords[l->coord].name);
    if (strlen(name) >= BOB_NAME_MAX || bob_model_find_coord(m, name) >= 0) {
        bob_error_set(err, m, &l->src, "angles: absolute: cannot name the coordinate '%s'", name);
        return BOB_ERR_INPUT;
    }
    int in = l->coord;
    int k = bob_model_add_coord(m, name, BOB_COORD_ANGLE);
    if (k < 0) {
        bob_error_set(err, m, NULL, "out of memory");
        return BOB_ERR_INTERNAL;
    }
    l = &m->links[link]; /* the arrays may have moved */
    bob_coord *c = &m->coords[k];
    const bob_coord *from = &m->coords[in];
    c->a = from->a;
    c->b = from->b;
    c->ref_body = BOB_GROUND;
    c->axis = from->axis;
    c->sense = from->sense;
    c->src = l->src;
    l->ref_body = BOB_GROUND;
    l->coord = k;
    l->offset = NAN;
    l->absolute = 1;
    return BOB_OK;
}

bob_status bob_model_set_operating(bob_model *m, double cadence_rpm, double torque,
                                   double grade_percent, bob_error *err)
{
    if (!m) return bob_null_arg(err, "bob_model_set_operating", "m");
    if (!isnan(cadence_rpm)) {
        if (!m->ndrivers) {
            bob_error_set(err, m, NULL, "--cadence needs a model with a driver");
            return BOB_ERR_INPUT;
        }
        if (!(cadence_rpm >= BOB_MIN_CADENCE_RPM && cadence_rpm <= BOB_MAX_CADENCE_RPM)) {
            bob_error_set(err, m, NULL, "cadence must be in [%g, %g] rpm (is %g)",
                          BOB_MIN_CADENCE_RPM, BOB_MAX_CADENCE_RPM, cadence_rpm);
            return BOB_ERR_INPUT;
        }
        m->drivers[0].speed = cadence_rpm * 2 * M_PI / 60;
    }
    if (!isnan(torque)) {
        if (!m->ntorques) {
            bob_error_set(err, m, NULL, "--torque needs a model with a pedalling torque");
            return BOB_ERR_INPUT;
        }
        if (!(torque >= 0 && torque <= 1000)) {
            bob_error_set(err, m, NULL, "torque must be in [0, 1000] N m (is %g)", torque);
            return BOB_ERR_INPUT;
        }
        for (int k = 0; k < m->ntorques; k++)
            m->torques[k].mean = torque;
    }
    if (!isnan(grade_percent)) {
        if (!(grade_percent >= -50 && grade_percent <= 50)) {
            bob_error_set(err, m, NULL, "grade must be in [-50, 50] %% (is %g)", grade_percent);
            return BOB_ERR_INPUT;
        }
        double g = hypot(m->gravity[0], m->gravity[1]), a = atan(grade_percent / 100);
        m->grade = grade_percent / 100;
        m->gravity[0] = -g * sin(a);
        m->gravity[1] = -g * cos(a);
    }
    return BOB_OK;
}
