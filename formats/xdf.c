/* formats/xdf.c — XDF container reader and clock synchronisation (see xdf.h).
 * The file is read into memory once; a cursor walks it chunk by chunk and every count, length
 * and index is checked against the chunk's end (itself checked against the file's) before use.
 */
#include "formats/xdf.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "formats/textio.h"

typedef struct cur {
	const unsigned char *base;  /* file start (offsets in errors are from here) */
	size_t pos, end;            /* cursor and limit (the chunk's end) */
	size_t fsize;               /* the file's size */
} cur;

static const char *const fmt_names[] = { "", "float32", "double64", "string", "int8", "int16",
					 "int32", "int64" };

const char *fmt_xdf_format_name(fmt_xdf_format f)
{
	return f >= FMT_XDF_FLOAT32 && f <= FMT_XDF_INT64 ? fmt_names[f] : "unknown";
}

static size_t value_size(fmt_xdf_format f)
{
	static const size_t sz[] = { 0, 4, 8, 0, 1, 2, 4, 8 };
	return f >= FMT_XDF_FLOAT32 && f <= FMT_XDF_INT64 ? sz[f] : 0;
}

static uint64_t rd_le(const unsigned char *p, int n)
{
	uint64_t v = 0;
	for (int i = n - 1; i >= 0; i--)
		v = (v << 8) | p[i];
	return v;
}

static double rd_f64(const unsigned char *p)
{
	uint64_t u = rd_le(p, 8);
	double d;
	memcpy(&d, &u, sizeof(d));
	return d;
}

static float rd_f32(const unsigned char *p)
{
	uint32_t u = (uint32_t)rd_le(p, 4);
	float f;
	memcpy(&f, &u, sizeof(f));
	return f;
}

/* A varlen integer: one byte 1, 4 or 8, then that many bytes. */
static int rd_varlen(const fmt_xdf *x, cur *c, uint64_t *v, const char *what, fmt_error *err)
{
	if (c->pos >= c->end) {
		fmt_err_set(err, "%s: offset %zu: %s: cut short (no length byte)", x->path, c->pos, what);
		return -EPROTO;
	}
	int n = c->base[c->pos];
	if (n != 1 && n != 4 && n != 8) {
		fmt_err_set(err, "%s: offset %zu: %s: length-of-length byte %d is not 1, 4 or 8",
			    x->path, c->pos, what, n);
		return -EPROTO;
	}
	if (c->end - c->pos - 1 < (size_t)n) {
		fmt_err_set(err, "%s: offset %zu: %s: cut short (%d-byte count)", x->path, c->pos,
			    what, n);
		return -EPROTO;
	}
	*v = rd_le(c->base + c->pos + 1, n);
	c->pos += 1 + (size_t)n;
	return 0;
}

static char *dup_text(const unsigned char *p, size_t n)
{
	char *s = malloc(n + 1);
	if (s) {
		memcpy(s, p, n);
		s[n] = '\0';
	}
	return s;
}

/* ---- minimal XML: element text by tag name (the LSL headers are attribute-free) ---- */

static void unescape(const char *s, size_t n, char *out, size_t outsz)
{
	static const struct { const char *e; char c; } ents[] = {
		{ "&lt;", '<' }, { "&gt;", '>' }, { "&amp;", '&' }, { "&quot;", '"' }, { "&apos;", '\'' },
	};
	size_t k = 0;
	/* trim blanks */
	while (n && (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r'))
		s++, n--;
	while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
		n--;
	for (size_t i = 0; i < n && k + 1 < outsz;) {
		int done = 0;
		if (s[i] == '&')
			for (size_t e = 0; e < sizeof(ents) / sizeof(ents[0]); e++) {
				size_t l = strlen(ents[e].e);
				if (n - i >= l && strncmp(s + i, ents[e].e, l) == 0) {
					out[k++] = ents[e].c;
					i += l;
					done = 1;
					break;
				}
			}
		if (!done)
			out[k++] = s[i++];
	}
	if (outsz)
		out[k] = '\0';
}

/* First <tag>text</tag> in [s, e); *open_end/close: text range. Self-closing <tag/> = empty. */
static int find_elem(const char *s, const char *e, const char *tag, const char **ts,
		     const char **te, const char **after)
{
	size_t tl = strlen(tag);
	for (const char *p = s; p && p < e; p++) {
		p = memchr(p, '<', (size_t)(e - p));
		if (!p)
			break;
		if ((size_t)(e - p) < tl + 2 || strncmp(p + 1, tag, tl) != 0)
			continue;
		const char *q = p + 1 + tl;
		while (q < e && (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r'))
			q++;
		if (q < e && *q == '/') {
			*ts = *te = q;
			*after = q + 1 < e && q[1] == '>' ? q + 2 : q + 1;
			return 0;
		}
		if (q >= e || *q != '>')
			continue;
		char close[80];
		snprintf(close, sizeof(close), "</%s>", tag);
		size_t cl = strlen(close);
		for (const char *r = q + 1; r + cl <= e; r++)
			if (*r == '<' && strncmp(r, close, cl) == 0) {
				*ts = q + 1;
				*te = r;
				*after = r + cl;
				return 0;
			}
		return -ENOENT;
	}
	return -ENOENT;
}

int fmt_xdf_xml_field(const char *xml, const char *tag, char *out, size_t outsz)
{
	if (outsz)
		out[0] = '\0';
	const char *end = xml + strlen(xml), *ds, *de, *da, *ts, *te, *ta;
	/* the part before <desc> first, then the part after it */
	const char *cut = find_elem(xml, end, "desc", &ds, &de, &da) == 0 ? ds : end;
	const char *descstart = cut;
	if (cut != end) {
		/* back up to the '<' of <desc */
		while (descstart > xml && *descstart != '<')
			descstart--;
	}
	if (find_elem(xml, descstart, tag, &ts, &te, &ta) == 0 ||
	    (cut != end && find_elem(da, end, tag, &ts, &te, &ta) == 0)) {
		unescape(ts, (size_t)(te - ts), out, outsz);
		return 0;
	}
	return -ENOENT;
}

static char *xml_get(const char *s, const char *e, const char *tag)
{
	const char *ts, *te, *ta;
	if (find_elem(s, e, tag, &ts, &te, &ta) < 0)
		return NULL;
	char buf[256];
	unescape(ts, (size_t)(te - ts), buf, sizeof(buf));
	return buf[0] ? strdup(buf) : NULL;
}

/* Channel meta-data: <desc><channels><channel><label/unit/type/marker>. */
static int parse_channels(fmt_xdf_stream *s)
{
	const char *xml = s->header, *end = xml + strlen(xml), *ds, *de, *da, *cs, *ce, *ca;
	if (find_elem(xml, end, "desc", &ds, &de, &da) < 0 ||
	    find_elem(ds, de, "channels", &cs, &ce, &ca) < 0)
		return 0;
	size_t n = s->n_channels ? s->n_channels : 1;
	s->label = calloc(n, sizeof(char *));
	s->ch_type = calloc(n, sizeof(char *));
	s->ch_unit = calloc(n, sizeof(char *));
	s->ch_marker = calloc(n, sizeof(char *));
	if (!s->label || !s->ch_type || !s->ch_unit || !s->ch_marker)
		return -ENOMEM;
	const char *p = cs, *ts, *te, *ta;
	for (size_t k = 0; k < s->n_channels && find_elem(p, ce, "channel", &ts, &te, &ta) == 0; k++) {
		s->label[k] = xml_get(ts, te, "label");
		s->ch_type[k] = xml_get(ts, te, "type");
		s->ch_unit[k] = xml_get(ts, te, "unit");
		s->ch_marker[k] = xml_get(ts, te, "marker");
		p = ta;
	}
	return 0;
}

/* ---- chunks ---- */

static fmt_xdf_stream *stream_of(fmt_xdf *x, uint32_t id)
{
	for (size_t i = 0; i < x->n_streams; i++)
		if (x->streams[i].id == id)
			return &x->streams[i];
	return NULL;
}

static int parse_header(fmt_xdf *x, cur *c, uint32_t id, size_t chunk_off, fmt_error *err)
{
	if (stream_of(x, id)) {
		fmt_err_set(err, "%s: offset %zu: second header for stream %u", x->path, chunk_off, id);
		return -EPROTO;
	}
	if (x->n_streams >= FMT_XDF_MAX_STREAMS) {
		fmt_err_set(err, "%s: offset %zu: more than %d streams", x->path, chunk_off,
			    FMT_XDF_MAX_STREAMS);
		return -E2BIG;
	}
	fmt_xdf_stream *ns = realloc(x->streams, (x->n_streams + 1) * sizeof(*ns));
	if (!ns)
		return -ENOMEM;
	x->streams = ns;
	fmt_xdf_stream *s = &ns[x->n_streams++];
	memset(s, 0, sizeof(*s));
	s->id = id;
	s->header = dup_text(c->base + c->pos, c->end - c->pos);
	if (!s->header)
		return -ENOMEM;
	if (strlen(s->header) != c->end - c->pos) {
		fmt_err_set(err, "%s: offset %zu: stream %u header: NUL byte in the XML", x->path,
			    c->pos + strlen(s->header), id);
		return -EPROTO;
	}
	char buf[256];
	fmt_xdf_xml_field(s->header, "name", s->name, sizeof(s->name));
	fmt_xdf_xml_field(s->header, "type", s->type, sizeof(s->type));
	if (fmt_xdf_xml_field(s->header, "channel_count", buf, sizeof(buf)) < 0) {
		fmt_err_set(err, "%s: offset %zu: stream %u header: no <channel_count>", x->path,
			    c->pos, id);
		return -EPROTO;
	}
	char *e;
	long long cc = strtoll(buf, &e, 10);
	if (e == buf || *e || cc < 1 || cc > FMT_XDF_MAX_CHANNELS) {
		fmt_err_set(err, "%s: offset %zu: stream %u header: channel_count '%s' is not 1..%d",
			    x->path, c->pos, id, buf, FMT_XDF_MAX_CHANNELS);
		return -EPROTO;
	}
	s->n_channels = (size_t)cc;
	if (fmt_xdf_xml_field(s->header, "nominal_srate", buf, sizeof(buf)) == 0 && buf[0]) {
		s->srate = strtod(buf, &e);
		if (e == buf || *e || !isfinite(s->srate) || s->srate < 0) {
			fmt_err_set(err, "%s: offset %zu: stream %u header: nominal_srate '%s' is not a "
				    "number >= 0", x->path, c->pos, id, buf);
			return -EPROTO;
		}
	}
	fmt_xdf_xml_field(s->header, "channel_format", buf, sizeof(buf));
	s->format = 0;
	for (int f = FMT_XDF_FLOAT32; f <= FMT_XDF_INT64; f++)
		if (strcasecmp(buf, fmt_names[f]) == 0)
			s->format = (fmt_xdf_format)f;
	if (!s->format) {
		fmt_err_set(err, "%s: offset %zu: stream %u header: channel_format '%s' is not one of "
			    "float32, double64, string, int8, int16, int32, int64", x->path, c->pos, id,
			    buf);
		return -EPROTO;
	}
	return parse_channels(s);
}

static int grow_samples(fmt_xdf_stream *s, uint64_t need)
{
	if (need <= s->cap_samples)
		return 0;
	uint64_t cap = s->cap_samples ? s->cap_samples : 64;
	while (cap < need)
		cap *= 2;
	if (cap > SIZE_MAX / 8 / s->n_channels)
		return -ENOMEM;
	double *t = realloc(s->t_raw, cap * sizeof(double));
	if (!t)
		return -ENOMEM;
	s->t_raw = t;
	if (s->format == FMT_XDF_STRING) {
		char **v = realloc(s->strings, cap * s->n_channels * sizeof(char *));
		if (!v)
			return -ENOMEM;
		s->strings = v;
	} else {
		double *v = realloc(s->values, cap * s->n_channels * sizeof(double));
		if (!v)
			return -ENOMEM;
		s->values = v;
	}
	s->cap_samples = cap;
	return 0;
}

static int parse_samples(fmt_xdf *x, cur *c, fmt_xdf_stream *s, fmt_error *err)
{
	uint64_t n;
	size_t at0 = c->pos;
	int rc = rd_varlen(x, c, &n, "sample count", err);
	if (rc < 0)
		return rc;
	size_t vs = value_size(s->format);
	/* smallest sample: a time stamp byte and, per channel, the value or a 2-byte empty string */
	size_t minsz = 1 + s->n_channels * (vs ? vs : 2);
	if (n > (c->end - c->pos) / minsz) {
		fmt_err_set(err, "%s: offset %zu: %llu samples announced, the chunk holds at most %zu",
			    x->path, at0, (unsigned long long)n, (c->end - c->pos) / minsz);
		return -EPROTO;
	}
	if ((rc = grow_samples(s, s->n_samples + n)) < 0)
		return rc;
	double tdiff = s->srate > 0 ? 1.0 / s->srate : 0.0;
	for (uint64_t k = 0; k < n; k++) {
		size_t at = c->pos;
		if (c->pos >= c->end)
			goto cut;
		int tb = c->base[c->pos++];
		double ts;
		if (tb == 8) {
			if (c->end - c->pos < 8)
				goto cut;
			ts = rd_f64(c->base + c->pos);
			c->pos += 8;
			if (!isfinite(ts)) {
				fmt_err_set(err, "%s: offset %zu: sample %llu of stream %u: time stamp is "
					    "not finite", x->path, at + 1,
					    (unsigned long long)s->n_samples, s->id);
				return -EPROTO;
			}
		} else if (tb == 0) {
			ts = s->last_t + tdiff;
		} else {
			fmt_err_set(err, "%s: offset %zu: sample %llu of stream %u: time stamp byte %d "
				    "is not 0 or 8", x->path, at, (unsigned long long)s->n_samples,
				    s->id, tb);
			return -EPROTO;
		}
		s->last_t = ts;
		size_t row = (size_t)s->n_samples * s->n_channels;
		if (s->format == FMT_XDF_STRING) {
			for (size_t ch = 0; ch < s->n_channels; ch++) {
				uint64_t len;
				s->strings[row + ch] = NULL;
				if ((rc = rd_varlen(x, c, &len, "string length", err)) < 0) {
					for (size_t j = 0; j < ch; j++)
						free(s->strings[row + j]);
					return rc;
				}
				if (len > c->end - c->pos) {
					fmt_err_set(err, "%s: offset %zu: string of %llu bytes, %zu left in "
						    "the chunk", x->path, c->pos, (unsigned long long)len,
						    c->end - c->pos);
					for (size_t j = 0; j < ch; j++)
						free(s->strings[row + j]);
					return -EPROTO;
				}
				s->strings[row + ch] = dup_text(c->base + c->pos, (size_t)len);
				if (!s->strings[row + ch]) {
					for (size_t j = 0; j < ch; j++)
						free(s->strings[row + j]);
					return -ENOMEM;
				}
				c->pos += (size_t)len;
			}
		} else {
			if (c->end - c->pos < vs * s->n_channels)
				goto cut;
			const unsigned char *p = c->base + c->pos;
			double *v = s->values + row;
			for (size_t ch = 0; ch < s->n_channels; ch++, p += vs) {
				switch (s->format) {
				case FMT_XDF_FLOAT32: v[ch] = rd_f32(p); break;
				case FMT_XDF_DOUBLE64: v[ch] = rd_f64(p); break;
				case FMT_XDF_INT8: v[ch] = (int8_t)p[0]; break;
				case FMT_XDF_INT16: v[ch] = (int16_t)rd_le(p, 2); break;
				case FMT_XDF_INT32: v[ch] = (int32_t)rd_le(p, 4); break;
				default: v[ch] = (double)(int64_t)rd_le(p, 8); break;
				}
			}
			c->pos += vs * s->n_channels;
		}
		s->t_raw[s->n_samples++] = ts;
		continue;
cut:
		fmt_err_set(err, "%s: offset %zu: sample %llu of stream %u cut short by the chunk's end",
			    x->path, at, (unsigned long long)s->n_samples, s->id);
		return -EPROTO;
	}
	if (c->pos != c->end) {
		fmt_err_set(err, "%s: offset %zu: %zu bytes after the last sample of the chunk",
			    x->path, c->pos, c->end - c->pos);
		return -EPROTO;
	}
	return 0;
}

static int parse_offset(fmt_xdf *x, cur *c, fmt_xdf_stream *s, fmt_error *err)
{
	if (c->end - c->pos != 16) {
		fmt_err_set(err, "%s: offset %zu: clock offset chunk of stream %u has %zu bytes, not 16",
			    x->path, c->pos, s->id, c->end - c->pos);
		return -EPROTO;
	}
	double t = rd_f64(c->base + c->pos), v = rd_f64(c->base + c->pos + 8);
	if (!isfinite(t) || !isfinite(v)) {
		fmt_err_set(err, "%s: offset %zu: clock offset of stream %u is not finite", x->path,
			    c->pos, s->id);
		return -EPROTO;
	}
	if (s->n_offsets == s->cap_offsets) {
		size_t cap = s->cap_offsets ? 2 * s->cap_offsets : 16;
		double *a = realloc(s->off_time, cap * sizeof(double));
		if (!a)
			return -ENOMEM;
		s->off_time = a;
		double *b = realloc(s->off_value, cap * sizeof(double));
		if (!b)
			return -ENOMEM;
		s->off_value = b;
		s->cap_offsets = cap;
	}
	s->off_time[s->n_offsets] = t;
	s->off_value[s->n_offsets++] = v;
	c->pos = c->end;
	return 0;
}

static int parse_chunk(fmt_xdf *x, cur *c, fmt_error *err)
{
	size_t chunk_off = c->pos, fsize = c->fsize;
	uint64_t len;
	int rc;
	/* the length field: at most 9 bytes, within the file */
	cur lc = { c->base, c->pos, c->pos + 9 > fsize ? fsize : c->pos + 9, fsize };
	if ((rc = rd_varlen(x, &lc, &len, "chunk length", err)) < 0)
		return rc;
	if (len < 2 || len > fsize - lc.pos) {
		fmt_err_set(err, "%s: offset %zu: chunk length %llu %s", x->path, chunk_off,
			    (unsigned long long)len,
			    len < 2 ? "is shorter than its tag" : "runs past the end of the file");
		return -EPROTO;
	}
	c->pos = lc.pos;
	c->end = lc.pos + (size_t)len;
	unsigned tag = (unsigned)rd_le(c->base + c->pos, 2);
	c->pos += 2;
	x->n_chunks++;
	if (tag < 1 || tag > 6) {
		fmt_err_set(err, "%s: offset %zu: unknown chunk tag %u", x->path, chunk_off, tag);
		return -EPROTO;
	}
	if (tag == 1) {
		if (x->file_header) {
			fmt_err_set(err, "%s: offset %zu: second file header", x->path, chunk_off);
			return -EPROTO;
		}
		x->file_header = dup_text(c->base + c->pos, c->end - c->pos);
		if (!x->file_header)
			return -ENOMEM;
		fmt_xdf_xml_field(x->file_header, "version", x->version, sizeof(x->version));
		c->pos = c->end;
		return 0;
	}
	if (!x->file_header) {
		fmt_err_set(err, "%s: offset %zu: chunk tag %u before the file header", x->path,
			    chunk_off, tag);
		return -EPROTO;
	}
	if (tag == 5) {
		if (c->end - c->pos != 16) {
			fmt_err_set(err, "%s: offset %zu: boundary chunk has %zu bytes, not 16", x->path,
				    chunk_off, c->end - c->pos);
			return -EPROTO;
		}
		x->n_boundaries++;
		c->pos = c->end;
		return 0;
	}
	if (c->end - c->pos < 4) {
		fmt_err_set(err, "%s: offset %zu: chunk tag %u too short for its stream id", x->path,
			    chunk_off, tag);
		return -EPROTO;
	}
	uint32_t id = (uint32_t)rd_le(c->base + c->pos, 4);
	c->pos += 4;
	if (tag == 2)
		return parse_header(x, c, id, chunk_off, err);
	fmt_xdf_stream *s = stream_of(x, id);
	if (!s) {
		fmt_err_set(err, "%s: offset %zu: chunk tag %u for stream %u, which has no header",
			    x->path, chunk_off, tag, id);
		return -EPROTO;
	}
	if (tag == 3)
		return parse_samples(x, c, s, err);
	if (tag == 4)
		return parse_offset(x, c, s, err);
	if (s->footer) {
		fmt_err_set(err, "%s: offset %zu: second footer for stream %u", x->path, chunk_off, id);
		return -EPROTO;
	}
	s->footer = dup_text(c->base + c->pos, c->end - c->pos);
	c->pos = c->end;
	return s->footer ? 0 : -ENOMEM;
}

/* ---- clock synchronisation ---- */

void fmt_xdf_linfit(const double *x, const double *y, size_t n, double *a, double *b)
{
	double mx = 0, my = 0;
	for (size_t i = 0; i < n; i++) {
		mx += x[i];
		my += y[i];
	}
	mx /= (double)n;
	my /= (double)n;
	double sxy = 0, sxx = 0;
	for (size_t i = 0; i < n; i++) {
		sxy += (x[i] - mx) * (y[i] - my);
		sxx += (x[i] - mx) * (x[i] - mx);
	}
	*b = sxx > 0 ? sxy / sxx : 0.0;
	*a = my - *b * mx;
}

int fmt_xdf_robustfit(const double *t, const double *v, size_t n, double *a, double *b)
{
	/* pyxdf's clock fit: minimise the sum of Huber losses of (a + b t - v) / w by ADMM
	 * (rho 1, 1000 iterations) with w = 1e-4 s, time measured from the first offset. */
	const double w = 1e-4, rho = 1.0;
	double *z = calloc(n, sizeof(double)), *u = calloc(n, sizeof(double));
	if (!z || !u) {
		free(z);
		free(u);
		return -ENOMEM;
	}
	double off = INFINITY;
	for (size_t i = 0; i < n; i++)
		off = fmin(off, t[i] / w);
	double s0 = (double)n, s1 = 0, s11 = 0, y0 = 0, y1 = 0;
	for (size_t i = 0; i < n; i++) {
		double x = t[i] / w - off, y = v[i] / w;
		s1 += x;
		s11 += x * x;
		y0 += y;
		y1 += x * y;
	}
	double det = s0 * s11 - s1 * s1, x0 = 0, x1 = 0;
	if (!(fabs(det) > 0)) {
		free(z);
		free(u);
		return -EDOM;
	}
	for (int it = 0; it < 1000; it++) {
		double r0 = y0, r1 = y1;
		for (size_t i = 0; i < n; i++) {
			double x = t[i] / w - off;
			r0 += z[i] - u[i];
			r1 += x * (z[i] - u[i]);
		}
		x0 = (s11 * r0 - s1 * r1) / det;
		x1 = (s0 * r1 - s1 * r0) / det;
		for (size_t i = 0; i < n; i++) {
			double x = t[i] / w - off;
			double d = x0 + x1 * x - v[i] / w + u[i];
			double dinv = d != 0 ? 1.0 / d : 0.0;
			double tmp = fmax(0.0, 1.0 - (1.0 + 1.0 / rho) * fabs(dinv));
			z[i] = rho / (1.0 + rho) * d + 1.0 / (1.0 + rho) * tmp * d;
			u[i] = d - z[i];
		}
	}
	free(z);
	free(u);
	x0 -= x1 * off;
	*a = x0 * w;
	*b = x1;
	return 0;
}

static int cmp_dbl(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
	qsort(v, n, sizeof(double), cmp_dbl);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* pyxdf's _segment_clock_diff: out[i] = |d - median| > max of stds MADs and secs. */
static int glitches(const double *d, size_t n, double stds, double secs, unsigned char *out)
{
	double *tmp = malloc(n * sizeof(double));
	if (!tmp)
		return -ENOMEM;
	memcpy(tmp, d, n * sizeof(double));
	double med = median(tmp, n);
	for (size_t i = 0; i < n; i++)
		tmp[i] = fabs(d[i] - med);
	double mad = median(tmp, n) + DBL_EPSILON;
	for (size_t i = 0; i < n; i++) {
		double sh = d[i] - med;
		out[i] = fabs(sh / mad) > stds && fabs(sh) > secs;
	}
	free(tmp);
	return 0;
}

static int sync_stream(fmt_xdf_stream *s)
{
	size_t no = s->n_offsets;
	if (!no || !s->n_samples)
		return 0;
	size_t *seg = malloc(2 * no * sizeof(size_t)); /* [start, end] pairs, inclusive */
	unsigned char *reset = calloc(no, 2);
	double *dt = malloc(no * sizeof(double)), *dv = malloc(no * sizeof(double));
	int rc = -ENOMEM;
	if (!seg || !reset || !dt || !dv)
		goto out;
	size_t ns = 0, start = 0;
	if (no > 1) {
		for (size_t i = 0; i + 1 < no; i++) {
			dt[i] = s->off_time[i + 1] - s->off_time[i];
			dv[i] = s->off_value[i + 1] - s->off_value[i];
		}
		unsigned char *tg = reset + no;
		if (glitches(dt, no - 1, 5, 5, tg) < 0 || glitches(dv, no - 1, 10, 1, reset) < 0)
			goto out;
		for (size_t i = 0; i + 1 < no; i++) {
			if (dt[i] < 0 || (tg[i] && reset[i])) {
				seg[2 * ns] = start;
				seg[2 * ns + 1] = i;
				ns++;
				start = i + 1;
			}
		}
	}
	seg[2 * ns] = start;
	seg[2 * ns + 1] = no - 1;
	ns++;
	s->n_segments = ns;
	size_t ts = 0;
	for (size_t k = 0; k < ns; k++) {
		size_t a0 = seg[2 * k], a1 = seg[2 * k + 1];
		double ca, cb;
		if (a0 == a1) {
			ca = s->off_value[a0];
			cb = 0;
		} else if (fmt_xdf_robustfit(s->off_time + a0, s->off_value + a0, a1 - a0 + 1, &ca,
					     &cb) < 0) {
			/* all offsets at one instant (or out of memory): their least-squares level */
			fmt_xdf_linfit(s->off_time + a0, s->off_value + a0, a1 - a0 + 1, &ca, &cb);
		}
		size_t stop = s->n_samples;
		if (ns > 1 && a1 + 1 < no) {
			/* break at the first time stamp closer to the next segment's first offset */
			double cur_end = s->off_time[a1], next = s->off_time[a1 + 1];
			stop = ts;
			while (stop < s->n_samples &&
			       fabs(s->t_raw[stop] - cur_end) < fabs(s->t_raw[stop] - next))
				stop++;
		}
		for (size_t i = ts; i < stop; i++)
			s->t[i] = s->t_raw[i] + ca + cb * s->t_raw[i];
		ts = stop;
	}
	rc = 0;
out:
	free(seg);
	free(reset);
	free(dt);
	free(dv);
	return rc;
}

static void dejitter_stream(fmt_xdf_stream *s)
{
	if (!(s->srate > 0) || s->n_samples < 2)
		return;
	double thr = fmax(1.0, 500.0 / s->srate);
	size_t a = 0;
	for (size_t i = 1; i <= s->n_samples; i++) {
		if (i < s->n_samples && fabs(s->t[i] - s->t[i - 1]) <= thr)
			continue;
		/* segment [a, i) */
		size_t n = i - a;
		if (n > 1) {
			double mi = 0.5 * (double)(n - 1), my = 0, sxy = 0, sxx = 0;
			for (size_t k = 0; k < n; k++)
				my += s->t[a + k];
			my /= (double)n;
			for (size_t k = 0; k < n; k++) {
				sxy += ((double)k - mi) * (s->t[a + k] - my);
				sxx += ((double)k - mi) * ((double)k - mi);
			}
			double b = sxy / sxx;
			for (size_t k = 0; k < n; k++)
				s->t[a + k] = my + b * ((double)k - mi);
		}
		a = i;
	}
}

/* ---- load / destroy ---- */

static void free_strs(char **v, size_t n)
{
	if (!v)
		return;
	for (size_t i = 0; i < n; i++)
		free(v[i]);
	free(v);
}

void fmt_xdf_destroy(fmt_xdf **xp)
{
	if (!xp || !*xp)
		return;
	fmt_xdf *x = *xp;
	for (size_t i = 0; i < x->n_streams; i++) {
		fmt_xdf_stream *s = &x->streams[i];
		free(s->t_raw);
		free(s->t);
		free(s->values);
		free_strs(s->strings, (size_t)s->n_samples * s->n_channels);
		free(s->off_time);
		free(s->off_value);
		free(s->header);
		free(s->footer);
		free_strs(s->label, s->label ? s->n_channels : 0);
		free_strs(s->ch_type, s->ch_type ? s->n_channels : 0);
		free_strs(s->ch_unit, s->ch_unit ? s->n_channels : 0);
		free_strs(s->ch_marker, s->ch_marker ? s->n_channels : 0);
	}
	free(x->streams);
	free(x->file_header);
	free(x->path);
	free(x);
	*xp = NULL;
}

fmt_xdf *fmt_xdf_load(const char *path, const fmt_xdf_opts *opts, fmt_error *err)
{
	fmt_xdf_opts defaults = { 0 };
	if (!opts)
		opts = &defaults;
	fmt_xdf *x = calloc(1, sizeof(*x));
	if (!x || !(x->path = strdup(path))) {
		free(x);
		fmt_err_set(err, "%s: out of memory", path);
		return NULL;
	}
	unsigned char *buf = NULL;
	FILE *f = fopen(path, "rb");
	struct stat sb;
	if (!f || fstat(fileno(f), &sb) < 0) {
		fmt_err_set(err, "%s: %s", path, strerror(errno));
		goto fail;
	}
	if (!S_ISREG(sb.st_mode) || (uint64_t)sb.st_size > FMT_XDF_MAX_FILE) {
		fmt_err_set(err, "%s: %s", path, S_ISREG(sb.st_mode) ? "larger than 8 GiB" :
			    "not a regular file");
		goto fail;
	}
	size_t n = (size_t)sb.st_size;
	buf = malloc(n ? n : 1);
	if (!buf || fread(buf, 1, n, f) != n) {
		fmt_err_set(err, "%s: %s", path, buf ? "read error" : "out of memory");
		goto fail;
	}
	fclose(f);
	f = NULL;
	if (n < 4 || memcmp(buf, "XDF:", 4) != 0) {
		fmt_err_set(err, "%s: offset 0: not an XDF file (no \"XDF:\" magic)", path);
		goto fail;
	}
	cur c = { buf, 4, n, n };
	while (c.pos < n) {
		int rc = parse_chunk(x, &c, err);
		if (rc < 0) {
			if (rc == -ENOMEM)
				fmt_err_set(err, "%s: offset %zu: out of memory", path, c.pos);
			goto fail;
		}
		c.pos = c.end;
		c.end = n;
	}
	if (!x->file_header) {
		fmt_err_set(err, "%s: offset 4: no file header chunk", path);
		goto fail;
	}
	for (size_t i = 0; i < x->n_streams; i++) {
		fmt_xdf_stream *s = &x->streams[i];
		s->t = malloc((s->n_samples ? s->n_samples : 1) * sizeof(double));
		if (!s->t) {
			fmt_err_set(err, "%s: out of memory", path);
			goto fail;
		}
		if (s->n_samples)
			memcpy(s->t, s->t_raw, s->n_samples * sizeof(double));
		if (!opts->no_sync && sync_stream(s) < 0) {
			fmt_err_set(err, "%s: out of memory", path);
			goto fail;
		}
		if (opts->dejitter)
			dejitter_stream(s);
	}
	free(buf);
	return x;
fail:
	if (f)
		fclose(f);
	free(buf);
	fmt_xdf_destroy(&x);
	return NULL;
}
