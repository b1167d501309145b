/* client/synth/synth_gen.c — mocap-synth frame generator (tremor, sensor noise, holes) and truth JSON.
 *
 * Every sinusoid runs as a Chebyshev recurrence s[n+1] = 2 cos(w) s[n] - s[n-1] (one multiply-add
 * per term and frame), re-anchored from sin() every SYNTH_ANCHOR frames so rounding never builds
 * up; phases are computed as 2*pi*frac(n * f / fs) + phi to stay exact for long recordings.
 */
#include "client/synth/synth_gen.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"

typedef struct osc {
	double amp;             /* mm */
	double nu;              /* cycles per frame: f / fs */
	double ph;              /* rad */
	double c2;              /* 2 cos(2 pi nu) */
	double s_cur, s_prev;   /* sin at the current and the previous frame */
} osc;

struct synth_gen {
	const synth_skel *skel;
	synth_options opt;
	size_t n;
	size_t n_osc;
	osc *o;                 /* region-2 terms then region-3 terms of channel c = 3*marker+axis */
	size_t *r2_first;       /* 3n+1: first region-2 term of channel c; ends at r3_first[c] */
	size_t *r3_first;       /* 3n+1: first region-3 term; ends at r2_first[c+1] */
	double *r2_rms;         /* 3n exact RMS put in region 2 */
	double *r3_rms;         /* 3n */
	double r2_lo_hz, r3_lo_hz, r3_hi_hz;
	size_t win_n;           /* SDFT window the tremor is aligned to */
	synth_gap gaps[SYNTH_MAX_GAPS];
	size_t n_gaps;
	uint64_t next;          /* next frame index */
	double *pos, *disp, *ang, *rot, root_t[3];
};

/* Exact values at frame n and n - 1 (phase 2*pi*frac(n*nu) + ph keeps long recordings exact). */
static void osc_anchor(osc *o, uint64_t n)
{
	double x = (double)n * o->nu, xp = ((double)n - 1.0) * o->nu;
	o->s_cur = sin(2 * M_PI * (x - floor(x)) + o->ph);
	o->s_prev = sin(2 * M_PI * (xp - floor(xp)) + o->ph);
}

/* Region-2 terms of one channel: bins k of the 4-s window with kfc + 2 <= k <= khi - 1, on a
 * stride-3 grid, up to SYNTH_TREMOR_TERMS of them picked at random, amplitudes scaled to sigma. */
static size_t add_tremor(synth_gen *g, size_t at, const synth_marker *m, synth_rng *r, double *rms)
{
	double fs = g->opt.rate, df = fs / (double)g->win_n;
	double top = fmin(SYNTH_NOISE_FLOOR_HZ, fs / 2);
	long kfc = (long)floor(m->cutoff_hz / df + 1e-9);
	long khi = (long)floor(top / df + 1e-9);
	if ((size_t)khi >= g->win_n / 2)
		khi = (long)(g->win_n / 2) - 1;
	long k0 = kfc + 2 + (long)(synth_rng_next(r) % 3);
	long slots[256];
	size_t ns = 0;
	for (long k = k0; k <= khi - 1 && ns < 256; k += 3)
		slots[ns++] = k;
	size_t use = ns < SYNTH_TREMOR_TERMS ? ns : SYNTH_TREMOR_TERMS;
	/* partial Fisher-Yates: the first `use` slots become a random subset */
	for (size_t i = 0; i < use; i++) {
		size_t j = i + (size_t)(synth_rng_next(r) % (ns - i));
		long t = slots[i];
		slots[i] = slots[j];
		slots[j] = t;
	}
	double sigma = m->strength_deg * M_PI / 180.0 * m->segment_mm;
	double u[SYNTH_TREMOR_TERMS], su = 0;
	for (size_t i = 0; i < use; i++) {
		u[i] = synth_rng_uniform(r, 0.5, 1.0);
		su += u[i] * u[i];
	}
	for (size_t i = 0; i < use; i++) {
		osc *o = &g->o[at + i];
		o->amp = u[i] * sigma * sqrt(2.0 / su);
		o->nu = (double)slots[i] / (double)g->win_n; /* f/fs = k df / fs = k / N */
		o->ph = synth_rng_uniform(r, 0, 2 * M_PI);
	}
	*rms = use ? sigma : 0.0;
	return use;
}

/* Region-3 terms: SYNTH_NOISE_TERMS at random frequencies in (r3_lo, r3_hi), equal amplitudes. */
static size_t add_noise(synth_gen *g, size_t at, synth_rng *r, double *rms)
{
	if (!(g->r3_hi_hz > g->r3_lo_hz)) {
		*rms = 0;
		return 0;
	}
	double a = SYNTH_NOISE_RMS_MM * sqrt(2.0 / SYNTH_NOISE_TERMS);
	for (size_t i = 0; i < SYNTH_NOISE_TERMS; i++) {
		osc *o = &g->o[at + i];
		o->amp = a;
		/* stratified: one term in the middle half of each of SYNTH_NOISE_TERMS equal strata, so
		 * neighbours stay half a stratum apart (fewer beats inside one SDFT window) */
		double width = (g->r3_hi_hz - g->r3_lo_hz) / SYNTH_NOISE_TERMS;
		double f = g->r3_lo_hz + width * ((double)i + synth_rng_uniform(r, 0.25, 0.75));
		o->nu = f / g->opt.rate;
		o->ph = synth_rng_uniform(r, 0, 2 * M_PI);
	}
	*rms = SYNTH_NOISE_RMS_MM;
	return SYNTH_NOISE_TERMS;
}

static int overlaps(const synth_gen *g, size_t marker, uint64_t start, uint64_t len)
{
	for (size_t i = 0; i < g->n_gaps; i++) {
		const synth_gap *q = &g->gaps[i];
		/* keep one good frame between holes of a marker */
		if (q->marker == marker && start <= q->start + q->frames && q->start <= start + len)
			return 1;
	}
	return 0;
}

/* Place a hole of len frames in marker, at least one second from either end. 0 if none fits. */
static int place_gap(synth_gen *g, synth_rng *r, size_t marker, uint64_t len)
{
	uint64_t margin = (uint64_t)ceil(g->opt.rate);
	if (g->n_gaps >= SYNTH_MAX_GAPS || g->opt.frames < 2 * margin + len + 1)
		return 0;
	uint64_t span = g->opt.frames - 2 * margin - len;
	for (int tries = 0; tries < 32; tries++) {
		uint64_t start = margin + synth_rng_next(r) % (span + 1);
		if (!overlaps(g, marker, start, len)) {
			g->gaps[g->n_gaps++] = (synth_gap){ marker, start, len };
			return 1;
		}
	}
	return 0;
}

/* Short holes (0.05-0.2 s, two each) in up to four markers; one 1-s hole in the right hand (or
 * another marker not already holed). Deterministic by seed. */
static void make_gaps(synth_gen *g)
{
	if (g->n < 2)
		return;
	synth_rng r;
	synth_rng_seed(&r, g->opt.seed, 5);
	size_t pick[4], np = 0, want = g->n - 1 < 4 ? g->n - 1 : 4;
	while (np < want) {
		size_t m = 1 + (size_t)(synth_rng_next(&r) % (g->n - 1));
		int dup = 0;
		for (size_t i = 0; i < np; i++)
			dup |= pick[i] == m;
		if (!dup)
			pick[np++] = m;
	}
	for (size_t i = 0; i < np; i++)
		for (int h = 0; h < 2; h++) {
			double s = synth_rng_uniform(&r, 0.05, 0.2);
			uint64_t len = (uint64_t)llround(s * g->opt.rate);
			place_gap(g, &r, pick[i], len ? len : 1);
		}
	size_t longm = g->n; /* none yet */
	for (size_t i = 0; i < g->n; i++)
		if (strcmp(g->skel->m[i].name, "RightHand") == 0)
			longm = i;
	for (size_t i = 0; i < np && longm < g->n; i++)
		if (pick[i] == longm)
			longm = g->n;
	for (size_t m = g->n - 1; longm == g->n && m >= 1; m--) {
		int used = 0;
		for (size_t i = 0; i < np; i++)
			used |= pick[i] == m;
		if (!used)
			longm = m;
	}
	if (longm < g->n)
		place_gap(g, &r, longm, (uint64_t)llround(g->opt.rate));
}

synth_gen *synth_gen_create(const synth_skel *skel, const synth_options *opt)
{
	synth_gen *g = calloc(1, sizeof *g);
	if (!g)
		return NULL;
	g->skel = skel;
	g->opt = *opt;
	g->n = skel->n;
	size_t nc = 3 * g->n;
	g->win_n = (size_t)llround(SYNTH_WINDOW_S * opt->rate);
	if (g->win_n < 2)
		g->win_n = 2;
	g->r3_lo_hz = SYNTH_NOISE_LO_HZ;
	g->r3_hi_hz = 0.95 * opt->rate / 2;
	g->o = calloc(nc * (SYNTH_TREMOR_TERMS + SYNTH_NOISE_TERMS), sizeof *g->o);
	g->r2_first = calloc(nc + 1, sizeof *g->r2_first);
	g->r3_first = calloc(nc + 1, sizeof *g->r3_first);
	g->r2_rms = calloc(nc, sizeof *g->r2_rms);
	g->r3_rms = calloc(nc, sizeof *g->r3_rms);
	g->pos = calloc(nc, sizeof *g->pos);
	g->disp = calloc(nc, sizeof *g->disp);
	g->ang = calloc(nc, sizeof *g->ang);
	g->rot = calloc(9 * g->n, sizeof *g->rot);
	if (!g->o || !g->r2_first || !g->r3_first || !g->r2_rms || !g->r3_rms || !g->pos ||
	    !g->disp || !g->ang || !g->rot)
		goto err;
	size_t at = 0;
	for (size_t i = 0; i < g->n; i++) {
		/* one stream per marker: the first n markers do not depend on how many follow */
		synth_rng r;
		synth_rng_seed(&r, opt->seed, 100000 + i);
		for (size_t a = 0; a < 3; a++) {
			size_t c = 3 * i + a;
			g->r2_first[c] = at;
			at += add_tremor(g, at, &skel->m[i], &r, &g->r2_rms[c]);
			g->r3_first[c] = at;
			at += add_noise(g, at, &r, &g->r3_rms[c]);
		}
	}
	g->r2_first[nc] = g->r3_first[nc] = at;
	g->n_osc = at;
	for (size_t i = 0; i < g->n_osc; i++)
		g->o[i].c2 = 2 * cos(2 * M_PI * g->o[i].nu);
	if (opt->gaps)
		make_gaps(g);
	synth_gen_rewind(g);
	return g;
err:
	synth_gen_destroy(&g);
	return NULL;
}

void synth_gen_destroy(synth_gen **gp)
{
	if (!gp || !*gp)
		return;
	synth_gen *g = *gp;
	free(g->o);
	free(g->r2_first);
	free(g->r3_first);
	free(g->r2_rms);
	free(g->r3_rms);
	free(g->pos);
	free(g->disp);
	free(g->ang);
	free(g->rot);
	free(g);
	*gp = NULL;
}

const synth_skel *synth_gen_skel(const synth_gen *g)
{
	return g->skel;
}

const synth_options *synth_gen_options(const synth_gen *g)
{
	return &g->opt;
}

void synth_gen_rewind(synth_gen *g)
{
	g->next = 0;
}

const synth_gap *synth_gen_gaps(const synth_gen *g, size_t *n_gaps)
{
	*n_gaps = g->n_gaps;
	return g->gaps;
}

int synth_gen_next(synth_gen *g, synth_frame *f)
{
	if (g->next >= g->opt.frames)
		return 0;
	uint64_t n = g->next++;
	double t = (double)n / g->opt.rate;
	const synth_skel *s = g->skel;
	synth_skel_pose(s, t, g->root_t, g->ang);
	if (g->opt.still) {
		for (size_t i = 0; i < g->n; i++)
			for (int a = 0; a < 3; a++)
				g->ang[3 * i + a] = s->m[i].is_joint ? s->m[i].rest[a] : 0.0;
		g->root_t[0] = g->root_t[1] = g->root_t[2] = 0;
	}
	synth_skel_fk(s, g->root_t, g->ang, g->rot, g->pos);

	if (n % SYNTH_ANCHOR == 0)
		for (size_t i = 0; i < g->n_osc; i++)
			osc_anchor(&g->o[i], n);
	size_t nc = 3 * g->n;
	for (size_t c = 0; c < nc; c++) {
		double d = 0;
		for (size_t i = g->r2_first[c]; i < g->r2_first[c + 1]; i++) {
			osc *o = &g->o[i];
			d += o->amp * o->s_cur;
			double nx = o->c2 * o->s_cur - o->s_prev;
			o->s_prev = o->s_cur;
			o->s_cur = nx;
		}
		g->disp[c] = d;
		g->pos[c] += d;
	}
	for (size_t i = 0; i < g->n_gaps; i++) {
		const synth_gap *q = &g->gaps[i];
		if (n >= q->start && n < q->start + q->frames)
			for (int a = 0; a < 3; a++)
				g->pos[3 * q->marker + a] = NAN;
	}
	f->index = n;
	f->t = t;
	f->pos = g->pos;
	f->disp = g->disp;
	f->ang = g->ang;
	f->rot = g->rot;
	f->root_t = g->root_t;
	return 1;
}

/* ---- truth JSON ------------------------------------------------------------------------------ */

static void put_num(FILE *out, double x)
{
	if (!isfinite(x)) {
		fputs("null", out);
		return;
	}
	fprintf(out, "%.17g", x); /* a few hundred numbers: synth_out.c's fast form is not needed */
}

static void put_vec3(FILE *out, const double *v)
{
	fputc('[', out);
	for (int a = 0; a < 3; a++) {
		if (a)
			fputc(',', out);
		put_num(out, v[a]);
	}
	fputc(']', out);
}

/* Region-2 terms of one channel as [[hz, amplitude_mm], ...]. */
static void put_terms(FILE *out, const synth_gen *g, size_t c)
{
	fputc('[', out);
	for (size_t i = g->r2_first[c]; i < g->r3_first[c]; i++) {
		if (i > g->r2_first[c])
			fputc(',', out);
		fputc('[', out);
		put_num(out, g->o[i].nu * g->opt.rate);
		fputc(',', out);
		put_num(out, g->o[i].amp);
		fputc(']', out);
	}
	fputc(']', out);
}

int synth_write_truth(const synth_gen *g, FILE *out)
{
	const synth_skel *s = g->skel;
	fprintf(out, "{\"generator\":\"mocap-synth\",\"version\":\"%s\",\"seed\":%llu,", MOCAPD_VERSION,
		(unsigned long long)g->opt.seed);
	fputs("\"rate\":", out);
	put_num(out, g->opt.rate);
	fprintf(out, ",\"frames\":%llu,\"units\":\"mm\",\"still\":%s,", (unsigned long long)g->opt.frames,
		g->opt.still ? "true" : "false");
	fputs("\"noise_floor_hz\":", out);
	put_num(out, SYNTH_NOISE_FLOOR_HZ);
	fprintf(out, ",\"window_n\":%zu,\"region3_hz\":[", g->win_n);
	put_num(out, g->r3_lo_hz);
	fputc(',', out);
	put_num(out, g->r3_hi_hz);
	fputs("],\n\"note\":\"region2/region3 are per-axis RMS (mm) of the tremor and noise added to the"
	      " clean FK position, in global axes; region2_terms lists [hz, amplitude] per axis\",\n"
	      "\"markers\":[\n", out);
	for (size_t i = 0; i < s->n; i++) {
		const synth_marker *m = &s->m[i];
		fprintf(out, "%s{\"name\":\"%s\",\"class\":\"%s\",\"cutoff_hz\":", i ? ",\n" : "", m->name,
			m->cls);
		put_num(out, m->cutoff_hz);
		fputs(",\"parent\":", out);
		if (m->parent >= 0)
			fprintf(out, "\"%s\"", s->m[m->parent].name);
		else
			fputs("null", out);
		fprintf(out, ",\"segment\":%s,\"strength_deg\":", m->is_joint ? "true" : "false");
		put_num(out, m->strength_deg);
		fputs(",\"lever_mm\":", out);
		put_num(out, m->segment_mm);
		fputs(",\"region2\":", out);
		put_vec3(out, &g->r2_rms[3 * i]);
		fputs(",\"region3\":", out);
		put_vec3(out, &g->r3_rms[3 * i]);
		fputs(",\"region2_terms\":[", out);
		for (size_t a = 0; a < 3; a++) {
			if (a)
				fputc(',', out);
			put_terms(out, g, 3 * i + a);
		}
		fputs("]}", out);
	}
	fputs("\n],\n\"gaps\":[", out);
	for (size_t i = 0; i < g->n_gaps; i++) {
		const synth_gap *q = &g->gaps[i];
		fprintf(out, "%s{\"marker\":\"%s\",\"start\":%llu,\"frames\":%llu}", i ? "," : "",
			s->m[q->marker].name, (unsigned long long)q->start, (unsigned long long)q->frames);
	}
	fputs("]}\n", out);
	return ferror(out) ? -EIO : 0;
}
