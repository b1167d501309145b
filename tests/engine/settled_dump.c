/* tests/engine/settled_dump.c — drive the engine with one marker per case and print its settled
 * tier, for check_settled_grid.py (which holds the scipy reference). Binary on stdin, per case:
 *   int32 order, int32 two_pass_correct, double fs, double fc, double max_gap_s,
 *   int64 change_at (-1 = none), double fc2, uint64 n, then n doubles x (NaN = missing).
 * The marker's axes are x, 2x - 100 and x. Out on stdout, per case: uint64 L, uint64 B,
 * double settled_cutoff_hz (before any change), then n doubles of the settled x axis and n of
 * the y axis in seq order (NaN = null). Exit 1 (message on stderr) when the engine refuses a
 * case, or its settled frames are not exactly one per input in seq order.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/engine.h"

typedef struct out {
	double *x, *y;
	size_t n, got;
	int bad;
} out;

static void on_frame(void *ud, const dsp_frame_out *f)
{
	out *o = ud;
	if (f->tier != DSP_TIER_SETTLED)
		return;
	if (f->seq != o->got || o->got >= o->n) {
		o->bad = 1;
		return;
	}
	o->x[o->got] = f->pos[0];
	o->y[o->got] = f->pos[1];
	o->got++;
}

static int rd(void *p, size_t sz)
{
	return fread(p, sz, 1, stdin) == 1;
}

int main(void)
{
	for (size_t k = 0;; k++) {
		int32_t order, tpc;
		double fs, fc, gap, fc2;
		int64_t change;
		uint64_t n;
		if (!rd(&order, 4))
			return 0;
		if (!rd(&tpc, 4) || !rd(&fs, 8) || !rd(&fc, 8) || !rd(&gap, 8) || !rd(&change, 8) ||
		    !rd(&fc2, 8) || !rd(&n, 8) || n == 0 || n > 100000000) {
			fprintf(stderr, "case %zu: short or bad header\n", k);
			return 1;
		}
		double *x = malloc(n * sizeof(double));
		out o = { malloc(n * sizeof(double)), malloc(n * sizeof(double)), n, 0, 0 };
		if (!x || !o.x || !o.y || fread(x, sizeof(double), n, stdin) != n) {
			fprintf(stderr, "case %zu: short input\n", k);
			return 1;
		}
		dsp_engine_config cfg;
		dsp_engine_config_defaults(&cfg);
		cfg.order = order;
		cfg.two_pass_correct = tpc != 0;
		cfg.max_gap_s = gap;
		cfg.probes_hz[0] = fs / 8;
		dsp_marker_override ov;
		memset(&ov, 0, sizeof(ov));
		snprintf(ov.name, sizeof(ov.name), "M1");
		ov.cutoff_hz = fc;
		cfg.overrides = &ov;
		cfg.n_overrides = 1;
		const char *names[1] = { "M1" };
		dsp_engine_sink sink = { .ud = &o, .frame = on_frame };
		char err[256] = "";
		dsp_engine *e = dsp_engine_create(fs, 1, names, NULL, &cfg, &sink, err, sizeof(err));
		if (!e) {
			fprintf(stderr, "case %zu: %s\n", k, err);
			return 1;
		}
		const dsp_engine_info *in = dsp_engine_info_get(e);
		uint64_t L = in->settle_frames, B = in->block_frames;
		double s3 = in->settled_cutoff_hz[0];
		for (uint64_t i = 0; i < n; i++) {
			if (change >= 0 && (uint64_t)change == i &&
			    dsp_engine_set_marker(e, 0, NULL, fc2) < 0) {
				fprintf(stderr, "case %zu: cut-off change to %g refused\n", k, fc2);
				return 1;
			}
			double p[3] = { x[i], 2 * x[i] - 100, x[i] };
			dsp_engine_push(e, i, NAN, p);
		}
		dsp_engine_finish(e);
		dsp_engine_destroy(&e);
		if (o.bad || o.got != n) {
			fprintf(stderr, "case %zu: %zu settled frames for %llu inputs%s\n", k, o.got,
				(unsigned long long)n, o.bad ? " (out of order)" : "");
			return 1;
		}
		if (fwrite(&L, 8, 1, stdout) != 1 || fwrite(&B, 8, 1, stdout) != 1 ||
		    fwrite(&s3, 8, 1, stdout) != 1 || fwrite(o.x, 8, n, stdout) != n ||
		    fwrite(o.y, 8, n, stdout) != n)
			return 1;
		fflush(stdout);
		free(x);
		free(o.x);
		free(o.y);
	}
}
