/* num/numfmt.c — doubles and integers to decimal text (see numfmt.h): 12 or 15 significant
 * digits by scaling with a table of powers of ten and printing the rounded integer (no
 * snprintf), the shortest round trip of 15, 16 or 17 digits, unsigned integers exactly.
 */
#include "num/numfmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 10^k, k = 0..308, each the correctly rounded double of its literal (exact up to 1e22). */
static const double pow10_tab[309] = {
	1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23,
	1e24, 1e25, 1e26, 1e27, 1e28, 1e29, 1e30, 1e31, 1e32, 1e33, 1e34, 1e35,
	1e36, 1e37, 1e38, 1e39, 1e40, 1e41, 1e42, 1e43, 1e44, 1e45, 1e46, 1e47,
	1e48, 1e49, 1e50, 1e51, 1e52, 1e53, 1e54, 1e55, 1e56, 1e57, 1e58, 1e59,
	1e60, 1e61, 1e62, 1e63, 1e64, 1e65, 1e66, 1e67, 1e68, 1e69, 1e70, 1e71,
	1e72, 1e73, 1e74, 1e75, 1e76, 1e77, 1e78, 1e79, 1e80, 1e81, 1e82, 1e83,
	1e84, 1e85, 1e86, 1e87, 1e88, 1e89, 1e90, 1e91, 1e92, 1e93, 1e94, 1e95,
	1e96, 1e97, 1e98, 1e99, 1e100, 1e101, 1e102, 1e103, 1e104, 1e105, 1e106, 1e107,
	1e108, 1e109, 1e110, 1e111, 1e112, 1e113, 1e114, 1e115, 1e116, 1e117, 1e118, 1e119,
	1e120, 1e121, 1e122, 1e123, 1e124, 1e125, 1e126, 1e127, 1e128, 1e129, 1e130, 1e131,
	1e132, 1e133, 1e134, 1e135, 1e136, 1e137, 1e138, 1e139, 1e140, 1e141, 1e142, 1e143,
	1e144, 1e145, 1e146, 1e147, 1e148, 1e149, 1e150, 1e151, 1e152, 1e153, 1e154, 1e155,
	1e156, 1e157, 1e158, 1e159, 1e160, 1e161, 1e162, 1e163, 1e164, 1e165, 1e166, 1e167,
	1e168, 1e169, 1e170, 1e171, 1e172, 1e173, 1e174, 1e175, 1e176, 1e177, 1e178, 1e179,
	1e180, 1e181, 1e182, 1e183, 1e184, 1e185, 1e186, 1e187, 1e188, 1e189, 1e190, 1e191,
	1e192, 1e193, 1e194, 1e195, 1e196, 1e197, 1e198, 1e199, 1e200, 1e201, 1e202, 1e203,
	1e204, 1e205, 1e206, 1e207, 1e208, 1e209, 1e210, 1e211, 1e212, 1e213, 1e214, 1e215,
	1e216, 1e217, 1e218, 1e219, 1e220, 1e221, 1e222, 1e223, 1e224, 1e225, 1e226, 1e227,
	1e228, 1e229, 1e230, 1e231, 1e232, 1e233, 1e234, 1e235, 1e236, 1e237, 1e238, 1e239,
	1e240, 1e241, 1e242, 1e243, 1e244, 1e245, 1e246, 1e247, 1e248, 1e249, 1e250, 1e251,
	1e252, 1e253, 1e254, 1e255, 1e256, 1e257, 1e258, 1e259, 1e260, 1e261, 1e262, 1e263,
	1e264, 1e265, 1e266, 1e267, 1e268, 1e269, 1e270, 1e271, 1e272, 1e273, 1e274, 1e275,
	1e276, 1e277, 1e278, 1e279, 1e280, 1e281, 1e282, 1e283, 1e284, 1e285, 1e286, 1e287,
	1e288, 1e289, 1e290, 1e291, 1e292, 1e293, 1e294, 1e295, 1e296, 1e297, 1e298, 1e299,
	1e300, 1e301, 1e302, 1e303, 1e304, 1e305, 1e306, 1e307, 1e308,
};

static const char digits2[201] =
	"00010203040506070809101112131415161718192021222324252627282930313233343536373839"
	"40414243444546474849505152535455565758596061626364656667686970717273747576777879"
	"8081828384858687888990919293949596979899";

/* Decimal digits of v into the end of buf[20]; returns the first digit's position. */
static size_t u64_digits(uint64_t v, char *buf)
{
	size_t p = 20;
	while (v >= 100) {
		unsigned d = (unsigned)(v % 100) * 2;
		v /= 100;
		buf[--p] = digits2[d + 1];
		buf[--p] = digits2[d];
	}
	if (v >= 10) {
		unsigned d = (unsigned)v * 2;
		buf[--p] = digits2[d + 1];
		buf[--p] = digits2[d];
	} else {
		buf[--p] = (char)('0' + v);
	}
	return p;
}

/* The 12 decimal digits of r (1e11 <= r < 1e12) as text: bytes 0..7 in *hi, 8..11 in the low
 * half of *lo (memory order, little-endian words): two 6-digit halves in 32-bit arithmetic, two
 * digits per table lookup, put together in registers (text assembled from small stores and read
 * back by one wide load would stall on store forwarding). */
static inline void digits12(uint64_t r, uint64_t *hi, uint64_t *lo)
{
	uint32_t h = (uint32_t)(r / 1000000u), l = (uint32_t)(r % 1000000u);
	uint16_t p[6];
	uint32_t a = h / 10000u, b = h % 10000u, c = l / 10000u, d = l % 10000u;
	memcpy(&p[0], digits2 + 2 * a, 2);
	memcpy(&p[1], digits2 + 2 * (b / 100u), 2);
	memcpy(&p[2], digits2 + 2 * (b % 100u), 2);
	memcpy(&p[3], digits2 + 2 * c, 2);
	memcpy(&p[4], digits2 + 2 * (d / 100u), 2);
	memcpy(&p[5], digits2 + 2 * (d % 100u), 2);
	*hi = (uint64_t)p[0] | (uint64_t)p[1] << 16 | (uint64_t)p[2] << 32 | (uint64_t)p[3] << 48;
	*lo = (uint64_t)p[4] | (uint64_t)p[5] << 16;
}

/* a * 10^s for a > 0 finite, s in [-297, 335] (the range the formatter needs). */
static inline double scale10(double a, int s)
{
	if (s >= 0) {
		if (s > 308) {
			a *= 1e30; /* denormal inputs: lift first so 10^s stays in range */
			s -= 30;
		}
		return a * pow10_tab[s];
	}
	return a / pow10_tab[-s]; /* one correctly rounded division: better than * 10^-k */
}

/* The digits of r (10^14 <= r < 10^15) into d[15]. */
static inline void digits15(uint64_t r, char *d)
{
	char b[20];
	size_t p = u64_digits(r, b);
	memcpy(d, b + p, 15); /* p == 5 */
}

/* v with P (12 or 15) significant digits: the routine of num_fmt_double (see numfmt.h).
 * P is a constant at each call, so the branches on it fold away. Writes at most 31 bytes. */
__attribute__((always_inline)) static inline size_t fmt_sig(double v, char *out, const int P)
{
	if (!isfinite(v)) {
		memcpy(out, "null", 5);
		return 4;
	}
	if (v == 0) {
		out[0] = '0';
		out[1] = '\0';
		return 1;
	}
	char *o = out;
	double a = v;
	if (a < 0) {
		*o++ = '-';
		a = -a;
	}
	/* binary exponent: a = f * 2^e2, f in [0.5, 1) (as frexp), read from the bits */
	uint64_t bits;
	memcpy(&bits, &a, sizeof bits);
	int e2 = (int)((bits >> 52) & 0x7FF) - 1022;
	if (e2 == -1022) /* denormal */
		frexp(a, &e2);
	/* floor(log10(a)) is e or e + 1; floor((e2 - 1) * log10(2)) by the integer identity
	 * floor(x * 78913 / 2^18), exact for |x| <= 1650 (written as a floor division so it does
	 * not rely on the right shift of a negative number) */
	int x = (e2 - 1) * 78913;
	int e = x >= 0 ? x / 262144 : -((-x + 262143) / 262144);
	const double top = P == 12 ? 1e12 : 1e15;
	const uint64_t rtop = P == 12 ? UINT64_C(1000000000000) : UINT64_C(1000000000000000);
	const uint64_t rlow = rtop / 10;
	double m = scale10(a, P - 1 - e);
	if (m >= top) {
		e++;
		m = scale10(a, P - 1 - e);
	}
	uint64_t r = (uint64_t)(int64_t)(m + 0.5); /* m < 10^(P+1): signed conversion is cheaper */
	if (r >= rtop) { /* 99...9.5 rounded up to the next decade */
		r = rlow;
		e++;
	} else if (r < rlow) { /* cannot happen for finite a; keep the digits sane */
		r = rlow;
	}
	/* dg: the P digits, then zeros, so the fixed-size copies below (constant lengths the
	 * compiler inlines) may read past the significant ones; out has NUM_FMT_DOUBLE_MAX
	 * bytes, of which at most 31 are written here. */
	char dg[32];
	size_t nd = (size_t)P;
	if (P == 12) {
		/* one 16-byte store of the digits and '0' padding; nd from the words themselves */
		uint64_t hi, lo;
		digits12(r, &hi, &lo);
		const uint64_t zhi = hi ^ UINT64_C(0x3030303030303030), zlo = lo ^ UINT64_C(0x30303030);
		nd = zlo ? 12 - (size_t)(__builtin_clzll(zlo) - 32) / 8
			 : 8 - (size_t)__builtin_clzll(zhi) / 8;
		lo |= UINT64_C(0x3030303000000000);
		memcpy(dg, &hi, 8);
		memcpy(dg + 8, &lo, 8);
		memcpy(dg + 16, "0000000000000000", 16);
	} else {
		digits15(r, dg);
		memcpy(dg + P, "0000000000000000", 16);
		while (nd > 1 && dg[nd - 1] == '0')
			nd--;
	}
	if (e < -5 || e >= 15) {
		o[0] = dg[0];
		o[1] = '.';
		memcpy(o + 2, dg + 1, 16);
		o += nd > 1 ? nd + 1 : 1; /* "d.ddd" or "d" */
		*o++ = 'e';
		unsigned ue;
		if (e < 0) {
			*o++ = '-';
			ue = (unsigned)-e;
		} else {
			*o++ = '+';
			ue = (unsigned)e;
		}
		if (ue >= 100)
			*o++ = (char)('0' + ue / 100);
		if (ue >= 10)
			*o++ = (char)('0' + ue / 10 % 10);
		*o++ = (char)('0' + ue % 10);
	} else if (e >= 0) {
		size_t ni = (size_t)e + 1; /* integer digits, 1..15 */
		memcpy(o, dg, 16);         /* digits, then zeros up to 16 */
		if (nd <= ni) {
			o += ni;
		} else {
			o[ni] = '.';
			memcpy(o + ni + 1, dg + ni, (size_t)P);
			o += nd + 1;
		}
	} else {
		size_t nz = (size_t)(-e - 1); /* 0..4 zeros after the point */
		memcpy(o, "0.0000", 6);
		memcpy(o + 2 + nz, dg, 16);
		o += 2 + nz + nd;
	}
	*o = '\0';
	return (size_t)(o - out);
}

size_t num_fmt_double(double v, char *out)
{
	return fmt_sig(v, out, 12);
}

size_t num_fmt_double_exact(double v, char *out)
{
	if (!isfinite(v)) {
		memcpy(out, "null", 5);
		return 4;
	}
	if (v == 0) {
		out[0] = '0'; /* -0 too */
		out[1] = '\0';
		return 1;
	}
	/* fast 15 digits (enough for data read from text files); their round trip is verified,
	 * and only values that need 16 or 17 digits go through snprintf */
	size_t n = fmt_sig(v, out, 15);
	if (strtod(out, NULL) == v)
		return n;
	char b[NUM_FMT_DOUBLE_MAX];
	int k = 0;
	for (int prec = 16; prec <= 17; prec++) {
		k = snprintf(b, sizeof b, "%.*g", prec, v);
		if (prec == 17 || strtod(b, NULL) == v)
			break;
	}
	memcpy(out, b, (size_t)k + 1);
	return (size_t)k;
}

size_t num_fmt_u64(uint64_t v, char *out)
{
	char buf[20];
	size_t p = u64_digits(v, buf);
	memcpy(out, buf + p, 20 - p);
	return 20 - p;
}
