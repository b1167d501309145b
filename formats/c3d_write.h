/* formats/c3d_write.h — C3D writer: points as IEEE floats, Intel byte order (processor 84),
 * the layout of C3D.org's "The C3D File Format User Guide" (header section, parameter section,
 * 3D point and analog data section).
 *
 * Frames are collected in memory and the file is written at fmt_c3d_writer_finish, when the
 * frame count is known (a C3D header and its POINT:FRAMES come before the data). The 4th word
 * of each point is its residual: FMT_C3D_RES_MEASURED (0) for a measured sample,
 * FMT_C3D_RES_FILLED (1.0, camera mask 0) for an interpolated one, FMT_C3D_RES_MISSING (-1)
 * for a missing one (the coordinates are then written as 0).
 *
 * Pass-through: when src names a C3D file (Intel, as both real files are; other processors are
 * refused with a message), every parameter group passes through byte for byte, except the POINT
 * parameters written here (USED, SCALE, RATE, DATA_START, FRAMES, LONG_FRAMES, UNITS, LABELS*,
 * DESCRIPTIONS*, SCALARS) and TRIAL's ACTUAL_START_FIELD / ACTUAL_END_FIELD (rewritten for the
 * new frame count); the
 * header's event block (words 148..234) is copied, and the analog samples of input frame `seq`
 * follow output frame's points: float analog stays bit-identical; integer analog (files whose
 * POINT:SCALE > 0) is written as the same integer value in float (exact), as the output is a
 * float file. ANALOG:SCALE/OFFSET/GEN_SCALE are not changed, so the physical values are equal.
 */
#ifndef MOCAP_FORMATS_C3D_WRITE_H
#define MOCAP_FORMATS_C3D_WRITE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "formats/reader.h"

#define FMT_C3D_RES_MEASURED 0.0f
#define FMT_C3D_RES_FILLED 1.0f
#define FMT_C3D_RES_MISSING (-1.0f)

typedef struct fmt_c3d_spec {
	const char *const *names;   /* n point labels (1..255 bytes, no ','); copied */
	const char *const *descs;   /* n descriptions or NULL */
	size_t n;
	double rate;                /* Hz */
	const char *src;            /* C3D input to pass through, or NULL */
	size_t n_speed;             /* the last n_speed points are speed points (listed in
				     * POINT:SCALARS and described in the MOCAPD group) */
	const char *creator;        /* MOCAPD:CREATOR text, or NULL */
} fmt_c3d_spec;

typedef struct fmt_c3d_writer fmt_c3d_writer;

/* NULL with err filled on bad names / src, or out of memory. */
fmt_c3d_writer *fmt_c3d_writer_create(const fmt_c3d_spec *spec, fmt_error *err);

/* One frame: xyzr[4n] = x, y, z (mm), residual per point. seq: the input frame it came from
 * (indexes the source's analog samples). 0 or -ENOMEM. */
int fmt_c3d_writer_frame(fmt_c3d_writer *w, uint64_t seq, const float *xyzr);

/* Write the whole file to f (not closed). 0 or negative errno with err filled. */
int fmt_c3d_writer_finish(fmt_c3d_writer *w, FILE *f, fmt_error *err);

void fmt_c3d_writer_destroy(fmt_c3d_writer **w);

#endif
