/* formats/textio.h — shared helpers for the text readers: a line reader over one FILE* that
 * strips LF/CRLF and counts lines (getline, so no fixed line-length limit, but a hard cap so a
 * file without newlines cannot make us allocate without bound), number parsing with a clear
 * notion of "missing", and the one-line error formatter used by every reader. Internal to
 * formats/ (not installed): nothing here prints.
 */
#ifndef MOCAP_FORMATS_TEXTIO_H
#define MOCAP_FORMATS_TEXTIO_H

#include <stdint.h>
#include <stdio.h>
#include <sys/types.h>
#include "formats/reader.h"

/* Longest accepted line (bytes). 64 MiB is ~2 million markers' worth of %.17g CSV cells. */
#define FMT_TEXT_MAX_LINE ((size_t)64 << 20)

/* A line cursor over a file descriptor (see fmt_cursor below). */
typedef struct fmt_cursor {
	int fd;             /* borrowed */
	off_t off;          /* file offset of buf[0] */
	char *buf;          /* owned */
	size_t cap;         /* allocated bytes */
	size_t len;         /* valid bytes in buf */
	size_t pos;         /* start of the next line in buf */
	uint64_t lineno;    /* number of the line last returned */
	size_t line_len;    /* strlen of the line last returned */
	int stream;         /* fd is not seekable (a pipe): read(2) in order instead of pread */
} fmt_cursor;

/* Sequential line reading for headers and small files: a fmt_cursor on its own descriptor, so
 * a line is bounded (FMT_TEXT_MAX_LINE) before its bytes are allocated, not after. */
typedef struct fmt_text {
	int fd;             /* owned: closed by fmt_text_close; -1 when closed */
	const char *path;   /* borrowed: for error messages */
	fmt_cursor cur;     /* owns the line buffer */
	char *line;         /* current line, NUL-terminated, without "\n" / "\r\n"; in cur */
	size_t len;         /* strlen(line) */
	uint64_t lineno;    /* 1-based number of the current line; 0 before the first */
} fmt_text;

/* Format "msg" into err (NULL-safe). Always one line: newlines in the text become spaces. */
void fmt_err_set(fmt_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Open path for reading. Returns 0 or -errno (err: "path: strerror"). */
int fmt_text_open(fmt_text *t, const char *path, fmt_error *err);

/* Read the next line. Returns 1 (t->line valid), 0 at EOF, negative errno on a read error, an
 * embedded NUL byte or a line longer than FMT_TEXT_MAX_LINE (err names path:line). */
int fmt_text_next(fmt_text *t, fmt_error *err);

/* Byte offset of the start of the next line, or -1 (not a regular file). */
off_t fmt_text_tell(const fmt_text *t);

/* Seek so that the next fmt_text_next reads the line starting at off; lineno_before is the
 * number of the line that precedes it (the next line read gets lineno_before + 1). */
int fmt_text_seek(fmt_text *t, off_t off, uint64_t lineno_before, fmt_error *err);

/* Close the file and free the line buffer; safe on a zeroed or already closed fmt_text. */
void fmt_text_close(fmt_text *t);

/* Parse one numeric cell s[0..n): surrounding blanks are ignored. Returns 0 and *out for a finite
 * number, 1 for missing (empty, or "nan" in any case; *out = NaN), -EINVAL when the text is not
 * a number and -ERANGE for infinities or overflow. */
int fmt_parse_cell(const char *s, size_t n, double *out);

/* Like fmt_parse_cell on a NUL-terminated token, but missing is an error (-EINVAL). */
int fmt_parse_number(const char *s, double *out);

/* Copy at most max bytes of s[0..n) into a printable excerpt for an error message ("..." when
 * cut). buf must hold max + 4 bytes. Returns buf. */
const char *fmt_excerpt(char *buf, size_t max, const char *s, size_t n);

/* Split the next whitespace-separated token of *p (spaces, tabs). Returns the token start (NUL
 * terminated in place, *p advanced past it) or NULL when no token remains. */
char *fmt_next_token(char **p);

/* Case-insensitive string compare helpers. */
int fmt_streq_ci(const char *a, const char *b);

/* A line cursor over a file descriptor: reads with pread(2) through its own small buffer, so many
 * cursors can walk different places of one file (HTR's segment sections) without seeking a
 * shared FILE*. Memory per cursor: its buffer (grows only for a longer line, up to
 * FMT_TEXT_MAX_LINE). The struct is defined above fmt_text. */
/* Start at file offset off; lineno_before = number of the line that precedes off.
 * Returns 0 or -ENOMEM. */
int fmt_cursor_init(fmt_cursor *c, int fd, off_t off, uint64_t lineno_before, size_t cap);

/* Next line (NUL-terminated, LF / CRLF stripped) in *line, valid until the next call.
 * Returns 1, 0 at EOF, or negative errno with err filled ("path:line: ..."). */
int fmt_cursor_next(fmt_cursor *c, char **line, const char *path, fmt_error *err);

/* Skip the lines that are certainly data rows: those whose first byte is not a blank, '#', '[',
 * CR or an end of line (HTR's segment sections). Each adds 1 to *rows and to c->lineno. Stops
 * before the first other line (the next fmt_cursor_next returns it, and reports a NUL byte or a
 * too long line as it would), or at EOF. Returns 1 (stopped; call fmt_cursor_next), 0 at EOF or
 * negative errno with err filled. */
int fmt_cursor_skip_rows(fmt_cursor *c, uint64_t *rows, const char *path, fmt_error *err);

/* File offset of the start of the next line. */
off_t fmt_cursor_tell(const fmt_cursor *c);

/* End of the readable bytes of the buffer that holds the line last returned (beyond its NUL:
 * readers may load up to there, e.g. htr.c's token scan). */
static inline const char *fmt_cursor_limit(const fmt_cursor *c)
{
	return c->buf + c->len;
}

/* Restart at file offset off (lineno_before as for init), keeping the buffer. */
void fmt_cursor_seek(fmt_cursor *c, off_t off, uint64_t lineno_before);

/* Free the buffer; safe on a zeroed cursor. */
void fmt_cursor_free(fmt_cursor *c);

/* Hand a header read with fmt_text over to a cursor: the cursor starts at the line after the one
 * t read last, on its own descriptor of t->path (opened O_RDONLY, stored in *fd: owned by the
 * caller, also when a later step fails); t is closed. *off / *lineno_before (either may be
 * NULL) get where the cursor starts. Returns 0, -ESPIPE (not a regular file), -errno of open or
 * -ENOMEM, with err filled ("path: ..."). */
int fmt_text_to_cursor(fmt_text *t, int *fd, fmt_cursor *c, size_t cap, off_t *off,
		       uint64_t *lineno_before, fmt_error *err);

/* Cut s at the first '#' (comment) and trim trailing blanks; returns s advanced past leading
 * blanks. */
char *fmt_strip_comment(char *s);

#endif
