/* tests/formats/test_trc.c — TRC reader quirks on a hand-made file: cm scaled to mm (x10),
 * padded numbers, trailing tabs, CRLF, blank line 6, an empty cell (marker missing), a row that
 * stops early (the markers it leaves out are missing), time taken from the Time column.
 * Values are exact decimal scalings, compared with tolerance 1e-12 mm.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/reader.h"
#include "tests/testutil.h"

int main(void)
{
	char path[512];
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(path, sizeof(path), "%s/mocap-trc-%d.trc", base, (int)getpid());
	FILE *f = fopen(path, "wb");
	if (!f)
		return 1;
	fputs("PathFileType\t4\t(X/Y/Z)\tx.trc\t\r\n"
	      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t\r\n"
	      "50.00\t50.00\t3\t2\tcm\t50.00\t\r\n"
	      "Frame#\tTime\tRWRA\t\t\tLWRA\t\t\t\r\n"
	      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\r\n"
	      "\r\n"
	      "1\t0.000\t  1.5\t 2.25 \t-3\t4\t5\t6\t\r\n"
	      "2\t0.020\t1\t\t3\t4\t5\t6\t\t\r\n"
	      "3\t0.040\t7\t8\t9\r\n", f);
	fclose(f);
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "open: %s", err.msg);
	if (!r)
		return test_done("test_trc");
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->format == FMT_TRC && in->n_markers == 2 && in->n_frames == 3, "info");
	CHECK(in->rate == 50.0 && strcmp(in->units, "cm") == 0, "rate %g units %s", in->rate,
	      in->units);
	CHECK(strcmp(in->names[0], "RWRA") == 0 && strcmp(in->names[1], "LWRA") == 0, "names");
	double p[6], t;
	CHECK(fmt_reader_next(r, p, &t, &err) == 1, "row 1: %s", err.msg);
	const double w0[6] = { 15, 22.5, -30, 40, 50, 60 };
	for (int k = 0; k < 6; k++)
		CHECK_NEAR(p[k], w0[k], 1e-12, "row 1 (cm -> mm)");
	CHECK(t == 0.0, "t0");
	CHECK(fmt_reader_next(r, p, &t, &err) == 1, "row 2: %s", err.msg);
	CHECK(isnan(p[0]) && isnan(p[1]) && isnan(p[2]), "empty cell: marker missing");
	CHECK_NEAR(p[3], 40, 1e-12, "row 2 LWRA x");
	CHECK_NEAR(t, 0.02, 1e-15, "t from the Time column");
	CHECK(fmt_reader_next(r, p, &t, &err) == 1, "row 3: %s", err.msg);
	CHECK_NEAR(p[2], 90, 1e-12, "row 3 RWRA z");
	CHECK(isnan(p[3]) && isnan(p[4]) && isnan(p[5]), "short row: LWRA missing");
	CHECK(fmt_reader_next(r, p, &t, &err) == 0, "end");
	fmt_reader_destroy(&r);
	unlink(path);
	return test_done("test_trc");
}
