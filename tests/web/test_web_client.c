/* tests/web/test_web_client.c — mocap-web's per-tab logic without a browser: the bounded queue
 * (newest wins, drops counted, byte cap), subscriptions (prefix vs exact spectrum topics), request
 * reassembly with the size limit, and the validation corpus of bad tab messages (each refused
 * with a message naming the field).
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "client/web/web_client.h"
#include "tests/testutil.h"

static web_msg *relay(const char *topic, const char *json)
{
	return web_msg_relay(topic, strlen(topic), json, strlen(json));
}

static void test_msg(void)
{
	web_msg *m = relay("frame.s1", "{\"n\":1}");
	CHECK(m != NULL, "relay message");
	const char *want = "{\"topic\":\"frame.s1\",\"msg\":{\"n\":1}}";
	CHECK(m->len == strlen(want) && memcmp(m->buf + WEB_MSG_PRE, want, m->len) == 0,
	      "payload '%s'", (char *)m->buf + WEB_MSG_PRE);
	CHECK(strcmp(m->topic, "frame.s1") == 0, "topic kept");
	web_msg_unref(&m);
	CHECK(m == NULL, "unref nulls the pointer");
	web_msg_unref(&m);   /* NULL-safe */
	CHECK(relay("bad\"topic", "{}") == NULL, "a topic with a quote is refused");
}

static void test_queue(void)
{
	web_client *c = web_client_create(1);
	web_msg *m[WEB_QUEUE_MSGS + 10];
	char js[32];
	for (int i = 0; i < WEB_QUEUE_MSGS + 10; i++) {
		snprintf(js, sizeof(js), "%d", i);
		m[i] = relay("frame.s1", js);
		web_client_push(c, m[i]);
	}
	CHECK(c->count == WEB_QUEUE_MSGS, "queue capped at %d (got %zu)", WEB_QUEUE_MSGS, c->count);
	CHECK(c->dropped == 10, "10 oldest dropped and counted (got %llu)",
	      (unsigned long long)c->dropped);
	web_msg *head = web_client_pop(c);
	CHECK(head == m[10], "newest data wins: the oldest kept is message 10");
	web_msg_unref(&head);
	CHECK(m[0]->refs == 1 && m[20]->refs == 2, "references: dropped 1, queued 2 (got %d, %d)",
	      m[0]->refs, m[20]->refs);
	web_client_destroy(&c);
	CHECK(c == NULL, "destroy nulls the pointer");
	web_client_destroy(&c);
	for (int i = 0; i < WEB_QUEUE_MSGS + 10; i++) {
		CHECK(m[i]->refs == 1, "message %d back to one reference (got %d)", i, m[i]->refs);
		web_msg_unref(&m[i]);
	}
	/* byte cap: 3 MiB messages, 8 MiB cap -> at most 2 queued */
	c = web_client_create(2);
	size_t big = 3u << 20;
	char *payload = malloc(big + 1);
	memset(payload, '1', big);
	payload[big] = 0;
	for (int i = 0; i < 5; i++) {
		web_msg *b = web_msg_text(2, payload, big);
		web_client_push(c, b);
		web_msg_unref(&b);
	}
	CHECK(c->count == 2 && c->queued_bytes <= WEB_QUEUE_BYTES && c->dropped == 3,
	      "byte cap: %zu queued, %zu bytes, %llu dropped", c->count, c->queued_bytes,
	      (unsigned long long)c->dropped);
	free(payload);
	web_client_destroy(&c);
}

static void test_subs(void)
{
	web_client *c = web_client_create(3);
	web_req r;
	char err[256] = "";
	const char *req = "{\"op\":\"sub\",\"topics\":[\"frame.s1\",\"spectrum.s1.RightHand\",\"stats\"]}";
	CHECK(web_req_parse(req, strlen(req), &r, err, sizeof(err)) == 0, "sub parses: %s", err);
	CHECK(r.kind == WEB_REQ_SUB && r.n_subs == 3, "three topics");
	memcpy(c->subs, r.subs, sizeof(r.subs));
	c->n_subs = r.n_subs;
	CHECK(web_client_wants(c, "frame.s1"), "prefix match frame.s1");
	CHECK(web_client_wants(c, "frame.s10"), "ZeroMQ prefix semantics for frames: frame.s10");
	CHECK(!web_client_wants(c, "settled.s1"), "settled.s1 not held");
	CHECK(web_client_wants(c, "spectrum.s1.RightHand"), "exact spectrum topic");
	CHECK(!web_client_wants(c, "spectrum.s1.RightHandIndex1"),
	      "spectrum.s1.RightHand does not deliver RightHandIndex1");
	CHECK(web_client_wants(c, "stats"), "stats");
	web_client_destroy(&c);
}

static void test_rx(void)
{
	web_client *c = web_client_create(4);
	CHECK(web_client_rx(c, "{\"op\":", 6, false) == 0, "fragment 1 pending");
	CHECK(web_client_rx(c, "\"ping\",\"id\":1}", 14, true) == 1 && strcmp(c->rx, "{\"op\":\"ping\",\"id\":1}") == 0,
	      "fragments joined: '%s'", c->rx);
	c->rx_len = 0;
	char *chunk = malloc(40000);
	memset(chunk, ' ', 40000);
	CHECK(web_client_rx(c, chunk, 40000, false) == 0, "40000 bytes pending");
	for (int i = 0; i < 7; i++)
		CHECK(web_client_rx(c, chunk, 40000, false) == 0, "more: overflow past %d, skipping", WEB_MAX_REQUEST);
	CHECK(web_client_rx(c, chunk, 10, true) == -EMSGSIZE, "oversized message refused at its end");
	CHECK(web_client_rx(c, "{}", 2, true) == 1 && c->rx_len == 2, "the next message starts afresh");
	free(chunk);
	web_client_destroy(&c);
}

/* Every bad request is refused with -EINVAL and an error naming the field. */
static void test_bad(void)
{
	static const struct { const char *req, *want; } bad[] = {
		{ "garbage", "not JSON" },
		{ "\x01\x02\xff", "not JSON" },
		{ "[1,2]", "expected a JSON object" },
		{ "{}", "op:" },
		{ "{\"op\":7}", "op:" },
		{ "{\"op\":\"dance\"}", "op: unknown 'dance'" },
		{ "{\"op\":\"sub\"}", "topics:" },
		{ "{\"op\":\"sub\",\"topics\":\"frame.s1\"}", "topics: expected an array" },
		{ "{\"op\":\"sub\",\"topics\":[1]}", "topics[0]: expected a string" },
		{ "{\"op\":\"sub\",\"topics\":[\"\"]}", "topics[0]: must be 1..127" },
		{ "{\"op\":\"sub\",\"topics\":[\"frame.s1\",\"bogus.x\"]}", "topics[1]: unknown topic 'bogus.x'" },
		{ "{\"op\":\"sub\",\"topics\":[\"spectrum.\"]}", "topics[0]: 'spectrum.': a spectrum topic names one stream and one marker" },
		{ "{\"op\":\"sub\",\"topics\":[\"spectrum.s1\"]}", "topics[0]" },
		{ "{\"op\":\"sub\",\"topics\":[\"spectrum.s1.\"]}", "topics[0]" },
		{ "{\"op\":\"sub\",\"topics\":[\"frame.\\u0001\"]}", "topics[0]: control character" },
		{ "{\"op\":\"ctl\",\"req\":{\"cmd\":\"status\"}}", "id: expected an integer" },
		{ "{\"op\":\"ctl\",\"id\":1}", "req: expected an object" },
		{ "{\"op\":\"ctl\",\"id\":1,\"req\":{}}", "req.cmd: missing" },
		{ "{\"op\":\"ctl\",\"id\":1,\"req\":{\"cmd\":\"shutdown\"}}", "req.cmd: unknown command 'shutdown'" },
		{ "{\"op\":\"sub\",\"op\":\"ctl\"}", "not JSON" },
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		web_req r;
		char err[400] = "";
		int rc = web_req_parse(bad[i].req, strlen(bad[i].req), &r, err, sizeof(err));
		CHECK(rc == -EINVAL, "bad[%zu] refused (rc %d)", i, rc);
		CHECK(strstr(err, bad[i].want) != NULL, "bad[%zu]: error '%s' names '%s'", i, err, bad[i].want);
		CHECK(strchr(err, '\n') == NULL, "bad[%zu]: one line", i);
		free(r.ctl);
	}
	/* 10,000 topics */
	size_t cap = 10000 * 16 + 64, k = 0;
	char *big = malloc(cap);
	k += (size_t)snprintf(big, cap, "{\"op\":\"sub\",\"topics\":[");
	for (int i = 0; i < 10000; i++)
		k += (size_t)snprintf(big + k, cap - k, "%s\"frame.%d\"", i ? "," : "", i);
	k += (size_t)snprintf(big + k, cap - k, "]}");
	web_req r;
	char err[400] = "";
	CHECK(web_req_parse(big, k, &r, err, sizeof(err)) == -EINVAL &&
	      strstr(err, "topics: at most 32 per tab (got 10000)"), "10,000 topics: '%s'", err);
	free(big);
	const char *ok = "{\"op\":\"ctl\",\"id\":9,\"req\":{\"cmd\":\"config\",\"stream\":\"s1\",\"marker\":\"M\",\"cutoff_hz\":3}}";
	CHECK(web_req_parse(ok, strlen(ok), &r, err, sizeof(err)) == 0 && r.kind == WEB_REQ_CTL &&
	      r.id == 9 && r.ctl && strstr(r.ctl, "\"cutoff_hz\":3"), "a config call passes: %s", r.ctl ? r.ctl : err);
	free(r.ctl);
}

int main(void)
{
	test_msg();
	test_queue();
	test_subs();
	test_rx();
	test_bad();
	return test_done("test_web_client");
}
