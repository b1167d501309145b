/* dsp/sos.h — cascade of second-order sections in transposed direct form II (as scipy sosfilt),
 * with steady-state initial conditions (scipy sosfilt_zi): a constant input gives a constant
 * output from sample 0.
 *
 * The coefficients (dsp_sos) are shared, read-only, by every channel that uses the same filter;
 * each channel owns only its state: 2 doubles per section (caller-provided storage, so a stream
 * engine can lay states out contiguously). Pure math: no allocation, no I/O.
 */
#ifndef MOCAP_DSP_SOS_H
#define MOCAP_DSP_SOS_H

#include <stddef.h>
#include "dsp/butter.h"

typedef struct dsp_sos {
	int nsec;                               /* number of sections, 1..DSP_SOS_MAX_SECTIONS */
	double c[DSP_SOS_MAX_SECTIONS][6];      /* [b0 b1 b2 a0 a1 a2], normalised so a0 == 1 */
	double zi[DSP_SOS_MAX_SECTIONS][2];     /* steady-state state for a unit input (sosfilt_zi) */
	double dc_gain;                         /* product of section gains at z = 1 */
} dsp_sos;

/* Fill f from nsec rows of coefficients (a0 must be non-zero; rows are normalised by a0) and
 * compute the steady-state vector exactly as scipy.signal.sosfilt_zi.
 * Returns 0, or -EINVAL (NULL, nsec out of range, a0 == 0, or a section with sum(a) == 0). */
int dsp_sos_init(dsp_sos *f, const double sos[][6], int nsec);

/* Set a channel's state (2*nsec doubles) to steady state for a constant input x0. */
void dsp_sos_reset(const dsp_sos *f, double *state, double x0);

/* scipy.signal.sosfiltfilt's default pad length for this cascade: 3 * ntaps with
 * ntaps = 2 * nsec + 1 - min(#sections with b2 == 0, #sections with a2 == 0). */
int dsp_sos_padlen(const dsp_sos *f);

/* Filter one sample; updates state (2*nsec doubles). */
static inline double dsp_sos_step(const dsp_sos *f, double *state, double x)
{
	for (int s = 0; s < f->nsec; s++) {
		const double *c = f->c[s];
		double *z = state + 2 * s;
		double y = c[0] * x + z[0];
		z[0] = c[1] * x - c[4] * y + z[1];
		z[1] = c[2] * x - c[5] * y;
		x = y;
	}
	return x;
}

/* Filter n samples x[0], x[stride], ... into y (same stride; y may alias x). */
void dsp_sos_run(const dsp_sos *f, double *state, const double *x, double *y, size_t n,
		 size_t stride);

#endif
