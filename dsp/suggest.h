/* dsp/suggest.h — cut-off suggestions per marker and per joint class from residual analysis
 * (dsp/residual.h): a marker takes the highest of its three axes' cut-offs, a class the median of
 * its markers' (proto/PROTOCOL.md, "Residual analysis"). Pure math; dsp_suggest_classes allocates.
 */
#ifndef MOCAP_DSP_SUGGEST_H
#define MOCAP_DSP_SUGGEST_H

#include <stddef.h>

#include "dsp/residual.h"

typedef struct dsp_suggest_marker {
	dsp_residual_status status;      /* OK if any axis has a cut-off; else SHORT if every axis is
					  * SHORT; else NOISE */
	double cutoff_hz;                /* highest axis cut-off; NaN unless OK */
	int axis;                        /* 0..2: the axis that set it; -1 */
	double noise_rms;                /* sqrt(mean of a^2) over the axes with an a; NaN if none */
	double power_below;              /* share of power below cutoff_hz pooled over the 3 axes */
	dsp_residual_result ax[3];       /* per axis */
} dsp_suggest_marker;

/* Analyse one marker: its x of frame 0 at pos[0] (y, z at pos[1], pos[2]), frame f at
 * pos[f * stride]; n_frames frames; NaN = missing. ws: a workspace for the stream's rate
 * (not shared between threads). 0, -EINVAL, or -ENOMEM (the power share's FFT). */
int dsp_suggest_marker_run(dsp_residual *ws, const double *pos, size_t n_frames, size_t stride,
			   dsp_suggest_marker *out);

typedef struct dsp_suggest_class {
	size_t n_markers;                /* markers of the class */
	size_t n_ok;                     /* of which with a cut-off */
	double cutoff_hz;                /* median of their cut-offs; NaN when n_ok == 0 */
	double noise_rms;                /* median of their noise_rms */
	double power_below;              /* median of their power shares */
} dsp_suggest_class;

/* Per class c in 0..n_classes-1 over the markers with cls[m] == c (median of an even count: the
 * mean of the middle two). out[n_classes]. 0 or -ENOMEM. */
int dsp_suggest_classes(const dsp_suggest_marker *m, size_t n, const int *cls, size_t n_classes,
			dsp_suggest_class *out);

#endif
