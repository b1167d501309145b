/* client/synth/synth_out.h — mocap-synth's file writers (marker CSV, HTR) over a generator
 * (synth_gen.h, below this file), and its fast exact "%.17g". */
#ifndef MOCAP_CLIENT_SYNTH_OUT_H
#define MOCAP_CLIENT_SYNTH_OUT_H

#include <stddef.h>
#include <stdio.h>

#include "client/synth/synth_gen.h"

/* Writers. Return 0 or -errno (EIO on a write error). */
int synth_write_csv(synth_gen *g, FILE *out);
/* HTR (segment-major): all frames are generated first (6 doubles per segment and frame).
 * -ENOMEM when that does not fit. */
int synth_write_htr(synth_gen *g, FILE *out);

/* snprintf("%.17g") equivalent, byte for byte, fast for |x| in [1e-4, 1e15). buf >= 32 bytes.
 * Returns the length written (no NUL counted; a NUL is written). */
size_t synth_fmt_g17(char *buf, double x);

#endif
