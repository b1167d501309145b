/* tests/proto/test_classes.c — the default joint-class table: DESIGN section 1 cut-offs and
 * strengths (exact), name -> class mapping of HTR/BVH/Mixamo/Vicon/Blender names (exact class),
 * precedence (fingers before "*Hand" wrist, forearm before "*Arm"), and table editing.
 */
#include <errno.h>
#include <string.h>

#include "dsp/classes.h"
#include "testutil.h"

static const struct {
	const char *name;
	const char *cls;  /* expected class */
	int matched;      /* expected matched flag */
} cases[] = {
	/* BVH / HTR (Mixamo-style) skeletons */
	{ "Hips", "hips", 1 },            { "Spine", "waist", 1 },
	{ "Spine1", "upper_spine", 1 },   { "Spine2", "upper_spine", 1 },
	{ "Chest", "upper_spine", 1 },    { "Neck", "neck", 1 },
	{ "Head", "neck", 1 },            { "HeadTop_End", "neck", 1 },
	{ "LeftShoulder", "shoulder", 1 }, { "RightShoulder", "shoulder", 1 },
	{ "LeftArm", "shoulder", 1 },     { "RightArm", "shoulder", 1 },
	{ "LeftForeArm", "elbow", 1 },    { "RightForeArm", "elbow", 1 },
	{ "LeftHand", "wrist", 1 },       { "RightHand", "wrist", 1 },
	{ "RightHandIndex1", "hand", 1 }, { "RightHandIndex2", "hand", 1 },
	{ "RightHandIndex3", "hand", 1 }, { "LeftHandThumb1", "hand", 1 },
	{ "LeftHandThumb4", "hand", 1 },  { "RightHandMiddle2", "hand", 1 },
	{ "LeftUpLeg", "other", 0 },      { "RightFoot", "other", 0 },
	{ "LeftToe_End", "other", 0 },
	{ "mixamorig:Hips", "hips", 1 },  { "mixamorig:Spine", "waist", 1 },
	{ "mixamorig:Spine1", "upper_spine", 1 }, { "mixamorig:LeftForeArm", "elbow", 1 },
	{ "mixamorig:RightHand", "wrist", 1 }, { "mixamorig:LeftHandPinky1", "hand", 1 },
	{ "mixamorig:LeftArm", "shoulder", 1 },
	/* case-insensitive */
	{ "HIPS", "hips", 1 },            { "leftforearm", "elbow", 1 },
	/* other rigs (CMU, UE, Blender, the seed HTR files) */
	{ "LowerBack", "waist", 1 },      { "LThumb", "hand", 1 },
	{ "hand_l", "wrist", 1 },         { "hand.R", "wrist", 1 },
	{ "lowerarm_r", "elbow", 1 },     { "upperarm_l", "shoulder", 1 },
	{ "clavicle_l", "shoulder", 1 },  { "spine_01", "waist", 1 },
	{ "spine_03", "upper_spine", 1 }, { "pelvis", "hips", 1 },
	{ "index_01_l", "hand", 1 },      { "f_ring.01.L", "hand", 1 },
	{ "Bone.002", "other", 0 },       { "Armature", "other", 0 },
	{ "R_lowerWrist", "wrist", 1 },   { "R_lowerHand", "wrist", 1 },
	{ "R_lowerElbow", "elbow", 1 },   { "R_lowerForearm", "elbow", 1 },
	{ "R_shoulderBlade", "shoulder", 1 }, { "R_lowerPinky1", "hand", 1 },
	{ "right_finger3", "hand", 1 },   { "waist", "waist", 1 },
	{ "Center_pelvis", "hips", 1 },   { "left_knee", "other", 0 },
	/* Vicon plug-in-gait markers */
	{ "RWRA", "wrist", 1 },  { "RWRB", "wrist", 1 },  { "LWRA", "wrist", 1 },
	{ "LWRB", "wrist", 1 },  { "LELB", "elbow", 1 },  { "RELB", "elbow", 1 },
	{ "LFRM", "elbow", 1 },  { "RSHO", "shoulder", 1 }, { "LSHO", "shoulder", 1 },
	{ "RUPA", "shoulder", 1 }, { "LASI", "hips", 1 },  { "RASI", "hips", 1 },
	{ "LPSI", "hips", 1 },   { "RPSI", "hips", 1 },   { "SACR", "hips", 1 },
	{ "C7", "upper_spine", 1 }, { "T10", "upper_spine", 1 }, { "CLAV", "upper_spine", 1 },
	{ "STRN", "upper_spine", 1 }, { "RBAK", "upper_spine", 1 }, { "LFHD", "neck", 1 },
	{ "RFHD", "neck", 1 },   { "LBHD", "neck", 1 },   { "RBHD", "neck", 1 },
	{ "RFIN", "hand", 1 },   { "LFIN", "hand", 1 },   { "RTHM", "hand", 1 },
	{ "LKNE", "other", 0 },  { "RANK", "other", 0 },  { "LTOE", "other", 0 },
	{ "M3", "other", 0 },
};

static void test_defaults(void)
{
	static const struct {
		const char *name;
		double fc, strength;
	} want[] = {
		{ "hips", 0.25, 6.37e-3 },  { "waist", 0.5, 4.78e-3 },   { "upper_spine", 0.5, 4.78e-3 },
		{ "neck", 1.0, 2.39e-3 },   { "shoulder", 1.0, 2.39e-3 }, { "elbow", 2.0, 2.39e-3 },
		{ "wrist", 2.0, 2.39e-3 },  { "hand", 4.0, 2.39e-3 },    { "other", 2.0, 2.39e-3 },
	};
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	CHECK(t.n == 9, "default table has %zu classes, want 9", t.n);
	for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
		int k = dsp_class_table_find(&t, want[i].name);
		CHECK(k >= 0, "class %s missing", want[i].name);
		if (k < 0)
			continue;
		CHECK_NEAR(t.cls[k].cutoff_hz, want[i].fc, 0, want[i].name);
		CHECK_NEAR(t.cls[k].strength_deg, want[i].strength, 0, want[i].name);
	}
	CHECK(strcmp(t.cls[t.n - 1].name, "other") == 0, "last class is %s", t.cls[t.n - 1].name);
	CHECK(t.cls[t.n - 1].n_match == 0, "other has %zu patterns", t.cls[t.n - 1].n_match);
	CHECK(dsp_class_table_find(&t, "WRIST") == dsp_class_table_find(&t, "wrist"),
	      "find is case-insensitive");
	CHECK(dsp_class_table_find(&t, "nope") == -1, "unknown class -> -1");
	CHECK(dsp_class_table_find(&t, NULL) == -1, "NULL -> -1");
}

static void test_mapping(void)
{
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	size_t n = sizeof cases / sizeof cases[0];
	CHECK(n >= 40, "only %zu names", n);
	for (size_t i = 0; i < n; i++) {
		int matched = -1;
		int k = dsp_class_table_match(&t, cases[i].name, &matched);
		CHECK(k >= 0 && strcmp(t.cls[k].name, cases[i].cls) == 0,
		      "%s -> %s, want %s", cases[i].name, k >= 0 ? t.cls[k].name : "(none)",
		      cases[i].cls);
		CHECK(matched == cases[i].matched, "%s: matched %d, want %d", cases[i].name, matched,
		      cases[i].matched);
	}
	fprintf(stderr, "mapped %zu names\n", n);
	CHECK(dsp_class_table_match(&t, "x", NULL) == dsp_class_table_find(&t, "other"),
	      "NULL matched pointer accepted");
}

static void test_set(void)
{
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	int k = dsp_class_table_set(&t, "jaw", 3.0);
	CHECK(k == 8, "new class at index %d, want 8 (before other)", k);
	CHECK(strcmp(t.cls[9].name, "other") == 0, "other stays last");
	CHECK(t.n == 10, "n %zu", t.n);
	CHECK_NEAR(t.cls[8].cutoff_hz, 3.0, 0, "jaw cut-off");
	CHECK(dsp_class_table_set(&t, "WRIST", 2.5) == dsp_class_table_find(&t, "wrist"),
	      "replace by name");
	int w = dsp_class_table_find(&t, "wrist");
	CHECK_NEAR(t.cls[w].cutoff_hz, 2.5, 0, "wrist replaced");
	CHECK(t.cls[w].n_match > 0, "patterns kept on replace");
	CHECK(dsp_class_table_set(&t, "", 1.0) == -EINVAL, "empty name");
	CHECK(dsp_class_table_set(&t, "0123456789012345678901234567890123", 1.0) == -EINVAL,
	      "name too long");
	int r = 0;
	for (int i = 0; i < DSP_CLASS_MAX; i++) {
		char nm[16];
		snprintf(nm, sizeof nm, "c%d", i);
		r = dsp_class_table_set(&t, nm, 1.0);
		if (r < 0)
			break;
	}
	CHECK(r == -ENOSPC, "full table -> -ENOSPC (got %d)", r);
	CHECK(t.n == DSP_CLASS_MAX, "n %zu", t.n);
	CHECK(strcmp(t.cls[t.n - 1].name, "other") == 0, "other still last when full");
}

int main(void)
{
	test_defaults();
	test_mapping();
	test_set();
	return test_done("proto_classes");
}
