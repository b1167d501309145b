/* client/clean/clean_walk.c — see clean_walk.h. Directories are read with opendir/readdir and
 * recursed (at most WALK_DEPTH levels, never through a symbolic link to a directory, so a link
 * cycle cannot loop); a file is a recording when formats/reader's detection (content first,
 * then extension) names a format.
 */
#include "client/clean/clean_walk.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "formats/reader.h"

#define WALK_DEPTH 64
#define WALK_PATH_MAX 4096

void clean_walk_init(clean_walk *w, const char *ext, const char *skip_dir)
{
	struct stat st;
	memset(w, 0, sizeof(*w));
	w->ext = ext;
	if (skip_dir && stat(skip_dir, &st) == 0 && S_ISDIR(st.st_mode)) {
		w->skip_dev = st.st_dev;
		w->skip_ino = st.st_ino;
	}
}

/* rel with its last extension replaced by w->ext (a leading dot of the base name is no
 * extension). NULL on out of memory. */
static char *out_rel(const clean_walk *w, const char *rel)
{
	const char *base = strrchr(rel, '/');
	base = base ? base + 1 : rel;
	const char *dot = strrchr(base, '.');
	size_t keep = dot && dot != base ? (size_t)(dot - rel) : strlen(rel);
	size_t el = strlen(w->ext);
	char *s = malloc(keep + el + 1);
	if (!s)
		return NULL;
	memcpy(s, rel, keep);
	memcpy(s + keep, w->ext, el + 1);
	return s;
}

static int push(clean_walk *w, const char *input, const char *rel, char *err, size_t errlen)
{
	if (w->n == w->cap) {
		size_t nc = w->cap ? 2 * w->cap : 64;
		clean_walk_item *ni = realloc(w->items, nc * sizeof(*ni));
		if (!ni)
			goto oom;
		w->items = ni;
		w->cap = nc;
	}
	clean_walk_item *it = &w->items[w->n];
	it->input = strdup(input);
	it->rel = out_rel(w, rel);
	if (!it->input || !it->rel) {
		free(it->input);
		free(it->rel);
		goto oom;
	}
	struct stat st;
	it->bytes = stat(input, &st) == 0 ? st.st_size : 0;
	w->n++;
	return 0;
oom:
	snprintf(err, errlen, "%s: out of memory", input);
	return -ENOMEM;
}

/* Walk dir (path on disk) whose entries' relative paths start with prefix ("" at the top). */
static int walk_dir(clean_walk *w, const char *dir, const char *prefix, int depth, char *err,
		    size_t errlen)
{
	if (depth > WALK_DEPTH) {
		snprintf(err, errlen, "%s: directories nested deeper than %d", dir, WALK_DEPTH);
		return -ELOOP;
	}
	DIR *d = opendir(dir);
	if (!d) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", dir, strerror(e));
		return -e;
	}
	int rc = 0;
	struct dirent *de;
	while (rc == 0 && (errno = 0, de = readdir(d)) != NULL) {
		if (de->d_name[0] == '.') /* ".", "..", hidden files; our own temporaries are ".tmp." */
			continue;
		char path[WALK_PATH_MAX], rel[WALK_PATH_MAX];
		if ((size_t)snprintf(path, sizeof(path), "%s/%s", dir, de->d_name) >= sizeof(path) ||
		    (size_t)snprintf(rel, sizeof(rel), "%s%s", prefix, de->d_name) + 2 >= sizeof(rel)) {
			snprintf(err, errlen, "%s/%s: path too long", dir, de->d_name);
			rc = -ENAMETOOLONG;
			break;
		}
		struct stat lst, st;
		if (lstat(path, &lst) != 0)
			continue; /* vanished meanwhile */
		if (S_ISDIR(lst.st_mode)) {
			if (lst.st_dev == w->skip_dev && lst.st_ino == w->skip_ino)
				continue;
			strcat(rel, "/");
			rc = walk_dir(w, path, rel, depth + 1, err, errlen);
			continue;
		}
		if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
			continue; /* dangling link, link to a directory, device, FIFO, socket */
		if (strstr(de->d_name, ".tmp.")) /* an interrupted run's temporary file */
			continue;
		fmt_format f;
		fmt_error fe;
		if (fmt_format_detect(path, &f, &fe) < 0) {
			w->not_recordings++;
			continue;
		}
		rc = push(w, path, rel, err, errlen);
	}
	if (rc == 0 && errno) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", dir, strerror(e));
		rc = -e;
	}
	closedir(d);
	return rc;
}

static int is_dir(const char *p)
{
	struct stat st;
	return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

int clean_walk_add_arg(clean_walk *w, const char *arg, char *err, size_t errlen)
{
	if (is_dir(arg)) {
		char d[WALK_PATH_MAX];
		size_t l = strlen(arg);
		if (l >= sizeof(d)) {
			snprintf(err, errlen, "%.200s...: path too long", arg);
			return -ENAMETOOLONG;
		}
		memcpy(d, arg, l + 1);
		while (l > 1 && d[l - 1] == '/') /* "dir/" and "dir" walk alike */
			d[--l] = '\0';
		return walk_dir(w, d, "", 0, err, errlen);
	}
	const char *base = strrchr(arg, '/');
	base = base ? base + 1 : arg;
	if (!*base) {
		snprintf(err, errlen, "%s: no file name", arg);
		return -EINVAL;
	}
	return push(w, arg, base, err, errlen);
}

/* The output path of a manifest entry: relative kept, "./" and "//" dropped, absolute without
 * its leading '/'; NULL for a path with a ".." component or nothing left. */
static const char *manifest_rel(const char *p, char *buf, size_t len)
{
	size_t k = 0;
	const char *s = p;
	while (*s) {
		while (*s == '/')
			s++;
		const char *e = strchr(s, '/');
		size_t cl = e ? (size_t)(e - s) : strlen(s);
		if (cl == 2 && s[0] == '.' && s[1] == '.')
			return NULL;
		if (cl && !(cl == 1 && s[0] == '.')) {
			if (k + cl + 2 > len)
				return NULL;
			if (k)
				buf[k++] = '/';
			memcpy(buf + k, s, cl);
			k += cl;
		}
		s += cl;
	}
	buf[k] = '\0';
	return k ? buf : NULL;
}

int clean_walk_add_manifest(clean_walk *w, const char *manifest, char *err, size_t errlen)
{
	FILE *f = fopen(manifest, "r");
	if (!f) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", manifest, strerror(e));
		return -e;
	}
	char *line = NULL;
	size_t cap = 0, lineno = 0;
	ssize_t n;
	int rc = 0;
	while (rc == 0 && (n = getline(&line, &cap, f)) >= 0) {
		lineno++;
		while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
			line[--n] = '\0';
		if (n == 0 || line[0] == '#')
			continue;
		if ((size_t)n != strlen(line)) {
			snprintf(err, errlen, "%s:%zu: a NUL byte in the path", manifest, lineno);
			rc = -EINVAL;
			break;
		}
		if (is_dir(line)) {
			rc = clean_walk_add_arg(w, line, err, errlen);
			continue;
		}
		char rel[WALK_PATH_MAX];
		if (!manifest_rel(line, rel, sizeof(rel))) {
			snprintf(err, errlen, "%s:%zu: '%.200s': a path without '..' components (under 4096 bytes) expected",
				 manifest, lineno, line);
			rc = -EINVAL;
			break;
		}
		rc = push(w, line, rel, err, errlen);
	}
	if (rc == 0 && ferror(f)) {
		snprintf(err, errlen, "%s: read error", manifest);
		rc = -EIO;
	}
	free(line);
	fclose(f);
	return rc;
}

static int by_rel(const void *a, const void *b)
{
	return strcmp(((const clean_walk_item *)a)->rel, ((const clean_walk_item *)b)->rel);
}

int clean_walk_finish(clean_walk *w, char *err, size_t errlen)
{
	if (w->n)
		qsort(w->items, w->n, sizeof(*w->items), by_rel);
	for (size_t i = 1; i < w->n; i++)
		if (strcmp(w->items[i - 1].rel, w->items[i].rel) == 0) {
			snprintf(err, errlen, "%s and %s would both be written to %s (clean them in separate runs)",
				 w->items[i - 1].input, w->items[i].input, w->items[i].rel);
			return -EEXIST;
		}
	return 0;
}

void clean_walk_shard(clean_walk *w, int k, int n)
{
	size_t j = 0;
	for (size_t i = 0; i < w->n; i++) {
		if (i % (size_t)n == (size_t)k) {
			w->items[j++] = w->items[i];
		} else {
			free(w->items[i].input);
			free(w->items[i].rel);
		}
	}
	w->n = j;
}

void clean_walk_free(clean_walk *w)
{
	for (size_t i = 0; i < w->n; i++) {
		free(w->items[i].input);
		free(w->items[i].rel);
	}
	free(w->items);
	memset(w, 0, sizeof(*w));
}
