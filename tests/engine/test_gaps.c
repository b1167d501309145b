/* tests/engine/test_gaps.c — gaps, seq jumps, bands of known tones, spectrum rows, errors.
 * Gap rules (DESIGN.md §3): a hole up to max_gap_s (0.25 s = 30 frames at 120 Hz) is linearly
 * interpolated and flagged; a longer hole publishes null and the marker restarts from steady state.
 * Tolerances are stated at each check.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"
#include "dsp/engine.h"
#include "dsp/sos.h"
#include "tests/engine/collect.h"
#include "tests/testutil.h"

#define RATE 120.0
#define NF 1200

static double sig(int m, int a, int i)
{
	double t = i / RATE;
	return 100.0 * (m + 1) + 30.0 * sin(2 * M_PI * 0.4 * t + a) + 5.0 * sin(2 * M_PI * 3.1 * t + m) +
	       0.05 * sin(2 * M_PI * 17.0 * t * (a + 1));
}

static dsp_engine *mk(size_t n, const char **names, const char **hints, collect *c,
		      dsp_engine_config *cfg)
{
	c->n = n;
	dsp_engine_sink s = collect_sink(c);
	char err[256] = "";
	dsp_engine *e = dsp_engine_create(RATE, n, names, hints, cfg, &s, err, sizeof(err));
	if (!e)
		fprintf(stderr, "create: %s\n", err);
	return e;
}

static void run_gaps(collect *c, int holes)
{
	const char *names[2] = { "RightHand", "Hips" };
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	dsp_engine *e = mk(2, names, NULL, c, &cfg);
	CHECK(e != NULL, "engine");
	for (int i = 0; i < NF; i++) {
		double p[6];
		for (int m = 0; m < 2; m++)
			for (int a = 0; a < 3; a++)
				p[3 * m + a] = sig(m, a, i);
		if (holes && ((i >= 300 && i < 324) || (i >= 700 && i < 820)))
			p[0] = p[1] = p[2] = NAN;
		CHECK(dsp_engine_push(e, (uint64_t)i, NAN, p) == 0, "push");
	}
	dsp_engine_finish(e);
	dsp_engine_stats st;
	dsp_engine_stats_get(e, &st);
	if (holes) {
		CHECK(st.filled == 24, "filled samples %llu == 24", (unsigned long long)st.filled);
		CHECK(st.nulls == 120, "null samples %llu == 120", (unsigned long long)st.nulls);
	}
	dsp_engine_destroy(&e);
}

static void test_gaps(void)
{
	collect c = { 0 }, ref = { 0 };
	run_gaps(&c, 1);
	run_gaps(&ref, 0);
	CHECK(c.n_live == NF && c.n_settled == NF, "counts live %zu settled %zu", c.n_live, c.n_settled);
	if (c.n_live != NF || c.n_settled != NF)
		return;
	/* 0.2 s hole: filled by the line between samples 299 and 324, flagged. */
	double worst = 0;
	int flags_ok = 1;
	for (int i = 0; i < NF; i++) {
		int in_short = i >= 300 && i < 324;
		if (c.live[i].filled[0] != in_short || c.live[i].filled[1] != 0)
			flags_ok = 0;
		if (c.settled[i].filled[0] != in_short)
			flags_ok = 0;
		if (in_short)
			for (int a = 0; a < 3; a++) {
				double w = (i - 299) / 25.0;
				double want = sig(0, a, 299) + (sig(0, a, 324) - sig(0, a, 299)) * w;
				worst = fmax(worst, fabs(c.live[i].raw[a] - want));
			}
	}
	CHECK(flags_ok, "filled flags exactly on the 24 short-hole frames, both tiers");
	CHECK(worst <= 1e-9, "short hole is the linear interpolation (max diff %.3g, tol 1e-9 mm)", worst);
	/* 1 s hole: null in both tiers, speed/accel null too. */
	int nulls_ok = 1;
	for (int i = 700; i < 820; i++)
		if (!isnan(c.live[i].pos[0]) || !isnan(c.settled[i].pos[0]) || !isnan(c.live[i].speed[0]) ||
		    !isnan(c.live[i].accel[0]) || !isnan(c.live[i].raw[0]))
			nulls_ok = 0;
	CHECK(nulls_ok, "1 s hole publishes null (pos, raw, speed, accel; live and settled)");
	CHECK(!isnan(c.live[699].pos[0]) && !isnan(c.live[820].pos[0]), "valid on both sides of the hole");
	/* Restart from steady state: the marker's live output from 820 on equals a fresh filter. */
	dsp_sos f;
	double co[DSP_SOS_MAX_SECTIONS][6];
	int nsec = 0;
	CHECK(dsp_butter_design(DSP_BUTTER_LOWPASS, 2, c.live[0].pos ? 2.0 : 2.0, 0, RATE, co, 8, &nsec) == 0, "design");
	dsp_sos_init(&f, (const double (*)[6])co, nsec);
	double stt[2 * DSP_SOS_MAX_SECTIONS];
	dsp_sos_reset(&f, stt, sig(0, 0, 820));
	double wr = 0;
	for (int i = 820; i < NF; i++) {
		double y = dsp_sos_step(&f, stt, sig(0, 0, i));
		wr = fmax(wr, fabs(c.live[i].pos[0] - y));
	}
	CHECK(wr <= 1e-9, "restart equals a fresh steady-state filter (max diff %.3g mm, tol 1e-9)", wr);
	CHECK(fabs(c.live[820].pos[0] - sig(0, 0, 820)) <= 1e-9, "first sample after restart = input");
	/* One-sided differences at the hole's edges. */
	double s820 = 0, s699 = 0;
	for (int a = 0; a < 3; a++) {
		double d1 = c.live[821].pos[a] - c.live[820].pos[a];
		double d0 = c.live[699].pos[a] - c.live[698].pos[a];
		s820 += d1 * d1;
		s699 += d0 * d0;
	}
	CHECK_NEAR(c.live[820].speed[0], sqrt(s820) * RATE, 1e-9, "speed at 820 one-sided forward");
	CHECK_NEAR(c.live[699].speed[0], sqrt(s699) * RATE, 1e-9, "speed at 699 one-sided backward");
	/* The other marker is untouched: bit-identical to a run without holes. */
	int same = 1;
	for (int i = 0; i < NF; i++) {
		if (memcmp(&c.live[i].pos[3], &ref.live[i].pos[3], 3 * sizeof(double)) ||
		    memcmp(&c.settled[i].pos[3], &ref.settled[i].pos[3], 3 * sizeof(double)) ||
		    c.live[i].speed[1] != ref.live[i].speed[1] || c.live[i].accel[1] != ref.live[i].accel[1])
		{
			if (same && getenv("DBG"))
				fprintf(stderr, "first diff at %d: live %.17g/%.17g settled %.17g/%.17g sp %.17g/%.17g\n", i,
					c.live[i].pos[3], ref.live[i].pos[3], c.settled[i].pos[3], ref.settled[i].pos[3],
					c.live[i].speed[1], ref.live[i].speed[1]);
			same = 0;
		}
	}
	CHECK(same, "marker 1 bit-identical with and without marker 0's holes");
	CHECK(c.ev[DSP_EVENT_FILLED] == 1, "one filled event (%d)", c.ev[DSP_EVENT_FILLED]);
	CHECK(c.ev[DSP_EVENT_GAP] == 1, "one gap event (%d)", c.ev[DSP_EVENT_GAP]);
	CHECK(c.ev[DSP_EVENT_RESET] == 1, "one reset event (%d)", c.ev[DSP_EVENT_RESET]);
	CHECK(c.ev[DSP_EVENT_START] == 1 && c.ev[DSP_EVENT_END] == 1, "start and end events");
	collect_free(&c);
	collect_free(&ref);
}

static void test_bands(void)
{
	const char *names[1] = { "M" };
	const char *hints[1] = { "wrist" };
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	collect c = { 0 };
	c.spec_bin = 20;
	dsp_engine *e = mk(1, names, hints, &c, &cfg);
	CHECK(e != NULL, "engine");
	if (!e)
		return;
	const dsp_engine_info *in = dsp_engine_info_get(e);
	CHECK(in->window_n == 480 && in->bands_every == 12, "N %zu every %zu", in->window_n, in->bands_every);
	CHECK(fabs(in->cutoff_hz[0] - 2.0) < 1e-15, "wrist cut-off 2 Hz");
	dsp_engine_want_spectrum(e, 0, true);
	int n = 1200;
	for (int i = 0; i < n; i++) {
		double t = i / RATE;
		double p[3] = { 100.0 + 1.0 * sin(2 * M_PI * 5.0 * t + 0.3), 0.5 * sin(2 * M_PI * 1.0 * t),
				0.2 * sin(2 * M_PI * 20.0 * t + 1.0) };
		dsp_engine_push(e, (uint64_t)i, NAN, p);
	}
	dsp_engine_finish(e);
	CHECK(c.n_bands == (size_t)n / 12, "bands messages %zu == %d", c.n_bands, n / 12);
	int nulls_before = 1;
	for (size_t b = 0; b < c.n_bands; b++) {
		CHECK(c.bands[b].seq == 12 * b + 11, "bands seq %llu", (unsigned long long)c.bands[b].seq);
		if (c.bands[b].seq + 1 < 480 && !isnan(c.bands[b].r2[0]))
			nulls_before = 0;
	}
	CHECK(nulls_before, "bands are null until N samples");
	rec_bands *last = &c.bands[c.n_bands - 1];
	double r = 1.0 / sqrt(2.0);
	CHECK_NEAR(last->r2[0], r, 1e-9, "5 Hz tone amplitude 1 -> region 2 RMS 1/sqrt2");
	CHECK(last->r1[0] < 1e-9 && last->r3[0] < 1e-9, "5 Hz tone leaves regions 1 and 3 empty (%.3g %.3g)",
	      last->r1[0], last->r3[0]);
	CHECK_NEAR(last->r1[1], 0.5 * r, 1e-9, "1 Hz tone amplitude 0.5 -> region 1");
	CHECK(last->r2[1] < 1e-9, "1 Hz tone: region 2 empty");
	CHECK_NEAR(last->r3[2], 0.2 * r, 1e-9, "20 Hz tone amplitude 0.2 -> region 3 (Parseval path)");
	CHECK_NEAR(last->probe[0], 1.0, 1e-9, "5 Hz probe reads the amplitude");
	CHECK(fabs(last->probe_hz - 5.0) < 1e-12, "probe bin frequency 5 Hz");
	CHECK(c.n_spectrum == c.n_bands - (479 / 12), "spectrum rows while wanted and ready (%zu)", c.n_spectrum);
	CHECK_NEAR(c.spec_amp_x_at, 1.0, 1e-9, "spectrum row: A[20] of x = 1");
	double prof[1];
	dsp_engine_profile(e, prof);
	dsp_engine_destroy(&e);
	collect_free(&c);
}

static void test_seq(void)
{
	const char *names[1] = { "Neck" };
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	collect c = { 0 };
	dsp_engine *e = mk(1, names, NULL, &c, &cfg);
	double p[3] = { 1, 2, 3 };
	for (int i = 0; i < 100; i++)
		dsp_engine_push(e, (uint64_t)i, NAN, p);
	CHECK(dsp_engine_push(e, 103, NAN, p) == 0, "short jump accepted");
	CHECK(dsp_engine_push(e, 103, NAN, p) == -EINVAL, "repeated seq rejected");
	CHECK(dsp_engine_push(e, 50, NAN, p) == -EINVAL, "seq going back rejected");
	CHECK(dsp_engine_push(e, 10000, NAN, p) == 0, "long jump accepted");
	dsp_engine_push(e, 10001, NAN, p);
	dsp_engine_finish(e);
	dsp_engine_stats st;
	dsp_engine_stats_get(e, &st);
	CHECK(st.missing_seq == 3 + 9896, "missing seq %llu", (unsigned long long)st.missing_seq);
	CHECK(c.n_live == 100 + 3 + 1 + 2, "live frames %zu (inserted 3, none for the long jump)", c.n_live);
	int fl = 0;
	for (size_t i = 0; i < c.n_live; i++)
		if (c.live[i].seq >= 100 && c.live[i].seq <= 102 && c.live[i].filled[0])
			fl++;
	CHECK(fl == 3, "the 3 missing frames are filled and flagged (%d)", fl);
	CHECK(c.ev[DSP_EVENT_GAP] == 1, "long jump is a gap event");
	CHECK(c.n_settled == c.n_live, "settled frames match live (%zu)", c.n_settled);
	CHECK(dsp_engine_push(e, 20000, NAN, p) == -EPIPE, "push after finish");
	CHECK(dsp_engine_finish(e) == -EPIPE, "finish twice");
	dsp_engine_destroy(&e);
	dsp_engine_destroy(&e);
	dsp_engine_destroy(NULL);
	collect_free(&c);
}

static void test_errors(void)
{
	const char *names[2] = { "RWRA", "RWRA" };
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	char err[256];
	dsp_engine *e = dsp_engine_create(RATE, 2, names, NULL, &cfg, NULL, err, sizeof(err));
	CHECK(!e && strstr(err, "duplicate"), "duplicate marker names: %s", err);
	dsp_marker_override ov = { .name = "RWRA", .cutoff_hz = 70.0 };
	cfg.overrides = &ov;
	cfg.n_overrides = 1;
	e = dsp_engine_create(RATE, 1, names, NULL, &cfg, NULL, err, sizeof(err));
	CHECK(!e && strstr(err, "RWRA") && strstr(err, "cut-off"), "cut-off above Nyquist names the marker: %s", err);
	cfg.n_overrides = 0;
	const char *bad[1] = { "nosuchclass" };
	e = dsp_engine_create(RATE, 1, names, bad, &cfg, NULL, err, sizeof(err));
	CHECK(!e && strstr(err, "nosuchclass"), "unknown class hint: %s", err);
	cfg.order = 9;
	e = dsp_engine_create(RATE, 1, names, NULL, &cfg, NULL, err, sizeof(err));
	CHECK(!e && strstr(err, "filter.order"), "order 9: %s", err);
	cfg.order = 2;
	e = dsp_engine_create(0.0, 1, names, NULL, &cfg, NULL, err, sizeof(err));
	CHECK(!e && strstr(err, "rate"), "rate 0: %s", err);
	/* Run-time cut-off change. */
	collect c = { 0 };
	e = mk(1, names, NULL, &c, &cfg);
	CHECK(e != NULL, "engine");
	CHECK(dsp_engine_set_marker(e, 0, NULL, 61.0) == -EDOM, "set cut-off above Nyquist rejected");
	CHECK(dsp_engine_set_marker(e, 0, "nosuch", 0) == -ENOENT, "set unknown class rejected");
	CHECK(dsp_engine_set_marker(e, 0, "hips", 0) == 0, "set class hips");
	CHECK(fabs(dsp_engine_info_get(e)->cutoff_hz[0] - 0.25) < 1e-15, "hips cut-off now 0.25 Hz");
	CHECK(dsp_engine_set_marker(e, 5, NULL, 1.0) == -ENOENT, "marker index out of range");
	dsp_engine_destroy(&e);
	collect_free(&c);
}

/* A run-time cut-off change keeps the live position continuous. Input: a ramp of 100 mm/s
 * (0.833 mm a frame) on RWRA (wrist class, 2 Hz: the live output trails the ramp by its lag,
 * about 11 mm). At frame 600 the cut-off drops to 0.25 Hz. Restarting the new filter at the last
 * raw sample would jump the output forward by that lag; restarting at the last live output keeps
 * every step between consecutive live positions within 1.1x the ramp's step (a 2nd-order
 * Butterworth's ramp response overshoots by a few per cent at most). */
static void test_setcut_continuity(void)
{
	const char *names[1] = { "RWRA" };
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	collect c = { 0 };
	dsp_engine *e = mk(1, names, NULL, &c, &cfg);
	CHECK(e != NULL, "engine");
	const double step = 100.0 / RATE;
	for (int i = 0; i < 1200; i++) {
		if (i == 600)
			CHECK(dsp_engine_set_marker(e, 0, NULL, 0.25) == 0, "cut-off 0.25 Hz at frame 600");
		double p[3] = { step * i, 50.0, -20.0 };
		CHECK(dsp_engine_push(e, (uint64_t)i, NAN, p) == 0, "push");
	}
	dsp_engine_finish(e);
	double worst = 0, lag = 0;
	for (size_t k = 1; k < c.n_live; k++) {
		double d = fabs(c.live[k].pos[0] - c.live[k - 1].pos[0]);
		if (c.live[k].seq < 600)
			lag = step * (double)c.live[k].seq - c.live[k].pos[0];
		worst = fmax(worst, d);
		if (!(fabs(c.live[k].pos[1] - 50.0) < 1e-9))
			worst = INFINITY;
	}
	CHECK(c.n_live > 1100, "live frames %zu", c.n_live);
	CHECK(lag > 5.0, "the 2 Hz filter trails the ramp by %.3f mm before the change (> 5)", lag);
	CHECK(worst <= 1.1 * step, "largest step of the live position %.4f mm <= 1.1 x ramp step %.4f mm",
	      worst, step);
	dsp_engine_destroy(&e);
	collect_free(&c);
}

int main(void)
{
	test_gaps();
	test_bands();
	test_seq();
	test_errors();
	test_setcut_continuity();
	return test_done("test_gaps");
}
