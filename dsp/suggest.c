/* dsp/suggest.c — per-marker and per-class cut-off suggestions (see suggest.h). */
#include "dsp/suggest.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int dsp_suggest_marker_run(dsp_residual *ws, const double *pos, size_t n_frames, size_t stride,
			   dsp_suggest_marker *out)
{
	if (!ws || !out || (!pos && n_frames))
		return -EINVAL;
	memset(out, 0, sizeof(*out));
	out->cutoff_hz = out->noise_rms = out->power_below = NAN;
	out->axis = -1;
	int nshort = 0, na = 0;
	double a2 = 0;
	for (int a = 0; a < 3; a++) {
		int r = dsp_residual_axis(ws, pos + a, n_frames, stride, &out->ax[a], NULL);
		if (r < 0)
			return r;
		const dsp_residual_result *x = &out->ax[a];
		nshort += x->status == DSP_RESIDUAL_SHORT;
		if (isfinite(x->noise_rms)) {
			a2 += x->noise_rms * x->noise_rms;
			na++;
		}
		if (x->status == DSP_RESIDUAL_OK && !(x->cutoff_hz <= out->cutoff_hz)) {
			out->cutoff_hz = x->cutoff_hz;
			out->axis = a;
		}
	}
	if (na)
		out->noise_rms = sqrt(a2 / na);
	if (out->axis < 0) {
		out->status = nshort == 3 ? DSP_RESIDUAL_SHORT : DSP_RESIDUAL_NOISE;
		return 0;
	}
	out->status = DSP_RESIDUAL_OK;
	double num = 0, den = 0;
	for (int a = 0; a < 3; a++) {
		int r = dsp_residual_power_below(ws, pos + a, n_frames, stride, out->cutoff_hz, &num,
						 &den);
		if (r < 0)
			return r;
	}
	out->power_below = den > 0 ? num / den : NAN;
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median(double *v, size_t k)
{
	if (!k)
		return NAN;
	qsort(v, k, sizeof(double), cmp_double);
	return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

int dsp_suggest_classes(const dsp_suggest_marker *m, size_t n, const int *cls, size_t n_classes,
			dsp_suggest_class *out)
{
	double *v = malloc((n ? n : 1) * sizeof(double));
	if (!v)
		return -ENOMEM;
	for (size_t c = 0; c < n_classes; c++) {
		dsp_suggest_class *o = &out[c];
		memset(o, 0, sizeof(*o));
		for (int what = 0; what < 3; what++) {
			size_t k = 0;
			for (size_t i = 0; i < n; i++) {
				if (cls[i] != (int)c)
					continue;
				if (what == 0)
					o->n_markers++;
				if (m[i].status != DSP_RESIDUAL_OK)
					continue;
				v[k++] = what == 0 ? m[i].cutoff_hz
					 : what == 1 ? m[i].noise_rms : m[i].power_below;
			}
			double md = median(v, k);
			if (what == 0) {
				o->n_ok = k;
				o->cutoff_hz = md;
			} else if (what == 1) {
				o->noise_rms = md;
			} else {
				o->power_below = md;
			}
		}
	}
	free(v);
	return 0;
}
