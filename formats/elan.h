/* formats/elan.h — writer of ELAN time-series files: a CSV that ELAN's CSV time-series reader
 * accepts (first row a '#' comment header, comma-separated, no quoting, time in seconds with fixed
 * decimals on every row, NaN for missing), the matching <name>_tsconf.xml (one tracksource with
 * the time column and the CSVServiceProvider, one track per data column with units, a range from
 * the data and a colour) and, on request, a minimal <name>.eaf that links both (no annotations:
 * the data is the linked time series). fmt_elan_create writes under temporary names renamed by
 * fmt_elan_finish, so a failed run leaves nothing behind; fmt_elan_create_live (a recorder) writes
 * the CSV in place, one write per row, and the tsconf and eaf at once and on each fmt_elan_sync
 * (through a temporary file and a rename), so a crash leaves valid files up to the last row (the
 * tsconf's ranges up to the last sync).
 */
#ifndef MOCAP_FORMATS_ELAN_H
#define MOCAP_FORMATS_ELAN_H

#include <stddef.h>

#include "formats/reader.h"

typedef struct fmt_elan fmt_elan;

/* Start DIR/<name>.csv with ncols data columns (names and units copied; names must not contain
 * ',', '"', CR or LF). rate: the frame rate (whole number of Hz -> "Continuous Rate", else
 * "Discontinuous Rate"). eaf: also write DIR/<name>.eaf at finish. Returns NULL with err filled. */
fmt_elan *fmt_elan_create(const char *dir, const char *name, const char *const *cols,
			  const char *const *units, size_t ncols, double rate, int eaf,
			  fmt_error *err);

/* The same, for a recorder: DIR/<name>.csv is written in place (created or truncated), and
 * <name>_tsconf.xml (and <name>.eaf) are written now, complete. */
fmt_elan *fmt_elan_create_live(const char *dir, const char *name, const char *const *cols,
			       const char *const *units, size_t ncols, double rate, int eaf,
			       fmt_error *err);

/* One row: t seconds, vals[ncols] (NaN = missing). 0 or negative errno (sticky: -ENOSPC on a
 * full disk, -EIO when unknown; a live writer's row is in the file when 0 is returned). */
int fmt_elan_row(fmt_elan *w, double t, const double *vals);

/* Live writers only: rewrite the tsconf with the ranges so far (temporary file + rename; about
 * 330 bytes per column). 0 or negative errno with err naming the file that failed. */
int fmt_elan_sync(fmt_elan *w, fmt_error *err);

/* Close the CSV, write the tsconf (and eaf), rename everything into place (live: the last sync
 * and close). 0 or negative errno with err filled. The writer is finished either way; destroy it
 * afterwards. */
int fmt_elan_finish(fmt_elan *w, fmt_error *err);

/* Free; an unfinished writer removes its temporary files (a live one leaves its files as they
 * are). Accepts NULL / *w == NULL. */
void fmt_elan_destroy(fmt_elan **w);

/* Paths of the files (valid until destroy): csv, tsconf, eaf ("" when not written). */
const char *fmt_elan_csv_path(const fmt_elan *w);
const char *fmt_elan_tsconf_path(const fmt_elan *w);
const char *fmt_elan_eaf_path(const fmt_elan *w);

#endif
