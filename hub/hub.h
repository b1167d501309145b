/* hub/hub.h — mocap-hub: one publish and one control endpoint in front of several mocapd.
 * The data path is libzmq's zmq_proxy_steerable (XSUB connected to every daemon's publish socket
 * and to an inproc PUB of the hub's own events -> XPUB bound on the hub's publish endpoint) on a
 * thread of its own; the main thread polls the daemons' control endpoints, watches their start/end
 * events, publishes what it has to say (conflicts, ends of a dead daemon's streams) through the
 * proxy, and answers the hub's control endpoint. See mocap-hub(8), PROTOCOL.md "Several daemons". */
#ifndef MOCAP_HUB_HUB_H
#define MOCAP_HUB_HUB_H

#include "hub/hub_conf.h"

/* Run until SIGTERM/SIGINT. conf is borrowed for the whole run. Returns the exit status: 0, or 1
 * after a runtime error (logged). */
int hub_run(const hub_conf *conf, const char *config_path);

#endif
