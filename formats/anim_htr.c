/* formats/anim_htr.c — HTR into and out of fmt_anim. Sections [Header] (lines kept verbatim,
 * comments stripped), [SegmentNames&Hierarchy] (absent in GTR files: then [BasePosition] names
 * the segments, all roots, and the saved file lists them with parent GLOBAL, which the GTR
 * reader accepts), [BasePosition], one [segment] section of rows
 * "frame Tx Ty Tz Rx Ry Rz SF", [EndOfFile] (junk after it ignored). Keys and section names
 * case-insensitive, '#' comments, CRLF. Channels per segment: Tx Ty Tz Rx Ry Rz SF as written
 * (calibration and rotation units unchanged); the frame-number column of the first segment is
 * kept and written back for every segment.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/anim_priv.h"
#include "formats/textio.h"

enum { S_NONE, S_HEADER, S_HIER, S_BASE, S_SEG, S_END };

typedef struct htr_load {
	fmt_text tx;
	const char *path;
	char **parent_name;     /* per joint while loading */
	size_t *rows;           /* rows read per segment */
	size_t cap_frames;
	char euler[4];
	int hier_seen;          /* [SegmentNames&Hierarchy] met (GTR files have none) */
} htr_load;

static int bad(htr_load *h, const char *what, const char *detail, fmt_error *err)
{
	fmt_err_set(err, "%s:%llu: %s%s%s", h->path, (unsigned long long)h->tx.lineno, what,
		    detail ? ": " : "", detail ? detail : "");
	return -EINVAL;
}

static long find_joint(const fmt_anim *a, const char *name)
{
	for (size_t j = 0; j < a->n_joints; j++)
		if (strcmp(a->joints[j].name, name) == 0)
			return (long)j;
	for (size_t j = 0; j < a->n_joints; j++)
		if (strcasecmp(a->joints[j].name, name) == 0)
			return (long)j;
	return -1;
}

static int header_line(fmt_anim *a, htr_load *h, char *l, fmt_error *err)
{
	char *copy = strdup(l);
	char **nh = realloc(a->header, (a->n_header + 1) * sizeof *nh);
	if (!copy || !nh) {
		free(copy);
		if (nh)
			a->header = nh;
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	a->header = nh;
	a->header[a->n_header++] = copy;
	char *p = l, *key = fmt_next_token(&p), *val = fmt_next_token(&p);
	if (!key || !val)
		return 0;
	double v;
	if (strcasecmp(key, "DataFrameRate") == 0) {
		if (fmt_parse_number(val, &v) < 0 || !(v > 0))
			return bad(h, "DataFrameRate", "expected a number > 0", err);
		a->rate = v;
	} else if (strcasecmp(key, "RotationUnits") == 0) {
		if (strcasecmp(val, "Radians") == 0)
			a->deg_per_unit = 180.0 / M_PI;
		else if (strcasecmp(val, "Degrees") == 0)
			a->deg_per_unit = 1.0;
		else
			return bad(h, "RotationUnits", "expected Degrees or Radians", err);
	}
	return 0;
}

/* A new segment (joint) with its parent's name, resolved once the hierarchy is read. */
static int add_segment(fmt_anim *a, htr_load *h, const char *name, const char *parent,
		       fmt_error *err)
{
	if (find_joint(a, name) >= 0)
		return bad(h, "duplicate segment", name, err);
	int j = fmt_anim_add_joint(a, name, -1);
	char **np = realloc(h->parent_name, (a->n_joints) * sizeof *np);
	if (j < 0 || !np) {
		if (np)
			h->parent_name = np;
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	h->parent_name = np;
	np[j] = strdup(parent);
	if (!np[j]) {
		fmt_err_set(err, "%s: out of memory", h->path);
		return -ENOMEM;
	}
	fmt_anim_joint *jt = &a->joints[j];
	jt->nch = 7;
	for (int c = 0; c < 7; c++)
		jt->ch[c] = (unsigned char)c;
	jt->ch0 = (size_t)j * 7;
	return 0;
}

static int hier_line(fmt_anim *a, htr_load *h, char *l, fmt_error *err)
{
	char *p = l, *name = fmt_next_token(&p), *parent = fmt_next_token(&p);
	if (!name || !parent)
		return bad(h, "[SegmentNames&Hierarchy]", "expected 'name parent'", err);
	return add_segment(a, h, name, parent, err);
}

static int numbers(htr_load *h, char **p, double *v, int n, const char *what, fmt_error *err)
{
	for (int k = 0; k < n; k++) {
		char *s = fmt_next_token(p);
		if (!s || fmt_parse_number(s, &v[k]) < 0)
			return bad(h, what, "expected a number", err);
	}
	return 0;
}

static int base_line(fmt_anim *a, htr_load *h, char *l, fmt_error *err)
{
	char *p = l, *name = fmt_next_token(&p);
	long j = name ? find_joint(a, name) : -1;
	if (name && !h->hier_seen) { /* GTR: [BasePosition] lists the segments, all roots */
		int rc = add_segment(a, h, name, "GLOBAL", err);
		if (rc < 0)
			return rc;
		j = (long)a->n_joints - 1;
	}
	if (j < 0)
		return bad(h, "[BasePosition]: unknown segment", name, err);
	double v[7];
	int rc = numbers(h, &p, v, 6, "[BasePosition]", err);
	if (rc < 0)
		return rc;
	fmt_anim_joint *jt = &a->joints[j];
	memcpy(jt->offset, v, sizeof jt->offset);
	memcpy(jt->base_rot, v + 3, sizeof jt->base_rot);
	char *s = fmt_next_token(&p);
	jt->bone_length = 0;
	if (s && fmt_parse_number(s, &jt->bone_length) < 0)
		return bad(h, "[BasePosition] BoneLength", "expected a number", err);
	return 0;
}

static int seg_row(fmt_anim *a, htr_load *h, size_t j, char *l, fmt_error *err)
{
	size_t r = h->rows[j];
	if (r >= h->cap_frames) {
		size_t nc = h->cap_frames ? 2 * h->cap_frames : 1024;
		if (nc > ((size_t)1 << 34) / (a->n_channels + 1))
			return bad(h, "too many frames for memory", NULL, err);
		double *nd = realloc(a->data, nc * a->n_channels * sizeof *nd);
		double *nf = realloc(a->frame_no, nc * sizeof *nf);
		if (nd)
			a->data = nd;
		if (nf)
			a->frame_no = nf;
		if (!nd || !nf) {
			fmt_err_set(err, "%s: out of memory", h->path);
			return -ENOMEM;
		}
		h->cap_frames = nc;
	}
	char *p = l;
	double v[8];
	int rc = numbers(h, &p, v, 8, a->joints[j].name, err);
	if (rc < 0)
		return rc;
	if (j == 0)
		a->frame_no[r] = v[0];
	memcpy(a->data + r * a->n_channels + a->joints[j].ch0, v + 1, 7 * sizeof(double));
	h->rows[j] = r + 1;
	return 0;
}

/* Parents by name, then reorder check: HTR lists may name a parent defined later. */
static int resolve(fmt_anim *a, htr_load *h, fmt_error *err)
{
	for (size_t j = 0; j < a->n_joints; j++) {
		if (strcasecmp(h->parent_name[j], "GLOBAL") == 0)
			continue;
		long p = find_joint(a, h->parent_name[j]);
		if (p < 0 || (size_t)p == j) {
			fmt_err_set(err, "%s: segment %s: unknown parent %s", h->path,
				    a->joints[j].name, h->parent_name[j]);
			return -EINVAL;
		}
		a->joints[j].parent = (int)p;
	}
	for (size_t j = 0; j < a->n_joints; j++) {
		size_t steps = 0;
		for (int p = a->joints[j].parent; p >= 0; p = a->joints[p].parent)
			if (++steps > a->n_joints) {
				fmt_err_set(err, "%s: segment %s: the hierarchy has a cycle", h->path,
					    a->joints[j].name);
				return -EINVAL;
			}
	}
	return 0;
}

int fmt_anim_htr_load(fmt_anim *a, const char *path, fmt_error *err)
{
	htr_load h = { .path = path };
	int rc = fmt_text_open(&h.tx, path, err), sec = S_NONE;
	long seg = -1;
	if (rc < 0)
		return rc;
	while (sec != S_END && (rc = fmt_text_next(&h.tx, err)) > 0) {
		char *l = fmt_strip_comment(h.tx.line);
		if (!*l)
			continue;
		if (*l == '[') {
			char *e = strchr(l, ']');
			if (!e) {
				rc = bad(&h, "section name without ']'", NULL, err);
				goto done;
			}
			*e = '\0';
			const char *name = l + 1;
			if (sec == S_HIER && (rc = resolve(a, &h, err)) < 0)
				goto done;
			if (strcasecmp(name, "Header") == 0) {
				sec = S_HEADER;
			} else if (strcasecmp(name, "SegmentNames&Hierarchy") == 0) {
				sec = S_HIER;
				h.hier_seen = 1;
			} else if (strcasecmp(name, "BasePosition") == 0) {
				sec = S_BASE;
			} else if (strcasecmp(name, "EndOfFile") == 0) {
				sec = S_END;
			} else {
				seg = find_joint(a, name);
				if (seg < 0) {
					rc = bad(&h, "section of an unknown segment", name, err);
					goto done;
				}
				if (!h.rows) {
					a->n_channels = 7 * a->n_joints;
					h.rows = calloc(a->n_joints, sizeof *h.rows);
					if (!h.rows) {
						rc = -ENOMEM;
						fmt_err_set(err, "%s: out of memory", path);
						goto done;
					}
				}
				if (h.rows[seg]) {
					rc = bad(&h, "segment section repeated", name, err);
					goto done;
				}
				sec = S_SEG;
			}
			continue;
		}
		switch (sec) {
		case S_HEADER: rc = header_line(a, &h, l, err); break;
		case S_HIER: rc = hier_line(a, &h, l, err); break;
		case S_BASE: rc = base_line(a, &h, l, err); break;
		case S_SEG: rc = seg_row(a, &h, (size_t)seg, l, err); break;
		default: rc = bad(&h, "data outside a section", NULL, err); break;
		}
		if (rc < 0)
			goto done;
	}
	if (rc < 0)
		goto done;
	if (a->n_joints == 0 || !h.rows || !(a->rate > 0)) {
		fmt_err_set(err, "%s: missing %s", path, a->n_joints == 0 ? "segments" :
			    !h.rows ? "segment sections" : "DataFrameRate");
		rc = -EINVAL;
		goto done;
	}
	a->n_frames = h.rows[0];
	for (size_t j = 0; j < a->n_joints; j++)
		if (h.rows[j] != a->n_frames) {
			fmt_err_set(err, "%s: segment %s has %zu rows, %s has %zu", path,
				    a->joints[j].name, h.rows[j], a->joints[0].name, a->n_frames);
			rc = -EINVAL;
			goto done;
		}
	a->frame_time = 1.0 / a->rate;
	rc = 0;
done:
	if (h.parent_name)
		for (size_t j = 0; j < a->n_joints; j++)
			free(h.parent_name[j]);
	free(h.parent_name);
	free(h.rows);
	fmt_text_close(&h.tx);
	return rc;
}

int fmt_anim_htr_save(const fmt_anim *a, FILE *f)
{
	fputs("# HTR written by mocapd (fmt_anim)\n[Header]\n", f);
	for (size_t i = 0; i < a->n_header; i++) {
		const char *l = a->header[i];
		if (strncasecmp(l, "NumFrames", 9) == 0 && (l[9] == ' ' || l[9] == '\t'))
			fprintf(f, "NumFrames %zu\n", a->n_frames);
		else
			fprintf(f, "%s\n", l);
	}
	fputs("[SegmentNames&Hierarchy]\n", f);
	for (size_t j = 0; j < a->n_joints; j++)
		fprintf(f, "%s\t%s\n", a->joints[j].name,
			a->joints[j].parent < 0 ? "GLOBAL" : a->joints[a->joints[j].parent].name);
	fputs("[BasePosition]\n", f);
	for (size_t j = 0; j < a->n_joints; j++) {
		const fmt_anim_joint *jt = &a->joints[j];
		fputs(jt->name, f);
		for (int k = 0; k < 3; k++) {
			fputc('\t', f);
			fmt_anim_put_number(f, jt->offset[k]);
		}
		for (int k = 0; k < 3; k++) {
			fputc('\t', f);
			fmt_anim_put_number(f, jt->base_rot[k]);
		}
		fputc('\t', f);
		fmt_anim_put_number(f, jt->bone_length);
		fputc('\n', f);
	}
	for (size_t j = 0; j < a->n_joints; j++) {
		fprintf(f, "[%s]\n", a->joints[j].name);
		for (size_t i = 0; i < a->n_frames; i++) {
			fmt_anim_put_number(f, a->frame_no ? a->frame_no[i] : (double)i);
			const double *v = a->data + i * a->n_channels + a->joints[j].ch0;
			for (int c = 0; c < 7; c++) {
				fputc('\t', f);
				fmt_anim_put_number(f, v[c]);
			}
			fputc('\n', f);
		}
	}
	fputs("[EndOfFile]\n", f);
	return ferror(f) ? -EIO : 0;
}
