/* bobsim: reading a model file (YAML, see docs/model-format.md) into a bob_model.
 *
 * The file is parsed into a libfyaml document, then each top-level section is read into
 * the model in a fixed order (parameters first, so that any number can name one). Every
 * value is read through a few helpers that know the value's place in the file (its line
 * and dotted field path), so each problem is reported as "file:line: field: what is
 * wrong" and loading stops at the first one.
 */
#include "nullarg.h"
#include "model_file.h"

#include "bob_limits.h"

#include <libfyaml.h>

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define FIELD_MAX (BOB_NAME_MAX * 2)
#define DEFAULT_PITCH 0.0127 /* m: the 1/2 inch bicycle chain */
#define DEFAULT_CADENCE 84.0 /* rpm */
#define MAX_PARTS 64
#define PI 3.14159265358979323846
#define DEG (PI / 180) /* rad per degree */

#define TRY(expr)                                                                                  \
    do {                                                                                           \
        bob_status s_ = (expr);                                                                    \
        if (s_ != BOB_OK) return s_;                                                               \
    } while (0)

/* A value in the file: its node (NULL when empty), the line of its key (1-based) and
 * its dotted field path. */
typedef struct item {
    struct fy_node *node;
    int line;
    char field[FIELD_MAX];
} item;

typedef struct loader {
    bob_model *m;
    bob_error *err;
} loader;

bob_load_options bob_default_load_options(void)
{
    return (bob_load_options){.overrides = NULL,
                              .noverrides = 0,
                              .hold_driver = -1,
                              .gear_angles = -1,
                              .theta_origin = -1};
}

/* ---- errors ---------------------------------------------------------------------------- */

static bob_status fail(loader *L, const item *at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static bob_status fail(loader *L, const item *at, const char *fmt, ...)
{
    char text[BOB_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    bob_src src = {.line = at ? at->line : 0};
    snprintf(src.field, sizeof src.field, "%s", at && at->field[0] ? at->field : "(top level)");
    bob_error_set(L->err, L->m, &src, "%s", text);
    return BOB_ERR_INPUT;
}

static bob_status out_of_memory(loader *L)
{
    bob_error_set(L->err, L->m, NULL, "out of memory");
    return BOB_ERR_INTERNAL;
}

static void set_src(bob_src *src, const item *it)
{
    src->line = it->line;
    snprintf(src->field, sizeof src->field, "%s", it->field);
}

/* ---- walking the document -------------------------------------------------------------- */

/* Line (1-based) of the first scalar in node, fallback when it has none. */
static int node_line(struct fy_node *node, int fallback)
{
    if (!node) return fallback;
    if (fy_node_is_scalar(node)) {
        struct fy_token *tok = fy_node_get_scalar_token(node);
        const struct fy_mark *mark = tok ? fy_token_start_mark(tok) : NULL;
        return mark ? mark->line + 1 : fallback;
    }
    void *iter = NULL;
    if (fy_node_is_mapping(node)) {
        struct fy_node_pair *pair = fy_node_mapping_iterate(node, &iter);
        return pair ? node_line(fy_node_pair_key(pair), fallback) : fallback;
    }
    struct fy_node *first = fy_node_sequence_iterate(node, &iter);
    return first ? node_line(first, fallback) : fallback;
}

static const char *kind_name(struct fy_node *node)
{
    if (node && fy_node_is_mapping(node)) return "a mapping";
    if (node && fy_node_is_sequence(node)) return "a sequence";
    const char *s = node ? fy_node_get_scalar0(node) : NULL;
    return s && s[0] ? "a scalar" : "empty";
}

/* The text of a scalar ("" when empty), NULL for a mapping or sequence. */
static const char *scalar(struct fy_node *node)
{
    if (!node) return "";
    if (!fy_node_is_scalar(node)) return NULL;
    const char *s = fy_node_get_scalar0(node);
    return s ? s : "";
}

static void make_item(item *out, const item *parent, const char *key, struct fy_node *value,
                      int line)
{
    out->node = value;
    out->line = line;
    /* "parent.key" (the parent's path cut at FIELD_MAX / 2 characters), or "key", cut to
     * the field's size: what snprintf("%.*s.%s") gives, without its cost on every entry of
     * every file (a third of loading a model) */
    size_t cap = sizeof out->field - 1, n = 0;
    if (parent->field[0]) {
        size_t p = strnlen(parent->field, FIELD_MAX / 2);
        n = p < cap ? p : cap;
        memmove(out->field, parent->field, n);
        if (n < cap) out->field[n++] = '.';
    }
    size_t k = strlen(key);
    if (k > cap - n) k = cap - n;
    memcpy(out->field + n, key, k);
    out->field[n + k] = 0;
}

/* The next entry of mapping map: its key in *key (NULL unless a scalar) and its value in
 * *out; 0 at the end. */
static int next_entry(const item *map, void **iter, const char **key, item *out)
{
    struct fy_node_pair *pair = fy_node_mapping_iterate(map->node, iter);
    if (!pair) return 0;
    struct fy_node *k = fy_node_pair_key(pair);
    *key = scalar(k);
    make_item(out, map, *key ? *key : "?", fy_node_pair_value(pair), node_line(k, map->line));
    return 1;
}

/* Element i of sequence seq, the next after *iter (NULL to start: the caller counts i
 * from 0 alongside; iterating keeps a long sequence linear); 0 past its end. */
static int element(const item *seq, void **iter, int i, item *out)
{
    struct fy_node *node = fy_node_sequence_iterate(seq->node, iter);
    if (!node) return 0;
    out->node = node;
    out->line = node_line(node, seq->line);
    snprintf(out->field, sizeof out->field, "%.*s[%d]", FIELD_MAX / 2, seq->field, i);
    return 1;
}

/* The value under key in mapping map; 0 when map has no such key. */
static int child(const item *map, const char *key, item *out)
{
    void *iter = NULL;
    const char *k;
    item value;
    while (next_entry(map, &iter, &k, &value))
        if (k && strcmp(k, key) == 0) {
            *out = value;
            return 1;
        }
    return 0;
}

static bob_status missing(loader *L, const item *map, const char *key, const char *hint)
{
    item at;
    make_item(&at, map, key, NULL, map->line);
    return fail(L, &at, "required key missing%s%s", hint ? ": " : "", hint ? hint : "");
}

/* The value under a required key. */
static bob_status need(loader *L, const item *map, const char *key, item *out)
{
    return child(map, key, out) ? BOB_OK : missing(L, map, key, NULL);
}

static bob_status need_mapping(loader *L, const item *it)
{
    if (it->node && fy_node_is_mapping(it->node)) return BOB_OK;
    return fail(L, it, "must be a mapping (is %s)", kind_name(it->node));
}

static bob_status need_sequence(loader *L, const item *it, int min, int max)
{
    if (!it->node || !fy_node_is_sequence(it->node))
        return fail(L, it, "must be a sequence (is %s)", kind_name(it->node));
    int n = fy_node_sequence_item_count(it->node);
    if (n < min || n > max) {
        if (min == max) return fail(L, it, "must have %d entries (has %d)", min, n);
        if (n < min) return fail(L, it, "must have at least %d entries (has %d)", min, n);
        return fail(L, it, "may have at most %d entries (has %d)", max, n);
    }
    return BOB_OK;
}

/* A key of a mapping and its line, for the duplicate check. */
typedef struct key_at {
    const char *key;
    int line, order;
} key_at;

static int key_at_cmp(const void *a, const void *b)
{
    const key_at *x = a, *y = b;
    int c = strcmp(x->key, y->key);
    return c ? c : (x->order > y->order) - (x->order < y->order);
}

/* Keys given twice in any mapping of the tree, and merge keys, which libfyaml 0.7 resolves
 * without letting the mapping's own keys override the merged ones. Each mapping's keys are
 * sorted, so a mapping of n keys costs n log n (the tree's depth is limited by screen). */
static bob_status check_duplicates(loader *L, const item *it)
{
    item a;
    if (it->node && fy_node_is_sequence(it->node)) {
        void *seq_iter = NULL;
        for (int i = 0; element(it, &seq_iter, i, &a); i++)
            TRY(check_duplicates(L, &a));
    }
    if (!it->node || !fy_node_is_mapping(it->node)) return BOB_OK;
    int count = fy_node_mapping_item_count(it->node);
    key_at *keys = calloc((size_t)(count > 0 ? count : 1), sizeof *keys);
    if (!keys) return out_of_memory(L);
    void *iter = NULL;
    const char *key;
    int n = 0;
    bob_status st = BOB_OK;
    for (int k = 0; st == BOB_OK && next_entry(it, &iter, &key, &a); k++) {
        if (key && strcmp(key, "<<") == 0)
            st = fail(L, &a, "merge keys (<<) are not supported; alias a whole value instead");
        else if (key && n < count)
            keys[n++] = (key_at){key, a.line, k};
        if (st == BOB_OK) st = check_duplicates(L, &a);
    }
    if (st == BOB_OK) {
        qsort(keys, (size_t)n, sizeof *keys, key_at_cmp);
        /* the first repeated key in file order, reported against its first occurrence */
        int worst = -1;
        for (int k = 1; k < n; k++)
            if (strcmp(keys[k].key, keys[k - 1].key) == 0 &&
                (worst < 0 || keys[k].order < keys[worst].order))
                worst = k;
        if (worst >= 0) {
            int first = worst;
            while (first > 0 && strcmp(keys[first - 1].key, keys[worst].key) == 0)
                first--;
            item at;
            make_item(&at, it, keys[worst].key, NULL, keys[worst].line);
            st = fail(L, &at, "given twice (first at line %d)", keys[first].line);
        }
    }
    free(keys);
    return st;
}

/* map must be a mapping with scalar keys; unless allowed is NULL, each one of allowed
 * (NULL-terminated) or "doc" (a string). */
static bob_status check_keys(loader *L, const item *map, const char *const allowed[])
{
    TRY(need_mapping(L, map));
    void *iter = NULL;
    const char *key;
    item value;
    while (next_entry(map, &iter, &key, &value)) {
        item at = value;
        if (!key || !key[0]) return fail(L, &at, "a key must be a non-empty scalar");
        if (allowed && strcmp(key, "doc") == 0) { /* documentation, allowed everywhere */
            if (!scalar(at.node))
                return fail(L, &at, "must be a string (is %s)", kind_name(at.node));
            continue;
        }
        int known = !allowed;
        for (int i = 0; allowed && allowed[i] && !known; i++)
            known = strcmp(allowed[i], key) == 0;
        if (!known) return fail(L, &at, "unknown key");
        if (strlen(key) >= BOB_NAME_MAX)
            return fail(L, &at, "name longer than %d characters", BOB_NAME_MAX - 1);
    }
    return BOB_OK;
}

/* Which of the NULL-terminated keys map has: its index in *which (-1: none) and its
 * value in *out. More than one of them is an error. */
static bob_status choose(loader *L, const item *map, const char *const keys[], int *which,
                         item *out)
{
    *which = -1;
    for (int i = 0; keys[i]; i++) {
        item it;
        if (!child(map, keys[i], &it)) continue;
        if (*which >= 0) {
            char list[128] = "";
            for (int k = 0; keys[k]; k++)
                snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
                         k ? (keys[k + 1] ? ", " : " or ") : "", keys[k]);
            return fail(L, &it, "give only one of %s", list);
        }
        *which = i;
        *out = it;
    }
    return BOB_OK;
}

/* Each of the NULL-terminated keys is an error in map (they make no sense with why). */
static bob_status forbid(loader *L, const item *map, const char *const keys[], const char *why)
{
    item it;
    for (int i = 0; keys[i]; i++)
        if (child(map, keys[i], &it)) return fail(L, &it, "not allowed %s", why);
    return BOB_OK;
}

/* ---- values ---------------------------------------------------------------------------- */

enum {
    ANY = 0,
    POSITIVE = 1 << 0, /* > 0 */
    NONNEG = 1 << 1,   /* >= 0 */
    WHOLE = 1 << 2,    /* an integer */
    LITERAL = 1 << 3,  /* a number, not a parameter name */
    REQUIRED = 1 << 4, /* (in a numspec) the key must be present */
};

/* A number under key of a mapping, into *dst (left as it is when the key is absent). */
typedef struct numspec {
    const char *key;
    double *dst;
    int rule;
    const char *unit;
} numspec;

static int is_identifier(const char *s)
{
    if (!(isalpha((unsigned char)*s) || *s == '_')) return 0;
    for (; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_')) return 0;
    return 1;
}

/* Parses all of s as a decimal number (bob_parse_decimal: no hexadecimal, inf or nan);
 * an overflow gives an infinity, refused by the caller as not finite. */
static int parse_number(const char *s, double *out)
{
    int rc = bob_parse_decimal(s, out);
    if (rc == -2) *out = s[0] == '-' ? -INFINITY : INFINITY;
    return rc != -1;
}

/* A number or the name of a parameter, checked against rule (unit for the message). */
static bob_status read_number(loader *L, const item *it, int rule, const char *unit, double *out)
{
    const char *s = scalar(it->node);
    const char *sp = unit && unit[0] ? " " : "";
    if (!unit) unit = "";
    if (!s) return fail(L, it, "must be a number (is %s)", kind_name(it->node));
    if (!s[0]) return fail(L, it, "must be a number (is empty)");
    double v;
    if (!parse_number(s, &v)) {
        if ((rule & LITERAL) || !is_identifier(s))
            return fail(L, it, "must be a number%s (is '%s')",
                        rule & LITERAL ? "" : " or a parameter name", s);
        int p = bob_model_find_param(L->m, s);
        if (p < 0) return fail(L, it, "unknown parameter '%s'", s);
        v = L->m->params[p].value;
    }
    if (!isfinite(v)) return fail(L, it, "must be a finite number (is %s)", s);
    if ((rule & POSITIVE) && !(v > 0)) return fail(L, it, "must be > 0%s%s (is %g)", sp, unit, v);
    if ((rule & NONNEG) && !(v >= 0)) return fail(L, it, "must be >= 0%s%s (is %g)", sp, unit, v);
    if ((rule & WHOLE) && (v != floor(v) || fabs(v) > 1e6))
        return fail(L, it, "must be a whole number (is %g)", v);
    *out = v;
    return BOB_OK;
}

/* The number under key of mapping map into *dst (left as it is when absent). */
static bob_status read_key_number(loader *L, const item *map, const char *key, int rule,
                                  const char *unit, double *dst)
{
    item it;
    if (child(map, key, &it)) return read_number(L, &it, rule, unit, dst);
    return rule & REQUIRED ? missing(L, map, key, NULL) : BOB_OK;
}

/* Reads the numbers of spec (terminated by a NULL key) from mapping map. */
static bob_status read_numbers(loader *L, const item *map, const numspec *spec)
{
    for (; spec->key; spec++)
        TRY(read_key_number(L, map, spec->key, spec->rule, spec->unit, spec->dst));
    return BOB_OK;
}

/* A sequence of exactly n numbers. */
static bob_status read_numlist(loader *L, const item *it, int n, int rule, const char *unit,
                               double *out)
{
    TRY(need_sequence(L, it, n, n));
    item el;
    void *seq_iter = NULL;
    for (int i = 0; element(it, &seq_iter, i, &el); i++)
        TRY(read_number(L, &el, rule, unit, &out[i]));
    return BOB_OK;
}

static bob_status read_string(loader *L, const item *it, char *dst, size_t size)
{
    const char *s = scalar(it->node);
    if (!s) return fail(L, it, "must be a string (is %s)", kind_name(it->node));
    if (dst && strlen(s) >= size) return fail(L, it, "longer than %d characters", (int)size - 1);
    if (dst) snprintf(dst, size, "%s", s);
    return BOB_OK;
}

/* One of the NULL-terminated words: its index in *out. */
static bob_status read_word(loader *L, const item *it, const char *const words[], int *out)
{
    const char *s = scalar(it->node);
    for (int i = 0; s && words[i]; i++)
        if (strcmp(s, words[i]) == 0) {
            *out = i;
            return BOB_OK;
        }
    char list[128] = "";
    for (int k = 0; words[k]; k++) {
        if (k > 0 && (strcmp(words[k], "False") == 0)) break; /* read_bool's spellings */
        size_t used = strlen(list);
        snprintf(list + used, sizeof list - used, "%s%s",
                 k ? (words[k + 1] && strcmp(words[k + 1], "False") != 0 ? ", " : " or ") : "",
                 words[k]);
    }
    return fail(L, it, "must be %s (is '%s')", list, s ? s : kind_name(it->node));
}

static bob_status read_bool(loader *L, const item *it, int *out)
{
    static const char *const words[] = {"false", "true", "False", "True", "FALSE", "TRUE", NULL};
    TRY(read_word(L, it, words, out));
    *out %= 2;
    return BOB_OK;
}

static bob_status read_sense(loader *L, const item *it, int *out)
{
    static const char *const words[] = {"ccw", "cw", NULL};
    int w;
    TRY(read_word(L, it, words, &w));
    *out = w == 0 ? 1 : -1;
    return BOB_OK;
}

/* ---- references to elements ------------------------------------------------------------ */

typedef enum ref_kind {
    REF_POINT,
    REF_BODY,
    REF_BODY_OR_GROUND,
    REF_COORD,
    REF_SPRING,
    REF_TORQUE
} ref_kind;

static const struct {
    const char *noun;
    int (*find)(const bob_model *, const char *);
} refs[] = {
    [REF_POINT] = {"point", bob_model_find_point},
    [REF_BODY] = {"body", bob_model_find_body},
    [REF_BODY_OR_GROUND] = {"body", bob_model_find_body},
    [REF_COORD] = {"coordinate", bob_model_find_coord},
    [REF_SPRING] = {"spring", bob_model_find_spring},
    [REF_TORQUE] = {"torque", bob_model_find_torque},
};

/* The name of an element of the given kind: its index in *out. */
static bob_status read_ref(loader *L, const item *it, ref_kind kind, int *out)
{
    const char *s = scalar(it->node);
    if (!s || !s[0])
        return fail(L, it, "must be the name of a %s (is %s)", refs[kind].noun,
                    s ? "empty" : kind_name(it->node));
    if (kind == REF_BODY_OR_GROUND && strcmp(s, "ground") == 0) {
        *out = BOB_GROUND;
        return BOB_OK;
    }
    *out = refs[kind].find(L->m, s);
    if (*out < 0) return fail(L, it, "unknown %s '%s'", refs[kind].noun, s);
    return BOB_OK;
}

/* A sequence of min..max distinct names of elements of kind: *n of them into out. */
static bob_status read_refs(loader *L, const item *it, ref_kind kind, int min, int max, int *out,
                            int *n)
{
    TRY(need_sequence(L, it, min, max));
    item el;
    void *seq_iter = NULL;
    for (int i = 0; element(it, &seq_iter, i, &el); i++) {
        TRY(read_ref(L, &el, kind, &out[i]));
        for (int j = 0; j < i; j++)
            if (out[j] == out[i])
                return fail(L, &el, "%s '%s' is listed twice", refs[kind].noun, scalar(el.node));
    }
    if (n) *n = fy_node_sequence_item_count(it->node);
    return BOB_OK;
}

/* ---- sections -------------------------------------------------------------------------- */

static bob_status read_parameters(loader *L, const item *sec, const bob_load_options *opt)
{
    static const char *const keys[] = {"value", "min", "max", "unit", "design", NULL};
    if (sec) {
        TRY(check_keys(L, sec, NULL));
        void *iter = NULL;
        const char *name;
        item it;
        while (next_entry(sec, &iter, &name, &it)) {
            if (!is_identifier(name))
                return fail(L, &it,
                            "a parameter name must be letters, digits and _, "
                            "not starting with a digit");
            double value = NAN, lower = NAN, upper = NAN;
            char unit[16] = "", doc[160] = "";
            int design = 0;
            if (it.node && fy_node_is_mapping(it.node)) {
                TRY(check_keys(L, &it, keys));
                item v;
                if (child(&it, "unit", &v)) TRY(read_string(L, &v, unit, sizeof unit));
                if (child(&it, "doc", &v)) { /* kept whole in the file, cut here if long */
                    TRY(read_string(L, &v, NULL, 0));
                    snprintf(doc, sizeof doc, "%s", scalar(v.node));
                }
                if (child(&it, "design", &v)) TRY(read_bool(L, &v, &design));
                TRY(read_numbers(L, &it,
                                 (numspec[]){{"value", &value, LITERAL | REQUIRED, ""},
                                             {"min", &lower, LITERAL, ""},
                                             {"max", &upper, LITERAL, ""},
                                             {NULL, NULL, 0, NULL}}));
            } else {
                TRY(read_number(L, &it, LITERAL, "", &value));
            }
            if (lower > upper) return fail(L, &it, "min %g is above max %g", lower, upper);
            if (value < lower || value > upper)
                return fail(L, &it, "value %g outside its bounds [%g, %g]", value,
                            isnan(lower) ? -INFINITY : lower, isnan(upper) ? INFINITY : upper);
            if (design && (isnan(lower) || isnan(upper)))
                return fail(L, &it, "a design variable needs min and max");
            int p = bob_model_add_param(L->m, name, value);
            if (p < 0) return out_of_memory(L);
            L->m->params[p].lower = lower;
            L->m->params[p].upper = upper;
            L->m->params[p].design = design;
            snprintf(L->m->params[p].unit, sizeof L->m->params[p].unit, "%s", unit);
            snprintf(L->m->params[p].doc, sizeof L->m->params[p].doc, "%s", doc);
            set_src(&L->m->params[p].src, &it);
        }
    }
    for (int i = 0; opt && i < opt->noverrides; i++) {
        const bob_override *o = &opt->overrides[i];
        int p = o->name ? bob_model_find_param(L->m, o->name) : -1;
        if (p < 0) {
            bob_error_set(L->err, L->m, NULL, "override: the model has no parameter '%s'",
                          o->name ? o->name : "(null)");
            return BOB_ERR_INPUT;
        }
        bob_param *par = &L->m->params[p];
        if (!isfinite(o->value) || o->value < par->lower || o->value > par->upper) {
            bob_error_set(L->err, L->m, &par->src, "override %g outside the bounds [%g, %g]",
                          o->value, isnan(par->lower) ? -INFINITY : par->lower,
                          isnan(par->upper) ? INFINITY : par->upper);
            return BOB_ERR_INPUT;
        }
        par->value = o->value;
    }
    return BOB_OK;
}

static bob_status read_gravity(loader *L, const item *it)
{
    static const char *const keys[] = {"g", "grade_percent", NULL};
    double g = 9.81, grade = 0;
    TRY(check_keys(L, it, keys));
    TRY(read_numbers(L, it,
                     (numspec[]){{"g", &g, NONNEG, "m/s^2"},
                                 {"grade_percent", &grade, ANY, "%"},
                                 {NULL, NULL, 0, NULL}}));
    item at;
    if (!(g <= BOB_MAX_GRAVITY) && child(it, "g", &at))
        return fail(L, &at, "%g m/s^2 outside [0, %g] m/s^2", g, BOB_MAX_GRAVITY);
    if (!(fabs(grade) <= BOB_MAX_GRADE_PERCENT) && child(it, "grade_percent", &at))
        return fail(L, &at, "%g %% outside [%g, %g] %%", grade, -BOB_MAX_GRADE_PERCENT,
                    BOB_MAX_GRADE_PERCENT);
    double a = atan(grade / 100);
    L->m->grade = grade / 100;
    L->m->gravity[0] = -g * sin(a);
    L->m->gravity[1] = -g * cos(a);
    return BOB_OK;
}

static bob_status read_points(loader *L, const item *sec)
{
    static const char *const keys[] = {"at", "fixed", "mass", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it;
    while (next_entry(sec, &iter, &name, &it)) {
        double at[2], mass = 0;
        int fixed = 0;
        item pos = it, flag;
        if (it.node && fy_node_is_mapping(it.node)) {
            TRY(check_keys(L, &it, keys));
            TRY(need(L, &it, "at", &pos));
            if (child(&it, "fixed", &flag)) TRY(read_bool(L, &flag, &fixed));
            TRY(read_key_number(L, &it, "mass", NONNEG, "kg", &mass));
        }
        TRY(read_numlist(L, &pos, 2, ANY, "m", at));
        int p = bob_model_add_point(L->m, name, at[0], at[1]);
        if (p < 0) return out_of_memory(L);
        L->m->points[p].fixed = fixed;
        L->m->points[p].mass = mass;
        set_src(&L->m->points[p].src, &it);
    }
    return BOB_OK;
}

/* Body-local coordinates of the body's points from local / length / lengths / the drawing. */
static bob_status read_geometry(loader *L, const item *it, bob_body *b)
{
    static const char *const keys[] = {"local", "length", "lengths", NULL};
    const bob_point *pts = L->m->points;
    item g;
    int which;
    TRY(choose(L, it, keys, &which, &g));
    if (which == 0) {
        TRY(need_sequence(L, &g, b->npoints, b->npoints));
        item el;
        void *seq_iter = NULL;
        for (int i = 0; element(&g, &seq_iter, i, &el); i++)
            TRY(read_numlist(L, &el, 2, ANY, "m", b->local[i]));
    } else if (which == 1) {
        if (b->npoints != 2)
            return fail(L, &g, "only for a body of 2 points (this one has %d)", b->npoints);
        double len;
        TRY(read_number(L, &g, POSITIVE, "m", &len));
        b->local[1][0] = len;
    } else if (which == 2) {
        if (b->npoints != 3)
            return fail(L, &g, "only for a body of 3 points (this one has %d)", b->npoints);
        double l[3]; /* ab, ac, bc */
        TRY(read_numlist(L, &g, 3, POSITIVE, "m", l));
        if (l[0] > l[1] + l[2] || l[1] > l[0] + l[2] || l[2] > l[0] + l[1])
            return fail(L, &g, "%g, %g, %g violate the triangle inequality", l[0], l[1], l[2]);
        double x = (l[0] * l[0] + l[1] * l[1] - l[2] * l[2]) / (2 * l[0]);
        double y = sqrt(fmax(0, l[1] * l[1] - x * x));
        const bob_point *pa = &pts[b->point[0]], *pb = &pts[b->point[1]], *pc = &pts[b->point[2]];
        double side = (pb->x - pa->x) * (pc->y - pa->y) - (pb->y - pa->y) * (pc->x - pa->x);
        b->local[1][0] = l[0];
        b->local[2][0] = x;
        b->local[2][1] = side < 0 ? -y : y;
    } else {
        for (int k = 0; k < b->npoints; k++) {
            b->local[k][0] = pts[b->point[k]].x;
            b->local[k][1] = pts[b->point[k]].y;
        }
    }
    if (!(hypot(b->local[1][0] - b->local[0][0], b->local[1][1] - b->local[0][1]) > 1e-9))
        return fail(L, which >= 0 ? &g : it, "the body's first two points coincide");
    return BOB_OK;
}

/* mass (required), com and inertia or gyration (NAN when absent) of a mapping. */
static bob_status read_mass_props(loader *L, const item *it, double *mass, double com[2],
                                  double *inertia)
{
    static const char *const rot[] = {"inertia", "gyration", NULL};
    item c;
    int which;
    *mass = com[0] = com[1] = *inertia = NAN;
    TRY(read_key_number(L, it, "mass", NONNEG | REQUIRED, "kg", mass));
    if (child(it, "com", &c)) TRY(read_numlist(L, &c, 2, ANY, "m", com));
    TRY(choose(L, it, rot, &which, &c));
    if (which == 0) TRY(read_number(L, &c, NONNEG, "kg m^2", inertia));
    if (which == 1) {
        double r;
        TRY(read_number(L, &c, POSITIVE, "m", &r));
        *inertia = *mass * r * r;
    }
    return BOB_OK;
}

/* Several parts combined into one mass, centre of mass and inertia (parallel axis). */
static bob_status read_parts(loader *L, const item *seq, bob_body *b)
{
    static const char *const keys[] = {"name", "mass", "com", "inertia", "gyration", NULL};
    struct {
        double mass, com[2], inertia;
    } part[MAX_PARTS];
    TRY(need_sequence(L, seq, 1, MAX_PARTS));
    int n = fy_node_sequence_item_count(seq->node);
    double total = 0, cx = 0, cy = 0, inertia = 0;
    item el, s;
    void *seq_iter = NULL;
    for (int i = 0; element(seq, &seq_iter, i, &el); i++) {
        TRY(check_keys(L, &el, keys));
        if (child(&el, "name", &s)) TRY(read_string(L, &s, NULL, 0));
        TRY(read_mass_props(L, &el, &part[i].mass, part[i].com, &part[i].inertia));
        if (isnan(part[i].com[0])) return missing(L, &el, "com", NULL);
        if (isnan(part[i].inertia)) return missing(L, &el, "inertia", "give inertia or gyration");
        total += part[i].mass;
        cx += part[i].mass * part[i].com[0];
        cy += part[i].mass * part[i].com[1];
    }
    if (total > 0) { /* parts of no mass at all: a massless link (centre of mass at 0) */
        cx /= total;
        cy /= total;
    }
    for (int i = 0; i < n; i++) {
        double dx = part[i].com[0] - cx, dy = part[i].com[1] - cy;
        inertia += part[i].inertia + part[i].mass * (dx * dx + dy * dy);
    }
    b->mass = total;
    b->com[0] = cx;
    b->com[1] = cy;
    b->inertia = inertia;
    return BOB_OK;
}

/* A 3-point body with a density stands for its three sides as uniform bars of that
 * linear density (kg/m): mass = density x perimeter, centre of mass at the
 * length-weighted mean of the sides' midpoints, inertia the sum of the bars' own
 * inertias m L^2 / 12 and their parallel-axis terms about that centre. */
static bob_status triangle_of_bars(loader *L, const item *at, bob_body *b, double density)
{
    double mass = 0, cx = 0, cy = 0, inertia = 0, len[3], mid[3][2];
    for (int k = 0; k < 3; k++) {
        const double *p = b->local[k], *q = b->local[(k + 1) % 3];
        len[k] = hypot(q[0] - p[0], q[1] - p[1]);
        mid[k][0] = (p[0] + q[0]) / 2;
        mid[k][1] = (p[1] + q[1]) / 2;
        mass += density * len[k];
        cx += density * len[k] * mid[k][0];
        cy += density * len[k] * mid[k][1];
    }
    if (!(mass > 0)) return fail(L, at, "the triangle's sides have no length");
    cx /= mass;
    cy /= mass;
    for (int k = 0; k < 3; k++) {
        double mk = density * len[k], dx = mid[k][0] - cx, dy = mid[k][1] - cy;
        inertia += mk * len[k] * len[k] / 12 + mk * (dx * dx + dy * dy);
    }
    if (!(inertia > 0)) return fail(L, at, "the triangle's points are collinear: no inertia");
    b->mass = mass;
    b->com[0] = cx;
    b->com[1] = cy;
    b->inertia = inertia;
    return BOB_OK;
}

static bob_status read_body_mass(loader *L, const item *it, bob_body *b)
{
    static const char *const kinds[] = {"mass", "density", "parts", NULL};
    static const char *const extras[] = {"com", "inertia", "gyration", NULL};
    item v;
    int which;
    TRY(choose(L, it, kinds, &which, &v));
    if (which < 0) return missing(L, it, "mass", "give mass, density or parts");
    double len = hypot(b->local[1][0] - b->local[0][0], b->local[1][1] - b->local[0][1]);
    if (which == 0) {
        TRY(read_mass_props(L, it, &b->mass, b->com, &b->inertia));
        if (isnan(b->com[0])) {
            b->com[0] = b->com[1] = 0;
            for (int k = 0; k < b->npoints; k++) {
                b->com[0] += b->local[k][0] / b->npoints;
                b->com[1] += b->local[k][1] / b->npoints;
            }
        }
        if (isnan(b->inertia)) {
            if (b->npoints != 2)
                return missing(L, it, "inertia",
                               "give inertia or gyration for a body of 3+ points");
            b->inertia = b->mass * len * len / 12;
        }
        return BOB_OK;
    }
    TRY(forbid(L, it, extras, which == 1 ? "with density" : "with parts (give them per part)"));
    if (which == 2) return read_parts(L, &v, b);
    if (b->npoints != 2 && b->npoints != 3)
        return fail(L, &v, "only for a body of 2 or 3 points (this one has %d)", b->npoints);
    double density;
    TRY(read_number(L, &v, POSITIVE, "kg/m", &density));
    if (b->npoints == 3) return triangle_of_bars(L, &v, b, density);
    b->mass = density * len;
    b->com[0] = (b->local[0][0] + b->local[1][0]) / 2;
    b->com[1] = (b->local[0][1] + b->local[1][1]) / 2;
    b->inertia = b->mass * len * len / 12;
    return BOB_OK;
}

/* Each point mass joins the first body through its point: the body's mass, centre of mass
 * and inertia about it become those of the two together (parallel axes). */
static bob_status lump_point_masses(loader *L)
{
    bob_model *m = L->m;
    for (int p = 0; p < m->npoints; p++) {
        double mp = m->points[p].mass;
        if (!(mp > 0)) continue;
        int b = bob_model_body_of_point(m, p), k = 0;
        if (b < 0) {
            item at = {.line = m->points[p].src.line};
            snprintf(at.field, sizeof at.field, "points.%s.mass", m->points[p].name);
            return fail(L, &at, "a point mass needs a body through its point");
        }
        bob_body *bd = &m->bodies[b];
        while (bd->point[k] != p)
            k++;
        double M = bd->mass + mp, c[2];
        for (int i = 0; i < 2; i++)
            c[i] = (bd->mass * bd->com[i] + mp * bd->local[k][i]) / M;
        double d0 = hypot(bd->com[0] - c[0], bd->com[1] - c[1]);
        double d1 = hypot(bd->local[k][0] - c[0], bd->local[k][1] - c[1]);
        bd->inertia += bd->mass * d0 * d0 + mp * d1 * d1;
        bd->mass = M;
        bd->com[0] = c[0];
        bd->com[1] = c[1];
    }
    return BOB_OK;
}

static bob_status read_bodies(loader *L, const item *sec)
{
    static const char *const keys[] = {"points",  "local",    "length",  "lengths", "mass", "com",
                                       "inertia", "gyration", "density", "parts",   NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        if (strcmp(name, "ground") == 0) return fail(L, &it, "the name 'ground' is reserved");
        int i = bob_model_add_body(L->m, name);
        if (i < 0) return out_of_memory(L);
        bob_body *b = &L->m->bodies[i];
        set_src(&b->src, &it);
        TRY(need(L, &it, "points", &v));
        TRY(read_refs(L, &v, REF_POINT, 2, BOB_BODY_MAX_POINTS, b->point, &b->npoints));
        TRY(read_geometry(L, &it, b));
        TRY(read_body_mass(L, &it, b));
    }
    return lump_point_masses(L);
}

static bob_status read_coordinates(loader *L, const item *sec)
{
    static const char *const keys[] = {"angle",    "distance", "relative_to",
                                       "axis_deg", "sense",    NULL};
    static const char *const kinds[] = {"angle", "distance", NULL};
    static const char *const angle_only[] = {"relative_to", "axis_deg", "sense", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        int which;
        TRY(choose(L, &it, kinds, &which, &v));
        if (which < 0) return missing(L, &it, "angle", "give angle or distance");
        int i = bob_model_add_coord(L->m, name, which == 0 ? BOB_COORD_ANGLE : BOB_COORD_DISTANCE);
        if (i < 0) return out_of_memory(L);
        bob_coord *c = &L->m->coords[i];
        set_src(&c->src, &it);
        int ab[2];
        TRY(read_refs(L, &v, REF_POINT, 2, 2, ab, NULL));
        c->a = ab[0];
        c->b = ab[1];
        if (which == 1) {
            TRY(forbid(L, &it, angle_only, "for a distance"));
            continue;
        }
        double axis_deg = 0;
        if (child(&it, "relative_to", &v)) TRY(read_ref(L, &v, REF_BODY_OR_GROUND, &c->ref_body));
        if (child(&it, "sense", &v)) TRY(read_sense(L, &v, &c->sense));
        TRY(read_key_number(L, &it, "axis_deg", ANY, "deg", &axis_deg));
        c->axis = axis_deg * DEG;
    }
    return BOB_OK;
}

/* A coordinate reference that must be an angle (absolute: measured from the ground). */
static bob_status read_angle_coord(loader *L, const item *it, int absolute, int *out)
{
    TRY(read_ref(L, it, REF_COORD, out));
    const bob_coord *c = &L->m->coords[*out];
    if (c->kind != BOB_COORD_ANGLE)
        return fail(L, it, "coordinate '%s' is a distance, not an angle", c->name);
    if (absolute && c->ref_body != BOB_GROUND)
        return fail(L, it,
                    "coordinate '%s' must be an absolute angle (it is relative to body '%s')",
                    c->name, L->m->bodies[c->ref_body].name);
    return BOB_OK;
}

static bob_status read_wheels(loader *L, const item *sec)
{
    static const char *const keys[] = {"body", "hub", "radius", "angle", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        if (bob_model_add_wheel(L->m, name) < 0) return out_of_memory(L);
        bob_wheel *w = &L->m->wheels[L->m->nwheels - 1];
        set_src(&w->src, &it);
        TRY(need(L, &it, "body", &v));
        TRY(read_ref(L, &v, REF_BODY, &w->body));
        TRY(need(L, &it, "hub", &v));
        TRY(read_ref(L, &v, REF_POINT, &w->hub));
        if (bob_body_point_slot(&L->m->bodies[w->body], w->hub) < 0)
            return fail(L, &v, "point '%s' is not a point of body '%s'", L->m->points[w->hub].name,
                        L->m->bodies[w->body].name);
        TRY(read_key_number(L, &it, "radius", POSITIVE | REQUIRED, "m", &w->radius));
        TRY(need(L, &it, "angle", &v));
        TRY(read_angle_coord(L, &v, 1, &w->coord));
    }
    return BOB_OK;
}

static bob_status read_sliders(loader *L, const item *sec)
{
    static const char *const keys[] = {"body", "point", "guide", "line", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        if (bob_model_add_slider(L->m, name) < 0) return out_of_memory(L);
        bob_slider *sl = &L->m->sliders[L->m->nsliders - 1];
        set_src(&sl->src, &it);
        TRY(need(L, &it, "body", &v));
        TRY(read_ref(L, &v, REF_BODY, &sl->body));
        TRY(need(L, &it, "point", &v));
        TRY(read_ref(L, &v, REF_POINT, &sl->point));
        if (bob_body_point_slot(&L->m->bodies[sl->body], sl->point) < 0)
            return fail(L, &v, "point '%s' is not a point of body '%s'",
                        L->m->points[sl->point].name, L->m->bodies[sl->body].name);
        TRY(need(L, &it, "guide", &v));
        TRY(read_ref(L, &v, REF_BODY_OR_GROUND, &sl->guide));
        if (sl->guide == sl->body) return fail(L, &v, "a body cannot slide on itself");
        item line;
        TRY(need(L, &it, "line", &line));
        int ab[2];
        TRY(read_refs(L, &line, REF_POINT, 2, 2, ab, NULL));
        if (ab[0] == ab[1]) return fail(L, &line, "the line needs two different points");
        for (int e = 0; e < 2; e++) {
            const bob_point *pt = &L->m->points[ab[e]];
            if (sl->guide == BOB_GROUND && !pt->fixed)
                return fail(L, &line,
                            "point '%s' is not fixed; a line on the ground runs "
                            "through fixed points",
                            pt->name);
            if (sl->guide != BOB_GROUND && bob_body_point_slot(&L->m->bodies[sl->guide], ab[e]) < 0)
                return fail(L, &line, "point '%s' is not a point of the guide body '%s'", pt->name,
                            L->m->bodies[sl->guide].name);
        }
        const bob_point *a = &L->m->points[ab[0]], *b = &L->m->points[ab[1]];
        if (!(hypot(b->x - a->x, b->y - a->y) > 1e-9))
            return fail(L, &line, "points '%s' and '%s' coincide: they give the line no direction",
                        a->name, b->name);
        sl->line_a = ab[0];
        sl->line_b = ab[1];
    }
    return BOB_OK;
}

static bob_status read_angle_relations(loader *L, const item *seq)
{
    static const char *const keys[] = {"name",  "vector",    "relative_to", "sense", "input",
                                       "ratio", "angle_deg", "angles",      NULL};
    static const char *const angle_words[] = {"relative", "absolute", NULL};
    TRY(need_sequence(L, seq, 0, 1000));
    item it, v;
    void *seq_iter = NULL;
    for (int n = 0; element(seq, &seq_iter, n, &it); n++) {
        TRY(check_keys(L, &it, keys));
        char name[BOB_NAME_MAX];
        snprintf(name, sizeof name, "relation %d", n);
        if (child(&it, "name", &v)) TRY(read_string(L, &v, name, sizeof name));
        int i = bob_model_add_link(L->m, name);
        if (i < 0) return out_of_memory(L);
        bob_angle_link *l = &L->m->links[i];
        set_src(&l->src, &it);
        int ab[2];
        TRY(need(L, &it, "vector", &v));
        TRY(read_refs(L, &v, REF_POINT, 2, 2, ab, NULL));
        l->a = ab[0];
        l->b = ab[1];
        if (child(&it, "relative_to", &v)) TRY(read_ref(L, &v, REF_BODY_OR_GROUND, &l->ref_body));
        if (child(&it, "sense", &v)) TRY(read_sense(L, &v, &l->sense));
        if (child(&it, "input", &v)) TRY(read_angle_coord(L, &v, 0, &l->coord));
        double offset_deg = NAN;
        /* `ratio: chain`: the chain's teeth give it once the chain is read */
        const char *word = child(&it, "ratio", &v) ? scalar(v.node) : NULL;
        l->from_chain = word && strcmp(word, "chain") == 0;
        if (l->from_chain) {
            if (l->coord < 0)
                return fail(L, &v, "a ratio from the chain needs an input coordinate");
        } else {
            TRY(read_key_number(L, &it, "ratio", ANY, "", &l->ratio));
        }
        TRY(read_key_number(L, &it, "angle_deg", ANY, "deg", &offset_deg));
        l->offset = offset_deg * DEG; /* NAN stays NAN: from the drawing */
        if (child(&it, "angles", &v)) {
            int w;
            TRY(read_word(L, &v, angle_words, &w));
            if (w == 1 && (l->coord < 0 || l->ratio == 0))
                return fail(L, &v, "absolute angles need an input coordinate and a ratio");
            l->absolute = w; /* converted once all relations are read */
        }
    }
    return BOB_OK;
}

/* The gears' angles as the file or the load option says: with absolute angles each gear
 * ties the angles of its two vectors from the ground (bob_model_gear_absolute). */
static bob_status apply_gear_angles(loader *L, int option)
{
    bob_model *m = L->m;
    int gears = 0;
    for (int k = 0; k < m->nlinks; k++) {
        bob_angle_link *l = &m->links[k];
        if (l->coord < 0 || l->ratio == 0) continue;
        gears++;
        int absolute = option >= 0 ? option : l->absolute;
        l->absolute = 0;
        if (absolute) TRY(bob_model_gear_absolute(m, k, L->err));
    }
    if (option >= 0 && gears == 0) {
        bob_error_set(L->err, m, NULL, "--gear needs a model with a gear relation");
        return BOB_ERR_INPUT;
    }
    return BOB_OK;
}

static bob_status read_driver(loader *L, const item *it, int hold_option, int origin_option)
{
    static const char *const keys[] = {"coordinate", "initial_deg",  "cadence_rpm",
                                       "hold",       "theta_origin", NULL};
    item v;
    TRY(check_keys(L, it, keys));
    int i = bob_model_add_driver(L->m);
    if (i < 0) return out_of_memory(L);
    bob_driver *d = &L->m->drivers[i];
    set_src(&d->src, it);
    TRY(need(L, it, "coordinate", &v));
    TRY(read_angle_coord(L, &v, 0, &d->coord));
    double initial_deg = 0, cadence = DEFAULT_CADENCE;
    TRY(read_numbers(L, it,
                     (numspec[]){{"initial_deg", &initial_deg, ANY, "deg"},
                                 {"cadence_rpm", &cadence, ANY, "rpm"},
                                 {NULL, NULL, 0, NULL}}));
    d->initial = initial_deg * DEG;
    d->speed = cadence * 2 * PI / 60;
    if (child(it, "hold", &v)) TRY(read_bool(L, &v, &d->hold));
    if (hold_option >= 0) d->hold = hold_option > 0;
    if (child(it, "theta_origin", &v)) {
        static const char *const origins[] = {"top", "horizontal", NULL};
        TRY(read_word(L, &v, origins, &d->theta_origin));
    }
    if (origin_option >= 0) d->theta_origin = origin_option;
    d->origin = bob_model_theta_origin_value(L->m, d->coord, d->theta_origin);
    return BOB_OK;
}

/* Defaults of the end-stop bumpers (docs/model-format.md, "Springs"): an elastomer
 * bumper of a few millimetres that carries a shock's bottom-out load (~5 kN) within about
 * 4 mm: 5e5 N/m at contact, the rate growing by as much every 2 mm. */
#define BUMPER_RATE 5e5   /* N/m */
#define BUMPER_DEPTH 2e-3 /* m */
#define AIR_EXPONENT 1.4  /* adiabatic: bobbing at 2-3 Hz leaves the gas no time to cool */

/* A spring's air: section (law: air). */
static bob_status read_air(loader *L, const item *spring, bob_spring *s, int has_sag)
{
    static const char *const keys[] = {"pressure",   "volume",          "piston_area",
                                       "polytropic", "negative_volume", NULL};
    item it, v;
    TRY(need(L, spring, "air", &it));
    TRY(need_mapping(L, &it));
    TRY(check_keys(L, &it, keys));
    s->air_exponent = AIR_EXPONENT;
    TRY(read_numbers(
        L, &it,
        (numspec[]){{"pressure", &s->air_pressure, NONNEG | (has_sag ? 0 : REQUIRED), "Pa"},
                    {"volume", &s->air_volume, POSITIVE | REQUIRED, "m^3"},
                    {"piston_area", &s->air_area, POSITIVE | REQUIRED, "m^2"},
                    {"polytropic", &s->air_exponent, POSITIVE, ""},
                    {"negative_volume", &s->air_negative_volume, NONNEG, "m^3"},
                    {NULL, NULL, 0, NULL}}));
    if (!(s->air_exponent >= 1 && s->air_exponent <= 1.7) && child(&it, "polytropic", &v))
        return fail(L, &v, "must be within [1, 1.7] (1 isothermal, 1.4 adiabatic air; is %g)",
                    s->air_exponent);
    if (s->length_min > 0 &&
        !(s->air_volume - s->air_area * (s->length_max - s->length_min) > 0.05 * s->air_volume) &&
        child(&it, "volume", &v))
        return fail(L, &v,
                    "%g m^3 is used up before length_min: the piston (%g m^2) sweeps %g m^3 "
                    "over the stroke; at least 5 %% must stay",
                    s->air_volume, s->air_area, s->air_area * (s->length_max - s->length_min));
    return BOB_OK;
}

static bob_status read_springs(loader *L, const item *sec)
{
    static const char *const keys[] = {"between",    "rate",        "damping",      "free_length",
                                       "sag_length", "law",         "progression",  "length_min",
                                       "length_max", "bumper_rate", "bumper_depth", "air",
                                       NULL};
    static const char *const lengths[] = {"free_length", "sag_length", NULL};
    static const char *const laws[] = {"linear", "progressive", "air", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        int i = bob_model_add_spring(L->m, name);
        if (i < 0) return out_of_memory(L);
        bob_spring *s = &L->m->springs[i];
        set_src(&s->src, &it);
        int ab[2];
        TRY(need(L, &it, "between", &v));
        TRY(read_refs(L, &v, REF_POINT, 2, 2, ab, NULL));
        s->a = ab[0];
        s->b = ab[1];
        int law = 0;
        if (child(&it, "law", &v)) TRY(read_word(L, &v, laws, &law));
        s->law = (bob_spring_law)law;
        TRY(read_numbers(L, &it,
                         (numspec[]){{"rate", &s->rate,
                                      NONNEG | (s->law == BOB_SPRING_AIR ? 0 : REQUIRED), "N/m"},
                                     {"damping", &s->damping, NONNEG, "N s/m"},
                                     {"length_min", &s->length_min, POSITIVE, "m"},
                                     {"length_max", &s->length_max, POSITIVE, "m"},
                                     {NULL, NULL, 0, NULL}}));
        if (s->length_min > 0 && s->length_max > 0 && !(s->length_min < s->length_max) &&
            child(&it, "length_min", &v))
            return fail(L, &v, "must be shorter than length_max (%g m; is %g m)", s->length_max,
                        s->length_min);
        if (s->length_min > 0 || s->length_max > 0) {
            s->bumper_rate = BUMPER_RATE;
            s->bumper_depth = BUMPER_DEPTH;
        }
        TRY(read_numbers(L, &it,
                         (numspec[]){{"bumper_rate", &s->bumper_rate, NONNEG, "N/m"},
                                     {"bumper_depth", &s->bumper_depth, POSITIVE, "m"},
                                     {NULL, NULL, 0, NULL}}));
        if (!(s->length_min > 0 || s->length_max > 0)) {
            static const char *const stops[] = {"bumper_rate", "bumper_depth", NULL};
            TRY(forbid(L, &it, stops, "without length_min or length_max (the bumpers' place)"));
        }
        if (s->law == BOB_SPRING_PROGRESSIVE) {
            TRY(read_key_number(L, &it, "progression", NONNEG | REQUIRED, "", &s->progression));
            if (!(s->length_min > 0))
                return missing(L, &it, "length_min",
                               "a progressive "
                               "spring's rate rises over the stroke");
            if (!(s->length_max > 0))
                return missing(L, &it, "length_max",
                               "a progressive "
                               "spring's rate rises over the stroke");
        } else {
            static const char *const only[] = {"progression", NULL};
            TRY(forbid(L, &it, only, "for this law (only for law: progressive)"));
        }
        if (s->law == BOB_SPRING_AIR) {
            static const char *const none[] = {"free_length", "rate", NULL};
            TRY(forbid(L, &it, none, "for an air spring (its pressure and volumes set it)"));
            if (!(s->length_max > 0))
                return missing(L, &it, "length_max",
                               "an air spring's chambers are given at "
                               "full extension");
            if (child(&it, "sag_length", &v))
                TRY(read_number(L, &v, POSITIVE, "m", &s->sag_length));
            TRY(read_air(L, &it, s, s->sag_length > 0));
            continue;
        }
        if (child(&it, "air", &v))
            return fail(L, &v, "not allowed for this law (only for law: air)");
        int which;
        TRY(choose(L, &it, lengths, &which, &v));
        if (which < 0) return missing(L, &it, "free_length", "give free_length or sag_length");
        TRY(read_number(L, &v, POSITIVE, "m", which == 0 ? &s->free_length : &s->sag_length));
    }
    return BOB_OK;
}

static bob_status read_torques(loader *L, const item *sec, int origin_option)
{
    static const char *const keys[] = {"body",         "reaction",        "mean",
                                       "ripple",       "harmonic",        "angle",
                                       "theta_origin", "max_cadence_rpm", NULL};
    TRY(check_keys(L, sec, NULL));
    void *iter = NULL;
    const char *name;
    item it, v;
    while (next_entry(sec, &iter, &name, &it)) {
        TRY(check_keys(L, &it, keys));
        int i = bob_model_add_torque(L->m, name);
        if (i < 0) return out_of_memory(L);
        bob_torque *t = &L->m->torques[i];
        set_src(&t->src, &it);
        TRY(need(L, &it, "body", &v));
        TRY(read_ref(L, &v, REF_BODY, &t->body));
        if (child(&it, "reaction", &v)) {
            TRY(read_ref(L, &v, REF_BODY_OR_GROUND, &t->reaction_body));
            if (t->reaction_body == t->body) return fail(L, &v, "must differ from body");
        }
        double harmonic = t->harmonic;
        TRY(read_numbers(L, &it,
                         (numspec[]){{"mean", &t->mean, REQUIRED, "N m"},
                                     {"ripple", &t->ripple, ANY, ""},
                                     {"harmonic", &harmonic, WHOLE | NONNEG, ""},
                                     {NULL, NULL, 0, NULL}}));
        t->harmonic = (int)harmonic;
        /* the free-running rider: T follows the crank's angle (no driver) */
        if (child(&it, "angle", &v)) {
            TRY(read_angle_coord(L, &v, 0, &t->coord));
            const bob_coord *c = &L->m->coords[t->coord];
            if (bob_body_point_slot(&L->m->bodies[t->body], c->a) < 0 ||
                bob_body_point_slot(&L->m->bodies[t->body], c->b) < 0)
                return fail(L, &v, "coordinate '%s' is not an angle of body '%s'", c->name,
                            L->m->bodies[t->body].name);
            if (child(&it, "theta_origin", &v)) {
                static const char *const origins[] = {"top", "horizontal", NULL};
                TRY(read_word(L, &v, origins, &t->theta_origin));
            }
            if (origin_option >= 0) t->theta_origin = origin_option;
            t->origin = bob_model_theta_origin_value(L->m, t->coord, t->theta_origin);
            double rpm = 0;
            TRY(read_key_number(L, &it, "max_cadence_rpm", POSITIVE, "rpm", &rpm));
            t->max_cadence = rpm * 2 * PI / 60;
        } else {
            static const char *const need_angle[] = {"theta_origin", "max_cadence_rpm", NULL};
            TRY(forbid(L, &it, need_angle, "without angle (only a torque that follows the crank)"));
        }
    }
    return BOB_OK;
}

/* A sprocket: its body, centre point and radius (given, or from teeth and pitch), and
 * the teeth of the sprockets of its kind the drive offers (list_key: `chainrings` or
 * `cassette`; the one in use among them). */
static bob_status read_sprocket(loader *L, const item *it, const char *list_key, int *body,
                                int *centre, double *radius, int *teeth_out, double *pitch_out,
                                int *list, int *nlist)
{
    const char *const keys[] = {"body", "centre", "radius", "teeth", "pitch", list_key, NULL};
    static const char *const sizes[] = {"radius", "teeth", NULL};
    item v;
    TRY(check_keys(L, it, keys));
    TRY(need(L, it, "body", &v));
    TRY(read_ref(L, &v, REF_BODY, body));
    TRY(need(L, it, "centre", &v));
    TRY(read_ref(L, &v, REF_POINT, centre));
    if (bob_body_point_slot(&L->m->bodies[*body], *centre) < 0)
        return fail(L, &v, "point '%s' is not a point of body '%s'", L->m->points[*centre].name,
                    L->m->bodies[*body].name);
    int which;
    TRY(choose(L, it, sizes, &which, &v));
    if (which < 0) return missing(L, it, "radius", "give radius or teeth");
    *teeth_out = 0;
    *nlist = 0;
    if (which == 0) {
        if (child(it, "pitch", &v)) return fail(L, &v, "only with teeth");
        if (child(it, list_key, &v)) return fail(L, &v, "only with teeth");
        return read_number(L, &v, POSITIVE, "m", radius);
    }
    double teeth, pitch = DEFAULT_PITCH;
    TRY(read_number(L, &v, WHOLE, "", &teeth));
    if (teeth < 3 || teeth > BOB_MAX_TEETH)
        return fail(L, &v, "must be from 3 to %d (is %g)", BOB_MAX_TEETH, teeth);
    TRY(read_key_number(L, it, "pitch", POSITIVE, "m", &pitch));
    *radius = bob_sprocket_radius((int)teeth, pitch);
    *teeth_out = (int)teeth;
    *pitch_out = pitch;
    if (child(it, list_key, &v)) {
        TRY(need_sequence(L, &v, 1, BOB_MAX_SPROCKETS));
        item el;
        void *iter = NULL;
        int in_use = 0;
        for (int i = 0; element(&v, &iter, i, &el); i++) {
            double t;
            TRY(read_number(L, &el, WHOLE | LITERAL, "", &t));
            if (t < 3 || t > BOB_MAX_TEETH)
                return fail(L, &el, "teeth must be from 3 to %d (is %g)", BOB_MAX_TEETH, t);
            for (int k = 0; k < *nlist; k++)
                if (list[k] == (int)t) return fail(L, &el, "%g teeth listed twice", t);
            list[(*nlist)++] = (int)t;
            in_use |= (int)t == *teeth_out;
        }
        if (!in_use)
            return fail(L, &v, "the sprocket in use (teeth: %d) is not in the list", *teeth_out);
    }
    return BOB_OK;
}

/* The gear relations of the chain (an input and a ratio, the vector on the cog's body):
 * `ratio: chain` takes ring teeth / cog teeth (the radii's ratio without teeth); a number
 * must agree with the teeth, so that the file has one gear ratio. */
static bob_status chain_ratios(loader *L, const bob_chain *c)
{
    bob_model *m = L->m;
    const bob_body *cog = &m->bodies[c->cog_body];
    double teeth_ratio = c->ring_teeth && c->cog_teeth ? (double)c->ring_teeth / c->cog_teeth
                                                       : c->ring_radius / c->cog_radius;
    for (int k = 0; k < m->nlinks; k++) {
        bob_angle_link *l = &m->links[k];
        if (l->from_chain) {
            l->ratio = teeth_ratio;
            continue;
        }
        if (l->coord < 0 || l->ratio == 0 || !c->ring_teeth || !c->cog_teeth ||
            bob_body_point_slot(cog, l->a) < 0 || bob_body_point_slot(cog, l->b) < 0)
            continue;
        if (fabs(fabs(l->ratio) - teeth_ratio) > 1e-6 * teeth_ratio) {
            bob_error_set(L->err, m, &l->src,
                          "ratio %.9g disagrees with the chain's %d / %d = %.9g teeth; write "
                          "`ratio: chain` to take it from the teeth",
                          l->ratio, c->ring_teeth, c->cog_teeth, teeth_ratio);
            return BOB_ERR_INPUT;
        }
    }
    return BOB_OK;
}

/* The ANGLE coordinate whose vector lies on body b (a sprocket's rotation), -1. */
static int angle_of_body(const bob_model *m, int b)
{
    for (int k = 0; k < m->ncoords; k++) {
        const bob_coord *c = &m->coords[k];
        if (c->kind == BOB_COORD_ANGLE && bob_body_point_slot(&m->bodies[b], c->a) >= 0 &&
            bob_body_point_slot(&m->bodies[b], c->b) >= 0)
            return k;
    }
    return -1;
}

/* `model: constraint`: the sprockets' angles, and no gear relation on the cog's body (the
 * chain replaces it). */
static bob_status chain_constraint(loader *L, const item *it, bob_chain *c)
{
    bob_model *m = L->m;
    item v;
    c->ring_coord = angle_of_body(m, c->ring_body);
    c->cog_coord = angle_of_body(m, c->cog_body);
    if (c->ring_coord < 0 || c->cog_coord < 0) {
        int ring = c->ring_coord < 0;
        child(it, ring ? "ring" : "cog", &v);
        return fail(L, &v,
                    "a chain constraint needs an angle coordinate of a vector on body '%s' (its "
                    "rotation)",
                    m->bodies[ring ? c->ring_body : c->cog_body].name);
    }
    const bob_body *cog = &m->bodies[c->cog_body];
    for (int k = 0; k < m->nlinks; k++) {
        const bob_angle_link *l = &m->links[k];
        if (l->coord >= 0 && (l->from_chain || (bob_body_point_slot(cog, l->a) >= 0 &&
                                                bob_body_point_slot(cog, l->b) >= 0))) {
            bob_error_set(L->err, m, &l->src,
                          "gear relation '%s': the chain constraint (chain.model: constraint) "
                          "replaces it; remove it",
                          l->name);
            return BOB_ERR_INPUT;
        }
    }
    return BOB_OK;
}

static bob_status read_chain(loader *L, const item *it)
{
    static const char *const keys[] = {"ring", "cog", "torque", "model", "freewheel", NULL};
    item v;
    TRY(check_keys(L, it, keys));
    int i = bob_model_add_chain(L->m);
    if (i < 0) return out_of_memory(L);
    bob_chain *c = &L->m->chains[i];
    set_src(&c->src, it);
    double pitch = DEFAULT_PITCH;
    TRY(need(L, it, "ring", &v));
    TRY(read_sprocket(L, &v, "chainrings", &c->ring_body, &c->ring_centre, &c->ring_radius,
                      &c->ring_teeth, &pitch, c->rings, &c->nrings));
    c->pitch = pitch;
    TRY(need(L, it, "cog", &v));
    TRY(read_sprocket(L, &v, "cassette", &c->cog_body, &c->cog_centre, &c->cog_radius,
                      &c->cog_teeth, &pitch, c->cogs, &c->ncogs));
    if (c->ring_teeth && c->cog_teeth && pitch != c->pitch)
        return fail(L, &v, "the cog's pitch (%g m) differs from the ring's (%g m): one chain",
                    pitch, c->pitch);
    if (!c->ring_teeth) c->pitch = pitch;
    TRY(need(L, it, "torque", &v));
    TRY(read_ref(L, &v, REF_TORQUE, &c->torque));
    if (child(it, "model", &v)) {
        static const char *const models[] = {"force", "constraint", NULL};
        TRY(read_word(L, &v, models, &c->model));
    }
    if (c->model == BOB_CHAIN_CONSTRAINT) {
        if (child(it, "freewheel", &v)) TRY(read_bool(L, &v, &c->freewheel));
        TRY(chain_constraint(L, it, c));
    } else if (child(it, "freewheel", &v)) {
        return fail(L, &v, "only with model: constraint");
    }
    return chain_ratios(L, c);
}

/* resistance: {drag: {body, rho, cda, wind}, rolling: {crr}} */
static bob_status read_resistance(loader *L, const item *it)
{
    static const char *const keys[] = {"drag", "rolling", NULL};
    static const char *const drag_keys[] = {"body", "rho", "cda", "wind", NULL};
    static const char *const rolling_keys[] = {"crr", NULL};
    bob_resistance *r = &L->m->resistance;
    item d, v;
    TRY(check_keys(L, it, keys));
    set_src(&r->src, it);
    if (child(it, "drag", &d)) {
        TRY(check_keys(L, &d, drag_keys));
        set_src(&r->drag_src, &d);
        TRY(need(L, &d, "body", &v));
        TRY(read_ref(L, &v, REF_BODY, &r->drag_body));
        TRY(read_numbers(L, &d,
                         (numspec[]){{"rho", &r->rho, REQUIRED | NONNEG, "kg/m^3"},
                                     {"cda", &r->cda, REQUIRED | NONNEG, "m^2"},
                                     {"wind", &r->wind, ANY, "m/s"},
                                     {NULL, NULL, 0, NULL}}));
        if (r->rho > 10 && child(&d, "rho", &v))
            return fail(L, &v, "must be at most 10 kg/m^3 (is %g)", r->rho);
        if (r->cda > 10 && child(&d, "cda", &v))
            return fail(L, &v, "must be at most 10 m^2 (is %g)", r->cda);
        if (fabs(r->wind) > 50 && child(&d, "wind", &v))
            return fail(L, &v, "must be within +-50 m/s (is %g)", r->wind);
    }
    if (child(it, "rolling", &d)) {
        TRY(check_keys(L, &d, rolling_keys));
        set_src(&r->rolling_src, &d);
        TRY(read_key_number(L, &d, "crr", REQUIRED | NONNEG, "", &r->crr));
        if (r->crr > 0.5 && child(&d, "crr", &v))
            return fail(L, &v, "must be at most 0.5 (is %g)", r->crr);
        if (!L->m->nwheels) return fail(L, &d, "rolling resistance needs wheels");
    }
    return BOB_OK;
}

/* The index into q of a coordinate name or a point component "P.x" / "P.y", -1. */
static int q_index(const bob_model *m, const char *s)
{
    int c = bob_model_find_coord(m, s);
    if (c >= 0) return 2 * m->npoints + c;
    const char *dot = strrchr(s, '.');
    if (dot && (strcmp(dot, ".x") == 0 || strcmp(dot, ".y") == 0)) {
        char point[BOB_NAME_MAX];
        snprintf(point, sizeof point, "%.*s", (int)(dot - s), s);
        int p = bob_model_find_point(m, point);
        if (p >= 0) return 2 * p + (dot[1] == 'y');
    }
    return -1;
}

/* initial_velocity: {NAME: rate}, NAME a coordinate (rad/s or m/s) or a point component
 * "P.x" / "P.y" (m/s). */
static bob_status read_initial_velocity(loader *L, const item *sec)
{
    bob_model *m = L->m;
    TRY(check_keys(L, sec, NULL));
    if (!sec->node || !fy_node_is_mapping(sec->node))
        return fail(L, sec, "must be a mapping of coordinates or point components to rates");
    void *iter = NULL;
    const char *name;
    item it;
    while (next_entry(sec, &iter, &name, &it)) {
        int q = q_index(m, name);
        if (q < 0) return fail(L, &it, "unknown coordinate or point component '%s'", name);
        if (m->nvel >= BOB_MAX_INIT_VEL)
            return fail(L, &it, "at most %d initial velocities", BOB_MAX_INIT_VEL);
        const char *unit = q < 2 * m->npoints                                      ? "m/s"
                           : m->coords[q - 2 * m->npoints].kind == BOB_COORD_ANGLE ? "rad/s"
                                                                                   : "m/s";
        double v;
        TRY(read_number(L, &it, ANY, unit, &v));
        m->vel_q[m->nvel] = q;
        m->vel_value[m->nvel] = v;
        set_src(&m->vel_src[m->nvel], &it);
        m->nvel++;
    }
    return BOB_OK;
}

/* reference / reference_rates: {NAME: value} into the benchmark's references. */
static bob_status read_references(loader *L, const item *sec, int rate)
{
    bob_model *m = L->m;
    bob_benchmark *b = &m->benchmark;
    TRY(check_keys(L, sec, NULL));
    if (!sec->node || !fy_node_is_mapping(sec->node))
        return fail(L, sec, "must be a mapping of coordinates or point components to values");
    void *iter = NULL;
    const char *name;
    item it;
    while (next_entry(sec, &iter, &name, &it)) {
        int q = q_index(m, name);
        if (q < 0) return fail(L, &it, "unknown coordinate or point component '%s'", name);
        if (b->nref >= BOB_MAX_REFS)
            return fail(L, &it, "at most %d reference values", BOB_MAX_REFS);
        bob_reference *r = &b->ref[b->nref];
        TRY(read_number(L, &it, LITERAL, "", &r->value));
        r->q = q;
        r->rate = rate;
        set_src(&r->src, &it);
        b->nref++;
    }
    return BOB_OK;
}

/* benchmark: source, reference time, the digits target and the reference values. */
static bob_status read_benchmark(loader *L, const item *it)
{
    static const char *const keys[] = {"source",    "duration",        "dt", "digits",
                                       "reference", "reference_rates", NULL};
    bob_benchmark *b = &L->m->benchmark;
    item v;
    TRY(check_keys(L, it, keys));
    if (child(it, "source", &v)) TRY(read_string(L, &v, b->source, sizeof b->source));
    TRY(read_numbers(L, it,
                     (numspec[]){{"duration", &b->duration, POSITIVE | LITERAL | REQUIRED, "s"},
                                 {"dt", &b->dt, POSITIVE | LITERAL | REQUIRED, "s"},
                                 {"digits", &b->digits, POSITIVE | LITERAL | REQUIRED, ""},
                                 {NULL}}));
    child(it, "duration", &v);
    if (!(b->duration <= BOB_MAX_DURATION))
        return fail(L, &v, "%g s outside (0, %g] s", b->duration, BOB_MAX_DURATION);
    child(it, "dt", &v);
    if (!(b->dt >= BOB_MIN_DT && b->dt <= BOB_MAX_DT))
        return fail(L, &v, "%g s outside [%g, %g] s", b->dt, BOB_MIN_DT, BOB_MAX_DT);
    if (!(b->dt <= b->duration))
        return fail(L, &v, "%g s is longer than the duration (%g s)", b->dt, b->duration);
    if (!(b->duration / b->dt <= (double)BOB_MAX_STEPS))
        return fail(L, &v, "%.3g steps to the reference time (the limit is %ld)",
                    b->duration / b->dt, (long)BOB_MAX_STEPS);
    child(it, "digits", &v);
    if (!(b->digits <= 16)) return fail(L, &v, "%g outside (0, 16]", b->digits);
    TRY(need(L, it, "reference", &v));
    TRY(read_references(L, &v, 0));
    if (b->nref == 0)
        return fail(L, &v,
                    "no reference value (give at least one coordinate or point "
                    "component and its value at the reference time)");
    if (child(it, "reference_rates", &v)) TRY(read_references(L, &v, 1));
    return BOB_OK;
}

/* Coordinate names or point components "P.x" / "P.y": indices into the solver's q. */
static bob_status read_independent(loader *L, const item *seq)
{
    bob_model *m = L->m;
    TRY(need_sequence(L, seq, 1, 4));
    item el;
    void *seq_iter = NULL;
    for (int i = 0; element(seq, &seq_iter, i, &el); i++) {
        const char *s = scalar(el.node);
        if (!s || !s[0])
            return fail(L, &el, "must be a coordinate name or a point component like 'A.x'");
        int q = q_index(m, s);
        if (q < 0) return fail(L, &el, "unknown coordinate or point component '%s'", s);
        for (int j = 0; j < i; j++)
            if (m->indep[j] == q) return fail(L, &el, "'%s' is listed twice", s);
        m->indep[i] = q;
        m->nindep = i + 1;
    }
    return BOB_OK;
}

/* The model-size limits (bob_limits.h), checked on each section before it is read. */
static bob_status check_section_sizes(loader *L, const item *top)
{
    static const struct {
        const char *key;
        int max;
    } limit[] = {{"parameters", BOB_MAX_PARAMS}, {"points", BOB_MAX_POINTS},
                 {"bodies", BOB_MAX_BODIES},     {"coordinates", BOB_MAX_COORDS},
                 {"wheels", BOB_MAX_ELEMENTS},   {"angle_relations", BOB_MAX_ELEMENTS},
                 {"sliders", BOB_MAX_ELEMENTS},  {"springs", BOB_MAX_ELEMENTS},
                 {"torques", BOB_MAX_ELEMENTS}};
    for (size_t k = 0; k < sizeof limit / sizeof limit[0]; k++) {
        item v;
        if (!child(top, limit[k].key, &v) || !v.node) continue;
        int n = fy_node_is_mapping(v.node)    ? fy_node_mapping_item_count(v.node)
                : fy_node_is_sequence(v.node) ? fy_node_sequence_item_count(v.node)
                                              : 0;
        if (n > limit[k].max)
            return fail(L, &v, "model too large: %d entries (the limit is %d)", n, limit[k].max);
    }
    return BOB_OK;
}

/* The first control character of text (a byte below 0x20, or 0x7f; line feeds and tabs
 * allowed when free), or -1. */
static int control_char(const char *text, int free)
{
    for (const unsigned char *p = (const unsigned char *)text; p && *p; p++)
        if ((*p < 0x20 || *p == 0x7f) && !(free && (*p == '\n' || *p == '\t'))) return *p;
    return -1;
}

/* No key and no value holds a control character: names reach terminals, CSV headers and
 * SVG text. Only the free texts (doc, source) may hold line feeds and tabs. */
static bob_status check_text(loader *L, const item *it, int free)
{
    if (!it->node) return BOB_OK;
    if (fy_node_is_scalar(it->node)) {
        int c = control_char(scalar(it->node), free);
        if (c >= 0) return fail(L, it, "holds a control character (byte 0x%02x)", c);
        return BOB_OK;
    }
    if (fy_node_is_sequence(it->node)) {
        void *iter = NULL;
        item el;
        for (int i = 0; element(it, &iter, i, &el); i++)
            TRY(check_text(L, &el, 0));
        return BOB_OK;
    }
    void *iter = NULL;
    const char *key;
    item value;
    while (next_entry(it, &iter, &key, &value)) {
        int c = control_char(key, 0);
        if (c >= 0) {
            item at = *it;
            at.line = value.line;
            return fail(L, &at, "a key holds a control character (byte 0x%02x)", c);
        }
        TRY(check_text(L, &value, key && (!strcmp(key, "doc") || !strcmp(key, "source"))));
    }
    return BOB_OK;
}

static bob_status read_model(loader *L, struct fy_node *root, const bob_load_options *opt)
{
    static const char *const keys[] = {
        "name",    "parameters",      "gravity",    "points",     "bodies",           "coordinates",
        "wheels",  "angle_relations", "driver",     "springs",    "torques",          "chain",
        "shock",   "independent",     "start",      "integrator", "initial_velocity", "benchmark",
        "sliders", "brake",           "resistance", NULL};
    bob_model *m = L->m;
    item top = {.node = root, .line = 1}, v;
    TRY(check_text(L, &top, 0));
    TRY(check_keys(L, &top, keys));
    TRY(check_section_sizes(L, &top));
    if (child(&top, "name", &v)) TRY(read_string(L, &v, m->name, sizeof m->name));

    TRY(read_parameters(L, child(&top, "parameters", &v) ? &v : NULL, opt));
    if (child(&top, "gravity", &v)) TRY(read_gravity(L, &v));
    TRY(need(L, &top, "points", &v));
    TRY(read_points(L, &v));
    TRY(need(L, &top, "bodies", &v));
    TRY(read_bodies(L, &v));
    if (child(&top, "coordinates", &v)) TRY(read_coordinates(L, &v));
    if (child(&top, "wheels", &v)) TRY(read_wheels(L, &v));
    if (child(&top, "sliders", &v)) TRY(read_sliders(L, &v));
    if (child(&top, "angle_relations", &v)) TRY(read_angle_relations(L, &v));
    int hold = opt ? opt->hold_driver : -1;
    int origin = opt ? opt->theta_origin : -1;
    int has_driver = child(&top, "driver", &v);
    if (has_driver) TRY(read_driver(L, &v, hold, origin));
    if (child(&top, "springs", &v)) TRY(read_springs(L, &v));
    if (child(&top, "torques", &v)) TRY(read_torques(L, &v, has_driver ? -1 : origin));
    if (child(&top, "chain", &v)) TRY(read_chain(L, &v));
    if (!has_driver && (hold >= 0 || origin >= 0)) {
        /* a free crank moves the legs and reads its torque's theta_origin: --legs moving
         * and --theta-origin apply to it; fixed legs need a driver to hold */
        int crank_torque = 0;
        for (int k = 0; k < m->ntorques; k++)
            crank_torque |= m->torques[k].coord >= 0;
        if (!crank_torque) {
            bob_error_set(L->err, m, NULL, "%s needs a model with a driver",
                          hold >= 0 ? "--legs" : "--theta-origin");
            return BOB_ERR_INPUT;
        }
        if (hold > 0) {
            bob_error_set(L->err, m, NULL,
                          "--legs fixed needs a model with a driver (this crank is free: its "
                          "legs move)");
            return BOB_ERR_INPUT;
        }
    }
    if (child(&top, "resistance", &v)) TRY(read_resistance(L, &v));
    for (int k = 0; k < m->nlinks; k++)
        if (m->links[k].from_chain && !m->nchains) {
            bob_error_set(L->err, m, &m->links[k].src, "ratio: chain needs a chain section");
            return BOB_ERR_INPUT;
        }
    TRY(apply_gear_angles(L, opt ? opt->gear_angles : -1)); /* once the ratios are known */
    m->shock = m->nsprings > 0 ? 0 : -1;
    if (child(&top, "shock", &v)) TRY(read_ref(L, &v, REF_SPRING, &m->shock));
    if (child(&top, "brake", &v)) TRY(read_ref(L, &v, REF_BODY, &m->brake_body));
    if (child(&top, "independent", &v)) TRY(read_independent(L, &v));
    if (child(&top, "start", &v)) {
        static const char *const starts[] = {"equilibrium", "assembled", NULL};
        int which;
        TRY(read_word(L, &v, starts, &which));
        m->start = 1 + which;
    }
    if (child(&top, "integrator", &v)) {
        static const char *const methods[] = {"auto", "rmatrix", "ali3p", "ali3p4", NULL};
        TRY(read_word(L, &v, methods, &m->integrator));
    }
    if (child(&top, "initial_velocity", &v)) TRY(read_initial_velocity(L, &v));
    if (child(&top, "benchmark", &v)) TRY(read_benchmark(L, &v));
    return bob_model_check(m, L->err);
}

/* ---- the file -------------------------------------------------------------------------- */

static void discard_diag(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag, (void)user, (void)buf, (void)len;
}

/* The first collected parser error as "path:line: syntax error: message". */
static bob_status syntax_error(loader *L, struct fy_diag *diag)
{
    void *iter = NULL;
    struct fy_diag_error *e;
    while ((e = fy_diag_errors_iterate(diag, &iter)))
        if (e->type >= FYET_ERROR) {
            item at = {.line = e->line > 0 ? e->line : 1};
            snprintf(at.field, sizeof at.field, "syntax error");
            return fail(L, &at, "%s", e->msg ? e->msg : "invalid YAML");
        }
    item at = {.line = 1, .field = "syntax error"};
    return fail(L, &at, "not a YAML document (empty file?)");
}

/* Reads the whole file (at most BOB_MAX_FILE_BYTES) into a NUL-terminated buffer. */
static bob_status read_file(loader *L, FILE *fp, char **buf, size_t *len)
{
    *buf = malloc((size_t)BOB_MAX_FILE_BYTES + 2);
    if (!*buf) return out_of_memory(L);
    *len = fread(*buf, 1, (size_t)BOB_MAX_FILE_BYTES + 1, fp);
    (*buf)[*len] = 0;
    item at = {.line = 0, .field = "(file)"};
    if (ferror(fp)) return fail(L, &at, "cannot read: %s", strerror(errno));
    if (*len > (size_t)BOB_MAX_FILE_BYTES)
        return fail(L, &at, "file larger than %ld bytes (the limit on a model file)",
                    (long)BOB_MAX_FILE_BYTES);
    return BOB_OK;
}

/* Length of the valid UTF-8 sequence at p (strict: no overlong forms, no surrogates,
 * nothing above U+10FFFF), 0 when invalid. */
static int utf8_length(const unsigned char *p, const unsigned char *end)
{
    unsigned c = p[0];
    if (c < 0x80) return 1;
    int n = c >= 0xc2 && c <= 0xdf   ? 2
            : c >= 0xe0 && c <= 0xef ? 3
            : c >= 0xf0 && c <= 0xf4 ? 4
                                     : 0;
    if (!n || end - p < n) return 0;
    for (int k = 1; k < n; k++)
        if ((p[k] & 0xc0) != 0x80) return 0;
    if (c == 0xe0 && p[1] < 0xa0) return 0; /* overlong */
    if (c == 0xed && p[1] > 0x9f) return 0; /* surrogate */
    if (c == 0xf0 && p[1] < 0x90) return 0; /* overlong */
    if (c == 0xf4 && p[1] > 0x8f) return 0; /* above U+10FFFF */
    return n;
}

/* The text before libfyaml sees it: valid UTF-8 without NUL bytes, no directives (a line
 * starting with '%': libfyaml 0.7.12 can loop forever scanning a directive, see
 * docs/known-issues.md, and a model file needs none). */
static bob_status screen_text(loader *L, const char *buf, size_t len)
{
    const unsigned char *p = (const unsigned char *)buf, *end = p + len;
    int line = 1;
    item at = {.field = "(file)"};
    if (len >= 3 && p[0] == 0xef && p[1] == 0xbb && p[2] == 0xbf) p += 3; /* a BOM */
    for (int bol = 1; p < end;) {
        at.line = line;
        if (*p == 0) return fail(L, &at, "a NUL byte: not a text file");
        if (bol && *p == '%')
            return fail(L, &at, "YAML directives (%%YAML, %%TAG) are not supported");
        int n = utf8_length(p, end);
        if (!n) return fail(L, &at, "invalid UTF-8 (byte 0x%02x): the file must be UTF-8 text", *p);
        bol = *p == '\n';
        line += bol;
        p += n;
    }
    return BOB_OK;
}

/* An anchor and the number of nodes its value expands to. */
typedef struct anchor_size {
    char name[64];
    double nodes;
} anchor_size;

/* The structure before the document is built, from the parser's events: one document,
 * no tags, a limited nesting depth and node count, and aliases that expand to a limited
 * number of nodes (an alias bomb is refused here, before any expansion). */
static bob_status screen_events(loader *L, const char *buf, size_t len, struct fy_diag *diag,
                                int *aliases)
{
    struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET | FYPCF_ALLOW_DUPLICATE_KEYS, .diag = diag};
    struct fy_parser *fyp = fy_parser_create(&cfg);
    if (!fyp) return out_of_memory(L);
    anchor_size *anchors = calloc(BOB_MAX_ALIASES, sizeof *anchors);
    struct frame {
        double nodes;
        long children;
        int mapping;
        char anchor[64];
    } *stack = calloc(BOB_MAX_YAML_DEPTH + 2, sizeof *stack);
    if (!anchors || !stack || fy_parser_set_string(fyp, buf, len) != 0) {
        free(anchors);
        free(stack);
        fy_parser_destroy(fyp);
        return out_of_memory(L);
    }
    int depth = 0, documents = 0, nanchors = 0, naliases = 0;
    long written = 0;
    bob_status st = BOB_OK;
    struct fy_event *ev;
    while (st == BOB_OK && (ev = fy_parser_parse(fyp))) {
        struct fy_token *tok = fy_event_get_token(ev);
        const struct fy_mark *mark = tok ? fy_token_start_mark(tok) : NULL;
        item at = {.line = mark ? mark->line + 1 : 0};
        struct fy_token *anchor = NULL, *tag = NULL;
        double nodes = -1; /* a finished node's expanded size */
        switch (ev->type) {
        case FYET_DOCUMENT_START:
            if (++documents > 1) {
                snprintf(at.field, sizeof at.field, "(file)");
                st = fail(L, &at, "a second YAML document: a model file holds one document");
            }
            break;
        case FYET_MAPPING_START:
        case FYET_SEQUENCE_START:
            anchor = ev->type == FYET_MAPPING_START ? ev->mapping_start.anchor
                                                    : ev->sequence_start.anchor;
            tag = ev->type == FYET_MAPPING_START ? ev->mapping_start.tag : ev->sequence_start.tag;
            if (++depth > BOB_MAX_YAML_DEPTH) {
                snprintf(at.field, sizeof at.field, "(file)");
                st = fail(L, &at, "nested deeper than %d levels", BOB_MAX_YAML_DEPTH);
                break;
            }
            stack[depth].nodes = 1;
            stack[depth].children = 0;
            stack[depth].mapping = ev->type == FYET_MAPPING_START;
            stack[depth].anchor[0] = 0;
            if (anchor)
                snprintf(stack[depth].anchor, sizeof stack[depth].anchor, "%s",
                         fy_token_get_text0(anchor));
            written++;
            break;
        case FYET_MAPPING_END:
        case FYET_SEQUENCE_END:
            if (depth < 1) break;
            nodes = stack[depth].nodes;
            if (stack[depth].anchor[0] && nanchors < BOB_MAX_ALIASES) {
                snprintf(anchors[nanchors].name, sizeof anchors[nanchors].name, "%s",
                         stack[depth].anchor);
                anchors[nanchors++].nodes = nodes;
            }
            depth--;
            break;
        case FYET_SCALAR:
            tag = ev->scalar.tag;
            nodes = 1;
            written++;
            if (ev->scalar.anchor && nanchors < BOB_MAX_ALIASES) {
                snprintf(anchors[nanchors].name, sizeof anchors[nanchors].name, "%s",
                         fy_token_get_text0(ev->scalar.anchor));
                anchors[nanchors++].nodes = 1;
            }
            break;
        case FYET_ALIAS: {
            snprintf(at.field, sizeof at.field, "(aliases)");
            if (++naliases > BOB_MAX_ALIASES) {
                st = fail(L, &at, "more than %d aliases", BOB_MAX_ALIASES);
                break;
            }
            const char *name = fy_token_get_text0(ev->alias.anchor);
            nodes = 1;
            for (int k = nanchors - 1; k >= 0; k--) /* the latest definition counts */
                if (name && strcmp(anchors[k].name, name) == 0) {
                    nodes = anchors[k].nodes;
                    break;
                }
            break;
        }
        default:
            break;
        }
        if (st == BOB_OK && tag) {
            snprintf(at.field, sizeof at.field, "(tags)");
            st = fail(L, &at, "tags (!...) are not supported ('%s')", fy_token_get_text0(tag));
        }
        if (st == BOB_OK && written > BOB_MAX_YAML_NODES) {
            snprintf(at.field, sizeof at.field, "(file)");
            st = fail(L, &at, "more than %d YAML nodes", BOB_MAX_YAML_NODES);
        }
        if (st == BOB_OK && nodes >= 0 && depth >= 1 && stack[depth].mapping &&
            ++stack[depth].children > 2L * BOB_MAX_MAPPING_KEYS) {
            snprintf(at.field, sizeof at.field, "(file)");
            st = fail(L, &at, "a mapping with more than %d keys", BOB_MAX_MAPPING_KEYS);
        }
        if (st == BOB_OK && nodes >= 0) {
            double *into = depth >= 1 ? &stack[depth].nodes : NULL;
            double total = into ? *into + nodes : nodes;
            if (total > BOB_MAX_EXPANDED_NODES) {
                snprintf(at.field, sizeof at.field, "(aliases)");
                st = fail(L, &at, "aliases expand to more than %d nodes", BOB_MAX_EXPANDED_NODES);
            } else if (into) {
                *into = total;
            }
        }
        fy_parser_event_free(fyp, ev);
    }
    if (st == BOB_OK && (fy_parser_get_stream_error(fyp) || fy_diag_got_error(diag)))
        st = syntax_error(L, diag);
    *aliases = naliases;
    free(anchors);
    free(stack);
    fy_parser_destroy(fyp);
    return st;
}

/* Parses the text into *doc (the caller destroys it), reporting syntax errors and keys
 * given twice, and resolves aliases. buf must outlive the document. */
static bob_status parse(loader *L, const char *buf, size_t len, struct fy_diag *diag,
                        struct fy_document **doc)
{
    TRY(screen_text(L, buf, len));
    int aliases = 0;
    TRY(screen_events(L, buf, len, diag, &aliases));
    struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET | FYPCF_ALLOW_DUPLICATE_KEYS, .diag = diag};
    *doc = fy_document_build_from_string(&cfg, buf, len);
    item root = {.node = *doc ? fy_document_root(*doc) : NULL, .line = 1};
    if (!root.node || fy_diag_got_error(diag)) return syntax_error(L, diag);
    TRY(check_duplicates(L, &root));
    /* resolving compares the keys of each mapping pairwise: only when there are aliases
     * to resolve (mappings are limited to BOB_MAX_MAPPING_KEYS keys by screen_events) */
    if (aliases && (fy_document_resolve(*doc) != 0 || fy_diag_got_error(diag)))
        return syntax_error(L, diag);
    return BOB_OK;
}

static void set_default_name(bob_model *m, const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    const char *ext = strrchr(base, '.');
    int len = ext && ext != base ? (int)(ext - base) : (int)strlen(base);
    snprintf(m->name, sizeof m->name, "%.*s", len, base);
}

bob_status bob_model_load(const char *path, const bob_load_options *opt, bob_model **out,
                          bob_error *err)
{
    if (out) *out = NULL;
    if (!path) return bob_null_arg(err, "bob_model_load", "path");
    if (!out) return bob_null_arg(err, "bob_model_load", "out");
    *out = NULL;
    bob_model *m = bob_model_new();
    if (!m) {
        if (err) snprintf(err->msg, sizeof err->msg, "%s: out of memory", path);
        return BOB_ERR_INTERNAL;
    }
    loader L = {.m = m, .err = err};
    snprintf(m->path, sizeof m->path, "%s", path);
    set_default_name(m, path);

    /* opened without blocking (a FIFO would wait for a writer forever), then refused
     * unless it is a regular file */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat sb;
    if (fd < 0 || fstat(fd, &sb) != 0) {
        bob_error_set(err, m, NULL, "cannot open: %s", strerror(errno));
        if (fd >= 0) close(fd);
        bob_model_free(m);
        return BOB_ERR_INPUT;
    }
    if (!S_ISREG(sb.st_mode)) {
        bob_error_set(err, m, NULL, "not a regular file (%s): a model is read from a file",
                      S_ISDIR(sb.st_mode)    ? "a directory"
                      : S_ISFIFO(sb.st_mode) ? "a FIFO"
                      : S_ISSOCK(sb.st_mode) ? "a socket"
                                             : "a device");
        close(fd);
        bob_model_free(m);
        return BOB_ERR_INPUT;
    }
    FILE *fp = NULL;
    if (fcntl(fd, F_SETFL, 0) != 0 || !(fp = fdopen(fd, "r"))) {
        bob_error_set(err, m, NULL, "cannot open: %s", strerror(errno));
        close(fd);
        bob_model_free(m);
        return BOB_ERR_INPUT;
    }
    /* collect the parser's messages instead of letting it print them */
    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    dcfg.output_fn = discard_diag;
    dcfg.colorize = false;
    struct fy_diag *diag = fy_diag_create(&dcfg);
    if (diag) fy_diag_set_collect_errors(diag, true);
    struct fy_document *doc = NULL;
    char *buf = NULL;
    size_t len = 0;
    bob_status st = diag ? read_file(&L, fp, &buf, &len) : out_of_memory(&L);
    if (st == BOB_OK) st = parse(&L, buf, len, diag, &doc);
    if (st == BOB_OK) st = read_model(&L, fy_document_root(doc), opt);
    if (doc) fy_document_destroy(doc);
    free(buf);
    if (diag) fy_diag_destroy(diag);
    fclose(fp);
    if (st != BOB_OK) {
        bob_model_free(m);
        return st;
    }
    *out = m;
    return BOB_OK;
}
