/* hub/member.h — one mocapd as mocap-hub sees it: a REQ socket that polls its control endpoint
 * (`streams`, then `status`, every poll period; no reply within the timeout = down), a SUB on its
 * publish endpoint for `event.` only (start and end of its streams as they happen), and the table
 * of the streams it runs. The data itself never passes here: it goes through the proxy (hub/proxy.c).
 * A member is owned by the hub's main thread, which alone touches its sockets. */
#ifndef MOCAP_HUB_MEMBER_H
#define MOCAP_HUB_MEMBER_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hub/hub_conf.h"
#include "net/curve.h"
#include "proto/decode.h"

#define HUB_MEMBER_STREAMS_MAX 4096 /* streams tracked per daemon (mocapd's max_streams caps lower) */

typedef struct hub_stream {
	char name[PROTO_STREAM_NAME_MAX];
	bool live;        /* the daemon runs it (its start event, or listed by a poll) */
	double since;     /* monotonic s it became live (the older of two owners wins routing) */
	double ended_at;  /* monotonic s of its end event; a poll sent before then does not revive it */
	json_t *info;     /* the daemon's `streams` entry plus "daemon" (owned), NULL before a poll */
} hub_stream;

typedef enum hub_member_state { HUB_MEMBER_UNKNOWN, HUB_MEMBER_UP, HUB_MEMBER_DOWN } hub_member_state;

typedef enum hub_member_pending { HUB_POLL_NONE, HUB_POLL_STREAMS, HUB_POLL_STATUS } hub_member_pending;

typedef struct hub_member {
	const hub_daemon_conf *conf; /* borrowed from the hub's config */
	void *ctx;                   /* borrowed */
	const net_curve *curve;      /* the hub's CURVE (borrowed), NULL: plain */
	const char *server_key;      /* the daemon's public key (Z85, borrowed), "" or NULL: plain */
	void *req;                   /* poll REQ (owned) */
	void *fwd;                   /* REQ for routed requests (owned, made on first use) */
	void *sub;                   /* SUB "event." on the daemon's publish endpoint (owned) */
	void *mon;                   /* PAIR on sub's monitor: its disconnections (owned) */
	hub_member_state state;
	hub_member_pending pending;  /* the request in flight on req */
	double sent_at;              /* when it went out (monotonic s) */
	double cycle_at;             /* when the current poll cycle's `streams` went out */
	double next_at;              /* when the next cycle starts */
	hub_stream *streams;         /* owned; n_streams used of cap */
	size_t n_streams, cap;
	json_t *status;              /* the last `status` reply (owned), NULL while down */
	uint64_t polls, timeouts;    /* poll cycles answered, polls that timed out */
} hub_member;

/* Called for each stream a member stops running without its own end event (the daemon went
 * down): the hub publishes the end in its place. */
typedef void (*hub_member_end_fn)(void *arg, hub_member *m, const char *stream);

/* Sockets for conf on ctx: connects (never binds), so a daemon that is not there yet is retried
 * by libzmq every 10 ms; CURVE clients of server_key (Z85) with curve's pair when both are set
 * (both borrowed, may be NULL). 0 or -errno. */
int hub_member_open(hub_member *m, void *ctx, const hub_daemon_conf *conf, const net_curve *curve,
		    const char *server_key);
/* Closes the sockets, frees the table. Accepts a zeroed or half-opened member. */
void hub_member_close(hub_member *m);

/* Send the next poll request if one is due at now (s). 0 or -errno. */
int hub_member_tick(hub_member *m, double now);
/* The poll in flight timed out at now, or the SUB's connection broke: the REQ is replaced (a
 * poll in flight is dropped), the member goes down (end_fn for each of its live streams, once).
 * Returns 1 when it went down now from up, else 0. The next poll brings it back up. */
int hub_member_down(hub_member *m, double now, int poll_ms, hub_member_end_fn end_fn, void *arg);
/* Read the monitor's events: 1 when the SUB's connection broke since the last call, else 0. */
int hub_member_on_monitor(hub_member *m);
/* Read the reply waiting on req and apply it. Returns 1 when the member came up with it, 0
 * otherwise, negative on a reply that is not what mocapd sends (logged by the caller). */
int hub_member_on_reply(hub_member *m, double now, int poll_ms);
/* Read the events waiting on sub; start/end update the table. Returns the number that changed it. */
int hub_member_on_events(hub_member *m, double now);

/* The live stream called name, or NULL. */
hub_stream *hub_member_find(hub_member *m, const char *name);

/* Send req (a JSON text) on fwd and wait up to timeout_ms for the reply, returned as a new
 * string (caller frees) or NULL with err set ("no reply within N ms"). */
char *hub_member_call(hub_member *m, const char *req, size_t len, int timeout_ms, char *err,
		      size_t errlen);

#endif
