/* formats/trc_write.h — TRC writer in OpenSim's layout: PathFileType 4 (X/Y/Z) header, the
 * DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
 * rows, marker names over their three columns, the X1 Y1 Z1 sub-header, a blank line, then
 * Frame# (from 1), Time and x y z per marker, tab-separated, empty cells for a missing sample.
 * Rows are kept in memory until fmt_trc_writer_finish (NumFrames comes first in the file).
 * Numbers: Time with 6 decimals; coordinates in the chosen unit with 6 decimals of a mm
 * (mm 6, cm 7, m 9 decimals), so the printed precision is 5e-7 mm.
 */
#ifndef MOCAP_FORMATS_TRC_WRITE_H
#define MOCAP_FORMATS_TRC_WRITE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "formats/reader.h"

typedef struct fmt_trc_writer fmt_trc_writer;

/* names: n markers (copied; no tab or newline). units: "mm", "cm" or "m" (anything else is
 * written as mm). file_name: for the PathFileType line. NULL with err on bad input/memory. */
fmt_trc_writer *fmt_trc_writer_create(const char *const *names, size_t n, double rate,
				      const char *units, const char *file_name, fmt_error *err);

/* One row: t seconds, pos[3n] in mm (NaN = missing). 0 or -ENOMEM. */
int fmt_trc_writer_frame(fmt_trc_writer *w, double t, const double *pos);

/* Write everything to f (not closed). 0 or -EIO with err. */
int fmt_trc_writer_finish(fmt_trc_writer *w, FILE *f, fmt_error *err);

void fmt_trc_writer_destroy(fmt_trc_writer **w);

#endif
