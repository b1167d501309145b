/* client/sub/sub.c — mocap-sub: subscribe to mocapd's publish endpoint, print or record.
 * A SUB socket with the user's topic prefixes (all by default) and an unlimited receive queue, so
 * a recorder never drops what the daemon sent; output is flushed whenever the socket is drained.
 * Internal extra subscriptions (stream. for CSV columns, event. for --until-end) feed the
 * bookkeeping only. At exit, gaps in each topic's "n" counter are reported as missed messages.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <zmq.h>

#include "client/sub/sub_out.h"
#include "client/sub/sub_topics.h"
#include "client/common/cli.h"
#include "client/common/cli_curve.h"
#include "config.h"
#include "proto/seqgap.h"

#define PROG "mocap-sub"
#define TOPICS_MAX 64

typedef struct opts {
	const char *endpoint;
	const char *topics[TOPICS_MAX];
	size_t n_topics;
	uint64_t count;      /* 0 = unlimited */
	double duration;     /* <= 0 = unlimited */
	bool until_end;
	int mode;            /* -1 = by isatty(stdout) */
	bool settled;
	const char *out;
	const char *elan_dir;  /* --elan DIR */
	bool eaf;
	int hwm;             /* ZMQ_RCVHWM; 0 = unlimited */
} opts;

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " [--endpoint EP] [--topic PREFIX]... [--count N] [--duration S]\n"
		"                 [--until-end] [--ndjson | --csv | --elan DIR [--eaf]]\n"
		"                 [--tier live|settled] [-o FILE]\n"
		"\n"
		"Subscribe to mocapd's published messages and print or record them.\n"
		"\n"
		"  -e, --endpoint EP   the daemon's publish endpoint (default tcp://127.0.0.1:5571)\n"
		"  -t, --topic PREFIX  topic prefix to subscribe to (repeatable; default: all topics),\n"
		"                      e.g. frame.s1, settled., bands.s1, spectrum.s1.RWRA, event., stats\n"
		"  -c, --count N       stop after N messages\n"
		"  -d, --duration S    stop after S seconds\n"
		"  -u, --until-end     stop once every stream seen has sent its end event\n"
		"  --ndjson            one {\"topic\":..,\"msg\":..} line per message, as mocap-clean\n"
		"                      --ndjson writes (default when stdout is not a terminal)\n"
		"  --csv               one row per frame of one tier: time, then per marker\n"
		"                      x,y,z,speed,accel (as mocap-clean --csv; the first stream seen)\n"
		"  --elan DIR          for ELAN: DIR/STREAM.csv and STREAM_tsconf.xml (per marker x, y,\n"
		"                      z, speed, accel; as mocap-clean --elan), written as frames come\n"
		"                      (the tsconf each second); DIR is made if missing (as mkdir -p)\n"
		"  --eaf               with --elan: also DIR/STREAM.eaf linking both\n"
		"  --tier T            tier for --csv and --elan: settled (default) or live\n"
		"  --human             one short line per message (default on a terminal)\n"
		"  -o, --output FILE   write to FILE instead of stdout\n"
		"  --hwm N             receive queue limit in messages (default 0 = unlimited)\n"
		CLI_CURVE_HELP
		"  -h, --help          this help;  -V, --version  the version\n"
		"\n"
		"At exit, messages missed (gaps in each topic's n counter) are reported on stderr.\n"
		"SIGINT/SIGTERM: flush, close, exit 0. Exit status: 0 ok, 1 runtime error, 2 usage error.\n");
}

#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

static bool prefix_of(const char *p, const char *topic, size_t tlen)
{
	size_t pl = strlen(p);
	return pl <= tlen && memcmp(p, topic, pl) == 0;
}

static bool wanted(const opts *o, const char *topic, size_t tlen)
{
	for (size_t i = 0; i < o->n_topics; i++)
		if (prefix_of(o->topics[i], topic, tlen))
			return true;
	return false;
}

/* Does a user prefix already cover every topic starting with what? ("" or a prefix of what) */
static bool covered(const opts *o, const char *what)
{
	for (size_t i = 0; i < o->n_topics; i++)
		if (prefix_of(o->topics[i], what, strlen(what)))
			return true;
	return false;
}

typedef struct state {
	void *ctx, *sock;
	FILE *f;
	sub_out *out;
	sub_topics *tt;
	proto_seqgap *gaps;  /* frame seq per frame./settled. topic: missing ranges said at once */
	zmq_msg_t topic, body;
	uint64_t taken;      /* messages matching the user's topics */
} state;

/* Handle one received [topic, body]. Returns 1 to stop, 0 to go on, -1 on error. */
static int handle(state *st, const opts *o)
{
	const char *topic = zmq_msg_data(&st->topic);
	size_t tlen = zmq_msg_size(&st->topic);
	const char *body = zmq_msg_data(&st->body);
	size_t blen = zmq_msg_size(&st->body);
	bool want = wanted(o, topic, tlen);
	const char *sname;
	size_t slen;
	bool has_stream = sub_topic_stream(topic, tlen, &sname, &slen);
	if (want) {
		if (sub_topics_note(st->tt, topic, tlen, sub_json_counter(body, blen)) < 0)
			goto oom;
		st->taken++;
	}
	if (want && (prefix_of("frame.", topic, tlen) || prefix_of("settled.", topic, tlen))) {
		/* a jump in seq (e.g. across a daemon restart): which frames never came */
		int64_t seq = proto_seqgap_seq_of(body, blen);
		uint64_t a = 0, b = 0;
		int64_t miss = seq < 0 ? 0 : proto_seqgap_note(st->gaps, topic, tlen, (uint64_t)seq, &a, &b);
		if (miss < 0)
			goto oom;
		if (miss > 0)
			fprintf(stderr, PROG ": %.*s: frames %llu..%llu missing (%lld)\n", (int)tlen, topic,
				(unsigned long long)a, (unsigned long long)b, (long long)miss);
	}
	if (o->until_end && has_stream && (want || prefix_of("event.", topic, tlen))) {
		const char *kv;
		size_t kl;
		bool is_event = prefix_of("event.", topic, tlen) &&
				sub_json_field(body, blen, "kind", &kv, &kl);
		bool start = is_event && kl == 7 && memcmp(kv, "\"start\"", 7) == 0;
		/* Only streams the user's topics show are waited for. */
		if (want && sub_topics_stream_seen(st->tt, sname, slen, start) < 0)
			goto oom;
		if (is_event && kl == 5 && memcmp(kv, "\"end\"", 5) == 0)
			sub_topics_stream_ended(st->tt, sname, slen);
	}
	int r = sub_out_message(st->out, topic, tlen, body, blen, want);
	if (r == -ENOMEM)
		goto oom;
	if (r < 0) {
		const char *em = sub_out_errmsg(st->out);
		if (em)
			fprintf(stderr, PROG ": writing %s\n", em);
		else
			fprintf(stderr, PROG ": writing %s: %s\n", o->out ? o->out : "stdout",
				strerror(-r));
		return -1;
	}
	if (o->count && st->taken >= o->count)
		return 1;
	if (o->until_end && sub_topics_all_ended(st->tt))
		return 1;
	return 0;
oom:
	fprintf(stderr, PROG ": out of memory\n");
	return -1;
}

/* Receive one two-part message without waiting: 1 got one, 0 none pending, -1 error/interrupted. */
static int recv_one(state *st)
{
	for (;;) {
		if (zmq_msg_recv(&st->topic, st->sock, ZMQ_DONTWAIT) < 0)
			return zmq_errno() == EAGAIN ? 0 : -1;
		if (!zmq_msg_more(&st->topic))
			continue; /* a one-part message is not ours: skip it */
		/* The parts of a message arrive together: this does not block. */
		if (zmq_msg_recv(&st->body, st->sock, 0) < 0)
			return -1;
		while (zmq_msg_more(&st->body)) { /* extra parts: keep only the first two */
			zmq_msg_t x;
			zmq_msg_init(&x);
			zmq_msg_recv(&x, st->sock, 0);
			int more = zmq_msg_more(&x);
			zmq_msg_close(&x);
			if (!more)
				break;
		}
		return 1;
	}
}

static int run(state *st, const opts *o)
{
	double t0 = cli_now();
	for (;;) {
		int k = 0;
		while (!cli_stop && (k = recv_one(st)) > 0) {
			int h = handle(st, o);
			if (h != 0)
				return h < 0 ? 1 : 0;
		}
		if (cli_stop)
			return 0;
		if (k < 0 && zmq_errno() != EINTR) {
			fprintf(stderr, PROG ": receiving: %s\n", zmq_strerror(zmq_errno()));
			return 1;
		}
		/* Drained: flush so a live reader sees every line now, then wait. */
		if (sub_out_flush(st->out) < 0 || fflush(st->f) != 0 || ferror(st->f)) {
			int e = sub_out_errno(st->out) ? sub_out_errno(st->out) : errno;
			const char *em = sub_out_errmsg(st->out);
			if (em)
				fprintf(stderr, PROG ": writing %s\n", em);
			else
				fprintf(stderr, PROG ": writing %s: %s\n", o->out ? o->out : "stdout",
					strerror(e));
			return 1;
		}
		long wait_ms = 200;
		if (o->duration > 0) {
			double left = o->duration - (cli_now() - t0);
			if (left <= 0)
				return 0;
			if (left * 1e3 < (double)wait_ms)
				wait_ms = (long)ceil(left * 1e3);
		}
		zmq_pollitem_t it = { st->sock, 0, ZMQ_POLLIN, 0 };
		if (zmq_poll(&it, 1, wait_ms) < 0 && zmq_errno() != EINTR) {
			fprintf(stderr, PROG ": poll: %s\n", zmq_strerror(zmq_errno()));
			return 1;
		}
	}
}

static int parse_u64(const char *s, uint64_t *v)
{
	char *end;
	errno = 0;
	if (*s == '-' || *s == 0)
		return 0;
	unsigned long long x = strtoull(s, &end, 10);
	if (errno || *end)
		return 0;
	*v = x;
	return 1;
}

int main(int argc, char **argv)
{
	opts o = { .endpoint = "tcp://127.0.0.1:5571", .mode = -1, .settled = true };
	enum { O_NDJSON = 256, O_CSV, O_HUMAN, O_TIER, O_HWM, O_ELAN, O_EAF };
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' },
		{ "topic", required_argument, 0, 't' },
		{ "count", required_argument, 0, 'c' },
		{ "duration", required_argument, 0, 'd' },
		{ "until-end", no_argument, 0, 'u' },
		{ "ndjson", no_argument, 0, O_NDJSON },
		{ "csv", no_argument, 0, O_CSV },
		{ "human", no_argument, 0, O_HUMAN },
		{ "tier", required_argument, 0, O_TIER },
		{ "elan", required_argument, 0, O_ELAN },
		{ "eaf", no_argument, 0, O_EAF },
		{ "output", required_argument, 0, 'o' },
		{ "hwm", required_argument, 0, O_HWM },
		CLI_CURVE_OPTIONS,
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	int c, modes = 0;
	bool tier_given = false;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":e:t:c:d:uo:hV", lo, NULL)) != -1) {
		switch (c) {
		case 'e': o.endpoint = optarg; break;
		case 't':
			if (o.n_topics == TOPICS_MAX)
				return usage_error("--topic: at most %d prefixes", TOPICS_MAX);
			if (strlen(optarg) > 255)
				return usage_error("%s", "--topic: a prefix is at most 255 bytes");
			o.topics[o.n_topics++] = optarg;
			break;
		case 'c':
			if (!parse_u64(optarg, &o.count) || o.count == 0)
				return usage_error("--count: expected an integer > 0, got '%s'", optarg);
			break;
		case 'd': {
			char *end;
			errno = 0;
			o.duration = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(o.duration > 0) || !isfinite(o.duration))
				return usage_error("--duration: expected seconds > 0, got '%s'", optarg);
			break;
		}
		case 'u': o.until_end = true; break;
		case O_NDJSON: o.mode = SUB_NDJSON; modes++; break;
		case O_CSV: o.mode = SUB_CSV; modes++; break;
		case O_HUMAN: o.mode = SUB_HUMAN; modes++; break;
		case O_TIER:
			if (strcmp(optarg, "live") == 0)
				o.settled = false;
			else if (strcmp(optarg, "settled") == 0)
				o.settled = true;
			else
				return usage_error("--tier: expected live or settled, got '%s'", optarg);
			tier_given = true;
			break;
		case O_ELAN: o.mode = SUB_ELAN; o.elan_dir = optarg; modes++; break;
		case O_EAF: o.eaf = true; break;
		case 'o': o.out = optarg; break;
		case O_HWM: {
			uint64_t v;
			if (!parse_u64(optarg, &v) || v > 1000000000)
				return usage_error("--hwm: expected an integer 0..1e9, got '%s'", optarg);
			o.hwm = (int)v;
			break;
		}
		case CLI_OPT_SERVER_KEY:
		case CLI_OPT_KEY: cli_curve_option(c, optarg); break;
		case 'h': usage(stdout); return 0;
		case 'V': printf(PROG " " MOCAPD_VERSION "\n"); return 0;
		case ':': return usage_error("option '%s' needs a value", argv[optind - 1]);
		default: return usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	int key_rc = cli_curve_load(PROG);
	if (key_rc)
		return key_rc;
	if (optind < argc)
		return usage_error("unexpected argument '%s'", argv[optind]);
	if (modes > 1)
		return usage_error("%s", "choose one of --ndjson, --csv, --elan and --human");
	bool table = o.mode == SUB_CSV || o.mode == SUB_ELAN;
	if (tier_given && !table)
		return usage_error("%s", "--tier goes with --csv or --elan");
	if (o.eaf && o.mode != SUB_ELAN)
		return usage_error("%s", "--eaf goes with --elan");
	if (o.mode == SUB_ELAN && o.out)
		return usage_error("%s", "--elan writes into its DIR: leave out -o");
	if (o.mode == SUB_ELAN) { /* made like mkdir -p */
		char bad[4096];
		int r = cli_mkdir_p(o.elan_dir, bad, sizeof(bad));
		if (r < 0) {
			fprintf(stderr, PROG ": --elan %s: cannot create directory '%s': %s\n",
				o.elan_dir, bad, strerror(-r));
			return 1;
		}
	}
	if (strncmp(o.endpoint, "tcp://", 6) != 0 && strncmp(o.endpoint, "ipc://", 6) != 0 &&
	    strncmp(o.endpoint, "inproc://", 9) != 0)
		return usage_error("--endpoint: '%s' is not a tcp://, ipc:// or inproc:// endpoint",
				   o.endpoint);
	if (o.n_topics == 0)
		o.topics[o.n_topics++] = table ? (o.settled ? "settled." : "frame.") : "";

	state st;
	memset(&st, 0, sizeof(st));
	int rc = 1;
	st.f = stdout;
	if (o.out) {
		st.f = fopen(o.out, "w");
		if (!st.f) {
			fprintf(stderr, PROG ": %s: %s\n", o.out, strerror(errno));
			return 1;
		}
		/* Crash-safety: every line reaches the file as it is written, in one write(2) (the
		 * buffer holds any message), so a kill -9 leaves whole lines and loses at most the
		 * message being written; a full disk fails on the first line. */
		setvbuf(st.f, NULL, _IOLBF, 1 << 20);
	}
	if (o.mode < 0)
		o.mode = isatty(fileno(st.f)) ? SUB_HUMAN : SUB_NDJSON;
	st.out = sub_out_create(st.f, (sub_mode)o.mode, o.settled);
	if (st.out && o.mode == SUB_ELAN)
		sub_out_elan(st.out, o.elan_dir, o.eaf);
	st.tt = sub_topics_create();
	st.gaps = proto_seqgap_create(TOPICS_MAX * 4);
	zmq_msg_init(&st.topic);
	zmq_msg_init(&st.body);
	if (!st.out || !st.tt || !st.gaps) {
		fprintf(stderr, PROG ": out of memory\n");
		goto done;
	}
	st.ctx = zmq_ctx_new();
	st.sock = st.ctx ? zmq_socket(st.ctx, ZMQ_SUB) : NULL;
	if (!st.sock) {
		fprintf(stderr, PROG ": cannot create a ZeroMQ socket: %s\n", zmq_strerror(zmq_errno()));
		goto done;
	}
	int zero = 0;
	zmq_setsockopt(st.sock, ZMQ_RCVHWM, &o.hwm, sizeof(o.hwm));
	zmq_setsockopt(st.sock, ZMQ_LINGER, &zero, sizeof(zero));
	/* back within 10 ms of a restarted daemon's bind, before its feeders resume (PROTOCOL.md) */
	int ivl = 10;
	zmq_setsockopt(st.sock, ZMQ_RECONNECT_IVL, &ivl, sizeof(ivl));
	for (size_t i = 0; i < o.n_topics; i++)
		zmq_setsockopt(st.sock, ZMQ_SUBSCRIBE, o.topics[i], strlen(o.topics[i]));
	if (o.mode != SUB_NDJSON && !covered(&o, "stream."))
		zmq_setsockopt(st.sock, ZMQ_SUBSCRIBE, "stream.", 7); /* columns, marker names */
	if (o.until_end && !covered(&o, "event."))
		zmq_setsockopt(st.sock, ZMQ_SUBSCRIBE, "event.", 6);  /* to see the end events */
	if (cli_curve_apply(PROG, st.sock) < 0)
		goto done;
	if (zmq_connect(st.sock, o.endpoint) < 0) {
		fprintf(stderr, PROG ": --endpoint: cannot connect to '%s': %s\n", o.endpoint,
			zmq_strerror(zmq_errno()));
		goto done;
	}
	cli_stop_on_signals(); /* blocking sends, sleeps and polls return EINTR */
	signal(SIGPIPE, SIG_IGN);
	rc = run(&st, &o);
	char ferr[600] = "";
	if (sub_out_finish(st.out, ferr, sizeof(ferr)) < 0) {
		fprintf(stderr, PROG ": --elan: %s\n", ferr);
		rc = 1;
	}
	sub_topics_report(st.tt, stderr, PROG);
	if (sub_out_skipped(st.out))
		fprintf(stderr, PROG ": %lu messages skipped (unparsable, or frames before their stream "
				"message)\n", sub_out_skipped(st.out));
done:
	zmq_msg_close(&st.topic);
	zmq_msg_close(&st.body);
	if (st.sock)
		zmq_close(st.sock);
	if (st.ctx)
		zmq_ctx_term(st.ctx);
	sub_out_destroy(&st.out);
	sub_topics_destroy(&st.tt);
	proto_seqgap_destroy(&st.gaps);
	if (st.f && (fflush(st.f) != 0 || ferror(st.f) || (o.out && fclose(st.f) != 0)) && rc == 0) {
		fprintf(stderr, PROG ": writing %s: %s\n", o.out ? o.out : "stdout",
			strerror(errno ? errno : EIO));
		rc = 1;
	}
	return rc;
}
