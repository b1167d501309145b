/* formats/fastfloat.c — see fastfloat.h. The x87 extended type (64-bit significand) is what
 * gcc gives long double on x86-64; on a target where long double is not wider than double the
 * fast path declines everything and strtod does the work. */
#include "formats/fastfloat.h"

#include <float.h>
#include <stdint.h>
#include <string.h>

static const long double pow10l_tab[28] = {
	1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
	1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
	1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L,
};

int fmt_fastfloat_parse(const char *s, size_t n, double *out)
{
#if LDBL_MANT_DIG != 64 || !(defined(__x86_64__) || defined(__i386__))
	(void)s;
	(void)n;
	(void)out;
	return 0;
#else
	const char *p = s, *end = s + n;
	int neg = 0;
	if (p < end && (*p == '+' || *p == '-'))
		neg = *p++ == '-';
	uint64_t m = 0;
	int digits = 0;      /* significant digits taken into m */
	int exp10 = 0;       /* decimal exponent of m's last digit */
	int any = 0;
	while (p < end && *p == '0') { /* leading zeros are not significant */
		p++;
		any = 1;
	}
	while (p < end && *p >= '0' && *p <= '9') {
		if (digits == 19)
			return 0;
		m = m * 10 + (uint64_t)(*p++ - '0');
		digits++;
		any = 1;
	}
	if (p < end && *p == '.') {
		p++;
		if (digits == 0)
			while (p < end && *p == '0') {
				p++;
				exp10--;
				any = 1;
			}
		while (p < end && *p >= '0' && *p <= '9') {
			if (digits == 19)
				return 0;
			m = m * 10 + (uint64_t)(*p++ - '0');
			digits++;
			exp10--;
			any = 1;
		}
	}
	if (!any)
		return 0;
	if (p < end && (*p == 'e' || *p == 'E')) {
		p++;
		int eneg = 0, e = 0, ed = 0;
		if (p < end && (*p == '+' || *p == '-'))
			eneg = *p++ == '-';
		while (p < end && *p >= '0' && *p <= '9') {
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
		*out = neg ? -0.0 : 0.0;
		return 1;
	}
	/* Trailing zeros of m cost range, not accuracy: fold them into the exponent. */
	while (exp10 < -27 && m % 10 == 0) {
		m /= 10;
		exp10++;
	}
	if (exp10 < -27 || exp10 > 27)
		return 0;
	long double v = (long double)m; /* exact: m < 2^64 */
	v = exp10 >= 0 ? v * pow10l_tab[exp10] : v / pow10l_tab[-exp10];
	/* The 11 bits below double precision: near the halfway point 0x400, rounding the 64-bit
	 * result could differ from rounding the exact value. x87 layout: 64-bit significand with an
	 * explicit integer bit, then sign and 15-bit exponent (bias 16383). */
	struct {
		uint64_t mant;
		uint16_t se;
	} x;
	memcpy(&x, &v, 10);
	int e2 = (int)(x.se & 0x7fff) - 16383; /* v = mant * 2^(e2 - 63), mant in [2^63, 2^64) */
	if (e2 < DBL_MIN_EXP || e2 >= DBL_MAX_EXP - 1)
		return 0;                /* subnormal or near overflow: let strtod decide */
	unsigned low = (unsigned)(x.mant & 0x7ff);
	if (low >= 0x3ff && low <= 0x401)
		return 0;
	double d = (double)v;
	*out = neg ? -d : d;
	return 1;
#endif
}
