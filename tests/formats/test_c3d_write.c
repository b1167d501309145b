/* tests/formats/test_c3d_write.c — the C3D writer byte by byte against C3D.org's "The C3D File
 * Format User Guide" (Motion Lab Systems), then read back by our reader.
 *
 * Guide, chapter "The C3D file format" / "The header section" (table "C3D header record"):
 * word 1 byte 1 = first parameter block (2), byte 2 = 0x50; word 2 = 3D points per frame;
 * word 3 = analog measurements per frame; word 4 = first frame; word 5 = last frame; word 6 =
 * maximum interpolation gap; words 7-8 = scale factor (float; negative = floating-point data);
 * word 9 = DATA_START block; word 10 = analog samples per frame; words 11-12 = frame rate.
 * Guide, "The parameter section": a 4-byte block header (byte 2 = 0x50, byte 3 = number of
 * parameter blocks, byte 4 = processor type 83 + 1 = 84 for Intel); then records: name length
 * (signed char), group id (negative = group, positive = parameter of that group), name, a
 * signed 16-bit offset from that word to the next record (0 ends the list); a group's
 * description length and text; a parameter's type (-1 char, 1 byte, 2 int16, 4 float), number
 * of dimensions, dimensions, data, description length and text.
 * Guide, "The 3D point data section": per frame per point X, Y, Z and a fourth word for the
 * residual and camera mask (float files: as a float), a negative residual = invalid point.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "formats/c3d_write.h"
#include "formats/reader.h"
#include "tests/testutil.h"

static unsigned u16(const unsigned char *p)
{
	return (unsigned)(p[0] | p[1] << 8);
}

static float f32(const unsigned char *p)
{
	uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
		     (uint32_t)p[3] << 24;
	float f;
	memcpy(&f, &u, 4);
	return f;
}

typedef struct rec {
	int gid;
	char name[64];
	int type, ndim, dim[7];
	const unsigned char *data;
} rec;

/* Walk the record chain; returns the number of records (max out). */
static int walk(const unsigned char *p, size_t len, rec *out, int max, int *ended_by_zero)
{
	size_t pos = 4;
	int n = 0;
	*ended_by_zero = 0;
	while (pos + 4 <= len && n < max) {
		int nl = abs((signed char)p[pos]);
		if (nl == 0)
			break;
		rec *r = &out[n++];
		memset(r, 0, sizeof(*r));
		r->gid = (signed char)p[pos + 1];
		memcpy(r->name, p + pos + 2, (size_t)nl);
		size_t op = pos + 2 + (size_t)nl;
		int next = (int16_t)u16(p + op);
		if (r->gid > 0) {
			r->type = (signed char)p[op + 2];
			r->ndim = p[op + 3];
			for (int d = 0; d < r->ndim; d++)
				r->dim[d] = p[op + 4 + (size_t)d];
			r->data = p + op + 4 + (size_t)r->ndim;
		}
		if (next == 0) {
			*ended_by_zero = 1;
			break;
		}
		pos = op + (size_t)next;
	}
	return n;
}

static const rec *find(const rec *r, int n, const char *group, const char *name)
{
	int gid = 0;
	for (int i = 0; i < n; i++)
		if (r[i].gid < 0 && !strcmp(r[i].name, group))
			gid = -r[i].gid;
	for (int i = 0; i < n; i++)
		if (r[i].gid == gid && !strcmp(r[i].name, name))
			return &r[i];
	return NULL;
}

int main(void)
{
	char dir[512], path[600];
	if (test_tmpdir(dir, sizeof(dir), "c3dw") < 0)
		return 1;
	snprintf(path, sizeof(path), "%s/w.c3d", dir);
	const char *names[2] = { "A", "LONGNAME" };
	fmt_c3d_spec sp = { .names = names, .n = 2, .rate = 120 };
	fmt_error err = { "" };
	fmt_c3d_writer *w = fmt_c3d_writer_create(&sp, &err);
	CHECK(w != NULL, "create: %s", err.msg);
	if (!w)
		return test_done("formats_c3d_write");
	/* frame 0 measured, frame 1: A gap-filled, LONGNAME missing; frame 2 measured */
	float fr[3][8] = {
		{ 1, 2, 3, FMT_C3D_RES_MEASURED, 4, 5, 6, FMT_C3D_RES_MEASURED },
		{ 1.5f, 2.5f, 3.5f, FMT_C3D_RES_FILLED, 0, 0, 0, FMT_C3D_RES_MISSING },
		{ -7.25f, 8, 1e6f, FMT_C3D_RES_MEASURED, 0.125f, -0.5f, 3, FMT_C3D_RES_MEASURED },
	};
	for (int k = 0; k < 3; k++)
		CHECK(fmt_c3d_writer_frame(w, (uint64_t)k, fr[k]) == 0, "frame %d", k);
	FILE *f = fopen(path, "wb");
	CHECK(f && fmt_c3d_writer_finish(w, f, &err) == 0, "finish: %s", err.msg);
	if (f)
		fclose(f);
	fmt_c3d_writer_destroy(&w);
	CHECK(w == NULL, "destroy nulls");

	f = fopen(path, "rb");
	static unsigned char b[65536];
	size_t len = f ? fread(b, 1, sizeof(b), f) : 0;
	if (f)
		fclose(f);
	CHECK(len >= 3 * 512 && len % 512 == 0, "file of %zu bytes: whole 512-byte blocks", len);
	/* header section */
	CHECK(b[0] == 2 && b[1] == 0x50, "word 1: parameter block 2, key 0x50 (%d, %#x)", b[0], b[1]);
	CHECK(u16(b + 2) == 2, "word 2: points %u", u16(b + 2));
	CHECK(u16(b + 4) == 0, "word 3: analog measurements %u", u16(b + 4));
	CHECK(u16(b + 6) == 1 && u16(b + 8) == 3, "words 4-5: frames %u..%u", u16(b + 6), u16(b + 8));
	CHECK(f32(b + 12) == -1.0f, "words 7-8: scale %g (negative = float)", f32(b + 12));
	CHECK(f32(b + 20) == 120.0f, "words 11-12: rate %g", f32(b + 20));
	/* parameter section */
	const unsigned char *p = b + 512;
	CHECK(p[1] == 0x50 && p[3] == 84, "parameter header: key %#x, processor %d (84 = Intel)",
	      p[1], p[3]);
	int nblk = p[2];
	unsigned dstart = u16(b + 16);
	CHECK(nblk >= 1 && dstart == 2u + (unsigned)nblk,
	      "word 9: DATA_START %u = 2 + %d parameter blocks", dstart, nblk);
	rec r[64];
	int ended;
	int n = walk(p, (size_t)nblk * 512, r, 64, &ended);
	CHECK(ended, "the record chain ends with a 0 offset (%d records)", n);
	const rec *q;
	CHECK((q = find(r, n, "POINT", "USED")) && q->type == 2 && q->ndim == 0 &&
	      u16(q->data) == 2, "POINT:USED int16 scalar 2");
	CHECK((q = find(r, n, "POINT", "SCALE")) && q->type == 4 && f32(q->data) == -1.0f,
	      "POINT:SCALE float -1");
	CHECK((q = find(r, n, "POINT", "RATE")) && q->type == 4 && f32(q->data) == 120.0f,
	      "POINT:RATE 120");
	CHECK((q = find(r, n, "POINT", "FRAMES")) && q->type == 2 && u16(q->data) == 3,
	      "POINT:FRAMES 3");
	CHECK((q = find(r, n, "POINT", "DATA_START")) && q->type == 2 && u16(q->data) == dstart,
	      "POINT:DATA_START = header word 9");
	CHECK((q = find(r, n, "POINT", "UNITS")) && q->type == -1 && q->ndim == 1 &&
	      q->dim[0] == 2 && !memcmp(q->data, "mm", 2), "POINT:UNITS 'mm'");
	CHECK((q = find(r, n, "POINT", "LABELS")) && q->type == -1 && q->ndim == 2 &&
	      q->dim[0] == 8 && q->dim[1] == 2 && !memcmp(q->data, "A       LONGNAME", 16),
	      "POINT:LABELS char[8][2], space padded");
	CHECK((q = find(r, n, "POINT", "DESCRIPTIONS")) && q->type == -1 && q->ndim == 2 &&
	      q->dim[1] == 2, "POINT:DESCRIPTIONS char[.][2]");
	CHECK((q = find(r, n, "TRIAL", "ACTUAL_START_FIELD")) && q->type == 2 && q->ndim == 1 &&
	      q->dim[0] == 2 && u16(q->data) == 1 && u16(q->data + 2) == 0,
	      "TRIAL:ACTUAL_START_FIELD (1, 0)");
	CHECK((q = find(r, n, "TRIAL", "ACTUAL_END_FIELD")) && q->type == 2 && u16(q->data) == 3 &&
	      u16(q->data + 2) == 0, "TRIAL:ACTUAL_END_FIELD (3, 0)");
	CHECK((q = find(r, n, "MOCAPD", "RESIDUALS")) && q->type == -1, "MOCAPD:RESIDUALS");
	/* data section */
	const unsigned char *d = b + (dstart - 1) * 512;
	for (int k = 0; k < 3; k++)
		for (int i = 0; i < 8; i++)
			CHECK(f32(d + 32 * k + 4 * i) == fr[k][i], "frame %d word %d: %g want %g", k, i,
			      f32(d + 32 * k + 4 * i), fr[k][i]);
	/* read back */
	fmt_reader *rd = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(rd != NULL, "read back: %s", err.msg);
	if (rd) {
		const fmt_info *in = fmt_reader_info(rd);
		CHECK(in->format == FMT_C3D && in->n_markers == 2 && in->n_frames == 3 &&
		      in->rate == 120 && !strcmp(in->names[1], "LONGNAME"), "read-back info");
		double pos[6], t;
		for (int k = 0; k < 3 && fmt_reader_next(rd, pos, &t, &err) == 1; k++)
			for (int m = 0; m < 2; m++)
				for (int a = 0; a < 3; a++) {
					double want = fr[k][4 * m + 3] < 0 ? NAN : fr[k][4 * m + a];
					CHECK(isnan(want) ? isnan(pos[3 * m + a]) : pos[3 * m + a] == want,
					      "read back frame %d marker %d axis %d: %g", k, m, a,
					      pos[3 * m + a]);
				}
		fmt_reader_destroy(&rd);
	}
	unlink(path);
	rmdir(dir);
	return test_done("formats_c3d_write");
}
