/* client/clean/clean_corpus.h — mocap-clean over a corpus: the files of clean_walk cleaned N at a
 * time, each in a forked child process that does exactly what `mocap-clean INPUT -o OUTPUT`
 * does (so the outputs are byte-identical), resumable (an output newer than its input and the
 * config is skipped), one progress bar, a summary CSV in OUTDIR (clean_summary.h).
 *
 * Why processes and not threads: the one-file path is not thread-safe — FFTW's planner (used
 * by the engine's SDFT and the fft settled tier) must not run on two threads at once, and
 * mocap-clean keeps its 1 MiB output buffer in a static; a child per file also confines a
 * crash or a leak to that file, and its temporary output can be removed by the parent, which
 * knows its name, however the child ended.
 */
#ifndef MOCAP_CLIENT_CLEAN_CORPUS_H
#define MOCAP_CLIENT_CLEAN_CORPUS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* What the one-file cleaner reports back. tick, when set, is called now and then during the
 * file with the frames read so far. */
typedef struct clean_file_stats {
	uint64_t frames;        /* frames read */
	size_t markers;
	uint64_t gaps_filled;   /* short gaps interpolated (the engine's "filled" events) */
	void (*tick)(void *ud, uint64_t frames);
	void *tick_ud;
} clean_file_stats;

/* Clean input into output as `mocap-clean INPUT -o OUTPUT` with the run's options: the output
 * through OUTPUT.tmp.PID, renamed when complete. Messages go to stderr. Returns 0 or 1. */
typedef int (*clean_file_fn)(void *ud, const char *input, const char *output,
			     clean_file_stats *st);

typedef struct clean_corpus_opts {
	const char *prog;
	const char *const *args;   /* files and directories from the command line */
	size_t n_args;
	const char *manifest;      /* --manifest FILE, or NULL */
	const char *outdir;        /* -o OUTDIR (made if missing) */
	const char *ext;           /* output extension with its dot: ".ndjson", ".csv", ".c3d", ".trc" */
	const char *config;        /* --config FILE (its time counts for skipping), or NULL */
	int jobs;                  /* parallel files, >= 1 */
	int shard_k, shard_n;      /* --shard K/N; shard_n 0 = all files */
	bool force;                /* redo outputs that are up to date */
	bool quiet;                /* no progress bar */
	clean_file_fn clean;
	void *clean_ud;
} clean_corpus_opts;

/* Run it. Returns the exit status: 0, 1 when a file failed (listed on stderr), the run was
 * interrupted (SIGINT/SIGTERM: running children stopped, their temporaries removed, the summary
 * written for the files that finished) or the list could not be made. */
int clean_corpus_run(const clean_corpus_opts *o);

/* The number of CPUs this process may run on (its affinity mask, as nproc counts), >= 1. */
int clean_corpus_cpus(void);

#endif
