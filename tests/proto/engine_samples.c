/* tests/proto/engine_samples.c — real engine output through the encoders, for check_schema.py:
 * a 120 Hz stream of 4 markers (sines + noise, one marker with a short and a long gap, a name
 * that matches no class) is configured from a proto_config (with a marker override), pushed
 * through dsp_engine, and every message is printed as "<schema>\t<topic>\t<json>" (stream,
 * live and settled frames, bands, spectrum, events). Exit 1 if the engine refuses.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto/config.h"
#include "proto/msg.h"

enum { NM = 4 };
static const char *const names[NM] = { "Hips", "RightHand", "RightHandIndex1", "Bone.002" };
static proto_jsonw *w;
static dsp_engine *eng;
static uint64_t n_frame, n_settled, n_bands, n_spec, n_event, n_stream;

/* marker 3 ("Bone.002"): a short gap (filled) at 100..109 and a long one (null) at 300..399 */
static int m_gap(uint64_t i)
{
	return (i >= 100 && i < 110) || (i >= 300 && i < 400);
}

static void emit(const char *schema, const char *topic)
{
	const char *s = proto_jsonw_cstr(w);
	if (!s) {
		fprintf(stderr, "engine_samples: encoder error\n");
		exit(1);
	}
	printf("%s\t%s\t%s\n", schema, topic, s);
	proto_jsonw_reset(w);
}

static void on_frame(void *ud, const dsp_frame_out *f)
{
	char t[PROTO_TOPIC_MAX];
	proto_topic(t, sizeof t, proto_topic_of_tier(f->tier), "s1", NULL);
	proto_msg_frame(w, "s1", f->tier == DSP_TIER_LIVE ? ++n_frame : ++n_settled, f);
	emit("frame", t);
}

static void on_bands(void *ud, const dsp_bands_out *b)
{
	char t[PROTO_TOPIC_MAX];
	proto_topic(t, sizeof t, PROTO_TOPIC_BANDS, "s1", NULL);
	proto_msg_bands(w, "s1", ++n_bands, b);
	emit("bands", t);
}

static void on_spectrum(void *ud, const dsp_spectrum_out *s)
{
	char t[PROTO_TOPIC_MAX];
	proto_topic(t, sizeof t, PROTO_TOPIC_SPECTRUM, "s1", names[s->marker]);
	proto_msg_spectrum(w, "s1", names[s->marker], ++n_spec, s);
	emit("spectrum", t);
}

static void on_event(void *ud, const dsp_event_out *e)
{
	char t[PROTO_TOPIC_MAX];
	proto_topic(t, sizeof t, PROTO_TOPIC_EVENT, "s1", NULL);
	proto_msg_event(w, "s1", ++n_event, proto_event_kind_name(e->kind), (int64_t)e->seq,
			e->marker >= 0 && e->marker < NM ? names[e->marker] : NULL, e->detail);
	emit("event", t);
}

int main(void)
{
	w = proto_jsonw_create(0);
	proto_config cfg;
	proto_config_defaults(&cfg);
	char err[512];
	const char *text = "{\"markers\":{\"Hips\":{\"cutoff_hz\":0.5}},\"settled\":{\"settle\":4},"
			   "\"sdft\":{\"window_s\":1.0,\"bands_every_s\":0.5,\"probes_hz\":[5,7.5]}}";
	if (proto_config_load_string(&cfg, text, "engine_samples", err, sizeof err) < 0) {
		fprintf(stderr, "%s\n", err);
		return 1;
	}
	dsp_engine_sink sink = { NULL, on_frame, on_bands, on_spectrum, on_event };
	eng = dsp_engine_create(120, NM, names, NULL, &cfg.engine, &sink, err, sizeof err);
	if (!eng) {
		fprintf(stderr, "engine_samples: dsp_engine_create: %s\n", err);
		return 1;
	}
	char t[PROTO_TOPIC_MAX];
	proto_topic(t, sizeof t, PROTO_TOPIC_STREAM, "s1", NULL);
	proto_msg_stream(w, "s1", dsp_engine_info_get(eng), "mm", ++n_stream);
	emit("stream", t);
	dsp_engine_want_spectrum(eng, 1, true);
	double pos[3 * NM];
	uint64_t rs = 12345;
	for (uint64_t i = 0; i < 600; i++) {
		double tt = (double)i / 120.0;
		for (int m = 0; m < NM; m++) {
			for (int c = 0; c < 3; c++) {
				rs ^= rs << 13;
				rs ^= rs >> 7;
				rs ^= rs << 17;
				double noise = ((double)(rs >> 11) / 9007199254740992.0 - 0.5) * 0.2;
				pos[3 * m + c] = 100.0 * m + 20.0 * sin(2 * M_PI * (0.3 + 0.7 * m) * tt + c) +
						 noise;
			}
		}
		if (m_gap(i))
			pos[9] = pos[10] = pos[11] = NAN;
		if (i == 200) /* one coordinate missing: the marker is missing */
			pos[4] = NAN;
		if (dsp_engine_push(eng, i, tt, pos) < 0) {
			fprintf(stderr, "engine_samples: push %llu failed\n", (unsigned long long)i);
			return 1;
		}
	}
	dsp_engine_finish(eng);
	dsp_engine_destroy(&eng);
	proto_config_free(&cfg);
	proto_jsonw_destroy(&w);
	fprintf(stderr, "engine_samples: %llu live, %llu settled, %llu bands, %llu spectrum, %llu "
		"events\n", (unsigned long long)n_frame, (unsigned long long)n_settled,
		(unsigned long long)n_bands, (unsigned long long)n_spec, (unsigned long long)n_event);
	return n_frame && n_settled && n_bands && n_spec && n_event ? 0 : 1;
}
