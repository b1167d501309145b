/* dsp/butter.h — digital Butterworth design, identical to scipy.signal.butter(output='sos', fs=fs).
 *
 * Analog prototype poles p_m = -exp(j*pi*m/(2N)), m = -N+1, -N+3, ..., N-1; pre-warped band edges
 * 2*fs*tan(pi*f/fs); lp2lp / lp2hp / lp2bp; bilinear transform; second-order sections paired and
 * ordered as scipy.signal.zpk2sos(pairing='nearest'), overall gain folded into section 0.
 * Pure math: no allocation, no I/O.
 */
#ifndef MOCAP_DSP_BUTTER_H
#define MOCAP_DSP_BUTTER_H

#define DSP_BUTTER_MAX_ORDER 8
/* Band-pass of order N has 2N poles, hence N sections. */
#define DSP_SOS_MAX_SECTIONS 8

typedef enum dsp_butter_type {
	DSP_BUTTER_LOWPASS = 0,
	DSP_BUTTER_HIGHPASS = 1,
	DSP_BUTTER_BANDPASS = 2,
} dsp_butter_type;

/* Design a Butterworth filter.
 * type: low/high/band-pass; order: 1..8; f1: cut-off (Hz), or lower edge for band-pass;
 * f2: upper edge (Hz) for band-pass, ignored otherwise; fs: sample rate (Hz).
 * sos: caller-owned array of max_sections rows [b0 b1 b2 a0 a1 a2] (a0 == 1).
 * On success writes *nsec (low/high-pass: ceil(order/2); band-pass: order) and returns 0.
 * Errors (nothing written): -EINVAL bad type/order/fs or NULL pointers; -EDOM a cut-off <= 0 or
 * >= fs/2, or f1 >= f2 for band-pass (never clamped); -ENOSPC max_sections too small.
 * (A NaN or infinite cut-off is -EDOM, a NaN or infinite fs -EINVAL; -ERANGE would mean an
 * internal pairing failure and does not happen for valid arguments.)
 * Band-pass edges placed symmetrically about fs/4 in the pre-warped sense (tan(pi*f1/fs) *
 * tan(pi*f2/fs) == 1) give exactly mirror-symmetric poles: then scipy's section order depends on
 * 1-ulp differences of numpy's SIMD tan/abs, and may differ from this one (same filter). */
int dsp_butter_design(dsp_butter_type type, int order, double f1, double f2, double fs,
		      double sos[][6], int max_sections, int *nsec);

/* DC group delay in seconds of an order-N Butterworth low-pass with cut-off fc at rate fs:
 * tau = 1 / (Wa * sin(pi / (2N))), Wa = 2*fs*tan(pi*fc/fs). Returns NAN on invalid arguments. */
double dsp_butter_group_delay(int order, double fc, double fs);

#endif
