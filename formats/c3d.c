/* formats/c3d.c — C3D reader (C3D.org "The C3D File Format User Guide"): 512-byte header block,
 * parameter section (groups, parameters), then fixed-size frames of points (x, y, z, residual)
 * followed by analog samples (skipped). Processors 84 Intel (LE IEEE), 85 DEC (LE words, VAX F
 * floats), 86 MIPS (BE IEEE); float data when the scale is negative, else int16 * scale; a
 * negative residual = missing. Every offset and size is checked against the file size before
 * it is read; frames are read with pread, whole frames at a time into a read-ahead buffer of
 * C3D_READ_AHEAD bytes (at least one frame). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "formats/reader_priv.h"
#include "formats/textio.h"

enum { PROC_INTEL = 84, PROC_DEC = 85, PROC_MIPS = 86 };
#define C3D_BLOCK 512
#define C3D_MAX_PARAMS 8192
#define C3D_READ_AHEAD ((size_t)256 << 10)

typedef struct c3d_param {
	int group;                  /* group id (1..127) */
	char name[128];             /* parameter name, upper case as written */
	int type;                   /* -1 char, 1 byte, 2 int16, 4 float */
	int ndim;                   /* 0 = scalar */
	int dim[8];                 /* dimensions, first varies fastest */
	const unsigned char *data;  /* into the parameter buffer */
	size_t size;                /* bytes of data */
	off_t off;                  /* file offset of the record (for errors) */
} c3d_param;

typedef struct c3d_state {
	int fd;                     /* the file */
	off_t size;                 /* file size */
	int proc;                   /* PROC_* */
	int is_float;               /* point data as floats (scale < 0) */
	double scale;               /* mm per integer unit (int data) */
	double unit;                /* mm per POINT:UNITS unit */
	size_t npoints;             /* points per frame */
	size_t analog_words;        /* analog values per frame (skipped) */
	off_t data_off;             /* offset of frame 0 */
	size_t frame_bytes;         /* bytes per frame */
	uint64_t n_frames;          /* frames to read */
	uint64_t frame;             /* next frame */
	unsigned char *buf;         /* buf_frames frames read ahead */
	size_t buf_frames;          /* capacity of buf in frames (>= 1) */
	uint64_t buf_first;         /* index of the frame at buf */
	size_t buf_have;            /* frames in buf */
	unsigned char *pbuf;        /* parameter section */
	c3d_param *params;          /* parsed records */
	size_t nparams;
	char groups[128][128];      /* group names by id */
} c3d_state;

static unsigned rdu16(const c3d_state *st, const unsigned char *p)
{
	return st->proc == PROC_MIPS ? (unsigned)(p[0] << 8 | p[1]) : (unsigned)(p[1] << 8 | p[0]);
}

static int rd16(const c3d_state *st, const unsigned char *p)
{
	unsigned u = rdu16(st, p);
	return u >= 0x8000 ? (int)u - 0x10000 : (int)u;
}

static double rdf(const c3d_state *st, const unsigned char *p)
{
	uint32_t u;
	if (st->proc == PROC_MIPS) {
		u = (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
	} else if (st->proc == PROC_INTEL) {
		u = (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
	} else {
		/* VAX F: word 0 (bytes 0-1) holds sign, exponent (excess 128) and the high
		 * fraction, word 1 the low fraction; value = 0.1f * 2^(e-128), i.e. the same bits
		 * read as IEEE single (1.f * 2^(e-127)) divided by 4. e == 0 is zero. */
		u = (uint32_t)p[1] << 24 | (uint32_t)p[0] << 16 | (uint32_t)p[3] << 8 | p[2];
		if (((u >> 23) & 0xff) == 0)
			return (u >> 31) ? NAN : 0.0; /* sign with e = 0: VAX reserved operand */
		float f;
		memcpy(&f, &u, sizeof(f));
		return (double)f / 4.0;
	}
	float f;
	memcpy(&f, &u, sizeof(f));
	return (double)f;
}

static int err_off(fmt_reader *r, fmt_error *err, off_t off, int rc, const char *what)
{
	fmt_err_set(err, "%s: offset %lld: %s", r->path, (long long)off, what);
	return rc;
}

/* Read up to n bytes at off into buf: the count read (short only at end of file), or negative
 * errno. */
static ssize_t pread_upto(c3d_state *st, void *buf, size_t n, off_t off)
{
	size_t got = 0;
	while (got < n) {
		ssize_t k = pread(st->fd, (char *)buf + got, n - got, off + (off_t)got);
		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0)
			return -errno;
		if (k == 0)
			break;
		got += (size_t)k;
	}
	return (ssize_t)got;
}

static int pread_all(c3d_state *st, void *buf, size_t n, off_t off)
{
	ssize_t k = pread_upto(st, buf, n, off);
	return k < 0 ? (int)k : (size_t)k < n ? -EIO : 0;
}

/* Parse the parameter section (already in st->pbuf, len bytes, file offset base). */
static int parse_params(fmt_reader *r, c3d_state *st, size_t len, off_t base, fmt_error *err)
{
	char msg[256];
	size_t pos = 4;
	st->params = calloc(C3D_MAX_PARAMS, sizeof(*st->params));
	if (!st->params)
		return err_off(r, err, base, -ENOMEM, "out of memory");
	while (pos + 2 <= len) {
		const unsigned char *p = st->pbuf + pos;
		/* Both bytes are signed: a negative name length marks a locked record, a negative
		 * group id a group. -128 has no positive twin (names and ids are 1..127), so it is
		 * refused before it is used as a length or an index. */
		int nlen = (signed char)p[0], gid = (signed char)p[1];
		if (nlen == 0)
			break;
		if (nlen == -128)
			return err_off(r, err, base + (off_t)pos, -EINVAL,
				       "parameter name length -128 is outside -127..127");
		if (gid == -128)
			return err_off(r, err, base + (off_t)pos + 1, -EINVAL,
				       "group id -128 is outside -127..127");
		size_t n = (size_t)(nlen < 0 ? -nlen : nlen);
		if (pos + 2 + n + 2 > len)
			return err_off(r, err, base + (off_t)pos, -EINVAL,
				       "parameter record runs past the parameter section");
		char name[128];
		memcpy(name, p + 2, n);
		name[n] = '\0';
		size_t op = pos + 2 + n; /* offset word */
		int next = rd16(st, st->pbuf + op);
		size_t end = next > 0 ? op + (size_t)next : len;
		if (next < 0 || end > len) {
			snprintf(msg, sizeof(msg), "record '%s': next-record offset %d points outside "
				 "the parameter section (%zu bytes)", name, next, len);
			return err_off(r, err, base + (off_t)op, -EINVAL, msg);
		}
		if (gid < 0) {
			snprintf(st->groups[-gid], sizeof(st->groups[0]), "%s", name);
		} else if (gid > 0) {
			if (op + 4 > end)
				return err_off(r, err, base + (off_t)op, -EINVAL,
					       "parameter record too short for its type");
			if (st->nparams == C3D_MAX_PARAMS)
				return err_off(r, err, base + (off_t)pos, -E2BIG,
					       "more than 8192 parameters");
			c3d_param *q = &st->params[st->nparams];
			q->group = gid;
			snprintf(q->name, sizeof(q->name), "%s", name);
			q->type = (signed char)st->pbuf[op + 2];
			q->ndim = st->pbuf[op + 3];
			q->off = base + (off_t)pos;
			if (q->type != -1 && q->type != 1 && q->type != 2 && q->type != 4) {
				snprintf(msg, sizeof(msg), "parameter '%s': unknown data type %d", name,
					 q->type);
				return err_off(r, err, q->off, -EINVAL, msg);
			}
			if (q->ndim > 7 || op + 4 + (size_t)q->ndim > end) {
				snprintf(msg, sizeof(msg), "parameter '%s': %d dimensions do not fit",
					 name, q->ndim);
				return err_off(r, err, q->off, -EINVAL, msg);
			}
			size_t count = 1;
			for (int d = 0; d < q->ndim; d++) {
				q->dim[d] = st->pbuf[op + 4 + (size_t)d];
				count *= (size_t)q->dim[d];
			}
			size_t dp = op + 4 + (size_t)q->ndim;
			q->size = count * (size_t)abs(q->type);
			if (dp + q->size > end) {
				snprintf(msg, sizeof(msg), "parameter '%s': %zu bytes of data run past its "
					 "record", name, q->size);
				return err_off(r, err, q->off, -EINVAL, msg);
			}
			q->data = st->pbuf + dp;
			st->nparams++;
		}
		if (next == 0)
			break;
		pos = end;
	}
	return 0;
}

static const c3d_param *find_param(const c3d_state *st, const char *group, const char *name)
{
	for (size_t i = 0; i < st->nparams; i++) {
		const c3d_param *q = &st->params[i];
		if (strcasecmp(q->name, name) == 0 && strcasecmp(st->groups[q->group], group) == 0)
			return q;
	}
	return NULL;
}

/* Scalar value of an int16 / float / byte parameter (first element). */
static int param_number(const c3d_state *st, const c3d_param *q, size_t idx, double *v)
{
	if (!q || q->type == -1)
		return -EINVAL;
	size_t w = (size_t)abs(q->type);
	if ((idx + 1) * w > q->size)
		return -EINVAL;
	const unsigned char *p = q->data + idx * w;
	*v = q->type == 4 ? rdf(st, p) : q->type == 2 ? (double)rd16(st, p) : (double)p[0];
	return 0;
}

/* Copy label j of a char[len][count] parameter, trimmed. */
static void label_of(const c3d_param *q, size_t j, char *out, size_t outsz)
{
	size_t l = q->ndim >= 1 ? (size_t)q->dim[0] : q->size;
	/* A zero later dimension makes the record's data shorter than dim[0] x dim[1]: read
	 * only what the record holds. */
	if (l == 0 || j >= q->size / l) {
		out[0] = '\0';
		return;
	}
	const char *s = (const char *)q->data + j * l;
	while (l && (s[l - 1] == ' ' || s[l - 1] == '\0'))
		l--;
	while (l && *s == ' ') {
		s++;
		l--;
	}
	if (l >= outsz)
		l = outsz - 1;
	memcpy(out, s, l);
	out[l] = '\0';
}

static int set_labels(fmt_reader *r, c3d_state *st, fmt_error *err)
{
	size_t m = 0;
	char name[300], key[16];
	for (int k = 1; k < 100 && m < st->npoints; k++) {
		if (k == 1)
			snprintf(key, sizeof(key), "LABELS");
		else
			snprintf(key, sizeof(key), "LABELS%d", k);
		const c3d_param *q = find_param(st, "POINT", key);
		if (!q)
			break;
		if (q->type != -1)
			return err_off(r, err, q->off, -EINVAL, "POINT:LABELS is not a char array");
		size_t cnt = q->ndim >= 2 ? (size_t)q->dim[1] : q->ndim == 1 ? 1 : 0;
		for (size_t j = 0; j < cnt && m < st->npoints; j++, m++) {
			label_of(q, j, name, sizeof(name));
			if (!name[0])
				snprintf(name, sizeof(name), "M%03zu", m + 1);
			int rc = fmt_reader_set_name(r, m, name, strlen(name), err);
			if (rc < 0)
				return rc;
		}
	}
	for (; m < st->npoints; m++) {
		snprintf(name, sizeof(name), "M%03zu", m + 1);
		int rc = fmt_reader_set_name(r, m, name, strlen(name), err);
		if (rc < 0)
			return rc;
	}
	return 0;
}

/* Frames: the header's (last - first + 1) when it fits 16 bits; files with more frames carry
 * the count in TRIAL:ACTUAL_START/END_FIELD (two unsigned 16-bit words: low, high) or in
 * POINT:FRAMES stored as a float. The largest of these wins when the header is saturated. */
static uint64_t frame_count(const c3d_state *st, unsigned first, unsigned last)
{
	uint64_t n = last >= first ? (uint64_t)(last - first + 1) : 0;
	const c3d_param *q = find_param(st, "POINT", "FRAMES");
	double v;
	if (q && q->type == 4 && param_number(st, q, 0, &v) == 0 && v > (double)n &&
	    v <= (double)FMT_MAX_FRAMES)
		n = (uint64_t)v;
	if (q && q->type == 2 && q->size >= 2 && rdu16(st, q->data) > n)
		n = rdu16(st, q->data);
	const c3d_param *s = find_param(st, "TRIAL", "ACTUAL_START_FIELD");
	const c3d_param *e = find_param(st, "TRIAL", "ACTUAL_END_FIELD");
	if (s && e && s->type == 2 && e->type == 2 && s->size >= 4 && e->size >= 4) {
		uint64_t a = rdu16(st, s->data) | (uint64_t)rdu16(st, s->data + 2) << 16;
		uint64_t b = rdu16(st, e->data) | (uint64_t)rdu16(st, e->data + 2) << 16;
		if (b >= a && b - a + 1 > n)
			n = b - a + 1;
	}
	return n;
}

static int c3d_open(fmt_reader *r, const fmt_options *opt, fmt_error *err)
{
	c3d_state *st = calloc(1, sizeof(*st));
	if (!st)
		return err_off(r, err, 0, -ENOMEM, "out of memory");
	r->state = st;
	char msg[300];
	st->fd = open(r->path, O_RDONLY | O_CLOEXEC);
	struct stat sb;
	if (st->fd < 0 || fstat(st->fd, &sb) != 0) {
		int e = errno;
		fmt_err_set(err, "%s: %s", r->path, strerror(e));
		return -e;
	}
	st->size = sb.st_size;
	unsigned char hdr[C3D_BLOCK];
	if (st->size < C3D_BLOCK || pread_all(st, hdr, C3D_BLOCK, 0) < 0) {
		snprintf(msg, sizeof(msg), "file of %lld bytes is shorter than the 512-byte header",
			 (long long)st->size);
		return err_off(r, err, 0, -EINVAL, msg);
	}
	if (hdr[1] != 0x50)
		return err_off(r, err, 1, -EINVAL, "not a C3D file (byte 2 is not 0x50)");
	off_t pstart = ((off_t)hdr[0] - 1) * C3D_BLOCK;
	if (hdr[0] < 2 || pstart + 4 > st->size) {
		snprintf(msg, sizeof(msg), "parameter section block %u is outside the file (%lld "
			 "bytes)", hdr[0], (long long)st->size);
		return err_off(r, err, 0, -EINVAL, msg);
	}
	unsigned char ph[4];
	if (pread_all(st, ph, 4, pstart) < 0)
		return err_off(r, err, pstart, -EIO, "read error");
	st->proc = ph[3];
	if (st->proc != PROC_INTEL && st->proc != PROC_DEC && st->proc != PROC_MIPS) {
		snprintf(msg, sizeof(msg), "processor type %d is not 84 (Intel), 85 (DEC) or 86 (MIPS)",
			 st->proc);
		return err_off(r, err, pstart + 3, -EINVAL, msg);
	}
	size_t plen = (size_t)ph[2] * C3D_BLOCK;
	if (plen < 4 || pstart + (off_t)plen > st->size) {
		snprintf(msg, sizeof(msg), "parameter section of %u blocks runs past the end of the "
			 "file (%lld bytes)", ph[2], (long long)st->size);
		return err_off(r, err, pstart + 2, -EINVAL, msg);
	}
	st->pbuf = malloc(plen);
	if (!st->pbuf)
		return err_off(r, err, pstart, -ENOMEM, "out of memory");
	if (pread_all(st, st->pbuf, plen, pstart) < 0)
		return err_off(r, err, pstart, -EIO, "read error");
	int rc = parse_params(r, st, plen, pstart, err);
	if (rc < 0)
		return rc;

	st->npoints = rdu16(st, hdr + 2);
	st->analog_words = rdu16(st, hdr + 4);
	unsigned first = rdu16(st, hdr + 6), last = rdu16(st, hdr + 8);
	double scale = rdf(st, hdr + 12);
	unsigned dstart = rdu16(st, hdr + 16);
	double rate = rdf(st, hdr + 20);
	double v;
	const c3d_param *q;
	if ((q = find_param(st, "POINT", "SCALE")) && param_number(st, q, 0, &v) == 0)
		scale = v;
	if ((q = find_param(st, "POINT", "RATE")) && param_number(st, q, 0, &v) == 0)
		rate = v;
	if (dstart == 0 && (q = find_param(st, "POINT", "DATA_START")) && q->type == 2 &&
	    q->size >= 2)
		dstart = rdu16(st, q->data);
	if (!(rate > 0) || !isfinite(rate)) {
		snprintf(msg, sizeof(msg), "frame rate %g is not a positive number", rate);
		return err_off(r, err, 20, -EINVAL, msg);
	}
	if (!isfinite(scale) || scale == 0) {
		snprintf(msg, sizeof(msg), "point scale %g is not usable", scale);
		return err_off(r, err, 12, -EINVAL, msg);
	}
	if (st->npoints == 0)
		return err_off(r, err, 2, -EINVAL, "no 3D points in the file");
	st->is_float = scale < 0;
	st->scale = fabs(scale);
	st->unit = 1.0;
	fmt_reader_set_units(r, "mm");
	if ((q = find_param(st, "POINT", "UNITS")) && q->type == -1) {
		char u[64];
		label_of(q, 0, u, sizeof(u));
		if (u[0]) {
			st->unit = fmt_units_scale(u);
			if (st->unit == 0) {
				snprintf(msg, sizeof(msg), "POINT:UNITS '%s': expected mm, cm or m", u);
				return err_off(r, err, q->off, -EINVAL, msg);
			}
			fmt_reader_set_units(r, u);
		}
	}
	st->n_frames = frame_count(st, first, last);
	if (st->n_frames == 0)
		return err_off(r, err, 8, -EINVAL, "no frames (last frame before first)");
	st->frame_bytes = (4 * st->npoints + st->analog_words) * (st->is_float ? 4 : 2);
	st->data_off = ((off_t)dstart - 1) * C3D_BLOCK;
	if (dstart < 2 || st->data_off >= st->size ||
	    (st->data_off < pstart + (off_t)plen && st->data_off + C3D_BLOCK > pstart)) {
		snprintf(msg, sizeof(msg), "data block %u is outside the file or inside the "
			 "parameters", dstart);
		return err_off(r, err, 16, -EINVAL, msg);
	}
	uint64_t avail = (uint64_t)(st->size - st->data_off) / st->frame_bytes;
	if (st->n_frames > avail) {
		snprintf(msg, sizeof(msg), "the header promises %llu frames of %zu bytes from "
			 "offset %lld, the file holds %llu", (unsigned long long)st->n_frames,
			 st->frame_bytes, (long long)st->data_off, (unsigned long long)avail);
		return err_off(r, err, 8, -EINVAL, msg);
	}
	if ((rc = fmt_reader_alloc_markers(r, st->npoints, 0, err)) < 0)
		return rc;
	if ((rc = set_labels(r, st, err)) < 0)
		return rc;
	size_t a, b;
	if ((rc = fmt_reader_find_duplicate(r, &a, &b)) < 0) {
		snprintf(msg, sizeof(msg), "POINT:LABELS: label '%s' is used by points %zu and %zu",
			 r->names[b], a + 1, b + 1);
		return err_off(r, err, find_param(st, "POINT", "LABELS") ?
			       find_param(st, "POINT", "LABELS")->off : 0,
			       rc == -EEXIST ? -EINVAL : rc, rc == -ENOMEM ? "out of memory" : msg);
	}
	st->buf_frames = C3D_READ_AHEAD / st->frame_bytes;
	if (st->buf_frames < 1)
		st->buf_frames = 1;
	if (st->buf_frames > st->n_frames)
		st->buf_frames = (size_t)st->n_frames;
	st->buf = malloc(st->buf_frames * st->frame_bytes);
	if (!st->buf)
		return err_off(r, err, st->data_off, -ENOMEM, "out of memory for one frame");
	r->info.rate = rate;
	r->info.n_frames = st->n_frames;
	/* The parameter records are no longer needed. */
	free(st->params);
	st->params = NULL;
	free(st->pbuf);
	st->pbuf = NULL;
	(void)opt;
	return 0;
}

static int c3d_next(fmt_reader *r, double *pos, double *t, fmt_error *err)
{
	c3d_state *st = r->state;
	if (st->frame >= st->n_frames)
		return 0;
	if (st->frame - st->buf_first >= st->buf_have) {
		/* refill: the next whole frames, up to the buffer's capacity */
		uint64_t left = st->n_frames - st->frame;
		size_t n = left < st->buf_frames ? (size_t)left : st->buf_frames;
		off_t off = st->data_off + (off_t)(st->frame * st->frame_bytes);
		/* frames read whole are used even when the file has shrunk since it was opened */
		ssize_t k = pread_upto(st, st->buf, n * st->frame_bytes, off);
		st->buf_first = st->frame;
		st->buf_have = k > 0 ? (size_t)k / st->frame_bytes : 0;
		if (!st->buf_have)
			return err_off(r, err, off, -EIO,
				       "read error (file shorter than when opened?)");
	}
	const unsigned char *p = st->buf + (size_t)(st->frame - st->buf_first) * st->frame_bytes;
	double k = st->unit * (st->is_float ? 1.0 : st->scale);
	for (size_t m = 0; m < st->npoints; m++) {
		double x, y, z, res;
		if (st->is_float) {
			x = rdf(st, p);
			y = rdf(st, p + 4);
			z = rdf(st, p + 8);
			res = rdf(st, p + 12);
			p += 16;
		} else {
			x = rd16(st, p);
			y = rd16(st, p + 2);
			z = rd16(st, p + 4);
			res = rd16(st, p + 6);
			p += 8;
		}
		if (res < 0 || !isfinite(x) || !isfinite(y) || !isfinite(z) || isnan(res)) {
			pos[3 * m] = pos[3 * m + 1] = pos[3 * m + 2] = NAN;
		} else {
			pos[3 * m] = x * k;
			pos[3 * m + 1] = y * k;
			pos[3 * m + 2] = z * k;
		}
	}
	(void)t; /* time = index / rate, set by the caller */
	st->frame++;
	return 1;
}

static void c3d_close(fmt_reader *r)
{
	c3d_state *st = r->state;
	if (!st)
		return;
	if (st->fd >= 0)
		close(st->fd);
	free(st->buf);
	free(st->pbuf);
	free(st->params);
	free(st);
	r->state = NULL;
}

const fmt_backend fmt_c3d_backend = {
	.format = FMT_C3D,
	.open = c3d_open,
	.next = c3d_next,
	.close = c3d_close,
};
