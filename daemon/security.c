/* daemon/security.c — see security.h: mocapd's config and sockets over the shared net/curve.h
 * (the key files, ZAP handler and per-request role rule mocap-hub uses too), logging through
 * daemon_log.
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
	net_curve *nc;
	char upstream[PROTO_KEY_Z85_LEN + 1]; /* "" = plain upstreams */
};

static int check_one(const proto_config *cfg, const char *what, const char *ep)
{
	return net_curve_check_endpoint(what, ep, cfg->security, cfg->insecure, daemon_log);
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

int daemon_security_open(void *ctx, const proto_config *cfg, const char *config_path,
			 daemon_security **out)
{
	*out = NULL;
	if (!cfg->security)
		return 0;
	daemon_security *ds = calloc(1, sizeof(*ds));
	if (!ds) {
		daemon_log(LOG_ERR, "security: out of memory");
		return -1;
	}
	if (net_curve_open(ctx, cfg->server_key, cfg->clients, config_path, daemon_log, &ds->nc) < 0 ||
	    (cfg->upstream_key[0] &&
	     net_curve_load_public(ds->nc, cfg->upstream_key, config_path, ds->upstream) < 0)) {
		daemon_security_destroy(&ds);
		return -1;
	}
	*out = ds;
	return 0;
}

int daemon_security_reload(daemon_security *ds, const proto_config *cfg, const char *config_path)
{
	if (!ds || !cfg->security)
		return 0;
	return net_curve_reload(ds->nc, cfg->server_key, cfg->clients, config_path);
}

int daemon_security_server(daemon_security *ds, void *sock, const char *domain, const char *tee)
{
	return ds ? net_curve_server(ds->nc, sock, domain, tee) : 0;
}

void daemon_security_unwatch(daemon_security *ds)
{
	if (ds)
		net_curve_unwatch(ds->nc);
}

int daemon_security_upstream(daemon_security *ds, void *sock)
{
	return ds ? net_curve_client(ds->nc, sock, ds->upstream, "subscribe") : 0;
}

int daemon_security_start(daemon_security *ds)
{
	return ds ? net_curve_start(ds->nc) : 0;
}

int daemon_security_ctl_check(daemon_security *ds, zmq_msg_t *m, const json_t *req, char *err,
			      size_t errlen)
{
	return ds ? net_curve_ctl_check(ds->nc, m, req, err, errlen) : 0;
}

void daemon_security_stats(daemon_security *ds, proto_jsonw *w)
{
	if (!ds || w->len == 0 || w->data[w->len - 1] != '}')
		return;
	uint64_t c[ZAP_REASONS];
	net_curve_counts(ds->nc, c);
	w->len--;
	w->comma = true;
	proto_jsonw_key(w, "refused");
	proto_jsonw_obj_begin(w);
	for (int r = 0; r < ZAP_REASONS; r++)
		proto_jsonw_kv_u64(w, net_zap_reason_name((zap_reason)r), c[r]);
	proto_jsonw_obj_end(w);
	proto_jsonw_obj_end(w);
}

void daemon_security_counts(daemon_security *ds, uint64_t out[ZAP_REASONS])
{
	net_curve_counts(ds ? ds->nc : NULL, out);
}

void daemon_security_destroy(daemon_security **dsp)
{
	if (!dsp || !*dsp)
		return;
	net_curve_destroy(&(*dsp)->nc);
	free(*dsp);
	*dsp = NULL;
}
