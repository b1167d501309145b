/* client/synth/synth_out.c — mocap-synth writers: marker CSV (DESIGN section 5), Motion Analysis HTR, and
 * a fast exact "%.17g" (glibc's exact conversion costs ~0.4 us a number, too slow for 1.6 M numbers).
 *
 * g17: x = m * 2^e exactly; q = round-half-even(m * 10^k / 2^-e) in 128-bit integers with k chosen
 * so q has 17 digits; then %g's fixed-notation layout with trailing zeros removed. Outside
 * [1e-4, 1e15) (and for 0, NaN, inf) it falls back to snprintf. tests/cli/test_synth_fmt checks it.
 */
#include "client/synth/synth_out.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

__extension__ typedef unsigned __int128 u128;

static u128 pow10_u128(int k)
{
	u128 p = 1;
	while (k-- > 0)
		p *= 10;
	return p;
}

size_t synth_fmt_g17(char *buf, double x)
{
	double ax = fabs(x);
	if (!(ax >= 1e-4 && ax < 1e15))
		return (size_t)snprintf(buf, 32, "%.17g", x);
	uint64_t bits;
	memcpy(&bits, &x, sizeof bits);
	uint64_t m = (bits & ((1ULL << 52) - 1)) | (1ULL << 52);
	int sh = 1075 - (int)((bits >> 52) & 0x7ff); /* x = m / 2^sh; sh >= 3 in this range */
	/* decimal exponent estimate from the binary one (may be 1 low; the loop corrects it) */
	int X = (int)floor((double)(52 - sh) * 0.30102999566398120);
	const uint64_t lo = 10000000000000000ULL, hi = 100000000000000000ULL; /* 1e16, 1e17 */
	uint64_t q = 0;
	for (int iter = 0; iter < 4; iter++) {
		int k = 16 - X; /* 2 .. 20 */
		u128 num = (u128)m * pow10_u128(k);
		u128 qq = num >> sh;
		if (qq < lo) {
			X--;
			continue;
		}
		if (qq >= hi) {
			X++;
			continue;
		}
		u128 rem = num - (qq << sh), half = (u128)1 << (sh - 1);
		if (rem > half || (rem == half && (qq & 1)))
			qq++;
		if (qq == hi) {
			qq = lo;
			X++;
		}
		q = (uint64_t)qq;
		break;
	}
	if (!q)
		return (size_t)snprintf(buf, 32, "%.17g", x);
	char d[17];
	for (int i = 16; i >= 0; i--) {
		d[i] = (char)('0' + q % 10);
		q /= 10;
	}
	char *p = buf;
	if (x < 0)
		*p++ = '-';
	int nd = 17;
	if (X >= 0) { /* X + 1 integer digits, 16 - X fraction digits */
		memcpy(p, d, (size_t)X + 1);
		p += X + 1;
		int nf = 16 - X;
		while (nf > 0 && d[X + nf] == '0')
			nf--;
		if (nf > 0) {
			*p++ = '.';
			memcpy(p, d + X + 1, (size_t)nf);
			p += nf;
		}
	} else { /* 0.000ddd */
		*p++ = '0';
		*p++ = '.';
		for (int i = 0; i < -X - 1; i++)
			*p++ = '0';
		while (nd > 0 && d[nd - 1] == '0')
			nd--;
		memcpy(p, d, (size_t)nd);
		p += nd;
	}
	*p = '\0';
	return (size_t)(p - buf);
}

/* ---- CSV ------------------------------------------------------------------------------------- */

int synth_write_csv(synth_gen *g, FILE *out)
{
	const synth_skel *s = synth_gen_skel(g);
	fputs("time", out);
	for (size_t i = 0; i < s->n; i++)
		fprintf(out, ",%s_x,%s_y,%s_z", s->m[i].name, s->m[i].name, s->m[i].name);
	fputc('\n', out);
	/* one row: 24 + 3 * 25 bytes per marker is the most g17 can need */
	size_t cap = 32 + s->n * 3 * 26 + 2;
	char *row = malloc(cap);
	if (!row)
		return -ENOMEM;
	synth_gen_rewind(g);
	synth_frame f;
	while (synth_gen_next(g, &f) == 1) {
		char *p = row;
		p += synth_fmt_g17(p, f.t);
		for (size_t c = 0; c < 3 * s->n; c++) {
			*p++ = ',';
			if (!isnan(f.pos[c]))
				p += synth_fmt_g17(p, f.pos[c]);
		}
		*p++ = '\n';
		if (fwrite(row, 1, (size_t)(p - row), out) != (size_t)(p - row))
			break;
	}
	free(row);
	return ferror(out) ? -EIO : 0;
}

/* ---- HTR ------------------------------------------------------------------------------------- */

/* Tremor and noise live in the segment translations: the CSV position of joint j is
 * o_j = o_p + R_p (offset_j + t_j) with o_p the parent's (noisy) origin and R_p its clean global
 * rotation, so t_j = R_p^T (d_j - d_p); the root gets t = sway + d_root. Rotations are the clean
 * gesture angles, base rotations are zero, base translations the bone offsets. */
int synth_write_htr(synth_gen *g, FILE *out)
{
	const synth_skel *s = synth_gen_skel(g);
	const synth_options *o = synth_gen_options(g);
	size_t nseg = s->n_joints;
	/* at most 2^26 segment-frames (3 GiB of rows); beyond that, write CSV instead */
	if (o->frames > ((uint64_t)1 << 26) / (nseg ? nseg : 1))
		return -ENOMEM;
	size_t *seg = malloc(nseg * sizeof *seg);
	double *rows = malloc(o->frames * nseg * 6 * sizeof *rows);
	if (!seg || !rows) {
		free(seg);
		free(rows);
		return -ENOMEM;
	}
	size_t k = 0;
	for (size_t i = 0; i < s->n; i++)
		if (s->m[i].is_joint)
			seg[k++] = i;

	synth_gen_rewind(g);
	synth_frame f;
	while (synth_gen_next(g, &f) == 1) {
		for (size_t j = 0; j < nseg; j++) {
			size_t i = seg[j];
			const synth_marker *m = &s->m[i];
			double *r = rows + (f.index * nseg + j) * 6;
			if (m->parent < 0) {
				for (int a = 0; a < 3; a++)
					r[a] = f.root_t[a] + f.disp[3 * i + a];
			} else {
				size_t p = (size_t)m->parent;
				const double *R = f.rot + 9 * p;
				double dd[3];
				for (int a = 0; a < 3; a++)
					dd[a] = f.disp[3 * i + a] - f.disp[3 * p + a];
				for (int a = 0; a < 3; a++) /* R^T dd */
					r[a] = R[a] * dd[0] + R[3 + a] * dd[1] + R[6 + a] * dd[2];
			}
			for (int a = 0; a < 3; a++)
				r[3 + a] = f.ang[3 * i + a];
		}
	}

	fprintf(out, "# Motion Analysis HTR written by mocap-synth (synthetic signer)\n"
		"[Header]\nFileType htr\nDataType HTRS\nFileVersion 1\nNumSegments %zu\n"
		"NumFrames %llu\nDataFrameRate ", nseg, (unsigned long long)o->frames);
	char b[40];
	synth_fmt_g17(b, o->rate);
	fprintf(out, "%s\nEulerRotationOrder ZYX\nCalibrationUnits mm\nRotationUnits Degrees\n"
		"GlobalAxisofGravity Y\nBoneLengthAxis Y\nScaleFactor 1.0\n", b);
	fputs("[SegmentNames&Hierarchy]\n", out);
	for (size_t j = 0; j < nseg; j++) {
		const synth_marker *m = &s->m[seg[j]];
		fprintf(out, "%s\t%s\n", m->name, m->parent < 0 ? "GLOBAL" : s->m[m->parent].name);
	}
	fputs("[BasePosition]\n", out);
	for (size_t j = 0; j < nseg; j++) {
		const synth_marker *m = &s->m[seg[j]];
		/* bone length: to the first child joint (0 for a leaf) */
		double len = 0;
		for (size_t c = seg[j] + 1; c < s->n; c++)
			if (s->m[c].is_joint && s->m[c].parent == (int)seg[j]) {
				const double *v = s->m[c].offset;
				len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
				break;
			}
		fprintf(out, "%s", m->name);
		for (int a = 0; a < 3; a++) {
			synth_fmt_g17(b, m->offset[a]);
			fprintf(out, "\t%s", b);
		}
		synth_fmt_g17(b, len);
		fprintf(out, "\t0\t0\t0\t%s\n", b);
	}
	size_t cap = 32 + 6 * 26 + 8;
	char line[32 + 6 * 26 + 8];
	for (size_t j = 0; j < nseg; j++) {
		fprintf(out, "[%s]\n", s->m[seg[j]].name);
		for (uint64_t n = 0; n < o->frames; n++) {
			const double *r = rows + (n * nseg + j) * 6;
			char *p = line + snprintf(line, cap, "%llu", (unsigned long long)n + 1);
			for (int a = 0; a < 6; a++) {
				*p++ = '\t';
				p += synth_fmt_g17(p, r[a]);
			}
			memcpy(p, "\t1\n", 3);
			p += 3;
			fwrite(line, 1, (size_t)(p - line), out);
		}
	}
	fputs("[EndOfFile]\n", out);
	free(seg);
	free(rows);
	return ferror(out) ? -EIO : 0;
}
