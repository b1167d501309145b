/* formats/anim_bvh.c — BVH into and out of fmt_anim: HIERARCHY (ROOT / JOINT / End Site with
 * OFFSET and CHANNELS, parsed recursively by tokens), MOTION with "Frames:" and "Frame Time:",
 * then Frames rows of channel values. Written back with tab indentation, the same joint order,
 * channel lists and frame time (kept as read, so the rate does not drift).
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/anim_priv.h"
#include "formats/textio.h"

static const char *const CH_NAMES[7] = { "Xposition", "Yposition", "Zposition",
					 "Xrotation", "Yrotation", "Zrotation", "Scale" };

typedef struct bvh_tok {
	fmt_text tx;
	char *p;
	const char *path;
} bvh_tok;

/* Next token or NULL (*rc 0 at EOF, < 0 on error). */
static char *next(bvh_tok *t, int *rc, fmt_error *err)
{
	for (;;) {
		if (t->p) {
			char *s = fmt_next_token(&t->p);
			if (s) {
				*rc = 1;
				return s;
			}
		}
		*rc = fmt_text_next(&t->tx, err);
		if (*rc <= 0)
			return NULL;
		t->p = t->tx.line;
	}
}

static int expect_number(bvh_tok *t, double *v, const char *what, fmt_error *err)
{
	int rc;
	char *s = next(t, &rc, err);
	if (rc < 0)
		return rc;
	if (!s || fmt_parse_number(s, v) < 0) {
		fmt_err_set(err, "%s:%llu: %s: expected a number", t->path,
			    (unsigned long long)t->tx.lineno, what);
		return -EINVAL;
	}
	return 0;
}

static int syntax(bvh_tok *t, const char *what, fmt_error *err)
{
	fmt_err_set(err, "%s:%llu: %s", t->path, (unsigned long long)t->tx.lineno, what);
	return -EINVAL;
}

/* Parse one joint body after its name: "{ OFFSET x y z [CHANNELS n ...] children }". */
static int joint_body(fmt_anim *a, bvh_tok *t, int self, int depth, fmt_error *err)
{
	int rc;
	char *s = next(t, &rc, err);
	if (rc < 0)
		return rc;
	if (!s || strcmp(s, "{") != 0)
		return syntax(t, "expected '{'", err);
	if (depth > 1000)
		return syntax(t, "hierarchy nested too deep", err);
	for (;;) {
		s = next(t, &rc, err);
		if (rc < 0)
			return rc;
		if (!s)
			return syntax(t, "unexpected end of file in HIERARCHY", err);
		fmt_anim_joint *j = &a->joints[self];
		if (strcmp(s, "}") == 0)
			return 0;
		if (strcasecmp(s, "OFFSET") == 0) {
			for (int k = 0; k < 3; k++)
				if ((rc = expect_number(t, &a->joints[self].offset[k], "OFFSET", err)) < 0)
					return rc;
		} else if (strcasecmp(s, "CHANNELS") == 0) {
			double n;
			if ((rc = expect_number(t, &n, "CHANNELS", err)) < 0)
				return rc;
			if (n < 0 || n > 6 || n != floor(n) || j->is_end)
				return syntax(t, "CHANNELS: expected 0..6 channels on a joint", err);
			j->nch = (int)n;
			j->ch0 = a->n_channels;
			a->n_channels += (size_t)n;
			for (int c = 0; c < j->nch; c++) {
				s = next(t, &rc, err);
				if (rc < 0)
					return rc;
				int kind = -1;
				for (int m = 0; s && m < 6; m++)
					if (strcasecmp(s, CH_NAMES[m]) == 0)
						kind = m;
				if (kind < 0)
					return syntax(t, "CHANNELS: unknown channel name", err);
				a->joints[self].ch[c] = (unsigned char)kind;
			}
		} else if (strcasecmp(s, "JOINT") == 0 || strcasecmp(s, "End") == 0) {
			int end = strcasecmp(s, "End") == 0;
			s = next(t, &rc, err);
			if (rc < 0)
				return rc;
			if (!s)
				return syntax(t, "JOINT: expected a name", err);
			char name[512];
			if (end)
				snprintf(name, sizeof name, "%s_End", a->joints[self].name);
			else
				snprintf(name, sizeof name, "%s", s);
			int c = fmt_anim_add_joint(a, name, self);
			if (c < 0) {
				fmt_err_set(err, "%s:%llu: %s", t->path, (unsigned long long)t->tx.lineno,
					    strerror(-c));
				return c;
			}
			a->joints[c].is_end = end;
			if ((rc = joint_body(a, t, c, depth + 1, err)) < 0)
				return rc;
		} else {
			return syntax(t, "expected OFFSET, CHANNELS, JOINT, End Site or '}'", err);
		}
	}
}

int fmt_anim_bvh_load(fmt_anim *a, const char *path, fmt_error *err)
{
	bvh_tok t = { .path = path };
	int rc = fmt_text_open(&t.tx, path, err);
	if (rc < 0)
		return rc;
	char *s = next(&t, &rc, err);
	if (rc < 0)
		goto done;
	if (!s || strcasecmp(s, "HIERARCHY") != 0) {
		rc = syntax(&t, "expected HIERARCHY", err);
		goto done;
	}
	for (;;) {
		s = next(&t, &rc, err);
		if (rc < 0)
			goto done;
		if (s && strcasecmp(s, "ROOT") == 0) {
			s = next(&t, &rc, err);
			if (rc < 0)
				goto done;
			if (!s) {
				rc = syntax(&t, "ROOT: expected a name", err);
				goto done;
			}
			int r = fmt_anim_add_joint(a, s, -1);
			if (r < 0) {
				rc = r;
				fmt_err_set(err, "%s: %s", path, strerror(-r));
				goto done;
			}
			if ((rc = joint_body(a, &t, r, 0, err)) < 0)
				goto done;
		} else if (s && strcasecmp(s, "MOTION") == 0) {
			break;
		} else {
			rc = syntax(&t, "expected ROOT or MOTION", err);
			goto done;
		}
	}
	if (a->n_joints == 0) {
		rc = syntax(&t, "no ROOT in HIERARCHY", err);
		goto done;
	}
	double nf, ft;
	s = next(&t, &rc, err);
	if (rc < 0)
		goto done;
	if (!s || strcasecmp(s, "Frames:") != 0 || (rc = expect_number(&t, &nf, "Frames:", err)) < 0) {
		rc = rc < 0 ? rc : syntax(&t, "expected 'Frames:'", err);
		goto done;
	}
	s = next(&t, &rc, err);
	char *s2 = s ? next(&t, &rc, err) : NULL;
	if (rc < 0)
		goto done;
	if (!s || !s2 || strcasecmp(s, "Frame") != 0 || strcasecmp(s2, "Time:") != 0 ||
	    (rc = expect_number(&t, &ft, "Frame Time:", err)) < 0) {
		rc = rc < 0 ? rc : syntax(&t, "expected 'Frame Time:'", err);
		goto done;
	}
	if (nf < 0 || nf != floor(nf) || nf > 1e9 || !(ft > 0)) {
		rc = syntax(&t, "Frames: / Frame Time: out of range", err);
		goto done;
	}
	a->frame_time = ft;
	a->rate = 1.0 / ft;
	a->n_frames = (size_t)nf;
	if (a->n_channels && a->n_frames > ((size_t)1 << 34) / a->n_channels) {
		rc = syntax(&t, "too many values for memory", err);
		goto done;
	}
	a->data = malloc((a->n_frames * a->n_channels + 1) * sizeof *a->data);
	if (!a->data) {
		rc = -ENOMEM;
		fmt_err_set(err, "%s: out of memory", path);
		goto done;
	}
	for (size_t i = 0; i < a->n_frames * a->n_channels; i++) {
		/* A frame row is one line, but tokens are read across lines (some writers wrap). */
		if ((rc = expect_number(&t, &a->data[i], "frame value", err)) < 0)
			goto done;
	}
	rc = 0;
done:
	fmt_text_close(&t.tx);
	return rc;
}

static void indent(FILE *f, int d)
{
	for (int i = 0; i < d; i++)
		fputc('\t', f);
}

static int depth_of(const fmt_anim *a, size_t j)
{
	int d = 0;
	for (int p = a->joints[j].parent; p >= 0; p = a->joints[p].parent)
		d++;
	return d;
}

int fmt_anim_bvh_save(const fmt_anim *a, FILE *f)
{
	fputs("HIERARCHY\n", f);
	/* Joints are stored in file order (depth first), so a joint's block closes when the next
	 * joint is not deeper than it. */
	for (size_t j = 0; j < a->n_joints; j++) {
		const fmt_anim_joint *jt = &a->joints[j];
		int d = depth_of(a, j);
		indent(f, d);
		if (jt->parent < 0)
			fprintf(f, "ROOT %s\n", jt->name);
		else if (jt->is_end)
			fputs("End Site\n", f);
		else
			fprintf(f, "JOINT %s\n", jt->name);
		indent(f, d);
		fputs("{\n", f);
		indent(f, d + 1);
		fputs("OFFSET", f);
		for (int k = 0; k < 3; k++) {
			fputc(' ', f);
			fmt_anim_put_number(f, jt->offset[k]);
		}
		fputc('\n', f);
		if (!jt->is_end) {
			indent(f, d + 1);
			fprintf(f, "CHANNELS %d", jt->nch);
			for (int c = 0; c < jt->nch; c++)
				fprintf(f, " %s", CH_NAMES[jt->ch[c]]);
			fputc('\n', f);
		}
		int nd = j + 1 < a->n_joints ? depth_of(a, j + 1) : 0;
		for (int k = d; k >= nd; k--) {
			indent(f, k);
			fputs("}\n", f);
		}
	}
	fprintf(f, "MOTION\nFrames: %zu\nFrame Time: ", a->n_frames);
	fmt_anim_put_number(f, a->frame_time);
	fputc('\n', f);
	for (size_t i = 0; i < a->n_frames; i++) {
		const double *row = a->data + i * a->n_channels;
		for (size_t c = 0; c < a->n_channels; c++) {
			if (c)
				fputc(' ', f);
			fmt_anim_put_number(f, row[c]);
		}
		fputc('\n', f);
	}
	return ferror(f) ? -EIO : 0;
}
