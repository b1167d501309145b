/* tests/formats/test_xdf.c — the XDF container reader against every value that
 * $MOCAP_SHARED/data/xdf/README.md states for minimal.xdf, clock_resets.xdf and empty_streams.xdf
 * (headers, footers, samples, time stamps, clock offsets, the clock-reset case, empty streams).
 * Tolerances are the README's printed precision: time stamps to 6 decimals (5e-7), float
 * samples and offset values to 3 decimals (5e-4), integers and strings exact. Then the clock
 * sync (pyxdf's linear fit per segment) and jitter removal on the same files.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/xdf.h"
#include "tests/testutil.h"

static int n_stated; /* stated values compared */

#define STATED(cond, ...) do { n_stated++; CHECK(cond, __VA_ARGS__); } while (0)
#define STATED_NEAR(g, w, tol, what) do { n_stated++; CHECK_NEAR(g, w, tol, what); } while (0)

static const fmt_xdf_stream *by_id(const fmt_xdf *x, uint32_t id)
{
	for (size_t i = 0; i < x->n_streams; i++)
		if (x->streams[i].id == id)
			return &x->streams[i];
	return NULL;
}

static void field_is(const char *xml, const char *tag, const char *want, const char *what)
{
	char buf[256];
	STATED(xml && fmt_xdf_xml_field(xml, tag, buf, sizeof(buf)) == 0 && strcmp(buf, want) == 0,
	       "%s <%s>: got '%s' want '%s'", what, tag, xml ? buf : "(no xml)", want);
}

static fmt_xdf *load(const char *dir, const char *name, int sync, int dejitter)
{
	char p[1024];
	snprintf(p, sizeof(p), "%s/%s", dir, name);
	fmt_error err = { "" };
	fmt_xdf_opts o = { .no_sync = !sync, .dejitter = dejitter };
	fmt_xdf *x = fmt_xdf_load(p, &o, &err);
	CHECK(x != NULL, "%s: %s", name, err.msg);
	return x;
}

static void test_minimal(const char *dir)
{
	fmt_xdf *x = load(dir, "minimal.xdf", 1, 0);
	if (!x)
		return;
	STATED(x->n_streams == 2, "minimal: %zu streams, want 2", x->n_streams);
	const fmt_xdf_stream *s = by_id(x, 0), *m = by_id(x, 0x02C0FFEE);
	STATED(s && m, "minimal: streams 0 and 0x02C0FFEE");
	if (!s || !m)
		goto out;
	STATED(!strcmp(s->name, "SendDataC") && !strcmp(s->type, "EEG") && s->n_channels == 3 &&
	       s->srate == 10 && s->format == FMT_XDF_INT16, "minimal stream 0 header");
	field_is(s->header, "created_at", "50942.723319709003", "minimal 0");
	field_is(s->header, "uid", "xdfwriter_11_int", "minimal 0");
	field_is(s->footer, "writer", "LabRecorder xdfwriter", "minimal 0 footer");
	field_is(s->footer, "first_timestamp", "5.1", "minimal 0 footer");
	field_is(s->footer, "last_timestamp", "5.9", "minimal 0 footer");
	field_is(s->footer, "sample_count", "9", "minimal 0 footer");
	STATED(s->footer && strstr(s->footer, "<time>50979.76</time>") &&
	       strstr(s->footer, "<value>-.01</value>") && strstr(s->footer, "<time>50979.86</time>") &&
	       strstr(s->footer, "<value>-.02</value>"), "minimal 0 footer clock_offsets");
	static const int v[9][3] = { { 192, 255, 238 }, { 12, 22, 32 }, { 13, 23, 33 }, { 14, 24, 34 },
				     { 15, 25, 35 },    { 12, 22, 32 }, { 13, 23, 33 }, { 14, 24, 34 },
				     { 15, 25, 35 } };
	STATED(s->n_samples == 9, "minimal 0: %llu samples", (unsigned long long)s->n_samples);
	for (size_t k = 0; k < 9 && k < s->n_samples; k++) {
		STATED_NEAR(s->t_raw[k], 5.1 + 0.1 * (double)k, 5e-7 + 1e-9, "minimal 0 time stamp");
		for (int c = 0; c < 3; c++)
			STATED(s->values[k * 3 + (size_t)c] == v[k][c], "minimal 0 sample %zu ch %d: %g",
			       k, c, s->values[k * 3 + (size_t)c]);
		/* one clock segment, offset -0.1 throughout (also before the first measurement) */
		CHECK_NEAR(s->t[k], 5.0 + 0.1 * (double)k, 1e-9, "minimal 0 synced time");
	}
	STATED(s->n_offsets == 2, "minimal 0: %zu offsets", s->n_offsets);
	if (s->n_offsets == 2) {
		STATED_NEAR(s->off_time[0], 6.1, 5e-7 + 1e-9, "offset time 0");
		STATED_NEAR(s->off_value[0], -0.1, 5e-7 + 1e-9, "offset value 0");
		STATED_NEAR(s->off_time[1], 7.1, 5e-7 + 1e-9, "offset time 1");
		STATED_NEAR(s->off_value[1], -0.1, 5e-7 + 1e-9, "offset value 1");
	}
	CHECK(s->n_segments == 1, "minimal 0: %zu clock segments", s->n_segments);
	STATED(!strcmp(m->name, "SendDataString") && !strcmp(m->type, "StringMarker") &&
	       m->n_channels == 1 && m->srate == 10 && m->format == FMT_XDF_STRING,
	       "minimal string stream header");
	field_is(m->header, "uid", "xdfwriter_11_str", "minimal str");
	field_is(m->footer, "sample_count", "9", "minimal str footer (identical to stream 0)");
	static const char *const w[9] = { NULL, "Hello", "World", "from", "LSL", "Hello", "World",
					  "from", "LSL" };
	STATED(m->n_samples == 9, "minimal str: %llu samples", (unsigned long long)m->n_samples);
	for (size_t k = 0; k < 9 && k < m->n_samples; k++) {
		STATED_NEAR(m->t_raw[k], 5.1 + 0.1 * (double)k, 5e-7 + 1e-9, "minimal str time stamp");
		if (w[k])
			STATED(!strcmp(m->strings[k], w[k]), "minimal str %zu: '%s' want '%s'", k,
			       m->strings[k], w[k]);
		else /* "(XML footer)": an XML document as the string */
			STATED(strstr(m->strings[k], "<info>") != NULL, "minimal str 0 is XML: '%.40s'",
			       m->strings[k]);
		CHECK(m->t[k] == m->t_raw[k], "no offsets: sync changes nothing");
	}
	STATED(m->n_offsets == 0, "minimal str: no clock offsets");
out:
	fmt_xdf_destroy(&x);
}

static void test_resets(const char *dir)
{
	fmt_xdf *x = load(dir, "clock_resets.xdf", 1, 0);
	if (!x)
		return;
	const fmt_xdf_stream *m = by_id(x, 1), *e = by_id(x, 2);
	STATED(m && e, "clock_resets: streams 1 and 2");
	if (!m || !e)
		goto out;
	STATED(!strcmp(m->name, "MyMarkerStream") && !strcmp(m->type, "Markers") &&
	       m->n_channels == 1 && m->srate == 0 && m->format == FMT_XDF_STRING &&
	       m->n_samples == 175, "clock_resets stream 1 header / count (%llu)",
	       (unsigned long long)m->n_samples);
	field_is(m->header, "source_id", "myuidw43536", "resets 1");
	field_is(m->header, "uid", "1efcb4a6-8894-4014-b404-4b6f6b2205f2", "resets 1");
	field_is(m->header, "hostname", "BP-LP-022", "resets 1");
	field_is(m->header, "v4data_port", "16572", "resets 1");
	field_is(m->footer, "first_timestamp", "653153.2121885", "resets 1 footer");
	field_is(m->footer, "last_timestamp", "259.6538279", "resets 1 footer");
	field_is(m->footer, "sample_count", "175", "resets 1 footer");
	static const struct { size_t k; double t; const char *s; } ms[] = {
		{ 0, 653153.212188, "XXX" },  { 1, 653156.001700, "Test" }, { 2, 653158.235593, "Blah" },
		{ 3, 653158.674409, "Test" }, { 4, 653161.255786, "Test-1-2-3" },
		{ 170, 255.326187, "Test-1-2-3" }, { 171, 255.794242, "Testtest" },
		{ 172, 257.288286, "Test" }, { 173, 258.881481, "Test-1-2-3" }, { 174, 259.653828, "XXX" },
	};
	for (size_t i = 0; i < sizeof(ms) / sizeof(ms[0]) && m->n_samples == 175; i++) {
		STATED_NEAR(m->t_raw[ms[i].k], ms[i].t, 5e-7 + 1e-9, "resets 1 time stamp");
		STATED(!strcmp(m->strings[ms[i].k], ms[i].s), "resets 1 sample %zu '%s'", ms[i].k,
		       m->strings[ms[i].k]);
	}
	static const double mo_t[10] = { 653156.026169, 653161.027235, 653166.028073, 653171.029007,
					 653176.029238, 244.642270, 249.642364, 254.642595,
					 259.642718, 264.643002 };
	static const double eo_t[10] = { 653156.026144, 653161.027186, 653166.028073, 653171.029031,
					 653176.029199, 244.637258, 249.637401, 254.637443,
					 259.638406, 264.638576 };
	const fmt_xdf_stream *ss[2] = { m, e };
	const double *ot[2] = { mo_t, eo_t };
	for (int q = 0; q < 2; q++) {
		const fmt_xdf_stream *s = ss[q];
		STATED(s->n_offsets >= 10, "resets %u: %zu offsets", s->id, s->n_offsets);
		if (s->n_offsets < 10)
			continue;
		for (size_t i = 0; i < 10; i++) {
			size_t k = i < 5 ? i : s->n_offsets - 10 + i;
			STATED_NEAR(s->off_time[k], ot[q][i], 5e-7 + 1e-9, "resets offset time");
			STATED_NEAR(s->off_value[k], i < 5 ? -652340.284 : 1121.166, 5e-4,
				    "resets offset value");
		}
		STATED_NEAR(s->off_value[0], q ? -652340.28383985 : -652340.2838639501, 1e-9,
			    "footer's first offset value");
		STATED_NEAR(s->off_value[s->n_offsets - 1], q ? 1121.1656319 : 1121.165595, 1e-9,
			    "footer's last offset value");
		/* the reset: two clock segments, each sample corrected by its own segment's line */
		CHECK(s->n_segments == 2, "resets %u: %zu clock segments, want 2", s->id, s->n_segments);
		CHECK_NEAR(s->t[0] - s->t_raw[0], -652340.284, 1e-3, "first sample: first segment");
		CHECK_NEAR(s->t[s->n_samples - 1] - s->t_raw[s->n_samples - 1], 1121.166, 1e-3,
			   "last sample: second segment");
	}
	STATED(!strcmp(e->name, "BioSemi") && !strcmp(e->type, "EEG") && e->n_channels == 8 &&
	       e->srate == 100 && e->format == FMT_XDF_FLOAT32 && e->n_samples == 27815,
	       "clock_resets stream 2 header / count (%llu)", (unsigned long long)e->n_samples);
	field_is(e->header, "source_id", "myuid34234", "resets 2");
	field_is(e->header, "created_at", "653103.26692229998", "resets 2");
	field_is(e->footer, "first_timestamp", "653150.379117", "resets 2 footer");
	field_is(e->footer, "last_timestamp", "261.9267033", "resets 2 footer");
	field_is(e->footer, "sample_count", "27815", "resets 2 footer");
	static const double et[10] = { 653150.314061, 653150.324786, 653150.335512, 653150.346237,
				       653150.356962, 261.975481,    261.986272,    261.997063,
				       262.007853,    262.018644 };
	static const double ev[10][8] = {
		{ 0.142, 0.463, 0.354, 0.220, 0.761, 0.323, 0.312, 0.861 },
		{ 0.311, 0.740, 0.949, 0.505, 0.034, 0.518, 0.326, 0.788 },
		{ 0.611, 0.838, 0.780, 0.767, 0.065, 0.214, 0.044, 0.238 },
		{ 0.732, 0.318, 0.249, 0.272, 0.923, 0.575, 0.177, 0.086 },
		{ 0.863, 0.334, 0.301, 0.645, 1.000, 0.248, 0.664, 0.246 },
		{ 0.418, 0.359, 0.277, 0.898, 0.627, 0.562, 0.021, 0.015 },
		{ 0.061, 0.215, 0.190, 0.046, 0.938, 0.523, 0.931, 0.481 },
		{ 0.792, 0.337, 0.299, 0.959, 0.023, 0.603, 0.620, 0.861 },
		{ 0.890, 0.883, 0.638, 0.113, 0.022, 0.533, 0.604, 0.743 },
		{ 0.873, 0.064, 0.684, 0.153, 0.306, 0.123, 0.711, 0.892 },
	};
	/* The README's EEG time stamps are pyxdf's dejittered ones without clock sync (the raw
	 * first stamp is the footer's 653150.379117): compare with that load. */
	fmt_xdf *xd = load(dir, "clock_resets.xdf", 0, 1);
	const fmt_xdf_stream *ed = xd ? by_id(xd, 2) : NULL;
	for (size_t i = 0; i < 10 && e->n_samples == 27815; i++) {
		size_t k = i < 5 ? i : e->n_samples - 10 + i;
		if (ed)
			STATED_NEAR(ed->t[k], et[i], 5e-7 + 1e-9, "resets 2 time stamp (dejittered)");
		for (size_t c = 0; c < 8; c++)
			STATED_NEAR(e->values[k * 8 + c], ev[i][c], 5e-4 + 1e-7, "resets 2 value");
	}
	CHECK_NEAR(e->t_raw[0], 653150.379117, 5e-7 + 1e-9, "resets 2 raw first = footer");
	fmt_xdf_destroy(&xd);
	fmt_xdf_destroy(&x);
	/* jitter removal: within a run, time stamps lie on one line (constant step) */
	x = load(dir, "clock_resets.xdf", 1, 1);
	if (x && (e = by_id(x, 2)) && e->n_samples > 100) {
		double d0 = e->t[1] - e->t[0], dmax = 0;
		for (size_t k = 2; k < 100; k++)
			dmax = fmax(dmax, fabs((e->t[k] - e->t[k - 1]) - d0));
		CHECK(dmax < 1e-6, "dejittered steps vary by %.3g s", dmax);
		CHECK(d0 > 0.009 && d0 < 0.012, "dejittered step %.6f s near the stamps' 0.0107", d0);
	}
out:
	fmt_xdf_destroy(&x);
}

static void test_empty(const char *dir)
{
	fmt_xdf *x = load(dir, "empty_streams.xdf", 1, 0);
	if (!x)
		return;
	const fmt_xdf_stream *s1 = by_id(x, 1), *s2 = by_id(x, 2), *s3 = by_id(x, 3),
			     *s4 = by_id(x, 4);
	STATED(s1 && s2 && s3 && s4, "empty_streams: streams 1..4");
	if (!s1 || !s2 || !s3 || !s4)
		goto out;
	STATED(!strcmp(s1->name, "ctrl") && !strcmp(s1->type, "control") && s1->n_channels == 1 &&
	       s1->format == FMT_XDF_STRING && s1->srate == 0 && s1->n_samples == 1, "stream 1");
	field_is(s1->header, "source_id", "kassia", "empty 1");
	STATED(strstr(s1->header, "<manufacturer>pylsltools</manufacturer>") != NULL, "desc");
	if (s1->n_samples == 1) {
		STATED_NEAR(s1->t_raw[0], 91725.014004, 5e-7 + 1e-9, "stream 1 time stamp");
		STATED(!strcmp(s1->strings[0], "{\"state\": 2}"), "stream 1 '%s'", s1->strings[0]);
	}
	field_is(s1->footer, "first_timestamp", "91725.014004246", "empty 1 footer");
	STATED(!strcmp(s2->name, "Empty marker stream: test stream 0 counter") &&
	       !strcmp(s2->type, "data") && s2->format == FMT_XDF_STRING && s2->n_samples == 0,
	       "stream 2: empty");
	field_is(s2->footer, "sample_count", "0", "empty 2 footer");
	STATED(!strcmp(s3->name, "Empty data stream: test stream 0 counter") && s3->srate == 1 &&
	       s3->format == FMT_XDF_FLOAT32 && s3->n_samples == 0, "stream 3: empty");
	STATED(s3->label && s3->label[0] && !strcmp(s3->label[0], "ch:00") && s3->ch_type[0] &&
	       !strcmp(s3->ch_type[0], "misc"), "stream 3 channel label/type");
	STATED(!strcmp(s4->name, "Data stream: test stream 0 counter") && s4->srate == 1 &&
	       s4->format == FMT_XDF_INT32 && s4->n_samples == 10, "stream 4 (%llu samples)",
	       (unsigned long long)s4->n_samples);
	STATED(s4->label && s4->label[0] && !strcmp(s4->label[0], "ch:00"), "stream 4 label");
	for (size_t k = 0; k < 10 && s4->n_samples == 10; k++) {
		STATED_NEAR(s4->t_raw[k], 91725.213948 + (double)k, 5e-7 + 1e-9, "stream 4 time stamp");
		STATED(s4->values[k] == (double)k, "stream 4 value %zu: %g", k, s4->values[k]);
	}
	static const double ot[4][7] = {
		{ 91716.691546, 91721.691770, 91726.692053, 91731.692211, 91736.692330, 91741.692493,
		  91746.692620 },
		{ 91716.691514, 91721.691774, 91726.692058, 91731.692287, 91736.692447, 91741.692554,
		  91746.692766 },
		{ 91716.691530, 91721.691776, 91726.692048, 91731.692247, 91736.692367, 91741.692487,
		  91746.692694 },
		{ 91716.691572, 91721.691773, 91726.692049, 91731.692249, 91736.692457, 91741.692557,
		  91746.692746 },
	};
	const fmt_xdf_stream *ss[4] = { s1, s2, s3, s4 };
	for (int q = 0; q < 4; q++) {
		STATED(ss[q]->n_offsets == 7, "stream %u: %zu offsets, want 7", ss[q]->id,
		       ss[q]->n_offsets);
		for (size_t i = 0; i < 7 && ss[q]->n_offsets == 7; i++) {
			STATED_NEAR(ss[q]->off_time[i], ot[q][i], 5e-7 + 1e-9, "empty_streams offset time");
			STATED_NEAR(ss[q]->off_value[i], 0.0, 1e-4, "empty_streams offset value ~0");
		}
	}
	/* offsets ~ -2e-5 s: the synced stamps move by that much only */
	for (size_t k = 0; k < s4->n_samples; k++)
		CHECK_NEAR(s4->t[k], s4->t_raw[k], 1e-4, "stream 4 synced");
out:
	fmt_xdf_destroy(&x);
}

/* Synchronised time stamps against pyxdf's (load_xdf(..., dejitter_timestamps=False), pyxdf
 * from github.com/xdf-modules/pyxdf, values printed with repr): its clock sync is the same
 * reset detection and Huber/ADMM line. Tolerance 1e-7 s (the fits differ in rounding only). */
static void test_pyxdf(const char *dir)
{
	static const struct { const char *file; uint32_t id; size_t k; double t; } ref[] = {
		{ "clock_resets.xdf", 1, 0, 812.9279041877016 },
		{ "clock_resets.xdf", 1, 100, 1269.6155198908887 },
		{ "clock_resets.xdf", 1, 174, 1380.8194507223984 },
		{ "clock_resets.xdf", 2, 0, 810.0948474524776 },
		{ "clock_resets.xdf", 2, 100, 811.1667200986994 },
		{ "clock_resets.xdf", 2, 27814, 1383.0923258825396 },
		{ "empty_streams.xdf", 4, 0, 91725.21392546587 },
		{ "empty_streams.xdf", 4, 9, 91734.21391809083 },
		{ "empty_streams.xdf", 1, 0, 91725.01399347662 },
	};
	for (size_t i = 0; i < sizeof(ref) / sizeof(ref[0]); i++) {
		fmt_xdf *x = load(dir, ref[i].file, 1, 0);
		const fmt_xdf_stream *s = x ? by_id(x, ref[i].id) : NULL;
		CHECK(s && s->n_samples > ref[i].k, "%s stream %u", ref[i].file, ref[i].id);
		if (s && s->n_samples > ref[i].k)
			CHECK_NEAR(s->t[ref[i].k], ref[i].t, 1e-7, "synced stamp vs pyxdf");
		fmt_xdf_destroy(&x);
	}
}

int main(void)
{
	const char *shared = getenv("MOCAP_SHARED");
	if (!shared) {
		fprintf(stderr, "MOCAP_SHARED not set\n");
		return 77;
	}
	char dir[1024];
	snprintf(dir, sizeof(dir), "%s/data/xdf", shared);
	test_minimal(dir);
	test_resets(dir);
	test_empty(dir);
	test_pyxdf(dir);
	double a, b;
	const double lx[3] = { 1, 2, 3 }, ly[3] = { 3, 5, 7 };
	fmt_xdf_linfit(lx, ly, 3, &a, &b);
	CHECK_NEAR(a, 1, 1e-12, "linfit a");
	CHECK_NEAR(b, 2, 1e-12, "linfit b");
	fprintf(stderr, "README stated values compared: %d\n", n_stated);
	return test_done("formats_xdf");
}
