/* formats/textio.c — line reader, cell parser and error formatter shared by the text readers.
 * Lines come from a pread(2) cursor whose buffer grows only for a longer line and never past
 * FMT_TEXT_MAX_LINE (checked before it grows), CR before LF is stripped, embedded NULs are
 * rejected because every parser downstream works on C strings.
 */
#include "formats/textio.h"
#include "num/fastfloat.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

void fmt_err_set(fmt_error *err, const char *fmt, ...)
{
	if (!err)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
	va_end(ap);
	for (char *c = err->msg; *c; c++)
		if (*c == '\n' || *c == '\r')
			*c = ' ';
}

int fmt_text_open(fmt_text *t, const char *path, fmt_error *err)
{
	memset(t, 0, sizeof(*t));
	t->path = path;
	t->fd = open(path, O_RDONLY | O_CLOEXEC);
	struct stat sb;
	if (t->fd < 0 || fstat(t->fd, &sb) != 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path, strerror(e));
		if (t->fd >= 0)
			close(t->fd);
		t->fd = -1;
		return -e;
	}
	if (fmt_cursor_init(&t->cur, t->fd, 0, 0, 64 << 10) < 0) {
		fmt_err_set(err, "%s: out of memory", path);
		close(t->fd);
		t->fd = -1;
		return -ENOMEM;
	}
	t->cur.stream = !S_ISREG(sb.st_mode) && lseek(t->fd, 0, SEEK_CUR) < 0;
	return 0;
}

int fmt_text_next(fmt_text *t, fmt_error *err)
{
	char *line;
	int rc = fmt_cursor_next(&t->cur, &line, t->path, err);
	if (rc <= 0) {
		t->len = 0;
		return rc;
	}
	t->line = line;
	t->len = t->cur.line_len;
	t->lineno = t->cur.lineno;
	return 1;
}

off_t fmt_text_tell(const fmt_text *t)
{
	return t->fd < 0 || t->cur.stream ? -1 : fmt_cursor_tell(&t->cur);
}

int fmt_text_seek(fmt_text *t, off_t off, uint64_t lineno_before, fmt_error *err)
{
	if (t->fd < 0 || t->cur.stream || off < 0) {
		fmt_err_set(err, "%s: seek failed: %s", t->path, strerror(ESPIPE));
		return -ESPIPE;
	}
	fmt_cursor_seek(&t->cur, off, lineno_before);
	t->lineno = lineno_before;
	return 0;
}

void fmt_text_close(fmt_text *t)
{
	if (t->fd >= 0 && t->cur.buf)
		close(t->fd);
	t->fd = -1;
	fmt_cursor_free(&t->cur);
	t->line = NULL;
	t->len = 0;
}

static int is_blank(char c)
{
	return c == ' ' || c == '\t';
}

int fmt_parse_cell(const char *s, size_t n, double *out)
{
	while (n && is_blank(*s)) {
		s++;
		n--;
	}
	while (n && is_blank(s[n - 1]))
		n--;
	if (n == 0 || (n == 3 && strncasecmp(s, "nan", 3) == 0)) {
		*out = NAN;
		return 1;
	}
	if (num_fastfloat_parse(s, n, out) == 1)
		return 0;
	char buf[64];
	if (n >= sizeof(buf))
		return -EINVAL; /* no honest number is this long */
	memcpy(buf, s, n);
	buf[n] = '\0';
	/* strtod would also take "infinity", "nan(...)" and hex floats; only plain decimal
	 * numbers (and hex, harmless) are real data, so reject a leading letter outright. */
	const char *c = buf;
	if (*c == '+' || *c == '-')
		c++;
	if (!(isdigit((unsigned char)*c) || *c == '.'))
		return -EINVAL;
	char *end;
	errno = 0;
	double v = strtod(buf, &end);
	if (end == buf || *end != '\0')
		return -EINVAL;
	if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
		return -ERANGE;
	*out = v;
	return 0;
}

int fmt_parse_number(const char *s, double *out)
{
	int rc = fmt_parse_cell(s, strlen(s), out);
	return rc == 1 ? -EINVAL : rc;
}

const char *fmt_excerpt(char *buf, size_t max, const char *s, size_t n)
{
	size_t k = n < max ? n : max;
	for (size_t i = 0; i < k; i++) {
		unsigned char c = (unsigned char)s[i];
		buf[i] = (c < 0x20 || c == 0x7f) ? '?' : (char)c;
	}
	if (n > max) {
		memcpy(buf + k, "...", 3);
		k += 3;
	}
	buf[k] = '\0';
	return buf;
}

char *fmt_next_token(char **p)
{
	char *s = *p;
	while (*s && (is_blank(*s) || *s == '\r' || *s == '\n'))
		s++;
	if (!*s) {
		*p = s;
		return NULL;
	}
	char *tok = s;
	while (*s && !is_blank(*s) && *s != '\r' && *s != '\n')
		s++;
	if (*s)
		*s++ = '\0';
	*p = s;
	return tok;
}

int fmt_streq_ci(const char *a, const char *b)
{
	return strcasecmp(a, b) == 0;
}

int fmt_cursor_init(fmt_cursor *c, int fd, off_t off, uint64_t lineno_before, size_t cap)
{
	memset(c, 0, sizeof(*c));
	c->fd = fd;
	c->off = off;
	c->lineno = lineno_before;
	c->cap = cap < 64 ? 64 : cap;
	c->buf = malloc(c->cap);
	return c->buf ? 0 : -ENOMEM;
}

#ifdef __SSE2__
#include <emmintrin.h>
#endif

/* First '\n' in [p, end), or (nul_too) the first '\n' or NUL; NULL when none. Lines of HTR and
 * BVH files are short: 16 bytes per compare inline (SSE2 is part of x86-64) costs less than a
 * call to memchr per line, and finds the NUL in the same pass. */
static inline char *find_eol(char *p, char *end, int nul_too)
{
#ifdef __SSE2__
	const __m128i nl = _mm_set1_epi8('\n'), zero = _mm_setzero_si128();
	while (end - p >= 16) {
		__m128i b = _mm_loadu_si128((const __m128i *)(const void *)p);
		__m128i hit = _mm_cmpeq_epi8(b, nl);
		if (nul_too)
			hit = _mm_or_si128(hit, _mm_cmpeq_epi8(b, zero));
		unsigned mask = (unsigned)_mm_movemask_epi8(hit);
		if (mask)
			return p + __builtin_ctz(mask);
		p += 16;
	}
#endif
	for (; p < end; p++)
		if (*p == '\n' || (nul_too && *p == '\0'))
			return p;
	return NULL;
}

/* No full line is buffered: slide the partial line to the front and read more (growing the
 * buffer for a long line). Returns 1 when there is more to look at, 0 at EOF with nothing left,
 * negative errno with err filled. A last line without a newline gets one. */
static int cursor_fill(fmt_cursor *c, const char *path, fmt_error *err)
{
	if (c->pos) {
		memmove(c->buf, c->buf + c->pos, c->len - c->pos);
		c->off += (off_t)c->pos;
		c->len -= c->pos;
		c->pos = 0;
	}
	if (c->len + 1 >= c->cap) {
		if (c->cap >= FMT_TEXT_MAX_LINE) {
			fmt_err_set(err, "%s:%llu: line longer than %zu bytes", path,
				    (unsigned long long)c->lineno + 1, FMT_TEXT_MAX_LINE);
			return -E2BIG;
		}
		char *nb = realloc(c->buf, c->cap * 2);
		if (!nb) {
			fmt_err_set(err, "%s: out of memory", path);
			return -ENOMEM;
		}
		c->buf = nb;
		c->cap *= 2;
	}
	for (;;) {
		ssize_t got = c->stream ? read(c->fd, c->buf + c->len, c->cap - 1 - c->len)
					: pread(c->fd, c->buf + c->len, c->cap - 1 - c->len,
						c->off + (off_t)c->len);
		if (got < 0) {
			if (errno == EINTR)
				continue;
			int e = errno;
			fmt_err_set(err, "%s:%llu: read error: %s", path,
				    (unsigned long long)c->lineno + 1, strerror(e));
			return -e;
		}
		if (got == 0) {
			if (c->len == c->pos)
				return 0;
			/* last line without a newline: terminate it artificially */
			c->buf[c->len++] = '\n';
			return 1;
		}
		c->len += (size_t)got;
		return 1;
	}
}

int fmt_cursor_next(fmt_cursor *c, char **line, const char *path, fmt_error *err)
{
	for (;;) {
		char *start = c->buf + c->pos;
		char *nl = find_eol(start, c->buf + c->len, 1);
		if (nl && *nl == '\0') {
			fmt_err_set(err, "%s:%llu: NUL byte in a text line", path,
				    (unsigned long long)c->lineno + 1);
			return -EINVAL;
		}
		if (nl) {
			size_t n = (size_t)(nl - start);
			c->pos += n + 1;
			if (n && start[n - 1] == '\r')
				n--;
			start[n] = '\0';
			c->lineno++;
			c->line_len = n;
			*line = start;
			return 1;
		}
		int rc = cursor_fill(c, path, err);
		if (rc <= 0)
			return rc;
	}
}

int fmt_cursor_skip_rows(fmt_cursor *c, uint64_t *rows, const char *path, fmt_error *err)
{
	for (;;) {
		char *start = c->buf + c->pos, *end = c->buf + c->len;
		/* Lines up to the first NUL byte (if any) are safe to skip; the line holding it is
		 * left to fmt_cursor_next, which reports it. */
		char *safe = memchr(start, '\0', (size_t)(end - start));
		if (!safe)
			safe = end;
		char *nl;
		while (start < safe && (nl = find_eol(start, safe, 0))) {
			unsigned char f = (unsigned char)*start;
			if (f == ' ' || f == '\t' || f == '\r' || f == '\n' || f == '#' || f == '[') {
				c->pos = (size_t)(start - c->buf);
				return 1;
			}
			(*rows)++;
			c->lineno++;
			start = nl + 1;
		}
		c->pos = (size_t)(start - c->buf);
		if (safe != end)
			return 1;
		int rc = cursor_fill(c, path, err);
		if (rc <= 0)
			return rc;
	}
}

off_t fmt_cursor_tell(const fmt_cursor *c)
{
	return c->off + (off_t)c->pos;
}

void fmt_cursor_seek(fmt_cursor *c, off_t off, uint64_t lineno_before)
{
	c->off = off;
	c->len = c->pos = 0;
	c->lineno = lineno_before;
}

void fmt_cursor_free(fmt_cursor *c)
{
	free(c->buf);
	c->buf = NULL;
	c->cap = c->len = c->pos = 0;
}

char *fmt_strip_comment(char *s)
{
	char *h = strchr(s, '#');
	if (h)
		*h = '\0';
	while (*s == ' ' || *s == '\t')
		s++;
	size_t n = strlen(s);
	while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
		s[--n] = '\0';
	return s;
}

int fmt_text_to_cursor(fmt_text *t, int *fd, fmt_cursor *c, size_t cap, off_t *off,
		       uint64_t *lineno_before, fmt_error *err)
{
	const char *path = t->path;
	off_t o = fmt_text_tell(t);
	uint64_t line = t->lineno;
	if (o < 0) {
		fmt_err_set(err, "%s: cannot tell the file position (not a regular file?)", path);
		return -ESPIPE;
	}
	fmt_text_close(t);
	*fd = open(path, O_RDONLY | O_CLOEXEC);
	if (*fd < 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path, strerror(e));
		return -e;
	}
	if (fmt_cursor_init(c, *fd, o, line, cap) < 0) {
		fmt_err_set(err, "%s: out of memory", path);
		return -ENOMEM;
	}
	if (off)
		*off = o;
	if (lineno_before)
		*lineno_before = line;
	return 0;
}
