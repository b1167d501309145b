/* proto/ctlreq.c — control requests: parse and validate (see ctlreq.h). */
#include "proto/ctlreq.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "dsp/classes.h"
#include "proto/decode.h"

static json_t *fail(json_t *req, char *err, size_t errlen, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

static json_t *fail(json_t *req, char *err, size_t errlen, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	proto_verrf(err, errlen, fmt, ap); /* one line: the text may quote what the client sent */
	va_end(ap);
	json_decref(req);
	return NULL;
}

static const struct {
	const char *name;
	proto_ctl_cmd cmd;
} cmds[] = {
	{ "status", PROTO_CTL_STATUS },   { "streams", PROTO_CTL_STREAMS },
	{ "config", PROTO_CTL_CONFIG },   { "reset", PROTO_CTL_RESET },
	{ "profile", PROTO_CTL_PROFILE }, { "suggest", PROTO_CTL_SUGGEST },
};

json_t *proto_ctl_request_parse(const char *data, size_t len, proto_ctl_req *r, char *err,
				size_t errlen)
{
	memset(r, 0, sizeof(*r));
	json_error_t je;
	json_t *req = json_loadb(data, len, JSON_REJECT_DUPLICATES, &je);
	if (!req)
		return fail(NULL, err, errlen, "request: not a JSON object: %s", je.text);
	if (!json_is_object(req))
		return fail(req, err, errlen, "request: not a JSON object");
	const char *cmd = json_string_value(json_object_get(req, "cmd"));
	if (!cmd)
		return fail(req, err, errlen, "cmd: missing or not a string");
	for (size_t i = 0; i < sizeof(cmds) / sizeof(cmds[0]) && !r->cmd; i++)
		if (strcmp(cmd, cmds[i].name) == 0)
			r->cmd = cmds[i].cmd;
	if (!r->cmd)
		return fail(req, err, errlen,
			    "cmd: unknown command '%.40s' (status, streams, config, reset, profile, suggest)",
			    cmd);
	if (r->cmd == PROTO_CTL_STATUS || r->cmd == PROTO_CTL_STREAMS)
		return req;
	json_t *js = json_object_get(req, "stream");
	if (r->cmd == PROTO_CTL_CONFIG && !js) {
		r->cmd = PROTO_CTL_CONFIG_ALL;
		return req;
	}
	if (!(r->stream = json_string_value(js)))
		return fail(req, err, errlen, "stream: missing");
	if (!proto_stream_name_ok(r->stream))
		return fail(req, err, errlen, "stream: '%.63s' is not a stream name (1..63 of A-Za-z0-9_-)",
			    r->stream);
	if (r->cmd != PROTO_CTL_CONFIG)
		return req;
	if (!(r->marker = json_string_value(json_object_get(req, "marker"))))
		return fail(req, err, errlen, "marker: missing");
	if (!proto_name_ok(r->marker, PROTO_STREAM_NAME_MAX))
		return fail(req, err, errlen, "marker: expected a name of 1..63 bytes without control characters");
	json_t *jc = json_object_get(req, "cutoff_hz");
	json_t *jk = json_object_get(req, "class");
	if (jc) {
		r->cutoff_hz = json_number_value(jc);
		if (!json_is_number(jc) || !(r->cutoff_hz > 0) || !isfinite(r->cutoff_hz))
			return fail(req, err, errlen, "cutoff_hz: must be a number > 0");
		r->has_cutoff = 1;
	}
	if (jk && !(r->cls = json_string_value(jk)))
		return fail(req, err, errlen, "class: must be a string");
	if (r->cls && !proto_name_ok(r->cls, DSP_CLASS_NAME_MAX))
		return fail(req, err, errlen, "class: expected a name of 1..%d bytes without control characters",
			    DSP_CLASS_NAME_MAX - 1);
	return req;
}
