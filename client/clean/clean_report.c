/* client/clean/clean_report.c — mocap-clean --report: the dashboard's panels for a whole file, offline.
 * The engine runs over the recording with every marker's spectrum on; a sink keeps what the
 * panels draw (live/raw/settled positions, speeds and changes of speed as Float32, times as
 * Float64, region-2 and probe bands, spectrum rows as log-scale bytes plus the mean spectrum per
 * axis) in arrays reserved from the file's frame count; they are written base64-encoded into
 * window.MOCAP_REPORT, with the page's CSS and scripts inlined (client/web/), in one HTML file.
 */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "client/clean/clean_report.h"
#include "client/common/cli_readahead.h"
#include "dsp/engine.h"
#include "formats/outfile.h"

#ifndef MOCAP_WEB_DATADIR
#define MOCAP_WEB_DATADIR "/usr/local/share/mocapd/web"
#endif
#ifndef MOCAP_WEB_SRCDIR
#define MOCAP_WEB_SRCDIR ""
#endif

/* Heatmap levels: byte 0 = 1e-4 mm or less, 255 = 10 mm or more, log scale (dash.js LO/HI). */
#define LEVEL_LO (-4.0)
#define LEVEL_HI 1.0

typedef struct fvec { float *v; size_t n, cap; } fvec;
typedef struct dvec { double *v; size_t n, cap; } dvec;
typedef struct bvec { unsigned char *v; size_t n, cap; } bvec;

typedef struct report {
	size_t nm, bins;
	int oom;
	dvec lt, st, bt, spt;          /* times: live, settled, bands, spectrum rows */
	fvec pos, raw, spd, rspd, acc, racc;
	fvec spos, sspd, sacc;
	fvec r2, probe;
	double probe_hz;
	double df;
	uint64_t spec_seq;
	size_t spec_rows;
	bvec *levels;                  /* per marker: rows x bins */
	double *mean;                  /* per marker: 3 x bins sums */
	size_t *mean_n;                /* per marker: rows summed */
	json_t *events;
	uint64_t filled;
	bvec fil;                      /* live frames: 1 where the sample was gap-filled */
} report;

static int grow(void **v, size_t *cap, size_t need, size_t size)
{
	if (need <= *cap)
		return 0;
	size_t c = *cap ? *cap : 1024;
	while (c < need)
		c *= 2;
	void *p = realloc(*v, c * size);
	if (!p)
		return -ENOMEM;
	*v = p;
	*cap = c;
	return 0;
}

static void fput(report *r, fvec *f, const double *src, size_t n)
{
	if (grow((void **)&f->v, &f->cap, f->n + n, sizeof(float)) < 0) {
		r->oom = 1;
		return;
	}
	for (size_t i = 0; i < n; i++)
		f->v[f->n + i] = src ? (float)src[i] : NAN;
	f->n += n;
}

static void dput(report *r, dvec *d, double v)
{
	if (grow((void **)&d->v, &d->cap, d->n + 1, sizeof(double)) < 0) {
		r->oom = 1;
		return;
	}
	d->v[d->n++] = v;
}

static void on_frame(void *ud, const dsp_frame_out *f)
{
	report *r = ud;
	size_t n = f->n_markers;
	if (f->tier == DSP_TIER_LIVE) {
		dput(r, &r->lt, f->t);
		fput(r, &r->pos, f->pos, 3 * n);
		fput(r, &r->raw, f->raw, 3 * n);
		fput(r, &r->spd, f->speed, n);
		fput(r, &r->rspd, f->raw_speed, n);
		fput(r, &r->acc, f->accel, n);
		fput(r, &r->racc, f->raw_accel, n);
		for (size_t m = 0; m < n; m++)
			r->filled += f->filled[m] != 0;
		if (grow((void **)&r->fil.v, &r->fil.cap, r->fil.n + n, 1) < 0) {
			r->oom = 1;
			return;
		}
		for (size_t m = 0; m < n; m++)
			r->fil.v[r->fil.n + m] = f->filled && f->filled[m];
		r->fil.n += n;
	} else {
		dput(r, &r->st, f->t);
		fput(r, &r->spos, f->pos, 3 * n);
		fput(r, &r->sspd, f->speed, n);
		fput(r, &r->sacc, f->accel, n);
	}
}

static void on_bands(void *ud, const dsp_bands_out *b)
{
	report *r = ud;
	dput(r, &r->bt, b->t);
	fput(r, &r->r2, b->region2, 3 * b->n_markers);
	fput(r, &r->probe, b->n_probes ? b->probe_amp : NULL, 3 * b->n_markers);
	if (b->n_probes)
		r->probe_hz = b->probe_hz[0];
}

static void on_spectrum(void *ud, const dsp_spectrum_out *s)
{
	report *r = ud;
	if (r->bins == 0) {
		r->bins = s->n_bins;
		r->df = s->df;
		r->mean = calloc(r->nm * 3 * r->bins, sizeof(double));
		if (!r->mean) {
			r->oom = 1;
			return;
		}
	}
	if (s->n_bins != r->bins || s->marker >= r->nm || !r->mean)
		return;
	if (r->spec_rows == 0 || s->seq != r->spec_seq) {   /* a new row of every marker */
		r->spec_seq = s->seq;
		r->spec_rows++;
		dput(r, &r->spt, s->t);
	}
	bvec *L = &r->levels[s->marker];
	size_t row = r->spec_rows - 1;
	if (grow((void **)&L->v, &L->cap, (row + 1) * r->bins, 1) < 0) {
		r->oom = 1;
		return;
	}
	if (L->n < row * r->bins)              /* rows this marker missed stay white */
		memset(L->v + L->n, 0, row * r->bins - L->n);
	double *mean = r->mean + s->marker * 3 * r->bins;
	int valid = 1;
	for (size_t k = 0; k < r->bins; k++) {
		double x = s->amp[k], y = s->amp[r->bins + k], z = s->amp[2 * r->bins + k];
		double a = sqrt(x * x + y * y + z * z);
		double u = a > 0 ? (log10(a) - LEVEL_LO) / (LEVEL_HI - LEVEL_LO) : 0;
		L->v[row * r->bins + k] = u >= 1 ? 255 : u > 0 ? (unsigned char)lround(u * 255) : 0;
		valid &= isfinite(x) && isfinite(y) && isfinite(z);
	}
	L->n = (row + 1) * r->bins;
	if (valid) {
		for (size_t k = 0; k < 3 * r->bins; k++)
			mean[k] += s->amp[k];
		r->mean_n[s->marker]++;
	}
}

static const char *const event_kinds[] = { "start", "end", "gap", "filled", "reset", "unknown_class" };

static void on_event(void *ud, const dsp_event_out *e)
{
	report *r = ud;
	if (json_array_size(r->events) >= 2000)   /* enough for a log */
		return;
	json_t *o = json_pack("{s:s,s:I,s:s}", "kind",
			      (size_t)e->kind < sizeof(event_kinds) / sizeof(event_kinds[0])
				      ? event_kinds[e->kind] : "event",
			      "seq", (json_int_t)e->seq, "detail", e->detail ? e->detail : "");
	if (o && e->marker >= 0)
		json_object_set_new(o, "marker_index", json_integer(e->marker));
	if (!o || json_array_append_new(r->events, o) < 0)
		r->oom = 1;
}

static void report_free(report *r)
{
	free(r->lt.v); free(r->st.v); free(r->bt.v); free(r->spt.v);
	free(r->pos.v); free(r->raw.v); free(r->spd.v); free(r->rspd.v); free(r->acc.v); free(r->racc.v);
	free(r->spos.v); free(r->sspd.v); free(r->sacc.v);
	free(r->r2.v); free(r->probe.v); free(r->fil.v);
	if (r->levels)
		for (size_t m = 0; m < r->nm; m++)
			free(r->levels[m].v);
	free(r->levels);
	free(r->mean);
	free(r->mean_n);
	json_decref(r->events);
}

/* Reserve the per-frame arrays from the announced frame count, so the sink does not allocate
 * per sample when the file says how long it is. */
static int reserve(report *r, uint64_t frames)
{
	size_t n = (size_t)frames + 8, nm = r->nm;
	int rc = 0;
	rc |= grow((void **)&r->lt.v, &r->lt.cap, n, sizeof(double));
	rc |= grow((void **)&r->st.v, &r->st.cap, n, sizeof(double));
	fvec *three[] = { &r->pos, &r->raw, &r->spos }, *one[] = { &r->spd, &r->rspd, &r->acc,
								      &r->racc, &r->sspd, &r->sacc };
	for (size_t i = 0; i < 3; i++)
		rc |= grow((void **)&three[i]->v, &three[i]->cap, n * nm * 3, sizeof(float));
	for (size_t i = 0; i < 6; i++)
		rc |= grow((void **)&one[i]->v, &one[i]->cap, n * nm, sizeof(float));
	rc |= grow((void **)&r->fil.v, &r->fil.cap, n * nm, 1);
	return rc ? -ENOMEM : 0;
}

static void b64(FILE *f, const void *data, size_t len)
{
	static const char T[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
	const unsigned char *p = data;
	char out[4096];
	size_t k = 0, i = 0;
	fputc('"', f);
	for (; i + 3 <= len; i += 3) {
		unsigned v = (unsigned)p[i] << 16 | (unsigned)p[i + 1] << 8 | p[i + 2];
		out[k++] = T[v >> 18];
		out[k++] = T[(v >> 12) & 63];
		out[k++] = T[(v >> 6) & 63];
		out[k++] = T[v & 63];
		if (k >= sizeof(out) - 4) {
			fwrite(out, 1, k, f);
			k = 0;
		}
	}
	if (i < len) {
		unsigned v = (unsigned)p[i] << 16 | (i + 1 < len ? (unsigned)p[i + 1] << 8 : 0);
		out[k++] = T[v >> 18];
		out[k++] = T[(v >> 12) & 63];
		out[k++] = i + 1 < len ? T[(v >> 6) & 63] : '=';
		out[k++] = '=';
	}
	fwrite(out, 1, k, f);
	fputc('"', f);
}

static void key_b64(FILE *f, const char *key, const void *data, size_t len, int comma)
{
	fprintf(f, "%s\"%s\":", comma ? "," : "", key);
	b64(f, data, len);
}

static int fail(char *err, size_t errlen, int rc, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int fail(char *err, size_t errlen, int rc, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, errlen, fmt, ap);
	va_end(ap);
	return rc;
}

/* Copy web_root/name into f (an inline <style> or <script>). */
static int inline_file(FILE *f, const char *root, const char *name, char *err, size_t errlen)
{
	char path[4200];
	snprintf(path, sizeof(path), "%s/%s", root, name);
	FILE *in = fopen(path, "rb");
	if (!in)
		return fail(err, errlen, -errno, "%s: %s (the dashboard's files; set MOCAP_WEB_ROOT)",
			    path, strerror(errno));
	char buf[65536];
	size_t n;
	while ((n = fread(buf, 1, sizeof(buf), in)) > 0)
		fwrite(buf, 1, n, f);
	int bad = ferror(in);
	fclose(in);
	return bad ? fail(err, errlen, -EIO, "%s: read error", path) : 0;
}

const char *clean_report_web_root(void)
{
	const char *env = getenv("MOCAP_WEB_ROOT");
	struct stat st;
	if (env && *env)
		return env;
	if (stat(MOCAP_WEB_DATADIR "/dash.js", &st) == 0 || !MOCAP_WEB_SRCDIR[0])
		return MOCAP_WEB_DATADIR;
	return MOCAP_WEB_SRCDIR;
}

/* The stream description as the live page gets it, plus "parents" ({marker: parent marker},
 * as in the ingest stream message) when the file has a hierarchy (parents may be NULL). */
static json_t *stream_info(const dsp_engine_info *in, const char *stream, const char *units,
			   const int *parents)
{
	json_t *o = json_pack("{s:i,s:s,s:s,s:f,s:s,s:i,s:I,s:I,s:{s:I,s:s},s:f,s:I,s:I}", "v", 1,
			      "type", "stream", "stream", stream, "rate", in->rate, "units", units,
			      "order", in->order, "settle_frames", (json_int_t)in->settle_frames,
			      "block_frames", (json_int_t)in->block_frames, "window", "n",
			      (json_int_t)in->window_n, "kind", in->window == DSP_WINDOW_RECT ? "rect" : "hann",
			      "noise_floor_hz", in->noise_floor_hz, "bands_every",
			      (json_int_t)in->bands_every, "max_gap_frames", (json_int_t)in->max_gap_frames);
	json_t *mk = json_array(), *cl = json_array(), *fc = json_array(), *dl = json_array(),
	       *pr = json_array();
	for (size_t m = 0; m < in->n_markers; m++) {
		json_array_append_new(mk, json_string(in->markers[m]));
		json_array_append_new(cl, json_string(in->classes[m]));
		json_array_append_new(fc, json_real(in->cutoff_hz[m]));
		json_array_append_new(dl, json_real(in->delay_s[m]));
	}
	for (size_t p = 0; p < in->n_probes; p++)
		json_array_append_new(pr, json_real(in->probes_hz[p]));
	if (o) {
		json_object_set_new(o, "markers", mk);
		json_object_set_new(o, "classes", cl);
		json_object_set_new(o, "cutoff_hz", fc);
		json_object_set_new(o, "delay_s", dl);
		json_object_set_new(o, "probes_hz", pr);
		json_t *pa = parents ? json_object() : NULL;
		for (size_t m = 0; pa && m < in->n_markers; m++)
			if (parents[m] >= 0 && (size_t)parents[m] < in->n_markers)
				json_object_set_new(pa, in->markers[m],
						    json_string(in->markers[parents[m]]));
		if (pa)
			json_object_set_new(o, "parents", pa);
	}
	return o;
}

static int write_html(FILE *f, const report *r, const dsp_engine_info *in, const char *stream,
		      const int *parents, const char *root, char *err, size_t errlen)
{
	const size_t JF = JSON_COMPACT | JSON_ESCAPE_SLASH;   /* "</script>" can never appear */
	fprintf(f, "<!doctype html>\n<!-- mocap report: written by mocap-clean --report; data and "
		   "scripts are embedded, it needs no server -->\n<html lang=\"en\"><head>"
		   "<meta charset=\"utf-8\"><title>mocap report</title>\n<style>\n");
	int rc = inline_file(f, root, "style.css", err, errlen);
	if (rc < 0)
		return rc;
	fprintf(f, "</style></head><body>\n<script>window.MOCAP_REPORT={\"stream\":");
	json_t *info = stream_info(in, stream, "mm", parents);
	if (!info)
		return fail(err, errlen, -ENOMEM, "out of memory");
	json_dumpf(info, f, JF);
	json_decref(info);
	size_t nm = r->nm, nl = r->lt.n, ns = r->st.n, nb = r->bt.n;
	double dur = nl > 1 ? r->lt.v[nl - 1] - r->lt.v[0] : 0;
	fprintf(f, ",\"summary\":{\"frames\":%zu,\"rate\":%.12g,\"duration_s\":%.12g,\"markers\":%zu,"
		   "\"filled\":%llu}", nl, in->rate, dur, nm, (unsigned long long)r->filled);
	fprintf(f, ",\"frames\":{\"n\":%zu", nl);
	key_b64(f, "t", r->lt.v, nl * sizeof(double), 1);
	key_b64(f, "pos", r->pos.v, r->pos.n * sizeof(float), 1);
	key_b64(f, "raw", r->raw.v, r->raw.n * sizeof(float), 1);
	key_b64(f, "speed", r->spd.v, r->spd.n * sizeof(float), 1);
	key_b64(f, "raw_speed", r->rspd.v, r->rspd.n * sizeof(float), 1);
	key_b64(f, "accel", r->acc.v, r->acc.n * sizeof(float), 1);
	key_b64(f, "raw_accel", r->racc.v, r->racc.n * sizeof(float), 1);
	key_b64(f, "filled", r->fil.v, r->fil.n, 1);
	fprintf(f, "},\"settled\":{\"n\":%zu", ns);
	key_b64(f, "t", r->st.v, ns * sizeof(double), 1);
	key_b64(f, "pos", r->spos.v, r->spos.n * sizeof(float), 1);
	key_b64(f, "speed", r->sspd.v, r->sspd.n * sizeof(float), 1);
	key_b64(f, "accel", r->sacc.v, r->sacc.n * sizeof(float), 1);
	fprintf(f, "},\"bands\":{\"n\":%zu,\"probe_hz\":%.12g", nb, r->probe_hz);
	key_b64(f, "t", r->bt.v, nb * sizeof(double), 1);
	key_b64(f, "region2", r->r2.v, r->r2.n * sizeof(float), 1);
	key_b64(f, "probe", r->probe.v, r->probe.n * sizeof(float), 1);
	fprintf(f, "},\"spectrum\":{\"rows\":%zu,\"bins\":%zu,\"df\":%.12g,\"lo\":%g,\"hi\":%g",
		r->spec_rows, r->bins, r->df, LEVEL_LO, LEVEL_HI);
	key_b64(f, "t", r->spt.v, r->spt.n * sizeof(double), 1);
	fprintf(f, ",\"levels\":[");
	size_t full = r->spec_rows * r->bins;
	unsigned char *pad = calloc(full ? full : 1, 1);
	float *mean = malloc((r->bins ? 3 * r->bins : 1) * sizeof(float));
	if (!pad || !mean) {
		free(pad);
		free(mean);
		return fail(err, errlen, -ENOMEM, "out of memory");
	}
	for (size_t m = 0; m < nm; m++) {
		memcpy(pad, r->levels[m].v ? r->levels[m].v : pad, r->levels[m].n);
		memset(pad + r->levels[m].n, 0, full - r->levels[m].n);
		if (m)
			fputc(',', f);
		b64(f, pad, full);
	}
	fprintf(f, "],\"mean\":[");
	for (size_t m = 0; m < nm; m++) {
		for (size_t k = 0; k < 3 * r->bins; k++)
			mean[k] = r->mean_n[m] ? (float)(r->mean[m * 3 * r->bins + k] / (double)r->mean_n[m])
					       : NAN;
		if (m)
			fputc(',', f);
		b64(f, mean, 3 * r->bins * sizeof(float));
	}
	free(pad);
	free(mean);
	fprintf(f, "]},\"events\":");
	/* event markers by name, as the live event messages carry them */
	for (size_t i = 0; i < json_array_size(r->events); i++) {
		json_t *e = json_array_get(r->events, i);
		json_t *mi = json_object_get(e, "marker_index");
		json_object_set_new(e, "marker",
				    mi ? json_string(in->markers[json_integer_value(mi)]) : json_null());
		json_object_del(e, "marker_index");
	}
	json_dumpf(r->events, f, JF);
	fprintf(f, "};</script>\n<script>\n");
	if ((rc = inline_file(f, root, "plot.js", err, errlen)) < 0 ||
	    (fprintf(f, "</script>\n<script>\n"), rc = inline_file(f, root, "body3d.js", err, errlen)) < 0 ||
	    (fprintf(f, "</script>\n<script>\n"), rc = inline_file(f, root, "dash.js", err, errlen)) < 0)
		return rc;
	fprintf(f, "</script>\n</body></html>\n");
	return 0;
}

int clean_report_write(const char *out_path, const clean_report_opts *o, const proto_config *cfg,
		       char *err, size_t errlen)
{
	const char *root = o->web_root ? o->web_root : clean_report_web_root();
	fmt_error ferr = { "" };
	fmt_options fo = { .rate = o->rate, .units = o->units, .stream = o->stream,
			   .dejitter = o->dejitter };
	fmt_reader *rd = fmt_reader_open(o->input, o->format, &fo, &ferr);
	if (!rd)
		return fail(err, errlen, -EINVAL, "%s", ferr.msg);
	const fmt_info *in = fmt_reader_info(rd);
	report r = { .nm = in->n_markers };
	dsp_engine *e = NULL;
	FILE *f = NULL;
	char tmp[4200];
	int rc = -ENOMEM;
	cli_readahead *ra = NULL;
	r.levels = calloc(r.nm ? r.nm : 1, sizeof(bvec));
	r.mean_n = calloc(r.nm ? r.nm : 1, sizeof(size_t));
	r.events = json_array();
	if (!r.levels || !r.mean_n || !r.events || reserve(&r, in->n_frames) < 0) {
		fail(err, errlen, rc, "%s: out of memory", o->input);
		goto done;
	}
	dsp_engine_sink sink = { &r, on_frame, on_bands, on_spectrum, on_event };
	char eerr[512] = "";
	e = dsp_engine_create(in->rate, in->n_markers, in->names, NULL, &cfg->engine, &sink, eerr,
			      sizeof(eerr));
	if (!e) {
		rc = fail(err, errlen, -EINVAL, "%s: %s", o->input, eerr);
		goto done;
	}
	for (size_t m = 0; m < in->n_markers; m++)
		dsp_engine_want_spectrum(e, m, true);
	uint64_t seq = 0;
	double t;
	int k;
	const double *fp;
	if ((rc = cli_readahead_create(&ra, rd, 1)) < 0) {
		fail(err, errlen, rc, "%s: out of memory", o->input);
		goto done;
	}
	while ((k = cli_readahead_next(ra, &fp, &t, &ferr)) > 0) {
		int pr = dsp_engine_push(e, seq, t, fp);
		if (pr < 0) {
			rc = fail(err, errlen, pr, "%s: frame %llu rejected: %s", o->input,
				  (unsigned long long)seq, strerror(-pr));
			goto done;
		}
		seq++;
	}
	if (k < 0) {
		rc = fail(err, errlen, -EINVAL, "%s", ferr.msg);
		goto done;
	}
	int fr = dsp_engine_finish(e); /* < 0 only from the fft settled tier */
	if (fr < 0) {
		rc = fail(err, errlen, fr, "%s: fft settled tier: %s", o->input, strerror(-fr));
		goto done;
	}
	if (r.oom) {
		rc = fail(err, errlen, -ENOMEM, "%s: out of memory", o->input);
		goto done;
	}
	f = fmt_outfile_open(out_path, tmp, sizeof(tmp)); /* devices / FIFOs in place */
	if (!f) {
		rc = fail(err, errlen, -errno, "%s: %s", out_path, strerror(errno));
		goto done;
	}
	rc = write_html(f, &r, dsp_engine_info_get(e), o->stream, in->parents, root, err, errlen);
	int cr = fmt_outfile_close(f, tmp, out_path, rc == 0);
	if (cr < 0 && rc == 0)
		rc = fail(err, errlen, cr, "%s: %s", out_path, cr == -EIO ? "write error" :
			  strerror(-cr));
done:
	cli_readahead_destroy(&ra); /* before the reader it reads */
	dsp_engine_destroy(&e);
	report_free(&r);
	fmt_reader_destroy(&rd);
	return rc;
}
