/* tests/proto/test_decode.c — ingest decoding: encoder -> decoder round trip (positions, t and
 * rate bit-exact thanks to lossless numbers; null markers -> NaN; classes/parents mapped), and
 * a corpus of 30 bad messages, each rejected with an error naming the field (substring checked).
 */
#include <errno.h>
#include <string.h>

#include "proto/decode.h"
#include "proto/msg.h"
#include "testutil.h"

static void test_roundtrip(void)
{
	proto_jsonw *w = proto_jsonw_create(0);
	const char *const markers[3] = { "Hips", "RightHand", "M3" };
	const char *const hint[3] = { NULL, "wrist", NULL };
	const int parents[3] = { -1, 0, 1 };
	proto_msg_ingest_stream(w, "take_1", 119.88, "mm", 3, markers, hint, parents);
	char stream[PROTO_STREAM_NAME_MAX], err[256] = "";
	proto_ingest_type ty;
	json_t *j = proto_ingest_parse(w->data, w->len, 0, &ty, stream, err, sizeof err);
	CHECK(j && ty == PROTO_INGEST_STREAM && strcmp(stream, "take_1") == 0, "stream parse: %s",
	      err);
	proto_stream_desc *d = j ? proto_stream_desc_decode(j, 1024, err, sizeof err) : NULL;
	CHECK(d != NULL, "stream decode: %s", err);
	if (d) {
		CHECK(d->rate == 119.88 && d->scale == 1.0, "rate %.17g scale %g", d->rate, d->scale);
		CHECK(d->n_markers == 3 && strcmp(d->markers[1], "RightHand") == 0, "markers");
		CHECK(d->classes[0] == NULL && strcmp(d->classes[1], "wrist") == 0 &&
		      d->classes[2] == NULL, "classes");
		CHECK(d->parents[0] == -1 && d->parents[1] == 0 && d->parents[2] == 1, "parents");
	}
	proto_stream_desc_destroy(&d);
	CHECK(d == NULL, "destroy nulls");
	proto_stream_desc_destroy(&d);
	json_decref(j);

	/* frame: exact numbers */
	double pos[9] = { 0.1, 1.0 / 3.0, -1234.5678901234567, NAN, NAN, NAN, 1e-300, 5e-324, 2 };
	proto_jsonw_reset(w);
	proto_msg_ingest_frame(w, "take_1", 12345, 102.975, 3, pos);
	j = proto_ingest_parse(w->data, w->len, 1 << 20, &ty, stream, err, sizeof err);
	CHECK(j && ty == PROTO_INGEST_FRAME, "frame parse: %s", err);
	uint64_t seq = 0;
	double t = 0, got[9];
	int r = j ? proto_ingest_frame_decode(j, 3, 1.0, &seq, &t, got, err, sizeof err) : -1;
	CHECK(r == 0, "frame decode: %s", err);
	CHECK(seq == 12345 && t == 102.975, "seq %llu t %.17g", (unsigned long long)seq, t);
	int exact = 1;
	for (int i = 0; i < 9; i++)
		exact &= isnan(pos[i]) ? isnan(got[i]) : got[i] == pos[i];
	CHECK(exact, "positions not bit-exact through ingest encode/decode");
	json_decref(j);

	/* no t -> NaN; end */
	proto_jsonw_reset(w);
	proto_msg_ingest_frame(w, "s", 0, NAN, 3, pos);
	j = proto_ingest_parse(w->data, w->len, 0, &ty, stream, err, sizeof err);
	r = j ? proto_ingest_frame_decode(j, 3, 1.0, &seq, &t, got, err, sizeof err) : -1;
	CHECK(r == 0 && isnan(t) && seq == 0, "frame without t: %s", err);
	json_decref(j);
	proto_jsonw_reset(w);
	proto_msg_ingest_end(w, "s");
	j = proto_ingest_parse(w->data, w->len, 0, &ty, stream, err, sizeof err);
	CHECK(j && ty == PROTO_INGEST_END && strcmp(stream, "s") == 0, "end: %s", err);
	json_decref(j);
	/* units cm: scaled to mm */
	const char *cm = "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":60,\"units\":\"cm\","
			 "\"markers\":[\"a\"]}";
	const char *fr = "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":2,\"pos\":[[1.5,-2,0.25]]}";
	j = proto_ingest_parse(cm, strlen(cm), 0, &ty, stream, err, sizeof err);
	d = j ? proto_stream_desc_decode(j, 0, err, sizeof err) : NULL;
	CHECK(d && d->scale == 10.0, "cm scale: %s", err);
	json_t *jf = proto_ingest_parse(fr, strlen(fr), 0, &ty, stream, err, sizeof err);
	r = jf && d ? proto_ingest_frame_decode(jf, 1, d->scale, &seq, &t, got, err, sizeof err) : -1;
	CHECK(r == 0 && got[0] == 15 && got[1] == -20 && got[2] == 2.5, "cm -> mm: %g %g %g",
	      got[0], got[1], got[2]);
	json_decref(jf);
	/* finite in its own unit, out of range once scaled: 1e306 m overflows to inf in mm, 2e9 m
	 * is past the 1e12 mm bound; both refused, naming the entry; NaN-free neighbours fine */
	static const struct { double scale; const char *frame, *why; } over[] = {
		{ 1000.0, "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":3,"
			  "\"pos\":[[1,2,3],[4,1e306,5]]}", "pos[1][1]: 1e+306 x 1000" },
		{ 1000.0, "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":3,"
			  "\"pos\":[[2e9,2,3],null]}", "pos[0][0]: 2000000000 x 1000" },
		{ 10.0, "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":3,"
			"\"pos\":[[1,2,-1.7e308],[1,2,3]]}", "pos[0][2]" },
	};
	for (size_t k = 0; k < sizeof(over) / sizeof(over[0]); k++) {
		double p2[6];
		jf = proto_ingest_parse(over[k].frame, strlen(over[k].frame), 0, &ty, stream, err,
					sizeof err);
		r = jf ? proto_ingest_frame_decode(jf, 2, over[k].scale, &seq, &t, p2, err, sizeof err)
		       : 0;
		CHECK(r == -ERANGE && strstr(err, over[k].why) && strstr(err, "outside +-1e+12 mm"),
		      "overflow after scaling %zu refused: %d '%s'", k, r, err);
		json_decref(jf);
	}
	/* the bound itself is accepted: 1e9 m = 1e12 mm */
	const char *edge = "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":3,"
			   "\"pos\":[[1e9,-1e9,0]]}";
	jf = proto_ingest_parse(edge, strlen(edge), 0, &ty, stream, err, sizeof err);
	r = jf ? proto_ingest_frame_decode(jf, 1, 1000.0, &seq, &t, got, err, sizeof err) : -1;
	CHECK(r == 0 && got[0] == 1e12 && got[1] == -1e12, "1e9 m accepted: %d %s", r, err);
	json_decref(jf);
	json_decref(j);
	proto_stream_desc_destroy(&d);
	proto_jsonw_destroy(&w);
}

static const struct {
	const char *msg;
	const char *expect;
} bad[] = {
	{ "", "invalid JSON at 1:0" },
	{ "{\"v\":1,", "invalid JSON" },
	{ "[1,2]", "message: expected a JSON object" },
	{ "{\"type\":\"frame\",\"stream\":\"s\"}", "v: missing" },
	{ "{\"v\":2,\"type\":\"frame\",\"stream\":\"s\"}", "v: unsupported protocol version" },
	{ "{\"v\":1,\"type\":5,\"stream\":\"s\"}", "type: expected" },
	{ "{\"v\":1,\"type\":\"frames\",\"stream\":\"s\"}", "type: unknown message type \"frames\"" },
	{ "{\"v\":1,\"type\":\"frame\"}", "stream: expected a string" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"\"}", "stream: '' is not 1..63 of [A-Za-z0-9_-]" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"a\\nb\"}", "stream: 'a?b' is not 1..63 of" },
	/* the decoder applies the daemon's rule itself (proto_stream_name_ok), no looser one */
	{ "{\"v\":1,\"type\":\"end\",\"stream\":\"a.b\"}", "stream: 'a.b' is not 1..63 of" },
	{ "{\"v\":1,\"v\":1,\"type\":\"end\",\"stream\":\"s\"}", "duplicate object key" },
	/* stream */
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"markers\":[\"a\"]}", "rate: expected" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":0,\"markers\":[\"a\"]}", "rate: expected" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":1e7,\"markers\":[\"a\"]}", "rate: expected" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"units\":\"inch\",\"markers\":[\"a\"]}", "units: expected \"mm\", \"cm\" or \"m\"" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120}", "markers: expected a non-empty array" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[]}", "markers: expected a non-empty array" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\",3]}", "markers[1]: expected a name" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\",\"b\",\"a\"]}", "markers[2]: duplicate name \"a\"" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\",\"b\",\"c\",\"d\",\"e\"]}", "markers: 5 markers exceed the limit of 4" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\"],\"classes\":[\"x\"]}", "classes: expected an object" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\"],\"classes\":{\"b\":\"wrist\"}}", "classes.b: not a marker" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\"],\"classes\":{\"a\":7}}", "classes.a: expected a class name" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\"],\"classes\":{\"x\\ny\":\"hand\"}}", "classes.x?y: not a marker" },
	{ "{\"v\":1,\"type\":\"stream\",\"stream\":\"s\",\"rate\":120,\"markers\":[\"a\",\"b\"],\"parents\":{\"b\":\"z\"}}", "parents.b: expected the name of another marker" },
	/* frame (stream of 2 markers) */
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"pos\":[null,null]}", "seq: expected a non-negative integer" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":-1,\"pos\":[null,null]}", "seq: expected a non-negative integer" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1.5,\"pos\":[null,null]}", "seq: expected a non-negative integer" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1,\"t\":\"0\",\"pos\":[null,null]}", "t: expected a number" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1}", "pos: expected an array" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1,\"pos\":[null]}", "pos: 1 entries for a stream of 2 markers" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1,\"pos\":[null,[1,2]]}", "pos[1]: expected [x,y,z] or null" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1,\"pos\":[[1,2,\"3\"],null]}", "pos[0][2]: expected a finite number" },
	{ "{\"v\":1,\"type\":\"frame\",\"stream\":\"s\",\"seq\":1,\"pos\":[[1,null,3],null]}", "pos[0][1]: expected a finite number" },
};

static void test_bad(void)
{
	size_t n = sizeof bad / sizeof bad[0];
	for (size_t i = 0; i < n; i++) {
		char stream[PROTO_STREAM_NAME_MAX], err[256] = "";
		proto_ingest_type ty;
		json_t *j = proto_ingest_parse(bad[i].msg, strlen(bad[i].msg), 4096, &ty, stream, err,
					       sizeof err);
		int rejected = j == NULL;
		if (j && ty == PROTO_INGEST_STREAM) {
			proto_stream_desc *d = proto_stream_desc_decode(j, 4, err, sizeof err);
			rejected = d == NULL;
			proto_stream_desc_destroy(&d);
		} else if (j && ty == PROTO_INGEST_FRAME) {
			uint64_t seq;
			double t, pos[6];
			rejected = proto_ingest_frame_decode(j, 2, 1.0, &seq, &t, pos, err, sizeof err) < 0;
		}
		json_decref(j);
		CHECK(rejected, "accepted: %s", bad[i].msg);
		CHECK(strstr(err, bad[i].expect) != NULL, "%s\n  error \"%s\" lacks \"%s\"",
		      bad[i].msg, err, bad[i].expect);
		CHECK(strchr(err, '\n') == NULL, "error is not one line: %s", err);
	}
	fprintf(stderr, "bad ingest messages: %zu rejected\n", n);
	/* the size limit */
	char stream[PROTO_STREAM_NAME_MAX], err[256] = "";
	proto_ingest_type ty;
	const char *end = "{\"v\":1,\"type\":\"end\",\"stream\":\"s\"}";
	CHECK(proto_ingest_parse(end, strlen(end), 10, &ty, stream, err, sizeof err) == NULL &&
	      strstr(err, "exceeds the limit of 10") != NULL, "size limit: %s", err);
	CHECK(proto_ingest_parse("[]", 2, 0, &ty, stream, NULL, 0) == NULL, "NULL err accepted");
}

int main(void)
{
	test_roundtrip();
	test_bad();
	return test_done("proto_decode");
}
