/* dsp/deriv.h — speed and change of speed by central differences on a stream of positions.
 *
 * speed s_i = |p_{i+1} - p_{i-1}| / (2 dt), change of speed a_i = (s_{i+1} - s_{i-1}) / (2 dt);
 * at the edges of a run of valid samples (stream start, stream end, either side of a null run)
 * one-sided differences as numpy.gradient(edge_order=1): s = |p_{i+1} - p_i| / dt, etc. A run of a
 * single valid sample has null speed and change of speed. Output for instant i is ready when
 * instant i+2 has been pushed (2-frame lag); flushing emits the last two with one-sided edges.
 * Each instant carries a tag (seq, t, one flag byte per marker) that comes out with it.
 */
#ifndef MOCAP_DSP_DERIV_H
#define MOCAP_DSP_DERIV_H

#include <stddef.h>
#include <stdint.h>

typedef struct dsp_deriv dsp_deriv;

/* n_markers >= 1, dt > 0. Caller owns the result. NULL on bad arguments / out of memory. */
dsp_deriv *dsp_deriv_create(size_t n_markers, double dt);
void dsp_deriv_destroy(dsp_deriv **d);

/* Forget everything (as at stream start). */
void dsp_deriv_clear(dsp_deriv *d);

/* Push instant with positions pos[3n] (NaN in any axis = null marker) and its tag; flags may be
 * NULL (all zero). Returns 1 when an output instant is ready (read it with dsp_deriv_out), else 0. */
int dsp_deriv_push(dsp_deriv *d, const double *pos, uint64_t seq, double t,
		   const unsigned char *flags);

/* End of the series: returns 1 while another output instant is ready (call until 0). */
int dsp_deriv_flush(dsp_deriv *d);

/* The ready output instant (valid until the next push/flush). Arrays are borrowed:
 * pos[3n], speed[n], accel[n] (NaN = null), flags[n]. */
typedef struct dsp_deriv_out {
	uint64_t seq;
	double t;
	const double *pos;
	const double *speed;
	const double *accel;
	const unsigned char *flags;
} dsp_deriv_out;
void dsp_deriv_out_get(const dsp_deriv *d, dsp_deriv_out *out);

size_t dsp_deriv_memory(const dsp_deriv *d);

#endif
