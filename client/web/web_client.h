/* client/web/web_client.h — mocap-web's per-tab state, independent of the WebSocket library:
 * shared reference-counted messages, a bounded per-tab queue (newest data wins, drops counted),
 * topic subscriptions (prefix match, exact match for spectrum topics) and the validation of
 * what a tab sends (web_req_parse). The relay protocol is described in
 * doc/mocap-web.1.scd (BROWSER PROTOCOL).
 * Single-threaded: everything here runs on the bridge's event-loop thread.
 */
#ifndef MOCAP_CLIENT_WEB_CLIENT_H
#define MOCAP_CLIENT_WEB_CLIENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define WEB_MSG_PRE 32            /* headroom before the payload (>= LWS_PRE, checked in web.c) */
#define WEB_MAX_SUBS 32           /* topics one tab may hold */
#define WEB_MAX_TOPIC 128         /* bytes of one topic, including the NUL */
#define WEB_MAX_REQUEST 262144    /* bytes of one message from a tab */
#define WEB_QUEUE_MSGS 1024       /* messages queued per tab before the oldest is dropped (~4 s) */
#define WEB_QUEUE_BYTES (8u << 20) /* bytes queued per tab before the oldest is dropped */

/* One message for the browsers: payload text at buf + WEB_MSG_PRE, len bytes (not
 * NUL-terminated for the socket; a NUL follows for convenience). topic: NUL-terminated, "" for a
 * message addressed to one tab (dest). Created with refs 1; whoever holds a pointer owns one
 * reference and gives it back with web_msg_unref. */
typedef struct web_msg {
	int refs;
	uint64_t dest;                /* 0 = by topic; else the id of the one tab it is for */
	size_t len;                   /* payload bytes */
	char topic[WEB_MAX_TOPIC];
	unsigned char buf[];          /* WEB_MSG_PRE + len + 1 */
} web_msg;

/* A message whose payload is {"topic":"<topic>","msg":<json>} (json: len bytes, copied).
 * NULL on out of memory or a topic too long. Caller owns the reference. */
web_msg *web_msg_relay(const char *topic, size_t topic_len, const char *json, size_t len);

/* A message with payload text as given (copied), for one tab (dest) or by topic ("" none). */
web_msg *web_msg_text(uint64_t dest, const char *text, size_t len);

void web_msg_ref(web_msg *m);
/* Drop one reference; frees at zero; NULL-safe; nulls *m. */
void web_msg_unref(web_msg **m);

typedef struct web_sub {
	char topic[WEB_MAX_TOPIC];
	bool exact;                   /* spectrum.<s>.<m>: exact topic, not a prefix */
} web_sub;

typedef struct web_client {
	uint64_t id;                  /* unique per tab, > 0 */
	size_t n_subs;
	web_sub subs[WEB_MAX_SUBS];
	web_msg *queue[WEB_QUEUE_MSGS]; /* ring; owns one reference per entry */
	size_t head, count;
	size_t queued_bytes;
	uint64_t sent, dropped;       /* messages written / dropped because the tab was slow */
	uint64_t rejected;            /* requests refused */
	size_t rx_len;                /* bytes of the request being assembled */
	bool rx_overflow;             /* the current request is too large: skip to its end */
	char *rx;                     /* WEB_MAX_REQUEST + 1 bytes, allocated by create */
} web_client;

/* Caller owns the result (web_client_destroy). NULL on out of memory. */
web_client *web_client_create(uint64_t id);
/* Unref everything queued and free; NULL-safe; nulls *c. */
void web_client_destroy(web_client **c);

/* True when topic is one this tab holds (prefix, or exact for spectrum subscriptions). */
bool web_client_wants(const web_client *c, const char *topic);

/* Queue m (takes a new reference). When the queue is full (messages or bytes), the oldest
 * entries are dropped and counted first: newest data wins. */
void web_client_push(web_client *c, web_msg *m);

/* The oldest queued message, removed from the queue (caller owns that reference), or NULL. */
web_msg *web_client_pop(web_client *c);

/* Append a fragment of a tab's message. Returns 1 when the message is complete in c->rx (NUL
 * terminated, c->rx_len bytes), 0 when more is to come, -EMSGSIZE when the complete message was
 * too large (it was skipped; the next fragment starts a new message). */
int web_client_rx(web_client *c, const void *data, size_t len, bool final);

typedef enum web_req_kind { WEB_REQ_SUB = 1, WEB_REQ_CTL = 2, WEB_REQ_PING = 3 } web_req_kind;

typedef struct web_req {
	web_req_kind kind;
	size_t n_subs;                /* SUB: the new set (replaces the old one) */
	web_sub subs[WEB_MAX_SUBS];
	long long id;                 /* CTL/PING: the tab's request id, echoed */
	char *ctl;                    /* CTL: the control request, compact JSON (caller frees) */
} web_req;

/* Parse and validate one message from a tab:
 *   {"op":"sub","topics":["frame.s1","spectrum.s1.RWRA",...]}     (replaces the tab's set)
 *   {"op":"ctl","id":7,"req":{"cmd":"config","stream":"s1","marker":"RWRA","cutoff_hz":3}}
 *   {"op":"ping","id":8}
 * Topics: 1..WEB_MAX_SUBS of them, each 1..127 printable bytes starting with frame., settled.,
 * bands., event., stream., spectrum.<s>.<m> (one marker, never a prefix of all) or equal to
 * stats. Control commands: status, streams, config, reset, profile. On error returns -EINVAL
 * and writes one line naming the field into err. */
int web_req_parse(const char *text, size_t len, web_req *r, char *err, size_t errlen);

#endif
