/* tests/formats/test_mutate.c — robustness: deterministic random mutations (byte flips,
 * inserted separators / digits / brackets, deleted ranges, truncations) of small valid files of
 * every format (the corpus "good" files, the synthetic C3Ds, and truncated copies of the shared
 * data files when present). Each mutant is opened both auto-detected and with its format
 * forced, and read to the end. Pass = no crash (run it under ASan/UBSan), no hang, and every
 * failure reported as one non-empty line starting with the file's path.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/reader.h"
#include "tests/testutil.h"

static uint64_t rng = 0x2545f4914f6cdd1dull;
static uint32_t rnd(uint32_t n)
{
	rng ^= rng >> 12;
	rng ^= rng << 25;
	rng ^= rng >> 27;
	return (uint32_t)((rng * 0x2545f4914f6cdd1dull) >> 33) % (n ? n : 1);
}

static char tmp[512];
static long opened, rejected;

static unsigned char *slurp(const char *path, size_t *n)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	long len = ftell(f);
	fseek(f, 0, SEEK_SET);
	unsigned char *b = malloc((size_t)len + 1);
	*n = fread(b, 1, (size_t)len, f);
	fclose(f);
	return b;
}

static void try_file(const char *path, fmt_format fmt)
{
	fmt_error err = { "" };
	fmt_reader *r = fmt_reader_open(path, fmt, NULL, &err);
	int rc = 0, was_open = r != NULL;
	if (r) {
		opened++;
		const fmt_info *in = fmt_reader_info(r);
		double *pos = malloc((3 * in->n_markers + 1) * sizeof(double)), t;
		long frames = 0;
		while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1 && frames < 2000000)
			frames++;
		free(pos);
		fmt_reader_destroy(&r);
	}
	if (!was_open)
		rc = -1;
	if (rc < 0) {
		rejected++;
		CHECK(err.msg[0] != '\0', "%s: failure without a message", path);
		CHECK(strncmp(err.msg, path, strlen(path)) == 0 && strchr(err.msg, '\n') == NULL,
		      "bad error line: '%s'", err.msg);
	}
}

static void mutate_and_try(const unsigned char *src, size_t n, fmt_format fmt, int rounds)
{
	static const char ins[] = "\t \n\r,[]#{}-.0123456789eE\x01";
	unsigned char *b = malloc(n + 64);
	for (int k = 0; k < rounds; k++) {
		memcpy(b, src, n);
		size_t m = n;
		int ops = 1 + (int)rnd(4);
		for (int o = 0; o < ops && m > 0; o++) {
			size_t at = rnd((uint32_t)m);
			switch (rnd(5)) {
			case 0: /* flip */
				b[at] ^= (unsigned char)(1u << rnd(8));
				break;
			case 1: /* replace with a structural character */
				b[at] = (unsigned char)ins[rnd(sizeof(ins) - 1)];
				break;
			case 2: /* insert */
				if (m + 1 < n + 64) {
					memmove(b + at + 1, b + at, m - at);
					b[at] = (unsigned char)ins[rnd(sizeof(ins) - 1)];
					m++;
				}
				break;
			case 3: { /* delete a range */
				size_t len = 1 + rnd(16);
				if (at + len > m)
					len = m - at;
				memmove(b + at, b + at + len, m - at - len);
				m -= len;
				break;
			}
			default: /* truncate */
				m = at;
				break;
			}
		}
		FILE *f = fopen(tmp, "wb");
		fwrite(b, 1, m, f);
		fclose(f);
		try_file(tmp, FMT_AUTO);
		try_file(tmp, fmt);
	}
	free(b);
}

static void truncations(const unsigned char *src, size_t n, fmt_format fmt, int count)
{
	for (int k = 0; k < count; k++) {
		size_t m = rnd((uint32_t)n);
		FILE *f = fopen(tmp, "wb");
		fwrite(src, 1, m, f);
		fclose(f);
		try_file(tmp, fmt);
	}
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: test_mutate SRCDIR\n");
		return 2;
	}
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(tmp, sizeof(tmp), "%s/mocap-mutate-%d", base, (int)getpid());
	static const struct {
		const char *rel;
		fmt_format f;
	} seeds[] = {
		{ "bad/csv_good.csv", FMT_CSV },     { "bad/htr_good.htr", FMT_HTR },
		{ "bad/bvh_good.bvh", FMT_BVH },     { "bad/trc_good.trc", FMT_TRC },
		{ "c3d/intel_int.c3d", FMT_C3D },    { "c3d/intel_float.c3d", FMT_C3D },
		{ "c3d/dec_float.c3d", FMT_C3D },    { "c3d/mips_int.c3d", FMT_C3D },
		{ "bad/gtr_good.gtr", FMT_GTR },
		{ "xdf/mocap.xdf", FMT_XDF },        { "xdf/formats.xdf", FMT_XDF },
	};
	for (size_t i = 0; i < sizeof(seeds) / sizeof(seeds[0]); i++) {
		char path[1024];
		snprintf(path, sizeof(path), "%s/%s", argv[1], seeds[i].rel);
		size_t n;
		unsigned char *b = slurp(path, &n);
		CHECK(b != NULL, "read %s", path);
		if (!b)
			continue;
		mutate_and_try(b, n, seeds[i].f, 400);
		free(b);
	}
	const char *shared = getenv("MOCAP_SHARED");
	static const struct {
		const char *rel;
		fmt_format f;
	} real[] = {
		{ "htr/simple_rig.htr", FMT_HTR },   { "htr/maya_export.htr", FMT_HTR },
		{ "htr/finalBombot.htr", FMT_HTR },  { "bvh/test_mocapbank.bvh", FMT_BVH },
		{ "trc/arm26_elbow_flex.trc", FMT_TRC }, { "c3d/Eb015pi.c3d", FMT_C3D },
		{ "c3d/MyCube.c3d", FMT_C3D },       { "xdf/minimal.xdf", FMT_XDF },
		{ "xdf/empty_streams.xdf", FMT_XDF },
	};
	for (size_t i = 0; shared && i < sizeof(real) / sizeof(real[0]); i++) {
		char path[1024];
		snprintf(path, sizeof(path), "%s/data/%s", shared, real[i].rel);
		size_t n;
		unsigned char *b = slurp(path, &n);
		if (!b)
			continue;
		truncations(b, n, real[i].f, 30);
		mutate_and_try(b, n, real[i].f, 20);
		free(b);
	}
	unlink(tmp);
	fprintf(stderr, "mutants opened %ld times, rejected %ld times\n", opened, rejected);
	CHECK(rejected > 0 && opened > 0, "both outcomes seen");
	return test_done("test_mutate");
}
