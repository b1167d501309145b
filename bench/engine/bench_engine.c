/* bench/engine/bench_engine.c — the per-stream engine alone, all tiers on (live, settled, bands
 * every 0.1 s, Hann, N = 480 at 120 Hz, order 2): marker-frames per second on one core, and the
 * engine's memory per marker. Input is made in memory (slow gestures + tremor + noise) so no I/O
 * is measured; outputs go to a sink that only touches them.
 * Usage: bench_engine [markers] [seconds-of-signal]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dsp/engine.h"

/* Thread CPU time: the machines are shared, so wall time would measure the neighbours too. */
static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink_acc;
static unsigned long long n_frames, n_bands;

static void on_frame(void *ud, const dsp_frame_out *f)
{
	(void)ud;
	sink_acc += f->pos[0] + f->speed[0];
	n_frames++;
}

static void on_bands(void *ud, const dsp_bands_out *b)
{
	(void)ud;
	sink_acc += b->region2[0];
	n_bands++;
}

static const char *const skel[] = {
	"Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm",
	"LeftHand", "LeftHandIndex1", "LeftHandThumb1", "LeftHandMiddle1", "RightShoulder", "RightArm",
	"RightForeArm", "RightHand", "RightHandIndex1", "RightHandThumb1", "RightHandMiddle1",
};

static void names_for(size_t n, char **names, int all_hips)
{
	for (size_t m = 0; m < n; m++) {
		names[m] = malloc(64);
		if (all_hips)
			snprintf(names[m], 64, "Hips_%zu", m);
		else if (m < 20)
			snprintf(names[m], 64, "%s", skel[m]);
		else
			snprintf(names[m], 64, "%sExtra%zu", skel[m % 20], m);
	}
}

static double run(size_t n, size_t frames, int all_hips, size_t *mem_per_marker, int report)
{
	char **names = calloc(n, sizeof(char *));
	names_for(n, names, all_hips);
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	dsp_engine_sink s = { NULL, on_frame, on_bands, NULL, NULL };
	char err[256];
	const char **hints = calloc(n, sizeof(char *));
	for (size_t m = 0; all_hips && m < n; m++)
		hints[m] = "hips";
	dsp_engine *e = dsp_engine_create(120.0, n, (const char *const *)names, hints, &cfg, &s, err,
					  sizeof(err));
	free(hints);
	if (!e) {
		fprintf(stderr, "create: %s\n", err);
		exit(1);
	}
	/* Precompute one second of input per marker, replayed with an offset that grows. */
	size_t period = 1200;
	double *in = malloc(period * 3 * n * sizeof(double));
	unsigned long long rng = 88172645463325252ull;
	for (size_t i = 0; i < period; i++)
		for (size_t c = 0; c < 3 * n; c++) {
			rng ^= rng << 13;
			rng ^= rng >> 7;
			rng ^= rng << 17;
			double u = (double)(rng >> 11) / 9007199254740992.0 - 0.5;
			double t = (double)i / 120.0;
			in[i * 3 * n + c] = 100.0 * (double)(c % 7) + 40.0 * sin(2 * M_PI * 0.1 * t + (double)c) +
					    0.02 * sin(2 * M_PI * 6.0 * t) + 0.2 * u;
		}
	double *fr = malloc(3 * n * sizeof(double));
	double t0 = now();
	for (size_t i = 0; i < frames; i++) {
		const double *src = in + (i % period) * 3 * n;
		double off = (double)(i / period) * 0.01;
		for (size_t c = 0; c < 3 * n; c++)
			fr[c] = src[c] + off;
		dsp_engine_push(e, i, NAN, fr);
	}
	dsp_engine_finish(e);
	double dt = now() - t0;
	const dsp_engine_info *inf = dsp_engine_info_get(e);
	if (mem_per_marker)
		*mem_per_marker = dsp_engine_memory(e) / n;
	if (report)
		fprintf(stdout, "  L = %zu, B = %zu, N = %zu\n", inf->settle_frames, inf->block_frames,
			inf->window_n);
	dsp_engine_destroy(&e);
	for (size_t m = 0; m < n; m++)
		free(names[m]);
	free(names);
	free(in);
	free(fr);
	return dt;
}

int main(int argc, char **argv)
{
	size_t n = argc > 1 ? (size_t)atol(argv[1]) : 58;
	double secs = argc > 2 ? atof(argv[2]) : 120.0;
	size_t frames = (size_t)(secs * 120.0);
	printf("engine alone: %zu markers, 120 Hz, %zu frames, order 2, Hann N=480, bands every 0.1 s,\n"
	       "live + settled tiers, raw derivatives on\n", n, frames);
	size_t mem = 0, memh = 0;
	run(n, 2400, 0, NULL, 0); /* warm-up */
	double best = 1e30;
	for (int rep = 0; rep < 3; rep++) {
		double dt = run(n, frames, 0, &mem, rep == 0);
		if (dt < best)
			best = dt;
	}
	double mfps = (double)(n * frames) / best;
	printf("  best of 3 (thread CPU time): %.3f s -> %.0f marker-frames/s (target >= 2,000,000): %s\n", best, mfps,
	       mfps >= 2e6 ? "met" : "MISSED");
	printf("  per marker-frame: %.1f ns\n", 1e9 * best / (double)(n * frames));
	run(n, 2400, 1, &memh, 1); /* class hint "hips" for every marker: the longest settle */
	printf("memory per marker at N=480 with the settled tier: %.1f KiB (skeleton class mix), "
	       "%.1f KiB (all hips, 0.25 Hz: longest settle) (target <= 64 KiB): %s\n",
	       (double)mem / 1024.0, (double)memh / 1024.0, memh <= 65536 ? "met" : "MISSED");
	printf("(sink checksum %g, %llu frames, %llu bands)\n", sink_acc, n_frames, n_bands);
	return 0;
}
