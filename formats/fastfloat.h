/* formats/fastfloat.h — exact decimal-to-double conversion for the common case, faster than strtod.
 *
 * A plain decimal [+-]digits[.digits][(e|E)[+-]digits] with at most 19 significant digits and a
 * decimal exponent within +-27 is m * 10^e with m < 2^64. Conversion: when m <= 2^53 and |e| <= 22
 * both m and 10^|e| are exact doubles, so one IEEE multiplication or division is correctly
 * rounded (Clinger's fast path). Otherwise the 128-bit product of m with 5^e (exact) or with
 * 2^n / 5^-e rounded to 64 bits is within two units of the exact value's top 64 bits; rounding
 * those to double is then exact unless their 11 dropped bits sit within three units of the
 * halfway pattern. Those rare cases, and everything else, are left to strtod by the caller.
 */
#ifndef MOCAP_FORMATS_FASTFLOAT_H
#define MOCAP_FORMATS_FASTFLOAT_H

#include <float.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Parse s[0..n) (no surrounding blanks). Returns 1 with *out set when the fast path applies and
 * the result is certainly the correctly rounded double (as strtod gives); 0 when the caller must
 * use strtod (syntax it does not cover, too many digits, large exponents, subnormal or overflowing
 * results, or a near-halfway case). Never reads past s + n. */
int fmt_fastfloat_parse(const char *s, size_t n, double *out);

/* Parse the number at the start of the NUL-terminated s: the longest prefix of the form above.
 * Returns the number of bytes it spans (> 0) with *out the correctly rounded double, or 0 when
 * there is no such prefix or the fast path declines it (the caller then finds the cell's end
 * itself and uses fmt_fastfloat_parse / strtod). A prefix that ends in an incomplete exponent
 * ("1e", "1e+") is declined, not shortened. [s, limit) must be readable (limit >= the NUL + 1):
 * digits are loaded eight at a time where they fit below limit; bytes after the number's end
 * may be loaded but do not change the result. Inline (the common shape; the rest out of line):
 * the readers call it for every number. */
static inline size_t fmt_fastfloat_prefix(const char *s, const char *limit, double *out);

/* The general form of fmt_fastfloat_prefix (any shape), out of line. */
size_t fmt_fastfloat_prefix_general(const char *s, const char *limit, double *out);

/* m * 10^exp10 (m > 0, -27 <= exp10 <= 27 after folding trailing zeros) correctly rounded by
 * 128-bit integer arithmetic into *out (sign from neg): 1, or 0 when that is not certain (near
 * halfway, subnormal, overflow, no 128-bit integers). */
int fmt_fastfloat_wide(uint64_t m, int exp10, int neg, double *out);

/* The inline part: what the readers call for every number. */

static const double FMT_FASTFLOAT_POW10D[23] = {
	1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

static const uint64_t FMT_FASTFLOAT_POW10U[20] = {
	1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull, 100000000ull,
	1000000000ull, 10000000000ull, 100000000000ull, 1000000000000ull, 10000000000000ull,
	100000000000000ull, 1000000000000000ull, 10000000000000000ull, 100000000000000000ull,
	1000000000000000000ull, 10000000000000000000ull,
};

/* m * 10^exp10 (m > 0) correctly rounded, or 0 when that is not certain. Clinger's case: both
 * operands exact doubles, one correctly rounded IEEE operation (no x87 double rounding). */
static inline __attribute__((always_inline)) int fmt_fastfloat_convert(uint64_t m, int exp10,
									 int neg, double *out)
{
#if FLT_EVAL_METHOD == 0
	if (m <= (uint64_t)1 << 53 && exp10 >= -22 && exp10 <= 22) {
		double d = (double)m;
		d = exp10 < 0 ? d / FMT_FASTFLOAT_POW10D[-exp10] : d * FMT_FASTFLOAT_POW10D[exp10];
		*out = neg ? -d : d;
		return 1;
	}
#endif
	return fmt_fastfloat_wide(m, exp10, neg, out);
}

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define FMT_FASTFLOAT_SWAR 1
/* Value of the eight digits x (each byte 0..9, first digit in the low byte): d0 * 10 + d1 per
 * 16-bit lane (<= 99), then * 100 per 32-bit lane (<= 9999), then * 10000; no lane overflows. */
static inline uint64_t fmt_fastfloat_eight_digits(uint64_t x)
{
	x = (x * 10 + (x >> 8)) & 0x00ff00ff00ff00ffull;
	x = (x * 100 + (x >> 16)) & 0x0000ffff0000ffffull;
	return (x * 10000 + (x >> 32)) & 0xffffffffull;
}

/* Bit 7 of each byte of x (digits xor '0') set where the byte is not a digit: x = byte ^ '0' is
 * 0..9 exactly for a digit, (x & 0x7f) + 0x76 reaches bit 7 iff x & 0x7f >= 10 and x's own bit 7
 * catches the rest (no carry between bytes). */
static inline uint64_t fmt_fastfloat_non_digits(uint64_t x)
{
	return (((x & 0x7f7f7f7f7f7f7f7full) + 0x7676767676767676ull) | x) & 0x8080808080808080ull;
}

/* The writers' shape "i.f" without exponent, 1..7 integer digits, 19 digits at most ("%f",
 * "%.4f", "%.17g" mostly), read without a loop over the digits and no branch on their count
 * beyond short / long. The first 16 bytes are loaded at once; the point (the first non-digit,
 * at k) is squeezed out of them, leaving 15 digit slots d0 (8) and d1 (7, its top byte marked
 * as no digit). A number that ends within them (14 digits at most, always Clinger's case) is
 * folded from one or two words; a longer one takes up to 4 more digits from bytes 16..23.
 * Needs 24 readable bytes at p. Returns 1 with *out and *stop, 0 when the text has another
 * shape (the general scan decides), -1 when the conversion declines (strtod's). */
static inline int fmt_fastfloat_point_number(const char *p, int neg, double *out,
					     const char **stop)
{
	uint64_t w0, w1;
	memcpy(&w0, p, 8);
	memcpy(&w1, p + 8, 8);
	uint64_t x = w0 ^ 0x3030303030303030ull, x1 = w1 ^ 0x3030303030303030ull;
	uint64_t bad = fmt_fastfloat_non_digits(x);
	if (!bad)
		return 0;
	unsigned k = (unsigned)__builtin_ctzll(bad) / 8;
	if (!k || ((x >> (8 * k)) & 0xff) != ('.' ^ '0'))
		return 0;
	uint64_t low = ((uint64_t)1 << (8 * k)) - 1;
	uint64_t d0 = (x & low) | ((x >> 8) & ~low) | (x1 << 56);
	uint64_t d1 = (x1 >> 8) | 0x8000000000000000ull;
	uint64_t b0 = fmt_fastfloat_non_digits(d0), b1 = fmt_fastfloat_non_digits(d1);
	unsigned nd = b0 ? (unsigned)__builtin_ctzll(b0) / 8 : 8 + (unsigned)__builtin_ctzll(b1) / 8;
	if (nd < 15) { /* the short case: the number ends at byte nd + 1 */
		unsigned nf = nd - k;
		unsigned t = (unsigned)((nd < 8 ? d0 >> (8 * nd) : d1 >> (8 * (nd - 8))) & 0xff);
		if (!nf || ((t ^ '0') | 0x20) == 'e')
			return 0;
		uint64_t m = nd <= 8 ? fmt_fastfloat_eight_digits(d0 << (8 * (8 - nd))) :
			fmt_fastfloat_eight_digits(d0) * FMT_FASTFLOAT_POW10U[nd - 8] +
			fmt_fastfloat_eight_digits(d1 << (8 * (16 - nd)));
		*stop = p + nd + 1;
		double d = (double)m / FMT_FASTFLOAT_POW10D[nf]; /* m < 10^14, nf <= 14: exact */
		*out = neg ? -d : d;
		return 1;
	}
	/* the long case: all 15 slots are digits; up to 4 more (19 in all) from the next load */
	uint64_t w2;
	memcpy(&w2, p + 16, 8);
	uint64_t x2 = w2 ^ 0x3030303030303030ull, b2 = fmt_fastfloat_non_digits(x2);
	if (!b2)
		return 0;
	unsigned extra = (unsigned)__builtin_ctzll(b2) / 8, s2 = 8 * (8 - extra);
	unsigned t = (unsigned)((x2 >> (8 * extra)) & 0xff);
	if (extra > 4 || ((t ^ '0') | 0x20) == 'e')
		return 0;
	nd = 15 + extra;
	uint64_t m = fmt_fastfloat_eight_digits(d0) * FMT_FASTFLOAT_POW10U[7 + extra] +
		     fmt_fastfloat_eight_digits(d1 << 8) * FMT_FASTFLOAT_POW10U[extra] +
		     fmt_fastfloat_eight_digits((x2 << (s2 / 2)) << (s2 - s2 / 2)); /* extra 0 */
	*stop = p + nd + 1; /* m < 10^nd <= 10^19 */
	if (m == 0) {
		*out = neg ? -0.0 : 0.0;
		return 1;
	}
	return fmt_fastfloat_convert(m, -(int)(nd - k), neg, out) ? 1 : -1;
}
#else
#define FMT_FASTFLOAT_SWAR 0
#endif

static inline size_t fmt_fastfloat_prefix(const char *s, const char *limit, double *out)
{
#if FMT_FASTFLOAT_SWAR
	const char *p = s + (*s == '-' || *s == '+'), *stop;
	if (limit - p >= 24) {
		int r = fmt_fastfloat_point_number(p, *s == '-', out, &stop);
		if (r)
			return r > 0 ? (size_t)(stop - s) : 0;
	}
#endif
	return fmt_fastfloat_prefix_general(s, limit, out);
}

#endif
