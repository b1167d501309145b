/* hub/hub_sec.h — CURVE on mocap-hub's sockets over the shared net/curve.h (the same key files,
 * ZAP handler, roles and refusal counters as mocapd): the start-up rule, the hub's XPUB (domain
 * publish: read or admin) and REP (domain control: read or admin, set/reset admin only) as CURVE
 * servers, and the hub as a CURVE client of each daemon (its own key pair; the daemon's public
 * key from daemons[].server_key or security.upstream_key). */
#ifndef MOCAP_HUB_SEC_H
#define MOCAP_HUB_SEC_H

#include "hub/hub_conf.h"
#include "net/curve.h"

typedef struct hub_sec {
	net_curve *nc;                                            /* owned */
	char daemon_key[HUB_DAEMONS_MAX][PROTO_KEY_Z85_LEN + 1]; /* "" = plain connection */
} hub_sec;

/* The start-up rule: -1 (one line logged naming the endpoint or field) when an endpoint of c
 * (the hub's or a daemon's) is not local and c has neither `security` nor `"insecure": true`, a
 * non-local daemon has no server key under security (unless insecure), or a daemon names a
 * server_key without `security`; else 0. */
int hub_sec_check(const hub_conf *c);

/* With c->security: load every key file, bind the ZAP handler on ctx into s->nc (NULL when
 * security is off). 0, or -1 with one line logged. s->nc is the caller's to net_curve_destroy
 * (before the context terminates), also after a failure. */
int hub_sec_open(void *ctx, const hub_conf *c, const char *config_path, hub_sec *s);

#endif
