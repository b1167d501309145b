/* tests/formats/test_bad.c — the invalid-input corpus in tests/formats/bad/.
 * bad/EXPECTED lists "<file> <TAB> <expected error after 'path:'>" per line; each file must be
 * rejected (by open or by a later next()) with an error message that starts with
 * "<path>:<expected>" — file and line/offset exact — and the reader must not crash or hang.
 * Files listed with expected "OK" must load completely without error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/reader.h"
#include "tests/testutil.h"

static void check_one(const char *dir, const char *file, const char *want)
{
	char path[1024], prefix[4096];
	snprintf(path, sizeof(path), "%.500s/%.500s", dir, file);
	snprintf(prefix, sizeof(prefix), "%s:%s", path, want);
	fmt_error err = { "" };
	fmt_reader *r = fmt_reader_open(path, FMT_AUTO, NULL, &err);
	int rc = 0, failed = (r == NULL);
	unsigned long long frames = 0;
	if (r) {
		const fmt_info *in = fmt_reader_info(r);
		double *pos = malloc((3 * in->n_markers + 1) * sizeof(double));
		double t;
		while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1)
			frames++;
		free(pos);
		fmt_reader_destroy(&r);
	}
	if (failed)
		rc = -1;
	if (strcmp(want, "OK") == 0) {
		CHECK(!failed && rc == 0, "%s: expected to load, got: %s", file, err.msg);
		return;
	}
	CHECK(rc < 0, "%s: expected an error, read %llu frames without one", file, frames);
	CHECK(strncmp(err.msg, prefix, strlen(prefix)) == 0, "%s:\n   got  '%s'\n   want '%s...'",
	      file, err.msg, prefix);
	CHECK(strchr(err.msg, '\n') == NULL, "%s: error is one line", file);
	fprintf(stderr, "ok %s -> %s\n", file, err.msg);
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: test_bad DIR\n");
		return 2;
	}
	char mpath[1024];
	snprintf(mpath, sizeof(mpath), "%s/EXPECTED", argv[1]);
	FILE *m = fopen(mpath, "r");
	if (!m) {
		perror(mpath);
		return 1;
	}
	char line[2048];
	int n = 0;
	while (fgets(line, sizeof(line), m)) {
		line[strcspn(line, "\r\n")] = '\0';
		if (!line[0] || line[0] == '#')
			continue;
		char *tab = strchr(line, '\t');
		CHECK(tab != NULL, "EXPECTED line without a tab: %s", line);
		if (!tab)
			continue;
		*tab = '\0';
		check_one(argv[1], line, tab + 1);
		n++;
	}
	fclose(m);
	CHECK(n >= 10, "corpus has %d files", n);
	return test_done("test_bad");
}
