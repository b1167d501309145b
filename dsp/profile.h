/* dsp/profile.h — region-2 ("enlivening") profile: per joint class, the RMS of the markers'
 * region-2 motion in mm and the rotation it corresponds to by the small-angle rule
 * theta ~= d / r (r = lever arm: segment length to the parent, mean over frames).
 * Shared by mocap-enliven (offline and live) and mocapd's `profile` control call, so both give
 * the same numbers. Pure: allocation only in dsp_profile_lever_create, no I/O.
 */
#ifndef MOCAP_DSP_PROFILE_H
#define MOCAP_DSP_PROFILE_H

#include <stddef.h>

#include "dsp/classes.h"

/* Accumulates each marker's mean distance to its parent marker (its lever arm).
 * With a hierarchy (parents[i] = parent index, -1 = root) the parent is given; without one
 * (parents NULL) it is guessed once, at the first frame where the markers are present: the
 * nearest marker of the next class up the chain hand -> wrist -> elbow -> shoulder -> neck ->
 * upper_spine -> waist -> hips (skipping classes with no marker; "other" and unknown classes take
 * the nearest marker of any class). A root (no parent) uses the mean distance to its children. */
typedef struct dsp_profile_lever dsp_profile_lever;

/* n markers; parents: n indices or NULL (copied); classes: n class names (borrowed, only read
 * here, may be NULL when parents is given). Returns NULL on n == 0, a parent index out of range
 * or out of memory. Caller owns the result (dsp_profile_lever_destroy). */
dsp_profile_lever *dsp_profile_lever_create(size_t n, const int *parents,
					    const char *const *classes);

/* Accepts NULL and *l == NULL; sets *l to NULL. */
void dsp_profile_lever_destroy(dsp_profile_lever **l);

/* Add one frame: pos[3n] mm, NaN = missing (that pair is skipped). O(n), no allocation. */
void dsp_profile_lever_push(dsp_profile_lever *l, const double *pos);

/* Lever arm per marker into out[n] (mm): mean distance to the parent (to the children for a
 * root); NaN when never measured or shorter than 1e-6 mm. */
void dsp_profile_lever_get(const dsp_profile_lever *l, double *out);

/* Parent used for marker i (given or guessed; -1 root or not yet guessed). */
int dsp_profile_lever_parent(const dsp_profile_lever *l, size_t i);

typedef struct dsp_profile_entry {
	char cls[DSP_CLASS_NAME_MAX];   /* class name */
	double band_lo_hz;              /* the class's cut-off (region 1/2 edge) */
	double band_hi_hz;              /* the noise floor (region 2/3 edge), 12 by default */
	double rms_mm;                  /* sqrt(mean over the class's markers of region2_mm^2) */
	double rms_deg;                 /* sqrt(mean over markers of (region2_mm / lever_mm)^2), in
					 * degrees; NaN when no marker has a lever arm */
	double lever_mm;                /* mean lever arm of the markers used for rms_deg */
	double seed_deg;                /* the class table's strength_deg (the seed's value) */
	size_t n_markers;               /* markers with a finite region-2 value */
} dsp_profile_entry;

/* Aggregate per class, in class-table order, only classes with at least one marker.
 * classes: n class names; cutoff_hz: n per-marker cut-offs or NULL (the table's); when given,
 * band_lo_hz is the smallest cut-off among the class's markers. region2_mm: n per-marker
 * region-2 RMS (dsp_engine_profile: mean of the 3 axes), NaN = unknown (skipped). lever_mm: n
 * lever arms or NULL (then rms_deg is NaN). Writes up to max entries, *n_out = count.
 * Returns 0, -EINVAL on NULL arguments, -ENOSPC when max is too small (nothing partial). */
int dsp_profile_compute(const dsp_class_table *t, double noise_floor_hz, size_t n,
			const char *const *classes, const double *cutoff_hz,
			const double *region2_mm, const double *lever_mm,
			dsp_profile_entry *out, size_t max, size_t *n_out);

/* The seed's table (DESIGN.md section 1) as a profile: every class of t with rms_deg =
 * seed_deg = strength_deg, rms_mm and lever_mm NaN, n_markers 0. Same return rules. */
int dsp_profile_seed(const dsp_class_table *t, double noise_floor_hz, dsp_profile_entry *out,
		     size_t max, size_t *n_out);

#endif
