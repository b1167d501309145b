/* hub/hub_conf.h — mocap-hub's config file (JSON, like mocapd.conf; doc/mocap-hub.8.scd): the
 * hub's own publish and control endpoints, the daemons it fronts (each a publish and a control
 * endpoint, any host) and the poll period and timeout of its liveness checks. */
#ifndef MOCAP_HUB_CONF_H
#define MOCAP_HUB_CONF_H

#include <stdbool.h>
#include <stddef.h>

#include "proto/config.h"

#define HUB_DAEMONS_MAX 64        /* daemons one hub fronts */
#define HUB_NAME_MAX 64           /* a daemon's name, bytes with the NUL */
#define HUB_DEFAULT_PUBLISH "tcp://127.0.0.1:5581"
#define HUB_DEFAULT_CONTROL "tcp://127.0.0.1:5582"

typedef struct hub_daemon_conf {
	char name[HUB_NAME_MAX];              /* unique; shown in events, status, streams */
	char publish[PROTO_ENDPOINT_MAX];     /* the daemon's XPUB (the hub connects) */
	char control[PROTO_ENDPOINT_MAX];     /* the daemon's REP (the hub connects) */
	char server_key[PROTO_KEYPATH_MAX];   /* the daemon's public key file; "" = security.upstream_key */
} hub_daemon_conf;

typedef struct hub_conf {
	char publish[PROTO_ENDPOINT_MAX];     /* the hub's XPUB (binds) */
	char control[PROTO_ENDPOINT_MAX];     /* the hub's REP (binds) */
	hub_daemon_conf daemons[HUB_DAEMONS_MAX];
	size_t n_daemons;
	int poll_ms;                          /* each daemon's `streams`+`status` every poll_ms */
	int timeout_ms;                       /* no reply within it: the daemon is down */
	/* "security" and "insecure" as in mocapd.conf (proto/config_security.h, same parser): the
	 * hub's key pair (its XPUB and REP are CURVE servers; it is also the hub's CURVE client key
	 * towards the daemons), the allowed client keys with roles, and upstream_key: the daemons'
	 * public key for those without their own daemons[].server_key. Paths as written. */
	bool security;
	char server_key[PROTO_KEYPATH_MAX];
	char clients[PROTO_KEYPATH_MAX];
	char upstream_key[PROTO_KEYPATH_MAX];
	bool insecure;
} hub_conf;

/* Defaults: the endpoints above, no daemon, poll_ms 200, timeout_ms 1000. */
void hub_conf_defaults(hub_conf *c);

/* Load text (name for messages) over c: keys publish, control, daemons (array of
 * {"name","publish","control","server_key"}; name optional, default "d<index+1>"), poll_ms
 * (10..60000), timeout_ms (10..60000), security, insecure (as mocapd.conf's). 0, or -EINVAL/-ENOMEM with one line in err ("name:line:col: ..." for
 * JSON syntax, "name: daemons[1].publish: ..." for a field); c is unchanged on error. */
int hub_conf_load_text(hub_conf *c, const char *text, const char *name, char *err, size_t errlen);

/* Read path (at most PROTO_CONFIG_FILE_MAX bytes) and hub_conf_load_text it. */
int hub_conf_load_file(hub_conf *c, const char *path, char *err, size_t errlen);

/* Append one daemon from the command line (--daemon PUB,CTL or NAME=PUB,CTL). 0 or -EINVAL /
 * -E2BIG with err. */
int hub_conf_add_daemon(hub_conf *c, const char *spec, char *err, size_t errlen);

/* 0 when c can run: at least one daemon, unique names and endpoints. Else -EINVAL with err. */
int hub_conf_check(const hub_conf *c, char *err, size_t errlen);

#endif
