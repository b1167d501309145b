/* daemon/server.h — mocapd's I/O thread: binds the ingest (PULL), publish (XPUB) and control (REP)
 * endpoints, routes ingest messages to engine workers, publishes what they produce, answers
 * control requests, publishes `stats` every second, ends idle streams, reloads its config on
 * SIGHUP and flushes every stream on SIGTERM/SIGINT. Runs on the calling thread.
 */
#ifndef MOCAP_DAEMON_SERVER_H
#define MOCAP_DAEMON_SERVER_H

typedef struct server_opts {
	const char *config_path;      /* NULL: defaults only */
	const char *ingest;           /* overrides (NULL = from config) */
	const char *publish;
	const char *control;
	int workers;                  /* 0 = number of CPUs (at most 8) */
	int verbose;
} server_opts;

/* The one line mocapd gives (after the config file's name) for filter.method "fft", at start,
 * on SIGHUP and with --check: that method needs the whole recording, so it is offline only. */
#define DAEMON_FFT_REFUSED \
	"filter.method \"fft\" is offline only (it needs the whole recording): use mocap-clean " \
	"--method fft, or \"iir\" here"

/* Run until SIGTERM/SIGINT. Returns the process exit status (0 ok, 1 runtime error). */
int server_run(const server_opts *o);

#endif
