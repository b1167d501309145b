/* dsp/settle.h — the settled (zero-phase) tier: block backward pass over causal filter outputs.
 *
 * Forward outputs f (one per channel = marker axis) enter a ring of B+L per channel. Every B
 * samples the same filter runs backwards over the ring, started from steady state (zi * f) at the
 * newest sample — or at the newest valid sample of a run that ended inside the ring (a null run
 * that followed is final, so that run's tail is flushed like a stream end) — and the oldest B
 * outputs, at least L samples older than the start, are emitted in time order, one per push, so
 * every settled instant comes out exactly L+B-1 frames after its input (the block form's upper
 * bound) and no push carries a burst of B outputs; O(1 + L/B) sections per sample. dsp_settle_flush emits the rest with a backward pass
 * from the last sample (end of stream). Results are written in place over the evicted slots:
 * no allocation after create.
 */
#ifndef MOCAP_DSP_SETTLE_H
#define MOCAP_DSP_SETTLE_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/sos.h"

typedef struct dsp_settle dsp_settle;

/* n_markers >= 1 (3 channels each), L >= 0 settle frames, B >= 1 block frames.
 * filters[m]: the marker's filter, borrowed (it must stay valid; the engine may change it in place).
 * Caller owns the result. */
dsp_settle *dsp_settle_create(size_t n_markers, size_t L, size_t B, const dsp_sos *const *filters);
void dsp_settle_destroy(dsp_settle **s);

/* Called once per settled instant, in time order: pos[3n] (NaN = null), flags[n] as pushed. */
typedef void (*dsp_settle_cb)(void *ud, uint64_t seq, double t, const double *pos,
			      const unsigned char *flags);

/* Push one instant of forward outputs fwd[3n] (NaN = null) with its tag. Emits at most one. */
void dsp_settle_push(dsp_settle *s, const double *fwd, uint64_t seq, double t,
		     const unsigned char *flags, dsp_settle_cb cb, void *ud);

/* Emit every instant not yet emitted (backward pass from the newest), then start empty. */
void dsp_settle_flush(dsp_settle *s, dsp_settle_cb cb, void *ud);

size_t dsp_settle_memory(const dsp_settle *s);

#endif
