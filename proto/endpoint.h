/* proto/endpoint.h — is a ZeroMQ endpoint reachable only from this host? The rule behind mocapd's
 * refusal to run a non-local endpoint without `security` (PROTOCOL.md "Security"). Pure string
 * and address parsing: no name resolution, so an interface name or a host name other than
 * "localhost" counts as non-local even when it would resolve to loopback. */
#ifndef MOCAP_PROTO_ENDPOINT_H
#define MOCAP_PROTO_ENDPOINT_H

/* 1 for ipc and inproc endpoints, and for tcp ones whose host (the destination after a
 * "source;" prefix) is an IPv4 address 127.x.y.z, [::1], an IPv4-mapped [::ffff:127.x.y.z],
 * or "localhost" (any case); 0 for everything else: the tcp host "*", 0.0.0.0, [::], other
 * addresses, interface and host names, other transports (pgm, udp, ws, ...). */
int proto_endpoint_is_local(const char *ep);

#endif
