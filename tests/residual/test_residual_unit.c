/* tests/residual/test_residual_unit.c — dsp/residual.c, dsp/suggest.c and dsp/hampel.c on analytic
 * cases: which arguments a workspace takes, a constant axis is "noise" (R = 0 = a), a 1.5-s run
 * is "short", a NaN splits runs, a band-limited signal (sinusoids <= 1 Hz, 0.1 mm uniform noise)
 * gets a cut-off between its band and the noise and a noise estimate near the truth; the
 * spike stage's latency is k frames and a ramp's single spike is the only sample replaced.
 * (Agreement with the numpy reference: test_residual.py.)
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/hampel.h"
#include "dsp/residual.h"
#include "dsp/suggest.h"
#include "tests/testutil.h"

static double noise(uint64_t *s)
{
	*s = *s * 6364136223846793005ull + 1442695040888963407ull;
	return ((double)(*s >> 11) / 9007199254740992.0 - 0.5) * sqrt(12.0) * 0.1; /* RMS 0.1 */
}

int main(void)
{
	CHECK(!dsp_residual_create(NAN, 2, 12, 100), "NaN rate rejected");
	CHECK(!dsp_residual_create(120, 9, 12, 100), "order 9 rejected");
	CHECK(!dsp_residual_create(0.5, 2, 12, 100), "0.5 Hz: fewer than two fit points, rejected");
	CHECK(!dsp_residual_create(1e6, 2, 12, 100), "1 MHz: grid too large, rejected");
	CHECK_NEAR(dsp_residual_fit_from(30, 12), 7.5, 0, "fit from fs/4 at 30 Hz");
	CHECK_NEAR(dsp_residual_fit_from(120, 12), 12, 0, "fit from the noise floor at 120 Hz");

	const double fs = 100;
	const size_t n = 2000;
	dsp_residual *r = dsp_residual_create(fs, 2, 12, n);
	CHECK(r && dsp_residual_grid(r) == 450, "100 Hz: 450 grid points (0.1 .. 45 Hz)");
	double *x = malloc(n * sizeof(double)), *curve = malloc(450 * sizeof(double));
	dsp_residual_result res;
	for (size_t i = 0; i < n; i++)
		x[i] = 5.0;
	dsp_residual_axis(r, x, n, 1, &res, curve);
	CHECK(res.status == DSP_RESIDUAL_NOISE && fabs(res.noise_rms) < 1e-9 && curve[0] < 1e-9,
	      "a constant axis: noise, R and a at rounding level (status %d, a %g, R(0.1) %g)",
	      res.status, res.noise_rms, curve[0]);
	dsp_residual_axis(r, x, 150, 1, &res, NULL);
	CHECK(res.status == DSP_RESIDUAL_SHORT && isnan(res.cutoff_hz) && res.n_runs == 0,
	      "a 1.5-s run: short");
	uint64_t seed = 21;
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs;
		x[i] = 10 * sin(2 * M_PI * 0.3 * t) + 6 * sin(2 * M_PI * 0.7 * t + 1) +
		       3 * sin(2 * M_PI * 1.0 * t + 2) + noise(&seed);
	}
	dsp_residual_axis(r, x, n, 1, &res, curve);
	CHECK(res.status == DSP_RESIDUAL_OK && res.cutoff_hz > 1.0 && res.cutoff_hz < 8.0,
	      "band <= 1 Hz + 0.1 mm noise: cut-off %.3f Hz in (1, 8)", res.cutoff_hz);
	CHECK(fabs(res.noise_rms - 0.1) < 0.03, "noise estimate %.4f mm within 0.03 of 0.1",
	      res.noise_rms);
	CHECK(curve[0] > curve[100] && curve[100] > curve[449], "R falls with fc");
	double keep = res.cutoff_hz;
	x[1000] = NAN;
	dsp_residual_axis(r, x, n, 1, &res, NULL);
	CHECK(res.n_runs == 2 && res.n_used == n - 1 && fabs(res.cutoff_hz - keep) < 0.5,
	      "a NaN splits the axis into 2 runs of 10 s (cut-off %.3f vs %.3f)", res.cutoff_hz, keep);

	/* a marker: the highest axis; the class: the median */
	double *pos = malloc(3 * n * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		pos[3 * i] = x[i == 1000 ? 999 : i];
		pos[3 * i + 1] = 2.0;
		pos[3 * i + 2] = 0.5 * x[i == 1000 ? 999 : i] + noise(&seed);
	}
	dsp_suggest_marker mk[3];
	CHECK(dsp_suggest_marker_run(r, pos, n, 3, &mk[0]) == 0, "marker analysed");
	CHECK(mk[0].status == DSP_RESIDUAL_OK && mk[0].ax[1].status == DSP_RESIDUAL_NOISE &&
	      mk[0].cutoff_hz == fmax(mk[0].ax[0].cutoff_hz, mk[0].ax[2].cutoff_hz) &&
	      mk[0].power_below > 0.99 && mk[0].power_below <= 1,
	      "marker: highest axis (%.3f), y constant = noise, power below %.5f", mk[0].cutoff_hz,
	      mk[0].power_below);
	mk[1] = mk[0];
	mk[1].cutoff_hz = 1.0;
	mk[2] = mk[0];
	mk[2].cutoff_hz = 9.0;
	int cls[3] = { 0, 0, 1 };
	dsp_suggest_class cl[2];
	dsp_suggest_classes(mk, 3, cls, 2, cl);
	CHECK(cl[0].n_markers == 2 && fabs(cl[0].cutoff_hz - 0.5 * (mk[0].cutoff_hz + 1.0)) < 1e-12 &&
	      cl[1].cutoff_hz == 9.0, "class medians (even count: mean of the middle two)");

	/* spike stage */
	dsp_hampel *h = dsp_hampel_create(1, 3, 3.0, 5.0);
	dsp_hampel_out o;
	int got = 0, first = -1, flagged = 0;
	for (int i = 0; i < 20; i++) {
		double v = 2.0 * i + (i == 7 ? 40.0 : 0.0);
		if (dsp_hampel_push(h, (uint64_t)i, NAN, &v, &o)) {
			if (first < 0)
				first = i;
			if (o.flag[0]) {
				flagged++;
				CHECK(o.seq == 7 && o.x[0] == 16.0, "the spike at 7 becomes the median 16");
			}
			got++;
		}
	}
	while (dsp_hampel_flush(h, &o))
		got++;
	CHECK(first == 3 && got == 20 && flagged == 1,
	      "k = 3: the first frame comes out with the 4th push, all 20 out, one spike (%d %d %d)",
	      first, got, flagged);
	dsp_hampel_destroy(&h);
	CHECK(!dsp_hampel_create(1, 0, 3, 5) && !dsp_hampel_create(1, 3, -1, 5), "bad k, t rejected");
	free(pos);
	free(x);
	free(curve);
	dsp_residual_destroy(&r);
	CHECK(r == NULL, "destroy nulls the pointer");
	return test_done("residual_unit");
}
