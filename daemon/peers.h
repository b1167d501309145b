/* daemon/peers.h — who is connected to the publish socket, and which connections are stuck.
 *
 * libzmq's XPUB drops a message silently for a subscriber whose queue (SNDHWM messages) is full,
 * and Debian's libzmq5 has no per-pipe statistics (zmq_socket_monitor_pipes_stats is draft API).
 * What can be seen from outside libzmq: a socket monitor reports each accepted connection with its
 * file descriptor, and the kernel tells, per descriptor, how many bytes wait in its send queue
 * (SIOCOUTQ) and, for TCP, how many the peer has acknowledged (TCP_INFO tcpi_bytes_acked).
 *
 * Once per stats interval every connection is sampled. A connection is *stalled* over an interval
 * when its send queue is not empty and no byte left it (TCP: nothing more acknowledged and the
 * queue unchanged; ipc: the queue unchanged). A subscriber that never reads stalls as soon as the
 * kernel buffers are full; only then can its libzmq queue fill and messages be dropped for it.
 * So the messages published from the start of the interval before it stalled to the end of the
 * interval in which it moved again bound the drops of that stall from above (`missed_max`):
 * the real drops are at most that (what got out in the second before the stall is in it too).
 * Not covered: a subscriber that keeps reading, slower than the daemon
 * publishes (never stalled, it can still lose messages at the queue limit; its own "n" counters
 * show it).
 *
 * Memory: a stuck subscriber holds at most publish_hwm messages in the daemon (libzmq shares a
 * message's bytes between the subscribers' queues), so the daemon's queues need at most
 * peers x publish_hwm x (largest message + 64 bytes).
 *
 * Only the I/O thread calls these; the descriptors are libzmq's (only read here, never closed).
 */
#ifndef MOCAP_DAEMON_PEERS_H
#define MOCAP_DAEMON_PEERS_H

#include <stddef.h>
#include <stdint.h>

#include "proto/jsonw.h"

typedef struct daemon_peers daemon_peers;

/* Where the connection events are read (a PAIR connects here). */
#define DAEMON_PEERS_EP "inproc://mocapd-publish-monitor"

/* Monitor pub (an XPUB of context ctx; before it binds, so that no early connection is missed)
 * for accepted and closed connections. hwm: the socket's SNDHWM (reported). teed: pub is
 * monitored already (libzmq allows one monitor per socket) by the ZAP handler, which passes these
 * events on to DAEMON_PEERS_EP (net/zap.h), so no monitor is started here. NULL when the monitor
 * cannot be made (then there are no per-peer counts). Caller owns the result; destroy it before
 * closing pub. */
daemon_peers *daemon_peers_create(void *ctx, void *pub, uint64_t hwm, int teed);

/* Accepts NULL and *p == NULL; sets *p to NULL. */
void daemon_peers_destroy(daemon_peers **p);

/* Once a stats interval: take the monitor's events, sample every connection. published: messages
 * sent on the publish socket so far (every topic); now: seconds (monotonic). */
void daemon_peers_tick(daemon_peers *p, uint64_t published, double now);

/* Write "subscribers":{...} as a key and value into the object w is writing (PROTOCOL.md,
 * stats). Lists at most 32 peers that stalled. */
int daemon_peers_json(const daemon_peers *p, proto_jsonw *w, double now);

#endif
