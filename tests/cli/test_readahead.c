/* tests/cli/test_readahead.c — client/common/cli_readahead: the frames read ahead on a second thread
 * are the reader's own, bit for bit and in order; a file that fails mid-way gives every frame
 * before the failure, then the reader's error, with and without the thread; destroying a
 * read-ahead early (its ring full, the thread waiting) or before any frame never hangs (the
 * test's timeout) nor leaks (ASan); one frame per block when a frame is larger than a block;
 * MOCAP_READ_AHEAD=off and threaded = 0 read in the caller's thread. Files are marker CSV
 * written here, values from an xorshift stream (exact in %.17g). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "client/common/cli_readahead.h"
#include "tests/testutil.h"

static char dir[512];

/* frames x markers CSV at path; row bad_row (0-based frame, -1 none) gets a non-number. */
static void write_csv(const char *path, int markers, int frames, int bad_row, uint64_t seed)
{
	FILE *f = fopen(path, "w");
	if (!f) {
		perror(path);
		exit(1);
	}
	fputs("time", f);
	for (int m = 0; m < markers; m++)
		fprintf(f, ",M%d_x,M%d_y,M%d_z", m, m, m);
	fputc('\n', f);
	uint64_t s = seed;
	for (int i = 0; i < frames; i++) {
		fprintf(f, "%.17g", i / 100.0);
		for (int c = 0; c < 3 * markers; c++) {
			double v = (double)(test_xorshift(&s) >> 11) / 9007199254740992.0 * 2000.0 - 1000.0;
			if (i == bad_row && c == 3 * markers / 2)
				fputs(",12x", f);
			else if ((test_xorshift(&s) & 63) == 0)
				fputs(",", f); /* an empty cell: missing */
			else
				fprintf(f, ",%.17g", v);
		}
		fputc('\n', f);
	}
	fclose(f);
}

static int same_bits(const double *a, const double *b, size_t n)
{
	return memcmp(a, b, n * sizeof(double)) == 0;
}

/* Reads path directly and through a read-ahead (threaded as asked), compares frame by frame and
 * the final status and message; returns the frames read. */
static long compare(const char *path, int threaded, int want_threaded, const char *what)
{
	fmt_error e1 = { "" }, e2 = { "" };
	fmt_reader *a = fmt_reader_open(path, FMT_AUTO, NULL, &e1);
	fmt_reader *b = fmt_reader_open(path, FMT_AUTO, NULL, &e2);
	CHECK(a && b, "%s: open: %s %s", what, e1.msg, e2.msg);
	if (!a || !b)
		return -1;
	size_t n = fmt_reader_info(a)->n_markers;
	double *pa = malloc(3 * n * sizeof(double));
	cli_readahead *ra = NULL;
	int rc = cli_readahead_create(&ra, b, threaded);
	CHECK(rc == 0 && ra, "%s: create: %d", what, rc);
	if (!ra)
		return -1;
	if (want_threaded >= 0)
		CHECK(cli_readahead_threaded(ra) == want_threaded, "%s: threaded %d, want %d", what,
		      cli_readahead_threaded(ra), want_threaded);
	long frames = 0, differ = 0;
	int ka, kb;
	for (;;) {
		double ta = 0, tb = 0;
		const double *pb = NULL;
		ka = fmt_reader_next(a, pa, &ta, &e1);
		kb = cli_readahead_next(ra, &pb, &tb, &e2);
		if (ka != 1 || kb != 1)
			break;
		if (ta != tb || !same_bits(pa, pb, 3 * n))
			differ++;
		frames++;
	}
	CHECK(differ == 0, "%s: %ld of %ld frames differ", what, differ, frames);
	CHECK(ka == kb, "%s: final status %d, the reader's %d (after %ld frames)", what, kb, ka,
	      frames);
	if (ka < 0)
		CHECK(strcmp(e1.msg, e2.msg) == 0, "%s: error '%s', the reader's '%s'", what, e2.msg,
		      e1.msg);
	/* after the end or an error: the same again */
	const double *pb;
	double tb;
	fmt_error e3 = { "" };
	int again = cli_readahead_next(ra, &pb, &tb, &e3);
	CHECK(again == kb && (kb >= 0 || strcmp(e3.msg, e2.msg) == 0),
	      "%s: next after the end gave %d '%s', want %d '%s'", what, again, e3.msg, kb, e2.msg);
	cli_readahead_destroy(&ra);
	CHECK(ra == NULL, "%s: destroy sets NULL", what);
	free(pa);
	fmt_reader_destroy(&a);
	fmt_reader_destroy(&b);
	return frames;
}

int main(void)
{
	if (test_tmpdir(dir, sizeof(dir), "readahead") < 0)
		return 1;
	int multi = sysconf(_SC_NPROCESSORS_ONLN) > 1;
	char ok[600], bad[600], wide[600];
	snprintf(ok, sizeof(ok), "%s/ok.csv", dir);
	snprintf(bad, sizeof(bad), "%s/bad.csv", dir);
	snprintf(wide, sizeof(wide), "%s/wide.csv", dir);
	write_csv(ok, 7, 5000, -1, 11);
	write_csv(bad, 7, 5000, 3000, 12);
	/* 11000 markers: a frame (264 kB) is larger than a block, so one frame per block */
	write_csv(wide, 11000, 12, -1, 13);

	long fr = compare(ok, 1, multi, "5000 frames, read ahead");
	CHECK(fr == 5000, "read ahead: %ld frames, want 5000", fr);
	fr = compare(ok, 0, 0, "5000 frames, threaded = 0");
	CHECK(fr == 5000, "threaded = 0: %ld frames, want 5000", fr);
	fr = compare(bad, 1, multi, "bad row at frame 3000, read ahead");
	CHECK(fr == 3000, "bad file read ahead: %ld frames before the error, want 3000", fr);
	fr = compare(bad, 0, 0, "bad row at frame 3000, threaded = 0");
	CHECK(fr == 3000, "bad file: %ld frames before the error, want 3000", fr);
	fr = compare(wide, 1, multi, "11000 markers, read ahead");
	CHECK(fr == 12, "wide: %ld frames, want 12", fr);
	setenv("MOCAP_READ_AHEAD", "off", 1);
	fr = compare(ok, 1, 0, "MOCAP_READ_AHEAD=off");
	CHECK(fr == 5000, "MOCAP_READ_AHEAD=off: %ld frames, want 5000", fr);
	unsetenv("MOCAP_READ_AHEAD");

	/* early ends: the ring full and the thread waiting for room; or nothing taken at all */
	for (int take = 0; take <= 10; take += 10) {
		fmt_error e = { "" };
		fmt_reader *r = fmt_reader_open(ok, FMT_AUTO, NULL, &e);
		cli_readahead *ra = NULL;
		CHECK(r && cli_readahead_create(&ra, r, 1) == 0, "early end: open/create: %s", e.msg);
		if (!ra)
			continue;
		const double *p;
		double t;
		int got = 0;
		for (int i = 0; i < take; i++)
			got += cli_readahead_next(ra, &p, &t, &e) == 1;
		if (take)
			usleep(100 * 1000); /* let the thread fill the ring and wait */
		CHECK(got == take, "early end: %d of %d frames", got, take);
		cli_readahead_destroy(&ra);
		fmt_reader_destroy(&r);
	}
	cli_readahead_destroy(NULL);

	unlink(ok);
	unlink(bad);
	unlink(wide);
	rmdir(dir);
	return test_done("test_readahead");
}
