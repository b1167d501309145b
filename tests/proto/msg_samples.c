/* tests/proto/msg_samples.c — prints one sample of every message kind, one per line as
 * "<schema name>\t<topic>\t<json>", for check_schema.py (validation against proto/schema/).
 * Inputs are hand-made engine output structs covering NaN/null cases, raw on and off,
 * several probes, and the optional fields of events and ingest messages.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "proto/config.h"
#include "proto/msg.h"

static proto_jsonw *w;

static void emit(const char *schema, const char *topic)
{
	const char *s = proto_jsonw_cstr(w);
	if (!s) {
		fprintf(stderr, "msg_samples: encoder error %d\n", proto_jsonw_error(w));
		exit(1);
	}
	printf("%s\t%s\t%s\n", schema, topic, s);
	proto_jsonw_reset(w);
}

int main(void)
{
	w = proto_jsonw_create(0);
	if (!w)
		return 1;
	char topic[PROTO_TOPIC_MAX];
	const char *const markers[3] = { "Hips", "RightHand", "M3" };
	const char *const classes[3] = { "hips", "wrist", "other" };
	const double cutoff[3] = { 0.25, 2.0, 2.0 };
	const double delay[3] = { 0.9, 0.11, 0.11 };
	const double s3cut[3] = { 0.2005618364, 1.60500913, 1.60500913 };
	const double probes[2] = { 5.0, 8.0 };
	dsp_engine_info info = {
		.rate = 120, .n_markers = 3, .markers = markers, .classes = classes,
		.cutoff_hz = cutoff, .delay_s = delay, .settled_cutoff_hz = s3cut, .order = 2,
		.settle_frames = 865,
		.block_frames = 32, .window_n = 480, .window = DSP_WINDOW_HANN,
		.noise_floor_hz = 12, .bands_every = 12, .n_probes = 2, .probes_hz = probes,
		.max_gap_frames = 30,
	};
	proto_topic(topic, sizeof topic, PROTO_TOPIC_STREAM, "s1", NULL);
	proto_msg_stream(w, "s1", &info, "mm", 1);
	emit("stream", topic);
	info.window = DSP_WINDOW_RECT;
	info.n_probes = 0;
	proto_msg_stream(w, "s1", &info, NULL, 2);
	emit("stream", topic);

	const double pos[9] = { 1.5, -2.25, 1000.125, 3, 4, 5, NAN, 1, 2 };
	const double speed[3] = { 12.5, NAN, 0 };
	const double accel[3] = { -3.5e-7, 1e20, NAN };
	const unsigned char filled[3] = { 0, 1, 0 };
	dsp_frame_out f = {
		.tier = DSP_TIER_LIVE, .seq = 15, .t = 0.125, .n_markers = 3, .pos = pos,
		.speed = speed, .accel = accel, .filled = filled, .raw = pos, .raw_speed = speed,
		.raw_accel = accel,
	};
	proto_topic(topic, sizeof topic, proto_topic_of_tier(f.tier), "s1", NULL);
	proto_msg_frame(w, "s1", 17, &f);
	emit("frame", topic);
	f.tier = DSP_TIER_SETTLED;
	f.raw = f.raw_speed = f.raw_accel = NULL;
	f.t = NAN;
	proto_topic(topic, sizeof topic, proto_topic_of_tier(f.tier), "s1", NULL);
	proto_msg_frame(w, "s1", 2, &f);
	emit("frame", topic);

	const double r1[9] = { 1, 2, 3, NAN, NAN, NAN, 0.5, NAN, 0.25 };
	const double amp[18] = { 0.1, 0.2, 0.3, NAN, NAN, NAN, 0, 0, 0,
				 1e-9, 2e-9, 3e-9, 4, 5, 6, NAN, NAN, NAN };
	dsp_bands_out b = {
		.seq = 479, .t = 3.99, .n_markers = 3, .region1 = r1, .region2 = r1, .region3 = r1,
		.n_probes = 2, .probe_hz = probes, .probe_amp = amp,
	};
	proto_topic(topic, sizeof topic, PROTO_TOPIC_BANDS, "s1", NULL);
	proto_msg_bands(w, "s1", 3, &b);
	emit("bands", topic);

	double spec[3 * 5];
	for (int i = 0; i < 15; i++)
		spec[i] = i * 0.5;
	spec[4] = NAN;
	dsp_spectrum_out s = { .seq = 479, .t = 3.99, .marker = 1, .n_bins = 5, .df = 0.25,
			       .amp = spec };
	proto_topic(topic, sizeof topic, PROTO_TOPIC_SPECTRUM, "s1", markers[1]);
	proto_msg_spectrum(w, "s1", markers[1], 1, &s);
	emit("spectrum", topic);

	proto_topic(topic, sizeof topic, PROTO_TOPIC_EVENT, "s1", NULL);
	for (int k = DSP_EVENT_START; k <= DSP_EVENT_UNKNOWN_CLASS; k++) {
		proto_msg_event(w, "s1", (uint64_t)k + 1, proto_event_kind_name((dsp_event_kind)k),
				k == DSP_EVENT_START ? -1 : 40 + k, k == DSP_EVENT_GAP ? "M3" : NULL,
				k == DSP_EVENT_END ? NULL : "detail \"quoted\"\n");
		emit("event", topic);
	}
	proto_msg_event(w, "s1", 9, "rejected", -1, NULL, "pos[2]: expected [x,y,z] or null");
	emit("event", topic);

	static const char *const spec1[1] = { "RWRA" };
	proto_stats_stream st[2] = {
		{ .stream = "s1", .frames_in = 100, .frames_out = 98, .rejected = 1, .filled = 3,
		  .missing_seq = 2, .n_spectrum = 1, .spectrum = spec1, .latency_p50_ms = 0.25,
		  .latency_p99_ms = 1.5 },
		{ .stream = "s2", .latency_p50_ms = NAN, .latency_p99_ms = NAN },
	};
	proto_topic(topic, sizeof topic, PROTO_TOPIC_STATS, NULL, NULL);
	proto_msg_stats(w, 5, 12.0, st, 2);
	emit("stats", topic);
	proto_msg_stats(w, 6, 13.0, NULL, 0);
	emit("stats", topic);

	const int parents[3] = { -1, 0, 0 };
	const char *const hint[3] = { NULL, "wrist", NULL };
	proto_msg_ingest_stream(w, "s1", 120, "mm", 3, markers, hint, parents);
	emit("ingest_stream", "-");
	proto_msg_ingest_stream(w, "s1", 59.94, "mm", 3, markers, NULL, NULL);
	emit("ingest_stream", "-");
	proto_msg_ingest_frame(w, "s1", 0, 0.0, 3, pos);
	emit("ingest_frame", "-");
	proto_msg_ingest_frame(w, "s1", 1, NAN, 3, pos);
	emit("ingest_frame", "-");
	proto_msg_ingest_end(w, "s1");
	emit("ingest_end", "-");

	/* the effective default config, for the config schema */
	proto_config cfg;
	proto_config_defaults(&cfg);
	proto_config_dump(&cfg, w);
	emit("config", "-");
	proto_config_free(&cfg);
	proto_jsonw_destroy(&w);
	return 0;
}
