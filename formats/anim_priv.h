/* formats/anim_priv.h — what the halves of formats/anim.h share inside formats/: the BVH and
 * HTR loaders and writers (anim_bvh.c, anim_htr.c, called by anim.c) and the joint table and
 * number output they call (anim_data.c). Private to formats/. */
#ifndef MOCAP_FORMATS_ANIM_PRIV_H
#define MOCAP_FORMATS_ANIM_PRIV_H

#include <stdio.h>

#include "formats/anim.h"

/* anim_bvh.c, anim_htr.c: load into a (format, deg_per_unit set), write a to f. gtr: the file
 * was opened as GTR (FMT_GTR), as the position reader takes it. */
int fmt_anim_bvh_load(fmt_anim *a, const char *path, fmt_error *err);
int fmt_anim_htr_load(fmt_anim *a, const char *path, int gtr, fmt_error *err);
int fmt_anim_bvh_save(const fmt_anim *a, FILE *f);
int fmt_anim_htr_save(const fmt_anim *a, FILE *f);
/* anim_data.c. Print v as the shortest of %.15g / %.16g / %.17g that round-trips. */
void fmt_anim_put_number(FILE *f, double v);
/* Append a joint (name copied); returns its index or negative errno. */
int fmt_anim_add_joint(fmt_anim *a, const char *name, int parent);

#endif
