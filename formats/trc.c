/* formats/trc.c — Motion Analysis TRC (Track Row Column) marker file reader.
 * Header lines 1-5: PathFileType; key row and value row (DataRate, NumFrames, NumMarkers,
 * Units matched by name); marker names on line 4 every third column from the third; X1 Y1 Z1
 * on line 5. Data rows (blank lines skipped): Frame#, Time, x y z per marker, tab-separated;
 * padded cells, trailing tabs, empty = missing, a short row leaves its last markers missing.
 * Positions are scaled from Units (mm, cm, m) to mm. The header is read with fmt_text, the rows
 * through a pread cursor with a large buffer (no stdio per line); a cell the fast parser takes
 * whole, up to its tab or the line's end, is not searched for its end first. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "num/fastfloat.h"
#include "formats/reader_priv.h"
#include "formats/textio.h"

/* Read-ahead of the data cursor: large reads keep the system-call cost per byte low. */
#define TRC_READ_AHEAD ((size_t)256 << 10)

typedef struct trc_state {
	fmt_text tx;            /* the header, lines 1-5 (closed once they are parsed) */
	int fd;                 /* the data rows, read through cur; -1 when not open */
	fmt_cursor cur;         /* data lines */
	double scale;           /* mm per unit */
	uint64_t n_frames;      /* NumFrames */
	uint64_t frame;         /* rows returned */
} trc_state;

/* Split line in place at tabs; returns the number of fields (all of them counted, at most
 * max stored in f). */
static size_t split_tabs(char *line, char **f, size_t max)
{
	size_t n = 0;
	char *s = line;
	for (;;) {
		char *e = strchr(s, '\t');
		if (n < max)
			f[n] = s;
		n++;
		if (!e)
			break;
		*e = '\0';
		s = e + 1;
	}
	return n;
}

static char *trim(char *s)
{
	while (*s == ' ')
		s++;
	size_t n = strlen(s);
	while (n && (s[n - 1] == ' ' || s[n - 1] == '\r'))
		s[--n] = '\0';
	return s;
}

static int need_line(fmt_reader *r, trc_state *st, const char *what, fmt_error *err)
{
	int rc = fmt_text_next(&st->tx, err);
	if (rc < 0)
		return rc;
	if (rc == 0) {
		fmt_err_set(err, "%s:%llu: the file ends before %s", r->path,
			    (unsigned long long)st->tx.lineno + 1, what);
		return -EINVAL;
	}
	return 0;
}

enum { K_RATE, K_FRAMES, K_MARKERS, K_UNITS, NKEYS };
static const char *const KEYS[NKEYS] = { "DataRate", "NumFrames", "NumMarkers", "Units" };

static int trc_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	trc_state *st = calloc(1, sizeof(*st));
	char **f = NULL;
	if (!st) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	r->state = st;
	st->fd = -1;
	int rc = fmt_text_open(&st->tx, r->path, err);
	if (rc < 0)
		return rc;
	if ((rc = need_line(r, st, "the PathFileType line", err)) < 0)
		return rc;
	char *l1 = st->tx.line;
	if ((unsigned char)l1[0] == 0xef && (unsigned char)l1[1] == 0xbb)
		l1 += 3;
	if (strncasecmp(l1, "PathFileType", 12) != 0) {
		fmt_err_set(err, "%s:1: expected 'PathFileType' (TRC header line 1)", r->path);
		return -EINVAL;
	}
	/* Lines 2 and 3: keys and values, matched by name. */
	if ((rc = need_line(r, st, "the header keys (line 2)", err)) < 0)
		return rc;
	enum { MAXK = 64 };
	char *kf[MAXK], *vf[MAXK];
	char *keys = strdup(st->tx.line);
	if (!keys) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	size_t nk = split_tabs(keys, kf, MAXK);
	if ((rc = need_line(r, st, "the header values (line 3)", err)) < 0) {
		free(keys);
		return rc;
	}
	size_t nv = split_tabs(st->tx.line, vf, MAXK);
	const char *val[NKEYS] = { NULL };
	for (size_t i = 0; i < nk && i < MAXK; i++)
		for (int k = 0; k < NKEYS; k++)
			if (strcasecmp(trim(kf[i]), KEYS[k]) == 0 && i < nv && i < MAXK)
				val[k] = trim(vf[i]);
	for (int k = 0; k < NKEYS; k++) {
		if (!val[k] || !*val[k]) {
			fmt_err_set(err, "%s:3: no value for '%s'", r->path, KEYS[k]);
			free(keys);
			return -EINVAL;
		}
	}
	double rate, frames, markers;
	char ex[64];
	if (fmt_parse_number(val[K_RATE], &rate) < 0 || !(rate > 0)) {
		fmt_err_set(err, "%s:3: DataRate '%s' is not a positive number", r->path,
			    fmt_excerpt(ex, 40, val[K_RATE], strlen(val[K_RATE])));
		rc = -EINVAL;
	} else if (fmt_parse_number(val[K_FRAMES], &frames) < 0 || frames != floor(frames) ||
		   frames < 1 || frames > (double)FMT_MAX_FRAMES) {
		fmt_err_set(err, "%s:3: NumFrames '%s' is not a count in 1..%llu", r->path,
			    fmt_excerpt(ex, 40, val[K_FRAMES], strlen(val[K_FRAMES])),
			    (unsigned long long)FMT_MAX_FRAMES);
		rc = -EINVAL;
	} else if (fmt_parse_number(val[K_MARKERS], &markers) < 0 || markers != floor(markers) ||
		   markers < 1 || markers > FMT_MAX_MARKERS) {
		fmt_err_set(err, "%s:3: NumMarkers '%s' is not a count in 1..%d", r->path,
			    fmt_excerpt(ex, 40, val[K_MARKERS], strlen(val[K_MARKERS])),
			    FMT_MAX_MARKERS);
		rc = -EINVAL;
	} else if (!(st->scale = fmt_units_scale(val[K_UNITS]))) {
		fmt_err_set(err, "%s:3: Units '%s': expected mm, cm or m", r->path,
			    fmt_excerpt(ex, 40, val[K_UNITS], strlen(val[K_UNITS])));
		rc = -EINVAL;
	}
	if (rc == 0)
		fmt_reader_set_units(r, val[K_UNITS]);
	free(keys);
	if (rc < 0)
		return rc;
	r->info.rate = rate;
	st->n_frames = (uint64_t)frames;
	r->info.n_frames = st->n_frames;
	size_t nm = (size_t)markers;

	/* Line 4: Frame# Time name (blank blank) name ... */
	if ((rc = need_line(r, st, "the marker names (line 4)", err)) < 0)
		return rc;
	size_t want = 2 + 3 * nm;
	f = malloc(want * sizeof(*f));
	if (!f || (rc = fmt_reader_alloc_markers(r, nm, 0, err)) < 0) {
		if (!f)
			fmt_err_set(err, "%s: out of memory", r->path);
		free(f);
		return f ? rc : -ENOMEM;
	}
	size_t n = split_tabs(st->tx.line, f, want);
	for (size_t m = 0; m < nm; m++) {
		size_t c = 2 + 3 * m;
		char *name = c < n && c < want ? trim(f[c]) : NULL;
		if (!name || !*name) {
			fmt_err_set(err, "%s:4: column %zu: no name for marker %zu of %zu (NumMarkers)",
				    r->path, c + 1, m + 1, nm);
			free(f);
			return -EINVAL;
		}
		if ((rc = fmt_reader_set_name(r, m, name, strlen(name), err)) < 0) {
			free(f);
			return rc;
		}
	}
	free(f);
	size_t a, b;
	if ((rc = fmt_reader_find_duplicate(r, &a, &b)) < 0) {
		if (rc == -ENOMEM)
			fmt_err_set(err, "%s:4: out of memory", r->path);
		else
			fmt_err_set(err, "%s:4: column %zu: marker '%s' appears twice (first at column "
				    "%zu)", r->path, 3 + 3 * b, r->names[b], 3 + 3 * a);
		return rc == -EEXIST ? -EINVAL : rc;
	}
	/* Line 5: X1 Y1 Z1 ... (not needed: the column order is fixed). */
	if ((rc = need_line(r, st, "the coordinate labels (line 5)", err)) < 0)
		return rc;
	(void)opt;
	return fmt_text_to_cursor(&st->tx, &st->fd, &st->cur, TRC_READ_AHEAD, NULL, NULL, err);
}

/* Parse the cell at s (NUL-terminated line, readable up to limit) into *v: 0 for a number, 1
 * for missing, negative for not a number; *next = the start of the next cell or NULL after the
 * last one, *len = the cell's length. A cell the fast parser takes whole (ending at a tab or the
 * line's end) needs no search for its end. */
static inline int cell(const char *s, const char *limit, double *v, const char **next,
		       size_t *len)
{
	size_t k = num_fastfloat_prefix(s, limit, v);
	if (k && (s[k] == '\t' || s[k] == '\0')) {
		*next = s[k] ? s + k + 1 : NULL;
		*len = k;
		return 0;
	}
	const char *e = strchr(s, '\t');
	*len = e ? (size_t)(e - s) : strlen(s);
	*next = e ? e + 1 : NULL;
	return fmt_parse_cell(s, *len, v);
}

static int trc_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	trc_state *st = r->state;
	if (st->frame >= st->n_frames)
		return 0; /* rows beyond NumFrames are ignored */
	int rc;
	char *line;
	do {
		rc = fmt_cursor_next(&st->cur, &line, r->path, err);
		if (rc < 0)
			return rc;
		if (rc == 0) {
			fmt_err_set(err, "%s:%llu: the file ends after %llu frames; NumFrames says %llu",
				    r->path, (unsigned long long)st->cur.lineno,
				    (unsigned long long)st->frame, (unsigned long long)st->n_frames);
			return -EINVAL;
		}
	} while (strspn(line, " \t") == st->cur.line_len);
	size_t nm = r->info.n_markers;
	uint64_t ln = st->cur.lineno;
	const char *s = line, *limit = fmt_cursor_limit(&st->cur);
	char ex[64];
	/* field 0: frame number (ignored); field 1: time */
	const char *e = strchr(s, '\t');
	if (!e) {
		fmt_err_set(err, "%s:%llu: expected tab-separated Frame# and Time", r->path,
			    (unsigned long long)ln);
		return -EINVAL;
	}
	s = e + 1;
	double tt;
	size_t len;
	const char *next;
	int c = cell(s, limit, &tt, &next, &len);
	if (c < 0) {
		fmt_err_set(err, "%s:%llu: column 2 (Time): not a number: '%s'", r->path,
			    (unsigned long long)ln, fmt_excerpt(ex, 40, s, len));
		return -EINVAL;
	}
	if (c == 0)
		*t = tt; /* else: keep index / rate */
	s = next;
	double scale = st->scale;
	for (size_t m = 0; m < nm; m++) {
		int missing = 0;
		for (int a = 0; a < 3; a++) {
			double v = NAN;
			if (s) {
				c = cell(s, limit, &v, &next, &len);
				if (c < 0) {
					fmt_err_set(err, "%s:%llu: column %zu (%s %c): not a number: '%s'",
						    r->path, (unsigned long long)ln,
						    3 + 3 * m + (size_t)a, r->names[m], 'X' + a,
						    fmt_excerpt(ex, 40, s, len));
					return -EINVAL;
				}
				s = next;
			} else {
				c = 1;
			}
			missing |= c;
			pos[3 * m + (size_t)a] = v * scale;
		}
		if (missing)
			pos[3 * m] = pos[3 * m + 1] = pos[3 * m + 2] = NAN;
	}
	/* trailing empty cells (tabs) are fine; more values are not */
	for (; s; s = e ? e + 1 : NULL) {
		e = strchr(s, '\t');
		len = e ? (size_t)(e - s) : strlen(s);
		if (strspn(s, " ") < len) {
			fmt_err_set(err, "%s:%llu: more than %zu columns (2 + 3 x NumMarkers %zu)",
				    r->path, (unsigned long long)ln, 2 + 3 * nm, nm);
			return -EINVAL;
		}
	}
	st->frame++;
	return 1;
}

static void trc_close(fmt_reader *r)
{
	trc_state *st = r->state;
	if (!st)
		return;
	fmt_text_close(&st->tx);
	fmt_cursor_free(&st->cur);
	if (st->fd >= 0)
		close(st->fd);
	free(st);
	r->state = NULL;
}

const fmt_backend fmt_trc_backend = {
	.format = FMT_TRC,
	.open = trc_open,
	.next = trc_next,
	.close = trc_close,
};
