/* proto/msg.c — encoders of the published v1 messages (see msg.h and proto/PROTOCOL.md).
 * Straight-line calls into the jsonw writer; arrays follow the stream's marker order; the only
 * policy here is null handling (NaN -> null, a marker with any NaN coordinate -> null).
 */
#include "proto/msg.h"

#include <errno.h>
#include <math.h>
#include <string.h>

int proto_topic(char *out, size_t outlen, proto_topic_kind kind, const char *stream,
		const char *marker)
{
	static const char *const prefix[] = {
		[PROTO_TOPIC_FRAME] = "frame.",       [PROTO_TOPIC_SETTLED] = "settled.",
		[PROTO_TOPIC_BANDS] = "bands.",       [PROTO_TOPIC_SPECTRUM] = "spectrum.",
		[PROTO_TOPIC_EVENT] = "event.",       [PROTO_TOPIC_STREAM] = "stream.",
		[PROTO_TOPIC_STATS] = "stats",
	};
	if (!out || outlen == 0)
		return -EINVAL;
	out[0] = '\0';
	if ((unsigned)kind > PROTO_TOPIC_STATS)
		return -EINVAL;
	if (kind == PROTO_TOPIC_STATS) {
		if (outlen < 6)
			return -ENAMETOOLONG;
		memcpy(out, "stats", 6);
		return 5;
	}
	if (!stream || !stream[0])
		return -EINVAL;
	if (kind == PROTO_TOPIC_SPECTRUM && (!marker || !marker[0]))
		return -EINVAL;
	size_t lp = strlen(prefix[kind]), ls = strlen(stream);
	size_t lm = kind == PROTO_TOPIC_SPECTRUM ? strlen(marker) + 1 : 0;
	if (lp + ls + lm + 1 > outlen)
		return -ENAMETOOLONG;
	memcpy(out, prefix[kind], lp);
	memcpy(out + lp, stream, ls);
	if (lm) {
		out[lp + ls] = '.';
		memcpy(out + lp + ls + 1, marker, lm - 1);
	}
	out[lp + ls + lm] = '\0';
	return (int)(lp + ls + lm);
}

proto_topic_kind proto_topic_of_tier(dsp_tier tier)
{
	return tier == DSP_TIER_SETTLED ? PROTO_TOPIC_SETTLED : PROTO_TOPIC_FRAME;
}

const char *proto_event_kind_name(dsp_event_kind kind)
{
	switch (kind) {
	case DSP_EVENT_START: return "start";
	case DSP_EVENT_END: return "end";
	case DSP_EVENT_GAP: return "gap";
	case DSP_EVENT_FILLED: return "filled";
	case DSP_EVENT_RESET: return "reset";
	case DSP_EVENT_UNKNOWN_CLASS: return "unknown_class";
	}
	return "unknown";
}

/* {"v":1,"type":"<type>","stream":"<s>" — the common head of every message. */
static void msg_head(proto_jsonw *w, const char *type, const char *stream)
{
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_u64(w, "v", PROTO_VERSION);
	proto_jsonw_kv_str(w, "type", type);
	if (stream)
		proto_jsonw_kv_str(w, "stream", stream);
}

static void msg_doubles(proto_jsonw *w, const char *key, const double *v, size_t n)
{
	proto_jsonw_key(w, key);
	proto_jsonw_arr_begin(w);
	proto_jsonw_doubles(w, v, n);
	proto_jsonw_arr_end(w);
}

static void msg_strings(proto_jsonw *w, const char *key, const char *const *v, size_t n)
{
	proto_jsonw_key(w, key);
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < n; i++)
		proto_jsonw_str(w, v ? v[i] : NULL);
	proto_jsonw_arr_end(w);
}

/* [[x,y,z] | null, ...]: all_null_only = 0: null when any component is NaN (positions);
 * 1: null only when all three are NaN, NaN components become null (band values). */
static void msg_xyz(proto_jsonw *w, const char *key, const double *v, size_t n, int all_null_only)
{
	proto_jsonw_key(w, key);
	proto_jsonw_reserve(w, n * (3 * (PROTO_JSONW_DOUBLE_MAX + 1) + 3) + 2);
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < n; i++) {
		const double *p = v + 3 * i;
		int nan = isnan(p[0]) + isnan(p[1]) + isnan(p[2]);
		if (all_null_only ? nan == 3 : nan > 0) {
			proto_jsonw_null(w);
			continue;
		}
		proto_jsonw_arr_begin(w);
		proto_jsonw_double(w, p[0]);
		proto_jsonw_double(w, p[1]);
		proto_jsonw_double(w, p[2]);
		proto_jsonw_arr_end(w);
	}
	proto_jsonw_arr_end(w);
}

int proto_msg_stream(proto_jsonw *w, const char *stream, const dsp_engine_info *info,
		     const char *units, uint64_t n)
{
	size_t nm = info->n_markers;
	msg_head(w, "stream", stream);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_double(w, "rate", info->rate);
	proto_jsonw_kv_str(w, "units", units ? units : "mm");
	msg_strings(w, "markers", info->markers, nm);
	msg_strings(w, "classes", info->classes, nm);
	msg_doubles(w, "cutoff_hz", info->cutoff_hz, info->cutoff_hz ? nm : 0);
	proto_jsonw_kv_i64(w, "order", info->order);
	if (info->method == DSP_METHOD_FFT) /* only then: the iir stream message stays as it was */
		proto_jsonw_kv_str(w, "method", "fft");
	msg_doubles(w, "delay_s", info->delay_s, info->delay_s ? nm : 0);
	if (info->settled_cutoff_hz)
		msg_doubles(w, "settled_cutoff_hz", info->settled_cutoff_hz, nm);
	proto_jsonw_kv_u64(w, "settle_frames", info->settle_frames);
	size_t b = info->block_frames ? info->block_frames : 1;
	proto_jsonw_kv_u64(w, "block_frames", b);
	proto_jsonw_key(w, "latency_frames");
	proto_jsonw_arr_begin(w);
	proto_jsonw_u64(w, (uint64_t)info->settle_frames + info->spike_frames);
	proto_jsonw_u64(w, (uint64_t)info->settle_frames + b - 1 + info->spike_frames);
	proto_jsonw_arr_end(w);
	proto_jsonw_key(w, "window");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_u64(w, "n", info->window_n);
	proto_jsonw_kv_str(w, "kind", info->window == DSP_WINDOW_RECT ? "rect" : "hann");
	proto_jsonw_obj_end(w);
	proto_jsonw_kv_double(w, "noise_floor_hz", info->noise_floor_hz);
	proto_jsonw_kv_u64(w, "bands_every", info->bands_every);
	msg_doubles(w, "probes_hz", info->probes_hz, info->probes_hz ? info->n_probes : 0);
	proto_jsonw_kv_u64(w, "max_gap_frames", info->max_gap_frames);
	if (info->spike_frames) /* only with the spike stage on: the message is unchanged without */
		proto_jsonw_kv_u64(w, "spike_frames", info->spike_frames);
	return proto_jsonw_obj_end(w);
}

int proto_msg_frame(proto_jsonw *w, const char *stream, uint64_t n, const dsp_frame_out *f)
{
	size_t nm = f->n_markers;
	msg_head(w, "frame", stream);
	proto_jsonw_kv_str(w, "tier", f->tier == DSP_TIER_SETTLED ? "settled" : "live");
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_u64(w, "seq", f->seq);
	proto_jsonw_kv_double(w, "t", f->t);
	msg_xyz(w, "pos", f->pos, nm, 0);
	msg_doubles(w, "speed", f->speed, nm);
	msg_doubles(w, "accel", f->accel, nm);
	proto_jsonw_key(w, "filled");
	proto_jsonw_reserve(w, 6 * nm + 2);
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < nm; i++)
		proto_jsonw_bool(w, f->filled && f->filled[i]);
	proto_jsonw_arr_end(w);
	if (f->raw)
		msg_xyz(w, "raw", f->raw, nm, 0);
	if (f->raw_speed)
		msg_doubles(w, "raw_speed", f->raw_speed, nm);
	if (f->raw_accel)
		msg_doubles(w, "raw_accel", f->raw_accel, nm);
	return proto_jsonw_obj_end(w);
}

int proto_msg_bands(proto_jsonw *w, const char *stream, uint64_t n, const dsp_bands_out *b)
{
	size_t nm = b->n_markers;
	msg_head(w, "bands", stream);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_u64(w, "seq", b->seq);
	proto_jsonw_kv_double(w, "t", b->t);
	msg_xyz(w, "region1", b->region1, nm, 1);
	msg_xyz(w, "region2", b->region2, nm, 1);
	msg_xyz(w, "region3", b->region3, nm, 1);
	proto_jsonw_key(w, "probes");
	proto_jsonw_arr_begin(w);
	for (size_t p = 0; p < b->n_probes; p++) {
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_double(w, "hz", b->probe_hz[p]);
		msg_xyz(w, "amp", b->probe_amp + p * 3 * nm, nm, 1);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_arr_end(w);
	return proto_jsonw_obj_end(w);
}

int proto_msg_spectrum(proto_jsonw *w, const char *stream, const char *marker_name, uint64_t n,
		       const dsp_spectrum_out *s)
{
	static const char *const axis[3] = { "x", "y", "z" };
	msg_head(w, "spectrum", stream);
	proto_jsonw_kv_str(w, "marker", marker_name);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_u64(w, "seq", s->seq);
	proto_jsonw_kv_double(w, "t", s->t);
	proto_jsonw_kv_double(w, "df", s->df);
	proto_jsonw_key(w, "amp");
	proto_jsonw_obj_begin(w);
	for (size_t c = 0; c < 3; c++)
		msg_doubles(w, axis[c], s->amp + c * s->n_bins, s->n_bins);
	proto_jsonw_obj_end(w);
	return proto_jsonw_obj_end(w);
}

int proto_msg_event(proto_jsonw *w, const char *stream, uint64_t n, const char *kind,
		    int64_t seq, const char *marker, const char *detail)
{
	msg_head(w, "event", stream);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_str(w, "kind", kind);
	proto_jsonw_key(w, "seq");
	if (seq < 0)
		proto_jsonw_null(w);
	else
		proto_jsonw_i64(w, seq);
	proto_jsonw_kv_str(w, "marker", marker);
	proto_jsonw_kv_str(w, "detail", detail ? detail : "");
	return proto_jsonw_obj_end(w);
}

int proto_msg_event_restart(proto_jsonw *w, const char *stream, uint64_t n, uint64_t last_before,
			    uint64_t first, const char *detail)
{
	uint64_t lost = first > last_before + 1 ? first - last_before - 1 : 0;
	msg_head(w, "event", stream);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_str(w, "kind", "restart");
	proto_jsonw_kv_u64(w, "seq", first);
	proto_jsonw_kv_str(w, "marker", NULL);
	proto_jsonw_kv_str(w, "detail", detail ? detail : "");
	proto_jsonw_kv_u64(w, "lost", lost);
	proto_jsonw_key(w, "missing");
	if (lost) {
		proto_jsonw_arr_begin(w);
		proto_jsonw_u64(w, last_before + 1);
		proto_jsonw_u64(w, first - 1);
		proto_jsonw_arr_end(w);
	} else {
		proto_jsonw_null(w);
	}
	return proto_jsonw_obj_end(w);
}

int proto_msg_stats(proto_jsonw *w, uint64_t n, double t, const proto_stats_stream *st,
		    size_t n_streams)
{
	msg_head(w, "stats", NULL);
	proto_jsonw_kv_u64(w, "n", n);
	proto_jsonw_kv_double(w, "t", t);
	proto_jsonw_key(w, "streams");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < n_streams; i++) {
		const proto_stats_stream *s = &st[i];
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_str(w, "stream", s->stream);
		proto_jsonw_kv_u64(w, "frames_in", s->frames_in);
		proto_jsonw_kv_u64(w, "frames_out", s->frames_out);
		proto_jsonw_kv_u64(w, "settled_out", s->settled_out);
		proto_jsonw_kv_u64(w, "rejected", s->rejected);
		proto_jsonw_kv_u64(w, "filled", s->filled);
		proto_jsonw_kv_u64(w, "dropped", s->dropped);
		proto_jsonw_kv_u64(w, "missing_seq", s->missing_seq);
		proto_jsonw_kv_u64(w, "restart_lost", s->restart_lost);
		proto_jsonw_kv_u64(w, "spikes", s->spikes);
		proto_jsonw_key(w, "spectrum");
		proto_jsonw_arr_begin(w);
		for (size_t k = 0; k < s->n_spectrum; k++)
			proto_jsonw_str(w, s->spectrum[k]);
		proto_jsonw_arr_end(w);
		proto_jsonw_kv_double(w, "latency_p50_ms", s->latency_p50_ms);
		proto_jsonw_kv_double(w, "latency_p99_ms", s->latency_p99_ms);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_arr_end(w);
	return proto_jsonw_obj_end(w);
}

int proto_msg_ingest_stream(proto_jsonw *w, const char *stream, double rate, const char *units,
			    size_t n_markers, const char *const *markers,
			    const char *const *classes, const int *parents)
{
	msg_head(w, "stream", stream);
	proto_jsonw_key(w, "rate");
	proto_jsonw_double_exact(w, rate);
	proto_jsonw_kv_str(w, "units", units ? units : "mm");
	msg_strings(w, "markers", markers, n_markers);
	if (classes) {
		proto_jsonw_key(w, "classes");
		proto_jsonw_obj_begin(w);
		for (size_t i = 0; i < n_markers; i++)
			if (classes[i])
				proto_jsonw_kv_str(w, markers[i], classes[i]);
		proto_jsonw_obj_end(w);
	}
	if (parents) {
		proto_jsonw_key(w, "parents");
		proto_jsonw_obj_begin(w);
		for (size_t i = 0; i < n_markers; i++)
			if (parents[i] >= 0 && (size_t)parents[i] < n_markers)
				proto_jsonw_kv_str(w, markers[i], markers[parents[i]]);
		proto_jsonw_obj_end(w);
	}
	return proto_jsonw_obj_end(w);
}

int proto_msg_ingest_frame(proto_jsonw *w, const char *stream, uint64_t seq, double t,
			   size_t n_markers, const double *pos)
{
	msg_head(w, "frame", stream);
	proto_jsonw_kv_u64(w, "seq", seq);
	if (!isnan(t)) {
		proto_jsonw_key(w, "t");
		proto_jsonw_double_exact(w, t);
	}
	proto_jsonw_key(w, "pos");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < n_markers; i++) {
		const double *p = pos + 3 * i;
		if (isnan(p[0]) || isnan(p[1]) || isnan(p[2])) {
			proto_jsonw_null(w);
			continue;
		}
		proto_jsonw_arr_begin(w);
		for (int c = 0; c < 3; c++)
			proto_jsonw_double_exact(w, p[c]);
		proto_jsonw_arr_end(w);
	}
	proto_jsonw_arr_end(w);
	return proto_jsonw_obj_end(w);
}

int proto_msg_ingest_end(proto_jsonw *w, const char *stream)
{
	msg_head(w, "end", stream);
	return proto_jsonw_obj_end(w);
}

int proto_msg_ndjson_begin(proto_jsonw *w, const char *topic)
{
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_str(w, "topic", topic);
	return proto_jsonw_key(w, "msg");
}

int proto_msg_ndjson_end(proto_jsonw *w)
{
	proto_jsonw_obj_end(w);
	if (proto_jsonw_reserve(w, 1))
		return w->err;
	w->data[w->len++] = '\n';
	w->comma = false; /* the next line starts fresh */
	return 0;
}

int proto_msg_ndjson_line(proto_jsonw *w, const char *topic, const char *msg, size_t len)
{
	proto_msg_ndjson_begin(w, topic);
	proto_jsonw_raw(w, msg, len);
	return proto_msg_ndjson_end(w);
}
