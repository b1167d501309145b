/* dsp/fftclean.c — Butterworth amplitude response applied to a run's spectrum (see fftclean.h).
 * With d[0] = d[n−1] = 0, rfft(e)[k] = −i·Σ_{j=1}^{n−2} 2·d[j]·sin(πjk/(n−1)) = −i·S[k−1], where
 * S = RODFT00(d[1..n−2]) (FFTW's DST-I, size m = n−2, logical size 2(m+1) = 2n−2); bins 0 and
 * n−1 are zero. Applying RODFT00 again gives 2(m+1) times the input, so
 * y[j] = line[j] + RODFT00(H·S)[j−1] / (2n−2), H[k−1] = 1/sqrt(1 + (k·fs/(2n−2)/fc)^(2·order)).
 */
#include "dsp/fftclean.h"

#include <errno.h>
#include <fftw3.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#define CACHE_MAX 32

typedef struct plan_entry {
	size_t m;          /* transform size n−2 (0 = free slot) */
	double *buf;       /* m doubles, fftw_malloc'd; the plan works in place on it */
	fftw_plan plan;
	uint64_t used;     /* last use, for eviction */
} plan_entry;

struct dsp_fftclean {
	plan_entry e[CACHE_MAX];
	uint64_t clock;
	size_t bytes;
};

dsp_fftclean *dsp_fftclean_create(void)
{
	dsp_fftclean *c = calloc(1, sizeof(*c));
	if (c)
		c->bytes = sizeof(*c);
	return c;
}

static void entry_free(dsp_fftclean *c, plan_entry *p)
{
	if (p->plan)
		fftw_destroy_plan(p->plan);
	fftw_free(p->buf);
	c->bytes -= p->m * sizeof(double);
	*p = (plan_entry){ 0 };
}

void dsp_fftclean_destroy(dsp_fftclean **cp)
{
	if (!cp || !*cp)
		return;
	dsp_fftclean *c = *cp;
	for (int i = 0; i < CACHE_MAX; i++)
		if (c->e[i].m)
			entry_free(c, &c->e[i]);
	free(c);
	*cp = NULL;
}

/* The cached plan of size m, made on first use (evicting the least recently used). */
static plan_entry *plan_get(dsp_fftclean *c, size_t m)
{
	plan_entry *slot = NULL;
	for (int i = 0; i < CACHE_MAX; i++) {
		plan_entry *p = &c->e[i];
		if (p->m == m) {
			p->used = ++c->clock;
			return p;
		}
		if (!slot || (slot->m && (!p->m || p->used < slot->used)))
			slot = p;
	}
	if (slot->m)
		entry_free(c, slot);
	if (m > (size_t)INT32_MAX)
		return NULL;
	slot->buf = fftw_malloc(m * sizeof(double));
	if (!slot->buf)
		return NULL;
	/* ESTIMATE: planning must not overwrite the buffer or cost more than the transform */
	slot->plan = fftw_plan_r2r_1d((int)m, slot->buf, slot->buf, FFTW_RODFT00, FFTW_ESTIMATE);
	if (!slot->plan) {
		fftw_free(slot->buf);
		slot->buf = NULL;
		return NULL;
	}
	slot->m = m;
	slot->used = ++c->clock;
	c->bytes += m * sizeof(double);
	return slot;
}

int dsp_fftclean_run(dsp_fftclean *c, double *x, size_t n, double fs, double fc, int order)
{
	if (!c || !x || n < 1 || !(fs > 0) || !isfinite(fs) || !(fc > 0) || !isfinite(fc) ||
	    order < 1 || order > 8)
		return -EINVAL;
	for (size_t i = 0; i < n; i++)
		if (!isfinite(x[i]))
			return -EINVAL;
	if (n <= 2)
		return 0;
	size_t m = n - 2;
	plan_entry *p = plan_get(c, m);
	if (!p)
		return -ENOMEM;
	double x0 = x[0], slope = (x[n - 1] - x[0]) / (double)(n - 1);
	for (size_t j = 0; j < m; j++)
		p->buf[j] = x[j + 1] - (x0 + slope * (double)(j + 1));
	fftw_execute(p->plan);
	double df = fs / (double)(2 * n - 2), scale = 1.0 / (double)(2 * n - 2);
	for (size_t k = 0; k < m; k++) {
		double r = (double)(k + 1) * df / fc;
		/* r^(2·order) overflows to inf for a far stop band: H is then 0, as it should be */
		p->buf[k] *= scale / sqrt(1.0 + pow(r, 2.0 * order));
	}
	fftw_execute(p->plan);
	for (size_t j = 0; j < m; j++)
		x[j + 1] = p->buf[j] + (x0 + slope * (double)(j + 1));
	return 0;
}

size_t dsp_fftclean_memory(const dsp_fftclean *c)
{
	return c ? c->bytes : 0;
}
