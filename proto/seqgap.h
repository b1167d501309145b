/* proto/seqgap.h — per-topic frame sequence tracking for subscribers: remembers the last "seq" seen
 * on each topic and reports a jump (frames the daemon never published to us, e.g. across a daemon
 * restart) as a missing range. A seq that goes back starts a new baseline (a new stream of the same
 * name). Pure bookkeeping: no I/O. */
#ifndef MOCAP_PROTO_SEQGAP_H
#define MOCAP_PROTO_SEQGAP_H

#include <stddef.h>
#include <stdint.h>

typedef struct proto_seqgap proto_seqgap;

/* An empty table tracking up to max_topics topics (topics beyond are not tracked). NULL when out of
 * memory. Caller owns it. */
proto_seqgap *proto_seqgap_create(size_t max_topics);

/* Accepts NULL and *g == NULL; sets *g to NULL. */
void proto_seqgap_destroy(proto_seqgap **g);

/* Note frame seq on topic (tlen bytes, copied on first sight). Returns the number of frames missing
 * just before this one (0 when none) with their range in *first..*last, or -ENOMEM. */
int64_t proto_seqgap_note(proto_seqgap *g, const char *topic, size_t tlen, uint64_t seq,
			  uint64_t *first, uint64_t *last);

/* The non-negative integer "seq" at the top level of a published message's JSON (a cheap scan of
 * the mocapd encoder's output, where "seq" precedes any nested object), or -1 when there is none. */
int64_t proto_seqgap_seq_of(const char *json, size_t len);

#endif
