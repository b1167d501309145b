/* client/clean/clean_summary.c — see clean_summary.h. The reader is a small RFC 4180 parser
 * (quoted fields may hold commas, doubled quotes and line breaks) over the whole file, which a
 * summary of a few thousand rows keeps small; files beyond SUMMARY_MAX_BYTES are refused.
 */
#include "client/clean/clean_summary.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "formats/outfile.h"

#define SUMMARY_MAX_BYTES (256u << 20)
#define SUMMARY_MAX_SHARDS 100000

static const char *const header[CLEAN_SUMMARY_NCOL] = {
	"input", "output", "frames", "markers", "gaps_filled", "seconds", "status", "error"
};

int clean_summary_add(clean_summary *s, const char *const f[CLEAN_SUMMARY_NCOL])
{
	if (s->n == s->cap) {
		size_t nc = s->cap ? 2 * s->cap : 64;
		clean_summary_row *nr = realloc(s->rows, nc * sizeof(*nr));
		if (!nr)
			return -ENOMEM;
		s->rows = nr;
		s->cap = nc;
	}
	clean_summary_row *r = &s->rows[s->n];
	for (int i = 0; i < CLEAN_SUMMARY_NCOL; i++) {
		r->f[i] = strdup(f[i] ? f[i] : "");
		if (!r->f[i]) {
			while (i-- > 0)
				free(r->f[i]);
			return -ENOMEM;
		}
	}
	s->n++;
	return 0;
}

static int row_cmp(const void *a, const void *b)
{
	const clean_summary_row *x = a, *y = b;
	int c = strcmp(x->f[CLEAN_SUMMARY_OUTPUT], y->f[CLEAN_SUMMARY_OUTPUT]);
	return c ? c : strcmp(x->f[CLEAN_SUMMARY_INPUT], y->f[CLEAN_SUMMARY_INPUT]);
}

void clean_summary_sort(clean_summary *s)
{
	if (s->n)
		qsort(s->rows, s->n, sizeof(*s->rows), row_cmp);
}

const clean_summary_row *clean_summary_find(const clean_summary *s, const char *output)
{
	size_t lo = 0, hi = s->n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		int c = strcmp(s->rows[mid].f[CLEAN_SUMMARY_OUTPUT], output);
		if (c == 0)
			return &s->rows[mid];
		if (c < 0)
			lo = mid + 1;
		else
			hi = mid;
	}
	return NULL;
}

static void put_field(FILE *f, const char *v)
{
	if (!strpbrk(v, ",\"\r\n")) {
		fputs(v, f);
		return;
	}
	fputc('"', f);
	for (; *v; v++) {
		if (*v == '"')
			fputc('"', f);
		fputc(*v, f);
	}
	fputc('"', f);
}

static void put_row(FILE *f, const char *const *v)
{
	for (int i = 0; i < CLEAN_SUMMARY_NCOL; i++) {
		if (i)
			fputc(',', f);
		put_field(f, v[i]);
	}
	fputc('\n', f);
}

static void put_all(FILE *f, const clean_summary *s)
{
	put_row(f, header);
	for (size_t i = 0; i < s->n; i++)
		put_row(f, (const char *const *)s->rows[i].f);
}

int clean_summary_write(const clean_summary *s, const char *path, char *err, size_t errlen)
{
	char tmp[4200];
	if (strlen(path) + 32 > sizeof(tmp)) {
		snprintf(err, errlen, "%s: path too long", path);
		return -ENAMETOOLONG;
	}
	FILE *f = fmt_outfile_open(path, tmp, sizeof(tmp));
	if (!f) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", path, strerror(e));
		return -e;
	}
	put_all(f, s);
	int rc = fmt_outfile_close(f, tmp, path, 1);
	if (rc < 0)
		snprintf(err, errlen, "%s: %s", path, strerror(-rc));
	return rc;
}

/* One record from *p (< end) into v[NCOL] (pointers into buf, which is rewritten in place to
 * hold the unquoted, NUL-terminated fields). Returns the field count, -1 on a malformed quote. */
static int parse_record(char **p, char *end, char **v, size_t *line)
{
	int nf = 0;
	char *s = *p;
	for (;;) {
		char *w = s, *start = s;
		if (s < end && *s == '"') {
			s++;
			for (;;) {
				if (s >= end)
					return -1;
				if (*s == '"') {
					if (s + 1 < end && s[1] == '"') {
						*w++ = '"';
						s += 2;
						continue;
					}
					s++;
					break;
				}
				if (*s == '\n')
					(*line)++;
				*w++ = *s++;
			}
			if (s < end && *s != ',' && *s != '\n' && *s != '\r')
				return -1;
		} else {
			while (s < end && *s != ',' && *s != '\n' && *s != '\r')
				w = ++s;
		}
		char sep = s < end ? *s : '\n';
		*w = '\0';
		if (nf < CLEAN_SUMMARY_NCOL)
			v[nf] = start;
		nf++;
		if (s < end)
			s++;
		if (sep == ',')
			continue;
		if (sep == '\r' && s < end && *s == '\n')
			s++;
		break;
	}
	*p = s;
	return nf;
}

int clean_summary_read(clean_summary *s, const char *path, char *err, size_t errlen)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", path, strerror(e));
		return -e;
	}
	struct stat st;
	if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size < 0 ||
	    (unsigned long long)st.st_size > SUMMARY_MAX_BYTES) {
		fclose(f);
		snprintf(err, errlen, "%s: not a regular file of at most %u MiB", path,
			 SUMMARY_MAX_BYTES >> 20);
		return -EFBIG;
	}
	size_t n = (size_t)st.st_size;
	char *buf = malloc(n + 1);
	if (!buf || fread(buf, 1, n, f) != n) {
		int e = buf ? EIO : ENOMEM;
		free(buf);
		fclose(f);
		snprintf(err, errlen, "%s: %s", path, strerror(e));
		return -e;
	}
	fclose(f);
	char *p = buf, *end = buf + n;
	size_t line = 1;
	int rc = 0, first = 1;
	while (p < end) {
		char *v[CLEAN_SUMMARY_NCOL];
		size_t at = line;
		int nf = parse_record(&p, end, v, &line);
		line++;
		if (nf < 0) {
			snprintf(err, errlen, "%s:%zu: unterminated or misplaced quote", path, at);
			rc = -EINVAL;
			break;
		}
		if (nf != CLEAN_SUMMARY_NCOL) {
			snprintf(err, errlen, "%s:%zu: %d fields, expected %d", path, at, nf,
				 CLEAN_SUMMARY_NCOL);
			rc = -EINVAL;
			break;
		}
		if (first) {
			first = 0;
			for (int i = 0; i < CLEAN_SUMMARY_NCOL; i++)
				if (strcmp(v[i], header[i]) != 0) {
					snprintf(err, errlen, "%s:1: not a mocap-clean summary (column %d is '%.40s', expected '%s')",
						 path, i + 1, v[i], header[i]);
					rc = -EINVAL;
					break;
				}
			if (rc)
				break;
			continue;
		}
		if (clean_summary_add(s, (const char *const *)v) < 0) {
			snprintf(err, errlen, "%s: out of memory", path);
			rc = -ENOMEM;
			break;
		}
	}
	if (rc == 0 && first) {
		snprintf(err, errlen, "%s: empty (no header)", path);
		rc = -EINVAL;
	}
	free(buf);
	return rc;
}

void clean_summary_free(clean_summary *s)
{
	for (size_t i = 0; i < s->n; i++)
		for (int k = 0; k < CLEAN_SUMMARY_NCOL; k++)
			free(s->rows[i].f[k]);
	free(s->rows);
	memset(s, 0, sizeof(*s));
}

void clean_summary_print_failure(FILE *f, const clean_summary_row *r)
{
	const char *in = r->f[CLEAN_SUMMARY_INPUT], *e = r->f[CLEAN_SUMMARY_ERROR];
	if (strncmp(e, in, strlen(in)) == 0)
		fprintf(f, "  %s\n", e);
	else
		fprintf(f, "  %s: %s\n", in, e);
}

/* A directory's shard summaries: read them all, noting which k of which n were seen. Returns
 * the exit-status contribution (0 or 1). */
static int merge_dir(clean_summary *s, const char *dir, const char *prog)
{
	DIR *d = opendir(dir);
	if (!d) {
		fprintf(stderr, "%s: %s: %s\n", prog, dir, strerror(errno));
		return 1;
	}
	int rc = 0, found = 0, n_of = 0;
	unsigned char *seen = NULL;
	struct dirent *de;
	while ((de = readdir(d)) != NULL) {
		int k, n, used = 0;
		if (sscanf(de->d_name, "mocap-clean-summary.shard-%d-of-%d.csv%n", &k, &n, &used) != 2 ||
		    de->d_name[used] != '\0')
			continue;
		if (n < 1 || n > SUMMARY_MAX_SHARDS || k < 0 || k >= n) {
			fprintf(stderr, "%s: %s/%s: shard number out of range\n", prog, dir, de->d_name);
			rc = 1;
			continue;
		}
		if (n_of && n != n_of) {
			fprintf(stderr, "%s: %s: shard summaries of %d and of %d shards; remove the stale ones\n",
				prog, dir, n_of, n);
			rc = 1;
			continue;
		}
		if (!seen && !(seen = calloc((size_t)n, 1))) {
			rc = 1;
			break;
		}
		n_of = n;
		seen[k] = 1;
		found++;
		char path[4400], err[600];
		snprintf(path, sizeof(path), "%s/%s", dir, de->d_name);
		if (clean_summary_read(s, path, err, sizeof(err)) < 0) {
			fprintf(stderr, "%s: %s\n", prog, err);
			rc = 1;
		}
	}
	closedir(d);
	for (int k = 0; seen && k < n_of; k++)
		if (!seen[k]) {
			fprintf(stderr, "%s: %s: " CLEAN_SUMMARY_SHARD_FMT " is missing (did that task run?)\n",
				prog, dir, k, n_of);
			rc = 1;
		}
	free(seen);
	if (!found) {
		char path[4400], err[600];
		snprintf(path, sizeof(path), "%s/" CLEAN_SUMMARY_NAME, dir);
		if (clean_summary_read(s, path, err, sizeof(err)) < 0) {
			fprintf(stderr, "%s: %s: no shard summaries, and %s\n", prog, dir, err);
			rc = 1;
		}
	}
	return rc;
}

int clean_summary_merge_main(const char *const *args, size_t n, const char *out, const char *prog)
{
	clean_summary s = { 0 };
	int rc = 0;
	for (size_t i = 0; i < n; i++) {
		struct stat st;
		if (stat(args[i], &st) == 0 && S_ISDIR(st.st_mode)) {
			rc |= merge_dir(&s, args[i], prog);
		} else {
			char err[600];
			if (clean_summary_read(&s, args[i], err, sizeof(err)) < 0) {
				fprintf(stderr, "%s: %s\n", prog, err);
				rc = 1;
			}
		}
	}
	clean_summary_sort(&s);
	size_t failed = 0, ok = 0, skipped = 0;
	for (size_t i = 0; i < s.n; i++) {
		const char *st = s.rows[i].f[CLEAN_SUMMARY_STATUS];
		if (strcmp(st, "ok") == 0)
			ok++;
		else if (strcmp(st, "skipped") == 0)
			skipped++;
		else
			failed++;
	}
	if (failed) {
		fprintf(stderr, "%s: %zu of %zu files failed:\n", prog, failed, s.n);
		for (size_t i = 0; i < s.n; i++) {
			const char *st = s.rows[i].f[CLEAN_SUMMARY_STATUS];
			if (strcmp(st, "ok") != 0 && strcmp(st, "skipped") != 0)
				clean_summary_print_failure(stderr, &s.rows[i]);
		}
		rc = 1;
	}
	char err[600];
	if (out) {
		if (clean_summary_write(&s, out, err, sizeof(err)) < 0) {
			fprintf(stderr, "%s: %s\n", prog, err);
			rc = 1;
		}
	} else {
		put_all(stdout, &s);
		if (fflush(stdout) != 0) {
			fprintf(stderr, "%s: writing the summary: %s\n", prog, strerror(errno));
			rc = 1;
		}
	}
	fprintf(stderr, "%s: merged %zu files: %zu ok, %zu skipped, %zu failed\n", prog, s.n, ok,
		skipped, failed);
	clean_summary_free(&s);
	return rc;
}
