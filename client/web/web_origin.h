/* client/web/web_origin.h — which web pages may open mocap-web's WebSocket. A browser sends the
 * page's origin (scheme://host[:port], RFC 6454) with every WebSocket upgrade; without this
 * check any page the user opens could drive the daemon through the dashboard (cross-site
 * WebSocket hijacking). The allow-list holds mocap-web's own origins (the listen address, and
 * localhost / 127.0.0.1 / [::1] when it listens on loopback) plus what --allow-origin adds.
 * Origins compare by scheme and host case-insensitively and by port, the scheme's default port
 * filled in (http 80, https 443). Pure string handling: no I/O, no allocation.
 */
#ifndef MOCAP_CLIENT_WEB_ORIGIN_H
#define MOCAP_CLIENT_WEB_ORIGIN_H

#include <stdbool.h>
#include <stddef.h>

#define WEB_MAX_ORIGINS 32        /* entries of the allow-list */
#define WEB_ORIGIN_HOST 256       /* bytes of one host, including the NUL */

typedef struct web_origin {
	char scheme[8];               /* "http" or "https", lower case */
	char host[WEB_ORIGIN_HOST];   /* lower case; an IPv6 address keeps its brackets */
	int port;                     /* 1..65535 (the scheme's default when not written) */
} web_origin;

typedef struct web_origins {
	web_origin list[WEB_MAX_ORIGINS];
	size_t n;
	bool any;                     /* "--allow-origin '*'": every origin (unsafe, documented) */
} web_origins;

/* Parse "scheme://host[:port]" (an optional single trailing '/' is accepted; no path, user or
 * query). 0, or -EINVAL for anything else (including "null", the origin of file:// pages). */
int web_origin_parse(const char *text, web_origin *out);

/* Add one origin (text as for web_origin_parse, or "*"). 0, -EINVAL (not an origin), -ENOSPC
 * (the list is full). */
int web_origins_add(web_origins *o, const char *text);

/* Add mocap-web's own origins for listen address host (numeric or a name) and port: http://
 * host:port, and when host is a loopback address or "localhost" also localhost, 127.0.0.1 and
 * [::1] on that port. 0 or -ENOSPC. */
int web_origins_add_self(web_origins *o, const char *host, int port);

/* May a WebSocket upgrade carrying this Origin header value go ahead? origin NULL means the
 * request had no Origin header: allowed, since browsers always send one on WebSocket and only
 * a browser carries a stranger's page (non-browser clients are not the threat here). */
bool web_origins_allows(const web_origins *o, const char *origin);

#endif
