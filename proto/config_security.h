/* proto/config_security.h — the config file's "security" object and "insecure" flag
 * (PROTOCOL.md "Security"): paths of the CURVE key files, kept as written (the daemon resolves
 * relative ones, see daemon/security.h). Called by proto/config.c, which owns the file's other
 * keys and has already checked the object's key names. */
#ifndef MOCAP_PROTO_CONFIG_SECURITY_H
#define MOCAP_PROTO_CONFIG_SECURITY_H

#include <jansson.h>
#include <stddef.h>

#include "proto/jsonw.h"

#define PROTO_KEYPATH_MAX 1024 /* bytes of a key file path incl. NUL */

struct proto_config;

/* The keys "security" may hold (NULL-terminated), for the caller's unknown-key check. */
extern const char *const proto_config_security_keys[];

/* Apply "security" (sec: the object, or NULL when absent) and "insecure" (ins: the value, or
 * NULL) to cfg. 0, or -EINVAL with one line naming the key in msg ("'security.server_key' must
 * be a non-empty string shorter than 1024 bytes"), cfg unchanged then. */
int proto_config_security_apply(struct proto_config *cfg, const json_t *sec, const json_t *ins,
				char *msg, size_t msglen);

/* Append "security" (only when set) and "insecure" to an open object of w. 0 or w's error. */
int proto_config_security_dump(const struct proto_config *cfg, proto_jsonw *w);

#endif
