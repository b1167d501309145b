/* tests/proto/test_msg.c — message encoders: exact text of a frame (live with raw, settled
 * without), null rules (NaN -> null; any NaN coordinate -> the marker's [x,y,z] is null; bands
 * null only when all three are NaN), field values read back through jansson (numbers within
 * 5e-12 relative), topics (incl. the too-long and bad-argument errors), event kind names, NDJSON
 * lines, and no reallocation of the buffer once warm.
 */
#include <errno.h>
#include <jansson.h>
#include <string.h>

#include "proto/msg.h"
#include "testutil.h"

static json_t *parse(proto_jsonw *w)
{
	json_error_t je;
	const char *s = proto_jsonw_cstr(w);
	json_t *j = s ? json_loads(s, 0, &je) : NULL;
	CHECK(j != NULL, "jansson cannot parse: %s\n%s", s ? je.text : "(encoder error)", s);
	return j;
}

static void test_frame(void)
{
	proto_jsonw *w = proto_jsonw_create(16);
	const double pos[9] = { 1.5, -2.25, 1000.125, 3, NAN, 5, 7, 8, 9 };
	const double speed[3] = { 12.5, NAN, 0.1 };
	const double accel[3] = { -3.5e-7, 1e20, -0.0 };
	const unsigned char filled[3] = { 0, 1, 0 };
	dsp_frame_out f = {
		.tier = DSP_TIER_LIVE, .seq = 15, .t = 0.125, .n_markers = 3, .pos = pos,
		.speed = speed, .accel = accel, .filled = filled, .raw = pos, .raw_speed = speed,
		.raw_accel = accel,
	};
	CHECK(proto_msg_frame(w, "s1", 17, &f) == 0, "encode");
	const char *want =
		"{\"v\":1,\"type\":\"frame\",\"stream\":\"s1\",\"tier\":\"live\",\"n\":17,\"seq\":15,"
		"\"t\":0.125,\"pos\":[[1.5,-2.25,1000.125],null,[7,8,9]],\"speed\":[12.5,null,0.1],"
		"\"accel\":[-3.5e-7,1e+20,0],\"filled\":[false,true,false],"
		"\"raw\":[[1.5,-2.25,1000.125],null,[7,8,9]],\"raw_speed\":[12.5,null,0.1],"
		"\"raw_accel\":[-3.5e-7,1e+20,0]}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "live frame:\n got %s\nwant %s", w->data, want);

	proto_jsonw_reset(w);
	f.tier = DSP_TIER_SETTLED;
	f.raw = NULL;
	f.raw_speed = NULL;
	f.raw_accel = NULL;
	f.t = NAN;
	proto_msg_frame(w, "s1", 2, &f);
	want = "{\"v\":1,\"type\":\"frame\",\"stream\":\"s1\",\"tier\":\"settled\",\"n\":2,\"seq\":15,"
	       "\"t\":null,\"pos\":[[1.5,-2.25,1000.125],null,[7,8,9]],\"speed\":[12.5,null,0.1],"
	       "\"accel\":[-3.5e-7,1e+20,0],\"filled\":[false,true,false]}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "settled frame:\n got %s\nwant %s", w->data,
	      want);

	/* a big frame: values read back, and no reallocation once warm */
	enum { NM = 300 };
	static double bp[3 * NM], bs[NM], ba[NM];
	static unsigned char bf[NM];
	for (int i = 0; i < 3 * NM; i++)
		bp[i] = sin(i * 0.37) * 1234.56789 + i;
	for (int i = 0; i < NM; i++) {
		bs[i] = cos(i * 0.11) * 100;
		ba[i] = sin(i * 0.05) * 1e4;
		bf[i] = (unsigned char)(i % 7 == 0);
	}
	dsp_frame_out g = { .tier = DSP_TIER_LIVE, .seq = 123456789012ull, .t = 1028.8, .n_markers = NM,
			    .pos = bp, .speed = bs, .accel = ba, .filled = bf, .raw = bp,
			    .raw_speed = bs, .raw_accel = ba };
	char *data = NULL;
	size_t cap = 0;
	for (int k = 0; k < 50; k++) {
		proto_jsonw_reset(w);
		proto_msg_frame(w, "s1", (uint64_t)k, &g);
		if (k == 0) {
			data = w->data;
			cap = w->cap;
		}
	}
	CHECK(w->data == data && w->cap == cap, "reallocated after the first message");
	json_t *j = parse(w);
	double worst = 0;
	int bad = 0;
	if (j) {
		CHECK(json_integer_value(json_object_get(j, "seq")) == 123456789012ll, "seq exact");
		json_t *jp = json_object_get(j, "pos");
		json_t *jr = json_object_get(j, "raw_accel");
		for (int i = 0; i < NM; i++) {
			for (int c = 0; c < 3; c++) {
				double got = json_number_value(json_array_get(json_array_get(jp, i), c));
				double rel = fabs(got - bp[3 * i + c]) / fabs(bp[3 * i + c]);
				worst = rel > worst ? rel : worst;
			}
			double ga = json_number_value(json_array_get(jr, i));
			if (ba[i] != 0) {
				double rel = fabs(ga - ba[i]) / fabs(ba[i]);
				worst = rel > worst ? rel : worst;
			}
			bad += json_is_true(json_array_get(json_object_get(j, "filled"), i)) != bf[i];
		}
	}
	CHECK(worst <= 5e-12, "read-back relative error %.3g > 5e-12", worst);
	CHECK(bad == 0, "%d filled flags differ", bad);
	fprintf(stderr, "frame of %d markers: %zu bytes, read-back worst relative error %.3g\n", NM,
		w->len, worst);
	json_decref(j);
	proto_jsonw_destroy(&w);
}

static void test_bands_spectrum(void)
{
	proto_jsonw *w = proto_jsonw_create(0);
	const double r1[6] = { 1, 2, 3, NAN, NAN, NAN };
	const double r2[6] = { 0.5, NAN, 0.25, 1e-3, 2e-3, 3e-3 };
	const double hz[1] = { 5.0 };
	const double amp[6] = { 0.1, 0.2, 0.3, NAN, NAN, NAN };
	dsp_bands_out b = { .seq = 479, .t = 3.99, .n_markers = 2, .region1 = r1, .region2 = r2,
			    .region3 = r1, .n_probes = 1, .probe_hz = hz, .probe_amp = amp };
	proto_msg_bands(w, "s1", 3, &b);
	const char *want =
		"{\"v\":1,\"type\":\"bands\",\"stream\":\"s1\",\"n\":3,\"seq\":479,\"t\":3.99,"
		"\"region1\":[[1,2,3],null],\"region2\":[[0.5,null,0.25],[0.001,0.002,0.003]],"
		"\"region3\":[[1,2,3],null],\"probes\":[{\"hz\":5,\"amp\":[[0.1,0.2,0.3],null]}]}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "bands:\n got %s\nwant %s", w->data, want);

	proto_jsonw_reset(w);
	const double sp[6] = { 0, 1, 2, 3, 4, 5 };
	dsp_spectrum_out s = { .seq = 9, .t = 0.075, .marker = 0, .n_bins = 2, .df = 0.25, .amp = sp };
	proto_msg_spectrum(w, "s1", "RWRA", 4, &s);
	want = "{\"v\":1,\"type\":\"spectrum\",\"stream\":\"s1\",\"marker\":\"RWRA\",\"n\":4,\"seq\":9,"
	       "\"t\":0.075,\"df\":0.25,\"amp\":{\"x\":[0,1],\"y\":[2,3],\"z\":[4,5]}}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "spectrum:\n got %s\nwant %s", w->data, want);
	proto_jsonw_destroy(&w);
}

static void test_stream_event(void)
{
	proto_jsonw *w = proto_jsonw_create(0);
	const char *const markers[2] = { "Hips", "RWRA" };
	const char *const classes[2] = { "hips", "wrist" };
	const double fc[2] = { 0.25, 2 }, delay[2] = { 0.9003163161571, 0.1125395395196 };
	const double s3[2] = { 0.2005618364, 1.60500913 };
	const double probes[1] = { 5 };
	dsp_engine_info info = { .rate = 120, .n_markers = 2, .markers = markers, .classes = classes,
				 .cutoff_hz = fc, .delay_s = delay, .settled_cutoff_hz = s3,
				 .order = 2, .settle_frames = 865,
				 .block_frames = 32, .window_n = 480, .window = DSP_WINDOW_HANN,
				 .noise_floor_hz = 12, .bands_every = 12, .n_probes = 1,
				 .probes_hz = probes, .max_gap_frames = 30 };
	proto_msg_stream(w, "s1", &info, "mm", 0);
	const char *want =
		"{\"v\":1,\"type\":\"stream\",\"stream\":\"s1\",\"n\":0,\"rate\":120,\"units\":\"mm\","
		"\"markers\":[\"Hips\",\"RWRA\"],\"classes\":[\"hips\",\"wrist\"],\"cutoff_hz\":[0.25,2],"
		"\"order\":2,\"delay_s\":[0.900316316157,0.11253953952],"
		"\"settled_cutoff_hz\":[0.2005618364,1.60500913],\"settle_frames\":865,"
		"\"block_frames\":32,\"latency_frames\":[865,896],\"window\":{\"n\":480,\"kind\":\"hann\"},"
		"\"noise_floor_hz\":12,\"bands_every\":12,\"probes_hz\":[5],\"max_gap_frames\":30}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "stream:\n got %s\nwant %s", w->data, want);

	proto_jsonw_reset(w);
	proto_msg_event(w, "s1", 7, proto_event_kind_name(DSP_EVENT_GAP), 42, "RWRA", "gap > 0.25 s");
	want = "{\"v\":1,\"type\":\"event\",\"stream\":\"s1\",\"n\":7,\"kind\":\"gap\",\"seq\":42,"
	       "\"marker\":\"RWRA\",\"detail\":\"gap > 0.25 s\"}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "event:\n got %s\nwant %s", w->data, want);
	proto_jsonw_reset(w);
	proto_msg_event(w, "s1", 8, "rejected", -1, NULL, NULL);
	want = "{\"v\":1,\"type\":\"event\",\"stream\":\"s1\",\"n\":8,\"kind\":\"rejected\",\"seq\":null,"
	       "\"marker\":null,\"detail\":\"\"}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "event:\n got %s\nwant %s", w->data, want);

	static const char *const names[] = { "start", "end", "gap", "filled", "reset",
					     "unknown_class" };
	for (int k = 0; k < 6; k++)
		CHECK(strcmp(proto_event_kind_name((dsp_event_kind)k), names[k]) == 0,
		      "kind %d -> %s", k, proto_event_kind_name((dsp_event_kind)k));
	CHECK(strcmp(proto_event_kind_name((dsp_event_kind)99), "unknown") == 0, "kind 99");

	/* ingest frame: lossless numbers */
	proto_jsonw_reset(w);
	const double p[6] = { 0.1, 1.0 / 3.0, -1e-300, NAN, 0, 0 };
	proto_msg_ingest_frame(w, "s1", 3, 0.025, 2, p);
	want = "{\"v\":1,\"type\":\"frame\",\"stream\":\"s1\",\"seq\":3,\"t\":0.025,"
	       "\"pos\":[[0.1,0.3333333333333333,-1e-300],null]}";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "ingest frame:\n got %s\nwant %s", w->data,
	      want);
	json_t *j = parse(w);
	if (j) {
		json_t *m = json_array_get(json_object_get(j, "pos"), 0);
		for (int c = 0; c < 3; c++)
			CHECK(json_number_value(json_array_get(m, c)) == p[c],
			      "ingest coordinate %d not exact", c);
	}
	json_decref(j);
	proto_jsonw_destroy(&w);
}

static void test_topics_ndjson(void)
{
	char t[PROTO_TOPIC_MAX];
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_FRAME, "s1", NULL) == 8 &&
	      strcmp(t, "frame.s1") == 0, "frame topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_SETTLED, "s1", NULL) > 0 &&
	      strcmp(t, "settled.s1") == 0, "settled topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_BANDS, "s1", NULL) > 0 &&
	      strcmp(t, "bands.s1") == 0, "bands topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_SPECTRUM, "s1", "RWRA") == 16 &&
	      strcmp(t, "spectrum.s1.RWRA") == 0, "spectrum topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_EVENT, "s1", NULL) > 0 &&
	      strcmp(t, "event.s1") == 0, "event topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_STREAM, "s1", NULL) > 0 &&
	      strcmp(t, "stream.s1") == 0, "stream topic %s", t);
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_STATS, NULL, NULL) == 5 && strcmp(t, "stats") == 0,
	      "stats topic %s", t);
	CHECK(proto_topic_of_tier(DSP_TIER_SETTLED) == PROTO_TOPIC_SETTLED, "tier -> topic");
	CHECK(proto_topic_of_tier(DSP_TIER_LIVE) == PROTO_TOPIC_FRAME, "tier -> topic");
	CHECK(proto_topic(t, 9, PROTO_TOPIC_FRAME, "s1", NULL) == 8, "exact fit");
	CHECK(proto_topic(t, 8, PROTO_TOPIC_FRAME, "s1", NULL) == -ENAMETOOLONG && t[0] == '\0',
	      "too long");
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_SPECTRUM, "s1", NULL) == -EINVAL, "no marker");
	CHECK(proto_topic(t, sizeof t, PROTO_TOPIC_FRAME, "", NULL) == -EINVAL, "empty stream");
	CHECK(proto_topic(t, sizeof t, (proto_topic_kind)42, "s1", NULL) == -EINVAL, "bad kind");

	proto_jsonw *w = proto_jsonw_create(0);
	proto_msg_ndjson_begin(w, "event.s1");
	proto_msg_event(w, "s1", 0, "start", 0, NULL, "x");
	proto_msg_ndjson_end(w);
	proto_msg_ndjson_line(w, "stats", "{\"v\":1}", 7);
	const char *want = "{\"topic\":\"event.s1\",\"msg\":{\"v\":1,\"type\":\"event\",\"stream\":\"s1\","
			   "\"n\":0,\"kind\":\"start\",\"seq\":0,\"marker\":null,\"detail\":\"x\"}}\n"
			   "{\"topic\":\"stats\",\"msg\":{\"v\":1}}\n";
	CHECK(strcmp(proto_jsonw_cstr(w), want) == 0, "ndjson:\n got %s\nwant %s", w->data, want);
	proto_jsonw_destroy(&w);
}

int main(void)
{
	test_frame();
	test_bands_spectrum();
	test_stream_event();
	test_topics_ndjson();
	return test_done("proto_msg");
}
