/* tests/fuzz/fuzz_ingest.c — ingest messages through the daemon's full decoder: parse, then the
 * stream description or a frame of 1..64 markers (the first input byte picks the count). */
#include <jansson.h>
#include <stdint.h>
#include <stdlib.h>

#include "proto/decode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	size_t nm = (size_t)(data[0] % 64) + 1;
	char err[256], name[PROTO_STREAM_NAME_MAX];
	proto_ingest_type type;
	json_t *j = proto_ingest_parse((const char *)data + 1, size - 1, 1 << 20, &type, name, err,
				       sizeof(err));
	if (!j)
		return 0;
	if (type == PROTO_INGEST_STREAM) {
		proto_stream_desc *d = proto_stream_desc_decode(j, 4096, err, sizeof(err));
		proto_stream_desc_destroy(&d);
	} else if (type == PROTO_INGEST_FRAME) {
		double pos[3 * 64];
		uint64_t seq;
		double t;
		proto_ingest_frame_decode(j, nm, 1000.0, &seq, &t, pos, err, sizeof(err));
	}
	json_decref(j);
	return 0;
}
