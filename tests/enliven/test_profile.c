/* tests/enliven/test_profile.c — dsp/profile: lever arms with a hierarchy and with guessed
 * parents (class chain), roots taking their children's mean, and the class aggregation against
 * hand-computed values (RMS over markers; theta = d / r in degrees), tolerance 1e-12 relative.
 */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "dsp/profile.h"
#include "tests/testutil.h"

int main(void)
{
	/* hips(0) at origin, spine(1) 100 above, shoulder(2) 300 above + 150 right, wrist(3)
	 * 250 right of it, and an unknown "prop"(4) next to the wrist. */
	const char *cls[5] = { "hips", "upper_spine", "shoulder", "wrist", "other" };
	double pos[15] = { 0, 0, 0, 0, 100, 0, 150, 400, 0, 400, 400, 0, 410, 400, 0 };
	int parents[5] = { -1, 0, 1, 2, 3 };
	double lev[5];

	dsp_profile_lever *l = dsp_profile_lever_create(5, parents, cls);
	CHECK(l != NULL, "create with hierarchy");
	dsp_profile_lever_push(l, pos);
	pos[10] += 0.0;
	dsp_profile_lever_push(l, pos);
	dsp_profile_lever_get(l, lev);
	CHECK_NEAR(lev[1], 100.0, 1e-9, "spine segment");
	CHECK_NEAR(lev[2], sqrt(150.0 * 150 + 300.0 * 300), 1e-9, "shoulder segment");
	CHECK_NEAR(lev[3], 250.0, 1e-9, "wrist segment");
	CHECK_NEAR(lev[0], 100.0, 1e-9, "root: mean of its children's segments");
	dsp_profile_lever_destroy(&l);
	CHECK(l == NULL, "destroy nulls");

	int badp[5] = { -1, 0, 1, 2, 7 };
	CHECK(dsp_profile_lever_create(5, badp, cls) == NULL, "parent out of range rejected");

	/* Guessed: wrist -> shoulder (no elbow), shoulder -> upper_spine, spine -> hips, other ->
	 * nearest marker (the wrist). A frame with a missing marker is not used for guessing. */
	l = dsp_profile_lever_create(5, NULL, cls);
	double miss[15];
	memcpy(miss, pos, sizeof miss);
	miss[0] = NAN;
	dsp_profile_lever_push(l, miss);
	CHECK(dsp_profile_lever_parent(l, 3) == -1, "no guess from an incomplete frame");
	dsp_profile_lever_push(l, pos);
	CHECK(dsp_profile_lever_parent(l, 3) == 2, "wrist's parent guessed: shoulder (got %d)",
	      dsp_profile_lever_parent(l, 3));
	CHECK(dsp_profile_lever_parent(l, 2) == 1, "shoulder's parent guessed: upper spine");
	CHECK(dsp_profile_lever_parent(l, 1) == 0, "spine's parent guessed: hips");
	CHECK(dsp_profile_lever_parent(l, 0) == -1, "hips: root");
	CHECK(dsp_profile_lever_parent(l, 4) == 3, "other: nearest marker");
	dsp_profile_lever_get(l, lev);
	CHECK_NEAR(lev[4], 10.0, 1e-9, "other's lever");
	dsp_profile_lever_destroy(&l);

	/* Aggregation. Two wrists: 0.01 mm over 250 mm and 0.02 mm over 200 mm. */
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	const char *c2[4] = { "wrist", "wrist", "hips", "wrist" };
	double r2[4] = { 0.01, 0.02, 0.011, NAN }, lv[4] = { 250, 200, NAN, 100 };
	double cut[4] = { 2.0, 1.5, 0.25, 2.0 };
	dsp_profile_entry e[DSP_CLASS_MAX];
	size_t n = 0;
	CHECK(dsp_profile_compute(&t, 12.0, 4, c2, cut, r2, lv, e, DSP_CLASS_MAX, &n) == 0, "compute");
	CHECK(n == 2, "two classes present (got %zu)", n);
	const dsp_profile_entry *w = strcmp(e[0].cls, "wrist") == 0 ? &e[0] : &e[1];
	const dsp_profile_entry *h = w == &e[0] ? &e[1] : &e[0];
	double want_mm = sqrt((0.01 * 0.01 + 0.02 * 0.02) / 2);
	double want_deg = sqrt((pow(0.01 / 250, 2) + pow(0.02 / 200, 2)) / 2) * 180 / M_PI;
	CHECK_NEAR(w->rms_mm, want_mm, 1e-12 * want_mm, "wrist rms_mm");
	CHECK_NEAR(w->rms_deg, want_deg, 1e-12 * want_deg, "wrist rms_deg");
	CHECK_NEAR(w->lever_mm, 225.0, 1e-9, "wrist mean lever");
	CHECK(w->n_markers == 2, "NaN marker skipped");
	CHECK_NEAR(w->band_lo_hz, 1.5, 0, "band starts at the smallest cut-off");
	CHECK_NEAR(w->band_hi_hz, 12.0, 0, "band ends at the noise floor");
	CHECK_NEAR(w->seed_deg, 2.39e-3, 0, "seed value");
	CHECK(isnan(h->rms_deg) && h->rms_mm == 0.011, "hips without lever: mm only");
	CHECK(dsp_profile_compute(&t, 12.0, 4, c2, cut, r2, lv, e, 1, &n) == -ENOSPC, "ENOSPC");
	CHECK(dsp_profile_compute(&t, 12.0, 4, NULL, cut, r2, lv, e, 9, &n) == -EINVAL, "EINVAL");
	CHECK(dsp_profile_seed(&t, 12.0, e, DSP_CLASS_MAX, &n) == 0 && n == t.n, "seed table");
	CHECK_NEAR(e[dsp_class_table_find(&t, "hips")].rms_deg, 6.37e-3, 0, "seed hips");
	return test_done("test_profile");
}
