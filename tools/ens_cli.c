/* bobsim: the ensemble commands' shared command-line pieces (ens_cli.h). */
#include "ens_cli.h"

#include "cli.h"

#include <stdlib.h>
#include <string.h>

const char *bob_ens_cli_checkpoint(const char *csv, char *out, size_t size)
{
    if (!csv) return NULL;
    snprintf(out, size, "%s.part", csv);
    return out;
}

char *bob_ens_cli_signature(const char *command, int argc, char **argv, const char *model)
{
    size_t len = strlen(command) + 2, cap = len + 64;
    for (int i = 0; i < argc; i++)
        cap += strlen(argv[i]) + 1;
    char *text = NULL;
    long size = 0;
    FILE *f = model ? fopen(model, "rb") : NULL;
    if (f && fseek(f, 0, SEEK_END) == 0 && (size = ftell(f)) > 0 && size < (1L << 26) &&
        fseek(f, 0, SEEK_SET) == 0) {
        text = malloc((size_t)size + 1);
        if (text && fread(text, 1, (size_t)size, f) != (size_t)size) size = 0;
        if (text) text[size] = 0;
    }
    if (f) fclose(f);
    cap += text ? (size_t)size + 1 : 0;
    char *s = malloc(cap);
    if (!s) {
        free(text);
        return NULL;
    }
    snprintf(s, cap, "%s", command);
    static const char *const outputs[] = {"--csv",    "--plot",        "--feasible",
                                          "--pareto", "--pareto-plot", "--set", NULL};
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--resume") || !strcmp(argv[i], "--quiet")) continue;
        int output = 0;
        for (int k = 0; outputs[k]; k++)
            output |= strcmp(argv[i], outputs[k]) == 0;
        if (output) { /* where the results go is not what they are */
            i++;
            continue;
        }
        strcat(s, "\x1f");
        strcat(s, argv[i]);
    }
    if (text) {
        strcat(s, "\x1e");
        strcat(s, text);
    }
    free(text);
    return s;
}

void bob_ens_cli_quoted(FILE *f, const char *text)
{
    fputc('"', f);
    for (const char *c = text; *c; c++) {
        if (*c == '"') fputc('"', f);
        fputc(*c == '\n' || *c == '\r' ? ' ' : *c, f);
    }
    fputc('"', f);
}

void bob_ens_cli_report(const char *command, const bob_ens_result *r, int quiet)
{
    if (quiet || bob_ens_rank() != 0) return;
    long ran = r->done - r->resumed;
    double eff = r->wall_seconds > 0 ? r->busy_seconds / (r->ranks * r->wall_seconds) : 0;
    fprintf(stderr,
            "bobsim %s: %ld of %ld tasks done (%ld failed%s), %ld run here on %d rank%s in "
            "%.2f s: %.2f ms a task (%.2f ms CPU), time in tasks %.1f %% (gather %.3f s)\n",
            command, r->done, r->ntasks, r->failed, r->resumed ? ", some resumed" : "", ran,
            r->ranks, r->ranks == 1 ? "" : "s", r->wall_seconds,
            ran > 0 ? 1e3 * r->busy_seconds / ran : 0.0,
            ran > 0 ? 1e3 * r->cpu_seconds / ran : 0.0, 100 * eff, r->gather_seconds);
    if (r->resumed)
        fprintf(stderr, "bobsim %s: %ld tasks read from the checkpoint\n", command, r->resumed);
}

void bob_ens_cli_finish_checkpoint(const char *command, const bob_ens_result *r,
                                   const char *checkpoint)
{
    if (!checkpoint) return;
    if (r->stopped || r->done < r->ntasks)
        fprintf(stderr,
                "bobsim %s: the tasks done are in %s; the same command with --resume "
                "goes on from there\n",
                command, checkpoint);
    else
        bob_ens_checkpoint_remove(checkpoint);
}

static int design_value(void *ctx, const char *name, const char *value)
{
    (void)name;
    if (bob_ens_design_parse(value, ctx))
        return bob_cli_fail(2, "--design must be sobol, halton or lhs (is '%s')", value);
    return 0;
}

bob_opt bob_ens_cli_samples_opt(long *samples, double lo)
{
    return (bob_opt){.name = "--samples",
                     .kind = BOB_OPT_LONG,
                     .to = samples,
                     .lo = lo,
                     .hi = 1e7,
                     .bad = "--samples must be a whole number from {lo} to 10000000 (is '{v}')"};
}

bob_opt bob_ens_cli_design_opt(bob_ens_design *design)
{
    return (bob_opt){
        .name = "--design", .kind = BOB_OPT_CUSTOM, .custom = design_value, .ctx = design};
}

bob_opt bob_ens_cli_seed_opt(long *seed)
{
    return (bob_opt){.name = "--seed",
                     .kind = BOB_OPT_LONG,
                     .to = seed,
                     .lo = 0,
                     .hi = 4294967295.0,
                     .bad = "--seed must be a whole number from 0 to 4294967295 (is '{v}')"};
}
