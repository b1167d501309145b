/* bench/filter/bench_filter.c — cost of the Butterworth design and of the SOS cascade.
 * Times dsp_butter_design (per call) and dsp_sos_step / dsp_sos_run (ns per sample) for the
 * section counts a stream uses (order 2 -> 1 section ... band-pass order 8 -> 8 sections).
 * Prints one line per measurement; no assertions (timings are not tests).
 */
#include <stdio.h>
#include <time.h>

#include "dsp/butter.h"
#include "dsp/sos.h"

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;

static void bench_design(dsp_butter_type type, int order, double f1, double f2, const char *name)
{
	double sos[DSP_SOS_MAX_SECTIONS][6];
	int nsec = 0, reps = 20000;
	double t0 = now_s();
	for (int i = 0; i < reps; i++) {
		/* Vary the cut-off a little so nothing is hoisted out of the loop. */
		dsp_butter_design(type, order, f1 * (1.0 + 1e-9 * i), f2, 120.0, sos,
				  DSP_SOS_MAX_SECTIONS, &nsec);
		sink += sos[0][0];
	}
	double dt = now_s() - t0;
	printf("design %-18s %2d sections: %8.3f us/design\n", name, nsec, 1e6 * dt / reps);
}

static void bench_cascade(dsp_butter_type type, int order, double f1, double f2, const char *name)
{
	enum { BLOCK = 4096, CH = 64 };
	static double x[BLOCK], y[BLOCK], state[CH][2 * DSP_SOS_MAX_SECTIONS];
	double sos[DSP_SOS_MAX_SECTIONS][6];
	dsp_sos f;
	int nsec = 0;

	dsp_butter_design(type, order, f1, f2, 120.0, sos, DSP_SOS_MAX_SECTIONS, &nsec);
	dsp_sos_init(&f, (const double(*)[6])sos, nsec);
	for (int i = 0; i < BLOCK; i++)
		x[i] = (double)((i * 7919) % 1000) * 1e-3;

	/* One sample at a time across 64 channels (how a stream engine feeds frames). */
	for (int c = 0; c < CH; c++)
		dsp_sos_reset(&f, state[c], x[0]);
	long n = 0;
	double t0 = now_s(), acc = 0.0;
	for (int rep = 0; rep < 40; rep++)
		for (int i = 0; i < BLOCK; i++)
			for (int c = 0; c < CH; c++, n++)
				acc += dsp_sos_step(&f, state[c], x[i]);
	double dt_step = now_s() - t0;
	sink += acc;

	/* A block through one channel. */
	long m = 0;
	t0 = now_s();
	for (int rep = 0; rep < 1000; rep++, m += BLOCK)
		dsp_sos_run(&f, state[0], x, y, BLOCK, 1);
	double dt_run = now_s() - t0;
	sink += y[BLOCK - 1];

	printf("cascade %-17s %2d sections: step x64 channels %6.2f ns/sample, run %6.2f ns/sample"
	       " (%.1f M samples/s)\n",
	       name, nsec, 1e9 * dt_step / (double)n, 1e9 * dt_run / (double)m,
	       1e-6 * (double)m / dt_run);
}

int main(void)
{
	bench_design(DSP_BUTTER_LOWPASS, 2, 2.0, 0.0, "lowpass 2, 2 Hz");
	bench_design(DSP_BUTTER_LOWPASS, 8, 2.0, 0.0, "lowpass 8, 2 Hz");
	bench_design(DSP_BUTTER_BANDPASS, 8, 2.0, 12.0, "bandpass 8, 2-12");
	bench_cascade(DSP_BUTTER_LOWPASS, 2, 2.0, 0.0, "lowpass 2, 2 Hz");
	bench_cascade(DSP_BUTTER_LOWPASS, 4, 2.0, 0.0, "lowpass 4, 2 Hz");
	bench_cascade(DSP_BUTTER_LOWPASS, 8, 2.0, 0.0, "lowpass 8, 2 Hz");
	bench_cascade(DSP_BUTTER_BANDPASS, 8, 2.0, 12.0, "bandpass 8, 2-12");
	return 0;
}
