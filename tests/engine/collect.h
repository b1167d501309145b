/* tests/engine/collect.h — a test sink that records every engine output in growable arrays. */
#ifndef MOCAP_TESTS_COLLECT_H
#define MOCAP_TESTS_COLLECT_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/engine.h"

typedef struct rec_frame {
	uint64_t seq;
	double t;
	double *pos, *speed, *accel, *raw, *raw_speed, *raw_accel;
	unsigned char *filled;
	uint64_t pushed; /* inputs pushed when it came out */
} rec_frame;

typedef struct rec_bands {
	uint64_t seq;
	double *r1, *r2, *r3, *probe;
	double probe_hz;
} rec_bands;

typedef struct collect {
	size_t n;
	rec_frame *live, *settled;
	size_t n_live, n_settled, cap_live, cap_settled;
	rec_bands *bands;
	size_t n_bands, cap_bands;
	int ev[8];
	char last_detail[8][256];
	size_t n_spectrum;
	double spec_amp_x_at; /* amp of x row at spec_bin */
	size_t spec_bin;
	uint64_t pushed;
} collect;

static double *dupd(const double *p, size_t k)
{
	if (!p)
		return NULL;
	double *q = malloc(k * sizeof(double));
	memcpy(q, p, k * sizeof(double));
	return q;
}

static void c_frame(void *ud, const dsp_frame_out *f)
{
	collect *c = ud;
	rec_frame **arr = f->tier == DSP_TIER_LIVE ? &c->live : &c->settled;
	size_t *nn = f->tier == DSP_TIER_LIVE ? &c->n_live : &c->n_settled;
	size_t *cap = f->tier == DSP_TIER_LIVE ? &c->cap_live : &c->cap_settled;
	if (*nn == *cap) {
		*cap = *cap ? 2 * *cap : 256;
		*arr = realloc(*arr, *cap * sizeof(rec_frame));
	}
	rec_frame *r = &(*arr)[(*nn)++];
	r->seq = f->seq;
	r->t = f->t;
	r->pos = dupd(f->pos, 3 * c->n);
	r->speed = dupd(f->speed, c->n);
	r->accel = dupd(f->accel, c->n);
	r->raw = dupd(f->raw, 3 * c->n);
	r->raw_speed = dupd(f->raw_speed, c->n);
	r->raw_accel = dupd(f->raw_accel, c->n);
	r->filled = malloc(c->n);
	memcpy(r->filled, f->filled, c->n);
	r->pushed = c->pushed;
}

static void c_bands(void *ud, const dsp_bands_out *b)
{
	collect *c = ud;
	if (c->n_bands == c->cap_bands) {
		c->cap_bands = c->cap_bands ? 2 * c->cap_bands : 64;
		c->bands = realloc(c->bands, c->cap_bands * sizeof(rec_bands));
	}
	rec_bands *r = &c->bands[c->n_bands++];
	r->seq = b->seq;
	r->r1 = dupd(b->region1, 3 * c->n);
	r->r2 = dupd(b->region2, 3 * c->n);
	r->r3 = dupd(b->region3, 3 * c->n);
	r->probe = dupd(b->probe_amp, 3 * c->n);
	r->probe_hz = b->n_probes ? b->probe_hz[0] : 0;
}

static void c_spectrum(void *ud, const dsp_spectrum_out *s)
{
	collect *c = ud;
	c->n_spectrum++;
	if (c->spec_bin < s->n_bins)
		c->spec_amp_x_at = s->amp[c->spec_bin];
}

static void c_event(void *ud, const dsp_event_out *e)
{
	collect *c = ud;
	if ((int)e->kind < 8) {
		c->ev[e->kind]++;
		snprintf(c->last_detail[e->kind], sizeof(c->last_detail[0]), "%s", e->detail);
	}
}

static void collect_free(collect *c)
{
	rec_frame *arrs[2] = { c->live, c->settled };
	size_t ns[2] = { c->n_live, c->n_settled };
	for (int a = 0; a < 2; a++) {
		for (size_t i = 0; i < ns[a]; i++) {
			rec_frame *r = &arrs[a][i];
			free(r->pos);
			free(r->speed);
			free(r->accel);
			free(r->raw);
			free(r->raw_speed);
			free(r->raw_accel);
			free(r->filled);
		}
		free(arrs[a]);
	}
	for (size_t i = 0; i < c->n_bands; i++) {
		free(c->bands[i].r1);
		free(c->bands[i].r2);
		free(c->bands[i].r3);
		free(c->bands[i].probe);
	}
	free(c->bands);
	memset(c, 0, sizeof(*c));
}

static dsp_engine_sink collect_sink(collect *c)
{
	dsp_engine_sink s = { c, c_frame, c_bands, c_spectrum, c_event };
	return s;
}

#endif
