/* dsp/hampel.h — Hampel identifier: single-sample spike removal per channel, before gap filling
 * (definition in proto/PROTOCOL.md, "Spike removal"; numpy reference tests/spikes/ref_hampel.py).
 *
 * For sample i of a channel the window is its measured samples j with |j - i| <= k (cut at the
 * first and last frame of the segment); with at least 3 of them, med = median, MAD = median of
 * |x_j - med|; x_i is a spike when |x_i - med| > max(t * 1.4826 * MAD, min_abs), and is replaced by
 * med. The windows read the input as received (not earlier replacements). Sample i is decided once
 * frame i + k is in: live, this delays every frame by k frames. Missing samples (NaN) pass through.
 * The per-frame path does not allocate.
 */
#ifndef MOCAP_DSP_HAMPEL_H
#define MOCAP_DSP_HAMPEL_H

#include <stddef.h>
#include <stdint.h>

#define DSP_HAMPEL_K_MAX 64

typedef struct dsp_hampel dsp_hampel;

/* channels >= 1, 1 <= k <= DSP_HAMPEL_K_MAX, t > 0, min_abs >= 0. NULL on bad arguments or out of
 * memory. Caller owns the result (dsp_hampel_destroy). */
dsp_hampel *dsp_hampel_create(size_t channels, size_t k, double t, double min_abs);
void dsp_hampel_destroy(dsp_hampel **h);

/* One frame out of the identifier: frame seq/t, values x[channels] (after replacement, borrowed
 * until the next call), flag[channels] 1 where replaced. */
typedef struct dsp_hampel_out {
	uint64_t seq;
	double t;
	const double *x;
	const unsigned char *flag;
} dsp_hampel_out;

/* Push frame x[channels] (NaN = missing) with its tag. Returns 1 and fills *out with the frame k
 * frames older once there is one, else 0. */
int dsp_hampel_push(dsp_hampel *h, uint64_t seq, double t, const double *x, dsp_hampel_out *out);

/* End of segment: returns 1 and the next held frame (oldest first) while any is held, then 0;
 * afterwards the identifier starts empty. */
int dsp_hampel_flush(dsp_hampel *h, dsp_hampel_out *out);

/* Offline: the same identifier over a whole block, in place. x: n_frames frames of `channels`
 * values, frame f at x + f * stride. flags: NULL or n_frames * channels bytes (1 = replaced).
 * Returns the number of replaced samples, or -EINVAL / -ENOMEM. */
long dsp_hampel_apply(double *x, size_t n_frames, size_t stride, size_t channels, size_t k,
		      double t, double min_abs, unsigned char *flags);

size_t dsp_hampel_memory(const dsp_hampel *h);

#endif
