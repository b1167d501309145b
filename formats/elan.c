/* formats/elan.c — ELAN CSV + tsconf (+ eaf) writer (see elan.h). Column ranges are tracked while
 * rows are written, so the tsconf can give each track a range from the data. A live writer appends
 * the CSV in place and rewrites the (small) tsconf through a temporary file on each sync. */
#include "formats/elan.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

struct fmt_elan {
	FILE *csv;
	size_t n;
	char **cols, **units;
	double *lo, *hi;
	double rate;
	int eaf, finished;
	int live;            /* fmt_elan_create_live: written in place, tsconf by fmt_elan_sync */
	int err;             /* errno of the first failed CSV write (live) */
	char path_csv[PATH_MAX], path_ts[PATH_MAX], path_eaf[PATH_MAX];
	char tmp_csv[PATH_MAX + 16];
	char name[256];
};

static void seterr(fmt_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void seterr(fmt_error *err, const char *fmt, ...)
{
	if (!err)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
	va_end(ap);
}

static int write_tsconf(fmt_elan *w, const char *tmp);
static int write_eaf(fmt_elan *w, const char *tmp);
static int replace_file(fmt_elan *w, int (*write)(fmt_elan *, const char *), const char *path,
			fmt_error *err);

static fmt_elan *create(const char *dir, const char *name, const char *const *cols,
			const char *const *units, size_t ncols, double rate, int eaf, int live,
			fmt_error *err)
{
	if (!dir || !name || !*name || !cols || ncols == 0 || !(rate > 0)) {
		seterr(err, "%.400s: invalid ELAN output arguments", dir ? dir : "");
		return NULL;
	}
	for (size_t i = 0; i < ncols; i++)
		if (!cols[i] || !*cols[i] || strpbrk(cols[i], ",\"\r\n")) {
			seterr(err, "%.200s: ELAN column name '%.200s' is empty or has ',', '\"' or a line break",
			       name, cols[i] ? cols[i] : "");
			return NULL;
		}
	fmt_elan *w = calloc(1, sizeof(*w));
	if (!w)
		goto oom;
	w->n = ncols;
	w->rate = rate;
	w->eaf = eaf;
	w->live = live;
	snprintf(w->name, sizeof(w->name), "%s", name);
	char absdir[PATH_MAX];
	if (!realpath(dir, absdir)) {
		seterr(err, "%.400s: %s", dir, strerror(errno));
		free(w);
		return NULL;
	}
	if ((size_t)snprintf(w->path_csv, sizeof(w->path_csv), "%s/%s.csv", absdir, name) >= sizeof(w->path_csv) ||
	    (size_t)snprintf(w->path_ts, sizeof(w->path_ts), "%s/%s_tsconf.xml", absdir, name) >= sizeof(w->path_ts) ||
	    (size_t)snprintf(w->path_eaf, sizeof(w->path_eaf), "%s/%s.eaf", absdir, name) >= sizeof(w->path_eaf)) {
		seterr(err, "%.200s/%.200s: path too long", dir, name);
		free(w);
		return NULL;
	}
	if (!eaf)
		w->path_eaf[0] = 0;
	snprintf(w->tmp_csv, sizeof(w->tmp_csv), "%s.tmp", w->path_csv);
	w->cols = calloc(ncols, sizeof(char *));
	w->units = calloc(ncols, sizeof(char *));
	w->lo = malloc(ncols * sizeof(double));
	w->hi = malloc(ncols * sizeof(double));
	if (!w->cols || !w->units || !w->lo || !w->hi)
		goto oom_free;
	for (size_t i = 0; i < ncols; i++) {
		w->cols[i] = strdup(cols[i]);
		w->units[i] = strdup(units && units[i] ? units[i] : "");
		if (!w->cols[i] || !w->units[i])
			goto oom_free;
		w->lo[i] = INFINITY;
		w->hi[i] = -INFINITY;
	}
	w->csv = fopen(live ? w->path_csv : w->tmp_csv, "w");
	if (!w->csv) {
		seterr(err, "%.400s: %s", w->path_csv, strerror(errno));
		fmt_elan_destroy(&w);
		return NULL;
	}
	/* live: every row reaches the file in one write(2) as it is written (a row of the widest
	 * table fits the buffer), so a kill -9 leaves whole rows */
	if (live && setvbuf(w->csv, NULL, _IOLBF, 1 << 20) != 0)
		goto oom_free;
	errno = 0;
	fputs("#time", w->csv);
	for (size_t i = 0; i < ncols; i++)
		fprintf(w->csv, ",%s", w->cols[i]);
	if (fputc('\n', w->csv) == EOF || (live && fflush(w->csv) != 0)) {
		seterr(err, "%.400s: %s", w->path_csv, strerror(errno ? errno : EIO));
		fmt_elan_destroy(&w);
		return NULL;
	}
	if (live && (replace_file(w, write_tsconf, w->path_ts, err) < 0 ||
		     (eaf && replace_file(w, write_eaf, w->path_eaf, err) < 0))) {
		fmt_elan_destroy(&w);
		return NULL;
	}
	return w;
oom_free:
	fmt_elan_destroy(&w);
oom:
	seterr(err, "%.400s: out of memory", name);
	return NULL;
}

fmt_elan *fmt_elan_create(const char *dir, const char *name, const char *const *cols,
			  const char *const *units, size_t ncols, double rate, int eaf,
			  fmt_error *err)
{
	return create(dir, name, cols, units, ncols, rate, eaf, 0, err);
}

fmt_elan *fmt_elan_create_live(const char *dir, const char *name, const char *const *cols,
			       const char *const *units, size_t ncols, double rate, int eaf,
			       fmt_error *err)
{
	return create(dir, name, cols, units, ncols, rate, eaf, 1, err);
}

int fmt_elan_row(fmt_elan *w, double t, const double *vals)
{
	if (w->finished || !w->csv)
		return -EINVAL;
	if (w->err)
		return -w->err;
	errno = 0;
	fprintf(w->csv, "%.6f", t);
	for (size_t i = 0; i < w->n; i++) {
		double v = vals[i];
		if (isfinite(v)) {
			fprintf(w->csv, ",%.6f", v);
			if (v < w->lo[i])
				w->lo[i] = v;
			if (v > w->hi[i])
				w->hi[i] = v;
		} else {
			fputs(",NaN", w->csv);
		}
	}
	if (fputc('\n', w->csv) == EOF || ferror(w->csv)) {
		w->err = errno > 0 ? errno : EIO;
		return -w->err;
	}
	return 0;
}

static void xml_text(FILE *f, const char *s)
{
	for (; *s; s++) {
		switch (*s) {
		case '&': fputs("&amp;", f); break;
		case '<': fputs("&lt;", f); break;
		case '>': fputs("&gt;", f); break;
		case '"': fputs("&quot;", f); break;
		case '\'': fputs("&apos;", f); break;
		default: fputc(*s, f);
		}
	}
}

/* file:// URL of an absolute path, percent-encoding all but unreserved characters and '/'. */
static void url_of(FILE *f, const char *path)
{
	fputs("file://", f);
	for (const unsigned char *p = (const unsigned char *)path; *p; p++) {
		if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
		    strchr("/-._~", *p))
			fputc(*p, f);
		else
			fprintf(f, "%%%02X", *p);
	}
}

static void iso_now(char *buf, size_t len)
{
	time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(buf, len, "%Y-%m-%dT%H:%M:%S+00:00", &tm);
}

static const char *const palette[] = {
	"0,0,255", "255,0,0", "0,160,0", "255,128,0", "128,0,160", "0,160,160", "160,160,0", "96,96,96",
};

static int write_tsconf(fmt_elan *w, const char *tmp)
{
	errno = 0;
	FILE *f = fopen(tmp, "w");
	if (!f)
		return -errno;
	char date[40];
	iso_now(date, sizeof(date));
	int whole = fabs(w->rate - round(w->rate)) < 1e-9;
	fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<timeseries date=\"%s\" version=\"1.0\">\n",
		date);
	fprintf(f, "    <tracksource sample-type=\"%s\" source-url=\"",
		whole ? "Continuous Rate" : "Discontinuous Rate");
	url_of(f, w->path_csv);
	fputs("\" time-column=\"0\">\n", f);
	fputs("        <property key=\"provider\" "
	      "value=\"mpi.eudico.client.annotator.timeseries.csv.CSVServiceProvider\"/>\n", f);
	for (size_t i = 0; i < w->n; i++) {
		double lo = w->lo[i], hi = w->hi[i];
		if (!(lo <= hi))
			lo = hi = 0;
		if (lo == hi) {
			lo -= 1;
			hi += 1;
		}
		fputs("        <track derivative=\"0\" name=\"", f);
		xml_text(f, w->cols[i]);
		fputs("\">\n            <property key=\"detect-range\" value=\"false\"/>\n", f);
		fprintf(f, "            <sample-position>\n                <pos col=\"%zu\" row=\"0\"/>\n"
			   "            </sample-position>\n            <description/>\n            <units>",
			i + 1);
		xml_text(f, w->units[i]);
		fprintf(f, "</units>\n            <range max=\"%.6f\" min=\"%.6f\"/>\n            <color>%s</color>\n"
			   "        </track>\n",
			hi, lo, palette[i % (sizeof(palette) / sizeof(palette[0]))]);
	}
	fputs("    </tracksource>\n</timeseries>\n", f);
	int bad = ferror(f);
	if (fclose(f) != 0 || bad)
		return -(errno > 0 ? errno : EIO);
	return 0;
}

static int write_eaf(fmt_elan *w, const char *tmp)
{
	errno = 0;
	FILE *f = fopen(tmp, "w");
	if (!f)
		return -errno;
	char date[40];
	iso_now(date, sizeof(date));
	fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
		   "<ANNOTATION_DOCUMENT AUTHOR=\"mocapd\" DATE=\"%s\" FORMAT=\"3.0\" VERSION=\"3.0\" "
		   "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
		   "xsi:noNamespaceSchemaLocation=\"http://www.mpi.nl/tools/elan/EAFv3.0.xsd\">\n"
		   "    <HEADER MEDIA_FILE=\"\" TIME_UNITS=\"milliseconds\">\n",
		date);
	fputs("        <LINKED_FILE_DESCRIPTOR LINK_URL=\"", f);
	url_of(f, w->path_csv);
	fputs("\" MIME_TYPE=\"text/plain\" RELATIVE_LINK_URL=\"./", f);
	xml_text(f, w->name);
	fputs(".csv\"/>\n        <LINKED_FILE_DESCRIPTOR LINK_URL=\"", f);
	url_of(f, w->path_ts);
	fputs("\" MIME_TYPE=\"text/xml\" RELATIVE_LINK_URL=\"./", f);
	xml_text(f, w->name);
	fputs("_tsconf.xml\"/>\n    </HEADER>\n    <TIME_ORDER/>\n"
	      "    <TIER LINGUISTIC_TYPE_REF=\"default-lt\" TIER_ID=\"default\"/>\n"
	      "    <LINGUISTIC_TYPE GRAPHIC_REFERENCES=\"false\" LINGUISTIC_TYPE_ID=\"default-lt\" "
	      "TIME_ALIGNABLE=\"true\"/>\n</ANNOTATION_DOCUMENT>\n", f);
	int bad = ferror(f);
	if (fclose(f) != 0 || bad)
		return -(errno > 0 ? errno : EIO);
	return 0;
}

/* Write path through path.tmp with write(), renamed over path when complete. */
static int replace_file(fmt_elan *w, int (*write)(fmt_elan *, const char *), const char *path,
			fmt_error *err)
{
	char tmp[PATH_MAX + 16];
	snprintf(tmp, sizeof(tmp), "%s.tmp", path);
	int r = write(w, tmp);
	if (r == 0 && rename(tmp, path) != 0)
		r = -errno;
	if (r < 0) {
		seterr(err, "%.400s: %s", path, strerror(-r));
		unlink(tmp);
	}
	return r;
}

int fmt_elan_sync(fmt_elan *w, fmt_error *err)
{
	if (!w->live || w->finished || !w->csv)
		return -EINVAL;
	if (w->err || fflush(w->csv) != 0 || ferror(w->csv)) {
		if (!w->err)
			w->err = errno > 0 ? errno : EIO;
		seterr(err, "%.400s: %s", w->path_csv, strerror(w->err));
		return -w->err;
	}
	return replace_file(w, write_tsconf, w->path_ts, err);
}

int fmt_elan_finish(fmt_elan *w, fmt_error *err)
{
	if (w->live) {
		int r = fmt_elan_sync(w, err);
		w->finished = 1;
		int bad = fclose(w->csv) != 0;
		w->csv = NULL;
		if (r == 0 && bad) {
			r = -(errno > 0 ? errno : EIO);
			seterr(err, "%.400s: %s", w->path_csv, strerror(-r));
		}
		return r;
	}
	if (w->finished)
		return -EINVAL;
	w->finished = 1;
	int bad = ferror(w->csv);
	int r = fclose(w->csv) != 0 || bad ? -EIO : 0;
	w->csv = NULL;
	char tts[PATH_MAX + 16], teaf[PATH_MAX + 16];
	snprintf(tts, sizeof(tts), "%s.tmp", w->path_ts);
	snprintf(teaf, sizeof(teaf), "%s.tmp", w->path_eaf);
	if (r == 0)
		r = write_tsconf(w, tts);
	if (r == 0 && w->eaf)
		r = write_eaf(w, teaf);
	if (r == 0 && (rename(w->tmp_csv, w->path_csv) != 0 || rename(tts, w->path_ts) != 0 ||
		       (w->eaf && rename(teaf, w->path_eaf) != 0)))
		r = -errno;
	if (r < 0) {
		seterr(err, "%.400s: %s", w->path_csv, strerror(-r));
		unlink(w->tmp_csv);
		unlink(tts);
		if (w->eaf)
			unlink(teaf);
	}
	return r;
}

void fmt_elan_destroy(fmt_elan **wp)
{
	if (!wp || !*wp)
		return;
	fmt_elan *w = *wp;
	if (w->csv) {
		fclose(w->csv);
		if (!w->live) /* a live recording stays: it is valid up to its last row */
			unlink(w->tmp_csv);
	}
	if (w->cols)
		for (size_t i = 0; i < w->n; i++)
			free(w->cols[i]);
	if (w->units)
		for (size_t i = 0; i < w->n; i++)
			free(w->units[i]);
	free(w->cols);
	free(w->units);
	free(w->lo);
	free(w->hi);
	free(w);
	*wp = NULL;
}

const char *fmt_elan_csv_path(const fmt_elan *w)
{
	return w->path_csv;
}

const char *fmt_elan_tsconf_path(const fmt_elan *w)
{
	return w->path_ts;
}

const char *fmt_elan_eaf_path(const fmt_elan *w)
{
	return w->path_eaf;
}
