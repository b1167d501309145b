/* tests/fuzz/fuzz_ctl.c — control requests (REP socket) through the parse and validation the
 * daemon applies before it looks at its state (proto/ctlreq.c, called by daemon/server_ctl.c):
 * an accepted request must name a known command, a stream where the command needs one, and for
 * config a marker and only a finite cutoff_hz > 0; a rejected one must say why in one line. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "proto/ctlreq.h"
#include "proto/decode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char err[300];
	err[0] = 0;
	proto_ctl_req r;
	json_t *req = proto_ctl_request_parse((const char *)data, size, &r, err, sizeof(err));
	if (!req) {
		for (const char *p = err; *p; p++)
			if ((unsigned char)*p < 0x20 || *p == 0x7f)
				abort(); /* found by this harness: an unknown command was quoted raw */
		if (!err[0])
			abort(); /* every refusal: one printable line, never empty */
		return 0;
	}
	if (r.cmd < PROTO_CTL_STATUS || r.cmd > PROTO_CTL_SUGGEST)
		abort();
	int per_stream = r.cmd != PROTO_CTL_STATUS && r.cmd != PROTO_CTL_STREAMS &&
			 r.cmd != PROTO_CTL_CONFIG_ALL;
	if (r.stream && !proto_stream_name_ok(r.stream))
		abort(); /* the daemon quotes it in "no stream '...'" */
	if (per_stream != (r.stream != NULL) || (r.cmd == PROTO_CTL_CONFIG) != (r.marker != NULL))
		abort();
	if (r.has_cutoff && !(r.cutoff_hz > 0 && isfinite(r.cutoff_hz)))
		abort();
	json_decref(req);
	return 0;
}
