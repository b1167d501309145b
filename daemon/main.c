/* daemon/main.c — mocapd: command line, then the I/O loop of server.c. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "daemon/log.h"
#include "daemon/security.h"
#include "daemon/server.h"
#include "proto/config.h"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: mocapd [--config FILE] [--ingest EP] [--publish EP] [--control EP]\n"
		"              [--workers N] [--check-config] [-v]\n"
		"\n"
		"Clean motion-capture streams live: PULL frames on the ingest endpoint, publish cleaned\n"
		"positions, speed, change of speed and frequency bands on the publish endpoint (XPUB),\n"
		"answer control requests on the control endpoint (REP). See mocapd(8), PROTOCOL.md.\n"
		"\n"
		"  -c, --config FILE   JSON config (default: built-in defaults)\n"
		"  --ingest EP         ingest endpoint (default tcp://127.0.0.1:5570)\n"
		"  --publish EP        publish endpoint (default tcp://127.0.0.1:5571)\n"
		"  --control EP        control endpoint (default tcp://127.0.0.1:5572)\n"
		"  --workers N         engine threads (default: number of CPUs, at most 8)\n"
		"  --check-config      load the config, report problems, exit\n"
		"  -v, --verbose       debug messages (each rejected message)\n"
		"  -h, --help, -V, --version\n"
		"\n"
		"Signals: SIGHUP reloads the config (new streams use it) and the security.clients\n"
		"list (new connections use it; a new server key pair needs a restart); SIGTERM/SIGINT\n"
		"flush every stream and exit. Exit status: 0 ok, 1 runtime error, 2 usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option lo[] = {
		{ "config", required_argument, 0, 'c' },
		{ "ingest", required_argument, 0, 'i' },
		{ "publish", required_argument, 0, 'p' },
		{ "control", required_argument, 0, 'C' },
		{ "workers", required_argument, 0, 'w' },
		{ "check-config", no_argument, 0, 'k' },
		{ "verbose", no_argument, 0, 'v' },
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	server_opts o = { 0 };
	int check = 0, c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:vhV", lo, NULL)) != -1) {
		switch (c) {
		case 'c': o.config_path = optarg; break;
		case 'i': o.ingest = optarg; break;
		case 'p': o.publish = optarg; break;
		case 'C': o.control = optarg; break;
		case 'w': {
			char *end;
			long v = strtol(optarg, &end, 10);
			if (*end || v < 1 || v > 8) {
				fprintf(stderr, "mocapd: --workers: expected 1..8, got '%s'\n", optarg);
				return 2;
			}
			o.workers = (int)v;
			break;
		}
		case 'k': check = 1; break;
		case 'v': o.verbose = 1; break;
		case 'h': usage(stdout); return 0;
		case 'V': printf("mocapd " MOCAPD_VERSION "\n"); return 0;
		case ':': fprintf(stderr, "mocapd: option '%s' needs a value (try --help)\n", argv[optind - 1]); return 2;
		default: fprintf(stderr, "mocapd: unknown option '%s' (try --help)\n", argv[optind - 1]); return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "mocapd: unexpected argument '%s' (try --help)\n", argv[optind]);
		return 2;
	}
	const char *eps[3] = { o.ingest, o.publish, o.control };
	const char *names[3] = { "--ingest", "--publish", "--control" };
	for (int i = 0; i < 3; i++)
		if (eps[i] && proto_config_endpoint_check(eps[i]) < 0) {
			fprintf(stderr, "mocapd: %s: '%s' is not a tcp://, ipc:// or inproc:// endpoint\n",
				names[i], eps[i]);
			return 2;
		}
	daemon_log_init(o.verbose);
	if (check) {
		proto_config cfg;
		proto_config_defaults(&cfg);
		char err[600];
		int r = o.config_path ? proto_config_load_file(&cfg, o.config_path, err, sizeof(err)) : 0;
		if (r == 0 && cfg.engine.method == DSP_METHOD_FFT) {
			snprintf(err, sizeof(err), "%s: " DAEMON_FFT_REFUSED, o.config_path);
			r = -EINVAL;
		}
		if (r < 0) {
			proto_config_free(&cfg);
			fprintf(stderr, "mocapd: %s\n", err);
			return 1;
		}
		/* the endpoint rule (with the command line's endpoints) and the key files too (each
		 * logs its one line) */
		if (o.ingest) {
			cfg.n_ingest = 1;
			snprintf(cfg.ingest[0], PROTO_ENDPOINT_MAX, "%s", o.ingest);
		}
		if (o.publish)
			snprintf(cfg.publish, PROTO_ENDPOINT_MAX, "%s", o.publish);
		if (o.control)
			snprintf(cfg.control, PROTO_ENDPOINT_MAX, "%s", o.control);
		void *ctx = cfg.security ? zmq_ctx_new() : NULL;
		daemon_security *ds = NULL;
		r = daemon_security_check(&cfg) < 0 ||
		    (cfg.security && (!ctx || daemon_security_open(ctx, &cfg, o.config_path, &ds) < 0));
		daemon_security_destroy(&ds);
		if (ctx)
			zmq_ctx_term(ctx);
		proto_config_free(&cfg);
		if (r)
			return 1;
		printf("mocapd: %s: ok\n", o.config_path ? o.config_path : "(defaults)");
		return 0;
	}
	return server_run(&o);
}
