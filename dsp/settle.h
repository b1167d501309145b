/* dsp/settle.h — the settled (zero-phase) tier: scipy.signal.sosfiltfilt of every gap-free run,
 * in blocks.
 *
 * Input samples x (one per channel = marker axis, gap-filled, NaN = null) enter a ring of B+L per
 * channel. The tier runs its own forward pass (the live tier's causal filter is separate): a run
 * (the samples between nulls) starts it on the front odd extension 2*x[0] - x[P..1] from
 * zi * ext[0], as sosfiltfilt does (P = its pad length, min(dsp_sos_padlen, n - 1); the first P
 * samples wait in the ring until x[P] is in). Every B samples the filter runs backwards over the
 * ring, started from steady state (zi * f) at the newest forward output, and the oldest B outputs,
 * at least L samples older than the start, are emitted in time order, one per push, so every
 * settled instant comes out exactly L+B-1 frames after its input (the block form's upper bound)
 * and no push carries a burst of B outputs; O(1 + L/B) sections per sample. When a run ends (a
 * null follows, or dsp_settle_flush) the forward pass goes on over the back odd extension
 * 2*x[n-1] - x[n-2..n-1-P], the backward pass starts from zi times its last output, and every
 * sample of the run still held is settled at once (final): a run of any length n >= 1 comes out
 * as sosfiltfilt of that run (n == 1: the sample itself, to rounding). Results are written in
 * place over the ring: no allocation after create.
 */
#ifndef MOCAP_DSP_SETTLE_H
#define MOCAP_DSP_SETTLE_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/sos.h"

typedef struct dsp_settle dsp_settle;

/* n_markers >= 1 (3 channels each), B >= 1 block frames, L settle frames, L > the largest
 * dsp_sos_padlen of the filters (the waiting front of a run must never be emitted).
 * filters[m]: the marker's settled-tier filter, borrowed (it must stay valid; the engine may
 * change it in place, after calling dsp_settle_marker_changing). Caller owns the result. */
dsp_settle *dsp_settle_create(size_t n_markers, size_t L, size_t B, const dsp_sos *const *filters);
void dsp_settle_destroy(dsp_settle **s);

/* Called once per settled instant, in time order: pos[3n] (NaN = null), flags[n] as pushed. */
typedef void (*dsp_settle_cb)(void *ud, uint64_t seq, double t, const double *pos,
			      const unsigned char *flags);

/* Push one instant of input samples x[3n] (NaN = null) with its tag. Emits at most one. */
void dsp_settle_push(dsp_settle *s, const double *x, uint64_t seq, double t,
		     const unsigned char *flags, dsp_settle_cb cb, void *ud);

/* Marker m's filter is about to change in place: its current runs end here (back extension,
 * settled in full with the old filter) and the next sample starts a new run (front extension,
 * the new filter). So each side of a change is sosfiltfilt of its own filter over its own run. */
void dsp_settle_marker_changing(dsp_settle *s, size_t m);

/* End every run (back extension), emit every instant not yet emitted, then start empty. */
void dsp_settle_flush(dsp_settle *s, dsp_settle_cb cb, void *ud);

size_t dsp_settle_memory(const dsp_settle *s);

#endif
