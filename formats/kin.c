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
