/* proto/decode.h — strict decoding of ingest messages (feeder -> daemon, PROTOCOL.md "Ingest"):
 * parse with jansson, check "v", "type" and "stream", then decode a stream description or a
 * frame into caller-visible structs. Every error is one line naming the field at fault
 * ("pos[2]: expected [x,y,z] or null"), ready for a "rejected" event; nothing is logged.
 * Frames decode into a caller-provided array (no allocation besides jansson's own parse).
 */
#ifndef MOCAP_PROTO_DECODE_H
#define MOCAP_PROTO_DECODE_H

#include <jansson.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#define PROTO_STREAM_NAME_MAX 64 /* bytes incl. NUL */
#define PROTO_RATE_MAX 1e6       /* Hz: a larger "rate" is rejected (as daemon/ingest.c) */

typedef enum proto_ingest_type {
	PROTO_INGEST_STREAM = 0,
	PROTO_INGEST_FRAME,
	PROTO_INGEST_END,
} proto_ingest_type;

/* The stream-name rule, the one place it is written: 1 when s is 1..63 characters of
 * [A-Za-z0-9_-] (so topics "spectrum.<stream>.<marker>" stay unambiguous when marker names
 * contain dots), else 0. The decoder, mocapd and the tools all apply it. */
int proto_stream_name_ok(const char *s);
/* 1 when c is one of the characters a stream name may hold. */
int proto_stream_name_char_ok(int c);

/* 1 when s is 1..max-1 bytes without a control character: a marker or class name, so a reply or
 * an error that quotes it stays one line. */
int proto_name_ok(const char *s, size_t max);

/* printf into err[errlen] (nothing when err is NULL or errlen 0), then every control character
 * replaced by '?': an error that quotes what a peer or a file sent stays one printable line. */
void proto_verrf(char *err, size_t errlen, const char *fmt, va_list ap)
	__attribute__((format(printf, 3, 0)));
void proto_errf(char *err, size_t errlen, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Parse one ingest message of len bytes (need not be NUL-terminated). Rejects messages longer
 * than max_bytes (0 = no limit), invalid JSON (with line:column), a top level that is not an
 * object, "v" other than 1, an unknown "type", and a "stream" that is not a string that
 * proto_stream_name_ok accepts. On success returns a new reference (caller json_decref's
 * it), sets *type and copies the stream name into stream[PROTO_STREAM_NAME_MAX].
 * On error returns NULL with err (errlen bytes, may be NULL) set. */
json_t *proto_ingest_parse(const char *data, size_t len, size_t max_bytes,
			   proto_ingest_type *type, char *stream, char *err, size_t errlen);

/* A decoded "stream" message. Owned by the caller (proto_stream_desc_destroy); the name arrays
 * and their strings belong to the struct. */
typedef struct proto_stream_desc {
	double rate;          /* Hz, finite, (0, PROTO_RATE_MAX] */
	double scale;         /* factor from the message's "units" to mm: mm 1, cm 10, m 1000 */
	size_t n_markers;     /* 1..max_markers */
	char **markers;       /* n_markers unique names, 1..63 bytes each */
	char **classes;       /* n_markers entries, NULL where the message gives no class */
	int *parents;         /* n_markers parent indices, -1 for none/unknown */
} proto_stream_desc;

/* Decode a parsed "stream" message (from proto_ingest_parse). "units" must be "mm" (default),
 * "cm" or "m" (frames are then scaled to mm by proto_ingest_frame_decode's scale);
 * "classes" and "parents" must map marker names (present in "markers") to strings ("parents":
 * to marker names). Unknown fields are ignored (forward compatibility). Returns NULL with err
 * set on bad content (-EINVAL-like) or out of memory. */
proto_stream_desc *proto_stream_desc_decode(const json_t *msg, size_t max_markers, char *err,
					    size_t errlen);

/* Accepts NULL and *d == NULL; sets *d to NULL. */
void proto_stream_desc_destroy(proto_stream_desc **d);

/* Decode a parsed "frame" message for a stream of n_markers markers: *seq (a non-negative
 * integer), *t ("t" if present, else NAN), pos[3*n_markers] = coordinates * scale (the stream's
 * proto_stream_desc.scale, so mm) with NaN for a null marker.
 * "pos" must hold exactly n_markers entries, each null or an array of three finite numbers.
 * Returns 0, or -EINVAL with err naming the field; pos may be partly written on error. */
int proto_ingest_frame_decode(const json_t *msg, size_t n_markers, double scale, uint64_t *seq,
			      double *t, double *pos, char *err, size_t errlen);

#endif
