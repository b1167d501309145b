/* num/fastfloat.c — see fastfloat.h. Digits are read by a loop that stops at the first byte
 * that is not a digit (the text is NUL-terminated, so no bounds test per digit; the digit count
 * is checked once afterwards), up to eight at a time from one load where eight bytes are
 * readable. Wide conversion (more than 53 bits of digits): integer arithmetic on the 128-bit
 * product of m with 5^q (exact) or with a 64-bit rounded 2^n / 5^q, whose top 64 bits are
 * rounded to 53 unless they sit too near a halfway point to be sure (the idea of Clinger's and
 * Lemire's fast paths). No x87, no long double. The writers' "i.f" shape (no exponent, up to
 * 7 integer digits, 19 in all) is read inline in fastfloat.h without loops over its digits,
 * where 24 bytes are readable; everything else here by the general digit loops. */
#include "num/fastfloat.h"

#include <float.h>
#include <stdint.h>
#include <string.h>

/* The shared pieces of fastfloat.h under short names. */
#define POW10D NUM_FASTFLOAT_POW10D
#define POW10U NUM_FASTFLOAT_POW10U
#define eight_digits num_fastfloat_eight_digits
#define non_digits num_fastfloat_non_digits
#define convert num_fastfloat_convert
#define FF_SWAR NUM_FASTFLOAT_SWAR

#ifdef __SIZEOF_INT128__
__extension__ typedef unsigned __int128 u128;

/* 5^q, exact (5^27 < 2^63). */
static const uint64_t POW5[28] = {
	1ull, 5ull, 25ull, 125ull,
	625ull, 3125ull, 15625ull, 78125ull,
	390625ull, 1953125ull, 9765625ull, 48828125ull,
	244140625ull, 1220703125ull, 6103515625ull, 30517578125ull,
	152587890625ull, 762939453125ull, 3814697265625ull, 19073486328125ull,
	95367431640625ull, 476837158203125ull, 2384185791015625ull, 11920928955078125ull,
	59604644775390625ull, 298023223876953125ull, 1490116119384765625ull, 7450580596923828125ull,
};

#endif

/* Append the digits at p to *m (which wraps after 19 digits; the caller counts them) and return
 * the first byte after them. Where eight bytes are readable below limit they come from one
 * 64-bit load: x = byte ^ '0' is 0..9 exactly for a digit, (x & 0x7f) + 0x76 reaches bit 7 iff
 * x & 0x7f >= 10 and x's own bit 7 catches the rest (no carry between bytes), so the lowest flag
 * gives the number k of leading digits; shifting those to the top leaves k digits after 8 - k
 * leading zeros, and the bytes after them drop out. */
static inline const char *take_digits(const char *p, const char *limit, uint64_t *m)
{
#if FF_SWAR
	while (limit - p >= 8) {
		uint64_t w;
		memcpy(&w, p, 8);
		uint64_t x = w ^ 0x3030303030303030ull, bad = non_digits(x);
		if (!bad) {
			*m = *m * 100000000 + eight_digits(x);
			p += 8;
			continue;
		}
		unsigned k = (unsigned)__builtin_ctzll(bad) / 8;
		if (k) {
			*m = *m * POW10U[k] + eight_digits(x << (8 * (8 - k)));
			p += k;
		}
		return p;
	}
#else
	(void)limit;
#endif
	unsigned d;
	while ((d = (unsigned char)(*p - '0')) < 10) {
		*m = *m * 10 + d;
		p++;
	}
	return p;
}

#if FF_SWAR
/* The common shape "ddd.fff" from one load of the eight bytes at p: 1..7 integer digits, the
 * point, then fraction digits. The point is squeezed out (the bytes after it move down one, the
 * top byte is marked as no digit) and up to 7 digits are folded at once into *m. Returns the
 * bytes taken (digits and point; 8 means all seven digit slots were digits and the fraction may
 * go on) with *frac = fraction digits taken, or 0 when the bytes do not have this shape. */
static inline unsigned point_chunk(const char *p, uint64_t *m, unsigned *frac)
{
	uint64_t w;
	memcpy(&w, p, 8);
	uint64_t x = w ^ 0x3030303030303030ull, bad = non_digits(x);
	if (!bad)
		return 0;
	unsigned k = (unsigned)__builtin_ctzll(bad) / 8;
	if (!k || p[k] != '.')
		return 0;
	uint64_t low = ((uint64_t)1 << (8 * k)) - 1;
	x = (x & low) | ((x >> 8) & ~low) | 0x8000000000000000ull;
	unsigned k2 = (unsigned)__builtin_ctzll(non_digits(x)) / 8; /* k <= k2 <= 7 */
	*m = eight_digits(x << (8 * (8 - k2)));
	*frac = k2 - k;
	return k2 + 1;
}
#endif

int num_fastfloat_wide(uint64_t m, int exp10, int neg, double *out)
{
#ifdef __SIZEOF_INT128__
	/* Trailing zeros of m cost range, not accuracy: fold them into the exponent. */
	while (exp10 < -27 && m % 10 == 0) {
		m /= 10;
		exp10++;
	}
	if (exp10 < -27 || exp10 > 27)
		return 0;
	if (exp10 < 0)
		return num_fastfloat_wide_frac(m, (unsigned)-exp10, neg, out);
	/* x = m * 10^exp10 = p * 2^e2 exactly: p = m * 5^q, e2 = q, so the top 64 bits of p are
	 * below the scaled exact value by less than one unit. */
	u128 p = (u128)m * POW5[exp10];
	return num_fastfloat_round((uint64_t)(p >> 64), (uint64_t)p, exp10, 1, neg, out);
#else
	(void)m;
	(void)exp10;
	(void)neg;
	(void)out;
	return 0;
#endif
}

/* The longest number at the start of the NUL-terminated s; 1 with *out and *stop (the first
 * byte after it), 0 to decline. Reads bytes beyond the number's end only below limit. */
static inline __attribute__((always_inline)) int scan(const char *s, const char *limit,
						    double *out, const char **stop)
{
	const char *p = s;
	int neg = *p == '-';
	p += neg | (*p == '+');
	const char *first = p;
	uint64_t m = 0;       /* wraps past 19 digits; then nd > 19 declines below */
	int nd;               /* significant digits in m (here: leading zeros count too) */
	int exp10;            /* decimal exponent of m's last digit */
	int any;
#if FF_SWAR
	unsigned used, frac;
	if (limit - p >= 8 && (used = point_chunk(p, &m, &frac))) {
		p += used;
		nd = (int)used - 1;
		exp10 = -(int)frac;
		any = 1;
		if (used == 8 && (unsigned char)(*p - '0') < 10) {
			const char *q = p;
			p = take_digits(p, limit, &m);
			nd += (int)(p - q);
			exp10 -= (int)(p - q);
		}
	} else
#endif
	{
		while (*p == '0') /* leading zeros are not significant */
			p++;
		const char *sig = p;
		p = take_digits(p, limit, &m);
		nd = (int)(p - sig);
		exp10 = 0;
		any = p != first;
		if (*p == '.') {
			const char *f = ++p;
			if (nd == 0)
				while (*p == '0')
					p++;
			const char *q = p;
			p = take_digits(p, limit, &m);
			nd += (int)(p - q);
			exp10 = -(int)(p - f);
			any |= p != f;
		}
	}
	if (!any || nd > 19)
		return 0;
	if (*p == 'e' || *p == 'E') {
		p++;
		int eneg = *p == '-', e = 0;
		p += eneg | (*p == '+');
		const char *ed = p;
		unsigned d;
		while ((d = (unsigned char)(*p - '0')) < 10) {
			if (e < 100000)
				e = e * 10 + (int)d;
			p++;
		}
		if (p == ed)
			return 0;
		exp10 += eneg ? -e : e;
	}
	*stop = p;
	if (m == 0) {
		*out = num_fastfloat_signed(0.0, neg);
		return 1;
	}
	return convert(m, exp10, neg, out);
}

/* Digits at *p (below end) appended to *m, counting *digits: how many were taken, or -1 past
 * 19 significant digits. */
static int bounded_digits(const char **p, const char *end, uint64_t *m, int *digits)
{
	int k = 0;
	while (*p < end && (unsigned char)(**p - '0') < 10) {
		if (*digits == 19)
			return -1;
		*m = *m * 10 + (uint64_t)(*(*p)++ - '0');
		++*digits;
		k++;
	}
	return k;
}

int num_fastfloat_parse(const char *s, size_t n, double *out)
{
	/* Bounded digit loops: a copy into a NUL-terminated buffer for scan() would be read back
	 * by its 8-byte loads across several smaller stores, which the CPU cannot forward. */
	const char *p = s, *end = s + n;
	int neg = 0;
	if (p < end && (*p == '+' || *p == '-'))
		neg = *p++ == '-';
	uint64_t m = 0;
	int digits = 0, exp10 = 0, any = 0;
	while (p < end && *p == '0') { /* leading zeros are not significant */
		p++;
		any = 1;
	}
	int k = bounded_digits(&p, end, &m, &digits);
	if (k < 0)
		return 0;
	any |= k > 0;
	if (p < end && *p == '.') {
		p++;
		if (digits == 0)
			while (p < end && *p == '0') {
				p++;
				exp10--;
				any = 1;
			}
		k = bounded_digits(&p, end, &m, &digits);
		if (k < 0)
			return 0;
		exp10 -= k;
		any |= k > 0;
	}
	if (!any)
		return 0;
	if (p < end && (*p == 'e' || *p == 'E')) {
		p++;
		int eneg = 0, e = 0, ed = 0;
		if (p < end && (*p == '+' || *p == '-'))
			eneg = *p++ == '-';
		while (p < end && (unsigned char)(*p - '0') < 10) {
			if (e < 100000)
				e = e * 10 + (*p - '0');
			p++;
			ed++;
		}
		if (!ed)
			return 0;
		exp10 += eneg ? -e : e;
	}
	if (p != end)
		return 0;
	if (m == 0) {
		*out = num_fastfloat_signed(0.0, neg);
		return 1;
	}
	return convert(m, exp10, neg, out);
}

size_t num_fastfloat_prefix_general(const char *s, const char *limit, double *out)
{
	const char *stop;
	if (!scan(s, limit, out, &stop))
		return 0;
	return (size_t)(stop - s);
}
