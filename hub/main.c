/* hub/main.c — mocap-hub: command line and config, then the loop of hub/hub.c. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "hub/hub.h"
#include "hub/hub_conf.h"
#include "hub/hub_log.h"
#include "hub/hub_sec.h"

#define PROG "mocap-hub"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " [--config FILE] [--daemon [NAME=]PUBLISH,CONTROL]... [--publish EP]\n"
		"                 [--control EP] [--check-config] [-v]\n"
		"\n"
		"One publish and one control endpoint in front of several mocapd: subscribers and\n"
		"dashboards connect to the hub as to one daemon. Data goes through libzmq's proxy\n"
		"(subscriptions flow up to every daemon); status and streams are merged, per-stream\n"
		"control requests go to the daemon running the stream; a daemon that dies shows as its\n"
		"streams ending and rejoins by itself. See mocap-hub(8), PROTOCOL.md.\n"
		"\n"
		"  -c, --config FILE   JSON config: publish, control, daemons, poll_ms, timeout_ms,\n"
		"                      security, insecure (CURVE: below)\n"
		"  -d, --daemon SPEC   a daemon to front, [NAME=]PUBLISH,CONTROL (after the config's)\n"
		"  --publish EP        the hub's publish endpoint (default " HUB_DEFAULT_PUBLISH ")\n"
		"  --control EP        the hub's control endpoint (default " HUB_DEFAULT_CONTROL ")\n"
		"  --check-config      load the config, report problems, exit\n"
		"  -v, --verbose       debug messages\n"
		"  -h, --help, -V, --version\n"
		"\n"
		"CURVE (config only, as mocapd's; keys from mocap-ctl keygen):\n"
		"  \"security\": {\"server_key\": PAIR, \"clients\": FILE|DIR, \"upstream_key\": PUB}\n"
		"                      the hub's key pair; its clients, lines \"ROLE KEY [comment]\",\n"
		"                      ROLE feed|read|admin; the daemons' public key (or per daemon:\n"
		"                      daemons[].server_key). The hub is their CURVE client with its\n"
		"                      pair: list its public key as admin in each daemon's clients.\n"
		"  \"insecure\": true    allow non-local endpoints without security (plaintext);\n"
		"                      else a non-local endpoint without security is refused at start\n"
		"\n"
		"SIGTERM/SIGINT stop it; SIGHUP reloads nothing (restart to change daemons or keys).\n"
		"Exit status: 0 ok, 1 runtime or config error, 2 usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option lo[] = {
		{ "config", required_argument, 0, 'c' },
		{ "daemon", required_argument, 0, 'd' },
		{ "publish", required_argument, 0, 'p' },
		{ "control", required_argument, 0, 'C' },
		{ "check-config", no_argument, 0, 'k' },
		{ "verbose", no_argument, 0, 'v' },
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	static hub_conf conf;
	hub_conf_defaults(&conf);
	const char *path = NULL, *publish = NULL, *control = NULL;
	const char *daemons[HUB_DAEMONS_MAX];
	size_t n_daemons = 0;
	int check = 0, verbose = 0, c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:d:vhV", lo, NULL)) != -1) {
		switch (c) {
		case 'c': path = optarg; break;
		case 'd':
			if (n_daemons == HUB_DAEMONS_MAX) {
				fprintf(stderr, PROG ": --daemon: at most %d\n", HUB_DAEMONS_MAX);
				return 2;
			}
			daemons[n_daemons++] = optarg;
			break;
		case 'p': publish = optarg; break;
		case 'C': control = optarg; break;
		case 'k': check = 1; break;
		case 'v': verbose = 1; break;
		case 'h': usage(stdout); return 0;
		case 'V': printf(PROG " " MOCAPD_VERSION "\n"); return 0;
		case ':': fprintf(stderr, PROG ": option '%s' needs a value (try --help)\n", argv[optind - 1]); return 2;
		default: fprintf(stderr, PROG ": unknown option '%s' (try --help)\n", argv[optind - 1]); return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, PROG ": unexpected argument '%s' (try --help)\n", argv[optind]);
		return 2;
	}
	const char *eps[2] = { publish, control };
	const char *names[2] = { "--publish", "--control" };
	for (int i = 0; i < 2; i++)
		if (eps[i] && proto_config_endpoint_check(eps[i]) < 0) {
			fprintf(stderr, PROG ": %s: '%s' is not a tcp://, ipc:// or inproc:// endpoint\n",
				names[i], eps[i]);
			return 2;
		}
	char err[700];
	if (path && hub_conf_load_file(&conf, path, err, sizeof(err)) < 0) {
		fprintf(stderr, PROG ": %s\n", err);
		return 1;
	}
	for (size_t i = 0; i < n_daemons; i++)
		if (hub_conf_add_daemon(&conf, daemons[i], err, sizeof(err)) < 0) {
			fprintf(stderr, PROG ": %s (try --help)\n", err);
			return 2;
		}
	if (publish)
		snprintf(conf.publish, sizeof(conf.publish), "%s", publish);
	if (control)
		snprintf(conf.control, sizeof(conf.control), "%s", control);
	if (hub_conf_check(&conf, err, sizeof(err)) < 0) {
		fprintf(stderr, PROG ": %s%s%s\n", path ? path : "", path ? ": " : "", err);
		return 1;
	}
	if (check) {
		if (hub_sec_check(&conf) < 0)
			return 1;
		printf(PROG ": %s: ok, %zu daemon(s)\n", path ? path : "(command line)", conf.n_daemons);
		return 0;
	}
	hub_log_init(verbose);
	return hub_run(&conf, path);
}
