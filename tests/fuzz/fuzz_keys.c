/* tests/fuzz/fuzz_keys.c — the CURVE key-file parsers (proto/keys.c) on arbitrary bytes: the input
 * becomes a memfd, read as a client list and as a public-key file (a memfd's mode lets everyone
 * read it, so the secret-key path stops at the mode check by design; the public path parses the
 * same lines). */
#include <stdint.h>
#include <stdio.h>
#include <sys/mman.h>
#include <unistd.h>

#include "proto/keys.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	int fd = memfd_create("fuzz-keys", MFD_CLOEXEC);
	if (fd < 0)
		return 0;
	if (write(fd, data, size) == (ssize_t)size) {
		char path[64], err[1200], pub[PROTO_KEY_Z85_LEN + 1], sec[PROTO_KEY_Z85_LEN + 1];
		snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
		proto_keys ks = { 0, NULL };
		proto_keys_load(&ks, path, err, sizeof(err));
		proto_keys_free(&ks);
		proto_keypair_load(path, pub, NULL, err, sizeof(err));
		proto_keypair_load(path, pub, sec, err, sizeof(err));
	}
	close(fd);
	return 0;
}
