/* dsp/perlin.c — 1-D improved Perlin noise (quintic fade, 3-level permutation hash of the
 * lattice index, 16 gradients +-k/8) and the band-limited generator of dsp/perlin.h.
 * The RMS scale and the in-band fraction come from the analytic spectrum of the sum of octaves,
 * S(f) = sum_k a^2 E[g^2] |K(f/L_k)|^2 / L_k, times |H(f)|^2 of the optional band-pass, integrated
 * over [0, fs/2]; K (the kernel's Fourier transform) is tabulated by Simpson's
 * rule (once per process). Reference: K. Perlin, "Improving Noise", SIGGRAPH 2002.
 */
#include "dsp/perlin.h"

#include <complex.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"

#define KTAB_DX (1.0 / 64.0)    /* |K(x)|^2 table step, cycles per cell */
#define KTAB_N 769              /* x in [0, 12]: beyond, |K|^2 < 1e-9 of its peak */
#define SIMPSON_N 256           /* intervals over d in [0, 1] */
#define FREQ_N 8192             /* integration intervals over [0, fs/2] */

struct dsp_perlin_band {
	dsp_perlin_band_config cfg;
	size_t n_oct;
	double rate[DSP_PERLIN_MAX_OCTAVES];    /* lattice rate, Hz */
	double step[DSP_PERLIN_MAX_OCTAVES];    /* lattice cells per sample = rate / fs */
	double amp;                             /* amplitude of every octave (equal variance) */
	dsp_perlin field[3][DSP_PERLIN_MAX_OCTAVES];
	int shaped;
	dsp_sos sos;
	double state[3][2 * DSP_SOS_MAX_SECTIONS];
	uint64_t warmup;                        /* samples run before a seek target */
	uint64_t n;                             /* index of the next sample */
	double step_bound;
	double inband;
};

static uint64_t splitmix64(uint64_t *s)
{
	uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}

void dsp_perlin_init(dsp_perlin *p, uint64_t seed)
{
	uint64_t s = seed;
	for (int i = 0; i < 256; i++)
		p->perm[i] = (uint8_t)i;
	for (int i = 255; i > 0; i--) {
		int j = (int)(splitmix64(&s) % (uint64_t)(i + 1));
		uint8_t t = p->perm[i];
		p->perm[i] = p->perm[j];
		p->perm[j] = t;
	}
	p->shift = (double)(splitmix64(&s) >> 44);     /* 20 bits: [0, 2^20) */
}

static inline double fade(double u)
{
	return u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
}

static inline uint8_t lattice_hash(const uint8_t *P, uint64_t i)
{
	return P[(P[(P[(i >> 16) & 255] + ((i >> 8) & 255)) & 255] + (i & 255)) & 255];
}

/* 16 gradients: +-1/8 .. +-8/8, mean 0, mean square 204/512. */
static inline double gradient(uint8_t h)
{
	double g = (double)((h & 7) + 1) / 8.0;
	return (h & 8) ? -g : g;
}

double dsp_perlin_eval(const dsp_perlin *p, double x)
{
	x += p->shift;
	double fl = floor(x);
	double u = x - fl;
	uint64_t i = (uint64_t)(int64_t)fl;
	double g0 = gradient(lattice_hash(p->perm, i));
	double g1 = gradient(lattice_hash(p->perm, i + 1));
	double s = fade(u);
	return g0 * u * (1.0 - s) + g1 * (u - 1.0) * s;
}

static double kernel(double d)
{
	return d * (1.0 - fade(d));     /* d in [0, 1] */
}

/* |K(x)|^2 = 4 (integral_0^1 k(d) sin(2 pi x d) dd)^2 (k is odd). */
static void kernel_table(double *tab)
{
	const double h = 1.0 / SIMPSON_N;
	for (int j = 0; j < KTAB_N; j++) {
		double x = j * KTAB_DX, s = 0.0;
		for (int m = 0; m <= SIMPSON_N; m++) {
			double d = m * h;
			double w = (m == 0 || m == SIMPSON_N) ? 1.0 : (m & 1) ? 4.0 : 2.0;
			s += w * kernel(d) * sin(2.0 * M_PI * x * d);
		}
		s *= h / 3.0;
		tab[j] = 4.0 * s * s;
	}
}

/* The table is the same for every generator: computed once (pthread_once, thread-safe). */
static double ktab[KTAB_N];
static pthread_once_t ktab_once = PTHREAD_ONCE_INIT;

static void ktab_init(void)
{
	kernel_table(ktab);
}

static double kernel_power(const double *tab, double x)
{
	double p = x / KTAB_DX;
	if (p >= KTAB_N - 1)
		return 0.0;
	int j = (int)p;
	double a = p - j;
	return tab[j] * (1.0 - a) + tab[j + 1] * a;
}

static double sos_power(const dsp_sos *f, double freq, double fs)
{
	double complex z1 = cexp(-I * 2.0 * M_PI * freq / fs), z2 = z1 * z1;
	double complex h = 1.0;
	for (int s = 0; s < f->nsec; s++) {
		const double *c = f->c[s];
		h *= (c[0] + c[1] * z1 + c[2] * z2) / (c[3] + c[4] * z1 + c[5] * z2);
	}
	double a = cabs(h);
	return a * a;
}

static void choose_rates(dsp_perlin_band *g)
{
	double lo = g->cfg.f_lo / 0.3, hi = g->cfg.f_hi / 0.9;
	size_t n = 1;
	if (hi > lo)
		n = 1 + (size_t)lround(log2(hi / lo));
	if (n > DSP_PERLIN_MAX_OCTAVES)
		n = DSP_PERLIN_MAX_OCTAVES;
	g->n_oct = n;
	if (n == 1) {
		g->rate[0] = sqrt(g->cfg.f_lo * g->cfg.f_hi) / 0.52;
		return;
	}
	for (size_t k = 0; k < n; k++)
		g->rate[k] = lo * pow(hi / lo, (double)k / (double)(n - 1));
}

static void set_err(char *err, size_t len, const char *msg)
{
	if (err && len)
		snprintf(err, len, "%s", msg);
}

/* Variance (unit amplitude) and in-band fraction of the modelled spectrum. */
static double spectrum_model(dsp_perlin_band *g, const double *tab)
{
	double fs = g->cfg.fs, df = 0.5 * fs / FREQ_N, tot = 0.0, in = 0.0;
	for (int m = 0; m <= FREQ_N; m++) {
		double f = m * df, s = 0.0;
		for (size_t k = 0; k < g->n_oct; k++)
			s += kernel_power(tab, f / g->rate[k]) / g->rate[k];
		s *= DSP_PERLIN_GRAD_POWER;
		if (g->shaped)
			s *= sos_power(&g->sos, f, fs);
		double w = (m == 0 || m == FREQ_N) ? 0.5 : 1.0;
		tot += w * s;
		if (f >= g->cfg.f_lo && f <= g->cfg.f_hi)
			in += w * s;
	}
	g->inband = tot > 0 ? in / tot : 0.0;
	return 2.0 * tot * df;  /* two-sided */
}

static void raw_sample(const dsp_perlin_band *g, uint64_t n, double out[3])
{
	for (int a = 0; a < 3; a++) {
		double v = 0.0;
		for (size_t k = 0; k < g->n_oct; k++)
			v += dsp_perlin_eval(&g->field[a][k], (double)n * g->step[k]);
		out[a] = g->amp * v;
	}
}

dsp_perlin_band *dsp_perlin_band_create(const dsp_perlin_band_config *cfg, char *err,
					size_t errlen)
{
	if (!cfg) {
		set_err(err, errlen, "no configuration");
		return NULL;
	}
	if (!(cfg->fs > 0) || !isfinite(cfg->fs)) {
		set_err(err, errlen, "fs: expected a sample rate > 0");
		return NULL;
	}
	if (!(cfg->f_lo > 0) || !(cfg->f_hi > cfg->f_lo) || !(cfg->f_hi < cfg->fs / 2)) {
		set_err(err, errlen, "band: expected 0 < f_lo < f_hi < fs/2");
		return NULL;
	}
	if (!(cfg->rms >= 0) || !isfinite(cfg->rms)) {
		set_err(err, errlen, "rms: expected a finite value >= 0");
		return NULL;
	}
	if (!(cfg->limit >= 0) || !isfinite(cfg->limit)) {
		set_err(err, errlen, "limit: expected a finite value >= 0");
		return NULL;
	}
	if (cfg->bandpass_order < 0 || cfg->bandpass_order > DSP_BUTTER_MAX_ORDER) {
		set_err(err, errlen, "bandpass_order: expected 0 (none) .. 8");
		return NULL;
	}
	dsp_perlin_band *g = calloc(1, sizeof *g);
	if (!g) {
		set_err(err, errlen, "out of memory");
		goto fail;
	}
	g->cfg = *cfg;
	choose_rates(g);
	uint64_t s = cfg->seed ^ 0x6A09E667F3BCC909ull;
	for (int a = 0; a < 3; a++)
		for (size_t k = 0; k < g->n_oct; k++) {
			dsp_perlin_init(&g->field[a][k], splitmix64(&s));
			g->step[k] = g->rate[k] / cfg->fs;
		}
	if (cfg->bandpass_order > 0) {
		double c[DSP_SOS_MAX_SECTIONS][6];
		int nsec = 0;
		if (dsp_butter_design(DSP_BUTTER_BANDPASS, cfg->bandpass_order, cfg->f_lo, cfg->f_hi,
				      cfg->fs, c, DSP_SOS_MAX_SECTIONS, &nsec) < 0 ||
		    dsp_sos_init(&g->sos, (const double (*)[6])c, nsec) < 0) {
			set_err(err, errlen, "band: the band-pass cannot be designed for these edges");
			goto fail;
		}
		g->shaped = 1;
		g->warmup = (uint64_t)ceil(10.0 * cfg->fs / cfg->f_lo);
	}
	pthread_once(&ktab_once, ktab_init);
	double var1 = spectrum_model(g, ktab);
	g->amp = var1 > 0 ? cfg->rms / sqrt(var1) : 0.0;
	double slope = 0.0;
	for (size_t k = 0; k < g->n_oct; k++)
		slope += g->amp * DSP_PERLIN_SLOPE_MAX * g->step[k];
	if (g->shaped) {
		/* l1 norm of the impulse response over the warm-up length (the tail beyond is
		 * below 1e-15 of the peak: poles decay by e^-40 or more over that span). */
		double st[2 * DSP_SOS_MAX_SECTIONS] = { 0 }, l1 = 0.0;
		for (uint64_t n = 0; n < g->warmup; n++)
			l1 += fabs(dsp_sos_step(&g->sos, st, n == 0 ? 1.0 : 0.0));
		slope *= l1;
	}
	g->step_bound = slope;
	dsp_perlin_band_seek(g, 0);
	return g;
fail:
	free(g);
	return NULL;
}

void dsp_perlin_band_destroy(dsp_perlin_band **g)
{
	if (!g || !*g)
		return;
	free(*g);
	*g = NULL;
}

static double soft_limit(double x, double lim)
{
	double k = 0.75 * lim, a = fabs(x);
	if (a <= k)
		return x;
	double y = k + (lim - k) * tanh((a - k) / (lim - k));
	return x < 0 ? -y : y;
}

void dsp_perlin_band_next(dsp_perlin_band *g, double out[3])
{
	raw_sample(g, g->n, out);
	if (g->shaped)
		for (int a = 0; a < 3; a++)
			out[a] = dsp_sos_step(&g->sos, g->state[a], out[a]);
	if (g->cfg.limit > 0)
		for (int a = 0; a < 3; a++)
			out[a] = soft_limit(out[a], g->cfg.limit);
	g->n++;
}

void dsp_perlin_band_seek(dsp_perlin_band *g, uint64_t n)
{
	if (!g->shaped) {
		g->n = n;
		return;
	}
	/* Shaped: output sample n reads the field at index n + warmup, so the w field samples
	 * before it (indices n .. n + w - 1, never negative) fill the filter's history. */
	double tmp[3];
	memset(g->state, 0, sizeof g->state);
	for (uint64_t k = 0; k < g->warmup; k++) {
		raw_sample(g, n + k, tmp);
		for (int a = 0; a < 3; a++)
			dsp_sos_step(&g->sos, g->state[a], tmp[a]);
	}
	g->n = n + g->warmup;
}

double dsp_perlin_band_step_bound(const dsp_perlin_band *g)
{
	return g->step_bound;
}

size_t dsp_perlin_band_octaves(const dsp_perlin_band *g, double *rates, size_t max)
{
	for (size_t k = 0; k < g->n_oct && k < max; k++)
		rates[k] = g->rate[k];
	return g->n_oct;
}

double dsp_perlin_band_inband(const dsp_perlin_band *g)
{
	return g->inband;
}
