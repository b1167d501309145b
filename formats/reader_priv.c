/* formats/reader_priv.c — the helpers every back-end calls while it opens a file (reader_priv.h):
 * the name and parent tables, units, and the duplicate-name check. The bottom of formats/'
 * readers: reader.c dispatches down to the back-ends, the back-ends call down into this file,
 * nothing here calls back up.
 */
#include "formats/reader_priv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/textio.h"

int fmt_reader_alloc_markers(fmt_reader *r, size_t n, int with_parents, fmt_error *err)
{
	if (n > FMT_MAX_MARKERS) {
		fmt_err_set(err, "%s: %zu markers is more than the limit of %d", r->path, n,
			    FMT_MAX_MARKERS);
		return -E2BIG;
	}
	r->names = calloc(n ? n : 1, sizeof(*r->names));
	if (!r->names)
		goto nomem;
	r->info.n_markers = n;
	if (with_parents) {
		r->parents = malloc((n ? n : 1) * sizeof(*r->parents));
		if (!r->parents)
			goto nomem;
		for (size_t i = 0; i < n; i++)
			r->parents[i] = -1;
	}
	return 0;
nomem:
	fmt_err_set(err, "%s: out of memory for %zu markers", r->path, n);
	return -ENOMEM;
}

int fmt_reader_set_name(fmt_reader *r, size_t i, const char *s, size_t len, fmt_error *err)
{
	char *c = strndup(s, len);
	if (!c) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	free(r->names[i]);
	r->names[i] = c;
	return 0;
}

void fmt_reader_set_units(fmt_reader *r, const char *units)
{
	snprintf(r->units, sizeof(r->units), "%s", units);
}

double fmt_units_scale(const char *units)
{
	if (strcasecmp(units, "mm") == 0)
		return 1.0;
	if (strcasecmp(units, "cm") == 0)
		return 10.0;
	if (strcasecmp(units, "m") == 0)
		return 1000.0;
	return 0.0;
}

double fmt_units_mm(const char *units)
{
	if (units && strcasecmp(units, "in") == 0)
		return 25.4;
	return units ? fmt_units_scale(units) : 0.0;
}

int fmt_units_check(const fmt_info *in, const double *pos, char *msg, size_t msgsz)
{
	if (msgsz)
		msg[0] = '\0';
	if (!in || !pos || !in->units_assumed)
		return 0;
	double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
	size_t seen = 0;
	for (size_t m = 0; m < in->n_markers; m++) {
		const double *p = pos + 3 * m;
		if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
			continue;
		seen++;
		for (int a = 0; a < 3; a++) {
			lo[a] = fmin(lo[a], p[a]);
			hi[a] = fmax(hi[a], p[a]);
		}
	}
	if (seen < 2)
		return 0;
	double side = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2])) / 1000.0; /* m */
	if (in->parents && (side < 1.2 || side > 2.2)) {
		snprintf(msg, msgsz, "units not declared, assumed %s: the skeleton is %.3g m tall in %s "
			 "(expected 1.2..2.2 m); give --units if the file is in another unit",
			 in->units, side, in->units);
		return 1;
	}
	if (side > 20.0) {
		snprintf(msg, msgsz, "units not declared, assumed %s: the markers spread over %.3g m "
			 "in %s (more than 20 m); give --units if the file is in another unit",
			 in->units, side, in->units);
		return 1;
	}
	return 0;
}

static int cmp_name_idx(const void *a, const void *b, void *names)
{
	char *const *n = names;
	size_t i = *(const size_t *)a, j = *(const size_t *)b;
	int c = strcmp(n[i], n[j]);
	return c ? c : (i > j) - (i < j);
}

int fmt_reader_find_duplicate(const fmt_reader *r, size_t *first, size_t *second)
{
	size_t n = r->info.n_markers;
	if (n < 2)
		return 0;
	size_t *idx = malloc(n * sizeof(*idx));
	if (!idx)
		return -ENOMEM;
	for (size_t i = 0; i < n; i++)
		idx[i] = i;
	qsort_r(idx, n, sizeof(*idx), cmp_name_idx, r->names);
	int rc = 0;
	for (size_t i = 1; i < n; i++) {
		if (strcmp(r->names[idx[i - 1]], r->names[idx[i]]) == 0) {
			*first = idx[i - 1];
			*second = idx[i];
			rc = -EEXIST;
			break;
		}
	}
	free(idx);
	return rc;
}
