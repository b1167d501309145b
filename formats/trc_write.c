/* formats/trc_write.c — TRC writer (see trc_write.h). */
#include "formats/trc_write.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/textio.h"

struct fmt_trc_writer {
	char **names;
	size_t n;
	double rate;
	char units[4];
	double scale;      /* mm per unit */
	int decimals;
	char *file_name;
	double *rows;      /* (1 + 3n) per frame: t, then positions in mm */
	uint64_t nf, cap;
};

fmt_trc_writer *fmt_trc_writer_create(const char *const *names, size_t n, double rate,
				      const char *units, const char *file_name, fmt_error *err)
{
	if (n == 0 || !(rate > 0) || !isfinite(rate)) {
		fmt_err_set(err, "TRC: %zu markers at %g Hz cannot be written", n, rate);
		return NULL;
	}
	fmt_trc_writer *w = calloc(1, sizeof(*w));
	if (!w || !(w->names = calloc(n, sizeof(char *))))
		goto nomem;
	w->n = n;
	w->rate = rate;
	if (units && !strcasecmp(units, "cm")) {
		snprintf(w->units, sizeof(w->units), "cm");
		w->scale = 10;
		w->decimals = 7;
	} else if (units && !strcasecmp(units, "m")) {
		snprintf(w->units, sizeof(w->units), "m");
		w->scale = 1000;
		w->decimals = 9;
	} else {
		snprintf(w->units, sizeof(w->units), "mm");
		w->scale = 1;
		w->decimals = 6;
	}
	for (size_t i = 0; i < n; i++) {
		if (strpbrk(names[i], "\t\r\n")) {
			fmt_err_set(err, "TRC: marker name '%.40s' holds a tab or newline", names[i]);
			fmt_trc_writer_destroy(&w);
			return NULL;
		}
		if (!(w->names[i] = strdup(names[i])))
			goto nomem;
	}
	if (!(w->file_name = strdup(file_name ? file_name : "out.trc")))
		goto nomem;
	return w;
nomem:
	fmt_err_set(err, "TRC: out of memory");
	fmt_trc_writer_destroy(&w);
	return NULL;
}

int fmt_trc_writer_frame(fmt_trc_writer *w, double t, const double *pos)
{
	size_t per = 1 + 3 * w->n;
	if (w->nf == w->cap) {
		uint64_t c = w->cap ? 2 * w->cap : 256;
		if (c > SIZE_MAX / sizeof(double) / per)
			return -ENOMEM;
		double *r = realloc(w->rows, (size_t)c * per * sizeof(double));
		if (!r)
			return -ENOMEM;
		w->rows = r;
		w->cap = c;
	}
	double *r = w->rows + (size_t)w->nf * per;
	r[0] = t;
	memcpy(r + 1, pos, 3 * w->n * sizeof(double));
	w->nf++;
	return 0;
}

/* v with d decimals (d <= 9), rounded to nearest: the digits of llround(v * 10^d), which is
 * printf's "%.*f" except, at most, in the last digit of exact ties; 6x faster than printf. */
static size_t fixed(char *o, double v, int d)
{
	static const long long p10[10] = { 1, 10, 100, 1000, 10000, 100000, 1000000, 10000000,
					    100000000, 1000000000 };
	double s = v * (double)p10[d];
	if (!(fabs(s) < 9e15)) /* beyond 9e15 / 10^d: exact, at most 24 bytes */
		return (size_t)snprintf(o, 32, "%.17g", v);
	long long q = llround(s);
	char *p = o;
	if (q < 0) {
		*p++ = '-';
		q = -q;
	}
	unsigned long long ip = (unsigned long long)(q / p10[d]), fp = (unsigned long long)(q % p10[d]);
	char tmp[24];
	int n = 0;
	do {
		tmp[n++] = (char)('0' + ip % 10);
		ip /= 10;
	} while (ip);
	while (n)
		*p++ = tmp[--n];
	if (d) {
		*p++ = '.';
		for (int i = d - 1; i >= 0; i--) {
			p[i] = (char)('0' + fp % 10);
			fp /= 10;
		}
		p += d;
	}
	return (size_t)(p - o);
}

int fmt_trc_writer_finish(fmt_trc_writer *w, FILE *f, fmt_error *err)
{
	const char *base = strrchr(w->file_name, '/');
	base = base ? base + 1 : w->file_name;
	fprintf(f, "PathFileType\t4\t(X/Y/Z)\t%s\n", base);
	fprintf(f, "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
		   "OrigDataStartFrame\tOrigNumFrames\n");
	fprintf(f, "%.17g\t%.17g\t%llu\t%zu\t%s\t%.17g\t1\t%llu\n", w->rate, w->rate,
		(unsigned long long)w->nf, w->n, w->units, w->rate, (unsigned long long)w->nf);
	fputs("Frame#\tTime", f);
	for (size_t m = 0; m < w->n; m++)
		fprintf(f, "\t%s\t\t", w->names[m]);
	fputs("\n\t", f);
	for (size_t m = 0; m < w->n; m++)
		fprintf(f, "\tX%zu\tY%zu\tZ%zu", m + 1, m + 1, m + 1);
	fputs("\n\n", f);
	size_t per = 1 + 3 * w->n;
	char *line = malloc(48 + per * 40);
	if (!line) {
		fmt_err_set(err, "TRC: out of memory");
		return -ENOMEM;
	}
	for (uint64_t k = 0; k < w->nf; k++) {
		const double *r = w->rows + (size_t)k * per;
		size_t n = (size_t)snprintf(line, 24, "%llu\t", (unsigned long long)k + 1);
		n += fixed(line + n, r[0], 6);
		for (size_t m = 0; m < w->n; m++) {
			const double *p = r + 1 + 3 * m;
			int miss = !isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]);
			for (int a = 0; a < 3; a++) {
				line[n++] = '\t';
				if (!miss)
					n += fixed(line + n, p[a] / w->scale, w->decimals);
			}
		}
		line[n++] = '\n';
		fwrite(line, 1, n, f);
	}
	free(line);
	if (ferror(f)) {
		fmt_err_set(err, "TRC: write error");
		return -EIO;
	}
	return 0;
}

void fmt_trc_writer_destroy(fmt_trc_writer **wp)
{
	if (!wp || !*wp)
		return;
	fmt_trc_writer *w = *wp;
	if (w->names)
		for (size_t i = 0; i < w->n; i++)
			free(w->names[i]);
	free(w->names);
	free(w->file_name);
	free(w->rows);
	free(w);
	*wp = NULL;
}
