/* daemon/worker.h — an engine worker thread: runs the engines of the streams assigned to it and
 * encodes their messages, which it hands to the I/O thread for publishing (see stream.h for the
 * item and output formats). Sockets: PULL inproc://mocapd-work-<i> (items, bound by the I/O
 * thread), PUSH inproc://mocapd-out (outputs). Each socket lives on the thread that uses it.
 */
#ifndef MOCAP_DAEMON_WORKER_H
#define MOCAP_DAEMON_WORKER_H

#include <pthread.h>

typedef struct worker {
	int index;
	void *ctx;                /* borrowed zmq context */
	pthread_t thread;
	int started;
} worker;

/* Start worker i on ctx; the I/O thread must have bound both inproc endpoints. 0 or -errno. */
int worker_start(worker *w, void *ctx, int index);

/* Wait for the thread to end (after it was sent W_QUIT). */
void worker_join(worker *w);

#endif
