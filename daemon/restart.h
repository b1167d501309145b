/* daemon/restart.h — streams that survive a daemon restart (proto/PROTOCOL.md "Restart"). A feeder
 * that sees its connection come back re-sends its stream message with "resume_after": the last
 * seq it sent before the outage. Here: such a message for a stream that is still open (only the
 * connection broke, the daemon did not restart) changes nothing; one for an unknown stream opens
 * it as usual and marks it, and its first frame publishes an event of kind "restart" with the
 * frames lost in between, counted from the seq numbers (also in stats "restart_lost").
 * I/O thread only. */
#ifndef MOCAP_DAEMON_RESTART_H
#define MOCAP_DAEMON_RESTART_H

#include <jansson.h>
#include <stdbool.h>
#include <stdint.h>

#include "daemon/server_priv.h"

/* "resume_after" of a stream message: a non-negative integer, or -1 when absent or not one. */
int64_t daemon_restart_resume_after(const json_t *msg);

/* true when stream name is open with the same markers as d: the re-announce is a no-op. */
bool daemon_restart_still_open(server *sv, const char *name, const proto_stream_desc *d);

/* The stream name was just opened from a re-announce with resume_after = after. */
void daemon_restart_opened(server *sv, const char *name, uint64_t after);

/* s->resuming and its first frame, seq, is accepted: count the loss and publish the event. */
void daemon_restart_first_frame(server *sv, dstream *s, uint64_t seq);

#endif
