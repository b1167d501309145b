/* proto/endpoint.c — see endpoint.h. The tcp host is the text between "tcp://" (after the last
 * ';', which separates a connect's source address) and the port's ':' (or inside [...]); it is
 * then read by inet_pton only, never resolved. */
#include "proto/endpoint.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <string.h>
#include <strings.h>

int proto_endpoint_is_local(const char *ep)
{
	if (strncmp(ep, "ipc://", 6) == 0)
		return ep[6] != 0;
	if (strncmp(ep, "inproc://", 9) == 0)
		return ep[9] != 0;
	if (strncmp(ep, "tcp://", 6) != 0)
		return 0;
	const char *h = ep + 6, *semi = strrchr(h, ';');
	if (semi)
		h = semi + 1;
	char host[256];
	size_t n;
	if (h[0] == '[') {
		const char *e = strchr(h, ']');
		if (!e || e[1] != ':')
			return 0;
		h++;
		n = (size_t)(e - h);
	} else {
		const char *e = strrchr(h, ':');
		if (!e)
			return 0;
		n = (size_t)(e - h);
	}
	if (n == 0 || n >= sizeof(host))
		return 0;
	memcpy(host, h, n);
	host[n] = 0;
	if (strcasecmp(host, "localhost") == 0)
		return 1;
	struct in_addr a4;
	struct in6_addr a6;
	if (inet_pton(AF_INET, host, &a4) == 1)
		return (ntohl(a4.s_addr) >> 24) == 127;
	if (inet_pton(AF_INET6, host, &a6) == 1) {
		if (IN6_IS_ADDR_LOOPBACK(&a6))
			return 1;
		return IN6_IS_ADDR_V4MAPPED(&a6) && a6.s6_addr[12] == 127;
	}
	return 0;
}
