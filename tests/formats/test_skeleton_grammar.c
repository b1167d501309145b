/* tests/formats/test_skeleton_grammar.c — the position reader (formats/reader.h) and the animation
 * loader (formats/anim.h, mocap-enliven) accept and reject the same BVH files, with the verdict
 * of the grammar documented in formats/bvh.c: every BVH of the bad corpus (tests/formats/bad,
 * its EXPECTED verdicts), of the real data (../shared/data/bvh), and of tests/formats/grammar:
 * variants of a good file where the two parsers used to disagree (keyword case, "Frames:2",
 * rows wrapped over lines, "End" without "Site", zero frames, a second OFFSET, a missing one),
 * ok_* to be accepted, bad_* rejected.
 * Reader verdict: open and read every frame; loader verdict: fmt_anim_load.
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/anim.h"
#include "formats/reader.h"
#include "tests/testutil.h"

static int files_compared;

/* 1 when the position reader takes the whole file. */
static int reader_ok(const char *path, char *why, size_t len)
{
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_BVH, NULL, &err);
	if (!r) {
		snprintf(why, len, "%s", err.msg);
		return 0;
	}
	const fmt_info *in = fmt_reader_info(r);
	double *pos = malloc((3 * in->n_markers + 1) * sizeof(double)), t;
	int rc;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) > 0)
		;
	if (rc < 0)
		snprintf(why, len, "%s", err.msg);
	free(pos);
	fmt_reader_destroy(&r);
	return rc == 0;
}

static int loader_ok(const char *path, char *why, size_t len)
{
	fmt_error err;
	fmt_anim *a = fmt_anim_load(path, FMT_BVH, &err);
	if (!a)
		snprintf(why, len, "%s", err.msg);
	int ok = a != NULL;
	fmt_anim_destroy(&a);
	return ok;
}

/* Both verdicts equal; want: 1 accept, 0 reject, -1 either (only agreement checked). */
static void compare(const char *path, int want)
{
	char w1[512] = "", w2[512] = "";
	int a = reader_ok(path, w1, sizeof w1), b = loader_ok(path, w2, sizeof w2);
	files_compared++;
	CHECK(a == b, "%s: reader %s (%s), animation loader %s (%s)", path,
	      a ? "accepts" : "rejects", w1, b ? "accepts" : "rejects", w2);
	if (want >= 0)
		CHECK(a == want, "%s: the documented grammar %s it (reader: %s)", path,
		      want ? "accepts" : "rejects", w1);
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

/* use: 0 every file is good, 1 the bad corpus's EXPECTED, 2 the name says: ok_* / bad_*. */
static void compare_dir(const char *dir, int use)
{
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *e;
	char p[4096];
	while ((e = readdir(d))) {
		size_t n = strlen(e->d_name);
		if (n < 4 || strcasecmp(e->d_name + n - 4, ".bvh") != 0)
			continue;
		snprintf(p, sizeof p, "%.3800s/%.255s", dir, e->d_name);
		compare(p, use == 1 ? expected(dir, e->d_name) :
			   use == 2 ? strncmp(e->d_name, "ok_", 3) == 0 : 1);
	}
	closedir(d);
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
	}
	fprintf(stderr, "skeleton grammar: %d BVH files compared\n", files_compared);
	CHECK(files_compared >= 30, "the corpus was found (%d files)", files_compared);
	return test_done("test_skeleton_grammar");
}
