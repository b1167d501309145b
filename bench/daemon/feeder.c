/* bench/daemon/feeder.c — benchmark feeder: S synthetic streams of M markers PUSHed to an ingest
 * endpoint, as fast as the receiver takes them (blocking PUSH) or paced at a frame rate.
 * Frames are encoded once (proto_msg_ingest_frame, lossless numbers) for one 4 s period of the
 * synthetic signal; each send only writes the header (stream, seq, t) in front of the cached
 * "pos" text. With --stamps FILE the CLOCK_MONOTONIC send time of frame seq of stream s is written
 * to doubles[s * frames + seq - prime] of that file (mmap, shared with bench_sub for wall latency).
 * With --prime N each stream first gets N untimed frames (seq 0 .. N-1: windows filled, every
 * tier running), then the feeder waits for SIGUSR1 (the driver sends it once the subscriber has
 * seen them all) before the timed frames seq N .. N+frames-1: a steady state for every server.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>
#include <zmq.h>

#include "bench/daemon/curve_env.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

#define PERIOD 480 /* frames of the cached signal (4 s at 120 Hz) */

static const char *const CLASSES[] = { "hips", "waist", "upper_spine", "neck", "shoulder",
				       "elbow", "wrist", "hand", "other" };

static double now_mono(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A smooth gesture, a little tremor and sensor noise, periodic over PERIOD frames. */
static double synth(size_t m, int a, size_t k, unsigned *rng)
{
	double ph = 2.0 * M_PI * (double)k / PERIOD;
	*rng = *rng * 1103515245u + 12345u;
	double noise = ((double)(*rng >> 8) / 16777216.0 - 0.5) * 0.2;
	return 100.0 * (double)(m + 1) + 50.0 * a + 80.0 * sin(2.0 * ph + 0.3 * (double)m) +
	       3.0 * sin(24.0 * ph + a) + 0.5 * sin(60.0 * ph) + noise;
}

static void usage(void)
{
	fprintf(stderr, "usage: bench_feeder --endpoint EP [--streams S] [--markers M] [--frames F]\n"
			"       [--rate HZ] [--pace HZ] [--stamps FILE] [--prefix NAME] [--end] [--warmup S]\n"
			"  --rate: the stream's declared rate (120); --pace: frames/s per stream sent\n"
			"  (0 = as fast as the daemon takes them, the default); --warmup: seconds between\n"
			"  the stream messages and the first frame (0.3); --prime N: N untimed frames per\n"
			"  stream first, then wait for SIGUSR1 before the timed ones\n");
}

int main(int argc, char **argv)
{
	const char *ep = NULL, *stamps_path = NULL, *prefix = "b";
	long n_streams = 1, n_markers = 58, frames = 10000, prime = 0;
	double rate = 120.0, pace = 0.0, warmup = 0.3;
	int send_end = 0;
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' }, { "streams", required_argument, 0, 's' },
		{ "markers", required_argument, 0, 'm' },  { "frames", required_argument, 0, 'f' },
		{ "rate", required_argument, 0, 'r' },     { "pace", required_argument, 0, 'p' },
		{ "stamps", required_argument, 0, 't' },   { "prefix", required_argument, 0, 'x' },
		{ "end", no_argument, 0, 'E' },            { "warmup", required_argument, 0, 'w' },
		{ "prime", required_argument, 0, 'P' },    { 0, 0, 0, 0 },
	};
	int c;
	while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
		switch (c) {
		case 'e': ep = optarg; break;
		case 's': n_streams = strtol(optarg, NULL, 10); break;
		case 'm': n_markers = strtol(optarg, NULL, 10); break;
		case 'f': frames = strtol(optarg, NULL, 10); break;
		case 'r': rate = strtod(optarg, NULL); break;
		case 'p': pace = strtod(optarg, NULL); break;
		case 't': stamps_path = optarg; break;
		case 'x': prefix = optarg; break;
		case 'E': send_end = 1; break;
		case 'w': warmup = strtod(optarg, NULL); break;
		case 'P': prime = strtol(optarg, NULL, 10); break;
		default: usage(); return 2;
		}
	}
	if (!ep || n_streams < 1 || n_markers < 1 || frames < 1 || !(rate > 0) || pace < 0 ||
	    !(warmup >= 0) || warmup > 60 || prime < 0) {
		usage();
		return 2;
	}
	size_t S = (size_t)n_streams, M = (size_t)n_markers, F = (size_t)frames, N0 = (size_t)prime;
	sigset_t go;
	sigemptyset(&go);
	sigaddset(&go, SIGUSR1);
	if (N0)
		sigprocmask(SIG_BLOCK, &go, NULL); /* taken by sigwait below, not lost before it */

	/* Cached "pos":[...]} tails, one per frame of the period. */
	proto_jsonw *w = proto_jsonw_create(0);
	char **tail = calloc(PERIOD, sizeof(char *));
	size_t *tail_len = calloc(PERIOD, sizeof(size_t));
	double *pos = malloc(3 * M * sizeof(double));
	if (!w || !tail || !tail_len || !pos) {
		fprintf(stderr, "bench_feeder: out of memory\n");
		return 1;
	}
	unsigned rng = 12345u;
	for (size_t k = 0; k < PERIOD; k++) {
		for (size_t m = 0; m < M; m++)
			for (int a = 0; a < 3; a++)
				pos[3 * m + (size_t)a] = synth(m, a, k, &rng);
		proto_jsonw_reset(w);
		proto_msg_ingest_frame(w, "x", 0, 0.0, M, pos);
		const char *txt = proto_jsonw_cstr(w);
		const char *p = txt ? strstr(txt, "\"pos\":") : NULL;
		if (!p) {
			fprintf(stderr, "bench_feeder: cannot encode a frame\n");
			return 1;
		}
		tail_len[k] = w->len - (size_t)(p - txt);
		tail[k] = malloc(tail_len[k]);
		if (!tail[k])
			return 1;
		memcpy(tail[k], p, tail_len[k]);
	}

	double *stamps = NULL;
	if (stamps_path) {
		int fd = open(stamps_path, O_RDWR | O_CREAT, 0644);
		size_t bytes = S * F * sizeof(double);
		if (fd < 0 || ftruncate(fd, (off_t)bytes) < 0 ||
		    (stamps = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0)) == MAP_FAILED) {
			fprintf(stderr, "bench_feeder: %s: %s\n", stamps_path, strerror(errno));
			return 1;
		}
		close(fd);
		memset(stamps, 0, bytes);
	}

	void *ctx = zmq_ctx_new();
	void *sock = zmq_socket(ctx, ZMQ_PUSH);
	int hwm = 1000, linger = -1;
	zmq_setsockopt(sock, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(sock, ZMQ_LINGER, &linger, sizeof(linger));
	if (bench_curve_env(sock) < 0 || zmq_connect(sock, ep) < 0) {
		fprintf(stderr, "bench_feeder: connect %s: %s\n", ep, zmq_strerror(zmq_errno()));
		return 1;
	}
	const char *names[1024];
	const char *classes[1024];
	char namebuf[1024][16];
	if (M > 1024)
		return 2;
	for (size_t m = 0; m < M; m++) {
		snprintf(namebuf[m], sizeof(namebuf[m]), "M%zu", m);
		names[m] = namebuf[m];
		classes[m] = CLASSES[m % (sizeof(CLASSES) / sizeof(CLASSES[0]))];
	}
	char sname[64];
	for (size_t s = 0; s < S; s++) {
		snprintf(sname, sizeof(sname), "%s%zu", prefix, s);
		proto_jsonw_reset(w);
		proto_msg_ingest_stream(w, sname, rate, "mm", M, names, classes, NULL);
		zmq_send(sock, w->data, w->len, 0);
	}
	/* Give the daemon time to open the streams (engines, FFTW plans) before the clock starts. */
	usleep((useconds_t)(warmup * 1e6));

	size_t cap = tail_len[0] + 256;
	for (size_t k = 1; k < PERIOD; k++)
		if (tail_len[k] + 256 > cap)
			cap = tail_len[k] + 256;
	char *msg = malloc(cap);
	if (!msg)
		return 1;
	double t0 = now_mono();
	struct timespec next;
	clock_gettime(CLOCK_MONOTONIC, &next);
	long step_ns = pace > 0 ? (long)(1e9 / pace) : 0;
	for (size_t f = 0; f < N0 + F; f++) {
		if (N0 && f == N0) {
			/* primed: wait for the go (the subscriber saw the priming frames' outputs) */
			int sig;
			sigwait(&go, &sig);
			t0 = now_mono();
			clock_gettime(CLOCK_MONOTONIC, &next);
		}
		if (step_ns && f >= N0) {
			clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
			next.tv_nsec += step_ns;
			while (next.tv_nsec >= 1000000000L) {
				next.tv_nsec -= 1000000000L;
				next.tv_sec++;
			}
		}
		const char *tl = tail[f % PERIOD];
		size_t tlen = tail_len[f % PERIOD];
		for (size_t s = 0; s < S; s++) {
			int h = snprintf(msg, 256, "{\"v\":1,\"type\":\"frame\",\"stream\":\"%s%zu\",\"seq\":%zu,\"t\":%.17g,",
					 prefix, s, f, (double)f / rate);
			memcpy(msg + h, tl, tlen);
			if (stamps && f >= N0)
				stamps[s * F + f - N0] = now_mono();
			while (zmq_send(sock, msg, (size_t)h + tlen, 0) < 0 && zmq_errno() == EINTR)
				;
		}
	}
	double t1 = now_mono();
	if (send_end)
		for (size_t s = 0; s < S; s++) {
			snprintf(sname, sizeof(sname), "%s%zu", prefix, s);
			proto_jsonw_reset(w);
			proto_msg_ingest_end(w, sname);
			zmq_send(sock, w->data, w->len, 0);
		}
	printf("{\"sent_frames\":%zu,\"streams\":%zu,\"markers\":%zu,\"t_start\":%.9f,\"t_end\":%.9f,"
	       "\"send_s\":%.6f}\n", S * F, S, M, t0, t1, t1 - t0);
	fflush(stdout);
	zmq_close(sock);
	zmq_ctx_term(ctx);
	for (size_t k = 0; k < PERIOD; k++)
		free(tail[k]);
	free(tail);
	free(tail_len);
	free(pos);
	free(msg);
	proto_jsonw_destroy(&w);
	if (stamps)
		munmap(stamps, S * F * sizeof(double));
	return 0;
}
