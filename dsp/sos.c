/* dsp/sos.c — second-order-section cascade (TDF-II, as scipy.signal.sosfilt) and steady state.
 * zi follows scipy.signal.sosfilt_zi: per section the lfilter_zi of the row (solved in closed form
 * for a 2nd-order TDF-II: with H = sum(b)/sum(a), z1 = H - b0 and z2 = b2 - a2*H), scaled by the
 * running product of the DC gains of the sections before it. The per-sample step is inline in
 * dsp/sos.h; nothing here allocates.
 */
#include "dsp/sos.h"

#include <errno.h>
#include <math.h>
#include <string.h>

int dsp_sos_init(dsp_sos *f, const double sos[][6], int nsec)
{
	dsp_sos t;
	double scale = 1.0;

	if (!f || !sos || nsec < 1 || nsec > DSP_SOS_MAX_SECTIONS)
		return -EINVAL;
	memset(&t, 0, sizeof(t));
	t.nsec = nsec;
	for (int s = 0; s < nsec; s++) {
		double a0 = sos[s][3];
		double *c = t.c[s];

		if (a0 == 0.0 || !isfinite(a0))
			return -EINVAL;
		for (int j = 0; j < 6; j++)
			c[j] = sos[s][j] / a0;
		c[3] = 1.0;
		/* Same summation order as numpy's sum of three values. */
		double sb = (c[0] + c[1]) + c[2];
		double sa = (c[3] + c[4]) + c[5];
		if (sa == 0.0 || !isfinite(sa) || !isfinite(sb))
			return -EINVAL;
		double h = sb / sa;
		t.zi[s][0] = scale * (h - c[0]);
		t.zi[s][1] = scale * (c[2] - c[5] * h);
		scale *= h;
	}
	t.dc_gain = scale;
	*f = t;
	return 0;
}

void dsp_sos_reset(const dsp_sos *f, double *state, double x0)
{
	if (!f || !state)
		return;
	for (int s = 0; s < f->nsec; s++) {
		state[2 * s] = f->zi[s][0] * x0;
		state[2 * s + 1] = f->zi[s][1] * x0;
	}
}

void dsp_sos_run(const dsp_sos *f, double *state, const double *x, double *y, size_t n,
		 size_t stride)
{
	if (!f || !state || !x || !y)
		return;
	/* Each y[i] is written after x[i] is read, so y may alias x. */
	for (size_t i = 0; i < n; i++)
		y[i * stride] = dsp_sos_step(f, state, x[i * stride]);
}

int dsp_sos_padlen(const dsp_sos *f)
{
	int zb = 0, za = 0;
	for (int s = 0; s < f->nsec; s++) {
		zb += f->c[s][2] == 0.0;
		za += f->c[s][5] == 0.0;
	}
	return 3 * (2 * f->nsec + 1 - (zb < za ? zb : za));
}
