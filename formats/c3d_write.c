/* formats/c3d_write.c — C3D writer (see c3d_write.h). Section references are to C3D.org's
 * "The C3D File Format User Guide" (Motion Lab Systems, 2008): the header section (one
 * 512-byte block of 256 16-bit words), the parameter section (a 4-byte block header, then group
 * and parameter records linked by their "offset to the next record" word) and the data section
 * (per frame: x, y, z, residual/camera word per point, then the analog samples).
 */
#include "formats/c3d_write.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/textio.h"

#define BLOCK 512
#define MAX_SRC_PARAM_BYTES ((size_t)255 * BLOCK)

typedef struct pbuf {
	unsigned char *d;
	size_t len, cap;
	size_t prev_next;   /* position of the previous record's next-offset word, or 0 */
	int err;
} pbuf;

struct fmt_c3d_writer {
	fmt_c3d_spec spec;
	char **names, **descs;
	float *frames;       /* 4n per frame */
	uint64_t *seq;
	uint64_t nf, cap;
	/* source pass-through */
	unsigned char shdr[BLOCK];
	unsigned char *sparam;   /* the source's parameter section */
	size_t sparam_len;
	unsigned char *sdata;    /* the source's frames */
	uint64_t s_frames;
	size_t s_npoints, s_analog, s_frame_bytes;
	int s_float, s_unsigned;
	int has_src;
};

static void put(pbuf *b, const void *p, size_t n)
{
	if (b->err)
		return;
	if (b->len + n > b->cap) {
		size_t c = b->cap ? b->cap : 4096;
		while (c < b->len + n)
			c *= 2;
		unsigned char *d = realloc(b->d, c);
		if (!d) {
			b->err = -ENOMEM;
			return;
		}
		b->d = d;
		b->cap = c;
	}
	memcpy(b->d + b->len, p, n);
	b->len += n;
}

static void put_u8(pbuf *b, int v)
{
	unsigned char c = (unsigned char)v;
	put(b, &c, 1);
}

static void put_i16(pbuf *b, int v)
{
	unsigned char c[2] = { (unsigned char)(v & 0xff), (unsigned char)((v >> 8) & 0xff) };
	put(b, c, 2);
}

static void put_f32(pbuf *b, float f)
{
	uint32_t u;
	memcpy(&u, &f, 4);
	unsigned char c[4] = { (unsigned char)u, (unsigned char)(u >> 8), (unsigned char)(u >> 16),
			       (unsigned char)(u >> 24) };
	put(b, c, 4);
}

/* Record start: link the previous record's next-offset word to here (User Guide, parameter
 * section: the word gives the distance from itself to the next record). */
static void rec_begin(pbuf *b, const char *name, int gid)
{
	if (b->prev_next && !b->err) {
		size_t d = b->len - b->prev_next;
		b->d[b->prev_next] = (unsigned char)(d & 0xff);
		b->d[b->prev_next + 1] = (unsigned char)(d >> 8);
	}
	size_t n = strlen(name);
	put_u8(b, (int)n);
	put_u8(b, gid);
	put(b, name, n);
	b->prev_next = b->len;
	put_i16(b, 0);
}

static void put_desc(pbuf *b, const char *desc)
{
	size_t n = desc ? strlen(desc) : 0;
	if (n > 255)
		n = 255;
	put_u8(b, (int)n);
	put(b, desc, n);
}

static void group(pbuf *b, int gid, const char *name, const char *desc)
{
	rec_begin(b, name, -gid);
	put_desc(b, desc);
}

static void param_i16(pbuf *b, int gid, const char *name, const int *v, int n, int scalar,
		      const char *desc)
{
	rec_begin(b, name, gid);
	put_u8(b, 2);
	if (scalar) {
		put_u8(b, 0);
	} else {
		put_u8(b, 1);
		put_u8(b, n);
	}
	for (int i = 0; i < n; i++)
		put_i16(b, v[i]);
	put_desc(b, desc);
}

static void param_f32(pbuf *b, int gid, const char *name, float v, const char *desc)
{
	rec_begin(b, name, gid);
	put_u8(b, 4);
	put_u8(b, 0);
	put_f32(b, v);
	put_desc(b, desc);
}

/* char[len][count] (count 0: a single string, one dimension). */
static void param_str(pbuf *b, int gid, const char *name, const char *const *s, size_t count,
		      int array, const char *desc)
{
	size_t len = 1;
	for (size_t i = 0; i < count; i++)
		if (s[i] && strlen(s[i]) > len)
			len = strlen(s[i]);
	if (len > 255)
		len = 255;
	rec_begin(b, name, gid);
	put_u8(b, -1);
	put_u8(b, array ? 2 : 1);
	put_u8(b, (int)len);
	if (array)
		put_u8(b, (int)count);
	for (size_t i = 0; i < (array ? count : 1); i++) {
		char cell[256];
		memset(cell, ' ', len);
		size_t l = s[i] ? strlen(s[i]) : 0;
		memcpy(cell, s[i] ? s[i] : "", l < len ? l : len);
		put(b, cell, len);
	}
	put_desc(b, desc);
}

/* A label list in chunks of 255: NAME, NAME2, NAME3... (as POINT:LABELS2 of the Guide). */
static void param_list(pbuf *b, int gid, const char *name, char *const *s, size_t n,
		       const char *desc)
{
	for (size_t k = 0, part = 1; k < n || (n == 0 && part == 1); k += 255, part++) {
		char nm[32];
		if (part == 1)
			snprintf(nm, sizeof(nm), "%s", name);
		else
			snprintf(nm, sizeof(nm), "%s%zu", name, part);
		size_t c = n - k < 255 ? n - k : 255;
		param_str(b, gid, nm, (const char *const *)s + k, c, 1, desc);
		if (n == 0)
			break;
	}
}

static uint16_t u16(const unsigned char *p)
{
	return (uint16_t)(p[0] | p[1] << 8);
}

static float f32(const unsigned char *p)
{
	uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
		     (uint32_t)p[3] << 24;
	float f;
	memcpy(&f, &u, 4);
	return f;
}

/* ---- the source ---- */

static int load_src(fmt_c3d_writer *w, const char *src, fmt_error *err)
{
	FILE *f = fopen(src, "rb");
	if (!f) {
		fmt_err_set(err, "%s: %s", src, strerror(errno));
		return -errno;
	}
	int rc = -EINVAL;
	unsigned char ph[4];
	if (fread(w->shdr, 1, BLOCK, f) != BLOCK || w->shdr[1] != 0x50 || w->shdr[0] < 2) {
		fmt_err_set(err, "%s: offset 0: not a C3D header", src);
		goto out;
	}
	long pstart = (long)(w->shdr[0] - 1) * BLOCK;
	if (fseek(f, pstart, SEEK_SET) != 0 || fread(ph, 1, 4, f) != 4) {
		fmt_err_set(err, "%s: offset %ld: no parameter section", src, pstart);
		goto out;
	}
	if (ph[3] != 84) {
		fmt_err_set(err, "%s: offset %ld: processor %d: only Intel (84) C3D files pass their "
			    "groups and analog data through", src, pstart + 3, ph[3]);
		rc = -ENOTSUP;
		goto out;
	}
	w->sparam_len = (size_t)ph[2] * BLOCK;
	w->sparam = malloc(w->sparam_len ? w->sparam_len : 1);
	if (!w->sparam || fseek(f, pstart, SEEK_SET) != 0 ||
	    fread(w->sparam, 1, w->sparam_len, f) != w->sparam_len) {
		fmt_err_set(err, "%s: offset %ld: parameter section cut short", src, pstart);
		goto out;
	}
	float scale = f32(w->shdr + 12);
	w->s_float = scale < 0;
	w->s_npoints = u16(w->shdr + 2);
	w->s_analog = u16(w->shdr + 4);
	unsigned first = u16(w->shdr + 6), last = u16(w->shdr + 8), dstart = u16(w->shdr + 16);
	w->s_frames = last >= first ? last - first + 1u : 0;
	w->s_frame_bytes = (w->s_npoints * 4 + w->s_analog) * (w->s_float ? 4 : 2);
	/* ANALOG:FORMAT "UNSIGNED" */
	const unsigned char *p = w->sparam;
	size_t pos = 4;
	int analog_gid = 0;
	while (pos + 4 <= w->sparam_len) {
		int nl = abs((signed char)p[pos]), gid = (signed char)p[pos + 1];
		if (nl == 0 || pos + 4 + (size_t)nl > w->sparam_len)
			break;
		char name[128];
		memcpy(name, p + pos + 2, (size_t)nl);
		name[nl] = '\0';
		size_t op = pos + 2 + (size_t)nl;
		int next = (int16_t)u16(p + op);
		if (gid < 0 && strcasecmp(name, "ANALOG") == 0)
			analog_gid = -gid;
		if (gid > 0 && gid == analog_gid && strcasecmp(name, "FORMAT") == 0 &&
		    op + 6 <= w->sparam_len && (signed char)p[op + 2] == -1) {
			size_t nd = p[op + 3], dp = op + 4 + nd;
			size_t l = nd ? p[op + 4] : 0;
			if (dp + l <= w->sparam_len && l >= 8 && strncasecmp((const char *)p + dp,
									 "UNSIGNED", 8) == 0)
				w->s_unsigned = 1;
		}
		if (next <= 0)
			break;
		pos = op + (size_t)next;
	}
	if (w->s_analog && w->s_frames) {
		if (w->s_frames > SIZE_MAX / w->s_frame_bytes ||
		    !(w->sdata = malloc((size_t)w->s_frames * w->s_frame_bytes))) {
			fmt_err_set(err, "%s: out of memory for the analog data", src);
			rc = -ENOMEM;
			goto out;
		}
		long doff = (long)(dstart ? dstart - 1 : 0) * BLOCK;
		if (!dstart || fseek(f, doff, SEEK_SET) != 0 ||
		    fread(w->sdata, 1, (size_t)w->s_frames * w->s_frame_bytes, f) !=
			    (size_t)w->s_frames * w->s_frame_bytes) {
			fmt_err_set(err, "%s: offset %ld: data section shorter than %llu frames", src,
				    doff, (unsigned long long)w->s_frames);
			goto out;
		}
	}
	w->has_src = 1;
	rc = 0;
out:
	fclose(f);
	return rc;
}

/* Size of the record at pos of the source parameter section (computed from its fields, so the
 * last record, whose next-offset is 0, is sized too), or 0 when malformed. */
static size_t src_record_size(const fmt_c3d_writer *w, size_t pos)
{
	const unsigned char *p = w->sparam;
	size_t L = w->sparam_len, nl = (size_t)abs((signed char)p[pos]);
	int gid = (signed char)p[pos + 1];
	size_t q = pos + 2 + nl + 2;
	if (q > L)
		return 0;
	if (gid > 0) {
		if (q + 2 > L)
			return 0;
		int type = (signed char)p[q];
		size_t nd = p[q + 1], cnt = 1;
		if (q + 2 + nd > L)
			return 0;
		for (size_t d = 0; d < nd; d++)
			cnt *= p[q + 2 + d];
		q += 2 + nd + cnt * (size_t)abs(type);
	}
	if (q + 1 > L || q + 1 + p[q] > L)
		return 0;
	return q + 1 + p[q] - pos;
}

fmt_c3d_writer *fmt_c3d_writer_create(const fmt_c3d_spec *spec, fmt_error *err)
{
	if (spec->n == 0 || spec->n > 65535 || !(spec->rate > 0) || !isfinite(spec->rate)) {
		fmt_err_set(err, "C3D: %zu points at %g Hz cannot be written (1..65535 points)",
			    spec->n, spec->rate);
		return NULL;
	}
	fmt_c3d_writer *w = calloc(1, sizeof(*w));
	if (!w)
		goto nomem;
	w->spec = *spec;
	w->names = calloc(spec->n, sizeof(char *));
	w->descs = calloc(spec->n, sizeof(char *));
	if (!w->names || !w->descs)
		goto nomem;
	for (size_t i = 0; i < spec->n; i++) {
		size_t l = strlen(spec->names[i]);
		if (l == 0 || l > 255) {
			fmt_err_set(err, "C3D: point label '%.40s' is not 1..255 bytes", spec->names[i]);
			fmt_c3d_writer_destroy(&w);
			return NULL;
		}
		w->names[i] = strdup(spec->names[i]);
		w->descs[i] = strdup(spec->descs && spec->descs[i] ? spec->descs[i] : "");
		if (!w->names[i] || !w->descs[i])
			goto nomem;
	}
	w->spec.names = NULL;
	w->spec.descs = NULL;
	if (spec->src && load_src(w, spec->src, err) < 0) {
		fmt_c3d_writer_destroy(&w);
		return NULL;
	}
	return w;
nomem:
	fmt_err_set(err, "C3D: out of memory");
	fmt_c3d_writer_destroy(&w);
	return NULL;
}

int fmt_c3d_writer_frame(fmt_c3d_writer *w, uint64_t seq, const float *xyzr)
{
	size_t per = 4 * w->spec.n;
	if (w->nf == w->cap) {
		uint64_t c = w->cap ? 2 * w->cap : 256;
		if (c > SIZE_MAX / sizeof(float) / per)
			return -ENOMEM;
		float *f = realloc(w->frames, (size_t)c * per * sizeof(float));
		if (!f)
			return -ENOMEM;
		w->frames = f;
		uint64_t *s = realloc(w->seq, (size_t)c * sizeof(uint64_t));
		if (!s)
			return -ENOMEM;
		w->seq = s;
		w->cap = c;
	}
	memcpy(w->frames + (size_t)w->nf * per, xyzr, per * sizeof(float));
	w->seq[w->nf++] = seq;
	return 0;
}

/* POINT parameters this writer writes itself; the source's other POINT parameters (X_SCREEN,
 * Y_SCREEN, ANGLES, ...) pass through. */
static int rewritten_point_param(const char *nm)
{
	static const char *const own[] = { "USED", "SCALE", "RATE", "DATA_START", "FRAMES",
					   "LONG_FRAMES", "UNITS", "SCALARS" };
	for (size_t i = 0; i < sizeof(own) / sizeof(own[0]); i++)
		if (!strcasecmp(nm, own[i]))
			return 1;
	return !strncasecmp(nm, "LABELS", 6) || !strncasecmp(nm, "DESCRIPTIONS", 12);
}

static int unused_gid(const int *used)
{
	for (int g = 1; g < 128; g++)
		if (!used[g])
			return g;
	return 0;
}

/* The parameter section (without its 4-byte block header). */
static int build_params(fmt_c3d_writer *w, pbuf *b, int data_start, fmt_error *err)
{
	int used[128] = { 0 }, point_gid = 0, trial_gid = 0;
	if (w->has_src) {
		for (size_t pos = 4; pos + 4 <= w->sparam_len;) {
			int nl = abs((signed char)w->sparam[pos]), gid = (signed char)w->sparam[pos + 1];
			if (nl == 0)
				break;
			size_t sz = src_record_size(w, pos);
			if (!sz)
				break;
			if (gid < 0) {
				used[-gid] = 1;
				char nm[128];
				memcpy(nm, w->sparam + pos + 2, (size_t)nl);
				nm[nl] = '\0';
				if (!strcasecmp(nm, "POINT"))
					point_gid = -gid;
				if (!strcasecmp(nm, "TRIAL"))
					trial_gid = -gid;
			}
			int next = (int16_t)u16(w->sparam + pos + 2 + (size_t)nl);
			if (next <= 0)
				break;
			pos += 2 + (size_t)nl + (size_t)next;
		}
	}
	if (!point_gid)
		used[point_gid = unused_gid(used)] = 1;
	int new_trial = !trial_gid;
	if (!trial_gid)
		used[trial_gid = unused_gid(used)] = 1;
	int mgid = unused_gid(used);
	if (!mgid) {
		fmt_err_set(err, "C3D: the source uses all 127 group ids");
		return -E2BIG;
	}
	size_t n = w->spec.n;
	uint64_t nf = w->nf;
	group(b, point_gid, "POINT", "3-D point parameters");
	int v = (int)n;
	param_i16(b, point_gid, "USED", &v, 1, 1, "number of points per frame");
	param_f32(b, point_gid, "SCALE", -1.0f, "negative: floating-point data");
	param_f32(b, point_gid, "RATE", (float)w->spec.rate, "frames per second");
	v = data_start;
	param_i16(b, point_gid, "DATA_START", &v, 1, 1, "first block of the data section");
	v = nf <= 65535 ? (int)nf : 65535;
	param_i16(b, point_gid, "FRAMES", &v, 1, 1, "number of frames");
	if (nf > 65535)
		param_f32(b, point_gid, "LONG_FRAMES", (float)nf, "number of frames");
	const char *mm = "mm";
	param_str(b, point_gid, "UNITS", &mm, 1, 0, "unit of the coordinates");
	param_list(b, point_gid, "LABELS", w->names, n, "point labels");
	param_list(b, point_gid, "DESCRIPTIONS", w->descs, n, "point descriptions");
	if (w->spec.n_speed)
		param_list(b, point_gid, "SCALARS", w->names + (n - w->spec.n_speed), w->spec.n_speed,
			   "speed points: X speed mm/s, Y change of speed mm/s^2");
	/* pass-through: everything but the POINT group and TRIAL's frame fields */
	if (w->has_src) {
		for (size_t pos = 4; pos + 4 <= w->sparam_len;) {
			int nl = abs((signed char)w->sparam[pos]), gid = (signed char)w->sparam[pos + 1];
			if (nl == 0)
				break;
			size_t sz = src_record_size(w, pos);
			if (!sz)
				break;
			char nm[128];
			memcpy(nm, w->sparam + pos + 2, (size_t)nl);
			nm[nl] = '\0';
			int g = gid < 0 ? -gid : gid;
			int skip = (g == point_gid && (gid < 0 || rewritten_point_param(nm))) ||
				   (gid > 0 && g == trial_gid && (!strcasecmp(nm, "ACTUAL_START_FIELD") ||
								   !strcasecmp(nm, "ACTUAL_END_FIELD")));
			if (!skip && g != 0) {
				rec_begin(b, nm, gid);
				/* rec_begin wrote name, gid and a fresh next word: append the rest as is */
				size_t rest = 2 + (size_t)nl + 2;
				put(b, w->sparam + pos + rest, sz - rest);
				/* keep the lock flag (negative name length) of the source */
				if ((signed char)w->sparam[pos] < 0 && !b->err)
					b->d[b->prev_next - 2 - (size_t)nl] = w->sparam[pos];
			}
			int next = (int16_t)u16(w->sparam + pos + 2 + (size_t)nl);
			if (next <= 0)
				break;
			pos += 2 + (size_t)nl + (size_t)next;
		}
	}
	if (new_trial)
		group(b, trial_gid, "TRIAL", "trial parameters");
	int sf[2] = { 1, 0 }, ef[2] = { (int)(nf & 0xffff), (int)(nf >> 16) };
	param_i16(b, trial_gid, "ACTUAL_START_FIELD", sf, 2, 0, "first frame (low, high word)");
	param_i16(b, trial_gid, "ACTUAL_END_FIELD", ef, 2, 0, "last frame (low, high word)");
	group(b, mgid, "MOCAPD", "written by mocap-clean");
	const char *cr = w->spec.creator ? w->spec.creator : "mocapd";
	param_str(b, mgid, "CREATOR", &cr, 1, 0, "program");
	const char *res = "residual 0 = measured, 1 = gap-filled (interpolated, camera mask 0), "
			  "-1 = missing";
	param_str(b, mgid, "RESIDUALS", &res, 1, 0, "meaning of the residual word");
	if (w->spec.n_speed) {
		const char *sp = "point <marker>_speed: X = speed (mm/s), Y = change of speed "
				 "(mm/s^2), Z = 0; residual as the marker's";
		param_str(b, mgid, "SPEED_LAYOUT", &sp, 1, 0, "speed points");
	}
	return b->err;
}

int fmt_c3d_writer_finish(fmt_c3d_writer *w, FILE *f, fmt_error *err)
{
	size_t n = w->spec.n;
	pbuf b = { 0 };
	/* The parameter section's size decides DATA_START, which is inside it: build twice. */
	int nblocks = 1, rc = 0;
	for (int pass = 0; pass < 3; pass++) {
		free(b.d);
		memset(&b, 0, sizeof(b));
		unsigned char ph[4] = { 1, 0x50, 0, 84 };
		put(&b, ph, 4);
		if ((rc = build_params(w, &b, 2 + nblocks, err)) < 0)
			break;
		int need = (int)((b.len + BLOCK - 1) / BLOCK);
		if (need > 255) {
			fmt_err_set(err, "C3D: parameter section of %zu bytes is more than 255 blocks",
				    b.len);
			rc = -E2BIG;
			break;
		}
		if (need == nblocks)
			break;
		nblocks = need;
	}
	if (rc < 0 || b.err) {
		if (!rc)
			fmt_err_set(err, "C3D: out of memory");
		free(b.d);
		return rc < 0 ? rc : -ENOMEM;
	}
	b.d[2] = (unsigned char)nblocks;
	size_t analog = w->has_src ? w->s_analog : 0;
	/* header section */
	unsigned char h[BLOCK];
	memset(h, 0, sizeof(h));
	pbuf hb = { 0 };
	put_u8(&hb, 2);
	put_u8(&hb, 0x50);
	put_i16(&hb, (int)n);
	put_i16(&hb, (int)analog);
	put_i16(&hb, 1);
	put_i16(&hb, w->nf <= 65535 ? (int)w->nf : 65535);
	put_i16(&hb, 0);
	put_f32(&hb, -1.0f);
	put_i16(&hb, 2 + nblocks);
	put_i16(&hb, w->has_src ? u16(w->shdr + 18) : 0);
	put_f32(&hb, (float)w->spec.rate);
	if (hb.err) {
		free(b.d);
		fmt_err_set(err, "C3D: out of memory");
		return -ENOMEM;
	}
	memcpy(h, hb.d, hb.len);
	free(hb.d);
	if (w->has_src)
		memcpy(h + 298, w->shdr + 298, 468 - 298); /* words 150..234: the event block */
	int bad = fwrite(h, 1, BLOCK, f) != BLOCK;
	size_t plen = (size_t)nblocks * BLOCK;
	unsigned char *pad = calloc(1, plen);
	if (pad) {
		memcpy(pad, b.d, b.len);
		bad |= fwrite(pad, 1, plen, f) != plen;
	}
	free(b.d);
	if (!pad) {
		fmt_err_set(err, "C3D: out of memory");
		return -ENOMEM;
	}
	free(pad);
	/* data section */
	size_t fl = 4 * n + analog;
	float *row = malloc((fl ? fl : 1) * sizeof(float));
	unsigned char *ob = malloc((fl ? fl : 1) * 4);
	if (!row || !ob) {
		free(row);
		free(ob);
		fmt_err_set(err, "C3D: out of memory");
		return -ENOMEM;
	}
	uint64_t bytes = 0;
	for (uint64_t k = 0; k < w->nf && !bad; k++) {
		memcpy(row, w->frames + (size_t)k * 4 * n, 4 * n * sizeof(float));
		if (analog) {
			uint64_t s = w->seq[k];
			const unsigned char *src = s < w->s_frames ?
				w->sdata + (size_t)s * w->s_frame_bytes +
					w->s_npoints * 4 * (w->s_float ? 4 : 2) : NULL;
			for (size_t a = 0; a < analog; a++) {
				if (!src)
					row[4 * n + a] = 0;
				else if (w->s_float)
					row[4 * n + a] = f32(src + 4 * a);
				else
					row[4 * n + a] = w->s_unsigned ? (float)u16(src + 2 * a) :
									 (float)(int16_t)u16(src + 2 * a);
			}
		}
		for (size_t i = 0; i < fl; i++) {
			uint32_t u;
			memcpy(&u, &row[i], 4);
			ob[4 * i] = (unsigned char)u;
			ob[4 * i + 1] = (unsigned char)(u >> 8);
			ob[4 * i + 2] = (unsigned char)(u >> 16);
			ob[4 * i + 3] = (unsigned char)(u >> 24);
		}
		bad |= fwrite(ob, 1, 4 * fl, f) != 4 * fl;
		bytes += 4 * fl;
	}
	free(row);
	free(ob);
	/* pad the data section to whole blocks */
	static const unsigned char zero[BLOCK];
	size_t tail = (size_t)(bytes % BLOCK);
	if (tail && !bad)
		bad |= fwrite(zero, 1, BLOCK - tail, f) != BLOCK - tail;
	if (bad) {
		fmt_err_set(err, "C3D: write error");
		return -EIO;
	}
	return 0;
}

void fmt_c3d_writer_destroy(fmt_c3d_writer **wp)
{
	if (!wp || !*wp)
		return;
	fmt_c3d_writer *w = *wp;
	for (size_t i = 0; i < w->spec.n; i++) {
		if (w->names)
			free(w->names[i]);
		if (w->descs)
			free(w->descs[i]);
	}
	free(w->names);
	free(w->descs);
	free(w->frames);
	free(w->seq);
	free(w->sparam);
	free(w->sdata);
	free(w);
	*wp = NULL;
}
