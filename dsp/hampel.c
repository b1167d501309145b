/* dsp/hampel.c — Hampel identifier (see hampel.h). A ring of the newest 2k+1 input frames (as
 * received) per channel; the frame k behind the newest is judged on its window, read from the
 * ring into a scratch array and sorted by insertion (2k+1 <= 129 values). Flushing judges the
 * last k frames on windows cut at the segment's end. Nothing allocates after create.
 */
#include "dsp/hampel.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct dsp_hampel {
	size_t ch, k, w;        /* channels, half width, ring length 2k+1 */
	double t, min_abs;
	double *ring;           /* w x ch inputs as received */
	uint64_t *seq;          /* w tags */
	double *tt;
	size_t count;           /* frames pushed this segment */
	size_t emitted;         /* frames released this segment */
	double *out;            /* ch: the released frame */
	unsigned char *flag;    /* ch */
	double *win;            /* 2k+1 scratch */
};

dsp_hampel *dsp_hampel_create(size_t channels, size_t k, double t, double min_abs)
{
	if (channels < 1 || channels > ((size_t)1 << 24) || k < 1 || k > DSP_HAMPEL_K_MAX ||
	    !(t > 0) || !isfinite(t) || !(min_abs >= 0) || !isfinite(min_abs))
		return NULL;
	dsp_hampel *h = calloc(1, sizeof(*h));
	if (!h)
		return NULL;
	h->ch = channels;
	h->k = k;
	h->w = 2 * k + 1;
	h->t = t;
	h->min_abs = min_abs;
	h->ring = malloc(h->w * channels * sizeof(double));
	h->seq = malloc(h->w * sizeof(uint64_t));
	h->tt = malloc(h->w * sizeof(double));
	h->out = malloc(channels * sizeof(double));
	h->flag = malloc(channels);
	h->win = malloc(h->w * sizeof(double));
	if (!h->ring || !h->seq || !h->tt || !h->out || !h->flag || !h->win)
		dsp_hampel_destroy(&h);
	return h;
}

void dsp_hampel_destroy(dsp_hampel **hp)
{
	if (!hp || !*hp)
		return;
	dsp_hampel *h = *hp;
	free(h->ring);
	free(h->seq);
	free(h->tt);
	free(h->out);
	free(h->flag);
	free(h->win);
	free(h);
	*hp = NULL;
}

static double median_sorted(const double *v, size_t n)
{
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void sort_small(double *v, size_t n)
{
	for (size_t i = 1; i < n; i++) {
		double x = v[i];
		size_t j = i;
		for (; j > 0 && v[j - 1] > x; j--)
			v[j] = v[j - 1];
		v[j] = x;
	}
}

/* Judge frame index c (segment-relative) over frames lo..hi (inclusive) held in the ring. */
static void judge(dsp_hampel *h, size_t c, size_t lo, size_t hi, dsp_hampel_out *o)
{
	size_t rc = c % h->w;
	for (size_t ch = 0; ch < h->ch; ch++) {
		double x = h->ring[rc * h->ch + ch];
		h->out[ch] = x;
		h->flag[ch] = 0;
		if (!isfinite(x))
			continue;
		size_t n = 0;
		for (size_t j = lo; j <= hi; j++) {
			double v = h->ring[(j % h->w) * h->ch + ch];
			if (isfinite(v))
				h->win[n++] = v;
		}
		if (n < 3)
			continue;
		sort_small(h->win, n);
		double med = median_sorted(h->win, n);
		for (size_t j = 0; j < n; j++)
			h->win[j] = fabs(h->win[j] - med);
		sort_small(h->win, n);
		double mad = median_sorted(h->win, n);
		double thr = fmax(h->t * 1.4826 * mad, h->min_abs);
		if (fabs(x - med) > thr) {
			h->out[ch] = med;
			h->flag[ch] = 1;
		}
	}
	o->seq = h->seq[rc];
	o->t = h->tt[rc];
	o->x = h->out;
	o->flag = h->flag;
}

int dsp_hampel_push(dsp_hampel *h, uint64_t seq, double t, const double *x, dsp_hampel_out *out)
{
	size_t r = h->count % h->w;
	memcpy(h->ring + r * h->ch, x, h->ch * sizeof(double));
	h->seq[r] = seq;
	h->tt[r] = t;
	h->count++;
	if (h->count <= h->k)
		return 0;
	size_t c = h->count - 1 - h->k;
	judge(h, c, c >= h->k ? c - h->k : 0, h->count - 1, out);
	h->emitted = c + 1;
	return 1;
}

int dsp_hampel_flush(dsp_hampel *h, dsp_hampel_out *out)
{
	if (h->emitted >= h->count) {
		h->count = h->emitted = 0;
		return 0;
	}
	size_t c = h->emitted++;
	judge(h, c, c >= h->k ? c - h->k : 0, h->count - 1, out);
	return 1;
}

long dsp_hampel_apply(double *x, size_t n_frames, size_t stride, size_t channels, size_t k,
		      double t, double min_abs, unsigned char *flags)
{
	if ((!x && n_frames) || stride < channels)
		return -EINVAL;
	dsp_hampel *h = dsp_hampel_create(channels, k, t, min_abs);
	if (!h)
		return channels < 1 || k < 1 || k > DSP_HAMPEL_K_MAX || !(t > 0) || !(min_abs >= 0)
			       ? -EINVAL : -ENOMEM;
	long count = 0;
	dsp_hampel_out o;
	size_t f = 0;
	for (size_t i = 0; i <= n_frames; i++) {
		int got = i < n_frames ? dsp_hampel_push(h, i, NAN, x + i * stride, &o)
				       : dsp_hampel_flush(h, &o);
		while (got) {
			/* the ring holds the originals, so frame f may be overwritten now */
			memcpy(x + f * stride, o.x, channels * sizeof(double));
			for (size_t c = 0; c < channels; c++) {
				count += o.flag[c];
				if (flags)
					flags[f * channels + c] = o.flag[c];
			}
			f++;
			got = i < n_frames ? 0 : dsp_hampel_flush(h, &o);
		}
	}
	dsp_hampel_destroy(&h);
	return count;
}

size_t dsp_hampel_memory(const dsp_hampel *h)
{
	if (!h)
		return 0;
	return sizeof(*h) + h->w * (h->ch * sizeof(double) + sizeof(uint64_t) + sizeof(double) +
				    sizeof(double)) + h->ch * (sizeof(double) + 1);
}
