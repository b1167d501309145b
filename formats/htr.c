/* formats/htr.c — Motion Analysis HTR reader (Hierarchical Translation-Rotation, HTR v1), the backend;
 * the open-time index is htr_index.c, the shared state htr_priv.h.
 * Open indexes the file once ([Header], [SegmentNames&Hierarchy], [BasePosition], offset and
 * row count of each segment section; stop at [EndOfFile] or EOF); inside a segment section a
 * row is counted from its first byte alone (fmt_cursor_skip_rows). Frames then read one row per
 * segment through a pread cursor per section (bounded read-ahead, HTR_FRAME_READ_AHEAD in all),
 * parsed in place, and forward kinematics: local = T(base_t + frame_t) R(base_r) R(frame_r),
 * global = global(parent) local; marker = segment origin, so only segments with children need
 * their rotation (and its sines and cosines).
 * GTR (Global Translation-Rotation: FileType GTR or DataType GTRS in [Header], or opened as
 * FMT_GTR) is HTR without the hierarchy: every segment is a root, named by [BasePosition] in its
 * order ([SegmentNames&Hierarchy] is tolerated when every parent is GLOBAL), so it reads as the
 * same numbers as an HTR file whose parents are all GLOBAL. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "num/fastfloat.h"
#include "formats/htr_priv.h"

static void htr_close(fmt_reader *r)
{
	htr_state *st = r->state;
	if (!st)
		return;
	for (size_t i = 0; i < st->n; i++) {
		free(st->seg[i].parent_name);
		fmt_cursor_free(&st->seg[i].cur);
		if (st->names && (!r->names || r->names[i] != st->names[i]))
			free(st->names[i]);
	}
	free(st->seg);
	free(st->names);
	free(st->sorted);
	free(st->order);
	free(st->fv);
	free(st->rot);
	if (st->fd >= 0)
		close(st->fd);
	free(st);
	r->state = NULL;
}

static int htr_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	htr_state *st = calloc(1, sizeof(*st));
	if (!st) {
		fmt_err_set(err, "%s: out of memory", path_of(r));
		return -ENOMEM;
	}
	r->state = st;
	st->fd = -1;
	st->n_segments = -1;
	strcpy(st->euler, "ZYX");
	st->ang = M_PI / 180.0;
	st->deg = 1;
	st->scale = 1.0;
	st->gtr = r->info.format == FMT_GTR;
	st->fd = open(r->path, O_RDONLY | O_CLOEXEC);
	if (st->fd < 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path_of(r), strerror(e));
		return -e;
	}
	int rc = fmt_htr_index(r, st, err);
	if (rc < 0)
		return rc;
	/* Hand the names and parents over to the common reader (GTR: no parents). */
	r->info.format = st->gtr ? FMT_GTR : FMT_HTR;
	if ((rc = fmt_reader_alloc_markers(r, st->n, !st->gtr, err)) < 0)
		return rc;
	for (size_t i = 0; i < st->n; i++) {
		r->names[i] = st->names[i];
		if (r->parents)
			r->parents[i] = st->seg[i].parent;
	}
	/* Base transforms in mm and radians. */
	for (size_t i = 0; i < st->n; i++) {
		htr_seg *g = &st->seg[i];
		double a[3] = { g->base_a[0] * st->ang, g->base_a[1] * st->ang,
				g->base_a[2] * st->ang };
		fmt_kin_euler(st->euler, a, g->base_r);
		for (int k = 0; k < 3; k++)
			g->base_t[k] *= st->scale;
	}
	/* Read-ahead per section: HTR_FRAME_READ_AHEAD in all, between 4 and 64 KiB each. */
	size_t ahead = HTR_FRAME_READ_AHEAD / st->n;
	ahead = ahead < 4096 ? 4096 : ahead > 65536 ? 65536 : ahead;
	for (size_t i = 0; i < st->n; i++) {
		htr_seg *g = &st->seg[i];
		if (fmt_cursor_init(&g->cur, st->fd, g->sec_off, g->sec_line, ahead) < 0) {
			fmt_err_set(err, "%s: out of memory", path_of(r));
			return -ENOMEM;
		}
	}
	for (size_t i = 0; i < st->n; i++)
		if (st->seg[i].parent >= 0)
			st->seg[st->seg[i].parent].has_children = 1;
	for (size_t i = 0; i < st->n; i++)
		st->nrot += 3 * (size_t)st->seg[i].has_children;
	st->fv = malloc(6 * st->n * sizeof(double));
	st->rot = malloc((st->nrot ? 3 * st->nrot : 1) * sizeof(double));
	if (!st->fv || !st->rot) {
		fmt_err_set(err, "%s: out of memory", path_of(r));
		return -ENOMEM;
	}
	for (int k = 0; k < 3; k++)
		st->axis[k] = st->euler[k] - 'X';
	r->info.rate = st->rate;
	r->info.n_frames = st->n_frames;
	(void)opt;
	return 0;
}

static int is_sep(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

/* The common row "frame Tx Ty Tz Rx Ry Rz SF" read in place: returns 1 with v filled, 0 when
 * the line needs the general path (comments, odd tokens, wrong counts: it then decides, with the
 * same messages as always). */
/* The end of the token at p: the first blank, NUL or '#' at or after p (16 bytes per compare
 * where they are readable below limit). */
static inline const char *token_end(const char *p, const char *limit)
{
#ifdef __SSE2__
	if (limit - p >= 16) {
		__m128i x = _mm_loadu_si128((const __m128i *)(const void *)p);
		__m128i m = _mm_or_si128(
			_mm_or_si128(_mm_cmpeq_epi8(x, _mm_set1_epi8(' ')),
				     _mm_cmpeq_epi8(x, _mm_set1_epi8('\t'))),
			_mm_or_si128(_mm_or_si128(_mm_cmpeq_epi8(x, _mm_set1_epi8('\r')),
						  _mm_cmpeq_epi8(x, _mm_setzero_si128())),
				     _mm_cmpeq_epi8(x, _mm_set1_epi8('#'))));
		unsigned b = (unsigned)_mm_movemask_epi8(m);
		if (b)
			return p + __builtin_ctz(b);
	}
#endif
	while (*p && !is_sep(*p) && *p != '#')
		p++;
	return p;
}

static int row_fast(const char *p, const char *limit, double v[6])
{
	if (!*p || is_sep(*p) || *p == '#' || *p == '[')
		return 0;
	p = token_end(p, limit); /* frame number: ignored, rows are indexed by position (any */
	if (*p == '#')           /* other text: checked by the general path) */
		return 0;
	while (is_sep(*p))
		p++;
	for (size_t i = 0; i < 6; i++) {
		while (is_sep(*p))
			p++;
		size_t n = num_fastfloat_prefix(p, limit, &v[i]);
		if (!n || !is_sep(p[n]))
			return 0;
		p += n;
	}
	if (!is_sep(*p))
		return 0;
	while (is_sep(*p))
		p++;
	p = token_end(p, limit); /* SF: ignored (some writers put 0) */
	while (is_sep(*p))
		p++;
	return *p == '\0';
}

static int read_row(fmt_reader *r, htr_state *st, size_t i, double v[6], fmt_error *err)
{
	htr_seg *g = &st->seg[i];
	char *line;
	for (;;) {
		int rc = fmt_cursor_next(&g->cur, &line, path_of(r), err);
		if (rc < 0)
			return rc;
		if (rc && row_fast(line, fmt_cursor_limit(&g->cur), v))
			return 0;
		char *l = rc ? fmt_strip_comment(line) : NULL;
		if (l && !*l)
			continue;
		if (!l || *l == '[') {
			/* indexing counted enough rows: the file changed under us */
			fmt_err_set(err, "%s:%llu: [%s]: frame %llu missing", path_of(r),
				    (unsigned long long)g->cur.lineno, r->names[i],
				    (unsigned long long)st->frame + 1);
			return -EINVAL;
		}
		char where[160];
		snprintf(where, sizeof(where), "[%s]", r->names[i]);
		char *p = l;
		fmt_next_token(&p); /* frame number: ignored, rows are indexed by position */
		int rc2 = fmt_htr_parse_six(r, &p, v, where, g->cur.lineno, err);
		if (rc2 < 0)
			return rc2;
		fmt_next_token(&p); /* SF: ignored (some writers put 0) */
		if (fmt_next_token(&p)) {
			fmt_err_set(err, "%s:%llu: %s: more than 8 values", path_of(r),
				    (unsigned long long)g->cur.lineno, where);
			return -EINVAL;
		}
		return 0;
	}
}

static int htr_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	htr_state *st = r->state;
	if (st->frame >= st->n_frames)
		return 0;
	/* the frame's rows first, then the sines and cosines of all rotations that are needed in
	 * one batch, then forward kinematics parents first */
	for (size_t i = 0; i < st->n; i++) {
		int rc = read_row(r, st, i, st->fv + 6 * i, err);
		if (rc < 0)
			return rc;
	}
	double *ang = st->rot, *sn = st->rot + st->nrot, *cs = st->rot + 2 * st->nrot;
	size_t na = 0;
	for (size_t k = 0; k < st->n; k++) {
		size_t i = st->order[k];
		if (st->seg[i].has_children)
			for (int q = 0; q < 3; q++)
				ang[na++] = st->fv[6 * i + 3 + (size_t)st->axis[q]];
	}
	if (st->deg)
		fmt_kin_sincosd_n(ang, na, sn, cs);
	else
		for (size_t a = 0; a < na; a++)
			sincos(ang[a], &sn[a], &cs[a]);
	for (size_t k = 0; k < st->n; k++) {
		size_t i = st->order[k];
		htr_seg *g = &st->seg[i];
		const double *v = st->fv + 6 * i;
		const fmt_xform *pg = g->parent < 0 ? NULL : &st->seg[g->parent].glob;
		double lt[3];
		for (int c = 0; c < 3; c++)
			lt[c] = g->base_t[c] + v[c] * st->scale;
		if (g->has_children) {
			/* global rotation = parent's R(base) R_a0 R_a1 R_a2, each frame rotation applied
			 * to the two columns it mixes (in degrees with fmt_kin_sincosd's sines, within
			 * 2 ulp of exact, not libm's bits). A segment without children needs no
			 * rotation: its origin is all the frame shows. */
			if (pg)
				fmt_kin_mat_mul_into(&pg->r[0][0], &g->base_r[0][0], &g->glob.r[0][0]);
			else
				memcpy(g->glob.r, g->base_r, sizeof(g->glob.r));
			for (int q = 0; q < 3; q++)
				fmt_kin_rotate_axis(g->glob.r, st->axis[q], sn[q], cs[q]);
			sn += 3;
			cs += 3;
		}
		if (!pg)
			memcpy(g->glob.t, lt, sizeof(lt));
		else
			for (int c = 0; c < 3; c++)
				g->glob.t[c] = pg->r[c][0] * lt[0] + pg->r[c][1] * lt[1] +
					       pg->r[c][2] * lt[2] + pg->t[c];
		memcpy(pos + 3 * i, g->glob.t, sizeof(g->glob.t));
	}
	*t = (double)st->frame / r->info.rate;
	st->frame++;
	return 1;
}

const fmt_backend fmt_htr_backend = {
	.format = FMT_HTR,
	.open = htr_open,
	.next = htr_next,
	.close = htr_close,
};
