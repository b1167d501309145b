/* client/clean/clean_suggest.h — mocap-clean --suggest-cutoffs: residual-analysis cut-offs per marker
 * and per class for whole recordings (proto/suggest.h), printed as a table (or JSON), and
 * --config-out: the config with those cut-offs written as a file mocap-clean and mocapd load.
 */
#ifndef MOCAP_CLIENT_CLEAN_SUGGEST_H
#define MOCAP_CLIENT_CLEAN_SUGGEST_H

#include <stdbool.h>
#include <stdio.h>

#include "formats/reader.h"
#include "proto/config.h"

typedef struct clean_suggest_opts {
	fmt_format format;        /* FMT_AUTO to detect */
	double rate;              /* > 0 overrides the files' rate */
	bool json;                /* one {"type":"suggest",...} line per input instead of the table */
	const char *config_out;   /* NULL, or the config file to write */
	const char *prog;         /* for messages */
} clean_suggest_opts;

/* Analyse paths[0..n-1] with cfg (borrowed; its spikes stage, if on, runs first), write results to
 * out. Returns the exit status: 0, or 1 after a one-line error on stderr. */
int clean_suggest_main(char *const *paths, int n, const char *const *streams,
		       const clean_suggest_opts *o, const proto_config *cfg, FILE *out);

#endif
