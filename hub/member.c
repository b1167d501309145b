/* hub/member.c — one mocapd as mocap-hub sees it (hub/member.h). A poll cycle is `streams`, then
 * `status`, on one REQ socket; a REQ that got no reply is closed and made again (a REQ cannot send
 * twice). The stream table merges two sources: the daemon's start/end events (at once) and the
 * polls (every poll period, also for streams that started before the hub). A poll sent before a
 * stream's end event does not bring the stream back; one sent before a start does not end it. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#include "hub/member.h"

#define REPLY_MAX (16 << 20) /* bytes of one control reply */
#define EVENTS_PER_CALL 1000

static void *req_open(hub_member *m)
{
	void *s = zmq_socket(m->ctx, ZMQ_REQ);
	if (!s)
		return NULL;
	int zero = 0, ivl = 10;
	int64_t max = REPLY_MAX;
	zmq_setsockopt(s, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(s, ZMQ_RECONNECT_IVL, &ivl, sizeof(ivl));
	zmq_setsockopt(s, ZMQ_MAXMSGSIZE, &max, sizeof(max));
	if (net_curve_client(m->curve, s, m->server_key, "daemon control") < 0 ||
	    zmq_connect(s, m->conf->control) < 0) {
		zmq_close(s);
		return NULL;
	}
	return s;
}

int hub_member_open(hub_member *m, void *ctx, const hub_daemon_conf *conf, const net_curve *curve,
		    const char *server_key)
{
	memset(m, 0, sizeof(*m));
	m->ctx = ctx;
	m->curve = curve;
	m->server_key = server_key;
	m->conf = conf;
	m->req = req_open(m);
	m->sub = zmq_socket(ctx, ZMQ_SUB);
	if (!m->req || !m->sub)
		return -(zmq_errno() ? zmq_errno() : EINVAL);
	int zero = 0, ivl = 10, hwm = 100000;
	int64_t max = 1 << 20;
	zmq_setsockopt(m->sub, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(m->sub, ZMQ_RECONNECT_IVL, &ivl, sizeof(ivl));
	zmq_setsockopt(m->sub, ZMQ_RCVHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(m->sub, ZMQ_MAXMSGSIZE, &max, sizeof(max));
	zmq_setsockopt(m->sub, ZMQ_SUBSCRIBE, "event.", 6);
	/* The SUB's connection breaking is the first sign of a daemon that died (kill -9 closes
	 * its sockets at once); the poll timeout catches a host that went silent. */
	char mon[64 + HUB_NAME_MAX];
	snprintf(mon, sizeof(mon), "inproc://mocap-hub-monitor-%s", conf->name);
	if (zmq_socket_monitor(m->sub, mon, ZMQ_EVENT_DISCONNECTED) < 0 ||
	    !(m->mon = zmq_socket(ctx, ZMQ_PAIR)) || zmq_connect(m->mon, mon) < 0 ||
	    net_curve_client(curve, m->sub, server_key, "daemon publish") < 0 ||
	    zmq_connect(m->sub, conf->publish) < 0)
		return -zmq_errno();
	return 0;
}

int hub_member_on_monitor(hub_member *m)
{
	int down = 0;
	for (;;) {
		zmq_msg_t part;
		zmq_msg_init(&part);
		if (zmq_msg_recv(&part, m->mon, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&part);
			return down;
		}
		if (zmq_msg_size(&part) >= 2) {
			uint16_t ev;
			memcpy(&ev, zmq_msg_data(&part), 2);
			down |= ev == ZMQ_EVENT_DISCONNECTED;
		}
		while (zmq_msg_more(&part)) { /* the endpoint part */
			zmq_msg_close(&part);
			zmq_msg_init(&part);
			if (zmq_msg_recv(&part, m->mon, ZMQ_DONTWAIT) < 0)
				break;
		}
		zmq_msg_close(&part);
	}
}

static void forget_streams(hub_member *m)
{
	for (size_t i = 0; i < m->n_streams; i++)
		json_decref(m->streams[i].info);
	m->n_streams = 0;
}

void hub_member_close(hub_member *m)
{
	if (m->req)
		zmq_close(m->req);
	if (m->fwd)
		zmq_close(m->fwd);
	if (m->sub) {
		zmq_socket_monitor(m->sub, NULL, 0);
		zmq_close(m->sub);
	}
	if (m->mon)
		zmq_close(m->mon);
	m->req = m->fwd = m->sub = m->mon = NULL;
	forget_streams(m);
	free(m->streams);
	m->streams = NULL;
	m->cap = 0;
	json_decref(m->status);
	m->status = NULL;
}

hub_stream *hub_member_find(hub_member *m, const char *name)
{
	for (size_t i = 0; i < m->n_streams; i++)
		if (strcmp(m->streams[i].name, name) == 0)
			return &m->streams[i];
	return NULL;
}

/* The entry for name, made (not live) when missing; NULL when the table is full or on ENOMEM. */
static hub_stream *entry(hub_member *m, const char *name)
{
	hub_stream *s = hub_member_find(m, name);
	if (s)
		return s;
	if (m->n_streams == HUB_MEMBER_STREAMS_MAX)
		return NULL;
	if (m->n_streams == m->cap) {
		size_t cap = m->cap ? 2 * m->cap : 16;
		hub_stream *n = realloc(m->streams, cap * sizeof(*n));
		if (!n)
			return NULL;
		m->streams = n;
		m->cap = cap;
	}
	s = &m->streams[m->n_streams++];
	memset(s, 0, sizeof(*s));
	memcpy(s->name, name, strlen(name) + 1);
	return s;
}

static void drop_entry(hub_member *m, size_t i)
{
	json_decref(m->streams[i].info);
	m->streams[i] = m->streams[--m->n_streams];
}

static int send_cmd(hub_member *m, const char *cmd, hub_member_pending what, double now)
{
	char req[64];
	int n = snprintf(req, sizeof(req), "{\"cmd\":\"%s\"}", cmd);
	if (zmq_send(m->req, req, (size_t)n, ZMQ_DONTWAIT) < 0)
		return -zmq_errno();
	m->pending = what;
	m->sent_at = now;
	return 0;
}

int hub_member_tick(hub_member *m, double now)
{
	if (m->pending != HUB_POLL_NONE || now < m->next_at)
		return 0;
	m->cycle_at = now;
	return send_cmd(m, "streams", HUB_POLL_STREAMS, now);
}

int hub_member_down(hub_member *m, double now, int poll_ms, hub_member_end_fn end_fn, void *arg)
{
	zmq_close(m->req);
	m->req = req_open(m);
	m->pending = HUB_POLL_NONE;
	m->next_at = now + poll_ms / 1000.0;
	if (m->state == HUB_MEMBER_DOWN)
		return 0;
	int was_up = m->state == HUB_MEMBER_UP;
	m->state = HUB_MEMBER_DOWN;
	for (size_t i = 0; i < m->n_streams; i++)
		if (m->streams[i].live && end_fn)
			end_fn(arg, m, m->streams[i].name);
	forget_streams(m);
	json_decref(m->status);
	m->status = NULL;
	return was_up;
}

/* A `streams` reply: the table as described in the file's head. */
static int apply_streams(hub_member *m, json_t *root, double now)
{
	json_t *arr = json_object_get(root, "streams");
	if (!json_is_array(arr))
		return -EINVAL;
	unsigned char *seen = calloc(m->n_streams + json_array_size(arr) + 1, 1);
	if (!seen)
		return -ENOMEM;
	size_t i;
	json_t *e;
	json_array_foreach(arr, i, e) {
		const char *name = json_string_value(json_object_get(e, "stream"));
		if (!json_is_object(e) || !name || strlen(name) >= PROTO_STREAM_NAME_MAX ||
		    !proto_stream_name_ok(name))
			continue;
		hub_stream *s = entry(m, name);
		if (!s)
			continue;
		seen[s - m->streams] = 1;
		if (!s->live && s->ended_at > m->cycle_at)
			continue; /* ended after this poll went out: the reply is older than the end */
		if (!s->live) {
			s->live = true;
			s->since = now;
			s->ended_at = 0;
		}
		json_t *info = json_deep_copy(e);
		if (info) {
			json_object_set_new(info, "daemon", json_string(m->conf->name));
			json_decref(s->info);
			s->info = info;
		}
	}
	for (size_t k = m->n_streams; k-- > 0;) {
		hub_stream *s = &m->streams[k];
		if (seen[k])
			continue;
		if (s->live && s->since > m->cycle_at)
			continue; /* started after this poll went out */
		if (s->live || s->ended_at <= m->cycle_at)
			drop_entry(m, k); /* ended by the daemon (its end event came or will) */
	}
	free(seen);
	return 0;
}

int hub_member_on_reply(hub_member *m, double now, int poll_ms)
{
	zmq_msg_t msg;
	zmq_msg_init(&msg);
	if (zmq_msg_recv(&msg, m->req, ZMQ_DONTWAIT) < 0) {
		zmq_msg_close(&msg);
		return 0;
	}
	json_error_t je;
	json_t *root = json_loadb(zmq_msg_data(&msg), zmq_msg_size(&msg), 0, &je);
	zmq_msg_close(&msg);
	hub_member_pending what = m->pending;
	m->pending = HUB_POLL_NONE;
	int r = 0;
	if (!json_is_object(root) || !json_is_true(json_object_get(root, "ok"))) {
		r = -EINVAL;
	} else if (what == HUB_POLL_STREAMS) {
		r = apply_streams(m, root, now);
		if (r == 0) {
			m->polls++;
			if (m->state != HUB_MEMBER_UP) {
				m->state = HUB_MEMBER_UP;
				r = 1;
			}
			int s = send_cmd(m, "status", HUB_POLL_STATUS, now);
			if (s < 0 && r == 0)
				r = s;
		}
	} else if (what == HUB_POLL_STATUS) {
		json_decref(m->status);
		m->status = json_incref(root);
	}
	json_decref(root);
	if (m->pending == HUB_POLL_NONE)
		m->next_at = m->cycle_at + poll_ms / 1000.0;
	return r;
}

int hub_member_on_events(hub_member *m, double now)
{
	int changed = 0;
	for (int k = 0; k < EVENTS_PER_CALL; k++) {
		zmq_msg_t part;
		zmq_msg_init(&part);
		if (zmq_msg_recv(&part, m->sub, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&part);
			break;
		}
		/* [topic, JSON]: keep the last part */
		while (zmq_msg_more(&part)) {
			zmq_msg_close(&part);
			zmq_msg_init(&part);
			if (zmq_msg_recv(&part, m->sub, ZMQ_DONTWAIT) < 0)
				break;
		}
		json_t *ev = json_loadb(zmq_msg_data(&part), zmq_msg_size(&part), 0, NULL);
		zmq_msg_close(&part);
		const char *kind = json_string_value(json_object_get(ev, "kind"));
		const char *name = json_string_value(json_object_get(ev, "stream"));
		if (kind && name && strlen(name) < PROTO_STREAM_NAME_MAX && proto_stream_name_ok(name) &&
		    m->state == HUB_MEMBER_UP) {
			if (strcmp(kind, "start") == 0) {
				hub_stream *s = entry(m, name);
				if (s && !s->live) {
					s->live = true;
					s->since = now;
					s->ended_at = 0;
					changed++;
				}
			} else if (strcmp(kind, "end") == 0) {
				hub_stream *s = hub_member_find(m, name);
				if (s && s->live) {
					s->live = false;
					s->ended_at = now;
					json_decref(s->info);
					s->info = NULL;
					changed++;
				}
			}
		}
		json_decref(ev);
	}
	return changed;
}

char *hub_member_call(hub_member *m, const char *req, size_t len, int timeout_ms, char *err,
		      size_t errlen)
{
	if (!m->fwd && !(m->fwd = req_open(m))) {
		snprintf(err, errlen, "cannot open a socket to %s: %s", m->conf->control,
			 zmq_strerror(zmq_errno()));
		return NULL;
	}
	if (zmq_send(m->fwd, req, len, ZMQ_DONTWAIT) < 0) {
		snprintf(err, errlen, "cannot send to %s: %s", m->conf->control,
			 zmq_strerror(zmq_errno()));
		zmq_close(m->fwd);
		m->fwd = NULL;
		return NULL;
	}
	zmq_pollitem_t it = { m->fwd, 0, ZMQ_POLLIN, 0 };
	int r;
	do
		r = zmq_poll(&it, 1, timeout_ms);
	while (r < 0 && zmq_errno() == EINTR);
	zmq_msg_t msg;
	zmq_msg_init(&msg);
	if (r <= 0 || zmq_msg_recv(&msg, m->fwd, ZMQ_DONTWAIT) < 0) {
		zmq_msg_close(&msg);
		snprintf(err, errlen, "daemon '%s': no reply within %d ms", m->conf->name, timeout_ms);
		zmq_close(m->fwd);
		m->fwd = NULL;
		return NULL;
	}
	size_t n = zmq_msg_size(&msg);
	char *out = malloc(n + 1);
	if (out) {
		memcpy(out, zmq_msg_data(&msg), n);
		out[n] = 0;
	} else {
		snprintf(err, errlen, "out of memory");
	}
	zmq_msg_close(&msg);
	return out;
}
