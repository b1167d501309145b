/* daemon/security.c — see security.h. Control roles: `read` may make every request that changes
 * nothing (status, streams, config get, profile, suggest); `config` with `cutoff_hz` or `class`
 * (config set) and `reset` need `admin`. A refused request is answered (a REP socket must answer
 * before it can read the next request), with "ok":false naming the role it needs.
 */
#include "daemon/security.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/log.h"
#include "proto/endpoint.h"
#include "proto/keys.h"

struct daemon_security {
	daemon_zap *zap;
	char pub[PROTO_KEY_Z85_LEN + 1], sec[PROTO_KEY_Z85_LEN + 1]; /* the daemon's pair */
	char upstream[PROTO_KEY_Z85_LEN + 1];                         /* "" = plain upstreams */
};

static int check_one(const proto_config *cfg, const char *what, const char *ep)
{
	if (proto_endpoint_is_local(ep) || cfg->security || cfg->insecure)
		return 0;
	daemon_log(LOG_ERR, "%s endpoint %s is not loopback or ipc: refusing to run it without "
		   "\"security\" (CURVE keys) in the config, or \"insecure\": true", what, ep);
	return -1;
}

int daemon_security_check(const proto_config *cfg)
{
	for (size_t i = 0; i < cfg->n_ingest; i++)
		if (check_one(cfg, "ingest", cfg->ingest[i]) < 0)
			return -1;
	if (check_one(cfg, "publish", cfg->publish) < 0 || check_one(cfg, "control", cfg->control) < 0)
		return -1;
	for (size_t i = 0; i < cfg->n_subscribe; i++) {
		if (check_one(cfg, "subscribe", cfg->subscribe[i]) < 0)
			return -1;
		if (cfg->security && !cfg->upstream_key[0] && !cfg->insecure &&
		    !proto_endpoint_is_local(cfg->subscribe[i])) {
			daemon_log(LOG_ERR, "subscribe endpoint %s is not loopback or ipc: set "
				   "security.upstream_key (its public key) or \"insecure\": true",
				   cfg->subscribe[i]);
			return -1;
		}
	}
	return 0;
}

/* A key path as the daemon reads it: absolute as is; relative against $CREDENTIALS_DIRECTORY
 * when set (systemd LoadCredential=), else against the config file's directory. */
static void resolve(const char *path, const char *config_path, char *out, size_t cap)
{
	const char *cred = getenv("CREDENTIALS_DIRECTORY");
	const char *slash = config_path ? strrchr(config_path, '/') : NULL;
	if (path[0] == '/')
		snprintf(out, cap, "%s", path);
	else if (cred && cred[0])
		snprintf(out, cap, "%s/%s", cred, path);
	else if (slash)
		snprintf(out, cap, "%.*s/%s", (int)(slash - config_path), config_path, path);
	else
		snprintf(out, cap, "%s", path);
}

int daemon_security_open(void *ctx, const proto_config *cfg, const char *config_path,
			 daemon_security **out)
{
	*out = NULL;
	if (!cfg->security)
		return 0;
	if (!zmq_has("curve")) {
		daemon_log(LOG_ERR, "security: this libzmq has no CURVE support (zmq_has(\"curve\") is 0)");
		return -1;
	}
	daemon_security *ds = calloc(1, sizeof(*ds));
	proto_keys keys = { 0, NULL };
	char path[PROTO_KEYPATH_MAX + 4200], err[1200];
	if (!ds) {
		daemon_log(LOG_ERR, "security: out of memory");
		return -1;
	}
	resolve(cfg->server_key, config_path, path, sizeof(path));
	if (proto_keypair_load(path, ds->pub, ds->sec, err, sizeof(err)) < 0)
		goto fail;
	resolve(cfg->clients, config_path, path, sizeof(path));
	if (proto_keys_load(&keys, path, err, sizeof(err)) < 0)
		goto fail;
	if (cfg->upstream_key[0]) {
		resolve(cfg->upstream_key, config_path, path, sizeof(path));
		if (proto_keypair_load(path, ds->upstream, NULL, err, sizeof(err)) < 0)
			goto fail;
	}
	size_t n = keys.n;
	if (!(ds->zap = daemon_zap_create(ctx, &keys))) {
		daemon_security_destroy(&ds);
		return -1;
	}
	daemon_log(LOG_NOTICE, "security: CURVE on every socket, server key %.8s..., %zu client key(s)",
		   ds->pub, n);
	*out = ds;
	return 0;
fail:
	daemon_log(LOG_ERR, "security: %s", err);
	proto_keys_free(&keys);
	daemon_security_destroy(&ds);
	return -1;
}

int daemon_security_server(daemon_security *ds, void *sock, const char *domain)
{
	if (!ds)
		return 0;
	int one = 1;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVER, &one, sizeof(one)) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, ds->sec, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_ZAP_DOMAIN, domain, strlen(domain)) < 0) {
		daemon_log(LOG_ERR, "security: %s socket: %s", domain, zmq_strerror(zmq_errno()));
		return -1;
	}
	return daemon_zap_watch(ds->zap, sock, domain);
}

int daemon_security_upstream(daemon_security *ds, void *sock)
{
	if (!ds || !ds->upstream[0])
		return 0;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVERKEY, ds->upstream, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_PUBLICKEY, ds->pub, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, ds->sec, PROTO_KEY_Z85_LEN) < 0) {
		daemon_log(LOG_ERR, "security: subscribe socket: %s", zmq_strerror(zmq_errno()));
		return -1;
	}
	return 0;
}

int daemon_security_start(daemon_security *ds)
{
	return ds ? daemon_zap_start(ds->zap) : 0;
}

int daemon_security_ctl_check(daemon_security *ds, zmq_msg_t *m, const json_t *req, char *err,
			      size_t errlen)
{
	if (!ds)
		return 0;
	const char *role = zmq_msg_gets(m, "User-Id");
	const char *cmd = json_string_value(json_object_get(req, "cmd"));
	if (!cmd || (role && strcmp(role, "admin") == 0))
		return 0;
	int writes = strcmp(cmd, "reset") == 0 ||
		     (strcmp(cmd, "config") == 0 &&
		      (json_object_get(req, "cutoff_hz") || json_object_get(req, "class")));
	if (!writes)
		return 0;
	const char *what = strcmp(cmd, "reset") == 0 ? "reset" : "config set";
	snprintf(err, errlen, "cmd: '%s' needs the admin role (this key has the %s role)", what,
		 role ? role : "no");
	const char *peer = zmq_msg_gets(m, "Peer-Address"), *key = zmq_msg_gets(m, "X-Key");
	char d[64];
	snprintf(d, sizeof(d), "'%s' needs the admin role", what);
	daemon_zap_refuse(ds->zap, ZAP_REQUEST_ROLE, "control", peer ? peer : "", key ? key : "", d);
	return -EPERM;
}

void daemon_security_stats(daemon_security *ds, proto_jsonw *w)
{
	if (!ds || w->len == 0 || w->data[w->len - 1] != '}')
		return;
	uint64_t c[ZAP_REASONS];
	daemon_zap_counts(ds->zap, c);
	w->len--;
	w->comma = true;
	proto_jsonw_key(w, "refused");
	proto_jsonw_obj_begin(w);
	for (int r = 0; r < ZAP_REASONS; r++)
		proto_jsonw_kv_u64(w, daemon_zap_reason_name((zap_reason)r), c[r]);
	proto_jsonw_obj_end(w);
	proto_jsonw_obj_end(w);
}

void daemon_security_counts(daemon_security *ds, uint64_t out[ZAP_REASONS])
{
	daemon_zap_counts(ds ? ds->zap : NULL, out);
}

void daemon_security_destroy(daemon_security **dsp)
{
	daemon_security *ds = dsp ? *dsp : NULL;
	if (!ds)
		return;
	daemon_zap_destroy(&ds->zap);
	memset(ds->sec, 0, sizeof(ds->sec));
	free(ds);
	*dsp = NULL;
}
