/* hub/hub_conf.c — mocap-hub's config file (hub/hub_conf.h): a JSON object read with jansson
 * (duplicate keys refused), every key checked by name and type; a syntax error is reported as
 * file:line:column, a field error by its path (daemons[1].publish). */
#include <errno.h>
#include <jansson.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hub/hub_conf.h"

#define HUB_CONF_FILE_MAX (1u << 20) /* bytes */

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
	if (err && errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
		for (char *p = err; *p; p++) /* values quoted from the file stay on one line */
			if (*p == '\n' || *p == '\r')
				*p = ' ';
	}
	return -EINVAL;
}

void hub_conf_defaults(hub_conf *c)
{
	memset(c, 0, sizeof(*c));
	snprintf(c->publish, sizeof(c->publish), "%s", HUB_DEFAULT_PUBLISH);
	snprintf(c->control, sizeof(c->control), "%s", HUB_DEFAULT_CONTROL);
	c->poll_ms = 200;
	c->timeout_ms = 1000;
}

static int endpoint(const char *name, const char *path, const json_t *v, char *out, char *err,
		    size_t errlen)
{
	const char *s = json_string_value(v);
	if (!s)
		return fail(err, errlen, "%s: %s: expected an endpoint string", name, path);
	if (proto_config_endpoint_check(s) < 0)
		return fail(err, errlen, "%s: %s: endpoint \"%.80s\" must start with tcp://, ipc:// or "
			    "inproc:// followed by an address (< %d bytes)", name, path, s,
			    PROTO_ENDPOINT_MAX);
	memcpy(out, s, strlen(s) + 1);
	return 0;
}

static int name_ok(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= HUB_NAME_MAX)
		return 0;
	for (size_t i = 0; i < n; i++) {
		char ch = s[i];
		if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
		      ch == '_' || ch == '-' || ch == '.'))
			return 0;
	}
	return 1;
}

static int millis(const char *name, const char *key, const json_t *v, int *out, char *err,
		  size_t errlen)
{
	if (!json_is_integer(v) || json_integer_value(v) < 10 || json_integer_value(v) > 60000)
		return fail(err, errlen, "%s: %s: expected an integer 10..60000 (milliseconds)", name,
			    key);
	*out = (int)json_integer_value(v);
	return 0;
}

static int one_daemon(hub_conf *c, const char *name, size_t i, json_t *d, char *err, size_t errlen)
{
	hub_daemon_conf *dc = &c->daemons[c->n_daemons];
	memset(dc, 0, sizeof(*dc));
	char path[64];
	if (!json_is_object(d))
		return fail(err, errlen, "%s: daemons[%zu]: expected an object {\"name\",\"publish\","
			    "\"control\"}", name, i);
	const char *key;
	json_t *v;
	json_object_foreach(d, key, v) {
		if (strcmp(key, "name") == 0) {
			const char *s = json_string_value(v);
			if (!s || !name_ok(s))
				return fail(err, errlen, "%s: daemons[%zu].name: expected 1..%d letters, "
					    "digits, '_', '-' or '.'", name, i, HUB_NAME_MAX - 1);
			memcpy(dc->name, s, strlen(s) + 1);
		} else if (strcmp(key, "server_key") == 0) {
			const char *s = json_string_value(v);
			if (!s || !s[0] || strlen(s) >= PROTO_KEYPATH_MAX || strlen(s) != json_string_length(v))
				return fail(err, errlen, "%s: daemons[%zu].server_key: expected a key file "
					    "path (a non-empty string shorter than %d bytes)", name, i,
					    PROTO_KEYPATH_MAX);
			memcpy(dc->server_key, s, strlen(s) + 1);
		} else if (strcmp(key, "publish") == 0 || strcmp(key, "control") == 0) {
			snprintf(path, sizeof(path), "daemons[%zu].%s", i, key);
			if (endpoint(name, path, v, key[0] == 'p' ? dc->publish : dc->control, err,
				     errlen) < 0)
				return -EINVAL;
		} else {
			return fail(err, errlen, "%s: daemons[%zu]: unknown key \"%.60s\" (name, publish, "
				    "control, server_key)", name, i, key);
		}
	}
	if (!dc->publish[0] || !dc->control[0])
		return fail(err, errlen, "%s: daemons[%zu]: \"%s\" is missing (each daemon needs its "
			    "publish and control endpoints)", name, i, dc->publish[0] ? "control" : "publish");
	if (!dc->name[0])
		snprintf(dc->name, sizeof(dc->name), "d%zu", c->n_daemons + 1);
	c->n_daemons++;
	return 0;
}

/* "security" and "insecure" through mocapd's parser (proto/config_security.h): same keys, same
 * messages, on a scratch proto_config whose fields are copied over. */
static int security(hub_conf *c, const char *name, json_t *root, char *err, size_t errlen)
{
	json_t *sec = json_object_get(root, "security");
	if (sec && !json_is_object(sec))
		return fail(err, errlen, "%s: 'security' must be an object", name);
	const char *key;
	json_t *v;
	json_object_foreach(sec, key, v) {
		size_t k = 0;
		while (proto_config_security_keys[k] && strcmp(proto_config_security_keys[k], key) != 0)
			k++;
		if (!proto_config_security_keys[k])
			return fail(err, errlen, "%s: security: unknown key \"%.60s\" (server_key, clients, "
				    "upstream_key)", name, key);
	}
	proto_config *tmp = calloc(1, sizeof(*tmp));
	if (!tmp)
		return fail(err, errlen, "%s: out of memory", name);
	char m[200];
	int r = proto_config_security_apply(tmp, sec, json_object_get(root, "insecure"), m, sizeof(m));
	if (r < 0) {
		free(tmp);
		return fail(err, errlen, "%s: %s", name, m);
	}
	if (sec) {
		c->security = tmp->security;
		memcpy(c->server_key, tmp->server_key, sizeof(c->server_key));
		memcpy(c->clients, tmp->clients, sizeof(c->clients));
		memcpy(c->upstream_key, tmp->upstream_key, sizeof(c->upstream_key));
	}
	if (json_object_get(root, "insecure"))
		c->insecure = tmp->insecure;
	free(tmp);
	return 0;
}

static int apply(hub_conf *c, const char *name, json_t *root, char *err, size_t errlen)
{
	const char *key;
	json_t *v;
	json_object_foreach(root, key, v) {
		int r = 0;
		if (strcmp(key, "publish") == 0) {
			r = endpoint(name, key, v, c->publish, err, errlen);
		} else if (strcmp(key, "control") == 0) {
			r = endpoint(name, key, v, c->control, err, errlen);
		} else if (strcmp(key, "poll_ms") == 0) {
			r = millis(name, key, v, &c->poll_ms, err, errlen);
		} else if (strcmp(key, "timeout_ms") == 0) {
			r = millis(name, key, v, &c->timeout_ms, err, errlen);
		} else if (strcmp(key, "daemons") == 0) {
			if (!json_is_array(v) || json_array_size(v) == 0)
				return fail(err, errlen, "%s: daemons: expected a non-empty array of "
					    "{\"name\",\"publish\",\"control\"}", name);
			if (json_array_size(v) > HUB_DAEMONS_MAX)
				return fail(err, errlen, "%s: daemons: at most %d (got %zu)", name,
					    HUB_DAEMONS_MAX, json_array_size(v));
			c->n_daemons = 0;
			size_t i;
			json_t *d;
			json_array_foreach(v, i, d)
				if ((r = one_daemon(c, name, i, d, err, errlen)) < 0)
					return r;
		} else if (strcmp(key, "security") == 0 || strcmp(key, "insecure") == 0) {
			/* below, with mocapd's parser */
		} else {
			return fail(err, errlen, "%s: unknown key \"%.60s\" (publish, control, daemons, "
				    "poll_ms, timeout_ms, security, insecure)", name, key);
		}
		if (r < 0)
			return r;
	}
	if (security(c, name, root, err, errlen) < 0)
		return -EINVAL;
	if (c->timeout_ms < c->poll_ms / 10)
		return fail(err, errlen, "%s: timeout_ms: %d is below a tenth of poll_ms %d", name,
			    c->timeout_ms, c->poll_ms);
	return 0;
}

int hub_conf_load_text(hub_conf *c, const char *text, const char *name, char *err, size_t errlen)
{
	if (!name)
		name = "config";
	json_error_t je;
	json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &je);
	if (!root)
		return fail(err, errlen, "%s:%d:%d: %s", name, je.line, je.column, je.text);
	if (!json_is_object(root)) {
		json_decref(root);
		return fail(err, errlen, "%s: the top level must be a JSON object", name);
	}
	hub_conf *tmp = malloc(sizeof(*tmp));
	if (!tmp) {
		json_decref(root);
		snprintf(err, errlen, "%s: out of memory", name);
		return -ENOMEM;
	}
	*tmp = *c;
	int r = apply(tmp, name, root, err, errlen);
	json_decref(root);
	if (r == 0)
		*c = *tmp;
	free(tmp);
	return r;
}

int hub_conf_load_file(hub_conf *c, const char *path, char *err, size_t errlen)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		int e = errno;
		snprintf(err, errlen, "%s: %s", path, strerror(e));
		return -e;
	}
	char *buf = malloc(HUB_CONF_FILE_MAX + 1);
	if (!buf) {
		fclose(f);
		snprintf(err, errlen, "%s: out of memory", path);
		return -ENOMEM;
	}
	size_t n = fread(buf, 1, HUB_CONF_FILE_MAX + 1, f);
	int rerr = ferror(f) ? errno : 0;
	fclose(f);
	int r;
	if (rerr) {
		snprintf(err, errlen, "%s: %s", path, strerror(rerr));
		r = -rerr;
	} else if (n > HUB_CONF_FILE_MAX) {
		snprintf(err, errlen, "%s: larger than %u bytes", path, HUB_CONF_FILE_MAX);
		r = -EFBIG;
	} else if (memchr(buf, 0, n)) {
		snprintf(err, errlen, "%s: byte %zu: NUL byte in a JSON file",
			 path, (size_t)((char *)memchr(buf, 0, n) - buf));
		r = -EINVAL;
	} else {
		buf[n] = 0;
		r = hub_conf_load_text(c, buf, path, err, errlen);
	}
	free(buf);
	return r;
}

int hub_conf_add_daemon(hub_conf *c, const char *spec, char *err, size_t errlen)
{
	if (c->n_daemons >= HUB_DAEMONS_MAX) {
		fail(err, errlen, "--daemon: at most %d daemons in all", HUB_DAEMONS_MAX);
		return -E2BIG;
	}
	hub_daemon_conf *dc = &c->daemons[c->n_daemons];
	memset(dc, 0, sizeof(*dc));
	const char *eq = strchr(spec, '=');
	const char *comma, *scheme = strstr(spec, "://");
	/* NAME= only when '=' comes before the endpoints' "://" */
	if (eq && scheme && scheme > eq) {
		size_t n = (size_t)(eq - spec);
		if (n == 0 || n >= HUB_NAME_MAX)
			return fail(err, errlen, "--daemon: name of 1..%d characters before '='",
				    HUB_NAME_MAX - 1);
		memcpy(dc->name, spec, n);
		if (!name_ok(dc->name))
			return fail(err, errlen, "--daemon: name '%s': letters, digits, '_', '-' or '.'",
				    dc->name);
		spec = eq + 1;
	}
	comma = strchr(spec, ',');
	size_t np = comma ? (size_t)(comma - spec) : 0;
	if (!comma || np >= PROTO_ENDPOINT_MAX || strlen(comma + 1) >= PROTO_ENDPOINT_MAX)
		return fail(err, errlen, "--daemon: expected [NAME=]PUBLISH,CONTROL endpoints");
	memcpy(dc->publish, spec, np);
	memcpy(dc->control, comma + 1, strlen(comma + 1) + 1);
	if (proto_config_endpoint_check(dc->publish) < 0 || proto_config_endpoint_check(dc->control) < 0)
		return fail(err, errlen, "--daemon: '%s' and '%s' must be tcp://, ipc:// or inproc:// "
			    "endpoints", dc->publish, dc->control);
	if (!dc->name[0])
		snprintf(dc->name, sizeof(dc->name), "d%zu", c->n_daemons + 1);
	c->n_daemons++;
	return 0;
}

int hub_conf_check(const hub_conf *c, char *err, size_t errlen)
{
	if (c->n_daemons == 0)
		return fail(err, errlen, "no daemon to front: list them in the config's \"daemons\" or "
			    "give --daemon PUBLISH,CONTROL");
	for (size_t i = 0; i < c->n_daemons; i++)
		for (size_t j = 0; j < i; j++) {
			const hub_daemon_conf *a = &c->daemons[j], *b = &c->daemons[i];
			if (strcmp(a->name, b->name) == 0)
				return fail(err, errlen, "daemons[%zu].name: '%s' is also daemons[%zu]'s",
					    i, b->name, j);
			if (strcmp(a->publish, b->publish) == 0 || strcmp(a->control, b->control) == 0)
				return fail(err, errlen, "daemons[%zu] ('%s'): an endpoint of daemons[%zu] "
					    "('%s') again", i, b->name, j, a->name);
		}
	for (size_t i = 0; i < c->n_daemons; i++)
		if (strcmp(c->daemons[i].publish, c->publish) == 0 ||
		    strcmp(c->daemons[i].control, c->control) == 0)
			return fail(err, errlen, "daemons[%zu] ('%s'): the hub's own endpoint", i,
				    c->daemons[i].name);
	return 0;
}
