/* formats/reader_priv.h — what the format back-ends share with the dispatcher (reader.c).
 * A back-end fills the common fmt_reader (names, parents, rate, units) in its open function
 * and keeps its own state behind r->state. Internal to formats/: not part of the public API.
 */
#ifndef MOCAP_FORMATS_READER_PRIV_H
#define MOCAP_FORMATS_READER_PRIV_H

#include "formats/reader.h"

/* Upper bound on markers per file: a header asking for more is rejected before allocation. */
#define FMT_MAX_MARKERS 100000
/* Upper bound on frames announced by a header (about 100 h at 240 Hz). */
#define FMT_MAX_FRAMES ((uint64_t)100000000)

typedef struct fmt_backend {
	fmt_format format;
	/* Fill r (names via fmt_reader_set_names, rate, units, n_frames) and r->state.
	 * Return 0 or negative errno with err filled. On failure close() is still called. */
	int (*open)(fmt_reader *r, const fmt_options *opt, fmt_error *err);
	int (*next)(fmt_reader *r, double *pos, double *t, fmt_error *err);
	void (*close)(fmt_reader *r);   /* free r->state (may be NULL or half built) */
} fmt_backend;

struct fmt_reader {
	fmt_info info;          /* returned by fmt_reader_info; names/parents point below */
	const fmt_backend *be;  /* the format's functions */
	void *state;            /* back-end state, owned by the back-end */
	char *path;             /* owned copy of the path (for error messages) */
	char **names;           /* n_markers owned strings */
	int *parents;           /* n_markers parents or NULL; owned */
	char units[16];         /* info.units points here */
	uint64_t frame;         /* frames returned so far */
	double assumed_scale;   /* mm per unit applied by the front end when units_assumed */
	int done;               /* end reached or a fatal error seen */
};

/* Allocate r->names for n markers (all NULL) and, when with_parents, r->parents (all -1).
 * Returns 0, -E2BIG (n > FMT_MAX_MARKERS, err filled) or -ENOMEM. */
int fmt_reader_alloc_markers(fmt_reader *r, size_t n, int with_parents, fmt_error *err);

/* r->names[i] = copy of s[0..len). Returns 0 or -ENOMEM (err filled). */
int fmt_reader_set_name(fmt_reader *r, size_t i, const char *s, size_t len, fmt_error *err);

/* Check that r->names[0..n_markers) are unique. Returns 0, or -EEXIST with *first < *second
 * the indices of one duplicated pair, or -ENOMEM. O(n log n). */
int fmt_reader_find_duplicate(const fmt_reader *r, size_t *first, size_t *second);

/* Set r->units (truncated to fit). */
void fmt_reader_set_units(fmt_reader *r, const char *units);

/* Millimetres per unit for "mm", "cm", "m" (case-insensitive), 0 when unknown. */
double fmt_units_scale(const char *units);

extern const fmt_backend fmt_csv_backend;
extern const fmt_backend fmt_htr_backend;
extern const fmt_backend fmt_bvh_backend;
extern const fmt_backend fmt_trc_backend;
extern const fmt_backend fmt_c3d_backend;
extern const fmt_backend fmt_xdf_backend;

#endif
