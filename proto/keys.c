/* proto/keys.c — CURVE key files (see keys.h): a bounded read of each file, then one pass over its
 * lines; Z85 (ZeroMQ RFC 32) decoded here so proto/ needs no libzmq. A directory of client files
 * is read in name order (scandir + alphasort), so errors and duplicates are reported the same way
 * on every run.
 */
#include "proto/keys.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "proto/decode.h"

#define KEYS_LINE_MAX 1024

static const char z85_chars[] =
	"0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

__attribute__((format(printf, 3, 4)))
static int keys_fail(char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	proto_verrf(err, errlen, fmt, ap);
	va_end(ap);
	return -EINVAL;
}

const char *proto_role_name(proto_role r)
{
	switch (r) {
	case PROTO_ROLE_FEED:
		return "feed";
	case PROTO_ROLE_READ:
		return "read";
	case PROTO_ROLE_ADMIN:
		return "admin";
	default:
		return "none";
	}
}

proto_role proto_role_parse(const char *s)
{
	if (strcmp(s, "feed") == 0)
		return PROTO_ROLE_FEED;
	if (strcmp(s, "read") == 0)
		return PROTO_ROLE_READ;
	if (strcmp(s, "admin") == 0)
		return PROTO_ROLE_ADMIN;
	return PROTO_ROLE_NONE;
}

int proto_key_z85_decode(const char *s, uint8_t out[PROTO_KEY_BYTES])
{
	for (int g = 0; g < PROTO_KEY_Z85_LEN / 5; g++) {
		uint64_t v = 0;
		for (int k = 0; k < 5; k++) {
			char c = s[5 * g + k];
			const char *p = c ? strchr(z85_chars, c) : NULL;
			if (!p)
				return -EINVAL;
			v = v * 85 + (uint64_t)(p - z85_chars);
		}
		if (v > 0xffffffffu)
			return -EINVAL;
		for (int k = 0; k < 4; k++)
			out[4 * g + k] = (uint8_t)(v >> (24 - 8 * k));
	}
	return 0;
}

void proto_key_z85_encode(const uint8_t in[PROTO_KEY_BYTES], char out[PROTO_KEY_Z85_LEN + 1])
{
	for (int g = 0; g < PROTO_KEY_BYTES / 4; g++) {
		uint32_t v = (uint32_t)in[4 * g] << 24 | (uint32_t)in[4 * g + 1] << 16 |
			     (uint32_t)in[4 * g + 2] << 8 | in[4 * g + 3];
		for (int k = 4; k >= 0; k--) {
			out[5 * g + k] = z85_chars[v % 85];
			v /= 85;
		}
	}
	out[PROTO_KEY_Z85_LEN] = 0;
}

/* Read a whole file of at most PROTO_KEYS_FILE_MAX bytes (NUL-terminated; a NUL inside is an
 * error). *mode gets its st_mode. Returns the text (caller frees) or NULL with err set. */
static char *read_text(const char *path, mode_t *mode, int *rc, char *err, size_t errlen)
{
	int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY);
	struct stat st;
	char *buf = NULL;
	*rc = 0;
	if (fd < 0 || fstat(fd, &st) < 0) {
		*rc = -errno;
		keys_fail(err, errlen, "%s: %s", path, strerror(errno));
		goto out;
	}
	*mode = st.st_mode;
	if (!S_ISREG(st.st_mode)) {
		*rc = keys_fail(err, errlen, "%s: not a regular file", path);
		goto out;
	}
	if (st.st_size > (off_t)PROTO_KEYS_FILE_MAX) {
		*rc = -EFBIG;
		keys_fail(err, errlen, "%s: larger than %u bytes", path, PROTO_KEYS_FILE_MAX);
		goto out;
	}
	buf = malloc(PROTO_KEYS_FILE_MAX + 1);
	if (!buf) {
		*rc = -ENOMEM;
		keys_fail(err, errlen, "%s: out of memory", path);
		goto out;
	}
	size_t n = 0;
	while (n <= PROTO_KEYS_FILE_MAX) {
		ssize_t k = read(fd, buf + n, PROTO_KEYS_FILE_MAX + 1 - n);
		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0) {
			*rc = -errno;
			keys_fail(err, errlen, "%s: %s", path, strerror(errno));
			goto fail;
		}
		if (k == 0)
			break;
		n += (size_t)k;
	}
	if (n > PROTO_KEYS_FILE_MAX) {
		*rc = -EFBIG;
		keys_fail(err, errlen, "%s: larger than %u bytes", path, PROTO_KEYS_FILE_MAX);
		goto fail;
	}
	if (memchr(buf, 0, n)) {
		*rc = keys_fail(err, errlen, "%s: NUL byte in the file", path);
		goto fail;
	}
	buf[n] = 0;
	goto out;
fail:
	free(buf);
	buf = NULL;
out:
	if (fd >= 0)
		close(fd);
	return buf;
}

/* The next line of *p (CR LF or LF), NUL-terminated in place; NULL at the end. */
static char *next_line(char **p)
{
	char *s = *p;
	if (!*s)
		return NULL;
	char *e = strchr(s, '\n');
	if (e) {
		*e = 0;
		*p = e + 1;
	} else {
		*p = s + strlen(s);
	}
	size_t n = strlen(s);
	if (n && s[n - 1] == '\r')
		s[n - 1] = 0;
	return s;
}

static int is_blank(char c)
{
	return c == ' ' || c == '\t';
}

/* Split off the next word of *p (NUL-terminates it); NULL when only blanks are left. */
static char *next_word(char **p)
{
	char *s = *p;
	while (is_blank(*s))
		s++;
	if (!*s)
		return NULL;
	char *e = s;
	while (*e && !is_blank(*e))
		e++;
	if (*e)
		*e++ = 0;
	*p = e;
	return s;
}

/* The first word of the next line that has one and is not a # comment, *rest just after it,
 * where = "path:line"; NULL at the end, or with *rc set for a line longer than KEYS_LINE_MAX. */
static char *next_entry(char **p, const char *path, int *lno, char *where, size_t wlen, char **rest,
			int *rc, char *err, size_t errlen)
{
	char *line;
	while ((line = next_line(p))) {
		++*lno;
		snprintf(where, wlen, "%s:%d", path, *lno);
		if (strlen(line) > KEYS_LINE_MAX) {
			*rc = keys_fail(err, errlen, "%s: line longer than %d bytes", where, KEYS_LINE_MAX);
			return NULL;
		}
		*rest = line;
		char *w = next_word(rest);
		if (w && w[0] != '#')
			return w;
	}
	return NULL;
}

/* Check a Z85 key word: length, alphabet, value range. 0 or -EINVAL with "where: ..." in err. */
static int key_word(const char *where, const char *w, uint8_t out[PROTO_KEY_BYTES], char *err,
		    size_t errlen)
{
	size_t n = strlen(w);
	if (n != PROTO_KEY_Z85_LEN)
		return keys_fail(err, errlen, "%s: a key is %d Z85 characters (got %zu)", where,
				 PROTO_KEY_Z85_LEN, n);
	uint8_t tmp[PROTO_KEY_BYTES];
	for (size_t i = 0; i < n; i++)
		if (!strchr(z85_chars, w[i]))
			return keys_fail(err, errlen, "%s: '%c' at column %zu is not a Z85 character",
					 where, w[i], i + 1);
	if (proto_key_z85_decode(w, out ? out : tmp) < 0)
		return keys_fail(err, errlen, "%s: not a valid Z85 key (a group exceeds 32 bits)", where);
	return 0;
}

int proto_keypair_load(const char *path, char pub[PROTO_KEY_Z85_LEN + 1],
		       char sec[PROTO_KEY_Z85_LEN + 1], char *err, size_t errlen)
{
	mode_t mode = 0;
	int rc;
	char *text = read_text(path, &mode, &rc, err, errlen);
	if (!text)
		return rc;
	pub[0] = 0;
	if (sec)
		sec[0] = 0;
	if (sec && (mode & 077)) {
		free(text);
		keys_fail(err, errlen, "%s: mode %04o lets group or others reach a secret key; chmod 600 %s",
			  path, (unsigned)(mode & 07777), path);
		return -EACCES;
	}
	char *p = text, *q, *k, where[600];
	int lno = 0, have_pub = 0, have_sec = 0;
	rc = 0;
	while (rc == 0 && (k = next_entry(&p, path, &lno, where, sizeof(where), &q, &rc, err, errlen))) {
		char *v = next_word(&q), *extra = next_word(&q);
		int is_pub = strcmp(k, "public") == 0, is_sec = strcmp(k, "secret") == 0;
		if (!is_pub && !is_sec)
			rc = keys_fail(err, errlen, "%s: expected 'public KEY' or 'secret KEY' (got '%.40s')",
				       where, k);
		else if (!v)
			rc = keys_fail(err, errlen, "%s: '%s' without a key", where, k);
		else if (extra && extra[0] != '#')
			rc = keys_fail(err, errlen, "%s: unexpected '%.40s' after the key", where, extra);
		else if ((is_pub && have_pub) || (is_sec && have_sec))
			rc = keys_fail(err, errlen, "%s: a second '%s' line", where, k);
		else if ((rc = key_word(where, v, NULL, err, errlen)) == 0) {
			if (is_pub) {
				memcpy(pub, v, PROTO_KEY_Z85_LEN + 1);
				have_pub = 1;
			} else {
				if (sec)
					memcpy(sec, v, PROTO_KEY_Z85_LEN + 1);
				have_sec = 1;
			}
		}
	}
	free(text);
	if (rc == 0 && !have_pub && !sec)
		rc = keys_fail(err, errlen, "%s: no 'public KEY' line", path);
	else if (rc == 0 && sec && (!have_pub || !have_sec))
		rc = keys_fail(err, errlen, "%s: a key pair file needs a 'public' and a 'secret' line", path);
	if (rc) {
		pub[0] = 0;
		if (sec)
			memset(sec, 0, PROTO_KEY_Z85_LEN + 1);
	}
	return rc;
}

const proto_key_entry *proto_keys_find(const proto_keys *ks, const uint8_t key[PROTO_KEY_BYTES])
{
	for (size_t i = 0; ks && i < ks->n; i++)
		if (memcmp(ks->e[i].key, key, PROTO_KEY_BYTES) == 0)
			return &ks->e[i];
	return NULL;
}

/* Where each entry came from, for the duplicate message. */
typedef struct keys_origin {
	char where[160];
} keys_origin;

static int load_one(proto_keys *ks, keys_origin *org, size_t cap, const char *path, char *err,
		    size_t errlen)
{
	mode_t mode = 0;
	int rc;
	char *text = read_text(path, &mode, &rc, err, errlen);
	if (!text)
		return rc;
	char *p = text, *q, *r, where[600];
	int lno = 0;
	rc = 0;
	while (rc == 0 && (r = next_entry(&p, path, &lno, where, sizeof(where), &q, &rc, err, errlen))) {
		char *k = next_word(&q);
		proto_role role = proto_role_parse(r);
		if (role == PROTO_ROLE_NONE) {
			rc = keys_fail(err, errlen, "%s: unknown role '%.40s' (feed, read, admin)", where, r);
			break;
		}
		if (!k) {
			rc = keys_fail(err, errlen, "%s: role '%s' without a key", where, r);
			break;
		}
		if (ks->n == cap) {
			rc = keys_fail(err, errlen, "%s: more than %d client keys", where, PROTO_KEYS_MAX);
			break;
		}
		proto_key_entry *e = &ks->e[ks->n];
		memset(e, 0, sizeof(*e));
		if ((rc = key_word(where, k, e->key, err, errlen)))
			break;
		const proto_key_entry *dup = proto_keys_find(ks, e->key);
		if (dup) {
			rc = keys_fail(err, errlen, "%s: key %.8s... is already listed at %s", where, k,
				       org[dup - ks->e].where);
			break;
		}
		memcpy(e->z85, k, PROTO_KEY_Z85_LEN + 1);
		e->role = role;
		while (is_blank(*q))
			q++;
		snprintf(e->comment, sizeof(e->comment), "%s", q);
		snprintf(org[ks->n].where, sizeof(org[ks->n].where), "%.150s", where);
		ks->n++;
	}
	free(text);
	return rc;
}

static int skip_dot(const struct dirent *d)
{
	return d->d_name[0] != '.';
}

int proto_keys_load(proto_keys *ks, const char *path, char *err, size_t errlen)
{
	if (err && errlen)
		err[0] = 0;
	proto_keys tmp = { 0, calloc(PROTO_KEYS_MAX, sizeof(proto_key_entry)) };
	keys_origin *org = calloc(PROTO_KEYS_MAX, sizeof(keys_origin));
	int rc = 0;
	struct stat st;
	if (!tmp.e || !org) {
		rc = -ENOMEM;
		keys_fail(err, errlen, "%s: out of memory", path);
	} else if (stat(path, &st) < 0) {
		rc = -errno;
		keys_fail(err, errlen, "%s: %s", path, strerror(errno));
	} else if (S_ISDIR(st.st_mode)) {
		struct dirent **names = NULL;
		int n = scandir(path, &names, skip_dot, alphasort);
		if (n < 0) {
			rc = -errno;
			keys_fail(err, errlen, "%s: %s", path, strerror(errno));
		}
		for (int i = 0; i < n; i++) {
			char f[4096];
			struct stat fs;
			snprintf(f, sizeof(f), "%s/%s", path, names[i]->d_name);
			if (rc == 0 && stat(f, &fs) == 0 && S_ISREG(fs.st_mode))
				rc = load_one(&tmp, org, PROTO_KEYS_MAX, f, err, errlen);
			free(names[i]);
		}
		free(names);
	} else {
		rc = load_one(&tmp, org, PROTO_KEYS_MAX, path, err, errlen);
	}
	if (rc == 0 && tmp.n == 0) {
		rc = keys_fail(err, errlen, "%s: no client keys (lines 'ROLE KEY [comment]')", path);
	}
	free(org);
	if (rc) {
		free(tmp.e);
		return rc;
	}
	proto_keys_free(ks);
	*ks = tmp;
	return 0;
}

void proto_keys_free(proto_keys *ks)
{
	if (!ks)
		return;
	free(ks->e);
	ks->e = NULL;
	ks->n = 0;
}
