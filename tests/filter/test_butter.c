/* tests/filter/test_butter.c — dsp_butter_design against scipy.signal.butter(output='sos').
 * Reads tests/filter/vectors/butter_sos.txt (made by gen_filter_vectors.py): low/high-pass orders
 * 1-8 at 7 cut-offs x 4 rates, band-pass orders 1-8 for 3 bands x 4 rates, and 88 off-grid designs
 * where the zero pairing matters. Checks the number of sections, every coefficient row in scipy's
 * order (|diff| <= 1e-13), the group delay formula and every documented rejection (error code,
 * nothing written).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"
#include "tests/testutil.h"

#define COEF_TOL 1e-13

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

static void test_against_scipy(void)
{
	const char *root = getenv("MOCAP_SOURCE_ROOT");
	char path[4096], line[1024];
	double worst = 0.0;
	char worst_what[160] = "none";
	int ndesign = 0, nrows = 0;

	CHECK(root != NULL, "MOCAP_SOURCE_ROOT is not set");
	if (!root)
		return;
	snprintf(path, sizeof(path), "%s/tests/filter/vectors/butter_sos.txt", root);
	FILE *fp = fopen(path, "r");
	CHECK(fp != NULL, "cannot open %s", path);
	if (!fp)
		return;

	while (fgets(line, sizeof(line), fp)) {
		char kind[8];
		int order, nsec_ref;
		double f1, f2, fs, ref[DSP_SOS_MAX_SECTIONS][6];
		dsp_butter_type type;

		if (line[0] == '#' || line[0] == '\n')
			continue;
		if (sscanf(line, "design %7s %d %lf %lf %lf %d", kind, &order, &f1, &f2, &fs,
			   &nsec_ref) != 6 || parse_kind(kind, &type) < 0 || nsec_ref < 1 ||
		    nsec_ref > DSP_SOS_MAX_SECTIONS) {
			CHECK(0, "%s: bad design line: %s", path, line);
			break;
		}
		for (int r = 0; r < nsec_ref; r++) {
			char *p = fgets(line, sizeof(line), fp), *end;
			for (int j = 0; p && j < 6; j++) {
				ref[r][j] = strtod(p, &end);
				p = end == p ? NULL : end;
			}
			CHECK(p != NULL, "%s: short coefficient row", path);
			if (!p) {
				fclose(fp);
				return;
			}
		}

		double got[DSP_SOS_MAX_SECTIONS][6];
		int nsec = -1;
		int rc = dsp_butter_design(type, order, f1, f2, fs, got, DSP_SOS_MAX_SECTIONS, &nsec);
		char what[160];
		snprintf(what, sizeof(what), "%s order %d f1 %g f2 %g fs %g", kind, order, f1, f2, fs);
		CHECK(rc == 0, "%s: rc %d", what, rc);
		CHECK(nsec == nsec_ref, "%s: %d sections, scipy has %d", what, nsec, nsec_ref);
		if (rc != 0 || nsec != nsec_ref)
			continue;
		/* Row r against scipy's row r: checks the pairing and the order of the sections. */
		double maxd = 0.0;
		for (int r = 0; r < nsec; r++)
			for (int j = 0; j < 6; j++) {
				double d = fabs(got[r][j] - ref[r][j]);
				if (!(d <= maxd))
					maxd = d;
			}
		CHECK(maxd <= COEF_TOL, "%s: max |coef diff| %.3g > %.3g", what, maxd, COEF_TOL);
		if (!(maxd <= worst)) {
			worst = maxd;
			snprintf(worst_what, sizeof(worst_what), "%s", what);
		}
		ndesign++;
		nrows += nsec;
	}
	fclose(fp);
	/* The generator writes 544 grid + 88 extra designs; fewer means a truncated file. */
	CHECK(ndesign == 632, "%d designs read, expected 632", ndesign);
	printf("scipy butter: %d designs, %d sections; worst |coef diff| %.3g (%s), tol %.0e\n",
	       ndesign, nrows, worst, worst_what, COEF_TOL);
}

static void test_group_delay(void)
{
	/* Order 2, 0.25 Hz at 100 Hz: Wa = 200*tan(pi/400), tau = 1/(Wa*sin(pi/4)) = 90.03 samples. */
	CHECK_NEAR(dsp_butter_group_delay(2, 0.25, 100.0) * 100.0, 90.03, 0.005,
		   "group delay order 2, 0.25 Hz, 100 Hz (samples)");
	static const struct {
		int order;
		double fc, fs;
	} cases[] = { { 1, 2.0, 100.0 }, { 4, 1.0, 120.0 }, { 8, 4.0, 240.0 }, { 3, 12.0, 60.0 } };
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		double wa = 2.0 * cases[i].fs * tan(M_PI * cases[i].fc / cases[i].fs);
		double want = 1.0 / (wa * sin(M_PI / (2.0 * cases[i].order)));
		CHECK_NEAR(dsp_butter_group_delay(cases[i].order, cases[i].fc, cases[i].fs), want,
			   1e-12 * want, "group delay formula");
	}
	/* Order 1, 2 Hz, 100 Hz: 1/(200*tan(pi/50)) = 0.0794727242 s (tan(pi/50) = 0.0629146673). */
	CHECK_NEAR(dsp_butter_group_delay(1, 2.0, 100.0), 0.0794727242, 1e-9,
		   "group delay order 1 against hand value");
	CHECK(isnan(dsp_butter_group_delay(0, 1.0, 100.0)), "group delay order 0 not NaN");
	CHECK(isnan(dsp_butter_group_delay(9, 1.0, 100.0)), "group delay order 9 not NaN");
	CHECK(isnan(dsp_butter_group_delay(2, 0.0, 100.0)), "group delay fc 0 not NaN");
	CHECK(isnan(dsp_butter_group_delay(2, 50.0, 100.0)), "group delay fc fs/2 not NaN");
	CHECK(isnan(dsp_butter_group_delay(2, NAN, 100.0)), "group delay fc NaN not NaN");
	CHECK(isnan(dsp_butter_group_delay(2, 1.0, 0.0)), "group delay fs 0 not NaN");
	CHECK(isnan(dsp_butter_group_delay(2, 1.0, -100.0)), "group delay fs < 0 not NaN");
}

/* Design with a poisoned output buffer; the call must fail with `want` and touch nothing. */
static void expect_reject(const char *what, dsp_butter_type type, int order, double f1, double f2,
			  double fs, int max_sections, int want)
{
	double sos[DSP_SOS_MAX_SECTIONS][6];
	int nsec = -12345;

	for (int r = 0; r < DSP_SOS_MAX_SECTIONS; r++)
		for (int j = 0; j < 6; j++)
			sos[r][j] = 777.0 + r * 6 + j;
	int rc = dsp_butter_design(type, order, f1, f2, fs, sos, max_sections, &nsec);
	CHECK(rc == want, "%s: rc %d, want %d", what, rc, want);
	CHECK(nsec == -12345, "%s: nsec written (%d)", what, nsec);
	int touched = 0;
	for (int r = 0; r < DSP_SOS_MAX_SECTIONS; r++)
		for (int j = 0; j < 6; j++)
			touched += sos[r][j] != 777.0 + r * 6 + j;
	CHECK(touched == 0, "%s: %d coefficients written", what, touched);
}

static void test_rejections(void)
{
	const int M = DSP_SOS_MAX_SECTIONS;
	const dsp_butter_type L = DSP_BUTTER_LOWPASS, H = DSP_BUTTER_HIGHPASS,
			      B = DSP_BUTTER_BANDPASS;

	expect_reject("lp fc = 0", L, 2, 0.0, 0.0, 100.0, M, -EDOM);
	expect_reject("lp fc < 0", L, 2, -1.0, 0.0, 100.0, M, -EDOM);
	expect_reject("lp fc = fs/2", L, 2, 50.0, 0.0, 100.0, M, -EDOM);
	expect_reject("lp fc > fs/2", L, 2, 61.0, 0.0, 100.0, M, -EDOM);
	expect_reject("lp fc NaN", L, 2, NAN, 0.0, 100.0, M, -EDOM);
	expect_reject("lp fc inf", L, 2, INFINITY, 0.0, 100.0, M, -EDOM);
	expect_reject("hp fc = 0", H, 3, 0.0, 0.0, 100.0, M, -EDOM);
	expect_reject("hp fc = fs/2", H, 3, 60.0, 0.0, 120.0, M, -EDOM);
	expect_reject("hp fc NaN", H, 3, NAN, 0.0, 120.0, M, -EDOM);
	expect_reject("bp f1 = f2", B, 2, 4.0, 4.0, 100.0, M, -EDOM);
	expect_reject("bp f1 > f2", B, 2, 12.0, 2.0, 100.0, M, -EDOM);
	expect_reject("bp f1 = 0", B, 2, 0.0, 12.0, 100.0, M, -EDOM);
	expect_reject("bp f2 = fs/2", B, 2, 2.0, 50.0, 100.0, M, -EDOM);
	expect_reject("bp f2 > fs/2", B, 2, 2.0, 70.0, 100.0, M, -EDOM);
	expect_reject("bp f2 NaN", B, 2, 2.0, NAN, 100.0, M, -EDOM);
	expect_reject("bp f1 NaN", B, 2, NAN, 12.0, 100.0, M, -EDOM);
	expect_reject("order 0", L, 0, 2.0, 0.0, 100.0, M, -EINVAL);
	expect_reject("order 9", L, 9, 2.0, 0.0, 100.0, M, -EINVAL);
	expect_reject("order -1", B, -1, 2.0, 12.0, 100.0, M, -EINVAL);
	expect_reject("fs = 0", L, 2, 2.0, 0.0, 0.0, M, -EINVAL);
	expect_reject("fs < 0", L, 2, 2.0, 0.0, -100.0, M, -EINVAL);
	expect_reject("fs NaN", L, 2, 2.0, 0.0, NAN, M, -EINVAL);
	expect_reject("fs inf", L, 2, 2.0, 0.0, INFINITY, M, -EINVAL);
	expect_reject("bad type", (dsp_butter_type)7, 2, 2.0, 0.0, 100.0, M, -EINVAL);
	expect_reject("lp order 5 in 2 sections", L, 5, 2.0, 0.0, 100.0, 2, -ENOSPC);
	expect_reject("bp order 4 in 3 sections", B, 4, 2.0, 12.0, 100.0, 3, -ENOSPC);

	double sos[DSP_SOS_MAX_SECTIONS][6];
	int nsec = 0;
	CHECK(dsp_butter_design(L, 2, 2.0, 0.0, 100.0, NULL, M, &nsec) == -EINVAL, "NULL sos");
	CHECK(dsp_butter_design(L, 2, 2.0, 0.0, 100.0, sos, M, NULL) == -EINVAL, "NULL nsec");
	/* Exactly enough room is fine; f2 is ignored for low-pass even when NaN. */
	CHECK(dsp_butter_design(L, 5, 2.0, NAN, 100.0, sos, 3, &nsec) == 0 && nsec == 3,
	      "lp order 5 in exactly 3 sections");
	CHECK(dsp_butter_design(B, 4, 2.0, 12.0, 100.0, sos, 4, &nsec) == 0 && nsec == 4,
	      "bp order 4 in exactly 4 sections");
}

/* |H(e^{j 2 pi f / fs})| of a cascade, each section evaluated as B(z^-1) / A(z^-1). */
static double gain_at(const double sos[][6], int nsec, double f, double fs)
{
	double w = 2.0 * M_PI * f / fs, c1 = cos(w), s1 = sin(w), c2 = cos(2 * w), s2 = sin(2 * w);
	double g = 1.0;
	for (int r = 0; r < nsec; r++) {
		const double *q = sos[r];
		double br = q[0] + q[1] * c1 + q[2] * c2, bi = -(q[1] * s1 + q[2] * s2);
		double ar = q[3] + q[4] * c1 + q[5] * c2, ai = -(q[4] * s1 + q[5] * s2);
		g *= hypot(br, bi) / hypot(ar, ai);
	}
	return g;
}

/* Analytic, independent of scipy: a Butterworth is -3.01 dB (1/sqrt 2) at its cut-off(s), 1 in
 * the pass band centre (DC for low-pass, Nyquist for high-pass, the pre-warped geometric centre
 * for band-pass). Tolerance 1e-10 (seen: 6e-12): near z = 1 each section's A(z) = 1 + a1/z + a2/z^2
 * cancels terms of size 2 down to ~1e-5 (0.25 Hz at 240 Hz), losing ~5 digits to rounding. */
static void test_response(void)
{
	static const double rates[] = { 60.0, 100.0, 120.0, 240.0 };
	static const double cut[] = { 0.25, 0.5, 1.0, 2.0, 4.0, 12.0, 20.0 };
	static const double band[][2] = { { 2.0, 12.0 }, { 0.5, 4.0 }, { 1.0, 20.0 } };
	const double tol = 1e-10, h = sqrt(0.5);
	double worst = 0.0, sos[DSP_SOS_MAX_SECTIONS][6];
	int n = 0, nsec;

	for (int r = 0; r < 4; r++)
		for (int order = 1; order <= DSP_BUTTER_MAX_ORDER; order++) {
			double fs = rates[r];
			for (int c = 0; c < 7; c++) {
				if (cut[c] >= fs / 2)
					continue;
				dsp_butter_design(DSP_BUTTER_LOWPASS, order, cut[c], 0, fs, sos, 8, &nsec);
				double e1 = fabs(gain_at((const double(*)[6])sos, nsec, cut[c], fs) - h);
				double e2 = fabs(gain_at((const double(*)[6])sos, nsec, 0.0, fs) - 1.0);
				dsp_butter_design(DSP_BUTTER_HIGHPASS, order, cut[c], 0, fs, sos, 8, &nsec);
				double e3 = fabs(gain_at((const double(*)[6])sos, nsec, cut[c], fs) - h);
				double e4 = fabs(gain_at((const double(*)[6])sos, nsec, fs / 2, fs) - 1.0);
				double e = fmax(fmax(e1, e2), fmax(e3, e4));
				CHECK(e <= tol, "order %d fc %g fs %g: |H| off by %.3g (lp %.3g %.3g, hp "
				      "%.3g %.3g)", order, cut[c], fs, e, e1, e2, e3, e4);
				worst = fmax(worst, e);
				n++;
			}
			for (int b = 0; b < 3; b++) {
				double f1 = band[b][0], f2 = band[b][1];
				if (f2 >= fs / 2)
					continue;
				double t = sqrt(tan(M_PI * f1 / fs) * tan(M_PI * f2 / fs));
				double fc = fs / M_PI * atan(t);
				dsp_butter_design(DSP_BUTTER_BANDPASS, order, f1, f2, fs, sos, 8, &nsec);
				double e = fmax(fabs(gain_at((const double(*)[6])sos, nsec, f1, fs) - h),
						fabs(gain_at((const double(*)[6])sos, nsec, f2, fs) - h));
				e = fmax(e, fabs(gain_at((const double(*)[6])sos, nsec, fc, fs) - 1.0));
				CHECK(e <= tol, "bp order %d %g-%g fs %g: |H| off by %.3g", order, f1, f2,
				      fs, e);
				worst = fmax(worst, e);
				n++;
			}
		}
	printf("frequency response: %d designs, worst | |H| - ideal | at cut-offs/centre %.3g "
	       "(tol %.0e)\n", n, worst, tol);
}

int main(void)
{
	test_against_scipy();
	test_response();
	test_group_delay();
	test_rejections();
	return test_done("test_butter");
}
