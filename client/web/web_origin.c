/* client/web/web_origin.c — the WebSocket Origin allow-list of mocap-web (see web_origin.h). */
#include <ctype.h>
#include <errno.h>
#include <strings.h>
#include <stdio.h>
#include <string.h>

#include "client/web/web_origin.h"

static void lower(char *s)
{
	for (; *s; s++)
		*s = (char)tolower((unsigned char)*s);
}

static bool host_char(char c)
{
	return isalnum((unsigned char)c) || c == '-' || c == '.' || c == '_';
}

int web_origin_parse(const char *text, web_origin *out)
{
	if (!text)
		return -EINVAL;
	const char *sep = strstr(text, "://");
	if (!sep || sep == text || (size_t)(sep - text) >= sizeof(out->scheme))
		return -EINVAL;
	memcpy(out->scheme, text, (size_t)(sep - text));
	out->scheme[sep - text] = '\0';
	lower(out->scheme);
	int defport;
	if (strcmp(out->scheme, "http") == 0)
		defport = 80;
	else if (strcmp(out->scheme, "https") == 0)
		defport = 443;
	else
		return -EINVAL;
	const char *h = sep + 3, *e;
	if (*h == '[') {                      /* [IPv6] */
		e = strchr(h, ']');
		if (!e || e == h + 1)
			return -EINVAL;
		for (const char *c = h + 1; c < e; c++)
			if (!isxdigit((unsigned char)*c) && *c != ':' && *c != '.')
				return -EINVAL;
		e++;
	} else {
		e = h;
		while (host_char(*e))
			e++;
		if (e == h)
			return -EINVAL;
	}
	size_t hl = (size_t)(e - h);
	if (hl >= sizeof(out->host))
		return -EINVAL;
	memcpy(out->host, h, hl);
	out->host[hl] = '\0';
	lower(out->host);
	out->port = defport;
	if (*e == ':') {
		e++;
		long p = 0;
		const char *d = e;
		while (isdigit((unsigned char)*e) && e - d < 6)
			p = p * 10 + (*e++ - '0');
		if (e == d || p < 1 || p > 65535)
			return -EINVAL;
		out->port = (int)p;
	}
	if (*e == '/')
		e++;
	return *e ? -EINVAL : 0;
}

static bool same(const web_origin *a, const web_origin *b)
{
	return a->port == b->port && strcmp(a->scheme, b->scheme) == 0 &&
	       strcmp(a->host, b->host) == 0;
}

static int add_one(web_origins *o, const web_origin *w)
{
	for (size_t i = 0; i < o->n; i++)
		if (same(&o->list[i], w))
			return 0;
	if (o->n == WEB_MAX_ORIGINS)
		return -ENOSPC;
	o->list[o->n++] = *w;
	return 0;
}

int web_origins_add(web_origins *o, const char *text)
{
	if (text && strcmp(text, "*") == 0) {
		o->any = true;
		return 0;
	}
	web_origin w;
	int rc = web_origin_parse(text, &w);
	return rc < 0 ? rc : add_one(o, &w);
}

static bool is_loopback(const char *host)
{
	/* 0.0.0.0 listens on every interface, loopback included */
	return strcasecmp(host, "localhost") == 0 || strncmp(host, "127.", 4) == 0 ||
	       strcmp(host, "0.0.0.0") == 0 ||
	       strcmp(host, "::1") == 0 || strcmp(host, "[::1]") == 0;
}

int web_origins_add_self(web_origins *o, const char *host, int port)
{
	static const char *const loop[] = { "localhost", "127.0.0.1", "[::1]" };
	char text[WEB_ORIGIN_HOST + 32];
	int rc = 0;
	bool v6 = strchr(host, ':') && host[0] != '[';
	snprintf(text, sizeof(text), "http://%s%s%s:%d", v6 ? "[" : "", host, v6 ? "]" : "", port);
	web_origin w;
	if (web_origin_parse(text, &w) == 0)
		rc = add_one(o, &w);
	if (rc == 0 && is_loopback(host)) {
		for (size_t i = 0; i < sizeof(loop) / sizeof(loop[0]) && rc == 0; i++) {
			snprintf(text, sizeof(text), "http://%s:%d", loop[i], port);
			if (web_origin_parse(text, &w) == 0)
				rc = add_one(o, &w);
		}
	}
	return rc;
}

bool web_origins_allows(const web_origins *o, const char *origin)
{
	if (!origin)
		return true;
	if (o->any)
		return true;
	web_origin w;
	if (web_origin_parse(origin, &w) < 0)
		return false;
	for (size_t i = 0; i < o->n; i++)
		if (same(&o->list[i], &w))
			return true;
	return false;
}
