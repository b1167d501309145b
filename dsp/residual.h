/* dsp/residual.h — Winter's residual analysis: a cut-off chosen from the data (proto/PROTOCOL.md,
 * "Residual analysis", is the definition; tests/residual/ref_residual.py its numpy reference).
 *
 * Per axis, over its gap-free runs of at least 2 s: on the grid fc = 0.1, 0.2, ... Hz up to 0.45 fs,
 * R(fc) = RMS(x - sosfiltfilt(butter(order, fc), x)) pooled over the runs; a least-squares line
 * through R over [min(noise_floor_hz, fs/4), 0.45 fs] has intercept a (the noise RMS); the cut-off is the
 * lowest fc (interpolated between grid points) where R falls to a.
 * A workspace is not shared between threads; several workspaces may run at once. The analysis
 * itself does not allocate; create and dsp_residual_power_below do.
 */
#ifndef MOCAP_DSP_RESIDUAL_H
#define MOCAP_DSP_RESIDUAL_H

#include <stddef.h>

#define DSP_RESIDUAL_STEP_HZ 0.1      /* grid step */
#define DSP_RESIDUAL_MIN_RUN_S 2.0    /* shorter runs are not analysed */
#define DSP_RESIDUAL_MAX_GRID 20000   /* grid points (0.45 fs / 0.1): fs up to ~4.4 kHz */

typedef enum dsp_residual_status {
	DSP_RESIDUAL_OK = 0,          /* cutoff_hz is a number */
	DSP_RESIDUAL_SHORT = 1,       /* no gap-free run of at least 2 s (or of more than padlen) */
	DSP_RESIDUAL_NOISE = 2,       /* R is at or below a from the lowest grid point on, or never
				       * falls to a: nothing but noise to separate */
} dsp_residual_status;

typedef struct dsp_residual_result {
	dsp_residual_status status;
	double cutoff_hz;             /* NaN unless OK */
	double noise_rms;             /* a (input units, mm); NaN when SHORT */
	size_t n_used;                /* samples in the analysed runs */
	size_t n_runs;                /* analysed runs */
} dsp_residual_result;

typedef struct dsp_residual dsp_residual;

/* Workspace for runs of up to max_n samples at rate fs, Butterworth order 1..8, line fit from
 * noise_floor_hz. NULL on bad arguments (fs not finite or > 0, no grid point, fewer than two grid
 * points in [noise_floor_hz, 0.45 fs], grid larger than DSP_RESIDUAL_MAX_GRID) or out of memory.
 * Caller owns the result (dsp_residual_destroy). */
dsp_residual *dsp_residual_create(double fs, int order, double noise_floor_hz, size_t max_n);
void dsp_residual_destroy(dsp_residual **r);

/* Lower edge of the line fit: noise_floor_hz, or fs/4 when that is lower (below 48 Hz at the
 * default 12 Hz floor, which would leave the fit range [floor, 0.45 fs] empty or a few points). */
double dsp_residual_fit_from(double fs, double noise_floor_hz);

/* Grid size and the grid frequency of index i (0.1 * (i + 1)). */
size_t dsp_residual_grid(const dsp_residual *r);
double dsp_residual_grid_hz(const dsp_residual *r, size_t i);

/* Analyse one axis: x[0], x[stride], ... x[(n-1)*stride], NaN (or any non-finite value) = missing,
 * splitting runs. Runs longer than max_n are analysed over their first max_n samples.
 * curve: NULL or grid-size doubles that receive R(fc) (NaN when SHORT). Returns 0 (out filled)
 * or -EINVAL (NULL arguments). */
int dsp_residual_axis(dsp_residual *r, const double *x, size_t n, size_t stride,
		      dsp_residual_result *out, double *curve);

/* Share of power below fc of the same runs (those dsp_residual_axis analyses): per run the
 * periodogram of x minus its mean, one-sided weights c_k (2, and 1 at N/2), bins k >= 1 with
 * k fs / N <= fc + 1e-9; adds the run's in-band and total power into *num and *den (so a marker
 * pools its axes). 0, -EINVAL, or -ENOMEM. Allocates (an FFT per run); thread-safe. */
int dsp_residual_power_below(const dsp_residual *r, const double *x, size_t n, size_t stride,
			     double fc, double *num, double *den);

#endif
