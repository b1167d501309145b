/* daemon/server_raw.h — big frames parsed where their stream runs. A frame message of
 * SERVER_RAW_BYTES or more for a big stream (SERVER_OFFLOAD_MARKERS markers or more: it runs on a
 * worker thread for its whole life) is not parsed on the I/O thread: the stream is found from the
 * message's first 4 KiB ("type":"frame" and "stream":"<name>"), and the message itself, moved
 * without a copy into a W_RAW item, goes to the stream's worker, which parses it (fast scan, else
 * the full decoder, with the same rejections and words as the I/O thread) and checks its seq.
 * So a peer sending maximum-size frames keeps the worker threads busy, not the thread every
 * small stream runs on (bench/overload's hostile feeder). A big stream's seq order is checked
 * by its worker for every frame, whichever way it came. */
#ifndef MOCAP_DAEMON_SERVER_RAW_H
#define MOCAP_DAEMON_SERVER_RAW_H

#include <stddef.h>
#include <zmq.h>

#include "daemon/server_priv.h"

#define SERVER_RAW_BYTES 16384 /* smaller messages are cheap enough to parse on the I/O thread */
/* at most this many message bytes queued unparsed to one worker: beyond, the I/O thread parses
 * (a queued item then holds positions only), so the worker queues hold what they held before
 * plus this, whatever a peer sends (the RSS bound of bench/overload) */
#define SERVER_RAW_INFLIGHT (64u << 20)

/* Find "stream" : "<name>" in the first 4 KiB of a message. name[PROTO_STREAM_NAME_MAX] is ""
 * when none is found or the name is not a valid stream name. */
void server_sniff_stream(const char *data, size_t len, char *name);

/* 1 when the big stream a raw frame message belongs to does its own seq checks (see above). */
static inline int server_worker_checks_seq(const dstream *s)
{
	return s->n_markers >= SERVER_OFFLOAD_MARKERS;
}

/* Hands *msg to its stream's worker as a W_RAW item when it is a big frame of a big stream
 * (above): 1, *msg is then empty. 0 when the I/O thread must handle it (nothing changed). */
int server_raw_route(server *sv, zmq_msg_t *msg, double now);

#endif
