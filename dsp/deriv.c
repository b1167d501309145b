/* dsp/deriv.c — central-difference speed and change of speed with a 2-frame lag.
 * Three-slot rings (indexed by instant mod 3) of positions, validity and speeds; pushing instant i
 * computes the speed of i-1 and the change of speed of i-2, which is then ready. Edges of valid runs
 * use one-sided differences (numpy.gradient, edge_order=1). See deriv.h.
 */
#include "dsp/deriv.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct dsp_deriv {
	size_t n;               /* markers */
	double dt;
	double inv_dt, inv_2dt;
	int64_t next;           /* instants pushed so far (real and virtual) */
	int64_t ready;          /* instant ready for output, -1 none */
	int flushing;           /* virtual instants pushed by flush */
	double *p[3];           /* 3n positions per slot */
	unsigned char *v[3];    /* n validity per slot */
	double *s[3];           /* n speeds per slot */
	unsigned char *f[3];    /* n flags per slot */
	uint64_t seq[3];
	double t[3];
	double *a;              /* n change of speed of the ready instant */
	void *block;            /* one allocation holding all arrays */
	size_t bytes;
};

dsp_deriv *dsp_deriv_create(size_t n_markers, double dt)
{
	if (n_markers == 0 || !(dt > 0) || !isfinite(dt) || n_markers > (SIZE_MAX / 64))
		return NULL;
	dsp_deriv *d = calloc(1, sizeof(*d));
	if (!d)
		return NULL;
	size_t n = n_markers;
	size_t dbl = 3 * (3 * n) + 3 * n + n; /* p, s, a */
	size_t bytes = dbl * sizeof(double) + 6 * n;
	d->block = calloc(1, bytes);
	if (!d->block) {
		free(d);
		return NULL;
	}
	d->bytes = bytes + sizeof(*d);
	double *q = d->block;
	for (int k = 0; k < 3; k++) {
		d->p[k] = q;
		q += 3 * n;
	}
	for (int k = 0; k < 3; k++) {
		d->s[k] = q;
		q += n;
	}
	d->a = q;
	q += n;
	unsigned char *b = (unsigned char *)q;
	for (int k = 0; k < 3; k++) {
		d->v[k] = b;
		b += n;
		d->f[k] = b;
		b += n;
	}
	d->n = n;
	d->dt = dt;
	d->inv_dt = 1.0 / dt;
	d->inv_2dt = 1.0 / (2.0 * dt);
	dsp_deriv_clear(d);
	return d;
}

void dsp_deriv_destroy(dsp_deriv **d)
{
	if (!d || !*d)
		return;
	free((*d)->block);
	free(*d);
	*d = NULL;
}

void dsp_deriv_clear(dsp_deriv *d)
{
	d->next = 0;
	d->ready = -1;
	d->flushing = 0;
	for (int k = 0; k < 3; k++)
		memset(d->v[k], 0, d->n);
}

static inline int slot(int64_t i)
{
	return (int)(i % 3);
}

static inline int valid(const dsp_deriv *d, int64_t i, size_t m)
{
	return i >= 0 && i < d->next && d->v[slot(i)][m];
}

static double dist(const double *a, const double *b)
{
	double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
	return sqrt(dx * dx + dy * dy + dz * dz);
}

/* With instant i just stored: speed of i-1, then change of speed of i-2 (now ready). */
static int advance(dsp_deriv *d)
{
	int64_t i = d->next - 1;
	int64_t j = i - 1;  /* speed computed for j */
	if (j >= 0) {
		double *sj = d->s[slot(j)];
		const double *pj = d->p[slot(j)];
		for (size_t m = 0; m < d->n; m++) {
			if (!valid(d, j, m)) {
				sj[m] = NAN;
				continue;
			}
			int l = valid(d, j - 1, m), r = valid(d, i, m);
			if (l && r)
				sj[m] = dist(d->p[slot(i)] + 3 * m, d->p[slot(j - 1)] + 3 * m) * d->inv_2dt;
			else if (r)
				sj[m] = dist(d->p[slot(i)] + 3 * m, pj + 3 * m) * d->inv_dt;
			else if (l)
				sj[m] = dist(pj + 3 * m, d->p[slot(j - 1)] + 3 * m) * d->inv_dt;
			else
				sj[m] = NAN;
		}
	}
	int64_t k = i - 2;  /* change of speed for k */
	if (k < 0)
		return 0;
	const double *sk = d->s[slot(k)];
	const double *sl = d->s[slot(k - 1 + 3)]; /* k-1 (slot arithmetic kept non-negative) */
	const double *sr = d->s[slot(j)];
	for (size_t m = 0; m < d->n; m++) {
		if (!valid(d, k, m) || isnan(sk[m])) {
			d->a[m] = NAN;
			continue;
		}
		/* Instant k-1 shares its validity slot with i, so its speed (NaN when null) decides. */
		int l = k >= 1 && !isnan(sl[m]);
		int r = valid(d, j, m) && !isnan(sr[m]);
		if (l && r)
			d->a[m] = (sr[m] - sl[m]) * d->inv_2dt;
		else if (r)
			d->a[m] = (sr[m] - sk[m]) * d->inv_dt;
		else if (l)
			d->a[m] = (sk[m] - sl[m]) * d->inv_dt;
		else
			d->a[m] = NAN;
	}
	d->ready = k;
	return 1;
}

int dsp_deriv_push(dsp_deriv *d, const double *pos, uint64_t seq, double t,
		   const unsigned char *flags)
{
	if (d->flushing)
		dsp_deriv_clear(d);
	int64_t i = d->next;
	int s = slot(i);
	/* Instant i-3's speed slot is reused for i's: i-3's output was consumed already. */
	memcpy(d->p[s], pos, 3 * d->n * sizeof(double));
	for (size_t m = 0; m < d->n; m++)
		d->v[s][m] = !(isnan(pos[3 * m]) || isnan(pos[3 * m + 1]) || isnan(pos[3 * m + 2]));
	if (flags)
		memcpy(d->f[s], flags, d->n);
	else
		memset(d->f[s], 0, d->n);
	d->seq[s] = seq;
	d->t[s] = t;
	d->next++;
	d->ready = -1;
	return advance(d);
}

int dsp_deriv_flush(dsp_deriv *d)
{
	/* Push up to two virtual (absent) instants past the last real one. */
	int64_t real_end = d->next - d->flushing;
	d->ready = -1;
	while (real_end > 0 && d->flushing < 2) {
		int s = slot(d->next);
		memset(d->v[s], 0, d->n);
		d->flushing++;
		d->next++;
		if (advance(d) && d->ready < real_end)
			return 1;
		d->ready = -1;
	}
	return 0;
}

void dsp_deriv_out_get(const dsp_deriv *d, dsp_deriv_out *out)
{
	memset(out, 0, sizeof(*out));
	if (d->ready < 0)
		return;
	int s = slot(d->ready);
	out->seq = d->seq[s];
	out->t = d->t[s];
	out->pos = d->p[s];
	out->speed = d->s[s];
	out->accel = d->a;
	out->flags = d->f[s];
}

size_t dsp_deriv_memory(const dsp_deriv *d)
{
	return d ? d->bytes : 0;
}
