/* proto/keys.h — CURVE key files of mocapd (PROTOCOL.md "Security"): Z85 text (ZeroMQ RFC 32, the
 * form zmq_curve_keypair writes), read line by line with every error as "path:line: ...".
 *   key pair file:   "public <40 Z85>" and "secret <40 Z85>" lines (mocap-ctl keygen writes it,
 *                    mode 0600; the public part alone, "<name>.pub", is what peers are given)
 *   allowed clients: "<role> <40 Z85> [comment]" lines, role feed | read | admin; a file, or a
 *                    directory whose every regular file not starting with '.' is such a file.
 * '#' starts a comment line; blank lines are skipped. Nothing here logs; only files are read.
 */
#ifndef MOCAP_PROTO_KEYS_H
#define MOCAP_PROTO_KEYS_H

#include <stddef.h>
#include <stdint.h>

#define PROTO_KEY_Z85_LEN 40        /* characters of a Z85 CURVE key */
#define PROTO_KEY_BYTES 32          /* bytes of a CURVE key */
#define PROTO_KEYS_MAX 4096         /* allowed client keys, over all files */
#define PROTO_KEYS_FILE_MAX (1u << 20) /* bytes of one key file */
#define PROTO_KEYS_COMMENT_MAX 64   /* bytes kept of a client line's comment, incl. NUL */

/* Roles (PROTOCOL.md "Security"): feed = ingest; read = publish + read-only control requests;
 * admin = everything. */
typedef enum proto_role {
	PROTO_ROLE_NONE = 0,
	PROTO_ROLE_FEED,
	PROTO_ROLE_READ,
	PROTO_ROLE_ADMIN,
} proto_role;

typedef struct proto_key_entry {
	char z85[PROTO_KEY_Z85_LEN + 1];   /* the public key as written */
	uint8_t key[PROTO_KEY_BYTES];      /* decoded */
	proto_role role;
	char comment[PROTO_KEYS_COMMENT_MAX]; /* the rest of the line, cut; "" if none */
} proto_key_entry;

typedef struct proto_keys {
	size_t n;
	proto_key_entry *e; /* owned (proto_keys_free) */
} proto_keys;

/* "feed", "read", "admin" ("none" for PROTO_ROLE_NONE); proto_role_parse: the role of a name, or
 * PROTO_ROLE_NONE. */
const char *proto_role_name(proto_role r);
proto_role proto_role_parse(const char *s);

/* Decode exactly PROTO_KEY_Z85_LEN characters of Z85 (s need not be NUL-terminated beyond them)
 * into out. 0, or -EINVAL for a character outside the Z85 alphabet or a group above 2^32 - 1. */
int proto_key_z85_decode(const char *s, uint8_t out[PROTO_KEY_BYTES]);

/* Encode PROTO_KEY_BYTES bytes as Z85 into out[PROTO_KEY_Z85_LEN + 1] (NUL-terminated). */
void proto_key_z85_encode(const uint8_t in[PROTO_KEY_BYTES], char out[PROTO_KEY_Z85_LEN + 1]);

/* Read a key pair file. pub[41] gets the "public" line's key ("" when the file has none);
 * sec (may be NULL: not wanted) gets the "secret" line's key. With sec non-NULL the file must
 * have both lines and must not be accessible by group or others (mode & 077 == 0: -EACCES with
 * "path: mode 0644 lets group or others read it; chmod 600 path"); with sec NULL the file must
 * have a public line (a secret line in it is ignored). 0, or negative errno with one line in err. */
int proto_keypair_load(const char *path, char pub[PROTO_KEY_Z85_LEN + 1],
		       char sec[PROTO_KEY_Z85_LEN + 1], char *err, size_t errlen);

/* Load the allowed client keys from a file or a directory (see above) into ks (previous content
 * freed on success; ks unchanged on error). A key listed twice is an error naming both places.
 * 0, or negative errno with one line ("clients.keys:3: unknown role 'reader' (feed, read,
 * admin)") in err. */
int proto_keys_load(proto_keys *ks, const char *path, char *err, size_t errlen);

/* The entry of a decoded public key, or NULL. */
const proto_key_entry *proto_keys_find(const proto_keys *ks, const uint8_t key[PROTO_KEY_BYTES]);

/* Free ks's entries (ks itself is the caller's) and zero it. Accepts NULL. */
void proto_keys_free(proto_keys *ks);

#endif
