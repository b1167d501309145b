/* dsp/fftclean.h — the seed paper's cleaning of one gap-free run: the whole run's spectrum
 * multiplied by the Butterworth amplitude response (DESIGN.md §3 "The seed's method").
 *
 * d = x − the line through x[0] and x[n−1]; e = [d, −d[n−2..1]] (period 2n−2);
 * y = irfft(rfft(e) · 1/sqrt(1 + (f/fc)^(2·order)))[0..n−1] + that line, f_k = k·fs/(2n−2).
 * It is computed as written, with FFTW's r2c/c2r pair of size 2n−2; plans are made once per
 * run length and kept (32 lengths, the least recently used dropped beyond that). Pure: no I/O, no logging.
 * Not thread-safe (FFTW's planner is not): one object per thread, all on one thread.
 */
#ifndef MOCAP_DSP_FFTCLEAN_H
#define MOCAP_DSP_FFTCLEAN_H

#include <stddef.h>

typedef struct dsp_fftclean dsp_fftclean;

/* An empty plan cache. Caller owns the result (dsp_fftclean_destroy); NULL on out of memory. */
dsp_fftclean *dsp_fftclean_create(void);
void dsp_fftclean_destroy(dsp_fftclean **c);

/* Clean x[0..n−1] in place (n >= 1; n <= 2 leaves x as it is: the line through its ends).
 * fs > 0 Hz, 0 < fc Hz (fc >= fs/2 is allowed: the response is then > 0.7 everywhere),
 * order 1..8. x must be finite. Returns 0; -EINVAL for bad parameters or a non-finite x; -ERANGE
 * when the result would not be finite (|x| near DBL_MAX); -ENOMEM when a plan or its buffer
 * cannot be had. On an error x is unchanged. */
int dsp_fftclean_run(dsp_fftclean *c, double *x, size_t n, double fs, double fc, int order);

/* Bytes held by the cache (buffers; FFTW's own plan memory is not counted). */
size_t dsp_fftclean_memory(const dsp_fftclean *c);

#endif
