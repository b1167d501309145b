/* formats/csv.c — marker CSV reader: header "time,<m>_x,<m>_y,<m>_z,...", one row per frame.
 * Open makes one pass over the time column only (count rows, check that time increases
 * strictly, find the span for the rate (rows-1)/(t_last-t_first)); frames are then streamed
 * row by row from the remembered data offset, so memory does not depend on the file length.
 * Empty cells and "NaN" are missing; a triple with any missing coordinate is a missing marker.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/reader_priv.h"
#include "formats/textio.h"

typedef struct csv_state {
	fmt_text tx;            /* the open file */
	size_t ncols;           /* 1 + 3 * n_markers */
	off_t data_off;         /* offset of the first line after the header */
	uint64_t data_line;     /* number of the header line (the next line is data_line + 1) */
	double t_prev;          /* time of the previous row returned by next() */
	int have_prev;          /* t_prev is valid */
} csv_state;

static const char AXES[3] = { 'x', 'y', 'z' };

static int blank_line(const char *s)
{
	for (; *s; s++)
		if (*s != ' ' && *s != '\t')
			return 0;
	return 1;
}

/* Trim blanks of s[0..*n) in place (moves the start). */
static const char *trim(const char *s, size_t *n)
{
	while (*n && (*s == ' ' || *s == '\t')) {
		s++;
		(*n)--;
	}
	while (*n && (s[*n - 1] == ' ' || s[*n - 1] == '\t'))
		(*n)--;
	return s;
}

/* Find the i-th comma-separated field of the header: all columns are kept as (start, len). */
typedef struct field {
	const char *s;
	size_t n;
} field;

static int parse_header(fmt_reader *r, csv_state *st, fmt_error *err)
{
	fmt_text *tx = &st->tx;
	int rc = fmt_text_next(tx, err);
	if (rc < 0)
		return rc;
	if (rc == 0) {
		fmt_err_set(err, "%s:1: empty file, expected the header 'time,<marker>_x,...'",
			    r->path);
		return -ENODATA;
	}
	char *line = tx->line;
	if ((unsigned char)line[0] == 0xef && (unsigned char)line[1] == 0xbb &&
	    (unsigned char)line[2] == 0xbf)
		line += 3;
	size_t ncols = 1;
	for (const char *c = line; (c = strchr(c, ',')); c++)
		ncols++;
	field *cols = malloc(ncols * sizeof(*cols));
	if (!cols) {
		fmt_err_set(err, "%s:1: out of memory", r->path);
		return -ENOMEM;
	}
	const char *s = line;
	for (size_t i = 0; i < ncols; i++) {
		const char *e = strchr(s, ',');
		size_t n = e ? (size_t)(e - s) : strlen(s);
		cols[i].n = n;
		cols[i].s = trim(s, &cols[i].n);
		s = e ? e + 1 : s + n;
	}
	char ex[80], ex2[80];
	rc = -EINVAL;
	if (cols[0].n != 4 || strncasecmp(cols[0].s, "time", 4) != 0) {
		fmt_err_set(err, "%s:1: column 1 '%s': the first column must be 'time'", r->path,
			    fmt_excerpt(ex, 60, cols[0].s, cols[0].n));
		goto out;
	}
	if (ncols == 1) {
		fmt_err_set(err, "%s:1: no marker columns after 'time'", r->path);
		goto out;
	}
	size_t nm = (ncols - 1) / 3 + ((ncols - 1) % 3 != 0);
	if ((rc = fmt_reader_alloc_markers(r, nm, 0, err)) < 0)
		goto out;
	rc = -EINVAL;
	for (size_t m = 0; m < nm; m++) {
		const field *fx = &cols[1 + 3 * m];
		size_t col = 2 + 3 * m; /* 1-based column number of fx */
		if (fx->n < 3 || fx->s[fx->n - 2] != '_' || fx->s[fx->n - 1] != 'x') {
			fmt_err_set(err, "%s:1: column %zu '%s': expected '<marker>_x'", r->path, col,
				    fmt_excerpt(ex, 60, fx->s, fx->n));
			goto out;
		}
		size_t base = fx->n - 2;
		for (int a = 1; a < 3; a++) {
			if (1 + 3 * m + (size_t)a >= ncols) {
				fmt_err_set(err, "%s:1: column %zu '%s': marker '%s' has no '_%c' column",
					    r->path, col, fmt_excerpt(ex, 60, fx->s, fx->n),
					    fmt_excerpt(ex2, 60, fx->s, base), AXES[a]);
				goto out;
			}
			const field *fa = &cols[1 + 3 * m + (size_t)a];
			if (fa->n != fx->n || memcmp(fa->s, fx->s, base) != 0 ||
			    fa->s[base] != '_' || fa->s[base + 1] != AXES[a]) {
				fmt_err_set(err, "%s:1: column %zu '%s': expected '%s_%c'", r->path,
					    col + (size_t)a, fmt_excerpt(ex, 60, fa->s, fa->n),
					    fmt_excerpt(ex2, 60, fx->s, base), AXES[a]);
				goto out;
			}
		}
		if ((rc = fmt_reader_set_name(r, m, fx->s, base, err)) < 0)
			goto out;
		rc = -EINVAL;
	}
	size_t a, b;
	if ((rc = fmt_reader_find_duplicate(r, &a, &b)) < 0) {
		if (rc == -ENOMEM)
			fmt_err_set(err, "%s:1: out of memory", r->path);
		else
			fmt_err_set(err, "%s:1: column %zu '%s_x': marker '%s' appears twice (first at "
				    "column %zu)", r->path, 2 + 3 * b, r->names[b], r->names[b],
				    2 + 3 * a);
		rc = rc == -EEXIST ? -EINVAL : rc;
		goto out;
	}
	st->ncols = ncols;
	rc = 0;
out:
	free(cols);
	return rc;
}

/* Parse the time cell (text up to the first comma) of the current line. */
static int parse_time(fmt_reader *r, const fmt_text *tx, double *t, fmt_error *err)
{
	const char *e = strchr(tx->line, ',');
	size_t n = e ? (size_t)(e - tx->line) : tx->len;
	char ex[80];
	int rc = fmt_parse_cell(tx->line, n, t);
	if (rc == 0)
		return 0;
	if (rc == 1)
		fmt_err_set(err, "%s:%llu: column 'time': missing time", r->path,
			    (unsigned long long)tx->lineno);
	else
		fmt_err_set(err, "%s:%llu: column 'time': not a number: '%s'", r->path,
			    (unsigned long long)tx->lineno, fmt_excerpt(ex, 40, tx->line, n));
	return -EINVAL;
}

static int check_increasing(fmt_reader *r, const fmt_text *tx, double prev, double t,
			    fmt_error *err)
{
	if (t > prev)
		return 0;
	fmt_err_set(err, "%s:%llu: column 'time': %.17g is not after the previous row's %.17g "
		    "(time must increase strictly)", r->path, (unsigned long long)tx->lineno, t,
		    prev);
	return -EINVAL;
}

static void csv_close(fmt_reader *r)
{
	csv_state *st = r->state;
	if (!st)
		return;
	fmt_text_close(&st->tx);
	free(st);
	r->state = NULL;
}

static int csv_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	csv_state *st = calloc(1, sizeof(*st));
	if (!st) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	r->state = st;
	int rc = fmt_text_open(&st->tx, r->path, err);
	if (rc < 0)
		return rc;
	if ((rc = parse_header(r, st, err)) < 0)
		return rc;
	st->data_off = fmt_text_tell(&st->tx);
	st->data_line = st->tx.lineno;
	if (st->data_off < 0) {
		fmt_err_set(err, "%s: cannot tell the file position (not a regular file?)", r->path);
		return -ESPIPE;
	}
	/* First pass: time column only. */
	uint64_t rows = 0;
	double t0 = 0, t = 0, prev = 0;
	while ((rc = fmt_text_next(&st->tx, err)) > 0) {
		if (blank_line(st->tx.line))
			continue;
		if ((rc = parse_time(r, &st->tx, &t, err)) < 0)
			return rc;
		if (rows == 0)
			t0 = t;
		else if ((rc = check_increasing(r, &st->tx, prev, t, err)) < 0)
			return rc;
		prev = t;
		rows++;
	}
	if (rc < 0)
		return rc;
	if (rows < 2) {
		fmt_err_set(err, "%s:%llu: %llu data row%s; at least 2 are needed", r->path,
			    (unsigned long long)st->tx.lineno, (unsigned long long)rows,
			    rows == 1 ? "" : "s");
		return -ENODATA;
	}
	r->info.n_frames = rows;
	r->info.rate = opt->rate > 0 ? opt->rate : (double)(rows - 1) / (prev - t0);
	if (!(opt->rate > 0)) {
		/* A derived rate carries the time column's rounding (120.00000000000001 for times
		 * written as i/120): keep 12 significant digits, as a person would read it. */
		char b[32];
		snprintf(b, sizeof(b), "%.12g", r->info.rate);
		r->info.rate = strtod(b, NULL);
	}
	fmt_reader_set_units(r, "mm");
	return fmt_text_seek(&st->tx, st->data_off, st->data_line, err);
}

static int csv_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	csv_state *st = r->state;
	fmt_text *tx = &st->tx;
	int rc;
	do {
		rc = fmt_text_next(tx, err);
		if (rc <= 0)
			return rc;
	} while (blank_line(tx->line));

	size_t ncols = 1;
	for (const char *c = tx->line; (c = strchr(c, ',')); c++)
		ncols++;
	if (ncols != st->ncols) {
		fmt_err_set(err, "%s:%llu: %zu columns, the header has %zu", r->path,
			    (unsigned long long)tx->lineno, ncols, st->ncols);
		return -EINVAL;
	}
	double tt;
	if ((rc = parse_time(r, tx, &tt, err)) < 0)
		return rc;
	if (st->have_prev && (rc = check_increasing(r, tx, st->t_prev, tt, err)) < 0)
		return rc;
	st->t_prev = tt;
	st->have_prev = 1;
	*t = tt;

	const char *s = strchr(tx->line, ',') + 1;
	size_t nm = r->info.n_markers;
	for (size_t m = 0; m < nm; m++) {
		int missing = 0;
		for (int a = 0; a < 3; a++) {
			const char *e = strchr(s, ',');
			size_t n = e ? (size_t)(e - s) : strlen(s);
			double v;
			int c = fmt_parse_cell(s, n, &v);
			if (c < 0) {
				char ex[80];
				fmt_err_set(err, "%s:%llu: column '%s_%c': %s: '%s'", r->path,
					    (unsigned long long)tx->lineno, r->names[m], AXES[a],
					    c == -ERANGE ? "number out of range" : "not a number",
					    fmt_excerpt(ex, 40, s, n));
				return -EINVAL;
			}
			missing |= c;
			pos[3 * m + (size_t)a] = v;
			s = e ? e + 1 : s + n;
		}
		if (missing)
			pos[3 * m] = pos[3 * m + 1] = pos[3 * m + 2] = NAN;
	}
	return 1;
}

const fmt_backend fmt_csv_backend = {
	.format = FMT_CSV,
	.open = csv_open,
	.next = csv_next,
	.close = csv_close,
};
