/* tests/formats/test_bvh.c — BVH reader on a hand-made file whose answer is worked out by hand
 * from 90-degree rotations (signed axis permutations):
 *   Rx(90): (x,y,z) -> (x,-z,y)   Ry(90): (x,y,z) -> (z,y,-x)   Rz(90): (x,y,z) -> (-y,x,z)
 * Root channels "Zrotation Xrotation Yrotation" = 90 each: R = Rz Rx Ry, so (1,2,3) -> (-1,3,2).
 * Tolerance 1e-9 mm (cos(pi/2) = 6e-17 rounding). CRLF, tabs, a tab after "Frames:".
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
	snprintf(path, sizeof(path), "%s/mocap-bvh-%d.bvh", base, (int)getpid());
	FILE *f = fopen(path, "wb");
	if (!f)
		return 1;
	fputs("HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 1 2 3\r\n"
	      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
	      "\tJOINT Arm\r\n\t{\r\n\t\tOFFSET\t10\t20\t30\r\n"
	      "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\r\n"
	      "\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 5 0 0\r\n\t\t}\r\n\t}\r\n}\r\n"
	      "MOTION\r\nFrames:\t2\r\nFrame Time:\t0.01\r\n"
	      "10 0 0 90 90 90 0 90 0\r\n"
	      "0\t0\t0\t0\t0\t0\t0\t0\t0\r\n", f);
	fclose(f);
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "open: %s", err.msg);
	if (!r)
		return test_done("test_bvh");
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->format == FMT_BVH, "detected bvh");
	CHECK(in->n_markers == 3 && in->n_frames == 2, "3 markers, 2 frames");
	CHECK_NEAR(in->rate, 100.0, 1e-12, "rate = 1 / 0.01");
	CHECK(strcmp(in->names[0], "Hips") == 0 && strcmp(in->names[1], "Arm") == 0 &&
	      strcmp(in->names[2], "Arm_End") == 0, "names incl. End Site '%s'", in->names[2]);
	CHECK(in->parents[0] == -1 && in->parents[1] == 0 && in->parents[2] == 1, "parents");
	double pos[9], t;
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "frame 0: %s", err.msg);
	/* Hips = OFFSET + position channels = (11,2,3).
	 * Arm  = Hips + R_hips (10,20,30) = (11,2,3) + (-10,30,20) = (1,32,23).
	 * End  = Arm + R_hips Ry(90) (5,0,0) = Arm + R_hips (0,0,-5) = Arm + (0,-5,0) = (1,27,23). */
	const double want0[9] = { 11, 2, 3, 1, 32, 23, 1, 27, 23 };
	for (int k = 0; k < 9; k++)
		CHECK_NEAR(pos[k], want0[k], 1e-9, "frame 0");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 1, "frame 1: %s", err.msg);
	CHECK_NEAR(t, 0.01, 1e-15, "t1");
	const double want1[9] = { 1, 2, 3, 11, 22, 33, 16, 22, 33 };
	for (int k = 0; k < 9; k++)
		CHECK_NEAR(pos[k], want1[k], 1e-9, "frame 1");
	CHECK(fmt_reader_next(r, pos, &t, &err) == 0, "end");
	fmt_reader_destroy(&r);
	unlink(path);
	return test_done("test_bvh");
}
