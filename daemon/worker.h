/* daemon/worker.h — engine executors. An executor runs the engines of the streams assigned to it
 * and encodes their messages, handing each one, in order, to its output function (see stream.h
 * for the item and output formats). Two kinds run one:
 * - a worker thread: items arrive on PULL inproc://mocapd-work-<i> (bound by the I/O thread),
 *   outputs leave on PUSH inproc://mocapd-out; each socket lives on the thread that uses it;
 * - the I/O thread itself (WORKER_IO): items are handled at once, outputs published directly,
 *   so a frame of such a stream crosses no thread between its receipt and its publication.
 */
#ifndef MOCAP_DAEMON_WORKER_H
#define MOCAP_DAEMON_WORKER_H

#include <pthread.h>
#include <stddef.h>

#include "daemon/stream.h"

#define WORKER_IO (-1)            /* dstream.worker of a stream the I/O thread runs */

/* One output message: meta says what it is; topic and json are its parts (NULL/0 when the kind
 * has none). Borrowed for the call: the callee copies what it keeps. */
typedef void (*worker_out_fn)(void *ud, const wout_meta *meta, const char *topic, size_t topic_len,
			      const char *json, size_t len);

typedef struct worker_exec worker_exec;

/* An executor that hands its outputs to out(ud, ...). NULL when out of memory. */
worker_exec *worker_exec_create(int index, worker_out_fn out, void *ud);

/* Handle one item (W_QUIT is a no-op here). The item stays the caller's. */
void worker_exec_handle(worker_exec *x, witem *it);

/* Frees the executor, whose streams must have ended (W_END). NULL is fine. */
void worker_exec_destroy(worker_exec **x);

typedef struct worker {
	int index;
	void *ctx;                /* borrowed zmq context */
	pthread_t thread;
	int started;
} worker;

/* Start worker thread i on ctx; the I/O thread must have bound both inproc endpoints. 0 or -errno. */
int worker_start(worker *w, void *ctx, int index);

/* Wait for the thread to end (after it was sent W_QUIT). */
void worker_join(worker *w);

#endif
