/* formats/xdf.h — Lab Streaming Layer recordings (XDF, as LabRecorder writes them).
 *
 * The container: "XDF:" then chunks [NumLengthBytes 1|4|8][Length][Tag u16][content]; tags 1
 * FileHeader (XML), 2 StreamHeader (u32 stream id + XML), 3 Samples (stream id, varlen sample
 * count, per sample [0|8][f64 time stamp] and the values), 4 ClockOffset (stream id, f64
 * collection time, f64 offset), 5 Boundary (16-byte UUID), 6 StreamFooter (stream id + XML).
 * Everything little-endian. fmt_xdf_load reads the whole file into per-stream arrays (streams
 * are interleaved in the file, so a forward-only reader would have to keep them anyway), checks
 * every length against the chunk and the file before it is used, and then applies the clock
 * offsets the way pyxdf does: per stream, the offsets are cut into segments at clock resets
 * (negative collection-time steps, or a time glitch together with a value glitch: more than
 * 5 MAD and 5 s in time, 10 MAD and 1 s in value) and each segment gets a line
 * offset = a + b * time fitted as pyxdf fits it (Huber loss, ADMM, fmt_xdf_robustfit); a
 * time stamp is corrected by the line of its segment (t + a + b t). Optional jitter removal (pyxdf's dejitter): for regular streams, time stamps of each
 * run without a break (> max(1 s, 500 periods)) are replaced by their least-squares line
 * against the sample index. No logging; errors "path: offset N: what".
 */
#ifndef MOCAP_FORMATS_XDF_H
#define MOCAP_FORMATS_XDF_H

#include <stddef.h>
#include <stdint.h>

#include "formats/reader.h"

typedef enum fmt_xdf_format {
	FMT_XDF_FLOAT32 = 1,
	FMT_XDF_DOUBLE64,
	FMT_XDF_STRING,
	FMT_XDF_INT8,
	FMT_XDF_INT16,
	FMT_XDF_INT32,
	FMT_XDF_INT64,
} fmt_xdf_format;

/* Upper bounds checked before allocating. */
#define FMT_XDF_MAX_STREAMS 4096
#define FMT_XDF_MAX_CHANNELS 100000
#define FMT_XDF_MAX_FILE ((uint64_t)8 << 30)

typedef struct fmt_xdf_stream {
	uint32_t id;
	char name[256];
	char type[64];
	fmt_xdf_format format;
	size_t n_channels;
	double srate;              /* nominal_srate; 0 = irregular */
	uint64_t n_samples;
	double *t_raw;             /* n_samples time stamps as recorded (deduced when omitted) */
	double *t;                 /* n_samples time stamps after clock sync (and dejitter) */
	double *values;            /* n_samples * n_channels (numeric formats), else NULL */
	char **strings;            /* n_samples * n_channels (string format), else NULL */
	size_t n_offsets;
	double *off_time, *off_value;   /* clock offset measurements, as recorded */
	size_t n_segments;         /* clock segments used for the sync (0: no offsets) */
	char *header;              /* stream header XML (NUL-terminated), owned */
	char *footer;              /* stream footer XML or NULL */
	/* per channel from <desc><channels><channel>: NULL entries when absent */
	char **label, **ch_type, **ch_unit, **ch_marker;
	/* internal growth bookkeeping */
	uint64_t cap_samples;
	size_t cap_offsets;
	double last_t;
} fmt_xdf_stream;

typedef struct fmt_xdf {
	char *path;
	char *file_header;         /* FileHeader XML, owned */
	char version[16];          /* <version> of the file header */
	size_t n_streams;
	fmt_xdf_stream *streams;   /* in order of their headers */
	size_t n_boundaries;
	size_t n_chunks;
} fmt_xdf;

typedef struct fmt_xdf_opts {
	int no_sync;               /* 1: leave t == t_raw */
	int dejitter;              /* 1: pyxdf's jitter removal on regular streams */
} fmt_xdf_opts;

/* Read path (opts may be NULL: sync on, dejitter off). Returns NULL with err filled on any
 * malformed byte ("path: offset N: what"). Caller owns the result (fmt_xdf_destroy). */
fmt_xdf *fmt_xdf_load(const char *path, const fmt_xdf_opts *opts, fmt_error *err);
void fmt_xdf_destroy(fmt_xdf **x);

/* "float32", "string", ... */
const char *fmt_xdf_format_name(fmt_xdf_format f);

/* Text of the first <tag>...</tag> in xml[0..n) outside any <desc> element, unescaped into out.
 * Returns 0, or -ENOENT when absent (out = ""). */
int fmt_xdf_xml_field(const char *xml, const char *tag, char *out, size_t outsz);

/* 1 when the stream carries marker positions (type MoCap, or channel meta-data naming
 * X/Y/Z coordinates); defined in xdf_mocap.c. */
int fmt_xdf_is_mocap(const fmt_xdf *x, const fmt_xdf_stream *s);

/* pyxdf's robust clock-offset line v = a + b t over n >= 2 points: Huber loss on residuals
 * scaled by 1e-4 s, ADMM with rho 1 and 1000 iterations. 0, -EDOM when all t are equal,
 * -ENOMEM. */
int fmt_xdf_robustfit(const double *t, const double *v, size_t n, double *a, double *b);

/* Least-squares line y = a + b x over n points (n >= 1; b = 0 when all x are equal). */
void fmt_xdf_linfit(const double *x, const double *y, size_t n, double *a, double *b);

#endif
