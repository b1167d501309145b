/* client/clean/clean_summary.h — the per-file summary CSV of a corpus run of mocap-clean, and
 * the merge of several (the shards of a Slurm job array) into one.
 *
 * Columns: input,output,frames,markers,gaps_filled,seconds,status,error. status is ok, skipped
 * (the output was newer than the input and the config) or failed (error says why); the numbers
 * of a skipped file are the previous summary's, empty when there was none. Fields holding a
 * comma, a quote or a line break are quoted as RFC 4180 says.
 */
#ifndef MOCAP_CLIENT_CLEAN_SUMMARY_H
#define MOCAP_CLIENT_CLEAN_SUMMARY_H

#include <stddef.h>
#include <stdio.h>

enum { CLEAN_SUMMARY_INPUT, CLEAN_SUMMARY_OUTPUT, CLEAN_SUMMARY_FRAMES, CLEAN_SUMMARY_MARKERS,
       CLEAN_SUMMARY_GAPS, CLEAN_SUMMARY_SECONDS, CLEAN_SUMMARY_STATUS, CLEAN_SUMMARY_ERROR,
       CLEAN_SUMMARY_NCOL };

/* The summary file's name in OUTDIR: "mocap-clean-summary.csv", or for shard k of n
 * "mocap-clean-summary.shard-K-of-N.csv". */
#define CLEAN_SUMMARY_NAME "mocap-clean-summary.csv"
#define CLEAN_SUMMARY_SHARD_FMT "mocap-clean-summary.shard-%d-of-%d.csv"

typedef struct clean_summary_row {
	char *f[CLEAN_SUMMARY_NCOL];   /* owned strings, never NULL once filled */
} clean_summary_row;

typedef struct clean_summary {
	clean_summary_row *rows;
	size_t n, cap;
} clean_summary;

/* Append one row (the fields are copied; NULL counts as ""). 0 or -ENOMEM. */
int clean_summary_add(clean_summary *s, const char *const f[CLEAN_SUMMARY_NCOL]);

/* Sort the rows by output (then input), as a corpus run lists its files. */
void clean_summary_sort(clean_summary *s);

/* The row whose output is output, or NULL (s sorted by clean_summary_sort). */
const clean_summary_row *clean_summary_find(const clean_summary *s, const char *output);

/* Write s to path through path.tmp.PID, renamed at the end. 0, or -errno with a reason in err. */
int clean_summary_write(const clean_summary *s, const char *path, char *err, size_t errlen);

/* Append the rows of the summary file path (its header checked). 0, or negative errno with
 * "path:line: what" in err. */
int clean_summary_read(clean_summary *s, const char *path, char *err, size_t errlen);

void clean_summary_free(clean_summary *s);

/* One line "  ERROR" for a failed row ("  INPUT: ERROR" when the error does not name it). */
void clean_summary_print_failure(FILE *f, const clean_summary_row *r);

/* mocap-clean --merge-summaries ARG... [-o OUT]: each ARG a summary file, or a directory whose
 * shard summaries (mocap-clean-summary.shard-*-of-N.csv; else its mocap-clean-summary.csv) are
 * read. The rows, sorted by output, go to out (NULL = stdout). A shard of some N that is missing
 * is named on stderr. Returns the exit status: 0, or 1 when a shard is missing, a file cannot
 * be read, or a row's status is failed (those inputs listed on stderr). */
int clean_summary_merge_main(const char *const *args, size_t n, const char *out, const char *prog);

#endif
