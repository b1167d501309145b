/* proto/clock.h — the one monotonic clock of mocapd and its tools (seconds as a double, from
 * CLOCK_MONOTONIC): ingest and latency stamps in the daemon, pacing and timeouts in the clients.
 * daemon_now (daemon/stream.h) and cli_now (client/common/cli.h) are this function under their
 * floors' names. */
#ifndef MOCAP_PROTO_CLOCK_H
#define MOCAP_PROTO_CLOCK_H

#include <time.h>

static inline double proto_clock_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
