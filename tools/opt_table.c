/* bobsim: the table-driven option parser (opt_table.h). */
#include "opt_table.h"

#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The index of word in choices ("a|b|c"), or -1. */
static int choice_index(const char *choices, const char *word)
{
    size_t len = strlen(word);
    int k = 0;
    for (const char *c = choices; *c; k++) {
        const char *bar = strchr(c, '|');
        size_t n = bar ? (size_t)(bar - c) : strlen(c);
        if (n == len && strncmp(c, word, n) == 0) return k;
        if (!bar) break;
        c = bar + 1;
    }
    return -1;
}

/* The entry's refusal of v: its message with {v} the value, {lo} and {hi} the range (%g). */
static int refuse(const bob_opt *o, const char *v)
{
    char text[1024];
    size_t n = 0;
    for (const char *c = o->bad; *c && n + 1 < sizeof text;) {
        char num[32];
        const char *put = NULL;
        size_t skip = 0;
        if (strncmp(c, "{v}", 3) == 0) {
            put = v, skip = 3;
        } else if (strncmp(c, "{lo}", 4) == 0 || strncmp(c, "{hi}", 4) == 0) {
            snprintf(num, sizeof num, "%g", c[1] == 'l' ? o->lo : o->hi);
            put = num, skip = 4;
        }
        if (put) {
            n += (size_t)snprintf(text + n, sizeof text - n, "%s", put);
            if (n >= sizeof text) n = sizeof text - 1;
            c += skip;
        } else {
            text[n++] = *c++;
        }
    }
    text[n] = 0;
    return bob_cli_fail(2, "%s", text);
}

int bob_opt_parse(const bob_opt *table, int n, int argc, char **argv, int *i, int *status)
{
    const char *a = argv[*i];
    const bob_opt *o = NULL;
    *status = 0;
    for (int k = 0; k < n && !o; k++)
        if (strcmp(a, table[k].name) == 0) o = &table[k];
    if (!o) return 0;
    if (o->given) *o->given = 1;
    if (o->kind == BOB_OPT_FLAG) {
        *(int *)o->to = o->flag;
        return 1;
    }
    if (*i + 1 >= argc) {
        *status = bob_cli_fail(2, "option %s needs a value", a);
        return 1;
    }
    const char *v = argv[++*i];
    double num;
    switch (o->kind) {
    case BOB_OPT_NUMBER:
        if (bob_cli_number(v, o->lo, o->hi, (double *)o->to)) *status = refuse(o, v);
        break;
    case BOB_OPT_WHOLE:
        if (bob_cli_number(v, o->lo, o->hi, &num) || num != floor(num))
            *status = refuse(o, v);
        else
            *(int *)o->to = (int)num;
        break;
    case BOB_OPT_LONG:
        if (bob_cli_number(v, o->lo, o->hi, &num) || num != floor(num))
            *status = refuse(o, v);
        else
            *(long *)o->to = (long)num;
        break;
    case BOB_OPT_CHOICE: {
        int k = choice_index(o->choices, v);
        *(int *)o->to = k > 0 ? k : 0;
        if (k < 0) *status = refuse(o, v);
        break;
    }
    case BOB_OPT_WORD:
        *(const char **)o->to = v;
        if (choice_index(o->choices, v) < 0) *status = refuse(o, v);
        break;
    case BOB_OPT_TEXT:
        *(const char **)o->to = v;
        break;
    case BOB_OPT_CUSTOM:
        *status = o->custom(o->ctx, a, v);
        break;
    case BOB_OPT_FLAG:
        break;
    }
    return 1;
}
