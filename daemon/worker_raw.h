/* daemon/worker_raw.h — a W_RAW item's message parsed on the worker thread (server_raw.h), the
 * way the I/O thread parses a frame: the fast scan when it takes the message whole, else the
 * full decoder, which words every error (proto/decode.h). */
#ifndef MOCAP_DAEMON_WORKER_RAW_H
#define MOCAP_DAEMON_WORKER_RAW_H

#include <stddef.h>

#include "daemon/stream.h"

/* Parses it->raw, a frame message routed to stream s, into it->seq, it->t and it->pos
 * (3 * s->n_markers mm). 0, or -1 with reason[rsize] set to what the I/O thread would have
 * said (a message that turns out not to be a frame of s -- its first 4 KiB said it was -- is
 * refused naming that). Seq order is the caller's to check. */
int worker_raw_parse(const dstream *s, witem *it, char *reason, size_t rsize);

#endif
