/* net/zap.h — the ZAP handler (ZeroMQ RFC 27) and refusal bookkeeping of mocapd and mocap-hub.
 * A thread answers the requests libzmq sends to inproc://zeromq.zap.01 for every CURVE handshake on a socket with a
 * ZAP domain: the client's public key must be listed (proto/keys.h) with a role the domain admits
 * (ingest: feed, admin; publish and control: read, admin); the reply's user id is the role, which
 * control requests read back as the "User-Id" message property. The same thread reads socket
 * monitors, so clients that never reach ZAP (plain, non-CURVE clients; a wrong server key) are
 * counted too. Every refusal is counted by reason and logged once per (reason, peer, key).
 */
#ifndef MOCAP_NET_ZAP_H
#define MOCAP_NET_ZAP_H

#include <stdint.h>

#include "proto/keys.h"

typedef enum zap_reason {
	ZAP_UNKNOWN_KEY = 0, /* a CURVE key not in the client list */
	ZAP_WRONG_ROLE,      /* a listed key whose role this socket does not admit */
	ZAP_NOT_CURVE,       /* a client without CURVE (mechanism mismatch) */
	ZAP_BAD_HANDSHAKE,   /* a CURVE handshake that failed (e.g. the wrong server key) */
	ZAP_REQUEST_ROLE,    /* a control request the key's role may not make (read: config set, reset) */
	ZAP_REASONS
} zap_reason;

#define ZAP_WATCH_MAX 24 /* monitored sockets */

/* The caller's logger (daemon_log, hub_log): net/ itself never writes a log line. */
typedef void (*net_log_fn)(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

typedef struct net_zap net_zap;

/* The stats / status name of a reason: "unknown_key", "wrong_role", ... */
const char *net_zap_reason_name(zap_reason r);

/* Bind the handler on ctx (before any CURVE socket binds). keys is taken (emptied); log is used
 * for every line (refusals from the handler thread). NULL, with the reason logged, on failure. */
net_zap *net_zap_create(void *ctx, proto_keys *keys, net_log_fn log);

/* Replace the client list with keys (taken, emptied): new handshakes use it from the next ZAP
 * request on; connections already authenticated are not touched (libzmq asks ZAP once, at the
 * handshake). Thread-safe against the handler thread. Returns the number of keys replaced. */
size_t net_zap_set_keys(net_zap *z, proto_keys *keys);

/* Watch sock's handshake failures (zmq_socket_monitor), named domain in logs. Call on the thread
 * that owns sock, before net_zap_start. libzmq allows one monitor per socket: with tee (an
 * inproc:// endpoint, else NULL) the handler binds a PAIR there and passes each ACCEPTED and
 * DISCONNECTED event of sock on to it as a one-frame message (the 6-byte event frame: uint16
 * event, uint32 file descriptor), dropped when 100000 wait. 0 or -1 (logged). */
int net_zap_watch(net_zap *z, void *sock, const char *domain, const char *tee);

/* Stop the watched sockets' monitors. Call on the thread that owns them, before closing any of
 * them (libzmq leaks an event it cannot deliver to a closed reader). z NULL: nothing. */
void net_zap_unwatch(net_zap *z);

/* Start the handler thread. 0 or -1 (logged). */
int net_zap_start(net_zap *z);

/* Count a refusal and log it unless this (reason, peer, key) was logged before. Thread-safe. */
void net_zap_refuse(net_zap *z, zap_reason r, const char *domain, const char *peer,
		       const char *key, const char *detail);

/* The refusal counters so far. Thread-safe. */
void net_zap_counts(net_zap *z, uint64_t out[ZAP_REASONS]);

/* Stop the thread, close its sockets (before the context terminates), free. NULL is fine. */
void net_zap_destroy(net_zap **z);

#endif
