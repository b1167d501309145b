/* tests/proto/test_fuzz.c — deterministic mutation fuzzing of the two parsers that take foreign
 * input: the config loader and the ingest decoder. Seeds (the DESIGN config, ingest messages)
 * get random byte flips, insertions, deletions, truncations and splices; for every input the
 * result must be 0 or a negative errno with a non-empty one-line error, an accepted config must
 * dump and load back to the same dump, and a decoded frame must hold only finite numbers or NaN
 * nulls. Run it under ASan/UBSan for memory errors (meson setup -Db_sanitize=address,undefined).
 */
#include <string.h>

#include "proto/config.h"
#include "proto/decode.h"
#include "testutil.h"

static uint64_t rs = 0x2545F4914F6CDD1Dull;
static uint64_t rnd(void)
{
	return test_xorshift(&rs);
}

static const char *const tokens[] = { "{", "}", "[", "]", ",", ":", "\"", "null", "true", "1e999",
				      "-0", "\"filter\"", "\"order\"", "\"classes\"", "\"match\"",
				      "\\u0000", "\\n", "\xff", "9", "0.5", "\"pos\"", "\"markers\"" };

/* Mutate seed into out[cap] (NUL-terminated); returns the length. */
static size_t mutate(const char *seed, char *out, size_t cap)
{
	size_t n = strlen(seed);
	if (n >= cap)
		n = cap - 1;
	memcpy(out, seed, n);
	int k = 1 + (int)(rnd() % 2);
	for (int i = 0; i < k; i++) {
		size_t at = n ? rnd() % n : 0;
		switch (rnd() % 5) {
		case 0: /* flip a byte */
			if (n)
				out[at] = (char)(rnd() & 0xff ? rnd() & 0xff : 1);
			break;
		case 1: /* delete a run */
			if (n) {
				size_t len = 1 + rnd() % 8;
				if (at + len > n)
					len = n - at;
				memmove(out + at, out + at + len, n - at - len);
				n -= len;
			}
			break;
		case 2: { /* insert a token */
			const char *t = tokens[rnd() % (sizeof tokens / sizeof tokens[0])];
			size_t len = strlen(t);
			if (n + len < cap) {
				memmove(out + at + len, out + at, n - at);
				memcpy(out + at, t, len);
				n += len;
			}
			break;
		}
		case 3: /* truncate */
			n = at;
			break;
		default: { /* duplicate a chunk (splice) */
			size_t len = 1 + rnd() % 32;
			if (at + len > n)
				len = n - at;
			if (n + len < cap) {
				memmove(out + at + len, out + at, n - at); /* chunk now appears twice */
				n += len;
			}
			break;
		}
		}
	}
	for (size_t i = 0; i < n; i++) /* the string API takes NUL-terminated text */
		if (out[i] == '\0')
			out[i] = ' ';
	out[n] = '\0';
	return n;
}

static const char *config_seed =
	"{\"ingest\":[\"tcp://127.0.0.1:5570\"], \"publish\":\"tcp://127.0.0.1:5571\",\n"
	" \"filter\":{\"order\":2},\n"
	" \"classes\":{\"wrist\":{\"cutoff_hz\":2.0,\"match\":[\"*wrist*\",\"*hand\",\"?wr?\"]},"
	" \"jaw\":{\"cutoff_hz\":3,\"match\":[\"*jaw*\"]}},\n"
	" \"markers\":{\"RWRA\":{\"class\":\"wrist\"}, \"M3\":{\"cutoff_hz\":3.0}},\n"
	" \"noise_floor_hz\":12, \"sdft\":{\"window_s\":4.0,\"window\":\"hann\",\"probes_hz\":[5.0]},\n"
	" \"settled\":{\"settle\":8}, \"gaps\":{\"max_gap_s\":0.25}, \"output\":{\"raw\":true},\n"
	" \"limits\":{\"max_message_bytes\":1048576,\"max_streams\":64,\"max_markers\":1024}}\n";

static char *dump_text(const proto_config *c)
{
	proto_jsonw *w = proto_jsonw_create(0);
	proto_config_dump(c, w);
	char *s = strdup(proto_jsonw_cstr(w));
	proto_jsonw_destroy(&w);
	return s;
}

static void fuzz_config(int iters)
{
	static char buf[4096];
	int accepted = 0, bad_err = 0, bad_roundtrip = 0;
	for (int i = 0; i < iters; i++) {
		mutate(config_seed, buf, sizeof buf);
		proto_config c;
		proto_config_defaults(&c);
		char err[512] = "";
		int r = proto_config_load_string(&c, buf, "fuzz.json", err, sizeof err);
		if (r == 0) {
			accepted++;
			char *d1 = dump_text(&c);
			proto_config c2;
			proto_config_defaults(&c2);
			char err2[512] = "";
			int r2 = proto_config_load_string(&c2, d1, "dump", err2, sizeof err2);
			char *d2 = r2 == 0 ? dump_text(&c2) : NULL;
			if (!d2 || strcmp(d1, d2) != 0) {
				if (bad_roundtrip++ < 3)
					fprintf(stderr, "round trip failed (%s) for:\n%s\n", err2, buf);
			}
			free(d1);
			free(d2);
			proto_config_free(&c2);
		} else if (r > 0 || !err[0] || strchr(err, '\n') ||
			   strncmp(err, "fuzz.json", 9) != 0) {
			if (bad_err++ < 3)
				fprintf(stderr, "bad error (%d) \"%s\" for:\n%s\n", r, err, buf);
		}
		proto_config_free(&c);
	}
	fprintf(stderr, "config fuzz: %d inputs, %d accepted\n", iters, accepted);
	CHECK(bad_err == 0, "%d rejections without a proper one-line error", bad_err);
	CHECK(bad_roundtrip == 0, "%d accepted configs do not round-trip", bad_roundtrip);
	CHECK(accepted > 0 && accepted < iters, "mutations should be partly accepted (%d)", accepted);
}

static void fuzz_ingest(int iters)
{
	static const char *const seeds[] = {
		"{\"v\":1,\"type\":\"stream\",\"stream\":\"s1\",\"rate\":120,\"units\":\"mm\","
		"\"markers\":[\"Hips\",\"RightHand\",\"M3\"],\"classes\":{\"RightHand\":\"wrist\"},"
		"\"parents\":{\"RightHand\":\"Hips\"}}",
		("{\"v\":1,\"type\":\"frame\",\"stream\":\"s1\",\"seq\":7,\"t\":0.05,"
		 "\"pos\":[[1.5,-2.25,1000.125],null,[3,4,5]]}"),
		"{\"v\":1,\"type\":\"end\",\"stream\":\"s1\"}",
	};
	static char buf[2048];
	int accepted = 0, bad = 0;
	for (int i = 0; i < iters; i++) {
		size_t n = mutate(seeds[i % 3], buf, sizeof buf);
		char stream[PROTO_STREAM_NAME_MAX], err[256] = "";
		proto_ingest_type ty;
		json_t *j = proto_ingest_parse(buf, n, 1024, &ty, stream, err, sizeof err);
		int ok = j != NULL;
		if (j && ty == PROTO_INGEST_STREAM) {
			proto_stream_desc *d = proto_stream_desc_decode(j, 16, err, sizeof err);
			ok = d != NULL;
			if (d && (d->n_markers < 1 || d->n_markers > 16 || !(d->rate > 0)))
				bad++;
			proto_stream_desc_destroy(&d);
		} else if (j && ty == PROTO_INGEST_FRAME) {
			uint64_t seq;
			double t, pos[9];
			ok = proto_ingest_frame_decode(j, 3, 1.0, &seq, &t, pos, err, sizeof err) == 0;
			for (int k = 0; ok && k < 9; k++)
				if (isinf(pos[k]))
					bad++;
		}
		json_decref(j);
		if (ok)
			accepted++;
		else if (!err[0] || strchr(err, '\n'))
			bad++;
	}
	fprintf(stderr, "ingest fuzz: %d inputs, %d accepted\n", iters, accepted);
	CHECK(bad == 0, "%d bad results", bad);
	CHECK(accepted > 0 && accepted < iters, "mutations should be partly accepted (%d)", accepted);
}

int main(void)
{
	fuzz_config(20000);
	fuzz_ingest(30000);
	return test_done("proto_fuzz");
}
