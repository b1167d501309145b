/* bench/formats/bench_formats.c — parse speed of every reader (MB/s, frames/s).
 * Generates one synthetic file per format in a temporary directory (default 58 markers x
 * 100,000 frames; argv[1] = frames, argv[2] = markers), then times fmt_reader_open + reading
 * every frame (which includes the CSV time-column pre-pass and the HTR index pass). Each reader
 * pass is paired with an engine timing just before it (5 pairs per format); the ratio quoted is
 * the median of the pairs' ratios (the shared machine's speed drifts). Values are
 * smooth sinusoids written as the usual writers do (CSV "%.17g" as our writer, "csv6" with 6
 * decimals as other tools export, HTR/TRC "%f"-style, BVH "%.4f", C3D Intel floats;
 * MOCAP_BENCH_KEEP=1 keeps the files for profiling); prints peak RSS to show memory does not
 * grow with the file, and compares each reader's frames/s with the engine's on the same CPU
 * clock (for information: the reader-speed target of the formats issue is retired by issue 16,
 * which judges number parsing end to end, bench/clean/run_numbers.py). Not a test.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "dsp/engine.h"
#include "formats/csv_write.h"
#include "formats/c3d_write.h"
#include "formats/reader.h"
#include "formats/trc_write.h"

static long nf = 100000;
static int nm = 58;
static char dir[256];
static int keep; /* MOCAP_BENCH_KEEP set: leave the generated files for profiling */

/* Process CPU time: the machines are shared, wall time would include the neighbours. */
static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double val(int m, long f, int k)
{
	return 300.0 * sin(0.01 * f + m * 0.7 + k) + 50.0 * m + 10.0 * k;
}

static int parent_of(int i)
{
	return i == 0 ? -1 : (i - 1) / 2;
}

static void gen_csv(const char *path)
{
	FILE *f = fopen(path, "w");
	char **names = malloc(nm * sizeof(*names));
	for (int m = 0; m < nm; m++) {
		names[m] = malloc(16);
		snprintf(names[m], 16, "M%02d", m);
	}
	fmt_csv_writer *w = fmt_csv_writer_create(f, (const char *const *)names, (size_t)nm);
	double *pos = malloc(3 * nm * sizeof(double));
	for (long i = 0; i < nf; i++) {
		for (int m = 0; m < nm; m++)
			for (int k = 0; k < 3; k++)
				pos[3 * m + k] = val(m, i, k);
		fmt_csv_writer_write(w, i / 120.0, pos);
	}
	fmt_csv_writer_destroy(&w);
	fclose(f);
	for (int m = 0; m < nm; m++)
		free(names[m]);
	free(names);
	free(pos);
}

/* Marker CSV as other tools export it (a fixed number of decimals, here 6): "csv6". */
static void gen_csv6(const char *path)
{
	FILE *f = fopen(path, "w");
	fputs("time", f);
	for (int m = 0; m < nm; m++)
		fprintf(f, ",M%02d_x,M%02d_y,M%02d_z", m, m, m);
	fputc('\n', f);
	for (long i = 0; i < nf; i++) {
		fprintf(f, "%.6f", i / 120.0);
		for (int m = 0; m < nm; m++)
			for (int k = 0; k < 3; k++)
				fprintf(f, ",%.6f", val(m, i, k));
		fputc('\n', f);
	}
	fclose(f);
}

static void gen_htr(const char *path)
{
	FILE *f = fopen(path, "w");
	fprintf(f, "# synthetic\n[Header]\nFileType htr\nDataType HTRS\nFileVersion 1\n"
		"NumSegments %d\nNumFrames %ld\nDataFrameRate 120\nEulerRotationOrder ZYX\n"
		"CalibrationUnits mm\nRotationUnits Degrees\nGlobalAxisofGravity Y\n"
		"BoneLengthAxis Y\nScaleFactor 1.00\n[SegmentNames&Hierarchy]\n", nm, nf);
	for (int m = 0; m < nm; m++) {
		if (m == 0)
			fprintf(f, "S%02d\tGLOBAL\n", m);
		else
			fprintf(f, "S%02d\tS%02d\n", m, parent_of(m));
	}
	fprintf(f, "[BasePosition]\n");
	for (int m = 0; m < nm; m++)
		fprintf(f, "S%02d\t%f\t%f\t%f\t0.000000\t0.000000\t0.000000\t100.0\n", m,
			m ? 10.0 : 0.0, 100.0, 0.0);
	for (int m = 0; m < nm; m++) {
		fprintf(f, "[S%02d]\n", m);
		for (long i = 0; i < nf; i++)
			fprintf(f, "%ld\t%f\t%f\t%f\t%f\t%f\t%f\t1.000000\n", i + 1,
				m ? 0.0 : val(m, i, 0), m ? 0.0 : val(m, i, 1), m ? 0.0 : val(m, i, 2),
				0.1 * val(m, i, 0), 0.05 * val(m, i, 1), 0.02 * val(m, i, 2));
	}
	fprintf(f, "[EndOfFile]\n");
	fclose(f);
}

static void bvh_joint(FILE *f, int j, int depth)
{
	char ind[128];
	memset(ind, '\t', (size_t)depth);
	ind[depth] = '\0';
	fprintf(f, "%s%s J%02d\n%s{\n", ind, j ? "JOINT" : "ROOT", j, ind);
	fprintf(f, "%s\tOFFSET %f 100.0 0.0\n", ind, j ? 10.0 : 0.0);
	if (j == 0)
		fprintf(f, "%s\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
			"Yrotation\n", ind);
	else
		fprintf(f, "%s\tCHANNELS 3 Zrotation Xrotation Yrotation\n", ind);
	int kids = 0;
	for (int c = 2 * j + 1; c <= 2 * j + 2; c++)
		if (c < nm) {
			bvh_joint(f, c, depth + 1);
			kids++;
		}
	if (!kids)
		fprintf(f, "%s\tEnd Site\n%s\t{\n%s\t\tOFFSET 0 50 0\n%s\t}\n", ind, ind, ind, ind);
	fprintf(f, "%s}\n", ind);
}

static void gen_bvh(const char *path)
{
	FILE *f = fopen(path, "w");
	fprintf(f, "HIERARCHY\n");
	bvh_joint(f, 0, 0);
	fprintf(f, "MOTION\nFrames: %ld\nFrame Time: 0.008333\n", nf);
	for (long i = 0; i < nf; i++) {
		fprintf(f, "%.4f %.4f %.4f", val(0, i, 0), val(0, i, 1), val(0, i, 2));
		for (int m = 0; m < nm; m++)
			fprintf(f, " %.4f %.4f %.4f", 0.1 * val(m, i, 0), 0.05 * val(m, i, 1),
				0.02 * val(m, i, 2));
		fputc('\n', f);
	}
	fclose(f);
}

static void gen_trc(const char *path)
{
	FILE *f = fopen(path, "w");
	fprintf(f, "PathFileType\t4\t(X/Y/Z)\tbench.trc\n"
		"DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
		"OrigDataStartFrame\tOrigNumFrames\n120\t120\t%ld\t%d\tmm\t120\t1\t%ld\n"
		"Frame#\tTime", nf, nm, nf);
	for (int m = 0; m < nm; m++)
		fprintf(f, "\tM%02d\t\t", m);
	fprintf(f, "\n\t");
	for (int m = 0; m < nm; m++)
		fprintf(f, "\tX%d\tY%d\tZ%d", m + 1, m + 1, m + 1);
	fprintf(f, "\n\n");
	for (long i = 0; i < nf; i++) {
		fprintf(f, "%ld\t%.5f", i + 1, i / 120.0);
		for (int m = 0; m < nm; m++)
			fprintf(f, "\t%.5f\t%.5f\t%.5f", val(m, i, 0), val(m, i, 1), val(m, i, 2));
		fputc('\n', f);
	}
	fclose(f);
}

static void put16(unsigned char *p, int v)
{
	p[0] = (unsigned char)(v & 0xff);
	p[1] = (unsigned char)((v >> 8) & 0xff);
}

static void putf(unsigned char *p, float v)
{
	memcpy(p, &v, 4); /* x86 / little-endian host: Intel layout */
}

static void gen_c3d(const char *path)
{
	unsigned char hdr[512] = { 0 }, par[2048] = { 0 };
	size_t o = 4;
	par[0] = 1;
	par[1] = 0x50;
	par[3] = 84;
	/* group POINT (id 1) */
	par[o++] = 5;
	par[o++] = (unsigned char)-1;
	memcpy(par + o, "POINT", 5);
	o += 5;
	put16(par + o, 3);
	o += 2;
	par[o++] = 0;
	/* POINT:SCALE float -1, POINT:RATE float 120, POINT:FRAMES float (the >65535-frame
	 * convention: the header word saturates), POINT:LABELS char[4][nm] (last) */
	const char *pn[4] = { "SCALE", "RATE", "FRAMES", "LABELS" };
	const float pv[3] = { -1.0f, 120.0f, (float)nf };
	for (int k = 0; k < 4; k++) {
		size_t nl = strlen(pn[k]);
		par[o++] = (unsigned char)nl;
		par[o++] = 1;
		memcpy(par + o, pn[k], nl);
		o += nl;
		size_t at = o;
		o += 2;
		if (k < 3) {
			par[o++] = 4;
			par[o++] = 0;
			putf(par + o, pv[k]);
			o += 4;
		} else {
			par[o++] = (unsigned char)-1;
			par[o++] = 2;
			par[o++] = 4;
			par[o++] = (unsigned char)nm;
			for (int m = 0; m < nm; m++) {
				char lab[16];
				snprintf(lab, sizeof(lab), "M%02d ", m);
				memcpy(par + o, lab, 4);
				o += 4;
			}
		}
		par[o++] = 0;
		put16(par + at, k < 3 ? (int)(o - at) : 0);
	}
	int pblocks = (int)((o + 511) / 512);
	par[2] = (unsigned char)pblocks;
	hdr[0] = 2;
	hdr[1] = 0x50;
	put16(hdr + 2, nm);
	put16(hdr + 4, 0);
	put16(hdr + 6, 1);
	put16(hdr + 8, nf > 65535 ? 65535 : (int)nf);
	putf(hdr + 12, -1.0f);
	put16(hdr + 16, 2 + pblocks);
	put16(hdr + 18, 0);
	putf(hdr + 20, 120.0f);
	FILE *f = fopen(path, "wb");
	fwrite(hdr, 1, 512, f);
	fwrite(par, 1, (size_t)pblocks * 512, f);
	float *fr = malloc((size_t)nm * 16);
	for (long i = 0; i < nf; i++) {
		for (int m = 0; m < nm; m++) {
			fr[4 * m] = (float)val(m, i, 0);
			fr[4 * m + 1] = (float)val(m, i, 1);
			fr[4 * m + 2] = (float)val(m, i, 2);
			fr[4 * m + 3] = 1.0f;
		}
		fwrite(fr, 16, (size_t)nm, f);
	}
	free(fr);
	fclose(f);
}

/* Frames per second of the engine (all tiers, defaults) on nm markers, the same CPU clock. The
 * input is computed before the clock starts (1200 frames replayed with a growing offset, so no
 * sin() is timed); one timing per call (the caller pairs it with a reader pass). */
/* XDF as LabRecorder writes it: one MoCap stream (float32, PositionX/Y/Z channel meta-data),
 * samples in chunks of 100 with a time stamp each, a clock offset every 500 samples. */
static void xdf_chunk(FILE *f, int tag, const void *body, size_t n)
{
	uint32_t len = (uint32_t)(n + 2);
	unsigned char h[7] = { 4, (unsigned char)len, (unsigned char)(len >> 8),
			       (unsigned char)(len >> 16), (unsigned char)(len >> 24),
			       (unsigned char)tag, 0 };
	fwrite(h, 1, 7, f);
	fwrite(body, 1, n, f);
}

static void gen_xdf(const char *path)
{
	FILE *f = fopen(path, "wb");
	fwrite("XDF:", 1, 4, f);
	const char *fh = "<?xml version=\"1.0\"?><info><version>1.0</version></info>";
	xdf_chunk(f, 1, fh, strlen(fh));
	size_t cap = 4096 + (size_t)nm * 3 * 120;
	char *x = malloc(cap);
	uint32_t id = 1;
	memcpy(x, &id, 4);
	size_t k = 4;
	k += (size_t)snprintf(x + k, cap - k, "<?xml version=\"1.0\"?><info><name>bench</name>"
			      "<type>MoCap</type><channel_count>%d</channel_count><nominal_srate>120"
			      "</nominal_srate><channel_format>float32</channel_format><desc>"
			      "<channels>", 3 * nm);
	for (int m = 0; m < nm; m++)
		for (int a = 0; a < 3; a++)
			k += (size_t)snprintf(x + k, cap - k, "<channel><label>M%02d_%c</label><marker>"
					      "M%02d</marker><type>Position%c</type><unit>mm</unit>"
					      "</channel>", m, 'X' + a, m, 'X' + a);
	k += (size_t)snprintf(x + k, cap - k, "</channels></desc></info>");
	xdf_chunk(f, 2, x, k);
	free(x);
	size_t per = 9 + 12 * (size_t)nm;
	unsigned char *b = malloc(4 + 5 + 100 * per);
	for (long i = 0; i < nf; i += 100) {
		long n = nf - i < 100 ? nf - i : 100;
		memcpy(b, &id, 4);
		b[4] = 4;
		uint32_t cn = (uint32_t)n;
		memcpy(b + 5, &cn, 4);
		unsigned char *p = b + 9;
		for (long j = i; j < i + n; j++) {
			double t = 100.0 + j / 120.0;
			*p++ = 8;
			memcpy(p, &t, 8);
			p += 8;
			for (int m = 0; m < nm; m++)
				for (int a = 0; a < 3; a++, p += 4)
					putf(p, (float)val(m, j, a));
		}
		xdf_chunk(f, 3, b, (size_t)(p - b));
		if (i % 500 == 0) {
			unsigned char o[20];
			double ct = 100.0 + i / 120.0, cv = 0.001;
			memcpy(o, &id, 4);
			memcpy(o + 4, &ct, 8);
			memcpy(o + 12, &cv, 8);
			xdf_chunk(f, 4, o, 20);
		}
	}
	free(b);
	fclose(f);
}

/* The writers mocap-clean uses for -o OUT.c3d / OUT.trc: frames/s of collecting nf frames and
 * writing the file (process CPU time, best of 3). */
static void bench_writers(void)
{
	char path[512], **names = malloc((size_t)nm * sizeof(char *));
	double *pos = malloc((size_t)nm * 3 * sizeof(double));
	float *xyzr = malloc((size_t)nm * 4 * sizeof(float));
	for (int m = 0; m < nm; m++) {
		names[m] = malloc(16);
		snprintf(names[m], 16, "M%02d", m);
	}
	for (int kind = 0; kind < 2; kind++) {
		double best = 0;
		for (int rep = 0; rep < 3; rep++) {
			snprintf(path, sizeof(path), "%s/out.%s", dir, kind ? "trc" : "c3d");
			fmt_error err;
			double t0 = now();
			fmt_c3d_spec sp = { .names = (const char *const *)names, .n = (size_t)nm,
					    .rate = 120 };
			fmt_c3d_writer *cw = kind ? NULL : fmt_c3d_writer_create(&sp, &err);
			fmt_trc_writer *tw = kind ? fmt_trc_writer_create((const char *const *)names,
									  (size_t)nm, 120, "mm", path,
									  &err) : NULL;
			for (long i = 0; i < nf; i++) {
				for (int m = 0; m < nm; m++)
					for (int a = 0; a < 3; a++) {
						pos[3 * m + a] = val(m, i, a);
						xyzr[4 * m + a] = (float)pos[3 * m + a];
					}
				for (int m = 0; m < nm; m++)
					xyzr[4 * m + 3] = 0;
				if (cw)
					fmt_c3d_writer_frame(cw, (uint64_t)i, xyzr);
				else
					fmt_trc_writer_frame(tw, i / 120.0, pos);
			}
			FILE *f = fopen(path, "wb");
			if (cw)
				fmt_c3d_writer_finish(cw, f, &err);
			else
				fmt_trc_writer_finish(tw, f, &err);
			fclose(f);
			double fps = (double)nf / (now() - t0);
			best = fps > best ? fps : best;
			fmt_c3d_writer_destroy(&cw);
			fmt_trc_writer_destroy(&tw);
			unlink(path);
		}
		printf("write %s: %ld frames x %d markers: %9.0f frames/s (best of 3)\n",
		       kind ? "trc" : "c3d", nf, nm, best);
	}
	for (int m = 0; m < nm; m++)
		free(names[m]);
	free(names);
	free(pos);
	free(xyzr);
}

static double engine_run(char **names, const double *in, long period, long frames)
{
	dsp_engine_config cfg;
	dsp_engine_config_defaults(&cfg);
	char err[256];
	dsp_engine *e = dsp_engine_create(120.0, (size_t)nm, (const char *const *)names, NULL, &cfg,
					  NULL, err, sizeof(err));
	if (!e) {
		fprintf(stderr, "engine: %s\n", err);
		return -1;
	}
	size_t ch = 3 * (size_t)nm;
	double *pos = malloc(ch * sizeof(double));
	double t0 = now();
	for (long i = 0; i < frames; i++) {
		const double *src = in + (size_t)(i % period) * ch;
		double off = (double)(i / period) * 0.01;
		for (size_t c = 0; c < ch; c++)
			pos[c] = src[c] + off;
		dsp_engine_push(e, (uint64_t)i, NAN, pos);
	}
	double dt = now() - t0;
	dsp_engine_destroy(&e);
	free(pos);
	return dt;
}

/* The engine's input and names, made once (engine_setup) and reused by every timing. */
static char **eng_names;
static double *eng_in;
static const long eng_period = 1200;

static void engine_setup(void)
{
	eng_names = calloc((size_t)nm, sizeof(char *));
	for (int m = 0; m < nm; m++) {
		eng_names[m] = malloc(16);
		snprintf(eng_names[m], 16, "M%02d", m);
	}
	eng_in = malloc((size_t)eng_period * 3 * (size_t)nm * sizeof(double));
	for (long i = 0; i < eng_period; i++)
		for (int m = 0; m < nm; m++)
			for (int k = 0; k < 3; k++)
				eng_in[(size_t)i * 3 * (size_t)nm + 3 * (size_t)m + (size_t)k] =
					val(m, i, k);
	long frames = nf < 2400 ? nf : 2400;
	engine_run(eng_names, eng_in, eng_period, frames); /* warm-up */
}

static void engine_teardown(void)
{
	for (int m = 0; m < nm; m++)
		free(eng_names[m]);
	free(eng_names);
	free(eng_in);
}

/* One timing of the engine: frames/s over min(frames, 20000) frames. */
static double engine_fps_once(void)
{
	long frames = nf < 20000 ? nf : 20000;
	double dt = engine_run(eng_names, eng_in, eng_period, frames);
	return dt > 0 ? (double)frames / dt : 0;
}

/* One pass of a reader over path: frames/s (open included), or 0 on an error. */
static double read_pass(const char *name, const char *path, long *frames_out, size_t *n_out,
			double *sum_out)
{
	double t0 = now();
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	if (!r) {
		printf("%-4s open failed: %s\n", name, err.msg);
		return 0;
	}
	size_t n = fmt_reader_info(r)->n_markers;
	double *pos = malloc(3 * n * sizeof(double)), t, sum = 0;
	long frames = 0;
	int rc;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		sum += pos[0] + pos[3 * n - 1];
		frames++;
	}
	double d = now() - t0;
	if (rc < 0)
		printf("%-4s read error: %s\n", name, err.msg);
	free(pos);
	fmt_reader_destroy(&r);
	*frames_out = frames;
	*n_out = n;
	*sum_out = sum;
	return rc < 0 || d <= 0 ? 0 : (double)frames / d;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

#define PAIRS 5

/* Reader frames/s (best pass) and its ratio to the engine: the median over PAIRS pairs of one
 * engine timing and one reader pass taken right after each other, so that both halves of a
 * ratio see the same state of the shared machine (its speed drifts by 1.5x over minutes). */
static double run(const char *name, void (*gen)(const char *), double *ratio, double *eng_best)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/bench.%s", dir, name);
	double t0 = now();
	gen(path);
	double tgen = now() - t0;
	struct stat sb;
	stat(path, &sb);
	double mb = sb.st_size / 1e6;
	double best = 0, ebest = 0, rat[PAIRS], sum = 0;
	long frames = 0;
	size_t n = 0;
	for (int k = 0; k < PAIRS; k++) {
		double e = engine_fps_once();
		double f = read_pass(name, path, &frames, &n, &sum);
		if (f <= 0) {
			unlink(path);
			return 0;
		}
		rat[k] = e > 0 ? f / e : 0;
		best = f > best ? f : best;
		ebest = e > ebest ? e : ebest;
	}
	qsort(rat, PAIRS, sizeof(double), cmp_double);
	*ratio = rat[PAIRS / 2];
	*eng_best = ebest;
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	printf("%-4s %8.1f MB %7ld frames x %3zu markers: %7.1f MB/s %9.0f frames/s (best of %d), "
	       "engine %6.0f frames/s (best), reading/engine %4.1fx (median of %d pairs, %.1f-%.1f); "
	       "peak RSS %ld MB (generate %.2f s; checksum %.6g)\n",
	       name, mb, frames, n, mb * best / (double)frames, best, PAIRS, ebest, *ratio, PAIRS,
	       rat[0], rat[PAIRS - 1], ru.ru_maxrss / 1024, tgen, sum);
	fflush(stdout);
	if (!keep)
		unlink(path);
	return best;
}

int main(int argc, char **argv)
{
	if (argc > 1)
		nf = atol(argv[1]);
	if (argc > 2)
		nm = atoi(argv[2]);
	if (nf < 2 || nm < 1 || nm > 255) {
		fprintf(stderr, "usage: bench_formats [FRAMES>=2 [MARKERS 1..255]]\n");
		return 2;
	}
	keep = getenv("MOCAP_BENCH_KEEP") != NULL;
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(dir, sizeof(dir), "%s/mocap-bench-XXXXXX", base);
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	printf("formats benchmark: %d markers x %ld frames per file (temp dir %s)\n", nm, nf, dir);
	engine_setup();
	enum { NFMT = 7 };
	static const char *const names[NFMT] = { "csv", "csv6", "htr", "bvh", "trc", "c3d", "xdf" };
	void (*const gens[NFMT])(const char *) = { gen_csv, gen_csv6, gen_htr, gen_bvh, gen_trc,
						   gen_c3d, gen_xdf };
	double ratio[NFMT] = { 0 }, eng[NFMT] = { 0 };
	for (int i = 0; i < NFMT; i++)
		run(names[i], gens[i], &ratio[i], &eng[i]);
	engine_teardown();
	bench_writers();
	if (!keep)
		rmdir(dir);
	printf("engine: all tiers, %d markers, 120 Hz, input precomputed, min(frames, 20000) per "
	       "timing (process CPU time)\n", nm);
	printf("reading / engine speed (no target: retired, see bench/clean/run_numbers.py):\n");
	for (int i = 0; i < NFMT; i++)
		printf("  %-4s %6.1fx%s\n", names[i], ratio[i],
		       i == 0 ? "  (the CSV writer's 17-digit %.17g cells)" :
		       i == 1 ? "  (6 decimals, as other tools export marker CSV)" : "");
	return 0;
}
