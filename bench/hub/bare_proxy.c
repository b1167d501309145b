/* bench/hub/bare_proxy.c — the floor under mocap-hub's added latency: libzmq's own zmq_proxy
 * between an XSUB connected to one daemon's publish endpoint and an XPUB bound to another, with
 * the hub's socket options (XPUB_VERBOSER, 100000-message HWMs) and nothing else: no control, no
 * steering socket, no membership polling. bench/hub/run_hub.py runs a subscriber through it beside
 * the one through mocap-hub, so what the hub adds beyond the engine the issue asks it to use is
 * the difference of the two. Stops on SIGTERM/SIGINT (the default action).
 *   bare_proxy DAEMON_PUBLISH_EP PUBLISH_EP
 */
#include <stdio.h>
#include <zmq.h>

int main(int argc, char **argv)
{
	if (argc != 3) {
		fprintf(stderr, "usage: bare_proxy DAEMON_PUBLISH_EP PUBLISH_EP\n");
		return 2;
	}
	void *ctx = zmq_ctx_new();
	void *xsub = ctx ? zmq_socket(ctx, ZMQ_XSUB) : NULL;
	void *xpub = ctx ? zmq_socket(ctx, ZMQ_XPUB) : NULL;
	if (!xsub || !xpub) {
		fprintf(stderr, "bare_proxy: cannot create sockets: %s\n", zmq_strerror(zmq_errno()));
		return 1;
	}
	int one = 1, hwm = 100000;
	zmq_setsockopt(xpub, ZMQ_XPUB_VERBOSER, &one, sizeof(one));
	zmq_setsockopt(xpub, ZMQ_SNDHWM, &hwm, sizeof(hwm));
	zmq_setsockopt(xsub, ZMQ_RCVHWM, &hwm, sizeof(hwm));
	if (zmq_connect(xsub, argv[1]) < 0 || zmq_bind(xpub, argv[2]) < 0) {
		fprintf(stderr, "bare_proxy: %s / %s: %s\n", argv[1], argv[2], zmq_strerror(zmq_errno()));
		return 1;
	}
	zmq_proxy(xsub, xpub, NULL);
	fprintf(stderr, "bare_proxy: proxy stopped: %s\n", zmq_strerror(zmq_errno()));
	return 1;
}
