/* net/curve.c — see curve.h. A refused control request is answered by the caller (a REP socket
 * must answer before it can read the next request), with "ok":false naming the role it needs.
 */
#include "net/curve.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <syslog.h>

#include "proto/config_security.h"
#include "proto/endpoint.h"

struct net_curve {
	net_zap *zap;
	net_log_fn log;
	char pub[PROTO_KEY_Z85_LEN + 1], sec[PROTO_KEY_Z85_LEN + 1]; /* the server's pair */
};

int net_curve_check_endpoint(const char *what, const char *ep, int secure, int insecure,
			     net_log_fn log)
{
	if (proto_endpoint_is_local(ep) || secure || insecure)
		return 0;
	log(LOG_ERR, "%s endpoint %s is not loopback or ipc: refusing to run it without "
	    "\"security\" (CURVE keys) in the config, or \"insecure\": true", what, ep);
	return -1;
}

void net_curve_resolve(const char *path, const char *config_path, char *out, size_t cap)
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

int net_curve_open(void *ctx, const char *server_key, const char *clients, const char *config_path,
		   net_log_fn log, net_curve **out)
{
	*out = NULL;
	if (!zmq_has("curve")) {
		log(LOG_ERR, "security: this libzmq has no CURVE support (zmq_has(\"curve\") is 0)");
		return -1;
	}
	net_curve *c = calloc(1, sizeof(*c));
	proto_keys keys = { 0, NULL };
	char path[PROTO_KEYPATH_MAX + 4200], err[1200];
	if (!c) {
		log(LOG_ERR, "security: out of memory");
		return -1;
	}
	c->log = log;
	net_curve_resolve(server_key, config_path, path, sizeof(path));
	if (proto_keypair_load(path, c->pub, c->sec, err, sizeof(err)) < 0)
		goto fail;
	net_curve_resolve(clients, config_path, path, sizeof(path));
	if (proto_keys_load(&keys, path, err, sizeof(err)) < 0)
		goto fail;
	size_t n = keys.n;
	if (!(c->zap = net_zap_create(ctx, &keys, log))) {
		net_curve_destroy(&c);
		return -1;
	}
	log(LOG_NOTICE, "security: CURVE on every socket, server key %.8s..., %zu client key(s)",
	    c->pub, n);
	*out = c;
	return 0;
fail:
	log(LOG_ERR, "security: %s", err);
	proto_keys_free(&keys);
	net_curve_destroy(&c);
	return -1;
}

int net_curve_reload(net_curve *c, const char *server_key, const char *clients,
		     const char *config_path)
{
	if (!c)
		return 0;
	char path[PROTO_KEYPATH_MAX + 4200], err[1200], pub[PROTO_KEY_Z85_LEN + 1];
	net_curve_resolve(server_key, config_path, path, sizeof(path));
	if (proto_keypair_load(path, pub, NULL, err, sizeof(err)) < 0)
		c->log(LOG_WARNING, "security: SIGHUP: %s; the key pair read at start stays", err);
	else if (strcmp(pub, c->pub) != 0)
		c->log(LOG_WARNING, "security: SIGHUP: the server key pair in %s changed (public %.8s..., "
		       "running %.8s...): a new pair needs a restart; the pair read at start stays",
		       path, pub, c->pub);
	proto_keys keys = { 0, NULL };
	net_curve_resolve(clients, config_path, path, sizeof(path));
	if (proto_keys_load(&keys, path, err, sizeof(err)) < 0) {
		c->log(LOG_ERR, "security: SIGHUP: %s; keeping the client list read before", err);
		return -1;
	}
	size_t n = keys.n, was = net_zap_set_keys(c->zap, &keys);
	c->log(LOG_NOTICE, "security: SIGHUP: client list %s reloaded: %zu client key(s), was %zu; "
	       "connections already made keep their role until they close", path, n, was);
	return 0;
}

int net_curve_load_public(const net_curve *c, const char *path, const char *config_path,
			  char z85[PROTO_KEY_Z85_LEN + 1])
{
	char full[PROTO_KEYPATH_MAX + 4200], err[1200];
	net_curve_resolve(path, config_path, full, sizeof(full));
	if (proto_keypair_load(full, z85, NULL, err, sizeof(err)) < 0) {
		c->log(LOG_ERR, "security: %s", err);
		return -1;
	}
	return 0;
}

const char *net_curve_public(const net_curve *c)
{
	return c->pub;
}

int net_curve_server(net_curve *c, void *sock, const char *domain, const char *tee)
{
	if (!c)
		return 0;
	int one = 1;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVER, &one, sizeof(one)) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, c->sec, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_ZAP_DOMAIN, domain, strlen(domain)) < 0) {
		c->log(LOG_ERR, "security: %s socket: %s", domain, zmq_strerror(zmq_errno()));
		return -1;
	}
	return net_zap_watch(c->zap, sock, domain, tee);
}

void net_curve_unwatch(net_curve *c)
{
	net_zap_unwatch(c ? c->zap : NULL);
}

int net_curve_client(const net_curve *c, void *sock, const char *server_pub, const char *what)
{
	if (!c || !server_pub || !server_pub[0])
		return 0;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVERKEY, server_pub, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_PUBLICKEY, c->pub, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, c->sec, PROTO_KEY_Z85_LEN) < 0) {
		c->log(LOG_ERR, "security: %s socket: %s", what, zmq_strerror(zmq_errno()));
		return -1;
	}
	return 0;
}

int net_curve_start(net_curve *c)
{
	return c ? net_zap_start(c->zap) : 0;
}

int net_curve_ctl_check(net_curve *c, zmq_msg_t *m, const json_t *req, char *err, size_t errlen)
{
	if (!c)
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
	net_zap_refuse(c->zap, ZAP_REQUEST_ROLE, "control", peer ? peer : "", key ? key : "", d);
	return -EPERM;
}

void net_curve_counts(net_curve *c, uint64_t out[ZAP_REASONS])
{
	net_zap_counts(c ? c->zap : NULL, out);
}

void net_curve_destroy(net_curve **cp)
{
	net_curve *c = cp ? *cp : NULL;
	if (!c)
		return;
	net_zap_destroy(&c->zap);
	memset(c->sec, 0, sizeof(c->sec));
	free(c);
	*cp = NULL;
}
