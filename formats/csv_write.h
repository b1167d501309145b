/* formats/csv_write.h — marker CSV writer, the inverse of the CSV reader: header
 * "time,<m>_x,<m>_y,<m>_z,...", then one row per frame. Numbers are written with "%.17g", which
 * round-trips every double exactly through strtod; NaN is written as an empty cell.
 */
#ifndef MOCAP_FORMATS_CSV_WRITE_H
#define MOCAP_FORMATS_CSV_WRITE_H

#include <stddef.h>
#include <stdio.h>

typedef struct fmt_csv_writer fmt_csv_writer;

/* Write the header for n markers to f (borrowed: the caller keeps and closes it; it must stay
 * open until destroy). names: n non-empty names without ',', '"', CR or LF and without leading or
 * trailing blanks (read, not kept).
 * Returns NULL with errno = EINVAL (bad name, n == 0, NULL), ENOMEM, or EIO (write failed). */
fmt_csv_writer *fmt_csv_writer_create(FILE *f, const char *const *names, size_t n);

/* Write one row: time t (seconds, finite) and pos[3*n] in mm (NaN = missing; a marker with any
 * NaN coordinate is read back as missing). Returns 0, -EINVAL (non-finite t, or an infinite
 * coordinate: nothing is written) or -EIO (the stream reported an error). Does not allocate. */
int fmt_csv_writer_write(fmt_csv_writer *w, double t, const double *pos);

/* Flush f. Returns 0 or -EIO. */
int fmt_csv_writer_flush(fmt_csv_writer *w);

/* Free the writer (does not close f). Accepts NULL and *w == NULL; sets *w to NULL. */
void fmt_csv_writer_destroy(fmt_csv_writer **w);

#endif
