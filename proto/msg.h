/* proto/msg.h — encoders for the published messages of wire protocol v1 (DESIGN.md section 4,
 * proto/PROTOCOL.md), their topics, and the NDJSON line form used by recorders and mocap-clean.
 *
 * Every encoder APPENDS one JSON object to buf (it does not reset it), so a caller can build an
 * NDJSON line in place: proto_jsonw_reset; proto_msg_ndjson_begin; proto_msg_frame;
 * proto_msg_ndjson_end. For a bare ZeroMQ message: proto_jsonw_reset; proto_msg_frame; send
 * buf->data, buf->len. (Reset between bare messages: the writer would otherwise insert a comma.)
 * Numbers carry 12 significant digits; NaN/Inf values become null; a marker whose position has
 * any NaN component is null as a whole ([x,y,z] -> null). Every message has "v":1 and "type".
 * Returns 0 or the writer's sticky error (-ENOMEM). No allocation once buf is warm.
 */
#ifndef MOCAP_PROTO_MSG_H
#define MOCAP_PROTO_MSG_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/engine.h"
#include "proto/jsonw.h"

#define PROTO_VERSION 1
#define PROTO_TOPIC_MAX 256 /* bytes incl. NUL, enough for "spectrum.<stream>.<marker>" */

typedef enum proto_topic_kind {
	PROTO_TOPIC_FRAME = 0, /* "frame.<s>" (live tier) */
	PROTO_TOPIC_SETTLED,   /* "settled.<s>" */
	PROTO_TOPIC_BANDS,     /* "bands.<s>" */
	PROTO_TOPIC_SPECTRUM,  /* "spectrum.<s>.<marker>" */
	PROTO_TOPIC_EVENT,     /* "event.<s>" */
	PROTO_TOPIC_STREAM,    /* "stream.<s>" */
	PROTO_TOPIC_STATS,     /* "stats" (stream and marker ignored) */
} proto_topic_kind;

/* Write the topic into out[outlen] (NUL-terminated). marker is used by PROTO_TOPIC_SPECTRUM only.
 * Returns the length, -EINVAL on a bad kind or a NULL/empty stream (marker for spectrum), or
 * -ENAMETOOLONG when it does not fit (out is then ""). */
int proto_topic(char *out, size_t outlen, proto_topic_kind kind, const char *stream,
		const char *marker);

/* The topic of a frame message of this tier ("frame" for live, "settled" for settled). */
proto_topic_kind proto_topic_of_tier(dsp_tier tier);

/* "stream" message. units: e.g. "mm" (NULL -> "mm"). n: the topic's message counter (1 for the
 * first message of a topic; every encoder's n is that topic's counter, see PROTOCOL.md).
 * Fields: v type stream n rate units markers classes cutoff_hz order delay_s settle_frames
 * block_frames latency_frames:[L, L+B-1] window:{n,kind} noise_floor_hz bands_every probes_hz
 * max_gap_frames. */
int proto_msg_stream(proto_jsonw *buf, const char *stream, const dsp_engine_info *info,
		     const char *units, uint64_t n);

/* "frame" message (type "frame", tier "live" or "settled"). Fields: v type stream tier n seq t
 * pos speed accel filled, and raw raw_speed raw_accel each only when its pointer is non-NULL. */
int proto_msg_frame(proto_jsonw *buf, const char *stream, uint64_t n, const dsp_frame_out *f);

/* "bands" message. Fields: v type stream n seq t region1 region2 region3 ([[x,y,z] | null per
 * marker; null for a marker whose three values are all NaN, else NaN components are null]) and
 * probes:[{"hz":f,"amp":[[x,y,z],...]}, ...] in probe order. */
int proto_msg_bands(proto_jsonw *buf, const char *stream, uint64_t n, const dsp_bands_out *b);

/* "spectrum" message of one marker. Fields: v type stream marker n seq t df
 * amp:{"x":[A0..A(N/2)],"y":[...],"z":[...]} (mm). */
int proto_msg_spectrum(proto_jsonw *buf, const char *stream, const char *marker_name, uint64_t n,
		       const dsp_spectrum_out *s);

/* "event" message. kind: "start" "end" "gap" "filled" "reset" "unknown_class" "rejected" ...
 * seq < 0 writes "seq":null; marker NULL writes "marker":null; detail NULL writes "". */
int proto_msg_event(proto_jsonw *buf, const char *stream, uint64_t n, const char *kind,
		    int64_t seq, const char *marker, const char *detail);

/* The "restart" event of a stream resumed after a daemon restart: proto_msg_event's fields (kind
 * "restart", seq = first, the first frame after the outage) plus "lost" (frames after the
 * feeder's last one before the outage, last_before, up to first: first - last_before - 1, 0 when
 * none) and "missing": [last_before + 1, first - 1], or null when none was lost. */
int proto_msg_event_restart(proto_jsonw *buf, const char *stream, uint64_t n, uint64_t last_before,
			    uint64_t first, const char *detail);

/* The wire name of an engine event kind: "start" "end" "gap" "filled" "reset" "unknown_class";
 * "unknown" for a value outside the enum. Static storage. */
const char *proto_event_kind_name(dsp_event_kind kind);

/* One stream's counters for the "stats" message (filled in by the daemon). */
typedef struct proto_stats_stream {
	const char *stream;
	uint64_t frames_in;      /* ingest frames accepted */
	uint64_t frames_out;     /* live frames published */
	uint64_t settled_out;    /* settled frames published */
	uint64_t rejected;       /* ingest messages rejected */
	uint64_t filled;         /* marker samples gap-filled */
	uint64_t dropped;        /* messages dropped (publish queue full) */
	uint64_t missing_seq;    /* frames the input skipped (seq jumps) */
	size_t n_spectrum;       /* markers whose spectrum rows are being computed */
	const char *const *spectrum; /* their names (may be NULL when n_spectrum is 0) */
	double latency_p50_ms;   /* ingest -> publish of live frames; NaN = no data (null) */
	double latency_p99_ms;
	uint64_t spikes;         /* marker samples with a spike replaced (config "spikes") */
	uint64_t restart_lost;   /* frames lost in daemon restarts (the "restart" events' "lost") */
} proto_stats_stream;

/* "stats" message: v type n t (daemon uptime s) streams:[{stream frames_in frames_out settled_out
 * rejected filled dropped latency_p50_ms latency_p99_ms}, ...]. */
int proto_msg_stats(proto_jsonw *buf, uint64_t n, double t, const proto_stats_stream *st,
		    size_t n_streams);

/* Ingest messages (feeders -> daemon), numbers written losslessly (proto_jsonw_double_exact).
 * "stream": v type stream rate units markers, plus "classes":{name:class} for the non-NULL
 * entries of classes (classes may be NULL) and "parents":{name:parent name} for parents[i] >= 0
 * (parents may be NULL). */
int proto_msg_ingest_stream(proto_jsonw *buf, const char *stream, double rate, const char *units,
			    size_t n_markers, const char *const *markers,
			    const char *const *classes, const int *parents);

/* Ingest "frame": v type stream seq t pos ([x,y,z] per marker, null if any coordinate is NaN).
 * t NaN omits "t". pos: 3*n_markers mm. */
int proto_msg_ingest_frame(proto_jsonw *buf, const char *stream, uint64_t seq, double t,
			   size_t n_markers, const double *pos);

/* Ingest "end": v type stream. */
int proto_msg_ingest_end(proto_jsonw *buf, const char *stream);

/* NDJSON: proto_msg_ndjson_begin writes {"topic":"<topic>","msg": and proto_msg_ndjson_end
 * writes }\n. Between them exactly one message encoder call. */
int proto_msg_ndjson_begin(proto_jsonw *buf, const char *topic);
int proto_msg_ndjson_end(proto_jsonw *buf);

/* One NDJSON line {"topic":"<topic>","msg":<msg>}\n around an already-encoded message of len
 * bytes (copied verbatim). */
int proto_msg_ndjson_line(proto_jsonw *buf, const char *topic, const char *msg, size_t len);

#endif
