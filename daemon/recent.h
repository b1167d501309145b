/* daemon/recent.h — the last few seconds of a stream's raw input, kept per stream by its worker
 * for the control request `suggest` (residual-analysis cut-offs over the last window).
 * Frames enter as received (NaN = missing; a seq jump enters missing frames); memory is capped.
 */
#ifndef MOCAP_DAEMON_RECENT_H
#define MOCAP_DAEMON_RECENT_H

#include <stddef.h>
#include <stdint.h>

#include "dsp/engine.h"
#include "proto/jsonw.h"

#define DAEMON_RECENT_WINDOW_S 10.0           /* seconds kept */
#define DAEMON_RECENT_MAX_DOUBLES (1u << 22)  /* 32 MiB per stream at most */

typedef struct daemon_recent daemon_recent;

/* NULL on out of memory. Caller owns the result. */
daemon_recent *daemon_recent_create(size_t n_markers, double rate);
void daemon_recent_destroy(daemon_recent **r);

/* One input frame (3 n_markers mm). */
void daemon_recent_push(daemon_recent *r, uint64_t seq, const double *pos);

/* Analyse the window with the stream's engine settings (cfg: order, noise floor, spikes; classes
 * of the engine info) and append the `suggest` reply object (with "ok":true) to w.
 * 0, or negative errno with a one-line reason in err. */
int daemon_recent_suggest(const daemon_recent *r, const char *stream, const dsp_engine_info *in,
			  const dsp_engine_config *cfg, proto_jsonw *w, char *err, size_t errlen);

#endif
