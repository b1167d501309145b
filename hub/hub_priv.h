/* hub/hub_priv.h — what hub/hub.c (sockets, proxy, loop) and hub/hub_ctl.c (control requests)
 * share: the hub's state. Main thread only, but for the sockets handed to the proxy thread. */
#ifndef MOCAP_HUB_PRIV_H
#define MOCAP_HUB_PRIV_H

#include <stdint.h>

#include "hub/hub_conf.h"
#include "hub/hub_sec.h"
#include "hub/member.h"
#include "proto/jsonw.h"

typedef struct hub_conflict {
	char name[PROTO_STREAM_NAME_MAX]; /* a stream two or more daemons run, reported once */
} hub_conflict;

typedef struct hub_evcount {
	char name[PROTO_STREAM_NAME_MAX]; /* the hub's own "n" of event.<name> */
	uint64_t n;
} hub_evcount;

typedef struct hub {
	const hub_conf *conf;
	const char *config_path;     /* NULL without a file */
	void *ctx;
	void *xsub, *xpub;           /* the proxy's sockets (the proxy thread's once it runs) */
	void *evpub;                 /* inproc PUB the xsub connects to: the hub's own events */
	void *steer, *steer_peer;    /* PAIR pair: main -> proxy "TERMINATE" */
	void *ctl;                   /* REP on conf->control */
	hub_sec sec;                 /* CURVE: sec.nc (owned) NULL without security */
	hub_member members[HUB_DAEMONS_MAX];
	size_t n_members;
	hub_conflict *conflicts;     /* reported and still standing (owned) */
	size_t n_conflicts, cap_conflicts;
	hub_evcount *evn;            /* per-stream event counters of the hub's events (owned) */
	size_t n_evn, cap_evn;
	proto_jsonw *w;              /* encoder for the hub's events and replies */
	double t0;                   /* monotonic start */
	uint64_t events, ctl_requests, ctl_routed, ctl_errors;
} hub;

/* Monotonic seconds. */
double hub_now(void);

/* Publish event.<stream> of kind with detail through the proxy (proto_msg_event's shape, seq and
 * marker null, n the hub's own count on that topic). */
void hub_publish_event(hub *h, const char *stream, const char *kind, const char *detail);

/* The member whose live stream name is the oldest (routing), or NULL. */
hub_member *hub_owner(hub *h, const char *name);

/* Answer the request waiting on h->ctl (hub/hub_ctl.c). */
void hub_ctl_handle(hub *h);

#endif
