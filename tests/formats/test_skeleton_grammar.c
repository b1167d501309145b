/* tests/formats/test_skeleton_grammar.c — the position reader (formats/reader.h) and the animation
 * loader (formats/anim.h, mocap-enliven) accept and reject the same skeleton files.
 * BVH, with the verdict of the grammar documented in formats/bvh.c: every BVH of the bad corpus
 * (tests/formats/bad, its EXPECTED verdicts), of the real data (../shared/data/bvh), and of
 * tests/formats/grammar: variants of a good file where the two parsers used to disagree (keyword
 * case, "Frames:2", rows wrapped over lines, "End" without "Site", zero frames, a second OFFSET,
 * a missing one), ok_* to be accepted, bad_* rejected.
 * HTR and GTR, with the grammar of formats/htr_head.c (which both use): every HTR/GTR of the bad
 * corpus, of ../shared/data/htr and of tests/formats/grammar (where the two used to disagree: no
 * SF, text in the frame-number, SF or BoneLength column, rows beyond NumFrames, a BOM, a
 * three-token hierarchy row, a segment's base given twice, an empty DataFrameRate, ...), and
 * about 900 one-edit mutations of three of them (a line deleted, doubled or swapped with the
 * next; a token deleted or replaced by "x", "0" or "1e999"). Two rejections carry the same
 * message (file:line and text); two acceptances the same segments, parents and frame count.
 * pos_* files are the one designed difference: the grammar accepts them (the loader too) and the
 * position reader rejects them afterwards, at its bound on the marker positions it computes.
 * Reader verdict: open and read every frame; loader verdict: fmt_anim_load.
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "formats/anim.h"
#include "formats/reader.h"
#include "tests/testutil.h"

static int files_compared, htr_compared;

/* What a reader made of a file: verdict, message, and when accepted its shape. */
typedef struct verdict {
	int ok;
	char why[512];
	size_t n;               /* markers / joints */
	char names[64][64];     /* the first 64 names (cut to 63 bytes) */
	int parents[64];
	size_t frames;
} verdict;

/* The position reader: open and read every frame. */
static void reader_run(const char *path, fmt_format fmt, verdict *v)
{
	memset(v, 0, sizeof *v);
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, fmt, NULL, &err);
	if (!r) {
		snprintf(v->why, sizeof v->why, "%s", err.msg);
		return;
	}
	const fmt_info *in = fmt_reader_info(r);
	v->n = in->n_markers;
	for (size_t i = 0; i < v->n && i < 64; i++) {
		snprintf(v->names[i], sizeof v->names[i], "%s", in->names[i]);
		v->parents[i] = in->parents ? in->parents[i] : -1;
	}
	double *pos = malloc((3 * in->n_markers + 1) * sizeof(double)), t;
	int rc;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) > 0)
		v->frames++;
	if (rc < 0)
		snprintf(v->why, sizeof v->why, "%s", err.msg);
	free(pos);
	fmt_reader_destroy(&r);
	v->ok = rc == 0;
}

/* The animation loader. Joints, not BVH End Sites, are compared with the reader's markers only
 * for HTR (the BVH reader names End Sites as markers too, the same way). */
static void loader_run(const char *path, fmt_format fmt, verdict *v)
{
	memset(v, 0, sizeof *v);
	fmt_error err;
	fmt_anim *a = fmt_anim_load(path, fmt, &err);
	if (!a) {
		snprintf(v->why, sizeof v->why, "%s", err.msg);
		return;
	}
	v->ok = 1;
	v->n = a->n_joints;
	for (size_t i = 0; i < v->n && i < 64; i++) {
		snprintf(v->names[i], sizeof v->names[i], "%s", a->joints[i].name);
		v->parents[i] = a->joints[i].parent;
	}
	v->frames = a->n_frames;
	fmt_anim_destroy(&a);
}

/* Both verdicts equal; want: 1 accept, 0 reject, -1 either (only agreement checked), -2 the
 * position bound (pos_*: the loader accepts, the reader rejects at the bound). htr: also the
 * same message when both reject and the same shape when both accept. */
static void compare(const char *path, fmt_format fmt, int want, int htr)
{
	static verdict a, b;
	reader_run(path, fmt, &a);
	loader_run(path, fmt, &b);
	files_compared++;
	htr_compared += htr;
	if (want == -2) {
		CHECK(b.ok && !a.ok && strstr(a.why, "after unit scaling is outside"),
		      "%s: the loader accepts (%s), the reader rejects at the position bound (%s)",
		      path, b.why, a.why);
		return;
	}
	CHECK(a.ok == b.ok, "%s: reader %s (%s), animation loader %s (%s)", path,
	      a.ok ? "accepts" : "rejects", a.why, b.ok ? "accepts" : "rejects", b.why);
	if (want >= 0)
		CHECK(a.ok == want, "%s: the documented grammar %s it (reader: %s)", path,
		      want ? "accepts" : "rejects", a.why);
	if (!htr)
		return;
	if (!a.ok && !b.ok)
		CHECK(strcmp(a.why, b.why) == 0, "%s: the same error\n   reader '%s'\n   loader '%s'",
		      path, a.why, b.why);
	if (a.ok && b.ok) {
		int same = a.n == b.n && a.frames == b.frames;
		for (size_t i = 0; same && i < a.n && i < 64; i++)
			same = strcmp(a.names[i], b.names[i]) == 0 && a.parents[i] == b.parents[i];
		CHECK(same, "%s: reader %zu segments, %zu frames; loader %zu, %zu (or names/parents "
		      "differ)", path, a.n, a.frames, b.n, b.frames);
	}
}

/* The EXPECTED verdict of a bad-corpus file: 1 "OK", 0 an error, -1 not listed. */
static int expected(const char *dir, const char *name)
{
	char p[4096];
	snprintf(p, sizeof p, "%.4000s/EXPECTED", dir);
	FILE *f = fopen(p, "r");
	if (!f)
		return -1;
	char line[1024];
	int v = -1;
	size_t n = strlen(name);
	while (fgets(line, sizeof line, f))
		if (strncmp(line, name, n) == 0 && line[n] == '\t')
			v = strncmp(line + n + 1, "OK", 2) == 0 && (line[n + 3] == '\n' || !line[n + 3]);
	fclose(f);
	return v;
}

static int ends_ci(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);
	return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

/* use: 0 every file is good, 1 the bad corpus's EXPECTED, 2 the name says: ok_* / bad_* /
 * pos_*. BVH files as FMT_BVH; HTR and GTR files by detection (FMT_AUTO) in both. */
static void compare_dir(const char *dir, int use)
{
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *e;
	char p[4096];
	while ((e = readdir(d))) {
		int bvh = ends_ci(e->d_name, ".bvh");
		int htr = ends_ci(e->d_name, ".htr") || ends_ci(e->d_name, ".gtr");
		if (!bvh && !htr)
			continue;
		snprintf(p, sizeof p, "%.3800s/%.255s", dir, e->d_name);
		int want = use == 1 ? expected(dir, e->d_name) :
			   use == 2 ? (strncmp(e->d_name, "ok_", 3) == 0 ? 1 :
				       strncmp(e->d_name, "pos_", 4) == 0 ? -2 : 0) : 1;
		compare(p, bvh ? FMT_BVH : FMT_AUTO, want, htr);
	}
	closedir(d);
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	char *buf = NULL;
	size_t cap = 0, n = 0, k;
	char chunk[65536];
	while ((k = fread(chunk, 1, sizeof chunk, f)) > 0) {
		if (n + k + 1 > cap) {
			cap = 2 * (n + k + 1);
			char *nb = realloc(buf, cap);
			if (!nb)
				break;
			buf = nb;
		}
		memcpy(buf + n, chunk, k);
		n += k;
	}
	fclose(f);
	if (buf)
		buf[n] = '\0';
	*len = n;
	return buf;
}

static int mutated;

/* Write pre + mid + post to dir/m<count>.<ext> and compare the two readers on it. */
static void try_variant(const char *dir, const char *ext, const char *pre, size_t npre,
			const char *mid, size_t nmid, const char *post, size_t npost)
{
	char p[4200];
	snprintf(p, sizeof p, "%.4000s/m%d.%s", dir, mutated++, ext);
	FILE *f = fopen(p, "wb");
	if (!f)
		return;
	fwrite(pre, 1, npre, f);
	fwrite(mid, 1, nmid, f);
	fwrite(post, 1, npost, f);
	fclose(f);
	compare(p, FMT_AUTO, -1, 1);
	remove(p);
}

/* One-edit variants of the HTR file src: each line deleted, doubled, swapped with the next;
 * each token deleted or replaced by "x", "0" and "1e999". */
static void mutate(const char *dir, const char *src, const char *ext)
{
	size_t n;
	char *t = slurp(src, &n);
	CHECK(t != NULL, "read %s", src);
	if (!t)
		return;
	for (size_t a = 0; a < n;) {
		size_t b = a;
		while (b < n && t[b] != '\n')
			b++;
		size_t e = b < n ? b + 1 : b; /* end of this line with its newline */
		try_variant(dir, ext, t, a, "", 0, t + e, n - e);
		try_variant(dir, ext, t, e, t + a, e - a, t + e, n - e);
		if (e < n) {
			size_t c = e;
			while (c < n && t[c] != '\n')
				c++;
			size_t e2 = c < n ? c + 1 : c;
			char *sw = malloc(e2 - a + 1);
			if (sw) {
				memcpy(sw, t + e, e2 - e);
				memcpy(sw + (e2 - e), t + a, e - a);
				try_variant(dir, ext, t, a, sw, e2 - a, t + e2, n - e2);
				free(sw);
			}
		}
		for (size_t k = a; k < b;) {
			while (k < b && (t[k] == ' ' || t[k] == '\t' || t[k] == '\r'))
				k++;
			size_t te = k;
			while (te < b && t[te] != ' ' && t[te] != '\t' && t[te] != '\r')
				te++;
			if (te == k)
				break;
			static const char *const repl[] = { "", "x", "0", "1e999" };
			for (size_t q = 0; q < 4; q++)
				try_variant(dir, ext, t, k, repl[q], strlen(repl[q]), t + te, n - te);
			k = te;
		}
		a = e;
	}
	free(t);
}

int main(void)
{
	const char *src = getenv("MOCAP_SOURCE_ROOT"), *shared = getenv("MOCAP_SHARED");
	char dir[4096];
	if (src) {
		snprintf(dir, sizeof dir, "%.4000s/tests/formats/bad", src);
		compare_dir(dir, 1);
		snprintf(dir, sizeof dir, "%.4000s/tests/formats/grammar", src);
		compare_dir(dir, 2);
	}
	if (shared) {
		snprintf(dir, sizeof dir, "%.4000s/data/bvh", shared);
		compare_dir(dir, 0);
		snprintf(dir, sizeof dir, "%.4000s/data/htr", shared);
		compare_dir(dir, 0);
	}
	int before = files_compared;
	char tmp[4096];
	if (src && test_tmpdir(tmp, sizeof tmp, "grammar") == 0) {
		static const char *const seeds[][2] = {
			{ "tests/formats/bad/htr_good.htr", "htr" },
			{ "tests/formats/bad/gtr_good.gtr", "gtr" },
			{ "tests/formats/grammar/ok_htr_no_sf.htr", "htr" },
		};
		for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
			snprintf(dir, sizeof dir, "%.4000s/%s", src, seeds[i][0]);
			mutate(tmp, dir, seeds[i][1]);
		}
		rmdir(tmp);
	}
	fprintf(stderr, "skeleton grammar: %d files compared (%d HTR/GTR, of which %d mutations)\n",
		files_compared, htr_compared, files_compared - before);
	CHECK(files_compared - before >= 600, "mutations made (%d)", files_compared - before);
	CHECK(htr_compared >= 60 + 600, "the HTR corpus was found (%d files)", htr_compared);
	CHECK(files_compared >= 30 + 60 + 600, "the corpus was found (%d files)", files_compared);
	return test_done("test_skeleton_grammar");
}
