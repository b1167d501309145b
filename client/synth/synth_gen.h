/* client/synth/synth_gen.h — frame generator of mocap-synth: clean FK pose + region-2 tremor + region-3
 * sensor noise + occlusion holes, one frame at a time, and the truth JSON of what it added.
 *
 * Tremor and noise are displacements in global millimetres added per marker and axis; each is a sum
 * of sinusoids (Chebyshev recurrence, re-anchored exactly every SYNTH_ANCHOR frames), so its RMS is
 * known exactly: sqrt(sum a_i^2 / 2). Tremor frequencies sit on the bins of the default 4-s SDFT
 * window, at least two bins inside the region-2 edges, three bins apart (no shared Hann bins).
 */
#ifndef MOCAP_CLIENT_SYNTH_GEN_H
#define MOCAP_CLIENT_SYNTH_GEN_H

#include <stdint.h>
#include <stdio.h>

#include "client/synth/synth_skel.h"

#define SYNTH_ANCHOR 256           /* frames between exact re-anchorings of the oscillators */
#define SYNTH_TREMOR_TERMS 6       /* sinusoids per marker axis in region 2 (at most) */
#define SYNTH_NOISE_TERMS 40       /* sinusoids per marker axis in region 3 */
#define SYNTH_NOISE_RMS_MM 0.1     /* region-3 RMS per axis */
#define SYNTH_NOISE_FLOOR_HZ 12.0  /* region 2/3 edge (DESIGN section 1) */
#define SYNTH_NOISE_LO_HZ 13.0     /* lowest noise frequency: 4 bins above the edge at 4-s windows */
#define SYNTH_WINDOW_S 4.0         /* the SDFT window the tremor bins are aligned to */
#define SYNTH_MAX_GAPS 16

typedef struct synth_gap {
	size_t marker;
	uint64_t start;                /* first missing frame */
	uint64_t frames;               /* length */
} synth_gap;

typedef struct synth_options {
	double rate;                   /* Hz */
	uint64_t frames;
	uint64_t seed;
	int gaps;                      /* make occlusion holes */
	int still;                     /* rest pose: no gestures (tremor and noise only) */
} synth_options;

typedef struct synth_gen synth_gen;

/* One generated frame; pointers borrowed from the generator, valid until the next call. */
typedef struct synth_frame {
	uint64_t index;
	double t;                      /* index / rate */
	const double *pos;             /* 3n: clean + tremor + noise, NaN inside a hole */
	const double *disp;            /* 3n: tremor + noise (global mm) */
	const double *ang;             /* 3n: joint Euler angles (deg) */
	const double *rot;             /* 9n: clean global rotations */
	const double *root_t;          /* 3: root translation gesture (mm) */
} synth_frame;

/* Create a generator for skel (borrowed: must outlive the generator). Returns NULL on out of
 * memory. Caller owns the result (synth_gen_destroy). */
synth_gen *synth_gen_create(const synth_skel *skel, const synth_options *opt);
void synth_gen_destroy(synth_gen **g);

/* Compute the next frame. Returns 1 with *f filled, 0 after the last frame. Never allocates. */
int synth_gen_next(synth_gen *g, synth_frame *f);

/* Borrowed views of what the generator was made from. */
const synth_skel *synth_gen_skel(const synth_gen *g);
const synth_options *synth_gen_options(const synth_gen *g);

/* Restart at frame 0 (same output again). */
void synth_gen_rewind(synth_gen *g);

/* The holes (n_gaps of them, at most SYNTH_MAX_GAPS). */
const synth_gap *synth_gen_gaps(const synth_gen *g, size_t *n_gaps);

/* The truth JSON (what was added, per marker and axis). Returns 0 or -EIO on a write error. The
 * CSV and HTR writers are in synth_out.h (above this file: they call the generator). */
int synth_write_truth(const synth_gen *g, FILE *out);

#endif
