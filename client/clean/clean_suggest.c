/* client/clean/clean_suggest.c — mocap-clean --suggest-cutoffs (see clean_suggest.h).
 * Each file is read whole into memory (frames x markers x 3 doubles, capped), classes and current
 * cut-offs come from an engine made with the same config (so names match classes exactly as in a
 * cleaning run), the analysis runs on every CPU (proto_suggest_run), and the config written by
 * --config-out sets each class to its median over all inputs and each marker with a number to its
 * own (the median over the inputs it appears in).
 */
#include "client/clean/clean_suggest.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dsp/engine.h"
#include "dsp/hampel.h"
#include "formats/outfile.h"
#include "proto/suggest.h"

#define MAX_DOUBLES ((size_t)1 << 27)   /* 1 GiB of positions per input */

typedef struct acc {
	size_t n, cap;
	char (*name)[DSP_MARKER_NAME_MAX];
	int *cls;
	dsp_suggest_marker *m;
} acc;

static int threads_default(void)
{
	const char *e = getenv("MOCAP_THREADS");
	long n = e && *e ? strtol(e, NULL, 10) : sysconf(_SC_NPROCESSORS_ONLN);
	return n < 1 ? 1 : n > 16 ? 16 : (int)n;
}

static int read_all(const char *path, const clean_suggest_opts *o, fmt_reader **rp,
		    double **out, size_t *n_frames)
{
	fmt_error err = { "" };
	fmt_options fo = { .rate = o->rate };
	fmt_reader *r = fmt_reader_open(path, o->format, &fo, &err);
	if (!r) {
		fprintf(stderr, "%s: %s\n", o->prog, err.msg);
		return -1;
	}
	*rp = r;
	const fmt_info *in = fmt_reader_info(r);
	size_t w = 3 * in->n_markers, cap = 1024, n = 0;
	double *buf = NULL, t;
	int k;
	if (!w) {
		fprintf(stderr, "%s: %s: no markers\n", o->prog, path);
		return -1;
	}
	for (;;) {
		if (n == cap || !buf) {
			if (buf)
				cap *= 2;
			if (cap * w > MAX_DOUBLES) {
				fprintf(stderr, "%s: %s: too long for --suggest-cutoffs (more than %zu positions)\n",
					o->prog, path, MAX_DOUBLES);
				free(buf);
				return -1;
			}
			double *nb = realloc(buf, cap * w * sizeof(double));
			if (!nb) {
				fprintf(stderr, "%s: %s: out of memory\n", o->prog, path);
				free(buf);
				return -1;
			}
			buf = nb;
		}
		k = fmt_reader_next(r, buf + n * w, &t, &err);
		if (k <= 0)
			break;
		n++;
	}
	if (k < 0) {
		fprintf(stderr, "%s: %s\n", o->prog, err.msg);
		free(buf);
		return -1;
	}
	*out = buf;
	*n_frames = n;
	return 0;
}

static void print_hz(FILE *f, double v, const char *why)
{
	if (isfinite(v))
		fprintf(f, " %12.2f", v);
	else
		fprintf(f, " %12s", why);
}

static void print_table(FILE *f, const char *path, const proto_suggest *s)
{
	static const char axis[] = "xyz";
	fprintf(f, "# %s: %zu markers, %zu frames at %g Hz; residual analysis, order %d, line fit %g..%g Hz\n",
		path, s->n_markers, s->n_frames, s->rate, s->order,
		dsp_residual_fit_from(s->rate, s->noise_floor_hz), 0.45 * s->rate);
	fprintf(f, "%-24s %-12s %12s %12s %4s %10s %11s\n", "marker", "class", "current_hz",
		"suggested_hz", "axis", "noise_mm", "power_below");
	for (size_t i = 0; i < s->n_markers; i++) {
		const dsp_suggest_marker *m = &s->m[i];
		fprintf(f, "%-24s %-12s %12.2f", s->markers[i], s->class_names[s->cls[i]],
			s->current_hz[i]);
		print_hz(f, m->cutoff_hz, m->status == DSP_RESIDUAL_SHORT ? "short" : "noise");
		fprintf(f, " %4c %10.4f %11.5f\n", m->axis >= 0 ? axis[m->axis] : '-', m->noise_rms,
			m->power_below);
	}
	fprintf(f, "%-24s %7s %4s %12s %12s %10s %11s\n", "class", "markers", "ok", "current_hz",
		"suggested_hz", "noise_mm", "power_below");
	for (size_t c = 0; c < s->n_classes; c++) {
		const dsp_suggest_class *k = &s->c[c];
		if (!k->n_markers)
			continue;
		fprintf(f, "%-24s %7zu %4zu %12.2f", s->class_names[c], k->n_markers, k->n_ok,
			s->class_current_hz[c]);
		print_hz(f, k->cutoff_hz, "none");
		fprintf(f, " %10.4f %11.5f\n", k->noise_rms, k->power_below);
	}
	fprintf(f, "# short: no gap-free run of at least %g s; noise: R(fc) never falls to the noise line (nothing but noise)\n",
		DSP_RESIDUAL_MIN_RUN_S);
}

static int acc_add(acc *a, const proto_suggest *s)
{
	if (a->n + s->n_markers > a->cap) {
		size_t cap = (a->n + s->n_markers) * 2;
		void *p1 = realloc(a->name, cap * sizeof(*a->name));
		if (p1)
			a->name = p1;
		void *p2 = realloc(a->cls, cap * sizeof(*a->cls));
		if (p2)
			a->cls = p2;
		void *p3 = realloc(a->m, cap * sizeof(*a->m));
		if (p3)
			a->m = p3;
		if (!p1 || !p2 || !p3)
			return -ENOMEM;
		a->cap = cap;
	}
	for (size_t i = 0; i < s->n_markers; i++) {
		snprintf(a->name[a->n], sizeof(a->name[0]), "%s", s->markers[i]);
		a->cls[a->n] = s->cls[i];
		a->m[a->n] = s->m[i];
		a->n++;
	}
	return 0;
}

static int cmp_d(const void *x, const void *y)
{
	double a = *(const double *)x, b = *(const double *)y;
	return (a > b) - (a < b);
}

/* The config with the suggestions: classes take their median over every analysed marker, a
 * marker with a number of its own gets an override (median over the inputs it appears in). */
static int write_config(const clean_suggest_opts *o, const proto_config *cfg, const acc *a)
{
	proto_config out;
	proto_config_defaults(&out);
	int rc = 1;
	dsp_suggest_class *cl = calloc(DSP_CLASS_MAX, sizeof(*cl));
	double *v = malloc((a->n ? a->n : 1) * sizeof(double));
	dsp_marker_override *mk = NULL;
	proto_jsonw *w = proto_jsonw_create(0);
	if (!cl || !v || !w || proto_config_copy(&out, cfg) < 0 ||
	    dsp_suggest_classes(a->m, a->n, a->cls, cfg->engine.classes.n, cl) < 0) {
		fprintf(stderr, "%s: out of memory\n", o->prog);
		goto done;
	}
	for (size_t c = 0; c < out.engine.classes.n; c++)
		if (cl[c].n_ok)
			out.engine.classes.cls[c].cutoff_hz = cl[c].cutoff_hz;
	size_t nm = out.n_markers;
	mk = malloc((nm + a->n + 1) * sizeof(*mk));
	if (!mk) {
		fprintf(stderr, "%s: out of memory\n", o->prog);
		goto done;
	}
	if (nm)
		memcpy(mk, out.markers, nm * sizeof(*mk));
	for (size_t i = 0; i < a->n; i++) {
		size_t k = 0, seen = 0;
		for (size_t j = 0; j < a->n; j++)
			if (strcmp(a->name[j], a->name[i]) == 0) {
				if (j < i)
					seen = 1;
				if (a->m[j].status == DSP_RESIDUAL_OK)
					v[k++] = a->m[j].cutoff_hz;
			}
		if (seen || !k)
			continue;
		qsort(v, k, sizeof(double), cmp_d);
		double med = k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
		size_t at = nm;
		for (size_t j = 0; j < nm; j++)
			if (strcmp(mk[j].name, a->name[i]) == 0)
				at = j;
		if (at == nm) {
			if (nm >= PROTO_CONFIG_MARKERS_MAX)
				continue;
			memset(&mk[nm], 0, sizeof(mk[nm]));
			snprintf(mk[nm].name, sizeof(mk[nm].name), "%s", a->name[i]);
			nm++;
		}
		/* the file's precision: what the config writer keeps (12 digits) is what loads */
		mk[at].cutoff_hz = med;
	}
	free(out.markers);
	out.markers = mk;
	out.n_markers = nm;
	out.engine.overrides = mk;
	out.engine.n_overrides = nm;
	mk = NULL;
	proto_config_dump(&out, w);
	const char *txt = proto_jsonw_cstr(w);
	char tmp[4200];
	FILE *f = txt ? fmt_outfile_open(o->config_out, tmp, sizeof(tmp)) : NULL;
	if (!f) {
		fprintf(stderr, "%s: %s: %s\n", o->prog, o->config_out, strerror(txt ? errno : ENOMEM));
		goto done;
	}
	fputs(txt, f);
	fputc('\n', f);
	int r = fmt_outfile_close(f, tmp, o->config_out, 1);
	if (r < 0) {
		fprintf(stderr, "%s: %s: %s\n", o->prog, o->config_out, strerror(-r));
		goto done;
	}
	rc = 0;
done:
	free(mk);
	free(v);
	free(cl);
	proto_jsonw_destroy(&w);
	proto_config_free(&out);
	return rc;
}

static int suggest_one(const char *path, const char *stream, const clean_suggest_opts *o,
		       const proto_config *cfg, FILE *out, acc *a)
{
	fmt_reader *r = NULL;
	double *frames = NULL;
	size_t nf = 0;
	int rc = 1;
	dsp_engine *e = NULL;
	dsp_suggest_marker *m = NULL;
	int *cls = NULL;
	dsp_suggest_class cl[DSP_CLASS_MAX];
	const char *cnames[DSP_CLASS_MAX];
	double ccur[DSP_CLASS_MAX];
	proto_jsonw *w = NULL;
	if (read_all(path, o, &r, &frames, &nf) < 0)
		goto done;
	const fmt_info *in = fmt_reader_info(r);
	char eerr[512] = "";
	e = dsp_engine_create(in->rate, in->n_markers, in->names, NULL, &cfg->engine, NULL, eerr,
			      sizeof(eerr));
	if (!e) {
		fprintf(stderr, "%s: %s: %s\n", o->prog, path, eerr);
		goto done;
	}
	const dsp_engine_info *info = dsp_engine_info_get(e);
	size_t n = in->n_markers;
	m = calloc(n, sizeof(*m));
	cls = calloc(n, sizeof(*cls));
	if (!m || !cls) {
		fprintf(stderr, "%s: %s: out of memory\n", o->prog, path);
		goto done;
	}
	const dsp_class_table *ct = &cfg->engine.classes;
	for (size_t i = 0; i < n; i++) {
		int c = dsp_class_table_find(ct, info->classes[i]);
		cls[i] = c < 0 ? 0 : c;
	}
	for (size_t c = 0; c < ct->n; c++) {
		cnames[c] = ct->cls[c].name;
		ccur[c] = ct->cls[c].cutoff_hz;
	}
	if (cfg->engine.spikes.on)
		dsp_hampel_apply(frames, nf, 3 * n, 3 * n, cfg->engine.spikes.k, cfg->engine.spikes.t,
				 cfg->engine.spikes.min_mm, NULL);
	proto_suggest s = {
		.stream = stream, .rate = in->rate, .order = cfg->engine.order,
		.noise_floor_hz = cfg->engine.noise_floor_hz, .n_frames = nf, .n_markers = n,
		.markers = in->names, .cls = cls, .current_hz = info->cutoff_hz, .m = m,
		.n_classes = ct->n, .class_names = cnames, .class_current_hz = ccur, .c = cl,
	};
	char serr[400] = "";
	if (proto_suggest_run(&s, frames, threads_default(), serr, sizeof(serr)) < 0) {
		fprintf(stderr, "%s: %s: %s\n", o->prog, path, serr);
		goto done;
	}
	if (o->json) {
		w = proto_jsonw_create(0);
		const char *txt = w && proto_suggest_encode(&s, w) == 0 ? proto_jsonw_cstr(w) : NULL;
		if (!txt) {
			fprintf(stderr, "%s: out of memory\n", o->prog);
			goto done;
		}
		fprintf(out, "%s\n", txt);
	} else {
		print_table(out, path, &s);
	}
	if (a && acc_add(a, &s) < 0) {
		fprintf(stderr, "%s: out of memory\n", o->prog);
		goto done;
	}
	rc = 0;
done:
	proto_jsonw_destroy(&w);
	free(m);
	free(cls);
	dsp_engine_destroy(&e);
	free(frames);
	fmt_reader_destroy(&r);
	return rc;
}

int clean_suggest_main(char *const *paths, int n, const char *const *streams,
		       const clean_suggest_opts *o, const proto_config *cfg, FILE *out)
{
	acc a = { 0 };
	int rc = 0;
	for (int i = 0; i < n && rc == 0; i++)
		rc = suggest_one(paths[i], streams[i], o, cfg, out, o->config_out ? &a : NULL);
	if (rc == 0 && fflush(out) != 0) {
		fprintf(stderr, "%s: writing output: %s\n", o->prog, strerror(errno));
		rc = 1;
	}
	if (rc == 0 && o->config_out)
		rc = write_config(o, cfg, &a);
	free(a.name);
	free(a.cls);
	free(a.m);
	return rc;
}
