/* tests/proto/test_streamenc.c — the stream encoder (proto/streamenc.h) and the column tables
 * (proto/columns.h): topics per message kind, one counter n per topic (live and settled apart,
 * one per marker for spectrum), the NDJSON form equal to proto_msg_ndjson_line around the bare
 * message (what makes mocap-clean's lines the daemon's messages), marker names by index (-1 and
 * out of range -> null), and the column names/units of CSV and ELAN files.
 */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "proto/columns.h"
#include "proto/streamenc.h"
#include "testutil.h"

static const char *const names[2] = { "Hips", "LHand" };

static void check_n(proto_jsonw *w, const char *want_n)
{
	const char *s = proto_jsonw_cstr(w);
	CHECK(s && strstr(s, want_n), "%s: want %s", s ? s : "(null)", want_n);
}

static void test_topics_counters(void)
{
	proto_streamenc *bare = proto_streamenc_create("s1", 2, names, false);
	proto_streamenc *nd = proto_streamenc_create("s1", 2, names, true);
	proto_jsonw *w = proto_jsonw_create(16), *w2 = proto_jsonw_create(16), *line = proto_jsonw_create(16);
	CHECK(bare && nd && w && w2 && line, "create");
	const double pos[6] = { 1, 2, 3, NAN, 5, 6 }, sp[2] = { 1, 2 }, ac[2] = { 3, 4 };
	dsp_frame_out f = { .tier = DSP_TIER_LIVE, .seq = 1, .t = 0, .n_markers = 2, .pos = pos,
			    .speed = sp, .accel = ac };
	for (int k = 1; k <= 3; k++) {
		f.seq = (uint64_t)k;
		const char *t = proto_streamenc_frame(bare, w, &f);
		CHECK(strcmp(t, "frame.s1") == 0, "live topic %s", t);
		char want[16];
		snprintf(want, sizeof(want), "\"n\":%d,", k);
		check_n(w, want);
		/* the NDJSON line is the bare message wrapped: byte for byte */
		const char *t2 = proto_streamenc_frame(nd, w2, &f);
		proto_jsonw_reset(line);
		proto_msg_ndjson_line(line, t, w->data, w->len);
		CHECK(strcmp(t2, t) == 0 && w2->len == line->len &&
			      memcmp(w2->data, line->data, line->len) == 0,
		      "ndjson line differs:\n%.*s\n%.*s", (int)w2->len, w2->data, (int)line->len,
		      line->data);
	}
	f.tier = DSP_TIER_SETTLED;
	const char *t = proto_streamenc_frame(bare, w, &f);
	CHECK(strcmp(t, "settled.s1") == 0, "settled topic %s", t);
	check_n(w, "\"n\":1,"); /* its own counter */
	t = proto_streamenc_event(bare, w, "rejected", -1, -1, "x");
	CHECK(strcmp(t, "event.s1") == 0, "event topic %s", t);
	check_n(w, "\"n\":1,");
	check_n(w, "\"marker\":null");
	t = proto_streamenc_event(bare, w, "gap", 4, 1, NULL);
	check_n(w, "\"n\":2,");
	check_n(w, "\"marker\":\"LHand\"");
	proto_streamenc_event(bare, w, "gap", 4, 2, NULL); /* out of range: null, not a crash */
	check_n(w, "\"marker\":null");
	dsp_event_out ev = { .kind = DSP_EVENT_END, .seq = 9, .marker = -1, .detail = "done" };
	proto_streamenc_engine_event(bare, w, &ev, "replaced");
	check_n(w, "\"kind\":\"end\"");
	check_n(w, "\"detail\":\"replaced\"");
	check_n(w, "\"n\":4,");
	double amp[3 * 3] = { 0 };
	dsp_spectrum_out s = { .marker = 1, .seq = 1, .t = 0, .df = 1, .n_bins = 3,
			       .amp = amp };
	t = proto_streamenc_spectrum(bare, w, &s);
	CHECK(strcmp(t, "spectrum.s1.LHand") == 0, "spectrum topic %s", t);
	check_n(w, "\"n\":1,");
	t = proto_streamenc_spectrum(bare, w, &s);
	check_n(w, "\"n\":2,");
	s.marker = 0;
	t = proto_streamenc_spectrum(bare, w, &s);
	CHECK(strcmp(t, "spectrum.s1.Hips") == 0, "spectrum topic %s", t);
	check_n(w, "\"n\":1,"); /* per marker */
	CHECK(proto_streamenc_create(NULL, 0, NULL, false) == NULL, "NULL stream");
	proto_streamenc_destroy(&bare);
	proto_streamenc_destroy(&nd);
	CHECK(bare == NULL, "destroy NULLs");
	proto_streamenc_destroy(&bare);
	proto_jsonw_destroy(&w);
	proto_jsonw_destroy(&w2);
	proto_jsonw_destroy(&line);
}

static const char *col_marker(const void *ud, size_t m)
{
	return m == 1 ? NULL : ((const char *const *)ud)[m];
}

static void test_columns(void)
{
	proto_columns c;
	CHECK(proto_columns_make(&c, 2, PROTO_COLUMNS_RAW, col_marker, names) == 0, "make");
	CHECK(c.n == 14, "n %zu", c.n);
	CHECK(c.n == 14 && strcmp(c.names[0], "Hips_x") == 0 && strcmp(c.names[6], "Hips_raw_accel") == 0 &&
		      strcmp(c.names[7], "_x") == 0 && strcmp(c.units[4], "mm/s^2") == 0 &&
		      strcmp(c.units[10], "mm/s") == 0,
	      "names/units");
	proto_columns_free(&c);
	CHECK(c.names == NULL && c.n == 0, "free empties");
	CHECK(proto_columns_make(&c, 2, 0, col_marker, names) == -EINVAL, "per 0");
	CHECK(proto_columns_make(&c, 2, 8, col_marker, names) == -EINVAL, "per 8");
	CHECK(strcmp(proto_column_suffix[PROTO_COLUMNS - 1], "_accel") == 0, "csv has 5");
}

int main(void)
{
	test_topics_counters();
	test_columns();
	return test_done("proto_streamenc");
}
