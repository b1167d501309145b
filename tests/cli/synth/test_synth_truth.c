/* tests/cli/synth/test_synth_truth.c — mocap-synth puts into each region what its truth says.
 *
 * (a) --still: per marker and axis, region-2 and region-3 RMS measured as DESIGN section 3 defines
 *     them (4-s periodic-Hann windows, mean removed, naive DFT), power-averaged over 15 windows,
 *     against the generator's exact values: region 2 within 0.5 %, region 3 within 2 %, region 1 below
 *     1e-3 mm (the rest pose is constant). (b) Gestures (8 seeds): the clean FK positions (pos - disp)
 *     carry less than 0.1 x the tremor RMS in (fc + 0.25 Hz, 12 Hz] over one 60-s Hann window
 *     (FFTW), i.e. the gestures stay in region 1. (c) Determinism: same seed, same numbers; a different seed differs;
 *     the first n markers do not depend on how many follow. (d) Holes: lengths and placement.
 *     (e) Classes agree with dsp_class_table_match on the default table (when dsp/classes.c exists).
 */
#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "client/synth/synth_gen.h"
#include "client/synth/synth_skel.h"
#include "testutil.h"
#ifdef HAVE_DSP_CLASSES
#include "dsp/classes.h"
#endif

/* Band RMS of one window x[0..N-1] per DESIGN section 3 (Hann, mean removed), bands (lo, hi]. */
static void window_bands(const double *x, size_t n, double fs, const double *cosq, const double *sinq,
			 const double edges[4], double out[3])
{
	double mean = 0, sw2 = 0;
	for (size_t m = 0; m < n; m++)
		mean += x[m];
	mean /= (double)n;
	double *y = malloc(n * sizeof *y);
	for (size_t m = 0; m < n; m++) {
		double w = 0.5 - 0.5 * cos(2 * M_PI * (double)m / (double)n);
		y[m] = w * (x[m] - mean);
		sw2 += w * w;
	}
	double acc[3] = { 0, 0, 0 };
	for (size_t k = 1; k <= n / 2; k++) {
		double re = 0, im = 0;
		for (size_t m = 0; m < n; m++) {
			size_t q = (k * m) % n;
			re += y[m] * cosq[q];
			im -= y[m] * sinq[q];
		}
		double c = (2 * k == n) ? 1 : 2;
		double p = c * (re * re + im * im) / ((double)n * sw2);
		for (int b = 0; b < 3; b++)
			if ((double)k > edges[b] * (double)n / fs + 1e-9 &&
			    (double)k <= edges[b + 1] * (double)n / fs + 1e-9)
				acc[b] += p;
	}
	for (int b = 0; b < 3; b++)
		out[b] = acc[b];
	free(y);
}

static double *run(const synth_skel *s, const synth_options *o, double *disp_out)
{
	synth_gen *g = synth_gen_create(s, o);
	if (!g)
		return NULL;
	size_t nc = 3 * s->n;
	double *pos = malloc(o->frames * nc * sizeof *pos);
	synth_frame f;
	while (synth_gen_next(g, &f) == 1) {
		memcpy(pos + f.index * nc, f.pos, nc * sizeof *pos);
		if (disp_out)
			memcpy(disp_out + f.index * nc, f.disp, nc * sizeof *pos);
	}
	synth_gen_destroy(&g);
	return pos;
}

/* The region-2 RMS per axis the generator puts in: strength (rad) x lever arm (mm). */
static double sigma2(const synth_marker *m)
{
	return m->strength_deg * M_PI / 180.0 * m->segment_mm;
}

static void test_still(double fs)
{
	synth_skel *s = synth_skel_create(0, 3);
	synth_options o = { .rate = fs, .frames = (uint64_t)llround(60 * fs), .seed = 3, .still = 1 };
	double *pos = run(s, &o, NULL);
	CHECK(pos != NULL, "generator");
	size_t n = (size_t)llround(4 * fs), nc = 3 * s->n, nw = o.frames / n;
	double *cosq = malloc(n * sizeof *cosq), *sinq = malloc(n * sizeof *sinq);
	for (size_t q = 0; q < n; q++) {
		cosq[q] = cos(2 * M_PI * (double)q / (double)n);
		sinq[q] = sin(2 * M_PI * (double)q / (double)n);
	}
	double *x = malloc(n * sizeof *x);
	double worst2 = 0, worst3 = 0, worst1 = 0;
	for (size_t c = 0; c < nc; c++) {
		const synth_marker *m = &s->m[c / 3];
		double edges[4] = { 0, m->cutoff_hz, 12.0, fs / 2 };
		double p[3] = { 0, 0, 0 };
		for (size_t w = 0; w < nw; w++) {
			for (size_t i = 0; i < n; i++)
				x[i] = pos[(w * n + i) * nc + c];
			double b[3];
			window_bands(x, n, fs, cosq, sinq, edges, b);
			for (int k = 0; k < 3; k++)
				p[k] += b[k] / (double)nw;
		}
		double r1 = sqrt(p[0]), r2 = sqrt(p[1]), r3 = sqrt(p[2]);
		double e2 = fabs(r2 / sigma2(m) - 1), e3 = fabs(r3 / SYNTH_NOISE_RMS_MM - 1);
		worst1 = fmax(worst1, r1);
		worst2 = fmax(worst2, e2);
		worst3 = fmax(worst3, e3);
		char what[96];
		snprintf(what, sizeof what, "fs %g %s axis %zu region-2 RMS / truth", fs, m->name, c % 3);
		CHECK_NEAR(r2 / sigma2(m), 1.0, 0.005, what);
		snprintf(what, sizeof what, "fs %g %s axis %zu region-3 RMS / truth", fs, m->name, c % 3);
		CHECK_NEAR(r3 / SYNTH_NOISE_RMS_MM, 1.0, 0.02, what);
		snprintf(what, sizeof what, "fs %g %s axis %zu region-1 RMS (mm)", fs, m->name, c % 3);
		CHECK_NEAR(r1, 0.0, 1e-3, what);
	}
	fprintf(stderr, "still fs %g: worst rel. error region 2 %.3g (tol 0.005), region 3 %.3g (tol 0.02),"
		" worst region 1 %.3g mm (tol 1e-3)\n", fs, worst2, worst3, worst1);
	free(x);
	free(cosq);
	free(sinq);
	free(pos);
	synth_skel_destroy(&s);
}

static void test_gesture_band(uint64_t seed)
{
	double fs = 120;
	synth_skel *s = synth_skel_create(70, seed);
	synth_options o = { .rate = fs, .frames = 7200, .seed = seed };
	size_t nc = 3 * s->n, n = o.frames;
	double *disp = malloc(n * nc * sizeof *disp);
	double *pos = run(s, &o, disp);
	double *in = fftw_malloc(n * sizeof *in);
	fftw_complex *out = fftw_malloc((n / 2 + 1) * sizeof *out);
	fftw_plan p = fftw_plan_dft_r2c_1d((int)n, in, out, FFTW_ESTIMATE);
	double worst = 0;
	const char *wname = "";
	for (size_t c = 0; c < nc; c++) {
		const synth_marker *m = &s->m[c / 3];
		double mean = 0, sw2 = 0;
		for (size_t i = 0; i < n; i++)
			mean += pos[i * nc + c] - disp[i * nc + c];
		mean /= (double)n;
		for (size_t i = 0; i < n; i++) {
			double w = 0.5 - 0.5 * cos(2 * M_PI * (double)i / (double)n);
			in[i] = w * (pos[i * nc + c] - disp[i * nc + c] - mean);
			sw2 += w * w;
		}
		fftw_execute(p);
		double acc = 0;
		for (size_t k = 1; k <= n / 2; k++) {
			double f = (double)k * fs / (double)n;
			if (f > m->cutoff_hz + 0.25 && f <= 12.0)
				acc += 2 * (creal(out[k]) * creal(out[k]) + cimag(out[k]) * cimag(out[k])) /
				       ((double)n * sw2);
		}
		/* relative to the tremor put in: leak^2 adds to tremor^2, so a ratio of 0.1 moves the
		 * region-2 RMS by at most 0.5 % */
		double r = sqrt(acc) / sigma2(m);
		if (r > worst) {
			worst = r;
			wname = m->name;
		}
		char what[96];
		snprintf(what, sizeof what, "gesture-only RMS in (fc+0.25, 12] Hz / tremor RMS, %s axis %zu",
			 m->name, c % 3);
		CHECK_NEAR(r, 0.0, 0.1, what);
	}
	fprintf(stderr, "gestures seed %llu: worst clean RMS in (fc+0.25, 12] Hz / tremor %.3g (%s; tol 0.1)\n",
		(unsigned long long)seed, worst, wname);
	fftw_destroy_plan(p);
	fftw_free(in);
	fftw_free(out);
	free(pos);
	free(disp);
	synth_skel_destroy(&s);
}

static void test_determinism(void)
{
	synth_skel *a = synth_skel_create(58, 9), *b = synth_skel_create(20, 9), *c = synth_skel_create(58, 10);
	synth_options o = { .rate = 100, .frames = 600, .seed = 9 };
	synth_options o2 = o;
	o2.seed = 10;
	double *pa = run(a, &o, NULL), *pa2 = run(a, &o, NULL), *pb = run(b, &o, NULL), *pc = run(c, &o2, NULL);
	CHECK(memcmp(pa, pa2, o.frames * 3 * 58 * sizeof *pa) == 0, "same seed gives the same numbers");
	long prefix_diff = 0, seed_same = 0;
	for (size_t i = 0; i < o.frames; i++) {
		for (size_t k = 0; k < 60; k++)
			prefix_diff += pa[i * 174 + k] != pb[i * 60 + k];
		for (size_t k = 0; k < 174; k++)
			seed_same += pa[i * 174 + k] == pc[i * 174 + k];
	}
	CHECK(prefix_diff == 0, "first 20 markers of a 58-marker run equal a 20-marker run (%ld differ)",
	      prefix_diff);
	CHECK(seed_same == 0, "seed 10 vs seed 9: %ld equal numbers (want 0)", seed_same);
	free(pa);
	free(pa2);
	free(pb);
	free(pc);
	synth_skel_destroy(&a);
	synth_skel_destroy(&b);
	synth_skel_destroy(&c);
}

static void test_gaps(void)
{
	double fs = 120;
	synth_skel *s = synth_skel_create(0, 4);
	synth_options o = { .rate = fs, .frames = 7200, .seed = 4, .gaps = 1 };
	synth_gen *g = synth_gen_create(s, &o);
	size_t ng;
	const synth_gap *gp = synth_gen_gaps(g, &ng);
	size_t n_long = 0, n_short = 0;
	for (size_t i = 0; i < ng; i++) {
		if (gp[i].frames == 120)
			n_long++;
		else if (gp[i].frames >= 6 && gp[i].frames <= 24)
			n_short++;
		CHECK(gp[i].start >= 120 && gp[i].start + gp[i].frames <= 7200 - 120,
		      "hole %zu at %llu+%llu keeps 1 s from the ends", i, (unsigned long long)gp[i].start,
		      (unsigned long long)gp[i].frames);
	}
	CHECK(n_long == 1, "one 1-s hole (got %zu)", n_long);
	CHECK(n_short == 8, "eight short holes of 0.05..0.2 s (got %zu)", n_short);
	CHECK(ng == n_long + n_short, "no other holes (%zu)", ng);
	synth_frame f;
	long wrong = 0, nans = 0, want_nans = 0;
	while (synth_gen_next(g, &f) == 1) {
		for (size_t m = 0; m < s->n; m++) {
			int in = 0;
			for (size_t i = 0; i < ng; i++)
				in |= gp[i].marker == m && f.index >= gp[i].start &&
				      f.index < gp[i].start + gp[i].frames;
			for (int a = 0; a < 3; a++) {
				int isn = isnan(f.pos[3 * m + a]);
				nans += isn;
				wrong += isn != in;
			}
			want_nans += 3 * in;
		}
	}
	CHECK(wrong == 0, "NaN exactly inside the holes (%ld samples wrong)", wrong);
	CHECK(nans == want_nans && nans > 0, "%ld NaN samples, want %ld", nans, want_nans);
	synth_gen_destroy(&g);
	synth_skel_destroy(&s);
}

static void test_classes(void)
{
#ifdef HAVE_DSP_CLASSES
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	synth_skel *s = synth_skel_create(86, 1);
	for (size_t i = 0; i < s->n; i++) {
		int matched = 0;
		int k = dsp_class_table_match(&t, s->m[i].name, &matched);
		CHECK(k >= 0 && matched && strcmp(t.cls[k].name, s->m[i].cls) == 0,
		      "%s: synth class %s, dsp_class_table_match %s (matched %d)", s->m[i].name,
		      s->m[i].cls, k >= 0 ? t.cls[k].name : "?", matched);
		CHECK(k >= 0 && t.cls[k].cutoff_hz == s->m[i].cutoff_hz, "%s: cut-off %g vs table %g",
		      s->m[i].name, s->m[i].cutoff_hz, k >= 0 ? t.cls[k].cutoff_hz : NAN);
	}
	synth_skel_destroy(&s);
#else
	fprintf(stderr, "dsp/classes.c absent: class agreement not checked\n");
#endif
}

int main(void)
{
	CHECK(synth_skel_default_count() >= 20, "default skeleton has >= 20 markers");
	test_still(120);
	test_still(100);
	for (uint64_t seed = 1; seed <= 8; seed++)
		test_gesture_band(seed);
	test_determinism();
	test_gaps();
	test_classes();
	return test_done("test_synth_truth");
}
