/* daemon/server_ctl.c — control requests (REP), subscription bookkeeping (XPUB notices), spectrum
 * wishes and the `stats` message. Requests about one stream's engine go to its worker and the
 * reply comes back through the output queue; until then the control socket is not read (REP
 * allows one request at a time anyway).
 */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "daemon/log.h"
#include "daemon/security.h"
#include "daemon/server_priv.h"
#include "daemon/zsend.h"
#include "proto/ctlreq.h"
#include "proto/msg.h"

void server_ctl_reply(server *sv, const char *json, size_t len)
{
	zmq_send(sv->ctl, json, len, 0);
	sv->ctl_waiting = 0;
}

static void reply_json(server *sv, json_t *rep)
{
	char *txt = rep ? json_dumps(rep, JSON_COMPACT) : NULL;
	if (txt)
		server_ctl_reply(sv, txt, strlen(txt));
	else
		server_ctl_reply(sv, "{\"ok\":false,\"error\":\"out of memory\"}", 36);
	free(txt);
	json_decref(rep);
}

static void reply_error(server *sv, const char *what)
{
	reply_json(sv, json_pack("{s:b,s:s}", "ok", 0, "error", what));
}

static json_t *stream_json(dstream *s)
{
	json_t *mk = json_array(), *sp = json_array();
	for (size_t i = 0; i < s->n_markers; i++) {
		json_array_append_new(mk, json_string(s->markers[i]));
		if (s->want && s->want[i])
			json_array_append_new(sp, json_string(s->markers[i]));
	}
	return json_pack("{s:s,s:f,s:I,s:o,s:o,s:I,s:I,s:I,s:I,s:I,s:i}", "stream", s->name, "rate", s->rate,
			 "n_markers", (json_int_t)s->n_markers, "markers", mk, "spectrum", sp, "frames_in",
			 (json_int_t)atomic_load(&s->frames_in), "frames_out",
			 (json_int_t)atomic_load(&s->frames_out), "rejected",
			 (json_int_t)atomic_load(&s->rejected), "filled", (json_int_t)atomic_load(&s->filled),
			 "missing_seq", (json_int_t)atomic_load(&s->missing_seq), "worker", s->worker);
}

void server_ctl_request(server *sv)
{
	zmq_msg_t m;
	zmq_msg_init(&m);
	if (zmq_msg_recv(&m, sv->ctl, ZMQ_DONTWAIT) < 0) {
		zmq_msg_close(&m);
		return;
	}
	while (zmq_msg_more(&m)) { /* a REP request is one part; drain extras */
		zmq_msg_close(&m);
		zmq_msg_init(&m);
		zmq_msg_recv(&m, sv->ctl, 0);
	}
	char err[300];
	proto_ctl_req r;
	json_t *req = proto_ctl_request_parse(zmq_msg_data(&m), zmq_msg_size(&m), &r, err, sizeof(err));
	/* the sender's role (security.c): a read key's config set / reset is answered with a refusal */
	if (req && daemon_security_ctl_check(sv->sec, &m, req, err, sizeof(err)) < 0) {
		json_decref(req);
		req = NULL;
	}
	zmq_msg_close(&m);
	if (!req) {
		reply_error(sv, err);
		return;
	}
	if (r.cmd == PROTO_CTL_STATUS) {
		size_t open = 0;
		for (size_t i = 0; i < sv->n_streams; i++)
			open += !sv->streams[i]->closing;
		json_t *ing = json_array();
		for (size_t i = 0; i < sv->cfg->cfg.n_ingest; i++)
			json_array_append_new(ing, json_string(sv->cfg->cfg.ingest[i]));
		reply_json(sv, json_pack("{s:b,s:s,s:f,s:I,s:i,s:o,s:s,s:s,s:I,s:I,s:s?}", "ok", 1, "version",
					 MOCAPD_VERSION, "uptime_s", daemon_now() - sv->started, "streams",
					 (json_int_t)open, "workers", sv->n_workers, "ingest", ing, "publish",
					 sv->cfg->cfg.publish, "control", sv->cfg->cfg.control, "published",
					 (json_int_t)sv->published, "rejected_unrouted",
					 (json_int_t)sv->rejected_unrouted, "config", sv->opts->config_path));
		json_decref(req);
		return;
	}
	if (r.cmd == PROTO_CTL_STREAMS) {
		json_t *arr = json_array();
		for (size_t i = 0; i < sv->n_streams; i++)
			if (!sv->streams[i]->closing)
				json_array_append_new(arr, stream_json(sv->streams[i]));
		reply_json(sv, json_pack("{s:b,s:o}", "ok", 1, "streams", arr));
		json_decref(req);
		return;
	}
	if (r.cmd == PROTO_CTL_CONFIG_ALL) {
		proto_jsonw_reset(sv->buf);
		proto_config_dump(&sv->cfg->cfg, sv->buf);
		json_t *c = json_loadb(sv->buf->data, sv->buf->len, 0, NULL);
		reply_json(sv, json_pack("{s:b,s:o}", "ok", 1, "config", c ? c : json_null()));
		json_decref(req);
		return;
	}
	{ /* a per-stream command: the stream's worker answers */
		dstream *s = server_find(sv, r.stream);
		if (!s) {
			snprintf(err, sizeof(err), "stream: no stream '%.100s'", r.stream);
			json_decref(req);
			reply_error(sv, err);
			return;
		}
		witem *it = calloc(1, sizeof(*it));
		if (!it) {
			json_decref(req);
			reply_error(sv, "out of memory");
			return;
		}
		it->kind = W_CTL;
		it->s = s;
		it->t_ingest = daemon_now();
		it->ctl = req;
		sv->ctl_waiting = 1;
		if (server_send_item(sv, s->worker, it) < 0)
			reply_error(sv, "internal: worker queue");
	}
}

/* ---- subscriptions ---- */

static int topic_wanted(server *sv, const char *topic)
{
	size_t tl = strlen(topic);
	for (size_t i = 0; i < sv->n_subtab; i++)
		if (sv->subs_tab[i].count && sv->subs_tab[i].len <= tl &&
		    memcmp(sv->subs_tab[i].prefix, topic, sv->subs_tab[i].len) == 0)
			return 1;
	return 0;
}

void server_spectrum_refresh(server *sv, dstream *only)
{
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		if (s->closing || (only && s != only) || !s->want)
			continue;
		unsigned char *want = calloc(s->n_markers ? s->n_markers : 1, 1);
		if (!want)
			continue;
		int changed = only != NULL;
		for (size_t m = 0; m < s->n_markers; m++) {
			char topic[PROTO_TOPIC_MAX];
			proto_topic(topic, sizeof(topic), PROTO_TOPIC_SPECTRUM, s->name, s->markers[m]);
			want[m] = (unsigned char)topic_wanted(sv, topic);
			if (want[m] != s->want[m])
				changed = 1;
		}
		if (!changed) {
			free(want);
			continue;
		}
		memcpy(s->want, want, s->n_markers);
		witem *it = calloc(1, sizeof(*it));
		if (!it) {
			free(want);
			continue;
		}
		it->kind = W_SPECTRUM;
		it->s = s;
		it->want = want;
		server_send_item(sv, s->worker, it);
	}
}

void server_sub_message(server *sv, const unsigned char *data, size_t len)
{
	if (len < 1 || (data[0] != 0 && data[0] != 1))
		return; /* not a subscription notice */
	int sub = data[0] == 1;
	const char *p = (const char *)data + 1;
	size_t pl = len - 1;
	size_t i = 0;
	while (i < sv->n_subtab && !(sv->subs_tab[i].len == pl && memcmp(sv->subs_tab[i].prefix, p, pl) == 0))
		i++;
	if (i == sv->n_subtab) {
		if (!sub)
			return;
		if (sv->n_subtab == SERVER_SUBS_MAX) {
			daemon_log(LOG_WARNING, "more than %d distinct subscriptions: not tracked", SERVER_SUBS_MAX);
			return;
		}
		char *cp = malloc(pl + 1);
		if (!cp)
			return;
		memcpy(cp, p, pl);
		cp[pl] = 0;
		sv->subs_tab[i] = (sub_entry){ cp, pl, 0 };
		sv->n_subtab++;
	}
	if (sub) {
		sv->subs_tab[i].count++;
		/* A new subscriber gets stream.<s> of every stream its prefix covers, at once. */
		for (size_t k = 0; k < sv->n_streams; k++) {
			dstream *s = sv->streams[k];
			char topic[PROTO_TOPIC_MAX];
			proto_topic(topic, sizeof(topic), PROTO_TOPIC_STREAM, s->name, NULL);
			if (s->closing || pl > strlen(topic) || memcmp(p, topic, pl) != 0)
				continue;
			witem *it = calloc(1, sizeof(*it));
			if (!it)
				continue;
			it->kind = W_STREAMMSG;
			it->s = s;
			server_send_item(sv, s->worker, it);
		}
	} else if (sv->subs_tab[i].count) {
		sv->subs_tab[i].count--;
	}
	if (sv->subs_tab[i].count == 0) {
		free(sv->subs_tab[i].prefix);
		sv->subs_tab[i] = sv->subs_tab[--sv->n_subtab];
	}
	server_spectrum_refresh(sv, NULL);
}

/* ---- stats ---- */

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double pct(double *v, size_t n, double q)
{
	if (n == 0)
		return NAN;
	size_t k = (size_t)ceil(q * (double)n) - 1;
	if (k >= n)
		k = n - 1;
	return v[k];
}

void server_stats(server *sv, double now)
{
	size_t n = 0;
	proto_stats_stream *st = calloc(sv->n_streams ? sv->n_streams : 1, sizeof(*st));
	double *tmp = malloc(LAT_KEEP * sizeof(double));
	size_t nm = 0;
	for (size_t i = 0; i < sv->n_streams; i++)
		nm += sv->streams[i]->n_markers;
	const char **spec = calloc(nm ? nm : 1, sizeof(char *));
	if (!st || !tmp || !spec) {
		free(st);
		free(tmp);
		free(spec);
		return;
	}
	size_t used = 0;
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		if (s->closing)
			continue;
		memcpy(tmp, s->lat, s->lat_n * sizeof(double));
		qsort(tmp, s->lat_n, sizeof(double), cmp_double);
		st[n] = (proto_stats_stream){
			.stream = s->name,
			.frames_in = atomic_load(&s->frames_in),
			.frames_out = atomic_load(&s->frames_out),
			.settled_out = atomic_load(&s->settled_out),
			.rejected = atomic_load(&s->rejected),
			.filled = atomic_load(&s->filled),
			.dropped = atomic_load(&s->dropped),
			.missing_seq = atomic_load(&s->missing_seq),
			.spikes = atomic_load(&s->spikes),
			.restart_lost = s->restart_lost,
			.spectrum = spec + used,
			.latency_p50_ms = 1e3 * pct(tmp, s->lat_n, 0.50),
			.latency_p99_ms = 1e3 * pct(tmp, s->lat_n, 0.99),
		};
		for (size_t m = 0; s->want && m < s->n_markers; m++)
			if (s->want[m])
				spec[used + st[n].n_spectrum++] = s->markers[m];
		used += st[n].n_spectrum;
		n++;
		s->lat_n = 0;
		s->lat_seen = 0;
	}
	proto_jsonw_reset(sv->buf);
	proto_msg_stats(sv->buf, ++sv->stats_n, now - sv->started, st, n);
	daemon_security_stats(sv->sec, sv->buf);
	if (sv->peers && sv->buf->len && sv->buf->data[sv->buf->len - 1] == '}') {
		/* reopen the finished object for the subscribers' counts (daemon/peers.h) */
		daemon_peers_tick(sv->peers, sv->published + sv->pub_failed + sv->pub_other, now);
		sv->buf->len--;
		sv->buf->comma = true;
		daemon_peers_json(sv->peers, sv->buf, now);
		proto_jsonw_obj_end(sv->buf);
	}
	daemon_zsend2(sv->pub, "stats", 5, sv->buf->data, sv->buf->len);
	sv->pub_other++;
	free(st);
	free(tmp);
	free(spec);
}
