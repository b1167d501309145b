/* client/clean/clean_out.c — output sinks of mocap-clean (see clean_out.h).
 * NDJSON lines are built by proto/streamenc.c, the encoder mocapd publishes with (topics and the
 * per-topic counters n, from 1), so they carry the daemon's bytes. The summary keeps, per marker, the mean power of each region from the bands
 * messages and the deviation of the settled positions from the raw input (matched by seq through
 * a small ring, since settled frames come L..L+B-1 frames after their input; with filter.method
 * "fft" they come at the end of the run, and the ring grows to hold it).
 */
#include "client/clean/clean_out.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "formats/c3d_write.h"
#include "formats/elan.h"
#include "formats/trc_write.h"
#include "proto/columns.h"
#include "proto/jsonw.h"
#include "proto/msg.h"
#include "proto/streamenc.h"

struct clean_out {
	FILE *f;
	clean_mode mode;
	dsp_tier tier;
	bool summary;
	char stream[128];
	proto_streamenc *enc;        /* NDJSON lines: topics, counters, messages */
	proto_jsonw *w;
	const dsp_engine *e;
	size_t nm;
	const char *const *names;
	int err;
	char num[64];
	/* summary */
	double *pw[3];               /* per marker: summed region power (mean of axes) */
	uint64_t *pcnt;
	double *rawring;             /* ring of raw positions: slots * 3nm */
	uint64_t *ringseq;           /* UINT64_MAX = empty slot */
	size_t slots;
	uint64_t next_settled;       /* seq after the newest settled frame: older slots are done */
	double *maxdev;
	uint64_t *under1, *devn;
	/* raw speed / change of speed by seq, for ELAN's raw columns at settled instants */
	double *rawsa;               /* slots * 2nm */
	/* ELAN */
	const char *elan_dir;
	bool elan_eaf, elan_raw;
	fmt_elan *elan;
	double *erow;
	/* C3D / TRC */
	const char *mk_src, *mk_units, *mk_name;
	bool mk_speed;
	fmt_c3d_writer *c3d;
	fmt_trc_writer *trc;
	float *mrow;
};

clean_out *clean_out_create(FILE *f, clean_mode mode, const char *stream, dsp_tier tier,
			    bool summary)
{
	clean_out *o = calloc(1, sizeof(*o));
	if (!o)
		return NULL;
	o->f = f;
	o->mode = mode;
	o->tier = tier;
	o->summary = summary;
	snprintf(o->stream, sizeof(o->stream), "%s", stream);
	o->w = proto_jsonw_create(1 << 16);
	if (!o->w) {
		free(o);
		return NULL;
	}
	return o;
}

void clean_out_elan(clean_out *o, const char *dir, bool eaf, bool raw)
{
	o->elan_dir = dir;
	o->elan_eaf = eaf;
	o->elan_raw = raw;
}

void clean_out_markers(clean_out *o, const char *src_c3d, const char *units,
		       const char *out_name, bool speed)
{
	o->mk_src = src_c3d;
	o->mk_units = units;
	o->mk_name = out_name;
	o->mk_speed = speed;
}

static int markers_begin(clean_out *o, double rate)
{
	fmt_error err = { "" };
	if (o->mode == CLEAN_TRC) {
		o->trc = fmt_trc_writer_create(o->names, o->nm, rate, o->mk_units, o->mk_name, &err);
	} else {
		size_t n = o->mk_speed ? 2 * o->nm : o->nm;
		char **names = calloc(n, sizeof(char *));
		int bad = !names;
		for (size_t i = 0; !bad && i < n; i++) {
			const char *b = o->names[i % o->nm];
			size_t l = strlen(b) + 8;
			if (!(names[i] = malloc(l)))
				bad = 1;
			else
				snprintf(names[i], l, "%s%s", b, i < o->nm ? "" : "_speed");
		}
		fmt_c3d_spec sp = { .names = (const char *const *)names, .n = n, .rate = rate,
				    .src = o->mk_src, .n_speed = o->mk_speed ? o->nm : 0,
				    .creator = "mocap-clean" };
		if (!bad)
			o->c3d = fmt_c3d_writer_create(&sp, &err);
		for (size_t i = 0; names && i < n; i++)
			free(names[i]);
		free(names);
		o->mrow = malloc(4 * n * sizeof(float));
		if (bad || !o->mrow)
			snprintf(err.msg, sizeof(err.msg), "out of memory");
	}
	if ((!o->trc && !o->c3d) || (o->mode == CLEAN_C3D && !o->mrow)) {
		fprintf(stderr, "mocap-clean: %s\n", err.msg);
		o->err = -EIO;
	}
	return o->err;
}

static void markers_frame(clean_out *o, const dsp_frame_out *f)
{
	if (o->trc) {
		if (fmt_trc_writer_frame(o->trc, f->t, f->pos) < 0)
			o->err = -ENOMEM;
		return;
	}
	if (!o->c3d)
		return;
	size_t nm = o->nm;
	for (size_t m = 0; m < nm; m++) {
		const double *p = f->pos + 3 * m;
		float *r = o->mrow + 4 * m;
		int miss = !isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]);
		float res = miss ? FMT_C3D_RES_MISSING :
			    f->filled && f->filled[m] ? FMT_C3D_RES_FILLED : FMT_C3D_RES_MEASURED;
		for (int a = 0; a < 3; a++)
			r[a] = miss ? 0.0f : (float)p[a];
		r[3] = res;
		if (o->mk_speed) {
			float *q = o->mrow + 4 * (nm + m);
			int ok = isfinite(f->speed[m]) && isfinite(f->accel[m]);
			q[0] = ok ? (float)f->speed[m] : 0.0f;
			q[1] = ok ? (float)f->accel[m] : 0.0f;
			q[2] = 0.0f;
			q[3] = ok ? res : FMT_C3D_RES_MISSING;
		}
	}
	if (fmt_c3d_writer_frame(o->c3d, f->seq, o->mrow) < 0)
		o->err = -ENOMEM;
}

int clean_out_finish(clean_out *o)
{
	if (o->trc || o->c3d) {
		fmt_error err = { "" };
		int r = o->err;
		if (!r)
			r = o->trc ? fmt_trc_writer_finish(o->trc, o->f, &err) :
				     fmt_c3d_writer_finish(o->c3d, o->f, &err);
		if (r < 0 && err.msg[0])
			fprintf(stderr, "mocap-clean: %s\n", err.msg);
		return r;
	}
	if (!o->elan)
		return 0;
	fmt_error err = { "" };
	int r = fmt_elan_finish(o->elan, &err);
	if (r < 0)
		fprintf(stderr, "mocap-clean: %s\n", err.msg);
	return r;
}

void clean_out_destroy(clean_out **op)
{
	if (!op || !*op)
		return;
	clean_out *o = *op;
	fmt_elan_destroy(&o->elan);
	free(o->erow);
	fmt_c3d_writer_destroy(&o->c3d);
	fmt_trc_writer_destroy(&o->trc);
	free(o->mrow);
	free(o->rawsa);
	proto_jsonw_destroy(&o->w);
	proto_streamenc_destroy(&o->enc);
	for (int r = 0; r < 3; r++)
		free(o->pw[r]);
	free(o->pcnt);
	free(o->rawring);
	free(o->ringseq);
	free(o->maxdev);
	free(o->under1);
	free(o->devn);
	free(o);
	*op = NULL;
}

int clean_out_error(const clean_out *o)
{
	return o->err;
}

static void put(clean_out *o, const char *s, size_t len)
{
	if (o->err)
		return;
	if (len && fwrite(s, 1, len, o->f) != len)
		o->err = -EIO;
}

static void flush_line(clean_out *o)
{
	if (proto_jsonw_error(o->w))
		o->err = -ENOMEM;
	put(o, o->w->data, o->w->len);
	proto_jsonw_reset(o->w);
}


static const char *marker_name(const void *ud, size_t m)
{
	const clean_out *o = ud;
	return o->names[m];
}

int clean_out_begin(clean_out *o, const dsp_engine *e, const char *units)
{
	const dsp_engine_info *in = dsp_engine_info_get(e);
	o->e = e;
	o->nm = in->n_markers;
	o->names = in->markers;
	o->enc = proto_streamenc_create(o->stream, o->nm, o->names, true);
	if (!o->enc)
		return -ENOMEM;
	if (o->summary || o->elan_raw) {
		o->slots = in->settle_frames + in->block_frames + 8;
		o->rawring = malloc(o->slots * 3 * o->nm * sizeof(double));
		o->rawsa = malloc(o->slots * 2 * o->nm * sizeof(double));
		o->ringseq = malloc(o->slots * sizeof(uint64_t));
		if (!o->rawring || !o->rawsa || !o->ringseq)
			return -ENOMEM;
		memset(o->ringseq, 0xff, o->slots * sizeof(uint64_t));
	}
	if (o->summary) {
		for (int r = 0; r < 3; r++)
			o->pw[r] = calloc(o->nm, sizeof(double));
		o->pcnt = calloc(o->nm, sizeof(uint64_t));
		o->maxdev = calloc(o->nm, sizeof(double));
		o->under1 = calloc(o->nm, sizeof(uint64_t));
		o->devn = calloc(o->nm, sizeof(uint64_t));
		if (!o->pw[0] || !o->pw[1] || !o->pw[2] || !o->pcnt || !o->maxdev || !o->under1 ||
		    !o->devn)
			return -ENOMEM;
	}
	if (o->mode == CLEAN_ELAN) {
		size_t per = o->elan_raw ? PROTO_COLUMNS_RAW : PROTO_COLUMNS, nc = per * o->nm;
		proto_columns cols;
		o->erow = malloc(nc * sizeof(double));
		int bad = proto_columns_make(&cols, o->nm, per, marker_name, o) < 0 || !o->erow;
		fmt_error err = { "" };
		if (!bad)
			o->elan = fmt_elan_create(o->elan_dir, o->stream, (const char *const *)cols.names,
						  cols.units, nc, in->rate, o->elan_eaf, &err);
		proto_columns_free(&cols);
		if (!o->elan) {
			fprintf(stderr, "mocap-clean: %s\n", bad ? "out of memory" : err.msg);
			o->err = -EIO;
			return o->err;
		}
	}
	if (o->mode == CLEAN_C3D || o->mode == CLEAN_TRC)
		return markers_begin(o, in->rate);
	if (o->mode == CLEAN_NDJSON) {
		proto_streamenc_stream(o->enc, o->w, in, units);
		flush_line(o);
	} else if (o->mode == CLEAN_CSV) {
		put(o, "time", 4);
		for (size_t m = 0; m < o->nm; m++)
			for (int k = 0; k < PROTO_COLUMNS; k++) {
				const char *sfx = proto_column_suffix[k];
				put(o, ",", 1);
				put(o, o->names[m], strlen(o->names[m]));
				put(o, sfx, strlen(sfx));
			}
		put(o, "\n", 1);
	}
	return o->err;
}

static void csv_num(clean_out *o, double v)
{
	put(o, ",", 1);
	if (isnan(v))
		return;
	size_t k = proto_jsonw_fmt_double(v, o->num);
	put(o, o->num, k);
}

static void csv_row(clean_out *o, const dsp_frame_out *f)
{
	size_t k = proto_jsonw_fmt_double(f->t, o->num);
	put(o, o->num, k);
	for (size_t m = 0; m < o->nm; m++) {
		const double *p = f->pos + 3 * m;
		int null = isnan(p[0]) || isnan(p[1]) || isnan(p[2]);
		for (int a = 0; a < 3; a++)
			csv_num(o, null ? NAN : p[a]);
		csv_num(o, f->speed[m]);
		csv_num(o, f->accel[m]);
	}
	put(o, "\n", 1);
}

/* Double the ring when the slot a live frame needs still waits for its settled frame (the fft
 * tier's settled frames come at the end of each run). Entries keep their seq % slots places. */
static int ring_grow(clean_out *o)
{
	size_t n = 2 * o->slots, nm = o->nm;
	double *raw = malloc(n * 3 * nm * sizeof(double));
	double *sa = malloc(n * 2 * nm * sizeof(double));
	uint64_t *seq = malloc(n * sizeof(uint64_t));
	if (!raw || !sa || !seq || n < o->slots) {
		free(raw);
		free(sa);
		free(seq);
		return -ENOMEM;
	}
	memset(seq, 0xff, n * sizeof(uint64_t));
	for (size_t i = 0; i < o->slots; i++) {
		uint64_t q = o->ringseq[i];
		if (q == UINT64_MAX || q < o->next_settled)
			continue;
		size_t k = q % n;
		seq[k] = q;
		memcpy(raw + k * 3 * nm, o->rawring + i * 3 * nm, 3 * nm * sizeof(double));
		memcpy(sa + k * 2 * nm, o->rawsa + i * 2 * nm, 2 * nm * sizeof(double));
	}
	free(o->rawring);
	free(o->rawsa);
	free(o->ringseq);
	o->rawring = raw;
	o->rawsa = sa;
	o->ringseq = seq;
	o->slots = n;
	return 0;
}

/* Live frames: remember the raw values by seq; settled frames: compare with them. */
static void ring_frame(clean_out *o, const dsp_frame_out *f)
{
	if (f->tier == DSP_TIER_LIVE) {
		if (!f->raw)
			return;
		size_t s = f->seq % o->slots;
		if (o->ringseq[s] != UINT64_MAX && o->ringseq[s] >= o->next_settled) {
			if (ring_grow(o) < 0) {
				o->err = -ENOMEM;
				return;
			}
			s = f->seq % o->slots;
		}
		o->ringseq[s] = f->seq;
		memcpy(o->rawring + s * 3 * o->nm, f->raw, 3 * o->nm * sizeof(double));
		double *sa = o->rawsa + s * 2 * o->nm;
		for (size_t m = 0; m < o->nm; m++) {
			sa[2 * m] = f->raw_speed[m];
			sa[2 * m + 1] = f->raw_accel[m];
		}
		return;
	}
	o->next_settled = f->seq + 1;
	if (!o->summary)
		return;
	size_t s = f->seq % o->slots;
	if (o->ringseq[s] != f->seq)
		return;
	const double *raw = o->rawring + s * 3 * o->nm;
	for (size_t m = 0; m < o->nm; m++) {
		const double *p = f->pos + 3 * m, *r = raw + 3 * m;
		if (isnan(p[0]) || isnan(r[0]))
			continue;
		double d = sqrt((p[0] - r[0]) * (p[0] - r[0]) + (p[1] - r[1]) * (p[1] - r[1]) +
				(p[2] - r[2]) * (p[2] - r[2]));
		if (d > o->maxdev[m])
			o->maxdev[m] = d;
		o->under1[m] += d < 1.0;
		o->devn[m]++;
	}
}

static void on_frame(void *ud, const dsp_frame_out *f)
{
	clean_out *o = ud;
	if (o->ringseq)
		ring_frame(o, f);
	if (o->mode == CLEAN_NDJSON) {
		if (!o->enc)
			return;
		proto_streamenc_frame(o->enc, o->w, f);
		flush_line(o);
	} else if (o->mode == CLEAN_CSV && f->tier == o->tier) {
		csv_row(o, f);
	} else if ((o->mode == CLEAN_C3D || o->mode == CLEAN_TRC) && f->tier == o->tier) {
		markers_frame(o, f);
	} else if (o->mode == CLEAN_ELAN && f->tier == o->tier && o->elan) {
		size_t per = o->elan_raw ? 7 : 5;
		const double *sa = NULL;
		if (o->elan_raw) {
			size_t s = f->seq % o->slots;
			sa = o->ringseq[s] == f->seq ? o->rawsa + s * 2 * o->nm : NULL;
		}
		for (size_t m = 0; m < o->nm; m++) {
			double *r = o->erow + m * per;
			const double *p = f->pos + 3 * m;
			int null = isnan(p[0]) || isnan(p[1]) || isnan(p[2]);
			for (int a = 0; a < 3; a++)
				r[a] = null ? NAN : p[a];
			r[3] = f->speed[m];
			r[4] = f->accel[m];
			if (o->elan_raw) {
				r[5] = sa ? sa[2 * m] : NAN;
				r[6] = sa ? sa[2 * m + 1] : NAN;
			}
		}
		if (fmt_elan_row(o->elan, f->t, o->erow) < 0)
			o->err = -EIO;
	}
}

static void on_bands(void *ud, const dsp_bands_out *b)
{
	clean_out *o = ud;
	if (o->summary)
		for (size_t m = 0; m < o->nm; m++) {
			const double *rr[3] = { b->region1 + 3 * m, b->region2 + 3 * m, b->region3 + 3 * m };
			if (isnan(rr[0][0]) || isnan(rr[0][1]) || isnan(rr[0][2]))
				continue;
			for (int r = 0; r < 3; r++)
				o->pw[r][m] += (rr[r][0] * rr[r][0] + rr[r][1] * rr[r][1] + rr[r][2] * rr[r][2]) / 3.0;
			o->pcnt[m]++;
		}
	if (o->mode != CLEAN_NDJSON || !o->enc)
		return;
	proto_streamenc_bands(o->enc, o->w, b);
	flush_line(o);
}

static void on_spectrum(void *ud, const dsp_spectrum_out *s)
{
	clean_out *o = ud;
	if (o->mode != CLEAN_NDJSON || !o->enc)
		return;
	proto_streamenc_spectrum(o->enc, o->w, s);
	flush_line(o);
}

static void on_event(void *ud, const dsp_event_out *e)
{
	clean_out *o = ud;
	if (o->mode != CLEAN_NDJSON || !o->enc)
		return;
	proto_streamenc_engine_event(o->enc, o->w, e, NULL);
	flush_line(o);
}

dsp_engine_sink clean_out_sink(clean_out *o)
{
	dsp_engine_sink s = { o, on_frame, on_bands, on_spectrum, on_event };
	return s;
}

void clean_out_summary(const clean_out *o, FILE *f)
{
	if (!o->summary || !o->e)
		return;
	const dsp_engine_info *in = dsp_engine_info_get(o->e);
	if (in->method == DSP_METHOD_FFT)
		fprintf(f, "%s: %zu markers at %g Hz; settled tier fft (spectrum x Butterworth "
			   "amplitude, order %d, per gap-free run)\n", o->stream, o->nm, in->rate, in->order);
	else
		fprintf(f, "%s: %zu markers at %g Hz; settled tier %zu..%zu frames behind the input\n",
			o->stream, o->nm, in->rate, in->settle_frames,
			in->settle_frames + in->block_frames - 1);
	fprintf(f, "  %-12s %3s %7s %8s  %12s %12s %12s  %10s %8s\n", "class", "n", "cut-off",
		"settled", "region1 kept", "region2 rem.", "region3 rem.", "max |dev|", "<1 mm");
	fprintf(f, "  %-12s %3s %7s %8s  %12s %12s %12s  %10s %8s\n", "", "", "Hz", "-3 dB Hz",
		"RMS mm", "RMS mm", "RMS mm", "mm", "");
	/* Group by class name in first-seen order. */
	for (size_t m = 0; m < o->nm; m++) {
		int first = 1;
		for (size_t k = 0; k < m; k++)
			if (strcmp(in->classes[k], in->classes[m]) == 0)
				first = 0;
		if (!first)
			continue;
		double p[3] = { 0, 0, 0 }, dev = 0, cut = in->cutoff_hz[m];
		double s3 = in->settled_cutoff_hz[m];
		uint64_t cnt = 0, und = 0, dn = 0;
		size_t members = 0;
		int mixed = 0;
		for (size_t k = m; k < o->nm; k++) {
			if (strcmp(in->classes[k], in->classes[m]) != 0)
				continue;
			members++;
			if (in->cutoff_hz[k] != cut)
				mixed = 1;
			for (int r = 0; r < 3; r++)
				p[r] += o->pw[r][k];
			cnt += o->pcnt[k];
			dev = fmax(dev, o->maxdev[k]);
			und += o->under1[k];
			dn += o->devn[k];
		}
		char cuts[16], s3s[16];
		snprintf(cuts, sizeof(cuts), mixed ? "mixed" : "%g", cut);
		snprintf(s3s, sizeof(s3s), mixed ? "mixed" : "%.4g", s3);
		if (cnt)
			fprintf(f, "  %-12s %3zu %7s %8s  %12.4g %12.4g %12.4g  %10.4g %7.2f%%\n",
				in->classes[m], members, cuts, s3s, sqrt(p[0] / (double)cnt), sqrt(p[1] / (double)cnt),
				sqrt(p[2] / (double)cnt), dev, dn ? 100.0 * (double)und / (double)dn : 0.0);
		else
			fprintf(f, "  %-12s %3zu %7s %8s  %12s %12s %12s  %10.4g %7.2f%%\n", in->classes[m],
				members, cuts, s3s, "-", "-", "-", dev, dn ? 100.0 * (double)und / (double)dn : 0.0);
	}
	if (in->spike_frames) {
		dsp_engine_stats st;
		dsp_engine_stats_get(o->e, &st);
		fprintf(f, "  spikes: %llu marker samples replaced (Hampel, k = %zu frames of latency)\n",
			(unsigned long long)st.spikes, in->spike_frames);
	}
	fprintf(f, "  region 1 = 0..cut-off (kept), region 2 = cut-off..%g Hz (micro-motion, removed), "
		   "region 3 = above %g Hz (noise, removed);\n  settled -3 dB: where the two-pass "
		   "tier halves the power (settled_cutoff_hz);\n  max |dev| and <1 mm compare settled "
		   "positions with the raw input.\n",
		in->noise_floor_hz, in->noise_floor_hz);
}
