/* client/sub/sub_out.c — output formats of mocap-sub (see sub_out.h).
 * NDJSON copies the message bytes verbatim around the topic (proto_msg_ndjson_line, the same
 * builder mocap-clean uses), so a recording is byte-for-byte what mocap-clean writes for the same
 * input. CSV re-prints the published numbers with proto_jsonw_fmt_double: they were written with
 * 12 significant digits, and a 12-digit decimal survives strtod + 12-digit formatting unchanged,
 * so rows equal mocap-clean --csv rows. Frame rows are parsed by a small non-allocating scanner
 * (stream messages, rare, and human lines use jansson). Human lines show the first marker present.
 */
#include "client/sub/sub_out.h"

#include "client/sub/sub_topics.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "formats/elan.h"
#include "proto/columns.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

typedef struct stream_info {
	char *name;          /* owned */
	json_t *markers;     /* owned reference: array of marker names */
} stream_info;

struct sub_out {
	FILE *f;
	sub_mode mode;
	bool settled;
	int err;
	unsigned long skipped;
	proto_jsonw *w;
	char topic[PROTO_TOPIC_MAX * 2];
	stream_info *streams;
	size_t n_streams, cap_streams;
	char *csv_stream;    /* the stream the CSV records (first stream message seen); owned */
	size_t csv_markers;
	bool csv_warned;     /* said once that other streams are not recorded */
	const char *elan_dir;   /* SUB_ELAN: borrowed */
	bool elan_eaf;
	fmt_elan *elan;
	size_t elan_rows;    /* rows since the last fmt_elan_sync */
	size_t elan_every;   /* sync after this many rows (one second of the stream) */
	double elan_synced;  /* CLOCK_MONOTONIC seconds of the last sync */
	char errmsg[600];    /* "<file>: <reason>" of a failed ELAN write, or "" */
	double *erow;        /* 5 * csv_markers values of one CSV/ELAN row */
	char *text;          /* NUL-terminated copy of a frame message; owned, grows only */
	size_t text_cap;
	char num[PROTO_JSONW_DOUBLE_MAX];
};

sub_out *sub_out_create(FILE *f, sub_mode mode, bool settled)
{
	sub_out *o = calloc(1, sizeof(*o));
	if (!o)
		return NULL;
	o->f = f;
	o->mode = mode;
	o->settled = settled;
	o->w = proto_jsonw_create(1 << 16);
	if (!o->w) {
		free(o);
		return NULL;
	}
	return o;
}

void sub_out_destroy(sub_out **op)
{
	if (!op || !*op)
		return;
	sub_out *o = *op;
	for (size_t i = 0; i < o->n_streams; i++) {
		free(o->streams[i].name);
		json_decref(o->streams[i].markers);
	}
	free(o->streams);
	free(o->csv_stream);
	fmt_elan_destroy(&o->elan);
	free(o->erow);
	free(o->text);
	proto_jsonw_destroy(&o->w);
	free(o);
	*op = NULL;
}

void sub_out_elan(sub_out *o, const char *dir, bool eaf)
{
	o->elan_dir = dir;
	o->elan_eaf = eaf;
}

int sub_out_finish(sub_out *o, char *err, size_t errlen)
{
	if (!o->elan)
		return 0;
	if (o->err) { /* said by the caller (sub_out_errmsg); the files stay as they are */
		fmt_elan_destroy(&o->elan);
		return 0;
	}
	fmt_error fe = { "" };
	int r = fmt_elan_finish(o->elan, &fe);
	if (r < 0)
		snprintf(err, errlen, "%s", fe.msg);
	fmt_elan_destroy(&o->elan);
	return r;
}

static double mono_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ELAN: the tsconf rewritten when rows came since the last time and a second of the stream or
 * of wall time has passed. 0 or negative errno (o->errmsg names the file). */
static int elan_sync(sub_out *o)
{
	if (!o->elan || o->elan_rows == 0 || o->err)
		return o->err;
	double now = mono_s();
	if (o->elan_rows < o->elan_every && now - o->elan_synced < 1.0)
		return 0;
	fmt_error fe = { "" };
	int r = fmt_elan_sync(o->elan, &fe);
	o->elan_rows = 0;
	o->elan_synced = now;
	if (r < 0) {
		o->err = r;
		snprintf(o->errmsg, sizeof(o->errmsg), "%s", fe.msg); /* names the file */
	}
	return r;
}

int sub_out_flush(sub_out *o)
{
	return elan_sync(o);
}

const char *sub_out_errmsg(const sub_out *o)
{
	return o->errmsg[0] ? o->errmsg : NULL;
}

int sub_out_errno(const sub_out *o)
{
	return o->err ? -o->err : 0;
}

unsigned long sub_out_skipped(const sub_out *o)
{
	return o->skipped;
}

static void put(sub_out *o, const char *s, size_t n)
{
	if (!o->err && n && (fwrite(s, 1, n, o->f) != n || ferror(o->f)))
		o->err = errno > 0 ? -errno : -EIO; /* kept: later calls may change errno */
}

static void puts_(sub_out *o, const char *s)
{
	put(o, s, strlen(s));
}

static stream_info *find_stream(sub_out *o, const char *name)
{
	for (size_t i = 0; i < o->n_streams; i++)
		if (strcmp(o->streams[i].name, name) == 0)
			return &o->streams[i];
	return NULL;
}

/* Remember the marker names of a stream message (replacing older ones). */
static int note_stream(sub_out *o, json_t *msg)
{
	const char *name = json_string_value(json_object_get(msg, "stream"));
	json_t *mk = json_object_get(msg, "markers");
	if (!name || !json_is_array(mk))
		return 0;
	stream_info *s = find_stream(o, name);
	if (!s) {
		if (o->n_streams == o->cap_streams) {
			size_t cap = o->cap_streams ? 2 * o->cap_streams : 4;
			stream_info *ns = realloc(o->streams, cap * sizeof(*ns));
			if (!ns)
				return -ENOMEM;
			o->streams = ns;
			o->cap_streams = cap;
		}
		char *cp = strdup(name);
		if (!cp)
			return -ENOMEM;
		s = &o->streams[o->n_streams++];
		s->name = cp;
		s->markers = NULL;
	}
	json_decref(s->markers);
	s->markers = json_incref(mk);
	return 0;
}

static double num(json_t *v)
{
	return json_is_number(v) ? json_number_value(v) : NAN;
}

/* ---- CSV ---- */

/* ELAN files for the recorded stream: per marker x, y, z, speed, accel (mocap-clean --elan's
 * columns without --elan-raw). */
static const char *column_marker(const void *mk, size_t m)
{
	return json_string_value(json_array_get(mk, m));
}

static int elan_header(sub_out *o, json_t *msg, json_t *mk)
{
	size_t nc = PROTO_COLUMNS * o->csv_markers;
	proto_columns cols;
	o->erow = malloc((nc ? nc : 1) * sizeof(double));
	int bad = proto_columns_make(&cols, o->csv_markers, PROTO_COLUMNS, column_marker, mk) < 0;
	int rc = bad || !o->erow ? -ENOMEM : 0;
	if (rc == 0) {
		fmt_error err = { "" };
		double rate = num(json_object_get(msg, "rate"));
		o->elan = fmt_elan_create_live(o->elan_dir, o->csv_stream,
					       (const char *const *)cols.names, cols.units, nc, rate,
					       o->elan_eaf, &err);
		o->elan_every = rate >= 1 && rate < 1e6 ? (size_t)ceil(rate) : 1;
		o->elan_synced = mono_s();
		if (!o->elan) {
			snprintf(o->errmsg, sizeof(o->errmsg), "%s", err.msg);
			rc = -EIO;
			o->err = -EIO;
		}
	}
	proto_columns_free(&cols);
	return rc < 0 ? rc : 1;
}

static int csv_header(sub_out *o, json_t *msg)
{
	const char *name = json_string_value(json_object_get(msg, "stream"));
	json_t *mk = json_object_get(msg, "markers");
	if (o->csv_stream || !name || !json_is_array(mk))
		return 0;
	o->csv_stream = strdup(name);
	if (!o->csv_stream)
		return -ENOMEM;
	o->csv_markers = json_array_size(mk);
	if (o->mode == SUB_ELAN)
		return elan_header(o, msg, mk);
	o->erow = malloc((o->csv_markers ? PROTO_COLUMNS * o->csv_markers : 1) * sizeof(double));
	if (!o->erow)
		return -ENOMEM;
	puts_(o, "time");
	for (size_t m = 0; m < o->csv_markers; m++) {
		const char *mn = json_string_value(json_array_get(mk, m));
		for (int k = 0; k < PROTO_COLUMNS; k++) {
			put(o, ",", 1);
			puts_(o, mn ? mn : "");
			puts_(o, proto_column_suffix[k]);
		}
	}
	put(o, "\n", 1);
	return 1;
}

/* Non-allocating parse of frame fields (the per-frame path of --csv/--elan). p points into a
 * NUL-terminated copy of the message, so strtod always stops inside it. */
static const char *skip_sp(const char *p)
{
	while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
		p++;
	return p;
}

/* A number, or null (NaN). NULL on anything else. */
static const char *scan_num(const char *p, double *v)
{
	p = skip_sp(p);
	if (strncmp(p, "null", 4) == 0) {
		*v = NAN;
		return p + 4;
	}
	char *end;
	*v = strtod(p, &end);
	return end == p ? NULL : end;
}

/* An array of n entries, each null or (width 1) a number or (width 3) [x,y,z]; entry m goes to
 * out[m * stride .. + width - 1]. NULL unless exactly n entries parse. */
static const char *scan_array(const char *p, size_t n, int width, double *out, size_t stride)
{
	p = skip_sp(p);
	if (*p++ != '[')
		return NULL;
	for (size_t m = 0; m < n; m++) {
		p = skip_sp(p);
		if (m) {
			if (*p++ != ',')
				return NULL;
			p = skip_sp(p);
		}
		double *o = out + m * stride;
		if (width == 1 || strncmp(p, "null", 4) == 0) {
			double v;
			if (!(p = scan_num(p, &v)))
				return NULL;
			for (int a = 0; a < width; a++)
				o[a] = v;
			continue;
		}
		if (*p++ != '[')
			return NULL;
		for (int a = 0; a < 3; a++) {
			p = skip_sp(p);
			if (a && *p++ != ',')
				return NULL;
			if (!(p = scan_num(p, &o[a])))
				return NULL;
		}
		p = skip_sp(p);
		if (*p++ != ']')
			return NULL;
	}
	p = skip_sp(p);
	return *p == ']' ? p + 1 : NULL;
}

/* Is the top-level string field key exactly "want"? (Stream names and tiers need no escapes.) */
static bool field_is(const char *msg, size_t len, const char *key, const char *want)
{
	const char *v;
	size_t vl, wl = strlen(want);
	return sub_json_field(msg, len, key, &v, &vl) && vl == wl + 2 && v[0] == '"' &&
	       memcmp(v + 1, want, wl) == 0 && v[wl + 1] == '"';
}

static int csv_row(sub_out *o, const char *msg, size_t len)
{
	if (!field_is(msg, len, "tier", o->settled ? "settled" : "live"))
		return 0;
	if (!o->csv_stream || !field_is(msg, len, "stream", o->csv_stream)) {
		if (o->csv_stream && !o->csv_warned) {
			fprintf(stderr, "mocap-sub: --%s records stream '%s' only; ignoring the others\n",
				o->mode == SUB_ELAN ? "elan" : "csv", o->csv_stream);
			o->csv_warned = true;
		}
		o->skipped += o->csv_stream == NULL; /* frames before the stream message have no columns */
		return 0;
	}
	if (o->mode == SUB_ELAN && !o->elan)
		return 0;
	/* A NUL-terminated private copy (the buffer only grows). */
	if (len + 1 > o->text_cap) {
		char *t = realloc(o->text, len + 1);
		if (!t)
			return -ENOMEM;
		o->text = t;
		o->text_cap = len + 1;
	}
	memcpy(o->text, msg, len);
	o->text[len] = 0;
	size_t nm = o->csv_markers, vl;
	const char *v;
	double t = NAN;
	double *row = o->erow;
	int ok = 1;
	if (sub_json_field(o->text, len, "t", &v, &vl) && !scan_num(v, &t))
		ok = 0;
	ok = ok && sub_json_field(o->text, len, "pos", &v, &vl) && scan_array(v, nm, 3, row, 5) &&
	     sub_json_field(o->text, len, "speed", &v, &vl) && scan_array(v, nm, 1, row + 3, 5) &&
	     sub_json_field(o->text, len, "accel", &v, &vl) && scan_array(v, nm, 1, row + 4, 5);
	if (!ok) {
		o->skipped++;
		return 0;
	}
	for (size_t m = 0; m < nm; m++) { /* a marker with any missing coordinate is missing */
		double *p = row + 5 * m;
		if (isnan(p[0]) || isnan(p[1]) || isnan(p[2]))
			p[0] = p[1] = p[2] = NAN;
	}
	if (o->mode == SUB_ELAN) {
		int r = fmt_elan_row(o->elan, t, row);
		if (r < 0) {
			o->err = r;
			snprintf(o->errmsg, sizeof(o->errmsg), "%s: %s", fmt_elan_csv_path(o->elan),
				 strerror(-r));
			return r;
		}
		o->elan_rows++;
		r = elan_sync(o);
		return r < 0 ? r : 1;
	}
	size_t k = proto_jsonw_fmt_double(t, o->num); /* as mocap-clean: NaN -> "null" */
	put(o, o->num, k);
	for (size_t i = 0; i < 5 * nm; i++) {
		put(o, ",", 1);
		if (!isnan(row[i])) {
			k = proto_jsonw_fmt_double(row[i], o->num);
			put(o, o->num, k);
		}
	}
	put(o, "\n", 1);
	return 1;
}

/* ---- human-readable lines ---- */

static const char *marker_name(sub_out *o, const char *stream, size_t m, char *buf, size_t len)
{
	stream_info *s = stream ? find_stream(o, stream) : NULL;
	const char *n = s ? json_string_value(json_array_get(s->markers, m)) : NULL;
	if (n)
		return n;
	snprintf(buf, len, "#%zu", m);
	return buf;
}

/* Index of the first marker whose entry in arr is an array, or -1. */
static long first_present(json_t *arr)
{
	for (size_t m = 0; m < json_array_size(arr); m++)
		if (json_is_array(json_array_get(arr, m)))
			return (long)m;
	return -1;
}

static void human_line(sub_out *o, const char *topic, json_t *msg)
{
	const char *type = json_string_value(json_object_get(msg, "type"));
	const char *stream = json_string_value(json_object_get(msg, "stream"));
	char b[2048], nb[32];
	int n = snprintf(b, sizeof(b), "%s ", topic);
	size_t L = n > 0 ? (size_t)n : 0;
#define ADD(...)                                                                  \
	do {                                                                      \
		if (L < sizeof(b)) {                                              \
			int k_ = snprintf(b + L, sizeof(b) - L, __VA_ARGS__);     \
			L += k_ > 0 ? (size_t)k_ : 0;                             \
		}                                                                 \
	} while (0)
	if (!type) {
		ADD(" (no type)");
	} else if (strcmp(type, "frame") == 0) {
		json_t *pos = json_object_get(msg, "pos");
		long m = first_present(pos);
		ADD(" seq %lld  t %.6g", (long long)json_integer_value(json_object_get(msg, "seq")),
		    num(json_object_get(msg, "t")));
		if (m >= 0) {
			json_t *p = json_array_get(pos, (size_t)m);
			ADD("  %s %.6g %.6g %.6g mm  speed %.6g mm/s",
			    marker_name(o, stream, (size_t)m, nb, sizeof(nb)), num(json_array_get(p, 0)),
			    num(json_array_get(p, 1)), num(json_array_get(p, 2)),
			    num(json_array_get(json_object_get(msg, "speed"), (size_t)m)));
			if (json_array_size(pos) > 1)
				ADD("  (+%zu markers)", json_array_size(pos) - 1);
		} else {
			ADD("  (no marker present)");
		}
	} else if (strcmp(type, "bands") == 0) {
		json_t *r2 = json_object_get(msg, "region2");
		long m = first_present(r2);
		ADD(" seq %lld  t %.6g", (long long)json_integer_value(json_object_get(msg, "seq")),
		    num(json_object_get(msg, "t")));
		if (m >= 0) {
			ADD("  %s", marker_name(o, stream, (size_t)m, nb, sizeof(nb)));
			static const char *const reg[3] = { "region1", "region2", "region3" };
			for (int r = 0; r < 3; r++) {
				json_t *v = json_array_get(json_object_get(msg, reg[r]), (size_t)m);
				ADD("  %s %.4g %.4g %.4g", reg[r], num(json_array_get(v, 0)),
				    num(json_array_get(v, 1)), num(json_array_get(v, 2)));
			}
			ADD(" mm RMS");
		} else {
			ADD("  (window not full)");
		}
	} else if (strcmp(type, "spectrum") == 0) {
		json_t *x = json_object_get(json_object_get(msg, "amp"), "x");
		double df = num(json_object_get(msg, "df")), best = -1;
		size_t bk = 0;
		for (size_t k = 1; k < json_array_size(x); k++)
			if (num(json_array_get(x, k)) > best) {
				best = num(json_array_get(x, k));
				bk = k;
			}
		ADD(" seq %lld  t %.6g  df %.4g Hz  x peak %.4g mm at %.4g Hz",
		    (long long)json_integer_value(json_object_get(msg, "seq")),
		    num(json_object_get(msg, "t")), df, best, (double)bk * df);
	} else if (strcmp(type, "event") == 0) {
		const char *kind = json_string_value(json_object_get(msg, "kind"));
		const char *mk = json_string_value(json_object_get(msg, "marker"));
		json_t *seq = json_object_get(msg, "seq");
		ADD(" %s", kind ? kind : "?");
		if (json_is_integer(seq))
			ADD("  seq %lld", (long long)json_integer_value(seq));
		if (mk)
			ADD("  %s", mk);
		ADD("  %s", json_string_value(json_object_get(msg, "detail")) ?
				    json_string_value(json_object_get(msg, "detail")) : "");
	} else if (strcmp(type, "stream") == 0) {
		json_t *lat = json_object_get(msg, "latency_frames");
		ADD(" %.6g Hz  %zu markers  order %lld  settled %lld..%lld frames behind",
		    num(json_object_get(msg, "rate")), json_array_size(json_object_get(msg, "markers")),
		    (long long)json_integer_value(json_object_get(msg, "order")),
		    (long long)json_integer_value(json_array_get(lat, 0)),
		    (long long)json_integer_value(json_array_get(lat, 1)));
	} else if (strcmp(type, "stats") == 0) {
		json_t *st = json_object_get(msg, "streams");
		ADD(" t %.6g s", num(json_object_get(msg, "t")));
		for (size_t i = 0; i < json_array_size(st); i++) {
			json_t *s = json_array_get(st, i);
			ADD("%s %s: in %lld out %lld settled %lld rejected %lld dropped %lld p50 %.3g ms p99 %.3g ms",
			    i ? ";" : " ", json_string_value(json_object_get(s, "stream")) ?
						   json_string_value(json_object_get(s, "stream")) : "?",
			    (long long)json_integer_value(json_object_get(s, "frames_in")),
			    (long long)json_integer_value(json_object_get(s, "frames_out")),
			    (long long)json_integer_value(json_object_get(s, "settled_out")),
			    (long long)json_integer_value(json_object_get(s, "rejected")),
			    (long long)json_integer_value(json_object_get(s, "dropped")),
			    num(json_object_get(s, "latency_p50_ms")), num(json_object_get(s, "latency_p99_ms")));
		}
		if (json_array_size(st) == 0)
			ADD("  no streams");
	} else {
		ADD(" %s", type);
	}
#undef ADD
	if (L >= sizeof(b))
		L = sizeof(b) - 1;
	put(o, b, L);
	put(o, "\n", 1);
}

int sub_out_message(sub_out *o, const char *topic, size_t tlen, const char *msg, size_t len,
		    bool wanted)
{
	if (o->err)
		return o->err;
	if (tlen >= sizeof(o->topic))
		tlen = sizeof(o->topic) - 1;
	memcpy(o->topic, topic, tlen);
	o->topic[tlen] = 0;
	if (o->mode == SUB_NDJSON) {
		if (!wanted)
			return 0;
		proto_jsonw_reset(o->w);
		if (proto_msg_ndjson_line(o->w, o->topic, msg, len) < 0)
			return -ENOMEM;
		put(o, o->w->data, o->w->len);
		return o->err ? o->err : 1;
	}
	bool table = o->mode == SUB_CSV || o->mode == SUB_ELAN;
	if (table && !field_is(msg, len, "type", "stream")) /* the per-frame path: no jansson */
		return wanted && field_is(msg, len, "type", "frame") ? csv_row(o, msg, len) : 0;
	json_error_t je;
	json_t *j = json_loadb(msg, len, 0, &je);
	if (!j || !json_is_object(j)) {
		json_decref(j);
		o->skipped++;
		return 0;
	}
	int rc = 0;
	const char *type = json_string_value(json_object_get(j, "type"));
	if (type && strcmp(type, "stream") == 0)
		rc = note_stream(o, j);
	if (rc == 0 && table) {
		rc = csv_header(o, j);
	} else if (rc == 0 && wanted) {
		human_line(o, o->topic, j);
		rc = 1;
	}
	json_decref(j);
	if (rc < 0)
		return rc;
	return o->err ? o->err : rc;
}
