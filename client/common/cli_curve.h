/* client/common/cli_curve.h — CURVE for the tools that talk to mocapd (--server-key FILE,
 * --key FILE; PROTOCOL.md "Security") and the key pair writer behind `mocap-ctl keygen`. The keys
 * are process-wide: a tool notes the two paths while parsing its options, loads them once
 * (cli_curve_load), then applies them to every socket it connects to the daemon.
 */
#ifndef MOCAP_CLIENT_CLI_CURVE_H
#define MOCAP_CLIENT_CLI_CURVE_H

/* The option lines for --help (two lines, each ending in '\n'). */
#define CLI_CURVE_HELP                                                                          \
	"      --server-key FILE  the daemon's public key (a 'public' line; its .pub file): CURVE\n" \
	"      --key FILE         this client's key pair (mode 0600; mocap-ctl keygen writes one)\n"

/* getopt_long option values for the two options (above any short option's character). */
enum { CLI_OPT_SERVER_KEY = 0x1c00, CLI_OPT_KEY };

/* Long option table entries: { "server-key", ... }, { "key", ... }. */
#define CLI_CURVE_OPTIONS                                                                     \
	{ "server-key", required_argument, NULL, CLI_OPT_SERVER_KEY },                       \
	{ "key", required_argument, NULL, CLI_OPT_KEY }

/* Note an option's path (opt: CLI_OPT_SERVER_KEY or CLI_OPT_KEY; the string is borrowed). */
void cli_curve_option(int opt, const char *path);

/* Load the noted key files: 0 (also when neither option was given), 2 after a usage error (only
 * one of the two given), 1 after a runtime error (unreadable or malformed file, a key pair file
 * that group or others may read, no CURVE in libzmq), one line printed as "PROG: ...". */
int cli_curve_load(const char *prog);

/* 1 when keys are loaded (CURVE is on). */
int cli_curve_on(void);

/* Make sock a CURVE client of the daemon when keys are loaded (before zmq_connect). 0, or -1
 * with "PROG: ..." printed. */
int cli_curve_apply(const char *prog, void *sock);

/* Write a new key pair: OUT (public + secret lines, mode 0600) and OUT.pub (the public line, mode
 * 0644); neither may exist. Prints the public key line on stdout. 0 or 1 (message printed). */
int cli_curve_keygen(const char *prog, const char *out);

#endif
