/* dsp/fftsettle.h — the settled tier of filter.method "fft" (offline only): the whole segment is
 * kept, and at its end (dsp_fftsettle_flush: stream end, reset, a seq jump beyond max_gap) every
 * gap-free run of every channel (marker axis; a null sample, i.e. a gap longer than max_gap,
 * ends a run) is cleaned by dsp_fftclean with its marker's cut-off, then every instant is
 * emitted in time order. Memory grows with the segment (3n doubles + n flags + seq, t per
 * instant, doubling): this is the one tier that needs the whole recording, which is why mocapd
 * does not offer it. DESIGN.md §3 "The seed's method".
 */
#ifndef MOCAP_DSP_FFTSETTLE_H
#define MOCAP_DSP_FFTSETTLE_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/settle.h"

typedef struct dsp_fftsettle dsp_fftsettle;

/* n_markers >= 1; fs > 0; order 1..8; cutoff[n_markers] Hz, borrowed (read at each flush, so a
 * changed cut-off applies to the whole segment). Caller owns the result; NULL on bad arguments
 * or out of memory. */
dsp_fftsettle *dsp_fftsettle_create(size_t n_markers, double fs, int order, const double *cutoff);
void dsp_fftsettle_destroy(dsp_fftsettle **s);

/* Keep one instant: raw[3n] gap-filled input (NaN = null), flags[n] as they are to be emitted.
 * 0, or -ENOMEM (nothing kept; the segment so far is still there). */
int dsp_fftsettle_push(dsp_fftsettle *s, const double *raw, uint64_t seq, double t,
		       const unsigned char *flags);

/* Clean every run, emit every kept instant through cb (in time order), then start empty.
 * 0, or the first error of dsp_fftclean_run (-ENOMEM: no transform; -ERANGE/-EINVAL: a run
 * whose values overflow): those runs are emitted uncleaned, everything is still emitted. */
int dsp_fftsettle_flush(dsp_fftsettle *s, dsp_settle_cb cb, void *ud);

/* Instants kept now. */
size_t dsp_fftsettle_held(const dsp_fftsettle *s);
size_t dsp_fftsettle_memory(const dsp_fftsettle *s);

#endif
