/* daemon/server_out.c — the I/O thread's output side: what the engines make (on this thread or
 * on a worker, whose output arrives on the inproc PULL socket sv->out that every worker's PUSH
 * feeds) is published on the XPUB socket, counted, and the latency of each live frame (ingest receipt to publish) recorded; the other
 * outputs (control replies, streams closed or handed back by a worker, worker exits) are acted on.
 */
#include <sched.h>
#include <stdatomic.h>
#include <string.h>

#include "daemon/log.h"
#include "daemon/server_priv.h"
#include "daemon/zsend.h"

static void record_latency(dstream *s, double lat)
{
	s->lat[s->lat_seen % LAT_KEEP] = lat;
	s->lat_seen++;
	if (s->lat_n < LAT_KEEP)
		s->lat_n++;
}

/* A message of a stream published (ok) or not: counters, and the latency of live frames. */
static void published(server *sv, const wout_meta *wm, int ok)
{
	if (!ok) {
		sv->pub_failed++;
		if (wm->s)
			atomic_fetch_add(&wm->s->dropped, 1);
	} else {
		sv->published++;
	}
	if (wm->kind == WO_PUBLISH_LIVE && wm->s)
		record_latency(wm->s, daemon_now() - wm->t_ingest);
}

/* Executor outputs other than messages to publish. */
static void output_other(server *sv, const wout_meta *wm, const char *body, size_t len)
{
	switch (wm->kind) {
	case WO_CTL_REPLY:
		server_ctl_reply(sv, body, len);
		break;
	case WO_OPEN_FAILED:
	case WO_CLOSED:
		if (wm->s) {
			daemon_log(LOG_INFO, "stream %s: %s", wm->s->name,
				   wm->kind == WO_CLOSED ? "closed" : "not opened");
			/* freed by reap(): the caller may be walking the stream list */
			wm->s->closing = 1;
			wm->s->gone = 1;
		}
		break;
	case WO_RELEASED:
		if (wm->s) {
			/* the stream goes on here: first what waited for this */
			dstream *s = wm->s;
			s->worker = WORKER_IO;
			s->releasing = 0;
			while (s->held) {
				witem *it = s->held;
				s->held = it->next;
				if (!s->held)
					s->held_tail = NULL;
				server_send_item(sv, WORKER_IO, it);
			}
		}
		break;
	case WO_QUIT:
		sv->workers_done++;
		break;
	case WO_PUBLISH:
	case WO_PUBLISH_LIVE:
		break;
	}
}

/* The I/O thread's own executor: publish at once. */
void server_io_out(void *ud, const wout_meta *wm, const char *topic, size_t topic_len,
		   const char *json, size_t len)
{
	server *sv = ud;
	if (wm->kind != WO_PUBLISH && wm->kind != WO_PUBLISH_LIVE) {
		output_other(sv, wm, json, len);
		return;
	}
	int ok = daemon_zsend2(sv->pub, topic, topic_len, json, len) == 0;
	published(sv, wm, ok);
	/* a live frame is out of our hands: let ZeroMQ's I/O thread (SCHED_BATCH, see setup), if
	 * it waits for this CPU, send it before the settled tier, bands and spectra are made */
	if (wm->kind == WO_PUBLISH_LIVE)
		sched_yield();
}

void server_read_out(server *sv)
{
	for (int k = 0; k < 1024; k++) {
		zmq_msg_t topic, body, meta;
		zmq_msg_init(&topic);
		if (zmq_msg_recv(&topic, sv->out, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&topic);
			return;
		}
		zmq_msg_init(&body);
		zmq_msg_init(&meta);
		zmq_msg_recv(&body, sv->out, 0);
		zmq_msg_recv(&meta, sv->out, 0);
		wout_meta wm;
		memset(&wm, 0, sizeof(wm));
		if (zmq_msg_size(&meta) == sizeof(wm))
			memcpy(&wm, zmq_msg_data(&meta), sizeof(wm));
		if (wm.kind == WO_PUBLISH || wm.kind == WO_PUBLISH_LIVE)
			published(sv, &wm, zmq_msg_send(&topic, sv->pub, ZMQ_SNDMORE) >= 0 &&
						   zmq_msg_send(&body, sv->pub, 0) >= 0);
		else
			output_other(sv, &wm, zmq_msg_data(&body), zmq_msg_size(&body));
		zmq_msg_close(&topic);
		zmq_msg_close(&body);
		zmq_msg_close(&meta);
	}
}

