/* dsp/profile.c — lever-arm accumulator and class aggregation of the region-2 profile
 * (dsp/profile.h). Small-angle rule theta = d / r in radians, reported in degrees; class values
 * are root-mean-squares over the class's markers.
 */
#include "dsp/profile.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* The chain used to guess a parent class when there is no hierarchy (child first). */
static const char *const CHAIN[] = { "hand", "wrist", "elbow", "shoulder", "neck",
				     "upper_spine", "waist", "hips" };
#define CHAIN_N (sizeof CHAIN / sizeof CHAIN[0])
#define MIN_LEVER_MM 1e-6

struct dsp_profile_lever {
	size_t n;
	int *parent;            /* n: given or guessed, -1 = root */
	int *chain;             /* n: position in CHAIN, -1 = other (only while guessing) */
	int guessed;            /* parents known (given, or guessed from a frame) */
	double *sum;            /* n: sum of distances to the parent */
	double *cnt;            /* n: frames counted */
};

static int chain_pos(const char *cls)
{
	for (size_t k = 0; cls && k < CHAIN_N; k++)
		if (strcasecmp(cls, CHAIN[k]) == 0)
			return (int)k;
	return -1;
}

dsp_profile_lever *dsp_profile_lever_create(size_t n, const int *parents,
					    const char *const *classes)
{
	if (n == 0 || n > (size_t)1 << 24)
		return NULL;
	dsp_profile_lever *l = calloc(1, sizeof *l);
	if (!l)
		return NULL;
	l->n = n;
	l->parent = malloc(n * sizeof *l->parent);
	l->chain = malloc(n * sizeof *l->chain);
	l->sum = calloc(n, sizeof *l->sum);
	l->cnt = calloc(n, sizeof *l->cnt);
	if (!l->parent || !l->chain || !l->sum || !l->cnt)
		goto fail;
	for (size_t i = 0; i < n; i++) {
		l->parent[i] = parents ? parents[i] : -1;
		l->chain[i] = classes ? chain_pos(classes[i]) : -1;
		if (parents && (parents[i] < -1 || parents[i] >= (int)n || parents[i] == (int)i))
			goto fail;
	}
	l->guessed = parents != NULL;
	return l;
fail:
	dsp_profile_lever_destroy(&l);
	return NULL;
}

void dsp_profile_lever_destroy(dsp_profile_lever **l)
{
	if (!l || !*l)
		return;
	free((*l)->parent);
	free((*l)->chain);
	free((*l)->sum);
	free((*l)->cnt);
	free(*l);
	*l = NULL;
}

static int present(const double *p)
{
	return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

static double dist(const double *a, const double *b)
{
	double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
	return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Nearest present marker j != i whose chain position is want (-2 = any). */
static int nearest(const dsp_profile_lever *l, const double *pos, size_t i, int want)
{
	int best = -1;
	double bd = INFINITY;
	for (size_t j = 0; j < l->n; j++) {
		if (j == i || !present(pos + 3 * j) || (want != -2 && l->chain[j] != want))
			continue;
		double d = dist(pos + 3 * i, pos + 3 * j);
		if (d < bd) {
			bd = d;
			best = (int)j;
		}
	}
	return best;
}

/* Guess parents from one frame (O(n^2), once; no allocation). */
static int guess_parents(dsp_profile_lever *l, const double *pos)
{
	for (size_t i = 0; i < l->n; i++)
		if (!present(pos + 3 * i))
			return 0;
	for (size_t i = 0; i < l->n; i++) {
		int c = l->chain[i], p = -1;
		if (c < 0) {
			p = nearest(l, pos, i, -2);
		} else {
			for (int up = c + 1; up < (int)CHAIN_N && p < 0; up++)
				p = nearest(l, pos, i, up);
		}
		l->parent[i] = p;
	}
	l->guessed = 1;
	return 1;
}

void dsp_profile_lever_push(dsp_profile_lever *l, const double *pos)
{
	if (!l->guessed && !guess_parents(l, pos))
		return;
	for (size_t i = 0; i < l->n; i++) {
		int p = l->parent[i];
		if (p < 0 || !present(pos + 3 * i) || !present(pos + 3 * (size_t)p))
			continue;
		l->sum[i] += dist(pos + 3 * i, pos + 3 * (size_t)p);
		l->cnt[i] += 1.0;
	}
}

void dsp_profile_lever_get(const dsp_profile_lever *l, double *out)
{
	for (size_t i = 0; i < l->n; i++)
		out[i] = l->cnt[i] > 0 ? l->sum[i] / l->cnt[i] : NAN;
	/* Roots: mean over their children's segment lengths. */
	for (size_t i = 0; i < l->n; i++) {
		if (l->parent[i] >= 0 || !l->guessed)
			continue;
		double s = 0.0;
		int k = 0;
		for (size_t j = 0; j < l->n; j++)
			if (l->parent[j] == (int)i && l->cnt[j] > 0) {
				s += l->sum[j] / l->cnt[j];
				k++;
			}
		out[i] = k ? s / k : NAN;
	}
	for (size_t i = 0; i < l->n; i++)
		if (!(out[i] >= MIN_LEVER_MM))
			out[i] = NAN;
}

int dsp_profile_lever_parent(const dsp_profile_lever *l, size_t i)
{
	return i < l->n ? l->parent[i] : -1;
}

static void entry_init(dsp_profile_entry *e, const dsp_class *c, double floor_hz)
{
	memset(e, 0, sizeof *e);
	memcpy(e->cls, c->name, sizeof e->cls);
	e->cls[sizeof e->cls - 1] = '\0';
	e->band_lo_hz = c->cutoff_hz;
	e->band_hi_hz = floor_hz;
	e->rms_mm = NAN;
	e->rms_deg = NAN;
	e->lever_mm = NAN;
	e->seed_deg = c->strength_deg;
}

int dsp_profile_compute(const dsp_class_table *t, double noise_floor_hz, size_t n,
			const char *const *classes, const double *cutoff_hz,
			const double *region2_mm, const double *lever_mm,
			dsp_profile_entry *out, size_t max, size_t *n_out)
{
	if (!t || !classes || !region2_mm || !out || !n_out)
		return -EINVAL;
	size_t k = 0;
	for (size_t c = 0; c < t->n; c++) {
		double s_mm = 0.0, s_rad = 0.0, s_lev = 0.0, lo = INFINITY;
		size_t m_mm = 0, m_rad = 0;
		for (size_t i = 0; i < n; i++) {
			if (!classes[i] || strcasecmp(classes[i], t->cls[c].name) != 0 ||
			    !isfinite(region2_mm[i]))
				continue;
			s_mm += region2_mm[i] * region2_mm[i];
			m_mm++;
			if (cutoff_hz && cutoff_hz[i] < lo)
				lo = cutoff_hz[i];
			if (lever_mm && isfinite(lever_mm[i])) {
				double th = region2_mm[i] / lever_mm[i];
				s_rad += th * th;
				s_lev += lever_mm[i];
				m_rad++;
			}
		}
		if (m_mm == 0)
			continue;
		if (k == max)
			return -ENOSPC;
		dsp_profile_entry *e = &out[k++];
		entry_init(e, &t->cls[c], noise_floor_hz);
		if (cutoff_hz && isfinite(lo))
			e->band_lo_hz = lo;
		e->n_markers = m_mm;
		e->rms_mm = sqrt(s_mm / (double)m_mm);
		if (m_rad) {
			e->rms_deg = sqrt(s_rad / (double)m_rad) * (180.0 / M_PI);
			e->lever_mm = s_lev / (double)m_rad;
		}
	}
	*n_out = k;
	return 0;
}

int dsp_profile_seed(const dsp_class_table *t, double noise_floor_hz, dsp_profile_entry *out,
		     size_t max, size_t *n_out)
{
	if (!t || !out || !n_out)
		return -EINVAL;
	if (t->n > max)
		return -ENOSPC;
	for (size_t c = 0; c < t->n; c++) {
		entry_init(&out[c], &t->cls[c], noise_floor_hz);
		out[c].rms_deg = t->cls[c].strength_deg;
	}
	*n_out = t->n;
	return 0;
}
