/* tests/fuzz/fuzz_drain.h — what the file-reader harnesses do with a reader that opened: read
 * every frame (at most 100000), then close it. */
#ifndef MOCAP_TESTS_FUZZ_DRAIN_H
#define MOCAP_TESTS_FUZZ_DRAIN_H

#include <stdlib.h>

#include "formats/reader.h"

static inline void fuzz_drain(fmt_reader **r, fmt_error *err)
{
	const fmt_info *in = fmt_reader_info(*r);
	double *pos = malloc(3 * (in->n_markers ? in->n_markers : 1) * sizeof(double));
	double t;
	for (int k = 0; pos && k < 100000 && fmt_reader_next(*r, pos, &t, err) > 0; k++)
		;
	free(pos);
	fmt_reader_destroy(r);
}

#endif
