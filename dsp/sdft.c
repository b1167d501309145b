/* dsp/sdft.c — bank of modulated sliding DFTs (see dsp/sdft.h for the contract).
 * Algorithm: per channel and tracked bin the fixed-phase sum S[k] = sum_i x[i] e^{-j2pi k i/N}
 * is updated by S[k] += (x_new - x_old) tw[k] (4 samples at a time), twiddle rows read from an
 * exact cos/sin table (Duda, "Accurate, guaranteed stable, sliding discrete Fourier transform",
 * IEEE Signal Processing Magazine 2010: the mSDFT). Window-ordered bins are S rotated on read;
 * FFTW re-anchors S from the ring. Outputs follow DESIGN.md section 3 literally.
 */
#include "dsp/sdft.h"

#include <complex.h>
#ifndef CMPLX /* clang before 12 with glibc: the exact construction C11 allows */
#define CMPLX(x, y) ((union { double _Complex z; double p[2]; }){ .p = { (x), (y) } }.z)
#endif
#include <errno.h>
#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static pthread_mutex_t fftw_planner_lock = PTHREAD_MUTEX_INITIALIZER;

/* Doubles per 64-byte line: S rows and the twiddle row are padded to a multiple of this, so the
 * bin loop has no remainder and every row starts on a cache line. */
#define SDFT_LANE 8
/* Samples applied to the sums together: S[k] += sum_b d_b tw_b[k] loads and stores each sum
 * once per SDFT_BLOCK samples (the update is bound by that traffic, not by arithmetic). */
#define SDFT_BLOCK 4 /* sums_update() is written out for exactly 4 */
#define SDFT_ALIGN 64
/* Parseval residuals below this fraction of the window's energy read 0 (about 45 ulp: the
 * rounding of total minus tracked bins). Band RMS floor: 1e-7 x the window's RMS. */
#define SDFT_PARSEVAL_FLOOR 1e-14
/* Largest window accepted: keeps k*q (k, q < N) inside 64 bits with a wide margin. */
#define SDFT_MAX_N ((size_t)1 << 30)

struct dsp_sdft {
	size_t n;               /* window length N */
	size_t channels;        /* number of channels C */
	size_t kmax;            /* highest output bin, <= N/2 */
	size_t nb;              /* raw bins tracked per channel: 0..nb-1 (kmax, + Hann guard) */
	size_t stride;          /* nb rounded up to SDFT_LANE: row length of s_re/s_im/tw_* */
	dsp_window window;      /* DSP_WINDOW_HANN or DSP_WINDOW_RECT */
	uint64_t reanchor;      /* samples between two exact re-anchorings of one channel */
	size_t pos;             /* ring slot of the next sample = oldest sample of the window */
	double sum_w;           /* sum of the window, N (rect) or N/2 (Hann) */
	double sum_w2;          /* sum of the squared window, N (rect) or 3N/8 (Hann, N >= 3) */
	double *cos_t;          /* [N] cos(2 pi j/N), exact to libm accuracy at a small argument */
	double *sin_t;          /* [N] sin(2 pi j/N) */
	double *win;            /* [N] time-domain window w[m] (direct paths and spectrum) */
	double *tw_re;          /* [SDFT_BLOCK][stride] twiddle rows of the pending samples, zero pad */
	double *tw_im;          /* [SDFT_BLOCK][stride] */
	double *pend_d;         /* [SDFT_BLOCK][C] x_new - x_old of samples not yet in the sums */
	size_t pend_p[SDFT_BLOCK]; /* ring slot (n mod N) of each pending sample */
	size_t npend;           /* pending samples, < SDFT_BLOCK between pushes */
	double *ring;           /* [N][C] time-major ring: slot r holds samples i with i mod N == r */
	double *s_re;           /* [C][stride] fixed-phase sums, real part */
	double *s_im;           /* [C][stride] imaginary part */
	uint64_t *count;        /* [C] samples since creation or reset (saturating) */
	uint64_t *until;        /* [C] pushes left before the channel's next re-anchoring */
	double *fft_in;         /* [N] FFTW input buffer (fftw_malloc) */
	fftw_complex *fft_out;  /* [N/2+1] FFTW output buffer (fftw_malloc) */
	fftw_plan plan;         /* r2c of size N on fft_in -> fft_out, FFTW_ESTIMATE */
};

static void *alloc_aligned(size_t count, size_t size)
{
	if (count && size > SIZE_MAX / count)
		return NULL;
	size_t bytes = count * size;
	if (bytes > SIZE_MAX - SDFT_ALIGN)
		return NULL;
	bytes = (bytes + SDFT_ALIGN - 1) / SDFT_ALIGN * SDFT_ALIGN;
	if (bytes == 0)
		bytes = SDFT_ALIGN;
	void *p = aligned_alloc(SDFT_ALIGN, bytes);
	if (p)
		memset(p, 0, bytes);
	return p;
}

/* cos and sin of 2 pi j / n. The angle pi*a/b (a = 2j, b = n) is reduced with integer
 * arithmetic to [0, pi/4] before calling libm, so the table is exactly symmetric (cos(2pi(N-j)/N)
 * == cos(2pi j/N) bit for bit), exact at multiples of pi/2, and accurate to about one ulp. */
static void trig_exact(size_t j, size_t n, double *c, double *s)
{
	const uint64_t b = n;
	uint64_t a = (2 * (uint64_t)j) % (2 * b);
	double sc = 1.0, ss = 1.0;
	if (a > b) {            /* theta in (pi, 2pi): 2pi - theta, sine flips */
		a = 2 * b - a;
		ss = -1.0;
	}
	if (2 * a > b) {        /* theta in (pi/2, pi]: pi - theta, cosine flips */
		a = b - a;
		sc = -1.0;
	}
	double cv, sv;
	if (4 * a > b) {        /* theta in (pi/4, pi/2]: use the complement pi/2 - theta */
		const double t = M_PI * ((double)(b - 2 * a) / (double)(2 * b));
		cv = sin(t);
		sv = cos(t);
	} else {
		const double t = M_PI * ((double)a / (double)b);
		cv = cos(t);
		sv = sin(t);
	}
	*c = sc * cv;
	*s = ss * sv;
}

dsp_sdft *dsp_sdft_create(size_t n, size_t channels, size_t kmax, dsp_window window,
			  uint64_t reanchor)
{
	if (n < 2 || n > SDFT_MAX_N || channels == 0)
		return NULL;
	if (window != DSP_WINDOW_HANN && window != DSP_WINDOW_RECT)
		return NULL;
	if (channels > SIZE_MAX / n / sizeof(double))
		return NULL;

	dsp_sdft *s = calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	s->n = n;
	s->channels = channels;
	s->kmax = kmax > n / 2 ? n / 2 : kmax;
	s->window = window;
	/* Hann reads raw bins kmax - 1 .. kmax + 1; beyond N/2 they come from conjugate symmetry. */
	const size_t top = window == DSP_WINDOW_HANN && s->kmax < n / 2 ? s->kmax + 1 : s->kmax;
	s->nb = top + 1;
	s->stride = (s->nb + SDFT_LANE - 1) / SDFT_LANE * SDFT_LANE;
	if (reanchor == 0)
		reanchor = 16 * (uint64_t)n;
	if (reanchor > 64 * (uint64_t)n)
		reanchor = 64 * (uint64_t)n;
	s->reanchor = reanchor;
	if (window == DSP_WINDOW_RECT) {
		s->sum_w = (double)n;
		s->sum_w2 = (double)n;
	} else {
		s->sum_w = 0.5 * (double)n;
		/* sum (1/2 - cos/2)^2 = N/4 + (1/4) sum cos^2 = N/4 + N/8, except N = 2 (w = 0, 1). */
		s->sum_w2 = n == 2 ? 1.0 : 0.375 * (double)n;
	}

	s->cos_t = alloc_aligned(n, sizeof(double));
	s->sin_t = alloc_aligned(n, sizeof(double));
	s->win = alloc_aligned(n, sizeof(double));
	s->tw_re = alloc_aligned(SDFT_BLOCK * s->stride, sizeof(double));
	s->tw_im = alloc_aligned(SDFT_BLOCK * s->stride, sizeof(double));
	s->pend_d = alloc_aligned(SDFT_BLOCK * channels, sizeof(double));
	s->ring = alloc_aligned(n * channels, sizeof(double));
	s->s_re = channels <= SIZE_MAX / s->stride ?
		  alloc_aligned(channels * s->stride, sizeof(double)) : NULL;
	s->s_im = s->s_re ? alloc_aligned(channels * s->stride, sizeof(double)) : NULL;
	s->count = calloc(channels, sizeof(uint64_t));
	s->until = calloc(channels, sizeof(uint64_t));
	s->fft_in = fftw_malloc(n * sizeof(double));
	s->fft_out = fftw_malloc((n / 2 + 1) * sizeof(fftw_complex));
	if (!s->cos_t || !s->sin_t || !s->win || !s->tw_re || !s->tw_im || !s->pend_d ||
	    !s->ring || !s->s_re || !s->s_im || !s->count || !s->until || !s->fft_in ||
	    !s->fft_out)
		goto err;
	/* FFTW's planner is not thread-safe (execution is): engines are made on several threads. */
	pthread_mutex_lock(&fftw_planner_lock);
	s->plan = fftw_plan_dft_r2c_1d((int)n, s->fft_in, s->fft_out, FFTW_ESTIMATE);
	pthread_mutex_unlock(&fftw_planner_lock);
	if (!s->plan)
		goto err;

	for (size_t j = 0; j < n; j++) {
		trig_exact(j, n, &s->cos_t[j], &s->sin_t[j]);
		s->win[j] = window == DSP_WINDOW_HANN ? 0.5 - 0.5 * s->cos_t[j] : 1.0;
	}
	/* Stagger the re-anchorings: channel c is due after 1 + floor(c R / C) pushes, so about
	 * C/R channels are re-anchored per push instead of all at once. */
	for (size_t c = 0; c < channels; c++)
		s->until[c] = 1 + (reanchor / channels) * c + (reanchor % channels) * c / channels;
	return s;
err:
	dsp_sdft_destroy(&s);
	return NULL;
}

void dsp_sdft_destroy(dsp_sdft **sp)
{
	if (!sp || !*sp)
		return;
	dsp_sdft *s = *sp;
	if (s->plan) {
		pthread_mutex_lock(&fftw_planner_lock);
		fftw_destroy_plan(s->plan);
		pthread_mutex_unlock(&fftw_planner_lock);
	}
	fftw_free(s->fft_in);
	fftw_free(s->fft_out);
	free(s->cos_t);
	free(s->sin_t);
	free(s->win);
	free(s->tw_re);
	free(s->tw_im);
	free(s->pend_d);
	free(s->ring);
	free(s->s_re);
	free(s->s_im);
	free(s->count);
	free(s->until);
	free(s);
	*sp = NULL;
}

/* S[k] += d0 tw0[k] + d1 tw1[k] + d2 tw2[k] + d3 tw3[k] over one padded row (tw rows `stride`
 * apart). len is a multiple of SDFT_LANE and every pointer is 64-byte aligned, which lets gcc -O2
 * (very-cheap cost model) vectorise it with no scalar epilogue or alias check. noinline: inlined
 * into the channel loop, gcc 12 loses the restrict information and leaves it scalar (checked
 * with -fopt-info-vec). */
__attribute__((noinline)) static void sums_update(double *restrict re, double *restrict im,
						  const double *restrict twr,
						  const double *restrict twi, size_t stride,
						  const double d[SDFT_BLOCK])
{
	double *restrict r = __builtin_assume_aligned(re, SDFT_ALIGN);
	double *restrict i = __builtin_assume_aligned(im, SDFT_ALIGN);
	const double *restrict r0 = __builtin_assume_aligned(twr, SDFT_ALIGN);
	const double *restrict i0 = __builtin_assume_aligned(twi, SDFT_ALIGN);
	const double *restrict r1 = r0 + stride, *restrict r2 = r1 + stride, *restrict r3 = r2 + stride;
	const double *restrict i1 = i0 + stride, *restrict i2 = i1 + stride, *restrict i3 = i2 + stride;
	const double d0 = d[0], d1 = d[1], d2 = d[2], d3 = d[3];
	const size_t len = stride & ~(size_t)(SDFT_LANE - 1);
	for (size_t k = 0; k < len; k++) {
		r[k] += (d0 * r0[k] + d1 * r1[k]) + (d2 * r2[k] + d3 * r3[k]);
		i[k] += (d0 * i0[k] + d1 * i1[k]) + (d2 * i2[k] + d3 * i3[k]);
	}
}

/* S of channel c recomputed exactly: the ring in slot order is x[i] at slot i mod N, so the
 * plain DFT of the ring is S itself (no rotation needed). */
static void reanchor_now(dsp_sdft *s, size_t c)
{
	const size_t n = s->n, C = s->channels;
	for (size_t m = 0; m < n; m++)
		s->fft_in[m] = s->ring[m * C + c];
	fftw_execute(s->plan);
	double *re = s->s_re + c * s->stride, *im = s->s_im + c * s->stride;
	for (size_t k = 0; k < s->nb; k++) {
		re[k] = creal(s->fft_out[k]);
		im[k] = cimag(s->fft_out[k]);
	}
	/* The ring already holds the pending samples: they are in S now. */
	for (size_t b = 0; b < s->npend; b++)
		s->pend_d[b * C + c] = 0.0;
}

/* Apply the SDFT_BLOCK pending samples to every channel's sums. Twiddle rows e^{-j2pi k p/N}
 * are built once for all channels, table index (k p) mod N kept incrementally. */
static void flush_block(dsp_sdft *s)
{
	const size_t n = s->n, C = s->channels, stride = s->stride;
	for (size_t b = 0; b < SDFT_BLOCK; b++) {
		double *tr = s->tw_re + b * stride, *ti = s->tw_im + b * stride;
		const size_t p = s->pend_p[b];
		size_t idx = 0;
		for (size_t k = 0; k < s->nb; k++) {
			tr[k] = s->cos_t[idx];
			ti[k] = -s->sin_t[idx];
			idx += p;
			if (idx >= n)
				idx -= n;
		}
	}
	for (size_t c = 0; c < C; c++) {
		double d[SDFT_BLOCK];
		int any = 0;
		for (size_t b = 0; b < SDFT_BLOCK; b++) {
			d[b] = s->pend_d[b * C + c];
			any |= d[b] != 0.0;
		}
		if (any) /* an absent marker pushing zeros costs nothing */
			sums_update(s->s_re + c * stride, s->s_im + c * stride, s->tw_re, s->tw_im,
				    stride, d);
	}
	s->npend = 0;
}

void dsp_sdft_push(dsp_sdft *s, const double *x)
{
	const size_t n = s->n, C = s->channels, p = s->pos;
	double *row = s->ring + p * C, *d = s->pend_d + s->npend * C;
	for (size_t c = 0; c < C; c++) {
		d[c] = x[c] - row[c];
		row[c] = x[c];
	}
	s->pend_p[s->npend++] = p;
	if (s->npend == SDFT_BLOCK)
		flush_block(s);
	s->pos = p + 1 == n ? 0 : p + 1;
	for (size_t c = 0; c < C; c++) {
		if (s->count[c] != UINT64_MAX)
			s->count[c]++;
		/* Also re-anchor when the window first fills: while filling from zeros the
		 * running sums are as large as N * offset (a marker at 1 m), and their rounding
		 * would otherwise linger for up to `reanchor` samples. */
		if (--s->until[c] == 0 || s->count[c] == n) {
			reanchor_now(s, c);
			if (s->until[c] == 0)
				s->until[c] = s->reanchor;
		}
	}
}

void dsp_sdft_reset_channel(dsp_sdft *s, size_t ch)
{
	if (!s || ch >= s->channels)
		return;
	for (size_t m = 0; m < s->n; m++)
		s->ring[m * s->channels + ch] = 0.0;
	for (size_t b = 0; b < s->npend; b++)
		s->pend_d[b * s->channels + ch] = 0.0;
	memset(s->s_re + ch * s->stride, 0, s->stride * sizeof(double));
	memset(s->s_im + ch * s->stride, 0, s->stride * sizeof(double));
	s->count[ch] = 0;
}

void dsp_sdft_reanchor(dsp_sdft *s, size_t ch)
{
	if (!s || ch >= s->channels)
		return;
	reanchor_now(s, ch);
}

size_t dsp_sdft_n(const dsp_sdft *s)
{
	return s->n;
}

size_t dsp_sdft_kmax(const dsp_sdft *s)
{
	return s->kmax;
}

size_t dsp_sdft_channels(const dsp_sdft *s)
{
	return s->channels;
}

uint64_t dsp_sdft_reanchor_every(const dsp_sdft *s)
{
	return s->reanchor;
}

uint64_t dsp_sdft_count(const dsp_sdft *s, size_t ch)
{
	return ch < s->channels ? s->count[ch] : 0;
}

int dsp_sdft_ready(const dsp_sdft *s, size_t ch)
{
	return ch < s->channels && s->count[ch] >= s->n;
}

/* Raw (rectangular) mean-removed bin k of the window, -1 <= k <= N/2 + 1: S[k] rotated by
 * e^{+j2pi k q/N} (q = slot of the oldest sample), conjugate symmetry outside 0..N/2.
 * Removing the mean zeroes bin 0 exactly (X[0] = sum x = N mean) and touches no other bin. */
static double complex raw_bin(const dsp_sdft *s, size_t ch, long k)
{
	if (k < 0)
		return conj(raw_bin(s, ch, -k));
	const size_t n = s->n;
	size_t ku = (size_t)k;
	if (ku > n / 2)
		return conj(raw_bin(s, ch, (long)(n - ku)));
	if (ku == 0)
		return 0.0;
	double sr = s->s_re[ch * s->stride + ku], si = s->s_im[ch * s->stride + ku];
	for (size_t b = 0; b < s->npend; b++) { /* samples not yet flushed into S */
		const double d = s->pend_d[b * s->channels + ch];
		const size_t j = (size_t)(((uint64_t)ku * s->pend_p[b]) % n);
		sr += d * s->cos_t[j];
		si -= d * s->sin_t[j];
	}
	const size_t idx = (size_t)(((uint64_t)ku * s->pos) % n);
	const double c = s->cos_t[idx], sn = s->sin_t[idx];
	return CMPLX(sr * c - si * sn, sr * sn + si * c);
}

/* Windowed mean-removed bin k (0 <= k <= kmax). Hann: the 3-tap kernel on mean-removed raw
 * bins equals X_hann[k] - mean W_hann[k] (W = N/2, -N/4, -N/4 at 0, +-1; also for N = 2). */
static double complex win_bin(const dsp_sdft *s, size_t ch, size_t k)
{
	const long kl = (long)k;
	if (s->window == DSP_WINDOW_RECT)
		return raw_bin(s, ch, kl);
	return 0.5 * raw_bin(s, ch, kl) - 0.25 * (raw_bin(s, ch, kl - 1) + raw_bin(s, ch, kl + 1));
}

/* Raw bins k, k+1, ... (1 <= k <= N/2) with every table index kept incrementally: no modulo
 * and one rotation per raw bin, for reading ranges of bins. */
typedef struct raw_gen {
	size_t k;                  /* next bin to produce */
	size_t idx;                /* (k q) mod N, q = slot of the oldest sample */
	size_t pidx[SDFT_BLOCK];   /* (k p_b) mod N for each pending sample */
} raw_gen;

static void raw_gen_init(const dsp_sdft *s, raw_gen *g, size_t k)
{
	g->k = k;
	g->idx = (size_t)(((uint64_t)k * s->pos) % s->n);
	for (size_t b = 0; b < s->npend; b++)
		g->pidx[b] = (size_t)(((uint64_t)k * s->pend_p[b]) % s->n);
}

static double complex raw_gen_next(const dsp_sdft *s, size_t ch, raw_gen *g)
{
	const size_t n = s->n, C = s->channels;
	double sr = s->s_re[ch * s->stride + g->k], si = s->s_im[ch * s->stride + g->k];
	for (size_t b = 0; b < s->npend; b++) {
		const double d = s->pend_d[b * C + ch];
		sr += d * s->cos_t[g->pidx[b]];
		si -= d * s->sin_t[g->pidx[b]];
		g->pidx[b] += s->pend_p[b];
		if (g->pidx[b] >= n)
			g->pidx[b] -= n;
	}
	const double c = s->cos_t[g->idx], sn = s->sin_t[g->idx];
	g->idx += s->pos;
	if (g->idx >= n)
		g->idx -= n;
	g->k++;
	return CMPLX(sr * c - si * sn, sr * sn + si * c);
}

/* Windowed bins k0..k1 (k1 <= kmax) into out[k1 - k0 + 1]; equal to win_bin() for each k. */
static void win_range(const dsp_sdft *s, size_t ch, size_t k0, size_t k1, double complex *out)
{
	const size_t half = s->n / 2;
	raw_gen g;
	if (s->window == DSP_WINDOW_RECT) {
		size_t k = k0;
		if (k == 0)
			out[k++ - k0] = 0.0;
		raw_gen_init(s, &g, k);
		for (; k <= k1; k++)
			out[k - k0] = raw_gen_next(s, ch, &g);
		return;
	}
	double complex rm = raw_bin(s, ch, (long)k0 - 1), r0 = raw_bin(s, ch, (long)k0);
	raw_gen_init(s, &g, k0 + 1);
	for (size_t k = k0; k <= k1; k++) {
		const double complex rp = k + 1 <= half ? raw_gen_next(s, ch, &g)
							: raw_bin(s, ch, (long)k + 1);
		out[k - k0] = 0.5 * r0 - 0.25 * (rm + rp);
		rm = r0;
		r0 = rp;
	}
}

static double coef(size_t n, size_t k)
{
	return k == 0 || 2 * k == n ? 1.0 : 2.0;
}

void dsp_sdft_bins(const dsp_sdft *s, size_t ch, double complex *out)
{
	if (!s || ch >= s->channels || !out)
		return;
	win_range(s, ch, 0, s->kmax, out);
}

double dsp_sdft_amplitude(const dsp_sdft *s, size_t ch, size_t k)
{
	if (!s || ch >= s->channels || k > s->kmax)
		return NAN;
	return coef(s->n, k) * cabs(win_bin(s, ch, k)) / s->sum_w;
}

/* Mean of channel ch's window, straight from the ring. */
static double ring_mean(const dsp_sdft *s, size_t ch)
{
	double acc = 0.0;
	for (size_t m = 0; m < s->n; m++)
		acc += s->ring[m * s->channels + ch];
	return acc / (double)s->n;
}

/* y[m] = w[m] (x[m] - mean), window order (m = 0 oldest). */
static inline double ring_y(const dsp_sdft *s, size_t ch, size_t m, double mean)
{
	size_t r = s->pos + m;
	if (r >= s->n)
		r -= s->n;
	return s->win[m] * (s->ring[r * s->channels + ch] - mean);
}

/* c_k |X[k]|^2 summed over bins k0..k1 computed directly from the ring: O(N) per bin. */
static double direct_power(const dsp_sdft *s, size_t ch, double mean, size_t k0, size_t k1)
{
	const size_t n = s->n;
	double acc = 0.0;
	for (size_t k = k0; k <= k1; k++) {
		double re = 0.0, im = 0.0;
		size_t idx = 0;
		for (size_t m = 0; m < n; m++) {
			const double y = ring_y(s, ch, m, mean);
			re += y * s->cos_t[idx];
			im -= y * s->sin_t[idx];
			idx += k;
			if (idx >= n)
				idx -= n;
		}
		acc += coef(n, k) * (re * re + im * im);
	}
	return acc;
}

/* c_k |X[k]|^2 summed over tracked bins k0..k1 (k1 <= kmax), read in chunks. */
static double tracked_power(const dsp_sdft *s, size_t ch, size_t k0, size_t k1)
{
	double complex buf[64];
	double acc = 0.0;
	for (size_t a = k0; a <= k1; a += 64) {
		const size_t b = k1 - a < 63 ? k1 : a + 63;
		win_range(s, ch, a, b, buf);
		for (size_t k = a; k <= b; k++) {
			const double complex X = buf[k - a];
			acc += coef(s->n, k) * (creal(X) * creal(X) + cimag(X) * cimag(X));
		}
	}
	return acc;
}

/* One pass over the ring: the exact window mean and sum_m y[m]^2, y = w (x - mean). The sums
 * are taken about x0 = S[0]/N (running sum plus pending samples), within rounding of the mean,
 * so expanding the square about the exact mean loses nothing to cancellation. */
/* x0 = S[0]/N of channel ch: the running sum plus the pending samples, over N. */
static inline double energy_x0(const dsp_sdft *s, size_t ch)
{
	double v = s->s_re[ch * s->stride];
	for (size_t b = 0; b < s->npend; b++)
		v += s->pend_d[b * s->channels + ch];
	return v / (double)s->n;
}

static inline void energy_finish(const dsp_sdft *s, double x0, double su, double swu, double swuu,
				 double sww, double *e_out, double *mean_out)
{
	const double dm = su / (double)s->n;
	const double e = swuu - 2.0 * dm * swu + dm * dm * sww;
	*mean_out = x0 + dm;
	*e_out = e > 0.0 ? e : 0.0;
}

/* The ring energy of one channel (windowed, about the exact mean) and that mean; window order
 * m = 0 .. n-1 is ring slots pos .. n-1, then 0 .. pos-1. */
static void energy_one(const dsp_sdft *s, size_t ch, double *e_out, double *mean_out)
{
	const size_t n = s->n, C = s->channels;
	const double x0 = energy_x0(s, ch);
	double su = 0.0, swu = 0.0, swuu = 0.0, sww = 0.0;
	size_t m = 0;
	for (int part = 0; part < 2; part++) {
		const size_t r0 = part ? 0 : s->pos, r1 = part ? s->pos : n;
		for (size_t r = r0; r < r1; r++, m++) {
			const double u = s->ring[r * C + ch] - x0, w2 = s->win[m] * s->win[m];
			su += u;
			swu += w2 * u;
			swuu += w2 * u * u;
			sww += w2;
		}
	}
	energy_finish(s, x0, su, swu, swuu, sww, e_out, mean_out);
}

/* The same for the four channels ch0 .. ch0+3 side by side in one 32-byte vector (two 16-byte
 * halves where the CPU has no AVX: the function is built for both, picked at load time): each
 * channel's sums see the same operations in the same order as energy_one (bit for bit; no FMA
 * contraction, the clones differ only in vector width), but the four are independent and come
 * from one row of the time-major ring, so they overlap instead of each waiting on its own chain
 * of additions. */
typedef double sdft_v4d __attribute__((vector_size(32)));

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void energy_four(const dsp_sdft *s, size_t ch0, double *e_out, double *mean_out)
{
	const size_t n = s->n, C = s->channels;
	double x0[4];
	for (int j = 0; j < 4; j++)
		x0[j] = energy_x0(s, ch0 + (size_t)j);
	const sdft_v4d xv = { x0[0], x0[1], x0[2], x0[3] };
	sdft_v4d su = { 0, 0, 0, 0 }, swu = { 0, 0, 0, 0 }, swuu = { 0, 0, 0, 0 };
	double sww = 0.0;
	size_t m = 0;
	for (int part = 0; part < 2; part++) {
		const size_t r0 = part ? 0 : s->pos, r1 = part ? s->pos : n;
		for (size_t r = r0; r < r1; r++, m++) {
			sdft_v4d v;
			memcpy(&v, s->ring + r * C + ch0, sizeof(v));
			const double w2 = s->win[m] * s->win[m];
			const sdft_v4d w = { w2, w2, w2, w2 };
			const sdft_v4d u = v - xv;
			su += u;
			swu += w * u;
			swuu += w * u * u;
			sww += w2;
		}
	}
	for (int j = 0; j < 4; j++)
		energy_finish(s, x0[j], su[j], swu[j], swuu[j], sww, e_out + j, mean_out + j);
}

void dsp_sdft_energies(const dsp_sdft *s, size_t ch0, size_t nch, double *energy, double *mean)
{
	if (!s || ch0 > s->channels || nch > s->channels - ch0 || !energy || !mean)
		return;
	size_t j = 0;
	for (; j + 4 <= nch; j += 4)
		energy_four(s, ch0 + j, energy + j, mean + j);
	for (; j < nch; j++)
		energy_one(s, ch0 + j, energy + j, mean + j);
}

double dsp_sdft_band_rms(const dsp_sdft *s, size_t ch, double lo_hz, double hi_hz, double fs)
{
	if (!s || ch >= s->channels || !(fs > 0.0) || !isfinite(fs) || !(lo_hz >= 0.0) ||
	    !isfinite(lo_hz) || !(hi_hz >= lo_hz))
		return NAN;
	const size_t n = s->n, half = n / 2;
	const double el = lo_hz * (double)n / fs + 1e-9, eh = hi_hz * (double)n / fs + 1e-9;
	/* K = {k >= 1 : el < k <= eh, k <= N/2}: klo = floor(el) + 1, khi = floor(eh). */
	if (el >= (double)half)
		return 0.0;    /* band starts at or above Nyquist: empty */
	const size_t klo = (size_t)floor(el) + 1;
	if (klo - 1 > s->kmax)
		return NAN;    /* lower edge not tracked */
	const size_t khi = eh >= (double)half ? half : (size_t)floor(eh);
	if (khi < klo)
		return 0.0;

	double acc;
	if (khi <= s->kmax) {
		acc = tracked_power(s, ch, klo, khi);
	} else {
		double mean;
		double e;
		energy_one(s, ch, &e, &mean);
		const size_t above = khi - s->kmax, rest = half - khi;
		if (rest < above) {
			/* Parseval: sum_{k=0}^{N/2} c_k |X_k|^2 = N sum y^2; take away the tracked
			 * bins below the band and the (fewer) bins above it. */
			const double total = (double)n * e;
			acc = total - tracked_power(s, ch, 0, klo - 1);
			if (rest)
				acc -= direct_power(s, ch, mean, khi + 1, half);
			/* A residual this small is the rounding of the subtraction, not signal: a
			 * band with no energy must read 0, not sqrt(eps) of the window's RMS. */
			if (acc <= SDFT_PARSEVAL_FLOOR * total)
				acc = 0.0;
		} else {
			acc = tracked_power(s, ch, klo, s->kmax) +
			      direct_power(s, ch, mean, s->kmax + 1, khi);
		}
	}
	if (acc < 0.0)
		acc = 0.0;     /* cancellation in the Parseval path on a near-empty band */
	return sqrt(acc / ((double)n * s->sum_w2));
}

static double range_sum(const double *v, size_t a, size_t b)
{
	double acc = 0.0;
	for (size_t k = a; k <= b; k++)
		acc += v[k];
	return acc;
}

/* Several adjacent bands of one channel at once: the tracked bins are read and the ring's energy
 * summed once for all of them (band_rms per band would repeat both). Bin ranges, the Parseval
 * path and its floor are exactly those of dsp_sdft_band_rms. */
static int bands_core(const dsp_sdft *s, size_t ch, const double *edges_hz, size_t n_edges,
		      double fs, const double *given, double *rms)
{
	enum { MAXB = 16, MAXK = 1024 };
	if (!s || ch >= s->channels || !edges_hz || !rms || n_edges < 2 || n_edges > MAXB + 1 ||
	    !(fs > 0.0) || !isfinite(fs))
		return -EINVAL;
	const size_t n = s->n, half = n / 2;
	size_t klo[MAXB], khi[MAXB], ktop = 0;
	int empty[MAXB], para = 0;
	for (size_t b = 0; b + 1 < n_edges; b++) {
		const double lo = edges_hz[b], hi = edges_hz[b + 1];
		if (!(lo >= 0.0) || !isfinite(lo) || !(hi >= lo))
			return -EINVAL;
		const double el = lo * (double)n / fs + 1e-9, eh = hi * (double)n / fs + 1e-9;
		empty[b] = el >= (double)half;
		if (empty[b])
			continue;
		klo[b] = (size_t)floor(el) + 1;
		if (klo[b] - 1 > s->kmax)
			return -EDOM;
		khi[b] = eh >= (double)half ? half : (size_t)floor(eh);
		if (khi[b] < klo[b]) {
			empty[b] = 1;
			continue;
		}
		size_t top = khi[b];
		if (khi[b] > s->kmax) {
			para = 1;
			/* Parseval needs the bins below the band, the direct route all tracked ones */
			top = half - khi[b] < khi[b] - s->kmax ? klo[b] - 1 : s->kmax;
		}
		if (top > ktop)
			ktop = top;
	}
	if (ktop >= MAXK) {
		for (size_t b = 0; b + 1 < n_edges; b++)
			rms[b] = dsp_sdft_band_rms(s, ch, edges_hz[b], edges_hz[b + 1], fs);
		return 0;
	}
	/* pw[k] = c_k |X_k|^2 over the tracked bins 0..ktop; each band sums its own range (a
	 * difference of prefix sums would lose a small band to the large low-frequency power) */
	double complex X[MAXK];
	double pw[MAXK];
	win_range(s, ch, 0, ktop, X);
	for (size_t k = 0; k <= ktop; k++)
		pw[k] = coef(n, k) * (creal(X[k]) * creal(X[k]) + cimag(X[k]) * cimag(X[k]));
	double mean = 0.0, e = 0.0;
	if (para && given) {
		e = given[0];
		mean = given[1];
	} else if (para) {
		energy_one(s, ch, &e, &mean);
	}
	for (size_t b = 0; b + 1 < n_edges; b++) {
		if (empty[b]) {
			rms[b] = 0.0;
			continue;
		}
		double p;
		const size_t lo = klo[b], hi = khi[b];
		if (hi <= s->kmax) {
			p = range_sum(pw, lo, hi);
		} else {
			const size_t above = hi - s->kmax, rest = half - hi;
			if (rest < above) {
				const double total = (double)n * e;
				p = total - range_sum(pw, 0, lo - 1);
				if (rest)
					p -= direct_power(s, ch, mean, hi + 1, half);
				if (p <= SDFT_PARSEVAL_FLOOR * total)
					p = 0.0;
			} else {
				p = range_sum(pw, lo, s->kmax) +
				    direct_power(s, ch, mean, s->kmax + 1, hi);
			}
		}
		if (p < 0.0)
			p = 0.0;
		rms[b] = sqrt(p / ((double)n * s->sum_w2));
	}
	return 0;
}

int dsp_sdft_bands(const dsp_sdft *s, size_t ch, const double *edges_hz, size_t n_edges, double fs,
		   double *rms)
{
	return bands_core(s, ch, edges_hz, n_edges, fs, NULL, rms);
}

int dsp_sdft_bands_at(const dsp_sdft *s, size_t ch, const double *edges_hz, size_t n_edges,
		      double fs, double energy, double mean, double *rms)
{
	const double given[2] = { energy, mean };
	return bands_core(s, ch, edges_hz, n_edges, fs, given, rms);
}

void dsp_sdft_spectrum(dsp_sdft *s, size_t ch, double *out)
{
	if (!s || ch >= s->channels || !out)
		return;
	const size_t n = s->n;
	const double mean = ring_mean(s, ch);
	for (size_t m = 0; m < n; m++)
		s->fft_in[m] = ring_y(s, ch, m, mean);
	fftw_execute(s->plan);
	/* |X| as sqrt(re^2 + im^2): amplitudes of positions in mm neither overflow nor underflow
	 * here, and hypot's care for that costs more than the FFT */
	for (size_t k = 0; k <= n / 2; k++) {
		const double re = creal(s->fft_out[k]), im = cimag(s->fft_out[k]);
		out[k] = coef(n, k) * sqrt(re * re + im * im) / s->sum_w;
	}
}

size_t dsp_sdft_bin_of(size_t n, double hz, double fs)
{
	if (!(fs > 0.0) || isnan(hz) || hz <= 0.0)
		return 0;
	const double b = round(hz * (double)n / fs);
	if (!(b < (double)(n / 2)))
		return n / 2;
	return (size_t)b;
}
