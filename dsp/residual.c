/* dsp/residual.c — Winter's residual analysis (see residual.h; definition in proto/PROTOCOL.md).
 * The zero-phase filter is scipy's sosfiltfilt exactly: odd extension of padlen = 3 * ntaps at
 * both ends, forward pass from zi * ext[0], backward pass from zi * (last forward output), padding
 * dropped. The grid's filters are designed once at create; an axis costs grid x 2 passes over
 * each run. Power shares use the sliding-DFT bank's exact FFT of a whole run (rectangular window).
 */
#include "dsp/residual.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"
#include "dsp/sdft.h"
#include "dsp/sos.h"

#define LANES 8                 /* grid filters run together over one run */

struct dsp_residual {
	double fs;
	size_t grid;            /* grid points, fc_i = 0.1 (i + 1) */
	size_t fit0;            /* first grid index of the line fit (fc >= noise floor) */
	size_t edge;            /* padlen = 3 * ntaps */
	size_t min_run;         /* samples in 2 s */
	size_t max_n;
	dsp_sos *sos;           /* grid filters */
	double *ext;            /* max_n + 2 edge: the extended run */
	double *buf;            /* LANES x (max_n + 2 edge): forward outputs, lane-interleaved */
	double *xr;             /* max_n: the run, contiguous */
	double *ss;             /* grid: pooled sums of squared residuals */
};

dsp_residual *dsp_residual_create(double fs, int order, double noise_floor_hz, size_t max_n)
{
	if (!(fs > 0) || !isfinite(fs) || order < 1 || order > DSP_BUTTER_MAX_ORDER ||
	    !(noise_floor_hz > 0) || !isfinite(noise_floor_hz) || max_n < 1 || max_n > (1u << 28))
		return NULL;
	double top = 0.45 * fs / DSP_RESIDUAL_STEP_HZ;
	if (!(top >= 1) || top > DSP_RESIDUAL_MAX_GRID)
		return NULL;
	size_t grid = (size_t)floor(top + 1e-9);
	size_t fit0 = (size_t)ceil(dsp_residual_fit_from(fs, noise_floor_hz) / DSP_RESIDUAL_STEP_HZ -
				   1e-9);
	fit0 = fit0 >= 1 ? fit0 - 1 : 0;
	if (fit0 + 2 > grid)
		return NULL;
	dsp_residual *r = calloc(1, sizeof(*r));
	if (!r)
		return NULL;
	r->fs = fs;
	r->grid = grid;
	r->fit0 = fit0;
	r->max_n = max_n;
	r->min_run = (size_t)ceil(DSP_RESIDUAL_MIN_RUN_S * fs - 1e-9);
	r->sos = calloc(grid, sizeof(*r->sos));
	r->ss = calloc(grid, sizeof(double));
	if (!r->sos || !r->ss)
		goto fail;
	int nsec = 0, zeros_b = 0, zeros_a = 0;
	for (size_t i = 0; i < grid; i++) {
		double c[DSP_SOS_MAX_SECTIONS][6];
		if (dsp_butter_design(DSP_BUTTER_LOWPASS, order, dsp_residual_grid_hz(r, i), 0, fs, c,
				      DSP_SOS_MAX_SECTIONS, &nsec) < 0 ||
		    dsp_sos_init(&r->sos[i], (const double (*)[6])c, nsec) < 0)
			goto fail;
		if (i == 0)
			for (int s = 0; s < nsec; s++) {
				zeros_b += c[s][2] == 0.0;
				zeros_a += c[s][5] == 0.0;
			}
	}
	/* scipy: ntaps = 2 nsec + 1 - min(#(b2 == 0), #(a2 == 0)); an odd order's first-order
	 * section has b2 = a2 = 0 at every fc, so grid point 0 stands for all. */
	size_t ntaps = 2 * (size_t)nsec + 1 - (size_t)(zeros_b < zeros_a ? zeros_b : zeros_a);
	r->edge = 3 * ntaps;
	r->ext = malloc((max_n + 2 * r->edge) * sizeof(double));
	r->buf = malloc(LANES * (max_n + 2 * r->edge) * sizeof(double));
	r->xr = malloc(max_n * sizeof(double));
	if (!r->ext || !r->buf || !r->xr)
		goto fail;
	return r;
fail:
	dsp_residual_destroy(&r);
	return NULL;
}

void dsp_residual_destroy(dsp_residual **rp)
{
	if (!rp || !*rp)
		return;
	free((*rp)->sos);
	free((*rp)->ext);
	free((*rp)->buf);
	free((*rp)->xr);
	free((*rp)->ss);
	free(*rp);
	*rp = NULL;
}

double dsp_residual_fit_from(double fs, double noise_floor_hz)
{
	return fmin(noise_floor_hz, 0.25 * fs);
}

size_t dsp_residual_grid(const dsp_residual *r)
{
	return r->grid;
}

double dsp_residual_grid_hz(const dsp_residual *r, size_t i)
{
	(void)r;
	return DSP_RESIDUAL_STEP_HZ * (double)(i + 1);
}

/* Next analysable run at or after *pos: [*start, *start + *len). 0 when none is left. */
static int next_run(const dsp_residual *r, const double *x, size_t n, size_t stride, size_t *pos,
		    size_t *start, size_t *len)
{
	size_t i = *pos;
	while (i < n) {
		while (i < n && !isfinite(x[i * stride]))
			i++;
		size_t s = i;
		while (i < n && isfinite(x[i * stride]))
			i++;
		size_t l = i - s;
		if (l >= r->min_run && l > r->edge) {
			*pos = i;
			*start = s;
			*len = l > r->max_n ? r->max_n : l;
			return 1;
		}
	}
	*pos = n;
	return 0;
}

/* Sums of squared residuals of one run against its zero-phase filtering by LANES grid filters at
 * once (f[0..LANES-1]; repeat one to fill). The lanes are independent recursions over the same
 * extended input, interleaved sample by sample so their dependency chains overlap in the CPU;
 * per lane the arithmetic is exactly that of dsp_sos_step, in the same order. */
static void run_ss(dsp_residual *r, const dsp_sos *const *f, const double *x, size_t len,
		   double *ss)
{
	size_t e = r->edge, m = len + 2 * e;
	double *ext = r->ext, *b = r->buf;
	int nsec = f[0]->nsec;
	double x0 = x[0], xn = x[len - 1];
	for (size_t i = 0; i < e; i++) {
		ext[i] = 2 * x0 - x[e - i];
		ext[e + len + i] = 2 * xn - x[len - 2 - i];
	}
	memcpy(ext + e, x, len * sizeof(double));
	double c[DSP_SOS_MAX_SECTIONS][6][LANES], z[DSP_SOS_MAX_SECTIONS][2][LANES];
	for (int s = 0; s < nsec; s++)
		for (int l = 0; l < LANES; l++) {
			for (int j = 0; j < 6; j++)
				c[s][j][l] = f[l]->c[s][j];
			z[s][0][l] = f[l]->zi[s][0] * ext[0];
			z[s][1][l] = f[l]->zi[s][1] * ext[0];
		}
	for (size_t i = 0; i < m; i++) {
		double v[LANES];
		for (int l = 0; l < LANES; l++)
			v[l] = ext[i];
		for (int s = 0; s < nsec; s++)
			for (int l = 0; l < LANES; l++) {
				double y = c[s][0][l] * v[l] + z[s][0][l];
				z[s][0][l] = c[s][1][l] * v[l] - c[s][4][l] * y + z[s][1][l];
				z[s][1][l] = c[s][2][l] * v[l] - c[s][5][l] * y;
				v[l] = y;
			}
		for (int l = 0; l < LANES; l++)
			b[i * LANES + l] = v[l];
	}
	for (int s = 0; s < nsec; s++)
		for (int l = 0; l < LANES; l++) {
			double y0 = b[(m - 1) * LANES + l];
			z[s][0][l] = f[l]->zi[s][0] * y0;
			z[s][1][l] = f[l]->zi[s][1] * y0;
		}
	double acc[LANES] = { 0 };
	for (size_t i = m; i-- > e;) {
		double v[LANES];
		for (int l = 0; l < LANES; l++)
			v[l] = b[i * LANES + l];
		for (int s = 0; s < nsec; s++)
			for (int l = 0; l < LANES; l++) {
				double y = c[s][0][l] * v[l] + z[s][0][l];
				z[s][0][l] = c[s][1][l] * v[l] - c[s][4][l] * y + z[s][1][l];
				z[s][1][l] = c[s][2][l] * v[l] - c[s][5][l] * y;
				v[l] = y;
			}
		if (i < e + len)
			for (int l = 0; l < LANES; l++) {
				double d = x[i - e] - v[l];
				acc[l] += d * d;
			}
	}
	for (int l = 0; l < LANES; l++)
		ss[l] = acc[l];
}

int dsp_residual_axis(dsp_residual *r, const double *x, size_t n, size_t stride,
		      dsp_residual_result *out, double *curve)
{
	if (!r || !out || (!x && n) || stride < 1)
		return -EINVAL;
	memset(out, 0, sizeof(*out));
	out->cutoff_hz = out->noise_rms = NAN;
	size_t G = r->grid;
	memset(r->ss, 0, G * sizeof(double));
	size_t pos = 0, s, len;
	double xmax = 0;
	while (next_run(r, x, n, stride, &pos, &s, &len)) {
		for (size_t i = 0; i < len; i++) {
			r->xr[i] = x[(s + i) * stride];
			xmax = fmax(xmax, fabs(r->xr[i]));
		}
		for (size_t g = 0; g < G; g += LANES) {
			const dsp_sos *f[LANES];
			double ss[LANES];
			for (int l = 0; l < LANES; l++)
				f[l] = &r->sos[g + (size_t)l < G ? g + (size_t)l : G - 1];
			run_ss(r, f, r->xr, len, ss);
			for (int l = 0; l < LANES && g + (size_t)l < G; l++)
				r->ss[g + (size_t)l] += ss[l];
		}
		out->n_used += len;
		out->n_runs++;
	}
	if (!out->n_runs) {
		out->status = DSP_RESIDUAL_SHORT;
		if (curve)
			for (size_t g = 0; g < G; g++)
				curve[g] = NAN;
		return 0;
	}
	double *R = r->ss;
	for (size_t g = 0; g < G; g++)
		R[g] = sqrt(R[g] / (double)out->n_used);
	if (curve)
		memcpy(curve, R, G * sizeof(double));
	/* least-squares line R = a + b f over the fit range, about the means for accuracy */
	double mf = 0, mr = 0, k = (double)(G - r->fit0);
	for (size_t g = r->fit0; g < G; g++) {
		mf += dsp_residual_grid_hz(r, g);
		mr += R[g];
	}
	mf /= k;
	mr /= k;
	double sff = 0, sfr = 0;
	for (size_t g = r->fit0; g < G; g++) {
		double df = dsp_residual_grid_hz(r, g) - mf;
		sff += df * df;
		sfr += df * (R[g] - mr);
	}
	double a = mr - (sfr / sff) * mf;
	out->noise_rms = a;
	/* R(0.1) at rounding level (a still marker): nothing to separate, whatever a says */
	if (!isfinite(a) || !(R[0] > a) || R[0] <= 1e-9 * (1 + xmax)) {
		out->status = DSP_RESIDUAL_NOISE;
		return 0;
	}
	for (size_t g = 1; g < G; g++)
		if (R[g] <= a) {
			double f0 = dsp_residual_grid_hz(r, g - 1), f1 = dsp_residual_grid_hz(r, g);
			out->cutoff_hz = f0 + (f1 - f0) * (R[g - 1] - a) / (R[g - 1] - R[g]);
			out->status = DSP_RESIDUAL_OK;
			return 0;
		}
	out->status = DSP_RESIDUAL_NOISE;
	return 0;
}

int dsp_residual_power_below(const dsp_residual *r, const double *x, size_t n, size_t stride,
			     double fc, double *num, double *den)
{
	if (!r || !num || !den || (!x && n) || stride < 1)
		return -EINVAL;
	size_t pos = 0, s, len;
	while (next_run(r, x, n, stride, &pos, &s, &len)) {
		dsp_sdft *d = dsp_sdft_create(len, 1, 0, DSP_WINDOW_RECT, 0);
		double *amp = malloc((len / 2 + 1) * sizeof(double));
		if (!d || !amp) {
			dsp_sdft_destroy(&d);
			free(amp);
			return -ENOMEM;
		}
		for (size_t i = 0; i < len; i++)
			dsp_sdft_push(d, &x[(s + i) * stride]);
		dsp_sdft_spectrum(d, 0, amp);
		/* A[k] = c_k |X_k| / N, so the one-sided power c_k |X_k|^2 = (A[k] N)^2 / c_k */
		double N = (double)len, kc = fc * N / r->fs + 1e-9;
		for (size_t k = 1; k <= len / 2; k++) {
			double ck = (2 * k == len) ? 1.0 : 2.0, p = amp[k] * N;
			p = p * p / ck;
			*den += p;
			if ((double)k <= kc)
				*num += p;
		}
		free(amp);
		dsp_sdft_destroy(&d);
	}
	return 0;
}
