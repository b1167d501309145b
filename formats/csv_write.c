/* formats/csv_write.c — marker CSV writer. "%.17g" gives 17 significant digits, enough for any
 * IEEE double to survive a print/strtod round trip bit for bit (DBL_DECIMAL_DIG = 17).
 */
#include "formats/csv_write.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct fmt_csv_writer {
	FILE *f;        /* borrowed output stream */
	size_t n;       /* markers per row */
};

fmt_csv_writer *fmt_csv_writer_create(FILE *f, const char *const *names, size_t n)
{
	if (!f || !names || n == 0) {
		errno = EINVAL;
		return NULL;
	}
	for (size_t i = 0; i < n; i++) {
		const char *nm = names[i];
		size_t len = nm ? strlen(nm) : 0;
		/* the reader trims blanks around header cells: such names would not round-trip */
		if (!len || strpbrk(nm, ",\"\r\n") || nm[0] == ' ' || nm[0] == '\t' ||
		    nm[len - 1] == ' ' || nm[len - 1] == '\t') {
			errno = EINVAL;
			return NULL;
		}
	}
	fmt_csv_writer *w = calloc(1, sizeof(*w));
	if (!w) {
		errno = ENOMEM;
		return NULL;
	}
	w->f = f;
	w->n = n;
	fputs("time", f);
	for (size_t i = 0; i < n; i++)
		fprintf(f, ",%s_x,%s_y,%s_z", names[i], names[i], names[i]);
	fputc('\n', f);
	if (ferror(f)) {
		free(w);
		errno = EIO;
		return NULL;
	}
	return w;
}

int fmt_csv_writer_write(fmt_csv_writer *w, double t, const double *pos)
{
	if (!w || !pos || !isfinite(t))
		return -EINVAL;
	for (size_t i = 0; i < 3 * w->n; i++)
		if (isinf(pos[i]))
			return -EINVAL;
	FILE *f = w->f;
	fprintf(f, "%.17g", t);
	for (size_t i = 0; i < 3 * w->n; i++) {
		if (isnan(pos[i]))
			fputc(',', f);
		else
			fprintf(f, ",%.17g", pos[i]);
	}
	fputc('\n', f);
	return ferror(f) ? -EIO : 0;
}

int fmt_csv_writer_flush(fmt_csv_writer *w)
{
	if (!w)
		return -EINVAL;
	return (fflush(w->f) != 0 || ferror(w->f)) ? -EIO : 0;
}

void fmt_csv_writer_destroy(fmt_csv_writer **w)
{
	if (!w || !*w)
		return;
	free(*w);
	*w = NULL;
}
