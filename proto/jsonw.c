/* proto/jsonw.c — append-only JSON writer (see jsonw.h): growable buffer, automatic commas,
 * string escaping with UTF-8 validation; numbers as num/numfmt.h formats them.
 * Reference for the accepted syntax: RFC 8259; UTF-8 well-formedness: Unicode 15, table 3-7.
 */
#include "proto/jsonw.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "num/numfmt.h"

proto_jsonw *proto_jsonw_create(size_t cap)
{
	proto_jsonw *w = calloc(1, sizeof *w);
	if (!w)
		return NULL;
	w->cap = cap ? cap : 4096;
	w->data = malloc(w->cap);
	if (!w->data) {
		free(w);
		return NULL;
	}
	return w;
}

void proto_jsonw_destroy(proto_jsonw **w)
{
	if (!w || !*w)
		return;
	free((*w)->data);
	free(*w);
	*w = NULL;
}

void proto_jsonw_reset(proto_jsonw *w)
{
	w->len = 0;
	w->err = 0;
	w->comma = false;
}

static int jsonw_grow(proto_jsonw *w, size_t n)
{
	if (w->err)
		return w->err;
	if (n > SIZE_MAX / 2 - w->len) {
		w->err = -ENOMEM;
		return w->err;
	}
	size_t cap = w->cap ? w->cap : 256;
	while (cap < w->len + n)
		cap *= 2;
	char *p = realloc(w->data, cap);
	if (!p) {
		w->err = -ENOMEM;
		return w->err;
	}
	w->data = p;
	w->cap = cap;
	return 0;
}

int proto_jsonw_reserve(proto_jsonw *w, size_t n)
{
	if (w->err)
		return w->err;
	if (w->cap - w->len >= n)
		return 0;
	return jsonw_grow(w, n);
}

const char *proto_jsonw_cstr(proto_jsonw *w)
{
	if (proto_jsonw_reserve(w, 1))
		return NULL;
	w->data[w->len] = '\0';
	return w->data;
}

int proto_jsonw_error(const proto_jsonw *w)
{
	return w->err;
}

/* Room for n bytes plus a possible comma; writes the comma. The caller then appends <= n bytes. */
static inline int jsonw_value_start(proto_jsonw *w, size_t n)
{
	if (proto_jsonw_reserve(w, n + 1))
		return w->err;
	if (w->comma)
		w->data[w->len++] = ',';
	return 0;
}

int proto_jsonw_obj_begin(proto_jsonw *w)
{
	if (jsonw_value_start(w, 1))
		return w->err;
	w->data[w->len++] = '{';
	w->comma = false;
	return 0;
}

int proto_jsonw_arr_begin(proto_jsonw *w)
{
	if (jsonw_value_start(w, 1))
		return w->err;
	w->data[w->len++] = '[';
	w->comma = false;
	return 0;
}

static inline int jsonw_close(proto_jsonw *w, char c)
{
	if (proto_jsonw_reserve(w, 1))
		return w->err;
	w->data[w->len++] = c;
	w->comma = true;
	return 0;
}

int proto_jsonw_obj_end(proto_jsonw *w)
{
	return jsonw_close(w, '}');
}

int proto_jsonw_arr_end(proto_jsonw *w)
{
	return jsonw_close(w, ']');
}

/* Length of the valid UTF-8 sequence starting at s (n bytes available), or 0 if invalid. */
static size_t utf8_seq_len(const unsigned char *s, size_t n)
{
	unsigned char c = s[0];
	size_t need;
	unsigned char lo = 0x80, hi = 0xBF; /* allowed range of the second byte */
	if (c >= 0xC2 && c <= 0xDF) {
		need = 2;
	} else if (c >= 0xE0 && c <= 0xEF) {
		need = 3;
		if (c == 0xE0)
			lo = 0xA0;      /* no overlongs */
		else if (c == 0xED)
			hi = 0x9F;      /* no surrogates */
	} else if (c >= 0xF0 && c <= 0xF4) {
		need = 4;
		if (c == 0xF0)
			lo = 0x90;
		else if (c == 0xF4)
			hi = 0x8F;      /* <= U+10FFFF */
	} else {
		return 0;
	}
	if (n < need || s[1] < lo || s[1] > hi)
		return 0;
	for (size_t i = 2; i < need; i++)
		if ((s[i] & 0xC0) != 0x80)
			return 0;
	return need;
}

/* Append the quoted, escaped string. Caller has reserved 6*len + 2 bytes. */
static void jsonw_put_string(proto_jsonw *w, const char *str, size_t len)
{
	static const char hex[] = "0123456789abcdef";
	const unsigned char *s = (const unsigned char *)str;
	char *o = w->data + w->len;
	*o++ = '"';
	size_t i = 0;
	while (i < len) {
		size_t run = i;
		while (run < len && s[run] >= 0x20 && s[run] < 0x80 && s[run] != '"' && s[run] != '\\')
			run++;
		if (run > i) {
			memcpy(o, s + i, run - i);
			o += run - i;
			i = run;
			if (i == len)
				break;
		}
		unsigned char c = s[i];
		if (c >= 0x80) {
			size_t k = utf8_seq_len(s + i, len - i);
			if (k) {
				memcpy(o, s + i, k);
				o += k;
				i += k;
			} else {
				/* U+FFFD REPLACEMENT CHARACTER for each invalid byte */
				*o++ = (char)0xEF;
				*o++ = (char)0xBF;
				*o++ = (char)0xBD;
				i++;
			}
			continue;
		}
		*o++ = '\\';
		switch (c) {
		case '"': *o++ = '"'; break;
		case '\\': *o++ = '\\'; break;
		case '\b': *o++ = 'b'; break;
		case '\f': *o++ = 'f'; break;
		case '\n': *o++ = 'n'; break;
		case '\r': *o++ = 'r'; break;
		case '\t': *o++ = 't'; break;
		default:
			*o++ = 'u';
			*o++ = '0';
			*o++ = '0';
			*o++ = hex[c >> 4];
			*o++ = hex[c & 15];
			break;
		}
		i++;
	}
	*o++ = '"';
	w->len = (size_t)(o - w->data);
}

int proto_jsonw_strn(proto_jsonw *w, const char *s, size_t len)
{
	if (len > (SIZE_MAX - 8) / 6) {
		w->err = w->err ? w->err : -ENOMEM;
		return w->err;
	}
	if (jsonw_value_start(w, 6 * len + 2))
		return w->err;
	jsonw_put_string(w, s, len);
	w->comma = true;
	return 0;
}

int proto_jsonw_str(proto_jsonw *w, const char *s)
{
	if (!s)
		return proto_jsonw_null(w);
	return proto_jsonw_strn(w, s, strlen(s));
}

int proto_jsonw_key(proto_jsonw *w, const char *key)
{
	size_t len = strlen(key);
	if (len > (SIZE_MAX - 8) / 6) {
		w->err = w->err ? w->err : -ENOMEM;
		return w->err;
	}
	if (jsonw_value_start(w, 6 * len + 3))
		return w->err;
	jsonw_put_string(w, key, len);
	w->data[w->len++] = ':';
	w->comma = false;
	return 0;
}

int proto_jsonw_u64(proto_jsonw *w, uint64_t v)
{
	if (jsonw_value_start(w, 20))
		return w->err;
	w->len += num_fmt_u64(v, w->data + w->len);
	w->comma = true;
	return 0;
}

int proto_jsonw_i64(proto_jsonw *w, int64_t v)
{
	if (jsonw_value_start(w, 21))
		return w->err;
	uint64_t u = (uint64_t)v;
	if (v < 0) {
		w->data[w->len++] = '-';
		u = 0 - u;
	}
	w->len += num_fmt_u64(u, w->data + w->len);
	w->comma = true;
	return 0;
}

size_t proto_jsonw_fmt_double(double v, char *out)
{
	return num_fmt_double(v, out);
}

int proto_jsonw_double(proto_jsonw *w, double v)
{
	if (jsonw_value_start(w, PROTO_JSONW_DOUBLE_MAX))
		return w->err;
	char *o = w->data + w->len;
	if (!isfinite(v)) {
		memcpy(o, "null", 4);
		w->len += 4;
	} else {
		/* formats straight into the buffer: room for the NUL was reserved */
		w->len += proto_jsonw_fmt_double(v, o);
	}
	w->comma = true;
	return 0;
}

int proto_jsonw_doubles(proto_jsonw *w, const double *v, size_t n)
{
	if (n == 0)
		return w->err;
	if (n > SIZE_MAX / (2 * (PROTO_JSONW_DOUBLE_MAX + 1)) ||
	    proto_jsonw_reserve(w, n * (PROTO_JSONW_DOUBLE_MAX + 1))) {
		w->err = w->err ? w->err : -ENOMEM;
		return w->err;
	}
	char *o = w->data + w->len;
	for (size_t i = 0; i < n; i++) {
		if (w->comma)
			*o++ = ',';
		w->comma = true;
		/* NaN/Inf print "null" here too; at most 31 bytes plus the NUL */
		o += num_fmt_double(v[i], o);
	}
	w->len = (size_t)(o - w->data);
	return 0;
}

int proto_jsonw_double_exact(proto_jsonw *w, double v)
{
	if (!isfinite(v))
		return proto_jsonw_null(w);
	if (jsonw_value_start(w, PROTO_JSONW_DOUBLE_MAX))
		return w->err;
	w->len += num_fmt_double_exact(v, w->data + w->len);
	w->comma = true;
	return 0;
}

int proto_jsonw_bool(proto_jsonw *w, bool v)
{
	if (jsonw_value_start(w, 5))
		return w->err;
	memcpy(w->data + w->len, v ? "true" : "false", v ? 4 : 5);
	w->len += v ? 4 : 5;
	w->comma = true;
	return 0;
}

int proto_jsonw_null(proto_jsonw *w)
{
	if (jsonw_value_start(w, 4))
		return w->err;
	memcpy(w->data + w->len, "null", 4);
	w->len += 4;
	w->comma = true;
	return 0;
}

int proto_jsonw_raw(proto_jsonw *w, const char *json, size_t len)
{
	if (jsonw_value_start(w, len))
		return w->err;
	memcpy(w->data + w->len, json, len);
	w->len += len;
	w->comma = true;
	return 0;
}

int proto_jsonw_kv_str(proto_jsonw *w, const char *key, const char *s)
{
	proto_jsonw_key(w, key);
	return proto_jsonw_str(w, s);
}

int proto_jsonw_kv_u64(proto_jsonw *w, const char *key, uint64_t v)
{
	proto_jsonw_key(w, key);
	return proto_jsonw_u64(w, v);
}

int proto_jsonw_kv_i64(proto_jsonw *w, const char *key, int64_t v)
{
	proto_jsonw_key(w, key);
	return proto_jsonw_i64(w, v);
}

int proto_jsonw_kv_double(proto_jsonw *w, const char *key, double v)
{
	proto_jsonw_key(w, key);
	return proto_jsonw_double(w, v);
}

int proto_jsonw_kv_bool(proto_jsonw *w, const char *key, bool v)
{
	proto_jsonw_key(w, key);
	return proto_jsonw_bool(w, v);
}
