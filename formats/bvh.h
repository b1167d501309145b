/* formats/bvh.h — what the BVH position reader (bvh.c, a formats/reader.h back-end) shows besides
 * positions: the hierarchy it parsed and each frame's channel values as written. The animation
 * loader (anim_bvh.c) reads BVH through it, so the two accept and reject the same files: one
 * grammar, the one documented at the top of bvh.c. Private to formats/. */
#ifndef MOCAP_FORMATS_BVH_H
#define MOCAP_FORMATS_BVH_H

#include <stddef.h>

#include "formats/reader.h"

/* Channel kinds in CHANNELS order; the same numbers as fmt_anim_channel (formats/anim.h). */
enum { FMT_BVH_XPOS, FMT_BVH_YPOS, FMT_BVH_ZPOS, FMT_BVH_XROT, FMT_BVH_YROT, FMT_BVH_ZROT };

typedef struct fmt_bvh_joint {
	int parent;             /* joint index, -1 for a ROOT */
	int is_end;             /* End Site (named "<parent>_End" in the reader's names) */
	double offset[3];       /* OFFSET as written */
	int nch;                /* channels, 0..6 */
	unsigned char ch[6];    /* FMT_BVH_* in listed order */
	size_t ch_off;          /* index of its first channel in a frame's values */
} fmt_bvh_joint;

/* For r opened as FMT_BVH (else 0 / -EINVAL / NULL): channels per frame; "Frame Time:" as read
 * (seconds); joint i (file order, as the reader's names and parents) into *out (0 or -EINVAL);
 * the channel values of the frame fmt_reader_next returned last (fmt_bvh_channels of them,
 * borrowed until the next call; NULL before the first frame). */
size_t fmt_bvh_channels(const fmt_reader *r);
double fmt_bvh_frame_time(const fmt_reader *r);
int fmt_bvh_joint_get(const fmt_reader *r, size_t i, fmt_bvh_joint *out);
const double *fmt_bvh_values(const fmt_reader *r);

#endif
