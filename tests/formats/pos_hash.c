/* tests/formats/pos_hash.c — a fingerprint of what the position readers give, to show that a
 * refactoring of a reader changes no bit: for each FILE, one line
 *   "<fnv1a-64 hex> <frames> <FILE>"  over the format, marker count, rate, frame count, units,
 *                                     names, parents, and every frame's time and positions
 *                                     (their bytes)
 *   "ERR <frames> <error message>"    when open or a later next() fails
 * Run it from two builds over the same files and diff the outputs (no output file of its own).
 * Not a test: the files it is meant for (../shared/data, tests/formats/bad) are listed by the
 * caller: every file of ../shared/data/{htr,bvh,trc,c3d,xdf} and of tests/formats/{bad,grammar,
 * c3d,xdf}, for instance.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/reader.h"

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
	const unsigned char *b = p;
	for (size_t i = 0; i < n; i++) {
		h ^= b[i];
		h *= 0x100000001b3ULL;
	}
	return h;
}

static void one(const char *path)
{
	fmt_error err = { "" };
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	unsigned long long frames = 0;
	if (!r) {
		printf("ERR %llu %s\n", frames, err.msg);
		return;
	}
	const fmt_info *in = fmt_reader_info(r);
	uint64_t h = 0xcbf29ce484222325ULL;
	int f = (int)in->format;
	h = fnv(h, &f, sizeof f);
	h = fnv(h, &in->n_markers, sizeof in->n_markers);
	h = fnv(h, &in->rate, sizeof in->rate);
	h = fnv(h, &in->n_frames, sizeof in->n_frames);
	h = fnv(h, in->units ? in->units : "", in->units ? strlen(in->units) + 1 : 1);
	h = fnv(h, &in->units_assumed, sizeof in->units_assumed);
	for (size_t i = 0; i < in->n_markers; i++) {
		h = fnv(h, in->names[i], strlen(in->names[i]) + 1);
		int p = in->parents ? in->parents[i] : -2;
		h = fnv(h, &p, sizeof p);
	}
	double *pos = malloc((3 * in->n_markers + 1) * sizeof(double)), t;
	int rc;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) > 0) {
		h = fnv(h, &t, sizeof t);
		h = fnv(h, pos, 3 * in->n_markers * sizeof(double));
		frames++;
	}
	if (rc < 0)
		printf("ERR %llu %s\n", frames, err.msg);
	else
		printf("%016llx %llu %s\n", (unsigned long long)h, frames, path);
	free(pos);
	fmt_reader_destroy(&r);
}

int main(int argc, char **argv)
{
	for (int i = 1; i < argc; i++)
		one(argv[i]);
	return 0;
}
