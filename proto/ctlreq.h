/* proto/ctlreq.h — parsing and validation of one control request (REP socket, PROTOCOL.md
 * "Control"), apart from any daemon state: the JSON, the command, and the type and range of every
 * field the command reads. What needs the running daemon (does the stream exist, does the marker,
 * is the cut-off below half the rate) is checked where that state lives (daemon/server_ctl.c,
 * daemon/worker.c). Nothing is logged; every error is one line naming the field.
 */
#ifndef MOCAP_PROTO_CTLREQ_H
#define MOCAP_PROTO_CTLREQ_H

#include <jansson.h>
#include <stddef.h>

typedef enum proto_ctl_cmd {
	PROTO_CTL_STATUS = 1,
	PROTO_CTL_STREAMS,
	PROTO_CTL_CONFIG_ALL,   /* "config" without "stream": the effective config file */
	PROTO_CTL_CONFIG,       /* "config" of one marker: get, or set class and/or cutoff_hz */
	PROTO_CTL_RESET,
	PROTO_CTL_PROFILE,
	PROTO_CTL_SUGGEST,
} proto_ctl_cmd;

/* One parsed request. The strings point into the json_t the parse returned (valid while it is). */
typedef struct proto_ctl_req {
	proto_ctl_cmd cmd;
	const char *stream;     /* every per-stream command (CONFIG..SUGGEST); else NULL */
	const char *marker;     /* CONFIG; else NULL */
	const char *cls;        /* CONFIG with "class"; else NULL */
	int has_cutoff;         /* CONFIG with "cutoff_hz" */
	double cutoff_hz;       /* finite, > 0, when has_cutoff */
} proto_ctl_req;

/* Parse one request of len bytes (need not be NUL-terminated): a JSON object (duplicate keys
 * rejected) with "cmd" one of status, streams, config, reset, profile, suggest; "stream" a
 * stream name (proto_stream_name_ok) for every command but status, streams and the bare config;
 * for config of a marker, "marker" a name of 1..63 bytes, "class" one of 1..31 bytes (neither
 * with control characters, as the stream message and the config file allow) and "cutoff_hz" a
 * finite number > 0 when present (either may be left out: a get). The error is printable: a
 * control character it would quote is written '?'. Returns a new reference (caller json_decref's it) and fills *r, or
 * NULL with a one-line error in err (errlen bytes). */
json_t *proto_ctl_request_parse(const char *data, size_t len, proto_ctl_req *r, char *err,
				size_t errlen);

#endif
