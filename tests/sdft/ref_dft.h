/* tests/sdft/ref_dft.h — trivially correct references for the sliding DFT tests.
 * The direct O(N^2) DFT of DESIGN.md section 3 taken literally, in long double: window applied in
 * time, X[k] = sum_m w[m] x[m] e^{-j2pi km/N} - mean * W[k], W the window's own DFT; amplitude,
 * band RMS (bin set K by the edge rule), a deterministic PRNG (splitmix64 + Box-Muller) and a
 * signal history to cut the current window from.
 */
#ifndef MOCAP_TESTS_SDFT_REF_DFT_H
#define MOCAP_TESTS_SDFT_REF_DFT_H

#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#ifndef CMPLX /* clang 14 with glibc has no CMPLX (C11 7.3.9.3); finite parts only here */
#define CMPLX(x, y) ((double complex)((double)(x) + (double)(y) * I))
#endif

#include "dsp/sdft.h"

static inline long double ref_w(dsp_window win, size_t m, size_t n)
{
	return win == DSP_WINDOW_HANN ? 0.5L - 0.5L * cosl(2.0L * M_PIl * (long double)m / n)
				      : 1.0L;
}

/* X[0..kmax] of the window x[0..n-1] (oldest first). */
static inline void ref_bins(const double *x, size_t n, dsp_window win, size_t kmax,
			    double complex *out)
{
	long double *ct = malloc(n * sizeof(*ct)), *st = malloc(n * sizeof(*st));
	long double *w = malloc(n * sizeof(*w));
	long double mean = 0.0L;
	if (!ct || !st || !w)
		abort();
	for (size_t m = 0; m < n; m++) {
		ct[m] = cosl(2.0L * M_PIl * (long double)m / n);
		st[m] = sinl(2.0L * M_PIl * (long double)m / n);
		w[m] = ref_w(win, m, n);
		mean += x[m];
	}
	mean /= n;
	for (size_t k = 0; k <= kmax; k++) {
		long double xr = 0, xi = 0, wr = 0, wi = 0;
		for (size_t m = 0, j = 0; m < n; m++) { /* j = (k m) mod n */
			xr += w[m] * x[m] * ct[j];
			xi -= w[m] * x[m] * st[j];
			wr += w[m] * ct[j];
			wi -= w[m] * st[j];
			j += k % n;
			if (j >= n)
				j -= n;
		}
		out[k] = CMPLX((double)(xr - mean * wr), (double)(xi - mean * wi));
	}
	free(ct);
	free(st);
	free(w);
}

static inline double ref_coef(size_t n, size_t k)
{
	return k == 0 || 2 * k == n ? 1.0 : 2.0;
}

static inline double ref_sum_w(dsp_window win, size_t n, int squared)
{
	long double a = 0.0L;
	for (size_t m = 0; m < n; m++) {
		const long double w = ref_w(win, m, n);
		a += squared ? w * w : w;
	}
	return (double)a;
}

/* Amplitude spectrum A[0..n/2] of the window. */
static inline void ref_amplitude(const double *x, size_t n, dsp_window win, double *out)
{
	double complex *X = malloc((n / 2 + 1) * sizeof(*X));
	if (!X)
		abort();
	ref_bins(x, n, win, n / 2, X);
	const double sw = ref_sum_w(win, n, 0);
	for (size_t k = 0; k <= n / 2; k++)
		out[k] = ref_coef(n, k) * cabs(X[k]) / sw;
	free(X);
}

/* Band RMS over K = {k >= 1 : lo N/fs + 1e-9 < k <= hi N/fs + 1e-9, k <= n/2}, all bins direct. */
static inline double ref_band_rms(const double *x, size_t n, dsp_window win, double lo,
				  double hi, double fs)
{
	double complex *X = malloc((n / 2 + 1) * sizeof(*X));
	if (!X)
		abort();
	ref_bins(x, n, win, n / 2, X);
	long double acc = 0.0L;
	for (size_t k = 1; k <= n / 2; k++) {
		const double kb = (double)k;
		if (lo * (double)n / fs + 1e-9 < kb && kb <= hi * (double)n / fs + 1e-9)
			acc += ref_coef(n, k) * ((long double)creal(X[k]) * creal(X[k]) +
						 (long double)cimag(X[k]) * cimag(X[k]));
	}
	free(X);
	return (double)sqrtl(acc / ((long double)n * ref_sum_w(win, n, 1)));
}

static inline double ref_norm2(const double *x, size_t n)
{
	long double a = 0.0L;
	for (size_t m = 0; m < n; m++)
		a += (long double)x[m] * x[m];
	return (double)sqrtl(a);
}

/* splitmix64: deterministic, seedable, good enough for test signals. */
typedef struct ref_rng {
	uint64_t s;
} ref_rng;

static inline uint64_t ref_rng_next(ref_rng *r)
{
	uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

/* Uniform in [-1, 1). */
static inline double ref_rng_uniform(ref_rng *r)
{
	return (double)(ref_rng_next(r) >> 11) * 0x1.0p-52 - 1.0;
}

/* Standard normal (Box-Muller, one value per call). */
static inline double ref_rng_normal(ref_rng *r)
{
	const double u1 = ((double)(ref_rng_next(r) >> 11) + 0.5) * 0x1.0p-53;
	const double u2 = (double)(ref_rng_next(r) >> 11) * 0x1.0p-53;
	return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

/* Signal history of one channel, so the test can cut out the current window. */
typedef struct hist {
	double *x;
	size_t len, cap;
} hist;

static inline void hist_push(hist *h, double v)
{
	if (h->len == h->cap) {
		h->cap = h->cap ? 2 * h->cap : 1024;
		h->x = realloc(h->x, h->cap * sizeof(double));
		if (!h->x)
			abort();
	}
	h->x[h->len++] = v;
}

/* Window of the last n samples (zeros before the first sample). Caller frees. */
static inline double *hist_window(const hist *h, size_t n)
{
	double *w = calloc(n, sizeof(double));
	if (!w)
		abort();
	for (size_t m = 0; m < n; m++) {
		const size_t back = n - m; /* 1 = newest */
		if (back <= h->len)
			w[m] = h->x[h->len - back];
	}
	return w;
}

#endif
