/* daemon/recent.c — ring of a stream's newest raw frames and the `suggest` control reply
 * (see recent.h). The analysis runs on the worker's thread (one thread: workers share the CPUs),
 * over a copy of the ring in time order, so the stream's frames wait while it runs
 * (about 0.1 s for 58 markers x 10 s at 120 Hz).
 */
#include "daemon/recent.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/hampel.h"
#include "proto/suggest.h"

struct daemon_recent {
	size_t n, w;            /* markers, frames kept */
	double rate;
	double *ring;           /* w x 3n */
	size_t count;           /* frames pushed (ring index = count % w) */
	int have_seq;
	uint64_t last_seq;
};

daemon_recent *daemon_recent_create(size_t n_markers, double rate)
{
	if (!n_markers || !(rate > 0))
		return NULL;
	double w = round(DAEMON_RECENT_WINDOW_S * rate);
	double cap = floor((double)DAEMON_RECENT_MAX_DOUBLES / (3.0 * (double)n_markers));
	if (w > cap)
		w = cap;
	if (w < 1)
		w = 1;
	daemon_recent *r = calloc(1, sizeof(*r));
	if (!r)
		return NULL;
	r->n = n_markers;
	r->w = (size_t)w;
	r->rate = rate;
	r->ring = malloc(r->w * 3 * n_markers * sizeof(double));
	if (!r->ring) {
		free(r);
		return NULL;
	}
	return r;
}

void daemon_recent_destroy(daemon_recent **r)
{
	if (!r || !*r)
		return;
	free((*r)->ring);
	free(*r);
	*r = NULL;
}

static void put(daemon_recent *r, const double *pos)
{
	double *row = r->ring + (r->count % r->w) * 3 * r->n;
	if (pos)
		memcpy(row, pos, 3 * r->n * sizeof(double));
	else
		for (size_t i = 0; i < 3 * r->n; i++)
			row[i] = NAN;
	r->count++;
}

void daemon_recent_push(daemon_recent *r, uint64_t seq, const double *pos)
{
	if (r->have_seq && seq > r->last_seq + 1) {
		uint64_t miss = seq - r->last_seq - 1;
		for (uint64_t i = 0; i < miss && i < r->w; i++)
			put(r, NULL);
	}
	r->have_seq = 1;
	r->last_seq = seq;
	put(r, pos);
}

int daemon_recent_suggest(const daemon_recent *r, const char *stream, const dsp_engine_info *in,
			  const dsp_engine_config *cfg, proto_jsonw *w, char *err, size_t errlen)
{
	size_t nf = r->count < r->w ? r->count : r->w, n = r->n, row = 3 * n;
	double *fr = malloc((nf ? nf : 1) * row * sizeof(double));
	dsp_suggest_marker *m = calloc(n, sizeof(*m));
	int *cls = calloc(n, sizeof(*cls));
	dsp_suggest_class *cl = calloc(DSP_CLASS_MAX, sizeof(*cl));
	const char *cn[DSP_CLASS_MAX];
	double cc[DSP_CLASS_MAX];
	int rc = -ENOMEM;
	if (!fr || !m || !cls || !cl) {
		snprintf(err, errlen, "out of memory");
		goto done;
	}
	size_t first = r->count - nf;
	for (size_t i = 0; i < nf; i++)
		memcpy(fr + i * row, r->ring + ((first + i) % r->w) * row, row * sizeof(double));
	if (cfg->spikes.on)
		dsp_hampel_apply(fr, nf, row, row, cfg->spikes.k, cfg->spikes.t, cfg->spikes.min_mm,
				 NULL);
	for (size_t i = 0; i < n; i++) {
		int c = dsp_class_table_find(&cfg->classes, in->classes[i]);
		cls[i] = c < 0 ? 0 : c;
	}
	for (size_t c = 0; c < cfg->classes.n; c++) {
		cn[c] = cfg->classes.cls[c].name;
		cc[c] = cfg->classes.cls[c].cutoff_hz;
	}
	proto_suggest s = {
		.stream = stream, .rate = r->rate, .order = in->order,
		.noise_floor_hz = in->noise_floor_hz, .n_frames = nf, .n_markers = n,
		.markers = in->markers, .cls = cls, .current_hz = in->cutoff_hz, .m = m,
		.n_classes = cfg->classes.n, .class_names = cn, .class_current_hz = cc, .c = cl,
	};
	rc = proto_suggest_run(&s, fr, 1, err, errlen);
	if (rc == 0)
		rc = proto_suggest_encode(&s, w);
	if (rc == -ENOMEM && !err[0])
		snprintf(err, errlen, "out of memory");
done:
	free(fr);
	free(m);
	free(cls);
	free(cl);
	return rc;
}
