/* client/web/web_client.c — mocap-web per-tab state: shared messages, bounded queues, subscriptions
 * and request validation. A tab's queue is a ring of message references capped in count and
 * bytes; when a slow tab lets it fill, the oldest entries are dropped (newest data wins) and
 * counted, so a slow tab costs the bridge nothing but its own memory cap.
 */
#include <errno.h>
#include <jansson.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "client/web/web_client.h"

static web_msg *msg_alloc(size_t len)
{
	web_msg *m = malloc(sizeof(*m) + WEB_MSG_PRE + len + 1);
	if (!m)
		return NULL;
	m->refs = 1;
	m->dest = 0;
	m->len = len;
	m->topic[0] = 0;
	m->buf[WEB_MSG_PRE + len] = 0;
	return m;
}

web_msg *web_msg_relay(const char *topic, size_t topic_len, const char *json, size_t len)
{
	static const char a[] = "{\"topic\":\"", b[] = "\",\"msg\":", c[] = "}";
	if (topic_len >= WEB_MAX_TOPIC)
		return NULL;
	for (size_t i = 0; i < topic_len; i++)   /* topics go into a JSON string verbatim */
		if ((unsigned char)topic[i] < 0x20 || topic[i] == '"' || topic[i] == '\\')
			return NULL;
	size_t total = sizeof(a) - 1 + topic_len + sizeof(b) - 1 + len + sizeof(c) - 1;
	web_msg *m = msg_alloc(total);
	if (!m)
		return NULL;
	memcpy(m->topic, topic, topic_len);
	m->topic[topic_len] = 0;
	unsigned char *p = m->buf + WEB_MSG_PRE;
	memcpy(p, a, sizeof(a) - 1);
	p += sizeof(a) - 1;
	memcpy(p, topic, topic_len);
	p += topic_len;
	memcpy(p, b, sizeof(b) - 1);
	p += sizeof(b) - 1;
	memcpy(p, json, len);
	p += len;
	memcpy(p, c, sizeof(c) - 1);
	return m;
}

web_msg *web_msg_text(uint64_t dest, const char *text, size_t len)
{
	web_msg *m = msg_alloc(len);
	if (!m)
		return NULL;
	m->dest = dest;
	memcpy(m->buf + WEB_MSG_PRE, text, len);
	return m;
}

void web_msg_ref(web_msg *m)
{
	m->refs++;
}

void web_msg_unref(web_msg **m)
{
	if (!m || !*m)
		return;
	if (--(*m)->refs == 0)
		free(*m);
	*m = NULL;
}

web_client *web_client_create(uint64_t id)
{
	web_client *c = calloc(1, sizeof(*c));
	if (!c)
		return NULL;
	c->rx = malloc(WEB_MAX_REQUEST + 1);
	if (!c->rx) {
		free(c);
		return NULL;
	}
	c->id = id;
	return c;
}

void web_client_destroy(web_client **c)
{
	if (!c || !*c)
		return;
	web_msg *m;
	while ((m = web_client_pop(*c)) != NULL)
		web_msg_unref(&m);
	free((*c)->rx);
	free(*c);
	*c = NULL;
}

bool web_client_wants(const web_client *c, const char *topic)
{
	for (size_t i = 0; i < c->n_subs; i++) {
		const web_sub *s = &c->subs[i];
		if (s->exact ? strcmp(topic, s->topic) == 0
			     : strncmp(topic, s->topic, strlen(s->topic)) == 0)
			return true;
	}
	return false;
}

static void drop_oldest(web_client *c)
{
	web_msg *m = web_client_pop(c);
	web_msg_unref(&m);
	c->dropped++;
}

void web_client_push(web_client *c, web_msg *m)
{
	while (c->count > 0 &&
	       (c->count == WEB_QUEUE_MSGS || c->queued_bytes + m->len > WEB_QUEUE_BYTES))
		drop_oldest(c);
	web_msg_ref(m);
	c->queue[(c->head + c->count) % WEB_QUEUE_MSGS] = m;
	c->count++;
	c->queued_bytes += m->len;
}

web_msg *web_client_pop(web_client *c)
{
	if (c->count == 0)
		return NULL;
	web_msg *m = c->queue[c->head];
	c->queue[c->head] = NULL;
	c->head = (c->head + 1) % WEB_QUEUE_MSGS;
	c->count--;
	c->queued_bytes -= m->len;
	return m;
}

int web_client_rx(web_client *c, const void *data, size_t len, bool final)
{
	if (!c->rx_overflow) {
		if (len > WEB_MAX_REQUEST - c->rx_len) {
			c->rx_overflow = true;
		} else {
			memcpy(c->rx + c->rx_len, data, len);
			c->rx_len += len;
		}
	}
	if (!final)
		return 0;
	if (c->rx_overflow) {
		c->rx_overflow = false;
		c->rx_len = 0;
		return -EMSGSIZE;
	}
	c->rx[c->rx_len] = 0;
	return 1;
}

static int fail(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, errlen, fmt, ap);
	va_end(ap);
	/* one line, printable: the text may quote what the tab sent */
	for (char *p = err; *p; p++)
		if ((unsigned char)*p < 0x20)
			*p = '?';
	return -EINVAL;
}

static const char *const topic_kinds[] = { "frame.", "settled.", "bands.", "event.", "stream." };

/* 0 or -EINVAL with err: one topic of a sub request. */
static int check_topic(const char *t, size_t i, web_sub *out, char *err, size_t errlen)
{
	size_t n = strlen(t);
	if (n == 0 || n >= WEB_MAX_TOPIC)
		return fail(err, errlen, "topics[%zu]: must be 1..%d bytes (got %zu)", i,
			    WEB_MAX_TOPIC - 1, n);
	for (size_t k = 0; k < n; k++)
		if ((unsigned char)t[k] < 0x20 || t[k] == 0x7f || t[k] == '"' || t[k] == '\\')
			return fail(err, errlen, "topics[%zu]: control character, quote or backslash",
				    i);
	memcpy(out->topic, t, n + 1);
	out->exact = false;
	if (strcmp(t, "stats") == 0)
		return 0;
	for (size_t k = 0; k < sizeof(topic_kinds) / sizeof(topic_kinds[0]); k++)
		if (strncmp(t, topic_kinds[k], strlen(topic_kinds[k])) == 0)
			return 0;
	if (strncmp(t, "spectrum.", 9) == 0) {
		const char *dot = strchr(t + 9, '.');
		if (dot && dot > t + 9 && dot[1]) {
			out->exact = true;
			return 0;
		}
		return fail(err, errlen,
			    "topics[%zu]: '%.60s': a spectrum topic names one stream and one marker "
			    "(spectrum.<stream>.<marker>)", i, t);
	}
	return fail(err, errlen,
		    "topics[%zu]: unknown topic '%.60s' (frame., settled., bands., event., stream., "
		    "spectrum.<s>.<m>, stats)", i, t);
}

static const char *const ctl_cmds[] = { "status", "streams", "config", "reset", "profile",
					 "suggest" };

int web_req_parse(const char *text, size_t len, web_req *r, char *err, size_t errlen)
{
	memset(r, 0, sizeof(*r));
	json_error_t je;
	json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
	if (!root)
		return fail(err, errlen, "not JSON: %s (column %d)", je.text, je.column);
	int rc = -EINVAL;
	const char *op = json_string_value(json_object_get(root, "op"));
	if (!json_is_object(root)) {
		rc = fail(err, errlen, "expected a JSON object");
	} else if (!op) {
		rc = fail(err, errlen, "op: missing or not a string (sub, ctl, ping)");
	} else if (strcmp(op, "sub") == 0) {
		json_t *ts = json_object_get(root, "topics");
		size_t n = json_array_size(ts);
		if (!json_is_array(ts)) {
			rc = fail(err, errlen, "topics: expected an array of strings");
		} else if (n > WEB_MAX_SUBS) {
			rc = fail(err, errlen, "topics: at most %d per tab (got %zu)", WEB_MAX_SUBS, n);
		} else {
			r->kind = WEB_REQ_SUB;
			rc = 0;
			for (size_t i = 0; i < n && rc == 0; i++) {
				const char *t = json_string_value(json_array_get(ts, i));
				if (!t)
					rc = fail(err, errlen, "topics[%zu]: expected a string", i);
				else
					rc = check_topic(t, i, &r->subs[r->n_subs++], err, errlen);
			}
		}
	} else if (strcmp(op, "ctl") == 0 || strcmp(op, "ping") == 0) {
		json_t *id = json_object_get(root, "id");
		json_t *req = json_object_get(root, "req");
		const char *cmd = json_string_value(json_object_get(req, "cmd"));
		int is_ctl = op[0] == 'c';
		if (!json_is_integer(id)) {
			rc = fail(err, errlen, "id: expected an integer");
		} else if (is_ctl && !json_is_object(req)) {
			rc = fail(err, errlen, "req: expected an object {\"cmd\":...}");
		} else if (is_ctl && !cmd) {
			rc = fail(err, errlen, "req.cmd: missing or not a string");
		} else {
			r->id = json_integer_value(id);
			r->kind = is_ctl ? WEB_REQ_CTL : WEB_REQ_PING;
			rc = 0;
			if (is_ctl) {
				rc = -EINVAL;
				for (size_t k = 0; k < sizeof(ctl_cmds) / sizeof(ctl_cmds[0]); k++)
					if (strcmp(cmd, ctl_cmds[k]) == 0)
						rc = 0;
				if (rc < 0)
					fail(err, errlen, "req.cmd: unknown command '%.40s' (status, streams, "
					     "config, reset, profile, suggest)", cmd);
				else if (!(r->ctl = json_dumps(req, JSON_COMPACT)))
					rc = fail(err, errlen, "out of memory");
			}
		}
	} else {
		rc = fail(err, errlen, "op: unknown '%.40s' (sub, ctl, ping)", op);
	}
	json_decref(root);
	return rc;
}
