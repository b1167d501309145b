/* num/numrow.h — the numbers of a text row many at a time (AVX2 where the CPU has it).
 *
 * The text readers' rows are mostly plain decimals as writers print them ("%f", "%.4f",
 * "%.5f", "%.17g", frame numbers): an optional '-', 1..19 digits with at most one '.' between two
 * of them, 24 bytes at most. num_numrow_parse reads a run of such numbers from a row: the row's
 * bytes are classified 64 at a time (digits, points, separators, the row's end) into bit masks,
 * each token's extent and shape come from those masks with a few bit operations, and its digits
 * are right-aligned and the point squeezed out by one byte shuffle per 16 bytes, then folded by
 * three multiply-adds. Up to 15 digits (m < 2^53) the value is m / 10^f by one IEEE division,
 * correctly rounded (Clinger's fast path); longer ones (the CSV writer's 17 digits) take the
 * 128-bit product of num_fastfloat_wide_frac, which declines the near-halfway cases. Either way
 * bit for bit what strtod gives, signed zeros included. Anything else (another shape, an empty
 * cell, a long token, a declined conversion, the last 80 bytes before the readable limit, a CPU
 * without AVX2) ends the run: the caller goes on from there with its general path. Pure: no
 * I/O, no allocation.
 */
#ifndef MOCAP_NUM_NUMROW_H
#define MOCAP_NUM_NUMROW_H

#include <stddef.h>

/* How numbers are separated. */
typedef enum num_numrow_sep {
	NUM_NUMROW_BLANKS, /* a run of spaces, tabs and CRs (HTR, BVH) */
	NUM_NUMROW_TAB,    /* exactly one tab (TRC: two tabs are an empty cell) */
	NUM_NUMROW_COMMA,  /* exactly one comma (marker CSV) */
} num_numrow_sep;

/* Parse up to max numbers of the shape above from s, which points at the first number's first
 * byte; each number must be followed by a separator of kind sep or by the row's end (NUL).
 * Stores them in out[0..n) and returns n (0..max); *end is set to the byte just after the n-th
 * number (s when n = 0): its separator, the NUL, or where the run stopped. The run stops after
 * max numbers, at the row's end, before the first token of another shape (the caller parses it),
 * or at a separator that does not start another number of the shape (TAB / COMMA: two in a
 * row). [s, limit) must be readable and hold the row's NUL; bytes after the NUL may be loaded
 * but never change the result. */
size_t num_numrow_parse(const char *s, const char *limit, num_numrow_sep sep, double *out,
			size_t max, const char **end);

/* 1 when num_numrow_parse has its vector form on this CPU (else it returns 0 at once). */
int num_numrow_available(void);

#endif
