/* client/common/cli_curve.c — see cli_curve.h. Key files are read by proto/keys.c, so clients and
 * daemon accept exactly the same format. */
#include "client/common/cli_curve.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include "proto/keys.h"

static const char *server_key_path, *key_path;
static char server_pub[PROTO_KEY_Z85_LEN + 1], my_pub[PROTO_KEY_Z85_LEN + 1],
	my_sec[PROTO_KEY_Z85_LEN + 1];
static int loaded;

void cli_curve_option(int opt, const char *path)
{
	if (opt == CLI_OPT_SERVER_KEY)
		server_key_path = path;
	else if (opt == CLI_OPT_KEY)
		key_path = path;
}

int cli_curve_load(const char *prog)
{
	char err[1200];
	if (!server_key_path && !key_path)
		return 0;
	if (!server_key_path || !key_path) {
		fprintf(stderr, "%s: %s needs %s too (try --help)\n", prog,
			server_key_path ? "--server-key" : "--key", server_key_path ? "--key" : "--server-key");
		return 2;
	}
	if (!zmq_has("curve")) {
		fprintf(stderr, "%s: this libzmq has no CURVE support\n", prog);
		return 1;
	}
	if (proto_keypair_load(server_key_path, server_pub, NULL, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: --server-key: %s\n", prog, err);
		return 1;
	}
	if (proto_keypair_load(key_path, my_pub, my_sec, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: --key: %s\n", prog, err);
		return 1;
	}
	loaded = 1;
	return 0;
}

int cli_curve_on(void)
{
	return loaded;
}

int cli_curve_apply(const char *prog, void *sock)
{
	if (!loaded)
		return 0;
	if (zmq_setsockopt(sock, ZMQ_CURVE_SERVERKEY, server_pub, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_PUBLICKEY, my_pub, PROTO_KEY_Z85_LEN) < 0 ||
	    zmq_setsockopt(sock, ZMQ_CURVE_SECRETKEY, my_sec, PROTO_KEY_Z85_LEN) < 0) {
		fprintf(stderr, "%s: CURVE keys: %s\n", prog, zmq_strerror(zmq_errno()));
		return -1;
	}
	return 0;
}

static int write_new(const char *prog, const char *path, int mode, const char *text)
{
	int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
	if (fd < 0) {
		fprintf(stderr, "%s: keygen: %s: %s%s\n", prog, path, strerror(errno),
			errno == EEXIST ? " (not overwritten)" : "");
		return -1;
	}
	size_t n = strlen(text);
	int ok = fchmod(fd, (mode_t)mode) == 0 && write(fd, text, n) == (ssize_t)n && fsync(fd) == 0;
	int e = errno;
	if (close(fd) < 0 && ok) {
		ok = 0;
		e = errno;
	}
	if (!ok) {
		fprintf(stderr, "%s: keygen: %s: %s\n", prog, path, strerror(e));
		unlink(path);
		return -1;
	}
	return 0;
}

int cli_curve_keygen(const char *prog, const char *out)
{
	char pub[PROTO_KEY_Z85_LEN + 1], sec[PROTO_KEY_Z85_LEN + 1], pubpath[4200], text[256];
	if (!zmq_has("curve") || zmq_curve_keypair(pub, sec) < 0) {
		fprintf(stderr, "%s: keygen: this libzmq cannot make CURVE keys\n", prog);
		return 1;
	}
	if (snprintf(pubpath, sizeof(pubpath), "%s.pub", out) >= (int)sizeof(pubpath)) {
		fprintf(stderr, "%s: keygen: %s: path too long\n", prog, out);
		return 1;
	}
	if (access(pubpath, F_OK) == 0) {
		fprintf(stderr, "%s: keygen: %s: exists (not overwritten)\n", prog, pubpath);
		return 1;
	}
	snprintf(text, sizeof(text),
		 "# mocapd CURVE key pair (Z85); keep this file secret (mode 0600)\npublic %s\nsecret %s\n",
		 pub, sec);
	int r = write_new(prog, out, 0600, text);
	memset(text, 0, sizeof(text));
	memset(sec, 0, sizeof(sec));
	if (r < 0)
		return 1;
	snprintf(text, sizeof(text), "# mocapd CURVE public key (Z85)\npublic %s\n", pub);
	if (write_new(prog, pubpath, 0644, text) < 0) {
		unlink(out);
		return 1;
	}
	printf("public %s\n", pub);
	return 0;
}
