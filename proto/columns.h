/* proto/columns.h — the per-marker columns of the column files the tools write from frames
 * (mocap-clean --csv / --elan, mocap-sub --csv / --elan): their name suffixes and units, in
 * order. A frame's row is time, then per marker x, y, z (mm), speed (mm/s), accel (mm/s^2), and
 * with the raw columns (mocap-clean --elan-raw) raw_speed, raw_accel of the unfiltered input.
 */
#ifndef MOCAP_PROTO_COLUMNS_H
#define MOCAP_PROTO_COLUMNS_H

#include <stddef.h>

#define PROTO_COLUMNS 5       /* per marker: x y z speed accel */
#define PROTO_COLUMNS_RAW 7   /* ... raw_speed raw_accel */

/* "_x" "_y" "_z" "_speed" "_accel" "_raw_speed" "_raw_accel" */
extern const char *const proto_column_suffix[PROTO_COLUMNS_RAW];
/* "mm" "mm" "mm" "mm/s" "mm/s^2" "mm/s" "mm/s^2" */
extern const char *const proto_column_unit[PROTO_COLUMNS_RAW];

/* The column names <marker><suffix> and units of nm markers, per (PROTO_COLUMNS or
 * PROTO_COLUMNS_RAW) columns each, marker-major. marker(ud, m) gives marker m's name (NULL is
 * written as ""). The caller owns names (n strings and the array) and units (the array; its
 * strings are static); free both with proto_columns_free. */
typedef struct proto_columns {
	size_t n;
	char **names;
	const char **units;
} proto_columns;

/* 0, or -ENOMEM (c is then empty) or -EINVAL (per out of range). */
int proto_columns_make(proto_columns *c, size_t nm, size_t per,
		       const char *(*marker)(const void *ud, size_t m), const void *ud);

/* Frees what proto_columns_make made; c is left empty. */
void proto_columns_free(proto_columns *c);

#endif
