/* dsp/engine.h — the per-stream signal engine shared by mocapd and mocap-clean.
 *
 * One engine per stream: configure (rate, marker names, config) -> push frames -> outputs arrive
 * through the sink callbacks, synchronously, during dsp_engine_push / dsp_engine_finish:
 *   - live frame (causal Butterworth per marker class, 2-frame lag for central differences),
 *   - settled frame (zero-phase: backward pass in blocks of B over B+L forward outputs),
 *   - bands (region 1/2/3 RMS and probe amplitudes from the sliding DFT of the raw input),
 *   - spectrum rows for markers whose spectrum is requested (dsp_engine_want_spectrum),
 *   - events (start, end, gap, reset, unknown class).
 * Gaps up to max_gap_s are linearly interpolated before any filtering (so frames are held until
 * the gap resolves); longer gaps publish null and restart the marker from steady state.
 * Pointers inside the output structs are borrowed and valid only during the callback.
 * The per-sample path does not allocate. Definitions: DESIGN.md section 3.
 */
#ifndef MOCAP_DSP_ENGINE_H
#define MOCAP_DSP_ENGINE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "dsp/classes.h"
#include "dsp/sdft.h"

#define DSP_PROBES_MAX 16
#define DSP_MARKER_NAME_MAX 64
/* Floor of L (settle frames): near Nyquist settle x tau is only a few samples, too few for the
 * backward pass's steady-state start to settle (and L must exceed the sosfiltfilt pad). */
#define DSP_SETTLE_MIN_FRAMES 40

typedef struct dsp_marker_override {
	char name[DSP_MARKER_NAME_MAX];   /* exact marker name (case-sensitive) */
	char cls[DSP_CLASS_NAME_MAX];     /* "" = keep the matched class */
	double cutoff_hz;                 /* 0 = the class's cut-off */
} dsp_marker_override;

/* How the settled tier cleans (config filter.method). */
typedef enum dsp_method {
	DSP_METHOD_IIR = 0,               /* "iir": zero-phase Butterworth, block backward pass */
	DSP_METHOD_FFT = 1,               /* "fft": the seed's spectrum x Butterworth amplitude per
					   * whole gap-free run (offline only: settled frames come at
					   * the end of each segment; mocapd refuses it) */
} dsp_method;

typedef struct dsp_engine_config {
	int order;                        /* Butterworth order, 1..8 (default 2) */
	dsp_method method;                /* settled tier (default DSP_METHOD_IIR) */
	double noise_floor_hz;            /* region 2/3 edge (default 12) */
	double window_s;                  /* SDFT window length in seconds (default 4) */
	dsp_window window;                /* default Hann */
	double bands_every_s;             /* default 0.1 */
	size_t n_probes;                  /* default 1 */
	double probes_hz[DSP_PROBES_MAX]; /* default {5.0} */
	double settle;                    /* settled-tier length in group delays (default 8) */
	bool two_pass_correct;            /* settled tier: Winter's two-pass correction of the design
	                                   * cut-off, so its -3 dB point lands on fc (default false) */
	double max_gap_s;                 /* default 0.25 */
	bool raw;                         /* include raw values in live frames (default true) */
	dsp_class_table classes;          /* default dsp_class_table_defaults() */
	size_t n_overrides;
	const dsp_marker_override *overrides; /* borrowed: must outlive dsp_engine_create only */
	struct {                          /* Hampel spike removal before gap filling (dsp/hampel.h) */
		bool on;                  /* default false */
		size_t k;                 /* half window in frames, 1..64 (default 3): k frames latency */
		double t;                 /* threshold in robust SDs (1.4826 MAD), > 0 (default 3) */
		double min_mm;            /* threshold floor, mm, >= 0 (default 5) */
	} spikes;
} dsp_engine_config;

/* Fill the defaults above. */
void dsp_engine_config_defaults(dsp_engine_config *c);

typedef enum dsp_tier {
	DSP_TIER_LIVE = 0,
	DSP_TIER_SETTLED = 1,
} dsp_tier;

typedef struct dsp_frame_out {
	dsp_tier tier;
	uint64_t seq;                 /* input instant described */
	double t;                     /* its time (s) */
	size_t n_markers;
	const double *pos;            /* 3*n mm; NaN for a null marker */
	const double *speed;          /* n mm/s; NaN = null */
	const double *accel;          /* n mm/s^2; NaN = null */
	const unsigned char *filled;  /* n: 1 where this sample was gap-filled (or a spike replaced) */
	const double *raw;            /* 3*n input as received, gap-filled; NULL when not output */
	const double *raw_speed;      /* n, NULL when not output */
	const double *raw_accel;      /* n, NULL when not output */
} dsp_frame_out;

typedef struct dsp_bands_out {
	uint64_t seq;                 /* newest sample in the window */
	double t;
	size_t n_markers;
	const double *region1;        /* 3*n RMS mm; NaN = null (window not full / marker absent) */
	const double *region2;
	const double *region3;
	size_t n_probes;
	const double *probe_hz;       /* n_probes: the frequency of the bin actually read */
	const double *probe_amp;      /* n_probes * 3*n, probe-major */
} dsp_bands_out;

typedef struct dsp_spectrum_out {
	uint64_t seq;
	double t;
	size_t marker;
	size_t n_bins;                /* N/2 + 1 */
	double df;                    /* fs / N */
	const double *amp;            /* 3 * n_bins: the x row, then y, then z */
} dsp_spectrum_out;

typedef enum dsp_event_kind {
	DSP_EVENT_START = 0,
	DSP_EVENT_END,
	DSP_EVENT_GAP,          /* a marker (or the whole stream) went missing beyond max_gap_s */
	DSP_EVENT_FILLED,       /* a short gap was interpolated */
	DSP_EVENT_RESET,        /* marker or stream state restarted */
	DSP_EVENT_UNKNOWN_CLASS,
} dsp_event_kind;

typedef struct dsp_event_out {
	dsp_event_kind kind;
	uint64_t seq;
	double t;
	int marker;                   /* marker index or -1 */
	const char *detail;           /* human-readable, one line */
} dsp_event_out;

/* Stream description (the stream.<s> message). Borrowed from the engine. */
typedef struct dsp_engine_info {
	double rate;
	size_t n_markers;
	const char *const *markers;
	const char *const *classes;   /* class name per marker */
	const double *cutoff_hz;      /* per marker */
	const double *delay_s;        /* per marker, causal group delay */
	const double *settled_cutoff_hz; /* per marker, the settled (two-pass) tier's -3 dB point */
	int order;
	dsp_method method;            /* settled tier's method */
	size_t settle_frames;         /* L = max(ceil(settle * tau_max * fs), DSP_SETTLE_MIN_FRAMES) */
	size_t block_frames;          /* B: settled frames come L .. L+B-1 frames after input */
	size_t window_n;              /* SDFT N */
	dsp_window window;
	double noise_floor_hz;
	size_t bands_every;           /* frames between bands messages */
	size_t n_probes;
	const double *probes_hz;
	size_t max_gap_frames;
	size_t spike_frames;          /* k when spike removal is on (latency it adds to every tier), else 0 */
} dsp_engine_info;

typedef struct dsp_engine_sink {
	void *ud;
	void (*frame)(void *ud, const dsp_frame_out *f);
	void (*bands)(void *ud, const dsp_bands_out *b);
	void (*spectrum)(void *ud, const dsp_spectrum_out *s);
	void (*event)(void *ud, const dsp_event_out *e);
} dsp_engine_sink;

typedef struct dsp_engine dsp_engine;

/* Create an engine for a stream of n_markers named markers at rate Hz.
 * class_hint: per-marker class names from the stream message (NULL or NULL entries = match by name).
 * On error returns NULL and writes a one-line reason (naming the marker or field) into err.
 * Caller owns the result (dsp_engine_destroy). */
dsp_engine *dsp_engine_create(double rate, size_t n_markers, const char *const *markers,
			      const char *const *class_hint, const dsp_engine_config *cfg,
			      const dsp_engine_sink *sink, char *err, size_t errlen);

void dsp_engine_destroy(dsp_engine **e);

const dsp_engine_info *dsp_engine_info_get(const dsp_engine *e);

/* Push one input frame. pos: 3*n_markers mm, NaN = missing. seq: the input frame number; a jump
 * in seq is a gap of every marker (jumps beyond max_gap restart the stream state); seq must grow
 * (returns -EINVAL otherwise, nothing changed). t: the input's time, or NAN for seq/rate.
 * Returns 0 or negative errno. */
int dsp_engine_push(dsp_engine *e, uint64_t seq, double t, const double *pos);

/* End of stream: resolve open gaps, flush the tail of both tiers, emit the end event. Further
 * pushes return -EPIPE. With filter.method "fft", push and finish also return the fft tier's
 * first error, sticky: -ENOMEM (a sample could not be kept, or no transform), -ERANGE (a run's
 * values overflow); its settled output is then incomplete or partly uncleaned. */
int dsp_engine_finish(dsp_engine *e);

/* Restart every marker's state (the control call `reset`). */
void dsp_engine_reset(dsp_engine *e);

/* Ask for (or stop) spectrum rows of one marker, emitted with each bands message. */
int dsp_engine_want_spectrum(dsp_engine *e, size_t marker, bool on);

/* Change one marker's cut-off and/or class at run time (cutoff_hz 0 = keep, cls NULL = keep).
 * The filter is redesigned and restarted from steady state at its last live output, so the live
 * position stays continuous. -EDOM when the
 * cut-off is out of (0, rate/2), -ENOENT unknown class. L (settle frames) does not change. */
int dsp_engine_set_marker(dsp_engine *e, size_t marker, const char *cls, double cutoff_hz);

/* Counters since creation. */
typedef struct dsp_engine_stats {
	uint64_t frames_in;
	uint64_t frames_out;          /* live frames emitted */
	uint64_t settled_out;
	uint64_t filled;              /* marker samples interpolated */
	uint64_t missing_seq;         /* frames inserted for seq jumps */
	uint64_t nulls;               /* marker samples published as null */
	uint64_t spikes;              /* marker samples with an axis replaced by the spike stage */
} dsp_engine_stats;
void dsp_engine_stats_get(const dsp_engine *e, dsp_engine_stats *st);

/* Region-2 RMS per marker (mean of the 3 axes' region-2 RMS over all bands outputs so far), mm.
 * out[n_markers]; NaN where no bands output exists yet. */
void dsp_engine_profile(const dsp_engine *e, double *out);

/* Bytes allocated by the engine (for the memory benchmark). */
size_t dsp_engine_memory(const dsp_engine *e);

#endif
