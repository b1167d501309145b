/* bench/daemon/curve_env.h — CURVE for the benchmark's feeder and subscriber: when BENCH_CURVE
 * holds "SERVER_PUBLIC CLIENT_PUBLIC CLIENT_SECRET" (three 40-character Z85 keys, one space
 * apart; run_daemon.py's curve mode sets it), the socket becomes a CURVE client. 0, or -1 when
 * the variable is malformed or libzmq refuses a key. */
#ifndef MOCAP_BENCH_CURVE_ENV_H
#define MOCAP_BENCH_CURVE_ENV_H

#include <stdlib.h>
#include <string.h>
#include <zmq.h>

static inline int bench_curve_env(void *sock)
{
	const char *v = getenv("BENCH_CURVE");
	if (!v || !*v)
		return 0;
	if (strlen(v) != 3 * 40 + 2 || v[40] != ' ' || v[81] != ' ')
		return -1;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVERKEY, v, 40) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_PUBLICKEY, v + 41, 40) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, v + 82, 40) < 0)
		return -1;
	return 0;
}

#endif
