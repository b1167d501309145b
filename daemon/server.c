/* daemon/server.c — the I/O thread (see server.h): sockets, the poll loop, ingest routing,
 * idle timeouts, signals (signalfd), shutdown; publishing of what engines make is server_out.c.
 * Where streams run: a new stream runs on this thread (WORKER_IO), so its frames are parsed, run
 * through the engine and published without crossing a thread. A big stream (SERVER_OFFLOAD_MARKERS
 * markers or more) opens on the least loaded worker thread instead, so making its engine and
 * running it never holds up the small streams here. When ingest outruns this thread (a full batch
 * of messages was waiting), the streams that had several frames in it and whose input outruns
 * their declared rate move to the least loaded worker thread (ingest and publishing here, engines
 * there, in parallel); a stream paced in real time stays, unless the real-time streams here add up
 * to more than SERVER_IO_LOAD_MAX marker-samples/s. A moved stream whose input is back to real time
 * returns once ingest has been quiet for a second (W_RELEASE: its items wait here until the worker
 * answers WO_RELEASED, so their order holds).
 * Backpressure without loss: an item a worker's queue refuses is kept aside and ingest is not read
 * until it is taken, so feeders' PUSH sockets block instead of anything being dropped; the worker
 * output queue is drained on every turn, so workers never wait on us for long.
 */
#include "daemon/server.h"

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include "config.h"
#include "daemon/log.h"
#include "daemon/notify.h"
#include "daemon/restart.h"
#include "daemon/security.h"
#include "daemon/server_priv.h"
#include "daemon/server_raw.h"
#include "daemon/zsend.h"
#include "formats/units.h"
#include "proto/fastframe.h"
#include "proto/msg.h"

static int bind_sock(void *s, const char *ep, const char *what)
{
	if (zmq_bind(s, ep) < 0) {
		daemon_log(LOG_ERR, "%s: cannot bind %s: %s", what, ep, zmq_strerror(zmq_errno()));
		return -1;
	}
	return 0;
}

static witem *item_new(witem_kind kind, dstream *s, double t)
{
	witem *it = calloc(1, sizeof(*it));
	if (it) {
		it->kind = kind;
		it->s = s;
		it->t_ingest = t;
	}
	return it;
}

void server_publish_event(server *sv, const char *stream, const char *kind, const char *detail)
{
	/* Events about streams that have no worker: counters kept here. */
	char topic[PROTO_TOPIC_MAX];
	proto_topic(topic, sizeof(topic), PROTO_TOPIC_EVENT, stream && *stream ? stream : "_", NULL);
	size_t i = 0;
	while (i < sv->n_evt && strcmp(sv->evt[i].topic, topic) != 0)
		i++;
	if (i == sv->n_evt) {
		if (sv->n_evt == SERVER_EVTOPICS_MAX)
			sv->n_evt = 0; /* forget old ones; counters restart */
		i = sv->n_evt++;
		size_t tl = strlen(topic);
		if (tl >= sizeof(sv->evt[i].topic))
			tl = sizeof(sv->evt[i].topic) - 1;
		memcpy(sv->evt[i].topic, topic, tl);
		sv->evt[i].topic[tl] = 0;
		sv->evt[i].n = 0;
	}
	proto_jsonw_reset(sv->buf);
	proto_msg_event(sv->buf, stream && *stream ? stream : "_", ++sv->evt[i].n, kind, -1, NULL,
			detail);
	daemon_zsend2(sv->pub, topic, strlen(topic), sv->buf->data, sv->buf->len);
	sv->pub_other++;
}

int server_reject(server *sv, const char *stream, const char *detail)
{
	dstream *s = stream && *stream ? server_find(sv, stream) : NULL;
	daemon_log(LOG_DEBUG, "rejected (%s): %s", stream && *stream ? stream : "-", detail);
	if (s) {
		atomic_fetch_add(&s->rejected, 1);
		witem *it = item_new(W_REJECT, s, daemon_now());
		if (!it)
			return -ENOMEM;
		snprintf(it->detail, sizeof(it->detail), "%s", detail);
		return server_send_item(sv, s->worker, it);
	}
	sv->rejected_unrouted++;
	server_publish_event(sv, stream, "rejected", detail);
	return 0;
}

static void stream_free(dstream *s)
{
	if (!s)
		return;
	if (s->markers)
		for (size_t i = 0; i < s->n_markers; i++)
			free(s->markers[i]);
	free(s->markers);
	free(s->want);
	witem_free(&s->end_item);
	while (s->held) {
		witem *it = s->held;
		s->held = it->next;
		witem_free(&it);
	}
	free(s);
}

static void registry_remove(server *sv, dstream *s)
{
	for (size_t i = 0; i < sv->n_streams; i++)
		if (sv->streams[i] == s) {
			memmove(&sv->streams[i], &sv->streams[i + 1],
				(sv->n_streams - i - 1) * sizeof(dstream *));
			sv->n_streams--;
			break;
		}
	stream_free(s);
}

/* The worker thread with the fewest markers: where a stream goes when it leaves the I/O thread. */
static int least_loaded(server *sv)
{
	int best = 0;
	size_t load[SERVER_WORKERS_MAX] = { 0 };
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		if (!s->gone && s->worker != WORKER_IO)
			load[s->worker] += s->n_markers;
	}
	for (int w = 1; w < sv->n_workers; w++)
		if (load[w] < load[best])
			best = w;
	return best;
}

static void end_stream(server *sv, dstream *s, const char *kind, const char *why)
{
	witem *it = s->end_item;
	s->end_item = NULL;
	s->closing = 1;
	if (!it)
		return; /* already ended */
	it->t_ingest = daemon_now();
	if (kind)
		snprintf(it->why, sizeof(it->why), "%s", kind);
	if (why)
		snprintf(it->detail, sizeof(it->detail), "%s", why);
	server_send_item(sv, s->worker, it);
}

static void open_stream(server *sv, const char *name, proto_stream_desc *desc, double now)
{
	dstream *old = server_find(sv, name);
	if (old)
		end_stream(sv, old, "restart", "a new stream message restarts the stream");
	size_t open = 0;
	double load = (double)desc->n_markers * desc->rate; /* engine memory and CPU grow with it */
	for (size_t i = 0; i < sv->n_streams; i++) {
		open += !sv->streams[i]->closing;
		if (!sv->streams[i]->closing)
			load += (double)sv->streams[i]->n_markers * sv->streams[i]->rate;
	}
	if (open < sv->cfg->cfg.max_streams && !(load <= sv->cfg->cfg.max_marker_rate)) {
		char d[240];
		snprintf(d, sizeof(d), "stream: %zu markers at %g Hz would make %g marker-samples/s "
			 "over the open streams, the limit is %g (limits.max_marker_rate)",
			 desc->n_markers, desc->rate, load, sv->cfg->cfg.max_marker_rate);
		server_reject(sv, name, d);
		proto_stream_desc_destroy(&desc);
		return;
	}
	if (open >= sv->cfg->cfg.max_streams) {
		char d[200];
		snprintf(d, sizeof(d), "stream: %zu streams are open, the limit is %zu", open,
			 sv->cfg->cfg.max_streams);
		server_reject(sv, name, d);
		proto_stream_desc_destroy(&desc);
		return;
	}
	/* Everything the stream needs is made in locals first; it joins the registry only when
	 * complete, so an allocation failure leaves the registry and its capacity as they were. */
	dstream *s = calloc(1, sizeof(*s));
	witem *it = s ? item_new(W_OPEN, s, now) : NULL;
	int ok = s && it && (s->end_item = item_new(W_END, s, now)) != NULL;
	if (ok) {
		s->n_markers = desc->n_markers;
		s->markers = calloc(desc->n_markers ? desc->n_markers : 1, sizeof(char *));
		s->want = calloc(desc->n_markers ? desc->n_markers : 1, 1);
		ok = s->markers && s->want;
		for (size_t i = 0; ok && i < desc->n_markers; i++)
			ok = (s->markers[i] = strdup(desc->markers[i])) != NULL;
	}
	if (ok && sv->n_streams == sv->cap_streams) {
		size_t cap = sv->cap_streams * 2 + 8;
		dstream **grown = realloc(sv->streams, cap * sizeof(dstream *));
		ok = grown != NULL;
		if (grown) {
			sv->streams = grown;
			sv->cap_streams = cap;
		}
	}
	if (!ok) {
		daemon_log(LOG_ERR, "stream %s: out of memory", name);
		free(it);
		stream_free(s);
		proto_stream_desc_destroy(&desc);
		server_reject(sv, name, "stream: out of memory in the daemon, the stream is not open");
		return;
	}
	snprintf(s->name, sizeof(s->name), "%s", name);
	s->rate = desc->rate;
	s->scale = desc->scale;
	s->last_input = now;
	s->t_open = now;
	/* small: here until its input outruns this thread (offload); big: on a worker at once */
	s->worker = s->n_markers >= SERVER_OFFLOAD_MARKERS ? least_loaded(sv) : WORKER_IO;
	sv->streams[sv->n_streams++] = s;
	it->desc = desc;
	it->cfg = cfgref_get(sv->cfg);
	daemon_log(LOG_INFO, "stream %s: %zu markers at %g Hz on worker %d", s->name, s->n_markers,
		   s->rate, s->worker);
	server_send_item(sv, s->worker, it);
	server_spectrum_refresh(sv, s);
}

/* A frame for a stream that is not open: rejected, counted, said on event.<name>. */
static void reject_unknown(server *sv, const char *name)
{
	char reason[PROTO_STREAM_NAME_MAX + 64];
	snprintf(reason, sizeof(reason), "stream: unknown stream '%s' (no stream message, or it ended)",
		 name);
	server_reject(sv, name, reason);
}

static int fast_frame(server *sv, const char *data, size_t len, double now)
{
	size_t maxm = sv->cfg->cfg.max_markers;
	if (len > sv->cfg->cfg.max_message_bytes)
		return 0;
	if (sv->scratch_markers < maxm) {
		double *p = realloc(sv->scratch, 3 * maxm * sizeof(double));
		if (!p)
			return 0;
		sv->scratch = p;
		sv->scratch_markers = maxm;
	}
	char name[PROTO_STREAM_NAME_MAX];
	uint64_t seq;
	double t;
	size_t n;
	if (!proto_fastframe_scan(data, len, name, &seq, &t, sv->scratch, maxm, &n))
		return 0;
	dstream *s = server_find(sv, name);
	if (!s) {
		/* what the full decoder would say, without parsing the message again (a peer sending
		 * maximum-size frames to a stream it was refused, bench/overload) */
		reject_unknown(sv, name);
		return 1;
	}
	if (n != s->n_markers ||
	    (!server_worker_checks_seq(s) && s->have_seq && seq <= s->last_seq))
		return 0;
	/* scaled and range-checked before anything about the stream changes: a value that
	 * overflows in mm goes to the full decoder, which rejects it with an event */
	if (fmt_units_to_mm(sv->scratch, 3 * n, s->scale) >= 0)
		return 0;
	if (s->batch != sv->batch) {
		s->batch = sv->batch;
		s->batch_n = 0;
	}
	s->batch_n++;
	witem *it = NULL;
	if (s->worker != WORKER_IO) {
		/* allocate first: on failure the full decoder takes the message, with the stream's
		 * sequence state untouched */
		it = witem_pool_frame(sv->frames, s, now, 3 * n);
		if (!it)
			return 0;
	}
	s->last_input = now;
	if (s->resuming)
		daemon_restart_first_frame(sv, s, seq);
	s->have_seq = 1;
	s->last_seq = seq;
	s->n_accepted++;
	if (!it) {
		/* run here and now: the item and its positions live on this stack frame */
		witem fit = { .kind = W_FRAME, .s = s, .t_ingest = now, .seq = seq, .t = t,
			      .pos = sv->scratch };
		worker_exec_handle(sv->io_exec, &fit);
		return 1;
	}
	memcpy(it->pos, sv->scratch, 3 * n * sizeof(double));
	it->seq = seq;
	it->t = t;
	server_send_item(sv, s->worker, it);
	return 1;
}

static void on_ingest(server *sv, const char *data, size_t len, double now)
{
	if (fast_frame(sv, data, len, now))
		return;
	char reason[512], name[PROTO_STREAM_NAME_MAX] = "";
	proto_ingest_type type;
	json_t *j = proto_ingest_parse(data, len, sv->cfg->cfg.max_message_bytes, &type, name, reason,
				       sizeof(reason));
	if (!j) {
		server_sniff_stream(data, len, name);
		server_reject(sv, name, reason);
		return;
	}
	if (type == PROTO_INGEST_STREAM) {
		proto_stream_desc *desc = proto_stream_desc_decode(j, sv->cfg->cfg.max_markers, reason,
								   sizeof(reason));
		int64_t after = daemon_restart_resume_after(j);
		json_decref(j);
		if (!desc) {
			server_reject(sv, name, reason);
		} else if (after >= 0 && daemon_restart_still_open(sv, name, desc)) {
			proto_stream_desc_destroy(&desc); /* only the connection broke */
		} else {
			open_stream(sv, name, desc, now);
			if (after >= 0)
				daemon_restart_opened(sv, name, (uint64_t)after);
		}
		return;
	}
	dstream *s = server_find(sv, name);
	if (!s) {
		reject_unknown(sv, name);
		json_decref(j);
		return;
	}
	s->last_input = now;
	if (type == PROTO_INGEST_END) {
		json_decref(j);
		end_stream(sv, s, NULL, NULL);
		return;
	}
	witem *it = witem_pool_frame(sv->frames, s, now, 3 * s->n_markers);
	if (!it) {
		json_decref(j);
		daemon_log(LOG_ERR, "stream %s: out of memory", s->name);
		/* the frame is lost: counted (rejected) and said, so its seq gap is explained */
		server_reject(sv, s->name, "frame: out of memory in the daemon, the frame is dropped");
		return;
	}
	int r = proto_ingest_frame_decode(j, s->n_markers, s->scale, &it->seq, &it->t, it->pos, reason,
					  sizeof(reason));
	json_decref(j);
	if (r < 0) {
		witem_free(&it);
		server_reject(sv, s->name, reason);
		return;
	}
	if (!server_worker_checks_seq(s) && s->have_seq && it->seq <= s->last_seq) {
		snprintf(reason, sizeof(reason), "seq: %llu is not after the previous frame's %llu",
			 (unsigned long long)it->seq, (unsigned long long)s->last_seq);
		witem_free(&it);
		server_reject(sv, s->name, reason);
		return;
	}
	if (s->resuming)
		daemon_restart_first_frame(sv, s, it->seq);
	s->have_seq = 1;
	s->last_seq = it->seq;
	s->n_accepted++;
	server_send_item(sv, s->worker, it);
}

/* 1 when s has taken more frames since it opened than its declared rate allows (25 % and two
 * seconds of slack: a stream paced in real time that this thread held up arrives in a burst, but
 * never ahead of its clock). */
static int outruns_rate(const dstream *s, double now)
{
	double el = now - s->t_open;
	return (double)s->n_accepted > 1.25 * s->rate * (el > 0 ? el : 0) + 2.0 * s->rate + SERVER_BATCH;
}

/* Ingest outruns this thread (a full batch was waiting): the streams it runs that had more than
 * one frame in the batch, or a big one with one, move to worker threads, so parsing and
 * publishing (here) and their engines (there) run in parallel -- but only those whose input
 * outruns their declared rate. A stream paced in real time has one frame in a batch or none,
 * unless something else held this thread up (a hostile feeder's big frames, bench/overload): it
 * stays, so its frames never queue behind other streams' in a worker's queue. When the real-time
 * streams here alone add up to more than SERVER_IO_LOAD_MAX, they may move too. */
static void offload(server *sv, double now)
{
	double io_load = 0;
	for (size_t i = 0; i < sv->n_streams; i++) {
		const dstream *s = sv->streams[i];
		if (s->worker == WORKER_IO && !s->closing)
			io_load += (double)s->n_markers * s->rate;
	}
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		if (s->worker != WORKER_IO || s->closing || s->batch != sv->batch ||
		    (s->batch_n < 2 && s->n_markers < SERVER_OFFLOAD_MARKERS))
			continue;
		if (!outruns_rate(s, now) && !(io_load > SERVER_IO_LOAD_MAX))
			continue;
		s->worker = least_loaded(sv);
		io_load -= (double)s->n_markers * s->rate;
		daemon_log(LOG_INFO, "stream %s: ingest backlog, moved to worker %d", s->name, s->worker);
	}
}

/* Read one (possibly multi-part) message at a time, the last part being the payload; up to
 * SERVER_BATCH of them per call. */
static void read_ingest(server *sv, void *sock)
{
	int k = 0;
	sv->batch++;
	for (; k < SERVER_BATCH; k++) {
		zmq_msg_t msg;
		zmq_msg_init(&msg);
		if (zmq_msg_recv(&msg, sock, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&msg);
			break;
		}
		while (zmq_msg_more(&msg)) {
			zmq_msg_close(&msg);
			zmq_msg_init(&msg);
			if (zmq_msg_recv(&msg, sock, 0) < 0)
				break;
		}
		double now = daemon_now();
		if (!server_raw_route(sv, &msg, now))
			on_ingest(sv, zmq_msg_data(&msg), zmq_msg_size(&msg), now);
		zmq_msg_close(&msg);
		int full = 0;
		for (int w = 0; w < sv->n_workers; w++)
			full |= sv->pending[w] != NULL;
		if (full) {
			sv->backlogs++;
			return; /* backpressure: stop reading until the worker catches up */
		}
	}
	if (k == SERVER_BATCH) {
		sv->backlogs++;
		offload(sv, daemon_now());
	}
}

/* Free the streams their workers let go of. */
static void reap(server *sv)
{
	for (size_t i = sv->n_streams; i-- > 0;)
		if (sv->streams[i]->gone)
			registry_remove(sv, sv->streams[i]);
}

static double thread_cpu_s(void)
{
	struct rusage ru;
	if (getrusage(RUSAGE_THREAD, &ru) < 0)
		return 0;
	return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
	       1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* Once a second: a stream on a worker thread whose input no longer outruns real time comes back
 * to the I/O thread (no thread hops for its frames) when ingest had no backlog for a second and
 * this thread was less than half busy. One stream per second at most; a big stream stays where it
 * opened. */
static void rebalance(server *sv, double now)
{
	double cpu = thread_cpu_s(), dt = now - sv->rebalance_t;
	double busy = dt > 0 ? (cpu - sv->rebalance_cpu) / dt : 1.0;
	int quiet = sv->backlogs == sv->rebalance_backlogs && busy < 0.5;
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		uint64_t fin = atomic_load(&s->frames_in);
		double rate = dt > 0 ? (double)(fin - s->frames_prev) / dt : 0;
		s->frames_prev = fin;
		if (!quiet || s->worker == WORKER_IO || s->closing || s->releasing ||
		    s->n_markers >= SERVER_OFFLOAD_MARKERS || rate > 1.25 * s->rate + 2)
			continue;
		witem *it = item_new(W_RELEASE, s, now);
		if (!it)
			continue;
		server_send_item(sv, s->worker, it);
		s->releasing = 1;
		quiet = 0;
		daemon_log(LOG_INFO, "stream %s: back on the I/O thread", s->name);
	}
	sv->rebalance_t = now;
	sv->rebalance_cpu = cpu;
	sv->rebalance_backlogs = sv->backlogs;
}

static int load_config(server *sv, cfgref **out)
{
	cfgref *c = cfgref_new();
	if (!c)
		return -ENOMEM;
	char err[600] = "";
	if (sv->opts->config_path &&
	    proto_config_load_file(&c->cfg, sv->opts->config_path, err, sizeof(err)) < 0) {
		daemon_log(LOG_ERR, "%s", err);
		cfgref_put(&c);
		return -EINVAL;
	}
	if (c->cfg.engine.method == DSP_METHOD_FFT) {
		daemon_log(LOG_ERR, "%s: " DAEMON_FFT_REFUSED, sv->opts->config_path);
		cfgref_put(&c);
		return -EINVAL;
	}
	if (sv->opts->ingest) {
		c->cfg.n_ingest = 1;
		snprintf(c->cfg.ingest[0], PROTO_ENDPOINT_MAX, "%s", sv->opts->ingest);
	}
	if (sv->opts->publish)
		snprintf(c->cfg.publish, PROTO_ENDPOINT_MAX, "%s", sv->opts->publish);
	if (sv->opts->control)
		snprintf(c->cfg.control, PROTO_ENDPOINT_MAX, "%s", sv->opts->control);
	*out = c;
	return 0;
}

static void reload(server *sv)
{
	cfgref *c = NULL;
	if (load_config(sv, &c) < 0) {
		daemon_log(LOG_WARNING, "SIGHUP: config not reloaded, keeping the current one");
		return;
	}
	if (strcmp(c->cfg.publish, sv->cfg->cfg.publish) || strcmp(c->cfg.control, sv->cfg->cfg.control))
		daemon_log(LOG_WARNING, "SIGHUP: endpoint changes need a restart; kept the bound ones");
	if (c->cfg.security != sv->cfg->cfg.security || strcmp(c->cfg.upstream_key, sv->cfg->cfg.upstream_key))
		daemon_log(LOG_WARNING, "SIGHUP: turning security on or off or a new upstream_key needs a "
			   "restart; the keys read at start stay");
	else
		daemon_security_reload(sv->sec, &c->cfg, sv->opts->config_path);
	cfgref_put(&sv->cfg);
	sv->cfg = c;
	daemon_log(LOG_NOTICE, "SIGHUP: config reloaded; new streams use it");
	notify_status("reloaded");
}

static int setup(server *sv)
{
	const proto_config *cfg = &sv->cfg->cfg;
	sv->ctx = zmq_ctx_new();
	if (!sv->ctx)
		return -1;
	/* ZeroMQ's own I/O thread does not preempt the one that hands it a message (SCHED_BATCH: no
	 * wake-up preemption): it runs on the other core, when this one sleeps, or when it yields
	 * after publishing a live frame (server_io_out) */
	zmq_ctx_set(sv->ctx, ZMQ_THREAD_SCHED_POLICY, SCHED_BATCH);
	if (daemon_security_open(sv->ctx, cfg, sv->opts->config_path, &sv->sec) < 0)
		return -1;
	int zero = 0;
	int one = 1;
	int64_t maxmsg = (int64_t)(cfg->max_message_bytes * 4 > (64u << 20) ? cfg->max_message_bytes * 4
									     : (64u << 20));
	for (size_t i = 0; i < cfg->n_ingest; i++) {
		sv->ingest[i] = zmq_socket(sv->ctx, ZMQ_PULL);
		sv->n_ingest++; /* counted before binding, so teardown closes it even if binding fails */
		zmq_setsockopt(sv->ingest[i], ZMQ_MAXMSGSIZE, &maxmsg, sizeof(maxmsg));
		zmq_setsockopt(sv->ingest[i], ZMQ_LINGER, &zero, sizeof(zero));
		if (daemon_security_server(sv->sec, sv->ingest[i], "ingest", NULL) < 0 ||
		    bind_sock(sv->ingest[i], cfg->ingest[i], "ingest") < 0)
			return -1;
	}
	for (size_t i = 0; i < cfg->n_subscribe; i++) {
		sv->subs[i] = zmq_socket(sv->ctx, ZMQ_SUB);
		sv->n_subs++;
		zmq_setsockopt(sv->subs[i], ZMQ_SUBSCRIBE, "", 0);
		zmq_setsockopt(sv->subs[i], ZMQ_MAXMSGSIZE, &maxmsg, sizeof(maxmsg));
		zmq_setsockopt(sv->subs[i], ZMQ_LINGER, &zero, sizeof(zero));
		if (daemon_security_upstream(sv->sec, sv->subs[i]) < 0)
			return -1;
		if (zmq_connect(sv->subs[i], cfg->subscribe[i]) < 0) {
			daemon_log(LOG_ERR, "subscribe: cannot connect %s: %s", cfg->subscribe[i],
				   zmq_strerror(zmq_errno()));
			return -1;
		}
	}
	sv->pub = zmq_socket(sv->ctx, ZMQ_XPUB);
	zmq_setsockopt(sv->pub, ZMQ_XPUB_VERBOSER, &one, sizeof(one));
	int hwm = (int)cfg->publish_hwm; /* bounds a stuck subscriber's queue (peers.h) */
	zmq_setsockopt(sv->pub, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(sv->pub, ZMQ_LINGER, &zero, sizeof(zero));
	/* With security the ZAP handler monitors pub and passes the connection events on to peers.
	 * Both monitors start before the bind: a subscriber that connects at once (one reconnecting
	 * to a restarted daemon) must be seen accepted, or it is never counted. */
	if (daemon_security_server(sv->sec, sv->pub, "publish", DAEMON_PEERS_EP) < 0)
		return -1;
	sv->peers = daemon_peers_create(sv->ctx, sv->pub, cfg->publish_hwm, sv->sec != NULL);
	if (bind_sock(sv->pub, cfg->publish, "publish") < 0)
		return -1;
	sv->ctl = zmq_socket(sv->ctx, ZMQ_REP);
	zmq_setsockopt(sv->ctl, ZMQ_LINGER, &zero, sizeof(zero));
	int64_t ctlmax = 1 << 20;
	zmq_setsockopt(sv->ctl, ZMQ_MAXMSGSIZE, &ctlmax, sizeof(ctlmax));
	if (daemon_security_server(sv->sec, sv->ctl, "control", NULL) < 0 ||
	    bind_sock(sv->ctl, cfg->control, "control") < 0 || daemon_security_start(sv->sec) < 0)
		return -1;
	sv->out = zmq_socket(sv->ctx, ZMQ_PULL);
	zmq_setsockopt(sv->out, ZMQ_RCVHWM, &zero, sizeof(zero));
	if (bind_sock(sv->out, "inproc://mocapd-out", "internal") < 0)
		return -1;
	for (int w = 0; w < sv->n_workers; w++) {
		char ep[64];
		snprintf(ep, sizeof(ep), "inproc://mocapd-work-%d", w);
		sv->work[w] = zmq_socket(sv->ctx, ZMQ_PUSH);
		int qh = 4096;
		zmq_setsockopt(sv->work[w], ZMQ_SNDHWM, &qh, sizeof(qh));
		zmq_setsockopt(sv->work[w], ZMQ_LINGER, &zero, sizeof(zero));
		if (bind_sock(sv->work[w], ep, "internal") < 0 ||
		    worker_start(&sv->workers[w], sv->ctx, w) < 0)
			return -1;
	}
	return 0;
}

static void check_idle(server *sv, double now)
{
	double to = sv->cfg->cfg.idle_timeout_s;
	if (!(to > 0))
		return;
	for (size_t i = 0; i < sv->n_streams; i++) {
		dstream *s = sv->streams[i];
		if (!s->closing && now - s->last_input > to) {
			char d[160];
			snprintf(d, sizeof(d), "idle timeout: no input for %g s; stream ended", to);
			daemon_log(LOG_NOTICE, "stream %s: %s", s->name, d);
			end_stream(sv, s, "idle_timeout", d);
		}
	}
}

/* Try once (no waiting) to hand every worker its pending item: 1 when one is still refused. */
static int flush_pending_all(server *sv)
{
	int blocked = 0;
	for (int w = 0; w < sv->n_workers; w++)
		blocked |= server_flush_pending(sv, w, ZMQ_DONTWAIT) < 0;
	return blocked;
}

static void shutdown_all(server *sv)
{
	for (size_t i = 0; i < sv->n_streams; i++)
		if (!sv->streams[i]->closing)
			end_stream(sv, sv->streams[i], "shutdown", "daemon stopping: stream flushed");
	for (int w = 0; w < sv->n_workers; w++)
		server_send_item(sv, w, item_new(W_QUIT, NULL, daemon_now()));
	double deadline = daemon_now() + 1.5;
	while (sv->workers_done < sv->n_workers && daemon_now() < deadline) {
		flush_pending_all(sv);
		zmq_pollitem_t it = { sv->out, 0, ZMQ_POLLIN, 0 };
		zmq_poll(&it, 1, 20);
		server_read_out(sv);
		reap(sv);
	}
	if (sv->workers_done < sv->n_workers)
		daemon_log(LOG_WARNING, "stopping: %d worker(s) did not finish in time",
			   sv->n_workers - sv->workers_done);
}

/* Init: config, signals (blocked before any thread starts, so only the signalfd sees them),
 * sockets, workers, timers. 0, or -1 with whatever was made left for teardown(). */
static int init(server *sv, const server_opts *o)
{
	memset(sv, 0, sizeof(*sv));
	sv->opts = o;
	sv->sigfd = -1;
	if (load_config(sv, &sv->cfg) < 0 || daemon_security_check(&sv->cfg->cfg) < 0)
		return -1;
	long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
	sv->n_workers = o->workers > 0 ? o->workers : (int)(ncpu > 0 ? ncpu : 1);
	if (sv->n_workers > SERVER_WORKERS_MAX)
		sv->n_workers = SERVER_WORKERS_MAX;
	sv->buf = proto_jsonw_create(1 << 14);
	sigset_t mask;
	sigemptyset(&mask);
	sigaddset(&mask, SIGTERM);
	sigaddset(&mask, SIGINT);
	sigaddset(&mask, SIGHUP);
	pthread_sigmask(SIG_BLOCK, &mask, NULL);
	signal(SIGPIPE, SIG_IGN);
	sv->sigfd = signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
	sv->io_exec = worker_exec_create(WORKER_IO, server_io_out, sv);
	sv->frames = witem_pool_create(SERVER_POOL_KEEP);
	if (sv->sigfd < 0 || !sv->buf || !sv->io_exec || !sv->frames || setup(sv) < 0)
		return -1;
	sv->started = daemon_now();
	sv->rebalance_t = sv->started;
	sv->rebalance_cpu = thread_cpu_s();
	sv->next_stats = sv->started + 1.0;
	sv->watchdog_usec = notify_watchdog_usec();
	sv->next_watchdog = sv->started;
	daemon_log(LOG_NOTICE, "mocapd " MOCAPD_VERSION " ready: ingest %s, publish %s, control %s, %d worker(s)",
		   sv->cfg->cfg.ingest[0], sv->cfg->cfg.publish, sv->cfg->cfg.control, sv->n_workers);
	notify_ready();
	return 0;
}

/* New subscriptions and unsubscriptions on the XPUB socket, up to 256 a turn. */
static void read_subscriptions(server *sv)
{
	for (int k = 0; k < 256; k++) {
		zmq_msg_t m;
		zmq_msg_init(&m);
		if (zmq_msg_recv(&m, sv->pub, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&m);
			break;
		}
		server_sub_message(sv, zmq_msg_data(&m), zmq_msg_size(&m));
		zmq_msg_close(&m);
	}
}

static void read_signals(server *sv)
{
	struct signalfd_siginfo si;
	while (read(sv->sigfd, &si, sizeof(si)) == (ssize_t)sizeof(si)) {
		if (si.ssi_signo == SIGHUP)
			reload(sv);
		else
			sv->quitting = 1;
	}
}

/* Once a second: stats, idle timeouts, rebalancing; the systemd watchdog at half its period. */
static void timers(server *sv, double now)
{
	if (now >= sv->next_stats) {
		server_stats(sv, now);
		check_idle(sv, now);
		rebalance(sv, now);
		sv->next_stats = now + 1.0;
	}
	if (sv->watchdog_usec && now >= sv->next_watchdog) {
		notify_watchdog();
		sv->next_watchdog = now + (double)sv->watchdog_usec / 2e6;
	}
}

/* One turn of the loop: reap, poll (ingest only when no worker refused an item), handle what is
 * ready, timers. 0, or -1 when polling failed. */
static int turn(server *sv)
{
	reap(sv);
	zmq_pollitem_t items[4 + PROTO_INGEST_MAX + PROTO_SUBSCRIBE_MAX];
	int n = 0;
	items[n++] = (zmq_pollitem_t){ sv->out, 0, ZMQ_POLLIN, 0 };
	items[n++] = (zmq_pollitem_t){ sv->pub, 0, ZMQ_POLLIN, 0 };
	items[n++] = (zmq_pollitem_t){ NULL, sv->sigfd, ZMQ_POLLIN, 0 };
	int ctl_i = -1, ing0 = -1;
	if (!sv->ctl_waiting) {
		ctl_i = n;
		items[n++] = (zmq_pollitem_t){ sv->ctl, 0, ZMQ_POLLIN, 0 };
	}
	int blocked = flush_pending_all(sv);
	if (!blocked) {
		ing0 = n;
		for (size_t i = 0; i < sv->n_ingest; i++)
			items[n++] = (zmq_pollitem_t){ sv->ingest[i], 0, ZMQ_POLLIN, 0 };
		for (size_t i = 0; i < sv->n_subs; i++)
			items[n++] = (zmq_pollitem_t){ sv->subs[i], 0, ZMQ_POLLIN, 0 };
	}
	double now = daemon_now();
	long timeout = blocked ? 1 : (long)fmax(0.0, 1000.0 * (sv->next_stats - now)) + 1;
	if (timeout > 200)
		timeout = 200;
	if (zmq_poll(items, n, timeout) < 0 && zmq_errno() != EINTR) {
		daemon_log(LOG_ERR, "poll: %s", zmq_strerror(zmq_errno()));
		return -1;
	}
	if (items[0].revents & ZMQ_POLLIN)
		server_read_out(sv);
	if (items[1].revents & ZMQ_POLLIN)
		read_subscriptions(sv);
	if (items[2].revents & ZMQ_POLLIN)
		read_signals(sv);
	if (ctl_i >= 0 && (items[ctl_i].revents & ZMQ_POLLIN))
		server_ctl_request(sv);
	if (ing0 >= 0)
		for (int i = ing0; i < n; i++)
			if (items[i].revents & ZMQ_POLLIN)
				read_ingest(sv, items[i].socket);
	timers(sv, daemon_now());
	return 0;
}

/* Teardown: join the workers, close the sockets (the publisher lingers briefly so the flushed
 * streams' last messages get out), free everything init() and the loop made. */
static void teardown(server *sv)
{
	/* Workers that answered W_QUIT have left their loops; any other is blocked in a receive,
	 * which only a context shutdown ends (and that would also cut the publisher's linger). */
	if (sv->ctx && sv->workers_done < sv->n_workers)
		zmq_ctx_shutdown(sv->ctx);
	for (int w = 0; w < sv->n_workers; w++)
		worker_join(&sv->workers[w]);
	for (int w = 0; w < sv->n_workers; w++) {
		witem_free(&sv->pending[w]);
		if (sv->work[w])
			zmq_close(sv->work[w]);
	}
	daemon_security_unwatch(sv->sec); /* no socket monitor may outlive its reader (net/zap.h) */
	for (size_t i = 0; i < sv->n_ingest; i++)
		zmq_close(sv->ingest[i]);
	for (size_t i = 0; i < sv->n_subs; i++)
		zmq_close(sv->subs[i]);
	daemon_peers_destroy(&sv->peers);
	if (sv->pub) {
		/* Let the flushed streams' last messages reach subscribers (bounded: exit < 2 s). */
		int linger = 500;
		zmq_setsockopt(sv->pub, ZMQ_LINGER, &linger, sizeof(linger));
		zmq_close(sv->pub);
	}
	if (sv->ctl)
		zmq_close(sv->ctl);
	if (sv->out)
		zmq_close(sv->out);
	daemon_security_destroy(&sv->sec);
	if (sv->ctx)
		zmq_ctx_term(sv->ctx);
	while (sv->n_streams)
		registry_remove(sv, sv->streams[sv->n_streams - 1]);
	free(sv->streams);
	for (size_t i = 0; i < sv->n_subtab; i++)
		free(sv->subs_tab[i].prefix);
	worker_exec_destroy(&sv->io_exec);
	proto_jsonw_destroy(&sv->buf);
	free(sv->scratch);
	cfgref_put(&sv->cfg);
	if (sv->sigfd >= 0)
		close(sv->sigfd);
	witem_pool_destroy(&sv->frames); /* last: every item taken from it is freed by now */
}

int server_run(const server_opts *o)
{
	server sv_, *sv = &sv_;
	if (init(sv, o) < 0) {
		int started = sv->cfg != NULL;
		teardown(sv);
		if (started)
			daemon_log(LOG_ERR, "mocapd could not start");
		return 1;
	}
	while (!sv->quitting)
		if (turn(sv) < 0)
			break;
	notify_stopping();
	daemon_log(LOG_NOTICE, "stopping: flushing %zu stream(s)", sv->n_streams);
	shutdown_all(sv);
	teardown(sv);
	return 0;
}
