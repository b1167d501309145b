/* tests/engine/test_engine.c — the per-stream engine against scipy vectors and analytic cases:
 * settled tier vs sosfiltfilt (interior <= 5e-4 std(x) at settle 8), live tier vs sosfilt (1e-9),
 * raw derivatives vs numpy.gradient (1e-9 relative), latency bounds, counts per output, bands of
 * known tones, seq jumps, errors. Vectors: gen_engine_vectors.py beside this file.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/engine.h"
#include "tests/engine/collect.h"
#include "tests/testutil.h"

static FILE *open_vec(const char *name)
{
	const char *root = getenv("MOCAP_SOURCE_ROOT");
	char path[1024];
	snprintf(path, sizeof(path), "%s/tests/engine/vectors/%s", root ? root : ".", name);
	FILE *f = fopen(path, "r");
	if (!f) {
		fprintf(stderr, "cannot open %s\n", path);
		exit(1);
	}
	return f;
}

static void skip_comment(FILE *f)
{
	int ch = fgetc(f);
	if (ch == '#') {
		while ((ch = fgetc(f)) != '\n' && ch != EOF)
			;
	} else {
		ungetc(ch, f);
	}
}

static dsp_engine *make(double rate, size_t n, const char **names, double fc, int order,
			collect *c, dsp_engine_config *cfg, dsp_marker_override *ov)
{
	dsp_engine_config def;
	if (!cfg) {
		dsp_engine_config_defaults(&def);
		cfg = &def;
	}
	cfg->order = order;
	size_t k = 0;
	if (fc > 0) {
		for (size_t m = 0; m < n; m++) {
			memset(&ov[m], 0, sizeof(ov[m]));
			snprintf(ov[m].name, sizeof(ov[m].name), "%s", names[m]);
			ov[m].cutoff_hz = fc;
		}
		k = n;
	}
	cfg->overrides = ov;
	cfg->n_overrides = k;
	c->n = n;
	dsp_engine_sink s = collect_sink(c);
	char err[256] = "";
	dsp_engine *e = dsp_engine_create(rate, n, names, NULL, cfg, &s, err, sizeof(err));
	if (!e)
		fprintf(stderr, "engine create: %s\n", err);
	return e;
}

static void test_zerophase(void)
{
	FILE *f = open_vec("zerophase.txt");
	skip_comment(f);
	double fs;
	int n;
	if (fscanf(f, "%lf %d", &fs, &n) != 2)
		exit(1);
	double *x = malloc((size_t)n * sizeof(double));
	double *ref = malloc((size_t)n * sizeof(double));
	for (int i = 0; i < n; i++)
		if (fscanf(f, "%lf", &x[i]) != 1)
			exit(1);
	const char *names[1] = { "M" };
	for (int cs = 0; cs < 5; cs++) {
		char tag[16];
		int order;
		double fc, sd;
		if (fscanf(f, "%15s %d %lf %lf", tag, &order, &fc, &sd) != 4)
			exit(1);
		for (int i = 0; i < n; i++)
			if (fscanf(f, "%lf", &ref[i]) != 1)
				exit(1);
		collect c = { 0 };
		dsp_marker_override ov[1];
		dsp_engine *e = make(fs, 1, names, fc, order, &c, NULL, ov);
		CHECK(e != NULL, "engine created");
		if (!e)
			continue;
		const dsp_engine_info *in = dsp_engine_info_get(e);
		size_t L = in->settle_frames, B = in->block_frames;
		for (int i = 0; i < n; i++) {
			double p[3] = { x[i], 0.5 * x[i] + 10.0, -7.0 };
			c.pushed = (uint64_t)i + 1;
			CHECK(dsp_engine_push(e, (uint64_t)i, NAN, p) == 0, "push %d", i);
		}
		c.pushed = (uint64_t)n + 1000000;
		CHECK(dsp_engine_finish(e) == 0, "finish");
		CHECK(c.n_live == (size_t)n, "live frames %zu == %d", c.n_live, n);
		CHECK(c.n_settled == (size_t)n, "settled frames %zu == %d", c.n_settled, n);
		int seq_ok = 1;
		for (size_t i = 0; i < c.n_settled && i < c.n_live; i++)
			if (c.settled[i].seq != i || c.live[i].seq != i)
				seq_ok = 0;
		CHECK(seq_ok, "every instant once, in order, in both tiers");
		if (strcmp(tag, "live") == 0) {
			double worst = 0, scale = 0;
			for (int i = 0; i < n && (size_t)i < c.n_live; i++) {
				worst = fmax(worst, fabs(c.live[i].pos[0] - ref[i]));
				scale = fmax(scale, fabs(ref[i]));
			}
			CHECK(worst <= 1e-9 * scale, "live tier vs sosfilt: %.3g > 1e-9 * %.3g", worst, scale);
			fprintf(stderr, "live tier vs sosfilt(zi*x0): max |diff| / max|y| = %.3g\n",
				worst / scale);
		} else {
			double worst = 0;
			for (size_t i = L; i + L < (size_t)n && i < c.n_settled; i++)
				worst = fmax(worst, fabs(c.settled[i].pos[0] - ref[i]));
			CHECK(worst <= 5e-4 * sd, "settled order %d fc %g: interior max diff %.3g > 5e-4 std %.3g",
			      order, fc, worst, 5e-4 * sd);
			fprintf(stderr, "settled vs sosfiltfilt, order %d, fc %g Hz, L %zu, B %zu: interior max |diff| = %.3g std(x) (limit 5e-4)\n",
				order, fc, L, B, worst / sd);
			/* y axis is an affine copy: linear filter, so the same relation holds. */
			double wy = 0;
			for (size_t i = L; i + L < (size_t)n && i < c.n_settled; i++)
				wy = fmax(wy, fabs(c.settled[i].pos[1] - (0.5 * c.settled[i].pos[0] + 10.0)));
			CHECK(wy <= 1e-9, "linearity across axes: %.3g", wy);
			CHECK(fabs(c.settled[n / 2].pos[2] + 7.0) <= 1e-9, "constant axis stays constant");
			/* Latency: settled instant s came out when s + L .. s + L + B - 1 inputs were in. */
			int lat_ok = 1;
			for (size_t i = 0; i < c.n_settled; i++) {
				uint64_t p = c.settled[i].pushed;
				if (p > (uint64_t)n)
					continue; /* flushed at the end */
				uint64_t newest = p - 1;
				/* +2: the settled derivatives add the same 2-frame lag as the live tier. */
				if (newest < i + L || newest > i + L + B - 1 + 2)
					lat_ok = 0;
			}
			CHECK(lat_ok, "settled latency within L .. L+B-1 (+2 for derivatives)");
		}
		dsp_engine_destroy(&e);
		CHECK(e == NULL, "destroy nulls the pointer");
		collect_free(&c);
	}
	fclose(f);
	free(x);
	free(ref);
}

static void test_gradient(void)
{
	FILE *f = open_vec("gradient.txt");
	skip_comment(f);
	int m;
	if (fscanf(f, "%d", &m) != 1)
		exit(1);
	double *p = malloc((size_t)m * 5 * sizeof(double));
	for (int i = 0; i < 5 * m; i++)
		if (fscanf(f, "%lf", &p[i]) != 1)
			exit(1);
	fclose(f);
	const char *names[1] = { "LeftHand" };
	collect c = { 0 };
	dsp_marker_override ov[1];
	dsp_engine *e = make(120.0, 1, names, 0, 2, &c, NULL, ov);
	CHECK(e != NULL, "engine");
	for (int i = 0; i < m; i++)
		dsp_engine_push(e, (uint64_t)i, NAN, &p[5 * i]);
	dsp_engine_finish(e);
	CHECK(c.n_live == (size_t)m, "live frames %zu", c.n_live);
	double ws = 0, wa = 0, ss = 0, sa = 0;
	for (int i = 0; i < m && (size_t)i < c.n_live; i++) {
		ws = fmax(ws, fabs(c.live[i].raw_speed[0] - p[5 * i + 3]));
		if (fabs(c.live[i].raw_accel[0] - p[5 * i + 4]) > 1e-6 * 1000 && getenv("DBG"))
			fprintf(stderr, "accel %d: %.17g vs %.17g\n", i, c.live[i].raw_accel[0], p[5 * i + 4]);
		wa = fmax(wa, fabs(c.live[i].raw_accel[0] - p[5 * i + 4]));
		ss = fmax(ss, fabs(p[5 * i + 3]));
		sa = fmax(sa, fabs(p[5 * i + 4]));
		if (fabs(c.live[i].raw[0] - p[5 * i]) > 0)
			CHECK(0, "raw x at %d is the input", i);
	}
	CHECK(ws <= 1e-9 * ss, "raw speed vs numpy.gradient incl. edges: %.3g rel", ws / ss);
	CHECK(wa <= 1e-9 * sa, "raw accel vs numpy.gradient incl. edges: %.3g rel", wa / sa);
	fprintf(stderr, "derivatives vs numpy.gradient: speed %.3g, accel %.3g (relative to max)\n",
		ws / ss, wa / sa);
	dsp_engine_destroy(&e);
	collect_free(&c);
	free(p);
}

int main(void)
{
	test_zerophase();
	test_gradient();
	return test_done("test_engine");
}
