/* dsp/gapfill.c — bounded queue that interpolates short holes and nulls long ones (gapfill.h).
 * Per marker: status (seen / pending since frame a / null), the last good sample and its absolute
 * index. The queue is a ring of G+2 frames; frames older than the oldest pending hole leave it.
 */
#include "dsp/gapfill.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { ST_NEVER = 0, ST_OK, ST_PENDING, ST_NULL };

struct dsp_gapfill {
	size_t n, G, cap;
	double *pos;            /* cap * 3n */
	unsigned char *state;   /* cap * n  (DSP_GAP_*) */
	uint64_t *seq;          /* cap */
	double *t;              /* cap */
	uint64_t base;          /* absolute index of the oldest held frame */
	size_t held;
	uint64_t next;          /* absolute index of the next frame */
	unsigned char *mst;     /* n: ST_* */
	uint64_t *last;         /* n: absolute index of the last good sample */
	double *lastpos;        /* 3n */
	uint64_t *since;        /* n: first missing absolute index of a pending hole */
	size_t bytes;
};

dsp_gapfill *dsp_gapfill_create(size_t n_markers, size_t max_gap)
{
	if (n_markers == 0 || n_markers > (1u << 20) || max_gap > (1u << 24))
		return NULL;
	dsp_gapfill *g = calloc(1, sizeof(*g));
	if (!g)
		return NULL;
	g->n = n_markers;
	g->G = max_gap;
	g->cap = max_gap + 2;
	size_t n = n_markers;
	g->pos = malloc(g->cap * 3 * n * sizeof(double));
	g->state = calloc(g->cap * n, 1);
	g->seq = calloc(g->cap, sizeof(uint64_t));
	g->t = calloc(g->cap, sizeof(double));
	g->mst = calloc(n, 1);
	g->last = calloc(n, sizeof(uint64_t));
	g->lastpos = calloc(3 * n, sizeof(double));
	g->since = calloc(n, sizeof(uint64_t));
	if (!g->pos || !g->state || !g->seq || !g->t || !g->mst || !g->last || !g->lastpos ||
	    !g->since) {
		dsp_gapfill_destroy(&g);
		return NULL;
	}
	g->bytes = sizeof(*g) + g->cap * (3 * n * sizeof(double) + n + sizeof(uint64_t) +
					  sizeof(double)) +
		   n * (1 + 2 * sizeof(uint64_t) + 3 * sizeof(double));
	return g;
}

void dsp_gapfill_destroy(dsp_gapfill **gp)
{
	if (!gp || !*gp)
		return;
	dsp_gapfill *g = *gp;
	free(g->pos);
	free(g->state);
	free(g->seq);
	free(g->t);
	free(g->mst);
	free(g->last);
	free(g->lastpos);
	free(g->since);
	free(g);
	*gp = NULL;
}

static inline size_t slot_of(const dsp_gapfill *g, uint64_t abs)
{
	return (size_t)(abs % g->cap);
}

static void release(dsp_gapfill *g, uint64_t upto, dsp_gapfill_frame_cb fcb, void *ud)
{
	/* Release held frames with absolute index < upto. */
	while (g->held && g->base < upto) {
		size_t s = slot_of(g, g->base);
		dsp_gapfill_frame f = {
			.seq = g->seq[s],
			.t = g->t[s],
			.pos = g->pos + s * 3 * g->n,
			.state = g->state + s * g->n,
		};
		if (fcb)
			fcb(ud, &f);
		g->base++;
		g->held--;
	}
}

static void go_null(dsp_gapfill *g, size_t m, uint64_t upto, dsp_gapfill_event_cb ecb, void *ud)
{
	/* The pending hole of m (since .. upto-1) is final: mark those held samples null. */
	for (uint64_t a = g->since[m]; a < upto; a++) {
		if (a < g->base)
			continue;
		size_t s = slot_of(g, a);
		g->state[s * g->n + m] = DSP_GAP_NULL;
	}
	g->mst[m] = ST_NULL;
	if (ecb) {
		dsp_gapfill_event e = { 0, m, g->seq[slot_of(g, g->since[m])], upto - g->since[m] };
		if (g->since[m] < g->base)
			e.seq = 0;
		ecb(ud, &e);
	}
}

void dsp_gapfill_push(dsp_gapfill *g, uint64_t seq, double t, const double *pos,
		      dsp_gapfill_frame_cb fcb, dsp_gapfill_event_cb ecb, void *ud)
{
	uint64_t j = g->next++;
	size_t s = slot_of(g, j);
	double *p = g->pos + s * 3 * g->n;
	unsigned char *st = g->state + s * g->n;
	memcpy(p, pos, 3 * g->n * sizeof(double));
	g->seq[s] = seq;
	g->t[s] = t;
	if (g->held == 0)
		g->base = j;
	g->held++;

	uint64_t oldest_pending = j + 1;
	for (size_t m = 0; m < g->n; m++) {
		double *pm = p + 3 * m;
		int present = !(isnan(pm[0]) || isnan(pm[1]) || isnan(pm[2]));
		if (present) {
			switch (g->mst[m]) {
			case ST_PENDING: {
				/* Fill since .. j-1 between last (a) and j. */
				uint64_t a = g->last[m];
				double span = (double)(j - a);
				const double *pa = g->lastpos + 3 * m;
				for (uint64_t i = g->since[m]; i < j; i++) {
					size_t si = slot_of(g, i);
					double w = (double)(i - a) / span;
					double *q = g->pos + si * 3 * g->n + 3 * m;
					for (int k = 0; k < 3; k++)
						q[k] = pa[k] + (pm[k] - pa[k]) * w;
					g->state[si * g->n + m] = DSP_GAP_FILLED;
				}
				if (ecb) {
					dsp_gapfill_event e = { 1, m, g->seq[slot_of(g, g->since[m])],
								j - g->since[m] };
					ecb(ud, &e);
				}
				st[m] = DSP_GAP_OK;
				break;
			}
			case ST_NEVER:
			case ST_NULL:
				st[m] = DSP_GAP_RESTART;
				break;
			default:
				st[m] = DSP_GAP_OK;
			}
			g->mst[m] = ST_OK;
			g->last[m] = j;
			memcpy(g->lastpos + 3 * m, pm, 3 * sizeof(double));
		} else {
			pm[0] = pm[1] = pm[2] = NAN;
			switch (g->mst[m]) {
			case ST_OK:
				if (g->G == 0) {
					g->since[m] = j;
					go_null(g, m, j + 1, ecb, ud);
					break;
				}
				g->mst[m] = ST_PENDING;
				g->since[m] = j;
				st[m] = DSP_GAP_NULL; /* provisional until filled */
				break;
			case ST_PENDING:
				st[m] = DSP_GAP_NULL;
				if (j - g->since[m] + 1 > g->G)
					go_null(g, m, j + 1, ecb, ud);
				break;
			default:
				st[m] = DSP_GAP_NULL;
			}
		}
		if (g->mst[m] == ST_PENDING && g->since[m] < oldest_pending)
			oldest_pending = g->since[m];
	}
	release(g, oldest_pending, fcb, ud);
}

void dsp_gapfill_flush(dsp_gapfill *g, dsp_gapfill_frame_cb fcb, dsp_gapfill_event_cb ecb,
		       void *ud)
{
	for (size_t m = 0; m < g->n; m++)
		if (g->mst[m] == ST_PENDING)
			go_null(g, m, g->next, ecb, ud);
	release(g, g->next, fcb, ud);
	memset(g->mst, ST_NEVER, g->n);
}

size_t dsp_gapfill_held(const dsp_gapfill *g)
{
	return g->held;
}

size_t dsp_gapfill_memory(const dsp_gapfill *g)
{
	return g ? g->bytes : 0;
}
