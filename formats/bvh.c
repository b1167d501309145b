/* formats/bvh.c — Biovision BVH reader: HIERARCHY (ROOT / JOINT / End Site blocks with OFFSET
 * and CHANNELS), then MOTION with "Frames:" and "Frame Time:" (rate = 1 / frame time) and one
 * line of channel values per frame, streamed. Joint positions by forward kinematics:
 * local = T(OFFSET + position channels) * R(rotation channels multiplied in listed order),
 * global = global(parent) * local. End Sites are markers named "<parent>_End". BVH states no
 * units: values are taken as millimetres as written (info.units "mm"). Frame lines come from a
 * pread cursor with a large buffer and are tokenized in place; a joint's rotation is built one
 * axis at a time on the two columns each axis mixes (the frame's sines and cosines in one
 * fmt_kin_sincosd_n batch: exact reduction of degrees, within 2 ulp, not libm's bits), and only joints
 * with children carry a global rotation (an End Site's position needs its parent's alone).
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "num/fastfloat.h"
#include "formats/bvh.h"
#include "formats/kin.h"
#include "formats/reader_priv.h"
#include "formats/textio.h"

/* Upper bound on channel values per frame line. */
#define BVH_MAX_CHANNELS (6 * FMT_MAX_MARKERS)
/* Read-ahead of the MOTION cursor. */
#define BVH_READ_AHEAD ((size_t)256 << 10)

enum { CH_XPOS, CH_YPOS, CH_ZPOS, CH_XROT, CH_YROT, CH_ZROT };
static const char *const CH_NAMES[6] = { "Xposition", "Yposition", "Zposition",
					 "Xrotation", "Yrotation", "Zrotation" };

typedef struct bvh_joint {
	int parent;             /* joint index, -1 for a ROOT */
	int is_end;             /* End Site */
	int have_offset;
	uint64_t line;          /* line of its ROOT/JOINT/End keyword */
	double offset[3];
	int nch;                /* channels, 0..6 */
	unsigned char ch[6];    /* CH_* in listed order */
	int has_children;       /* its global rotation is needed (set at open) */
	fmt_xform glob;         /* current frame (glob.r only when has_children) */
	double col[3][4];       /* the vector form's glob.r: columns, padded to 4 */
	double tv[4];           /* the vector form's glob.t, padded */
	size_t ch_off;          /* index of its first channel in a frame's values */
	size_t rot_off;         /* index of its first needed sine (joints with children) */
	int depth;              /* 0 for a ROOT */
	int has_pos;            /* it has position channels */
	int nrot;               /* its rotation channels when it has children, else 0 */
	unsigned char rax[6];   /* their axes (0..2 = X..Z), in channel order */
} bvh_joint;

typedef struct bvh_state {
	fmt_text tx;            /* the header (closed once MOTION's header is read) */
	int fd;                 /* frame lines, read through cur; -1 when not open */
	fmt_cursor cur;
	char *p;                /* rest of the current line for the tokenizer */
	size_t n, cap;          /* joints */
	bvh_joint *j;
	char **names;           /* joint names while parsing (moved to r->names) */
	size_t nch;             /* channels per frame */
	double *vals;           /* nch values of the current frame */
	size_t nrot;            /* rotation channels of joints with children */
	size_t *rot_idx;        /* their indices into vals, in channel order */
	double *rot;            /* 3 * nch: their angles, sines, cosines this frame */
	uint64_t n_frames;      /* Frames: */
	double frame_time;      /* Frame Time: as read (s) */
	uint64_t frame;         /* frames returned */
	int fk_vec;             /* forward kinematics with AVX2 (bvh_fk_avx2) */
	size_t *order;          /* joints by depth (parents first): the vector form's order */
} bvh_state;

static int bvh_fk_avx2_available(void);

/* Next whitespace token across lines, or NULL at EOF (*rc = 0) or on error (*rc < 0). */
static char *tok(bvh_state *st, int *rc, fmt_error *err)
{
	for (;;) {
		if (st->p) {
			char *t = fmt_next_token(&st->p);
			if (t) {
				*rc = 1;
				return t;
			}
		}
		*rc = fmt_text_next(&st->tx, err);
		if (*rc <= 0)
			return NULL;
		st->p = st->tx.line;
	}
}

static int add_joint(fmt_reader *r, bvh_state *st, const char *name, int parent, int is_end,
		     fmt_error *err)
{
	if (st->n == st->cap) {
		if (st->n >= FMT_MAX_MARKERS) {
			fmt_err_set(err, "%s:%llu: more than %d joints", r->path,
				    (unsigned long long)st->tx.lineno, FMT_MAX_MARKERS);
			return -E2BIG;
		}
		size_t nc = st->cap ? 2 * st->cap : 64;
		bvh_joint *nj = realloc(st->j, nc * sizeof(*nj));
		if (nj)
			st->j = nj;
		char **nn = realloc(st->names, nc * sizeof(*nn));
		if (nn)
			st->names = nn;
		if (!nj || !nn) {
			fmt_err_set(err, "%s: out of memory", r->path);
			return -ENOMEM;
		}
		st->cap = nc;
	}
	bvh_joint *j = &st->j[st->n];
	memset(j, 0, sizeof(*j));
	j->parent = parent;
	j->is_end = is_end;
	j->line = st->tx.lineno;
	if (is_end) {
		size_t len = strlen(name) + 5;
		st->names[st->n] = malloc(len);
		if (st->names[st->n])
			snprintf(st->names[st->n], len, "%s_End", name);
	} else {
		st->names[st->n] = strdup(name);
	}
	st->n++;
	if (!st->names[st->n - 1]) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	return (int)st->n - 1;
}

static int syntax(fmt_reader *r, bvh_state *st, fmt_error *err, const char *what,
		  const char *got)
{
	char ex[64];
	unsigned long long line = st->tx.lineno ? st->tx.lineno : 1;
	if (got)
		fmt_err_set(err, "%s:%llu: %s, got '%s'", r->path, line, what,
			    fmt_excerpt(ex, 40, got, strlen(got)));
	else
		fmt_err_set(err, "%s:%llu: %s, got the end of the file", r->path, line, what);
	return -EINVAL;
}

static int expect(fmt_reader *r, bvh_state *st, const char *word, fmt_error *err)
{
	int rc;
	char *t = tok(st, &rc, err);
	if (rc < 0)
		return rc;
	if (!t || strcmp(t, word) != 0) {
		char what[64];
		snprintf(what, sizeof(what), "expected '%s'", word);
		return syntax(r, st, err, what, t);
	}
	return 0;
}

static int number_tok(fmt_reader *r, bvh_state *st, const char *what, double *v,
		      fmt_error *err)
{
	int rc;
	char *t = tok(st, &rc, err);
	if (rc < 0)
		return rc;
	if (!t || fmt_parse_number(t, v) < 0)
		return syntax(r, st, err, what, t);
	return 0;
}

static int parse_hierarchy(fmt_reader *r, bvh_state *st, fmt_error *err)
{
	int rc;
	if ((rc = expect(r, st, "HIERARCHY", err)) < 0)
		return rc;
	int *stack = NULL;
	size_t sp = 0, scap = 0;
	for (;;) {
		char *t = tok(st, &rc, err);
		if (rc < 0)
			goto out;
		if (!t) {
			rc = syntax(r, st, err, "expected 'MOTION'", NULL);
			goto out;
		}
		int top = sp ? stack[sp - 1] : -1;
		if (strcmp(t, "ROOT") == 0 || strcmp(t, "JOINT") == 0 || strcmp(t, "End") == 0) {
			int is_end = t[0] == 'E', is_root = t[0] == 'R';
			if (is_root && sp) {
				rc = syntax(r, st, err, "ROOT inside a joint", t);
				goto out;
			}
			if (!is_root && (top < 0 || st->j[top].is_end)) {
				rc = syntax(r, st, err, top < 0 ? "JOINT / End Site outside a ROOT" :
					    "a joint inside an End Site", t);
				goto out;
			}
			char *name = tok(st, &rc, err);
			if (rc < 0)
				goto out;
			if (!name || (is_end && strcmp(name, "Site") != 0)) {
				rc = syntax(r, st, err, is_end ? "expected 'Site'" : "expected a name",
					    name);
				goto out;
			}
			rc = add_joint(r, st, is_end ? st->names[top] : name, top, is_end, err);
			if (rc < 0)
				goto out;
			int idx = rc;
			if ((rc = expect(r, st, "{", err)) < 0)
				goto out;
			if (sp == scap) {
				scap = scap ? 2 * scap : 32;
				int *ns = realloc(stack, scap * sizeof(*ns));
				if (!ns) {
					fmt_err_set(err, "%s: out of memory", r->path);
					rc = -ENOMEM;
					goto out;
				}
				stack = ns;
			}
			stack[sp++] = idx;
		} else if (strcmp(t, "OFFSET") == 0) {
			if (top < 0 || st->j[top].have_offset) {
				rc = syntax(r, st, err, top < 0 ? "OFFSET outside a joint" :
					    "second OFFSET for a joint", t);
				goto out;
			}
			for (int k = 0; k < 3; k++)
				if ((rc = number_tok(r, st, "OFFSET: expected a number",
						     &st->j[top].offset[k], err)) < 0)
					goto out;
			st->j[top].have_offset = 1;
		} else if (strcmp(t, "CHANNELS") == 0) {
			if (top < 0 || st->j[top].is_end || st->j[top].nch) {
				rc = syntax(r, st, err, top < 0 ? "CHANNELS outside a joint" :
					    st->j[top].is_end ? "CHANNELS in an End Site" :
					    "second CHANNELS for a joint", t);
				goto out;
			}
			double n;
			if ((rc = number_tok(r, st, "CHANNELS: expected a count", &n, err)) < 0)
				goto out;
			if (n != floor(n) || n < 0 || n > 6) {
				fmt_err_set(err, "%s:%llu: CHANNELS %g: expected 0..6", r->path,
					    (unsigned long long)st->tx.lineno, n);
				rc = -EINVAL;
				goto out;
			}
			for (int k = 0; k < (int)n; k++) {
				char *c = tok(st, &rc, err);
				if (rc < 0)
					goto out;
				int found = -1;
				for (int q = 0; c && q < 6; q++)
					if (strcasecmp(c, CH_NAMES[q]) == 0)
						found = q;
				if (found < 0) {
					rc = syntax(r, st, err, "expected a channel name such as "
						    "Xposition or Zrotation", c);
					goto out;
				}
				st->j[top].ch[k] = (unsigned char)found;
			}
			st->j[top].nch = (int)n;
			st->nch += (size_t)n;
		} else if (strcmp(t, "}") == 0) {
			if (!sp) {
				rc = syntax(r, st, err, "unbalanced '}'", t);
				goto out;
			}
			if (!st->j[top].have_offset) {
				fmt_err_set(err, "%s:%llu: joint '%s' has no OFFSET", r->path,
					    (unsigned long long)st->j[top].line, st->names[top]);
				rc = -EINVAL;
				goto out;
			}
			sp--;
		} else if (strcmp(t, "MOTION") == 0) {
			if (sp || st->n == 0) {
				rc = syntax(r, st, err, sp ? "MOTION inside an open joint ('}' missing)" :
					    "MOTION before any ROOT", t);
				goto out;
			}
			rc = 0;
			goto out;
		} else {
			rc = syntax(r, st, err, "expected ROOT, JOINT, End Site, OFFSET, CHANNELS, "
				    "'}' or MOTION", t);
			goto out;
		}
	}
out:
	free(stack);
	return rc;
}

static int parse_motion_header(fmt_reader *r, bvh_state *st, fmt_error *err)
{
	int rc;
	char *t = tok(st, &rc, err);
	if (rc < 0)
		return rc;
	double n;
	if (t && strncmp(t, "Frames:", 7) == 0 && t[7]) {
		if (fmt_parse_number(t + 7, &n) < 0)
			return syntax(r, st, err, "Frames: expected a count", t + 7);
	} else {
		if (!t || strcmp(t, "Frames:") != 0)
			return syntax(r, st, err, "expected 'Frames:'", t);
		if ((rc = number_tok(r, st, "Frames: expected a count", &n, err)) < 0)
			return rc;
	}
	if (n != floor(n) || n < 1 || n > (double)FMT_MAX_FRAMES) {
		fmt_err_set(err, "%s:%llu: Frames: %g is not a count in 1..%llu", r->path,
			    (unsigned long long)st->tx.lineno, n, (unsigned long long)FMT_MAX_FRAMES);
		return -EINVAL;
	}
	st->n_frames = (uint64_t)n;
	if ((rc = expect(r, st, "Frame", err)) < 0 || (rc = expect(r, st, "Time:", err)) < 0)
		return rc;
	double dt;
	if ((rc = number_tok(r, st, "Frame Time: expected a number", &dt, err)) < 0)
		return rc;
	if (!(dt > 0)) {
		fmt_err_set(err, "%s:%llu: Frame Time: %g is not positive", r->path,
			    (unsigned long long)st->tx.lineno, dt);
		return -EINVAL;
	}
	st->frame_time = dt;
	r->info.rate = 1.0 / dt;
	r->info.n_frames = st->n_frames;
	char *rest = st->p ? fmt_next_token(&st->p) : NULL;
	if (rest)
		return syntax(r, st, err, "expected the end of the line after Frame Time", rest);
	st->p = NULL;
	return 0;
}

static void bvh_close(fmt_reader *r)
{
	bvh_state *st = r->state;
	if (!st)
		return;
	fmt_text_close(&st->tx);
	fmt_cursor_free(&st->cur);
	if (st->fd >= 0)
		close(st->fd);
	for (size_t i = 0; i < st->n; i++)
		if (!r->names || r->names[i] != st->names[i])
			free(st->names[i]);
	free(st->names);
	free(st->j);
	free(st->vals);
	free(st->rot_idx);
	free(st->order);
	free(st->rot);
	free(st);
	r->state = NULL;
}

static int bvh_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	bvh_state *st = calloc(1, sizeof(*st));
	if (!st) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	r->state = st;
	st->fd = -1;
	int rc = fmt_text_open(&st->tx, r->path, err);
	if (rc < 0)
		return rc;
	if ((rc = parse_hierarchy(r, st, err)) < 0 || (rc = parse_motion_header(r, st, err)) < 0)
		return rc;
	/* Frame lines through a cursor from the line after "Frame Time:". */
	if ((rc = fmt_text_to_cursor(&st->tx, &st->fd, &st->cur, BVH_READ_AHEAD, NULL, NULL, err)) < 0)
		return rc;
	for (size_t i = 0; i < st->n; i++)
		if (st->j[i].parent >= 0)
			st->j[st->j[i].parent].has_children = 1;
	/* the rotation channels that need a sine and cosine each frame (joints with children),
	 * at most nch of them */
	size_t cap = st->nch ? st->nch : 1;
	st->vals = malloc(cap * sizeof(double));
	st->rot_idx = malloc(cap * sizeof(size_t));
	st->rot = malloc(3 * cap * sizeof(double));
	if (!st->vals || !st->rot_idx || !st->rot) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	st->fk_vec = bvh_fk_avx2_available();
	st->order = malloc(st->n * sizeof(size_t));
	if (!st->order) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	int max_depth = 0;
	for (size_t i = 0, ci = 0; i < st->n; i++) {
		bvh_joint *j = &st->j[i];
		j->ch_off = ci;
		j->rot_off = st->nrot;
		j->depth = j->parent < 0 ? 0 : st->j[j->parent].depth + 1; /* parents come first */
		if (j->depth > max_depth)
			max_depth = j->depth;
		for (int q = 0; q < j->nch; q++, ci++) {
			if (j->ch[q] <= CH_ZPOS)
				j->has_pos = 1;
			else if (j->has_children) {
				st->rot_idx[st->nrot++] = ci;
				j->rax[j->nrot++] = (unsigned char)(j->ch[q] - CH_XROT);
			}
		}
	}
	/* by depth, file order within a depth: a counting sort (a deep chain of joints must not
	 * cost depth x joints) */
	size_t *at = calloc((size_t)max_depth + 2, sizeof(size_t));
	if (!at) {
		fmt_err_set(err, "%s: out of memory", r->path);
		return -ENOMEM;
	}
	for (size_t i = 0; i < st->n; i++)
		at[st->j[i].depth + 1]++;
	for (int d = 1; d <= max_depth + 1; d++)
		at[d] += at[d - 1];
	for (size_t i = 0; i < st->n; i++)
		st->order[at[st->j[i].depth]++] = i;
	free(at);
	if ((rc = fmt_reader_alloc_markers(r, st->n, 1, err)) < 0)
		return rc;
	for (size_t i = 0; i < st->n; i++) {
		r->names[i] = st->names[i];
		r->parents[i] = st->j[i].parent;
	}
	/* Marker names must be unique (an End Site may clash with a joint called "<x>_End"). */
	size_t a, b;
	if ((rc = fmt_reader_find_duplicate(r, &a, &b)) < 0) {
		if (rc == -ENOMEM)
			fmt_err_set(err, "%s: out of memory", r->path);
		else
			fmt_err_set(err, "%s:%llu: joint name '%s' used twice (first at line %llu)",
				    r->path, (unsigned long long)st->j[b].line, r->names[b],
				    (unsigned long long)st->j[a].line);
		return rc == -EEXIST ? -EINVAL : rc;
	}
	fmt_reader_set_units(r, "mm");
	(void)opt;
	return 0;
}

static int is_sep(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* Error for a frame line with n values (n > st->nch: count the rest from p on). */
static int count_error(fmt_reader *r, bvh_state *st, size_t n, const char *p, fmt_error *err)
{
	while (*p) {
		while (is_sep(*p))
			p++;
		if (!*p)
			break;
		n++;
		while (*p && !is_sep(*p))
			p++;
	}
	fmt_err_set(err, "%s:%llu: frame %llu has %zu values, the hierarchy has %zu channels",
		    r->path, (unsigned long long)st->cur.lineno, (unsigned long long)st->frame + 1,
		    n, st->nch);
	return -EINVAL;
}

/* The channel values of one frame line into st->vals, one token at a time where it starts (fast
 * path; each must end at a blank or the line's end); anything else is cut out and given to the
 * general number parser for the verdict. */
static int parse_values(fmt_reader *r, bvh_state *st, const char *p, fmt_error *err)
{
	const char *limit = fmt_cursor_limit(&st->cur);
	size_t k = 0;
	for (;;) {
		while (is_sep(*p))
			p++;
		if (!*p)
			break;
		if (k == st->nch)
			return count_error(r, st, k, p, err);
		size_t n = num_fastfloat_prefix(p, limit, &st->vals[k]);
		if (!n || (p[n] && !is_sep(p[n]))) {
			n = 0;
			while (p[n] && !is_sep(p[n]))
				n++;
			if (fmt_parse_cell(p, n, &st->vals[k]) != 0) {
				char ex[64];
				fmt_err_set(err, "%s:%llu: value %zu: not a number: '%s'", r->path,
					    (unsigned long long)st->cur.lineno, k + 1,
					    fmt_excerpt(ex, 40, p, n));
				return -EINVAL;
			}
		}
		p += n;
		k++;
	}
	if (k != st->nch)
		return count_error(r, st, k, p, err);
	return 0;
}

/* Forward kinematics of one frame from st->vals and the sines / cosines of its rotation
 * channels (joints with children, in channel order) into pos. */
static void bvh_fk_scalar(bvh_state *st, const double *sn, const double *cs, double *pos)
{
	const double *c = st->vals;
	for (size_t i = 0; i < st->n; i++) {
		bvh_joint *j = &st->j[i];
		const fmt_xform *pg = j->parent < 0 ? NULL : &st->j[j->parent].glob;
		double lt[3];
		memcpy(lt, j->offset, sizeof(lt));
		/* global rotation = parent's * R(channel 1) * R(channel 2) ...: each rotation applied
		 * to the two columns it mixes of the parent's matrix (a root's first one set) */
		int rotated = 0;
		if (j->has_children && pg)
			memcpy(j->glob.r, pg->r, sizeof(j->glob.r));
		else if (j->has_children)
			fmt_kin_identity(&j->glob);
		for (int q = 0; q < j->nch; q++) {
			double x = *c++;
			int ch = j->ch[q];
			if (ch <= CH_ZPOS) {
				lt[ch] += x;
			} else if (j->has_children) {
				if (pg || rotated++)
					fmt_kin_rotate_axis(j->glob.r, ch - CH_XROT, *sn, *cs);
				else /* identity times R is R */
					fmt_kin_axis_matrix(j->glob.r, ch - CH_XROT, *sn, *cs);
				sn++;
				cs++;
			}
		}
		if (!pg)
			memcpy(j->glob.t, lt, sizeof(lt));
		else
			for (int k = 0; k < 3; k++)
				j->glob.t[k] = pg->r[k][0] * lt[0] + pg->r[k][1] * lt[1] +
					       pg->r[k][2] * lt[2] + pg->t[k];
		memcpy(pos + 3 * i, j->glob.t, sizeof(j->glob.t));
	}
}

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define BVH_AVX2 __attribute__((target("avx2")))

/* bvh_fk_scalar with the rotation's columns as 4-lane vectors (rows 0..2): each rotation is two
 * column updates of two products and a sum, the translation three products and sums, in the
 * scalar form's order (no FMA in the target): the same bits. A root's first rotation is the
 * exact axis matrix, as there. Joints are taken by depth, not in file order: consecutive ones
 * are then mostly siblings and cousins, independent of each other, so the processor overlaps
 * them instead of waiting on each parent-to-child chain. */
BVH_AVX2 static void bvh_fk_avx2(bvh_state *st, const double *sn0, const double *cs0,
				 double *pos)
{
	for (size_t o = 0; o < st->n; o++) {
		size_t i = st->order[o];
		bvh_joint *j = &st->j[i];
		const double *c = st->vals + j->ch_off, *sn = sn0 + j->rot_off, *cs = cs0 + j->rot_off;
		const bvh_joint *pj = j->parent < 0 ? NULL : &st->j[j->parent];
		double lt[4] = { j->offset[0], j->offset[1], j->offset[2], 0 };
		__m256d c0, c1, c2; /* named, not an array: kept in registers */
		if (pj) {
			c0 = _mm256_loadu_pd(pj->col[0]);
			c1 = _mm256_loadu_pd(pj->col[1]);
			c2 = _mm256_loadu_pd(pj->col[2]);
		} else {
			c0 = _mm256_setr_pd(1, 0, 0, 0);
			c1 = _mm256_setr_pd(0, 1, 0, 0);
			c2 = _mm256_setr_pd(0, 0, 1, 0);
		}
		if (j->has_pos) /* position channels (a root's, usually) */
			for (int q = 0; q < j->nch; q++)
				if (j->ch[q] <= CH_ZPOS)
					lt[j->ch[q]] += c[q];
		for (int q = 0; q < j->nrot; q++) {
			int ax = j->rax[q], cj = ax == 0 ? 1 : 0, ck = ax == 2 ? 1 : 2;
			double sj = ax == 1 ? -sn[q] : sn[q];
			if (!pj && !q) { /* identity times R is R: the axis matrix */
				double m[3][4] = { { 0 } };
				m[ax][ax] = 1;
				m[cj][cj] = cs[q];
				m[cj][ck] = sj;
				m[ck][cj] = -sj;
				m[ck][ck] = cs[q];
				c0 = _mm256_loadu_pd(m[0]);
				c1 = _mm256_loadu_pd(m[1]);
				c2 = _mm256_loadu_pd(m[2]);
			} else {
				__m256d vc = _mm256_set1_pd(cs[q]), vs = _mm256_set1_pd(sj);
				__m256d vn = _mm256_set1_pd(-sj);
#define BVH_ROT(J, K)                                                                  \
	do {                                                                           \
		__m256d a_ = _mm256_add_pd(_mm256_mul_pd(J, vc), _mm256_mul_pd(K, vs)); \
		K = _mm256_add_pd(_mm256_mul_pd(J, vn), _mm256_mul_pd(K, vc));         \
		J = a_;                                                                \
	} while (0)
				if (ax == 0)
					BVH_ROT(c1, c2);
				else if (ax == 1)
					BVH_ROT(c0, c2);
				else
					BVH_ROT(c0, c1);
#undef BVH_ROT
			}
		}
		__m256d t;
		if (pj) {
			t = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(pj->col[0]), _mm256_set1_pd(lt[0])),
					  _mm256_mul_pd(_mm256_loadu_pd(pj->col[1]), _mm256_set1_pd(lt[1])));
			t = _mm256_add_pd(t, _mm256_mul_pd(_mm256_loadu_pd(pj->col[2]),
							   _mm256_set1_pd(lt[2])));
			t = _mm256_add_pd(t, _mm256_loadu_pd(pj->tv));
		} else {
			t = _mm256_loadu_pd(lt);
		}
		if (j->has_children) {
			_mm256_storeu_pd(j->col[0], c0);
			_mm256_storeu_pd(j->col[1], c1);
			_mm256_storeu_pd(j->col[2], c2);
		}
		_mm256_storeu_pd(j->tv, t);
		_mm_storeu_pd(pos + 3 * i, _mm256_castpd256_pd128(t));
		_mm_store_sd(pos + 3 * i + 2, _mm256_extractf128_pd(t, 1));
	}
}

static int bvh_fk_avx2_available(void)
{
	/* MOCAP_SIMD=off in the environment selects the scalar form (the tests run both) */
	const char *e = getenv("MOCAP_SIMD");
	return __builtin_cpu_supports("avx2") && !(e && strcmp(e, "off") == 0);
}
#else
static void bvh_fk_avx2(bvh_state *st, const double *sn, const double *cs, double *pos)
{
	bvh_fk_scalar(st, sn, cs, pos);
}

static int bvh_fk_avx2_available(void)
{
	return 0;
}
#endif

static int bvh_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	bvh_state *st = r->state;
	if (st->frame >= st->n_frames)
		return 0; /* lines after the announced frames are ignored */
	int rc;
	char *p;
	do {
		rc = fmt_cursor_next(&st->cur, &p, r->path, err);
		if (rc < 0)
			return rc;
		if (rc == 0) {
			fmt_err_set(err, "%s:%llu: the file ends after %llu frames; Frames: says %llu",
				    r->path, (unsigned long long)st->cur.lineno,
				    (unsigned long long)st->frame, (unsigned long long)st->n_frames);
			return -EINVAL;
		}
		while (*p == ' ' || *p == '\t')
			p++;
	} while (!*p);
	if ((rc = parse_values(r, st, p, err)) < 0)
		return rc;
	/* all sines and cosines of the frame in one batch */
	double *ang = st->rot, *sn = st->rot + st->nch, *cs = st->rot + 2 * st->nch;
	for (size_t k = 0; k < st->nrot; k++)
		ang[k] = st->vals[st->rot_idx[k]];
	fmt_kin_sincosd_n(ang, st->nrot, sn, cs);
	if (st->fk_vec)
		bvh_fk_avx2(st, sn, cs, pos);
	else
		bvh_fk_scalar(st, sn, cs, pos);
	*t = (double)st->frame / r->info.rate;
	st->frame++;
	return 1;
}

const fmt_backend fmt_bvh_backend = {
	.format = FMT_BVH,
	.open = bvh_open,
	.next = bvh_next,
	.close = bvh_close,
};

/* The views of formats/bvh.h: the parsed hierarchy and the last frame's channel values. */
static const bvh_state *bvh_of(const fmt_reader *r)
{
	return r->be == &fmt_bvh_backend ? r->state : NULL;
}

size_t fmt_bvh_channels(const fmt_reader *r)
{
	const bvh_state *st = bvh_of(r);
	return st ? st->nch : 0;
}

double fmt_bvh_frame_time(const fmt_reader *r)
{
	const bvh_state *st = bvh_of(r);
	return st ? st->frame_time : 0;
}

int fmt_bvh_joint_get(const fmt_reader *r, size_t i, fmt_bvh_joint *out)
{
	const bvh_state *st = bvh_of(r);
	if (!st || i >= st->n)
		return -EINVAL;
	const bvh_joint *j = &st->j[i];
	out->parent = j->parent;
	out->is_end = j->is_end;
	memcpy(out->offset, j->offset, sizeof(out->offset));
	out->nch = j->nch;
	memcpy(out->ch, j->ch, sizeof(out->ch));
	out->ch_off = j->ch_off;
	return 0;
}

const double *fmt_bvh_values(const fmt_reader *r)
{
	const bvh_state *st = bvh_of(r);
	return st && st->frame ? st->vals : NULL;
}
