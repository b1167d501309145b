/* tests/proto/test_fastframe.c — the daemon's fast frame scanner against the full decoder
 * (proto_ingest_parse + proto_ingest_frame_decode): on 20000 valid frames written in varied
 * ways (key order, whitespace, "t" absent or null, null markers, every number format the feeders
 * and other tools write) it must accept and give bit-identical seq, t and positions; on every
 * malformed or unusual message it must decline (so the full decoder words the error). */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto/decode.h"
#include "proto/fastframe.h"
#include "tests/testutil.h"

static unsigned long long rng = 88172645463325252ull;
static unsigned long long rnd(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return rng;
}

static int same(double a, double b)
{
	return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof(a)) == 0;
}

static void num(char *b, size_t len, double v)
{
	switch (rnd() % 5) {
	case 0: snprintf(b, len, "%.17g", v); break;
	case 1: snprintf(b, len, "%.12g", v); break;
	case 2: snprintf(b, len, "%.6f", v); break;
	case 3: snprintf(b, len, "%.15e", v); break;
	default: snprintf(b, len, "%.3f", v); break;
	}
}

int main(void)
{
	enum { M = 12 };
	static char msg[65536];
	double fpos[3 * 64], rpos[3 * M];
	long accepted = 0, cases = 20000, mismatch = 0;
	for (long c = 0; c < cases; c++) {
		size_t n = 1 + rnd() % M;
		const char *sp = (rnd() & 1) ? " " : "";
		char pos[32768] = "[";
		for (size_t i = 0; i < n; i++) {
			char x[40], y[40], z[40];
			if (i)
				strcat(pos, ",");
			strcat(pos, sp);
			if (rnd() % 7 == 0) {
				strcat(pos, "null");
				continue;
			}
			num(x, sizeof x, ((double)(rnd() >> 11) / 9007199254740992.0 - 0.5) * 3000.0);
			num(y, sizeof y, ((double)(rnd() >> 11) / 9007199254740992.0 - 0.5) * 1e-3);
			num(z, sizeof z, (double)(rnd() % 2000));
			char e[160];
			snprintf(e, sizeof e, "[%s,%s%s,%s%s]", x, sp, y, sp, z);
			strcat(pos, e);
		}
		strcat(pos, "]");
		char tbuf[48] = "";
		int tk = (int)(rnd() % 3);
		if (tk == 1)
			snprintf(tbuf, sizeof tbuf, ",\"t\":%.17g", (double)c / 120.0);
		else if (tk == 2)
			snprintf(tbuf, sizeof tbuf, ",\"t\": null");
		if (rnd() & 1)
			snprintf(msg, sizeof msg, "{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":%ld%s,\"pos\":%s}",
				 c, tbuf, pos);
		else
			snprintf(msg, sizeof msg, " {\n \"pos\" : %s, \"seq\": %ld , \"stream\":\"s1\", \"v\":1%s,\"type\":\"frame\"}\n",
				 pos, c, tbuf);
		char name[PROTO_STREAM_NAME_MAX], err[256];
		uint64_t fseq = 0, rseq = 0;
		double ft = 0, rt = 0;
		size_t fn = 0;
		int fast = proto_fastframe_scan(msg, strlen(msg), name, &fseq, &ft, fpos, 64, &fn);
		proto_ingest_type ty;
		char rname[PROTO_STREAM_NAME_MAX];
		json_t *j = proto_ingest_parse(msg, strlen(msg), 0, &ty, rname, err, sizeof err);
		int ok = j && proto_ingest_frame_decode(j, n, 1.0, &rseq, &rt, rpos, err, sizeof err) == 0;
		json_decref(j);
		if (!ok) {
			CHECK(0, "reference rejected a valid frame: %s (%s)", err, msg);
			continue;
		}
		if (!fast)
			continue;
		accepted++;
		int eq = fn == n && fseq == rseq && same(ft, rt) && strcmp(name, rname) == 0;
		for (size_t i = 0; eq && i < 3 * n; i++)
			eq = same(fpos[i], rpos[i]);
		if (!eq && mismatch++ < 5)
			fprintf(stderr, "mismatch: %s\n", msg);
	}
	CHECK(mismatch == 0, "fast scan equals the full decoder bit for bit (%ld mismatches)", mismatch);
	CHECK(accepted == cases, "every valid frame takes the fast path (%ld of %ld)", accepted, cases);
	static const char *const decline[] = {
		"", "{", "[]", "garbage", "{\"type\":\"frame\"}",
		"{\"type\":\"stream\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":2,\"stream\":\"s1\",\"seq\":0,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":-1,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":1.5,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s\\u0031\",\"seq\":0,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[1,2]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[1,2,\"3\"]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[1,2,3],]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[NaN,2,3]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[1e999,2,3]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[01,2,3]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[[1.,2,3]]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"seq\":1,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[null],\"extra\":1}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[null]} x",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"t\":\"a\",\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"\",\"seq\":0,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"seq\":0,\"pos\":[null]}",
		/* an integer beyond json_int_t, which jansson refuses (found by fuzz-frame_diff) */
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"t\":4222222222222222222222,\"pos\":[null]}",
		"{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"t\":-9999999999999999999,\"pos\":[null]}",
	};
	int wrong = 0;
	for (size_t i = 0; i < sizeof(decline) / sizeof(decline[0]); i++) {
		char name[PROTO_STREAM_NAME_MAX];
		uint64_t seq;
		double t;
		size_t n;
		if (proto_fastframe_scan(decline[i], strlen(decline[i]), name, &seq, &t, fpos, 64, &n)) {
			fprintf(stderr, "accepted: %s\n", decline[i]);
			wrong++;
		}
	}
	CHECK(wrong == 0, "declines %d of %zu unusual or malformed messages", (int)(sizeof(decline) / sizeof(decline[0])) - wrong,
	      sizeof(decline) / sizeof(decline[0]));
	/* more markers than room: declines instead of writing past the buffer */
	char big[4096] = "{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":0,\"pos\":[null";
	for (int i = 0; i < 70; i++)
		strcat(big, ",null");
	strcat(big, "]}");
	char name[PROTO_STREAM_NAME_MAX];
	uint64_t seq;
	double t;
	size_t n;
	CHECK(!proto_fastframe_scan(big, strlen(big), name, &seq, &t, fpos, 64, &n),
	      "71 markers into room for 64: declined");
	/* whitespace runs of every length 0..80 of each kind (spaces, tabs, newlines, CRs, a mix),
	 * at every alignment, are skipped (the 64- and eight-bytes-at-a-time skips and the byte
	 * loop meet at every offset); a non-whitespace byte at any place in a run ends it, so the message is
	 * declined -- among them bytes that differ from a whitespace byte in one bit only */
	static const char *const kinds[] = { " ", "\t", "\n", "\r", " \t\n\r \r" };
	static const unsigned char intruders[] = { 'x', 0x00, 0xa0, 0x21, 0x28, 0x08, 0x0b, 0x2a, 0x89 };
	long ws_ok = 0, ws_bad = 0, ws_cases = 0, ws_declined = 0;
	char wmsg[2048];
	for (size_t k = 0; k < sizeof(kinds) / sizeof(kinds[0]); k++) {
		size_t kl = strlen(kinds[k]);
		for (int len = 0; len <= 80; len++) {
			char pad[160];
			for (int i = 0; i < len; i++)
				pad[i] = kinds[k][(size_t)i % kl];
			pad[len] = 0;
			for (int align = 0; align < 8; align++) {
				memset(wmsg, '#', (size_t)align);
				int m = snprintf(wmsg + align, sizeof(wmsg) - (size_t)align,
						 "{%s\"type\"%s:\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":%s7,"
						 "\"pos\":[[1.5,%s-2,3]%s]%s}%s", pad, pad, pad, pad, pad, pad, pad);
				seq = 0;
				t = 0;
				n = 0;
				ws_cases++;
				if (proto_fastframe_scan(wmsg + align, (size_t)m, name, &seq, &t, fpos, 64, &n) &&
				    seq == 7 && n == 1 && fpos[0] == 1.5 && fpos[1] == -2 && fpos[2] == 3 &&
				    strcmp(name, "s1") == 0)
					ws_ok++;
				for (int at = 0; at < len; at++)
					for (size_t q = 0; q < sizeof(intruders); q++) {
						char bad[160];
						memcpy(bad, pad, (size_t)len + 1);
						bad[at] = (char)intruders[q];
						m = snprintf(wmsg + align, sizeof(wmsg) - (size_t)align,
							     "{\"type\":\"frame\",\"v\":1,\"stream\":\"s1\",\"seq\":7,"
							     "\"pos\":[[1.5,-2,3]]%s", pad);
						memcpy(wmsg + align + m, bad, (size_t)len); /* may hold a NUL */
						wmsg[align + m + len] = '}';
						ws_declined++;
						if (proto_fastframe_scan(wmsg + align, (size_t)(m + len + 1), name, &seq, &t,
									 fpos, 64, &n))
							ws_bad++;
					}
			}
		}
	}
	CHECK(ws_ok == ws_cases, "whitespace runs 0..80 of 5 kinds at 8 alignments: %ld of %ld taken", ws_ok,
	      ws_cases);
	CHECK(ws_bad == 0, "a non-whitespace byte anywhere in a run declines: %ld of %ld accepted", ws_bad,
	      ws_declined);
	fprintf(stderr, "fastframe: %ld/%ld valid frames taken, 0 differ\n", accepted, cases);
	return test_done("test_fastframe");
}
