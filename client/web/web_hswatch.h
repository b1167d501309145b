/* client/web/web_hswatch.h — the CURVE handshake of mocap-web's SUB socket to the daemon, watched
 * with a libzmq socket monitor: when the daemon refuses the handshake (this --key not listed with
 * the read role: ZAP status 400; or a wrong --server-key: the handshake fails without detail) one
 * line goes to stderr naming the endpoint and the likely cause, once until a handshake succeeds
 * again; every failure is counted (the bridge status's "handshake_failed"). Owned by the relay
 * thread once it starts.
 */
#ifndef MOCAP_CLIENT_WEB_HSWATCH_H
#define MOCAP_CLIENT_WEB_HSWATCH_H

#include <stdint.h>

typedef struct web_hswatch web_hswatch;

/* Monitor sock (before it connects to ep) on ctx. NULL (with "mocap-web: ..." printed) on failure. */
web_hswatch *web_hswatch_create(void *ctx, void *sock, const char *ep);

/* The monitor's PAIR socket, to poll for ZMQ_POLLIN. */
void *web_hswatch_socket(web_hswatch *w);

/* Take the pending events (never waits); the failures so far. */
uint64_t web_hswatch_read(web_hswatch *w);

/* Close the monitor (before the context terminates). NULL is fine. */
void web_hswatch_destroy(web_hswatch **w);

#endif
