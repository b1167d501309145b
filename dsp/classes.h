/* dsp/classes.h — joint classes: default cut-offs and region-2 strengths (DESIGN.md section 1), and the
 * mapping of marker/segment names to classes by case-insensitive glob patterns (fnmatch with '*',
 * '?', '[...]'), first matching class in table order wins, unmatched names fall to "other".
 * Pure: no allocation, no I/O (fnmatch only).
 */
#ifndef MOCAP_DSP_CLASSES_H
#define MOCAP_DSP_CLASSES_H

#include <stddef.h>

#define DSP_CLASS_MAX 32          /* classes in one table */
#define DSP_CLASS_NAME_MAX 32     /* bytes incl. NUL */
#define DSP_CLASS_PATTERNS_MAX 32 /* patterns per class */
#define DSP_CLASS_PATTERN_MAX 64  /* bytes incl. NUL */

typedef struct dsp_class {
	char name[DSP_CLASS_NAME_MAX];          /* "hips", "waist", "upper_spine", ... */
	double cutoff_hz;                       /* region-1 / region-2 edge */
	double strength_deg;                    /* default region-2 noise strength (avatar noise) */
	size_t n_match;
	char match[DSP_CLASS_PATTERNS_MAX][DSP_CLASS_PATTERN_MAX];
} dsp_class;

typedef struct dsp_class_table {
	size_t n;
	dsp_class cls[DSP_CLASS_MAX];
} dsp_class_table;

/* The default table, in matching order: hand (fingers) before wrist before elbow, ..., and
 * "other" last with no patterns. Names: hips waist upper_spine neck shoulder elbow wrist hand other. */
void dsp_class_table_defaults(dsp_class_table *t);

/* Index of the class called name (case-insensitive), or -1. */
int dsp_class_table_find(const dsp_class_table *t, const char *name);

/* Index of the class whose patterns match marker (first in table order). When nothing matches,
 * returns the index of "other" (or the last class if there is none) and sets *matched = 0;
 * otherwise *matched = 1. matched may be NULL. */
int dsp_class_table_match(const dsp_class_table *t, const char *marker, int *matched);

/* Add or replace a class by name. Returns its index, -ENOSPC when the table is full, -EINVAL on a
 * name that is empty or too long. Patterns are left untouched when replacing (set n_match). */
int dsp_class_table_set(dsp_class_table *t, const char *name, double cutoff_hz);

#endif
