/* net/curve.h — CURVE on a server's sockets, shared by mocapd (daemon/security.h) and mocap-hub
 * (PROTOCOL.md "Security"): the local-endpoint rule, key files (relative paths resolved against
 * $CREDENTIALS_DIRECTORY when systemd set it, else against the config file's directory), the
 * CURVE server options and ZAP domain of a bound socket, CURVE client options towards another
 * server (its public key, this server's own pair), and the per-request role check of control
 * requests. Logs only through the caller's net_log_fn (net/zap.h).
 */
#ifndef MOCAP_NET_CURVE_H
#define MOCAP_NET_CURVE_H

#include <jansson.h>
#include <stddef.h>
#include <stdint.h>
#include <zmq.h>

#include "net/zap.h"
#include "proto/keys.h"

typedef struct net_curve net_curve;

/* The start-up rule for one endpoint: -1 (one line logged naming what and ep) when ep is not
 * local (proto/endpoint.h) and neither secure nor insecure is set; else 0. */
int net_curve_check_endpoint(const char *what, const char *ep, int secure, int insecure,
			     net_log_fn log);

/* path as the server reads it (see above) into out (cap bytes). */
void net_curve_resolve(const char *path, const char *config_path, char *out, size_t cap);

/* Load the server's key pair file and the client list (paths resolved), bind the ZAP handler on
 * ctx. 0, or -1 with one line logged ("security: clients.keys:3: unknown role ..."). */
int net_curve_open(void *ctx, const char *server_key, const char *clients, const char *config_path,
		   net_log_fn log, net_curve **out);

/* SIGHUP: reread the client list (clients, resolved as above) and hand it to the ZAP handler, one
 * line logged with the counts. A list that does not load keeps the old one (one line naming
 * file:line). The key pair is not reloaded (the bound sockets keep the secret key they got):
 * when server_key's file now holds another public key, one line says it needs a restart. Existing
 * connections are not touched (libzmq authenticates at the handshake only). c NULL: 0. 0 or -1. */
int net_curve_reload(net_curve *c, const char *server_key, const char *clients,
		     const char *config_path);

/* Load the public key of another server (key file path, resolved) into z85. 0 or -1 (logged). */
int net_curve_load_public(const net_curve *c, const char *path, const char *config_path,
			  char z85[PROTO_KEY_Z85_LEN + 1]);

/* The server's own public key (Z85). */
const char *net_curve_public(const net_curve *c);

/* Before binding sock: CURVE server with the ZAP domain (ingest, publish, control), its handshake
 * failures watched; tee NULL, or where its connection events go too (net_zap_watch). c NULL:
 * nothing. 0 or -1 (logged). */
int net_curve_server(net_curve *c, void *sock, const char *domain, const char *tee);

/* Before closing the server sockets: stop their monitors (net_zap_unwatch). c NULL: nothing. */
void net_curve_unwatch(net_curve *c);

/* Before connecting sock: CURVE client of server_pub (Z85) with this server's own pair; what names
 * the socket in the log. c NULL or server_pub "": nothing. 0 or -1 (logged). */
int net_curve_client(const net_curve *c, void *sock, const char *server_pub, const char *what);

/* Start answering ZAP requests (after every socket is set up). c NULL: 0. */
int net_curve_start(net_curve *c);

/* May the peer that sent control request m (its "User-Id" is its role) make req? `read` may make
 * every request that changes nothing; `config` with `cutoff_hz` or `class` (config set) and
 * `reset` need `admin`. 0 yes; -EPERM with the reply's error line in err (counted, logged once
 * per peer) no. c NULL: every request is allowed. */
int net_curve_ctl_check(net_curve *c, zmq_msg_t *m, const json_t *req, char *err, size_t errlen);

/* Refusal counters (zeros when c is NULL). */
void net_curve_counts(net_curve *c, uint64_t out[ZAP_REASONS]);

/* Stop the ZAP thread and free (before the context terminates). NULL is fine. */
void net_curve_destroy(net_curve **c);

#endif
