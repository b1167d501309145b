/* dsp/settle.c — block-form zero-phase tier (see settle.h).
 * Storage is channel-major (ring[ch][B+L]) so the backward pass walks contiguous memory; the
 * settled values of the oldest B slots overwrite their forward values in place, then each emitted
 * instant is gathered into a frame-major scratch row.
 */
#include "dsp/settle.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct dsp_settle {
	size_t n;               /* markers */
	size_t ch;              /* 3n channels */
	size_t L, B, cap;       /* cap = B + L slots */
	const dsp_sos *const *flt;
	double *ring;           /* ch * cap forward outputs (then settled values in the emitted slots) */
	unsigned char *flags;   /* n * cap */
	uint64_t *seq;          /* cap */
	double *t;              /* cap */
	double *row;            /* 3n scratch: one emitted instant */
	unsigned char *frow;    /* n scratch */
	size_t head;            /* slot of the oldest instant held (settled-not-emitted first) */
	size_t count;           /* instants held: nready settled ones, then unsettled ones */
	size_t nready;          /* settled instants waiting to be emitted, one per push */
	size_t bytes;
};

dsp_settle *dsp_settle_create(size_t n_markers, size_t L, size_t B, const dsp_sos *const *filters)
{
	if (n_markers == 0 || B == 0 || !filters || L > (1u << 26) || B > (1u << 26) ||
	    n_markers > (1u << 20))
		return NULL;
	dsp_settle *s = calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	s->n = n_markers;
	s->ch = 3 * n_markers;
	s->L = L;
	s->B = B;
	s->cap = B + L;
	s->flt = filters;
	s->ring = malloc(s->ch * s->cap * sizeof(double));
	s->flags = calloc(s->n * s->cap, 1);
	s->seq = calloc(s->cap, sizeof(uint64_t));
	s->t = calloc(s->cap, sizeof(double));
	s->row = calloc(s->ch, sizeof(double));
	s->frow = calloc(s->n, 1);
	if (!s->ring || !s->flags || !s->seq || !s->t || !s->row || !s->frow) {
		dsp_settle_destroy(&s);
		return NULL;
	}
	s->bytes = sizeof(*s) + s->ch * s->cap * sizeof(double) + s->n * s->cap +
		   s->cap * (sizeof(uint64_t) + sizeof(double)) + s->ch * sizeof(double) + s->n;
	return s;
}

void dsp_settle_destroy(dsp_settle **sp)
{
	if (!sp || !*sp)
		return;
	dsp_settle *s = *sp;
	free(s->ring);
	free(s->flags);
	free(s->seq);
	free(s->t);
	free(s->row);
	free(s->frow);
	free(s);
	*sp = NULL;
}

/* Channels a backward pass walks side by side: two markers' x, y, z. */
#define SETTLE_GROUP 6

/* Backward pass of channels c0 .. c0+nc-1 (nc <= SETTLE_GROUP) over the `count` unsettled
 * slots (oldest at head); the oldest `emit` of them receive their settled value in place. Each
 * channel sees exactly the steps it would alone (same bits); side by side, their recursions
 * (each a chain of dependent multiply-adds) overlap instead of running one after another. */
static void backward_group(dsp_settle *s, size_t c0, size_t nc, size_t count, size_t emit)
{
	const dsp_sos *f[SETTLE_GROUP];
	double *r[SETTLE_GROUP];
	double st[SETTLE_GROUP][2 * DSP_SOS_MAX_SECTIONS];
	int live[SETTLE_GROUP]; /* a backward run is in progress */
	for (size_t j = 0; j < nc; j++) {
		f[j] = s->flt[(c0 + j) / 3];
		r[j] = s->ring + (c0 + j) * s->cap;
		live[j] = 0;
	}
	size_t idx = (s->head + count - 1) % s->cap;
	for (size_t k = count; k-- > 0;) {
		for (size_t j = 0; j < nc; j++) {
			double v = r[j][idx];
			if (isnan(v)) {
				live[j] = 0;
				continue;
			}
			if (!live[j]) {
				dsp_sos_reset(f[j], st[j], v);
				live[j] = 1;
			}
			double y = dsp_sos_step(f[j], st[j], v);
			if (k < emit)
				r[j][idx] = y;
		}
		idx = idx ? idx - 1 : s->cap - 1;
	}
}

/* Backward pass over the held (all unsettled) slots; the oldest `settle` become ready. */
static void settle_block(dsp_settle *s, size_t settle)
{
	for (size_t c = 0; c < s->ch; c += SETTLE_GROUP)
		backward_group(s, c, s->ch - c < SETTLE_GROUP ? s->ch - c : SETTLE_GROUP, s->count,
			       settle);
	s->nready = settle;
}

static void emit_one(dsp_settle *s, dsp_settle_cb cb, void *ud)
{
	size_t idx = s->head;
	for (size_t c = 0; c < s->ch; c++)
		s->row[c] = s->ring[c * s->cap + idx];
	for (size_t m = 0; m < s->n; m++)
		s->frow[m] = s->flags[m * s->cap + idx];
	if (cb)
		cb(ud, s->seq[idx], s->t[idx], s->row, s->frow);
	s->head = (s->head + 1) % s->cap;
	s->count--;
	s->nready--;
}

/* A block of B settles every B pushes, but its instants are emitted one per push: every
 * settled instant comes out exactly L+B-1 frames after its input, and no push has to encode
 * B messages at once (a latency spike for everything behind it). */
void dsp_settle_push(dsp_settle *s, const double *fwd, uint64_t seq, double t,
		     const unsigned char *flags, dsp_settle_cb cb, void *ud)
{
	size_t idx = (s->head + s->count) % s->cap;
	for (size_t c = 0; c < s->ch; c++)
		s->ring[c * s->cap + idx] = fwd[c];
	for (size_t m = 0; m < s->n; m++)
		s->flags[m * s->cap + idx] = flags ? flags[m] : 0;
	s->seq[idx] = seq;
	s->t[idx] = t;
	s->count++;
	if (s->count == s->cap && s->nready == 0)
		settle_block(s, s->B);
	if (s->nready)
		emit_one(s, cb, ud);
}

void dsp_settle_flush(dsp_settle *s, dsp_settle_cb cb, void *ud)
{
	while (s->nready)
		emit_one(s, cb, ud);
	if (s->count) {
		settle_block(s, s->count);
		while (s->nready)
			emit_one(s, cb, ud);
	}
	s->head = 0;
}

size_t dsp_settle_memory(const dsp_settle *s)
{
	return s ? s->bytes : 0;
}
