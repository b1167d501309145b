/* dsp/fftclean.c — Butterworth amplitude response applied to a run's spectrum (see fftclean.h).
 * Literally the definition: e (size N = 2n−2) into FFTW's r2c, bins k = 0 … n−1 times
 * H_k/N (H_k = 1/sqrt(1 + (k·fs/N/fc)^(2·order)); 1/N is FFTW's missing normalisation), c2r, the
 * first n samples plus the line. (The sine transform RODFT00 of d[1..n−2] gives the same numbers,
 * e being odd, but FFTW runs it about 2x slower than the r2c/c2r pair at these sizes.)
 */
#include "dsp/fftclean.h"

#include <errno.h>
#include <fftw3.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#define CACHE_MAX 32

typedef struct plan_entry {
	size_t n;          /* run length (0 = free slot); transform size N = 2n−2 */
	double *re;        /* N doubles, fftw_malloc'd */
	fftw_complex *sp;  /* n bins */
	fftw_plan fwd, inv;
	uint64_t used;     /* last use, for eviction */
} plan_entry;

struct dsp_fftclean {
	plan_entry e[CACHE_MAX];
	uint64_t clock;
	size_t bytes;
};

static size_t entry_bytes(size_t n)
{
	return (2 * n - 2) * sizeof(double) + n * sizeof(fftw_complex);
}

dsp_fftclean *dsp_fftclean_create(void)
{
	dsp_fftclean *c = calloc(1, sizeof(*c));
	if (c)
		c->bytes = sizeof(*c);
	return c;
}

static void entry_free(dsp_fftclean *c, plan_entry *p)
{
	if (p->fwd)
		fftw_destroy_plan(p->fwd);
	if (p->inv)
		fftw_destroy_plan(p->inv);
	fftw_free(p->re);
	fftw_free(p->sp);
	if (p->n)
		c->bytes -= entry_bytes(p->n);
	*p = (plan_entry){ 0 };
}

void dsp_fftclean_destroy(dsp_fftclean **cp)
{
	if (!cp || !*cp)
		return;
	dsp_fftclean *c = *cp;
	for (int i = 0; i < CACHE_MAX; i++)
		entry_free(c, &c->e[i]);
	free(c);
	*cp = NULL;
}

/* The cached plans for runs of n samples, made on first use (evicting the least recently used). */
static plan_entry *plan_get(dsp_fftclean *c, size_t n)
{
	plan_entry *slot = NULL;
	for (int i = 0; i < CACHE_MAX; i++) {
		plan_entry *p = &c->e[i];
		if (p->n == n) {
			p->used = ++c->clock;
			return p;
		}
		if (!slot || (slot->n && (!p->n || p->used < slot->used)))
			slot = p;
	}
	entry_free(c, slot);
	if (n > (size_t)INT32_MAX / 2)
		return NULL;
	size_t N = 2 * n - 2;
	slot->re = fftw_malloc(N * sizeof(double));
	slot->sp = fftw_malloc(n * sizeof(fftw_complex));
	/* ESTIMATE: planning must not overwrite the buffers or cost more than a few transforms */
	if (slot->re && slot->sp) {
		slot->fwd = fftw_plan_dft_r2c_1d((int)N, slot->re, slot->sp, FFTW_ESTIMATE);
		slot->inv = fftw_plan_dft_c2r_1d((int)N, slot->sp, slot->re, FFTW_ESTIMATE);
	}
	if (!slot->fwd || !slot->inv) {
		entry_free(c, slot);
		return NULL;
	}
	slot->n = n;
	slot->used = ++c->clock;
	c->bytes += entry_bytes(n);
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
	plan_entry *p = plan_get(c, n);
	if (!p)
		return -ENOMEM;
	size_t N = 2 * n - 2;
	double x0 = x[0], slope = (x[n - 1] - x[0]) / (double)(n - 1);
	double *e = p->re;
	for (size_t j = 0; j < n; j++)
		e[j] = x[j] - (x0 + slope * (double)j);
	for (size_t j = 1; j + 1 < n; j++)
		e[N - j] = -e[j];
	fftw_execute(p->fwd);
	double df = fs / (double)N, scale = 1.0 / (double)N;
	for (size_t k = 0; k < n; k++) {
		double r = (double)k * df / fc;
		/* r^(2·order) overflows to inf for a far stop band: H is then 0, as it should be */
		double h = scale / sqrt(1.0 + pow(r, 2.0 * order));
		p->sp[k][0] *= h;
		p->sp[k][1] *= h;
	}
	fftw_execute(p->inv);
	/* finite input can still overflow on the way (|x| near DBL_MAX): then x stays as it was */
	for (size_t j = 0; j < n; j++)
		if (!isfinite(e[j] + (x0 + slope * (double)j)))
			return -ERANGE;
	for (size_t j = 0; j < n; j++)
		x[j] = e[j] + (x0 + slope * (double)j);
	return 0;
}

size_t dsp_fftclean_memory(const dsp_fftclean *c)
{
	return c ? c->bytes : 0;
}
