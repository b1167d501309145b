/* proto/decode.c — ingest message decoding (see decode.h): jansson parse, envelope checks, then
 * field-by-field validation with one-line errors naming the field. Names are compared exactly
 * (case-sensitive), marker lookups for "classes"/"parents" are linear per entry (stream messages
 * are rare and bounded by max_markers).
 */
#include "proto/decode.h"
#include "formats/units.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void proto_verrf(char *err, size_t errlen, const char *fmt, va_list ap)
{
	if (!err || !errlen)
		return;
	vsnprintf(err, errlen, fmt, ap);
	for (char *s = err; *s; s++) /* names quoted from the message: keep it one line */
		if ((unsigned char)*s < 0x20 || *s == 0x7f)
			*s = '?';
}

void proto_errf(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	proto_verrf(err, errlen, fmt, ap);
	va_end(ap);
}

int proto_name_ok(const char *s, size_t max)
{
	size_t n = strlen(s);
	if (n == 0 || n >= max)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((unsigned char)s[i] < 0x20 || s[i] == 0x7f)
			return 0;
	return 1;
}

int proto_stream_name_char_ok(int c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
	       c == '_' || c == '-';
}

int proto_stream_name_ok(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= PROTO_STREAM_NAME_MAX)
		return 0;
	for (size_t i = 0; i < n; i++)
		if (!proto_stream_name_char_ok(s[i]))
			return 0;
	return 1;
}

json_t *proto_ingest_parse(const char *data, size_t len, size_t max_bytes,
			   proto_ingest_type *type, char *stream, char *err, size_t errlen)
{
	if (max_bytes && len > max_bytes) {
		proto_errf(err, errlen, "message of %zu bytes exceeds the limit of %zu", len, max_bytes);
		return NULL;
	}
	json_error_t je;
	json_t *root = json_loadb(data, len, JSON_REJECT_DUPLICATES, &je);
	if (!root) {
		if (json_error_code(&je) == json_error_out_of_memory || !je.text[0])
			proto_errf(err, errlen, "message: out of memory while parsing it");
		else
			proto_errf(err, errlen, "invalid JSON at %d:%d: %s", je.line, je.column, je.text);
		return NULL;
	}
	const char *what = NULL;
	json_t *v = json_object_get(root, "v");
	json_t *ty = json_object_get(root, "type");
	json_t *st = json_object_get(root, "stream");
	if (!json_is_object(root))
		what = "message: expected a JSON object";
	else if (!v)
		what = "v: missing (protocol version 1)";
	else if (!json_is_integer(v) || json_integer_value(v) != 1)
		what = "v: unsupported protocol version (expected 1)";
	else if (!json_is_string(ty))
		what = "type: expected \"stream\", \"frame\" or \"end\"";
	else if (!json_is_string(st))
		what = "stream: expected a string";
	if (!what && !proto_stream_name_ok(json_string_value(st))) {
		/* the text mocapd gave when it checked the name after decoding */
		proto_errf(err, errlen, "stream: '%.63s' is not 1..63 of [A-Za-z0-9_-]",
			json_string_value(st));
		json_decref(root);
		return NULL;
	}
	if (what) {
		proto_errf(err, errlen, "%s", what);
		json_decref(root);
		return NULL;
	}
	const char *t = json_string_value(ty);
	if (strcmp(t, "stream") == 0) {
		*type = PROTO_INGEST_STREAM;
	} else if (strcmp(t, "frame") == 0) {
		*type = PROTO_INGEST_FRAME;
	} else if (strcmp(t, "end") == 0) {
		*type = PROTO_INGEST_END;
	} else {
		proto_errf(err, errlen, "type: unknown message type \"%.40s\"", t);
		json_decref(root);
		return NULL;
	}
	const char *s = json_string_value(st);
	memcpy(stream, s, strlen(s) + 1);
	return root;
}

void proto_stream_desc_destroy(proto_stream_desc **d)
{
	if (!d || !*d)
		return;
	proto_stream_desc *p = *d;
	for (size_t i = 0; i < p->n_markers; i++) {
		if (p->markers)
			free(p->markers[i]);
		if (p->classes)
			free(p->classes[i]);
	}
	free(p->markers);
	free(p->classes);
	free(p->parents);
	free(p);
	*d = NULL;
}

static long dec_find(const proto_stream_desc *d, const char *name)
{
	for (size_t i = 0; i < d->n_markers; i++)
		if (strcmp(d->markers[i], name) == 0)
			return (long)i;
	return -1;
}

proto_stream_desc *proto_stream_desc_decode(const json_t *msg, size_t max_markers, char *err,
					    size_t errlen)
{
	json_t *rate = json_object_get(msg, "rate");
	json_t *units = json_object_get(msg, "units");
	json_t *mk = json_object_get(msg, "markers");
	json_t *cl = json_object_get(msg, "classes");
	json_t *pa = json_object_get(msg, "parents");
	if (!json_is_number(rate) || !(json_number_value(rate) > 0) ||
	    !(json_number_value(rate) <= PROTO_RATE_MAX)) {
		proto_errf(err, errlen, "rate: expected a number in (0, %g] Hz", PROTO_RATE_MAX);
		return NULL;
	}
	double scale = 1.0;
	if (units) {
		const char *u = json_is_string(units) ? json_string_value(units) : "";
		if (strcmp(u, "mm") == 0)
			scale = 1.0;
		else if (strcmp(u, "cm") == 0)
			scale = 10.0;
		else if (strcmp(u, "m") == 0)
			scale = 1000.0;
		else {
			proto_errf(err, errlen, "units: expected \"mm\", \"cm\" or \"m\"");
			return NULL;
		}
	}
	if (!json_is_array(mk) || json_array_size(mk) == 0) {
		proto_errf(err, errlen, "markers: expected a non-empty array of names");
		return NULL;
	}
	size_t n = json_array_size(mk);
	if (max_markers && n > max_markers) {
		proto_errf(err, errlen, "markers: %zu markers exceed the limit of %zu", n, max_markers);
		return NULL;
	}
	if (cl && !json_is_object(cl)) {
		proto_errf(err, errlen, "classes: expected an object {marker: class}");
		return NULL;
	}
	if (pa && !json_is_object(pa)) {
		proto_errf(err, errlen, "parents: expected an object {marker: parent marker}");
		return NULL;
	}
	proto_stream_desc *d = calloc(1, sizeof *d);
	if (!d)
		goto oom;
	d->rate = json_number_value(rate);
	d->scale = scale;
	d->markers = calloc(n, sizeof *d->markers);
	d->classes = calloc(n, sizeof *d->classes);
	d->parents = malloc(n * sizeof *d->parents);
	if (!d->markers || !d->classes || !d->parents)
		goto oom;
	for (size_t i = 0; i < n; i++) {
		json_t *m = json_array_get(mk, i);
		if (!json_is_string(m) || !proto_name_ok(json_string_value(m), 64)) {
			proto_errf(err, errlen, "markers[%zu]: expected a name of 1..63 bytes without "
				"control characters", i);
			goto fail;
		}
		d->n_markers = i; /* names before i are unique */
		if (dec_find(d, json_string_value(m)) >= 0) {
			proto_errf(err, errlen, "markers[%zu]: duplicate name \"%s\"", i,
				json_string_value(m));
			goto fail;
		}
		d->markers[i] = strdup(json_string_value(m));
		d->n_markers = i + 1;
		d->parents[i] = -1;
		if (!d->markers[i])
			goto oom;
	}
	const char *key;
	json_t *val;
	json_object_foreach((json_t *)cl, key, val) {
		long k = dec_find(d, key);
		if (k < 0) {
			proto_errf(err, errlen, "classes.%.63s: not a marker of this stream", key);
			goto fail;
		}
		if (!json_is_string(val) || !proto_name_ok(json_string_value(val), 32)) {
			proto_errf(err, errlen, "classes.%.63s: expected a class name of 1..31 bytes", key);
			goto fail;
		}
		d->classes[k] = strdup(json_string_value(val));
		if (!d->classes[k])
			goto oom;
	}
	json_object_foreach((json_t *)pa, key, val) {
		long k = dec_find(d, key);
		if (k < 0) {
			proto_errf(err, errlen, "parents.%.63s: not a marker of this stream", key);
			goto fail;
		}
		long p = json_is_string(val) ? dec_find(d, json_string_value(val)) : -1;
		if (p < 0 || p == k) {
			proto_errf(err, errlen, "parents.%.63s: expected the name of another marker", key);
			goto fail;
		}
		d->parents[k] = (int)p;
	}
	return d;
oom:
	proto_errf(err, errlen, "out of memory");
fail:
	proto_stream_desc_destroy(&d);
	return NULL;
}

int proto_ingest_frame_decode(const json_t *msg, size_t n_markers, double scale, uint64_t *seq,
			      double *t, double *pos, char *err, size_t errlen)
{
	json_t *s = json_object_get(msg, "seq");
	if (!json_is_integer(s) || json_integer_value(s) < 0) {
		proto_errf(err, errlen, "seq: expected a non-negative integer");
		return -EINVAL;
	}
	json_t *tt = json_object_get(msg, "t");
	if (tt && !json_is_null(tt) && !json_is_number(tt)) {
		proto_errf(err, errlen, "t: expected a number (seconds)");
		return -EINVAL;
	}
	json_t *p = json_object_get(msg, "pos");
	if (!json_is_array(p)) {
		proto_errf(err, errlen, "pos: expected an array of [x,y,z] or null");
		return -EINVAL;
	}
	if (json_array_size(p) != n_markers) {
		proto_errf(err, errlen, "pos: %zu entries for a stream of %zu markers",
			json_array_size(p), n_markers);
		return -EINVAL;
	}
	for (size_t i = 0; i < n_markers; i++) {
		json_t *m = json_array_get(p, i);
		double *o = pos + 3 * i;
		if (json_is_null(m)) {
			o[0] = o[1] = o[2] = NAN;
			continue;
		}
		if (!json_is_array(m) || json_array_size(m) != 3) {
			proto_errf(err, errlen, "pos[%zu]: expected [x,y,z] or null", i);
			return -EINVAL;
		}
		for (size_t c = 0; c < 3; c++) {
			json_t *x = json_array_get(m, c);
			if (!json_is_number(x) || !isfinite(json_number_value(x))) {
				proto_errf(err, errlen, "pos[%zu][%zu]: expected a finite number (mm)", i, c);
				return -EINVAL;
			}
			o[c] = json_number_value(x);
		}
		long bad = fmt_units_to_mm(o, 3, scale);
		if (bad >= 0) {
			proto_errf(err, errlen, "pos[%zu][%ld]: %.17g x %g mm per unit is outside +-%g mm",
				i, bad, json_number_value(json_array_get(m, (size_t)bad)), scale,
				FMT_MAX_ABS_MM);
			return -ERANGE;
		}
	}
	*seq = (uint64_t)json_integer_value(s);
	*t = tt && json_is_number(tt) ? json_number_value(tt) : NAN;
	return 0;
}
