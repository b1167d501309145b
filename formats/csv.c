/* formats/csv.c — marker CSV reader: header "time,<m>_x,<m>_y,<m>_z,...", one row per frame.
 * Open makes one pass over the time column only (count rows, check that time increases
 * strictly, find the span for the rate (rows-1)/(t_last-t_first)); frames are then streamed
 * row by row from the remembered data offset, so memory does not depend on the file length.
 * Both passes read through one pread cursor with a large buffer, and a row is tokenized in one
 * pass: each cell is parsed where it starts and must end at a comma or the end of the line; only
 * a cell the fast parser declines (blanks, empty, NaN, long or odd numbers) is cut out and given
 * to the general cell parser. Empty cells and "NaN" are missing; a triple with any missing
 * coordinate is a missing marker.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "num/fastfloat.h"
#include "formats/reader_priv.h"
#include "formats/textio.h"

/* Read-ahead of the data cursor: large reads keep the system-call cost per byte low. */
#define CSV_READ_AHEAD ((size_t)256 << 10)

typedef struct csv_state {
	fmt_text tx;            /* the header (closed once it is parsed) */
	int fd;                 /* the data rows, read through cur; -1 when not open */
	fmt_cursor cur;         /* data lines */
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

/* Parse the time cell (text up to the first comma) of line[0..len) (NUL-terminated, readable up
 * to limit); *next = the byte after the cell (its comma or the line's end). */
static int parse_time(fmt_reader *r, const char *line, size_t len, const char *limit,
		      uint64_t lineno, double *t, const char **next, fmt_error *err)
{
	size_t k = num_fastfloat_prefix(line, limit, t);
	if (k && (k == len || line[k] == ',')) {
		*next = line + k;
		return 0;
	}
	const char *e = memchr(line, ',', len);
	size_t n = e ? (size_t)(e - line) : len;
	*next = line + n;
	char ex[80];
	int rc = fmt_parse_cell(line, n, t);
	if (rc == 0)
		return 0;
	if (rc == 1)
		fmt_err_set(err, "%s:%llu: column 'time': missing time", r->path,
			    (unsigned long long)lineno);
	else
		fmt_err_set(err, "%s:%llu: column 'time': not a number: '%s'", r->path,
			    (unsigned long long)lineno, fmt_excerpt(ex, 40, line, n));
	return -EINVAL;
}

static int check_increasing(fmt_reader *r, uint64_t lineno, double prev, double t,
			    fmt_error *err)
{
	if (t > prev)
		return 0;
	fmt_err_set(err, "%s:%llu: column 'time': %.17g is not after the previous row's %.17g "
		    "(time must increase strictly)", r->path, (unsigned long long)lineno, t, prev);
	return -EINVAL;
}

/* Number of comma-separated columns of line[0..len). */
static size_t row_columns(const char *line, size_t len)
{
	size_t ncols = 1;
	for (const char *c = line, *end = line + len; (c = memchr(c, ',', (size_t)(end - c)));
	     c++)
		ncols++;
	return ncols;
}

static int columns_error(fmt_reader *r, const csv_state *st, size_t ncols, uint64_t lineno,
			 fmt_error *err)
{
	fmt_err_set(err, "%s:%llu: %zu columns, the header has %zu", r->path,
		    (unsigned long long)lineno, ncols, st->ncols);
	return -EINVAL;
}

static void csv_close(fmt_reader *r)
{
	csv_state *st = r->state;
	if (!st)
		return;
	fmt_text_close(&st->tx);
	fmt_cursor_free(&st->cur);
	if (st->fd >= 0)
		close(st->fd);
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
	st->fd = -1;
	int rc = fmt_text_open(&st->tx, r->path, err);
	if (rc < 0)
		return rc;
	if ((rc = parse_header(r, st, err)) < 0)
		return rc;
	if ((rc = fmt_text_to_cursor(&st->tx, &st->fd, &st->cur, CSV_READ_AHEAD, &st->data_off,
				     &st->data_line, err)) < 0)
		return rc;
	/* First pass: time column only. */
	uint64_t rows = 0;
	double t0 = 0, t = 0, prev = 0;
	char *line;
	const char *next;
	while ((rc = fmt_cursor_next(&st->cur, &line, r->path, err)) > 0) {
		if (blank_line(line))
			continue;
		if ((rc = parse_time(r, line, st->cur.line_len, fmt_cursor_limit(&st->cur),
				      st->cur.lineno, &t, &next, err)) < 0)
			return rc;
		if (rows == 0)
			t0 = t;
		else if ((rc = check_increasing(r, st->cur.lineno, prev, t, err)) < 0)
			return rc;
		prev = t;
		rows++;
	}
	if (rc < 0)
		return rc;
	if (rows < 2) {
		fmt_err_set(err, "%s:%llu: %llu data row%s; at least 2 are needed", r->path,
			    (unsigned long long)st->cur.lineno, (unsigned long long)rows,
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
	fmt_cursor_seek(&st->cur, st->data_off, st->data_line);
	return 0;
}

static int csv_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	csv_state *st = r->state;
	char *line;
	int rc;
	do {
		rc = fmt_cursor_next(&st->cur, &line, r->path, err);
		if (rc <= 0)
			return rc;
	} while (blank_line(line));
	size_t len = st->cur.line_len;
	uint64_t ln = st->cur.lineno;
	const char *end = line + len, *limit = fmt_cursor_limit(&st->cur), *s;
	double tt;
	if ((rc = parse_time(r, line, len, limit, ln, &tt, &s, err)) < 0 ||
	    (st->have_prev && (rc = check_increasing(r, ln, st->t_prev, tt, err)) < 0)) {
		/* a row with the wrong number of columns is reported as that first */
		size_t nc = row_columns(line, len);
		return nc != st->ncols ? columns_error(r, st, nc, ln, err) : rc;
	}
	s++; /* past the time cell's comma (or past the end: no marker cells) */
	size_t nm = r->info.n_markers;
	for (size_t m = 0; m < nm; m++) {
		int missing = 0;
		for (int a = 0; a < 3; a++) {
			if (s > end) /* fewer cells than the header has columns */
				return columns_error(r, st, row_columns(line, len), ln, err);
			double v;
			size_t k = num_fastfloat_prefix(s, limit, &v);
			const char *e = s + k;
			if (!k || (e != end && *e != ',')) {
				e = memchr(s, ',', (size_t)(end - s));
				if (!e)
					e = end;
				size_t n = (size_t)(e - s);
				int c = fmt_parse_cell(s, n, &v);
				if (c < 0) {
					size_t nc = row_columns(line, len);
					if (nc != st->ncols)
						return columns_error(r, st, nc, ln, err);
					char ex[80];
					fmt_err_set(err, "%s:%llu: column '%s_%c': %s: '%s'", r->path,
						    (unsigned long long)ln, r->names[m], AXES[a],
						    c == -ERANGE ? "number out of range" :
						    "not a number", fmt_excerpt(ex, 40, s, n));
					return -EINVAL;
				}
				missing |= c;
			}
			pos[3 * m + (size_t)a] = v;
			s = e + 1;
		}
		if (missing)
			pos[3 * m] = pos[3 * m + 1] = pos[3 * m + 2] = NAN;
	}
	if (s <= end) /* a comma after the last cell: more columns than the header */
		return columns_error(r, st, row_columns(line, len), ln, err);
	st->t_prev = tt;
	st->have_prev = 1;
	*t = tt;
	return 1;
}

const fmt_backend fmt_csv_backend = {
	.format = FMT_CSV,
	.open = csv_open,
	.next = csv_next,
	.close = csv_close,
};
