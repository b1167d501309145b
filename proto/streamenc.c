/* proto/streamenc.c — one stream's topics, counters and messages (see streamenc.h). */
#include "proto/streamenc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { T_FRAME, T_SETTLED, T_BANDS, T_EVENT, T_STREAM, T_N };

struct proto_streamenc {
	char stream[PROTO_TOPIC_MAX];
	char topic[T_N][PROTO_TOPIC_MAX];
	char spec_topic[PROTO_TOPIC_MAX];
	uint64_t n[T_N];
	uint64_t *spec_n;             /* per marker */
	size_t n_markers;
	const char *const *markers;   /* borrowed */
	bool ndjson;
};

proto_streamenc *proto_streamenc_create(const char *stream, size_t n_markers,
					const char *const *markers, bool ndjson)
{
	if (!stream || strlen(stream) >= PROTO_TOPIC_MAX)
		return NULL;
	proto_streamenc *e = malloc(sizeof(*e));
	uint64_t *spec_n = calloc(n_markers ? n_markers : 1, sizeof(uint64_t));
	if (e) {
		*e = (proto_streamenc){ .spec_n = spec_n, .n_markers = n_markers, .markers = markers,
					.ndjson = ndjson };
	} else {
		free(spec_n);
		return NULL;
	}
	static const proto_topic_kind kinds[T_N] = { PROTO_TOPIC_FRAME, PROTO_TOPIC_SETTLED,
						     PROTO_TOPIC_BANDS, PROTO_TOPIC_EVENT,
						     PROTO_TOPIC_STREAM };
	int ok = e->spec_n != NULL;
	for (int t = 0; ok && t < T_N; t++)
		ok = proto_topic(e->topic[t], PROTO_TOPIC_MAX, kinds[t], stream, NULL) > 0;
	if (!ok) {
		proto_streamenc_destroy(&e);
		return NULL;
	}
	snprintf(e->stream, sizeof(e->stream), "%s", stream);
	return e;
}

void proto_streamenc_destroy(proto_streamenc **ep)
{
	proto_streamenc *e = ep ? *ep : NULL;
	if (ep)
		*ep = NULL;
	if (e)
		free(e->spec_n);
	free(e);
}

static void begin(const proto_streamenc *e, proto_jsonw *buf, const char *topic)
{
	proto_jsonw_reset(buf);
	if (e->ndjson)
		proto_msg_ndjson_begin(buf, topic);
}

static const char *end(const proto_streamenc *e, proto_jsonw *buf, const char *topic)
{
	if (e->ndjson)
		proto_msg_ndjson_end(buf);
	return topic;
}

const char *proto_streamenc_stream(proto_streamenc *e, proto_jsonw *buf,
				   const dsp_engine_info *info, const char *units)
{
	begin(e, buf, e->topic[T_STREAM]);
	proto_msg_stream(buf, e->stream, info, units, ++e->n[T_STREAM]);
	return end(e, buf, e->topic[T_STREAM]);
}

const char *proto_streamenc_frame(proto_streamenc *e, proto_jsonw *buf, const dsp_frame_out *f)
{
	int t = f->tier == DSP_TIER_LIVE ? T_FRAME : T_SETTLED;
	begin(e, buf, e->topic[t]);
	proto_msg_frame(buf, e->stream, ++e->n[t], f);
	return end(e, buf, e->topic[t]);
}

const char *proto_streamenc_bands(proto_streamenc *e, proto_jsonw *buf, const dsp_bands_out *b)
{
	begin(e, buf, e->topic[T_BANDS]);
	proto_msg_bands(buf, e->stream, ++e->n[T_BANDS], b);
	return end(e, buf, e->topic[T_BANDS]);
}

const char *proto_streamenc_spectrum(proto_streamenc *e, proto_jsonw *buf,
				     const dsp_spectrum_out *sp)
{
	/* the engine only reports markers it has; a bad index would be a bug upstream */
	const char *marker = sp->marker < e->n_markers ? e->markers[sp->marker] : "?";
	if (proto_topic(e->spec_topic, sizeof(e->spec_topic), PROTO_TOPIC_SPECTRUM, e->stream,
			marker) < 0)
		e->spec_topic[0] = 0;
	begin(e, buf, e->spec_topic);
	uint64_t n = sp->marker < e->n_markers ? ++e->spec_n[sp->marker] : 0;
	proto_msg_spectrum(buf, e->stream, marker, n, sp);
	return end(e, buf, e->spec_topic);
}

const char *proto_streamenc_event(proto_streamenc *e, proto_jsonw *buf, const char *kind,
				  int64_t seq, int marker, const char *detail)
{
	const char *name = marker >= 0 && (size_t)marker < e->n_markers && e->markers
				   ? e->markers[marker] : NULL;
	begin(e, buf, e->topic[T_EVENT]);
	proto_msg_event(buf, e->stream, ++e->n[T_EVENT], kind, seq, name, detail);
	return end(e, buf, e->topic[T_EVENT]);
}

const char *proto_streamenc_event_restart(proto_streamenc *e, proto_jsonw *buf,
					  uint64_t last_before, uint64_t first_after, const char *detail)
{
	begin(e, buf, e->topic[T_EVENT]);
	proto_msg_event_restart(buf, e->stream, ++e->n[T_EVENT], last_before, first_after, detail);
	return end(e, buf, e->topic[T_EVENT]);
}

const char *proto_streamenc_engine_event(proto_streamenc *e, proto_jsonw *buf,
					 const dsp_event_out *ev, const char *detail)
{
	return proto_streamenc_event(e, buf, proto_event_kind_name(ev->kind), (int64_t)ev->seq,
				     ev->marker, detail ? detail : ev->detail);
}
