/* client/clean/clean_out.h — mocap-clean's output sinks: NDJSON (the daemon's messages, one per line),
 * CSV (one row per frame of one tier), and the per-class summary of what each region held.
 * All write to a FILE the caller owns; they never close it.
 */
#ifndef MOCAP_CLIENT_CLEAN_OUT_H
#define MOCAP_CLIENT_CLEAN_OUT_H

#include <stdbool.h>
#include <stdio.h>

#include "dsp/engine.h"

typedef enum clean_mode { CLEAN_NDJSON = 0, CLEAN_CSV = 1, CLEAN_ELAN = 2, CLEAN_NONE = 3,
			  CLEAN_C3D = 4, CLEAN_TRC = 5 } clean_mode;

typedef struct clean_out clean_out;

/* One output for one stream. stream: topic-safe name (copied). tier: CSV/ELAN tier. summary:
 * collect the per-class summary. Returns NULL on out of memory. */
clean_out *clean_out_create(FILE *f, clean_mode mode, const char *stream, dsp_tier tier,
			    bool summary);

/* ELAN mode: write DIR/<stream>.csv + _tsconf.xml (+ .eaf when eaf), with raw speed and change of
 * speed columns beside the cleaned ones when raw. Call before clean_out_begin. */
void clean_out_elan(clean_out *o, const char *dir, bool eaf, bool raw);

/* C3D / TRC mode: the marker file's details. src_c3d: the input when it is a C3D file (its
 * other groups, analog data and events pass through), else NULL; units: the input's units
 * (TRC is written in them); out_name: for TRC's PathFileType line; speed: C3D only, add a
 * <marker>_speed point per marker (X speed, Y change of speed). Residuals: 0 measured, 1
 * gap-filled, -1 missing. Call before clean_out_begin; clean_out_finish writes the file. */
void clean_out_markers(clean_out *o, const char *src_c3d, const char *units,
		       const char *out_name, bool speed);

/* ELAN mode: close and rename the files into place. 0, or -EIO with a message on stderr. */
int clean_out_finish(clean_out *o);
void clean_out_destroy(clean_out **o);

/* The engine sink that feeds this output (ud = o). Call clean_out_begin once the engine exists
 * (writes the stream message / CSV header). */
dsp_engine_sink clean_out_sink(clean_out *o);
int clean_out_begin(clean_out *o, const dsp_engine *e, const char *units);

/* 0, or -EIO once a write failed (sticky). */
int clean_out_error(const clean_out *o);

/* Print the summary table for this stream to f (human-readable, a few lines per class). */
void clean_out_summary(const clean_out *o, FILE *f);

#endif
