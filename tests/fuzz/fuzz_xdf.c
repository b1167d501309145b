/* tests/fuzz/fuzz_xdf.c — XDF on its own (formats/xdf.c, formats/xdf_mocap.c), the input being
 * the whole file (no format byte, so real recordings seed it as they are): the container loader
 * with clock sync (and, for inputs of odd size, dejitter; sizes 2 mod 4 skip the sync), each
 * stream's motion-capture test, then the motion-capture reader over every frame. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "formats/reader.h"
#include "formats/xdf.h"
#include "tests/fuzz/fuzz_drain.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	int fd = memfd_create("fuzz.xdf", MFD_CLOEXEC);
	if (fd < 0)
		return 0;
	if (write(fd, data, size) != (ssize_t)size) {
		close(fd);
		return 0;
	}
	char path[64];
	snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
	fmt_error err;
	fmt_xdf_opts xo = { .dejitter = (int)(size & 1), .no_sync = (size & 3) == 2 };
	fmt_xdf *x = fmt_xdf_load(path, &xo, &err);
	if (x) {
		for (size_t i = 0; i < x->n_streams; i++)
			fmt_xdf_is_mocap(x, &x->streams[i]);
		fmt_xdf_destroy(&x);
		fmt_options fo = { .dejitter = xo.dejitter };
		fmt_reader *r = fmt_reader_open(path, FMT_XDF, &fo, &err);
		if (r)
			fuzz_drain(&r, &err);
	}
	close(fd);
	return 0;
}
