/* bench/proto/bench_encode.c — encoding speed: proto_jsonw_fmt_double against snprintf("%.17g")
 * (what jansson does per real) and snprintf("%.12g"), and a whole live frame message (60 markers,
 * raw on) by proto_msg_frame against building the same message with jansson and json_dumps.
 * Also: a 60-marker ingest frame, lossless encode (feeder side) and parse + decode (daemon side).
 * Prints ns per number, us per message and MB/s; no assertions (run with meson test --benchmark).
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "proto/decode.h"
#include "proto/fastframe.h"
#include "proto/msg.h"

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t rs = 88172645463325252ull;
static double urand(void)
{
	rs ^= rs << 13;
	rs ^= rs >> 7;
	rs ^= rs << 17;
	return (double)(rs >> 11) / 9007199254740992.0;
}

enum { NV = 1000000, NM = 60, NMSG = 20000 };

static json_t *xyz_json(const double *p, size_t n)
{
	json_t *a = json_array();
	for (size_t i = 0; i < n; i++) {
		json_t *m = json_array();
		for (int c = 0; c < 3; c++)
			json_array_append_new(m, json_real(p[3 * i + c]));
		json_array_append_new(a, m);
	}
	return a;
}

static json_t *num_json(const double *v, size_t n)
{
	json_t *a = json_array();
	for (size_t i = 0; i < n; i++)
		json_array_append_new(a, json_real(v[i]));
	return a;
}

int main(void)
{
	double *v = malloc(NV * sizeof *v);
	if (!v)
		return 1;
	for (size_t i = 0; i < NV; i++) /* mm positions and speeds: typical magnitudes */
		v[i] = (urand() - 0.5) * 4000.0 * pow(10.0, -3.0 * urand());
	char buf[64];
	size_t sink = 0;

	double t0 = now_s();
	for (size_t i = 0; i < NV; i++)
		sink += proto_jsonw_fmt_double(v[i], buf);
	double t_fast = now_s() - t0;
	t0 = now_s();
	for (size_t i = 0; i < NV; i++)
		sink += (size_t)snprintf(buf, sizeof buf, "%.17g", v[i]);
	double t_17g = now_s() - t0;
	t0 = now_s();
	for (size_t i = 0; i < NV; i++)
		sink += (size_t)snprintf(buf, sizeof buf, "%.12g", v[i]);
	double t_12g = now_s() - t0;
	printf("doubles (%d): proto_jsonw_fmt_double %.1f ns, snprintf %%.17g %.1f ns (x%.1f), "
	       "snprintf %%.12g %.1f ns (x%.1f)\n", NV, 1e9 * t_fast / NV, 1e9 * t_17g / NV,
	       t_17g / t_fast, 1e9 * t_12g / NV, t_12g / t_fast);

	static double pos[3 * NM], speed[NM], accel[NM];
	static unsigned char filled[NM];
	for (int i = 0; i < 3 * NM; i++)
		pos[i] = (urand() - 0.5) * 2000.0;
	for (int i = 0; i < NM; i++) {
		speed[i] = urand() * 500.0;
		accel[i] = (urand() - 0.5) * 1e4;
	}
	dsp_frame_out f = { .tier = DSP_TIER_LIVE, .seq = 1, .t = 0.5, .n_markers = NM, .pos = pos,
			    .speed = speed, .accel = accel, .filled = filled, .raw = pos,
			    .raw_speed = speed, .raw_accel = accel };
	proto_jsonw *w = proto_jsonw_create(0);
	size_t bytes = 0;
	t0 = now_s();
	for (int k = 0; k < NMSG; k++) {
		proto_jsonw_reset(w);
		f.seq = (uint64_t)k;
		proto_msg_frame(w, "s1", (uint64_t)k, &f);
		bytes += w->len;
	}
	double t_msg = now_s() - t0;
	size_t jbytes = 0;
	t0 = now_s();
	for (int k = 0; k < NMSG / 10; k++) {
		json_t *o = json_object();
		json_object_set_new(o, "v", json_integer(1));
		json_object_set_new(o, "type", json_string("frame"));
		json_object_set_new(o, "stream", json_string("s1"));
		json_object_set_new(o, "tier", json_string("live"));
		json_object_set_new(o, "n", json_integer(k));
		json_object_set_new(o, "seq", json_integer(k));
		json_object_set_new(o, "t", json_real(0.5));
		json_object_set_new(o, "pos", xyz_json(pos, NM));
		json_object_set_new(o, "speed", num_json(speed, NM));
		json_object_set_new(o, "accel", num_json(accel, NM));
		json_t *fl = json_array();
		for (int i = 0; i < NM; i++)
			json_array_append_new(fl, json_boolean(filled[i]));
		json_object_set_new(o, "filled", fl);
		json_object_set_new(o, "raw", xyz_json(pos, NM));
		json_object_set_new(o, "raw_speed", num_json(speed, NM));
		json_object_set_new(o, "raw_accel", num_json(accel, NM));
		char *s = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER);
		jbytes += s ? strlen(s) : 0;
		free(s);
		json_decref(o);
	}
	double t_jan = now_s() - t0;
	double us_fast = 1e6 * t_msg / NMSG, us_jan = 1e6 * t_jan / (NMSG / 10);
	printf("frame message (%d markers, raw on, %zu bytes): proto_msg_frame %.2f us (%.0f MB/s, "
	       "%.0f msg/s), jansson build+dumps %.2f us (%zu bytes, x%.1f)\n", NM, w->len, us_fast,
	       (double)bytes / t_msg / 1e6, NMSG / t_msg, us_jan, jbytes / (NMSG / 10),
	       us_jan / us_fast);

	/* ingest: feeder encode (lossless numbers) and jansson parse + proto_ingest_frame_decode */
	enum { NIN = 5000 };
	double back[3 * NM];
	t0 = now_s();
	for (int k = 0; k < NIN; k++) {
		proto_jsonw_reset(w);
		proto_msg_ingest_frame(w, "s1", (uint64_t)k, k / 120.0, NM, pos);
	}
	double t_ienc = now_s() - t0;
	size_t ilen = w->len;
	/* the same with file-like positions (6 decimals, as HTR/TRC/CSV hold them) */
	static double fpos[3 * NM];
	for (int i = 0; i < 3 * NM; i++) {
		char b[64];
		snprintf(b, sizeof b, "%.6f", pos[i]);
		fpos[i] = strtod(b, NULL);
	}
	t0 = now_s();
	for (int k = 0; k < NIN; k++) {
		proto_jsonw_reset(w);
		proto_msg_ingest_frame(w, "s1", (uint64_t)k, k / 120.0, NM, fpos);
	}
	double t_ienc6 = now_s() - t0;
	proto_jsonw_reset(w);
	proto_msg_ingest_frame(w, "s1", 0, 0, NM, pos);
	t0 = now_s();
	int bad = 0;
	for (int k = 0; k < NIN; k++) {
		char stream[PROTO_STREAM_NAME_MAX], err[256];
		proto_ingest_type ty;
		json_t *j = proto_ingest_parse(w->data, w->len, 0, &ty, stream, err, sizeof err);
		uint64_t seq;
		double t;
		bad += !j || proto_ingest_frame_decode(j, NM, 1.0, &seq, &t, back, err, sizeof err) != 0;
		json_decref(j);
	}
	double t_idec = now_s() - t0;
	/* the daemon's hot path for the same message: proto_fastframe_scan (best of 5 rounds) */
	double t_scan = 1e30;
	for (int r = 0; r < 5; r++) {
		t0 = now_s();
		for (int k = 0; k < NIN; k++) {
			char stream[PROTO_STREAM_NAME_MAX];
			uint64_t seq;
			double t;
			size_t np;
			bad += !proto_fastframe_scan(w->data, w->len, stream, &seq, &t, back, NM, &np);
			sink += (size_t)(back[k % (3 * NM)] > 0);
		}
		t_scan = fmin(t_scan, now_s() - t0);
	}
	printf("ingest frame (%d markers, %zu bytes): encode lossless %.2f us (17-digit random "
	       "values), %.2f us (6-decimal file values), parse+decode %.2f us (%.0f frames/s), "
	       "fast scan (mocapd) %.2f us (%.0f frames/s)%s\n",
	       NM, ilen, 1e6 * t_ienc / NIN, 1e6 * t_ienc6 / NIN, 1e6 * t_idec / NIN, NIN / t_idec,
	       1e6 * t_scan / NIN, NIN / t_scan, bad ? " DECODE ERRORS" : "");
	proto_jsonw_destroy(&w);
	free(v);
	return sink == 0; /* keeps the loops */
}
