/* tests/formats/test_csv.c — marker CSV reader and writer.
 * Round trip writer -> reader must be bit-exact (random finite doubles over the whole exponent
 * range, NaN markers), plus the format's tolerances: CRLF, no final newline, NaN/nan/empty
 * cells, partly missing triples, 1500-marker lines, rate from the time span or overridden.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/csv_write.h"
#include "formats/reader.h"
#include "tests/testutil.h"

static char tmpdir[256];

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint64_t next_u64(void)
{
	return test_xorshift(&rng);
}

/* Any bit pattern the readers accept: every sign and exponent from subnormals up to the
 * position bound (FMT_MAX_ABS_MM, 1e12 mm; larger values are refused, see the bad corpus). */
static double random_finite(void)
{
	for (;;) {
		uint64_t u = next_u64();
		double d;
		memcpy(&d, &u, sizeof(d));
		if (isfinite(d) && fabs(d) <= 1e12)
			return d;
	}
}

static const char *write_file(const char *name, const char *text)
{
	static char path[512];
	snprintf(path, sizeof(path), "%s/%s", tmpdir, name);
	FILE *f = fopen(path, "wb");
	if (!f)
		return NULL;
	fputs(text, f);
	fclose(f);
	return path;
}

static int same_bits(double a, double b)
{
	if (isnan(a) && isnan(b))
		return 1;
	return memcmp(&a, &b, sizeof(a)) == 0;
}

static void test_round_trip(void)
{
	enum { NM = 7, NF = 300 };
	const char *names[NM] = { "RWRA", "LWRA", "Hips", "RightHandIndex1", "m5", "m 6", "x" };
	char path[512];
	snprintf(path, sizeof(path), "%s/rt.csv", tmpdir);
	FILE *f = fopen(path, "wb");
	CHECK(f != NULL, "open %s", path);
	if (!f)
		return;
	fmt_csv_writer *w = fmt_csv_writer_create(f, names, NM);
	CHECK(w != NULL, "writer create");
	static double want[NF][3 * NM];
	for (int i = 0; i < NF; i++) {
		for (int k = 0; k < 3 * NM; k++)
			want[i][k] = (i % 3 == 0) ? random_finite() : (next_u64() % 2000001) * 1e-3 - 1000;
		if (i % 17 == 5)
			want[i][3] = want[i][4] = want[i][5] = NAN; /* marker 1 missing */
		CHECK(fmt_csv_writer_write(w, i / 120.0, want[i]) == 0, "write row %d", i);
	}
	double inf_row[3 * NM] = { INFINITY };
	CHECK(fmt_csv_writer_write(w, 1.0, inf_row) == -EINVAL, "infinite coordinate rejected");
	CHECK(fmt_csv_writer_write(w, NAN, want[0]) == -EINVAL, "NaN time rejected");
	fmt_csv_writer_destroy(&w);
	CHECK(w == NULL, "destroy nulls the pointer");
	fmt_csv_writer_destroy(&w);
	fclose(f);

	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "open round trip: %s", err.msg);
	if (!r)
		return;
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->format == FMT_CSV, "detected csv");
	CHECK(in->n_markers == NM, "markers %zu", in->n_markers);
	CHECK(in->n_frames == NF, "frames %llu", (unsigned long long)in->n_frames);
	CHECK(in->parents == NULL, "no hierarchy");
	for (int m = 0; m < NM; m++)
		CHECK(strcmp(in->names[m], names[m]) == 0, "name %d '%s'", m, in->names[m]);
	/* rate = (rows-1)/(t_last-t_first) = 299 / (299/120): 120 up to rounding of the times */
	CHECK_NEAR(in->rate, 120.0, 1e-9, "rate");
	double got[3 * NM], t;
	int rows = 0, bad = 0, rc;
	while ((rc = fmt_reader_next(r, got, &t, &err)) == 1) {
		if (rows < NF) {
			if (!same_bits(t, rows / 120.0))
				bad++;
			for (int k = 0; k < 3 * NM; k++)
				if (!same_bits(got[k], want[rows][k]))
					bad++;
		}
		rows++;
	}
	CHECK(rc == 0, "clean end: %s", rc ? err.msg : "");
	CHECK(rows == NF, "rows %d", rows);
	CHECK(bad == 0, "%d values differ bit-wise after the round trip (tolerance 0)", bad);
	CHECK(fmt_reader_next(r, got, &t, &err) == 0, "stays at end");
	fmt_reader_destroy(&r);
	CHECK(r == NULL, "reader destroy nulls");
	fmt_reader_destroy(&r);
	fmt_reader_destroy(NULL);

	/* rate override */
	fmt_options opt = { .rate = 250.0 };
	r = fmt_reader_open(path, FMT_CSV, &opt, &err);
	CHECK(r && fmt_reader_info(r)->rate == 250.0, "rate override");
	fmt_reader_destroy(&r);
	unlink(path);
}

static void test_quirks(void)
{
	fmt_error err;
	/* CRLF, no final newline, NaN / nan / empty cells, partly missing triple, blanks. */
	const char *p = write_file("q.csv",
				   "time,a_x,a_y,a_z,b_x,b_y,b_z\r\n"
				   "0.0,1,2,3,4,5,6\r\n"
				   "0.5,NaN,nan,,4.5, 5.5 ,6.5\r\n"
				   "1.0,1,,3,-0,1e-3,-7.25e+2\r\n"
				   "\r\n"
				   "2.0,7,8,9,10,11,12");
	fmt_reader *r = fmt_reader_open(p, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "open quirks: %s", err.msg);
	if (!r)
		return;
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->n_frames == 4, "4 rows (blank line skipped), got %llu",
	      (unsigned long long)in->n_frames);
	CHECK_NEAR(in->rate, 1.5, 1e-15, "rate (4-1)/(2-0)");
	CHECK(strcmp(in->units, "mm") == 0, "units mm");
	double pos[6], t;
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "row 1");
	CHECK(t == 0.0 && pos[0] == 1 && pos[5] == 6, "row 1 values");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "row 2");
	CHECK(t == 0.5 && isnan(pos[0]) && isnan(pos[1]) && isnan(pos[2]), "NaN/nan/empty");
	CHECK(pos[3] == 4.5 && pos[4] == 5.5 && pos[5] == 6.5, "padded cells");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "row 3");
	CHECK(isnan(pos[0]) && isnan(pos[1]) && isnan(pos[2]), "partly missing triple -> missing");
	CHECK(pos[3] == 0 && signbit(pos[3]) && pos[4] == 1e-3 && pos[5] == -725, "row 3 b");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "row 4 without newline");
	CHECK(t == 2.0 && pos[0] == 7 && pos[5] == 12, "row 4 values");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 0, "end");
	fmt_reader_destroy(&r);

	/* 1500 markers on one line (≈ 40 kB): no line-length limit. */
	enum { BIG = 1500 };
	char *path = malloc(512);
	snprintf(path, 512, "%s/wide.csv", tmpdir);
	FILE *f = fopen(path, "wb");
	const char *names[BIG];
	static char nbuf[BIG][16];
	for (int i = 0; i < BIG; i++) {
		snprintf(nbuf[i], sizeof(nbuf[i]), "M%d", i);
		names[i] = nbuf[i];
	}
	fmt_csv_writer *w = fmt_csv_writer_create(f, names, BIG);
	static double row[3 * BIG];
	for (int fr = 0; fr < 3; fr++) {
		for (int k = 0; k < 3 * BIG; k++)
			row[k] = fr * 1e4 + k + 0.123456789012345;
		fmt_csv_writer_write(w, fr * 0.01, row);
	}
	fmt_csv_writer_destroy(&w);
	fclose(f);
	r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "open wide: %s", err.msg);
	if (r) {
		CHECK(fmt_reader_info(r)->n_markers == BIG, "wide markers");
		CHECK_NEAR(fmt_reader_info(r)->rate, 100.0, 1e-9, "wide rate");
		static double got[3 * BIG];
		int n = 0;
		while (fmt_reader_next(r, got, &t, &err) == 1)
			n++;
		CHECK(n == 3, "wide rows %d", n);
		CHECK(got[3 * BIG - 1] == 2e4 + 3 * BIG - 1 + 0.123456789012345, "last cell exact");
		fmt_reader_destroy(&r);
	}
	unlink(path);
	free(path);

	/* Writer rejects names that would break the header. */
	const char *badn[1] = { "a,b" };
	errno = 0;
	CHECK(fmt_csv_writer_create(stdout, badn, 1) == NULL && errno == EINVAL, "bad name");
	CHECK(fmt_csv_writer_create(stdout, badn, 0) == NULL, "n == 0");
	const char *blank[1] = { " a" };
	CHECK(fmt_csv_writer_create(stdout, blank, 1) == NULL && errno == EINVAL, "leading blank");

	/* Forced format and names */
	CHECK(fmt_format_parse("CSV") == FMT_CSV && fmt_format_parse("htr") == FMT_HTR &&
	      fmt_format_parse("c3d") == FMT_C3D && fmt_format_parse("xyz") == -1, "format parse");
	CHECK(strcmp(fmt_format_name(FMT_TRC), "trc") == 0, "format name");
	CHECK(fmt_reader_open("/nonexistent/x.csv", FMT_AUTO, NULL, &err) == NULL &&
	      strncmp(err.msg, "/nonexistent/x.csv: ", 20) == 0, "missing file: %s", err.msg);
	fmt_reader *r2 = fmt_reader_open(p, FMT_AUTO, NULL, NULL);
	fmt_reader_destroy(&r2);
	unlink(p);
}

int main(void)
{
	if (test_tmpdir(tmpdir, sizeof(tmpdir), "csv") < 0)
		return 1;
	test_round_trip();
	test_quirks();
	rmdir(tmpdir);
	return test_done("test_csv");
}
