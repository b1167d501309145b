/* client/web/web_relay.h — mocap-web's ZeroMQ side, on a thread of its own: one SUB socket to the
 * daemon's publish endpoint (the union of what the tabs hold, plus stream.), one REQ socket to its
 * control endpoint (one request in flight, a 2 s timeout, the rest queued), and a bounded hand-off
 * queue of ready browser messages to the event-loop thread (oldest dropped and counted if the
 * loop ever falls that far behind). The sockets live and die on the relay thread.
 */
#ifndef MOCAP_CLIENT_WEB_RELAY_H
#define MOCAP_CLIENT_WEB_RELAY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "client/web/web_client.h"

#define WEB_RELAY_QUEUE 4096        /* messages waiting for the event loop */
#define WEB_RELAY_CTL_TIMEOUT_MS 2000

typedef struct web_relay web_relay;

/* Called on the relay thread when messages become available (the queue was empty); must be
 * thread-safe (lws_cancel_service is). */
typedef void (*web_relay_notify)(void *ud);

/* Connect to pub_ep (SUB) and ctl_ep (REQ) and start the thread. On error NULL, with a one-line
 * reason in err. Caller owns the result (web_relay_destroy). Endpoints are copied. */
web_relay *web_relay_create(const char *pub_ep, const char *ctl_ep, web_relay_notify notify,
			    void *ud, char *err, size_t errlen);

/* Stop the thread, close the sockets, drop what is queued. NULL-safe; nulls *r. */
void web_relay_destroy(web_relay **r);

/* Add (on) or remove one ZeroMQ subscription (the caller counts references per topic).
 * 0, or -ENOMEM. Thread-safe. */
int web_relay_subscribe(web_relay *r, const char *topic, bool on);

/* Send a control request (compact JSON text, copied) for tab dest; the reply arrives as a
 * message for dest: {"type":"ctl","id":id,"reply":{...daemon reply...}}. 0 or -ENOMEM. */
int web_relay_control(web_relay *r, uint64_t dest, long long id, const char *json);

/* The oldest ready message (caller owns the reference), or NULL. Thread-safe. */
web_msg *web_relay_take(web_relay *r);

typedef struct web_relay_stats {
	uint64_t received;          /* messages from the daemon */
	uint64_t dropped;           /* hand-off queue overflows */
	uint64_t ctl_timeouts;      /* control requests the daemon did not answer in time */
	uint64_t missing;           /* frames missing from seq jumps (a daemon restart) */
	uint64_t handshake_failed;  /* CURVE handshakes the daemon refused (web_hswatch.h) */
} web_relay_stats;
void web_relay_stats_get(web_relay *r, web_relay_stats *s);

#endif
