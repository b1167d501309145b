/* daemon/security.h — CURVE on mocapd's sockets (PROTOCOL.md "Security"), over net/curve.h: the
 * start-up rule (no
 * non-local endpoint without `security` unless `insecure`), key files (relative paths resolved
 * against $CREDENTIALS_DIRECTORY when systemd set it, else against the config file's directory),
 * the CURVE server options and ZAP domain of each bound socket, CURVE client options of the
 * `subscribe` upstreams, and the per-request role check of control requests.
 */
#ifndef MOCAP_DAEMON_SECURITY_H
#define MOCAP_DAEMON_SECURITY_H

#include <jansson.h>
#include <stdint.h>
#include <zmq.h>

#include "net/curve.h"
#include "proto/config.h"

typedef struct daemon_security daemon_security;

/* The start-up rule: -1 (one line logged naming the endpoint) when an endpoint of cfg is not
 * local (proto/endpoint.h) and cfg has neither `security` nor `"insecure": true`; else 0. */
int daemon_security_check(const proto_config *cfg);

/* With cfg->security: load the key files, bind the ZAP handler on ctx. *out is NULL when security
 * is off. 0, or -1 with one line logged ("clients.keys:3: unknown role ..."). */
int daemon_security_open(void *ctx, const proto_config *cfg, const char *config_path,
			 daemon_security **out);

/* SIGHUP with the reloaded cfg: reread the client list (net_curve_reload). ds NULL: 0. */
int daemon_security_reload(daemon_security *ds, const proto_config *cfg, const char *config_path);

/* Before binding sock: make it a CURVE server with the ZAP domain (ingest, publish, control) and
 * watch its handshake failures; tee NULL, or the endpoint its connection events are passed on to
 * (the publish socket's for daemon/peers.h: libzmq has one monitor per socket). ds NULL: nothing.
 * 0 or -1 (logged). */
int daemon_security_server(daemon_security *ds, void *sock, const char *domain, const char *tee);

/* Before closing the sockets given to daemon_security_server: stop their monitors. NULL: nothing. */
void daemon_security_unwatch(daemon_security *ds);

/* Before connecting a `subscribe` socket: CURVE client of the upstream's key, when
 * security.upstream_key is set. ds NULL: nothing. 0 or -1 (logged). */
int daemon_security_upstream(daemon_security *ds, void *sock);

/* Start answering ZAP requests (after every socket is set up). ds NULL: 0. */
int daemon_security_start(daemon_security *ds);

/* May the peer that sent control request m (its "User-Id" is its role) make req? 0 yes;
 * -EPERM with the reply's error line in err (counted, logged once per peer) no. Without security
 * every request is allowed. */
int daemon_security_ctl_check(daemon_security *ds, zmq_msg_t *m, const json_t *req, char *err,
			      size_t errlen);

/* Reopen the object w ends with (the stats message) and add "refused":{"<reason>":count, ...}.
 * ds NULL: nothing. */
void daemon_security_stats(daemon_security *ds, proto_jsonw *w);

/* Refusal counters (zeros when ds is NULL). */
void daemon_security_counts(daemon_security *ds, uint64_t out[ZAP_REASONS]);

/* Stop the ZAP thread and free (before the context terminates). NULL is fine. */
void daemon_security_destroy(daemon_security **ds);

#endif
