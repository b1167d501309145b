/* hub/hub_sec.c — see hub_sec.h. */
#include "hub/hub_sec.h"

#include <stdio.h>
#include <string.h>

#include "hub/hub_log.h"
#include "proto/endpoint.h"

int hub_sec_check(const hub_conf *c)
{
	int sec = c->security, ins = c->insecure;
	if (net_curve_check_endpoint("publish", c->publish, sec, ins, hub_log) < 0 ||
	    net_curve_check_endpoint("control", c->control, sec, ins, hub_log) < 0)
		return -1;
	for (size_t i = 0; i < c->n_daemons; i++) {
		const hub_daemon_conf *d = &c->daemons[i];
		char what[HUB_NAME_MAX + 32];
		snprintf(what, sizeof(what), "daemon '%s' publish", d->name);
		if (net_curve_check_endpoint(what, d->publish, sec, ins, hub_log) < 0)
			return -1;
		snprintf(what, sizeof(what), "daemon '%s' control", d->name);
		if (net_curve_check_endpoint(what, d->control, sec, ins, hub_log) < 0)
			return -1;
		if (d->server_key[0] && !sec) {
			hub_log(LOG_ERR, "daemons[%zu].server_key: needs \"security\" (the hub's key pair "
				"is its CURVE client key towards the daemons)", i);
			return -1;
		}
		if (sec && !ins && !d->server_key[0] && !c->upstream_key[0] &&
		    !(proto_endpoint_is_local(d->publish) && proto_endpoint_is_local(d->control))) {
			hub_log(LOG_ERR, "daemon '%s' (%s) is not loopback or ipc: set daemons[%zu]."
				"server_key or security.upstream_key (its public key) or \"insecure\": true",
				d->name, d->control, i);
			return -1;
		}
	}
	return 0;
}

int hub_sec_open(void *ctx, const hub_conf *c, const char *config_path, hub_sec *s)
{
	memset(s, 0, sizeof(*s));
	if (!c->security)
		return 0;
	if (net_curve_open(ctx, c->server_key, c->clients, config_path, hub_log, &s->nc) < 0)
		return -1;
	for (size_t i = 0; i < c->n_daemons; i++) {
		const char *k = c->daemons[i].server_key[0] ? c->daemons[i].server_key : c->upstream_key;
		if (k[0] && net_curve_load_public(s->nc, k, config_path, s->daemon_key[i]) < 0)
			return -1;
	}
	return 0;
}
