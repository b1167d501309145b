/* tests/enliven/test_perlin.c — dsp/perlin: the noise field (zero on the lattice, bounded,
 * deterministic, slope constant), and the band generator for each default class band at 120 Hz:
 * power inside [f_lo, f_hi] (periodogram over 1200 s, FFTW) >= 75 % raw and >= 90 % with the
 * order-2 band-pass, RMS per axis within 10 % of the target, identical output for an identical
 * seed, random access equal to sequential output, and every per-sample step below the stated
 * analytic bound (dsp_perlin_band_step_bound).
 */
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/perlin.h"
#include "tests/testutil.h"

#define FS 120.0
#define SECONDS 1200.0

static double fade(double u)
{
	return u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
}

/* k'(d) for d in [-1, 1], by the analytic derivative of d (1 - fade(|d|)). */
static double kprime(double d)
{
	double a = fabs(d);
	return 1.0 - fade(a) - a * 30.0 * a * a * (a - 1.0) * (a - 1.0);
}

static void test_field(void)
{
	dsp_perlin p, q;
	dsp_perlin_init(&p, 42);
	dsp_perlin_init(&q, 42);
	CHECK(memcmp(&p, &q, sizeof p) == 0, "same seed, same field");
	dsp_perlin_init(&q, 43);
	CHECK(memcmp(&p, &q, sizeof p) != 0, "another seed, another field");
	double vmax = 0.0;
	for (int i = -1000; i < 1000; i++) {
		double x = (double)i - p.shift;
		CHECK_NEAR(dsp_perlin_eval(&p, x), 0.0, 1e-9, "zero on a lattice point");
		for (int k = 1; k < 16; k++) {
			double v = fabs(dsp_perlin_eval(&p, x + k / 16.0));
			if (v > vmax)
				vmax = v;
		}
	}
	CHECK(vmax <= 0.5 && vmax > 0.05, "|noise| <= 0.5 (got max %g)", vmax);
	double smax = 0.0;
	for (int i = 0; i <= 100000; i++) {
		double u = i / 100000.0, s = fabs(kprime(u)) + fabs(kprime(u - 1.0));
		if (s > smax)
			smax = s;
	}
	CHECK(smax <= DSP_PERLIN_SLOPE_MAX && smax > DSP_PERLIN_SLOPE_MAX - 1e-3,
	      "slope constant: grid max %.6f vs SLOPE_MAX %.4f", smax, DSP_PERLIN_SLOPE_MAX);
}

/* Fraction of the periodogram power with f_lo <= f <= f_hi. */
static double inband(const double *x, size_t n, double lo, double hi)
{
	double *in = fftw_malloc(n * sizeof *in);
	fftw_complex *out = fftw_malloc((n / 2 + 1) * sizeof *out);
	fftw_plan pl = fftw_plan_dft_r2c_1d((int)n, in, out, FFTW_ESTIMATE);
	memcpy(in, x, n * sizeof *in);
	fftw_execute(pl);
	double tot = 0.0, band = 0.0;
	for (size_t k = 1; k <= n / 2; k++) {
		double p = out[k][0] * out[k][0] + out[k][1] * out[k][1], f = k * FS / (double)n;
		tot += p;
		if (f >= lo && f <= hi)
			band += p;
	}
	fftw_destroy_plan(pl);
	fftw_free(in);
	fftw_free(out);
	return band / tot;
}

static void test_band(double lo, double hi, double rms, int order)
{
	char what[160], err[256];
	dsp_perlin_band_config c = { .fs = FS, .f_lo = lo, .f_hi = hi, .rms = rms,
				     .bandpass_order = order, .seed = 7 };
	dsp_perlin_band *g = dsp_perlin_band_create(&c, err, sizeof err);
	dsp_perlin_band *h = dsp_perlin_band_create(&c, err, sizeof err);
	CHECK(g && h, "create %g..%g: %s", lo, hi, err);
	if (!g || !h)
		return;
	size_t n = (size_t)(SECONDS * FS);
	double *x[3];
	for (int a = 0; a < 3; a++)
		x[a] = malloc(n * sizeof(double));
	double maxstep = 0.0, prev[3] = { 0 };
	int same = 1;
	for (size_t i = 0; i < n; i++) {
		double v[3], w[3];
		dsp_perlin_band_next(g, v);
		dsp_perlin_band_next(h, w);
		for (int a = 0; a < 3; a++) {
			x[a][i] = v[a];
			same &= v[a] == w[a];
			if (i && fabs(v[a] - prev[a]) > maxstep)
				maxstep = fabs(v[a] - prev[a]);
			prev[a] = v[a];
		}
	}
	snprintf(what, sizeof what, "band %g..%g order %d", lo, hi, order);
	CHECK(same, "%s: identical seed gives identical output", what);
	double need = order ? 0.90 : 0.75;
	for (int a = 0; a < 3; a++) {
		double s = 0.0, m = 0.0;
		for (size_t i = 0; i < n; i++)
			m += x[a][i];
		m /= (double)n;
		for (size_t i = 0; i < n; i++)
			s += (x[a][i] - m) * (x[a][i] - m);
		double got = sqrt(s / (double)n), fr = inband(x[a], n, lo, hi);
		fprintf(stderr, "%s axis %d: rms %.5g (target %.5g, %+.1f %%), in band %.1f %% "
			"(model %.1f %%)\n", what, a, got, rms, 100.0 * (got / rms - 1.0), 100.0 * fr,
			100.0 * dsp_perlin_band_inband(g));
		CHECK(fabs(got / rms - 1.0) <= 0.10, "%s axis %d: rms %g vs target %g (10 %%)", what,
		      a, got, rms);
		CHECK(fr >= need, "%s axis %d: %.3f of the power in band, need %.2f", what, a, fr, need);
	}
	double bound = dsp_perlin_band_step_bound(g);
	fprintf(stderr, "%s: max step %.4g, bound %.4g (ratio %.2f)\n", what, maxstep, bound,
		bound / maxstep);
	CHECK(maxstep <= bound, "%s: max step %g above the bound %g", what, maxstep, bound);
	CHECK(bound <= 20.0 * maxstep, "%s: bound %g not within 20x of the max step %g", what,
	      bound, maxstep);
	/* Random access: sample 50000 after a seek equals the sequential value. */
	dsp_perlin_band_seek(h, 50000);
	double v[3];
	dsp_perlin_band_next(h, v);
	for (int a = 0; a < 3; a++)
		CHECK_NEAR(v[a], x[a][50000], 1e-9 * rms, "seek(50000) equals sequential output");
	/* Another seed is another noise. */
	c.seed = 8;
	dsp_perlin_band *k = dsp_perlin_band_create(&c, err, sizeof err);
	dsp_perlin_band_next(k, v);
	dsp_perlin_band_next(k, v);
	CHECK(v[0] != x[0][1], "%s: another seed differs", what);
	dsp_perlin_band_destroy(&k);
	for (int a = 0; a < 3; a++)
		free(x[a]);
	dsp_perlin_band_destroy(&g);
	dsp_perlin_band_destroy(&h);
	CHECK(g == NULL, "destroy nulls the pointer");
	dsp_perlin_band_destroy(&g);
}

static void test_invalid(void)
{
	char err[256] = "";
	dsp_perlin_band_config c = { .fs = 120, .f_lo = 2, .f_hi = 70, .rms = 1 };
	CHECK(dsp_perlin_band_create(&c, err, sizeof err) == NULL && strstr(err, "band"),
	      "f_hi above fs/2 rejected naming the band (%s)", err);
	c.f_hi = 12;
	c.rms = -1;
	CHECK(dsp_perlin_band_create(&c, err, sizeof err) == NULL && strstr(err, "rms"),
	      "negative rms rejected (%s)", err);
	c.rms = 1;
	c.bandpass_order = 9;
	CHECK(dsp_perlin_band_create(&c, err, sizeof err) == NULL, "order 9 rejected");
	dsp_perlin_band_destroy(NULL);
}

/* The soft limiter: |x| < limit always, RMS kept within 2 % of the unlimited one. */
static void test_limit(void)
{
	char err[256];
	dsp_perlin_band_config c = { .fs = FS, .f_lo = 0.5, .f_hi = 12, .rms = 1.0,
				     .bandpass_order = 2, .seed = 3 };
	dsp_perlin_band *g = dsp_perlin_band_create(&c, err, sizeof err);
	c.limit = 4.0;
	dsp_perlin_band *h = dsp_perlin_band_create(&c, err, sizeof err);
	double s0 = 0, s1 = 0, m0 = 0, m1 = 0;
	size_t n = (size_t)(600 * FS);
	for (size_t i = 0; i < n; i++) {
		double v[3], w[3];
		dsp_perlin_band_next(g, v);
		dsp_perlin_band_next(h, w);
		for (int a = 0; a < 3; a++) {
			s0 += v[a] * v[a];
			s1 += w[a] * w[a];
			m0 = fmax(m0, fabs(v[a]));
			m1 = fmax(m1, fabs(w[a]));
		}
	}
	fprintf(stderr, "limiter: peak %.3f -> %.3f (limit 4), rms %.4f -> %.4f\n", m0, m1,
		sqrt(s0 / (3.0 * n)), sqrt(s1 / (3.0 * n)));
	CHECK(m1 < 4.0, "limited peak %g < 4", m1);
	CHECK(fabs(sqrt(s1 / s0) - 1.0) <= 0.02, "limiter keeps the RMS within 2 %%");
	dsp_perlin_band_destroy(&g);
	dsp_perlin_band_destroy(&h);
}

int main(void)
{
	test_field();
	test_limit();
	test_invalid();
	/* The seed's classes: hips, waist/upper spine, neck/shoulder, elbow/wrist, hand. */
	static const double lo[] = { 0.25, 0.5, 1.0, 2.0, 4.0 };
	static const double deg[] = { 6.37e-3, 4.78e-3, 2.39e-3, 2.39e-3, 2.39e-3 };
	for (int i = 0; i < 5; i++) {
		test_band(lo[i], 12.0, deg[i], 0);
		test_band(lo[i], 12.0, deg[i], 2);
	}
	return test_done("test_perlin");
}
