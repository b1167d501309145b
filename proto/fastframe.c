/* proto/fastframe.c — see fastframe.h. A hand-written recursive-descent scan over exactly the
 * grammar of a frame message; every branch that meets something else returns 0. */
#include "proto/fastframe.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "num/fastfloat.h"
#include "proto/decode.h"

typedef struct scan {
	const char *p, *end;
} scan;

/* 0x80 in each byte of x that equals the byte of c, 0 in the others (exact: no carry crosses a
 * byte, since (t & 0x7f) + 0x7f <= 0xfe). */
static uint64_t eq_bytes(uint64_t x, uint64_t c)
{
	const uint64_t lo7 = 0x7f7f7f7f7f7f7f7full;
	uint64_t t = x ^ c;
	return ~(((t & lo7) + lo7) | t | lo7);
}

/* JSON whitespace. Padding is skipped eight bytes at a time (all spaces, or any mix of the four
 * characters), so a message filled up to max_message_bytes costs this thread a fraction of a
 * millisecond, not one byte-compare loop per byte (bench/overload's hostile feeder); runs of
 * spaces, the usual padding, go 64 bytes at a time where SSE2 is there (every x86-64). */
static void ws(scan *s)
{
	const uint64_t all = 0x8080808080808080ull, sp = 0x2020202020202020ull;
	const char *p = s->p, *end = s->end;
#if defined(__SSE2__)
	const __m128i sp16 = _mm_set1_epi8(' ');
	while (end - p >= 64) {
		__m128i a = _mm_cmpeq_epi8(_mm_loadu_si128((const __m128i *)(const void *)p), sp16);
		__m128i b = _mm_cmpeq_epi8(_mm_loadu_si128((const __m128i *)(const void *)(p + 16)), sp16);
		__m128i c = _mm_cmpeq_epi8(_mm_loadu_si128((const __m128i *)(const void *)(p + 32)), sp16);
		__m128i d = _mm_cmpeq_epi8(_mm_loadu_si128((const __m128i *)(const void *)(p + 48)), sp16);
		if (_mm_movemask_epi8(_mm_and_si128(_mm_and_si128(a, b), _mm_and_si128(c, d))) != 0xffff)
			break;
		p += 64;
	}
#endif
	while (end - p >= 8) {
		uint64_t w;
		memcpy(&w, p, 8);
		if (w != sp && (eq_bytes(w, sp) | eq_bytes(w, 0x0909090909090909ull) |
				eq_bytes(w, 0x0a0a0a0a0a0a0a0aull) | eq_bytes(w, 0x0d0d0d0d0d0d0d0dull)) != all)
			break;
		p += 8;
	}
	while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r'))
		p++;
	s->p = p;
}

static int lit(scan *s, char c)
{
	ws(s);
	if (s->p < s->end && *s->p == c) {
		s->p++;
		return 1;
	}
	return 0;
}

/* A string without escapes or control characters: [*b, *b + *n). */
static int str(scan *s, const char **b, size_t *n)
{
	if (!lit(s, '"'))
		return 0;
	const char *q = s->p;
	while (q < s->end && *q != '"') {
		if (*q == '\\' || (unsigned char)*q < 0x20)
			return 0;
		q++;
	}
	if (q >= s->end)
		return 0;
	*b = s->p;
	*n = (size_t)(q - s->p);
	s->p = q + 1;
	return 1;
}

/* A JSON number (strict grammar), converted exactly. */
static int num(scan *s, double *v)
{
	ws(s);
	const char *b = s->p, *q = b;
	if (q < s->end && *q == '-')
		q++;
	if (q >= s->end)
		return 0;
	if (*q == '0') {
		q++;
	} else if (*q >= '1' && *q <= '9') {
		while (q < s->end && *q >= '0' && *q <= '9')
			q++;
	} else {
		return 0;
	}
	/* an integer of more than 18 digits may be beyond jansson's json_int_t, which the full
	 * decoder refuses ("too big integer"): let it decide (found by fuzz-frame_diff: a "t" of
	 * 57 digits was accepted here and refused there) */
	int integer = q >= s->end || (*q != '.' && *q != 'e' && *q != 'E');
	if (integer && q - b - (*b == '-') > 18)
		return 0;
	if (q < s->end && *q == '.') {
		q++;
		if (q >= s->end || *q < '0' || *q > '9')
			return 0;
		while (q < s->end && *q >= '0' && *q <= '9')
			q++;
	}
	if (q < s->end && (*q == 'e' || *q == 'E')) {
		q++;
		if (q < s->end && (*q == '+' || *q == '-'))
			q++;
		if (q >= s->end || *q < '0' || *q > '9')
			return 0;
		while (q < s->end && *q >= '0' && *q <= '9')
			q++;
	}
	size_t n = (size_t)(q - b);
	/* b[0..n) is the number (the message is not NUL-terminated: num_fastfloat_parse reads
	 * only those bytes) */
	if (num_fastfloat_parse(b, n, v) == 1 && isfinite(*v)) {
		s->p = q;
		return 1;
	}
	char buf[64];
	if (n >= sizeof(buf))
		return 0;
	memcpy(buf, b, n);
	buf[n] = 0;
	errno = 0;
	*v = strtod(buf, NULL);
	if (errno == ERANGE)
		return 0; /* overflow or underflow: the full decoder says so */
	if (!isfinite(*v))
		return 0;
	s->p = q;
	return 1;
}

static int unum(scan *s, uint64_t *v)
{
	ws(s);
	const char *q = s->p;
	if (q >= s->end || *q < '0' || *q > '9' || (*q == '0' && q + 1 < s->end && q[1] >= '0' && q[1] <= '9'))
		return 0;
	uint64_t x = 0;
	int d = 0;
	while (q < s->end && *q >= '0' && *q <= '9') {
		if (++d > 18)
			return 0; /* beyond jansson's integer range: let it decide */
		x = x * 10 + (uint64_t)(*q++ - '0');
	}
	if (q < s->end && (*q == '.' || *q == 'e' || *q == 'E'))
		return 0;
	*v = x;
	s->p = q;
	return 1;
}

static int null_lit(scan *s)
{
	ws(s);
	if (s->end - s->p >= 4 && memcmp(s->p, "null", 4) == 0) {
		s->p += 4;
		return 1;
	}
	return 0;
}

static int positions(scan *s, double *pos, size_t max, size_t *n)
{
	if (!lit(s, '['))
		return 0;
	size_t k = 0;
	if (lit(s, ']')) {
		*n = 0;
		return 1;
	}
	for (;;) {
		if (k == max)
			return 0;
		double *q = pos + 3 * k;
		if (null_lit(s)) {
			q[0] = q[1] = q[2] = NAN;
		} else if (!(lit(s, '[') && num(s, &q[0]) && lit(s, ',') && num(s, &q[1]) && lit(s, ',') &&
			     num(s, &q[2]) && lit(s, ']'))) {
			return 0;
		}
		k++;
		if (lit(s, ']'))
			break;
		if (!lit(s, ','))
			return 0;
	}
	*n = k;
	return 1;
}

int proto_fastframe_scan(const char *data, size_t len, char *stream, uint64_t *seq, double *t,
			 double *pos, size_t max_markers, size_t *n_pos)
{
	scan s = { data, data + len };
	enum { K_TYPE = 1, K_V = 2, K_STREAM = 4, K_SEQ = 8, K_T = 16, K_POS = 32 };
	unsigned seen = 0;
	*t = NAN;
	if (!lit(&s, '{'))
		return 0;
	for (;;) {
		const char *k;
		size_t kn;
		if (!str(&s, &k, &kn) || !lit(&s, ':'))
			return 0;
		unsigned bit;
		if (kn == 4 && memcmp(k, "type", 4) == 0) {
			const char *v;
			size_t vn;
			bit = K_TYPE;
			if (!str(&s, &v, &vn) || vn != 5 || memcmp(v, "frame", 5) != 0)
				return 0;
		} else if (kn == 1 && k[0] == 'v') {
			uint64_t v;
			bit = K_V;
			if (!unum(&s, &v) || v != 1)
				return 0;
		} else if (kn == 6 && memcmp(k, "stream", 6) == 0) {
			const char *v;
			size_t vn;
			bit = K_STREAM;
			if (!str(&s, &v, &vn) || vn == 0 || vn >= PROTO_STREAM_NAME_MAX)
				return 0;
			memcpy(stream, v, vn);
			stream[vn] = 0;
			if (!proto_stream_name_ok(stream))
				return 0; /* the full decoder rejects it (found by tests/fuzz) */
		} else if (kn == 3 && memcmp(k, "seq", 3) == 0) {
			bit = K_SEQ;
			if (!unum(&s, seq))
				return 0;
		} else if (kn == 1 && k[0] == 't') {
			bit = K_T;
			if (!null_lit(&s) && !num(&s, t))
				return 0;
		} else if (kn == 3 && memcmp(k, "pos", 3) == 0) {
			bit = K_POS;
			if (!positions(&s, pos, max_markers, n_pos))
				return 0;
		} else {
			return 0; /* unknown keys are fine in the protocol: the full decoder skips them */
		}
		if (seen & bit)
			return 0; /* duplicate key: the full decoder rejects it */
		seen |= bit;
		if (lit(&s, '}'))
			break;
		if (!lit(&s, ','))
			return 0;
	}
	ws(&s);
	if (s.p != s.end)
		return 0;
	return (seen & (K_TYPE | K_V | K_STREAM | K_SEQ | K_POS)) ==
	       (K_TYPE | K_V | K_STREAM | K_SEQ | K_POS) && *n_pos > 0;
}
