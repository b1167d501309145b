/* daemon/server_raw.c — see server_raw.h. */
#include "daemon/server_raw.h"

#include <string.h>

#include "proto/decode.h"

static int is_ws(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* The string value of the first "key" followed by ':' in [data, end), into out[cap]; 1 when
 * found (a value that is not a string, or too long, or unterminated: 0). An earlier "key" can be
 * a value ({"type":"stream","stream":"s1"}): the first one followed by ':' is the key. */
static int sniff_value(const char *data, const char *end, const char *key, char *out, size_t cap)
{
	size_t kl = strlen(key);
	const char *q = data;
	while (q < end) {
		const char *p = memmem(q, (size_t)(end - q), key, kl);
		if (!p)
			return 0;
		q = p + kl;
		p += kl;
		while (p < end && is_ws(*p))
			p++;
		if (p >= end || *p++ != ':')
			continue;
		while (p < end && is_ws(*p))
			p++;
		if (p >= end || *p++ != '"')
			return 0;
		size_t k = 0;
		while (k + 1 < cap && p + k < end && p[k] != '"')
			k++;
		if (p + k >= end || p[k] != '"')
			return 0;
		memcpy(out, p, k);
		out[k] = 0;
		return 1;
	}
	return 0;
}

void server_sniff_stream(const char *data, size_t len, char *name)
{
	const char *end = data + (len < 4096 ? len : 4096);
	if (!sniff_value(data, end, "\"stream\"", name, PROTO_STREAM_NAME_MAX) ||
	    !proto_stream_name_ok(name))
		name[0] = 0;
}

int server_raw_route(server *sv, zmq_msg_t *msg, double now)
{
	size_t len = zmq_msg_size(msg);
	const char *data = zmq_msg_data(msg);
	if (len < SERVER_RAW_BYTES || len > sv->cfg->cfg.max_message_bytes)
		return 0;
	char name[PROTO_STREAM_NAME_MAX], type[8];
	if (!sniff_value(data, data + (len < 4096 ? len : 4096), "\"type\"", type, sizeof(type)) ||
	    strcmp(type, "frame") != 0)
		return 0;
	server_sniff_stream(data, len, name);
	dstream *s = name[0] ? server_find(sv, name) : NULL;
	/* a stream resumed after a daemon restart has its first frame seen here (restart.h) */
	if (!s || !server_worker_checks_seq(s) || s->worker == WORKER_IO || s->resuming ||
	    atomic_load(&sv->raw_bytes[s->worker]) + len > SERVER_RAW_INFLIGHT)
		return 0;
	witem *it = witem_pool_frame(sv->frames, s, now, 3 * s->n_markers);
	if (!it)
		return 0; /* the I/O thread parses it, and words an allocation failure */
	it->kind = W_RAW;
	zmq_msg_init(&it->raw);
	it->has_raw = 1;
	if (zmq_msg_move(&it->raw, msg) != 0) {
		witem_free(&it);
		return 0;
	}
	atomic_fetch_add(&sv->raw_bytes[s->worker], len);
	it->raw_acct = &sv->raw_bytes[s->worker];
	s->last_input = now;
	server_send_item(sv, s->worker, it);
	return 1;
}
