/* tests/engine/test_fftsettle.c — the fft settled tier, alone and inside the engine:
 * dsp_fftsettle keeps instants until flush, then emits each once in time order with its seq, t
 * and flags, every channel's gap-free runs (split by NaN) equal to dsp_fftclean of that run alone
 * (exact: the same code on the same numbers), nulls stay null, a second segment starts empty;
 * the engine with filter.method fft emits no settled frame before finish, then one per input
 * frame, equal to dsp_fftclean of each marker axis's run with the marker's cut-off (a changed
 * cut-off applies to the segment), and its live frames equal the iir engine's.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/engine.h"
#include "dsp/fftclean.h"
#include "dsp/fftsettle.h"
#include "tests/testutil.h"

#define NM 2
#define T 700

typedef struct got {
	size_t n;
	uint64_t seq[T];
	double t[T];
	double pos[T][3 * NM];
	unsigned char flags[T][NM];
} got;

static void on_inst(void *ud, uint64_t seq, double t, const double *pos, const unsigned char *flags)
{
	got *g = ud;
	if (g->n >= T)
		return;
	g->seq[g->n] = seq;
	g->t[g->n] = t;
	memcpy(g->pos[g->n], pos, sizeof(g->pos[0]));
	memcpy(g->flags[g->n], flags, NM);
	g->n++;
}

static double sig(size_t i, size_t c)
{
	return 100.0 * (double)c + 0.3 * (double)i + 5.0 * sin(0.05 * (double)i * (double)(c + 1)) +
	       sin(1.3 * (double)i);
}

/* channel c of instant i is missing in a few places: 1 in [200,260) for marker 0, all of marker 1
 * before 30 */
static int missing(size_t i, size_t c)
{
	return (c / 3 == 0 && i >= 200 && i < 260) || (c / 3 == 1 && i < 30);
}

static void alone(void)
{
	const double cut[NM] = { 2.0, 0.5 };
	dsp_fftsettle *s = dsp_fftsettle_create(NM, 100.0, 3, cut);
	CHECK(s != NULL, "create");
	CHECK(dsp_fftsettle_create(0, 100, 2, cut) == NULL && dsp_fftsettle_create(1, 0, 2, cut) == NULL &&
	      dsp_fftsettle_create(1, 100, 9, cut) == NULL && dsp_fftsettle_create(1, 100, 2, NULL) == NULL,
	      "bad arguments refused");
	static double in[T][3 * NM];
	static got g;
	for (int seg = 0; seg < 2; seg++) {
		size_t nt = seg ? 50 : T;
		for (size_t i = 0; i < nt; i++) {
			for (size_t c = 0; c < 3 * NM; c++)
				in[i][c] = missing(i, c) && !seg ? NAN : sig(i + 7 * (size_t)seg, c);
			unsigned char fl[NM] = { (unsigned char)(i % 3 == 0), (unsigned char)(i % 5 == 0) };
			CHECK(dsp_fftsettle_push(s, in[i], 1000 + i, 0.01 * (double)i, fl) == 0, "push");
		}
		CHECK(dsp_fftsettle_held(s) == nt, "held %zu", dsp_fftsettle_held(s));
		memset(&g, 0, sizeof(g));
		CHECK(dsp_fftsettle_flush(s, on_inst, &g) == 0, "flush");
		CHECK(g.n == nt && dsp_fftsettle_held(s) == 0, "segment %d: %zu emitted, empty after", seg, g.n);
		int order_ok = 1;
		for (size_t i = 0; i < g.n; i++)
			order_ok &= g.seq[i] == 1000 + i && g.t[i] == 0.01 * (double)i &&
				    g.flags[i][0] == (i % 3 == 0) && g.flags[i][1] == (i % 5 == 0);
		CHECK(order_ok, "segment %d: seq, t and flags in time order", seg);
		dsp_fftclean *fc = dsp_fftclean_create();
		static double col[T];
		double worst = 0;
		int nulls_ok = 1;
		for (size_t c = 0; c < 3 * NM; c++) {
			size_t a = 0;
			while (a < nt) {
				while (a < nt && isnan(in[a][c])) {
					nulls_ok &= isnan(g.pos[a][c]);
					a++;
				}
				size_t b = a;
				while (b < nt && !isnan(in[b][c]))
					b++;
				for (size_t i = a; i < b; i++)
					col[i - a] = in[i][c];
				if (b > a)
					dsp_fftclean_run(fc, col, b - a, 100.0, cut[c / 3], 3);
				for (size_t i = a; i < b; i++)
					worst = fmax(worst, fabs(g.pos[i][c] - col[i - a]));
				a = b;
			}
		}
		CHECK(worst == 0, "segment %d: every run == dsp_fftclean of it alone (worst %.3g)", seg, worst);
		CHECK(nulls_ok, "segment %d: nulls stay null", seg);
		dsp_fftclean_destroy(&fc);
	}
	CHECK(dsp_fftsettle_memory(s) > (size_t)T * 3 * NM * sizeof(double), "memory counts the store");
	dsp_fftsettle_destroy(&s);
	dsp_fftsettle_destroy(&s);
	CHECK(s == NULL, "destroy nulls");
}

typedef struct egot {
	size_t live, settled, settled_before_finish;
	int finishing;
	double lpos[T][3 * NM], spos[T][3 * NM];
	uint64_t sseq[T];
} egot;

static void on_frame(void *ud, const dsp_frame_out *f)
{
	egot *g = ud;
	if (f->tier == DSP_TIER_LIVE) {
		if (g->live < T)
			memcpy(g->lpos[g->live], f->pos, sizeof(g->lpos[0]));
		g->live++;
		return;
	}
	if (!g->finishing)
		g->settled_before_finish++;
	if (g->settled < T) {
		memcpy(g->spos[g->settled], f->pos, sizeof(g->spos[0]));
		g->sseq[g->settled] = f->seq;
	}
	g->settled++;
}

static void engine(void)
{
	double cut0 = 0;
	const char *names[NM] = { "RightHand", "Hips" };
	static egot gf, gi;
	egot *gs[2] = { &gf, &gi };
	for (int k = 0; k < 2; k++) {
		dsp_engine_config cfg;
		dsp_engine_config_defaults(&cfg);
		cfg.method = k == 0 ? DSP_METHOD_FFT : DSP_METHOD_IIR;
		dsp_engine_sink sink = { gs[k], on_frame, NULL, NULL, NULL };
		char err[256] = "";
		dsp_engine *e = dsp_engine_create(120.0, NM, names, NULL, &cfg, &sink, err, sizeof err);
		CHECK(e != NULL, "engine create: %s", err);
		if (!e)
			return;
		CHECK(dsp_engine_info_get(e)->method == cfg.method, "info.method");
		cut0 = dsp_engine_info_get(e)->cutoff_hz[0];
		if (k == 0)
			CHECK(dsp_engine_set_marker(e, 1, NULL, 0.75) == 0, "cut-off change before input");
		else
			dsp_engine_set_marker(e, 1, NULL, 0.75);
		for (size_t i = 0; i < T; i++) {
			double p[3 * NM];
			for (size_t c = 0; c < 3 * NM; c++)
				p[c] = sig(i, c);
			CHECK(dsp_engine_push(e, i, NAN, p) == 0, "push %zu", i);
		}
		gs[k]->finishing = 1;
		CHECK(dsp_engine_finish(e) == 0, "finish");
		dsp_engine_destroy(&e);
	}
	CHECK(gf.settled_before_finish == 0, "fft: no settled frame before the end (%zu)",
	      gf.settled_before_finish);
	CHECK(gf.settled == T && gf.live == T, "fft: %zu settled, %zu live frames (want %d each)",
	      gf.settled, gf.live, T);
	double lw = 0;
	for (size_t i = 0; i < T; i++)
		for (size_t c = 0; c < 3 * NM; c++)
			lw = fmax(lw, fabs(gf.lpos[i][c] - gi.lpos[i][c]));
	CHECK(lw == 0, "live tier identical with fft and iir (worst %.3g)", lw);
	dsp_fftclean *fc = dsp_fftclean_create();
	static double col[T];
	double worst = 0, cut[NM] = { cut0, 0.75 }; /* the class's; Hips changed to 0.75 */
	for (size_t c = 0; c < 3 * NM; c++) {
		for (size_t i = 0; i < T; i++)
			col[i] = sig(i, c);
		dsp_fftclean_run(fc, col, T, 120.0, cut[c / 3], 2);
		for (size_t i = 0; i < T; i++)
			worst = fmax(worst, fabs(gf.spos[i][c] - col[i]));
	}
	int seq_ok = 1;
	for (size_t i = 0; i < T; i++)
		seq_ok &= gf.sseq[i] == i;
	CHECK(seq_ok, "fft settled seq 0..%d in order", T - 1);
	CHECK(worst == 0, "engine fft settled == dsp_fftclean per axis, marker cut-offs (worst %.3g)",
	      worst);
	dsp_fftclean_destroy(&fc);
	/* a bad method value is refused with the field named */
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	cfg.method = (dsp_method)7;
	char err[256] = "";
	dsp_engine *e = dsp_engine_create(120.0, NM, names, NULL, &cfg, NULL, err, sizeof err);
	CHECK(e == NULL && strstr(err, "filter.method") != NULL, "method 7 refused: %s", err);
}

int main(void)
{
	alone();
	engine();
	return test_done("engine_fftsettle");
}
