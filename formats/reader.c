/* formats/reader.c — fmt_reader front end: format detection (content first, then extension),
 * dispatch to the per-format back-end, the common bookkeeping (names, parents, units, frame
 * count) and destruction. Detection looks at the first 512 bytes: a C3D header has 0x50 as its
 * second byte; the text formats are told apart by their first significant token (a leading
 * '[' means HTR or GTR: the HTR back-end tells them apart by FileType/DataType).
 */
#include "formats/reader_priv.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "formats/textio.h"
#include "formats/units.h"

static const struct {
	fmt_format f;
	const char *name;
	const fmt_backend *be;
} formats[] = {
	{ FMT_CSV, "csv", &fmt_csv_backend },
	{ FMT_HTR, "htr", &fmt_htr_backend },
	{ FMT_BVH, "bvh", &fmt_bvh_backend },
	{ FMT_TRC, "trc", &fmt_trc_backend },
	{ FMT_C3D, "c3d", &fmt_c3d_backend },
	{ FMT_GTR, "gtr", &fmt_htr_backend },
	{ FMT_XDF, "xdf", &fmt_xdf_backend },
};
#define N_FORMATS (sizeof(formats) / sizeof(formats[0]))

const char *fmt_format_name(fmt_format f)
{
	if (f == FMT_AUTO)
		return "auto";
	for (size_t i = 0; i < N_FORMATS; i++)
		if (formats[i].f == f)
			return formats[i].name;
	return "unknown";
}

int fmt_format_parse(const char *name)
{
	if (!name)
		return -1;
	if (strcasecmp(name, "auto") == 0)
		return FMT_AUTO;
	for (size_t i = 0; i < N_FORMATS; i++)
		if (strcasecmp(name, formats[i].name) == 0)
			return (int)formats[i].f;
	return -1;
}

static const fmt_backend *backend_of(fmt_format f)
{
	for (size_t i = 0; i < N_FORMATS; i++)
		if (formats[i].f == f)
			return formats[i].be;
	return NULL;
}

/* Skip a UTF-8 BOM, blank space and '#' comment lines; return the first significant byte. */
static const char *first_significant(const char *s, const char *end)
{
	if (end - s >= 3 && (unsigned char)s[0] == 0xef && (unsigned char)s[1] == 0xbb &&
	    (unsigned char)s[2] == 0xbf)
		s += 3;
	while (s < end) {
		if (isspace((unsigned char)*s)) {
			s++;
		} else if (*s == '#') {
			while (s < end && *s != '\n')
				s++;
		} else {
			return s;
		}
	}
	return NULL;
}

static int starts_ci(const char *s, const char *end, const char *word)
{
	size_t n = strlen(word);
	return (size_t)(end - s) >= n && strncasecmp(s, word, n) == 0;
}

static fmt_format detect_content(const unsigned char *buf, size_t n)
{
	/* C3D: byte 0 = first parameter block (usually 2), byte 1 = 0x50 key. Text files never
	 * have 'P' (0x50) as their second byte after a byte that is not printable. */
	if (n >= 2 && buf[1] == 0x50 && buf[0] >= 1 && buf[0] < 0x20)
		return FMT_C3D;
	if (n >= 4 && memcmp(buf, "XDF:", 4) == 0)
		return FMT_XDF;
	const char *s = (const char *)buf, *end = s + n;
	const char *p = first_significant(s, end);
	if (!p)
		return FMT_AUTO;
	if (*p == '[')
		return FMT_HTR;
	if (starts_ci(p, end, "HIERARCHY"))
		return FMT_BVH;
	if (starts_ci(p, end, "PathFileType"))
		return FMT_TRC;
	if (starts_ci(p, end, "time,"))
		return FMT_CSV;
	return FMT_AUTO;
}

static fmt_format detect_extension(const char *path)
{
	const char *dot = strrchr(path, '.');
	const char *slash = strrchr(path, '/');
	if (!dot || (slash && dot < slash))
		return FMT_AUTO;
	int f = fmt_format_parse(dot + 1);
	return f > 0 ? (fmt_format)f : FMT_AUTO;
}

static int detect(const char *path, fmt_format *out, fmt_error *err)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path, strerror(e));
		return -e;
	}
	struct stat sb;
	if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
		fclose(f);
		fmt_err_set(err, "%s: is a directory", path);
		return -EISDIR;
	}
	unsigned char buf[512];
	size_t n = fread(buf, 1, sizeof(buf), f);
	int bad = ferror(f);
	fclose(f);
	if (bad) {
		fmt_err_set(err, "%s: read error", path);
		return -EIO;
	}
	fmt_format fm = detect_content(buf, n);
	if (fm == FMT_AUTO)
		fm = detect_extension(path);
	if (fm == FMT_AUTO) {
		fmt_err_set(err, "%s: %s", path,
			    n == 0 ? "empty file" : "unknown file format (give the format explicitly)");
		return n == 0 ? -ENODATA : -EPROTONOSUPPORT;
	}
	*out = fm;
	return 0;
}

int fmt_format_detect(const char *path, fmt_format *out, fmt_error *err)
{
	if (err)
		err->msg[0] = '\0';
	if (!path || !out) {
		fmt_err_set(err, "(null): no path");
		return -EINVAL;
	}
	return detect(path, out, err);
}

fmt_reader *fmt_reader_open(const char *path, fmt_format fmt, const fmt_options *opt,
			    fmt_error *err)
{
	if (err)
		err->msg[0] = '\0';
	if (!path) {
		fmt_err_set(err, "(null): no path");
		return NULL;
	}
	if (fmt == FMT_AUTO && detect(path, &fmt, err) < 0)
		return NULL;
	const fmt_backend *be = backend_of(fmt);
	if (!be) {
		fmt_err_set(err, "%s: unsupported format %d", path, (int)fmt);
		return NULL;
	}
	fmt_options defaults = { 0 };
	if (!opt)
		opt = &defaults;
	if (!(opt->rate >= 0) || !isfinite(opt->rate)) {
		fmt_err_set(err, "%s: rate override %g is not a positive number", path, opt->rate);
		return NULL;
	}
	fmt_reader *r = calloc(1, sizeof(*r));
	if (!r || !(r->path = strdup(path))) {
		free(r);
		fmt_err_set(err, "%s: out of memory", path);
		return NULL;
	}
	r->be = be;
	r->info.format = fmt;
	fmt_reader_set_units(r, "mm");
	/* BVH and marker CSV have no unit field; XDF's back-end decides for itself */
	r->info.units_assumed = fmt == FMT_BVH || fmt == FMT_CSV;
	if (opt->units && !(fmt_units_mm(opt->units) > 0)) {
		fmt_err_set(err, "%s: unit '%s' is not mm, cm, m or in", path, opt->units);
		fmt_reader_destroy(&r);
		return NULL;
	}
	if (be->open(r, opt, err) < 0) {
		fmt_reader_destroy(&r);
		return NULL;
	}
	if (opt->rate > 0)
		r->info.rate = opt->rate;
	if (!(r->info.rate > 0) || !isfinite(r->info.rate)) {
		fmt_err_set(err, "%s: frame rate %g is not a positive number", path, r->info.rate);
		fmt_reader_destroy(&r);
		return NULL;
	}
	r->assumed_scale = 1.0;
	if (r->info.units_assumed) {
		fmt_reader_set_units(r, opt->units ? opt->units : "mm");
		/* back-ends without a unit field deliver the numbers as written */
		if (fmt != FMT_XDF)
			r->assumed_scale = fmt_units_mm(r->units);
	}
	r->info.names = (const char *const *)r->names;
	r->info.parents = r->parents;
	r->info.units = r->units;
	return r;
}

const fmt_info *fmt_reader_info(const fmt_reader *r)
{
	return r ? &r->info : NULL;
}

int fmt_reader_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	if (!r || !pos) {
		fmt_err_set(err, "fmt_reader_next: NULL argument");
		return -EINVAL;
	}
	if (r->done)
		return 0;
	double tt = (double)r->frame / r->info.rate;
	int rc = r->be->next(r, pos, &tt, err);
	if (rc <= 0) {
		r->done = 1;
		return rc;
	}
	/* every reader's positions pass here, after its unit scaling and forward kinematics;
	 * the unit assumed for files that declare none (--units) is applied here, and the
	 * range is checked after it */
	long bad = fmt_units_to_mm(pos, 3 * r->info.n_markers, r->assumed_scale);
	if (bad >= 0) {
		size_t m = (size_t)bad / 3;
		fmt_err_set(err, "%s: frame %llu: marker '%s' %c: %g mm after unit scaling is "
			    "outside +-%g mm", r->path, (unsigned long long)r->frame,
			    r->names && r->names[m] ? r->names[m] : "?", 'x' + (int)(bad % 3),
			    pos[bad], FMT_MAX_ABS_MM);
		r->done = 1;
		return -ERANGE;
	}
	r->frame++;
	if (t)
		*t = tt;
	return 1;
}

void fmt_reader_destroy(fmt_reader **rp)
{
	if (!rp || !*rp)
		return;
	fmt_reader *r = *rp;
	if (r->be && r->be->close)
		r->be->close(r);
	if (r->names) {
		for (size_t i = 0; i < r->info.n_markers; i++)
			free(r->names[i]);
		free(r->names);
	}
	free(r->parents);
	free(r->path);
	free(r);
	*rp = NULL;
}
