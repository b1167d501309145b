/* dsp/engine.c — per-stream engine: gap queue -> causal Butterworth per marker -> live frames
 * (2-frame lag derivatives) -> block zero-phase tier -> settled frames; the raw, gap-filled input
 * also feeds a sliding-DFT bank for bands, probes and spectrum rows. See engine.h and DESIGN.md §3.
 * All buffers are sized at create; the per-sample path only computes.
 */
#include "dsp/engine.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/butter.h"
#include "dsp/deriv.h"
#include "dsp/gapfill.h"
#include "dsp/settle.h"
#include "dsp/sos.h"
#include "dsp/engine_priv.h"



void dsp_engine_config_defaults(dsp_engine_config *c)
{
	memset(c, 0, sizeof(*c));
	c->order = 2;
	c->noise_floor_hz = 12.0;
	c->window_s = 4.0;
	c->window = DSP_WINDOW_HANN;
	c->bands_every_s = 0.1;
	c->n_probes = 1;
	c->probes_hz[0] = 5.0;
	c->settle = 8.0;
	c->max_gap_s = 0.25;
	c->raw = true;
	dsp_class_table_defaults(&c->classes);
	c->n_overrides = 0;
	c->overrides = NULL;
	c->spikes.on = false;
	c->spikes.k = 3;
	c->spikes.t = 3.0;
	c->spikes.min_mm = 5.0;
}

static void errf(char *err, size_t len, const char *fmt, ...)
{
	if (!err || !len)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, len, fmt, ap);
	va_end(ap);
}

static void *track(dsp_engine *e, size_t count, size_t size)
{
	if (count && size > SIZE_MAX / count)
		return NULL;
	void *p = calloc(count ? count : 1, size);
	if (p)
		e->bytes += count * size;
	return p;
}

/* Two passes square the amplitude response |H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fd/fs))^2N):
 * it is 1/sqrt(2) where tan(pi f/fs) = C tan(pi fd/fs), C = (sqrt(2) - 1)^(1/2N) (Winter). */
static double two_pass_c(int order)
{
	return pow(sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
}

static int design_marker(dsp_engine *e, size_t m, double fc, char *err, size_t errlen)
{
	double c[DSP_SOS_MAX_SECTIONS][6];
	int nsec = 0;
	double C = two_pass_c(e->cfg.order), k = M_PI / e->rate;
	/* settled tier's design cut-off: fc, or pre-warped so that its -3 dB point is fc */
	double fd = e->cfg.two_pass_correct ? atan(tan(k * fc) / C) / k : fc;
	int r = dsp_butter_design(DSP_BUTTER_LOWPASS, e->cfg.order, fd, 0, e->rate, c,
				  DSP_SOS_MAX_SECTIONS, &nsec);
	if (r == 0) {
		r = dsp_sos_init(&e->ssos[m], (const double (*)[6])c, nsec);
		if (r < 0) {
			errf(err, errlen, "marker '%s': filter design failed", e->names[m]);
			return r;
		}
		r = dsp_butter_design(DSP_BUTTER_LOWPASS, e->cfg.order, fc, 0, e->rate, c,
				      DSP_SOS_MAX_SECTIONS, &nsec);
	}
	if (r == -EDOM) {
		errf(err, errlen, "marker '%s': cut-off %g Hz must be above 0 and below half the rate (%g Hz)",
		     e->names[m], fc, e->rate / 2);
		return r;
	}
	if (r < 0) {
		errf(err, errlen, "marker '%s': filter order %d rejected", e->names[m], e->cfg.order);
		return r;
	}
	r = dsp_sos_init(&e->sos[m], (const double (*)[6])c, nsec);
	if (r < 0) {
		errf(err, errlen, "marker '%s': filter design failed", e->names[m]);
		return r;
	}
	e->nsec = nsec;
	e->cutoff[m] = fc;
	e->scutoff[m] = atan(C * tan(k * fd)) / k;
	e->delay[m] = dsp_butter_group_delay(e->cfg.order, fc, e->rate);
	return 0;
}

int dsp_engine_design_marker(dsp_engine *e, size_t m, double fc)
{
	return design_marker(e, m, fc, NULL, 0);
}

static const dsp_marker_override *find_override(const dsp_engine_config *c, const char *name)
{
	for (size_t i = 0; i < c->n_overrides; i++)
		if (strcmp(c->overrides[i].name, name) == 0)
			return &c->overrides[i];
	return NULL;
}

static int resolve_markers(dsp_engine *e, const char *const *markers, const char *const *hint,
			   char *err, size_t errlen)
{
	double taumax = 0;
	for (size_t m = 0; m < e->n; m++) {
		if (!markers[m] || !markers[m][0]) {
			errf(err, errlen, "markers[%zu]: empty name", m);
			return -EINVAL;
		}
		for (size_t k = 0; k < m; k++)
			if (strcmp(markers[k], markers[m]) == 0) {
				errf(err, errlen, "markers[%zu]: duplicate name '%s'", m, markers[m]);
				return -EINVAL;
			}
		size_t len = strlen(markers[m]);
		e->names[m] = track(e, len + 1, 1);
		if (!e->names[m]) {
			errf(err, errlen, "out of memory");
			return -ENOMEM;
		}
		memcpy(e->names[m], markers[m], len + 1);
		int ci, matched = 1;
		if (hint && hint[m] && hint[m][0]) {
			ci = dsp_class_table_find(&e->cfg.classes, hint[m]);
			if (ci < 0) {
				errf(err, errlen, "classes.%s: unknown class '%s'", markers[m], hint[m]);
				return -ENOENT;
			}
		} else {
			ci = dsp_class_table_match(&e->cfg.classes, markers[m], &matched);
		}
		const dsp_marker_override *ov = find_override(&e->cfg, markers[m]);
		double fc = 0;
		if (ov) {
			if (ov->cls[0]) {
				int oc = dsp_class_table_find(&e->cfg.classes, ov->cls);
				if (oc < 0) {
					errf(err, errlen, "markers.%s.class: unknown class '%s'", markers[m],
					     ov->cls);
					return -ENOENT;
				}
				ci = oc;
				matched = 1;
			}
			fc = ov->cutoff_hz;
		}
		if (ci < 0 || (size_t)ci >= e->cfg.classes.n) {
			errf(err, errlen, "marker '%s': no class table", markers[m]);
			return -EINVAL;
		}
		e->cls[m] = ci;
		e->cls_names[m] = e->cfg.classes.cls[ci].name;
		e->unmatched[m] = !matched;
		if (!(fc > 0))
			fc = e->cfg.classes.cls[ci].cutoff_hz;
		int r = design_marker(e, m, fc, err, errlen);
		if (r < 0)
			return r;
		e->sosp[m] = &e->ssos[m];
		if (e->delay[m] > taumax)
			taumax = e->delay[m];
	}
	double Lf = fmax(ceil(e->cfg.settle * taumax * e->rate - 1e-9), DSP_SETTLE_MIN_FRAMES);
	if (!(Lf >= 0) || Lf > 1e7) {
		errf(err, errlen, "settled.settle: %g group delays of %g s is too long", e->cfg.settle,
		     taumax);
		return -EINVAL;
	}
	e->L = (size_t)Lf;
	e->B = e->L > 1 ? (e->L + 1) / 2 : 1;
	return 0;
}

static int check_config(const dsp_engine_config *c, double rate, char *err, size_t errlen)
{
	if (!(rate > 0) || !isfinite(rate) || rate > 1e6) {
		errf(err, errlen, "rate: %g is not a frame rate in (0, 1e6] Hz", rate);
		return -EINVAL;
	}
	if (c->method != DSP_METHOD_IIR && c->method != DSP_METHOD_FFT) {
		errf(err, errlen, "filter.method: %d is not iir (0) or fft (1)", (int)c->method);
		return -EINVAL;
	}
	if (c->order < 1 || c->order > DSP_BUTTER_MAX_ORDER) {
		errf(err, errlen, "filter.order: %d is not in 1..8", c->order);
		return -EINVAL;
	}
	if (!(c->window_s > 0) || !isfinite(c->window_s)) {
		errf(err, errlen, "sdft.window_s: must be > 0");
		return -EINVAL;
	}
	double N = round(c->window_s * rate);
	if (N < 2 || N > 1e7) {
		errf(err, errlen, "sdft.window_s: %g s at %g Hz gives %g samples (need 2 .. 1e7)",
		     c->window_s, rate, N);
		return -EINVAL;
	}
	if (!(c->bands_every_s > 0) || !isfinite(c->bands_every_s)) {
		errf(err, errlen, "sdft.bands_every_s: must be > 0");
		return -EINVAL;
	}
	if (!(c->noise_floor_hz > 0) || !isfinite(c->noise_floor_hz)) {
		errf(err, errlen, "noise_floor_hz: must be > 0");
		return -EINVAL;
	}
	if (!(c->settle > 0) || !isfinite(c->settle)) {
		errf(err, errlen, "settled.settle: must be > 0");
		return -EINVAL;
	}
	if (!(c->max_gap_s >= 0) || !isfinite(c->max_gap_s) || c->max_gap_s * rate > 1e6) {
		errf(err, errlen, "gaps.max_gap_s: must be >= 0 and at most 1e6 frames");
		return -EINVAL;
	}
	if (c->n_probes > DSP_PROBES_MAX) {
		errf(err, errlen, "sdft.probes_hz: at most %d probes", DSP_PROBES_MAX);
		return -EINVAL;
	}
	if (c->spikes.on && (c->spikes.k < 1 || c->spikes.k > DSP_HAMPEL_K_MAX ||
			     !(c->spikes.t > 0) || !isfinite(c->spikes.t) ||
			     !(c->spikes.min_mm >= 0) || !isfinite(c->spikes.min_mm))) {
		errf(err, errlen, "spikes: k must be 1..%d, t > 0 and min_mm >= 0", DSP_HAMPEL_K_MAX);
		return -EINVAL;
	}
	for (size_t i = 0; i < c->n_probes; i++)
		if (!(c->probes_hz[i] >= 0) || c->probes_hz[i] > rate / 2) {
			errf(err, errlen, "sdft.probes_hz[%zu]: %g Hz is not in [0, %g] (half the rate)",
			     i, c->probes_hz[i], rate / 2);
			return -EDOM;
		}
	return 0;
}

dsp_engine *dsp_engine_create(double rate, size_t n_markers, const char *const *markers,
			      const char *const *class_hint, const dsp_engine_config *cfg,
			      const dsp_engine_sink *sink, char *err, size_t errlen)
{
	if (!cfg || !markers) {
		errf(err, errlen, "no configuration or marker list");
		return NULL;
	}
	if (n_markers == 0 || n_markers > (1u << 16)) {
		errf(err, errlen, "markers: %zu markers (need 1 .. 65536)", n_markers);
		return NULL;
	}
	if (check_config(cfg, rate, err, errlen) < 0)
		return NULL;
	dsp_engine *e = calloc(1, sizeof(*e));
	if (!e) {
		errf(err, errlen, "out of memory");
		return NULL;
	}
	e->bytes = sizeof(*e);
	e->cfg = *cfg;
	e->cfg.overrides = NULL;
	if (sink)
		e->sink = *sink;
	e->rate = rate;
	e->dt = 1.0 / rate;
	e->n = n_markers;
	e->ch = 3 * n_markers;
	size_t n = e->n, ch = e->ch;
	e->names = track(e, n, sizeof(char *));
	e->cls_names = track(e, n, sizeof(char *));
	e->cls = track(e, n, sizeof(int));
	e->unmatched = track(e, n, 1);
	e->seen = track(e, n, 1);
	e->cutoff = track(e, n, sizeof(double));
	e->delay = track(e, n, sizeof(double));
	e->sos = track(e, n, sizeof(dsp_sos));
	e->ssos = track(e, n, sizeof(dsp_sos));
	e->scutoff = track(e, n, sizeof(double));
	e->sosp = track(e, n, sizeof(dsp_sos *));
	if (!e->names || !e->cls_names || !e->cls || !e->unmatched || !e->seen || !e->cutoff ||
	    !e->delay || !e->sos || !e->ssos || !e->scutoff || !e->sosp) {
		errf(err, errlen, "out of memory");
		goto fail;
	}
	/* Markers resolve against the full config (overrides are borrowed only here). */
	e->cfg.overrides = cfg->overrides;
	int r = resolve_markers(e, markers, class_hint, err, errlen);
	e->cfg.overrides = NULL;
	e->cfg.n_overrides = 0;
	if (r < 0)
		goto fail;

	e->N = (size_t)round(cfg->window_s * rate);
	e->bands_every = (size_t)fmax(1.0, round(cfg->bands_every_s * rate));
	e->G = (size_t)floor(cfg->max_gap_s * rate + 1e-9);
	double top = cfg->noise_floor_hz;
	for (size_t m = 0; m < n; m++)
		top = fmax(top, e->cutoff[m]);
	for (size_t i = 0; i < cfg->n_probes; i++) {
		e->probe_bin[i] = dsp_sdft_bin_of(e->N, cfg->probes_hz[i], rate);
		e->probe_hz[i] = (double)e->probe_bin[i] * rate / (double)e->N;
		top = fmax(top, e->probe_hz[i]);
	}
	double kt = ceil(top * (double)e->N / rate + 1e-9) + 1;
	e->kmax = kt > (double)(e->N / 2) ? e->N / 2 : (size_t)kt;

	e->fstate = track(e, ch * 2 * (size_t)e->nsec, sizeof(double));
	e->fwd = track(e, ch, sizeof(double));
	e->raw = track(e, ch, sizeof(double));
	e->sdin = track(e, ch, sizeof(double));
	e->lastraw = track(e, ch, sizeof(double));
	e->sx = track(e, ch, sizeof(double));
	e->flags = track(e, n, 1);
	e->isnull = track(e, n, 1);
	e->r1 = track(e, ch, sizeof(double));
	e->r2 = track(e, ch, sizeof(double));
	e->r3 = track(e, ch, sizeof(double));
	e->ren = track(e, ch, sizeof(double));
	e->rmean = track(e, ch, sizeof(double));
	e->pamp = track(e, (cfg->n_probes ? cfg->n_probes : 1) * ch, sizeof(double));
	e->spec = track(e, 3 * (e->N / 2 + 1), sizeof(double));
	e->want = track(e, n, 1);
	e->prof_sum = track(e, n, sizeof(double));
	e->prof_cnt = track(e, n, sizeof(uint64_t));
	e->gap = dsp_gapfill_create(n, e->G);
	e->settle = dsp_settle_create(n, e->L, e->B, e->sosp);
	if (cfg->method == DSP_METHOD_FFT &&
	    !(e->fftset = dsp_fftsettle_create(n, rate, cfg->order, e->cutoff))) {
		errf(err, errlen, "out of memory for %zu markers", n);
		goto fail;
	}
	e->dlive = dsp_deriv_create(n, e->dt);
	e->draw = dsp_deriv_create(n, e->dt);
	e->dset = dsp_deriv_create(n, e->dt);
	e->sdft = dsp_sdft_create(e->N, ch, e->kmax, cfg->window, 0);
	if (!e->fstate || !e->fwd || !e->raw || !e->sdin || !e->lastraw || !e->sx || !e->flags ||
	    !e->isnull || !e->r1 || !e->r2 || !e->r3 || !e->ren || !e->rmean || !e->pamp || !e->spec || !e->want ||
	    !e->prof_sum || !e->prof_cnt || !e->gap || !e->settle || !e->dlive || !e->draw ||
	    !e->dset || !e->sdft) {
		errf(err, errlen, "out of memory for %zu markers", n);
		goto fail;
	}
	for (size_t c = 0; c < ch; c++)
		e->lastraw[c] = e->fwd[c] = NAN;
	if (cfg->spikes.on) {
		e->spk_slots = e->G + 3;
		e->hampel = dsp_hampel_create(ch, cfg->spikes.k, cfg->spikes.t, cfg->spikes.min_mm);
		e->spk = track(e, e->spk_slots, n);
		if (!e->hampel || !e->spk) {
			errf(err, errlen, "out of memory for %zu markers", n);
			goto fail;
		}
		e->bytes += dsp_hampel_memory(e->hampel);
	}

	dsp_engine_info *in = &e->info;
	in->rate = rate;
	in->n_markers = n;
	in->markers = (const char *const *)e->names;
	in->classes = e->cls_names;
	in->cutoff_hz = e->cutoff;
	in->delay_s = e->delay;
	in->settled_cutoff_hz = e->scutoff;
	in->order = cfg->order;
	in->method = cfg->method;
	in->settle_frames = e->L;
	in->block_frames = e->B;
	in->window_n = e->N;
	in->window = cfg->window;
	in->noise_floor_hz = cfg->noise_floor_hz;
	in->bands_every = e->bands_every;
	in->n_probes = cfg->n_probes;
	in->probes_hz = e->probe_hz;
	in->max_gap_frames = e->G;
	in->spike_frames = e->hampel ? cfg->spikes.k : 0;
	return e;
fail:
	dsp_engine_destroy(&e);
	return NULL;
}

void dsp_engine_destroy(dsp_engine **ep)
{
	if (!ep || !*ep)
		return;
	dsp_engine *e = *ep;
	if (e->names)
		for (size_t m = 0; m < e->n; m++)
			free(e->names[m]);
	free(e->names);
	free(e->cls_names);
	free(e->cls);
	free(e->unmatched);
	free(e->seen);
	free(e->cutoff);
	free(e->delay);
	free(e->sos);
	free(e->ssos);
	free(e->scutoff);
	free(e->sosp);
	free(e->fstate);
	free(e->fwd);
	free(e->raw);
	free(e->sdin);
	free(e->lastraw);
	free(e->sx);
	free(e->flags);
	free(e->isnull);
	free(e->r1);
	free(e->r2);
	free(e->r3);
	free(e->ren);
	free(e->rmean);
	free(e->pamp);
	free(e->spec);
	free(e->want);
	free(e->prof_sum);
	free(e->prof_cnt);
	dsp_gapfill_destroy(&e->gap);
	dsp_settle_destroy(&e->settle);
	dsp_fftsettle_destroy(&e->fftset);
	dsp_deriv_destroy(&e->dlive);
	dsp_deriv_destroy(&e->draw);
	dsp_deriv_destroy(&e->dset);
	dsp_sdft_destroy(&e->sdft);
	dsp_hampel_destroy(&e->hampel);
	free(e->spk);
	free(e);
	*ep = NULL;
}

const dsp_engine_info *dsp_engine_info_get(const dsp_engine *e)
{
	return &e->info;
}
