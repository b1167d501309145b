/* dsp/engine_priv.h — the engine's private state, shared by engine.c (set-up, control) and
 * engine_run.c (the per-sample path). Not installed, not for callers.
 */
#ifndef MOCAP_DSP_ENGINE_PRIV_H
#define MOCAP_DSP_ENGINE_PRIV_H

#include "dsp/deriv.h"
#include "dsp/engine.h"
#include "dsp/fftsettle.h"
#include "dsp/gapfill.h"
#include "dsp/hampel.h"
#include "dsp/sdft.h"
#include "dsp/settle.h"
#include "dsp/sos.h"

struct dsp_engine {
	dsp_engine_sink sink;
	dsp_engine_config cfg;          /* copy; cfg.overrides is not used after create */
	dsp_engine_info info;
	double rate, dt;
	size_t n, ch;                   /* markers, channels (3n) */
	int nsec;                       /* sections per filter (all markers share the order) */
	char **names;
	const char **cls_names;         /* borrowed from cfg.classes */
	int *cls;                       /* class index per marker */
	unsigned char *unmatched;       /* 1 = name matched no pattern */
	unsigned char *seen;            /* marker has had a measured sample */
	double *cutoff, *delay;
	double *scutoff;                /* n: settled tier's -3 dB point */
	dsp_sos *sos;                   /* n filters (live tier) */
	dsp_sos *ssos;                  /* n filters of the settled tier (= sos unless two_pass_correct) */
	const dsp_sos **sosp;           /* n pointers to ssos (for the settled tier) */
	double *fstate;                 /* ch * 2 * nsec forward states */
	dsp_gapfill *gap;
	dsp_settle *settle;
	dsp_fftsettle *fftset;          /* filter.method "fft": replaces settle's input; else NULL */
	int fft_err;                    /* the fft tier's first error (sticky), or 0 */
	dsp_deriv *dlive, *draw, *dset;
	dsp_sdft *sdft;
	size_t N, kmax, bands_every, G, L, B;
	size_t probe_bin[DSP_PROBES_MAX];
	double probe_hz[DSP_PROBES_MAX];
	/* scratch, sized at create */
	double *fwd, *raw, *sdin, *lastraw, *sx;
	unsigned char *flags, *isnull;
	double *r1, *r2, *r3, *pamp, *spec;
	double *ren, *rmean;    /* [ch] ring energy and mean per channel, each bands tick */
	unsigned char *want;
	double *prof_sum;
	uint64_t *prof_cnt;
	/* stream position */
	int started, finished, have_seq;
	uint64_t last_seq;
	double last_t;
	uint64_t processed;             /* released samples since create */
	dsp_engine_stats st;
	char detail[256];
	size_t bytes;
	dsp_hampel *hampel;             /* spike stage before the gap queue, NULL when off */
	unsigned char *spk;             /* spk_slots x n: spike flags by seq % spk_slots */
	size_t spk_slots;               /* > frames the gap queue can hold */
};

/* engine.c: redesign marker m's filter for cut-off fc (0 or negative errno). */
int dsp_engine_design_marker(dsp_engine *e, size_t m, double fc);

/* engine_run.c */
void dsp_engine_emit_event(dsp_engine *e, dsp_event_kind kind, uint64_t seq, double t, int marker,
			   const char *fmt, ...) __attribute__((format(printf, 6, 7)));

#endif
