/* bench/daemon/relay.c — the relay baseline of the live benchmarks: PULL -> parse -> encode -> PUB
 * with no DSP, on the daemon's own code: proto/fastframe.h for well-formed frames with
 * proto/decode.h (jansson parse + validation) for everything else, exactly as mocapd's I/O thread and proto/msg.h encoders (as mocapd's workers). Per input frame of seq k >= 2 it
 * publishes frame.<s> and settled.<s> for instant k-2 (positions as received, raw = the same in
 * the live one only, speed/accel by central differences over a 3-frame ring, filled all false)
 * and, every
 * round(0.1 * rate) frames, bands.<s> (RMS fields filled from positions). One thread, no queues.
 */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <zmq.h>

#include "proto/decode.h"
#include "proto/fastframe.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

#define MAX_STREAMS 256

typedef struct rstream {
	char name[PROTO_STREAM_NAME_MAX];
	size_t m;
	double rate;
	size_t bands_every;
	uint64_t n_frame, n_settled, n_bands, frames;
	char t_frame[PROTO_TOPIC_MAX], t_settled[PROTO_TOPIC_MAX], t_bands[PROTO_TOPIC_MAX];
	double *ring;       /* 3 frames x 3m positions */
	double ring_t[3];
	uint64_t ring_seq[3];
	double *speed, *accel, *sp_prev; /* m each; sp_prev = speed of the previous instant */
	unsigned char *filled;
	double *zeros;      /* 3m, the bands fields */
} rstream;

static volatile sig_atomic_t quit;
static void on_sig(int s)
{
	(void)s;
	quit = 1;
}

static double now_mono(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void rstream_free(rstream **p)
{
	if (!*p)
		return;
	free((*p)->ring);
	free((*p)->speed);
	free((*p)->accel);
	free((*p)->sp_prev);
	free((*p)->filled);
	free((*p)->zeros);
	free(*p);
	*p = NULL;
}

static rstream *rstream_new(const char *name, const proto_stream_desc *m)
{
	rstream *s = calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	snprintf(s->name, sizeof(s->name), "%s", name);
	s->m = m->n_markers;
	s->rate = m->rate;
	s->bands_every = (size_t)fmax(1.0, round(0.1 * m->rate));
	s->ring = calloc(9 * s->m, sizeof(double));
	s->speed = calloc(s->m, sizeof(double));
	s->accel = calloc(s->m, sizeof(double));
	s->sp_prev = calloc(s->m, sizeof(double));
	s->filled = calloc(s->m, 1);
	s->zeros = calloc(3 * s->m, sizeof(double));
	if (!s->ring || !s->speed || !s->accel || !s->sp_prev || !s->filled || !s->zeros) {
		rstream_free(&s);
		return NULL;
	}
	proto_topic(s->t_frame, PROTO_TOPIC_MAX, PROTO_TOPIC_FRAME, s->name, NULL);
	proto_topic(s->t_settled, PROTO_TOPIC_MAX, PROTO_TOPIC_SETTLED, s->name, NULL);
	proto_topic(s->t_bands, PROTO_TOPIC_MAX, PROTO_TOPIC_BANDS, s->name, NULL);
	return s;
}

static void pub(void *sock, const char *topic, proto_jsonw *w)
{
	zmq_send(sock, topic, strlen(topic), ZMQ_SNDMORE);
	zmq_send(sock, w->data, w->len, 0);
	proto_jsonw_reset(w);
}

static void on_frame(void *sock, proto_jsonw *w, rstream *s, uint64_t seq, double t,
		     const double *pos)
{
	size_t slot = s->frames % 3, M = s->m;
	memcpy(s->ring + slot * 3 * M, pos, 3 * M * sizeof(double));
	s->ring_t[slot] = t;
	s->ring_seq[slot] = seq;
	s->frames++;
	if (s->frames < 3)
		return;
	const double *newest = s->ring + slot * 3 * M;
	size_t mid_slot = (s->frames - 2) % 3;
	const double *mid = s->ring + mid_slot * 3 * M;
	const double *old = s->ring + ((s->frames - 3) % 3) * 3 * M;
	for (size_t i = 0; i < M; i++) {
		double dx = newest[3 * i] - old[3 * i], dy = newest[3 * i + 1] - old[3 * i + 1],
		       dz = newest[3 * i + 2] - old[3 * i + 2];
		double sp = sqrt(dx * dx + dy * dy + dz * dz) * 0.5 * s->rate;
		s->accel[i] = (sp - s->sp_prev[i]) * s->rate;
		s->sp_prev[i] = s->speed[i];
		s->speed[i] = sp;
	}
	dsp_frame_out f = { DSP_TIER_LIVE, s->ring_seq[mid_slot], s->ring_t[mid_slot], M, mid,
			    s->speed, s->accel, s->filled, mid, s->speed, s->accel };
	proto_msg_frame(w, s->name, ++s->n_frame, &f);
	pub(sock, s->t_frame, w);
	f.tier = DSP_TIER_SETTLED; /* as mocapd: the settled tier carries no raw fields */
	f.raw = f.raw_speed = f.raw_accel = NULL;
	proto_msg_frame(w, s->name, ++s->n_settled, &f);
	pub(sock, s->t_settled, w);
	if (s->frames % s->bands_every == 0) {
		for (size_t i = 0; i < 3 * M; i++)
			s->zeros[i] = fabs(newest[i]) * 1e-3;
		double hz = 5.0;
		dsp_bands_out b = { seq, t, M, s->zeros, s->zeros, s->zeros, 1, &hz, s->zeros };
		proto_msg_bands(w, s->name, ++s->n_bands, &b);
		pub(sock, s->t_bands, w);
	}
}

int main(int argc, char **argv)
{
	const char *ingest = NULL, *publish = NULL;
	static const struct option lo[] = {
		{ "ingest", required_argument, 0, 'i' },
		{ "publish", required_argument, 0, 'p' },
		{ 0, 0, 0, 0 },
	};
	int c;
	while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
		if (c == 'i')
			ingest = optarg;
		else if (c == 'p')
			publish = optarg;
		else
			return 2;
	}
	if (!ingest || !publish) {
		fprintf(stderr, "usage: bench_relay --ingest EP --publish EP (SIGTERM stops it)\n");
		return 2;
	}
	signal(SIGTERM, on_sig);
	signal(SIGINT, on_sig);
	void *ctx = zmq_ctx_new();
	void *in = zmq_socket(ctx, ZMQ_PULL), *out = zmq_socket(ctx, ZMQ_PUB);
	int hwm = 100000, zero = 0, rto = 200;
	zmq_setsockopt(out, ZMQ_SNDHWM, &hwm, sizeof(hwm)); /* as mocapd's XPUB */
	zmq_setsockopt(out, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(in, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(in, ZMQ_RCVTIMEO, &rto, sizeof(rto));
	if (zmq_bind(in, ingest) < 0 || zmq_bind(out, publish) < 0) {
		fprintf(stderr, "bench_relay: bind: %s\n", zmq_strerror(zmq_errno()));
		return 1;
	}
	proto_jsonw *w = proto_jsonw_create(1 << 16);
	rstream *streams[MAX_STREAMS];
	size_t n_streams = 0;
	unsigned long long frames = 0, rejected = 0;
	zmq_msg_t msg;
	zmq_msg_init(&msg);
	char reason[512], name[PROTO_STREAM_NAME_MAX];
	double *pos = malloc(3 * 1024 * sizeof(double));
	double t_decode = 0, t_encode = 0; /* seconds spent per stage, over frame messages */
	while (!quit && w && pos) {
		if (zmq_msg_recv(&msg, in, 0) < 0)
			continue;
		double t0 = now_mono();
		{
			uint64_t fseq;
			double ft;
			size_t fn;
			if (proto_fastframe_scan(zmq_msg_data(&msg), zmq_msg_size(&msg), name, &fseq, &ft, pos,
						 1024, &fn)) {
				rstream *fs = NULL;
				for (size_t i = 0; i < n_streams; i++)
					if (strcmp(streams[i]->name, name) == 0)
						fs = streams[i];
				if (fs && fn == fs->m) {
					double t1 = now_mono();
					on_frame(out, w, fs, fseq, ft, pos);
					frames++;
					t_decode += t1 - t0;
					t_encode += now_mono() - t1;
					continue;
				}
			}
		}
		proto_ingest_type type;
		json_t *j = proto_ingest_parse(zmq_msg_data(&msg), zmq_msg_size(&msg), 1u << 20, &type, name,
					       reason, sizeof(reason));
		if (!j) {
			rejected++;
			continue;
		}
		rstream *s = NULL;
		for (size_t i = 0; i < n_streams; i++)
			if (strcmp(streams[i]->name, name) == 0)
				s = streams[i];
		if (type == PROTO_INGEST_STREAM && !s && n_streams < MAX_STREAMS) {
			proto_stream_desc *d = proto_stream_desc_decode(j, 1024, reason, sizeof(reason));
			if (d && (s = rstream_new(name, d)))
				streams[n_streams++] = s;
			proto_stream_desc_destroy(&d);
		} else if (type == PROTO_INGEST_FRAME && s) {
			uint64_t seq;
			double t;
			if (proto_ingest_frame_decode(j, s->m, 1.0, &seq, &t, pos, reason, sizeof(reason)) == 0) {
				double t1 = now_mono();
				on_frame(out, w, s, seq, t, pos);
				frames++;
				t_decode += t1 - t0;
				t_encode += now_mono() - t1;
			} else {
				rejected++;
			}
		} else if (type != PROTO_INGEST_END) {
			rejected++;
		}
		json_decref(j);
	}
	free(pos);
	zmq_msg_close(&msg);
	fprintf(stderr, "bench_relay: %llu frames, %llu rejected; per frame: decode %.1f us, "
		"encode+publish %.1f us\n", frames, rejected, frames ? 1e6 * t_decode / (double)frames : 0.0,
		frames ? 1e6 * t_encode / (double)frames : 0.0);
	for (size_t i = 0; i < n_streams; i++)
		rstream_free(&streams[i]);
	proto_jsonw_destroy(&w);
	zmq_close(in);
	zmq_close(out);
	zmq_ctx_term(ctx);
	return 0;
}
