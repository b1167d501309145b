/* tests/filter/test_fftclean.c — dsp/fftclean (the seed's FFT cleaning of one run) against the
 * numpy definition (vectors/fftclean.txt from gen_fftclean_vectors.py) over the issue-15 grid:
 * |y - y_numpy| <= 1e-9·std(x) at every stored sample, worst per run-length family printed;
 * analytic cases: a sine-series mode comes out scaled by H(f_k) exactly (1e-12), a line and
 * runs of 1-2 samples pass unchanged, the end samples stay; the plan cache keeps one plan per
 * length (memory unchanged on a repeat, bounded over many lengths); bad arguments are refused,
 * and a result that would overflow is refused with x unchanged.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/fftclean.h"
#include "tests/testutil.h"

#define LCG_MUL 6364136223846793005ULL
#define LCG_ADD 1442695040888963407ULL

/* signal(n, fs, cell) of gen_fftclean_vectors.py, the same expression in the same order. */
static void make_signal(double *x, size_t n, double fs, int cell)
{
	uint64_t s = (uint64_t)cell + 1;
	for (size_t i = 0; i < n; i++) {
		s = s * LCG_MUL + LCG_ADD;
		double noise = (double)(s >> 11) / (double)(1ULL << 53) - 0.5;
		double t = (double)i / fs;
		x[i] = -300.0 + 41.3 * t + 25.0 * sin(2.0 * M_PI * 0.37 * t + 0.2 * cell) +
		       6.0 * sin(2.0 * M_PI * 2.9 * t + 1.3) + 1.5 * sin(2.0 * M_PI * 9.1 * t) + noise;
	}
}

static double stdev(const double *x, size_t n)
{
	double m = 0, v = 0;
	for (size_t i = 0; i < n; i++)
		m += x[i];
	m /= (double)n;
	for (size_t i = 0; i < n; i++)
		v += (x[i] - m) * (x[i] - m);
	return sqrt(v / (double)n);
}

#define NFAM 10
static const char *const fams[NFAM] = { "2", "padlen+1", "50", "0.5s", "3s",
					"L-1", "L", "L+1", "2L+B", "30s" };

static void vectors(const char *path)
{
	FILE *f = fopen(path, "r");
	CHECK(f != NULL, "%s: cannot open", path);
	if (!f)
		return;
	dsp_fftclean *c = dsp_fftclean_create();
	double worst[NFAM] = { 0 };
	int cells[NFAM] = { 0 }, cell = 0;
	long samples = 0;
	char line[256];
	double *x = NULL, *y = NULL;
	while (fgets(line, sizeof line, f)) {
		if (line[0] == '#')
			continue;
		double fs, fc;
		int order, k;
		size_t n;
		char fam[32];
		if (sscanf(line, "cell %lf %d %lf %zu %31s %d", &fs, &order, &fc, &n, fam, &k) != 6) {
			CHECK(0, "%s: bad line '%s'", path, line);
			break;
		}
		x = realloc(x, n * sizeof(double));
		y = realloc(y, n * sizeof(double));
		make_signal(x, n, fs, cell);
		memcpy(y, x, n * sizeof(double));
		int r = dsp_fftclean_run(c, y, n, fs, fc, order);
		CHECK(r == 0, "cell %d: run returned %d", cell, r);
		double sd = stdev(x, n), tol = 1e-9 * sd, w = 0;
		int fi = 0;
		while (fi < NFAM && strcmp(fams[fi], fam) != 0)
			fi++;
		CHECK(fi < NFAM, "cell %d: family '%s'", cell, fam);
		for (int j = 0; j < k; j++) {
			size_t i;
			double want;
			if (!fgets(line, sizeof line, f) || sscanf(line, "%zu %lf", &i, &want) != 2 || i >= n) {
				CHECK(0, "cell %d: bad sample row", cell);
				break;
			}
			double e = fabs(y[i] - want);
			CHECK(e <= tol, "cell %d (fs %g order %d fc %g n %zu %s) sample %zu: %.17g vs %.17g, "
			      "|diff| %.3g > 1e-9·std %.3g", cell, fs, order, fc, n, fam, i, y[i], want, e, tol);
			if (sd > 0 && e / sd > w)
				w = e / sd;
			samples++;
		}
		if (fi < NFAM) {
			worst[fi] = fmax(worst[fi], w);
			cells[fi]++;
		}
		cell++;
	}
	fclose(f);
	CHECK(cell == 800, "%d cells (want 800: 5 rates x 4 orders x 4 cut-offs x 10 lengths)", cell);
	fprintf(stderr, "fftclean vs numpy, %d cells, %ld samples; worst |diff|/std(x) per family:\n",
		cell, samples);
	for (int i = 0; i < NFAM; i++)
		fprintf(stderr, "  %-9s %3d cells  %.3g\n", fams[i], cells[i], worst[i]);
	free(x);
	free(y);
	dsp_fftclean_destroy(&c);
}

/* x = sin(pi·k·i/(n-1)) is mode k of the sine series: y = H(k·fs/(2n-2))·x. */
static void analytic(void)
{
	dsp_fftclean *c = dsp_fftclean_create();
	const size_t ns[] = { 3, 4, 17, 100, 1001 };
	for (size_t a = 0; a < sizeof ns / sizeof ns[0]; a++) {
		size_t n = ns[a];
		double *x = malloc(n * sizeof(double));
		for (size_t k = 1; k + 1 < n && k < 40; k += (n > 20 ? 7 : 1))
			for (int order = 1; order <= 8; order += 3) {
				double fs = 120, fc = 4, f = (double)k * fs / (double)(2 * n - 2);
				double h = 1.0 / sqrt(1.0 + pow(f / fc, 2.0 * order));
				for (size_t i = 0; i < n; i++)
					x[i] = 3.0 * sin(M_PI * (double)k * (double)i / (double)(n - 1)) + 7.0;
				CHECK(dsp_fftclean_run(c, x, n, fs, fc, order) == 0, "mode run");
				double w = 0;
				for (size_t i = 0; i < n; i++) {
					double want = 3.0 * h * sin(M_PI * (double)k * (double)i / (double)(n - 1)) + 7.0;
					w = fmax(w, fabs(x[i] - want));
				}
				CHECK(w <= 1e-12 * 3.0 * sqrt((double)n), "mode k=%zu n=%zu order %d: err %.3g",
				      k, n, order, w);
			}
		/* a line passes unchanged (d = 0), and so do the end samples of anything */
		for (size_t i = 0; i < n; i++)
			x[i] = -2.5 + 0.75 * (double)i;
		CHECK(dsp_fftclean_run(c, x, n, 60, 0.5, 2) == 0, "line run");
		double w = 0;
		for (size_t i = 0; i < n; i++)
			w = fmax(w, fabs(x[i] - (-2.5 + 0.75 * (double)i)));
		CHECK(w <= 1e-12 * (double)n, "line n=%zu changed by %.3g", n, w);
		free(x);
	}
	double one[1] = { 4.25 }, two[2] = { 1.0, -3.0 };
	CHECK(dsp_fftclean_run(c, one, 1, 100, 1, 2) == 0 && one[0] == 4.25, "n=1 unchanged");
	CHECK(dsp_fftclean_run(c, two, 2, 100, 1, 2) == 0 && two[0] == 1.0 && two[1] == -3.0,
	      "n=2 unchanged");
	double ends[9] = { 1, 9, -4, 2, 8, 0, 3, 3, -7 };
	CHECK(dsp_fftclean_run(c, ends, 9, 100, 1, 2) == 0, "ends run");
	CHECK(fabs(ends[0] - 1) < 1e-13 && fabs(ends[8] + 7) < 1e-13, "end samples stay: %g %g",
	      ends[0], ends[8]);
	/* bad arguments: refused, x unchanged */
	double b[4] = { 1, 2, NAN, 4 };
	CHECK(dsp_fftclean_run(c, b, 4, 100, 1, 2) == -EINVAL && b[1] == 2, "NaN refused");
	b[2] = 3;
	CHECK(dsp_fftclean_run(c, b, 4, 100, 0, 2) == -EINVAL, "fc 0 refused");
	CHECK(dsp_fftclean_run(c, b, 4, 0, 1, 2) == -EINVAL, "fs 0 refused");
	CHECK(dsp_fftclean_run(c, b, 4, 100, 1, 0) == -EINVAL, "order 0 refused");
	CHECK(dsp_fftclean_run(c, b, 4, 100, 1, 9) == -EINVAL, "order 9 refused");
	CHECK(dsp_fftclean_run(c, b, 0, 100, 1, 2) == -EINVAL, "n 0 refused");
	CHECK(b[0] == 1 && b[1] == 2 && b[2] == 3 && b[3] == 4, "x unchanged after refusals");
	/* finite but overflowing on the way: -ERANGE, x unchanged */
	double big[5] = { 1.7e308, -1.7e308, 1.7e308, -1.7e308, 1.7e308 };
	CHECK(dsp_fftclean_run(c, big, 5, 100, 1, 2) == -ERANGE && big[1] == -1.7e308 &&
	      big[2] == 1.7e308, "overflow: -ERANGE, x unchanged");
	dsp_fftclean_destroy(&c);
	dsp_fftclean_destroy(&c); /* NULL: no-op */
	CHECK(c == NULL, "destroy nulls");
}

/* One plan per length: a repeat allocates nothing; many lengths stay bounded (32 kept). */
static void cache(void)
{
	dsp_fftclean *c = dsp_fftclean_create();
	double *x = calloc(5000, sizeof(double));
	dsp_fftclean_run(c, x, 1000, 100, 1, 2);
	size_t m1 = dsp_fftclean_memory(c);
	for (int i = 0; i < 10; i++)
		dsp_fftclean_run(c, x, 1000, 100, 1, 2);
	CHECK(dsp_fftclean_memory(c) == m1, "repeat length: memory %zu -> %zu", m1,
	      dsp_fftclean_memory(c));
	dsp_fftclean_run(c, x, 1001, 100, 1, 2);
	CHECK(dsp_fftclean_memory(c) == m1 + 2000 * sizeof(double) + 1001 * 2 * sizeof(double),
	      "a new length adds its buffers: %zu -> %zu", m1, dsp_fftclean_memory(c));
	for (size_t n = 3; n < 3 + 200; n++)
		dsp_fftclean_run(c, x, 4000 + n, 100, 1, 2);
	size_t mm = dsp_fftclean_memory(c);
	CHECK(mm <= 32 * 4 * 4203 * sizeof(double) + 4096, "200 lengths: %zu bytes (32 plans at most)",
	      mm);
	/* still right after evictions */
	for (size_t i = 0; i < 1000; i++)
		x[i] = 3.0 * sin(M_PI * 5.0 * (double)i / 999.0);
	dsp_fftclean_run(c, x, 1000, 100, 1e6, 2);
	CHECK(fabs(x[100] - 3.0 * sin(M_PI * 500.0 / 999.0)) < 1e-12, "after evictions: %.17g", x[100]);
	free(x);
	dsp_fftclean_destroy(&c);
}

int main(int argc, char **argv)
{
	const char *root = getenv("MOCAP_SOURCE_ROOT");
	char path[4096];
	snprintf(path, sizeof path, "%s/tests/filter/vectors/fftclean.txt",
		 argc > 1 ? argv[1] : root ? root : ".");
	if (argc > 1)
		snprintf(path, sizeof path, "%s", argv[1]);
	vectors(path);
	analytic();
	cache();
	return test_done("filter_fftclean");
}
