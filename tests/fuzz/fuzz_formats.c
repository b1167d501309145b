/* tests/fuzz/fuzz_formats.c — every motion-capture reader (formats/): the first input byte picks
 * the format (auto, CSV, HTR, BVH, TRC, C3D, GTR, XDF), the rest is the file, given to
 * fmt_reader_open through a memfd (/proc/self/fd/N); every frame is read. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "formats/reader.h"
#include "tests/fuzz/fuzz_drain.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	int fd = memfd_create("fuzz", MFD_CLOEXEC);
	if (fd < 0)
		return 0;
	if (write(fd, data + 1, size - 1) != (ssize_t)(size - 1)) {
		close(fd);
		return 0;
	}
	char path[64];
	snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
	fmt_error err;
	fmt_options fo = { 0 };
	fmt_reader *r = fmt_reader_open(path, (fmt_format)(data[0] % 8), &fo, &err);
	if (r)
		fuzz_drain(&r, &err);
	close(fd);
	return 0;
}
