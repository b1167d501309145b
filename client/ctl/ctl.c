/* client/ctl/ctl.c — mocap-ctl: mocapd's control calls from the command line.
 * One REQ request per run ({"cmd":...}, see proto/PROTOCOL.md "Control requests"), one reply
 * awaited with zmq_poll up to --timeout ms (the REQ socket is closed with ZMQ_LINGER 0 either
 * way, so an absent daemon never keeps us waiting). Replies print as tables, or verbatim (--json).
 */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#include "client/common/cli.h"
#include "client/common/cli_curve.h"
#include "config.h"

#define PROG "mocap-ctl"

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " [--endpoint EP] [--timeout MS] [--json] COMMAND\n"
		"\n"
		"Operate a running mocapd through its control endpoint.\n"
		"\n"
		"Commands:\n"
		"  status                            version, uptime, streams, endpoints, counters\n"
		"  streams                           the open streams and their counters\n"
		"  config                            the daemon's effective config (JSON, loads back)\n"
		"  config get STREAM MARKER          class, cut-off and group delay of one marker\n"
		"  config set STREAM MARKER KEY VALUE [KEY VALUE]\n"
		"                                    change a marker at run time; KEY is cutoff_hz (Hz)\n"
		"                                    or class (a class name)\n"
		"  reset STREAM                      restart every marker of STREAM from steady state\n"
		"  profile STREAM                    the region-2 profile (input of mocap-enliven)\n"
		"  suggest STREAM                    residual-analysis cut-offs per marker and class over\n"
		"                                    the stream's last 10 s of raw input\n"
		"  keygen OUT                        write a new CURVE key pair to OUT (mode 0600) and its\n"
		"                                    public part to OUT.pub; print the public key (no daemon)\n"
		"\n"
		"  -e, --endpoint EP   control endpoint (default tcp://127.0.0.1:5572)\n"
		"  -t, --timeout MS    wait this long for the reply (default 3000)\n"
		"  -j, --json          print the daemon's JSON reply as is\n"
		CLI_CURVE_HELP
		"  -h, --help          this help;  -V, --version  the version\n"
		"\n"
		"Exit status: 0 ok, 1 the daemon refused (ok:false) or did not answer in time,\n"
		"2 usage error.\n");
}

#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

/* Build the request from the command words. Returns it (caller owns) or NULL after a usage error
 * was printed. */
static json_t *build_request(int n, char **w)
{
	const char *cmd = w[0];
	if (strcmp(cmd, "status") == 0 || strcmp(cmd, "streams") == 0) {
		if (n != 1) {
			usage_error("%s: unexpected argument '%s'", cmd, w[1]);
			return NULL;
		}
		return json_pack("{s:s}", "cmd", cmd);
	}
	if (strcmp(cmd, "reset") == 0 || strcmp(cmd, "profile") == 0 || strcmp(cmd, "suggest") == 0) {
		if (n != 2) {
			usage_error(n < 2 ? "%s: needs STREAM" : "%s: takes only STREAM", cmd);
			return NULL;
		}
		return json_pack("{s:s,s:s}", "cmd", cmd, "stream", w[1]);
	}
	if (strcmp(cmd, "config") == 0) {
		if (n == 1 || (n == 2 && strcmp(w[1], "get") == 0))
			return json_pack("{s:s}", "cmd", "config");
		if (strcmp(w[1], "get") == 0) {
			if (n != 4) {
				usage_error("%s", "config get: expected STREAM MARKER");
				return NULL;
			}
			return json_pack("{s:s,s:s,s:s}", "cmd", "config", "stream", w[2], "marker", w[3]);
		}
		if (strcmp(w[1], "set") == 0) {
			if (n < 6 || (n - 4) % 2 != 0) {
				usage_error("%s", "config set: expected STREAM MARKER cutoff_hz VALUE | class NAME");
				return NULL;
			}
			json_t *req = json_pack("{s:s,s:s,s:s}", "cmd", "config", "stream", w[2], "marker", w[3]);
			for (int i = 4; req && i + 1 < n; i += 2) {
				if (strcmp(w[i], "cutoff_hz") == 0) {
					char *end;
					errno = 0;
					double v = strtod(w[i + 1], &end);
					if (errno || end == w[i + 1] || *end || !isfinite(v)) {
						usage_error("config set: cutoff_hz: expected a number, got '%s'", w[i + 1]);
						json_decref(req);
						return NULL;
					}
					json_object_set_new(req, "cutoff_hz", json_real(v));
				} else if (strcmp(w[i], "class") == 0) {
					json_object_set_new(req, "class", json_string(w[i + 1]));
				} else {
					usage_error("config set: unknown key '%s' (cutoff_hz, class)", w[i]);
					json_decref(req);
					return NULL;
				}
			}
			return req;
		}
		usage_error("config: unknown subcommand '%s' (get, set)", w[1]);
		return NULL;
	}
	usage_error("unknown command '%s' (status, streams, config, reset, profile, suggest, keygen)", cmd);
	return NULL;
}

/* Send req, wait timeout_ms for the reply. Returns the reply text (caller frees) or NULL with a
 * message printed. */
static char *call(const char *endpoint, const char *req, int timeout_ms, size_t *len)
{
	char *out = NULL;
	void *ctx = zmq_ctx_new();
	void *s = ctx ? zmq_socket(ctx, ZMQ_REQ) : NULL;
	if (!s) {
		fprintf(stderr, PROG ": cannot create a ZeroMQ socket: %s\n", zmq_strerror(zmq_errno()));
		goto done;
	}
	int zero = 0;
	zmq_setsockopt(s, ZMQ_LINGER, &zero, sizeof(zero));
	if (cli_curve_apply(PROG, s) < 0)
		goto done;
	if (zmq_connect(s, endpoint) < 0) {
		fprintf(stderr, PROG ": --endpoint: cannot connect to '%s': %s\n", endpoint,
			zmq_strerror(zmq_errno()));
		goto done;
	}
	/* REQ with no connection yet queues the request; the poll below bounds the wait. */
	int snd = timeout_ms;
	zmq_setsockopt(s, ZMQ_SNDTIMEO, &snd, sizeof(snd));
	if (zmq_send(s, req, strlen(req), 0) < 0) {
		fprintf(stderr, PROG ": no reply within %d ms from %s (could not send: %s)\n", timeout_ms,
			endpoint, zmq_strerror(zmq_errno()));
		goto done;
	}
	zmq_pollitem_t it = { s, 0, ZMQ_POLLIN, 0 };
	int r;
	while ((r = zmq_poll(&it, 1, timeout_ms)) < 0 && zmq_errno() == EINTR)
		;
	if (r <= 0) {
		fprintf(stderr, PROG ": no reply within %d ms from %s\n", timeout_ms, endpoint);
		goto done;
	}
	zmq_msg_t m;
	zmq_msg_init(&m);
	if (zmq_msg_recv(&m, s, 0) < 0) {
		fprintf(stderr, PROG ": receiving from %s: %s\n", endpoint, zmq_strerror(zmq_errno()));
		zmq_msg_close(&m);
		goto done;
	}
	*len = zmq_msg_size(&m);
	out = malloc(*len + 1);
	if (out) {
		memcpy(out, zmq_msg_data(&m), *len);
		out[*len] = 0;
	} else {
		fprintf(stderr, PROG ": out of memory\n");
	}
	zmq_msg_close(&m);
done:
	if (s)
		zmq_close(s);
	if (ctx)
		zmq_ctx_term(ctx);
	return out;
}

static double num(json_t *v)
{
	return json_is_number(v) ? json_number_value(v) : NAN;
}

static long long integer(json_t *v)
{
	return json_is_integer(v) ? (long long)json_integer_value(v) : (long long)num(v);
}

static const char *str(json_t *v)
{
	return json_is_string(v) ? json_string_value(v) : "-";
}

/* Any scalar as text (arrays joined by ", "). */
static void print_value(json_t *v)
{
	if (json_is_string(v)) {
		fputs(json_string_value(v), stdout);
	} else if (json_is_array(v)) {
		for (size_t i = 0; i < json_array_size(v); i++) {
			if (i)
				fputs(", ", stdout);
			print_value(json_array_get(v, i));
		}
	} else if (json_is_null(v)) {
		fputs("-", stdout);
	} else {
		char *t = json_dumps(v, JSON_ENCODE_ANY | JSON_COMPACT | JSON_REAL_PRECISION(12));
		fputs(t ? t : "?", stdout);
		free(t);
	}
}

static void print_status(json_t *r)
{
	static const char *const keys[] = { "version", "uptime_s", "streams", "workers", "ingest",
					    "publish", "control", "published", "rejected_unrouted",
					    "config", "daemons_up", "daemons_total", "conflicts" /* mocap-hub */ };
	for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); i++) {
		json_t *v = json_object_get(r, keys[i]);
		if (!v)
			continue;
		printf("%-18s ", keys[i]);
		if (strcmp(keys[i], "uptime_s") == 0)
			printf("%.1f", num(v));
		else
			print_value(v);
		putchar('\n');
	}
}

static void print_streams(json_t *r)
{
	json_t *arr = json_object_get(r, "streams");
	if (json_array_size(arr) == 0) {
		printf("no streams\n");
		return;
	}
	printf("%-20s %8s %7s %10s %10s %8s %8s %8s %6s\n", "stream", "rate", "markers", "frames_in",
	       "frames_out", "rejected", "filled", "miss_seq", "worker");
	for (size_t i = 0; i < json_array_size(arr); i++) {
		json_t *s = json_array_get(arr, i);
		printf("%-20s %8g %7lld %10lld %10lld %8lld %8lld %8lld %6lld\n",
		       str(json_object_get(s, "stream")), num(json_object_get(s, "rate")),
		       integer(json_object_get(s, "n_markers")), integer(json_object_get(s, "frames_in")),
		       integer(json_object_get(s, "frames_out")), integer(json_object_get(s, "rejected")),
		       integer(json_object_get(s, "filled")), integer(json_object_get(s, "missing_seq")),
		       integer(json_object_get(s, "worker")));
	}
}

static void print_marker(json_t *r)
{
	printf("stream %s  marker %s  class %s  cutoff_hz %.6g  delay_s %.6g\n",
	       str(json_object_get(r, "stream")), str(json_object_get(r, "marker")),
	       str(json_object_get(r, "class")), num(json_object_get(r, "cutoff_hz")),
	       num(json_object_get(r, "delay_s")));
}

static void print_profile(json_t *r)
{
	json_t *band = json_object_get(r, "band_hz");
	printf("stream %s  region 2 profile", str(json_object_get(r, "stream")));
	if (json_array_size(band) == 2)
		printf(" (band up to %g Hz)", num(json_array_get(band, 1)));
	printf("\n%-24s %-12s %9s %14s\n", "marker", "class", "cutoff_hz", "region2_rms_mm");
	json_t *mk = json_object_get(r, "markers");
	for (size_t i = 0; i < json_array_size(mk); i++) {
		json_t *m = json_array_get(mk, i);
		json_t *rms = json_object_get(m, "region2_rms_mm");
		printf("%-24s %-12s %9g ", str(json_object_get(m, "marker")), str(json_object_get(m, "class")),
		       num(json_object_get(m, "cutoff_hz")));
		if (json_is_number(rms))
			printf("%14.6g\n", num(rms));
		else
			printf("%14s\n", "-");
	}
}

/* One row per marker and per class; "short" / "noise" where the analysis gives no number. */
static void print_hz(json_t *v, const char *why)
{
	if (json_is_number(v))
		printf(" %12.2f", num(v));
	else
		printf(" %12s", why);
}

static void print_suggest(json_t *r)
{
	json_t *fit = json_object_get(r, "fit_hz");
	printf("stream %s  residual analysis over the last %lld frames at %g Hz (order %lld, line fit %g..%g Hz)\n",
	       str(json_object_get(r, "stream")), (long long)integer(json_object_get(r, "frames")),
	       num(json_object_get(r, "rate")), (long long)integer(json_object_get(r, "order")),
	       num(json_array_get(fit, 0)), num(json_array_get(fit, 1)));
	printf("%-24s %-12s %12s %12s %10s %11s\n", "marker", "class", "current_hz", "suggested_hz",
	       "noise_mm", "power_below");
	json_t *mk = json_object_get(r, "markers");
	for (size_t i = 0; i < json_array_size(mk); i++) {
		json_t *m = json_array_get(mk, i);
		printf("%-24s %-12s %12.2f", str(json_object_get(m, "name")), str(json_object_get(m, "class")),
		       num(json_object_get(m, "cutoff_hz")));
		print_hz(json_object_get(m, "suggested_hz"), str(json_object_get(m, "status")));
		printf(" %10.4f %11.5f\n", num(json_object_get(m, "noise_mm")),
		       num(json_object_get(m, "power_below")));
	}
	printf("%-24s %12s %12s %10s\n", "class", "current_hz", "suggested_hz", "markers");
	json_t *cl = json_object_get(r, "classes");
	for (size_t i = 0; i < json_array_size(cl); i++) {
		json_t *c = json_array_get(cl, i);
		printf("%-24s %12.2f", str(json_object_get(c, "class")), num(json_object_get(c, "cutoff_hz")));
		print_hz(json_object_get(c, "suggested_hz"), "none");
		printf(" %10lld\n", (long long)integer(json_object_get(c, "markers")));
	}
}

int main(int argc, char **argv)
{
	const char *endpoint = "tcp://127.0.0.1:5572";
	int timeout = 3000, json_out = 0, c;
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' },
		{ "timeout", required_argument, 0, 't' },
		{ "json", no_argument, 0, 'j' },
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		CLI_CURVE_OPTIONS,
		{ 0, 0, 0, 0 },
	};
	opterr = 0;
	/* '+': stop at the command word, so its arguments are never taken for options. */
	while ((c = getopt_long(argc, argv, "+:e:t:jhV", lo, NULL)) != -1) {
		switch (c) {
		case 'e': endpoint = optarg; break;
		case 't': {
			char *end;
			errno = 0;
			long v = strtol(optarg, &end, 10);
			if (errno || end == optarg || *end || v < 1 || v > 3600000)
				return usage_error("--timeout: expected milliseconds 1..3600000, got '%s'", optarg);
			timeout = (int)v;
			break;
		}
		case 'j': json_out = 1; break;
		case CLI_OPT_SERVER_KEY:
		case CLI_OPT_KEY: cli_curve_option(c, optarg); break;
		case 'h': usage(stdout); return 0;
		case 'V': printf(PROG " " MOCAPD_VERSION "\n"); return 0;
		case ':': return usage_error("option '%s' needs a value", argv[optind - 1]);
		default: return usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	if (optind >= argc)
		return usage_error("%s", "no command (status, streams, config, reset, profile, suggest, keygen)");
	if (strcmp(argv[optind], "keygen") == 0) {
		if (argc - optind != 2)
			return usage_error("%s", "keygen: expected OUT (the key pair file to create)");
		return cli_curve_keygen(PROG, argv[optind + 1]);
	}
	int kr = cli_curve_load(PROG);
	if (kr)
		return kr;
	if (strncmp(endpoint, "tcp://", 6) != 0 && strncmp(endpoint, "ipc://", 6) != 0 &&
	    strncmp(endpoint, "inproc://", 9) != 0)
		return usage_error("--endpoint: '%s' is not a tcp://, ipc:// or inproc:// endpoint", endpoint);
	json_t *req = build_request(argc - optind, argv + optind);
	if (!req)
		return 2;
	char *txt = json_dumps(req, JSON_COMPACT | JSON_REAL_PRECISION(17));
	json_decref(req);
	if (!txt) {
		fprintf(stderr, PROG ": out of memory\n");
		return 1;
	}
	size_t len = 0;
	char *reply = call(endpoint, txt, timeout, &len);
	free(txt);
	if (!reply)
		return 1;
	json_error_t je;
	json_t *r = json_loadb(reply, len, 0, &je);
	int rc = 1;
	if (!r || !json_is_object(r)) {
		fprintf(stderr, PROG ": the reply is not a JSON object: %s\n", r ? "" : je.text);
	} else if (!json_is_true(json_object_get(r, "ok"))) {
		if (json_out)
			printf("%s\n", reply);
		const char *e = json_string_value(json_object_get(r, "error"));
		fprintf(stderr, PROG ": %s\n", e ? e : "the daemon refused the request (no error given)");
	} else {
		rc = 0;
		const char *cmd = argv[optind];
		if (json_out)
			printf("%s\n", reply);
		else if (strcmp(cmd, "status") == 0)
			print_status(r);
		else if (strcmp(cmd, "streams") == 0)
			print_streams(r);
		else if (strcmp(cmd, "profile") == 0)
			print_profile(r);
		else if (strcmp(cmd, "suggest") == 0)
			print_suggest(r);
		else if (strcmp(cmd, "reset") == 0)
			printf("stream %s: every marker restarted from steady state\n",
			       str(json_object_get(r, "stream")));
		else if (json_object_get(r, "config")) {
			char *t = json_dumps(json_object_get(r, "config"), JSON_INDENT(2) | JSON_PRESERVE_ORDER |
							     JSON_REAL_PRECISION(15));
			printf("%s\n", t ? t : "null");
			free(t);
		} else
			print_marker(r);
		if (fflush(stdout) != 0) {
			fprintf(stderr, PROG ": writing stdout: %s\n", strerror(errno));
			rc = 1;
		}
	}
	json_decref(r);
	free(reply);
	return rc;
}
