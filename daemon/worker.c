/* daemon/worker.c — engine executors and worker threads (see worker.h). One wstream per stream
 * an executor runs: the engine and its message encoder (proto/streamenc.h: topics and the
 * per-topic counters `n`, shared with mocap-clean).
 */
#include "daemon/worker.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#include "daemon/log.h"
#include "daemon/stream.h"
#include "daemon/zsend.h"
#include "dsp/engine.h"
#include "daemon/recent.h"
#include "daemon/worker_raw.h"
#include "dsp/profile.h"
#include "proto/jsonw.h"
#include "proto/msg.h"
#include "proto/streamenc.h"

struct worker_exec;

typedef struct wstream {
	dstream *s;
	struct worker_exec *x;        /* the executor handling its current item (streams move) */
	dsp_engine *e;
	char units[8];
	proto_streamenc *enc;         /* topics, counters, messages */
	double t_ingest;
	dsp_profile_lever *lever;     /* mean parent distance per marker, for profile's rms_deg */
	cfgref *cfg;                  /* the config the stream was opened with (class table) */
	daemon_recent *recent;        /* the last seconds of raw input, for `suggest` */
	int have_seq;                 /* the last frame taken, whichever thread parsed it */
	uint64_t last_seq;
} wstream;

struct worker_exec {
	int index;
	worker_out_fn out;
	void *ud;
	proto_jsonw *buf;
};

typedef worker_exec wctx;

static void send_out(wctx *c, wout_kind kind, dstream *s, double t_ingest, const char *topic,
		     const char *json, size_t len)
{
	wout_meta meta = { kind, s, t_ingest };
	c->out(c->ud, &meta, topic, topic ? strlen(topic) : 0, json, json ? len : 0);
}

static void publish(wctx *c, wstream *ws, const char *topic, wout_kind kind)
{
	if (proto_jsonw_error(c->buf)) {
		daemon_log(LOG_ERR, "stream %s: out of memory encoding %s", ws->s->name, topic);
		atomic_fetch_add(&ws->s->dropped, 1);
		proto_jsonw_reset(c->buf);
		return;
	}
	send_out(c, kind, ws->s, ws->t_ingest, topic, c->buf->data, c->buf->len);
	proto_jsonw_reset(c->buf);
}

static void on_frame(void *ud, const dsp_frame_out *f)
{
	wstream *ws = ud;
	wctx *c = ws->x;
	const char *topic = proto_streamenc_frame(ws->enc, c->buf, f);
	publish(c, ws, topic, f->tier == DSP_TIER_LIVE ? WO_PUBLISH_LIVE : WO_PUBLISH);
}

static void on_bands(void *ud, const dsp_bands_out *b)
{
	wstream *ws = ud;
	wctx *c = ws->x;
	publish(c, ws, proto_streamenc_bands(ws->enc, c->buf, b), WO_PUBLISH);
}

static void on_spectrum(void *ud, const dsp_spectrum_out *sp)
{
	wstream *ws = ud;
	wctx *c = ws->x;
	publish(c, ws, proto_streamenc_spectrum(ws->enc, c->buf, sp), WO_PUBLISH);
}

/* An event of the daemon's own (no marker). */
static void event(wctx *c, wstream *ws, const char *kind, int64_t seq, const char *detail)
{
	publish(c, ws, proto_streamenc_event(ws->enc, c->buf, kind, seq, -1, detail), WO_PUBLISH);
}

static void on_event(void *ud, const dsp_event_out *e)
{
	wstream *ws = ud;
	wctx *c = ws->x;
	const char *detail = e->detail;
	char more[400];
	unsigned long long lost = atomic_load(&ws->s->dropped);
	if (e->kind == DSP_EVENT_END && lost) {
		/* a subscriber that counts by "n" sees the gap; this says why */
		snprintf(more, sizeof(more), "%s; %llu message(s) could not be published (out of "
			 "memory)", detail ? detail : "", lost);
		detail = more;
	}
	publish(c, ws, proto_streamenc_engine_event(ws->enc, c->buf, e, detail), WO_PUBLISH);
}

static void stream_msg(wctx *c, wstream *ws)
{
	const char *topic = proto_streamenc_stream(ws->enc, c->buf, dsp_engine_info_get(ws->e),
						   ws->units);
	publish(c, ws, topic, WO_PUBLISH);
}

static void sync_counters(wstream *ws)
{
	dsp_engine_stats st;
	dsp_engine_stats_get(ws->e, &st);
	atomic_store(&ws->s->frames_in, st.frames_in);
	atomic_store(&ws->s->frames_out, st.frames_out);
	atomic_store(&ws->s->settled_out, st.settled_out);
	atomic_store(&ws->s->filled, st.filled);
	atomic_store(&ws->s->missing_seq, st.missing_seq);
	atomic_store(&ws->s->spikes, st.spikes);
}

static void wstream_free(wstream **p)
{
	if (!*p)
		return;
	dsp_engine_destroy(&(*p)->e);
	dsp_profile_lever_destroy(&(*p)->lever);
	daemon_recent_destroy(&(*p)->recent);
	cfgref_put(&(*p)->cfg);
	proto_streamenc_destroy(&(*p)->enc);
	free(*p);
	*p = NULL;
}

static void do_open(wctx *c, witem *it)
{
	dstream *s = it->s;
	wstream *ws = calloc(1, sizeof(*ws));
	if (!ws || !(ws->enc = proto_streamenc_create(s->name, s->n_markers,
						      (const char *const *)s->markers, false))) {
		free(ws);
		send_out(c, WO_OPEN_FAILED, s, it->t_ingest, NULL, NULL, 0);
		return;
	}
	ws->s = s;
	ws->t_ingest = it->t_ingest;
	snprintf(ws->units, sizeof(ws->units), "mm");
	dsp_engine_sink sink = { ws, on_frame, on_bands, on_spectrum, on_event };
	char err[512] = "";
	ws->x = c;
	ws->e = dsp_engine_create(it->desc->rate, it->desc->n_markers,
				  (const char *const *)it->desc->markers,
				  (const char *const *)it->desc->classes, &it->cfg->cfg.engine, &sink, err,
				  sizeof(err));
	if (!ws->e) {
		char d[600];
		snprintf(d, sizeof(d), "stream message rejected: %s", err);
		event(c, ws, "rejected", -1, d);
		daemon_log(LOG_WARNING, "stream %s: %s", s->name, d);
		wstream_free(&ws);
		atomic_fetch_add(&s->rejected, 1);
		send_out(c, WO_OPEN_FAILED, s, it->t_ingest, NULL, NULL, 0);
		return;
	}
	const dsp_engine_info *in = dsp_engine_info_get(ws->e);
	int has_parents = 0;
	for (size_t m = 0; it->desc->parents && m < in->n_markers; m++)
		has_parents |= it->desc->parents[m] >= 0;
	ws->lever = dsp_profile_lever_create(in->n_markers, has_parents ? it->desc->parents : NULL,
					     in->classes);
	ws->cfg = cfgref_get(it->cfg);
	ws->recent = daemon_recent_create(in->n_markers, in->rate);
	s->wpriv = ws;
	stream_msg(c, ws);
}

static json_t *ctl_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static json_t *ctl_error(const char *fmt, ...)
{
	char b[300];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(b, sizeof(b), fmt, ap);
	va_end(ap);
	return json_pack("{s:b,s:s}", "ok", 0, "error", b);
}

/* Region-2 profile: per marker (the engine's mean region-2 RMS) and per class, converted to an
 * angle by the small-angle rule with the mean distance to the parent marker (dsp/profile.h). */
static json_t *profile_reply(wstream *ws)
{
	const dsp_engine_info *in = dsp_engine_info_get(ws->e);
	size_t n = in->n_markers, k = 0;
	double *r2 = calloc(n, sizeof(double)), *lev = calloc(n, sizeof(double));
	dsp_profile_entry *pe = calloc(DSP_CLASS_MAX, sizeof(*pe));
	json_t *arr = json_array(), *cls = json_object();
	if (!r2 || !lev || !pe || !arr || !cls) {
		free(r2);
		free(lev);
		free(pe);
		json_decref(arr);
		json_decref(cls);
		return ctl_error("%s", "out of memory");
	}
	dsp_engine_profile(ws->e, r2);
	if (ws->lever)
		dsp_profile_lever_get(ws->lever, lev);
	else
		for (size_t m = 0; m < n; m++)
			lev[m] = NAN;
	for (size_t m = 0; m < n; m++)
		json_array_append_new(arr, json_pack("{s:s,s:s,s:f,s:o,s:o}", "marker", in->markers[m],
						     "class", in->classes[m], "cutoff_hz", in->cutoff_hz[m],
						     "region2_rms_mm", isnan(r2[m]) ? json_null() : json_real(r2[m]),
						     "lever_mm", isfinite(lev[m]) ? json_real(lev[m]) : json_null()));
	if (dsp_profile_compute(&ws->cfg->cfg.engine.classes, in->noise_floor_hz, n, in->classes,
				in->cutoff_hz, r2, lev, pe, DSP_CLASS_MAX, &k) == 0)
		for (size_t i = 0; i < k; i++)
			json_object_set_new(cls, pe[i].cls,
					    json_pack("{s:[f,f],s:o,s:o,s:o,s:f,s:I}", "band_hz", pe[i].band_lo_hz,
						      pe[i].band_hi_hz, "rms_mm",
						      isfinite(pe[i].rms_mm) ? json_real(pe[i].rms_mm) : json_null(),
						      "rms_deg",
						      isfinite(pe[i].rms_deg) ? json_real(pe[i].rms_deg) : json_null(),
						      "lever_mm",
						      isfinite(pe[i].lever_mm) ? json_real(pe[i].lever_mm) : json_null(),
						      "seed_deg", pe[i].seed_deg, "markers", (json_int_t)pe[i].n_markers));
	free(r2);
	free(lev);
	free(pe);
	return json_pack("{s:b,s:s,s:[f,f],s:o,s:o}", "ok", 1, "stream", ws->s->name, "band_hz", 0.0,
			 in->noise_floor_hz, "markers", arr, "classes", cls);
}

/* Residual-analysis cut-offs over the last window of raw input (daemon/recent.h). */
static json_t *suggest_reply(wctx *c, wstream *ws)
{
	char err[400] = "";
	if (!ws->recent)
		return ctl_error("%s", "suggest: out of memory for this stream's window");
	proto_jsonw_reset(c->buf);
	int r = daemon_recent_suggest(ws->recent, ws->s->name, dsp_engine_info_get(ws->e),
				      &ws->cfg->cfg.engine, c->buf, err, sizeof(err));
	json_t *rep = r == 0 ? json_loadb(c->buf->data, c->buf->len, 0, NULL) : NULL;
	proto_jsonw_reset(c->buf);
	if (!rep)
		return ctl_error("suggest: %s", err[0] ? err : "out of memory");
	json_object_set_new(rep, "ok", json_true());
	return rep;
}

static json_t *do_ctl(wctx *c, wstream *ws, json_t *req)
{
	const char *cmd = json_string_value(json_object_get(req, "cmd"));
	const dsp_engine_info *in = dsp_engine_info_get(ws->e);
	if (strcmp(cmd, "reset") == 0) {
		dsp_engine_reset(ws->e);
		sync_counters(ws);
		return json_pack("{s:b,s:s}", "ok", 1, "stream", ws->s->name);
	}
	if (strcmp(cmd, "profile") == 0)
		return profile_reply(ws);
	if (strcmp(cmd, "suggest") == 0)
		return suggest_reply(c, ws);
	/* config get / set on one marker */
	const char *marker = json_string_value(json_object_get(req, "marker"));
	size_t m = 0;
	if (!marker)
		return ctl_error("%s", "marker: missing");
	while (m < in->n_markers && strcmp(in->markers[m], marker) != 0)
		m++;
	if (m == in->n_markers)
		return ctl_error("marker: no marker '%s' in this stream", marker);
	json_t *jc = json_object_get(req, "cutoff_hz");
	json_t *jk = json_object_get(req, "class");
	if (jc || jk) {
		double fc = jc ? json_number_value(jc) : 0;
		if (jc && (!json_is_number(jc) || !(fc > 0)))
			return ctl_error("%s", "cutoff_hz: must be a number > 0");
		if (jk && !json_is_string(jk))
			return ctl_error("%s", "class: must be a string");
		int r = dsp_engine_set_marker(ws->e, m, jk ? json_string_value(jk) : NULL, fc);
		if (r == -ENOENT)
			return ctl_error("class: unknown class '%s'", json_string_value(jk));
		if (r < 0)
			return ctl_error("%s", "cutoff_hz: must be above 0, below half the rate and not above the noise floor");
		stream_msg(c, ws);
	}
	return json_pack("{s:b,s:s,s:s,s:s,s:f,s:f}", "ok", 1, "stream", ws->s->name, "marker",
			 in->markers[m], "class", in->classes[m], "cutoff_hz", in->cutoff_hz[m],
			 "delay_s", in->delay_s[m]);
}

/* A frame refused here: counted and said, as the I/O thread's server_reject does. */
static void reject(wctx *c, wstream *ws, const char *reason)
{
	atomic_fetch_add(&ws->s->rejected, 1);
	daemon_log(LOG_DEBUG, "rejected (%s): %s", ws->s->name, reason);
	event(c, ws, "rejected", -1, reason);
}

/* A parsed frame: its seq must follow the last one taken (the I/O thread checks it too for a
 * small stream; a big one's frames may come parsed here, so this is where its order is kept). */
static void do_frame(wctx *c, wstream *ws, witem *it)
{
	dstream *s = ws->s;
	if (ws->have_seq && it->seq <= ws->last_seq) {
		char reason[96];
		snprintf(reason, sizeof(reason), "seq: %llu is not after the previous frame's %llu",
			 (unsigned long long)it->seq, (unsigned long long)ws->last_seq);
		reject(c, ws, reason);
		return;
	}
	ws->have_seq = 1;
	ws->last_seq = it->seq;
	if (ws->lever)
		dsp_profile_lever_push(ws->lever, it->pos);
	if (dsp_engine_push(ws->e, it->seq, it->t, it->pos) < 0) {
		atomic_fetch_add(&s->rejected, 1);
		event(c, ws, "rejected", (int64_t)it->seq, "seq: not after the previous frame");
	} else if (ws->recent) {
		daemon_recent_push(ws->recent, it->seq, it->pos);
	}
	sync_counters(ws);
}

void worker_exec_handle(worker_exec *c, witem *it)
{
	dstream *s = it->s;
	wstream *ws = s ? s->wpriv : NULL;
	if (ws) {
		ws->x = c;
		ws->t_ingest = it->t_ingest;
	}
	switch (it->kind) {
	case W_OPEN:
		do_open(c, it);
		break;
	case W_FRAME:
		if (ws)
			do_frame(c, ws, it);
		break;
	case W_RAW:
		if (ws) {
			char reason[512];
			if (worker_raw_parse(s, it, reason, sizeof(reason)) < 0)
				reject(c, ws, reason);
			else
				do_frame(c, ws, it);
		}
		break;
	case W_END:
		if (ws) {
			if (it->detail[0])
				event(c, ws, it->why[0] ? it->why : "notice", -1, it->detail);
			dsp_engine_finish(ws->e);
			sync_counters(ws);
			wstream_free(&ws);
			s->wpriv = NULL;
		}
		send_out(c, WO_CLOSED, s, it->t_ingest, NULL, NULL, 0);
		break;
	case W_REJECT:
		if (ws && strcmp(it->why, "restart") == 0)
			publish(c, ws, proto_streamenc_event_restart(ws->enc, c->buf, it->lost_after,
								     it->seq, it->detail), WO_PUBLISH);
		else if (ws)
			event(c, ws, "rejected", -1, it->detail);
		break;
	case W_STREAMMSG:
		if (ws)
			stream_msg(c, ws);
		break;
	case W_SPECTRUM:
		if (ws)
			for (size_t m = 0; m < s->n_markers; m++)
				dsp_engine_want_spectrum(ws->e, m, it->want[m] != 0);
		break;
	case W_CTL: {
		json_t *rep = ws ? do_ctl(c, ws, it->ctl)
				 : json_pack("{s:b,s:s}", "ok", 0, "error", "stream: not running");
		char *txt = rep ? json_dumps(rep, JSON_COMPACT) : NULL;
		send_out(c, WO_CTL_REPLY, s, it->t_ingest, NULL, txt ? txt : "{\"ok\":false}",
			 txt ? strlen(txt) : 11);
		free(txt);
		json_decref(rep);
		break;
	}
	case W_RELEASE:
		send_out(c, WO_RELEASED, s, it->t_ingest, NULL, NULL, 0);
		break;
	case W_QUIT:
		break;
	}
}

worker_exec *worker_exec_create(int index, worker_out_fn out, void *ud)
{
	worker_exec *x = calloc(1, sizeof(*x));
	if (!x)
		return NULL;
	x->index = index;
	x->out = out;
	x->ud = ud;
	x->buf = proto_jsonw_create(1 << 16);
	if (!x->buf) {
		free(x);
		return NULL;
	}
	return x;
}

void worker_exec_destroy(worker_exec **x)
{
	if (!x || !*x)
		return;
	proto_jsonw_destroy(&(*x)->buf);
	free(*x);
	*x = NULL;
}

typedef struct wthread {
	worker *w;
	void *in, *out;
} wthread;

/* A worker thread's output: three parts on its PUSH socket to the I/O thread. */
static void thread_out(void *ud, const wout_meta *meta, const char *topic, size_t topic_len,
		       const char *json, size_t len)
{
	wthread *t = ud;
	const daemon_part parts[3] = { { topic ? topic : "", topic_len }, { json ? json : "", len },
				       { meta, sizeof(*meta) } };
	if (daemon_zsend(t->out, parts, 3, 0) < 0)
		daemon_log(LOG_ERR, "worker %d: internal send failed: %s", t->w->index,
			   zmq_strerror(zmq_errno()));
}

static void *worker_main(void *arg)
{
	worker *w = arg;
	wthread t = { .w = w };
	char ep[64];
	char name[16]; /* "mocapd-w0" in top -H, perf and /proc/PID/task/TID/comm */
	snprintf(name, sizeof(name), "mocapd-w%d", w->index);
	pthread_setname_np(pthread_self(), name);
	t.in = zmq_socket(w->ctx, ZMQ_PULL);
	t.out = zmq_socket(w->ctx, ZMQ_PUSH);
	worker_exec *x = worker_exec_create(w->index, thread_out, &t);
	int hwm = 0; /* the I/O thread always drains outputs: never drop them */
	zmq_setsockopt(t.out, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	snprintf(ep, sizeof(ep), "inproc://mocapd-work-%d", w->index);
	if (!t.in || !t.out || !x || zmq_connect(t.in, ep) < 0 ||
	    zmq_connect(t.out, "inproc://mocapd-out") < 0) {
		daemon_log(LOG_CRIT, "worker %d: cannot start: %s", w->index, zmq_strerror(zmq_errno()));
		worker_exec_destroy(&x);
		if (t.in)
			zmq_close(t.in);
		if (t.out)
			zmq_close(t.out);
		return NULL;
	}
	for (;;) {
		witem *it = NULL;
		int r = zmq_recv(t.in, &it, sizeof(it), 0);
		if (r < 0) {
			if (zmq_errno() == EINTR)
				continue;
			break;
		}
		if (r != sizeof(it) || !it)
			continue;
		int quit = it->kind == W_QUIT;
		worker_exec_handle(x, it);
		witem_free(&it);
		if (quit)
			break;
	}
	send_out(x, WO_QUIT, NULL, 0, NULL, NULL, 0);
	worker_exec_destroy(&x);
	int linger = 1000;
	zmq_setsockopt(t.out, ZMQ_LINGER, &linger, sizeof(linger));
	zmq_close(t.in);
	zmq_close(t.out);
	return NULL;
}

int worker_start(worker *w, void *ctx, int index)
{
	w->ctx = ctx;
	w->index = index;
	int r = pthread_create(&w->thread, NULL, worker_main, w);
	if (r)
		return -r;
	w->started = 1;
	return 0;
}

void worker_join(worker *w)
{
	if (w->started)
		pthread_join(w->thread, NULL);
	w->started = 0;
}
