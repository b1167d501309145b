/* dsp/settle.c — block-form zero-phase tier (see settle.h).
 * Storage is channel-major (ring[ch][B+L]) so the backward pass walks contiguous memory. A ring
 * slot holds, in turn: the input sample (while the front of its run waits for x[P]), the forward
 * output, then the settled value (once a block or the end of its run settled it); each emitted
 * instant is gathered into a frame-major scratch row. Per channel: the forward state, the length
 * of the current run (0 = null) and the last H > Pmax input samples of it (hist, slot k mod H),
 * which give both odd extensions. A run that ended is settled in full at once, so a block's
 * backward pass only walks the open run of each channel (its nrun newest slots).
 */
#include "dsp/settle.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SW (2 * DSP_SOS_MAX_SECTIONS)   /* state doubles per channel */

struct dsp_settle {
	size_t n;               /* markers */
	size_t ch;              /* 3n channels */
	size_t L, B, cap;       /* cap = B + L slots */
	size_t H;               /* hist slots per channel: a power of two > Pmax */
	const dsp_sos *const *flt;
	size_t *pad;            /* n: the marker's filter's pad length (<= H - 1) */
	double *ring;           /* ch * cap */
	double *fst;            /* ch * SW forward states */
	double *hist;           /* ch * H */
	size_t *nrun;           /* ch: samples in the current run, 0 = not in a run */
	double *ext;            /* H scratch: forward outputs over a back extension */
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

static size_t filter_pad(const dsp_sos *f, size_t H)
{
	int p = dsp_sos_padlen(f);
	return p < 0 ? 0 : (size_t)p < H ? (size_t)p : H - 1;
}

dsp_settle *dsp_settle_create(size_t n_markers, size_t L, size_t B, const dsp_sos *const *filters)
{
	if (n_markers == 0 || B == 0 || !filters || L > (1u << 26) || B > (1u << 26) ||
	    n_markers > (1u << 20))
		return NULL;
	size_t pmax = 0;
	for (size_t m = 0; m < n_markers; m++) {
		if (!filters[m])
			return NULL;
		int p = dsp_sos_padlen(filters[m]);
		if (p > 0 && (size_t)p > pmax)
			pmax = (size_t)p;
	}
	if (L <= pmax)
		return NULL;
	dsp_settle *s = calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	s->n = n_markers;
	s->ch = 3 * n_markers;
	s->L = L;
	s->B = B;
	s->cap = B + L;
	s->H = 1;
	while (s->H <= pmax) /* a power of two: slot k mod H is a mask */
		s->H *= 2;
	s->flt = filters;
	s->pad = calloc(s->n, sizeof(size_t));
	s->ring = malloc(s->ch * s->cap * sizeof(double));
	s->fst = calloc(s->ch * SW, sizeof(double));
	s->hist = calloc(s->ch * s->H, sizeof(double));
	s->nrun = calloc(s->ch, sizeof(size_t));
	s->ext = calloc(s->H, sizeof(double));
	s->flags = calloc(s->n * s->cap, 1);
	s->seq = calloc(s->cap, sizeof(uint64_t));
	s->t = calloc(s->cap, sizeof(double));
	s->row = calloc(s->ch, sizeof(double));
	s->frow = calloc(s->n, 1);
	if (!s->pad || !s->ring || !s->fst || !s->hist || !s->nrun || !s->ext || !s->flags ||
	    !s->seq || !s->t || !s->row || !s->frow) {
		dsp_settle_destroy(&s);
		return NULL;
	}
	for (size_t m = 0; m < s->n; m++)
		s->pad[m] = filter_pad(filters[m], s->H);
	s->bytes = sizeof(*s) + s->n * sizeof(size_t) + s->ch * s->cap * sizeof(double) +
		   s->ch * (SW + s->H) * sizeof(double) + s->ch * sizeof(size_t) +
		   s->H * sizeof(double) + s->n * s->cap +
		   s->cap * (sizeof(uint64_t) + sizeof(double)) + s->ch * sizeof(double) + s->n;
	return s;
}

void dsp_settle_destroy(dsp_settle **sp)
{
	if (!sp || !*sp)
		return;
	dsp_settle *s = *sp;
	free(s->pad);
	free(s->ring);
	free(s->fst);
	free(s->hist);
	free(s->nrun);
	free(s->ext);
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

/* Block backward pass of channels c0 .. c0+nc-1 (nc <= SETTLE_GROUP) over the `count` unsettled
 * slots (oldest at head): each channel walks its open run only (len[j] newest slots; 0 when it is
 * null or its run's front still waits), started at its newest forward output; the oldest `emit`
 * slots receive their settled value in place. Each channel sees exactly the steps it would alone
 * (same bits); side by side, their recursions (each a chain of dependent multiply-adds) overlap
 * instead of running one after another. */
static void backward_group(dsp_settle *s, size_t c0, size_t nc, size_t count, size_t emit)
{
	const dsp_sos *f[SETTLE_GROUP];
	double *r[SETTLE_GROUP];
	double st[SETTLE_GROUP][SW];
	size_t len[SETTLE_GROUP], lmax = 0;
	size_t newest = (s->head + count - 1) % s->cap;
	for (size_t j = 0; j < nc; j++) {
		size_t c = c0 + j;
		f[j] = s->flt[c / 3];
		r[j] = s->ring + c * s->cap;
		size_t nr = s->nrun[c];
		len[j] = nr > s->pad[c / 3] ? (nr < count ? nr : count) : 0;
		if (len[j])
			dsp_sos_reset(f[j], st[j], r[j][newest]);
		if (len[j] > lmax)
			lmax = len[j];
	}
	size_t idx = newest;
	for (size_t i = 0; i < lmax; i++) {
		size_t k = count - 1 - i; /* position from the oldest */
		for (size_t j = 0; j < nc; j++) {
			if (i >= len[j])
				continue;
			double y = dsp_sos_step(f[j], st[j], r[j][idx]);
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

static double hist_at(const dsp_settle *s, size_t c, size_t k)
{
	return s->hist[c * s->H + (k & (s->H - 1))];
}

/* Start channel c's forward pass on the front odd extension of its run (n samples so far, the
 * newest at ring slot `last`, hist holding x[0..n-1]), pad p <= n-1; the run's n slots receive
 * their forward outputs. */
static void forward_front(dsp_settle *s, size_t c, size_t n, size_t p, size_t last)
{
	const dsp_sos *f = s->flt[c / 3];
	double *z = s->fst + c * SW;
	double *r = s->ring + c * s->cap;
	double x0 = hist_at(s, c, 0);
	dsp_sos_reset(f, z, 2.0 * x0 - hist_at(s, c, p));
	for (size_t i = p; i >= 1; i--)
		(void)dsp_sos_step(f, z, 2.0 * x0 - hist_at(s, c, i));
	size_t idx = (last + s->cap - (n - 1)) % s->cap;
	for (size_t j = 0; j < n; j++) {
		r[idx] = dsp_sos_step(f, z, hist_at(s, c, j));
		idx = idx + 1 == s->cap ? 0 : idx + 1;
	}
}

/* Channel c's run ended with its newest held sample: back extension, then the backward pass over
 * every unsettled slot of the run (final values). */
static void end_run(dsp_settle *s, size_t c)
{
	size_t n = s->nrun[c];
	s->nrun[c] = 0;
	size_t unsettled = s->count - s->nready;
	if (n == 0 || unsettled == 0)
		return;
	const dsp_sos *f = s->flt[c / 3];
	size_t P = s->pad[c / 3];
	size_t p = n - 1 < P ? n - 1 : P;
	size_t last = (s->head + s->count - 1) % s->cap;
	double *r = s->ring + c * s->cap;
	if (n <= P) /* the front still waits: the whole run is in hist */
		forward_front(s, c, n, p, last);
	double *z = s->fst + c * SW;
	double xl = hist_at(s, c, n - 1);
	for (size_t j = 1; j <= p; j++)
		s->ext[j - 1] = dsp_sos_step(f, z, 2.0 * xl - hist_at(s, c, n - 1 - j));
	double b[SW];
	dsp_sos_reset(f, b, p ? s->ext[p - 1] : r[last]);
	for (size_t j = p; j >= 1; j--)
		(void)dsp_sos_step(f, b, s->ext[j - 1]);
	size_t m = n < unsettled ? n : unsettled;
	size_t idx = last;
	for (size_t i = 0; i < m; i++) {
		r[idx] = dsp_sos_step(f, b, r[idx]);
		idx = idx ? idx - 1 : s->cap - 1;
	}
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
void dsp_settle_push(dsp_settle *s, const double *x, uint64_t seq, double t,
		     const unsigned char *flags, dsp_settle_cb cb, void *ud)
{
	size_t idx = (s->head + s->count) % s->cap;
	for (size_t c = 0; c < s->ch; c++) {
		double v = x[c];
		double *slot = s->ring + c * s->cap + idx;
		if (isnan(v)) {
			if (s->nrun[c])
				end_run(s, c);
			*slot = NAN;
			continue;
		}
		size_t k = s->nrun[c]++;
		if (k == 0) /* a run starts: the (possibly changed) filter's pad */
			s->pad[c / 3] = filter_pad(s->flt[c / 3], s->H);
		s->hist[c * s->H + (k & (s->H - 1))] = v;
		size_t P = s->pad[c / 3];
		if (k > P) {
			*slot = dsp_sos_step(s->flt[c / 3], s->fst + c * SW, v);
		} else if (k == P) {
			forward_front(s, c, P + 1, P, idx);
		} else {
			*slot = v; /* waits for x[P] */
		}
	}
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

void dsp_settle_marker_changing(dsp_settle *s, size_t m)
{
	if (!s || m >= s->n)
		return;
	for (size_t c = 3 * m; c < 3 * m + 3; c++)
		if (s->nrun[c])
			end_run(s, c);
}

void dsp_settle_flush(dsp_settle *s, dsp_settle_cb cb, void *ud)
{
	while (s->nready)
		emit_one(s, cb, ud);
	for (size_t c = 0; c < s->ch; c++)
		if (s->nrun[c])
			end_run(s, c);
	s->nready = s->count;
	while (s->nready)
		emit_one(s, cb, ud);
	s->head = 0;
}

size_t dsp_settle_memory(const dsp_settle *s)
{
	return s ? s->bytes : 0;
}
