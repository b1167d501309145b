/* formats/elan.h — writer of ELAN time-series files: a CSV that ELAN's CSV time-series reader
 * accepts (first row a '#' comment header, comma-separated, no quoting, time in seconds with fixed
 * decimals on every row, NaN for missing), the matching <name>_tsconf.xml (one tracksource with
 * the time column and the CSVServiceProvider, one track per data column with units, a range from
 * the data and a colour) and, on request, a minimal <name>.eaf that links both. Files are written
 * under temporary names and renamed by fmt_elan_finish, so a failed run leaves nothing behind.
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

/* One row: t seconds, vals[ncols] (NaN = missing). 0 or -EIO. */
int fmt_elan_row(fmt_elan *w, double t, const double *vals);

/* Close the CSV, write the tsconf (and eaf), rename everything into place. 0 or negative errno
 * with err filled. The writer is finished either way; destroy it afterwards. */
int fmt_elan_finish(fmt_elan *w, fmt_error *err);

/* Free; an unfinished writer removes its temporary files. Accepts NULL / *w == NULL. */
void fmt_elan_destroy(fmt_elan **w);

/* Paths of the files (valid until destroy): csv, tsconf, eaf ("" when not written). */
const char *fmt_elan_csv_path(const fmt_elan *w);
const char *fmt_elan_tsconf_path(const fmt_elan *w);
const char *fmt_elan_eaf_path(const fmt_elan *w);

#endif
