/* tests/proto/test_hrw.c — proto/hrw.c against fixed vectors (FNV-1a 64 published vectors for "",
 * "a", "foobar"; the rest from tests/proto/gen_hrw_vectors.py, an independent Python version of
 * the PROTOCOL.md rule), plus the properties feeders rely on: 3000 names spread over 3 endpoints
 * within 10% of a third each, and removing an endpoint moves only the names it held. Exact. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "proto/hrw.h"
#include "testutil.h"

static const struct { const char *s; uint64_t h; } fnv[] = {
	{ "", 0xcbf29ce484222325ULL },
	{ "a", 0xaf63dc4c8601ec8cULL },
	{ "foobar", 0x85944171f73967e8ULL },
	{ "rec", 0x89e9bd1960f4c069ULL },
};
static const struct { const char *node, *key; uint64_t w; } score[] = {
	{ "tcp://127.0.0.1:5570", "s1", 0x9a3fe667f3386009ULL },
	{ "ipc:///run/mocapd/ingest", "signer", 0x28328078d9a8e1e1ULL },
	{ "", "", 0x25fc6dd36ce04b20ULL },
};
static const char *const nodes[] = { "tcp://10.0.0.1:5570", "tcp://10.0.0.2:5570",
				     "tcp://10.0.0.3:5570" };
static const struct { const char *key; int pick; } picks[] = {
	{ "s1", 0 }, { "s2", 1 }, { "signer", 0 }, { "room1-cam", 1 }, { "RightHand", 1 },
	{ "a", 1 }, { "b", 1 }, { "c", 2 },
};

int main(void)
{
	for (size_t i = 0; i < sizeof(fnv) / sizeof(fnv[0]); i++) {
		uint64_t h = proto_hrw_fnv1a64(fnv[i].s, strlen(fnv[i].s), PROTO_FNV1A64_BASIS);
		CHECK(h == fnv[i].h, "fnv1a64(\"%s\") = %016llx, want %016llx", fnv[i].s,
		      (unsigned long long)h, (unsigned long long)fnv[i].h);
	}
	for (size_t i = 0; i < sizeof(score) / sizeof(score[0]); i++) {
		uint64_t w = proto_hrw_score(score[i].node, score[i].key);
		CHECK(w == score[i].w, "score(%s, %s) = %016llx, want %016llx", score[i].node,
		      score[i].key, (unsigned long long)w, (unsigned long long)score[i].w);
	}
	for (size_t i = 0; i < sizeof(picks) / sizeof(picks[0]); i++) {
		int p = proto_hrw_pick(nodes, 3, picks[i].key);
		CHECK(p == picks[i].pick, "pick(%s) = %d, want %d", picks[i].key, p, picks[i].pick);
	}
	CHECK(proto_hrw_pick(nodes, 1, "anything") == 0, "one node always wins");
	CHECK(proto_hrw_pick(nodes, 0, "x") == -EINVAL, "no node: -EINVAL");

	int count[3] = { 0 }, moved = 0, wrong = 0;
	for (int i = 0; i < 3000; i++) {
		char key[32];
		snprintf(key, sizeof(key), "stream%d", i);
		int p = proto_hrw_pick(nodes, 3, key);
		count[p]++;
		int q = proto_hrw_pick(nodes, 2, key); /* the third endpoint removed */
		if (p != 2 && q != p)
			wrong++;
		if (p == 2)
			moved++;
	}
	for (int k = 0; k < 3; k++)
		CHECK(count[k] >= 900 && count[k] <= 1100, "node %d holds %d of 3000 names (900..1100)",
		      k, count[k]);
	CHECK(wrong == 0, "removing node 2 moved %d names it did not hold (want 0; it held %d)", wrong,
	      moved);

	char list[] = "tcp://a:1,ipc:///tmp/b,tcp://c:3";
	const char *got[4];
	size_t n = 0;
	CHECK(proto_hrw_split(list, got, &n, 4) == 0 && n == 3 && strcmp(got[1], "ipc:///tmp/b") == 0,
	      "split of three endpoints (n %zu)", n);
	char more[] = "tcp://d:4,tcp://e:5";
	CHECK(proto_hrw_split(more, got, &n, 4) == -E2BIG, "a fifth endpoint over max 4: -E2BIG");
	char bad[] = "tcp://a:1,,tcp://b:2";
	n = 0;
	CHECK(proto_hrw_split(bad, got, &n, 4) == -EINVAL, "an empty item: -EINVAL");
	char trail[] = "tcp://a:1,";
	n = 0;
	CHECK(proto_hrw_split(trail, got, &n, 4) == -EINVAL, "a trailing comma: -EINVAL");
	return test_done("proto_hrw");
}
