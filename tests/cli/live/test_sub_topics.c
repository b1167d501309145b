/* tests/cli/live/test_sub_topics.c — mocap-sub's bookkeeping (client/sub/sub_topics.c) against known
 * answers: the top-level field scanner (nesting, strings with escapes and brackets, a key that
 * also occurs nested, malformed text), the "n" counter, missed-message counting (gaps, restarts,
 * messages without n), the report line, stream end tracking, and 20000 truncated/mutated inputs
 * that must never read out of bounds (run under ASan) nor find a field that is not there.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "client/sub/sub_topics.h"
#include "tests/testutil.h"

static int field(const char *json, const char *key, const char *want)
{
	const char *v;
	size_t vl;
	if (!sub_json_field(json, strlen(json), key, &v, &vl))
		return want == NULL;
	return want && vl == strlen(want) && memcmp(v, want, vl) == 0;
}

int main(void)
{
	const char *m = "{\"v\":1,\"type\":\"stream\",\"stream\":\"s1\",\"window\":{\"n\":480},"
			"\"s\":\"a\\\"n\\\":5 [{\",\"n\":17,\"x\":[1,{\"n\":2}],\"kind\":\"end\"}";
	CHECK(field(m, "n", "17"), "top-level n, not the nested or quoted ones");
	CHECK(field(m, "type", "\"stream\""), "string value with quotes");
	CHECK(field(m, "window", "{\"n\":480}"), "object value");
	CHECK(field(m, "x", "[1,{\"n\":2}]"), "array value");
	CHECK(field(m, "kind", "\"end\""), "last field");
	CHECK(field(m, "missing", NULL), "absent key");
	CHECK(field(" { \"n\" : 5 , \"a\" : null } ", "a", "null"), "whitespace everywhere");
	CHECK(field("[1,2]", "n", NULL), "not an object");
	CHECK(field("{\"a\":\"unterminated", "n", NULL), "unterminated string");
	CHECK(field("{\"a\":[1,2", "a", NULL), "unterminated array");
	CHECK(sub_json_counter(m, strlen(m)) == 17, "counter 17");
	CHECK(sub_json_counter("{\"n\":-3}", 8) == -1, "negative n is no counter");
	CHECK(sub_json_counter("{\"n\":1.5}", 9) == -1, "fractional n is no counter");
	CHECK(sub_json_counter("{\"v\":1}", 7) == -1, "no n");

	sub_topics *t = sub_topics_create();
	CHECK(t != NULL, "create");
	int64_t seq[] = { 1, 2, 3, 7, 8, 10 }; /* 3 + 1 missed */
	int64_t missed = 0;
	for (size_t i = 0; i < sizeof(seq) / sizeof(seq[0]); i++)
		missed += sub_topics_note(t, "frame.s1", 8, seq[i]);
	CHECK(missed == 4, "frame.s1: 4 missed, got %lld", (long long)missed);
	CHECK(sub_topics_note(t, "frame.s1", 8, 1) == 0, "a counter going back is a restart, not a gap");
	CHECK(sub_topics_note(t, "frame.s1", 8, 3) == 1, "gap after the restart counts from the new baseline");
	CHECK(sub_topics_note(t, "stats", 5, -1) == 0, "a message without n");
	for (int i = 0; i < 300; i++) { /* many topics: the table grows */
		char name[32];
		int n = snprintf(name, sizeof(name), "spectrum.s1.M%d", i);
		sub_topics_note(t, name, (size_t)n, 5);
		sub_topics_note(t, name, (size_t)n, 6);
	}
	CHECK(sub_topics_note(t, "spectrum.s1.M7", 14, 9) == 2, "topic found again after growth");
	CHECK(sub_topics_received(t) == 6 + 2 + 1 + 600 + 1, "received %llu",
	      (unsigned long long)sub_topics_received(t));
	char buf[512] = "";
	FILE *f = fmemopen(buf, sizeof(buf), "w");
	uint64_t tot = sub_topics_report(t, f, "mocap-sub");
	fclose(f);
	CHECK(tot == 7, "report total 7, got %llu", (unsigned long long)tot);
	CHECK(strcmp(buf, "mocap-sub: frame.s1: 5 of 13 messages missed\n"
			  "mocap-sub: spectrum.s1.M7: 2 of 5 messages missed\n") == 0,
	      "report lines sorted by topic: %s", buf);

	const char *s;
	size_t sl;
	CHECK(sub_topic_stream("spectrum.s1.RWRA", 16, &s, &sl) && sl == 2 && memcmp(s, "s1", 2) == 0,
	      "stream of a spectrum topic");
	CHECK(sub_topic_stream("frame.abc", 9, &s, &sl) && sl == 3, "stream of a frame topic");
	CHECK(!sub_topic_stream("stats", 5, &s, &sl), "stats has no stream");
	CHECK(!sub_topics_all_ended(t), "no stream seen: not ended");
	sub_topics_stream_seen(t, "a", 1, false);
	sub_topics_stream_seen(t, "b", 1, false);
	sub_topics_stream_ended(t, "a", 1);
	CHECK(!sub_topics_all_ended(t), "b still open");
	sub_topics_stream_ended(t, "b", 1);
	CHECK(sub_topics_all_ended(t), "both ended");
	sub_topics_stream_seen(t, "a", 1, true);
	CHECK(!sub_topics_all_ended(t), "a restarted");
	sub_topics_destroy(&t);
	CHECK(t == NULL, "destroy nulls the pointer");
	sub_topics_destroy(&t);
	sub_topics_destroy(NULL);

	/* Truncations and byte mutations of m: exact-size heap copies, so ASan sees any overread. */
	srand(7);
	size_t ml = strlen(m);
	int found_wrong = 0;
	for (int it = 0; it < 20000; it++) {
		size_t len = it < (int)ml ? (size_t)it : ml;
		char *c = malloc(len ? len : 1);
		memcpy(c, m, len);
		if (it >= (int)ml && len)
			c[rand() % (int)len] = "{}[]\",:\\n0 "[rand() % 11];
		const char *v;
		size_t vl;
		if (sub_json_field(c, len, "kind", &v, &vl) && (v < c || v + vl > c + len))
			found_wrong++;
		(void)sub_json_counter(c, len);
		free(c);
	}
	CHECK(found_wrong == 0, "values always inside the input (%d outside)", found_wrong);
	return test_done("sub_topics");
}
