/* tests/proto/test_keys.c — proto/keys.c and proto/endpoint.c: Z85 against vectors from pyzmq
 * (zmq.utils.z85.encode(bytes(range(32))) and of bytes 255..224), decode of every alphabet
 * character and rejection of outside characters and of groups above 2^32 - 1; key-pair and client
 * files (roles, comments, CRLF, file:line errors, the 0600 rule); the local-endpoint rule for the
 * forms the issue lists. Exact comparisons throughout.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "proto/endpoint.h"
#include "proto/keys.h"
#include "testutil.h"

static void test_z85(void)
{
	uint8_t b[32], back[32];
	char z[41];
	for (int i = 0; i < 32; i++)
		b[i] = (uint8_t)i;
	proto_key_z85_encode(b, z);
	CHECK(strcmp(z, "009c61o!#m2NH?C3>iWS5d]J*6CRx17-skh9337x") == 0, "encode 0..31: %s", z);
	CHECK(proto_key_z85_decode(z, back) == 0 && memcmp(b, back, 32) == 0, "decode 0..31");
	for (int i = 0; i < 32; i++)
		b[i] = (uint8_t)(255 - i);
	proto_key_z85_encode(b, z);
	CHECK(strcmp(z, "%nI#{}$*c-{XapL]yzCv[9YPf(*0-#>Jp)!<kP4Q") == 0, "encode 255..224: %s", z);
	CHECK(proto_key_z85_decode(z, back) == 0 && memcmp(b, back, 32) == 0, "decode 255..224");
	char bad[41];
	memcpy(bad, z, 41);
	bad[7] = '"';
	CHECK(proto_key_z85_decode(bad, back) == -EINVAL, "'\"' rejected");
	bad[7] = ' ';
	CHECK(proto_key_z85_decode(bad, back) == -EINVAL, "' ' rejected");
	/* "%nSc0" is 2^32 - 1, the largest group; "%nSc1" is 2^32 */
	memcpy(bad, z, 41);
	memcpy(bad, "%nSc1", 5);
	CHECK(proto_key_z85_decode(bad, back) == -EINVAL, "group 2^32 rejected");
	memcpy(bad, "#####", 5);
	CHECK(proto_key_z85_decode(bad, back) == -EINVAL, "group 85^5 - 1 rejected");
	memcpy(bad, "%nSc~", 5);
	CHECK(proto_key_z85_decode(bad, back) == -EINVAL, "'~' rejected");
	memcpy(bad, "%nSc0", 5);
	CHECK(proto_key_z85_decode(bad, back) == 0 && back[0] == 255 && back[3] == 255,
	      "group 2^32 - 1 accepted");
}

static char dir[256];

static const char *put(const char *name, const char *text, int mode)
{
	static char p[512];
	snprintf(p, sizeof(p), "%s/%s", dir, name);
	FILE *f = fopen(p, "w");
	fputs(text, f);
	fclose(f);
	chmod(p, (mode_t)mode);
	return p;
}

static void expect_err(int rc, const char *err, const char *want, const char *what)
{
	CHECK(rc < 0 && strstr(err, want) != NULL, "%s: rc %d err '%s' (want '%s')", what, rc, err, want);
}

static void test_files(void)
{
	const char *k1 = "009c61o!#m2NH?C3>iWS5d]J*6CRx17-skh9337x";
	const char *k2 = "%nI#{}$*c-{XapL]yzCv[9YPf(*0-#>Jp)!<kP4Q";
	char pub[41], sec[41], err[1200], text[512];
	snprintf(text, sizeof(text), "# pair\r\npublic %s\r\n\r\nsecret\t%s  # trailing\r\n", k1, k2);
	const char *p = put("pair.key", text, 0600);
	CHECK(proto_keypair_load(p, pub, sec, err, sizeof(err)) == 0 && strcmp(pub, k1) == 0 &&
		      strcmp(sec, k2) == 0, "pair file with CRLF and comments: %s", err);
	chmod(p, 0640);
	int rc = proto_keypair_load(p, pub, sec, err, sizeof(err));
	CHECK(rc == -EACCES && strstr(err, "mode 0640") && strstr(err, "chmod 600"), "0640 refused: %s", err);
	chmod(p, 0604);
	CHECK(proto_keypair_load(p, pub, sec, err, sizeof(err)) == -EACCES, "0604 refused");
	CHECK(proto_keypair_load(p, pub, NULL, err, sizeof(err)) == 0 && strcmp(pub, k1) == 0,
	      "the public part of a readable file is fine: %s", err);
	snprintf(text, sizeof(text), "public %s\npublic %s\n", k1, k2);
	expect_err(proto_keypair_load(put("two.pub", text, 0644), pub, NULL, err, sizeof(err)), err,
		   "two.pub:2: a second 'public' line", "second public line");
	expect_err(proto_keypair_load(put("none.pub", "# nothing\n", 0644), pub, NULL, err, sizeof(err)),
		   err, "no 'public KEY' line", "no public line");

	proto_keys ks = { 0, NULL };
	snprintf(text, sizeof(text), "# clients\nfeed %s capture PC\n  admin\t%s\n", k1, k2);
	CHECK(proto_keys_load(&ks, put("c.keys", text, 0644), err, sizeof(err)) == 0 && ks.n == 2,
	      "client file: %s", err);
	uint8_t b[32];
	proto_key_z85_decode(k2, b);
	const proto_key_entry *e = proto_keys_find(&ks, b);
	CHECK(e && e->role == PROTO_ROLE_ADMIN && strcmp(e->z85, k2) == 0, "find admin key");
	CHECK(ks.n == 2 && strcmp(ks.e[0].comment, "capture PC") == 0, "comment kept: '%s'",
	      ks.n ? ks.e[0].comment : "");
	snprintf(text, sizeof(text), "read %s\nwrite %s\n", k1, k2);
	rc = proto_keys_load(&ks, put("bad.keys", text, 0644), err, sizeof(err));
	expect_err(rc, err, "bad.keys:2: unknown role 'write' (feed, read, admin)", "unknown role");
	CHECK(ks.n == 2, "a failed load leaves the keys as they were (%zu)", ks.n);
	snprintf(text, sizeof(text), "read %sx\n", k1);
	expect_err(proto_keys_load(&ks, put("long.keys", text, 0644), err, sizeof(err)), err,
		   "long.keys:1: a key is 40 Z85 characters (got 41)", "key too long");
	proto_keys_free(&ks);
	proto_keys_free(&ks);
	CHECK(ks.n == 0 && ks.e == NULL, "free twice");
}

static void test_endpoints(void)
{
	static const char *local[] = { "tcp://127.0.0.1:5570", "tcp://127.9.8.7:1", "tcp://[::1]:5570",
				       "tcp://localhost:5570", "tcp://LocalHost:5570", "ipc:///tmp/x",
				       "inproc://x", "tcp://[::ffff:127.0.0.1]:5", "tcp://10.0.0.1;127.0.0.1:5570" };
	static const char *remote[] = { "tcp://*:5570", "tcp://0.0.0.0:5570", "tcp://[::]:5570",
					"tcp://192.168.1.10:5570", "tcp://eth0:5570", "tcp://lo:5570",
					"tcp://128.0.0.1:5570", "tcp://127.0.0.1;10.0.0.1:5570",
					"tcp://localhost.example.org:5570", "tcp://[::2]:5570", "tcp://127.0.0.1",
					"pgm://127.0.0.1;239.192.1.1:5555", "udp://127.0.0.1:5", "ipc://",
					"tcp://[::1:5570", "tcp://0177.0.0.1:5570", "tcp://127.1:5570" };
	for (size_t i = 0; i < sizeof(local) / sizeof(*local); i++)
		CHECK(proto_endpoint_is_local(local[i]) == 1, "%s is local", local[i]);
	for (size_t i = 0; i < sizeof(remote) / sizeof(*remote); i++)
		CHECK(proto_endpoint_is_local(remote[i]) == 0, "%s is not local", remote[i]);
}

/* A line longer than the 1024-byte limit (keys.c KEYS_LINE_MAX), in either kind of file and
 * wherever it is (a comment, the last line without a newline, a file of a clients directory), is
 * refused with its path:line; exactly 1024 bytes (CR LF not counted) is read. */
static void test_long_lines(void)
{
	const char *k1 = "009c61o!#m2NH?C3>iWS5d]J*6CRx17-skh9337x";
	const char *k2 = "%nI#{}$*c-{XapL]yzCv[9YPf(*0-#>Jp)!<kP4Q";
	char pub[41], sec[41], err[1200], pad[1100], text[2400];
	proto_keys ks = { 0, NULL };
	int pre = (int)strlen("read ") + 40 + 1; /* "read KEY " */
	memset(pad, 'y', sizeof(pad) - 1);
	pad[sizeof(pad) - 1] = 0;
	snprintf(text, sizeof(text), "# c\r\nread %s %.*s\r\n", k1, 1024 - pre, pad);
	CHECK(proto_keys_load(&ks, put("l1024.keys", text, 0644), err, sizeof(err)) == 0 && ks.n == 1 &&
		      strlen(ks.e[0].comment) == PROTO_KEYS_COMMENT_MAX - 1,
	      "a 1024-byte line with CR LF is read, its comment cut to %d: %s", PROTO_KEYS_COMMENT_MAX - 1,
	      err);
	snprintf(text, sizeof(text), "# c\nread %s %.*s\n", k2, 1025 - pre, pad);
	expect_err(proto_keys_load(&ks, put("l1025.keys", text, 0644), err, sizeof(err)), err,
		   "l1025.keys:2: line longer than 1024 bytes", "1025-byte client line");
	CHECK(ks.n == 1 && strcmp(ks.e[0].z85, k1) == 0, "... the keys loaded before are kept");
	snprintf(text, sizeof(text), "feed %s\nadmin %s %.*s", k2, k1, 1025 - pre, pad);
	expect_err(proto_keys_load(&ks, put("last.keys", text, 0644), err, sizeof(err)), err,
		   "last.keys:2: line longer than 1024 bytes", "over-long last line without a newline");
	snprintf(text, sizeof(text), "feed %s\n#%.1030s\n", k2, pad);
	expect_err(proto_keys_load(&ks, put("comment.keys", text, 0644), err, sizeof(err)), err,
		   "comment.keys:2: line longer than 1024 bytes", "over-long comment line");
	char kd[300], f1[400], f2[400];
	snprintf(kd, sizeof(kd), "%s/long.d", dir);
	mkdir(kd, 0755);
	snprintf(f1, sizeof(f1), "long.d/a.keys");
	snprintf(text, sizeof(text), "read %s\n", k1);
	put(f1, text, 0644);
	snprintf(f2, sizeof(f2), "long.d/b.keys");
	snprintf(text, sizeof(text), "\n\n%.1025s\n", pad);
	put(f2, text, 0644);
	expect_err(proto_keys_load(&ks, kd, err, sizeof(err)), err, "long.d/b.keys:3: line longer than 1024 bytes",
		   "over-long line in a clients directory's file");
	proto_keys_free(&ks);

	snprintf(text, sizeof(text), "public %s\n# %.1023s\nsecret %s\n", k1, pad, k2);
	expect_err(proto_keypair_load(put("long.key", text, 0600), pub, sec, err, sizeof(err)), err,
		   "long.key:2: line longer than 1024 bytes", "1025-byte line in a key pair file");
	snprintf(text, sizeof(text), "public %s\n# %.1022s\nsecret %s\n", k1, pad, k2);
	CHECK(proto_keypair_load(put("ok.key", text, 0600), pub, sec, err, sizeof(err)) == 0 &&
		      strcmp(pub, k1) == 0 && strcmp(sec, k2) == 0, "a 1024-byte comment line is fine: %s", err);
	snprintf(text, sizeof(text), "public %s %.1000s\n", k1, pad);
	expect_err(proto_keypair_load(put("long.pub", text, 0644), pub, NULL, err, sizeof(err)), err,
		   "long.pub:1: line longer than 1024 bytes", "over-long public line");
}

int main(void)
{
	if (test_tmpdir(dir, sizeof(dir), "keys") < 0)
		return 1;
	test_z85();
	test_files();
	test_long_lines();
	test_endpoints();
	return test_done("proto_keys");
}
