/* client/common/cli_readahead.h — a reader's frames read ahead on a second thread.
 *
 * mocap-clean and mocap-convert read a frame, then clean or write it, one after the other. With
 * a read-ahead, a thread of its own reads the file into a small ring of frame blocks while the
 * caller cleans or writes the frames already read, so on a machine with two or more cores
 * reading costs the caller no time as long as it is not the slower of the two. The frames, their
 * times and the error that ends a file (after the frames before it) are exactly what
 * fmt_reader_next gives, in the same order.
 *
 * The read-ahead is used when the machine has more than one online CPU and MOCAP_READ_AHEAD is
 * not "off" in the environment; otherwise cli_readahead_next calls fmt_reader_next itself (same
 * results). Memory: at most CLI_READAHEAD_BLOCKS blocks of up to CLI_READAHEAD_BLOCK_BYTES of
 * positions (and at least one frame per block), allocated at create; nothing per frame. */
#ifndef MOCAP_CLIENT_CLI_READAHEAD_H
#define MOCAP_CLIENT_CLI_READAHEAD_H

#include <stddef.h>

#include "formats/reader.h"

enum { CLI_READAHEAD_BLOCKS = 4, CLI_READAHEAD_BLOCK_BYTES = 256 * 1024 };

typedef struct cli_readahead cli_readahead;

/* A read-ahead of reader r's frames (r stays owned by the caller, who must not use it, nor
 * destroy it, until cli_readahead_destroy). threaded: 1 to read ahead when the machine and the
 * environment allow it (see above; when the thread or its ring cannot be had, the frames are
 * read in the caller's thread), 0 never. 0, or -ENOMEM (*out NULL). */
int cli_readahead_create(cli_readahead **out, fmt_reader *r, int threaded);

/* The next frame: 1 with *pos (3 * n_markers doubles, valid until the next call) and *t, 0 at
 * the end, < 0 with err filled (the reader's error, after every frame before it). After 0 or an
 * error it keeps returning the same. */
int cli_readahead_next(cli_readahead *f, const double **pos, double *t, fmt_error *err);

/* 1 when frames are read on a thread of their own. */
int cli_readahead_threaded(const cli_readahead *f);

/* Stops the reading thread (at most one frame later) and frees everything; NULL-safe, sets *f
 * to NULL. */
void cli_readahead_destroy(cli_readahead **f);

#endif
