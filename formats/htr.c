/* formats/htr.c — Motion Analysis HTR reader (Hierarchical Translation-Rotation, HTR v1), the backend.
 * Open indexes the file once through the HTR grammar of formats/htr_head.c ([Header],
 * [SegmentNames&Hierarchy], [BasePosition], offset and row count of each segment section; stop
 * at [EndOfFile] or EOF), which the animation loader (anim_htr.c) shares, and converts what it
 * read as written: base translations to mm, base angles to a rotation. Frames then read one row per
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
#include "formats/htr_head.h"
#include "formats/kin.h"
#include "formats/reader_priv.h"
#include "formats/textio.h"

/* The read-ahead of all section cursors together. */
#define HTR_FRAME_READ_AHEAD ((size_t)4 << 20)

typedef struct htr_seg {
	int parent;             /* segment index, -1 = GLOBAL */
	double base_t[3];       /* base translation, mm */
	double base_r[3][3];    /* base rotation */
	fmt_cursor cur;         /* frame cursor */
	int has_children;       /* its global rotation is needed (set at open) */
	fmt_xform glob;         /* current frame's global transform (r only with children) */
} htr_seg;

typedef struct htr_state {
	int fd;                 /* for the cursors */
	fmt_htr_head head;      /* the structure as written (names moved to r->names) */
	size_t n;               /* segments */
	htr_seg *seg;           /* n */
	const size_t *order;    /* parents before children (head.order) */
	char euler[4];          /* EulerRotationOrder, upper case */
	int axis[3];            /* the same as axis numbers 0..2 (X..Z) */
	double ang;             /* radians per rotation unit */
	int deg;                /* RotationUnits Degrees: frame sines by fmt_kin_sincosd */
	double scale;           /* mm per calibration unit */
	uint64_t n_frames;      /* NumFrames */
	uint64_t frame;         /* next frame index */
	double *fv;             /* 6 * n: this frame's Tx..Rz per segment */
	size_t nrot;            /* 3 * segments with children: the angles needing sines */
	double *rot;            /* 3 * nrot: those angles (in FK order), their sines, cosines */
} htr_state;

static inline const char *path_of(const fmt_reader *r)
{
	return r->path;
}

static void htr_close(fmt_reader *r)
{
	htr_state *st = r->state;
	if (!st)
		return;
	for (size_t i = 0; st->seg && i < st->n; i++)
		fmt_cursor_free(&st->seg[i].cur);
	fmt_htr_head_free(&st->head);
	free(st->seg);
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
	fmt_htr_head *h = &st->head;
	h->path = path_of(r);
	h->gtr = r->info.format == FMT_GTR;
	st->fd = open(r->path, O_RDONLY | O_CLOEXEC);
	if (st->fd < 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path_of(r), strerror(e));
		return -e;
	}
	int rc = fmt_htr_head_read(h, st->fd, err);
	if (rc < 0)
		return rc;
	/* The header as written, converted: rotation units to radians, calibration units to mm. */
	memcpy(st->euler, h->euler, sizeof(st->euler));
	st->deg = !h->radians;
	st->ang = h->radians ? 1.0 : M_PI / 180.0;
	st->scale = h->units[0] ? fmt_units_scale(h->units) : 1.0;
	if (h->units[0])
		fmt_reader_set_units(r, h->units);
	st->n_frames = h->n_frames;
	st->n = h->n;
	st->order = h->order;
	st->seg = calloc(st->n, sizeof(*st->seg));
	if (!st->seg) {
		fmt_err_set(err, "%s: out of memory", path_of(r));
		return -ENOMEM;
	}
	/* Hand the names and parents over to the common reader (GTR: no parents). */
	r->info.format = h->gtr ? FMT_GTR : FMT_HTR;
	if ((rc = fmt_reader_alloc_markers(r, st->n, !h->gtr, err)) < 0)
		return rc;
	for (size_t i = 0; i < st->n; i++) {
		r->names[i] = h->names[i];
		h->names[i] = NULL;
		st->seg[i].parent = h->seg[i].parent;
		if (r->parents)
			r->parents[i] = h->seg[i].parent;
	}
	/* Base transforms in mm and radians. */
	for (size_t i = 0; i < st->n; i++) {
		htr_seg *g = &st->seg[i];
		const double *b = h->seg[i].base;
		double a[3] = { b[3] * st->ang, b[4] * st->ang, b[5] * st->ang };
		fmt_kin_euler(st->euler, a, g->base_r);
		for (int k = 0; k < 3; k++)
			g->base_t[k] = b[k] * st->scale;
	}
	/* Read-ahead per section: HTR_FRAME_READ_AHEAD in all, between 4 and 64 KiB each. */
	size_t ahead = HTR_FRAME_READ_AHEAD / st->n;
	ahead = ahead < 4096 ? 4096 : ahead > 65536 ? 65536 : ahead;
	for (size_t i = 0; i < st->n; i++) {
		htr_seg *g = &st->seg[i];
		const fmt_htr_hseg *hs = &h->seg[i];
		if (fmt_cursor_init(&g->cur, st->fd, hs->sec_off, hs->sec_line, ahead) < 0) {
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
	r->info.rate = h->rate;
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
		/* the general path: the grammar's row (frame number and SF dropped) */
		return fmt_htr_head_row(path_of(r), r->names[i], l, g->cur.lineno, st->frame, v,
					NULL, NULL, err);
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
