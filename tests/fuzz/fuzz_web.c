/* tests/fuzz/fuzz_web.c — what a dashboard tab sends to mocap-web over its WebSocket
 * (client/web/web_client.c): the message assembled from fragments (web_client_rx, with its size
 * limit), validated (web_req_parse), a subscription applied and matched against topics, and a
 * control request checked again as the daemon will (proto_ctl_request_parse); each message also
 * goes through the Origin parser (web_origin.c), the other text a browser controls.
 * Input: byte 0 is the fragment size (0: one fragment per message), then messages separated by
 * 0xFF bytes (never in UTF-8 text). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "client/web/web_client.h"
#include "client/web/web_origin.h"
#include "proto/ctlreq.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static web_client *tab; /* one tab for the whole run: its 256 KiB buffer is made once */

static void one_message(const uint8_t *msg, size_t len, size_t frag)
{
	int rc = 0;
	size_t off = 0;
	do {
		size_t k = frag && len - off > frag ? frag : len - off;
		rc = web_client_rx(tab, msg + off, k, off + k == len);
		off += k;
	} while (off < len);
	if (rc != 1)
		return;
	web_origin o;
	web_origin_parse(tab->rx, &o);
	web_req r;
	char err[400];
	err[0] = 0;
	if (web_req_parse(tab->rx, tab->rx_len, &r, err, sizeof(err)) < 0) {
		for (const char *p = err; *p; p++)
			if ((unsigned char)*p < 0x20)
				abort(); /* the error goes to the tab as one line */
		if (!err[0])
			abort();
	} else {
		if (r.kind == WEB_REQ_SUB) {
			memcpy(tab->subs, r.subs, r.n_subs * sizeof(r.subs[0]));
			tab->n_subs = r.n_subs;
			for (size_t i = 0; i < r.n_subs; i++)
				if (!web_client_wants(tab, r.subs[i].topic))
					abort(); /* a tab always wants what it subscribed to */
			web_client_wants(tab, "frame.s1");
		} else if (r.kind == WEB_REQ_CTL) {
			proto_ctl_req cr;
			char cerr[300];
			json_t *j = proto_ctl_request_parse(r.ctl, strlen(r.ctl), &cr, cerr, sizeof(cerr));
			json_decref(j);
		}
		free(r.ctl);
	}
	tab->rx_len = 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	if (!tab && !(tab = web_client_create(1)))
		return 0;
	tab->n_subs = 0;
	size_t frag = data[0], start = 1;
	for (size_t i = 1; i <= size; i++)
		if (i == size || data[i] == 0xFF) {
			one_message(data + start, i - start, frag);
			start = i + 1;
		}
	return 0;
}
