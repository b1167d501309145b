/* bench/enliven/bench_enliven.c — cost of the avatar noise: dsp_perlin_band_create per joint,
 * and dsp_perlin_band_next per joint-sample (3 axes) for each default class band, with and
 * without the order-2 band-pass; prints how many joints one core keeps up with at 120 Hz.
 */
#include <stdio.h>
#include <time.h>

#include "dsp/perlin.h"

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
	static const char *const name[] = { "hips", "waist", "neck", "wrist", "hand" };
	static const double lo[] = { 0.25, 0.5, 1.0, 2.0, 4.0 };
	const size_t n = 2000000;
	printf("%-6s %-8s %7s %12s %14s %16s\n", "class", "band", "octaves", "create (ms)",
	       "ns/joint-sample", "joints @120 Hz/core");
	for (int order = 0; order <= 2; order += 2) {
		for (int c = 0; c < 5; c++) {
			dsp_perlin_band_config cfg = { .fs = 120, .f_lo = lo[c], .f_hi = 12, .rms = 1,
						       .bandpass_order = order, .seed = 1, .limit = 4 };
			char err[128];
			double t0 = now();
			dsp_perlin_band *g = dsp_perlin_band_create(&cfg, err, sizeof err);
			double t1 = now();
			if (!g) {
				fprintf(stderr, "bench_enliven: %s\n", err);
				return 1;
			}
			double v[3], sink = 0;
			for (size_t i = 0; i < n; i++) {
				dsp_perlin_band_next(g, v);
				sink += v[0];
			}
			double t2 = now(), ns = 1e9 * (t2 - t1) / (double)n;
			double rates[DSP_PERLIN_MAX_OCTAVES];
			printf("%-6s %-8s %7zu %12.2f %14.1f %16.0f%s\n", name[c],
			       order ? "bp2" : "raw", dsp_perlin_band_octaves(g, rates, 12),
			       1e3 * (t1 - t0), ns, 1e9 / (ns * 120.0), sink == 1234.5 ? " " : "");
			dsp_perlin_band_destroy(&g);
		}
	}
	return 0;
}
