/* client/feed/feed.c — mocap-feed: replay a recording (any format formats/ reads) into mocapd.
 * Sends one ingest `stream` message, every frame (numbers lossless: proto_jsonw_double_exact, the
 * shortest of %.15g/%.16g/%.17g that reads back exactly), then `end`, over a PUSH socket with
 * blocking sends (nothing is ever dropped; a slow daemon slows the feeder down). Pacing uses
 * absolute deadlines start + seq / (rate * speed) with clock_nanosleep(TIMER_ABSTIME), so sleep
 * overruns never accumulate. See mocap-feed(1), proto/PROTOCOL.md "Ingest messages".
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
#include <zmq.h>

#include "client/common/cli.h"
#include "client/common/cli_curve.h"
#include "config.h"
#include "formats/reader.h"
#include "proto/hrw.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

#define PROG "mocap-feed"

#define SEND_HWM 1000       /* messages queued before a send blocks (bounds the linger flush) */
#define LINGER_MS 10000     /* at exit, wait this long for queued messages to reach the daemon */
#define WAIT_NOTICE_MS 2000 /* say "waiting for the daemon" when a send blocks this long */
#define RESUME_HOLD_S 0.1   /* after reconnecting, wait this long before resuming, so that the
			     * subscribers (which retry every 10 ms) are back first */

typedef struct opts {
	const char *endpoint;
	const char *stream;
	const char *path;
	double speed;        /* > 0; ignored with fast */
	bool fast;
	bool loop;
	bool dry_run;
	fmt_format format;
	double rate;         /* > 0 overrides the file's rate */
	const char *units;   /* --units: unit of a file that declares none */
	bool dejitter;       /* --dejitter: XDF time stamps */
} opts;

/* The transport: a PUSH socket, or stdout for --dry-run. A socket monitor (PAIR on
 * inproc://) tells connections and disconnections: when the connection comes back after a
 * disconnection (the daemon restarted, proto/PROTOCOL.md "Restart"), the stream message goes out
 * again, with "resume_after" = the last seq sent, before the next frame or end. */
typedef struct feeder {
	void *ctx;
	void *sock;
	void *mon;           /* PAIR connected to the PUSH socket's monitor */
	bool dry_run;
	bool waiting;        /* "waiting for the daemon" was said and not taken back yet */
	const char *endpoint;
	bool connected_once; /* a connection was made */
	bool down;           /* disconnected since */
	bool announce_due;   /* reconnected: resend the stream message first, at resume_at */
	double resume_at;    /* cli_now() + RESUME_HOLD_S at the reconnection */
	char *announce;      /* the stream message as first sent (owned), NULL before */
	size_t announce_len;
	bool have_sent;      /* a frame went out; sent_seq is the last one's seq */
	uint64_t sent_seq;
} feeder;

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " [--endpoint EP] [--stream NAME] [--speed X | --fast] [--loop]\n"
		"                  [--dry-run] [--format F] [--rate HZ] [--units U] [--dejitter] FILE\n"
		"\n"
		"Replay a motion-capture recording into mocapd in real time (or X times faster, or as\n"
		"fast as the daemon accepts). Sends one stream message, every frame, then end.\n"
		"\n"
		"  -e, --endpoint EP   the daemon's ingest endpoint (default tcp://127.0.0.1:5570);\n"
		"                      several daemons: repeat it or list EP,EP,... -- the stream goes\n"
		"                      to one of them, picked by a hash of its name (PROTOCOL.md)\n"
		"  -s, --stream NAME   stream name (default: the file's base name without extension,\n"
		"                      other characters than A-Z a-z 0-9 _ - replaced by _)\n"
		"  --speed X           play X times real time (default 1)\n"
		"  --fast              no pacing: send as fast as the daemon takes the frames\n"
		"  --loop              replay the file again and again (seq keeps counting; t = seq/rate)\n"
		"  -n, --dry-run       print the ingest messages to stdout, one per line, instead of\n"
		"                      sending them (paced like a real run unless --fast)\n"
		"  --format F          input format: csv, htr, gtr, bvh, trc, c3d, xdf (default: detect)\n"
		"  --rate HZ           frame rate, overriding the file's\n"
		"  --units U           unit of a file that declares none (BVH, CSV, XDF without\n"
		"                      <unit>): mm (default), cm, m or in; sent as mm\n"
		"  --dejitter          XDF: fit regular streams' time stamps to a line first\n"
		"                      (for XDF, --stream NAME also picks the LSL stream)\n"
		CLI_CURVE_HELP
		"  -h, --help          this help;  -V, --version  the version\n"
		"\n"
		"SIGINT/SIGTERM: send end, exit 0. Exit status: 0 ok, 1 bad input or runtime error,\n"
		"2 usage error.\n");
}

#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

static int parse_positive(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return !(errno || end == s || *end || !(*v > 0) || !isfinite(*v));
}

static int feeder_open(feeder *fd, const opts *o)
{
	memset(fd, 0, sizeof(*fd));
	fd->dry_run = o->dry_run;
	fd->endpoint = o->endpoint;
	if (o->dry_run)
		return 0;
	fd->ctx = zmq_ctx_new();
	fd->sock = fd->ctx ? zmq_socket(fd->ctx, ZMQ_PUSH) : NULL;
	if (!fd->sock) {
		fprintf(stderr, PROG ": cannot create a ZeroMQ socket: %s\n", zmq_strerror(zmq_errno()));
		return -1;
	}
	int hwm = SEND_HWM, linger = LINGER_MS, wait = WAIT_NOTICE_MS;
	zmq_setsockopt(fd->sock, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(fd->sock, ZMQ_LINGER, &linger, sizeof(linger));
	zmq_setsockopt(fd->sock, ZMQ_SNDTIMEO, &wait, sizeof(wait));
	/* Queue only on a live connection: without a daemon a send blocks (and we say so) instead of
	 * filling a queue nobody reads and exiting 0 as if the file had been delivered. */
	int one = 1;
	zmq_setsockopt(fd->sock, ZMQ_IMMEDIATE, &one, sizeof(one));
	if (zmq_socket_monitor(fd->sock, "inproc://mocap-feed-monitor",
			       ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED) < 0 ||
	    !(fd->mon = zmq_socket(fd->ctx, ZMQ_PAIR)) ||
	    zmq_connect(fd->mon, "inproc://mocap-feed-monitor") < 0) {
		fprintf(stderr, PROG ": cannot monitor the ZeroMQ socket: %s\n", zmq_strerror(zmq_errno()));
		return -1;
	}
	if (cli_curve_apply(PROG, fd->sock) < 0)
		return -1;
	if (zmq_connect(fd->sock, o->endpoint) < 0) {
		fprintf(stderr, PROG ": --endpoint: cannot connect to '%s': %s\n", o->endpoint,
			zmq_strerror(zmq_errno()));
		return -1;
	}
	return 0;
}

/* Take the monitor's pending events (never waits). */
static void feeder_watch(feeder *fd)
{
	for (;;) {
		zmq_msg_t ev, addr;
		zmq_msg_init(&ev);
		if (zmq_msg_recv(&ev, fd->mon, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&ev);
			return;
		}
		uint16_t kind = 0;
		if (zmq_msg_size(&ev) >= 2)
			memcpy(&kind, zmq_msg_data(&ev), 2);
		int more = zmq_msg_more(&ev);
		zmq_msg_close(&ev);
		if (more) { /* the endpoint part */
			zmq_msg_init(&addr);
			zmq_msg_recv(&addr, fd->mon, 0);
			zmq_msg_close(&addr);
		}
		if (kind == ZMQ_EVENT_DISCONNECTED && !fd->down) {
			fd->down = true;
			if (fd->have_sent)
				fprintf(stderr, PROG ": the daemon at %s went away after frame %llu; "
					"resuming when it is back\n", fd->endpoint,
					(unsigned long long)fd->sent_seq);
			else
				fprintf(stderr, PROG ": the daemon at %s went away; resuming when it is "
					"back\n", fd->endpoint);
		} else if (kind == ZMQ_EVENT_CONNECTED) {
			if (fd->connected_once && fd->announce) {
				fd->announce_due = true;
				fd->resume_at = cli_now() + RESUME_HOLD_S;
				fprintf(stderr, PROG ": connected to %s again: sending the stream "
					"message again\n", fd->endpoint);
			}
			fd->connected_once = true;
			fd->down = false;
		}
	}
}

static int feeder_push(feeder *fd, const char *data, size_t len, long give_up_ms, bool announce);

/* Send (or print) one message. Blocks while the daemon's queue is full or no daemon is connected
 * (saying so once after WAIT_NOTICE_MS). give_up_ms >= 0: fail after that long without a daemon.
 * Returns 0, 1 when a signal asked us to stop before the message went out, -1 on an error. */
static int feeder_send(feeder *fd, const char *data, size_t len, long give_up_ms)
{
	if (fd->dry_run) {
		/* SIGINT/SIGTERM wait until the line is out: a write interrupted half-way (EINTR)
		 * would leave a broken line; the flag is looked at right after. */
		sigset_t block, old;
		sigemptyset(&block);
		sigaddset(&block, SIGINT);
		sigaddset(&block, SIGTERM);
		sigprocmask(SIG_BLOCK, &block, &old);
		int bad = fwrite(data, 1, len, stdout) != len || fputc('\n', stdout) == EOF;
		int e = errno;
		sigprocmask(SIG_SETMASK, &old, NULL);
		if (bad) {
			fprintf(stderr, PROG ": writing stdout: %s\n", strerror(e ? e : EIO));
			return -1;
		}
		return 0;
	}
	return feeder_push(fd, data, len, give_up_ms, true);
}

/* The socket part of feeder_send: non-blocking sends, waiting in zmq_poll on the socket being
 * writable and on the monitor, so a reconnection is seen before the next message goes out. With
 * announce, a due re-announce (feeder_watch) is sent first. */
static int feeder_push(feeder *fd, const char *data, size_t len, long give_up_ms, bool announce)
{
	double t0 = cli_now();
	for (;;) {
		feeder_watch(fd);
		double hold = fd->announce_due ? fd->resume_at - cli_now() : 0;
		if (announce && hold > 0) {
			zmq_pollitem_t it = { fd->mon, 0, ZMQ_POLLIN, 0 };
			zmq_poll(&it, 1, (long)(hold * 1e3) + 1);
			if (cli_stop)
				return 1;
			continue;
		}
		if (announce && fd->announce_due) {
			/* the stream message again, with "resume_after" once a frame went out: its
			 * text without the closing brace, then ,"resume_after":N} */
			fd->announce_due = false;
			char *m = malloc(fd->announce_len + 48);
			if (!m) {
				fprintf(stderr, PROG ": out of memory\n");
				return -1;
			}
			size_t ml = fd->announce_len;
			memcpy(m, fd->announce, ml);
			if (fd->have_sent && ml > 2 && m[ml - 1] == '}')
				ml += (size_t)snprintf(m + ml - 1, 48, ",\"resume_after\":%llu}",
						       (unsigned long long)fd->sent_seq) - 1;
			int r = feeder_push(fd, m, ml, give_up_ms, false);
			free(m);
			if (r != 0)
				return r;
		}
		if (zmq_send(fd->sock, data, len, ZMQ_DONTWAIT) >= 0)
			break;
		int e = zmq_errno();
		if (e == EINTR || e == EAGAIN) {
			if (cli_stop)
				return 1;
		} else {
			fprintf(stderr, PROG ": sending to %s: %s\n", fd->endpoint, zmq_strerror(e));
			return -1;
		}
		double now = cli_now();
		long waited = (long)((now - t0) * 1e3);
		if (give_up_ms >= 0 && waited >= give_up_ms) {
			fprintf(stderr, PROG ": no daemon took the messages at %s within %ld ms\n",
				fd->endpoint, waited);
			return -1;
		}
		if (!fd->waiting && waited >= WAIT_NOTICE_MS) {
			fprintf(stderr, PROG ": waiting for the daemon at %s\n", fd->endpoint);
			fd->waiting = true;
		}
		zmq_pollitem_t it[2] = { { fd->sock, 0, ZMQ_POLLOUT, 0 }, { fd->mon, 0, ZMQ_POLLIN, 0 } };
		if (zmq_poll(it, 2, 100) < 0 && zmq_errno() != EINTR) {
			fprintf(stderr, PROG ": poll: %s\n", zmq_strerror(zmq_errno()));
			return -1;
		}
	}
	fd->waiting = false;
	return 0;
}

/* Close: queued messages get LINGER_MS to reach the daemon (after a signal, 2 s). */
static void feeder_close(feeder *fd, bool hurry)
{
	if (fd->dry_run) {
		fflush(stdout);
		return;
	}
	free(fd->announce);
	fd->announce = NULL;
	if (fd->mon) {
		zmq_socket_monitor(fd->sock, NULL, 0);
		zmq_close(fd->mon);
		fd->mon = NULL;
	}
	if (fd->sock) {
		int linger = hurry ? 2000 : LINGER_MS;
		zmq_setsockopt(fd->sock, ZMQ_LINGER, &linger, sizeof(linger));
		zmq_close(fd->sock);
	}
	if (fd->ctx)
		while (zmq_ctx_term(fd->ctx) < 0 && zmq_errno() == EINTR)
			;
	fd->sock = fd->ctx = NULL;
}

static void ts_add(struct timespec *ts, double s)
{
	double whole = floor(s);
	ts->tv_sec += (time_t)whole;
	ts->tv_nsec += (long)((s - whole) * 1e9);
	while (ts->tv_nsec >= 1000000000L) {
		ts->tv_nsec -= 1000000000L;
		ts->tv_sec++;
	}
}

/* Sleep until start + offset_s (CLOCK_MONOTONIC, absolute: no drift). 1 if a signal stops us. */
static int sleep_until(const struct timespec *start, double offset_s)
{
	struct timespec when = *start;
	ts_add(&when, offset_s);
	for (;;) {
		if (cli_stop)
			return 1;
		int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &when, NULL);
		if (r == 0)
			return cli_stop ? 1 : 0;
		if (r != EINTR)
			return 0;
	}
}

static int send_buf(feeder *fd, proto_jsonw *w, long give_up_ms)
{
	if (proto_jsonw_error(w)) {
		fprintf(stderr, PROG ": out of memory\n");
		return -1;
	}
	return feeder_send(fd, w->data, w->len, give_up_ms);
}

/* Replay. Returns the exit status. */
static int feed(const opts *o, const char *stream)
{
	fmt_error err = { "" };
	fmt_options fo = { .rate = o->rate, .units = o->units, .stream = o->stream,
			   .dejitter = o->dejitter };
	fmt_reader *r = fmt_reader_open(o->path, o->format, &fo, &err);
	if (!r) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		return 1;
	}
	const fmt_info *in = fmt_reader_info(r);
	double rate = in->rate;
	size_t nm = in->n_markers;
	int status = 1, rc = 0;
	bool end_due = false;
	feeder fd;
	proto_jsonw *w = proto_jsonw_create(64 + nm * 80);
	double *pos = malloc((nm ? nm : 1) * 3 * sizeof(double));
	if (!w || !pos) {
		fprintf(stderr, PROG ": out of memory\n");
		memset(&fd, 0, sizeof(fd));
		goto done;
	}
	if (feeder_open(&fd, o) < 0)
		goto done;
	proto_msg_ingest_stream(w, stream, rate, "mm", nm, in->names, NULL, in->parents);
	if (!o->dry_run && !proto_jsonw_error(w)) {
		fd.announce = malloc(w->len);
		if (!fd.announce) {
			fprintf(stderr, PROG ": out of memory\n");
			goto done;
		}
		memcpy(fd.announce, w->data, w->len);
		fd.announce_len = w->len;
	}
	rc = send_buf(&fd, w, -1);
	if (rc != 0) {
		status = rc > 0 ? 0 : 1;
		goto done;
	}
	end_due = true;
	struct timespec start;
	clock_gettime(CLOCK_MONOTONIC, &start);
	double pace = o->fast ? 0 : 1.0 / (rate * o->speed); /* seconds per frame */
	uint64_t seq = 0;
	for (;;) {
		double t;
		int k = fmt_reader_next(r, pos, &t, &err);
		if (k < 0) {
			fprintf(stderr, PROG ": %s\n", err.msg);
			goto done;
		}
		if (k == 0) {
			if (!o->loop || seq == 0)
				break;
			/* Start over: a fresh reader of the same file (the readers stream forward only). */
			fmt_reader_destroy(&r);
			r = fmt_reader_open(o->path, o->format, &fo, &err);
			if (!r) {
				fprintf(stderr, PROG ": %s\n", err.msg);
				goto done;
			}
			in = fmt_reader_info(r);
			if (in->n_markers != nm) {
				fprintf(stderr, PROG ": %s: the file changed while looping\n", o->path);
				goto done;
			}
			continue;
		}
		if (pace > 0 && sleep_until(&start, (double)seq * pace))
			break;
		if (cli_stop)
			break;
		if (o->loop)
			t = (double)seq / rate;
		char uw[300];
		if (seq == 0 && fmt_units_check(in, pos, uw, sizeof(uw)))
			fprintf(stderr, PROG ": warning: %s: %s\n", o->path, uw);
		proto_jsonw_reset(w);
		proto_msg_ingest_frame(w, stream, seq, t, nm, pos);
		rc = send_buf(&fd, w, -1);
		if (rc < 0)
			goto done;
		if (rc > 0)
			break;
		fd.have_sent = true;
		fd.sent_seq = seq;
		seq++;
	}
	status = 0;
done:
	if (end_due) {
		/* After a signal the end message still goes out, unless no daemon takes it within
		 * 2 s (10 s after a normal run). */
		proto_jsonw_reset(w);
		proto_msg_ingest_end(w, stream);
		int stop = cli_stop;
		cli_stop = 0;
		if (send_buf(&fd, w, stop ? 2000 : LINGER_MS) != 0)
			status = 1;
		cli_stop = stop;
	}
	feeder_close(&fd, cli_stop != 0);
	proto_jsonw_destroy(&w);
	free(pos);
	fmt_reader_destroy(&r);
	return status;
}

int main(int argc, char **argv)
{
	opts o = { .endpoint = "tcp://127.0.0.1:5570", .speed = 1.0, .format = FMT_AUTO };
	enum { O_SPEED = 256, O_FAST, O_LOOP, O_FORMAT, O_RATE, O_UNITS, O_DEJITTER };
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' },
		{ "stream", required_argument, 0, 's' },
		{ "speed", required_argument, 0, O_SPEED },
		{ "fast", no_argument, 0, O_FAST },
		{ "loop", no_argument, 0, O_LOOP },
		{ "dry-run", no_argument, 0, 'n' },
		{ "format", required_argument, 0, O_FORMAT },
		{ "rate", required_argument, 0, O_RATE },
		{ "units", required_argument, 0, O_UNITS },
		{ "dejitter", no_argument, 0, O_DEJITTER },
		CLI_CURVE_OPTIONS,
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	int c;
	bool speed_given = false;
	const char *eps[PROTO_HRW_MAX_NODES]; /* --endpoint items, pointing into argv */
	size_t n_eps = 0;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":e:s:nhV", lo, NULL)) != -1) {
		switch (c) {
		case 'e':
			if (proto_hrw_split(optarg, eps, &n_eps, PROTO_HRW_MAX_NODES) < 0)
				return usage_error("--endpoint: expected EP[,EP...] without empty items, at "
						   "most %d in all", PROTO_HRW_MAX_NODES);
			break;
		case 's':
			if (!cli_stream_name_ok(optarg))
				return usage_error("--stream: '%s' is not a name of 1..100 letters, digits, '_' or '-'",
						   optarg);
			o.stream = optarg;
			break;
		case O_SPEED:
			if (!parse_positive(optarg, &o.speed))
				return usage_error("--speed: expected a number > 0, got '%s'", optarg);
			speed_given = true;
			break;
		case O_FAST: o.fast = true; break;
		case O_LOOP: o.loop = true; break;
		case 'n': o.dry_run = true; break;
		case O_FORMAT: {
			int f = fmt_format_parse(optarg);
			if (f < 0)
				return usage_error("--format: unknown format '%s' (csv, htr, gtr, bvh, trc, c3d, xdf)", optarg);
			o.format = (fmt_format)f;
			break;
		}
		case O_RATE:
			if (!parse_positive(optarg, &o.rate))
				return usage_error("--rate: expected a number > 0, got '%s'", optarg);
			break;
		case O_UNITS:
			if (!(fmt_units_mm(optarg) > 0))
				return usage_error("--units: expected mm, cm, m or in, got '%s'", optarg);
			o.units = optarg;
			break;
		case O_DEJITTER: o.dejitter = true; break;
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
	if (speed_given && o.fast)
		return usage_error("%s", "choose one of --speed and --fast");
	if (optind >= argc)
		return usage_error("%s", "no input file");
	if (argc - optind > 1)
		return usage_error("unexpected argument '%s' (one input file)", argv[optind + 1]);
	o.path = argv[optind];
	for (size_t i = 0; i < n_eps; i++) {
		o.endpoint = eps[i];
		if (strncmp(o.endpoint, "tcp://", 6) != 0 && strncmp(o.endpoint, "ipc://", 6) != 0 &&
		    strncmp(o.endpoint, "inproc://", 9) != 0)
			return usage_error("--endpoint: '%s' is not a tcp://, ipc:// or inproc:// endpoint",
					   o.endpoint);
	}
	char name[CLI_STREAM_NAME_MAX];
	if (o.stream)
		snprintf(name, sizeof(name), "%s", o.stream);
	else
		cli_stream_name(o.path, name, sizeof(name));
	if (n_eps) /* several daemons: rendezvous hash of the stream name (PROTOCOL.md) */
		o.endpoint = eps[proto_hrw_pick(eps, n_eps, name)];

	cli_stop_on_signals(); /* blocking sends, sleeps and polls return EINTR */
	if (!o.dry_run)
		signal(SIGPIPE, SIG_IGN); /* a --dry-run into a closed pipe ends like any filter */
	return feed(&o, name);
}
