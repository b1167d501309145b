/* hub/hub.c — mocap-hub's sockets and loop (hub/hub.h). The proxy thread runs
 * zmq_proxy_steerable(xsub, xpub): subscriptions go upstream to every daemon (XPUB_VERBOSER, so
 * each subscribe and unsubscribe reaches them as if the subscriber were theirs: mocapd still
 * computes a spectrum only while someone holds its topic, and re-sends stream.<s> to a newcomer),
 * data comes down. The main thread polls the daemons (hub/member.c), publishes the hub's own
 * events into the proxy through an inproc PUB the xsub is connected to, and answers control. */
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/signalfd.h>
#include <unistd.h>
#include <zmq.h>

#include "config.h"
#include "hub/hub.h"
#include "hub/hub_log.h"
#include "hub/hub_priv.h"
#include "proto/msg.h"

#define EVENTS_EP "inproc://mocap-hub-events"
#define STEER_EP "inproc://mocap-hub-steer"
#define PUB_HWM 100000 /* as mocapd's publish socket */
#define HUB_EVN_MAX 65536 /* stream names whose hub-event count is kept */

static void *proxy_main(void *arg)
{
	hub *h = arg;
	if (zmq_proxy_steerable(h->xsub, h->xpub, NULL, h->steer_peer) < 0)
		hub_log(LOG_ERR, "proxy stopped: %s", zmq_strerror(zmq_errno()));
	return NULL;
}

static int bind_or_log(void *s, const char *ep, const char *what)
{
	if (zmq_bind(s, ep) == 0)
		return 0;
	hub_log(LOG_ERR, "%s: cannot bind %s: %s", what, ep, zmq_strerror(zmq_errno()));
	return -1;
}

static int open_sockets(hub *h)
{
	int zero = 0, one = 1, hwm = PUB_HWM, ivl = 10;
	h->xpub = zmq_socket(h->ctx, ZMQ_XPUB);
	h->xsub = zmq_socket(h->ctx, ZMQ_XSUB);
	h->evpub = zmq_socket(h->ctx, ZMQ_PUB);
	h->steer = zmq_socket(h->ctx, ZMQ_PAIR);
	h->steer_peer = zmq_socket(h->ctx, ZMQ_PAIR);
	h->ctl = zmq_socket(h->ctx, ZMQ_REP);
	if (!h->xpub || !h->xsub || !h->evpub || !h->steer || !h->steer_peer || !h->ctl) {
		hub_log(LOG_ERR, "cannot create sockets: %s", zmq_strerror(zmq_errno()));
		return -1;
	}
	/* CURVE (hub/hub_sec.h): server options on xpub and ctl before they bind, client options
	 * (each daemon's public key, the hub's own pair) before each connection to a daemon: libzmq
	 * takes a socket's options at zmq_connect, so one XSUB reaches daemons of different keys. */
	net_curve *nc = h->sec.nc;
	zmq_setsockopt(h->xpub, ZMQ_XPUB_VERBOSER, &one, sizeof(one));
	zmq_setsockopt(h->xpub, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(h->xpub, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(h->xsub, ZMQ_RCVHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(h->xsub, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(h->xsub, ZMQ_RECONNECT_IVL, &ivl, sizeof(ivl));
	zmq_setsockopt(h->evpub, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(h->evpub, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(h->ctl, ZMQ_LINGER, &zero, sizeof(zero));
	int64_t ctlmax = 1 << 20;
	zmq_setsockopt(h->ctl, ZMQ_MAXMSGSIZE, &ctlmax, sizeof(ctlmax));
	if (bind_or_log(h->evpub, EVENTS_EP, "internal") < 0 ||
	    bind_or_log(h->steer_peer, STEER_EP, "internal") < 0 ||
	    zmq_connect(h->steer, STEER_EP) < 0 || zmq_connect(h->xsub, EVENTS_EP) < 0)
		return -1;
	for (size_t i = 0; i < h->conf->n_daemons; i++) {
		const hub_daemon_conf *d = &h->conf->daemons[i];
		const char *key = h->sec.daemon_key[i];
		if (net_curve_client(nc, h->xsub, key, "daemon publish") < 0)
			return -1;
		if (zmq_connect(h->xsub, d->publish) < 0) {
			hub_log(LOG_ERR, "daemon '%s': cannot connect %s: %s", d->name, d->publish,
				zmq_strerror(zmq_errno()));
			return -1;
		}
		if (hub_member_open(&h->members[i], h->ctx, d, nc, key) < 0) {
			hub_log(LOG_ERR, "daemon '%s': cannot open sockets: %s", d->name,
				zmq_strerror(zmq_errno()));
			return -1;
		}
		h->n_members++;
	}
	if (net_curve_server(nc, h->xpub, "publish", NULL) < 0 ||
	    bind_or_log(h->xpub, h->conf->publish, "publish") < 0 ||
	    net_curve_server(nc, h->ctl, "control", NULL) < 0 ||
	    bind_or_log(h->ctl, h->conf->control, "control") < 0 || net_curve_start(nc) < 0)
		return -1;
	return 0;
}

static uint64_t next_n(hub *h, const char *stream)
{
	for (size_t i = 0; i < h->n_evn; i++)
		if (strcmp(h->evn[i].name, stream) == 0)
			return ++h->evn[i].n;
	if (h->n_evn == HUB_EVN_MAX)
		h->n_evn = 0; /* a bound on names remembered: counts start again at 1 */
	if (h->n_evn == h->cap_evn) {
		size_t cap = h->cap_evn ? 2 * h->cap_evn : 16;
		hub_evcount *n = realloc(h->evn, cap * sizeof(*n));
		if (!n)
			return 1;
		h->evn = n;
		h->cap_evn = cap;
	}
	hub_evcount *e = &h->evn[h->n_evn++];
	snprintf(e->name, sizeof(e->name), "%s", stream);
	e->n = 1;
	return 1;
}

void hub_publish_event(hub *h, const char *stream, const char *kind, const char *detail)
{
	char topic[PROTO_TOPIC_MAX];
	proto_topic(topic, sizeof(topic), PROTO_TOPIC_EVENT, stream, NULL);
	proto_jsonw_reset(h->w);
	if (proto_msg_event(h->w, stream, next_n(h, stream), kind, -1, NULL, detail) < 0) {
		hub_log(LOG_WARNING, "event.%s: cannot encode the %s event", stream, kind);
		return;
	}
	const char *text = proto_jsonw_cstr(h->w);
	if (zmq_send(h->evpub, topic, strlen(topic), ZMQ_SNDMORE | ZMQ_DONTWAIT) < 0 ||
	    zmq_send(h->evpub, text, strlen(text), ZMQ_DONTWAIT) < 0)
		hub_log(LOG_WARNING, "event.%s: cannot publish the %s event: %s", stream, kind,
			zmq_strerror(zmq_errno()));
	h->events++;
	hub_log(LOG_INFO, "event.%s %s: %s", stream, kind, detail);
}

static void member_stream_gone(void *arg, hub_member *m, const char *stream)
{
	hub *h = arg;
	char d[512];
	snprintf(d, sizeof(d), "mocap-hub: daemon '%s' (%s) is gone: stream ended without its "
		 "settled tail", m->conf->name, m->conf->control);
	hub_publish_event(h, stream, "end", d);
}

static int conflict_known(hub *h, const char *name)
{
	for (size_t i = 0; i < h->n_conflicts; i++)
		if (strcmp(h->conflicts[i].name, name) == 0)
			return (int)i;
	return -1;
}

/* Every stream name live on two or more daemons is reported once, until it is on one again. */
static void check_conflicts(hub *h)
{
	for (size_t k = h->n_conflicts; k-- > 0;) {
		int holders = 0;
		for (size_t i = 0; i < h->n_members; i++) {
			hub_stream *s = hub_member_find(&h->members[i], h->conflicts[k].name);
			holders += s && s->live;
		}
		if (holders < 2)
			h->conflicts[k] = h->conflicts[--h->n_conflicts];
	}
	for (size_t i = 0; i < h->n_members; i++) {
		hub_member *a = &h->members[i];
		for (size_t j = 0; j < a->n_streams; j++) {
			hub_stream *s = &a->streams[j];
			if (!s->live || conflict_known(h, s->name) >= 0)
				continue;
			hub_member *owner = hub_owner(h, s->name);
			hub_member *other = NULL;
			for (size_t k = 0; k < h->n_members && !other; k++) {
				hub_stream *t = &h->members[k] == owner ? NULL
					: hub_member_find(&h->members[k], s->name);
				if (t && t->live)
					other = &h->members[k];
			}
			if (!other || !owner)
				continue;
			if (h->n_conflicts == h->cap_conflicts) {
				size_t cap = h->cap_conflicts ? 2 * h->cap_conflicts : 8;
				hub_conflict *n = realloc(h->conflicts, cap * sizeof(*n));
				if (!n)
					return;
				h->conflicts = n;
				h->cap_conflicts = cap;
			}
			snprintf(h->conflicts[h->n_conflicts++].name, PROTO_STREAM_NAME_MAX, "%s", s->name);
			char d[512];
			snprintf(d, sizeof(d), "mocap-hub: stream '%s' is published by daemons '%s' and "
				 "'%s': subscribers get both; control requests go to '%s'", s->name,
				 owner->conf->name, other->conf->name, owner->conf->name);
			hub_publish_event(h, s->name, "conflict", d);
		}
	}
}

static void member_down(hub *h, hub_member *m, double now, const char *why)
{
	hub_member_state before = m->state;
	int was_up = hub_member_down(m, now, h->conf->poll_ms, member_stream_gone, h);
	if (before == HUB_MEMBER_DOWN)
		return; /* still down: the poll was just retried */
	if (was_up)
		hub_log(LOG_WARNING, "daemon '%s' (%s) is down: %s", m->conf->name, m->conf->control, why);
	else
		hub_log(LOG_INFO, "daemon '%s' (%s) not answering yet: %s", m->conf->name,
			m->conf->control, why);
	check_conflicts(h);
}

static int open_signals(void)
{
	sigset_t mask;
	sigemptyset(&mask);
	sigaddset(&mask, SIGTERM);
	sigaddset(&mask, SIGINT);
	sigaddset(&mask, SIGHUP);
	if (pthread_sigmask(SIG_BLOCK, &mask, NULL) != 0)
		return -1;
	signal(SIGPIPE, SIG_IGN);
	return signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
}

/* 1 when a stop signal came. */
static int read_signals(int fd)
{
	struct signalfd_siginfo si;
	int stop = 0;
	while (read(fd, &si, sizeof(si)) == (ssize_t)sizeof(si)) {
		if (si.ssi_signo == SIGHUP)
			hub_log(LOG_INFO, "SIGHUP: nothing to reload (restart mocap-hub to change daemons)");
		else
			stop = 1;
	}
	return stop;
}

static void loop(hub *h, int sigfd)
{
	zmq_pollitem_t items[2 + 3 * HUB_DAEMONS_MAX];
	hub_member *who[2 + 3 * HUB_DAEMONS_MAX];
	int what[2 + 3 * HUB_DAEMONS_MAX];
	uint64_t wd_usec = hub_notify_watchdog_usec();
	double wd_next = 0;
	for (;;) {
		double now = hub_now();
		double wake = now + 1.0;
		int n = 0;
		items[n] = (zmq_pollitem_t){ NULL, sigfd, ZMQ_POLLIN, 0 };
		who[n] = NULL;
		what[n++] = 0;
		items[n] = (zmq_pollitem_t){ h->ctl, 0, ZMQ_POLLIN, 0 };
		who[n] = NULL;
		what[n++] = 1;
		for (size_t i = 0; i < h->n_members; i++) {
			hub_member *m = &h->members[i];
			double to = h->conf->timeout_ms / 1000.0;
			if (m->pending != HUB_POLL_NONE && now - m->sent_at >= to) {
				h->members[i].timeouts++;
				char why[96];
				snprintf(why, sizeof(why), "no reply within %d ms", h->conf->timeout_ms);
				member_down(h, m, now, why);
			}
			if (hub_member_tick(m, now) < 0)
				hub_log(LOG_WARNING, "daemon '%s': cannot send a poll: %s", m->conf->name,
					zmq_strerror(zmq_errno()));
			double due = m->pending != HUB_POLL_NONE ? m->sent_at + to : m->next_at;
			if (due < wake)
				wake = due;
			if (m->pending != HUB_POLL_NONE) {
				items[n] = (zmq_pollitem_t){ m->req, 0, ZMQ_POLLIN, 0 };
				who[n] = m;
				what[n++] = 2;
			}
			items[n] = (zmq_pollitem_t){ m->sub, 0, ZMQ_POLLIN, 0 };
			who[n] = m;
			what[n++] = 3;
			items[n] = (zmq_pollitem_t){ m->mon, 0, ZMQ_POLLIN, 0 };
			who[n] = m;
			what[n++] = 4;
		}
		if (wd_usec) {
			if (now >= wd_next) {
				hub_notify_watchdog();
				wd_next = now + wd_usec / 2e6;
			}
			if (wd_next < wake)
				wake = wd_next;
		}
		long ms = (long)((wake - now) * 1000.0) + 1;
		if (ms < 0)
			ms = 0;
		int r = zmq_poll(items, n, ms);
		if (r < 0 && zmq_errno() != EINTR) {
			hub_log(LOG_ERR, "poll: %s", zmq_strerror(zmq_errno()));
			return;
		}
		now = hub_now();
		int changed = 0;
		for (int k = 0; k < n && r > 0; k++) {
			if (!(items[k].revents & ZMQ_POLLIN))
				continue;
			hub_member *m = who[k];
			switch (what[k]) {
			case 0:
				if (read_signals(sigfd))
					return;
				break;
			case 1:
				hub_ctl_handle(h);
				break;
			case 2: {
				int up = hub_member_on_reply(m, now, h->conf->poll_ms);
				if (up == 1) {
					hub_log(LOG_NOTICE, "daemon '%s' (%s) is up: %zu stream(s)", m->conf->name,
						m->conf->control, m->n_streams);
					changed = 1;
				} else if (up < 0) {
					hub_log(LOG_WARNING, "daemon '%s': unexpected poll reply (not mocapd?)",
						m->conf->name);
				}
				changed = 1;
				break;
			}
			case 3:
				changed |= hub_member_on_events(m, now) > 0;
				break;
			case 4:
				if (hub_member_on_monitor(m))
					member_down(h, m, now, "its publish connection closed");
				break;
			}
		}
		if (changed)
			check_conflicts(h);
	}
}

int hub_run(const hub_conf *conf, const char *config_path)
{
	static hub H; /* large (members); one per process */
	hub *h = &H;
	memset(h, 0, sizeof(*h));
	h->conf = conf;
	h->config_path = config_path;
	h->t0 = hub_now();
	int status = 1;
	pthread_t proxy;
	int proxy_started = 0;
	int sigfd = open_signals();
	if (sigfd < 0) {
		hub_log(LOG_ERR, "cannot set up signals: %s", strerror(errno));
		return 1;
	}
	h->w = proto_jsonw_create(4096);
	h->ctx = zmq_ctx_new();
	if (!h->w || !h->ctx) {
		hub_log(LOG_ERR, "out of memory");
		goto out;
	}
	if (hub_sec_check(conf) < 0 || hub_sec_open(h->ctx, conf, config_path, &h->sec) < 0 ||
	    open_sockets(h) < 0)
		goto out;
	if (pthread_create(&proxy, NULL, proxy_main, h) != 0) {
		hub_log(LOG_ERR, "cannot start the proxy thread");
		goto out;
	}
	proxy_started = 1;
	hub_log(LOG_NOTICE, "publishing on %s, control on %s, fronting %zu daemon(s)", conf->publish,
		conf->control, conf->n_daemons);
	hub_notify_ready();
	loop(h, sigfd);
	hub_notify_stopping();
	hub_log(LOG_NOTICE, "stopping");
	status = 0;
out:
	if (proxy_started) {
		zmq_send(h->steer, "TERMINATE", 9, 0);
		pthread_join(proxy, NULL);
	}
	net_curve_unwatch(h->sec.nc); /* no socket monitor may outlive its reader (net/zap.h) */
	for (size_t i = 0; i < h->n_members; i++)
		hub_member_close(&h->members[i]);
	void *socks[] = { h->xsub, h->xpub, h->evpub, h->steer, h->steer_peer, h->ctl };
	for (size_t i = 0; i < sizeof(socks) / sizeof(socks[0]); i++)
		if (socks[i])
			zmq_close(socks[i]);
	net_curve_destroy(&h->sec.nc);
	if (h->ctx)
		zmq_ctx_term(h->ctx);
	proto_jsonw_destroy(&h->w);
	free(h->conflicts);
	free(h->evn);
	close(sigfd);
	return status;
}
