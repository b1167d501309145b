/* tests/sdft/test_sdft_band.c — band RMS and full spectra of dsp_sdft against DESIGN.md section 3:
 * white noise reads its in-band RMS (statistical bound derived below) and equals the direct
 * formula, tones read a/sqrt(2), a bin on an edge belongs to the lower band, the Parseval path
 * (band above kmax) equals the all-bins direct formula, spectra equal the direct amplitude.
 */
#include <complex.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "dsp/sdft.h"
#include "tests/testutil.h"
#include "tests/sdft/ref_dft.h"

#define TOL_BAND_DIRECT 1e-12 /* relative, band RMS vs the direct formula (tracked bins) */
#define TOL_BAND_TONE 1e-9    /* relative, band RMS of a tone vs a/sqrt(2) */
#define TOL_PARSEVAL 1e-9     /* relative, Parseval / direct-bin path vs the all-bins formula */
#define TOL_SPECTRUM 1e-12    /* relative to max A, dsp_sdft_spectrum vs the direct formula */

static double worst_spec; /* largest |dA| / max A, spectrum and amplitude vs direct */

static const char *wname(dsp_window w)
{
	return w == DSP_WINDOW_HANN ? "hann" : "rect";
}

/* Push fn(t) into channel 0 for samples t0 .. t0+count-1, recording the history. */
typedef double (*sig_fn)(size_t t, ref_rng *r);

static void feed(dsp_sdft *s, hist *h, sig_fn fn, ref_rng *r, size_t t0, size_t count)
{
	for (size_t t = t0; t < t0 + count; t++) {
		const double v = fn(t, r);
		hist_push(h, v);
		dsp_sdft_push(s, &v);
	}
}

static double rel(double got, double want)
{
	return fabs(got - want) / (fabs(want) > 0 ? fabs(want) : 1.0);
}

static double sig_noise(size_t t, ref_rng *r)
{
	(void)t;
	return 100.0 + 1.7 * ref_rng_normal(r);
}

/* White Gaussian noise (sigma 1.7) over (5, 30] Hz, N = 480, fs = 120: K = 21..120, |K| = 100.
 * E|X_k|^2 = sigma^2 sum w^2 for k >= 2 (mean removal only touches bins 0, 1), so
 * E[rms^2] = sigma^2 * 2|K|/N: the in-band share of the noise power. |X_k|^2 is exponential
 * (std = mean); Hann bins correlate with rho = -2/3 (k+-1) and 1/6 (k+-2), so
 * var(sum) = mean^2 |K| g, g = 1 (rect) or 1 + 2(4/9) + 2(1/36) = 1.944 (Hann). Averaging M = 200
 * disjoint windows, rel. std of the mean rms^2 is sqrt(g / (|K| M)) (0.71% rect, 0.99% Hann);
 * the check allows 5 std. Every window also equals the direct formula within 1e-12. */
static void test_band_noise(void)
{
	const size_t n = 480, m_windows = 200, nk = 100;
	const double fs = 120.0, sigma = 1.7;
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		dsp_sdft *s = dsp_sdft_create(n, 1, n / 2, win, 0);
		CHECK(s != NULL, "create");
		if (!s)
			continue;
		hist h = { 0 };
		ref_rng r = { 4242 + (uint64_t)wi };
		double acc = 0.0, worst = 0.0;
		for (size_t w = 0; w < m_windows; w++) {
			feed(s, &h, sig_noise, &r, w * n, n);
			const double got = dsp_sdft_band_rms(s, 0, 5.0, 30.0, fs);
			double *x = hist_window(&h, n);
			const double want = ref_band_rms(x, n, win, 5.0, 30.0, fs);
			free(x);
			worst = fmax(worst, rel(got, want));
			acc += got * got;
		}
		CHECK(worst <= TOL_BAND_DIRECT, "noise %s: band rms vs direct rel %.3g > %.0e",
		      wname(win), worst, TOL_BAND_DIRECT);
		const double expect = sigma * sigma * 2.0 * (double)nk / (double)n;
		const double g = wi ? 1.0 : 1.0 + 8.0 / 9.0 + 1.0 / 18.0;
		const double tol = 5.0 * sqrt(g / ((double)nk * (double)m_windows));
		const double mean = acc / (double)m_windows;
		fprintf(stderr, "noise %s: mean rms^2 %.6g expected %.6g (rel %.4f, tol %.4f); "
			"in-band rms %.6g vs sigma*sqrt(2|K|/N) %.6g; direct rel %.3g\n",
			wname(win), mean, expect, rel(mean, expect), tol, sqrt(mean), sqrt(expect),
			worst);
		CHECK(rel(mean, expect) <= tol, "noise %s: mean rms^2 %.6g vs %.6g rel %.4f > %.4f",
		      wname(win), mean, expect, rel(mean, expect), tol);
		free(h.x);
		dsp_sdft_destroy(&s);
	}
}

static double g_amp, g_ph;
static size_t g_k, g_n;
static double sig_tone(size_t t, ref_rng *r)
{
	(void)r;
	const double ph = 2.0 * M_PI * (double)((uint64_t)t * g_k % g_n) / (double)g_n;
	return 321.0 + g_amp * cos(ph + g_ph);
}

static double sig_mix(size_t t, ref_rng *r)
{
	const double tt = (double)t / 120.0;
	return 500.0 + 0.3 * ref_rng_normal(r) + 20.0 * sin(2 * M_PI * 2.0 * tt) +
	       2.0 * sin(2 * M_PI * 8.1 * tt + 1.0) + 0.5 * cos(2 * M_PI * 20.0 * tt) +
	       0.2 * sin(2 * M_PI * 45.3 * tt);
}

/* Tones read a/sqrt(2); the bin-edge rule; regions partition the whole band. */
static void test_band_tone_edges(void)
{
	const double a = 3.0;
	/* Tone on bin 40 (10 Hz) inside (5, 30], both windows, ring wrapped. */
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		dsp_sdft *s = dsp_sdft_create(480, 1, 240, win, 0);
		hist h = { 0 };
		ref_rng r = { 1 };
		g_amp = a, g_ph = 0.4, g_k = 40, g_n = 480;
		feed(s, &h, sig_tone, &r, 0, 3 * 480 + 77);
		const double got = dsp_sdft_band_rms(s, 0, 5.0, 30.0, 120.0);
		CHECK(rel(got, a / sqrt(2.0)) <= TOL_BAND_TONE, "tone %s: %.17g want a/sqrt2 %.17g",
		      wname(win), got, a / sqrt(2.0));
		free(h.x);
		dsp_sdft_destroy(&s);
	}
	/* Edge rule, rect, N = 100, fs = 10 (0.1 Hz bins): a tone on bin 3 = 0.3 Hz belongs to
	 * (x, 0.3] and not to (0.3, y], whichever way 0.3 was computed. */
	const double edges[] = { 0.3, 0.1 * 3.0, 3.0 * 0.1, 0.3 - 1e-14, 0.3 + 1e-14 };
	for (size_t e = 0; e < 5; e++) {
		dsp_sdft *s = dsp_sdft_create(100, 1, 50, DSP_WINDOW_RECT, 0);
		hist h = { 0 };
		ref_rng r = { 2 };
		g_amp = a, g_ph = 1.1, g_k = 3, g_n = 100;
		feed(s, &h, sig_tone, &r, 0, 250);
		const double lower = dsp_sdft_band_rms(s, 0, 0.0, edges[e], 10.0);
		const double upper = dsp_sdft_band_rms(s, 0, edges[e], 5.0, 10.0);
		CHECK(rel(lower, a / sqrt(2.0)) <= TOL_BAND_TONE,
		      "edge %.17g: lower band %.17g want %.17g", edges[e], lower, a / sqrt(2.0));
		CHECK(upper <= TOL_BAND_TONE * a, "edge %.17g: upper band %.3g want 0 (tol %.0e a)",
		      edges[e], upper, TOL_BAND_TONE);
		free(h.x);
		dsp_sdft_destroy(&s);
	}
	/* Edges on exact bins with Hann on a mixed signal: same K as the direct formula, and
	 * region1^2 + region2^2 + region3^2 == whole band^2 (DESIGN regions partition (0, fs/2]). */
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		dsp_sdft *s = dsp_sdft_create(480, 1, 240, win, 0);
		hist h = { 0 };
		ref_rng r = { 3 };
		feed(s, &h, sig_mix, &r, 0, 2 * 480 + 5);
		double *x = hist_window(&h, 480);
		const double cut[][2] = { { 0.0, 2.0 }, { 2.0, 12.0 }, { 12.0, 60.0 }, { 0.25, 0.5 },
					  { 8.0, 8.25 }, { 0.0, 60.0 } };
		/* Narrow bands of a signal with a 500 mm offset and a 20 mm tone hold a tiny share
		 * of it: their error is bounded relative to the whole-band RMS, not their own. */
		const double scale = ref_band_rms(x, 480, win, 0.0, 60.0, 120.0);
		double parts = 0.0;
		for (size_t c = 0; c < 6; c++) {
			const double got = dsp_sdft_band_rms(s, 0, cut[c][0], cut[c][1], 120.0);
			const double want = ref_band_rms(x, 480, win, cut[c][0], cut[c][1], 120.0);
			CHECK(fabs(got - want) <= TOL_BAND_DIRECT * scale,
			      "%s band (%g, %g]: %.17g vs %.17g (|d| %.3g > %.0e * whole-band rms)",
			      wname(win), cut[c][0], cut[c][1], got, want, fabs(got - want),
			      TOL_BAND_DIRECT);
			if (c < 3)
				parts += got * got;
		}
		const double whole = dsp_sdft_band_rms(s, 0, 0.0, 60.0, 120.0);
		CHECK(rel(parts, whole * whole) <= TOL_BAND_DIRECT,
		      "%s regions sum %.17g vs whole %.17g", wname(win), parts, whole * whole);
		free(x);
		free(h.x);
		dsp_sdft_destroy(&s);
	}
}

/* kmax = 49 (12.25 Hz of 60): bands reaching past kmax go through Parseval (minus the bins above
 * the band when fewer) or direct bins; all equal the all-bins direct formula within 1e-9. */
static void test_band_parseval(void)
{
	const double bands[][2] = { { 12.0, 60.0 }, { 12.0, 100.0 }, { 12.0, 40.0 }, { 12.0, 20.0 },
				    { 0.0, 60.0 }, { 12.25, 60.0 }, { 0.25, 59.75 }, { 2.0, 12.5 } };
	const size_t nb = sizeof(bands) / sizeof(bands[0]);
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		for (size_t n = 480; n <= 481; n++) {
			dsp_sdft *s = dsp_sdft_create(n, 1, 49, win, 0);
			hist h = { 0 };
			ref_rng r = { 5 };
			feed(s, &h, sig_mix, &r, 0, 3 * n + 77);
			double *x = hist_window(&h, n);
			double worst = 0.0;
			for (size_t b = 0; b < nb; b++) {
				const double got = dsp_sdft_band_rms(s, 0, bands[b][0], bands[b][1], 120.0);
				const double want = ref_band_rms(x, n, win, bands[b][0], bands[b][1],
								 120.0);
				worst = fmax(worst, rel(got, want));
				CHECK(rel(got, want) <= TOL_PARSEVAL,
				      "parseval n=%zu %s (%g, %g]: %.17g vs %.17g (rel %.3g)", n,
				      wname(win), bands[b][0], bands[b][1], got, want, rel(got, want));
			}
			fprintf(stderr, "parseval/direct path n=%zu %s: worst rel %.3g (tol %.0e)\n", n,
				wname(win), worst, TOL_PARSEVAL);
			CHECK(isnan(dsp_sdft_band_rms(s, 0, 13.0, 60.0, 120.0)),
			      "lower edge above kmax is NAN");
			free(x);
			free(h.x);
			dsp_sdft_destroy(&s);
		}
		/* A lone tone above kmax (20 Hz = bin 80) read through Parseval: a/sqrt(2). */
		dsp_sdft *s = dsp_sdft_create(480, 1, 49, win, 0);
		hist h = { 0 };
		ref_rng r = { 6 };
		g_amp = 0.8, g_ph = 2.0, g_k = 80, g_n = 480;
		feed(s, &h, sig_tone, &r, 0, 2 * 480 + 31);
		const double got = dsp_sdft_band_rms(s, 0, 12.0, 60.0, 120.0);
		CHECK(rel(got, 0.8 / sqrt(2.0)) <= TOL_BAND_TONE, "parseval tone %s: %.17g want %.17g",
		      wname(win), got, 0.8 / sqrt(2.0));
		free(h.x);
		dsp_sdft_destroy(&s);
	}
}

static double g_small;
static double sig_tone_small(size_t t, ref_rng *r)
{
	(void)r;
	const double tt = (double)t / 120.0;
	return 100.0 + sin(2 * M_PI * 5.0 * tt + 0.3) + g_small * sin(2 * M_PI * 20.0 * tt + 1.0);
}

/* The Parseval floor: a band with no energy above kmax reads exactly 0 (not the sqrt(eps) of
 * the subtraction). The path's error is absolute in energy, about 1e-14 of the window's: a
 * small real component reads with |got^2 - want^2| <= 1e-14 * (whole-band RMS)^2 (so 1e-5 of
 * the signal is read within ~1e-4 relative, 1e-6 within ~1e-2). */
static void test_band_floor(void)
{
	const double smalls[] = { 0.0, 1e-5, 1e-6 };
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		for (size_t i = 0; i < 3; i++) {
			dsp_sdft *s = dsp_sdft_create(480, 1, 49, win, 0);
			hist h = { 0 };
			ref_rng r = { 8 };
			g_small = smalls[i];
			feed(s, &h, sig_tone_small, &r, 0, 1200);
			const double got = dsp_sdft_band_rms(s, 0, 12.0, 60.0, 120.0);
			const double want = smalls[i] / sqrt(2.0);
			if (smalls[i] == 0.0)
				CHECK(got == 0.0, "%s: empty band above kmax reads %.3g, want exactly 0",
				      wname(win), got);
			else {
				const double whole = dsp_sdft_band_rms(s, 0, 0.0, 60.0, 120.0);
				const double de = fabs(got * got - want * want);
				CHECK(de <= 1e-14 * whole * whole,
				      "%s: %.3g tone above kmax reads %.17g want %.17g (|d rms^2| %.3g > "
				      "1e-14 * whole^2 %.3g)", wname(win), smalls[i], got, want, de,
				      1e-14 * whole * whole);
				fprintf(stderr, "floor %s: %.0e tone reads rel %.3g\n", wname(win),
					smalls[i], rel(got, want));
			}
			free(h.x);
			dsp_sdft_destroy(&s);
		}
	}
}

static void test_band_invalid(void)
{
	dsp_sdft *s = dsp_sdft_create(480, 2, 49, DSP_WINDOW_HANN, 0);
	ref_rng r = { 9 };
	for (size_t i = 0; i < 600; i++) {
		const double x[2] = { ref_rng_normal(&r), ref_rng_normal(&r) };
		dsp_sdft_push(s, x);
	}
	CHECK(isnan(dsp_sdft_band_rms(s, 0, 5.0, 4.0, 120.0)), "lo > hi is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 0, 1.0, 4.0, 0.0)), "fs 0 is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 0, 1.0, 4.0, -120.0)), "fs < 0 is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 0, NAN, 4.0, 120.0)), "lo NaN is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 0, 1.0, NAN, 120.0)), "hi NaN is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 0, -1.0, 4.0, 120.0)), "lo < 0 is NAN");
	CHECK(isnan(dsp_sdft_band_rms(s, 2, 1.0, 4.0, 120.0)), "channel out of range is NAN");
	CHECK(isnan(dsp_sdft_band_rms(NULL, 0, 1.0, 4.0, 120.0)), "NULL bank is NAN");
	CHECK(dsp_sdft_band_rms(s, 0, 5.0, 5.0, 120.0) == 0.0, "empty band (5, 5] reads 0");
	CHECK(dsp_sdft_band_rms(s, 0, 60.0, 80.0, 120.0) == 0.0, "band above Nyquist reads 0");
	const double inf = dsp_sdft_band_rms(s, 0, 12.0, INFINITY, 120.0);
	const double nyq = dsp_sdft_band_rms(s, 0, 12.0, 60.0, 120.0);
	CHECK(inf == nyq && nyq > 0.0, "hi = inf is the band up to N/2: %g vs %g", inf, nyq);
	dsp_sdft_destroy(&s);
}

static void test_spectrum(void)
{
	static const size_t ns[] = { 2, 3, 7, 64, 480, 481 };
	for (size_t a = 0; a < 6; a++) {
		for (int wi = 0; wi < 2; wi++) {
			const size_t n = ns[a];
			const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
			dsp_sdft *s = dsp_sdft_create(n, 2, n / 2, win, 0);
			hist h = { 0 };
			ref_rng r = { 11 + n };
			for (size_t i = 0; i < 2 * n + 11; i++) {
				const double x[2] = { 0.0, sig_mix(i, &r) };
				hist_push(&h, x[1]);
				dsp_sdft_push(s, x);
			}
			double *x = hist_window(&h, n);
			double *want = malloc((n / 2 + 1) * sizeof(double));
			double *got = malloc((n / 2 + 1) * sizeof(double));
			if (!want || !got)
				abort();
			ref_amplitude(x, n, win, want);
			dsp_sdft_spectrum(s, 1, got);
			double amax = 0.0, e_spec = 0.0, e_amp = 0.0;
			for (size_t k = 0; k <= n / 2; k++)
				amax = fmax(amax, want[k]);
			for (size_t k = 0; k <= n / 2; k++) {
				e_spec = fmax(e_spec, fabs(got[k] - want[k]) / amax);
				e_amp = fmax(e_amp, fabs(dsp_sdft_amplitude(s, 1, k) - want[k]) / amax);
			}
			worst_spec = fmax(worst_spec, fmax(e_spec, e_amp));
			CHECK(e_spec <= TOL_SPECTRUM, "spectrum n=%zu %s: max |dA|/max A %.3g > %.0e", n,
			      wname(win), e_spec, TOL_SPECTRUM);
			CHECK(e_amp <= TOL_SPECTRUM, "amplitude n=%zu %s: max |dA|/max A %.3g > %.0e",
			      n, wname(win), e_amp, TOL_SPECTRUM);
			dsp_sdft_spectrum(s, 0, got);
			double z = 0.0;
			for (size_t k = 0; k <= n / 2; k++)
				z = fmax(z, got[k]);
			CHECK(z == 0.0, "spectrum of an all-zero channel is 0 (got %g)", z);
			free(want);
			free(got);
			free(x);
			free(h.x);
			dsp_sdft_destroy(&s);
		}
	}
}

/* dsp_sdft_bands (several bands in one read) equals dsp_sdft_band_rms band by band, on the
 * engine's layout {0, fc, 12, fs} and on edges that exercise both Parseval routes. */
static void test_bands_batch(void)
{
	const double sets[][4] = { { 0.0, 2.0, 12.0, 120.0 }, { 0.0, 0.25, 12.0, 60.0 },
				   { 0.0, 4.0, 4.0, 1000.0 }, { 0.0, 1.0, 12.0, 40.0 },
				   { 0.25, 3.0, 10.0, 12.0 } };
	double worst = 0.0;
	for (int wi = 0; wi < 2; wi++) {
		const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
		for (size_t n = 480; n <= 481; n++) {
			dsp_sdft *s = dsp_sdft_create(n, 1, 49, win, 0);
			hist h = { 0 };
			ref_rng r = { 9 };
			feed(s, &h, sig_mix, &r, 0, 2 * n + 13);
			for (size_t k = 0; k < sizeof(sets) / sizeof(sets[0]); k++) {
				double got[3];
				CHECK(dsp_sdft_bands(s, 0, sets[k], 4, 120.0, got) == 0, "bands ok");
				for (int b = 0; b < 3; b++) {
					double want = dsp_sdft_band_rms(s, 0, sets[k][b], sets[k][b + 1], 120.0);
					double d = fabs(got[b] - want) / fmax(want, 1e-300);
					if (want == 0.0)
						d = got[b];
					worst = fmax(worst, d);
					CHECK(d <= 1e-10, "bands n=%zu %s set %zu band %d: %.17g vs %.17g", n,
					      wname(win), k, b, got[b], want);
				}
			}
			double e2[2] = { 13.0, 60.0 }, o[1];
			CHECK(dsp_sdft_bands(s, 0, e2, 2, 120.0, o) == -EDOM, "lower edge above kmax");
			CHECK(dsp_sdft_bands(s, 0, e2, 1, 120.0, o) == -EINVAL, "one edge");
			free(h.x);
			dsp_sdft_destroy(&s);
		}
	}
	fprintf(stderr, "dsp_sdft_bands vs band_rms: worst rel %.3g (tol 1e-10)\n", worst);
}

/* dsp_sdft_energies (several channels per pass) + dsp_sdft_bands_at equal dsp_sdft_bands bit
 * for bit on every channel, for channel counts that use the 4-wide blocks and the rest, with the
 * ring wrapped and samples pending; and the energy equals a naive two-pass sum within 1e-12. */
static void test_energies_block(void)
{
	const double edges[4] = { 0.0, 1.5, 12.0, 120.0 };
	double worst = 0.0;
	size_t checked = 0;
	for (size_t C = 1; C <= 13; C += 6) {           /* 1, 7, 13 channels */
		for (size_t extra = 0; extra < 3; extra++) { /* 0..2 samples pending in the block */
			const size_t n = 480 + extra;
			dsp_sdft *s = dsp_sdft_create(n, C, 49, DSP_WINDOW_HANN, 0);
			ref_rng r = { 17 + C };
			double *x = malloc(C * sizeof(double));
			double *hist_x = malloc((3 * n + extra) * C * sizeof(double));
			const size_t T = 2 * n + 101 + extra;
			for (size_t t = 0; t < T; t++) {
				for (size_t c = 0; c < C; c++) {
					x[c] = 300.0 * sin(0.01 * (double)t + (double)c) +
					       0.1 * (ref_rng_uniform(&r) - 0.5) + 50.0 * (double)c;
					hist_x[t * C + c] = x[c];
				}
				dsp_sdft_push(s, x);
			}
			double *en = malloc(C * sizeof(double)), *mn = malloc(C * sizeof(double));
			dsp_sdft_energies(s, 0, C, en, mn);
			for (size_t c = 0; c < C; c++) {
				double a[3], b[3];
				CHECK(dsp_sdft_bands(s, c, edges, 4, 120.0, a) == 0, "bands");
				CHECK(dsp_sdft_bands_at(s, c, edges, 4, 120.0, en[c], mn[c], b) == 0,
				      "bands_at");
				for (int k = 0; k < 3; k++)
					CHECK(a[k] == b[k], "C=%zu n=%zu ch %zu band %d: %.17g vs %.17g", C,
					      n, c, k, a[k], b[k]);
				/* naive: exact mean of the last n samples, then sum (w (x - mean))^2 */
				double mean = 0.0, e = 0.0;
				for (size_t m = 0; m < n; m++)
					mean += hist_x[(T - n + m) * C + c];
				mean /= (double)n;
				for (size_t m = 0; m < n; m++) {
					const double w = 0.5 - 0.5 * cos(2.0 * M_PI * (double)m / (double)n);
					const double y = w * (hist_x[(T - n + m) * C + c] - mean);
					e += y * y;
				}
				const double d = fabs(en[c] - e) / e;
				worst = fmax(worst, d);
				CHECK(d <= 1e-12 && fabs(mn[c] - mean) <= 1e-12 * fabs(mean),
				      "C=%zu ch %zu energy %.17g vs naive %.17g, mean %.17g vs %.17g", C, c,
				      en[c], e, mn[c], mean);
				checked++;
			}
			free(en);
			free(mn);
			free(x);
			free(hist_x);
			dsp_sdft_destroy(&s);
		}
	}
	fprintf(stderr, "dsp_sdft_energies: %zu channels, bands_at == bands bit for bit, energy vs "
		"naive worst rel %.3g (tol 1e-12)\n", checked, worst);
}

int main(void)
{
	test_band_noise();
	test_band_tone_edges();
	test_band_parseval();
	test_band_floor();
	test_band_invalid();
	test_spectrum();
	fprintf(stderr, "worst spectrum/amplitude vs direct |dA|/max A: %.3g (tolerance %.0e)\n",
		worst_spec, TOL_SPECTRUM);
	test_bands_batch();
	test_energies_block();
	return test_done("test_sdft_band");
}
