/* tests/cli/synth/test_synth_fmt.c — synth_fmt_g17 (mocap-synth's fast "%.17g") against snprintf.
 *
 * The fast path must give the same bytes as glibc's exact conversion: random doubles over the whole
 * fast range (random bit patterns), the CSV's own values (i/rate, mm positions), decimal ties
 * (exact values with 18 significant digits ending in 5: round half to even), powers of ten and
 * their neighbours (the exponent estimate), and the fallback range (0, -0, tiny, huge, inf, NaN).
 * Tolerance: none, byte-exact.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "client/synth/synth_out.h"
#include "client/synth/synth_skel.h"
#include "testutil.h"

static long mismatches;

static void one(double x)
{
	char a[64], b[64];
	snprintf(a, sizeof a, "%.17g", x);
	size_t n = synth_fmt_g17(b, x);
	if (strcmp(a, b) != 0 || n != strlen(a)) {
		if (mismatches < 10)
			fprintf(stderr, "mismatch for %a: snprintf '%s' g17 '%s' (len %zu)\n", x, a, b, n);
		mismatches++;
	}
}

int main(void)
{
	synth_rng r;
	synth_rng_seed(&r, 42, 0);
	long count = 0;

	/* random bit patterns with exponents covering [1e-5, 1e16) */
	for (long i = 0; i < 1000000; i++) {
		uint64_t bits = synth_rng_next(&r);
		uint64_t e = 1023 - 17 + synth_rng_next(&r) % 71; /* 2^-17 .. 2^53 */
		bits = (bits & ((1ULL << 52) - 1)) | (e << 52) | ((bits >> 63) << 63);
		double x;
		memcpy(&x, &bits, sizeof x);
		one(x);
		count++;
	}
	/* the CSV's values: times and positions */
	const double rates[] = { 60, 100, 119.88, 120, 240, 29.97 };
	for (size_t k = 0; k < sizeof rates / sizeof rates[0]; k++)
		for (long i = 0; i < 20000; i++, count++)
			one((double)i / rates[k]);
	for (long i = 0; i < 200000; i++, count++)
		one(synth_rng_uniform(&r, -2000, 2000));
	/* exact ties: m/8 with 15 integer digits has 18 significant digits ending in 5 */
	for (long i = 0; i < 20000; i++, count++) {
		double x = 100000000000000.0 + (double)(synth_rng_next(&r) % 800000000000000ULL);
		one(x + 0.125);
		one(x + 0.375);
		one(-(x + 0.625));
		count += 2;
	}
	/* powers of ten and neighbours (exponent estimate off by one) */
	for (int e = -6; e <= 17; e++) {
		double p = pow(10.0, e);
		one(p);
		one(nextafter(p, 0));
		one(nextafter(p, INFINITY));
		one(-p);
		count += 4;
	}
	/* 9.99...95 style values that round up into the next decade */
	one(0.99999999999999999);
	one(9.9999999999999998);
	one(99999999999999.998);
	one(999999999999999.88);
	/* fallback range */
	const double odd[] = { 0.0, -0.0, 1e-300, 5e-324, 1e300, INFINITY, -INFINITY, NAN, 1e-4, 1e15 };
	for (size_t k = 0; k < sizeof odd / sizeof odd[0]; k++, count++)
		one(odd[k]);

	CHECK(mismatches == 0, "%ld of %ld values differ from snprintf(\"%%.17g\")", mismatches, count);
	fprintf(stderr, "compared %ld values, %ld mismatches\n", count, mismatches);
	return test_done("test_synth_fmt");
}
