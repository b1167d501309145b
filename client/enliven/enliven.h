/* client/enliven/enliven.h — shared parts of mocap-enliven: the profile (load/save JSON, the seed's
 * default, side-by-side table) and the `profile` subcommand (enliven_profile.c).
 */
#ifndef MOCAP_CLIENT_ENLIVEN_H
#define MOCAP_CLIENT_ENLIVEN_H

#include <stdio.h>

#include "dsp/classes.h"
#include "dsp/profile.h"

#define PROG "mocap-enliven"

typedef struct enliven_profile {
	size_t n;
	dsp_profile_entry e[DSP_CLASS_MAX];
} enliven_profile;

/* The seed's table (DESIGN.md section 1), band [fc, 12]. */
void enliven_profile_default(enliven_profile *p);

/* Load a profile JSON {class: {band_hz:[lo,hi], rms_deg, rms_mm?}}; prints a one-line error
 * naming the file and field and returns 1 on failure, 0 on success. */
int enliven_profile_load(enliven_profile *p, const char *path);

/* Write the profile JSON to f. Returns 0 or 1 (error printed). */
int enliven_profile_write(const enliven_profile *p, FILE *f);

/* Print the measured profile beside the seed's table. */
void enliven_profile_table(const enliven_profile *p, FILE *f);

/* Entry of class name, or NULL. */
const dsp_profile_entry *enliven_profile_find(const enliven_profile *p, const char *cls);

/* `mocap-enliven profile ...` (argv[0] = "profile"). Exit status 0/1/2. */
int enliven_cmd_profile(int argc, char **argv);

/* Parse a finite number; 0 or -1. */
int enliven_parse_double(const char *s, double *out);

#endif
