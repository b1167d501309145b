/* dsp/fftsettle.c — whole-segment store for the fft settled tier (see fftsettle.h).
 * Instants are stored row-wise as pushed (3n positions, n flags, seq, t); at flush each channel's
 * runs are gathered into one scratch column, cleaned, and scattered back, then rows go out.
 */
#include "dsp/fftsettle.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/fftclean.h"

struct dsp_fftsettle {
	size_t n, ch;            /* markers, channels (3n) */
	double fs;
	int order;
	const double *cutoff;    /* borrowed, n */
	size_t count, cap;       /* instants held / room for */
	double *pos;             /* cap * ch */
	unsigned char *flags;    /* cap * n */
	uint64_t *seq;           /* cap */
	double *t;               /* cap */
	double *col;             /* cap: one channel's run, gathered */
	dsp_fftclean *fft;
};

dsp_fftsettle *dsp_fftsettle_create(size_t n_markers, double fs, int order, const double *cutoff)
{
	if (n_markers < 1 || n_markers > (1u << 16) || !(fs > 0) || order < 1 || order > 8 ||
	    !cutoff)
		return NULL;
	dsp_fftsettle *s = calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	s->n = n_markers;
	s->ch = 3 * n_markers;
	s->fs = fs;
	s->order = order;
	s->cutoff = cutoff;
	s->fft = dsp_fftclean_create();
	if (!s->fft)
		dsp_fftsettle_destroy(&s);
	return s;
}

void dsp_fftsettle_destroy(dsp_fftsettle **sp)
{
	if (!sp || !*sp)
		return;
	dsp_fftsettle *s = *sp;
	free(s->pos);
	free(s->flags);
	free(s->seq);
	free(s->t);
	free(s->col);
	dsp_fftclean_destroy(&s->fft);
	free(s);
	*sp = NULL;
}

/* Grow every array to cap instants; on failure the arrays already grown stay valid. */
static int grow(dsp_fftsettle *s, size_t cap)
{
	if (cap > SIZE_MAX / (s->ch * sizeof(double)))
		return -ENOMEM;
	double *p = realloc(s->pos, cap * s->ch * sizeof(double));
	if (!p)
		return -ENOMEM;
	s->pos = p;
	unsigned char *f = realloc(s->flags, cap * s->n);
	if (!f)
		return -ENOMEM;
	s->flags = f;
	uint64_t *q = realloc(s->seq, cap * sizeof(uint64_t));
	if (!q)
		return -ENOMEM;
	s->seq = q;
	double *t = realloc(s->t, cap * sizeof(double));
	if (!t)
		return -ENOMEM;
	s->t = t;
	double *c = realloc(s->col, cap * sizeof(double));
	if (!c)
		return -ENOMEM;
	s->col = c;
	s->cap = cap;
	return 0;
}

int dsp_fftsettle_push(dsp_fftsettle *s, const double *raw, uint64_t seq, double t,
		       const unsigned char *flags)
{
	if (s->count == s->cap) {
		size_t cap = s->cap ? 2 * s->cap : 1024;
		if (cap < s->cap || grow(s, cap) < 0)
			return -ENOMEM;
	}
	size_t i = s->count++;
	memcpy(s->pos + i * s->ch, raw, s->ch * sizeof(double));
	memcpy(s->flags + i * s->n, flags, s->n);
	s->seq[i] = seq;
	s->t[i] = t;
	return 0;
}

/* Clean channel c's run of instants [a, b). */
static int clean_run(dsp_fftsettle *s, size_t c, size_t a, size_t b)
{
	size_t len = b - a;
	for (size_t i = 0; i < len; i++)
		s->col[i] = s->pos[(a + i) * s->ch + c];
	int r = dsp_fftclean_run(s->fft, s->col, len, s->fs, s->cutoff[c / 3], s->order);
	if (r < 0)
		return r;
	for (size_t i = 0; i < len; i++)
		s->pos[(a + i) * s->ch + c] = s->col[i];
	return 0;
}

int dsp_fftsettle_flush(dsp_fftsettle *s, dsp_settle_cb cb, void *ud)
{
	int rc = 0;
	for (size_t c = 0; c < s->ch; c++) {
		size_t a = 0;
		while (a < s->count) {
			while (a < s->count && isnan(s->pos[a * s->ch + c]))
				a++;
			size_t b = a;
			while (b < s->count && !isnan(s->pos[b * s->ch + c]))
				b++;
			if (b > a) {
				int r = clean_run(s, c, a, b);
				if (r < 0 && rc == 0)
					rc = r;
			}
			a = b;
		}
	}
	for (size_t i = 0; i < s->count; i++)
		cb(ud, s->seq[i], s->t[i], s->pos + i * s->ch, s->flags + i * s->n);
	s->count = 0;
	return rc;
}

size_t dsp_fftsettle_held(const dsp_fftsettle *s)
{
	return s ? s->count : 0;
}

size_t dsp_fftsettle_memory(const dsp_fftsettle *s)
{
	if (!s)
		return 0;
	return sizeof(*s) + s->cap * (s->ch * sizeof(double) + s->n + sizeof(uint64_t) +
				      2 * sizeof(double)) +
	       dsp_fftclean_memory(s->fft);
}
