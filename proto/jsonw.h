/* proto/jsonw.h — a small, fast, append-only JSON writer into a growable byte buffer.
 *
 * Made for the published messages (proto/msg.h): the buffer is reset and reused between messages,
 * so once it has grown to the size of the largest message no call allocates. Commas are inserted
 * automatically (one flag, no nesting stack: after a value or a closing bracket a comma is due,
 * after an opening bracket or a key it is not). Nesting is not checked: the caller writes a
 * well-formed sequence (begin/end pairs, a key before every value inside an object).
 * Numbers: as num/numfmt.h formats them: doubles with 12 significant digits (num_fmt_double,
 * also as proto_jsonw_fmt_double), NaN and +-Inf as null, -0 as 0; 64-bit integers exactly.
 * Strings: '"', '\\' and control characters escaped; valid UTF-8 passes through unchanged; every
 * byte of an invalid UTF-8 sequence becomes U+FFFD (so the output always parses).
 * Errors are sticky: after an allocation failure every call returns -ENOMEM and writes nothing.
 */
#ifndef MOCAP_PROTO_JSONW_H
#define MOCAP_PROTO_JSONW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "num/numfmt.h"

/* Longest text proto_jsonw_fmt_double writes (incl. NUL). */
#define PROTO_JSONW_DOUBLE_MAX NUM_FMT_DOUBLE_MAX

typedef struct proto_jsonw {
	char *data;   /* the text so far (not NUL-terminated unless proto_jsonw_cstr is called); owned */
	size_t len;   /* bytes used */
	size_t cap;   /* bytes allocated */
	int err;      /* 0, or the first error (-ENOMEM) */
	bool comma;   /* a ',' is due before the next key or value */
} proto_jsonw;

/* Create an empty writer with cap bytes preallocated (0 = 4096). NULL when out of memory.
 * Caller owns the result (proto_jsonw_destroy). */
proto_jsonw *proto_jsonw_create(size_t cap);

/* Free the writer and its buffer; accepts NULL and *w == NULL; sets *w to NULL. */
void proto_jsonw_destroy(proto_jsonw **w);

/* Start a new message: length 0, error cleared, the allocation kept. */
void proto_jsonw_reset(proto_jsonw *w);

/* Make room for n more bytes. 0 or -ENOMEM (sticky). */
int proto_jsonw_reserve(proto_jsonw *w, size_t n);

/* NUL-terminate the text (the NUL is not counted in len) and return w->data, or NULL after an
 * error. Borrowed: valid until the next call on w. */
const char *proto_jsonw_cstr(proto_jsonw *w);

/* The sticky error: 0 or -ENOMEM. */
int proto_jsonw_error(const proto_jsonw *w);

/* Structure. Each returns 0 or the sticky error. */
int proto_jsonw_obj_begin(proto_jsonw *w);
int proto_jsonw_obj_end(proto_jsonw *w);
int proto_jsonw_arr_begin(proto_jsonw *w);
int proto_jsonw_arr_end(proto_jsonw *w);

/* An object key (escaped like a string), followed by ':'. key must be NUL-terminated. */
int proto_jsonw_key(proto_jsonw *w, const char *key);

/* Values. str: NUL-terminated (NULL writes null); strn: len bytes, may contain NUL (escaped). */
int proto_jsonw_str(proto_jsonw *w, const char *s);
int proto_jsonw_strn(proto_jsonw *w, const char *s, size_t len);
int proto_jsonw_u64(proto_jsonw *w, uint64_t v);
int proto_jsonw_i64(proto_jsonw *w, int64_t v);
int proto_jsonw_double(proto_jsonw *w, double v);   /* 12 significant digits; NaN/Inf -> null */
/* n values as proto_jsonw_double writes them, one after the other (inside an array): the same
 * bytes, with one room check for all of them. */
int proto_jsonw_doubles(proto_jsonw *w, const double *v, size_t n);
int proto_jsonw_bool(proto_jsonw *w, bool v);
int proto_jsonw_null(proto_jsonw *w);

/* A double written losslessly (num_fmt_double_exact): 15 significant digits when strtod reads
 * them back to the same value (trailing zeros trimmed, so "0.1", "1234.5678"), else the first of
 * %.16g / %.17g that does; NaN/Inf -> null, -0 -> 0. For the feeders' ingest messages, where
 * exact replay matters (DESIGN.md section 4); published messages use proto_jsonw_double. */
int proto_jsonw_double_exact(proto_jsonw *w, double v);

/* An already-encoded JSON value (len bytes), copied verbatim as one value (comma handled). */
int proto_jsonw_raw(proto_jsonw *w, const char *json, size_t len);

/* Shorthands for "key":value inside an object. */
int proto_jsonw_kv_str(proto_jsonw *w, const char *key, const char *s);
int proto_jsonw_kv_u64(proto_jsonw *w, const char *key, uint64_t v);
int proto_jsonw_kv_i64(proto_jsonw *w, const char *key, int64_t v);
int proto_jsonw_kv_double(proto_jsonw *w, const char *key, double v);
int proto_jsonw_kv_bool(proto_jsonw *w, const char *key, bool v);

/* num_fmt_double (num/numfmt.h: 12 significant digits, its algorithm and guarantees) into
 * out[PROTO_JSONW_DOUBLE_MAX]; returns the length. */
size_t proto_jsonw_fmt_double(double v, char *out);

#endif
