/* formats/kin.c — rotation matrices and rigid-transform composition for the skeleton readers.
 * Axis rotations are the standard right-handed ones (column vectors); an Euler order string is
 * multiplied left to right. Double precision throughout.
 */
#include "formats/kin.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <string.h>

void fmt_kin_identity(fmt_xform *x)
{
	memset(x, 0, sizeof(*x));
	x->r[0][0] = x->r[1][1] = x->r[2][2] = 1.0;
}

int fmt_kin_axis_rotation(char axis, double angle, double r[3][3])
{
	double c = cos(angle), s = sin(angle);
	switch (toupper((unsigned char)axis)) {
	case 'X':
		r[0][0] = 1; r[0][1] = 0; r[0][2] = 0;
		r[1][0] = 0; r[1][1] = c; r[1][2] = -s;
		r[2][0] = 0; r[2][1] = s; r[2][2] = c;
		return 0;
	case 'Y':
		r[0][0] = c;  r[0][1] = 0; r[0][2] = s;
		r[1][0] = 0;  r[1][1] = 1; r[1][2] = 0;
		r[2][0] = -s; r[2][1] = 0; r[2][2] = c;
		return 0;
	case 'Z':
		r[0][0] = c; r[0][1] = -s; r[0][2] = 0;
		r[1][0] = s; r[1][1] = c;  r[1][2] = 0;
		r[2][0] = 0; r[2][1] = 0;  r[2][2] = 1;
		return 0;
	default:
		return -EINVAL;
	}
}

int fmt_kin_order_check(const char *order)
{
	if (!order || strlen(order) != 3)
		return -EINVAL;
	int seen = 0;
	for (int i = 0; i < 3; i++) {
		int a = toupper((unsigned char)order[i]) - 'X';
		if (a < 0 || a > 2 || (seen & (1 << a)))
			return -EINVAL;
		seen |= 1 << a;
	}
	return 0;
}

void fmt_kin_mat_mul(const double *a, const double *b, double *c)
{
	double t[9];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
				       a[3 * i + 2] * b[6 + j];
	memcpy(c, t, sizeof(t));
}

int fmt_kin_euler(const char *order, const double xyz[3], double r[3][3])
{
	if (fmt_kin_order_check(order) < 0)
		return -EINVAL;
	double m[3][3];
	for (int i = 0; i < 3; i++) {
		int a = toupper((unsigned char)order[i]) - 'X';
		fmt_kin_axis_rotation(order[i], xyz[a], i == 0 ? r : m);
		if (i)
			fmt_kin_mat_mul(&r[0][0], &m[0][0], &r[0][0]);
	}
	return 0;
}

void fmt_kin_compose(const fmt_xform *a, const fmt_xform *b, fmt_xform *out)
{
	fmt_xform o;
	fmt_kin_mat_mul(&a->r[0][0], &b->r[0][0], &o.r[0][0]);
	for (int i = 0; i < 3; i++)
		o.t[i] = a->r[i][0] * b->t[0] + a->r[i][1] * b->t[1] + a->r[i][2] * b->t[2] +
			 a->t[i];
	*out = o;
}

/* Four lanes of doubles / of their bits: gcc's vector extension, lowered to one AVX register in
 * the avx2 clone and to two SSE2 registers in the default one. */
typedef double kin_v4d __attribute__((vector_size(32)));
typedef uint64_t kin_v4u __attribute__((vector_size(32)));

/* fmt_kin_sincosd's operations, four angles side by side: each lane does exactly the scalar's
 * IEEE operations in its order (the avx2 target has no FMA, so nothing is fused), and n mod 4
 * comes from the low bits of q + 1.5 * 2^52 (the rounded integer sits in the low mantissa bits,
 * negative ones in two's complement), the value the scalar's int64 conversion gives mod 4. */
#if !defined(__clang__) || __clang_major__ >= 15 /* clang 14 leaves the clones unresolved */
__attribute__((target_clones("avx2", "default")))
#endif
void fmt_kin_sincosd_n(const double *deg, size_t n, double *s, double *c)
{
	const double magic = 6755399441055744.0;
	size_t i = 0;
	for (; i + 4 <= n; i += 4) {
		kin_v4d d;
		memcpy(&d, deg + i, sizeof(d));
		kin_v4d big = d * (1.0 / 90.0) + magic;
		kin_v4d nd = big - magic;
		kin_v4d r = d - 90.0 * nd;
		kin_v4u q;
		memcpy(&q, &big, sizeof(q));
		kin_v4d t = r * 0.017453292519943295;
		kin_v4d z = t * t, z2 = z * z, z4 = z2 * z2;
		kin_v4d sp = ((-0.16666666666666666 + 0.008333333333333333 * z) +
			      (-0.0001984126984126984 + 2.7557319223985893e-06 * z) * z2) +
			     ((-2.505210838544172e-08 + 1.6059043836821613e-10 * z) +
			      (-7.647163731819816e-13 + 2.8114572543455206e-15 * z) * z2) * z4;
		kin_v4d cp = ((-0.5 + 0.041666666666666664 * z) +
			      (-0.001388888888888889 + 2.48015873015873e-05 * z) * z2) +
			     ((-2.755731922398589e-07 + 2.08767569878681e-09 * z) +
			      (-1.1470745597729725e-11 + 4.779477332387385e-14 * z) * z2) * z4;
		kin_v4d sv = t + t * z * sp, cv = 1.0 + z * cp;
		kin_v4u bs, bc;
		memcpy(&bs, &sv, sizeof(bs));
		memcpy(&bc, &cv, sizeof(bc));
		kin_v4u swap = -(q & 1);
		kin_v4u os = (bs & ~swap) | (bc & swap), oc = (bc & ~swap) | (bs & swap);
		os ^= ((q >> 1) & 1) << 63;
		oc ^= (((q + 1) >> 1) & 1) << 63;
		memcpy(s + i, &os, sizeof(os));
		memcpy(c + i, &oc, sizeof(oc));
		/* huge or not finite (|d| < 1e15 false, NaN included): the scalar's fmod path; one
		 * vector compare for the four, the lanes' mask words or-ed */
		kin_v4u du;
		memcpy(&du, &d, sizeof(du));
		kin_v4d ad;
		kin_v4u au = du & 0x7fffffffffffffffull;
		memcpy(&ad, &au, sizeof(ad));
		kin_v4u ok = (kin_v4u)(ad < 1e15);
		if (~(ok[0] & ok[1] & ok[2] & ok[3]))
			for (size_t j = i; j < i + 4; j++)
				if (!(fabs(deg[j]) < 1e15))
					fmt_kin_sincosd(deg[j], &s[j], &c[j]);
	}
	for (; i < n; i++)
		fmt_kin_sincosd(deg[i], &s[i], &c[i]);
}
