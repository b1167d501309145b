/* tests/formats/test_xdf_mocap.c — XDF motion-capture streams through fmt_reader, on the
 * fixtures gen_xdf.py writes (tests/formats/xdf/): stream choice, channel meta-data to markers
 * (types PositionX.., <marker>, labels with .x suffixes, bare x,y,z triples), every numeric
 * channel format, declared and assumed units, clock offset applied, omitted time stamps
 * deduced, dropped samples and NaN samples as gaps. Values are exact: val(m, a, k) = 10m + a + k
 * (float32/double64 hold these integers exactly); times within 1e-9 s.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/reader.h"
#include "tests/testutil.h"

static char dir[1024];

static double val(int m, int a, int k)
{
	return 10.0 * m + a + k;
}

static fmt_reader *open_x(const char *name, const char *stream, const char *units,
			  fmt_error *err)
{
	char p[1200];
	snprintf(p, sizeof(p), "%s/%s", dir, name);
	fmt_options o = { .stream = stream, .units = units };
	return fmt_reader_open(p, FMT_AUTO, &o, err);
}

static void test_main(void)
{
	fmt_error err = { "" };
	fmt_reader *r = open_x("mocap.xdf", NULL, NULL, &err);
	CHECK(r != NULL, "mocap.xdf: %s", err.msg);
	if (!r)
		return;
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->format == FMT_XDF && in->n_markers == 3 && in->rate == 100 && in->n_frames == 40,
	      "mocap.xdf info: %zu markers %g Hz %llu frames", in->n_markers, in->rate,
	      (unsigned long long)in->n_frames);
	CHECK(in->n_markers == 3 && !strcmp(in->names[0], "LASI") && !strcmp(in->names[1], "RASI") &&
	      !strcmp(in->names[2], "head"), "marker names from <marker>");
	CHECK(!strcmp(in->units, "mm") && !in->units_assumed, "declared millimeters");
	double pos[9], t;
	int k = 0, rc, bad = 0;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		/* +0.5 s clock offset; stamps 10 + k/100 */
		CHECK_NEAR(t, 10.5 + k / 100.0, 1e-9, "mocap.xdf frame time");
		for (int m = 0; m < 3; m++)
			for (int a = 0; a < 3; a++) {
				double v = pos[3 * m + a];
				int gap = k == 12 || k == 13 || (m == 1 && k == 20);
				if (gap ? !isnan(v) : v != val(m, a, k))
					bad++;
			}
		k++;
	}
	CHECK(rc == 0 && k == 40, "mocap.xdf: %d frames, rc %d %s", k, rc, err.msg);
	CHECK(bad == 0, "mocap.xdf: %d values wrong (gaps at 12, 13 and marker 1 at 20)", bad);
	fmt_reader_destroy(&r);
}

static void test_formats(void)
{
	static const char *const f[] = { "int8", "int16", "int32", "int64", "float32", "double64" };
	for (size_t i = 0; i < 6; i++) {
		char s[32];
		snprintf(s, sizeof(s), "mocap_%s", f[i]);
		fmt_error err = { "" };
		fmt_reader *r = open_x("formats.xdf", s, "cm", &err);
		CHECK(r != NULL, "%s: %s", s, err.msg);
		if (!r)
			continue;
		const fmt_info *in = fmt_reader_info(r);
		CHECK(in->n_markers == 2 && !strcmp(in->names[0], "p") && !strcmp(in->names[1], "q") &&
		      in->units_assumed && !strcmp(in->units, "cm") && in->rate == 50,
		      "%s: labels 'p.x'.. -> p, q; units assumed cm", s);
		double pos[6], t;
		int k = 0, bad = 0;
		while (fmt_reader_next(r, pos, &t, &err) == 1) {
			for (int m = 0; m < 2; m++)
				for (int a = 0; a < 3; a++)
					bad += pos[3 * m + a] != 10.0 * val(m, a, k);
			k++;
		}
		CHECK(k == 5 && bad == 0, "%s: %d frames, %d values wrong", s, k, bad);
		fmt_reader_destroy(&r);
	}
	fmt_error err = { "" };
	fmt_reader *r = open_x("formats.xdf", NULL, NULL, &err);
	CHECK(!r && strstr(err.msg, "more than one motion-capture stream") &&
	      strstr(err.msg, "'mocap_int8' (MoCap)"), "several MoCap streams: '%s'", err.msg);
	fmt_reader_destroy(&r);
	r = open_x("formats.xdf", "notes", NULL, &err);
	CHECK(!r && strstr(err.msg, "stream 'notes' (Markers, string) carries no marker positions"),
	      "string stream: '%s'", err.msg);
	fmt_reader_destroy(&r);
}

static void test_plain(void)
{
	const char *units[2] = { NULL, "m" };
	for (int u = 0; u < 2; u++) {
		fmt_error err = { "" };
		fmt_reader *r = open_x("plain.xdf", NULL, units[u], &err);
		CHECK(r != NULL, "plain.xdf: %s", err.msg);
		if (!r)
			continue;
		const fmt_info *in = fmt_reader_info(r);
		CHECK(in->n_markers == 2 && !strcmp(in->names[0], "M1") && in->units_assumed &&
		      !strcmp(in->units, u ? "m" : "mm"), "plain.xdf: M1, M2; assumed %s", in->units);
		double pos[6], t;
		int k = 0, bad = 0;
		while (fmt_reader_next(r, pos, &t, &err) == 1) {
			for (int m = 0; m < 2; m++)
				for (int a = 0; a < 3; a++)
					bad += fabs(pos[3 * m + a] - val(m, a, k) / (u ? 1.0 : 1000.0)) >
					       1e-9;
			k++;
		}
		CHECK(k == 6 && bad == 0, "plain.xdf units %s: %d frames, %d wrong", in->units, k, bad);
		fmt_reader_destroy(&r);
	}
	fmt_error err = { "" };
	fmt_reader *r = open_x("twomocap.xdf", "right", NULL, &err);
	CHECK(r != NULL, "twomocap right: %s", err.msg);
	if (r) {
		double pos[3], t;
		int k = 0;
		while (fmt_reader_next(r, pos, &t, &err) == 1) {
			CHECK(pos[0] == 2 && pos[1] == 2 && pos[2] == 3, "right stream values");
			CHECK_NEAR(t, 1.0 + k / 30.0, 1e-9, "deduced stamps at 30 Hz");
			k++;
		}
		CHECK(k == 3, "twomocap right: %d frames", k);
	}
	fmt_reader_destroy(&r);
	r = open_x("twomocap.xdf", NULL, "furlong", &err);
	CHECK(!r && strstr(err.msg, "unit 'furlong' is not mm, cm, m or in"), "bad unit: %s", err.msg);
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: test_xdf_mocap DIR\n");
		return 2;
	}
	snprintf(dir, sizeof(dir), "%s", argv[1]);
	test_main();
	test_formats();
	test_plain();
	return test_done("formats_xdf_mocap");
}
