/* formats/anim.h — rotation-level skeleton animation (BVH, HTR) loaded whole into memory, for
 * tools that edit joint rotations (mocap-enliven apply) and write the file back with the same
 * structure: same joints, parents, offsets/base pose, channel order, units, frame count and
 * rate; HTR header keys are kept verbatim. Values are kept in the file's own units.
 * The position readers (formats/reader.h) are the way to get marker positions; this is not a
 * streaming reader: memory is n_frames * n_channels doubles. No logging: errors come back as
 * one line "FILE:LINE: what" in fmt_error.
 */
#ifndef MOCAP_FORMATS_ANIM_H
#define MOCAP_FORMATS_ANIM_H

#include <stddef.h>
#include <stdio.h>

#include "formats/reader.h"

typedef enum fmt_anim_channel {
	FMT_CH_XPOS = 0, FMT_CH_YPOS, FMT_CH_ZPOS,
	FMT_CH_XROT, FMT_CH_YROT, FMT_CH_ZROT,
	FMT_CH_SCALE,           /* HTR bone scale factor (SF column) */
} fmt_anim_channel;

#define FMT_ANIM_MAX_CH 7

typedef struct fmt_anim_joint {
	char *name;             /* owned; BVH End Sites are named "<parent>_End" like the reader */
	int parent;             /* joint index, -1 = root (HTR parent GLOBAL) */
	int is_end;             /* BVH End Site: no channels */
	double offset[3];       /* BVH OFFSET / HTR base translation, file units */
	double base_rot[3];     /* HTR base Rx Ry Rz in rotation units (BVH: 0) */
	double bone_length;     /* HTR BoneLength (BVH: 0) */
	int nch;                /* channels of this joint, 0..7 */
	unsigned char ch[FMT_ANIM_MAX_CH]; /* fmt_anim_channel in file order */
	size_t ch0;             /* column of its first channel in a frame row */
	int rot[3];             /* row column of its X, Y, Z rotation channel, -1 when absent */
} fmt_anim_joint;

typedef struct fmt_anim {
	fmt_format format;      /* FMT_BVH or FMT_HTR */
	double rate;            /* frames per second */
	double frame_time;      /* BVH "Frame Time:" as read (s); HTR 1/rate */
	double deg_per_unit;    /* rotation unit in degrees: 1 (degrees) or 180/pi (HTR radians) */
	size_t n_joints;
	fmt_anim_joint *joints; /* owned, in file order (BVH: depth first) */
	size_t n_channels;      /* values per frame row */
	size_t n_frames;
	double *data;           /* owned: n_frames * n_channels, frame-major */
	double *frame_no;       /* owned: HTR frame-number column of the first segment, else NULL */
	size_t n_header;
	char **header;          /* owned: HTR [Header] lines (comments stripped) in file order */
} fmt_anim;

/* Load path (fmt FMT_AUTO: by content, "HIERARCHY" = BVH, "[Header]" = HTR). Returns NULL and
 * fills err on failure. Caller owns the result (fmt_anim_destroy). */
fmt_anim *fmt_anim_load(const char *path, fmt_format fmt, fmt_error *err);

/* Write a to path in its own format (numbers as the shortest text that reads back to the same
 * double, at most 17 significant digits). Returns 0 or negative errno with err filled. */
int fmt_anim_save(const fmt_anim *a, const char *path, fmt_error *err);

/* Accepts NULL and *a == NULL; sets *a to NULL. */
void fmt_anim_destroy(fmt_anim **a);

/* Add deg[0..2] degrees to the X, Y and Z rotation channels of joint j in frame f (converted
 * to the file's rotation unit; an absent channel is skipped). Returns the number of channels
 * changed (0..3), or -EINVAL for an index out of range. The Euler angles are offset directly:
 * for small offsets the joint turns by about |deg| (first order), whatever the Euler order. */
int fmt_anim_add_rotation(fmt_anim *a, size_t f, size_t j, const double deg[3]);

#endif
