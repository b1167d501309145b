/* client/sub/sub_topics.h — mocap-sub's bookkeeping: per-topic message counters (what was missed, from
 * gaps in the published "n"), which streams were seen and which have ended, and a tiny scanner
 * that finds one top-level field of a JSON object without parsing the rest.
 */
#ifndef MOCAP_CLIENT_SUB_TOPICS_H
#define MOCAP_CLIENT_SUB_TOPICS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef struct sub_topics sub_topics;

/* An empty table. NULL when out of memory. Caller owns it (sub_topics_destroy). */
sub_topics *sub_topics_create(void);

/* Accepts NULL and *t == NULL; sets *t to NULL. */
void sub_topics_destroy(sub_topics **t);

/* Count one message of topic (tlen bytes, copied on first sight) with counter n (n < 0: the message
 * had no counter, only counted as received). A jump from a to b > a + 1 counts b - a - 1 missed; a
 * counter that goes back (n <= a) means the stream restarted and starts a new baseline. Returns
 * the number missed just before this message, or -ENOMEM. */
int64_t sub_topics_note(sub_topics *t, const char *topic, size_t tlen, int64_t n);

/* One line per topic with missed messages: "PROG: TOPIC: M of N messages missed" (N = received +
 * missed). Returns the total missed. */
uint64_t sub_topics_report(const sub_topics *t, FILE *f, const char *prog);

/* Total messages received over all topics. */
uint64_t sub_topics_received(const sub_topics *t);

/* Streams: mark stream (slen bytes) seen (a new start clears its ended flag when restart is true),
 * or ended. 0 or -ENOMEM. */
int sub_topics_stream_seen(sub_topics *t, const char *stream, size_t slen, bool restart);
void sub_topics_stream_ended(sub_topics *t, const char *stream, size_t slen);

/* true when at least one stream was seen and every stream seen has ended. */
bool sub_topics_all_ended(const sub_topics *t);

/* The stream part of a topic ("frame.s1" -> "s1", "spectrum.s1.RWRA" -> "s1"): *s and *slen, or
 * false for a topic without one ("stats"). */
bool sub_topic_stream(const char *topic, size_t tlen, const char **s, size_t *slen);

/* Find the value of top-level key in the JSON object json[len] (strings, escapes and nesting are
 * skipped correctly). On success *val points at the value's first byte and *vlen is its length
 * (a string value includes its quotes). false when absent or the text is not an object. */
bool sub_json_field(const char *json, size_t len, const char *key, const char **val, size_t *vlen);

/* The top-level integer "n" of a message, or -1 when there is none. */
int64_t sub_json_counter(const char *json, size_t len);

#endif
