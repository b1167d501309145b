/* proto/suggest.h — the cut-off suggestion as JSON: what `mocap-ctl suggest` replies and
 * `mocap-clean --suggest-cutoffs --ndjson` prints (proto/PROTOCOL.md, "Residual analysis"), and
 * the analysis of a frame block shared by both (per-marker work split over threads).
 */
#ifndef MOCAP_PROTO_SUGGEST_H
#define MOCAP_PROTO_SUGGEST_H

#include <stddef.h>

#include "dsp/suggest.h"
#include "proto/jsonw.h"

typedef struct proto_suggest {
	const char *stream;              /* borrowed */
	double rate;
	int order;
	double noise_floor_hz;
	size_t n_frames;
	size_t n_markers;
	const char *const *markers;      /* borrowed names */
	const int *cls;                  /* class index per marker */
	const double *current_hz;        /* current cut-off per marker */
	dsp_suggest_marker *m;           /* n_markers results (owned by the caller) */
	size_t n_classes;
	const char *const *class_names;  /* n_classes */
	const double *class_current_hz;  /* n_classes */
	dsp_suggest_class *c;            /* n_classes results */
} proto_suggest;

/* Analyse frames (n_frames x n_markers x 3 mm, NaN = missing) into s->m and s->c with up to
 * threads threads (>= 1). s->rate, order, noise_floor_hz, n_frames, n_markers, cls, n_classes,
 * m and c must be set. 0, -EINVAL (rate/order/noise floor the analysis cannot use: err says why)
 * or -ENOMEM. */
int proto_suggest_run(proto_suggest *s, const double *frames, int threads, char *err,
		      size_t errlen);

/* Append {"type":"suggest",...} (layout in PROTOCOL.md). Returns the writer's error. */
int proto_suggest_encode(const proto_suggest *s, proto_jsonw *w);

/* "ok", "short" or "noise". */
const char *proto_suggest_status_name(dsp_residual_status st);

#endif
