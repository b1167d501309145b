/* proto/fastframe.h — a scanner for the hot ingest message, the well-formed frame:
 *   {"type":"frame","v":1,"stream":"s1","seq":15,"t":0.125,"pos":[[x,y,z],null,...]}
 * (keys in any order, JSON whitespace anywhere, "t" optional or null). It reads the text once,
 * builds no tree and converts numbers with num/fastfloat.h (strtod for the rare rest), so a
 * frame costs a fraction of the jansson parse. Anything it does not recognise — another type, an
 * unknown or repeated key, escapes in the stream name, a malformed value, too many markers —
 * makes it decline, and the caller runs the full decoder (proto/decode.h), which gives the same
 * result for valid frames and the field-naming error for invalid ones.
 */
#ifndef MOCAP_PROTO_FASTFRAME_H
#define MOCAP_PROTO_FASTFRAME_H

#include <stddef.h>
#include <stdint.h>

#include "proto/decode.h"

/* Scan data[len]. On success returns 1 and sets stream[PROTO_STREAM_NAME_MAX], *seq, *t (NAN
 * when absent or null), *n_pos and pos[3 * *n_pos] (NaN for null markers; pos holds max_markers
 * triples). Returns 0 when the message must go through proto_ingest_parse instead. */
int proto_fastframe_scan(const char *data, size_t len, char *stream, uint64_t *seq, double *t,
			 double *pos, size_t max_markers, size_t *n_pos);

#endif
