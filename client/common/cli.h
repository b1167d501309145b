/* client/common/cli.h — the small pieces every command-line tool of mocapd shares: the one-line usage
 * error (exit status 2), topic-safe stream names (the rule mocapd applies), a monotonic clock. */
#ifndef MOCAP_CLIENT_CLI_H
#define MOCAP_CLIENT_CLI_H

#include <signal.h>
#include <stddef.h>

#include "proto/clock.h"
#include "proto/decode.h"

/* Stream names: 1..63 of [A-Za-z0-9_-] (PROTO_STREAM_NAME_MAX bytes incl. NUL). */
#define CLI_STREAM_NAME_MAX PROTO_STREAM_NAME_MAX

/* Print "PROG: <message> (try --help)" on stderr; returns 2, the usage exit status. */
int cli_usage_error(const char *prog, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The default stream name of a file: its base name without the last extension, every
 * character outside [A-Za-z0-9_-] replaced by '_', "s" if nothing is left; out[len]. */
void cli_stream_name(const char *path, char *out, size_t len);

/* 1 when s is a valid stream name (as mocapd accepts it). */
int cli_stream_name_ok(const char *s);

/* Set to 1 by SIGINT/SIGTERM once cli_stop_on_signals() has run. */
extern volatile sig_atomic_t cli_stop;

/* Catch SIGINT and SIGTERM into cli_stop, without SA_RESTART, so blocking sends, sleeps and
 * polls return EINTR and the tool's loop can finish cleanly. */
void cli_stop_on_signals(void);

/* Make directory path and its missing parents (as mkdir -p; mode 0777 less the umask). 0 when
 * it exists as a directory afterwards; else negative errno (-ENOTDIR: it, or a parent, is a
 * file) with the component at fault in bad[badlen]. */
int cli_mkdir_p(const char *path, char *bad, size_t badlen);

/* Monotonic seconds: proto_clock_now (proto/clock.h), the daemon's clock too. */
static inline double cli_now(void)
{
	return proto_clock_now();
}

#endif
