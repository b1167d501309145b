/* hub/hub_ctl.c — the hub's control endpoint (REP), PROTOCOL.md "Several daemons": `status` and
 * `streams` merged from the daemons' last poll replies (at most poll_ms old), per-stream requests
 * (`config`, `reset`, `profile`, `suggest` with "stream") passed verbatim to the daemon that owns
 * the stream and its reply passed back verbatim. Also the hub's routing rule (hub_owner). */
#include <errno.h>
#include <jansson.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <zmq.h>

#include "config.h"
#include "hub/hub_log.h"
#include "hub/hub_priv.h"

double hub_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

hub_member *hub_owner(hub *h, const char *name)
{
	hub_member *best = NULL;
	double since = 0;
	for (size_t i = 0; i < h->n_members; i++) {
		hub_member *m = &h->members[i];
		hub_stream *s = m->state == HUB_MEMBER_UP ? hub_member_find(m, name) : NULL;
		if (s && s->live && (!best || s->since < since)) {
			best = m;
			since = s->since;
		}
	}
	return best;
}

static void reply_text(hub *h, const char *text, size_t len)
{
	if (zmq_send(h->ctl, text, len, 0) < 0)
		hub_log(LOG_WARNING, "control: cannot reply: %s", zmq_strerror(zmq_errno()));
}

static void reply_json(hub *h, json_t *j)
{
	char *text = j ? json_dumps(j, JSON_COMPACT) : NULL;
	json_decref(j);
	if (!text) {
		static const char oom[] = "{\"ok\":false,\"error\":\"out of memory\"}";
		reply_text(h, oom, sizeof(oom) - 1);
		return;
	}
	reply_text(h, text, strlen(text));
	free(text);
}

static void reply_error(hub *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void reply_error(hub *h, const char *fmt, ...)
{
	char e[600];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e, sizeof(e), fmt, ap);
	va_end(ap);
	h->ctl_errors++;
	reply_json(h, json_pack("{s:b,s:s}", "ok", 0, "error", e));
}

static json_int_t sum_field(hub *h, const char *key)
{
	json_int_t sum = 0;
	for (size_t i = 0; i < h->n_members; i++)
		sum += json_integer_value(json_object_get(h->members[i].status, key));
	return sum;
}

static const char *state_name(hub_member_state s)
{
	return s == HUB_MEMBER_UP ? "up" : s == HUB_MEMBER_DOWN ? "down" : "unknown";
}

static void do_status(hub *h)
{
	json_t *daemons = json_array();
	json_t *conflicts = json_array();
	size_t live = 0, up = 0;
	for (size_t i = 0; i < h->n_members; i++) {
		hub_member *m = &h->members[i];
		size_t n = 0;
		for (size_t k = 0; k < m->n_streams; k++)
			n += m->streams[k].live;
		live += n;
		up += m->state == HUB_MEMBER_UP;
		json_t *d = json_pack("{s:s,s:s,s:s,s:s,s:I,s:I,s:I}", "name", m->conf->name, "publish",
				      m->conf->publish, "control", m->conf->control, "state",
				      state_name(m->state), "streams", (json_int_t)n, "polls",
				      (json_int_t)m->polls, "timeouts", (json_int_t)m->timeouts);
		if (d && m->status)
			json_object_set(d, "status", m->status);
		json_array_append_new(daemons, d);
	}
	for (size_t i = 0; i < h->n_conflicts; i++)
		json_array_append_new(conflicts, json_string(h->conflicts[i].name));
	json_t *r = json_pack("{s:b,s:b,s:s,s:f,s:I,s:I,s:I,s:s,s:s,s:I,s:I,s:o,s:o,s:I,s:I,s:s?}",
			      "ok", 1, "hub", 1, "version", MOCAPD_VERSION, "uptime_s",
			      hub_now() - h->t0, "streams", (json_int_t)live, "daemons_up",
			      (json_int_t)up, "daemons_total", (json_int_t)h->n_members, "publish",
			      h->conf->publish, "control", h->conf->control, "published",
			      sum_field(h, "published"), "rejected_unrouted",
			      sum_field(h, "rejected_unrouted"), "daemons", daemons, "conflicts",
			      conflicts, "hub_events", (json_int_t)h->events, "routed",
			      (json_int_t)h->ctl_routed, "config", h->config_path);
	if (r && h->sec.nc) { /* as mocapd's stats: refusals by reason */
		uint64_t c[ZAP_REASONS];
		net_curve_counts(h->sec.nc, c);
		json_t *ref = json_object();
		for (int k = 0; k < ZAP_REASONS; k++)
			json_object_set_new(ref, net_zap_reason_name((zap_reason)k),
					    json_integer((json_int_t)c[k]));
		json_object_set_new(r, "refused", ref);
	}
	reply_json(h, r);
}

static void do_streams(hub *h)
{
	json_t *arr = json_array();
	for (size_t i = 0; i < h->n_members; i++) {
		hub_member *m = &h->members[i];
		if (m->state != HUB_MEMBER_UP)
			continue;
		for (size_t k = 0; k < m->n_streams; k++) {
			hub_stream *s = &m->streams[k];
			if (!s->live)
				continue;
			/* a stream its start event announced, not yet in a poll reply: name and daemon */
			json_t *e = s->info ? json_incref(s->info)
					    : json_pack("{s:s,s:s}", "stream", s->name, "daemon",
							m->conf->name);
			json_array_append_new(arr, e);
		}
	}
	reply_json(h, json_pack("{s:b,s:o}", "ok", 1, "streams", arr));
}

static void route(hub *h, const char *cmd, json_t *req, const char *text, size_t len)
{
	json_t *st = json_object_get(req, "stream");
	if (!st) {
		reply_error(h, "stream: mocap-hub passes '%s' to the daemon of one stream: name it "
			    "(\"stream\":...), or ask a daemon's own control endpoint", cmd);
		return;
	}
	const char *name = json_string_value(st);
	if (!name) {
		reply_error(h, "stream: expected a string");
		return;
	}
	hub_member *m = hub_owner(h, name);
	if (!m) {
		reply_error(h, "stream: no stream '%.64s'", name);
		return;
	}
	char err[300];
	char *rep = hub_member_call(m, text, len, h->conf->timeout_ms, err, sizeof(err));
	if (!rep) {
		reply_error(h, "%s", err);
		return;
	}
	h->ctl_routed++;
	reply_text(h, rep, strlen(rep));
	free(rep);
}

void hub_ctl_handle(hub *h)
{
	zmq_msg_t msg;
	zmq_msg_init(&msg);
	if (zmq_msg_recv(&msg, h->ctl, ZMQ_DONTWAIT) < 0) {
		zmq_msg_close(&msg);
		return;
	}
	while (zmq_msg_more(&msg)) { /* a REP request is one part; drop any more */
		zmq_msg_close(&msg);
		zmq_msg_init(&msg);
		if (zmq_msg_recv(&msg, h->ctl, ZMQ_DONTWAIT) < 0)
			break;
	}
	h->ctl_requests++;
	size_t len = zmq_msg_size(&msg);
	const char *text = zmq_msg_data(&msg);
	json_error_t je;
	char err[300];
	json_t *req = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
	const char *cmd = json_string_value(json_object_get(req, "cmd"));
	if (!req) {
		reply_error(h, "request: not JSON: %.200s (column %d)", je.text, je.column);
	} else if (!json_is_object(req) || !cmd) {
		reply_error(h, "cmd: missing or not a string (status, streams, config, reset, profile, "
			    "suggest)");
	} else if (net_curve_ctl_check(h->sec.nc, &msg, req, err, sizeof(err)) < 0) {
		reply_error(h, "%s", err); /* the hub enforces its clients' roles before routing */
	} else if (strcmp(cmd, "status") == 0) {
		do_status(h);
	} else if (strcmp(cmd, "streams") == 0) {
		do_streams(h);
	} else if (strcmp(cmd, "config") == 0 || strcmp(cmd, "reset") == 0 ||
		   strcmp(cmd, "profile") == 0 || strcmp(cmd, "suggest") == 0) {
		route(h, cmd, req, text, len);
	} else {
		reply_error(h, "cmd: unknown command '%.60s' (status, streams, config, reset, profile, "
			    "suggest)", cmd);
	}
	json_decref(req);
	zmq_msg_close(&msg);
}
