/* daemon/server_priv.h — the I/O thread's state, shared by server.c (loop, ingest), server_out.c
 * (publishing), server_ctl.c (control requests, subscriptions, stats) and server_priv.c (lookup,
 * queueing). Calls run one way: server.c -> server_out.c -> server_ctl.c -> server_priv.c.
 * Only the I/O thread touches it. */
#ifndef MOCAP_DAEMON_SERVER_PRIV_H
#define MOCAP_DAEMON_SERVER_PRIV_H

#include <stdint.h>
#include <zmq.h>

#include "daemon/peers.h"
#include "daemon/server.h"
#include "daemon/stream.h"
#include "daemon/worker.h"
#include "proto/jsonw.h"

#define SERVER_WORKERS_MAX 8
#define SERVER_SUBS_MAX 4096          /* distinct subscription prefixes tracked */
#define SERVER_EVTOPICS_MAX 256       /* counters of events about unknown streams */
#define SERVER_POOL_KEEP 1024        /* idle frame items kept for reuse (witem_pool) */
#define SERVER_BATCH 64               /* ingest messages read per turn; a full one is a backlog */
#define SERVER_OFFLOAD_MARKERS 256    /* a stream this big runs on a worker from its open */
#define SERVER_IO_LOAD_MAX 250000.0   /* marker-samples/s of real-time streams this thread runs
				       * before a backlog moves them out too */

typedef struct sub_entry {
	char *prefix;
	size_t len;
	uint64_t count;
} sub_entry;

typedef struct server {
	const server_opts *opts;
	void *ctx;
	void *ingest[PROTO_INGEST_MAX];
	size_t n_ingest;
	void *subs[PROTO_SUBSCRIBE_MAX];
	size_t n_subs;
	void *pub, *ctl, *out;
	void *work[SERVER_WORKERS_MAX];
	worker workers[SERVER_WORKERS_MAX];
	int n_workers;
	witem *pending[SERVER_WORKERS_MAX]; /* item a full worker queue refused: sent first */
	atomic_size_t raw_bytes[SERVER_WORKERS_MAX]; /* W_RAW message bytes queued to each worker */
	witem_pool *frames;           /* worker-bound frame items, reused */
	worker_exec *io_exec;         /* runs the streams of worker WORKER_IO on this thread */
	int sigfd;
	cfgref *cfg;                  /* current config; streams hold their own refs */
	dstream **streams;            /* open or closing */
	size_t n_streams, cap_streams;
	sub_entry subs_tab[SERVER_SUBS_MAX];
	size_t n_subtab;
	struct {
		char topic[PROTO_STREAM_NAME_MAX + 8];
		uint64_t n;
	} evt[SERVER_EVTOPICS_MAX];
	size_t n_evt;
	uint64_t stats_n;
	uint64_t rejected_unrouted;   /* rejected messages that named no known stream */
	uint64_t published, pub_failed;
	uint64_t pub_other;           /* stats and events published from this thread */
	daemon_peers *peers;          /* publish-socket connections, stalls (NULL: not watched) */
	double started, next_stats, next_watchdog;
	int ctl_waiting;              /* a control request is with a worker */
	int quitting, workers_done;
	proto_jsonw *buf;
	double *scratch;              /* 3 * scratch_markers doubles for the fast frame scan */
	size_t scratch_markers;
	uint64_t watchdog_usec;
	uint64_t batch;               /* read_ingest calls so far */
	uint64_t backlogs;            /* full ingest batches and backpressure stops, so far */
	uint64_t rebalance_backlogs;  /* backlogs at the previous rebalance */
	double rebalance_t, rebalance_cpu; /* time and this thread's CPU seconds then */
	struct daemon_security *sec;  /* CURVE and the ZAP handler; NULL without "security" */
} server;

/* server_ctl.c */
void server_ctl_request(server *sv);                       /* control socket readable */
void server_ctl_reply(server *sv, const char *json, size_t len);
void server_sub_message(server *sv, const unsigned char *data, size_t len);
void server_spectrum_refresh(server *sv, dstream *only);    /* NULL = every stream */
void server_stats(server *sv, double now);

/* server_priv.c */
/* Hand worker w the item its full queue refused (sv->pending[w]), if any. flags: ZMQ_DONTWAIT
 * tries once; 0 waits (EINTR retried). 0 when nothing is pending afterwards, -1 otherwise. */
int server_flush_pending(server *sv, int w, int flags);
int server_send_item(server *sv, int w, witem *it);        /* takes ownership; w may be WORKER_IO */
dstream *server_find(server *sv, const char *name);        /* open (not closing) stream */

/* server.c */
void server_publish_event(server *sv, const char *stream, const char *kind, const char *detail);
int server_reject(server *sv, const char *stream, const char *detail);

/* server_out.c */
/* The I/O thread's own executor callback (worker_exec_create(WORKER_IO, ...)): publish at once. */
void server_io_out(void *ud, const wout_meta *wm, const char *topic, size_t topic_len,
		   const char *json, size_t len);
void server_read_out(server *sv);                          /* drain the workers' output queue */

#endif
