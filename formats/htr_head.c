/* formats/htr_head.c — the HTR/GTR grammar (formats/htr_head.h): the structure of the file as
 * written, for the position reader (htr.c) and the animation loader (anim_htr.c) alike. One pass
 * over the file through a pread cursor reads [Header] (case-insensitive keys, units, rotation
 * order, counts), [SegmentNames&Hierarchy] (GTR: none, every segment a root), [BasePosition], and
 * for each segment section its offset and row count; inside a section a row is counted from its
 * first byte alone (fmt_cursor_skip_rows); it stops at [EndOfFile] or EOF. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/htr_head.h"
#include "formats/kin.h"
#include "formats/reader_priv.h"

enum { SEC_NONE, SEC_HEADER, SEC_HIER, SEC_BASE, SEC_SEG, SEC_END };

static const char *const ROW_FIELDS[] = { "frame", "Tx", "Ty", "Tz", "Rx", "Ry", "Rz", "SF" };

/* The section that lists the segments, for messages. */
static const char *list_sec(const fmt_htr_head *h)
{
	return h->list_from_base ? "[BasePosition]" : "[SegmentNames&Hierarchy]";
}

static int cmp_idx(const void *a, const void *b, void *names)
{
	char *const *n = names;
	return strcmp(n[*(const size_t *)a], n[*(const size_t *)b]);
}

/* Segment index by name (exact, then case-insensitive), -1 if none. */
static long find_seg(const fmt_htr_head *h, const char *name)
{
	size_t lo = 0, hi = h->n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		int c = strcmp(h->names[h->sorted[mid]], name);
		if (c == 0)
			return (long)h->sorted[mid];
		if (c < 0)
			lo = mid + 1;
		else
			hi = mid;
	}
	for (size_t i = 0; i < h->n; i++)
		if (strcasecmp(h->names[i], name) == 0)
			return (long)i;
	return -1;
}

static int add_segment(fmt_htr_head *h, const char *name, const char *parent,
		       uint64_t line, fmt_error *err)
{
	if (h->n == h->cap) {
		size_t nc = h->cap ? 2 * h->cap : 64;
		if (nc > FMT_MAX_MARKERS) {
			if (h->n >= FMT_MAX_MARKERS) {
				fmt_err_set(err, "%s:%llu: more than %d segments", h->path,
					    (unsigned long long)line, FMT_MAX_MARKERS);
				return -E2BIG;
			}
			nc = FMT_MAX_MARKERS;
		}
		fmt_htr_hseg *ns = realloc(h->seg, nc * sizeof(*ns));
		if (!ns) {
			fmt_err_set(err, "%s: out of memory", h->path);
			return -ENOMEM;
		}
		h->seg = ns;
		h->cap = nc;
	}
	fmt_htr_hseg *s = &h->seg[h->n++];
	memset(s, 0, sizeof(*s));
	s->parent = -1;
	s->hier_line = line;
	s->name = strdup(name);
	s->parent_name = strdup(parent);
	if (!s->name || !s->parent_name) {
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	return 0;
}

/* After the hierarchy: the names into their table, sort for lookup, check duplicates, resolve
 * parents, detect cycles and compute a parents-first order. */
static int finish_hierarchy(fmt_htr_head *h, uint64_t line, fmt_error *err)
{
	if (h->n == 0) {
		fmt_err_set(err, "%s:%llu: %s lists no segments", h->path,
			    (unsigned long long)line, list_sec(h));
		return -EINVAL;
	}
	h->names = malloc(h->n * sizeof(*h->names));
	if (!h->names) {
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	for (size_t i = 0; i < h->n; i++) {
		h->names[i] = h->seg[i].name;
		h->seg[i].name = NULL;
	}
	h->sorted = malloc(h->n * sizeof(size_t));
	h->order = malloc(h->n * sizeof(size_t));
	unsigned char *mark = calloc(h->n, 1);
	size_t *stack = malloc(h->n * sizeof(size_t));
	int rc = -ENOMEM;
	if (!h->sorted || !h->order || !mark || !stack) {
		fmt_err_set(err, "%s: out of memory", h->path);
		goto out;
	}
	for (size_t i = 0; i < h->n; i++)
		h->sorted[i] = i;
	qsort_r(h->sorted, h->n, sizeof(size_t), cmp_idx, h->names);
	rc = -EINVAL;
	for (size_t i = 1; i < h->n; i++) {
		size_t a = h->sorted[i - 1], b = h->sorted[i];
		if (strcmp(h->names[a], h->names[b]) == 0) {
			size_t later = a > b ? a : b;
			fmt_err_set(err, "%s:%llu: segment '%s' is listed twice", h->path,
				    (unsigned long long)h->seg[later].hier_line, h->names[b]);
			goto out;
		}
	}
	/* After the duplicates: a name listed twice is the clearer message. */
	if (h->n_segments >= 0 && (unsigned long long)h->n_segments != h->n) {
		fmt_err_set(err, "%s:%llu: %s lists %zu segments, NumSegments is %lld", h->path,
			    (unsigned long long)line, list_sec(h), h->n, h->n_segments);
		goto out;
	}
	for (size_t i = 0; i < h->n; i++) {
		fmt_htr_hseg *s = &h->seg[i];
		if (strcasecmp(s->parent_name, "GLOBAL") == 0) {
			s->parent = -1;
		} else {
			long p = find_seg(h, s->parent_name);
			if (p < 0) {
				fmt_err_set(err, "%s:%llu: segment '%s': unknown parent '%s'",
					    h->path, (unsigned long long)s->hier_line,
					    h->names[i], s->parent_name);
				goto out;
			}
			s->parent = (int)p;
		}
		free(s->parent_name);
		s->parent_name = NULL;
	}
	/* mark: 0 = unvisited, 1 = on the chain being walked, 2 = placed in order. Walking up
	 * from each segment to a root or to an already placed segment visits each once. */
	size_t no = 0;
	for (size_t i = 0; i < h->n; i++) {
		size_t sp = 0, j = i;
		for (;;) {
			if (mark[j] == 2)
				break;
			if (mark[j] == 1) {
				fmt_err_set(err, "%s:%llu: segment '%s': the hierarchy has a cycle",
					    h->path, (unsigned long long)h->seg[j].hier_line,
					    h->names[j]);
				goto out;
			}
			mark[j] = 1;
			stack[sp++] = j;
			if (h->seg[j].parent < 0)
				break;
			j = (size_t)h->seg[j].parent;
		}
		while (sp) {
			size_t k = stack[--sp];
			mark[k] = 2;
			h->order[no++] = k;
		}
	}
	rc = 0;
out:
	free(mark);
	free(stack);
	return rc;
}

static int parse_count(const char *tok, unsigned long long max, unsigned long long *out)
{
	if (!tok || !*tok || *tok == '-' || *tok == '+')
		return -EINVAL;
	char *end;
	errno = 0;
	unsigned long long v = strtoull(tok, &end, 10);
	if (*end || errno == ERANGE)
		return *end ? -EINVAL : -ERANGE;
	if (v > max)
		return -ERANGE;
	*out = v;
	return 0;
}

/* A copy of a [Header] line (before its tokens are cut) for a caller that writes it back. */
static int keep_header_line(fmt_htr_head *h, const char *l)
{
	char *copy = strdup(l);
	char **nh = copy ? realloc(h->header, (h->n_header + 1) * sizeof(*nh)) : NULL;
	if (!nh) {
		free(copy);
		return -ENOMEM;
	}
	h->header = nh;
	h->header[h->n_header++] = copy;
	return 0;
}

static int header_line(fmt_htr_head *h, char *l, uint64_t line, fmt_error *err)
{
	char *p = l;
	char *key = fmt_next_token(&p);
	char *val = fmt_next_token(&p);
	unsigned long long u;
	double d;
	if (!val)
		val = "";
	if (fmt_streq_ci(key, "NumSegments")) {
		int rc = parse_count(val, FMT_MAX_MARKERS, &u);
		if (rc < 0 || u == 0) {
			fmt_err_set(err, "%s:%llu: NumSegments '%s' is not a count in 1..%d",
				    h->path, (unsigned long long)line, val, FMT_MAX_MARKERS);
			return -EINVAL;
		}
		h->n_segments = (long long)u;
	} else if (fmt_streq_ci(key, "NumFrames")) {
		int rc = parse_count(val, FMT_MAX_FRAMES, &u);
		if (rc < 0 || u == 0) {
			fmt_err_set(err, "%s:%llu: NumFrames '%s' is not a count in 1..%llu",
				    h->path, (unsigned long long)line, val,
				    (unsigned long long)FMT_MAX_FRAMES);
			return -EINVAL;
		}
		h->n_frames = u;
	} else if (fmt_streq_ci(key, "DataFrameRate")) {
		if (fmt_parse_number(val, &d) < 0 || !(d > 0)) {
			fmt_err_set(err, "%s:%llu: DataFrameRate '%s' is not a positive number",
				    h->path, (unsigned long long)line, val);
			return -EINVAL;
		}
		h->rate = d;
	} else if (fmt_streq_ci(key, "EulerRotationOrder")) {
		if (fmt_kin_order_check(val) < 0) {
			fmt_err_set(err, "%s:%llu: EulerRotationOrder '%s' is not a permutation of XYZ",
				    h->path, (unsigned long long)line, val);
			return -EINVAL;
		}
		for (int i = 0; i < 3; i++)
			h->euler[i] = (char)(val[i] & ~0x20);
		h->euler[3] = '\0';
	} else if (fmt_streq_ci(key, "CalibrationUnits")) {
		if (fmt_units_scale(val) == 0) {
			fmt_err_set(err, "%s:%llu: CalibrationUnits '%s': expected mm, cm or m",
				    h->path, (unsigned long long)line, val);
			return -EINVAL;
		}
		snprintf(h->units, sizeof(h->units), "%s", val);
	} else if (fmt_streq_ci(key, "RotationUnits")) {
		if (fmt_streq_ci(val, "Degrees")) {
			h->radians = 0;
		} else if (fmt_streq_ci(val, "Radians")) {
			h->radians = 1;
		} else {
			fmt_err_set(err, "%s:%llu: RotationUnits '%s': expected Degrees or Radians",
				    h->path, (unsigned long long)line, val);
			return -EINVAL;
		}
	} else if ((fmt_streq_ci(key, "FileType") && fmt_streq_ci(val, "GTR")) ||
		   (fmt_streq_ci(key, "DataType") && fmt_streq_ci(val, "GTRS"))) {
		h->gtr = 1;
	}
	/* Other FileType and DataType values, FileVersion, GlobalAxisofGravity, BoneLengthAxis,
	 * ScaleFactor and unknown keys do not change marker positions: ignored. */
	return 0;
}

static int hier_line(fmt_htr_head *h, char *l, uint64_t line, fmt_error *err)
{
	char *p = l;
	char *child = fmt_next_token(&p);
	char *parent = fmt_next_token(&p);
	char *extra = fmt_next_token(&p);
	if (!parent || extra) {
		fmt_err_set(err, "%s:%llu: [SegmentNames&Hierarchy]: expected 'name parent', got "
			    "%s values", h->path, (unsigned long long)line, parent ? "3+" : "1");
		return -EINVAL;
	}
	if (h->gtr && !fmt_streq_ci(parent, "GLOBAL")) {
		fmt_err_set(err, "%s:%llu: segment '%s': parent '%s' in a GTR file (GTR has no "
			    "hierarchy: every parent must be GLOBAL)", h->path,
			    (unsigned long long)line, child, parent);
		return -EINVAL;
	}
	return add_segment(h, child, parent, line, err);
}

/* Parse count numbers from tokens of p into v; names[] label them for errors. */
static int parse_numbers(const char *path, char **p, double *v, int count,
			 const char *const *names, const char *where, uint64_t line, fmt_error *err)
{
	for (int i = 0; i < count; i++) {
		char *tok = fmt_next_token(p);
		if (!tok) {
			fmt_err_set(err, "%s:%llu: %s: %d values, expected %d", path,
				    (unsigned long long)line, where, i, count);
			return -EINVAL;
		}
		if (fmt_parse_number(tok, &v[i]) < 0) {
			char ex[64];
			fmt_err_set(err, "%s:%llu: %s: %s: not a number: '%s'", path,
				    (unsigned long long)line, where, names[i],
				    fmt_excerpt(ex, 40, tok, strlen(tok)));
			return -EINVAL;
		}
	}
	return 0;
}

static int base_line(fmt_htr_head *h, char *l, uint64_t line, fmt_error *err)
{
	char *p = l;
	char *name = fmt_next_token(&p);
	if (h->list_from_base) {
		/* GTR: this row names a root segment (duplicates: finish_hierarchy). */
		int rc = add_segment(h, name, "GLOBAL", line, err);
		if (rc < 0)
			return rc;
	}
	long s = h->list_from_base ? (long)h->n - 1 : find_seg(h, name);
	if (s < 0) {
		fmt_err_set(err, "%s:%llu: [BasePosition]: unknown segment '%s'", h->path,
			    (unsigned long long)line, name);
		return -EINVAL;
	}
	fmt_htr_hseg *g = &h->seg[s];
	if (g->have_base) {
		fmt_err_set(err, "%s:%llu: [BasePosition]: segment '%s' given twice", h->path,
			    (unsigned long long)line, name);
		return -EINVAL;
	}
	int rc = parse_numbers(h->path, &p, g->base, 6, ROW_FIELDS + 1, "[BasePosition]", line,
			       err);
	if (rc < 0)
		return rc;
	/* BoneLength (7th value) is optional and does not move the segment's origin: free text to
	 * the grammar like the rows' frame number and SF; kept when it is a number. Further tokens
	 * are ignored. */
	char *bl = fmt_next_token(&p);
	g->bone_length = 0;
	if (bl && fmt_parse_number(bl, &g->bone_length) < 0)
		g->bone_length = NAN;
	g->have_base = 1;
	return 0;
}

static int section_start(fmt_htr_head *h, const char *name, fmt_cursor *tx,
			 fmt_error *err)
{
	long s = find_seg(h, name);
	if (s < 0) {
		fmt_err_set(err, "%s:%llu: section [%s] is not a segment of %s", h->path,
			    (unsigned long long)tx->lineno, name, list_sec(h));
		return -EINVAL;
	}
	fmt_htr_hseg *g = &h->seg[s];
	if (g->have_section) {
		fmt_err_set(err, "%s:%llu: section [%s] appears twice (first at line %llu)",
			    h->path, (unsigned long long)tx->lineno, name,
			    (unsigned long long)g->sec_line);
		return -EINVAL;
	}
	g->have_section = 1;
	g->sec_line = g->last_line = tx->lineno;
	g->sec_off = fmt_cursor_tell(tx);
	if (g->sec_off < 0) {
		fmt_err_set(err, "%s: cannot tell the file position", h->path);
		return -ESPIPE;
	}
	return (int)s;
}

int fmt_htr_head_read(fmt_htr_head *h, int fd, fmt_error *err)
{
	h->n_segments = -1;
	strcpy(h->euler, "ZYX");
	fmt_cursor tx;
	if (fmt_cursor_init(&tx, fd, 0, 0, HTR_INDEX_READ_AHEAD) < 0) {
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	/* have_list: the segments are known (after [SegmentNames&Hierarchy], or after GTR's
	 * [BasePosition] when it names them). */
	int rc, sec = SEC_NONE, have_hier = 0, have_header = 0, have_base = 0, have_list = 0;
	uint64_t header_at = 0;
	long cur = -1;
	for (;;) {
		if (sec == SEC_SEG) {
			/* The bulk of the file: rows counted without looking past their first byte. */
			uint64_t before = h->seg[cur].rows;
			rc = fmt_cursor_skip_rows(&tx, &h->seg[cur].rows, h->path, err);
			if (h->seg[cur].rows != before)
				h->seg[cur].last_line = tx.lineno;
			if (rc <= 0)
				break;
		}
		char *line;
		if ((rc = fmt_cursor_next(&tx, &line, h->path, err)) <= 0)
			break;
		char *l = fmt_strip_comment(line);
		if (tx.lineno == 1 && (unsigned char)l[0] == 0xef && (unsigned char)l[1] == 0xbb &&
		    (unsigned char)l[2] == 0xbf)
			l += 3;
		if (!*l)
			continue;
		if (*l == '[') {
			char *e = strchr(l, ']');
			if (!e) {
				fmt_err_set(err, "%s:%llu: section name without ']'", h->path,
					    (unsigned long long)tx.lineno);
				rc = -EINVAL;
				break;
			}
			*e = '\0';
			const char *name = l + 1;
			if ((sec == SEC_HIER || (sec == SEC_BASE && !have_list)) &&
			    (rc = finish_hierarchy(h, tx.lineno, err)) < 0)
				break;
			if (sec == SEC_HIER || sec == SEC_BASE)
				have_list = 1;
			const char *need = NULL; /* a section that must come first */
			if (fmt_streq_ci(name, "EndOfFile")) {
				sec = SEC_END;
				break;
			} else if (fmt_streq_ci(name, "Header")) {
				sec = SEC_HEADER;
				have_header = 1;
				header_at = tx.lineno;
			} else if (fmt_streq_ci(name, "SegmentNames&Hierarchy")) {
				if (have_hier || have_list) {
					fmt_err_set(err, "%s:%llu: %s", h->path,
						    (unsigned long long)tx.lineno, have_hier ?
						    "second [SegmentNames&Hierarchy]" :
						    "[SegmentNames&Hierarchy] after [BasePosition]");
					rc = -EINVAL;
					break;
				}
				sec = SEC_HIER;
				have_hier = 1;
			} else if (fmt_streq_ci(name, "BasePosition")) {
				if (h->list_from_base) {
					fmt_err_set(err, "%s:%llu: second [BasePosition]", h->path,
						    (unsigned long long)tx.lineno);
					rc = -EINVAL;
					break;
				}
				sec = SEC_BASE;
				have_base = 1;
				need = h->gtr || have_hier ? NULL : "[SegmentNames&Hierarchy]";
				h->list_from_base = h->gtr && !have_hier;
			} else {
				sec = SEC_SEG;
				need = have_list ? NULL : h->gtr ? "[BasePosition] (a GTR file names its "
					"segments there)" : "[SegmentNames&Hierarchy]";
			}
			if (need) {
				fmt_err_set(err, "%s:%llu: [%s] before %s", h->path,
					    (unsigned long long)tx.lineno, name, need);
				rc = -EINVAL;
				break;
			}
			if (sec == SEC_SEG && (rc = section_start(h, name, &tx, err)) < 0)
				break;
			cur = sec == SEC_SEG ? rc : -1;
			rc = 0;
			continue;
		}
		switch (sec) {
		case SEC_NONE:
			fmt_err_set(err, "%s:%llu: expected a section such as [Header]", h->path,
				    (unsigned long long)tx.lineno);
			rc = -EINVAL;
			break;
		case SEC_HEADER:
			rc = h->keep_header ? keep_header_line(h, l) : 0;
			if (rc == 0)
				rc = header_line(h, l, tx.lineno, err);
			else
				fmt_err_set(err, "%s: out of memory", h->path);
			break;
		case SEC_HIER:
			rc = hier_line(h, l, tx.lineno, err);
			break;
		case SEC_BASE:
			rc = base_line(h, l, tx.lineno, err);
			break;
		case SEC_SEG:
			h->seg[cur].rows++;
			h->seg[cur].last_line = tx.lineno;
			break;
		}
		if (rc < 0)
			break;
	}
	uint64_t last = tx.lineno ? tx.lineno : 1;
	fmt_cursor_free(&tx);
	if (rc < 0)
		return rc;
	if ((sec == SEC_HIER || (sec == SEC_BASE && !have_list)) &&
	    (rc = finish_hierarchy(h, last, err)) < 0)
		return rc;
	if (!have_header || !h->n_frames || !(h->rate > 0)) {
		fmt_err_set(err, "%s:%llu: %s", h->path,
			    (unsigned long long)(have_header ? header_at : last),
			    !have_header ? "no [Header] section" :
			    !h->n_frames ? "[Header] has no NumFrames" :
			    "[Header] has no DataFrameRate");
		return -EINVAL;
	}
	if (!have_hier && !h->gtr) {
		fmt_err_set(err, "%s:%llu: no [SegmentNames&Hierarchy] section", h->path,
			    (unsigned long long)last);
		return -EINVAL;
	}
	if (!have_base) {
		fmt_err_set(err, "%s:%llu: no [BasePosition] section", h->path,
			    (unsigned long long)last);
		return -EINVAL;
	}
	for (size_t i = 0; i < h->n; i++) {
		fmt_htr_hseg *g = &h->seg[i];
		if (!g->have_base) {
			fmt_err_set(err, "%s:%llu: segment '%s' has no [BasePosition] row",
				    h->path, (unsigned long long)g->hier_line, h->names[i]);
			return -EINVAL;
		}
		if (!g->have_section) {
			fmt_err_set(err, "%s:%llu: no [%s] section (file ends here)", h->path,
				    (unsigned long long)last, h->names[i]);
			return -EINVAL;
		}
		if (g->rows < h->n_frames) {
			fmt_err_set(err, "%s:%llu: [%s] has %llu frame row%s, NumFrames is %llu",
				    h->path, (unsigned long long)g->last_line, h->names[i],
				    (unsigned long long)g->rows, g->rows == 1 ? "" : "s",
				    (unsigned long long)h->n_frames);
			return -EINVAL;
		}
	}
	return 0;
}

void fmt_htr_head_free(fmt_htr_head *h)
{
	if (!h)
		return;
	for (size_t i = 0; i < h->n_header; i++)
		free(h->header[i]);
	free(h->header);
	for (size_t i = 0; i < h->n; i++) {
		free(h->seg[i].name);
		free(h->seg[i].parent_name);
	}
	for (size_t i = 0; h->names && i < h->n; i++)
		free(h->names[i]);
	free(h->seg);
	free(h->names);
	free(h->sorted);
	free(h->order);
	const char *path = h->path;
	memset(h, 0, sizeof(*h));
	h->path = path;
}

int fmt_htr_head_row(const char *path, const char *seg, char *l, uint64_t line, uint64_t frame,
		     double v[6], char **frame_tok, char **sf, fmt_error *err)
{
	if (!l || *l == '[') {
		/* indexing counted enough rows: the file changed under us */
		fmt_err_set(err, "%s:%llu: [%s]: frame %llu missing", path, (unsigned long long)line,
			    seg, (unsigned long long)frame + 1);
		return -EINVAL;
	}
	char where[160];
	snprintf(where, sizeof(where), "[%s]", seg);
	char *p = l;
	char *ft = fmt_next_token(&p); /* frame number: free text, rows are indexed by position */
	int rc = parse_numbers(path, &p, v, 6, ROW_FIELDS + 1, where, line, err);
	if (rc < 0)
		return rc;
	char *st = fmt_next_token(&p); /* SF: free text (some writers put 0) */
	if (fmt_next_token(&p)) {
		fmt_err_set(err, "%s:%llu: %s: more than 8 values", path, (unsigned long long)line,
			    where);
		return -EINVAL;
	}
	if (frame_tok)
		*frame_tok = ft;
	if (sf)
		*sf = st;
	return 0;
}
