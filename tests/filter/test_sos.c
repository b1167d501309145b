/* tests/filter/test_sos.c — the SOS cascade: steady state, causal output, ramp lag, rejections.
 * Reference: tests/filter/vectors/sosfilt.txt (gen_filter_vectors.py): scipy sosfilt_zi and
 * sosfilt(sos, x, zi=sosfilt_zi(sos)*x[0]) on LCG white noise (regenerated here bit for bit) and
 * on a step. Analytic checks: a constant gives a constant from sample 0 over the whole design
 * grid; a ramp lags by the reported DC group delay (+-0.05 samples).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"
#include "dsp/sos.h"
#include "tests/testutil.h"

#define Y_RTOL 1e-9     /* |y - y_ref| <= Y_RTOL * max|y_ref| */
/* |zi - zi_ref| <= ZI_RTOL * max|zi_ref|: scipy solves (I - A) zi = B by LU, we use the closed
 * form; both round, and the system's condition grows as 1/A_s(1) for poles near z = 1. */
#define ZI_RTOL 1e-11
/* Constant input: |y - H(1)*x0| <= tol * |x0|, tol = max(CONST_RTOL, CONST_K * eps * kappa),
 * kappa = sum over sections of 1/|A_s(1)|. The rounding in TDF-II feedback is amplified by
 * 1/A_s(1), so for order >= 5 below 0.5 Hz at 240 Hz no double-precision cascade (scipy's
 * sosfilt included: 2.0e-11) holds 1e-12; kappa states that floor per design. */
#define CONST_RTOL 1e-12
#define CONST_K 8.0
#define DCGAIN_TOL 1e-11 /* product of section gains vs 1 (lp) or 0 (hp, bp); scipy: 2.2e-12 */
#define LAG_TOL 0.05    /* samples */
#define MAX_N 4096

static const uint64_t LCG_MUL = 6364136223846793005ULL;
static const uint64_t LCG_ADD = 1442695040888963407ULL;

static int parse_kind(const char *s, dsp_butter_type *t)
{
	if (!strcmp(s, "lp"))
		*t = DSP_BUTTER_LOWPASS;
	else if (!strcmp(s, "hp"))
		*t = DSP_BUTTER_HIGHPASS;
	else if (!strcmp(s, "bp"))
		*t = DSP_BUTTER_BANDPASS;
	else
		return -1;
	return 0;
}

static int design(dsp_sos *f, dsp_butter_type type, int order, double f1, double f2, double fs)
{
	double sos[DSP_SOS_MAX_SECTIONS][6];
	int nsec = 0;
	int rc = dsp_butter_design(type, order, f1, f2, fs, sos, DSP_SOS_MAX_SECTIONS, &nsec);
	/* The cast: C11 does not convert double (*)[6] to const double (*)[6] implicitly. */
	return rc < 0 ? rc : dsp_sos_init(f, (const double(*)[6])sos, nsec);
}

/* Same generator as gen_filter_vectors.py: x = 0.25 + u, u uniform in [-0.5, 0.5), exact. */
static void lcg_noise(double *x, int n, uint64_t seed)
{
	uint64_t s = seed;
	for (int i = 0; i < n; i++) {
		s = s * LCG_MUL + LCG_ADD;
		x[i] = 0.25 + ((double)(s >> 11) * 0x1p-53 - 0.5);
	}
}

static void test_against_scipy(void)
{
	static double x[MAX_N], y[MAX_N], yref[MAX_N];
	const char *root = getenv("MOCAP_SOURCE_ROOT");
	char path[4096], line[512];
	double worst_y = 0.0, worst_zi = 0.0;
	int ncase = 0;

	CHECK(root != NULL, "MOCAP_SOURCE_ROOT is not set");
	if (!root)
		return;
	snprintf(path, sizeof(path), "%s/tests/filter/vectors/sosfilt.txt", root);
	FILE *fp = fopen(path, "r");
	CHECK(fp != NULL, "cannot open %s", path);
	if (!fp)
		return;

	while (fgets(line, sizeof(line), fp)) {
		char name[64], kind[8], input[8];
		int order, n;
		unsigned long long seed;
		double f1, f2, fs, zref[DSP_SOS_MAX_SECTIONS][2];
		dsp_butter_type type;
		dsp_sos f;

		if (line[0] == '#' || line[0] == '\n')
			continue;
		if (sscanf(line, "case %63s %7s %d %lf %lf %lf %7s %d %llu", name, kind, &order, &f1,
			   &f2, &fs, input, &n, &seed) != 9 || parse_kind(kind, &type) < 0 ||
		    n < 1 || n > MAX_N) {
			CHECK(0, "%s: bad case line: %s", path, line);
			break;
		}
		int rc = design(&f, type, order, f1, f2, fs);
		CHECK(rc == 0, "%s: design/init rc %d", name, rc);
		if (rc != 0)
			break;
		int ok = 1;
		for (int s = 0; s < f.nsec && ok; s++)
			ok = fgets(line, sizeof(line), fp) &&
			     sscanf(line, "zi %lf %lf", &zref[s][0], &zref[s][1]) == 2;
		for (int i = 0; i < n && ok; i++)
			ok = fgets(line, sizeof(line), fp) && sscanf(line, "%lf", &yref[i]) == 1;
		CHECK(ok, "%s: truncated vectors", name);
		if (!ok)
			break;

		/* Steady state, against sosfilt_zi. */
		double zmax = 0.0, zdiff = 0.0;
		for (int s = 0; s < f.nsec; s++)
			for (int j = 0; j < 2; j++) {
				zmax = fmax(zmax, fabs(zref[s][j]));
				zdiff = fmax(zdiff, fabs(f.zi[s][j] - zref[s][j]));
			}
		CHECK(zdiff <= ZI_RTOL * zmax, "%s: zi |diff| %.3g > %.3g * %.3g", name, zdiff,
		      ZI_RTOL, zmax);
		worst_zi = fmax(worst_zi, zdiff / zmax);

		if (!strcmp(input, "noise"))
			lcg_noise(x, n, seed);
		else
			for (int i = 0; i < n; i++)
				x[i] = i < 50 ? 2.5 : -1.0;
		double state[2 * DSP_SOS_MAX_SECTIONS];
		dsp_sos_reset(&f, state, x[0]);
		dsp_sos_run(&f, state, x, y, (size_t)n, 1);
		double ymax = 0.0, ydiff = 0.0;
		for (int i = 0; i < n; i++) {
			ymax = fmax(ymax, fabs(yref[i]));
			ydiff = fmax(ydiff, fabs(y[i] - yref[i]));
		}
		CHECK(ydiff <= Y_RTOL * ymax, "%s: max |y - y_ref| %.3g > %.0e * %.3g", name, ydiff,
		      Y_RTOL, ymax);
		printf("sosfilt %-22s n %4d: max |y - y_ref| / max|y_ref| = %.3g, zi rel %.3g\n",
		       name, n, ydiff / ymax, zdiff / zmax);
		worst_y = fmax(worst_y, ydiff / ymax);
		ncase++;
	}
	fclose(fp);
	CHECK(ncase == 8, "%d sosfilt cases read, expected 8", ncase);
	printf("sosfilt: %d cases, worst relative |y diff| %.3g (tol %.0e), worst zi %.3g (tol %.0e)\n",
	       ncase, worst_y, Y_RTOL, worst_zi, ZI_RTOL);
}

/* Constant input over the whole design grid: output H(1)*x0 from sample 0 on. */
static void test_constant(void)
{
	static const double rates[] = { 60.0, 100.0, 120.0, 240.0 };
	static const double cut[] = { 0.25, 0.5, 1.0, 2.0, 4.0, 12.0, 20.0 };
	static const double band[][2] = { { 2.0, 12.0 }, { 0.5, 4.0 }, { 1.0, 20.0 } };
	const double x0 = -1234.5678;
	double worst = 0.0, worst_kappa = 0.0, worst_gain = 0.0;
	int ndesign = 0, nstrict = 0, nstrict_ok = 0, nover = 0;

	for (int r = 0; r < 4; r++)
		for (int order = 1; order <= DSP_BUTTER_MAX_ORDER; order++)
			for (int c = 0; c < 7 + 3; c++)
				for (int t = 0; t < (c < 7 ? 2 : 1); t++) {
					dsp_butter_type type = c >= 7 ? DSP_BUTTER_BANDPASS
							       : t ? DSP_BUTTER_HIGHPASS
								   : DSP_BUTTER_LOWPASS;
					double f1 = c < 7 ? cut[c] : band[c - 7][0];
					double f2 = c < 7 ? 0.0 : band[c - 7][1];
					dsp_sos f;
					if (f1 >= rates[r] / 2 || f2 >= rates[r] / 2)
						continue;
					int rc = design(&f, type, order, f1, f2, rates[r]);
					CHECK(rc == 0, "constant: design rc %d", rc);
					if (rc)
						continue;
					char what[96];
					snprintf(what, sizeof(what), "type %d order %d %g-%g Hz @%g", type,
						 order, f1, f2, rates[r]);
					double ideal = type == DSP_BUTTER_LOWPASS ? 1.0 : 0.0;
					double dg = fabs(f.dc_gain - ideal);
					CHECK(dg <= DCGAIN_TOL, "%s: dc gain %.17g", what, f.dc_gain);
					worst_gain = fmax(worst_gain, dg);

					double kappa = 0.0;
					for (int s = 0; s < f.nsec; s++)
						kappa += 1.0 / fabs(1.0 + f.c[s][4] + f.c[s][5]);
					double tol = fmax(CONST_RTOL, CONST_K * 0x1p-52 * kappa);
					double state[2 * DSP_SOS_MAX_SECTIONS], maxd = 0.0;
					dsp_sos_reset(&f, state, x0);
					for (int i = 0; i < 2000; i++) {
						double y = dsp_sos_step(&f, state, x0);
						maxd = fmax(maxd, fabs(y - f.dc_gain * x0));
					}
					double rel = maxd / fabs(x0);
					CHECK(rel <= tol, "%s: constant off by %.3g relative (tol %.3g)", what,
					      rel, tol);
					if (tol == CONST_RTOL) {
						nstrict++;
						nstrict_ok += rel <= CONST_RTOL;
					}
					if (rel > CONST_RTOL) {
						nover++;
						printf("constant above %.0e: %s: %.3g (eps*kappa "
						       "tol %.3g)\n", CONST_RTOL, what, rel, tol);
					}
					worst = fmax(worst, rel);
					worst_kappa = fmax(worst_kappa, rel / (0x1p-52 * kappa));
					ndesign++;
				}
	CHECK(ndesign == 544, "constant: %d designs, expected 544", ndesign);
	printf("constant input: %d designs x 2000 samples: worst |y - H(1)x0|/|x0| %.3g, worst in "
	       "units of eps*kappa %.2f (tol %.0f); %d/%d designs with kappa tol below %.0e held it; "
	       "%d designs in all above it; worst |dc gain - ideal| %.3g (tol %.0e)\n",
	       ndesign, worst, worst_kappa, CONST_K, nstrict_ok, nstrict, CONST_RTOL, nover, worst_gain,
	       DCGAIN_TOL);
}

/* Ramp x[i] = i through a low-pass: after the transient, x - y is the lag in samples. */
static void check_ramp_lag(int order, double fc, double fs, double want_samples)
{
	dsp_sos f;
	double state[2 * DSP_SOS_MAX_SECTIONS];
	double tau = dsp_butter_group_delay(order, fc, fs) * fs;
	int rc = design(&f, DSP_BUTTER_LOWPASS, order, fc, 0.0, fs);

	CHECK(rc == 0, "ramp: design rc %d", rc);
	if (rc)
		return;
	/* The slowest pole decays as exp(-t/tau): 60 tau leaves e^-60 of the transient. */
	long n = (long)(60.0 * tau) + 500;
	double lag_first = 0.0, lag_min = INFINITY, lag_max = -INFINITY;
	dsp_sos_reset(&f, state, 0.0);
	for (long i = 0; i < n; i++) {
		double y = dsp_sos_step(&f, state, (double)i);
		if (i >= n - 200) {
			double lag = (double)i - y;
			lag_first = i == n - 200 ? lag : lag_first;
			lag_min = fmin(lag_min, lag);
			lag_max = fmax(lag_max, lag);
		}
	}
	char what[128];
	snprintf(what, sizeof(what), "ramp lag order %d, %g Hz, %g Hz (samples)", order, fc, fs);
	CHECK_NEAR(lag_first, tau, LAG_TOL, what);
	if (want_samples > 0)
		CHECK_NEAR(lag_first, want_samples, LAG_TOL, what);
	/* Settled: the lag is the same over the last 200 samples. */
	CHECK(lag_max - lag_min <= 1e-6, "%s: lag still moving by %.3g", what, lag_max - lag_min);
	printf("ramp lag order %d %5g Hz @%4g Hz: measured %.6f samples, group delay %.6f "
	       "(|diff| %.2g, tol %.2g)\n",
	       order, fc, fs, lag_first, tau, fabs(lag_first - tau), LAG_TOL);
}

static void test_ramp_lag(void)
{
	check_ramp_lag(2, 0.25, 100.0, 90.03);
	check_ramp_lag(1, 2.0, 100.0, 0);
	check_ramp_lag(4, 1.0, 120.0, 0);
	check_ramp_lag(8, 4.0, 240.0, 0);
	check_ramp_lag(8, 0.5, 60.0, 0);
	check_ramp_lag(3, 12.0, 60.0, 0);
}

/* dsp_sos_run with a stride, in place, must equal a loop of dsp_sos_step exactly. */
static void test_run_stride_alias(void)
{
	enum { N = 500, STRIDE = 3 };
	static double buf[N * STRIDE], ref[N];
	dsp_sos f;
	double s1[2 * DSP_SOS_MAX_SECTIONS], s2[2 * DSP_SOS_MAX_SECTIONS];

	CHECK(design(&f, DSP_BUTTER_BANDPASS, 3, 1.0, 20.0, 120.0) == 0, "stride: design");
	for (int i = 0; i < N * STRIDE; i++)
		buf[i] = sin(0.05 * i) + (i % STRIDE ? 100.0 : 0.0);
	dsp_sos_reset(&f, s1, buf[0]);
	dsp_sos_reset(&f, s2, buf[0]);
	for (int i = 0; i < N; i++)
		ref[i] = dsp_sos_step(&f, s1, buf[i * STRIDE]);
	dsp_sos_run(&f, s2, buf, buf, N, STRIDE);
	int bad = 0, untouched = 1;
	for (int i = 0; i < N; i++) {
		bad += buf[i * STRIDE] != ref[i];
		for (int j = 1; j < STRIDE; j++)
			untouched &= buf[i * STRIDE + j] == sin(0.05 * (i * STRIDE + j)) + 100.0;
	}
	CHECK(bad == 0, "stride/alias: %d samples differ from dsp_sos_step", bad);
	CHECK(untouched, "stride/alias: samples between strides were written");
	CHECK(memcmp(s1, s2, sizeof(double) * 2 * (size_t)f.nsec) == 0, "stride: final state differs");
}

static void test_init(void)
{
	double rows[2][6] = { { 0.2, 0.4, 0.2, 2.0, -1.0, 0.5 }, { 1.0, 2.0, 1.0, 4.0, -2.0, 1.0 } };
	dsp_sos f;

	CHECK(dsp_sos_init(&f, (const double(*)[6])rows, 2) == 0, "init with a0 != 1");
	CHECK(f.nsec == 2, "nsec %d", f.nsec);
	/* Rows are divided by a0 (powers of two here, so the result is exact). */
	CHECK(f.c[0][0] == 0.1 && f.c[0][1] == 0.2 && f.c[0][3] == 1.0 && f.c[0][4] == -0.5 &&
	      f.c[0][5] == 0.25, "row 0 not normalised");
	CHECK(f.c[1][0] == 0.25 && f.c[1][1] == 0.5 && f.c[1][4] == -0.5 && f.c[1][5] == 0.25,
	      "row 1 not normalised");
	/* H0 = 0.4/0.75, H1 = 1/0.75: dc gain 0.4/0.5625. zi by hand for section 0:
	 * z1 = H0 - b0 = 0.43333..., z2 = b2 - a2*H0 = 0.1 - 0.25*0.5333... = -0.03333... */
	CHECK_NEAR(f.dc_gain, 0.4 / 0.5625, 1e-15, "dc gain");
	CHECK_NEAR(f.zi[0][0], 0.4 / 0.75 - 0.1, 1e-15, "zi[0][0]");
	CHECK_NEAR(f.zi[0][1], 0.1 - 0.25 * (0.4 / 0.75), 1e-15, "zi[0][1]");
	CHECK_NEAR(f.zi[1][0], (0.4 / 0.75) * (1.0 / 0.75 - 0.25), 1e-15, "zi[1][0] (scaled)");

	dsp_sos g;
	memset(&g, 0x5a, sizeof(g));
	unsigned char before[sizeof(g)];
	memcpy(before, &g, sizeof(g));
	double zero_a0[1][6] = { { 1, 2, 1, 0, 0.5, 0.25 } };
	double zero_suma[1][6] = { { 1, 2, 1, 1, -2.0, 1.0 } };
	CHECK(dsp_sos_init(NULL, (const double(*)[6])rows, 2) == -EINVAL, "init NULL f");
	CHECK(dsp_sos_init(&g, NULL, 2) == -EINVAL, "init NULL sos");
	CHECK(dsp_sos_init(&g, (const double(*)[6])rows, 0) == -EINVAL, "init nsec 0");
	CHECK(dsp_sos_init(&g, (const double(*)[6])rows, DSP_SOS_MAX_SECTIONS + 1) == -EINVAL,
	      "init nsec too big");
	CHECK(dsp_sos_init(&g, (const double(*)[6])zero_a0, 1) == -EINVAL, "init a0 == 0");
	CHECK(dsp_sos_init(&g, (const double(*)[6])zero_suma, 1) == -EINVAL, "init sum(a) == 0");
	CHECK(memcmp(before, &g, sizeof(g)) == 0, "failed init wrote into the filter");
}

int main(void)
{
	test_against_scipy();
	test_constant();
	test_ramp_lag();
	test_run_stride_alias();
	test_init();
	return test_done("test_sos");
}
