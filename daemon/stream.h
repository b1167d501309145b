/* daemon/stream.h — what the I/O thread and the engine workers share about one stream, and the
 * messages between them. Ownership: the I/O thread creates and frees a dstream. `wpriv` (engine,
 * encoders) belongs to the executor that runs the stream (`worker`: a worker thread, or the I/O
 * thread's own executor for WORKER_IO), from W_OPEN until it answers WO_CLOSED; it changes hands
 * only through W_RELEASE / WO_RELEASED, so one thread at a time touches it. Counters the worker
 * writes and the I/O thread reads are atomics.
 */
#ifndef MOCAP_DAEMON_STREAM_H
#define MOCAP_DAEMON_STREAM_H

#include <jansson.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <zmq.h>

#include "proto/clock.h"
#include "proto/decode.h"
#include "proto/config.h"

/* A reference-counted config snapshot: SIGHUP makes a new one; streams keep theirs. */
typedef struct cfgref {
	atomic_int refs;
	proto_config cfg;
} cfgref;

cfgref *cfgref_new(void);            /* refs = 1, defaults */
cfgref *cfgref_get(cfgref *c);
void cfgref_put(cfgref **c);

#define LAT_KEEP 4096                 /* latencies kept per stats interval */

typedef struct dstream {
	char name[PROTO_STREAM_NAME_MAX];
	int worker;
	double rate;
	double scale;                 /* units -> mm for frames */
	size_t n_markers;
	char **markers;               /* made by the I/O thread at open, read-only after: read by the
				       * I/O thread (spectrum, control) and the executor (encoders) */
	/* I/O thread only */
	int have_seq;
	uint64_t last_seq;
	double last_input;            /* monotonic seconds of the last accepted message */
	int closing;                  /* END sent to the worker */
	int gone;                     /* the worker let go of it: freed at the next safe point */
	int releasing;                /* W_RELEASE sent: items wait in held until WO_RELEASED */
	struct witem *held, *held_tail;
	struct witem *end_item;       /* W_END made at open: ending a stream needs no memory */
	uint64_t batch;               /* read_ingest batch its batch_n counts frames of */
	unsigned batch_n;
	double t_open;                /* monotonic seconds when it opened */
	uint64_t n_accepted;          /* frames taken at ingest since it opened */
	uint64_t frames_prev;         /* frames_in at the previous stats */
	double lat[LAT_KEEP];          /* seconds, ingest -> publish of live frames, this interval */
	size_t lat_n;                  /* how many of lat[] are used (the newest LAT_KEEP) */
	uint64_t lat_seen;             /* latencies seen this interval */
	unsigned char *want;          /* spectrum wanted per marker, as last sent */
	int resuming;                 /* opened by a re-announce after a daemon restart (restart.c) */
	uint64_t resume_after;        /* the feeder's last seq before the outage */
	uint64_t restart_lost;        /* frames lost in daemon restarts, from the seq numbers */
	/* written by the worker (or I/O for rejected), read by I/O for stats */
	atomic_ullong frames_in, frames_out, settled_out, filled, missing_seq, rejected, dropped;
	atomic_ullong spikes;          /* marker samples replaced by the spike stage */
	/* the worker's */
	void *wpriv;
} dstream;

typedef enum witem_kind {
	W_OPEN = 1,     /* desc: the stream message; cfg: the config snapshot */
	W_FRAME,        /* seq, t, pos: a frame (positions in mm) */
	W_RAW,          /* raw: a big frame message as received, parsed by the worker into pos */
	W_END,          /* end of stream (detail: why) */
	W_REJECT,       /* publish a "rejected" event with detail ("restart": see restart.h) */
	W_STREAMMSG,    /* publish stream.<s> again (a subscriber joined) */
	W_SPECTRUM,     /* want: new per-marker spectrum wishes (owned by the item) */
	W_CTL,          /* ctl: a control request for this stream (owned) */
	W_RELEASE,      /* the stream moves to the I/O thread: answer WO_RELEASED, touch it no more */
	W_QUIT,         /* the worker exits after answering */
} witem_kind;

typedef struct witem {
	witem_kind kind;
	dstream *s;
	double t_ingest;              /* monotonic seconds when the input arrived */
	proto_stream_desc *desc;      /* W_OPEN, owned */
	uint64_t seq;                 /* W_FRAME */
	double t;
	double *pos;                  /* W_FRAME, owned: 3 * n_markers mm, NaN = null */
	cfgref *cfg;
	char why[24];                 /* W_END: event kind announcing why ("idle_timeout", ...) */
	uint64_t lost_after;          /* W_REJECT "restart": the feeder's last seq before it */
	char detail[256];
	unsigned char *want;
	json_t *ctl;
	struct witem *next;           /* I/O thread: next held item; the pool: next idle item */
	struct witem_pool *pool;      /* the pool it goes back to (witem_pool_frame), or NULL */
	size_t pos_cap;               /* doubles pos can hold (pooled items) */
	zmq_msg_t raw;                /* W_RAW, owned when has_raw: the message (server_raw.h) */
	int has_raw;
	atomic_size_t *raw_acct;      /* W_RAW: bytes in flight to its worker, less raw's on free */
} witem;

/* Frees an item and what it owns; a pooled item goes back to its pool (whichever thread frees
 * it). NULL is fine; *it is NULLed. */
void witem_free(witem **it);

/* A bounded, thread-safe pool of W_FRAME items with their position buffers, so a worker-bound
 * frame costs no allocation once the pool is warm: the I/O thread takes items, the thread that
 * handled one returns it through witem_free. At most `keep` idle items are kept (more are freed);
 * when none is idle a new item is allocated, as if there were no pool. */
typedef struct witem_pool witem_pool;

witem_pool *witem_pool_create(size_t keep);    /* NULL when out of memory */

/* A zeroed W_FRAME item for s with pos holding n_pos doubles (contents undefined); the caller
 * owns it (witem_free). NULL when out of memory. */
witem *witem_pool_frame(witem_pool *p, dstream *s, double t_ingest, size_t n_pos);

/* Frees the pool and its idle items. Every item taken must have been freed before. NULL fine. */
void witem_pool_destroy(witem_pool **p);

/* Third frame of every worker -> I/O message. */
typedef enum wout_kind {
	WO_PUBLISH = 0,     /* parts 1, 2 are topic and JSON */
	WO_PUBLISH_LIVE,    /* the same, a live frame: record latency from t_ingest */
	WO_CTL_REPLY,       /* part 2 is the control reply JSON */
	WO_OPEN_FAILED,     /* the engine could not be made; the stream is gone */
	WO_CLOSED,          /* the worker let go of s */
	WO_RELEASED,        /* the worker let go of s, which goes on on the I/O thread */
	WO_QUIT,            /* the worker has exited its loop */
} wout_kind;

typedef struct wout_meta {
	wout_kind kind;
	dstream *s;
	double t_ingest;
} wout_meta;

/* Monotonic seconds: proto_clock_now (proto/clock.h), the clock the tools use too. */
static inline double daemon_now(void)
{
	return proto_clock_now();
}

#endif
