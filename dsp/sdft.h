/* dsp/sdft.h — bank of sliding DFTs: C real channels sharing one window length N (any N >= 2).
 *
 * Algorithm: modulated sliding DFT. Per channel and tracked bin k the bank keeps the fixed-phase
 * sum S[k] = sum_i x[i] e^{-j2*pi*k*i/N} over the newest N samples; a new sample costs one real x
 * complex multiply-add per bin, with the twiddle row e^{-j2*pi*k*n/N} read from an exact table
 * (shared by all channels, no recursive phasor, so no drift from the rotation itself). Rounding
 * in the running sums is cleared by exact re-anchoring from the ring buffer with FFTW every
 * `reanchor` samples per channel (staggered across channels), so the error stays bounded forever.
 *
 * Outputs follow DESIGN.md section 3 exactly: window ending at the newest sample, oldest sample
 * m = 0, X[k] = sum_m w[m] x[m] e^{-j2*pi*k*m/N}; periodic Hann applied on bins as the 3-tap
 * kernel 0.5 X[k] - 0.25 X[k-1] - 0.25 X[k+1] (conjugate symmetry at 0 and N/2), or rectangular;
 * the window mean is removed as X[k] -= mean * W[k] (W = DFT of the window).
 * Only bins 0..kmax are tracked per sample (plus one guard bin for the Hann kernel); band sums
 * reaching above kmax use Parseval on the ring buffer; full spectra come from FFTW on the ring.
 * The per-sample path (dsp_sdft_push) never allocates; FFTW plans are made at create time.
 */
#ifndef MOCAP_DSP_SDFT_H
#define MOCAP_DSP_SDFT_H

#include <complex.h>
#include <stddef.h>
#include <stdint.h>

typedef enum dsp_window {
	DSP_WINDOW_HANN = 0,
	DSP_WINDOW_RECT = 1,
} dsp_window;

typedef struct dsp_sdft dsp_sdft;

/* Create a bank. n: window length (>= 2); channels: >= 1; kmax: highest bin that must be tracked
 * every sample (clamped to n/2); reanchor: samples between exact re-anchorings of one channel
 * (0 = default 16*n; values above 64*n are clamped to 64*n).
 * Returns NULL on invalid arguments or out of memory. Caller owns the result (dsp_sdft_destroy). */
dsp_sdft *dsp_sdft_create(size_t n, size_t channels, size_t kmax, dsp_window window,
			  uint64_t reanchor);

/* Free the bank; accepts NULL and *s == NULL; sets *s to NULL. */
void dsp_sdft_destroy(dsp_sdft **s);

/* Push one new sample per channel: x[channels], all finite. O(kmax) per channel, no allocation. */
void dsp_sdft_push(dsp_sdft *s, const double *x);

/* Forget channel ch's history (after a long gap): ring and sums cleared, its count restarts at 0.
 * Keep pushing values for it (zeros while it is absent) so all channels share the time base. */
void dsp_sdft_reset_channel(dsp_sdft *s, size_t ch);

/* Re-anchor channel ch now (exact recomputation of its sums from the ring with FFTW). */
void dsp_sdft_reanchor(dsp_sdft *s, size_t ch);

size_t dsp_sdft_n(const dsp_sdft *s);
size_t dsp_sdft_kmax(const dsp_sdft *s);
/* Samples pushed for channel ch since creation or its last reset (saturates, never wraps). */
uint64_t dsp_sdft_count(const dsp_sdft *s, size_t ch);
/* True once channel ch holds a full window (count >= n). */
int dsp_sdft_ready(const dsp_sdft *s, size_t ch);

/* Windowed, mean-removed bins X[0..kmax] of channel ch for the window ending at the newest sample
 * (written into out[kmax+1]). */
void dsp_sdft_bins(const dsp_sdft *s, size_t ch, double complex *out);

/* Amplitude A[k] = c_k |X[k]| / sum(w) for one tracked bin k <= kmax (c_0 = c_{N/2} = 1, else 2). */
double dsp_sdft_amplitude(const dsp_sdft *s, size_t ch, size_t k);

/* Band RMS sqrt( sum_{k in K} c_k |X[k]|^2 / (N sum(w^2)) ) over
 * K = {k >= 1 : lo_hz*N/fs + 1e-9 < k <= hi_hz*N/fs + 1e-9}, k <= N/2. The lower edge must be a
 * tracked bin (lo_hz*N/fs <= kmax); the upper edge may exceed kmax (then the part above kmax comes
 * from Parseval over the ring: O(N)). Returns NAN if the arguments are out of range. */
double dsp_sdft_band_rms(const dsp_sdft *s, size_t ch, double lo_hz, double hi_hz, double fs);

/* Band RMS of adjacent bands (edges_hz[b], edges_hz[b+1]], b = 0 .. n_edges-2 (n_edges 2..17),
 * into rms[n_edges-1]; each value is what dsp_sdft_band_rms gives for that band (to rounding),
 * but the bins and the ring are read once. 0, -EINVAL on bad arguments, -EDOM when a lower edge
 * is above kmax. No allocation. */
int dsp_sdft_bands(const dsp_sdft *s, size_t ch, const double *edges_hz, size_t n_edges, double fs,
		   double *rms);

/* The window's energy sum_m (w[m] (x[m] - mean))^2 about its exact mean, and that mean, of
 * channels ch0 .. ch0+nch-1 into energy[nch] and mean[nch]: what dsp_sdft_bands reads from the
 * ring for a band above kmax, bit for bit, for many channels in one pass (O(N nch), several
 * channels' sums at once). Meaningful for ready channels. No allocation. */
void dsp_sdft_energies(const dsp_sdft *s, size_t ch0, size_t nch, double *energy, double *mean);

/* dsp_sdft_bands with channel ch's energy and mean from dsp_sdft_energies (of the same state):
 * the same result, bit for bit, without the pass over the ring. */
int dsp_sdft_bands_at(const dsp_sdft *s, size_t ch, const double *edges_hz, size_t n_edges,
		      double fs, double energy, double mean, double *rms);

/* Full amplitude spectrum A[0..N/2] of channel ch (exact, FFTW on the ring; O(N log N)).
 * out must hold n/2+1 doubles. Uses an internal scratch buffer: not thread-safe per bank. */
void dsp_sdft_spectrum(dsp_sdft *s, size_t ch, double *out);

/* Index of the bin nearest to hz: round(hz * N / fs), clamped to [0, N/2]. */
size_t dsp_sdft_bin_of(size_t n, double hz, double fs);

/* Added by the sdft implementation (no existing signature changed): */

/* Number of channels C the bank was created with. */
size_t dsp_sdft_channels(const dsp_sdft *s);

/* Samples between two exact re-anchorings of one channel, after defaulting and clamping
 * (reanchor 0 -> 16*n, above 64*n -> 64*n). */
uint64_t dsp_sdft_reanchor_every(const dsp_sdft *s);

/* Notes on the functions above:
 * - dsp_sdft_create/destroy make/free an FFTW plan under a process-wide mutex private to
 *   sdft.c (FFTW's planner is not thread-safe; executing plans is), so banks may be created on
 *   several threads; any other FFTW planner use in the process must not run concurrently.
 *   push and the readers only execute the plan (one bank per thread at a time).
 * - dsp_sdft_band_rms: a band that starts at or above N/2 is empty and reads 0 (not NAN); hi_hz
 *   above fs/2 is clamped to N/2; the Parseval path (band reaching past kmax) costs O(N) plus
 *   O(N) per untracked bin it must take away, whichever side has fewer bins. That path
 *   subtracts the tracked bins from the window's energy: a residual below 1e-14 of the energy
 *   (band RMS below 1e-7 x the window's mean-removed RMS) is rounding and reads exactly 0.
 * - dsp_sdft_amplitude returns NAN for k > kmax; dsp_sdft_bin_of returns 0 for hz <= 0.
 * - Besides every `reanchor` samples, a channel is re-anchored when its window first fills
 *   (count reaches n, after creation or a reset), so the first full window is exact too; at
 *   stream start that is one FFT per channel in the same push.
 * - dsp_sdft_push applies samples to the running sums 4 at a time (each sum is loaded and
 *   stored once per 4 samples); the readers add the up to 3 pending samples on the fly, so every
 *   output always describes the window ending at the newest sample. Cost per push is O(kmax)
 *   per channel amortised: every 4th push does the block (4x), the others only O(C).
 * - A non-finite sample poisons the channel's sums until it has left the ring and the next
 *   re-anchoring ran (at most n + reanchor samples).
 */

#endif
