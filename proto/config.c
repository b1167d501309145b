/* proto/config.c — strict loader and dumper of the JSON config file (see config.h, PROTOCOL.md).
 * The text is parsed by jansson (duplicate keys rejected), then every object's keys are checked
 * against the known set before any value is applied, and values are applied to a copy of the
 * config that replaces the caller's only when the whole file is valid.
 */
#include "proto/config.h"

#include "dsp/hampel.h"

#include <errno.h>
#include <jansson.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CFG_PATH_MAX 320

typedef struct cfg_ctx {
	const char *name; /* file name for messages */
	char *err;
	size_t errlen;
} cfg_ctx;

/* Keys and values quoted in messages come from the file: keep the message one line. */
static void cfg_one_line(char *s)
{
	for (; *s; s++)
		if ((unsigned char)*s < 0x20 || *s == 0x7f)
			*s = '?';
}

__attribute__((format(printf, 2, 3)))
static int cfg_fail(cfg_ctx *c, const char *fmt, ...)
{
	if (c->err && c->errlen) {
		int k = snprintf(c->err, c->errlen, "%s: ", c->name);
		if (k >= 0 && (size_t)k < c->errlen) {
			va_list ap;
			va_start(ap, fmt);
			vsnprintf(c->err + k, c->errlen - (size_t)k, fmt, ap);
			va_end(ap);
		}
		cfg_one_line(c->err);
	}
	return -EINVAL;
}

/* parent.key into out[CFG_PATH_MAX]; an over-long path is cut (it only appears in messages). */
static void cfg_join(char *out, const char *parent, const char *key)
{
	int k;
	if (parent && parent[0])
		k = snprintf(out, CFG_PATH_MAX, "%s.%s", parent, key);
	else
		k = snprintf(out, CFG_PATH_MAX, "%s", key);
	if (k < 0)
		out[0] = '\0';
}

static const char *cfg_type_name(const json_t *v)
{
	switch (json_typeof(v)) {
	case JSON_OBJECT: return "an object";
	case JSON_ARRAY: return "an array";
	case JSON_STRING: return "a string";
	case JSON_INTEGER: return "an integer";
	case JSON_REAL: return "a number";
	case JSON_TRUE:
	case JSON_FALSE: return "a boolean";
	case JSON_NULL: return "null";
	}
	return "?";
}

static int cfg_wrong_type(cfg_ctx *c, const char *path, const char *want, const json_t *v)
{
	return cfg_fail(c, "'%s' must be %s (got %s)", path, want, cfg_type_name(v));
}

/* Levenshtein distance of a and b, capped: returns 3 for anything >= 3 or longer than 40. */
static int cfg_distance(const char *a, const char *b)
{
	size_t la = strlen(a), lb = strlen(b);
	if (la > 40 || lb > 40 || (la > lb ? la - lb : lb - la) >= 3)
		return 3;
	int row[41];
	for (size_t j = 0; j <= lb; j++)
		row[j] = (int)j;
	for (size_t i = 1; i <= la; i++) {
		int diag = row[0];
		row[0] = (int)i;
		for (size_t j = 1; j <= lb; j++) {
			int up = row[j];
			int best = diag + (a[i - 1] != b[j - 1]);
			if (up + 1 < best)
				best = up + 1;
			if (row[j - 1] + 1 < best)
				best = row[j - 1] + 1;
			row[j] = best;
			diag = up;
		}
	}
	return row[lb] < 3 ? row[lb] : 3;
}

/* Every key of obj must be in known (NULL-terminated); a near miss gets a suggestion. */
static int cfg_check_keys(cfg_ctx *c, const json_t *obj, const char *path,
			  const char *const *known)
{
	const char *key;
	json_t *v;
	json_object_foreach((json_t *)obj, key, v) {
		size_t i = 0;
		while (known[i] && strcmp(known[i], key) != 0)
			i++;
		if (!known[i]) {
			char p[CFG_PATH_MAX];
			cfg_join(p, path, key);
			const char *near = NULL;
			int best = 3;
			for (size_t k = 0; known[k]; k++) {
				int d = cfg_distance(key, known[k]);
				if (d < best) {
					best = d;
					near = known[k];
				}
			}
			if (near)
				return cfg_fail(c, "unknown key '%s' (did you mean '%s'?)", p, near);
			return cfg_fail(c, "unknown key '%s'", p);
		}
	}
	return 0;
}

/* An object member that must itself be an object: 1 present, 0 absent, <0 error. */
static int cfg_get_obj(cfg_ctx *c, const json_t *parent, const char *ppath, const char *key,
		       json_t **out, const char *const *known)
{
	char p[CFG_PATH_MAX];
	json_t *v = json_object_get(parent, key);
	if (!v)
		return 0;
	cfg_join(p, ppath, key);
	if (!json_is_object(v))
		return cfg_wrong_type(c, p, "an object", v);
	int r = known ? cfg_check_keys(c, v, p, known) : 0;
	if (r)
		return r;
	*out = v;
	return 1;
}

enum cfg_range { CFG_GT0, CFG_GE0 };

static int cfg_get_num(cfg_ctx *c, const json_t *parent, const char *ppath, const char *key,
		       enum cfg_range range, double *out)
{
	char p[CFG_PATH_MAX];
	json_t *v = json_object_get(parent, key);
	if (!v)
		return 0;
	cfg_join(p, ppath, key);
	if (!json_is_number(v))
		return cfg_wrong_type(c, p, "a number", v);
	double x = json_number_value(v);
	if (range == CFG_GT0 && !(x > 0))
		return cfg_fail(c, "'%s' must be > 0 (got %g)", p, x);
	if (range == CFG_GE0 && !(x >= 0))
		return cfg_fail(c, "'%s' must be >= 0 (got %g)", p, x);
	*out = x;
	return 1;
}

static int cfg_get_int(cfg_ctx *c, const json_t *parent, const char *ppath, const char *key,
		       long long lo, long long hi, long long *out)
{
	char p[CFG_PATH_MAX];
	json_t *v = json_object_get(parent, key);
	if (!v)
		return 0;
	cfg_join(p, ppath, key);
	if (!json_is_integer(v))
		return cfg_wrong_type(c, p, "an integer", v);
	long long x = json_integer_value(v);
	if (x < lo || x > hi)
		return cfg_fail(c, "'%s' must be %lld..%lld (got %lld)", p, lo, hi, x);
	*out = x;
	return 1;
}

static int cfg_get_size(cfg_ctx *c, const json_t *parent, const char *ppath, const char *key,
			long long hi, size_t *out)
{
	long long x;
	int r = cfg_get_int(c, parent, ppath, key, 1, hi, &x);
	if (r > 0)
		*out = (size_t)x;
	return r;
}

int proto_config_endpoint_check(const char *ep)
{
	static const char *const scheme[] = { "tcp://", "ipc://", "inproc://" };
	if (!ep || strlen(ep) >= PROTO_ENDPOINT_MAX)
		return -EINVAL;
	for (size_t i = 0; i < 3; i++) {
		size_t n = strlen(scheme[i]);
		if (strncmp(ep, scheme[i], n) == 0)
			return ep[n] ? 0 : -EINVAL;
	}
	return -EINVAL;
}

static int cfg_endpoint(cfg_ctx *c, const char *path, const json_t *v, char *out)
{
	if (!json_is_string(v))
		return cfg_wrong_type(c, path, "an endpoint string", v);
	const char *s = json_string_value(v);
	if (strlen(s) >= PROTO_ENDPOINT_MAX)
		return cfg_fail(c, "'%s' is longer than %d bytes", path, PROTO_ENDPOINT_MAX - 1);
	if (proto_config_endpoint_check(s))
		return cfg_fail(c, "'%s': endpoint \"%s\" must start with tcp://, ipc:// or inproc:// "
				"followed by an address", path, s);
	memcpy(out, s, strlen(s) + 1);
	return 0;
}

/* "ingest" (string or array) and "subscribe" (array). */
static int cfg_endpoint_list(cfg_ctx *c, const json_t *root, const char *key, int allow_string,
			     size_t min, size_t max, size_t *n, char (*out)[PROTO_ENDPOINT_MAX])
{
	json_t *v = json_object_get(root, key);
	if (!v)
		return 0;
	if (allow_string && json_is_string(v)) {
		int r = cfg_endpoint(c, key, v, out[0]);
		if (r)
			return r;
		*n = 1;
		return 0;
	}
	if (!json_is_array(v))
		return cfg_wrong_type(c, key, allow_string ? "a string or an array of strings" :
				      "an array of strings", v);
	size_t k = json_array_size(v);
	if (k < min || k > max)
		return cfg_fail(c, "'%s' must hold %zu..%zu endpoints (got %zu)", key, min, max, k);
	for (size_t i = 0; i < k; i++) {
		char p[CFG_PATH_MAX];
		snprintf(p, sizeof p, "%s[%zu]", key, i);
		int r = cfg_endpoint(c, p, json_array_get(v, i), out[i]);
		if (r)
			return r;
	}
	*n = k;
	return 0;
}

static const char *const cfg_class_keys[] = { "cutoff_hz", "strength_deg", "match", NULL };

static int cfg_class(cfg_ctx *c, dsp_class_table *t, const char *name, const json_t *v)
{
	char path[CFG_PATH_MAX];
	cfg_join(path, "classes", name);
	if (!json_is_object(v))
		return cfg_wrong_type(c, path, "an object", v);
	int r = cfg_check_keys(c, v, path, cfg_class_keys);
	if (r)
		return r;
	if (!name[0] || strlen(name) >= DSP_CLASS_NAME_MAX)
		return cfg_fail(c, "'%s': a class name must be 1..%d bytes", path,
				DSP_CLASS_NAME_MAX - 1);
	int idx = dsp_class_table_find(t, name);
	if (idx < 0) {
		/* A new class starts with the cut-off and strength of "other". */
		int o = dsp_class_table_find(t, "other");
		double fc = o >= 0 ? t->cls[o].cutoff_hz : 2.0;
		double st = o >= 0 ? t->cls[o].strength_deg : 2.39e-3;
		idx = dsp_class_table_set(t, name, fc);
		if (idx == -ENOSPC)
			return cfg_fail(c, "'%s': too many classes (at most %d)", path, DSP_CLASS_MAX);
		if (idx < 0)
			return cfg_fail(c, "'%s': invalid class name", path);
		t->cls[idx].strength_deg = st;
	}
	dsp_class *cls = &t->cls[idx];
	if ((r = cfg_get_num(c, v, path, "cutoff_hz", CFG_GT0, &cls->cutoff_hz)) < 0)
		return r;
	if ((r = cfg_get_num(c, v, path, "strength_deg", CFG_GE0, &cls->strength_deg)) < 0)
		return r;
	json_t *m = json_object_get(v, "match");
	if (m) {
		char p[CFG_PATH_MAX];
		cfg_join(p, path, "match");
		if (!json_is_array(m))
			return cfg_wrong_type(c, p, "an array of strings", m);
		size_t k = json_array_size(m);
		if (k > DSP_CLASS_PATTERNS_MAX)
			return cfg_fail(c, "'%s' holds %zu patterns (at most %d)", p, k,
					DSP_CLASS_PATTERNS_MAX);
		for (size_t i = 0; i < k; i++) {
			json_t *s = json_array_get(m, i);
			char pi[CFG_PATH_MAX + 16];
			snprintf(pi, sizeof pi, "%s[%zu]", p, i);
			if (!json_is_string(s))
				return cfg_wrong_type(c, pi, "a string", s);
			size_t len = strlen(json_string_value(s));
			if (len == 0 || len >= DSP_CLASS_PATTERN_MAX)
				return cfg_fail(c, "'%s': a pattern must be 1..%d bytes", pi,
						DSP_CLASS_PATTERN_MAX - 1);
		}
		/* validated: replace the patterns */
		cls->n_match = k;
		for (size_t i = 0; i < k; i++) {
			const char *s = json_string_value(json_array_get(m, i));
			memcpy(cls->match[i], s, strlen(s) + 1);
		}
	}
	return 0;
}

static const char *const cfg_marker_keys[] = { "class", "cutoff_hz", NULL };

static int cfg_marker(cfg_ctx *c, proto_config *cfg, size_t cap, const char *name,
		      const json_t *v)
{
	char path[CFG_PATH_MAX];
	cfg_join(path, "markers", name);
	if (!json_is_object(v))
		return cfg_wrong_type(c, path, "an object", v);
	int r = cfg_check_keys(c, v, path, cfg_marker_keys);
	if (r)
		return r;
	if (!name[0] || strlen(name) >= DSP_MARKER_NAME_MAX)
		return cfg_fail(c, "'%s': a marker name must be 1..%d bytes", path,
				DSP_MARKER_NAME_MAX - 1);
	size_t i = 0;
	while (i < cfg->n_markers && strcmp(cfg->markers[i].name, name) != 0)
		i++;
	dsp_marker_override o;
	if (i < cfg->n_markers) {
		o = cfg->markers[i];
	} else {
		memset(&o, 0, sizeof o);
		memcpy(o.name, name, strlen(name) + 1);
	}
	json_t *cl = json_object_get(v, "class");
	if (cl) {
		char p[CFG_PATH_MAX + 8];
		snprintf(p, sizeof p, "%s.class", path);
		if (!json_is_string(cl))
			return cfg_wrong_type(c, p, "a string (a class name)", cl);
		const char *s = json_string_value(cl);
		int k = dsp_class_table_find(&cfg->engine.classes, s);
		if (k < 0)
			return cfg_fail(c, "'%s': unknown class '%s' (define it under \"classes\")",
					p, s);
		/* store the table's spelling (matching is case-insensitive) */
		memcpy(o.cls, cfg->engine.classes.cls[k].name,
		       strlen(cfg->engine.classes.cls[k].name) + 1);
	}
	if ((r = cfg_get_num(c, v, path, "cutoff_hz", CFG_GT0, &o.cutoff_hz)) < 0)
		return r;
	if (i == cfg->n_markers) {
		if (i >= cap)
			return cfg_fail(c, "'markers': too many entries");
		cfg->n_markers++;
	}
	cfg->markers[i] = o;
	return 0;
}

static int cfg_markers(cfg_ctx *c, proto_config *cfg, const json_t *root)
{
	json_t *m;
	int r = cfg_get_obj(c, root, "", "markers", &m, NULL);
	if (r <= 0)
		return r;
	size_t add = json_object_size(m);
	if (cfg->n_markers + add > PROTO_CONFIG_MARKERS_MAX)
		return cfg_fail(c, "'markers': more than %d entries", PROTO_CONFIG_MARKERS_MAX);
	size_t cap = cfg->n_markers + add;
	if (cap) {
		dsp_marker_override *p = realloc(cfg->markers, cap * sizeof *p);
		if (!p) {
			if (c->err && c->errlen)
				snprintf(c->err, c->errlen, "%s: out of memory", c->name);
			return -ENOMEM;
		}
		cfg->markers = p;
	}
	const char *key;
	json_t *v;
	json_object_foreach(m, key, v) {
		if ((r = cfg_marker(c, cfg, cap, key, v)))
			return r;
	}
	return 0;
}

static const char *const cfg_top_keys[] = {
	"ingest", "publish", "control", "subscribe", "idle_timeout_s", "filter", "classes",
	"markers", "noise_floor_hz", "sdft", "settled", "gaps", "output", "limits", "spikes",
	"security", "insecure", NULL,
};
static const char *const cfg_spikes_keys[] = { "enabled", "k", "t", "min_mm", NULL };
static const char *const cfg_filter_keys[] = { "order", "method", NULL };
static const char *const cfg_sdft_keys[] = { "window_s", "window", "bands_every_s", "probes_hz",
					     NULL };
static const char *const cfg_settled_keys[] = { "settle", "two_pass_correct", NULL };
static const char *const cfg_gaps_keys[] = { "max_gap_s", NULL };
static const char *const cfg_output_keys[] = { "raw", NULL };
static const char *const cfg_limits_keys[] = { "max_message_bytes", "max_streams", "max_markers",
					       "publish_hwm", "max_marker_rate", NULL };

static int cfg_sdft(cfg_ctx *c, dsp_engine_config *e, const json_t *root)
{
	json_t *s;
	int r = cfg_get_obj(c, root, "", "sdft", &s, cfg_sdft_keys);
	if (r <= 0)
		return r;
	if ((r = cfg_get_num(c, s, "sdft", "window_s", CFG_GT0, &e->window_s)) < 0)
		return r;
	if ((r = cfg_get_num(c, s, "sdft", "bands_every_s", CFG_GT0, &e->bands_every_s)) < 0)
		return r;
	json_t *w = json_object_get(s, "window");
	if (w) {
		if (!json_is_string(w))
			return cfg_wrong_type(c, "sdft.window", "a string (\"hann\" or \"rect\")", w);
		const char *k = json_string_value(w);
		if (strcmp(k, "hann") == 0)
			e->window = DSP_WINDOW_HANN;
		else if (strcmp(k, "rect") == 0)
			e->window = DSP_WINDOW_RECT;
		else
			return cfg_fail(c, "'sdft.window' must be \"hann\" or \"rect\" (got \"%s\")", k);
	}
	json_t *p = json_object_get(s, "probes_hz");
	if (p) {
		if (!json_is_array(p))
			return cfg_wrong_type(c, "sdft.probes_hz", "an array of numbers", p);
		size_t k = json_array_size(p);
		if (k > DSP_PROBES_MAX)
			return cfg_fail(c, "'sdft.probes_hz' holds %zu values (at most %d)", k,
					DSP_PROBES_MAX);
		double hz[DSP_PROBES_MAX];
		for (size_t i = 0; i < k; i++) {
			json_t *x = json_array_get(p, i);
			char pi[64];
			snprintf(pi, sizeof pi, "sdft.probes_hz[%zu]", i);
			if (!json_is_number(x))
				return cfg_wrong_type(c, pi, "a number", x);
			hz[i] = json_number_value(x);
			if (!(hz[i] > 0))
				return cfg_fail(c, "'%s' must be > 0 (got %g)", pi, hz[i]);
		}
		e->n_probes = k;
		memcpy(e->probes_hz, hz, k * sizeof hz[0]);
	}
	return 0;
}

/* "spikes": present = on (unless "enabled": false); k, t, min_mm as in dsp/hampel.h. */
static int cfg_spikes(cfg_ctx *c, dsp_engine_config *e, const json_t *root)
{
	json_t *s, *v;
	long long ll;
	int r = cfg_get_obj(c, root, "", "spikes", &s, cfg_spikes_keys);
	if (r <= 0)
		return r;
	e->spikes.on = true;
	if ((v = json_object_get(s, "enabled"))) {
		if (!json_is_boolean(v))
			return cfg_wrong_type(c, "spikes.enabled", "a boolean", v);
		e->spikes.on = json_is_true(v);
	}
	if ((r = cfg_get_int(c, s, "spikes", "k", 1, DSP_HAMPEL_K_MAX, &ll)) < 0)
		return r;
	if (r > 0)
		e->spikes.k = (size_t)ll;
	if ((r = cfg_get_num(c, s, "spikes", "t", CFG_GT0, &e->spikes.t)) < 0)
		return r;
	if ((r = cfg_get_num(c, s, "spikes", "min_mm", CFG_GE0, &e->spikes.min_mm)) < 0)
		return r;
	return 0;
}

/* Apply root (a JSON object) to cfg. */
static int cfg_apply(cfg_ctx *c, proto_config *cfg, const json_t *root)
{
	dsp_engine_config *e = &cfg->engine;
	json_t *o, *v;
	long long ll;
	int r = cfg_check_keys(c, root, "", cfg_top_keys);
	if (r)
		return r;
	if ((r = cfg_endpoint_list(c, root, "ingest", 1, 1, PROTO_INGEST_MAX, &cfg->n_ingest,
				   cfg->ingest)))
		return r;
	if ((v = json_object_get(root, "publish")) && (r = cfg_endpoint(c, "publish", v,
									  cfg->publish)))
		return r;
	if ((v = json_object_get(root, "control")) && (r = cfg_endpoint(c, "control", v,
									  cfg->control)))
		return r;
	if ((r = cfg_endpoint_list(c, root, "subscribe", 0, 0, PROTO_SUBSCRIBE_MAX,
				   &cfg->n_subscribe, cfg->subscribe)))
		return r;
	if ((r = cfg_get_num(c, root, "", "idle_timeout_s", CFG_GE0, &cfg->idle_timeout_s)) < 0)
		return r;
	if ((r = cfg_get_obj(c, root, "", "filter", &o, cfg_filter_keys)) < 0)
		return r;
	if (r > 0) {
		if ((r = cfg_get_int(c, o, "filter", "order", 1, 8, &ll)) < 0)
			return r;
		if (r > 0)
			e->order = (int)ll;
		json_t *m = json_object_get(o, "method");
		if (m) {
			const char *k = json_is_string(m) ? json_string_value(m) : NULL;
			if (!k)
				return cfg_wrong_type(c, "filter.method", "a string (\"iir\" or \"fft\")", m);
			if (strcmp(k, "iir") == 0)
				e->method = DSP_METHOD_IIR;
			else if (strcmp(k, "fft") == 0)
				e->method = DSP_METHOD_FFT;
			else
				return cfg_fail(c, "'filter.method' must be \"iir\" or \"fft\" (got \"%s\")", k);
		}
	}
	if ((r = cfg_get_obj(c, root, "", "classes", &o, NULL)) < 0)
		return r;
	if (r > 0) {
		const char *key;
		json_object_foreach(o, key, v) {
			if ((r = cfg_class(c, &e->classes, key, v)))
				return r;
		}
	}
	if ((r = cfg_markers(c, cfg, root)))
		return r;
	if ((r = cfg_get_num(c, root, "", "noise_floor_hz", CFG_GT0, &e->noise_floor_hz)) < 0)
		return r;
	if ((r = cfg_sdft(c, e, root)))
		return r;
	if ((r = cfg_spikes(c, e, root)))
		return r;
	if ((r = cfg_get_obj(c, root, "", "settled", &o, cfg_settled_keys)) < 0)
		return r;
	if (r > 0) {
		if ((r = cfg_get_num(c, o, "settled", "settle", CFG_GT0, &e->settle)) < 0)
			return r;
		if ((v = json_object_get(o, "two_pass_correct"))) {
			if (!json_is_boolean(v))
				return cfg_wrong_type(c, "settled.two_pass_correct", "a boolean", v);
			e->two_pass_correct = json_is_true(v);
		}
	}
	if ((r = cfg_get_obj(c, root, "", "gaps", &o, cfg_gaps_keys)) < 0)
		return r;
	if (r > 0 && (r = cfg_get_num(c, o, "gaps", "max_gap_s", CFG_GE0, &e->max_gap_s)) < 0)
		return r;
	if ((r = cfg_get_obj(c, root, "", "output", &o, cfg_output_keys)) < 0)
		return r;
	if (r > 0 && (v = json_object_get(o, "raw"))) {
		if (!json_is_boolean(v))
			return cfg_wrong_type(c, "output.raw", "a boolean", v);
		e->raw = json_is_true(v);
	}
	if ((r = cfg_get_obj(c, root, "", "limits", &o, cfg_limits_keys)) < 0)
		return r;
	if (r > 0) {
		if ((r = cfg_get_size(c, o, "limits", "max_message_bytes", 1LL << 30,
				      &cfg->max_message_bytes)) < 0)
			return r;
		if ((r = cfg_get_size(c, o, "limits", "max_streams", 1LL << 16,
				      &cfg->max_streams)) < 0)
			return r;
		if ((r = cfg_get_size(c, o, "limits", "max_markers", 1LL << 20,
				      &cfg->max_markers)) < 0)
			return r;
		if ((r = cfg_get_size(c, o, "limits", "publish_hwm", 1LL << 24,
				      &cfg->publish_hwm)) < 0)
			return r;
		if ((r = cfg_get_num(c, o, "limits", "max_marker_rate", CFG_GT0,
				     &cfg->max_marker_rate)) < 0)
			return r;
	}
	if ((r = cfg_get_obj(c, root, "", "security", &o, proto_config_security_keys)) < 0)
		return r;
	char sm[200];
	if (proto_config_security_apply(cfg, r > 0 ? o : NULL, json_object_get(root, "insecure"), sm,
					sizeof(sm)) < 0)
		return cfg_fail(c, "%s", sm);
	return 0;
}

void proto_config_defaults(proto_config *cfg)
{
	memset(cfg, 0, sizeof *cfg);
	cfg->n_ingest = 1;
	snprintf(cfg->ingest[0], PROTO_ENDPOINT_MAX, "%s", "tcp://127.0.0.1:5570");
	snprintf(cfg->publish, PROTO_ENDPOINT_MAX, "%s", "tcp://127.0.0.1:5571");
	snprintf(cfg->control, PROTO_ENDPOINT_MAX, "%s", "tcp://127.0.0.1:5572");
	cfg->idle_timeout_s = 10.0;
	cfg->max_message_bytes = 1048576;
	cfg->max_streams = 64;
	cfg->max_markers = 1024;
	cfg->publish_hwm = 100000;
	cfg->max_marker_rate = 2e6;
	dsp_engine_config_defaults(&cfg->engine);
	cfg->engine.n_overrides = 0;
	cfg->engine.overrides = NULL;
}

void proto_config_free(proto_config *cfg)
{
	if (!cfg)
		return;
	free(cfg->markers);
	proto_config_defaults(cfg);
}

int proto_config_copy(proto_config *dst, const proto_config *src)
{
	dsp_marker_override *m = NULL;
	if (src->n_markers) {
		m = malloc(src->n_markers * sizeof *m);
		if (!m)
			return -ENOMEM;
		memcpy(m, src->markers, src->n_markers * sizeof *m);
	}
	free(dst->markers);
	*dst = *src;
	dst->markers = m;
	dst->engine.overrides = m;
	dst->engine.n_overrides = src->n_markers;
	return 0;
}

int proto_config_load_string(proto_config *cfg, const char *text, const char *name, char *err,
			     size_t errlen)
{
	cfg_ctx c = { name ? name : "config", err, errlen };
	if (err && errlen)
		err[0] = '\0';
	const char *p = text;
	while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
		p++;
	if (!*p)
		return cfg_fail(&c, "empty file (expected a JSON object)");
	json_error_t je;
	json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &je);
	if (!root) {
		if (err && errlen) {
			snprintf(err, errlen, "%s:%d:%d: %s", c.name, je.line, je.column, je.text);
			cfg_one_line(err);
		}
		return -EINVAL;
	}
	if (!json_is_object(root)) {
		json_decref(root);
		return cfg_fail(&c, "the top level must be a JSON object");
	}
	proto_config tmp;
	memset(&tmp, 0, sizeof tmp);
	int r = proto_config_copy(&tmp, cfg);
	if (r == 0)
		r = cfg_apply(&c, &tmp, root);
	json_decref(root);
	if (r) {
		if (r == -ENOMEM && err && errlen && !err[0])
			snprintf(err, errlen, "%s: out of memory", c.name);
		free(tmp.markers);
		return r;
	}
	free(cfg->markers);
	*cfg = tmp;
	cfg->engine.overrides = cfg->markers;
	cfg->engine.n_overrides = cfg->n_markers;
	return 0;
}

int proto_config_load_file(proto_config *cfg, const char *path, char *err, size_t errlen)
{
	if (err && errlen)
		err[0] = '\0';
	FILE *f = fopen(path, "rb");
	if (!f) {
		int e = errno;
		if (err && errlen)
			snprintf(err, errlen, "%s: %s", path, strerror(e));
		return -e;
	}
	char *buf = malloc(PROTO_CONFIG_FILE_MAX + 1);
	if (!buf) {
		fclose(f);
		if (err && errlen)
			snprintf(err, errlen, "%s: out of memory", path);
		return -ENOMEM;
	}
	size_t n = fread(buf, 1, PROTO_CONFIG_FILE_MAX + 1, f);
	int rerr = ferror(f) ? errno : 0;
	fclose(f);
	int r;
	if (rerr) {
		if (err && errlen)
			snprintf(err, errlen, "%s: %s", path, strerror(rerr));
		r = -rerr;
	} else if (n > PROTO_CONFIG_FILE_MAX) {
		if (err && errlen)
			snprintf(err, errlen, "%s: larger than %u bytes", path, PROTO_CONFIG_FILE_MAX);
		r = -EFBIG;
	} else if (memchr(buf, '\0', n)) {
		if (err && errlen)
			snprintf(err, errlen, "%s: NUL byte in the file", path);
		r = -EINVAL;
	} else {
		buf[n] = '\0';
		r = proto_config_load_string(cfg, buf, path, err, errlen);
	}
	free(buf);
	return r;
}

int proto_config_dump(const proto_config *cfg, proto_jsonw *w)
{
	const dsp_engine_config *e = &cfg->engine;
	proto_jsonw_obj_begin(w);
	proto_jsonw_key(w, "ingest");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < cfg->n_ingest; i++)
		proto_jsonw_str(w, cfg->ingest[i]);
	proto_jsonw_arr_end(w);
	proto_jsonw_kv_str(w, "publish", cfg->publish);
	proto_jsonw_kv_str(w, "control", cfg->control);
	proto_jsonw_key(w, "subscribe");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < cfg->n_subscribe; i++)
		proto_jsonw_str(w, cfg->subscribe[i]);
	proto_jsonw_arr_end(w);
	proto_jsonw_kv_double(w, "idle_timeout_s", cfg->idle_timeout_s);
	proto_jsonw_key(w, "filter");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_i64(w, "order", e->order);
	proto_jsonw_kv_str(w, "method", e->method == DSP_METHOD_FFT ? "fft" : "iir");
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "classes");
	proto_jsonw_obj_begin(w);
	for (size_t i = 0; i < e->classes.n; i++) {
		const dsp_class *cl = &e->classes.cls[i];
		proto_jsonw_key(w, cl->name);
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_double(w, "cutoff_hz", cl->cutoff_hz);
		proto_jsonw_kv_double(w, "strength_deg", cl->strength_deg);
		proto_jsonw_key(w, "match");
		proto_jsonw_arr_begin(w);
		for (size_t k = 0; k < cl->n_match && k < DSP_CLASS_PATTERNS_MAX; k++)
			proto_jsonw_str(w, cl->match[k]);
		proto_jsonw_arr_end(w);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "markers");
	proto_jsonw_obj_begin(w);
	for (size_t i = 0; i < cfg->n_markers; i++) {
		const dsp_marker_override *m = &cfg->markers[i];
		proto_jsonw_key(w, m->name);
		proto_jsonw_obj_begin(w);
		if (m->cls[0])
			proto_jsonw_kv_str(w, "class", m->cls);
		if (m->cutoff_hz > 0)
			proto_jsonw_kv_double(w, "cutoff_hz", m->cutoff_hz);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_obj_end(w);
	proto_jsonw_kv_double(w, "noise_floor_hz", e->noise_floor_hz);
	proto_jsonw_key(w, "sdft");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_double(w, "window_s", e->window_s);
	proto_jsonw_kv_str(w, "window", e->window == DSP_WINDOW_RECT ? "rect" : "hann");
	proto_jsonw_kv_double(w, "bands_every_s", e->bands_every_s);
	proto_jsonw_key(w, "probes_hz");
	proto_jsonw_arr_begin(w);
	for (size_t i = 0; i < e->n_probes && i < DSP_PROBES_MAX; i++)
		proto_jsonw_double(w, e->probes_hz[i]);
	proto_jsonw_arr_end(w);
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "settled");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_double(w, "settle", e->settle);
	proto_jsonw_kv_bool(w, "two_pass_correct", e->two_pass_correct);
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "gaps");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_double(w, "max_gap_s", e->max_gap_s);
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "output");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_bool(w, "raw", e->raw);
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "spikes");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_bool(w, "enabled", e->spikes.on);
	proto_jsonw_kv_u64(w, "k", e->spikes.k);
	proto_jsonw_kv_double(w, "t", e->spikes.t);
	proto_jsonw_kv_double(w, "min_mm", e->spikes.min_mm);
	proto_jsonw_obj_end(w);
	proto_jsonw_key(w, "limits");
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_u64(w, "max_message_bytes", cfg->max_message_bytes);
	proto_jsonw_kv_u64(w, "max_streams", cfg->max_streams);
	proto_jsonw_kv_u64(w, "max_markers", cfg->max_markers);
	proto_jsonw_kv_u64(w, "publish_hwm", cfg->publish_hwm);
	proto_jsonw_kv_double(w, "max_marker_rate", cfg->max_marker_rate);
	proto_jsonw_obj_end(w);
	proto_config_security_dump(cfg, w);
	return proto_jsonw_obj_end(w);
}
