/* proto/config_security.c — see config_security.h. */
#include "proto/config_security.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "proto/config.h"

const char *const proto_config_security_keys[] = { "server_key", "clients", "upstream_key", NULL };

static int path_value(const json_t *sec, const char *key, int required, char *out, char *msg,
		      size_t msglen)
{
	const json_t *v = json_object_get(sec, key);
	if (!v) {
		if (!required)
			return 0;
		snprintf(msg, msglen, "'security.%s' is missing (a key file path)", key);
		return -EINVAL;
	}
	const char *s = json_is_string(v) ? json_string_value(v) : NULL;
	size_t n = s ? strlen(s) : 0;
	if (!s || n == 0 || n >= PROTO_KEYPATH_MAX || n != json_string_length(v)) {
		snprintf(msg, msglen, "'security.%s' must be a non-empty string shorter than %d bytes",
			 key, PROTO_KEYPATH_MAX);
		return -EINVAL;
	}
	memcpy(out, s, n + 1);
	return 0;
}

int proto_config_security_apply(struct proto_config *cfg, const json_t *sec, const json_t *ins,
				char *msg, size_t msglen)
{
	if (ins && !json_is_boolean(ins)) {
		snprintf(msg, msglen, "'insecure' must be a boolean");
		return -EINVAL;
	}
	char server_key[PROTO_KEYPATH_MAX] = "", clients[PROTO_KEYPATH_MAX] = "",
	     upstream[PROTO_KEYPATH_MAX] = "";
	if (sec && (path_value(sec, "server_key", 1, server_key, msg, msglen) < 0 ||
		    path_value(sec, "clients", 1, clients, msg, msglen) < 0 ||
		    path_value(sec, "upstream_key", 0, upstream, msg, msglen) < 0))
		return -EINVAL;
	if (ins)
		cfg->insecure = json_is_true(ins);
	if (sec) {
		cfg->security = true;
		memcpy(cfg->server_key, server_key, sizeof(server_key));
		memcpy(cfg->clients, clients, sizeof(clients));
		memcpy(cfg->upstream_key, upstream, sizeof(upstream));
	}
	return 0;
}

int proto_config_security_dump(const struct proto_config *cfg, proto_jsonw *w)
{
	if (cfg->security) {
		proto_jsonw_key(w, "security");
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_str(w, "server_key", cfg->server_key);
		proto_jsonw_kv_str(w, "clients", cfg->clients);
		if (cfg->upstream_key[0])
			proto_jsonw_kv_str(w, "upstream_key", cfg->upstream_key);
		proto_jsonw_obj_end(w);
	}
	return proto_jsonw_kv_bool(w, "insecure", cfg->insecure);
}
