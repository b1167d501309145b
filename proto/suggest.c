/* proto/suggest.c — cut-off suggestion: per-marker residual analysis on worker threads, then the
 * class medians, and the JSON reply (see suggest.h). Threads take markers from a shared counter,
 * each with its own workspace; results land in per-marker slots, so the output does not depend on
 * the thread count.
 */
#include "proto/suggest.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct job {
	proto_suggest *s;
	const double *frames;
	atomic_size_t next;
	atomic_int err;
} job;

static void *work(void *arg)
{
	job *j = arg;
	proto_suggest *s = j->s;
	dsp_residual *ws = dsp_residual_create(s->rate, s->order, s->noise_floor_hz,
					       s->n_frames ? s->n_frames : 1);
	if (!ws) {
		atomic_store(&j->err, -ENOMEM);
		return NULL;
	}
	size_t m;
	while ((m = atomic_fetch_add(&j->next, 1)) < s->n_markers) {
		int r = dsp_suggest_marker_run(ws, j->frames + 3 * m, s->n_frames, 3 * s->n_markers,
					       &s->m[m]);
		if (r < 0)
			atomic_store(&j->err, r);
	}
	dsp_residual_destroy(&ws);
	return NULL;
}

int proto_suggest_run(proto_suggest *s, const double *frames, int threads, char *err,
		      size_t errlen)
{
	/* the workspace's own checks, with a reason the user can act on */
	dsp_residual *probe = dsp_residual_create(s->rate, s->order, s->noise_floor_hz, 1);
	if (!probe) {
		if (err && errlen)
			snprintf(err, errlen, "residual analysis needs a grid of 0.1 Hz steps up to 0.45 x rate (%g Hz) with at least two points from noise_floor_hz (%g Hz) on, and at most %d points",
				 0.45 * s->rate, s->noise_floor_hz, DSP_RESIDUAL_MAX_GRID);
		return -EINVAL;
	}
	dsp_residual_destroy(&probe);
	job j = { .s = s, .frames = frames };
	atomic_init(&j.next, 0);
	atomic_init(&j.err, 0);
	if (threads < 1)
		threads = 1;
	if ((size_t)threads > s->n_markers)
		threads = s->n_markers ? (int)s->n_markers : 1;
	pthread_t tid[16];
	int started = 0;
	if (threads > 16)
		threads = 16;
	for (int i = 1; i < threads; i++)
		if (pthread_create(&tid[started], NULL, work, &j) == 0)
			started++;
	work(&j); /* this thread takes part */
	for (int i = 0; i < started; i++)
		pthread_join(tid[i], NULL);
	int r = atomic_load(&j.err);
	if (r < 0) {
		if (err && errlen)
			snprintf(err, errlen, "residual analysis: out of memory");
		return r;
	}
	if (dsp_suggest_classes(s->m, s->n_markers, s->cls, s->n_classes, s->c) < 0) {
		if (err && errlen)
			snprintf(err, errlen, "residual analysis: out of memory");
		return -ENOMEM;
	}
	return 0;
}

const char *proto_suggest_status_name(dsp_residual_status st)
{
	return st == DSP_RESIDUAL_OK ? "ok" : st == DSP_RESIDUAL_SHORT ? "short" : "noise";
}

int proto_suggest_encode(const proto_suggest *s, proto_jsonw *w)
{
	static const char *const axis[3] = { "x", "y", "z" };
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_i64(w, "v", 1);
	proto_jsonw_kv_str(w, "type", "suggest");
	if (s->stream)
		proto_jsonw_kv_str(w, "stream", s->stream);
	proto_jsonw_kv_double(w, "rate", s->rate);
	proto_jsonw_kv_i64(w, "order", s->order);
	proto_jsonw_kv_u64(w, "frames", s->n_frames);
	proto_jsonw_kv_double(w, "step_hz", DSP_RESIDUAL_STEP_HZ);
	proto_jsonw_key(w, "fit_hz");
	proto_jsonw_arr_begin(w);
	proto_jsonw_double(w, dsp_residual_fit_from(s->rate, s->noise_floor_hz));
	proto_jsonw_double(w, 0.45 * s->rate);
	proto_jsonw_arr_end(w);
	proto_jsonw_key(w, "markers");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < s->n_markers; i++) {
		const dsp_suggest_marker *m = &s->m[i];
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_str(w, "name", s->markers[i]);
		proto_jsonw_kv_str(w, "class", s->class_names[s->cls[i]]);
		proto_jsonw_kv_double(w, "cutoff_hz", s->current_hz[i]);
		proto_jsonw_kv_str(w, "status", proto_suggest_status_name(m->status));
		proto_jsonw_kv_double(w, "suggested_hz", m->cutoff_hz);
		if (m->axis >= 0)
			proto_jsonw_kv_str(w, "axis", axis[m->axis]);
		else
			proto_jsonw_key(w, "axis"), proto_jsonw_null(w);
		proto_jsonw_kv_double(w, "noise_mm", m->noise_rms);
		proto_jsonw_kv_double(w, "power_below", m->power_below);
		proto_jsonw_key(w, "axes");
		proto_jsonw_arr_begin(w);
		for (int a = 0; a < 3; a++) {
			proto_jsonw_obj_begin(w);
			proto_jsonw_kv_str(w, "status", proto_suggest_status_name(m->ax[a].status));
			proto_jsonw_kv_double(w, "suggested_hz", m->ax[a].cutoff_hz);
			proto_jsonw_kv_double(w, "noise_mm", m->ax[a].noise_rms);
			proto_jsonw_kv_u64(w, "samples", m->ax[a].n_used);
			proto_jsonw_kv_u64(w, "runs", m->ax[a].n_runs);
			proto_jsonw_obj_end(w);
		}
		proto_jsonw_arr_end(w);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_arr_end(w);
	proto_jsonw_key(w, "classes");
	proto_jsonw_arr_begin(w);
	for (size_t c = 0; c < s->n_classes; c++) {
		const dsp_suggest_class *k = &s->c[c];
		if (!k->n_markers)
			continue;
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_str(w, "class", s->class_names[c]);
		proto_jsonw_kv_double(w, "cutoff_hz", s->class_current_hz[c]);
		proto_jsonw_kv_double(w, "suggested_hz", k->cutoff_hz);
		proto_jsonw_kv_u64(w, "markers", k->n_markers);
		proto_jsonw_kv_u64(w, "with_cutoff", k->n_ok);
		proto_jsonw_kv_double(w, "noise_mm", k->noise_rms);
		proto_jsonw_kv_double(w, "power_below", k->power_below);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_arr_end(w);
	return proto_jsonw_obj_end(w);
}
