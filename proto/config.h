/* proto/config.h — the mocapd / mocap-clean configuration file (DESIGN.md section 4), parsed
 * strictly with jansson: every key optional, an unknown key, a wrong type or an out-of-range value
 * is an error naming the key's full path; JSON syntax errors name file:line:column.
 * Every key, type, default and range is listed in proto/PROTOCOL.md ("Config file").
 */
#ifndef MOCAP_PROTO_CONFIG_H
#define MOCAP_PROTO_CONFIG_H

#include <stdbool.h>
#include <stddef.h>

#include "dsp/engine.h"
#include "proto/config_security.h"
#include "proto/jsonw.h"

#define PROTO_ENDPOINT_MAX 256     /* bytes incl. NUL */
#define PROTO_INGEST_MAX 8         /* ingest endpoints (bound PULL sockets) */
#define PROTO_SUBSCRIBE_MAX 8      /* external PUB endpoints the daemon SUB-connects to */
#define PROTO_CONFIG_MARKERS_MAX 65536 /* entries under "markers" */
#define PROTO_CONFIG_FILE_MAX (16u << 20) /* bytes read by proto_config_load_file */

typedef struct proto_config {
	size_t n_ingest;                                   /* >= 1 */
	char ingest[PROTO_INGEST_MAX][PROTO_ENDPOINT_MAX]; /* default tcp://127.0.0.1:5570 */
	char publish[PROTO_ENDPOINT_MAX];                  /* default tcp://127.0.0.1:5571 */
	char control[PROTO_ENDPOINT_MAX];                  /* default tcp://127.0.0.1:5572 */
	size_t n_subscribe;                                /* default 0 */
	char subscribe[PROTO_SUBSCRIBE_MAX][PROTO_ENDPOINT_MAX];
	double idle_timeout_s;      /* a stream without input this long is ended; 0 = never (10) */
	size_t max_message_bytes;   /* ingest message size limit (1048576) */
	size_t max_streams;         /* concurrent streams (64) */
	size_t max_markers;         /* markers per stream (1024) */
	double max_marker_rate;     /* sum of markers x rate (Hz) over open streams (2e6) */
	size_t publish_hwm;         /* messages queued per subscriber, then dropped for it (100000) */
	/* Engine settings (filter, classes, sdft, settled, gaps, output). engine.overrides points
	 * into markers below and engine.n_overrides == n_markers: valid while this config lives and
	 * is not reloaded. */
	dsp_engine_config engine;
	size_t n_markers;                /* per-marker overrides from "markers" */
	dsp_marker_override *markers;    /* owned (proto_config_free) */
	/* "security" (proto/config_security.h): CURVE key files, paths as written */
	bool security;                          /* the object is present: CURVE on every socket */
	char server_key[PROTO_KEYPATH_MAX];     /* the daemon's key pair file */
	char clients[PROTO_KEYPATH_MAX];        /* allowed client keys: file or directory */
	char upstream_key[PROTO_KEYPATH_MAX];   /* "subscribe" upstreams' public key; "" = none */
	bool insecure;                          /* allow non-local endpoints without security */
} proto_config;

/* Fill every default (the engine part by dsp_engine_config_defaults). Owns nothing afterwards;
 * does not free a previous content (call proto_config_free first when reusing). */
void proto_config_defaults(proto_config *cfg);

/* Release owned storage (the marker overrides) and reset cfg to defaults. Accepts NULL. */
void proto_config_free(proto_config *cfg);

/* Deep copy src into dst (dst's previous content is freed; dst may not alias src).
 * 0 or -ENOMEM (dst unchanged then). */
int proto_config_copy(proto_config *dst, const proto_config *src);

/* Parse text (NUL-terminated; a NUL inside is an error; name is used in messages, e.g. the
 * file name) and apply it on top of cfg's current content (normally proto_config_defaults).
 * On success returns 0. On error cfg is unchanged, -EINVAL (bad content) or -ENOMEM is returned
 * and err (errlen bytes, may be NULL) holds one line such as
 *   "config.json: unknown key 'sdft.windw_s' (did you mean 'window_s'?)"
 *   "config.json:3:17: syntax error: ..." */
int proto_config_load_string(proto_config *cfg, const char *text, const char *name, char *err,
			     size_t errlen);

/* Read the file at path (at most PROTO_CONFIG_FILE_MAX bytes) and apply it as above (the path is
 * the name in messages). Also returns -errno of open/read ("path: No such file or directory"). */
int proto_config_load_file(proto_config *cfg, const char *path, char *err, size_t errlen);

/* Append the effective configuration as one JSON object with every key (the same layout as the
 * file, so the output loads back to the same config). 0 or the writer's error. */
int proto_config_dump(const proto_config *cfg, proto_jsonw *w);

/* Validate an endpoint string: "tcp://...", "ipc://..." or "inproc://..." with a non-empty
 * address, shorter than PROTO_ENDPOINT_MAX. 0 or -EINVAL. */
int proto_config_endpoint_check(const char *ep);

#endif
