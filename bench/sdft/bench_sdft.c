/* bench/sdft/bench_sdft.c — cost of dsp_sdft_push per bin-update and per channel-sample, side by
 * side with the naive per-hop route (one FFTW r2c of size N per sample per channel), for a full
 * body (58 markers x 3 axes = 174 channels, N = 480 = 4 s at 120 Hz); plus the read-side costs
 * (bins, band RMS with the Parseval path, full spectrum). Thread CPU time, best of 9 runs.
 */
#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dsp/sdft.h"

#define CHANNELS 174
#define WIN_N 480
#define REPS 9

static double now_s(void)
{
	struct timespec ts;
	/* thread CPU time: the build machine is shared, so wall time would count other jobs */
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double *make_signal(size_t samples)
{
	double *x = malloc(samples * CHANNELS * sizeof(double));
	if (!x)
		abort();
	uint64_t r = 88172645463325252ULL;
	for (size_t i = 0; i < samples * CHANNELS; i++) {
		r ^= r << 13, r ^= r >> 7, r ^= r << 17;
		const size_t t = i / CHANNELS, c = i % CHANNELS;
		x[i] = 800.0 + 100.0 * sin(0.01 * (double)t + (double)c) +
		       (double)(r >> 11) * 0x1.0p-53;
	}
	return x;
}

/* ns per push of one sample to every channel, best of REPS. */
static double time_push(dsp_sdft *s, const double *x, size_t samples)
{
	double best = INFINITY;
	for (int rep = 0; rep < REPS; rep++) {
		const double t0 = now_s();
		for (size_t i = 0; i < samples; i++)
			dsp_sdft_push(s, x + i * CHANNELS);
		const double dt = (now_s() - t0) / (double)samples * 1e9;
		best = dt < best ? dt : best;
	}
	return best;
}

/* Naive route: per sample, per channel, ring update + window-order copy + r2c of size N.
 * Returns ns per channel-sample, best of REPS. */
static double time_naive(const double *x, size_t samples, unsigned flags, double *sink)
{
	double *ring = calloc((size_t)WIN_N * CHANNELS, sizeof(double));
	double *in = fftw_malloc(WIN_N * sizeof(double));
	fftw_complex *out = fftw_malloc((WIN_N / 2 + 1) * sizeof(fftw_complex));
	if (!ring || !in || !out)
		abort();
	fftw_plan p = fftw_plan_dft_r2c_1d(WIN_N, in, out, flags);
	double best = INFINITY;
	for (int rep = 0; rep < REPS; rep++) {
		size_t pos = 0;
		const double t0 = now_s();
		for (size_t i = 0; i < samples; i++) {
			for (size_t c = 0; c < CHANNELS; c++) {
				double *rc = ring + c * WIN_N;
				rc[pos] = x[i * CHANNELS + c];
				/* window order: oldest (pos + 1) first */
				const size_t head = WIN_N - pos - 1;
				memcpy(in, rc + pos + 1, head * sizeof(double));
				memcpy(in + head, rc, (pos + 1) * sizeof(double));
				fftw_execute(p);
				*sink += creal(out[1]);
			}
			pos = pos + 1 == WIN_N ? 0 : pos + 1;
		}
		const double dt = (now_s() - t0) / ((double)samples * CHANNELS) * 1e9;
		best = dt < best ? dt : best;
	}
	fftw_destroy_plan(p);
	fftw_free(in);
	fftw_free(out);
	free(ring);
	return best;
}

int main(void)
{
	const size_t samples = 1500, naive_samples = 200;
	double *x = make_signal(samples);
	double sink = 0.0;

	printf("sdft bench: %d channels (58 markers x 3 axes), N = %d, Hann, default re-anchoring "
	       "(16N, staggered)\n\n", CHANNELS, WIN_N);
	printf("%-34s %12s %14s %16s\n", "route", "bins/ch", "ns/bin-update", "ns/ch-sample");
	double all_bins_cs = 0.0;
	const size_t kmaxes[] = { WIN_N / 2, 49 };
	for (int i = 0; i < 2; i++) {
		dsp_sdft *s = dsp_sdft_create(WIN_N, CHANNELS, kmaxes[i], DSP_WINDOW_HANN, 0);
		if (!s) {
			fprintf(stderr, "bench_sdft: create failed\n");
			return 1;
		}
		for (size_t j = 0; j < WIN_N; j++) /* fill the window first */
			dsp_sdft_push(s, x + j * CHANNELS);
		const double ns_push = time_push(s, x, samples);
		/* raw bins really updated per channel: kmax + 1 (+1 Hann guard below N/2) */
		const size_t nb = kmaxes[i] + 1 + (kmaxes[i] < WIN_N / 2 ? 1 : 0);
		const double cs = ns_push / CHANNELS;
		if (i == 0)
			all_bins_cs = cs;
		char name[64];
		snprintf(name, sizeof(name), "dsp_sdft_push kmax=%zu", kmaxes[i]);
		printf("%-34s %12zu %14.3f %16.1f\n", name, nb, cs / (double)nb, cs);
		dsp_sdft_destroy(&s);
	}
	const double naive_est = time_naive(x, naive_samples, FFTW_ESTIMATE, &sink);
	const double naive_meas = time_naive(x, naive_samples, FFTW_MEASURE, &sink);
	printf("%-34s %12d %14s %16.1f\n", "naive r2c per hop (ESTIMATE)", WIN_N / 2 + 1, "-",
	       naive_est);
	printf("%-34s %12d %14s %16.1f\n", "naive r2c per hop (MEASURE)", WIN_N / 2 + 1, "-",
	       naive_meas);
	printf("\nratio naive/SDFT per channel-sample, all bins: %.1fx (ESTIMATE), %.1fx (MEASURE)"
	       "; target >= 5x\n", naive_est / all_bins_cs, naive_meas / all_bins_cs);

	/* Read side, kmax = 49 (the engine's case: bands up to 12 Hz tracked, above by Parseval). */
	dsp_sdft *s = dsp_sdft_create(WIN_N, CHANNELS, 49, DSP_WINDOW_HANN, 0);
	if (!s)
		return 1;
	for (size_t j = 0; j < samples; j++)
		dsp_sdft_push(s, x + j * CHANNELS);
	double complex bins[50];
	double spec[WIN_N / 2 + 1];
	const int reads = 20;
	double t0 = now_s();
	for (int r = 0; r < reads; r++)
		for (size_t c = 0; c < CHANNELS; c++) {
			dsp_sdft_bins(s, c, bins);
			sink += creal(bins[3]);
		}
	const double ns_bins = (now_s() - t0) / (reads * CHANNELS) * 1e9;
	t0 = now_s();
	for (int r = 0; r < reads; r++)
		for (size_t c = 0; c < CHANNELS; c++)
			sink += dsp_sdft_band_rms(s, c, 0.0, 2.0, 120.0) +
				dsp_sdft_band_rms(s, c, 2.0, 12.0, 120.0) +
				dsp_sdft_band_rms(s, c, 12.0, 60.0, 120.0);
	const double ns_bands = (now_s() - t0) / (reads * CHANNELS) * 1e9;
	t0 = now_s();
	for (int r = 0; r < reads; r++)
		for (size_t c = 0; c < CHANNELS; c++) {
			dsp_sdft_spectrum(s, c, spec);
			sink += spec[7];
		}
	const double ns_spec = (now_s() - t0) / (reads * CHANNELS) * 1e9;
	printf("\nread side (kmax=49, per channel): bins[0..49] %.0f ns; 3 region RMS (fc 2 Hz, "
	       "12 Hz, Parseval) %.0f ns; full spectrum %.0f ns\n", ns_bins, ns_bands, ns_spec);
	dsp_sdft_destroy(&s);
	free(x);
	fprintf(stderr, "(checksum %g)\n", sink);
	return 0;
}
