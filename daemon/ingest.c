/* daemon/ingest.c — ingest message decoder (see ingest.h), on jansson. */
#include "daemon/ingest.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/engine.h"

static int reject(char *reason, size_t rlen, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static int reject(char *reason, size_t rlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(reason, rlen, fmt, ap);
	va_end(ap);
	return -EINVAL;
}

int ingest_stream_name_ok(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= INGEST_STREAM_MAX)
		return 0;
	for (size_t i = 0; i < n; i++) {
		char c = s[i];
		if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
		      c == '_' || c == '-'))
			return 0;
	}
	return 1;
}

void ingest_msg_clear(ingest_msg *m)
{
	if (m->markers)
		for (size_t i = 0; i < m->n_markers; i++)
			free(m->markers[i]);
	if (m->classes)
		for (size_t i = 0; i < m->n_markers; i++)
			free(m->classes[i]);
	free(m->markers);
	free(m->classes);
	free(m->pos);
	memset(m, 0, sizeof(*m));
}

static int marker_name_ok(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= DSP_MARKER_NAME_MAX)
		return 0;
	for (size_t i = 0; i < n; i++)
		if ((unsigned char)s[i] < 0x20 || s[i] == 0x7f)
			return 0;
	return 1;
}

static int decode_stream(json_t *o, const ingest_limits *lim, ingest_msg *m, char *reason,
			 size_t rlen)
{
	json_t *rate = json_object_get(o, "rate");
	if (!rate || !json_is_number(rate))
		return reject(reason, rlen, "rate: missing or not a number");
	m->rate = json_number_value(rate);
	if (!(m->rate > 0) || m->rate > 1e6)
		return reject(reason, rlen, "rate: %g is not in (0, 1e6] Hz", m->rate);
	json_t *units = json_object_get(o, "units");
	m->scale = 1.0;
	snprintf(m->units, sizeof(m->units), "mm");
	if (units) {
		const char *u = json_string_value(units);
		if (!u)
			return reject(reason, rlen, "units: not a string");
		if (strcmp(u, "mm") == 0)
			m->scale = 1.0;
		else if (strcmp(u, "cm") == 0)
			m->scale = 10.0;
		else if (strcmp(u, "m") == 0)
			m->scale = 1000.0;
		else
			return reject(reason, rlen, "units: '%.16s' is not mm, cm or m", u);
	}
	json_t *mk = json_object_get(o, "markers");
	if (!mk || !json_is_array(mk))
		return reject(reason, rlen, "markers: missing or not an array");
	size_t n = json_array_size(mk);
	if (n == 0)
		return reject(reason, rlen, "markers: empty");
	if (n > lim->max_markers)
		return reject(reason, rlen, "markers: %zu markers, the limit is %zu", n, lim->max_markers);
	m->markers = calloc(n, sizeof(char *));
	m->classes = calloc(n, sizeof(char *));
	if (!m->markers || !m->classes)
		return -ENOMEM;
	m->n_markers = n;
	for (size_t i = 0; i < n; i++) {
		const char *s = json_string_value(json_array_get(mk, i));
		if (!s || !marker_name_ok(s))
			return reject(reason, rlen, "markers[%zu]: not a name of 1..%d printable bytes", i,
				      DSP_MARKER_NAME_MAX - 1);
		for (size_t k = 0; k < i; k++)
			if (strcmp(m->markers[k], s) == 0)
				return reject(reason, rlen, "markers[%zu]: duplicate name '%s'", i, s);
		m->markers[i] = strdup(s);
		if (!m->markers[i])
			return -ENOMEM;
	}
	json_t *cl = json_object_get(o, "classes");
	if (cl) {
		if (!json_is_object(cl))
			return reject(reason, rlen, "classes: not an object");
		const char *key;
		json_t *v;
		json_object_foreach(cl, key, v) {
			const char *s = json_string_value(v);
			if (!s || !*s || strlen(s) >= DSP_CLASS_NAME_MAX)
				return reject(reason, rlen, "classes.%.64s: not a class name", key);
			size_t i = 0;
			while (i < n && strcmp(m->markers[i], key) != 0)
				i++;
			if (i == n)
				return reject(reason, rlen, "classes.%.64s: no such marker", key);
			m->classes[i] = strdup(s);
			if (!m->classes[i])
				return -ENOMEM;
		}
	}
	return 0;
}

static int decode_frame(json_t *o, const ingest_limits *lim, ingest_msg *m, char *reason,
			size_t rlen)
{
	json_t *seq = json_object_get(o, "seq");
	if (!seq || !json_is_integer(seq) || json_integer_value(seq) < 0)
		return reject(reason, rlen, "seq: missing or not a non-negative integer");
	m->seq = (uint64_t)json_integer_value(seq);
	json_t *t = json_object_get(o, "t");
	m->t = NAN;
	if (t && !json_is_null(t)) {
		if (!json_is_number(t))
			return reject(reason, rlen, "t: not a number");
		m->t = json_number_value(t);
		if (!isfinite(m->t))
			return reject(reason, rlen, "t: not finite");
	}
	json_t *pos = json_object_get(o, "pos");
	if (!pos || !json_is_array(pos))
		return reject(reason, rlen, "pos: missing or not an array");
	size_t n = json_array_size(pos);
	if (n == 0 || n > lim->max_markers)
		return reject(reason, rlen, "pos: %zu entries (1 .. %zu allowed)", n, lim->max_markers);
	m->pos = malloc(3 * n * sizeof(double));
	if (!m->pos)
		return -ENOMEM;
	m->n_pos = n;
	for (size_t i = 0; i < n; i++) {
		json_t *p = json_array_get(pos, i);
		double *q = m->pos + 3 * i;
		if (json_is_null(p)) {
			q[0] = q[1] = q[2] = NAN;
			continue;
		}
		if (!json_is_array(p) || json_array_size(p) != 3)
			return reject(reason, rlen, "pos[%zu]: not null or [x,y,z]", i);
		for (size_t a = 0; a < 3; a++) {
			json_t *v = json_array_get(p, a);
			if (!json_is_number(v))
				return reject(reason, rlen, "pos[%zu][%zu]: not a number", i, a);
			q[a] = json_number_value(v);
			if (!isfinite(q[a]) || fabs(q[a]) > 1e12)
				return reject(reason, rlen, "pos[%zu][%zu]: %g is not a finite position", i, a, q[a]);
		}
	}
	return 0;
}

int ingest_decode(const char *data, size_t len, const ingest_limits *lim, ingest_msg *m,
		  char *reason, size_t rlen)
{
	memset(m, 0, sizeof(*m));
	json_error_t je;
	json_t *o = json_loadb(data, len, JSON_REJECT_DUPLICATES, &je);
	if (!o)
		return reject(reason, rlen, "not JSON: %s (column %d)", je.text, je.column);
	int r = -EINVAL;
	if (!json_is_object(o)) {
		r = reject(reason, rlen, "not a JSON object");
		goto out;
	}
	const char *s = json_string_value(json_object_get(o, "stream"));
	if (s && strlen(s) < INGEST_STREAM_MAX)
		snprintf(m->stream, sizeof(m->stream), "%s", s);
	json_t *v = json_object_get(o, "v");
	if (v && (!json_is_integer(v) || json_integer_value(v) != 1)) {
		r = reject(reason, rlen, "v: protocol version must be 1");
		goto out;
	}
	const char *type = json_string_value(json_object_get(o, "type"));
	if (!type) {
		r = reject(reason, rlen, "type: missing or not a string");
		goto out;
	}
	if (!s) {
		r = reject(reason, rlen, "stream: missing or not a string");
		goto out;
	}
	if (!ingest_stream_name_ok(s)) {
		m->stream[0] = 0;
		r = reject(reason, rlen, "stream: '%.40s' is not 1..100 of [A-Za-z0-9_-]", s);
		goto out;
	}
	if (strcmp(type, "stream") == 0) {
		m->kind = INGEST_STREAM;
		r = decode_stream(o, lim, m, reason, rlen);
	} else if (strcmp(type, "frame") == 0) {
		m->kind = INGEST_FRAME;
		r = decode_frame(o, lim, m, reason, rlen);
	} else if (strcmp(type, "end") == 0) {
		m->kind = INGEST_END;
		r = 0;
	} else {
		r = reject(reason, rlen, "type: unknown message type '%.20s'", type);
	}
out:
	json_decref(o);
	if (r < 0) {
		char keep[INGEST_STREAM_MAX];
		memcpy(keep, m->stream, sizeof(keep));
		ingest_msg_clear(m);
		memcpy(m->stream, keep, sizeof(keep));
		if (r == -ENOMEM)
			snprintf(reason, rlen, "out of memory");
	}
	return r;
}
