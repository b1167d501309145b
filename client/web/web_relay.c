/* client/web/web_relay.c — the ZeroMQ thread of mocap-web. It polls the SUB socket, the REQ socket and
 * an eventfd that wakes it for commands from the event loop (subscribe/unsubscribe, control
 * requests, stop). Each published [topic, json] pair becomes one web_msg handed to the loop
 * through a mutex-guarded ring; control replies become messages addressed to the asking tab.
 */
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>
#include <zmq.h>

#include "client/common/cli_curve.h"
#include "client/web/web_hswatch.h"
#include "client/web/web_relay.h"
#include "proto/seqgap.h"

typedef enum cmd_kind { CMD_SUB, CMD_UNSUB, CMD_CTL, CMD_STOP } cmd_kind;

typedef struct cmd {
	struct cmd *next;
	cmd_kind kind;
	uint64_t dest;
	long long id;
	char text[];               /* topic or control JSON */
} cmd;

struct web_relay {
	void *zctx;
	void *sub;                 /* relay thread only (after create) */
	void *req;                 /* relay thread only; NULL while broken */
	char ctl_ep[256];
	int efd;
	pthread_t thread;
	bool started;
	web_relay_notify notify;
	void *ud;
	pthread_mutex_t lock;      /* guards the fields below */
	cmd *cmds, *cmds_tail;     /* from the loop, FIFO */
	web_msg *ready[WEB_RELAY_QUEUE];
	size_t head, count;
	web_relay_stats st;
	/* relay thread only: */
	cmd *ctl_wait, *ctl_wait_tail; /* control requests not yet sent */
	cmd *ctl_busy;             /* the one in flight */
	double ctl_deadline;
	proto_seqgap *gaps;        /* frame seq per frame./settled. topic (a daemon restart's gap) */
	web_hswatch *hs;           /* the SUB socket's CURVE handshakes (NULL without CURVE) */
};

/* A jump in a frame topic's seq (e.g. across a daemon restart): said on stderr, counted. */
static void note_gap(web_relay *r, const char *topic, size_t tlen, const char *json, size_t len)
{
	if (!(tlen > 6 && memcmp(topic, "frame.", 6) == 0) &&
	    !(tlen > 8 && memcmp(topic, "settled.", 8) == 0))
		return;
	int64_t seq = proto_seqgap_seq_of(json, len);
	uint64_t a = 0, b = 0;
	int64_t miss = seq < 0 ? 0 : proto_seqgap_note(r->gaps, topic, tlen, (uint64_t)seq, &a, &b);
	if (miss <= 0)
		return;
	fprintf(stderr, "mocap-web: %.*s: frames %llu..%llu missing (%lld)\n", (int)tlen, topic,
		(unsigned long long)a, (unsigned long long)b, (long long)miss);
	pthread_mutex_lock(&r->lock);
	r->st.missing += (uint64_t)miss;
	pthread_mutex_unlock(&r->lock);
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void hand_off(web_relay *r, web_msg *m)
{
	int wake;
	pthread_mutex_lock(&r->lock);
	if (r->count == WEB_RELAY_QUEUE) {
		web_msg_unref(&r->ready[r->head]);
		r->head = (r->head + 1) % WEB_RELAY_QUEUE;
		r->count--;
		r->st.dropped++;
	}
	r->ready[(r->head + r->count) % WEB_RELAY_QUEUE] = m;
	wake = r->count++ == 0;
	pthread_mutex_unlock(&r->lock);
	if (wake && r->notify)
		r->notify(r->ud);
}

web_msg *web_relay_take(web_relay *r)
{
	web_msg *m = NULL;
	pthread_mutex_lock(&r->lock);
	if (r->count) {
		m = r->ready[r->head];
		r->ready[r->head] = NULL;
		r->head = (r->head + 1) % WEB_RELAY_QUEUE;
		r->count--;
	}
	pthread_mutex_unlock(&r->lock);
	return m;
}

void web_relay_stats_get(web_relay *r, web_relay_stats *s)
{
	pthread_mutex_lock(&r->lock);
	*s = r->st;
	pthread_mutex_unlock(&r->lock);
}

static int post(web_relay *r, cmd_kind kind, uint64_t dest, long long id, const char *text)
{
	size_t n = text ? strlen(text) : 0;
	cmd *c = malloc(sizeof(*c) + n + 1);
	if (!c)
		return -ENOMEM;
	c->next = NULL;
	c->kind = kind;
	c->dest = dest;
	c->id = id;
	memcpy(c->text, text ? text : "", n + 1);
	pthread_mutex_lock(&r->lock);
	if (r->cmds_tail)
		r->cmds_tail->next = c;
	else
		r->cmds = c;
	r->cmds_tail = c;
	pthread_mutex_unlock(&r->lock);
	uint64_t one = 1;
	if (write(r->efd, &one, sizeof(one)) < 0) {
		/* the counter is only a wake-up; EAGAIN means it is already set */
	}
	return 0;
}

int web_relay_subscribe(web_relay *r, const char *topic, bool on)
{
	return post(r, on ? CMD_SUB : CMD_UNSUB, 0, 0, topic);
}

int web_relay_control(web_relay *r, uint64_t dest, long long id, const char *json)
{
	return post(r, CMD_CTL, dest, id, json);
}

static void *open_req(web_relay *r)
{
	void *s = zmq_socket(r->zctx, ZMQ_REQ);
	int zero = 0;
	if (!s)
		return NULL;
	zmq_setsockopt(s, ZMQ_LINGER, &zero, sizeof(zero));
	if (cli_curve_apply("mocap-web", s) < 0 || zmq_connect(s, r->ctl_ep) < 0) {
		zmq_close(s);
		return NULL;
	}
	return s;
}

/* Deliver {"type":"ctl","id":..,"reply":reply} to the tab that asked. */
static void ctl_answer(web_relay *r, const cmd *c, const char *reply, size_t len)
{
	char head[64];
	int h = snprintf(head, sizeof(head), "{\"type\":\"ctl\",\"id\":%lld,\"reply\":", c->id);
	char *buf = malloc((size_t)h + len + 2);
	if (!buf)
		return;
	memcpy(buf, head, (size_t)h);
	memcpy(buf + h, reply, len);
	buf[(size_t)h + len] = '}';
	web_msg *m = web_msg_text(c->dest, buf, (size_t)h + len + 1);
	free(buf);
	if (m)
		hand_off(r, m);
}

static void ctl_error(web_relay *r, const cmd *c, const char *what)
{
	char buf[400];
	int n = snprintf(buf, sizeof(buf), "{\"ok\":false,\"error\":\"%s %.200s\"}", what, r->ctl_ep);
	ctl_answer(r, c, buf, (size_t)n);
}

static void ctl_next(web_relay *r)
{
	while (!r->ctl_busy && r->ctl_wait) {
		cmd *c = r->ctl_wait;
		r->ctl_wait = c->next;
		if (!r->ctl_wait)
			r->ctl_wait_tail = NULL;
		if (!r->req)
			r->req = open_req(r);
		if (!r->req || zmq_send(r->req, c->text, strlen(c->text), ZMQ_DONTWAIT) < 0) {
			ctl_error(r, c, "bridge: cannot send to the control endpoint");
			free(c);
			continue;
		}
		r->ctl_busy = c;
		r->ctl_deadline = now_s() + WEB_RELAY_CTL_TIMEOUT_MS / 1000.0;
	}
}

/* Apply the loop's commands; returns false on stop. */
static bool run_cmds(web_relay *r)
{
	uint64_t v;
	if (read(r->efd, &v, sizeof(v)) < 0) {
		/* EAGAIN: nothing new */
	}
	pthread_mutex_lock(&r->lock);
	cmd *c = r->cmds;
	r->cmds = r->cmds_tail = NULL;
	pthread_mutex_unlock(&r->lock);
	bool go = true;
	while (c) {
		cmd *next = c->next;
		c->next = NULL;
		switch (c->kind) {
		case CMD_SUB:
		case CMD_UNSUB:
			zmq_setsockopt(r->sub, c->kind == CMD_SUB ? ZMQ_SUBSCRIBE : ZMQ_UNSUBSCRIBE,
				       c->text, strlen(c->text));
			free(c);
			break;
		case CMD_CTL:
			if (r->ctl_wait_tail)
				r->ctl_wait_tail->next = c;
			else
				r->ctl_wait = c;
			r->ctl_wait_tail = c;
			break;
		case CMD_STOP:
			go = false;
			free(c);
			break;
		}
		c = next;
	}
	ctl_next(r);
	return go;
}

static void recv_sub(web_relay *r)
{
	for (int budget = 0; budget < 1000; budget++) {
		zmq_msg_t t, j;
		zmq_msg_init(&t);
		if (zmq_msg_recv(&t, r->sub, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&t);
			return;
		}
		if (!zmq_msg_more(&t)) {
			zmq_msg_close(&t);
			continue;
		}
		zmq_msg_init(&j);
		int ok = zmq_msg_recv(&j, r->sub, 0) >= 0;
		while (ok && zmq_msg_more(&j)) {       /* tolerate extra frames: drop them */
			zmq_msg_t x;
			zmq_msg_init(&x);
			ok = zmq_msg_recv(&x, r->sub, 0) >= 0;
			zmq_msg_close(&x);
		}
		if (ok)
			note_gap(r, zmq_msg_data(&t), zmq_msg_size(&t), zmq_msg_data(&j), zmq_msg_size(&j));
		if (ok) {
			web_msg *m = web_msg_relay(zmq_msg_data(&t), zmq_msg_size(&t), zmq_msg_data(&j),
						   zmq_msg_size(&j));
			if (m) {
				pthread_mutex_lock(&r->lock);
				r->st.received++;
				pthread_mutex_unlock(&r->lock);
				hand_off(r, m);
			}
		}
		zmq_msg_close(&t);
		zmq_msg_close(&j);
	}
}

static void recv_req(web_relay *r)
{
	zmq_msg_t m;
	zmq_msg_init(&m);
	if (zmq_msg_recv(&m, r->req, ZMQ_DONTWAIT) >= 0 && r->ctl_busy) {
		ctl_answer(r, r->ctl_busy, zmq_msg_data(&m), zmq_msg_size(&m));
		free(r->ctl_busy);
		r->ctl_busy = NULL;
	}
	zmq_msg_close(&m);
	ctl_next(r);
}

static void *relay_main(void *arg)
{
	web_relay *r = arg;
	bool go = true;
	while (go) {
		zmq_pollitem_t it[4] = {
			{ NULL, r->efd, ZMQ_POLLIN, 0 },
			{ r->sub, 0, ZMQ_POLLIN, 0 },
			{ r->hs ? web_hswatch_socket(r->hs) : NULL, -1, r->hs ? ZMQ_POLLIN : 0, 0 },
			{ r->req, 0, ZMQ_POLLIN, 0 },
		};
		int n = r->req ? 4 : 3;
		long wait = 200;
		if (r->ctl_busy) {
			double left = r->ctl_deadline - now_s();
			wait = left <= 0 ? 0 : (long)(left * 1000) + 1;
			if (wait > 200)
				wait = 200;
		}
		if (zmq_poll(it, n, wait) < 0 && zmq_errno() != EINTR)
			break;
		if (it[0].revents & ZMQ_POLLIN)
			go = run_cmds(r);
		if (it[1].revents & ZMQ_POLLIN)
			recv_sub(r);
		if (it[2].revents & ZMQ_POLLIN) {
			uint64_t f = web_hswatch_read(r->hs);
			pthread_mutex_lock(&r->lock);
			r->st.handshake_failed = f;
			pthread_mutex_unlock(&r->lock);
		}
		if (n == 4 && (it[3].revents & ZMQ_POLLIN))
			recv_req(r);
		if (r->ctl_busy && now_s() > r->ctl_deadline) {
			/* a REQ socket without its reply is stuck: replace it */
			ctl_error(r, r->ctl_busy, "bridge: no reply within 2 s from");
			free(r->ctl_busy);
			r->ctl_busy = NULL;
			zmq_close(r->req);
			r->req = NULL;
			pthread_mutex_lock(&r->lock);
			r->st.ctl_timeouts++;
			pthread_mutex_unlock(&r->lock);
			ctl_next(r);
		}
	}
	return NULL;
}

web_relay *web_relay_create(const char *pub_ep, const char *ctl_ep, web_relay_notify notify,
			    void *ud, char *err, size_t errlen)
{
	web_relay *r = calloc(1, sizeof(*r));
	if (!r) {
		snprintf(err, errlen, "out of memory");
		return NULL;
	}
	r->efd = -1;
	pthread_mutex_init(&r->lock, NULL);
	r->notify = notify;
	r->ud = ud;
	snprintf(r->ctl_ep, sizeof(r->ctl_ep), "%s", ctl_ep);
	r->zctx = zmq_ctx_new();
	r->efd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
	r->gaps = proto_seqgap_create(4096);
	if (!r->zctx || r->efd < 0 || !r->gaps) {
		snprintf(err, errlen, "cannot create a ZeroMQ context or eventfd: %s", strerror(errno));
		goto fail;
	}
	r->sub = zmq_socket(r->zctx, ZMQ_SUB);
	int hwm = 100000, zero = 0;
	if (!r->sub) {
		snprintf(err, errlen, "cannot create a ZeroMQ socket: %s", zmq_strerror(zmq_errno()));
		goto fail;
	}
	zmq_setsockopt(r->sub, ZMQ_RCVHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(r->sub, ZMQ_LINGER, &zero, sizeof(zero));
	int ivl = 10; /* back before a restarted daemon's feeders resume (PROTOCOL.md "Restart") */
	zmq_setsockopt(r->sub, ZMQ_RECONNECT_IVL, &ivl, sizeof(ivl));
	zmq_setsockopt(r->sub, ZMQ_SUBSCRIBE, "stream.", 7);   /* the stream cache */
	if (cli_curve_apply("mocap-web", r->sub) < 0) {
		snprintf(err, errlen, "%s", "CURVE keys could not be set");
		goto fail;
	}
	if (cli_curve_on() && !(r->hs = web_hswatch_create(r->zctx, r->sub, pub_ep))) {
		snprintf(err, errlen, "%s", "cannot watch the CURVE handshake");
		goto fail;
	}
	if (zmq_connect(r->sub, pub_ep) < 0) {
		snprintf(err, errlen, "--endpoint: cannot connect to '%s': %s", pub_ep,
			 zmq_strerror(zmq_errno()));
		goto fail;
	}
	r->req = open_req(r);
	if (!r->req) {
		snprintf(err, errlen, "--control: cannot connect to '%s': %s", ctl_ep,
			 zmq_strerror(zmq_errno()));
		goto fail;
	}
	if (pthread_create(&r->thread, NULL, relay_main, r) != 0) {
		snprintf(err, errlen, "cannot start the relay thread");
		goto fail;
	}
	r->started = true;
	return r;
fail:
	web_relay_destroy(&r);
	return NULL;
}

static void free_cmds(cmd *c)
{
	while (c) {
		cmd *n = c->next;
		free(c);
		c = n;
	}
}

void web_relay_destroy(web_relay **rp)
{
	if (!rp || !*rp)
		return;
	web_relay *r = *rp;
	if (r->started) {
		post(r, CMD_STOP, 0, 0, NULL);
		pthread_join(r->thread, NULL);
	}
	web_hswatch_destroy(&r->hs);
	if (r->sub)
		zmq_close(r->sub);
	if (r->req)
		zmq_close(r->req);
	if (r->zctx)
		zmq_ctx_term(r->zctx);
	if (r->efd >= 0)
		close(r->efd);
	free_cmds(r->cmds);
	free_cmds(r->ctl_wait);
	free(r->ctl_busy);
	while (r->count) {
		web_msg_unref(&r->ready[r->head]);
		r->head = (r->head + 1) % WEB_RELAY_QUEUE;
		r->count--;
	}
	pthread_mutex_destroy(&r->lock);
	proto_seqgap_destroy(&r->gaps);
	free(r);
	*rp = NULL;
}
