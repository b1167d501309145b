/* formats/reader.h — one streaming reader interface for every motion-capture file format.
 *
 * Every format is read into the same frame model: marker names, frame rate (Hz), positions in
 * millimetres (x, y, z per marker, NaN for a missing sample), optional hierarchy (parent index per
 * marker, -1 for roots). A reader yields one frame at a time, so memory does not grow with the
 * file's length (formats whose layout is segment-major, such as HTR, may index the file once).
 * No logging: errors come back as one line "FILE:LINE: what" (or "FILE: offset N: what") in
 * fmt_error, ready for the caller to print.
 */
#ifndef MOCAP_FORMATS_READER_H
#define MOCAP_FORMATS_READER_H

#include <stddef.h>
#include <stdint.h>

typedef enum fmt_format {
	FMT_AUTO = 0,   /* detect by content, then by extension */
	FMT_CSV,        /* marker CSV: time,<m>_x,<m>_y,<m>_z,... */
	FMT_HTR,
	FMT_BVH,
	FMT_TRC,
	FMT_C3D,
	FMT_GTR,        /* HTR without hierarchy (Motion Analysis GTR); read by the HTR back-end */
	FMT_XDF,        /* Lab Streaming Layer recording: one motion-capture stream of it */
} fmt_format;

typedef struct fmt_error {
	char msg[512];  /* "path:line: message" — one line, no trailing newline */
} fmt_error;

typedef struct fmt_options {
	double rate;    /* > 0 overrides the file's rate (CSV: --rate); 0 = from the file */
	const char *units;   /* "mm", "cm", "m", "in": the unit of a file that declares none
			      * (BVH, marker CSV, XDF without <unit>); NULL = mm */
	const char *stream;  /* XDF: name of the stream to read; NULL = the one MoCap stream */
	int dejitter;        /* XDF: 1 = pyxdf's jitter removal before gridding (default off) */
} fmt_options;

typedef struct fmt_info {
	fmt_format format;      /* the detected/used format (FMT_GTR for a GTR file, even when
				 * opened as FMT_HTR or detected as HTR-like text) */
	double rate;            /* frames per second */
	size_t n_markers;
	const char *const *names;  /* n_markers names, owned by the reader */
	const int *parents;     /* n_markers parent indices (-1 root) or NULL when the format has none */
	uint64_t n_frames;      /* frames announced by the header, 0 if unknown */
	const char *units;      /* units as written in the file ("mm", "cm", "m", ...), or the
				 * assumed ones when units_assumed */
	int units_assumed;      /* 1: the file declares no unit; units is the assumption
				 * (fmt_options.units or mm) */
} fmt_info;

typedef struct fmt_reader fmt_reader;

/* Open path. fmt: FMT_AUTO or a forced format. opt may be NULL. Returns NULL and fills err on
 * failure (also NULL-safe for err). Caller owns the reader (fmt_reader_destroy). */
fmt_reader *fmt_reader_open(const char *path, fmt_format fmt, const fmt_options *opt,
			    fmt_error *err);

/* The format fmt_reader_open(path, FMT_AUTO, ...) would use: by content (the first 512 bytes),
 * then by extension. 0 with *out set, or negative errno with err filled (unreadable, a directory,
 * empty, unknown format). Reads the file's head only. */
int fmt_format_detect(const char *path, fmt_format *out, fmt_error *err);

/* Borrowed; valid until the reader is destroyed. */
const fmt_info *fmt_reader_info(const fmt_reader *r);

/* Read the next frame: pos[3*n_markers] in mm (NaN = missing), *t seconds from the file (or
 * index/rate when the format has no time column; t may be NULL). Returns 1 for a frame, 0 at the
 * end of the data, negative errno with err filled on a malformed frame. */
int fmt_reader_next(fmt_reader *r, double *pos, double *t, fmt_error *err);

/* Accepts NULL and *r == NULL; sets *r to NULL. */
void fmt_reader_destroy(fmt_reader **r);

/* Plausibility of the unit assumption from one frame (pos in mm, as read): a skeleton
 * (parents != NULL) whose bounding box's largest side is outside 1.2..2.2 m, or markers spread
 * over more than 20 m. Returns 1 and a one-line warning in msg, else 0. */
int fmt_units_check(const fmt_info *in, const double *pos, char *msg, size_t msgsz);

/* Millimetres per unit for "mm", "cm", "m", "in" (case-insensitive), 0 when unknown. */
double fmt_units_mm(const char *units);

/* Name of a format ("csv", "htr", ...) and the reverse (-1 when unknown). */
const char *fmt_format_name(fmt_format f);
int fmt_format_parse(const char *name);

#endif
