/* tests/fuzz/fuzz_frame_diff.c — differential harness: whatever the daemon's fast frame scan
 * (proto/fastframe.c) accepts, the full jansson decoder (proto/decode.c) must accept as a frame of
 * the same stream with the same seq, t and every position (equal values; NaN = null), once the
 * daemon's position bound (fmt_units_to_mm, applied after the scan) has passed. The scan may
 * decline anything (the daemon then uses the full decoder, which words the error). */
#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "formats/units.h"
#include "proto/decode.h"
#include "proto/fastframe.h"

#define MAXM 64

static void agree(int cond)
{
	if (!cond)
		abort(); /* a finding: the fuzzer keeps the input */
}

/* Equal values (NaN = null on both sides). Not bit for bit: jansson reads "-0" as the integer 0,
 * the scan as -0.0 (found by this harness; equal values, so the daemon computes the same). */
static int same(double a, double b)
{
	return (isnan(a) && isnan(b)) || a == b;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char name[PROTO_STREAM_NAME_MAX];
	uint64_t seq = 0;
	double t = 0, pos[3 * MAXM];
	size_t n = 0;
	if (!proto_fastframe_scan((const char *)data, size, name, &seq, &t, pos, MAXM, &n))
		return 0;
	/* as the daemon (daemon/server.c fast_frame): the position bound is checked after the scan,
	 * a value outside it goes to the full decoder */
	if (fmt_units_to_mm(pos, 3 * n, 1.0) >= 0)
		return 0;
	char err[256], sname[PROTO_STREAM_NAME_MAX] = "";
	proto_ingest_type type;
	json_t *j = proto_ingest_parse((const char *)data, size, 1 << 24, &type, sname, err,
				       sizeof(err));
	agree(j != NULL);
	agree(type == PROTO_INGEST_FRAME);
	agree(strcmp(name, sname) == 0);
	uint64_t seq2 = 0;
	double t2 = 0, pos2[3 * MAXM];
	agree(proto_ingest_frame_decode(j, n, 1.0, &seq2, &t2, pos2, err, sizeof(err)) == 0);
	json_decref(j);
	agree(seq == seq2 && same(t, t2));
	for (size_t i = 0; i < 3 * n; i++)
		agree(same(pos[i], pos2[i]));
	return 0;
}
