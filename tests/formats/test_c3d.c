/* tests/formats/test_c3d.c — C3D reader on the synthetic files made by gen_c3d.py: Intel (84),
 * DEC (85, VAX floats) and MIPS (86, big-endian) x int16 / float data, 3 points x 4 frames with
 * 2 analog words per frame to skip, point 1 missing (residual -1) at frame 2. The values are
 * multiples of 0.25, exact in both encodings, so the tolerance is 0. Then the >65535-frame
 * conventions: 70000 frames announced by TRIAL:ACTUAL_END_FIELD or by POINT:FRAMES as a float
 * (header saturated at 65535); the test appends the frames to the checked-in heads. The reader
 * reads whole frames 256 KiB at a time, so the 70000 frames (24 bytes each) take several refills
 * that do not fall on the >65535 boundary; a file cut short after it was opened (mid-frame, in
 * the second refill) still gives every frame before the cut, then one error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/reader.h"
#include "tests/testutil.h"

static void expected(int m, int f, double *p)
{
	if (m == 1 && f == 2) {
		p[0] = p[1] = p[2] = NAN;
		return;
	}
	p[0] = 10.0 * m + f;
	p[1] = -2.5 * m + 0.25 * f;
	p[2] = 100.0 + 0.5 * f;
}

static void check_small(const char *dir, const char *name)
{
	char path[1024];
	snprintf(path, sizeof(path), "%s/%s", dir, name);
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "%s: %s", name, err.msg);
	if (!r)
		return;
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->format == FMT_C3D && in->n_markers == 3 && in->n_frames == 4, "%s: info", name);
	CHECK(in->rate == 120.0, "%s: rate %g", name, in->rate);
	CHECK(strcmp(in->names[0], "RWRA") == 0 && strcmp(in->names[2], "C7") == 0, "%s: labels",
	      name);
	CHECK(strcmp(in->units, "mm") == 0, "%s: units", name);
	double pos[9], t;
	int f = 0, bad = 0, rc;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		for (int m = 0; m < 3; m++) {
			double w[3];
			expected(m, f, w);
			for (int k = 0; k < 3; k++) {
				double g = pos[3 * m + k];
				if (!(g == w[k] || (isnan(g) && isnan(w[k])))) {
					bad++;
					fprintf(stderr, "%s frame %d point %d axis %d: got %.17g want %.17g\n",
						name, f, m, k, g, w[k]);
				}
			}
		}
		CHECK(t == f / 120.0, "%s: t", name);
		f++;
	}
	CHECK(rc == 0 && f == 4, "%s: 4 frames, rc %d: %s", name, rc, rc ? err.msg : "");
	CHECK(bad == 0, "%s: %d values differ (tolerance 0)", name, bad);
	fmt_reader_destroy(&r);
}

static void check_big(const char *dir, const char *head, int cut)
{
	enum { NF = 70000 };
	char src[1024], dst[1024];
	snprintf(src, sizeof(src), "%s/%s", dir, head);
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(dst, sizeof(dst), "%s/mocap-c3d-%d-%s", base, (int)getpid(), head);
	FILE *in = fopen(src, "rb"), *out = fopen(dst, "wb");
	CHECK(in && out, "open %s / %s", src, dst);
	if (!in || !out) {
		if (in)
			fclose(in);
		if (out)
			fclose(out);
		return;
	}
	char buf[4096];
	size_t n;
	while ((n = fread(buf, 1, sizeof(buf), in)) > 0)
		fwrite(buf, 1, n, out);
	fclose(in);
	/* frames: 3 int16 points (x, y, z, residual), scale 0.25: x = f % 100, y = f / 100 % 100,
	 * z = point index. Little-endian (Intel). */
	for (int f = 0; f < NF; f++) {
		for (int m = 0; m < 3; m++) {
			int v[4] = { 4 * (f % 100), 4 * (f / 100 % 100), 4 * m, 0 };
			for (int k = 0; k < 4; k++) {
				fputc(v[k] & 0xff, out);
				fputc((v[k] >> 8) & 0xff, out);
			}
		}
	}
	long data_end = ftell(out);
	fclose(out);
	fmt_error err;
	fmt_reader *r = fmt_reader_open(dst, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "%s: %s", head, err.msg);
	if (r) {
		CHECK(fmt_reader_info(r)->n_frames == NF, "%s: announced %llu frames, want 70000",
		      head, (unsigned long long)fmt_reader_info(r)->n_frames);
		double pos[9], t;
		int f = 0, bad = 0, rc;
		/* cut: after 5000 frames (the first refill held 10922), the file loses all but
		 * 15000 frames and half of the next */
		enum { CUT_AT = 15000 };
		while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
			if (pos[0] != f % 100 || pos[1] != f / 100 % 100 || pos[5] != 1)
				bad++;
			f++;
			if (cut && f == 5000)
				CHECK(truncate(dst, data_end - (long)(NF - CUT_AT) * 24 + 12) == 0,
				      "truncate %s", dst);
		}
		if (cut) {
			CHECK(f == CUT_AT && rc < 0 && strstr(err.msg, "shorter than when opened"),
			      "%s cut: %d frames (want %d), rc %d: %s", head, f, CUT_AT, rc,
			      rc ? err.msg : "");
		} else {
			CHECK(f == NF && rc == 0, "%s: read %d frames, rc %d", head, f, rc);
		}
		CHECK(bad == 0, "%s: %d frames with wrong values", head, bad);
		fmt_reader_destroy(&r);
	}
	unlink(dst);
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: test_c3d DIR\n");
		return 2;
	}
	const char *files[] = { "intel_int.c3d", "intel_float.c3d", "dec_int.c3d",
				"dec_float.c3d", "mips_int.c3d", "mips_float.c3d" };
	for (size_t i = 0; i < sizeof(files) / sizeof(files[0]); i++)
		check_small(argv[1], files[i]);
	check_big(argv[1], "trial70000_head.c3d", 0);
	check_big(argv[1], "frames70000_head.c3d", 0);
	check_big(argv[1], "frames70000_head.c3d", 1);
	return test_done("test_c3d");
}
