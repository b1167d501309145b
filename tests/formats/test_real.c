/* tests/formats/test_real.c — every file in $MOCAP_SHARED/data loads; frame count, rate, marker
 * count and positions match the independent references in ref/ (made by fk_ref.py: a separate
 * Python parser + scipy Rotation forward kinematics for HTR/BVH, a plain Python parse for TRC
 * and C3D). Positions within 1e-6 mm; rates within 1e-12 relative. On the real HTR files the
 * bone lengths (|child - parent| over frames) stay constant within the stated spreads.
 * Exit 77 (skip) when the shared data folder is absent.
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "formats/reader.h"
#include "tests/testutil.h"

static const double POS_TOL = 1e-6; /* mm */

/* Bone-length spread allowed per HTR file (mm). box.htr and finalBombot.htr animate child
 * translations (e.g. box.htr [joint2] Ty goes 55.6 -> 49.0), so their bones do change length
 * (the reference FK says by 32.7 and 4.69 mm): for those only the reference positions are
 * checked. jab.HTR is written with %f (6 decimals): 6.4e-4 mm from rounding. */
static double bone_tol(const char *file)
{
	if (strcmp(file, "box.htr") == 0 || strcmp(file, "finalBombot.htr") == 0)
		return -1;
	if (strcmp(file, "jab.HTR") == 0)
		return 1e-3;
	return 1e-9;
}

static int files_checked;

static void check_file(const char *shared, const char *refdir, const char *refname)
{
	char kind[8] = "", file[256] = "", path[1024], rpath[1024];
	const char *us = strchr(refname, '_');
	size_t rl = strlen(refname);
	if (!us || us - refname >= (long)sizeof(kind) || rl < 5)
		return;
	memcpy(kind, refname, (size_t)(us - refname));
	snprintf(file, sizeof(file), "%.*s", (int)(rl - 4 - (size_t)(us + 1 - refname)), us + 1);
	snprintf(path, sizeof(path), "%s/data/%s/%s", shared, kind, file);
	snprintf(rpath, sizeof(rpath), "%s/%s", refdir, refname);
	FILE *rf = fopen(rpath, "r");
	CHECK(rf != NULL, "open %s", rpath);
	if (!rf)
		return;
	char line[512];
	unsigned long long nf = 0;
	double rate = 0;
	size_t nm = 0;
	if (!fgets(line, sizeof(line), rf) || fscanf(rf, "%llu %lf %zu", &nf, &rate, &nm) != 3) {
		CHECK(0, "%s: bad reference header", rpath);
		fclose(rf);
		return;
	}
	fmt_error err;
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	CHECK(r != NULL, "%s: %s", file, err.msg);
	if (!r) {
		fclose(rf);
		return;
	}
	files_checked++;
	const fmt_info *in = fmt_reader_info(r);
	CHECK(in->n_markers == nm, "%s: markers %zu want %zu", file, in->n_markers, nm);
	CHECK(in->n_frames == nf, "%s: announced frames %llu want %llu", file,
	      (unsigned long long)in->n_frames, nf);
	CHECK_NEAR(in->rate, rate, 1e-12 * rate, "rate");
	if (in->n_markers != nm) {
		fmt_reader_destroy(&r);
		fclose(rf);
		return;
	}
	double *pos = malloc(3 * nm * sizeof(double));
	double *first = malloc(3 * nm * sizeof(double));
	double *lo = malloc(nm * sizeof(double)), *hi = malloc(nm * sizeof(double));
	for (size_t m = 0; m < nm; m++) {
		lo[m] = INFINITY;
		hi[m] = -INFINITY;
	}
	unsigned long long fr = 0, want_fr;
	size_t want_m;
	double w[3];
	int have = fscanf(rf, "%llu %zu %lf %lf %lf", &want_fr, &want_m, &w[0], &w[1], &w[2]) == 5;
	int rc, compared = 0;
	double worst = 0;
	double t;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		while (have && want_fr == fr) {
			for (int k = 0; k < 3 && want_m < nm; k++) {
				double g = pos[3 * want_m + (size_t)k];
				double d = isnan(w[k]) && isnan(g) ? 0 : fabs(g - w[k]);
				if (!(d <= worst))
					worst = isnan(d) ? INFINITY : d;
				compared++;
			}
			have = fscanf(rf, "%llu %zu %lf %lf %lf", &want_fr, &want_m, &w[0], &w[1],
				      &w[2]) == 5;
		}
		if (in->parents) {
			for (size_t m = 0; m < nm; m++) {
				int p = in->parents[m];
				if (p < 0)
					continue;
				double d = 0;
				for (int k = 0; k < 3; k++) {
					double e = pos[3 * m + (size_t)k] - pos[3 * (size_t)p + (size_t)k];
					d += e * e;
				}
				d = sqrt(d);
				lo[m] = fmin(lo[m], d);
				hi[m] = fmax(hi[m], d);
			}
		}
		if (fr == 0)
			memcpy(first, pos, 3 * nm * sizeof(double));
		fr++;
	}
	CHECK(rc == 0, "%s: read error: %s", file, err.msg);
	CHECK(fr == nf, "%s: frames read %llu want %llu", file, fr, nf);
	CHECK(!have, "%s: reference rows left over (frame %llu)", file, want_fr);
	CHECK(compared > 0, "%s: nothing compared", file);
	CHECK(worst <= POS_TOL, "%s: worst position difference %.3g mm > %.3g mm", file, worst,
	      POS_TOL);
	double spread = 0;
	if (in->parents) {
		for (size_t m = 0; m < nm; m++)
			if (in->parents[m] >= 0)
				spread = fmax(spread, hi[m] - lo[m]);
		double bt = bone_tol(file);
		if (bt >= 0)
			CHECK(spread <= bt, "%s: bone length spread %.3g mm > %.3g mm", file, spread,
			      bt);
	}
	fprintf(stderr, "%-22s %-4s frames %llu rate %.9g markers %zu: %d coords, worst |diff| "
		"%.3g mm, bone spread %.3g mm\n", file, kind, fr, in->rate, nm, compared, worst,
		spread);
	free(pos);
	free(first);
	free(lo);
	free(hi);
	fmt_reader_destroy(&r);
	fclose(rf);
}

static int cmp_str(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
	const char *shared = getenv("MOCAP_SHARED");
	char data[1024];
	struct stat sb;
	snprintf(data, sizeof(data), "%s/data", shared ? shared : "");
	if (!shared || stat(data, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
		fprintf(stderr, "no shared data folder (%s): skipped\n", data);
		return 77;
	}
	if (argc < 2) {
		fprintf(stderr, "usage: test_real REFDIR\n");
		return 2;
	}
	DIR *d = opendir(argv[1]);
	CHECK(d != NULL, "open %s", argv[1]);
	if (!d)
		return test_done("test_real");
	char *names[256];
	size_t n = 0;
	struct dirent *e;
	while ((e = readdir(d)) && n < 256)
		if (strlen(e->d_name) > 4 && strcmp(e->d_name + strlen(e->d_name) - 4, ".txt") == 0)
			names[n++] = strdup(e->d_name);
	closedir(d);
	qsort(names, n, sizeof(*names), cmp_str);
	for (size_t i = 0; i < n; i++) {
		check_file(shared, argv[1], names[i]);
		free(names[i]);
	}
	/* every data file has a reference */
	const char *kinds[] = { "htr", "bvh", "trc", "c3d" };
	int data_files = 0;
	for (int k = 0; k < 4; k++) {
		char dir[1100];
		snprintf(dir, sizeof(dir), "%s/%s", data, kinds[k]);
		DIR *dd = opendir(dir);
		if (!dd)
			continue;
		while ((e = readdir(dd)))
			if (e->d_name[0] != '.')
				data_files++;
		closedir(dd);
	}
	fprintf(stderr, "%d of %d data files checked against references\n", files_checked,
		data_files);
	CHECK(files_checked > 0 && files_checked == data_files,
	      "every data file has a reference and loads (%d of %d)", files_checked, data_files);
	return test_done("test_real");
}
