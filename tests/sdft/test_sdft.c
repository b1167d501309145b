/* tests/sdft/test_sdft.c — dsp_sdft against the direct DFT of DESIGN.md section 3 (ref_dft.h),
 * against numpy/scipy rfft vectors (gen_vectors.py -> rfft_vectors.txt), and analytic checks:
 * pure tones, reset/count/ready and invalid arguments (band RMS and spectra: test_sdft_band.c).
 * Each check states its tolerance.
 */
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/sdft.h"
#include "tests/testutil.h"
#include "tests/sdft/ref_dft.h"

#define TOL_DIRECT 1e-13      /* |X_sdft - X_direct| <= TOL_DIRECT * ||x||_2 of the window */
#define TOL_TONE 1e-12        /* relative, amplitude of a bin-centred tone */
#define TOL_BAND_DIRECT 1e-12 /* relative, band RMS vs the direct formula (tracked bins) */
#define TOL_BAND_TONE 1e-9    /* relative, band RMS of a tone vs a/sqrt(2) */
#define TOL_PARSEVAL 1e-9     /* relative, Parseval / direct-bin path vs the all-bins formula */
#define TOL_SPECTRUM 1e-12    /* relative to max A, dsp_sdft_spectrum vs the direct formula */

static double worst_direct; /* largest |dX| / ||x|| seen, printed at the end */
static double worst_tone;   /* largest relative tone amplitude error */
static double worst_numpy;  /* largest |dX| / ||x|| against the numpy vectors */

/* Compare all bins of channel ch with the direct DFT of its window; returns max |dX| / ||x||. */
static double bins_vs_direct(const dsp_sdft *s, size_t ch, const hist *h, dsp_window win)
{
	const size_t n = dsp_sdft_n(s), kmax = dsp_sdft_kmax(s);
	double *w = hist_window(h, n);
	double complex *got = malloc((kmax + 1) * sizeof(*got));
	double complex *want = malloc((kmax + 1) * sizeof(*want));
	if (!got || !want)
		abort();
	dsp_sdft_bins(s, ch, got);
	ref_bins(w, n, win, kmax, want);
	const double norm = ref_norm2(w, n);
	double worst = 0.0;
	for (size_t k = 0; k <= kmax; k++) {
		const double e = cabs(got[k] - want[k]) / (norm > 0 ? norm : 1.0);
		if (e > worst || isnan(e))
			worst = e;
	}
	free(w);
	free(got);
	free(want);
	if (worst > worst_direct)
		worst_direct = worst;
	return worst;
}

static void test_invalid(void)
{
	CHECK(dsp_sdft_create(0, 1, 1, DSP_WINDOW_HANN, 0) == NULL, "n = 0 must fail");
	CHECK(dsp_sdft_create(1, 1, 1, DSP_WINDOW_HANN, 0) == NULL, "n = 1 must fail");
	CHECK(dsp_sdft_create(64, 0, 1, DSP_WINDOW_HANN, 0) == NULL, "channels = 0 must fail");
	CHECK(dsp_sdft_create(64, 1, 1, (dsp_window)7, 0) == NULL, "bad window must fail");
	CHECK(dsp_sdft_create(64, SIZE_MAX / 4, 1, DSP_WINDOW_RECT, 0) == NULL,
	      "absurd channel count must fail (overflow)");
	dsp_sdft *s = NULL;
	dsp_sdft_destroy(NULL);
	dsp_sdft_destroy(&s);
	CHECK(s == NULL, "destroy(&NULL) keeps NULL");

	s = dsp_sdft_create(64, 2, 1000, DSP_WINDOW_HANN, 0);
	CHECK(s != NULL, "create 64 x 2");
	if (!s)
		return;
	CHECK(dsp_sdft_n(s) == 64, "n = %zu", dsp_sdft_n(s));
	CHECK(dsp_sdft_kmax(s) == 32, "kmax clamped to n/2: %zu", dsp_sdft_kmax(s));
	CHECK(dsp_sdft_channels(s) == 2, "channels");
	CHECK(dsp_sdft_reanchor_every(s) == 16 * 64, "default reanchor 16n: %llu",
	      (unsigned long long)dsp_sdft_reanchor_every(s));
	CHECK(isnan(dsp_sdft_amplitude(s, 0, 33)), "amplitude above kmax is NAN");
	CHECK(isnan(dsp_sdft_amplitude(s, 2, 1)), "amplitude of a missing channel is NAN");
	dsp_sdft_destroy(&s);
	CHECK(s == NULL, "destroy nulls the pointer");

	s = dsp_sdft_create(10, 1, 2, DSP_WINDOW_RECT, UINT64_MAX);
	CHECK(s && dsp_sdft_reanchor_every(s) == 640, "reanchor clamped to 64n");
	dsp_sdft_destroy(&s);
	s = dsp_sdft_create(10, 1, 2, DSP_WINDOW_RECT, 7);
	CHECK(s && dsp_sdft_reanchor_every(s) == 7, "reanchor kept when <= 64n");
	dsp_sdft_destroy(&s);
}

/* After exactly N samples and after the ring wrapped (several phases), every bin of both windows
 * equals the direct DFT within TOL_DIRECT ||x||; also with a small kmax (guard bin path). */
static void test_vs_direct(void)
{
	static const size_t ns[] = { 2, 3, 7, 64, 480, 481, 1000 };
	for (size_t a = 0; a < sizeof(ns) / sizeof(ns[0]); a++) {
		for (int wi = 0; wi < 2; wi++) {
			const size_t n = ns[a];
			const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
			/* all bins; a quarter; the Hann guard bin = N/2 exactly; tiny kmax */
			const size_t kmaxes[] = { n / 2, n / 4 > 0 ? n / 4 : 1, n / 2 - 1, 1, 0 };
			for (size_t b = 0; b < 5; b++) {
				dsp_sdft *s = dsp_sdft_create(n, 3, kmaxes[b], win, 0);
				CHECK(s != NULL, "create n=%zu", n);
				if (!s)
					continue;
				hist h[3] = { { 0 } };
				ref_rng r = { 1000 * n + b };
				const size_t stops[] = { n, n + 1, n + n / 3 + 1, 3 * n + 5 };
				size_t done = 0;
				for (size_t st = 0; st < 4; st++) {
					for (; done < stops[st]; done++) {
						const double t = (double)done;
						double x[3] = {
							ref_rng_uniform(&r),
							900.0 + 40.0 * sin(0.01 * t) + ref_rng_normal(&r),
							3.0 * cos(2.0 * M_PI * t / (double)n) +
								1e-3 * ref_rng_uniform(&r),
						};
						for (int c = 0; c < 3; c++)
							hist_push(&h[c], x[c]);
						dsp_sdft_push(s, x);
					}
					for (size_t c = 0; c < 3; c++) {
						const double e = bins_vs_direct(s, c, &h[c], win);
						CHECK(e <= TOL_DIRECT,
						      "n=%zu %s kmax=%zu ch=%zu after %zu: |dX|/||x|| "
						      "= %.3g > %.0e",
						      n, wi ? "rect" : "hann", kmaxes[b], c, done, e,
						      TOL_DIRECT);
					}
				}
				for (int c = 0; c < 3; c++)
					free(h[c].x);
				dsp_sdft_destroy(&s);
			}
		}
	}
}

/* numpy/scipy: X = rfft(w x) - mean rfft(w) for the last N of L samples (wrapped ring). */
static void test_vectors(void)
{
	const char *root = getenv("MOCAP_SOURCE_ROOT");
	char path[4096];
	snprintf(path, sizeof(path), "%s/tests/sdft/rfft_vectors.txt", root ? root : ".");
	FILE *f = fopen(path, "r");
	CHECK(f != NULL, "open %s", path);
	if (!f)
		return;
	char line[256];
	int cases = 0;
	while (fgets(line, sizeof(line), f)) {
		size_t n, len;
		if (sscanf(line, "case %zu %zu", &n, &len) != 2)
			continue;
		double *x = malloc(len * sizeof(double));
		if (!x)
			abort();
		for (size_t i = 0; i < len; i++)
			CHECK(fscanf(f, "%lf", &x[i]) == 1, "sample %zu of case n=%zu", i, n);
		const double norm = ref_norm2(x + len - n, n);
		for (int wi = 0; wi < 2; wi++) {
			char name[16] = "";
			CHECK(fscanf(f, " win %15s", name) == 1, "window name");
			const dsp_window win = strcmp(name, "rect") ? DSP_WINDOW_HANN : DSP_WINDOW_RECT;
			dsp_sdft *s = dsp_sdft_create(n, 1, n / 2, win, 0);
			CHECK(s != NULL, "create");
			if (!s)
				break;
			for (size_t i = 0; i < len; i++)
				dsp_sdft_push(s, &x[i]);
			double complex *got = malloc((n / 2 + 1) * sizeof(*got));
			double *spec = malloc((n / 2 + 1) * sizeof(double));
			if (!got || !spec)
				abort();
			dsp_sdft_bins(s, 0, got);
			dsp_sdft_spectrum(s, 0, spec);
			const double sw = win == DSP_WINDOW_HANN ? 0.5 * (double)n : (double)n;
			for (size_t k = 0; k <= n / 2; k++) {
				double re, im;
				CHECK(fscanf(f, "%lf %lf", &re, &im) == 2, "ref bin %zu", k);
				const double complex want = CMPLX(re, im);
				worst_numpy = fmax(worst_numpy, cabs(got[k] - want) / norm);
				CHECK(cabs(got[k] - want) <= TOL_DIRECT * norm,
				      "numpy n=%zu %s bin %zu: |dX| %.3g > %.0e*||x||", n, name, k,
				      cabs(got[k] - want), TOL_DIRECT);
				const double amp = ref_coef(n, k) * cabs(want) / sw;
				CHECK_NEAR(spec[k], amp, TOL_DIRECT * norm / sw * 2.0, "spectrum vs numpy");
			}
			free(got);
			free(spec);
			dsp_sdft_destroy(&s);
		}
		free(x);
		cases++;
	}
	fclose(f);
	CHECK(cases == 6, "read %d vector cases, want 6", cases);
}

/* A bin-centred tone of amplitude a on a large offset reads A[k] = a within TOL_TONE. */
static void test_tone(void)
{
	static const size_t ns[] = { 480, 481, 64, 7 };
	for (size_t a = 0; a < 4; a++) {
		const size_t n = ns[a];
		const size_t ks[] = { 1, 2, n / 8 + 1, n / 2 - 1, n / 2 };
		for (int wi = 0; wi < 2; wi++) {
			const dsp_window win = wi ? DSP_WINDOW_RECT : DSP_WINDOW_HANN;
			for (size_t b = 0; b < 5; b++) {
				const size_t k = ks[b];
				/* Hann at k = (N-1)/2 (odd N): the image at N-k is the guard
				 * neighbour and leaks in, so A != a there by definition. */
				if (win == DSP_WINDOW_HANN && 2 * k + 1 == n)
					continue;
				const double amp = 2.5;
				/* k = N/2 (even N) only has a real component: phase 0 there. */
				const double ph = (2 * k == n) ? 0.0 : 0.7;
				dsp_sdft *s = dsp_sdft_create(n, 1, n / 2, win, 0);
				if (!s) {
					CHECK(0, "create");
					continue;
				}
				for (size_t i = 0; i < 2 * n + 13; i++) {
					const double t = (double)((uint64_t)i * k % n);
					const double v = 1234.5 + amp * cos(2.0 * M_PI * t / (double)n + ph);
					dsp_sdft_push(s, &v);
				}
				const double got = dsp_sdft_amplitude(s, 0, k);
				worst_tone = fmax(worst_tone, fabs(got - amp) / amp);
				CHECK(fabs(got - amp) <= TOL_TONE * amp,
				      "tone n=%zu %s k=%zu: A = %.17g want %.17g (rel %.3g > %.0e)", n,
				      wi ? "rect" : "hann", k, got, amp, fabs(got - amp) / amp, TOL_TONE);
				dsp_sdft_destroy(&s);
			}
		}
	}
}

/* count/ready; reset_channel forgets one channel only; explicit re-anchoring; bin_of. */
static void test_reset_count(void)
{
	const size_t n = 101; /* not a multiple of the 4-sample update block: resets and
			       * re-anchorings happen with samples pending */
	dsp_sdft *s = dsp_sdft_create(n, 2, 20, DSP_WINDOW_HANN, 0);
	CHECK(s != NULL, "create");
	if (!s)
		return;
	hist h[2] = { { 0 } };
	ref_rng r = { 77 };
	for (size_t i = 0; i < n - 1; i++) {
		double x[2] = { ref_rng_normal(&r), 5.0 + ref_rng_normal(&r) };
		hist_push(&h[0], x[0]);
		hist_push(&h[1], x[1]);
		dsp_sdft_push(s, x);
	}
	CHECK(dsp_sdft_count(s, 0) == n - 1 && !dsp_sdft_ready(s, 0), "n-1 samples: not ready");
	double x[2] = { 1.0, 2.0 };
	hist_push(&h[0], x[0]);
	hist_push(&h[1], x[1]);
	dsp_sdft_push(s, x);
	CHECK(dsp_sdft_count(s, 1) == n && dsp_sdft_ready(s, 1), "n samples: ready");
	CHECK(!dsp_sdft_ready(s, 2) && dsp_sdft_count(s, 2) == 0, "missing channel: not ready");

	for (int i = 0; i < 2; i++) { /* leave samples pending in the update block */
		double y[2] = { ref_rng_normal(&r), 9.0 + ref_rng_normal(&r) };
		hist_push(&h[0], y[0]);
		hist_push(&h[1], y[1]);
		dsp_sdft_push(s, y);
	}
	double complex before[21], after[21];
	dsp_sdft_bins(s, 0, before);
	dsp_sdft_reset_channel(s, 1);
	dsp_sdft_bins(s, 0, after);
	CHECK(memcmp(before, after, sizeof(before)) == 0, "reset of ch 1 leaves ch 0 bit-identical");
	CHECK(dsp_sdft_count(s, 1) == 0 && !dsp_sdft_ready(s, 1), "reset: count 0, not ready");
	CHECK(dsp_sdft_count(s, 0) == n + 2, "reset: other channel keeps its count");
	dsp_sdft_bins(s, 1, after);
	double zmax = 0.0;
	for (int k = 0; k <= 20; k++)
		zmax = fmax(zmax, cabs(after[k]));
	CHECK(zmax == 0.0, "reset channel reads exact zeros, got max |X| %.3g", zmax);

	/* New history for ch 1 only: its window must hold nothing from before the reset. */
	free(h[1].x);
	h[1] = (hist){ 0 };
	for (size_t i = 0; i < n / 2; i++) {
		double y[2] = { ref_rng_normal(&r), 40.0 + 3.0 * ref_rng_normal(&r) };
		hist_push(&h[0], y[0]);
		hist_push(&h[1], y[1]);
		dsp_sdft_push(s, y);
	}
	CHECK(dsp_sdft_count(s, 1) == n / 2 && !dsp_sdft_ready(s, 1), "half window after reset");
	double e = bins_vs_direct(s, 1, &h[1], DSP_WINDOW_HANN);
	CHECK(e <= TOL_DIRECT, "after reset (zeros before): |dX|/||x|| = %.3g > %.0e", e, TOL_DIRECT);
	for (size_t i = 0; i < n; i++) {
		double y[2] = { ref_rng_normal(&r), 40.0 + 3.0 * ref_rng_normal(&r) };
		hist_push(&h[0], y[0]);
		hist_push(&h[1], y[1]);
		dsp_sdft_push(s, y);
	}
	CHECK(dsp_sdft_ready(s, 1), "full window after reset");
	dsp_sdft_reanchor(s, 1);
	for (int more = 0; more < 3; more++) {
		for (size_t c = 0; c < 2; c++) {
			e = bins_vs_direct(s, c, &h[c], DSP_WINDOW_HANN);
			CHECK(e <= TOL_DIRECT, "after reset + reanchor (+%d) ch %zu: %.3g > %.0e", more,
			      c, e, TOL_DIRECT);
		}
		double y[2] = { ref_rng_normal(&r), 40.0 + 3.0 * ref_rng_normal(&r) };
		hist_push(&h[0], y[0]);
		hist_push(&h[1], y[1]);
		dsp_sdft_push(s, y);
	}
	free(h[0].x);
	free(h[1].x);
	dsp_sdft_destroy(&s);

	CHECK(dsp_sdft_bin_of(480, 5.0, 120.0) == 20, "bin_of 5 Hz");
	CHECK(dsp_sdft_bin_of(480, 1000.0, 120.0) == 240, "bin_of clamps to N/2");
	CHECK(dsp_sdft_bin_of(481, 60.0, 120.0) == 240, "bin_of odd N clamps to (N-1)/2");
	CHECK(dsp_sdft_bin_of(480, 0.124, 120.0) == 0, "bin_of rounds down");
	CHECK(dsp_sdft_bin_of(480, 0.126, 120.0) == 1, "bin_of rounds up");
	CHECK(dsp_sdft_bin_of(480, -3.0, 120.0) == 0, "bin_of negative -> 0");
}

int main(void)
{
	test_invalid();
	test_vs_direct();
	test_vectors();
	test_tone();
	test_reset_count();
	fprintf(stderr, "worst SDFT vs direct |dX|/||x||: %.3g (tolerance %.0e)\n", worst_direct,
		TOL_DIRECT);
	fprintf(stderr, "worst SDFT vs numpy rfft |dX|/||x||: %.3g (tolerance %.0e)\n", worst_numpy,
		TOL_DIRECT);
	fprintf(stderr, "worst tone amplitude rel error: %.3g (tolerance %.0e)\n", worst_tone,
		TOL_TONE);
	return test_done("test_sdft");
}
