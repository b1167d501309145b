/* client/web/web_hswatch.c — see web_hswatch.h. Monitor events are two frames: 2 bytes event, 4
 * bytes value (for HANDSHAKE_FAILED_AUTH the ZAP status code), then the endpoint. */
#include "client/web/web_hswatch.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#define MON_EP "inproc://mocap-web-hswatch"

struct web_hswatch {
	void *sock; /* borrowed: the watched socket */
	void *mon;  /* PAIR connected to its monitor */
	char ep[256];
	uint64_t failed;
	int told;   /* a failure was said since the last success */
};

web_hswatch *web_hswatch_create(void *ctx, void *sock, const char *ep)
{
	web_hswatch *w = calloc(1, sizeof(*w));
	if (!w) {
		fprintf(stderr, "mocap-web: out of memory\n");
		return NULL;
	}
	w->sock = sock;
	snprintf(w->ep, sizeof(w->ep), "%s", ep);
	int ev = ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH |
		 ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL;
	int zero = 0;
	if (zmq_socket_monitor(sock, MON_EP, ev) < 0 || !(w->mon = zmq_socket(ctx, ZMQ_PAIR)) ||
	    zmq_setsockopt(w->mon, ZMQ_LINGER, &zero, sizeof(zero)) < 0 || zmq_connect(w->mon, MON_EP) < 0) {
		fprintf(stderr, "mocap-web: cannot monitor the ZeroMQ socket: %s\n", zmq_strerror(zmq_errno()));
		web_hswatch_destroy(&w);
		return NULL;
	}
	return w;
}

void *web_hswatch_socket(web_hswatch *w)
{
	return w->mon;
}

uint64_t web_hswatch_read(web_hswatch *w)
{
	for (;;) {
		zmq_msg_t ev;
		zmq_msg_init(&ev);
		if (zmq_msg_recv(&ev, w->mon, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&ev);
			return w->failed;
		}
		uint16_t kind = 0;
		uint32_t val = 0;
		if (zmq_msg_size(&ev) >= 6) {
			memcpy(&kind, zmq_msg_data(&ev), 2);
			memcpy(&val, (const char *)zmq_msg_data(&ev) + 2, 4);
		}
		int more = zmq_msg_more(&ev);
		zmq_msg_close(&ev);
		while (more) { /* the endpoint part */
			zmq_msg_t part;
			zmq_msg_init(&part);
			more = zmq_msg_recv(&part, w->mon, 0) >= 0 && zmq_msg_more(&part);
			zmq_msg_close(&part);
		}
		if (kind == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) {
			if (w->told)
				fprintf(stderr, "mocap-web: CURVE handshake with %s succeeded: relaying\n", w->ep);
			w->told = 0;
			continue;
		}
		if (kind == 0)
			continue;
		w->failed++;
		if (w->told)
			continue;
		w->told = 1;
		if (kind == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH)
			fprintf(stderr, "mocap-web: the daemon at %s refused this client's CURVE key (status %u): "
				"its public key is not in the daemon's clients list with the read or admin "
				"role; nothing is relayed\n", w->ep, (unsigned)val);
		else
			fprintf(stderr, "mocap-web: the CURVE handshake with %s failed: wrong --server-key, "
				"or the daemon is not a CURVE server; nothing is relayed\n", w->ep);
	}
}

void web_hswatch_destroy(web_hswatch **wp)
{
	web_hswatch *w = wp ? *wp : NULL;
	if (!w)
		return;
	if (w->mon) {
		zmq_socket_monitor(w->sock, NULL, 0);
		zmq_close(w->mon);
	}
	free(w);
	*wp = NULL;
}
