/* dsp/gapfill.h — gap handling before any filtering (DESIGN.md section 3, "Gaps").
 *
 * Frames enter a queue of at most G+1 frames (G = max gap in frames). A marker missing in a frame
 * (NaN in any axis) is pending until it returns — then the hole is filled by linear interpolation
 * between the last good and the next good sample and flagged — or until it has been missing for
 * more than G frames — then the hole is final: the marker is null until it returns, and its return
 * is flagged as a restart. A frame leaves the queue once no pending hole covers it, so output is
 * delayed only while a marker is actually missing. A marker missing from the first frame on is
 * null (nothing to interpolate from) until it appears.
 */
#ifndef MOCAP_DSP_GAPFILL_H
#define MOCAP_DSP_GAPFILL_H

#include <stddef.h>
#include <stdint.h>

typedef struct dsp_gapfill dsp_gapfill;

/* What a released frame says per marker. */
enum {
	DSP_GAP_OK = 0,        /* measured */
	DSP_GAP_FILLED = 1,    /* interpolated */
	DSP_GAP_NULL = 2,      /* missing beyond the limit (or never seen yet): published as null */
	DSP_GAP_RESTART = 3,   /* measured, first sample after a null run: restart state here */
};

typedef struct dsp_gapfill_frame {
	uint64_t seq;
	double t;
	const double *pos;            /* 3n: filled values; NaN for DSP_GAP_NULL */
	const unsigned char *state;   /* n: DSP_GAP_* */
} dsp_gapfill_frame;

/* Events the queue reports (a hole became final, a hole was filled). */
typedef struct dsp_gapfill_event {
	int filled;                   /* 1: a hole of `length` frames was filled; 0: it became a long gap */
	size_t marker;
	uint64_t seq;                 /* first missing frame */
	uint64_t length;              /* frames (for a long gap: at the moment it became final) */
} dsp_gapfill_event;

typedef void (*dsp_gapfill_frame_cb)(void *ud, const dsp_gapfill_frame *f);
typedef void (*dsp_gapfill_event_cb)(void *ud, const dsp_gapfill_event *e);

/* n_markers >= 1; max_gap frames G >= 0 (0: nothing is interpolated). Caller owns the result. */
dsp_gapfill *dsp_gapfill_create(size_t n_markers, size_t max_gap);
void dsp_gapfill_destroy(dsp_gapfill **g);

/* Push a frame (pos[3n], NaN = missing). Released frames and events come through the callbacks,
 * in time order, before the call returns. */
void dsp_gapfill_push(dsp_gapfill *g, uint64_t seq, double t, const double *pos,
		      dsp_gapfill_frame_cb fcb, dsp_gapfill_event_cb ecb, void *ud);

/* Resolve everything (pending holes become null: nothing follows them) and release all frames.
 * Afterwards every marker is "not seen yet" again (the next sample of each is a restart). */
void dsp_gapfill_flush(dsp_gapfill *g, dsp_gapfill_frame_cb fcb, dsp_gapfill_event_cb ecb,
		       void *ud);

/* Frames currently held. */
size_t dsp_gapfill_held(const dsp_gapfill *g);

size_t dsp_gapfill_memory(const dsp_gapfill *g);

#endif
