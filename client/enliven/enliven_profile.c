/* client/enliven/enliven_profile.c — mocap-enliven profile: the region-2 profile of a recording (the
 * offline engine, exactly as mocap-clean runs it, then dsp_profile_compute with lever arms from
 * the file's hierarchy or guessed parents) or of a live stream (the daemon's `profile` control
 * reply for region 2, plus a short subscription to frame.<s> for the lever arms); JSON I/O.
 */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <zmq.h>

#include "client/common/cli_curve.h"
#include "client/enliven/enliven.h"
#include "dsp/engine.h"
#include "formats/reader.h"
#include "proto/config.h"

int enliven_parse_double(const char *s, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end == s || *end || errno || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

void enliven_profile_default(enliven_profile *p)
{
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	dsp_profile_seed(&t, 12.0, p->e, DSP_CLASS_MAX, &p->n);
}

const dsp_profile_entry *enliven_profile_find(const enliven_profile *p, const char *cls)
{
	for (size_t i = 0; i < p->n; i++)
		if (strcasecmp(p->e[i].cls, cls) == 0)
			return &p->e[i];
	return NULL;
}

static double num_or_nan(json_t *v)
{
	return json_is_number(v) ? json_number_value(v) : NAN;
}

int enliven_profile_load(enliven_profile *p, const char *path)
{
	json_error_t je;
	json_t *root = json_load_file(path, 0, &je);
	if (!root) {
		fprintf(stderr, PROG ": %s:%d: %s\n", path, je.line, je.text);
		return 1;
	}
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	int rc = 1;
	const char *key;
	json_t *v;
	p->n = 0;
	if (!json_is_object(root)) {
		fprintf(stderr, PROG ": %s: expected an object {class: {...}}\n", path);
		goto done;
	}
	json_object_foreach(root, key, v) {
		json_t *band = json_object_get(v, "band_hz");
		json_t *deg = json_object_get(v, "rms_deg");
		if (!json_is_object(v) || !json_is_array(band) || json_array_size(band) != 2 ||
		    !json_is_number(json_array_get(band, 0)) || !json_is_number(json_array_get(band, 1))) {
			fprintf(stderr, PROG ": %s: %s.band_hz: expected [lo, hi] in Hz\n", path, key);
			goto done;
		}
		if (!json_is_number(deg) || json_number_value(deg) < 0) {
			fprintf(stderr, PROG ": %s: %s.rms_deg: expected a number >= 0\n", path, key);
			goto done;
		}
		if (p->n == DSP_CLASS_MAX || strlen(key) >= DSP_CLASS_NAME_MAX) {
			fprintf(stderr, PROG ": %s: %s: too many classes or name too long\n", path, key);
			goto done;
		}
		dsp_profile_entry *e = &p->e[p->n++];
		memset(e, 0, sizeof *e);
		snprintf(e->cls, sizeof e->cls, "%s", key);
		e->band_lo_hz = json_number_value(json_array_get(band, 0));
		e->band_hi_hz = json_number_value(json_array_get(band, 1));
		if (!(e->band_lo_hz > 0) || !(e->band_hi_hz > e->band_lo_hz)) {
			fprintf(stderr, PROG ": %s: %s.band_hz: expected 0 < lo < hi\n", path, key);
			goto done;
		}
		e->rms_deg = json_number_value(deg);
		e->rms_mm = num_or_nan(json_object_get(v, "rms_mm"));
		e->lever_mm = num_or_nan(json_object_get(v, "lever_mm"));
		int c = dsp_class_table_find(&t, key);
		e->seed_deg = c >= 0 ? t.cls[c].strength_deg : NAN;
	}
	rc = 0;
done:
	json_decref(root);
	return rc;
}

static json_t *num_or_null(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

int enliven_profile_write(const enliven_profile *p, FILE *f)
{
	json_t *root = json_object();
	for (size_t i = 0; i < p->n; i++) {
		const dsp_profile_entry *e = &p->e[i];
		json_t *o = json_object();
		json_object_set_new(o, "band_hz", json_pack("[ff]", e->band_lo_hz, e->band_hi_hz));
		json_object_set_new(o, "rms_mm", num_or_null(e->rms_mm));
		json_object_set_new(o, "rms_deg", num_or_null(e->rms_deg));
		json_object_set_new(o, "lever_mm", num_or_null(e->lever_mm));
		json_object_set_new(o, "markers", json_integer((json_int_t)e->n_markers));
		json_object_set_new(o, "seed_deg", num_or_null(e->seed_deg));
		json_object_set_new(root, e->cls, o);
	}
	int rc = json_dumpf(root, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(10));
	fputc('\n', f);
	json_decref(root);
	if (rc < 0 || ferror(f)) {
		fprintf(stderr, PROG ": writing the profile: %s\n", strerror(errno ? errno : EIO));
		return 1;
	}
	return 0;
}

void enliven_profile_table(const enliven_profile *p, FILE *f)
{
	fprintf(f, "%-12s %-13s %8s %11s %11s %11s %7s\n", "class", "band (Hz)", "markers",
		"rms (mm)", "rms (deg)", "seed (deg)", "ratio");
	for (size_t i = 0; i < p->n; i++) {
		const dsp_profile_entry *e = &p->e[i];
		char band[32];
		snprintf(band, sizeof band, "%g..%g", e->band_lo_hz, e->band_hi_hz);
		fprintf(f, "%-12s %-13s %8zu %11.4g %11.4g %11.4g %7.3g\n", e->cls, band,
			e->n_markers, e->rms_mm, e->rms_deg, e->seed_deg, e->rms_deg / e->seed_deg);
	}
}

/* Offline: run the engine over the file, lever arms from the positions. */
static const char *profile_units; /* --units: unit of a recording that declares none */

static int profile_file(const char *path, const char *config, enliven_profile *p)
{
	proto_config cfg;
	proto_config_defaults(&cfg);
	char cerr[512] = "";
	if (config && proto_config_load_file(&cfg, config, cerr, sizeof cerr) < 0) {
		fprintf(stderr, PROG ": %s\n", cerr);
		proto_config_free(&cfg);
		return 1;
	}
	fmt_error err = { "" };
	fmt_options fo = { .units = profile_units };
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, &fo, &err);
	if (!r) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		proto_config_free(&cfg);
		return 1;
	}
	const fmt_info *in = fmt_reader_info(r);
	int rc = 1, k;
	double *pos = malloc(in->n_markers * 3 * sizeof *pos);
	double *r2 = malloc(in->n_markers * sizeof *r2), *lev = malloc(in->n_markers * sizeof *lev);
	dsp_profile_lever *lv = NULL;
	dsp_engine_sink sink = { 0 };
	dsp_engine *e = dsp_engine_create(in->rate, in->n_markers, in->names, NULL, &cfg.engine,
					  &sink, cerr, sizeof cerr);
	if (!e) {
		fprintf(stderr, PROG ": %s: %s\n", path, cerr);
		goto done;
	}
	const dsp_engine_info *ei = dsp_engine_info_get(e);
	lv = dsp_profile_lever_create(in->n_markers, in->parents, ei->classes);
	if (!pos || !r2 || !lev || !lv) {
		fprintf(stderr, PROG ": %s: out of memory\n", path);
		goto done;
	}
	uint64_t seq = 0;
	double t;
	while ((k = fmt_reader_next(r, pos, &t, &err)) > 0) {
		dsp_profile_lever_push(lv, pos);
		if (dsp_engine_push(e, seq++, t, pos) < 0) {
			fprintf(stderr, PROG ": %s: frame %llu rejected\n", path,
				(unsigned long long)(seq - 1));
			goto done;
		}
	}
	if (k < 0) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		goto done;
	}
	dsp_engine_finish(e);
	if ((double)seq < ei->window_n) {
		fprintf(stderr, PROG ": %s: %llu frames, the %zu-frame spectral window needs more\n",
			path, (unsigned long long)seq, ei->window_n);
		goto done;
	}
	dsp_engine_profile(e, r2);
	dsp_profile_lever_get(lv, lev);
	if (dsp_profile_compute(&cfg.engine.classes, ei->noise_floor_hz, in->n_markers, ei->classes,
				ei->cutoff_hz, r2, lev, p->e, DSP_CLASS_MAX, &p->n) < 0) {
		fprintf(stderr, PROG ": %s: cannot aggregate the profile\n", path);
		goto done;
	}
	rc = 0;
done:
	dsp_engine_destroy(&e);
	dsp_profile_lever_destroy(&lv);
	free(pos);
	free(r2);
	free(lev);
	fmt_reader_destroy(&r);
	proto_config_free(&cfg);
	return rc;
}

static json_t *zmq_request(void *ctx, const char *ep, const char *req, int timeout_ms)
{
	void *s = zmq_socket(ctx, ZMQ_REQ);
	int zero = 0;
	json_t *reply = NULL;
	if (!s)
		return NULL;
	zmq_setsockopt(s, ZMQ_LINGER, &zero, sizeof zero);
	if (cli_curve_apply(PROG, s) == 0 && zmq_connect(s, ep) == 0 &&
	    zmq_send(s, req, strlen(req), 0) >= 0) {
		zmq_pollitem_t it = { s, 0, ZMQ_POLLIN, 0 };
		if (zmq_poll(&it, 1, timeout_ms) > 0) {
			zmq_msg_t m;
			zmq_msg_init(&m);
			if (zmq_msg_recv(&m, s, 0) >= 0)
				reply = json_loadb(zmq_msg_data(&m), zmq_msg_size(&m), 0, NULL);
			zmq_msg_close(&m);
		}
	}
	zmq_close(s);
	return reply;
}

static double mono_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Live: region 2 from the daemon's profile reply; lever arms from frame.<s> "pos" for
 * listen_s seconds (parents guessed by class chain: the stream message carries no hierarchy). */
static int profile_live(const char *ctl, const char *pub, const char *stream, double listen_s,
			enliven_profile *p)
{
	void *ctx = zmq_ctx_new();
	int rc = 1;
	char req[256];
	snprintf(req, sizeof req, "{\"cmd\":\"profile\",\"stream\":\"%s\"}", stream);
	json_t *rep = ctx ? zmq_request(ctx, ctl, req, 3000) : NULL;
	json_t *mk = rep ? json_object_get(rep, "markers") : NULL;
	size_t n = json_array_size(mk);
	char **cls = NULL;
	double *r2 = NULL, *cut = NULL, *lev = NULL, *pos = NULL;
	dsp_profile_lever *lv = NULL;
	void *sub = NULL;
	if (!rep) {
		fprintf(stderr, PROG ": %s: no reply to the profile call\n", ctl);
		goto done;
	}
	if (!json_is_true(json_object_get(rep, "ok")) || n == 0) {
		json_t *er = json_object_get(rep, "error");
		fprintf(stderr, PROG ": %s: profile %s: %s\n", ctl, stream,
			json_is_string(er) ? json_string_value(er) : "no markers");
		goto done;
	}
	cls = calloc(n, sizeof *cls);
	r2 = malloc(n * sizeof *r2);
	cut = malloc(n * sizeof *cut);
	lev = malloc(n * sizeof *lev);
	pos = malloc(3 * n * sizeof *pos);
	if (!cls || !r2 || !cut || !lev || !pos)
		goto done;
	for (size_t i = 0; i < n; i++) {
		json_t *m = json_array_get(mk, i);
		json_t *c = json_object_get(m, "class");
		cls[i] = strdup(json_is_string(c) ? json_string_value(c) : "other");
		r2[i] = num_or_nan(json_object_get(m, "region2_rms_mm"));
		cut[i] = num_or_nan(json_object_get(m, "cutoff_hz"));
		lev[i] = NAN;
	}
	lv = dsp_profile_lever_create(n, NULL, (const char *const *)cls);
	sub = zmq_socket(ctx, ZMQ_SUB);
	char topic[160];
	snprintf(topic, sizeof topic, "frame.%s", stream);
	if (lv && sub && cli_curve_apply(PROG, sub) == 0 && zmq_connect(sub, pub) == 0 &&
	    zmq_setsockopt(sub, ZMQ_SUBSCRIBE, topic, strlen(topic)) == 0) {
		double end = mono_s() + listen_s;
		zmq_pollitem_t it = { sub, 0, ZMQ_POLLIN, 0 };
		while (mono_s() < end) {
			if (zmq_poll(&it, 1, 100) <= 0)
				continue;
			zmq_msg_t part;
			json_t *msg = NULL;
			int more = 1;
			while (more) {
				zmq_msg_init(&part);
				if (zmq_msg_recv(&part, sub, 0) < 0) {
					zmq_msg_close(&part);
					break;
				}
				more = zmq_msg_more(&part);
				if (!more)
					msg = json_loadb(zmq_msg_data(&part), zmq_msg_size(&part), 0, NULL);
				zmq_msg_close(&part);
			}
			json_t *pa = json_object_get(msg, "pos");
			if (json_array_size(pa) == n) {
				for (size_t i = 0; i < n; i++) {
					json_t *q = json_array_get(pa, i);
					for (int a = 0; a < 3; a++)
						pos[3 * i + a] = num_or_nan(json_array_get(q, (size_t)a));
				}
				dsp_profile_lever_push(lv, pos);
			}
			json_decref(msg);
		}
		dsp_profile_lever_get(lv, lev);
	}
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	for (size_t i = 0; i < n; i++)
		if (dsp_class_table_find(&t, cls[i]) < 0)
			dsp_class_table_set(&t, cls[i], cut[i]);
	/* The reply's band_hz = [0, noise floor]; 12 Hz when absent. */
	double floor_hz = num_or_nan(json_array_get(json_object_get(rep, "band_hz"), 1));
	if (!(floor_hz > 0))
		floor_hz = 12.0;
	if (dsp_profile_compute(&t, floor_hz, n, (const char *const *)cls, cut, r2, lev, p->e,
				DSP_CLASS_MAX, &p->n) == 0)
		rc = 0;
done:
	if (sub) {
		int zero = 0;
		zmq_setsockopt(sub, ZMQ_LINGER, &zero, sizeof zero);
		zmq_close(sub);
	}
	for (size_t i = 0; cls && i < n; i++)
		free(cls[i]);
	free(cls);
	free(r2);
	free(cut);
	free(lev);
	free(pos);
	dsp_profile_lever_destroy(&lv);
	json_decref(rep);
	if (ctx)
		zmq_ctx_term(ctx);
	return rc;
}

int enliven_cmd_profile(int argc, char **argv)
{
	enum { O_EP = 256, O_STREAM, O_CONFIG, O_PUB, O_LISTEN, O_UNITS };
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, O_EP },
		{ "stream", required_argument, 0, O_STREAM },
		{ "publish-endpoint", required_argument, 0, O_PUB },
		{ "listen", required_argument, 0, O_LISTEN },
		{ "config", required_argument, 0, O_CONFIG },
		{ "units", required_argument, 0, O_UNITS },
		{ "output", required_argument, 0, 'o' },
		CLI_CURVE_OPTIONS,
		{ 0, 0, 0, 0 },
	};
	const char *ep = NULL, *stream = NULL, *config = NULL, *out = NULL;
	const char *pub = "tcp://127.0.0.1:5571";
	double listen_s = 2.0;
	int c;
	optind = 1;
	while ((c = getopt_long(argc, argv, ":o:", lo, NULL)) != -1) {
		switch (c) {
		case O_EP: ep = optarg; break;
		case O_STREAM: stream = optarg; break;
		case O_PUB: pub = optarg; break;
		case O_CONFIG: config = optarg; break;
		case O_UNITS:
			if (!(fmt_units_mm(optarg) > 0)) {
				fprintf(stderr, PROG ": --units: expected mm, cm, m or in, got '%s'\n", optarg);
				return 2;
			}
			profile_units = optarg;
			break;
		case O_LISTEN:
			if (enliven_parse_double(optarg, &listen_s) < 0 || listen_s < 0) {
				fprintf(stderr, PROG ": --listen: expected seconds >= 0, got '%s'\n", optarg);
				return 2;
			}
			break;
		case 'o': out = optarg; break;
		case CLI_OPT_SERVER_KEY:
		case CLI_OPT_KEY: cli_curve_option(c, optarg); break;
		default:
			fprintf(stderr, PROG ": profile: bad option '%s' (try --help)\n", argv[optind - 1]);
			return 2;
		}
	}
	int key_rc = cli_curve_load(PROG);
	if (key_rc)
		return key_rc;
	enliven_profile p = { 0 };
	int rc;
	if (ep) {
		if (!stream || optind != argc) {
			fprintf(stderr, PROG ": profile --endpoint needs --stream S and no FILE\n");
			return 2;
		}
		rc = profile_live(ep, pub, stream, listen_s, &p);
	} else {
		if (optind + 1 != argc) {
			fprintf(stderr, PROG ": profile: expected one FILE (or --endpoint EP --stream S)\n");
			return 2;
		}
		rc = profile_file(argv[optind], config, &p);
	}
	if (rc)
		return rc;
	FILE *f = out ? fopen(out, "w") : stdout;
	if (!f) {
		fprintf(stderr, PROG ": %s: %s\n", out, strerror(errno));
		return 1;
	}
	rc = enliven_profile_write(&p, f);
	if (out && fclose(f) != 0 && rc == 0) {
		fprintf(stderr, PROG ": %s: %s\n", out, strerror(errno));
		rc = 1;
	}
	enliven_profile_table(&p, stderr);
	return rc;
}
