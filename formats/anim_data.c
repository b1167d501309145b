/* formats/anim_data.c — the bottom of the in-memory skeleton animation (formats/anim.h,
 * anim_priv.h): the joint table, rotation offsets, lossless number output and destroy. Used by
 * anim.c (file level) and by the BVH and HTR halves (anim_bvh.c, anim_htr.c); calls none of them.
 */
#include "formats/anim_priv.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "formats/reader_priv.h"

void fmt_anim_put_number(FILE *f, double v)
{
	char buf[40];
	if (v == 0) {
		fputs("0", f);
		return;
	}
	for (int p = 15; p <= 17; p++) {
		snprintf(buf, sizeof buf, "%.*g", p, v);
		if (strtod(buf, NULL) == v)
			break;
	}
	fputs(buf, f);
}

int fmt_anim_add_joint(fmt_anim *a, const char *name, int parent)
{
	if (a->n_joints >= FMT_MAX_MARKERS)
		return -E2BIG;
	fmt_anim_joint *nj = realloc(a->joints, (a->n_joints + 1) * sizeof *nj);
	if (!nj)
		return -ENOMEM;
	a->joints = nj;
	fmt_anim_joint *j = &a->joints[a->n_joints];
	memset(j, 0, sizeof *j);
	j->name = strdup(name);
	if (!j->name)
		return -ENOMEM;
	j->parent = parent;
	j->rot[0] = j->rot[1] = j->rot[2] = -1;
	return (int)a->n_joints++;
}

void fmt_anim_destroy(fmt_anim **a)
{
	if (!a || !*a)
		return;
	fmt_anim *x = *a;
	for (size_t j = 0; j < x->n_joints; j++)
		free(x->joints[j].name);
	free(x->joints);
	free(x->data);
	free(x->frame_no);
	for (size_t i = 0; i < x->n_header; i++)
		free(x->header[i]);
	free(x->header);
	free(x);
	*a = NULL;
}

int fmt_anim_add_rotation(fmt_anim *a, size_t f, size_t j, const double deg[3])
{
	if (!a || f >= a->n_frames || j >= a->n_joints)
		return -EINVAL;
	double *row = a->data + f * a->n_channels;
	int n = 0;
	for (int k = 0; k < 3; k++) {
		int c = a->joints[j].rot[k];
		if (c < 0)
			continue;
		row[c] += deg[k] / a->deg_per_unit;
		n++;
	}
	return n;
}
