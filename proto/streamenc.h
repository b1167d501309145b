/* proto/streamenc.h — one stream's published messages, as mocapd publishes them and mocap-clean
 * writes them: the topic table of the stream, the per-topic message counters `n` (from 1; one
 * counter per marker for spectrum topics) and the glue from the engine's outputs
 * (dsp/engine.h's sink callbacks) to proto/msg.h's encoders. The daemon's worker
 * (daemon/worker.c) and mocap-clean (client/clean_out.c) both encode through it, so their bytes
 * agree by construction.
 *
 * Each encode call RESETS buf, writes one message into it (bare, or as one NDJSON line
 * {"topic":...,"msg":...}\n when the encoder was made with ndjson) and returns its topic
 * (NUL-terminated, owned by the encoder, valid until the next call). Out of memory is the
 * writer's sticky error (proto_jsonw_error(buf)); the counter has moved on anyway, so a reader
 * counting by n sees the gap. Single-threaded: one thread at a time uses an encoder. No allocation
 * once buf is warm.
 */
#ifndef MOCAP_PROTO_STREAMENC_H
#define MOCAP_PROTO_STREAMENC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dsp/engine.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

typedef struct proto_streamenc proto_streamenc;

/* An encoder for stream `stream` (copied) with n_markers markers whose names are BORROWED
 * (markers must outlive the encoder; spectrum and event messages name markers by index).
 * NULL when out of memory or when a topic of the stream does not fit PROTO_TOPIC_MAX. */
proto_streamenc *proto_streamenc_create(const char *stream, size_t n_markers,
					const char *const *markers, bool ndjson);

/* NULL is fine; *e is NULLed. */
void proto_streamenc_destroy(proto_streamenc **e);

/* "stream.<s>": the stream message (units NULL -> "mm"). */
const char *proto_streamenc_stream(proto_streamenc *e, proto_jsonw *buf,
				   const dsp_engine_info *info, const char *units);

/* "frame.<s>" (live tier) or "settled.<s>" (settled tier). */
const char *proto_streamenc_frame(proto_streamenc *e, proto_jsonw *buf, const dsp_frame_out *f);

/* "bands.<s>". */
const char *proto_streamenc_bands(proto_streamenc *e, proto_jsonw *buf, const dsp_bands_out *b);

/* "spectrum.<s>.<marker>" of marker sp->marker (its own counter). */
const char *proto_streamenc_spectrum(proto_streamenc *e, proto_jsonw *buf,
				     const dsp_spectrum_out *sp);

/* "event.<s>": kind a wire name ("rejected", proto_event_kind_name(...)); seq < 0 -> null;
 * marker < 0 (or out of range) -> null; detail NULL -> "". */
const char *proto_streamenc_event(proto_streamenc *e, proto_jsonw *buf, const char *kind,
				  int64_t seq, int marker, const char *detail);

/* "event.<s>" of kind "restart" (proto_msg_event_restart): the feeder's last seq before the
 * outage and the first after it. */
const char *proto_streamenc_event_restart(proto_streamenc *e, proto_jsonw *buf,
					  uint64_t last_before, uint64_t first_after, const char *detail);

/* "event.<s>" of an engine event, its detail replaced by `detail` when that is non-NULL. */
const char *proto_streamenc_engine_event(proto_streamenc *e, proto_jsonw *buf,
					 const dsp_event_out *ev, const char *detail);

#endif
