/* bobsim: one table-driven parser for the commands' options (tools/opt_table.c).
 *
 * A command declares its options as a table of bob_opt, each with its name, what kind of
 * value it takes, where the value goes and the message that refuses a bad one, and offers
 * each argument to bob_opt_parse. Numbers are parsed strictly (bob_cli_number: all of the
 * text, finite, in range); a bad value is exit status 2 with the entry's message, a
 * missing value "option NAME needs a value". */
#ifndef BOB_OPT_TABLE_H
#define BOB_OPT_TABLE_H

typedef enum bob_opt_kind {
    BOB_OPT_FLAG,   /* no value: *(int *)to = flag */
    BOB_OPT_NUMBER, /* a number in [lo, hi] into *(double *)to */
    BOB_OPT_WHOLE,  /* a whole number in [lo, hi] (written as any number) into *(int *)to */
    BOB_OPT_LONG,   /* the same into *(long *)to (lo, hi within 2^53) */
    BOB_OPT_CHOICE, /* one of the words of choices ("relative|absolute"): its index into
                     *(int *)to (set even when refused) */
    BOB_OPT_WORD,   /* one of the words of choices: the value itself into *(const char **)to
                       (set even when refused) */
    BOB_OPT_TEXT,   /* the value itself into *(const char **)to */
    BOB_OPT_CUSTOM, /* custom(ctx, name, value): 0, or the exit status after printing why */
} bob_opt_kind;

typedef struct bob_opt {
    const char *name; /* "--dt" */
    bob_opt_kind kind;
    void *to;
    double lo, hi;       /* NUMBER, WHOLE, LONG */
    const char *choices; /* CHOICE, WORD */
    /* The refusal of a bad value (NUMBER, WHOLE, LONG, CHOICE, WORD), with {v} standing for the
     * value, {lo} and {hi} for the range (as %g prints them). */
    const char *bad;
    int *given; /* set to 1 when the option is seen (before its value is checked); NULL */
    int flag;   /* FLAG: the value stored */
    int (*custom)(void *ctx, const char *name, const char *value);
    void *ctx;
} bob_opt;

/* Offers argv[*i] (and the value after it) to the n options of table. 0 when it is none
 * of them; 1 when it is one, *i then on its last word and *status 0, or the exit status
 * (2) after printing why the value is refused or missing. */
int bob_opt_parse(const bob_opt *table, int n, int argc, char **argv, int *i, int *status);

#endif
