/* formats/xdf_mocap.c — the XDF back-end of fmt_reader: one motion-capture stream of an XDF
 * file as marker frames.
 *
 * Which stream: fmt_options.stream names it; otherwise the only MoCap stream of the file (type
 * "MoCap", case-insensitive, or channel meta-data that name marker coordinates). Channels to
 * markers, after LSL's meta-data conventions for MoCap (desc/channels/channel with <label>,
 * <marker>, <type> and <unit>): a channel whose <type> is "PositionX"/"Position X" (Y, Z; any
 * case) is that axis of the marker named by <marker>, or by its label without the axis suffix;
 * without types, labels ending in a separator and x/y/z ("LASI_X", "LASI.x", "LASI x") name
 * the marker; a MoCap stream without channel meta-data is read as x,y,z triples M1, M2, ...
 * Other channels (orientation, confidence, ...) are ignored. Units from <unit> (mm,
 * millimeters, cm, centimeters, m, meters, in, inches); none declared: fmt_options.units or mm,
 * reported as assumed.
 *
 * Frames: on the grid t0 + k / rate (rate = nominal_srate, or fmt_options.rate, which an
 * irregular stream needs), t0 the first sample's synchronised time stamp. Each grid slot takes
 * the sample nearest to it within half a period; a slot without one is a frame of missing
 * markers, so dropped or irregular samples become gaps. t is the synchronised LSL time.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/reader_priv.h"
#include "formats/textio.h"
#include "formats/xdf.h"

typedef struct xm_state {
	fmt_xdf *x;
	const fmt_xdf_stream *s;
	size_t *chan;          /* 3 per marker: channel index of x, y, z */
	double scale;          /* mm per unit */
	double rate, t0;
	uint64_t n_frames, k;
	uint64_t j;            /* next sample to consider */
} xm_state;

/* Axis of a channel type "PositionX", "Position_X", "position x": 0..2, or -1. */
static int type_axis(const char *t)
{
	if (!t || strncasecmp(t, "position", 8) != 0)
		return -1;
	const char *p = t + 8;
	while (*p == ' ' || *p == '_' || *p == '-')
		p++;
	if (p[0] && !p[1]) {
		int c = tolower((unsigned char)p[0]);
		if (c >= 'x' && c <= 'z')
			return c - 'x';
	}
	return -1;
}

/* Axis from a label suffix "<sep>x": 0..2 and the stem length, or -1. */
static int label_axis(const char *l, size_t *stem)
{
	size_t n = l ? strlen(l) : 0;
	if (n < 3)
		return -1;
	int c = tolower((unsigned char)l[n - 1]);
	char sep = l[n - 2];
	if (c < 'x' || c > 'z' || !(sep == '_' || sep == '.' || sep == ' ' || sep == '-' || sep == ':'))
		return -1;
	*stem = n - 2;
	return c - 'x';
}

/* Map channels to markers. Returns the number of markers (0: none found) and, when names is
 * not NULL, fills names[m] (malloc'd) and chan[3m+a]. -EPROTO with err when a marker misses an
 * axis or has one twice; -ENOMEM. */
static long map_channels(const fmt_xdf *x, const fmt_xdf_stream *s, char **names, size_t *chan,
			 fmt_error *err)
{
	if (s->format == FMT_XDF_STRING)
		return 0;
	size_t nm = 0, nc = s->n_channels;
	int has_meta = s->label != NULL;
	if (!has_meta) {
		if (strcasecmp(s->type, "mocap") != 0 || nc % 3 != 0)
			return 0;
		if (names)
			for (size_t m = 0; m < nc / 3; m++) {
				char b[32];
				snprintf(b, sizeof(b), "M%zu", m + 1);
				if (!(names[m] = strdup(b)))
					return -ENOMEM;
				for (int a = 0; a < 3; a++)
					chan[3 * m + (size_t)a] = 3 * m + (size_t)a;
			}
		return (long)(nc / 3);
	}
	/* local table of (name, axis mask) in first-seen order */
	char **nm_names = calloc(nc, sizeof(char *));
	size_t *nm_chan = malloc(3 * nc * sizeof(size_t));
	unsigned char *mask = calloc(nc, 1);
	long rc = -ENOMEM;
	if (!nm_names || !nm_chan || !mask)
		goto out;
	for (size_t ch = 0; ch < nc; ch++) {
		size_t stem = 0;
		int axis = type_axis(s->ch_type[ch]);
		char nbuf[256];
		if (axis >= 0) {
			const char *src = s->ch_marker[ch] ? s->ch_marker[ch] : s->label[ch];
			size_t st;
			if (!s->ch_marker[ch] && src && label_axis(src, &st) >= 0)
				snprintf(nbuf, sizeof(nbuf), "%.*s", (int)st, src);
			else if (src)
				snprintf(nbuf, sizeof(nbuf), "%s", src);
			else
				snprintf(nbuf, sizeof(nbuf), "M%zu", ch / 3 + 1);
		} else if (!s->ch_type[ch] && (axis = label_axis(s->label[ch], &stem)) >= 0) {
			snprintf(nbuf, sizeof(nbuf), "%.*s", (int)stem, s->label[ch]);
		} else {
			continue;
		}
		size_t m;
		for (m = 0; m < nm; m++)
			if (strcmp(nm_names[m], nbuf) == 0)
				break;
		if (m == nm) {
			if (!(nm_names[nm] = strdup(nbuf)))
				goto out;
			nm++;
		}
		if (mask[m] & (1u << axis)) {
			fmt_err_set(err, "%s: stream '%s': marker '%s' has two %c channels", x->path,
				    s->name, nbuf, 'X' + axis);
			rc = -EPROTO;
			goto out;
		}
		mask[m] |= (unsigned char)(1u << axis);
		nm_chan[3 * m + (size_t)axis] = ch;
	}
	for (size_t m = 0; m < nm; m++)
		if (mask[m] != 7) {
			int a = !(mask[m] & 1) ? 0 : !(mask[m] & 2) ? 1 : 2;
			fmt_err_set(err, "%s: stream '%s': marker '%s' has no %c channel", x->path,
				    s->name, nm_names[m], 'X' + a);
			rc = -EPROTO;
			goto out;
		}
	if (names) {
		for (size_t m = 0; m < nm; m++) {
			names[m] = nm_names[m];
			nm_names[m] = NULL;
		}
		memcpy(chan, nm_chan, 3 * nm * sizeof(size_t));
	}
	rc = (long)nm;
out:
	if (nm_names)
		for (size_t m = 0; m < nc; m++)
			free(nm_names[m]);
	free(nm_names);
	free(nm_chan);
	free(mask);
	return rc;
}

static int is_mocap(const fmt_xdf *x, const fmt_xdf_stream *s)
{
	if (s->format == FMT_XDF_STRING)
		return 0;
	if (strcasecmp(s->type, "mocap") == 0)
		return 1;
	fmt_error e;
	return map_channels(x, s, NULL, NULL, &e) > 0;
}

int fmt_xdf_is_mocap(const fmt_xdf *x, const fmt_xdf_stream *s)
{
	return is_mocap(x, s);
}

static double unit_scale(const char *u)
{
	static const struct { const char *n; double mm; } t[] = {
		{ "mm", 1 }, { "millimeters", 1 }, { "millimetres", 1 }, { "millimeter", 1 },
		{ "cm", 10 }, { "centimeters", 10 }, { "centimetres", 10 }, { "centimeter", 10 },
		{ "m", 1000 }, { "meters", 1000 }, { "metres", 1000 }, { "meter", 1000 },
		{ "in", 25.4 }, { "inches", 25.4 }, { "inch", 25.4 },
	};
	for (size_t i = 0; i < sizeof(t) / sizeof(t[0]); i++)
		if (strcasecmp(u, t[i].n) == 0)
			return t[i].mm;
	return 0;
}

static const char *short_unit(double mm)
{
	return mm == 1 ? "mm" : mm == 10 ? "cm" : mm == 1000 ? "m" : "in";
}

static void list_streams(const fmt_xdf *x, char *out, size_t n)
{
	size_t k = 0;
	out[0] = '\0';
	for (size_t i = 0; i < x->n_streams && k + 1 < n; i++) {
		int w = snprintf(out + k, n - k, "%s'%s' (%s)", i ? ", " : "", x->streams[i].name,
				 x->streams[i].type);
		if (w < 0)
			break;
		k += (size_t)w < n - k ? (size_t)w : n - k - 1;
	}
}

static int xm_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	xm_state *st = calloc(1, sizeof(*st));
	if (!st)
		return -ENOMEM;
	r->state = st;
	fmt_xdf_opts xo = { .dejitter = opt->dejitter };
	st->x = fmt_xdf_load(r->path, &xo, err);
	if (!st->x)
		return -EPROTO;
	const fmt_xdf *x = st->x;
	char list[300];
	list_streams(x, list, sizeof(list));
	size_t nmoc = 0;
	for (size_t i = 0; i < x->n_streams; i++) {
		if (opt->stream && strcmp(x->streams[i].name, opt->stream) == 0) {
			st->s = &x->streams[i];
			break;
		}
	}
	if (st->s && !is_mocap(x, st->s)) {
		fmt_err_set(err, "%s: stream '%s' (%s, %s) carries no marker positions", r->path,
			    st->s->name, st->s->type, fmt_xdf_format_name(st->s->format));
		return -EPROTO;
	}
	if (!st->s) {
		for (size_t i = 0; i < x->n_streams; i++)
			if (is_mocap(x, &x->streams[i])) {
				nmoc++;
				if (!st->s)
					st->s = &x->streams[i];
			}
		if (nmoc != 1) {
			fmt_err_set(err, "%s: %s motion-capture stream%s; pick one with --stream NAME "
				    "(streams: %s)", r->path, nmoc ? "more than one" : "no",
				    nmoc ? "s" : "", list[0] ? list : "none");
			return -EPROTO;
		}
	}
	const fmt_xdf_stream *s = st->s;
	long nm = map_channels(x, s, NULL, NULL, err);
	if (nm < 0)
		return (int)nm;
	if (nm == 0) {
		fmt_err_set(err, "%s: stream '%s': no channel names a marker coordinate (%zu channels "
			    "without X/Y/Z meta-data)", r->path, s->name, s->n_channels);
		return -EPROTO;
	}
	int rc = fmt_reader_alloc_markers(r, (size_t)nm, 0, err);
	if (rc < 0)
		return rc;
	st->chan = malloc(3 * (size_t)nm * sizeof(size_t));
	if (!st->chan)
		return -ENOMEM;
	if ((rc = (int)map_channels(x, s, r->names, st->chan, err)) < 0)
		return rc;
	size_t a, b;
	if (fmt_reader_find_duplicate(r, &a, &b) == -EEXIST) {
		fmt_err_set(err, "%s: stream '%s': marker '%s' twice", r->path, s->name, r->names[a]);
		return -EEXIST;
	}
	(void)b;
	/* units: the first position channel that declares one; all must agree */
	const char *unit = NULL;
	for (long m = 0; s->ch_unit && m < nm; m++)
		for (int k = 0; k < 3; k++) {
			const char *u = s->ch_unit[st->chan[3 * m + k]];
			if (!u)
				continue;
			if (!(unit_scale(u) > 0)) {
				fmt_err_set(err, "%s: stream '%s': channel %zu: unit '%s' is not a length "
					    "(mm, cm, m, in)", r->path, s->name, st->chan[3 * m + k] + 1, u);
				return -EPROTO;
			}
			if (unit && unit_scale(unit) != unit_scale(u)) {
				fmt_err_set(err, "%s: stream '%s': channels in both '%s' and '%s'", r->path,
					    s->name, unit, u);
				return -EPROTO;
			}
			unit = u;
		}
	if (unit) {
		st->scale = unit_scale(unit);
		fmt_reader_set_units(r, short_unit(st->scale));
	} else {
		r->info.units_assumed = 1;
		st->scale = opt->units ? fmt_units_mm(opt->units) : 1.0;
	}
	st->rate = opt->rate > 0 ? opt->rate : s->srate;
	if (!(st->rate > 0)) {
		fmt_err_set(err, "%s: stream '%s' has an irregular rate (nominal_srate 0): give --rate",
			    r->path, s->name);
		return -EPROTO;
	}
	r->info.rate = st->rate;
	if (s->n_samples) {
		double span = s->t[s->n_samples - 1] - s->t[0];
		double nf = floor(span * st->rate + 0.5) + 1;
		if (!(span >= 0) || nf > 10.0 * (double)s->n_samples + 10 ||
		    nf > (double)FMT_MAX_FRAMES) {
			fmt_err_set(err, "%s: stream '%s': %llu samples spread over %.6g s at %g Hz: the "
				    "time stamps jump (a clock reset the offsets do not explain?)",
				    r->path, s->name, (unsigned long long)s->n_samples, span, st->rate);
			return -EPROTO;
		}
		st->n_frames = (uint64_t)nf;
		st->t0 = s->t[0];
	}
	r->info.n_frames = st->n_frames;
	return 0;
}

static int xm_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	(void)err;
	xm_state *st = r->state;
	if (st->k >= st->n_frames)
		return 0;
	const fmt_xdf_stream *s = st->s;
	double tk = st->t0 + (double)st->k / st->rate, half = 0.5 / st->rate;
	/* skip samples before this slot (and any that step backwards) */
	while (st->j < s->n_samples && s->t[st->j] < tk - half)
		st->j++;
	uint64_t best = UINT64_MAX;
	for (uint64_t j = st->j; j < s->n_samples && s->t[j] <= tk + half; j++)
		if (best == UINT64_MAX || fabs(s->t[j] - tk) < fabs(s->t[best] - tk))
			best = j;
	size_t nm = r->info.n_markers;
	if (best == UINT64_MAX) {
		for (size_t i = 0; i < 3 * nm; i++)
			pos[i] = NAN;
	} else {
		const double *v = s->values + (size_t)best * s->n_channels;
		for (size_t i = 0; i < 3 * nm; i++) {
			double val = v[st->chan[i]] * st->scale;
			pos[i] = isfinite(val) ? val : NAN;
		}
		st->j = best + 1;
	}
	*t = tk;
	st->k++;
	return 1;
}

static void xm_close(fmt_reader *r)
{
	xm_state *st = r->state;
	if (!st)
		return;
	fmt_xdf_destroy(&st->x);
	free(st->chan);
	free(st);
	r->state = NULL;
}

const fmt_backend fmt_xdf_backend = { FMT_XDF, xm_open, xm_next, xm_close };
