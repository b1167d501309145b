/* client/clean/clean_walk.h — the file list of a corpus run of mocap-clean: directories walked
 * (recordings recognised by content, as the readers detect them), files named on the command
 * line or in a manifest, each with the relative path its output takes under OUTDIR; sorted by
 * that path, and split into deterministic shards (item i of the sorted list is in shard i mod N).
 */
#ifndef MOCAP_CLIENT_CLEAN_WALK_H
#define MOCAP_CLIENT_CLEAN_WALK_H

#include <stddef.h>
#include <sys/types.h>

typedef struct clean_walk_item {
	char *input;    /* path to read, as given or joined under its directory argument (owned) */
	char *rel;      /* output's path relative to OUTDIR, extension replaced (owned) */
	off_t bytes;    /* input size (for the progress estimate), 0 when it cannot be stat'ed */
} clean_walk_item;

typedef struct clean_walk {
	clean_walk_item *items;
	size_t n, cap;
	const char *ext;        /* output extension with its dot, ".ndjson" (borrowed) */
	dev_t skip_dev;         /* a directory never walked (OUTDIR when it exists), 0/0 = none */
	ino_t skip_ino;
	size_t not_recordings;  /* files met in directories that no reader recognises */
} clean_walk;

/* An empty list whose outputs take extension ext (borrowed; ".ndjson", ".csv", ...); skip_dir:
 * a directory the walk never enters (the output directory), or NULL. */
void clean_walk_init(clean_walk *w, const char *ext, const char *skip_dir);

/* One command-line argument: a directory is walked (hidden entries and symbolic links to
 * directories are not followed; a file is kept when fmt_format_detect knows it; outputs at the
 * path relative to the directory); anything else is one item whose output is its base name.
 * 0, or negative errno with a one-line reason in err (out of memory, unreadable directory). */
int clean_walk_add_arg(clean_walk *w, const char *arg, char *err, size_t errlen);

/* A manifest: one path a line (blank lines and lines starting with '#' ignored; a trailing
 * '\r' dropped). A directory is walked as an argument is. A relative file path keeps its
 * path under OUTDIR (leading "./" dropped, ".." refused), an absolute one its whole path
 * without the leading '/'. 0, or negative errno with "manifest:line: what" in err. */
int clean_walk_add_manifest(clean_walk *w, const char *manifest, char *err, size_t errlen);

/* Sort by output path (byte order, strcmp) and refuse two inputs with one output. 0, or
 * -EEXIST with both inputs named in err. */
int clean_walk_finish(clean_walk *w, char *err, size_t errlen);

/* Keep shard k of n (0 <= k < n): the items whose index in the sorted list is k mod n. */
void clean_walk_shard(clean_walk *w, int k, int n);

void clean_walk_free(clean_walk *w);

#endif
