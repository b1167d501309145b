/* dsp/engine_run.c — the engine's per-sample path and run-time control (see engine.h).
 * push: seq checks -> gap queue -> for each released sample: forward filters, sliding DFT, live
 * derivatives (cleaned and raw), settled tier, bands. Nothing here allocates.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "dsp/engine_priv.h"

void dsp_engine_emit_event(dsp_engine *e, dsp_event_kind kind, uint64_t seq, double t, int marker,
			   const char *fmt, ...)
{
	if (!e->sink.event)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e->detail, sizeof(e->detail), fmt, ap);
	va_end(ap);
	dsp_event_out ev = { kind, seq, t, marker, e->detail };
	e->sink.event(e->sink.ud, &ev);
}

static void emit_frame(dsp_engine *e, dsp_tier tier, const dsp_deriv_out *o,
		       const dsp_deriv_out *raw)
{
	if (tier == DSP_TIER_LIVE)
		e->st.frames_out++;
	else
		e->st.settled_out++;
	if (!e->sink.frame)
		return;
	dsp_frame_out f = {
		.tier = tier,
		.seq = o->seq,
		.t = o->t,
		.n_markers = e->n,
		.pos = o->pos,
		.speed = o->speed,
		.accel = o->accel,
		.filled = o->flags,
	};
	if (raw) {
		f.raw = raw->pos;
		f.raw_speed = raw->speed;
		f.raw_accel = raw->accel;
	}
	e->sink.frame(e->sink.ud, &f);
}

static void emit_live(dsp_engine *e)
{
	dsp_deriv_out o, r;
	dsp_deriv_out_get(e->dlive, &o);
	dsp_deriv_out_get(e->draw, &r);
	emit_frame(e, DSP_TIER_LIVE, &o, e->cfg.raw ? &r : NULL);
}

static void on_settled(void *ud, uint64_t seq, double t, const double *pos,
		       const unsigned char *flags)
{
	dsp_engine *e = ud;
	if (dsp_deriv_push(e->dset, pos, seq, t, flags)) {
		dsp_deriv_out o;
		dsp_deriv_out_get(e->dset, &o);
		emit_frame(e, DSP_TIER_SETTLED, &o, NULL);
	}
}

static void emit_bands(dsp_engine *e, uint64_t seq, double t)
{
	size_t np = e->cfg.n_probes;
	double fs = e->rate, nf = e->cfg.noise_floor_hz;
	/* region 3 reaches above the tracked bins: every channel's ring energy in one pass */
	dsp_sdft_energies(e->sdft, 0, e->ch, e->ren, e->rmean);
	for (size_t m = 0; m < e->n; m++) {
		double p2 = 0;
		int ok = 1;
		for (int a = 0; a < 3; a++) {
			size_t c = 3 * m + (size_t)a;
			if (e->isnull[m] || !dsp_sdft_ready(e->sdft, c)) {
				e->r1[c] = e->r2[c] = e->r3[c] = NAN;
				for (size_t p = 0; p < np; p++)
					e->pamp[p * e->ch + c] = NAN;
				ok = 0;
				continue;
			}
			/* regions (0, fc], (fc, nf], (nf, fs/2]; region 2 is empty when fc >= nf */
			double fc = e->cutoff[m];
			const double edges[4] = { 0.0, fc, fmax(fc, nf), fs };
			double r[3];
			if (dsp_sdft_bands_at(e->sdft, c, edges, 4, fs, e->ren[c], e->rmean[c], r) < 0)
				r[0] = r[1] = r[2] = NAN;
			e->r1[c] = r[0];
			e->r2[c] = r[1];
			e->r3[c] = r[2];
			for (size_t p = 0; p < np; p++)
				e->pamp[p * e->ch + c] = dsp_sdft_amplitude(e->sdft, c, e->probe_bin[p]);
			p2 += e->r2[c] * e->r2[c];
		}
		if (ok) {
			e->prof_sum[m] += p2 / 3.0;
			e->prof_cnt[m]++;
		}
	}
	if (e->sink.bands) {
		dsp_bands_out b = {
			.seq = seq, .t = t, .n_markers = e->n,
			.region1 = e->r1, .region2 = e->r2, .region3 = e->r3,
			.n_probes = np, .probe_hz = e->probe_hz, .probe_amp = e->pamp,
		};
		e->sink.bands(e->sink.ud, &b);
	}
	if (!e->sink.spectrum)
		return;
	size_t nb = e->N / 2 + 1;
	for (size_t m = 0; m < e->n; m++) {
		if (!e->want[m] || e->isnull[m] || !dsp_sdft_ready(e->sdft, 3 * m))
			continue;
		for (int a = 0; a < 3; a++)
			dsp_sdft_spectrum(e->sdft, 3 * m + (size_t)a, e->spec + (size_t)a * nb);
		dsp_spectrum_out s = {
			.seq = seq, .t = t, .marker = m, .n_bins = nb,
			.df = e->rate / (double)e->N, .amp = e->spec,
		};
		e->sink.spectrum(e->sink.ud, &s);
	}
}

/* One sample out of the gap queue. */
static void on_released(void *ud, const dsp_gapfill_frame *f)
{
	dsp_engine *e = ud;
	int ns2 = 2 * e->nsec;
	for (size_t m = 0; m < e->n; m++) {
		unsigned char s = f->state[m];
		e->flags[m] = s == DSP_GAP_FILLED;
		if (e->hampel && e->spk[(f->seq % e->spk_slots) * e->n + m]) {
			e->flags[m] = 1; /* a replaced spike is flagged like a filled sample */
			e->st.spikes++;
		}
		e->isnull[m] = s == DSP_GAP_NULL;
		if (s == DSP_GAP_FILLED)
			e->st.filled++;
		for (int a = 0; a < 3; a++) {
			size_t c = 3 * m + (size_t)a;
			double x = f->pos[c];
			double *zs = e->fstate + c * (size_t)ns2;
			e->raw[c] = x;
			if (s == DSP_GAP_NULL) {
				e->fwd[c] = NAN;
				e->sdin[c] = 0.0;
				e->sx[c] = NAN;
				continue;
			}
			e->sx[c] = x;
			if (s == DSP_GAP_RESTART) {
				dsp_sos_reset(&e->sos[m], zs, x);
				dsp_sdft_reset_channel(e->sdft, c);
			}
			e->fwd[c] = dsp_sos_step(&e->sos[m], zs, x);
			e->sdin[c] = x;
			e->lastraw[c] = x;
		}
		if (s == DSP_GAP_NULL)
			e->st.nulls++;
		if (s == DSP_GAP_RESTART) {
			if (e->seen[m])
				dsp_engine_emit_event(e, DSP_EVENT_RESET, f->seq, f->t, (int)m,
						      "marker '%s' is back; its state restarted",
						      e->names[m]);
			e->seen[m] = 1;
		}
	}
	int a = dsp_deriv_push(e->dlive, e->fwd, f->seq, f->t, e->flags);
	int b = dsp_deriv_push(e->draw, e->raw, f->seq, f->t, e->flags);
	if (a && b)
		emit_live(e);
	/* after the live frame: the sliding DFT only feeds bands and spectra, so a live frame's
	 * latency does not include it (outputs and their order are unchanged) */
	dsp_sdft_push(e->sdft, e->sdin);
	if (e->fftset) {
		int r = dsp_fftsettle_push(e->fftset, e->raw, f->seq, f->t, e->flags);
		if (r < 0 && !e->fft_err)
			e->fft_err = r;
	} else {
		dsp_settle_push(e->settle, e->sx, f->seq, f->t, e->flags, on_settled, e);
	}
	e->processed++;
	if (e->processed % e->bands_every == 0)
		emit_bands(e, f->seq, f->t);
}

static void on_gap_event(void *ud, const dsp_gapfill_event *g)
{
	dsp_engine *e = ud;
	if (g->filled)
		dsp_engine_emit_event(e, DSP_EVENT_FILLED, g->seq, NAN, (int)g->marker,
				      "marker '%s': %llu missing frame(s) from seq %llu interpolated",
				      e->names[g->marker], (unsigned long long)g->length,
				      (unsigned long long)g->seq);
	else
		dsp_engine_emit_event(e, DSP_EVENT_GAP, g->seq, NAN, (int)g->marker,
				      "marker '%s': missing for more than %zu frame(s) from seq %llu; null until it returns",
				      e->names[g->marker], e->G, (unsigned long long)g->seq);
}

static void start(dsp_engine *e, uint64_t seq, double t)
{
	e->started = 1;
	if (e->fftset)
		dsp_engine_emit_event(e, DSP_EVENT_START, seq, t, -1,
				      "stream started: %zu markers at %g Hz, settled tier fft (at the end of each run)",
				      e->n, e->rate);
	else
		dsp_engine_emit_event(e, DSP_EVENT_START, seq, t, -1,
				      "stream started: %zu markers at %g Hz, settled latency %zu..%zu frames",
				      e->n, e->rate, e->L, e->L + e->B - 1);
	for (size_t m = 0; m < e->n; m++)
		if (e->unmatched[m])
			dsp_engine_emit_event(e, DSP_EVENT_UNKNOWN_CLASS, seq, t, (int)m,
					      "marker '%s' matches no class pattern: class '%s', cut-off %g Hz",
					      e->names[m], e->cls_names[m], e->cutoff[m]);
}

static void feed_gap(dsp_engine *e, const dsp_hampel_out *o);

/* End the current segment: resolve gaps, flush both tiers; the next sample restarts everything. */
static void segment_break(dsp_engine *e)
{
	dsp_hampel_out ho;
	while (e->hampel && dsp_hampel_flush(e->hampel, &ho))
		feed_gap(e, &ho);
	dsp_gapfill_flush(e->gap, on_released, on_gap_event, e);
	while (dsp_deriv_flush(e->dlive) && dsp_deriv_flush(e->draw))
		emit_live(e);
	dsp_deriv_clear(e->dlive);
	dsp_deriv_clear(e->draw);
	dsp_settle_flush(e->settle, on_settled, e);
	if (e->fftset) {
		int r = dsp_fftsettle_flush(e->fftset, on_settled, e);
		if (r < 0 && !e->fft_err)
			e->fft_err = r;
	}
	while (dsp_deriv_flush(e->dset)) {
		dsp_deriv_out o;
		dsp_deriv_out_get(e->dset, &o);
		emit_frame(e, DSP_TIER_SETTLED, &o, NULL);
	}
	dsp_deriv_clear(e->dset);
	for (size_t c = 0; c < e->ch; c++)
		dsp_sdft_reset_channel(e->sdft, c);
}

/* A frame out of the spike stage into the gap queue; its flags wait in spk until released. */
static void feed_gap(dsp_engine *e, const dsp_hampel_out *o)
{
	unsigned char *row = e->spk + (o->seq % e->spk_slots) * e->n;
	for (size_t m = 0; m < e->n; m++)
		row[m] = o->flag[3 * m] | o->flag[3 * m + 1] | o->flag[3 * m + 2];
	dsp_gapfill_push(e->gap, o->seq, o->t, o->x, on_released, on_gap_event, e);
}

static void feed(dsp_engine *e, uint64_t seq, double t, const double *pos)
{
	e->st.frames_in++;
	if (e->hampel) {
		dsp_hampel_out o;
		if (dsp_hampel_push(e->hampel, seq, t, pos, &o))
			feed_gap(e, &o);
		return;
	}
	dsp_gapfill_push(e->gap, seq, t, pos, on_released, on_gap_event, e);
}

int dsp_engine_push(dsp_engine *e, uint64_t seq, double t, const double *pos)
{
	if (e->finished)
		return -EPIPE;
	if (e->have_seq && seq <= e->last_seq)
		return -EINVAL;
	if (!isfinite(t))
		t = (double)seq / e->rate;
	if (!e->started)
		start(e, seq, t);
	if (e->have_seq && seq > e->last_seq + 1) {
		uint64_t missing = seq - e->last_seq - 1;
		e->st.missing_seq += missing;
		if (missing <= e->G) {
			/* Short: a gap of every marker, filled like any other. */
			for (uint64_t i = 1; i <= missing; i++) {
				for (size_t c = 0; c < e->ch; c++)
					e->sdin[c] = NAN;
				uint64_t s = e->last_seq + i;
				double ti = e->last_t + (t - e->last_t) * (double)i / (double)(missing + 1);
				e->st.frames_in--; /* not an input frame */
				feed(e, s, ti, e->sdin);
			}
		} else {
			dsp_engine_emit_event(e, DSP_EVENT_GAP, e->last_seq + 1, NAN, -1,
					      "seq jumped from %llu to %llu: %llu frames missing; stream state restarted",
					      (unsigned long long)e->last_seq, (unsigned long long)seq,
					      (unsigned long long)missing);
			segment_break(e);
		}
	}
	e->have_seq = 1;
	e->last_seq = seq;
	e->last_t = t;
	feed(e, seq, t, pos);
	return e->fft_err;
}

int dsp_engine_finish(dsp_engine *e)
{
	if (e->finished)
		return -EPIPE;
	segment_break(e);
	e->finished = 1;
	if (e->started)
		dsp_engine_emit_event(e, DSP_EVENT_END, e->last_seq, e->last_t, -1,
				      "stream ended after %llu frames",
				      (unsigned long long)e->st.frames_in);
	return e->fft_err;
}

void dsp_engine_reset(dsp_engine *e)
{
	if (e->finished)
		return;
	segment_break(e);
	dsp_engine_emit_event(e, DSP_EVENT_RESET, e->last_seq, e->last_t, -1,
			      "stream state restarted on request");
}

int dsp_engine_want_spectrum(dsp_engine *e, size_t marker, bool on)
{
	if (marker >= e->n)
		return -ENOENT;
	e->want[marker] = on;
	return 0;
}

int dsp_engine_set_marker(dsp_engine *e, size_t marker, const char *cls, double cutoff_hz)
{
	if (marker >= e->n)
		return -ENOENT;
	int ci = e->cls[marker];
	if (cls) {
		ci = dsp_class_table_find(&e->cfg.classes, cls);
		if (ci < 0)
			return -ENOENT;
	}
	double fc = cutoff_hz > 0 ? cutoff_hz : (cls ? e->cfg.classes.cls[ci].cutoff_hz
						    : e->cutoff[marker]);
	double fmaxk = (double)e->kmax * e->rate / (double)e->N;
	if (!(fc > 0) || fc >= e->rate / 2 || fc > fmaxk)
		return -EDOM;
	/* the settled tier ends the marker's run with the old filter; a new one starts */
	dsp_settle_marker_changing(e->settle, marker);
	dsp_sos old = e->sos[marker], sold = e->ssos[marker];
	double oldfc = e->cutoff[marker], olddelay = e->delay[marker], olds = e->scutoff[marker];
	if (dsp_engine_design_marker(e, marker, fc) < 0) {
		e->sos[marker] = old;
		e->ssos[marker] = sold;
		e->cutoff[marker] = oldfc;
		e->delay[marker] = olddelay;
		e->scutoff[marker] = olds;
		return -EDOM;
	}
	e->cls[marker] = ci;
	e->cls_names[marker] = e->cfg.classes.cls[ci].name;
	int ns2 = 2 * e->nsec;
	/* Restart at the last live output, not the last raw sample: the published position stays
	 * continuous (restarting at raw would jump it forward by the old filter's lag plus the noise),
	 * and the new filter then moves it on with its own dynamics. */
	for (int a = 0; a < 3; a++) {
		size_t c = 3 * marker + (size_t)a;
		double y = !isnan(e->fwd[c]) ? e->fwd[c] : e->lastraw[c];
		if (!isnan(y))
			dsp_sos_reset(&e->sos[marker], e->fstate + c * (size_t)ns2, y);
	}
	return 0;
}

void dsp_engine_stats_get(const dsp_engine *e, dsp_engine_stats *st)
{
	*st = e->st;
}

void dsp_engine_profile(const dsp_engine *e, double *out)
{
	for (size_t m = 0; m < e->n; m++)
		out[m] = e->prof_cnt[m] ? sqrt(e->prof_sum[m] / (double)e->prof_cnt[m]) : NAN;
}

size_t dsp_engine_memory(const dsp_engine *e)
{
	if (!e)
		return 0;
	size_t b = e->bytes + dsp_gapfill_memory(e->gap) + dsp_settle_memory(e->settle) +
		   dsp_deriv_memory(e->dlive) + dsp_deriv_memory(e->draw) +
		   dsp_deriv_memory(e->dset) + dsp_fftsettle_memory(e->fftset);
	/* Sliding DFT bank: ring N + (kmax + 2) complex bins per channel, plus shared tables. */
	b += e->ch * (e->N * sizeof(double) + (e->kmax + 2) * 2 * sizeof(double) + 16) +
	     4 * e->N * sizeof(double);
	return b;
}
