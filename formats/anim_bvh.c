/* formats/anim_bvh.c — BVH into and out of fmt_anim. Loaded through the BVH position reader
 * (bvh.c and its views in bvh.h), so mocap-enliven and mocap-clean accept and reject the same
 * files: one parser, the grammar documented in bvh.c. Written back with tab indentation, the
 * same joint order, channel lists and frame time (kept as read, so the rate does not drift).
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/anim_priv.h"
#include "formats/bvh.h"
#include "formats/textio.h"

static const char *const CH_NAMES[7] = { "Xposition", "Yposition", "Zposition",
					 "Xrotation", "Yrotation", "Zrotation", "Scale" };

int fmt_anim_bvh_load(fmt_anim *a, const char *path, fmt_error *err)
{
	fmt_reader *r = fmt_reader_open(path, FMT_BVH, NULL, err);
	if (!r)
		return -EINVAL;
	const fmt_info *in = fmt_reader_info(r);
	double *pos = NULL;
	int rc = 0;
	for (size_t i = 0; i < in->n_markers; i++) {
		fmt_bvh_joint bj;
		if ((rc = fmt_bvh_joint_get(r, i, &bj)) < 0)
			goto done;
		int k = fmt_anim_add_joint(a, in->names[i], bj.parent);
		if (k < 0) {
			rc = k;
			fmt_err_set(err, "%s: %s", path, strerror(-k));
			goto done;
		}
		fmt_anim_joint *j = &a->joints[k];
		j->is_end = bj.is_end;
		memcpy(j->offset, bj.offset, sizeof(j->offset));
		j->nch = bj.nch;
		for (int c = 0; c < bj.nch; c++)
			j->ch[c] = bj.ch[c]; /* FMT_BVH_* are the fmt_anim_channel numbers */
		j->ch0 = bj.ch_off;
	}
	a->n_channels = fmt_bvh_channels(r);
	a->frame_time = fmt_bvh_frame_time(r);
	a->rate = 1.0 / a->frame_time;
	a->n_frames = (size_t)in->n_frames;
	if (a->n_channels && a->n_frames > ((size_t)1 << 34) / a->n_channels) {
		fmt_err_set(err, "%s: %zu frames of %zu values: too many for memory", path,
			    a->n_frames, a->n_channels);
		rc = -E2BIG;
		goto done;
	}
	a->data = malloc((a->n_frames * a->n_channels + 1) * sizeof *a->data);
	pos = malloc((3 * in->n_markers + 1) * sizeof *pos);
	if (!a->data || !pos) {
		rc = -ENOMEM;
		fmt_err_set(err, "%s: out of memory", path);
		goto done;
	}
	for (size_t f = 0; f < a->n_frames; f++) {
		double t;
		rc = fmt_reader_next(r, pos, &t, err);
		if (rc == 0) {
			fmt_err_set(err, "%s: the file ends after %zu frames", path, f);
			rc = -EINVAL;
		}
		if (rc < 0)
			goto done;
		memcpy(a->data + f * a->n_channels, fmt_bvh_values(r),
		       a->n_channels * sizeof *a->data);
	}
	rc = 0;
done:
	free(pos);
	fmt_reader_destroy(&r);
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
