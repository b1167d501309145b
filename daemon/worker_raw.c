/* daemon/worker_raw.c — see worker_raw.h. */
#include "daemon/worker_raw.h"

#include <stdio.h>
#include <string.h>
#include <zmq.h>

#include "formats/units.h"
#include "proto/decode.h"
#include "proto/fastframe.h"

int worker_raw_parse(const dstream *s, witem *it, char *reason, size_t rsize)
{
	const char *data = zmq_msg_data(&it->raw);
	size_t len = zmq_msg_size(&it->raw), n = 0;
	char name[PROTO_STREAM_NAME_MAX];
	/* the fast scan, as fast_frame on the I/O thread: whole, this stream, its marker count, and
	 * every value finite in mm; anything else goes to the full decoder */
	if (proto_fastframe_scan(data, len, name, &it->seq, &it->t, it->pos, s->n_markers, &n) &&
	    n == s->n_markers && strcmp(name, s->name) == 0 &&
	    fmt_units_to_mm(it->pos, 3 * n, s->scale) < 0)
		return 0;
	proto_ingest_type type;
	json_t *j = proto_ingest_parse(data, len, 0, &type, name, reason, rsize);
	if (!j)
		return -1;
	int r = -1;
	if (type != PROTO_INGEST_FRAME || strcmp(name, s->name) != 0)
		snprintf(reason, rsize, "frame: its first 4 KiB name it a frame of stream '%s', but it "
			 "is not one (refused as a whole)", s->name);
	else
		r = proto_ingest_frame_decode(j, s->n_markers, s->scale, &it->seq, &it->t, it->pos,
					      reason, rsize) < 0 ? -1 : 0;
	json_decref(j);
	return r;
}
