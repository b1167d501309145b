/* formats/anim_htr.c — HTR into and out of fmt_anim. The file is read with the HTR grammar of
 * formats/htr_head.c, the one the position reader uses (so both accept and reject the same
 * files, with the same messages): [Header] (its lines kept verbatim, comments stripped),
 * [SegmentNames&Hierarchy] (absent in GTR files: then [BasePosition] names the segments, all
 * roots, and the saved file lists them with parent GLOBAL, which the GTR reader accepts),
 * [BasePosition], one [segment] section of rows "frame Tx Ty Tz Rx Ry Rz SF", [EndOfFile] (junk
 * after it ignored). NumFrames frames are loaded (rows beyond it are ignored, as the reader
 * does), frame-major like the reader, so a file with two bad rows reports the same first one.
 * Channels per segment: Tx Ty Tz Rx Ry Rz SF as written (calibration and rotation units
 * unchanged); the frame-number column of the first segment is kept and written back for every
 * segment. The grammar leaves the frame number, SF and BoneLength free text: a value that is not
 * a number is kept as NaN (written back as "nan"), an absent SF as 1 and an absent BoneLength
 * as 0.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "formats/anim_priv.h"
#include "formats/htr_head.h"
#include "formats/textio.h"

/* Read-ahead of the segments' row cursors together (one per segment, as the reader). */
#define ANIM_HTR_READ_AHEAD ((size_t)4 << 20)

/* A free-text column: its number, NaN when it is not one, dflt when absent. */
static double free_value(const char *tok, double dflt)
{
	double v;
	if (!tok)
		return dflt;
	return fmt_parse_number(tok, &v) == 0 ? v : NAN;
}

/* Frame f of segment i from cursor c into the row of a (frame number kept for segment 0). */
static int read_row(fmt_anim *a, const fmt_htr_head *h, fmt_cursor *c, size_t i, size_t f,
		    fmt_error *err)
{
	char *line, *l = NULL, *ft, *sf;
	double v[6];
	for (;;) {
		int rc = fmt_cursor_next(c, &line, h->path, err);
		if (rc < 0)
			return rc;
		l = rc ? fmt_strip_comment(line) : NULL;
		if (!l || *l)
			break;
	}
	int rc = fmt_htr_head_row(h->path, a->joints[i].name, l, c->lineno, f, v, &ft, &sf, err);
	if (rc < 0)
		return rc;
	double *row = a->data + f * a->n_channels + a->joints[i].ch0;
	memcpy(row, v, sizeof v);
	row[6] = free_value(sf, 1.0);
	if (i == 0)
		a->frame_no[f] = free_value(ft, NAN);
	return 0;
}

/* The joints, base pose and frames of a from h (read) and the file on fd. */
static int load(fmt_anim *a, fmt_htr_head *h, int fd, fmt_error *err)
{
	for (size_t i = 0; i < h->n; i++) {
		const fmt_htr_hseg *g = &h->seg[i];
		int j = fmt_anim_add_joint(a, h->names[i], g->parent);
		if (j < 0) {
			fmt_err_set(err, "%s: out of memory", h->path);
			return -ENOMEM;
		}
		fmt_anim_joint *jt = &a->joints[j];
		memcpy(jt->offset, g->base, sizeof jt->offset);
		memcpy(jt->base_rot, g->base + 3, sizeof jt->base_rot);
		jt->bone_length = g->bone_length;
		jt->nch = 7;
		for (int c = 0; c < 7; c++)
			jt->ch[c] = (unsigned char)c;
		jt->ch0 = (size_t)j * 7;
	}
	a->rate = h->rate;
	a->frame_time = 1.0 / h->rate;
	a->deg_per_unit = h->radians ? 180.0 / M_PI : 1.0;
	a->header = h->header; /* taken */
	a->n_header = h->n_header;
	h->header = NULL;
	h->n_header = 0;
	a->n_channels = 7 * a->n_joints;
	/* every segment has NumFrames rows or more (checked by the grammar), each a line of the
	 * file: the memory is bounded by the file's size, and by this limit */
	if (h->n_frames > ((uint64_t)1 << 34) / (a->n_channels + 1)) {
		fmt_err_set(err, "%s: %llu frames of %zu segments: too many frames for memory",
			    h->path, (unsigned long long)h->n_frames, a->n_joints);
		return -E2BIG;
	}
	a->n_frames = (size_t)h->n_frames;
	a->data = malloc(a->n_frames * a->n_channels * sizeof *a->data);
	a->frame_no = malloc(a->n_frames * sizeof *a->frame_no);
	fmt_cursor *cur = calloc(h->n, sizeof *cur);
	int rc = -ENOMEM;
	if (!a->data || !a->frame_no || !cur) {
		fmt_err_set(err, "%s: out of memory", h->path);
		goto out;
	}
	size_t ahead = ANIM_HTR_READ_AHEAD / h->n; /* between 4 and 64 KiB each */
	ahead = ahead < 4096 ? 4096 : ahead > 65536 ? 65536 : ahead;
	for (size_t i = 0; i < h->n; i++)
		if (fmt_cursor_init(&cur[i], fd, h->seg[i].sec_off, h->seg[i].sec_line, ahead) < 0) {
			fmt_err_set(err, "%s: out of memory", h->path);
			goto out;
		}
	rc = 0;
	for (size_t f = 0; rc == 0 && f < a->n_frames; f++)
		for (size_t i = 0; rc == 0 && i < h->n; i++)
			rc = read_row(a, h, &cur[i], i, f, err);
out:
	for (size_t i = 0; cur && i < h->n; i++)
		fmt_cursor_free(&cur[i]);
	free(cur);
	return rc;
}

int fmt_anim_htr_load(fmt_anim *a, const char *path, int gtr, fmt_error *err)
{
	fmt_htr_head h = { .path = path, .gtr = gtr, .keep_header = 1 };
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path, strerror(e));
		return -e;
	}
	int rc = fmt_htr_head_read(&h, fd, err);
	if (rc == 0)
		rc = load(a, &h, fd, err);
	fmt_htr_head_free(&h);
	close(fd);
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
