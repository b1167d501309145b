/* dsp/perlin.h — 1-D improved Perlin gradient noise and a band-limited, RMS-scaled generator
 * built from it (avatar "enlivening" noise, DESIGN.md section 1 region 2).
 *
 * Noise: Perlin's improved noise (SIGGRAPH 2002) in one dimension: quintic fade
 * 6u^5 - 15u^4 + 10u^3, gradients picked by a permutation hash of the lattice index. One octave
 * is n(x) = sum_i g_i k(x - i) with k(d) = d (1 - fade(|d|)) on |d| < 1: zero at every lattice
 * point, C2, random access. Its power spectrum |K(f)|^2 (f in cycles per lattice cell) peaks at
 * 0.5 and is above half power on 0.245 .. 0.786 (numerically, see tests/enliven/perlin_kernel.py).
 * Pure math: allocation only in dsp_perlin_band_create, no I/O.
 */
#ifndef MOCAP_DSP_PERLIN_H
#define MOCAP_DSP_PERLIN_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/sos.h"

/* max over u in [0,1] of |k'(u)| + |k'(u-1)| (a dense-grid maximum 1.34715, rounded up): with
 * |g| <= 1 the slope of one octave never exceeds this many units per lattice cell. */
#define DSP_PERLIN_SLOPE_MAX 1.3472
/* Time-averaged variance of one octave: E[g^2] * integral of k(d)^2 over [-1,1] (= 0.0593851
 * for unit gradient power); the gradient set below has E[g^2] = 204/512. */
#define DSP_PERLIN_KERNEL_VAR 0.0593850593850594
#define DSP_PERLIN_GRAD_POWER (204.0 / 512.0)
#define DSP_PERLIN_MAX_OCTAVES 12

/* One noise field: a 256-entry permutation drawn from the seed. Plain value, no allocation. */
typedef struct dsp_perlin {
	uint8_t perm[256];      /* permutation of 0..255 (Fisher-Yates from the seed) */
	double shift;           /* lattice offset in [0, 2^20): decorrelates fields at x = 0 */
} dsp_perlin;

/* Fill p from seed: the same seed always gives the same field. */
void dsp_perlin_init(dsp_perlin *p, uint64_t seed);

/* Noise value at x lattice units (any real x; period 2^24 cells). |value| <= 0.5 (|g| <= 1 and
 * k(d) <= 0.25 on each side). Random access, no state. */
double dsp_perlin_eval(const dsp_perlin *p, double x);

/* Band-limited generator: three independent axes, each a sum of octaves whose lattice rates are
 * spread geometrically between f_lo/0.3 and f_hi/0.9 (one octave at sqrt(f_lo*f_hi)/0.52 when
 * the band is narrower than 3:1), equal variance per octave (power ~ 1/f across the band),
 * optionally shaped by a Butterworth band-pass [f_lo, f_hi] (dsp_butter_design) and scaled so
 * that the expected RMS per axis equals rms (time average; computed from the kernel spectrum and
 * the filter's response, not measured). */
typedef struct dsp_perlin_band_config {
	double fs;              /* sample rate (Hz), > 0 */
	double f_lo, f_hi;      /* band edges (Hz), 0 < f_lo < f_hi < fs/2 */
	double rms;             /* target RMS per axis, in output units (e.g. degrees), >= 0 */
	int bandpass_order;     /* 0 = no shaping, 1..8 = Butterworth band-pass order (default 2) */
	uint64_t seed;          /* fields are derived from (seed, axis, octave) */
	double limit;           /* > 0: soft limiter, |output| < limit (identity below 0.75 limit,
				 * then k + (limit - k) tanh((|x| - k) / (limit - k)), k = 0.75 limit:
				 * C1, slope <= 1, so the step bound still holds); 0 = off */
} dsp_perlin_band_config;

typedef struct dsp_perlin_band dsp_perlin_band;

/* Create a generator positioned at sample 0 (with band-pass shaping the filter has already run
 * over a warm-up of ceil(10 fs / f_lo) samples before sample 0, so there is no start transient).
 * Returns NULL and writes a one-line reason naming the field into err on invalid arguments or
 * out of memory. Caller owns the result (dsp_perlin_band_destroy). */
dsp_perlin_band *dsp_perlin_band_create(const dsp_perlin_band_config *cfg, char *err,
					size_t errlen);

/* Accepts NULL and *g == NULL; sets *g to NULL. */
void dsp_perlin_band_destroy(dsp_perlin_band **g);

/* Next sample of the three axes into out[3]; advances by one sample. Does not allocate. */
void dsp_perlin_band_next(dsp_perlin_band *g, double out[3]);

/* Random access: reposition so that the next call to dsp_perlin_band_next returns sample n.
 * Without shaping this is O(1) and exact; with shaping the filter re-runs its warm-up before n
 * (O(10 fs / f_lo)), so the value equals the sequential one to within the decayed transient. */
void dsp_perlin_band_seek(dsp_perlin_band *g, uint64_t n);

/* Upper bound of |x[n+1] - x[n]| on any axis: sum over octaves of amplitude * SLOPE_MAX *
 * rate / fs, multiplied by the l1 norm of the band-pass impulse response when shaped. */
double dsp_perlin_band_step_bound(const dsp_perlin_band *g);

/* The lattice rates used (Hz) into rates[max]; returns the number of octaves. */
size_t dsp_perlin_band_octaves(const dsp_perlin_band *g, double *rates, size_t max);

/* Expected fraction of the output power inside [f_lo, f_hi] (from the same spectrum model). */
double dsp_perlin_band_inband(const dsp_perlin_band *g);

#endif
