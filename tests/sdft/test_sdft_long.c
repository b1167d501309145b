/* tests/sdft/test_sdft_long.c — drift of dsp_sdft over very long runs (argv[1] samples, default
 * 1e7; the 'slow' suite runs 1e8). Two banks (re-anchoring every 16N = default and every 64N =
 * the clamp), N = 481 and N = 64, all bins, Hann; every ~1e5 samples (a prime stride, so the
 * checks fall at every phase of the re-anchoring cycle) each channel is compared with the direct
 * DFT of its current window: max |dX| <= 1e-12 ||x||_2 and ||dX||_2 <= 1e-12 ||X_direct||_2.
 */
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "dsp/sdft.h"
#include "tests/testutil.h"
#include "tests/sdft/ref_dft.h"

#define TOL_LONG 1e-12
#define CH 3

typedef struct bank {
	dsp_sdft *s;
	size_t n;
	double *ring; /* [CH][n] copy of the last n samples, test side */
	double worst_abs, worst_rel;
} bank;

static void check_bank(bank *b, uint64_t t)
{
	const size_t n = b->n, nk = n / 2 + 1;
	double *x = malloc(n * sizeof(double));
	double complex *got = malloc(nk * sizeof(*got)), *want = malloc(nk * sizeof(*want));
	if (!x || !got || !want)
		abort();
	for (size_t c = 0; c < CH; c++) {
		for (size_t m = 0; m < n; m++)
			x[m] = b->ring[c * n + (size_t)((t + m) % n)];
		dsp_sdft_bins(b->s, c, got);
		ref_bins(x, n, DSP_WINDOW_HANN, n / 2, want);
		double emax = 0.0, e2 = 0.0, r2 = 0.0;
		for (size_t k = 0; k < nk; k++) {
			const double e = cabs(got[k] - want[k]);
			emax = fmax(emax, e);
			e2 += e * e;
			r2 += creal(want[k]) * creal(want[k]) + cimag(want[k]) * cimag(want[k]);
		}
		const double ea = emax / ref_norm2(x, n), er = sqrt(e2 / r2);
		b->worst_abs = fmax(b->worst_abs, ea);
		b->worst_rel = fmax(b->worst_rel, er);
		CHECK(ea <= TOL_LONG && er <= TOL_LONG,
		      "n=%zu every=%llu ch=%zu after %llu samples: max|dX|/||x|| %.3g, "
		      "||dX||/||X|| %.3g > %.0e",
		      n, (unsigned long long)dsp_sdft_reanchor_every(b->s), c,
		      (unsigned long long)t, ea, er, TOL_LONG);
	}
	free(x);
	free(got);
	free(want);
}

int main(int argc, char **argv)
{
	const uint64_t total = argc > 1 ? strtoull(argv[1], NULL, 10) : 10000000ULL;
	const uint64_t stride = 99991;
	bank banks[4] = {
		{ .n = 481 }, { .n = 481 }, { .n = 64 }, { .n = 64 },
	};
	for (int i = 0; i < 4; i++) {
		banks[i].s = dsp_sdft_create(banks[i].n, CH, banks[i].n / 2, DSP_WINDOW_HANN,
					     i % 2 ? UINT64_MAX : 0);
		banks[i].ring = calloc(CH * banks[i].n, sizeof(double));
		if (!banks[i].s || !banks[i].ring) {
			fprintf(stderr, "create failed\n");
			return 1;
		}
	}
	ref_rng r = { 123456789 };
	for (uint64_t t = 0; t < total; t++) {
		/* ch 0: a marker coordinate (large offset, slow movement, small noise);
		 * ch 1: uniform white noise; ch 2: a tone on bin 5 over faint noise, the worst
		 * case relative to ||x|| (|S[5]| = 1.5 N stays large while updates are tiny). */
		double x[CH] = {
			1200.0 + 300.0 * sin(2.0 * M_PI * 0.3 * (double)(t % 4000) / 120.0) +
				0.05 * ref_rng_uniform(&r),
			ref_rng_uniform(&r),
			1e-3 * ref_rng_uniform(&r),
		};
		const double tone2 = x[2];
		for (int i = 0; i < 4; i++) {
			const size_t n = banks[i].n, slot = (size_t)(t % n);
			x[2] = tone2 + 3.0 * cos(2.0 * M_PI * (double)(t * 5 % n) / (double)n);
			for (size_t c = 0; c < CH; c++)
				banks[i].ring[c * n + slot] = x[c];
			dsp_sdft_push(banks[i].s, x);
		}
		if ((t + 1) % stride == 0 || t + 1 == total)
			for (int i = 0; i < 4; i++)
				check_bank(&banks[i], t + 1);
	}
	for (int i = 0; i < 4; i++) {
		fprintf(stderr, "n=%zu reanchor every %llu: after %llu samples worst max|dX|/||x|| "
			"%.3g, ||dX||/||X|| %.3g (tol %.0e)\n",
			banks[i].n, (unsigned long long)dsp_sdft_reanchor_every(banks[i].s),
			(unsigned long long)total, banks[i].worst_abs, banks[i].worst_rel, TOL_LONG);
		dsp_sdft_destroy(&banks[i].s);
		free(banks[i].ring);
	}
	return test_done("test_sdft_long");
}
