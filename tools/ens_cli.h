/* bobsim: what the ensemble commands (sweep, explore, uq, optimize --multistart) share on
 * the command line (tools/ens_cli.c): the checkpoint next to the CSV, the run's signature,
 * CSV fields, the summary line of the distribution. */
#ifndef BOB_ENS_CLI_H
#define BOB_ENS_CLI_H

#include "ensemble.h"
#include "opt_table.h"

#include <stddef.h>
#include <stdio.h>

/* The checkpoint of a run whose CSV is csv: "CSV.part" (out gets it; NULL csv: none). */
const char *bob_ens_cli_checkpoint(const char *csv, char *out, size_t size);

/* The run's signature: the command, its arguments but --resume, --quiet and the outputs
 * (--csv, --plot, ... and their values), and the text of the model file (a changed file
 * is another run). malloc'ed; NULL when out of memory. */
char *bob_ens_cli_signature(const char *command, int argc, char **argv, const char *model);

/* Writes text as one CSV field: quoted, quotes doubled, line breaks as spaces. */
void bob_ens_cli_quoted(FILE *f, const char *text);

/* The distribution's summary on stderr (unless quiet): tasks, failed, ranks, wall time,
 * mean task time, efficiency, resumed tasks. */
void bob_ens_cli_report(const char *command, const bob_ens_result *r, int quiet);

/* After the outputs are written: removes the checkpoint of a finished run, or says how to
 * resume a stopped one. */
void bob_ens_cli_finish_checkpoint(const char *command, const bob_ens_result *r,
                                   const char *checkpoint);

/* The ensembles' sampling options as entries of an option table (opt_table.h): --samples N
 * (a whole number from lo to 10^7), --design sobol|halton|lhs, --seed S (0 to 2^32 - 1). */
bob_opt bob_ens_cli_samples_opt(long *samples, double lo);
bob_opt bob_ens_cli_design_opt(bob_ens_design *design);
bob_opt bob_ens_cli_seed_opt(long *seed);

#endif
