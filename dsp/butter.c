/* dsp/butter.c — digital Butterworth design, step for step as scipy 1.10 butter(output='sos').
 * Algorithm: analog prototype (buttap) -> pre-warped lp2lp / lp2hp / lp2bp -> bilinear transform
 * (fs = 2) -> zpk2sos(pairing='nearest'). Every step repeats scipy's operations in the same order
 * (numpy's Smith complex division, stable sorts, first-of-ties argmin), so the pairing and the
 * order of the sections come out identical and the coefficients agree to rounding.
 * References: scipy/signal/_filter_design.py (behaviour only); Oppenheim & Schafer, §7.1.
 */
#include "dsp/butter.h"

#include <complex.h>
#ifndef CMPLX /* clang before 12 with glibc: the exact construction C11 allows */
#define CMPLX(x, y) ((union { double _Complex z; double p[2]; }){ .p = { (x), (y) } }.z)
#endif
#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

/* Poles (or zeros) of the digital filter: at most 2N for band-pass, +1 for odd-order padding. */
#define MAXROOTS (2 * DSP_BUTTER_MAX_ORDER + 2)

typedef struct cpx {
	double re; /* real part */
	double im; /* imaginary part; exactly 0 marks a real root (numpy's isreal) */
} cpx;

/* A zpk filter: zeros, poles, gain. */
typedef struct zpk {
	cpx z[MAXROOTS];
	int nz;
	cpx p[MAXROOTS];
	int np;
	double k;
} zpk;

static cpx cpx_make(double re, double im)
{
	cpx c = { re, im };
	return c;
}

static cpx cpx_mul(cpx a, cpx b)
{
	return cpx_make(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}

/* Smith's division with the same branches and roundings as numpy's complex128 divide. */
static cpx cpx_div(cpx a, cpx b)
{
	double abr = fabs(b.re), abi = fabs(b.im);

	if (abr >= abi) {
		if (abr == 0.0 && abi == 0.0)
			return cpx_make(a.re / abr, a.im / abr);
		double rat = b.im / b.re;
		double scl = 1.0 / (b.re + b.im * rat);
		return cpx_make((a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl);
	}
	double rat = b.re / b.im;
	double scl = 1.0 / (b.im + b.re * rat);
	return cpx_make((a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl);
}

static double cpx_abs(cpx a)
{
	return hypot(a.re, a.im);
}

static cpx cpx_sqrt(cpx a)
{
	double complex r = csqrt(CMPLX(a.re, a.im));
	return cpx_make(creal(r), cimag(r));
}

static int cpx_isreal(cpx a)
{
	return a.im == 0.0;
}

/* Analog prototype: p_m = -exp(j*pi*m/(2N)), m = -N+1, -N+3, ..., N-1; no zeros; k = 1. The
 * angle is (pi*m) * (1/(2N)) because numpy divides the complex array by 2N that way. */
static void butter_prototype(int n, zpk *f)
{
	double inv = 1.0 / (2.0 * n);

	f->nz = 0;
	f->np = n;
	f->k = 1.0;
	for (int i = 0; i < n; i++) {
		double th = (M_PI * (double)(-n + 1 + 2 * i)) * inv;
		f->p[i] = cpx_make(-cos(th), -sin(th));
	}
}

static void lp2lp(zpk *f, double wo)
{
	for (int i = 0; i < f->np; i++)
		f->p[i] = cpx_mul(f->p[i], cpx_make(wo, 0.0));
	f->k *= pow(wo, f->np - f->nz);
}

/* Prototype has no zeros: every pole becomes wo/p, N zeros go to the origin, k = 1/prod(-p). */
static void lp2hp(zpk *f, double wo)
{
	cpx prod = cpx_make(1.0, 0.0);

	for (int i = 0; i < f->np; i++) {
		cpx neg = cpx_make(-f->p[i].re, -f->p[i].im);
		prod = i ? cpx_mul(prod, neg) : neg;
		f->p[i] = cpx_div(cpx_make(wo, 0.0), f->p[i]);
	}
	f->k *= cpx_div(cpx_make(1.0, 0.0), prod).re;
	for (int i = 0; i < f->np; i++)
		f->z[i] = cpx_make(0.0, 0.0);
	f->nz = f->np;
}

/* Each pole q -> q*bw/2 +- sqrt((q*bw/2)^2 - wo^2) ("+" roots first, as scipy concatenates);
 * N zeros at the origin; k *= bw^N. */
static void lp2bp(zpk *f, double wo, double bw)
{
	int n = f->np;
	double wo2 = wo * wo;

	for (int i = 0; i < n; i++) {
		cpx q = cpx_div(cpx_mul(f->p[i], cpx_make(bw, 0.0)), cpx_make(2.0, 0.0));
		cpx sq = cpx_make(q.re * q.re - q.im * q.im, q.re * q.im + q.im * q.re);
		cpx s = cpx_sqrt(cpx_make(sq.re - wo2, sq.im));
		f->p[i] = cpx_make(q.re + s.re, q.im + s.im);
		f->p[n + i] = cpx_make(q.re - s.re, q.im - s.im);
	}
	f->np = 2 * n;
	for (int i = 0; i < n; i++)
		f->z[i] = cpx_make(0.0, 0.0);
	f->nz = n;
	f->k *= pow(bw, n);
}

/* Bilinear transform with fs = 2: x -> (4 + x)/(4 - x); zeros at infinity go to -1. */
static void bilinear(zpk *f)
{
	const double fs2 = 4.0;
	int degree = f->np - f->nz;
	cpx num = cpx_make(1.0, 0.0), den = cpx_make(1.0, 0.0);

	for (int i = 0; i < f->nz; i++) {
		cpx d = cpx_make(fs2 - f->z[i].re, 0.0 - f->z[i].im);
		num = i ? cpx_mul(num, d) : d;
		f->z[i] = cpx_div(cpx_make(fs2 + f->z[i].re, 0.0 + f->z[i].im), d);
	}
	for (int i = 0; i < f->np; i++) {
		cpx d = cpx_make(fs2 - f->p[i].re, 0.0 - f->p[i].im);
		den = i ? cpx_mul(den, d) : d;
		f->p[i] = cpx_div(cpx_make(fs2 + f->p[i].re, 0.0 + f->p[i].im), d);
	}
	for (int i = 0; i < degree; i++)
		f->z[f->nz++] = cpx_make(-1.0, 0.0);
	f->k *= cpx_div(num, den).re;
}

/* Stable insertion sort of v[0..n-1]; by_imag: key |im| only, else (re, |im|) like np.lexsort. */
static void sort_roots(cpx *v, int n, int by_imag)
{
	for (int i = 1; i < n; i++) {
		cpx key = v[i];
		int j = i - 1;
		while (j >= 0) {
			int less = by_imag ? fabs(key.im) < fabs(v[j].im)
					   : (key.re < v[j].re ||
					      (key.re == v[j].re && fabs(key.im) < fabs(v[j].im)));
			if (!less)
				break;
			v[j + 1] = v[j];
			j--;
		}
		v[j + 1] = key;
	}
}

/* scipy's _cplxreal + concatenate: rewrite v as [complex (one per conjugate pair, im > 0,
 * averaged), then reals (im set to 0)], sorted as scipy sorts them. Returns the new length, or
 * -ERANGE if a complex value has no conjugate (cannot happen for a Butterworth design). */
static int cplxreal(cpx *v, int n)
{
	const double tol = 100.0 * DBL_EPSILON;
	cpx zr[MAXROOTS], zp[MAXROOTS], zn[MAXROOTS];
	int nr = 0, npos = 0, nneg = 0;

	sort_roots(v, n, 0);
	for (int i = 0; i < n; i++) {
		if (fabs(v[i].im) <= tol * cpx_abs(v[i]))
			zr[nr++] = cpx_make(v[i].re, 0.0);
		else if (v[i].im > 0)
			zp[npos++] = v[i];
		else
			zn[nneg++] = v[i];
	}
	if (npos != nneg)
		return -ERANGE;
	/* Runs of (nearly) equal real part are re-sorted by |imag|, zp and zn over the same spans. */
	for (int i = 0; i < npos - 1;) {
		if (!(zp[i + 1].re - zp[i].re <= tol * cpx_abs(zp[i]))) {
			i++;
			continue;
		}
		int start = i;
		while (i < npos - 1 && zp[i + 1].re - zp[i].re <= tol * cpx_abs(zp[i]))
			i++;
		sort_roots(zp + start, i - start + 1, 1);
		sort_roots(zn + start, i - start + 1, 1);
	}
	for (int i = 0; i < npos; i++) {
		double dre = zp[i].re - zn[i].re, dim = zp[i].im + zn[i].im;
		if (hypot(dre, dim) > tol * cpx_abs(zn[i]))
			return -ERANGE;
		v[i] = cpx_make((zp[i].re + zn[i].re) * 0.5, (zp[i].im - zn[i].im) * 0.5);
	}
	for (int i = 0; i < nr; i++)
		v[npos + i] = zr[i];
	return npos + nr;
}

static void remove_at(cpx *v, int *n, int idx)
{
	memmove(v + idx, v + idx + 1, (size_t)(*n - idx - 1) * sizeof(*v));
	(*n)--;
}

/* Index of the root closest to the unit circle (first on ties, as np.argmin); only real roots
 * when real_only; -1 if none qualifies. */
static int idx_worst(const cpx *v, int n, int real_only)
{
	int best = -1;
	double bestd = 0.0;

	for (int i = 0; i < n; i++) {
		if (real_only && !cpx_isreal(v[i]))
			continue;
		double d = fabs(1.0 - cpx_abs(v[i]));
		if (best < 0 || d < bestd) {
			best = i;
			bestd = d;
		}
	}
	return best;
}

enum { NEAR_ANY, NEAR_REAL, NEAR_COMPLEX };

/* scipy's _nearest_real_complex_idx: the nearest root to `to` of the wanted kind. numpy's argsort
 * of <= 16 values is an insertion sort, hence stable: first index wins ties. -1 if none. */
static int nearest_idx(const cpx *v, int n, cpx to, int which)
{
	int best = -1;
	double bestd = 0.0;

	for (int i = 0; i < n; i++) {
		if ((which == NEAR_REAL && !cpx_isreal(v[i])) ||
		    (which == NEAR_COMPLEX && cpx_isreal(v[i])))
			continue;
		double d = hypot(v[i].re - to.re, v[i].im - to.im);
		if (best < 0 || d < bestd) {
			best = i;
			bestd = d;
		}
	}
	return best;
}

/* np.poly of up to two roots (real part), right-aligned into out[0..2] like _single_zpksos. */
static void poly_row(const cpx *r, int n, double out[3])
{
	out[0] = out[1] = 0.0;
	if (n == 0) {
		out[2] = 1.0;
	} else if (n == 1) {
		out[1] = 1.0;
		out[2] = -r[0].re;
	} else {
		out[0] = 1.0;
		out[1] = -r[0].re + -r[1].re;
		out[2] = r[0].re * r[1].re - r[0].im * r[1].im;
	}
}

static void single_section(const cpx *z, int nz, const cpx *p, int np, double row[6])
{
	poly_row(z, nz, row);
	poly_row(p, np, row + 3);
}

static cpx conj_of(cpx a)
{
	return cpx_make(a.re, -a.im);
}

/* zpk2sos(pairing='nearest') for a digital filter; writes nsec rows into sos. */
static int zpk2sos(zpk *f, double sos[][6], int *nsec_out)
{
	int nsec = ((f->np > f->nz ? f->np : f->nz) + 1) / 2;
	cpx *z = f->z, *p = f->p;
	int nz, np;

	while (f->np < f->nz)
		f->p[f->np++] = cpx_make(0.0, 0.0);
	while (f->nz < f->np)
		f->z[f->nz++] = cpx_make(0.0, 0.0);
	if (f->np % 2 == 1) {
		f->p[f->np++] = cpx_make(0.0, 0.0);
		f->z[f->nz++] = cpx_make(0.0, 0.0);
	}
	nz = cplxreal(z, f->nz);
	np = cplxreal(p, f->np);
	if (nz < 0 || np < 0)
		return -ERANGE;

	for (int si = nsec - 1; si >= 0; si--) {
		cpx pp[2], zz[2];
		int i1 = idx_worst(p, np, 0);
		if (i1 < 0)
			return -ERANGE;
		pp[0] = p[i1];
		remove_at(p, &np, i1);
		int nreal_p = 0, nreal_z = 0;
		for (int i = 0; i < np; i++)
			nreal_p += cpx_isreal(p[i]);
		for (int i = 0; i < nz; i++)
			nreal_z += cpx_isreal(z[i]);

		if (cpx_isreal(pp[0]) && nreal_p == 0) {
			/* Special case 1: the last real pole, with a real zero, padded with 0. */
			int j = nearest_idx(z, nz, pp[0], NEAR_REAL);
			if (j < 0)
				return -ERANGE;
			zz[0] = z[j];
			remove_at(z, &nz, j);
			zz[1] = pp[1] = cpx_make(0.0, 0.0);
			single_section(zz, 2, pp, 2, sos[si]);
		} else if (np + 1 == nz && !cpx_isreal(pp[0]) && nreal_p == 1 && nreal_z == 1) {
			/* Special case 2: must take a complex zero so a real pair stays for later. */
			int j = nearest_idx(z, nz, pp[0], NEAR_COMPLEX);
			if (j < 0)
				return -ERANGE;
			zz[0] = z[j];
			zz[1] = conj_of(z[j]);
			remove_at(z, &nz, j);
			pp[1] = conj_of(pp[0]);
			single_section(zz, 2, pp, 2, sos[si]);
		} else {
			if (cpx_isreal(pp[0])) {
				int i2 = idx_worst(p, np, 1);
				pp[1] = p[i2];
				remove_at(p, &np, i2);
			} else {
				pp[1] = conj_of(pp[0]);
			}
			if (nz > 0) {
				int j = nearest_idx(z, nz, pp[0], NEAR_ANY);
				zz[0] = z[j];
				remove_at(z, &nz, j);
				if (!cpx_isreal(zz[0])) {
					zz[1] = conj_of(zz[0]);
					single_section(zz, 2, pp, 2, sos[si]);
				} else if (nz > 0) {
					int j2 = nearest_idx(z, nz, pp[0], NEAR_REAL);
					if (j2 < 0)
						return -ERANGE;
					zz[1] = z[j2];
					remove_at(z, &nz, j2);
					single_section(zz, 2, pp, 2, sos[si]);
				} else {
					single_section(zz, 1, pp, 2, sos[si]);
				}
			} else {
				single_section(zz, 0, pp, 2, sos[si]);
			}
		}
	}
	if (np != 0 || nz != 0)
		return -ERANGE;
	for (int j = 0; j < 3; j++)
		sos[0][j] *= f->k;
	*nsec_out = nsec;
	return 0;
}

/* Normalised, pre-warped edge as scipy.signal.iirfilter: Wn = 2f/fs must lie in (0, 1);
 * warped = 2*fs'*tan(pi*Wn/fs') with fs' = 2. NaN fails the range test too. */
static int warp_edge(double f, double fs, double *warped)
{
	double wn = 2.0 * f / fs;

	if (!(wn > 0.0 && wn < 1.0))
		return -EDOM;
	*warped = 4.0 * tan(M_PI * wn / 2.0);
	return 0;
}

int dsp_butter_design(dsp_butter_type type, int order, double f1, double f2, double fs,
		      double sos[][6], int max_sections, int *nsec)
{
	double w1 = 0.0, w2 = 0.0, tmp[DSP_SOS_MAX_SECTIONS][6];
	int need, rc, got = 0;
	zpk f;

	if (!sos || !nsec || order < 1 || order > DSP_BUTTER_MAX_ORDER || !isfinite(fs) ||
	    fs <= 0.0)
		return -EINVAL;
	if (type != DSP_BUTTER_LOWPASS && type != DSP_BUTTER_HIGHPASS &&
	    type != DSP_BUTTER_BANDPASS)
		return -EINVAL;
	if ((rc = warp_edge(f1, fs, &w1)) < 0)
		return rc;
	if (type == DSP_BUTTER_BANDPASS) {
		if ((rc = warp_edge(f2, fs, &w2)) < 0)
			return rc;
		if (!(f1 < f2) || !(w1 < w2))
			return -EDOM;
	}
	need = type == DSP_BUTTER_BANDPASS ? order : (order + 1) / 2;
	if (max_sections < need)
		return -ENOSPC;

	butter_prototype(order, &f);
	if (type == DSP_BUTTER_LOWPASS)
		lp2lp(&f, w1);
	else if (type == DSP_BUTTER_HIGHPASS)
		lp2hp(&f, w1);
	else
		lp2bp(&f, sqrt(w1 * w2), w2 - w1);
	bilinear(&f);
	memset(tmp, 0, sizeof(tmp));
	if ((rc = zpk2sos(&f, tmp, &got)) < 0)
		return rc;
	if (got != need)
		return -ERANGE;
	memcpy(sos, tmp, (size_t)got * sizeof(tmp[0]));
	*nsec = got;
	return 0;
}

double dsp_butter_group_delay(int order, double fc, double fs)
{
	if (order < 1 || order > DSP_BUTTER_MAX_ORDER || !isfinite(fs) || fs <= 0.0 ||
	    !(fc > 0.0 && fc < fs / 2.0))
		return NAN;
	double wa = 2.0 * fs * tan(M_PI * fc / fs);
	return 1.0 / (wa * sin(M_PI / (2.0 * order)));
}
