/* dsp/classes.c — the default joint-class table (DESIGN.md section 1) and name -> class matching.
 * Matching is fnmatch(3) with FNM_CASEFOLD over each class's patterns, classes tried in table
 * order; the order encodes precedence (fingers before the BVH "*Hand" wrist joint, forearm/elbow
 * before "*Arm" shoulder joint, ...). The table is documented in proto/PROTOCOL.md.
 */
#include "dsp/classes.h"

#include <errno.h>
#include <fnmatch.h>
#include <string.h>
#include <strings.h>

struct class_default {
	const char *name;
	double cutoff_hz;
	double strength_deg;
	const char *match[DSP_CLASS_PATTERNS_MAX]; /* NULL-terminated */
};

/* Matching order. Keep proto/PROTOCOL.md ("Joint classes") in step with this table. */
static const struct class_default class_defaults[] = {
	/* Fingers and the hand proper. "*hand[!_.]*" = something follows "hand" (LeftHandIndex1,
	 * HandTip) but not UE/Blender side suffixes (hand_l, hand.L), which are wrists. */
	{ "hand", 4.0, 2.39e-3,
	  { "*hand[!_.]*", "*finger*", "*index*", "*thumb*", "*pinky*", "*little*", "*palm*",
	    "*knuckle*", "*middle[0-9._]*", "*ring[0-9._]*", "?fin", "?fin?", "?thm", "?thb",
	    "?pnk", "?idx", NULL } },
	/* BVH "LeftHand"/"RightHand" is the wrist joint; Vicon ?WRA/?WRB wrist bar markers. */
	{ "wrist", 2.0, 2.39e-3,
	  { "*wrist*", "*hand", "*hand_[lr]", "*hand.[lr]", "*carpal*", "?wr?", "?wri", NULL } },
	{ "elbow", 2.0, 2.39e-3,
	  { "*forearm*", "*elbow*", "*lowerarm*", "*lowarm*", "*radius*", "*ulna*", "?elb", "?frm",
	    "?fra", NULL } },
	/* BVH "LeftArm" is the shoulder joint, "LeftShoulder" the clavicle: both shoulder. */
	{ "shoulder", 1.0, 2.39e-3,
	  { "*shoulder*", "*collar*", "*clavicle*", "*scapula*", "*humerus*", "*arm",
	    "*arm[0-9_.]*", "*armroll*", "*uparm*", "*upperarm*", "?sho", "?upa", NULL } },
	/* Neck and head (the head rides on the neck's band). */
	{ "neck", 1.0, 2.39e-3,
	  { "*neck*", "*head*", "*skull*", "*jaw*", "?fhd", "?bhd", "c[1-6]", NULL } },
	{ "upper_spine", 0.5, 4.78e-3,
	  { "*spine[1-9]*", "*spine_0[2-9]*", "*chest*", "*thorax*", "*torso*", "*upperback*",
	    "*sternum*", "c7", "t[0-9]", "t1[0-2]", "clav", "strn", "?bak", NULL } },
	{ "waist", 0.5, 4.78e-3,
	  { "*spine", "*spine0", "*spine_01", "*lowerback*", "*waist*", "*abdomen*", "*lumbar*",
	    "*belly*", "l[1-5]", NULL } },
	/* Vicon pelvis markers: ?ASI (anterior), ?PSI (posterior superior iliac spine), SACR. */
	{ "hips", 0.25, 6.37e-3,
	  { "*hips", "*hipcenter*", "*hip_center*", "*pelvis*", "*root*", "?asi", "?psi", "sacr",
	    "sacrum", NULL } },
	{ "other", 2.0, 2.39e-3, { NULL } },
};

static void class_copy_name(char *dst, size_t n, const char *src)
{
	size_t len = strlen(src);
	if (len >= n)
		len = n - 1;
	memcpy(dst, src, len);
	dst[len] = '\0';
}

void dsp_class_table_defaults(dsp_class_table *t)
{
	memset(t, 0, sizeof *t);
	for (size_t i = 0; i < sizeof class_defaults / sizeof class_defaults[0]; i++) {
		const struct class_default *d = &class_defaults[i];
		dsp_class *c = &t->cls[t->n++];
		class_copy_name(c->name, sizeof c->name, d->name);
		c->cutoff_hz = d->cutoff_hz;
		c->strength_deg = d->strength_deg;
		for (size_t k = 0; k < DSP_CLASS_PATTERNS_MAX && d->match[k]; k++)
			class_copy_name(c->match[c->n_match++], DSP_CLASS_PATTERN_MAX, d->match[k]);
	}
}

int dsp_class_table_find(const dsp_class_table *t, const char *name)
{
	if (!name)
		return -1;
	for (size_t i = 0; i < t->n; i++)
		if (strcasecmp(t->cls[i].name, name) == 0)
			return (int)i;
	return -1;
}

int dsp_class_table_match(const dsp_class_table *t, const char *marker, int *matched)
{
	if (marker) {
		for (size_t i = 0; i < t->n; i++) {
			const dsp_class *c = &t->cls[i];
			for (size_t k = 0; k < c->n_match && k < DSP_CLASS_PATTERNS_MAX; k++) {
				if (fnmatch(c->match[k], marker, FNM_CASEFOLD) == 0) {
					if (matched)
						*matched = 1;
					return (int)i;
				}
			}
		}
	}
	if (matched)
		*matched = 0;
	int other = dsp_class_table_find(t, "other");
	if (other >= 0)
		return other;
	return t->n ? (int)t->n - 1 : -1;
}

int dsp_class_table_set(dsp_class_table *t, const char *name, double cutoff_hz)
{
	if (!name || !name[0] || strlen(name) >= DSP_CLASS_NAME_MAX)
		return -EINVAL;
	int i = dsp_class_table_find(t, name);
	if (i >= 0) {
		t->cls[i].cutoff_hz = cutoff_hz;
		return i;
	}
	if (t->n >= DSP_CLASS_MAX)
		return -ENOSPC;
	/* A new class goes before "other" so that "other" stays the catch-all at the end. */
	size_t at = t->n;
	int other = dsp_class_table_find(t, "other");
	if (other >= 0 && (size_t)other == t->n - 1) {
		at = (size_t)other;
		t->cls[t->n] = t->cls[at];
	}
	t->n++;
	dsp_class *c = &t->cls[at];
	memset(c, 0, sizeof *c);
	class_copy_name(c->name, sizeof c->name, name);
	c->cutoff_hz = cutoff_hz;
	c->strength_deg = 2.39e-3;
	return (int)at;
}
