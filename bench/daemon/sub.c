/* bench/daemon/sub.c — benchmark subscriber: SUB to a publish endpoint, count messages per topic
 * kind (frame, settled, bands, stats, ...), check each topic's "n" counter for missed messages,
 * and time live frames: with --stamps (the file bench_feeder writes) the wall latency of a
 * frame message of seq k is its receive time minus the send time of input k + lag (the input
 * that completes it; lag 2 = central differences). Only the first 256 bytes of a message are
 * scanned (for "n" and "seq"), so counting stays cheap. Prints one JSON summary line.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <zmq.h>

#include "bench/daemon/curve_env.h"

#define KINDS 8
#define MAX_STREAMS 256

static const char *const KIND_NAME[KINDS] = { "frame", "settled", "bands", "stats",
					      "event", "stream", "spectrum", "other" };

static double now_mono(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int kind_of(const char *topic, size_t len, size_t *dot)
{
	const char *d = memchr(topic, '.', len);
	size_t k = d ? (size_t)(d - topic) : len;
	*dot = k;
	for (int i = 0; i < KINDS - 1; i++)
		if (strlen(KIND_NAME[i]) == k && memcmp(topic, KIND_NAME[i], k) == 0)
			return i;
	return KINDS - 1;
}

/* The integer after "key": in the first lim bytes of msg, or -1. */
static long long field_int(const char *msg, size_t lim, const char *key)
{
	size_t kl = strlen(key);
	const char *p = memmem(msg, lim, key, kl);
	if (!p)
		return -1;
	p += kl;
	const char *end = msg + lim;
	while (p < end && (*p == ' ' || *p == ':'))
		p++;
	if (p >= end || *p < '0' || *p > '9')
		return -1;
	long long v = 0;
	while (p < end && *p >= '0' && *p <= '9')
		v = v * 10 + (*p++ - '0');
	return v;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double pct(const double *v, size_t n, double q)
{
	if (!n)
		return NAN;
	size_t k = (size_t)ceil(q * (double)n);
	k = k ? k - 1 : 0;
	return v[k < n ? k : n - 1];
}

int main(int argc, char **argv)
{
	const char *ep = NULL, *stamps_path = NULL, *stats_out = NULL, *recv_out = NULL;
	const char *topics[32];
	int n_topics = 0;
	long long expect = 0;
	long n_streams = 1, frames = 0, lag = 2, prime = 0;
	double timeout = 120.0, idle = 5.0;
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' }, { "topic", required_argument, 0, 'T' },
		{ "expect", required_argument, 0, 'n' },   { "stamps", required_argument, 0, 's' },
		{ "streams", required_argument, 0, 'S' },  { "frames", required_argument, 0, 'F' },
		{ "lag", required_argument, 0, 'l' },      { "timeout", required_argument, 0, 't' },
		{ "idle", required_argument, 0, 'i' },     { "stats-out", required_argument, 0, 'o' },
		{ "prime", required_argument, 0, 'P' },    { "recv-out", required_argument, 0, 'R' },
		{ 0, 0, 0, 0 },
	};
	int c;
	while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
		switch (c) {
		case 'e': ep = optarg; break;
		case 'T': if (n_topics < 32) topics[n_topics++] = optarg; break;
		case 'n': expect = strtoll(optarg, NULL, 10); break;
		case 's': stamps_path = optarg; break;
		case 'S': n_streams = strtol(optarg, NULL, 10); break;
		case 'F': frames = strtol(optarg, NULL, 10); break;
		case 'l': lag = strtol(optarg, NULL, 10); break;
		case 't': timeout = strtod(optarg, NULL); break;
		case 'i': idle = strtod(optarg, NULL); break;
		case 'o': stats_out = optarg; break;
		case 'P': prime = strtol(optarg, NULL, 10); break;
		case 'R': recv_out = optarg; break;
		default:
			fprintf(stderr, "usage: bench_sub --endpoint EP [--topic P]... [--expect N]\n"
					"       [--stamps FILE --streams S --frames F [--lag 2]] [--timeout S]\n"
					"       [--idle S] [--stats-out FILE] [--prime N] [--recv-out FILE]\n"
					"  --recv-out FILE: with --stamps, the receive time (CLOCK_MONOTONIC s) of\n"
					"  each live frame, as doubles in the stamps' layout (0 = not received)\n"
					"  --prime N: the feeder's N untimed frames per stream come first; \"primed\"\n"
					"  on stderr once the frame messages of all of them are in\n");
			return 2;
		}
	}
	if (!ep || n_streams < 1 || n_streams > MAX_STREAMS || (stamps_path && frames < 1) ||
	    prime < 0)
		return 2;
	size_t S = (size_t)n_streams, F = (size_t)frames;
	/* frame messages the priming inputs complete: seq 0 .. prime-1-lag of each stream */
	unsigned long long primed_at = prime > lag ? (unsigned long long)S * (unsigned long long)(prime - lag) : 0;
	const double *stamps = NULL;
	if (stamps_path) {
		int fd = open(stamps_path, O_RDONLY);
		struct stat st;
		if (fd < 0 || fstat(fd, &st) < 0 || (size_t)st.st_size < S * F * sizeof(double) ||
		    (stamps = mmap(NULL, S * F * sizeof(double), PROT_READ, MAP_SHARED, fd, 0)) ==
			    MAP_FAILED) {
			fprintf(stderr, "bench_sub: %s: cannot map %zu stamps\n", stamps_path, S * F);
			return 1;
		}
		close(fd);
	}
	size_t lat_cap = S * F + 1;
	double *lat = stamps ? malloc(lat_cap * sizeof(double)) : NULL;
	FILE *so = stats_out ? fopen(stats_out, "w") : NULL;
	if ((stamps && !lat) || (stats_out && !so)) {
		fprintf(stderr, "bench_sub: cannot allocate or open %s\n", stats_out ? stats_out : "");
		return 1;
	}
	double *recv = stamps && recv_out ? calloc(S * F, sizeof(double)) : NULL;
	if (recv_out && !recv) {
		fprintf(stderr, "bench_sub: --recv-out needs --stamps (and memory)\n");
		return 1;
	}
	size_t n_lat = 0;
	unsigned long long count[KINDS] = { 0 }, bytes = 0, missed = 0, max_bytes = 0;
	long long last_n[KINDS][MAX_STREAMS];
	for (int k = 0; k < KINDS; k++)
		for (size_t s = 0; s < MAX_STREAMS; s++)
			last_n[k][s] = 0;

	void *ctx = zmq_ctx_new();
	void *sock = zmq_socket(ctx, ZMQ_SUB);
	int zero = 0;
	zmq_setsockopt(sock, ZMQ_RCVHWM, &zero, sizeof(zero));
	if (n_topics == 0)
		zmq_setsockopt(sock, ZMQ_SUBSCRIBE, "", 0);
	for (int i = 0; i < n_topics; i++)
		zmq_setsockopt(sock, ZMQ_SUBSCRIBE, topics[i], strlen(topics[i]));
	if (bench_curve_env(sock) < 0 || zmq_connect(sock, ep) < 0) {
		fprintf(stderr, "bench_sub: connect %s: %s\n", ep, zmq_strerror(zmq_errno()));
		return 1;
	}
	usleep(300000); /* let the subscription reach the publisher */
	fprintf(stderr, "ready\n");
	fflush(stderr);

	double t_start = now_mono(), t_first = 0, t_last_frame = 0, t_last = t_start;
	int rto = 100;
	zmq_setsockopt(sock, ZMQ_RCVTIMEO, &rto, sizeof(rto));
	char topic[256];
	zmq_msg_t body;
	zmq_msg_init(&body);
	int why = 0; /* 0 expect reached, 1 idle, 2 timeout */
	for (;;) {
		int tl = zmq_recv(sock, topic, sizeof(topic) - 1, 0);
		double now = now_mono();
		if (tl < 0) {
			if (zmq_errno() != EAGAIN && zmq_errno() != EINTR)
				break;
			if (now - t_start > timeout) {
				why = 2;
				break;
			}
			if (t_first > 0 && now - t_last > idle) {
				why = 1;
				break;
			}
			continue;
		}
		if (tl > (int)sizeof(topic) - 1)
			tl = (int)sizeof(topic) - 1;
		topic[tl] = 0;
		int more = 0;
		size_t ml = sizeof(more);
		zmq_getsockopt(sock, ZMQ_RCVMORE, &more, &ml);
		if (!more)
			continue;
		if (zmq_msg_recv(&body, sock, 0) < 0)
			break;
		const char *msg = zmq_msg_data(&body);
		size_t len = zmq_msg_size(&body), lim = len < 256 ? len : 256;
		bytes += len;
		if (len > max_bytes)
			max_bytes = len;
		t_last = now;
		size_t dot;
		int k = kind_of(topic, (size_t)tl, &dot);
		count[k]++;
		if (k == 3 && so) {
			fwrite(msg, 1, len, so);
			fputc('\n', so);
		}
		/* stream index: the digits at the end of the topic's stream part */
		long long si = -1;
		if (k <= 2 && dot < (size_t)tl) {
			const char *p = topic + tl;
			while (p > topic + dot + 1 && p[-1] >= '0' && p[-1] <= '9')
				p--;
			if (*p)
				si = strtoll(p, NULL, 10);
		}
		if (si >= 0 && si < MAX_STREAMS) {
			long long n = field_int(msg, lim, "\"n\"");
			if (n > 0) {
				if (last_n[k][si] && n > last_n[k][si] + 1)
					missed += (unsigned long long)(n - last_n[k][si] - 1);
				last_n[k][si] = n;
			}
		}
		if (k == 0) {
			if (t_first == 0)
				t_first = now;
			t_last_frame = now;
			if (primed_at && count[0] == primed_at) {
				fprintf(stderr, "primed\n");
				fflush(stderr);
				t_first = 0; /* the timed part starts now */
			}
			long long seq = field_int(msg, lim, "\"seq\"") - prime;
			if (stamps && si >= 0 && (size_t)si < S && seq + lag >= 0 && (size_t)(seq + lag) < F &&
			    n_lat < lat_cap) {
				double ts = stamps[(size_t)si * F + (size_t)(seq + lag)];
				if (ts > 0)
					lat[n_lat++] = now - ts;
				if (recv)
					recv[(size_t)si * F + (size_t)(seq + lag)] = now;
			}
			if (expect > 0 && (long long)count[0] >= expect)
				break;
		}
	}
	zmq_msg_close(&body);
	double t0 = 0;
	if (stamps)
		for (size_t i = 0; i < S * F; i++)
			if (stamps[i] > 0 && (t0 == 0 || stamps[i] < t0))
				t0 = stamps[i];
	if (lat)
		qsort(lat, n_lat, sizeof(double), cmp_double);
	printf("{\"why\":\"%s\",\"bytes\":%llu,\"max_bytes\":%llu,\"missed\":%llu",
	       why == 0 ? "expect" : why == 1 ? "idle" : "timeout", bytes, max_bytes, missed);
	for (int k = 0; k < KINDS; k++)
		printf(",\"%s\":%llu", KIND_NAME[k], count[k]);
	printf(",\"t_first_frame\":%.9f,\"t_last_frame\":%.9f,\"t_first_send\":%.9f", t_first, t_last_frame, t0);
	printf(",\"lat_n\":%zu", n_lat);
	if (n_lat)
		printf(",\"lat_p50_us\":%.1f,\"lat_p99_us\":%.1f,\"lat_max_us\":%.1f}\n",
		       1e6 * pct(lat, n_lat, 0.5), 1e6 * pct(lat, n_lat, 0.99), 1e6 * lat[n_lat - 1]);
	else
		printf(",\"lat_p50_us\":null,\"lat_p99_us\":null,\"lat_max_us\":null}\n");
	fflush(stdout);
	if (so)
		fclose(so);
	if (recv) {
		FILE *ro = fopen(recv_out, "wb");
		if (!ro || fwrite(recv, sizeof(double), S * F, ro) != S * F)
			fprintf(stderr, "bench_sub: cannot write %s\n", recv_out);
		if (ro)
			fclose(ro);
		free(recv);
	}
	free(lat);
	int linger = 0;
	zmq_setsockopt(sock, ZMQ_LINGER, &linger, sizeof(linger));
	zmq_close(sock);
	zmq_ctx_term(ctx);
	return 0;
}
