/* formats/kin.h — rigid transforms for forward kinematics (HTR, BVH).
 * A transform maps child coordinates to parent coordinates: p_parent = R * p_child + t, with
 * column vectors. Euler rotations follow the "order string is the matrix product" convention:
 * order "ZYX" means R = Rz(z) * Ry(y) * Rx(x). Pure math: no allocation, no I/O.
 */
#ifndef MOCAP_FORMATS_KIN_H
#define MOCAP_FORMATS_KIN_H

typedef struct fmt_xform {
	double r[3][3];   /* rotation, row-major: r[row][col] */
	double t[3];      /* translation (same units as the positions) */
} fmt_xform;

/* x = identity. */
void fmt_kin_identity(fmt_xform *x);

/* r = rotation by angle (radians, right-handed) about axis 'X', 'Y' or 'Z' (or lower case).
 * Returns 0, or -EINVAL for another axis letter (r untouched). */
int fmt_kin_axis_rotation(char axis, double angle, double r[3][3]);

/* Validate an Euler order: three letters, a permutation of X, Y, Z (case-insensitive).
 * Returns 0 or -EINVAL. */
int fmt_kin_order_check(const char *order);

/* r = R_{order[0]} * R_{order[1]} * R_{order[2]}, each R_a using the angle for axis a from
 * xyz[0..2] = (angle about X, about Y, about Z), radians. order must pass fmt_kin_order_check
 * (returns -EINVAL otherwise). */
int fmt_kin_euler(const char *order, const double xyz[3], double r[3][3]);

/* r = r * R_axis(angle) in place, given s = sin(angle) and c = cos(angle); axis 0, 1, 2 = X, Y, Z.
 * Only the two columns the rotation mixes are computed, each entry as the same two products and
 * one sum fmt_kin_mat_mul forms with fmt_kin_axis_rotation's matrix (its other terms are exact
 * zeros), so the result equals that product bit for bit except possibly for the sign of a zero.
 * Inline: it runs once per rotation channel per joint per frame. */
static inline void fmt_kin_rotate_axis(double r[3][3], int axis, double s, double c)
{
	/* X mixes columns 1 and 2, Y columns 0 and 2 (its -s sits in row 2), Z columns 0 and 1. */
	int j = axis == 0 ? 1 : 0, k = axis == 2 ? 1 : 2;
	double sj = axis == 1 ? -s : s; /* the factor of column k in the new column j */
	for (int i = 0; i < 3; i++) {
		double a = r[i][j] * c + r[i][k] * sj;
		double b = r[i][j] * -sj + r[i][k] * c;
		r[i][j] = a;
		r[i][k] = b;
	}
}

/* r = R_axis(angle) given s = sin(angle), c = cos(angle); axis 0, 1, 2 = X, Y, Z: the matrix
 * fmt_kin_axis_rotation makes (and the identity times it, up to the sign of a zero). */
static inline void fmt_kin_axis_matrix(double r[3][3], int axis, double s, double c)
{
	int j = axis == 0 ? 1 : 0, k = axis == 2 ? 1 : 2; /* the two columns it mixes */
	for (int i = 0; i < 3; i++)
		r[i][0] = r[i][1] = r[i][2] = 0;
	r[axis][axis] = 1;
	double sj = axis == 1 ? -s : s;
	r[j][j] = c;
	r[k][j] = sj;
	r[j][k] = -sj;
	r[k][k] = c;
}

/* c = a * b (row-major 3x3 as 9 doubles) with the arithmetic of fmt_kin_mat_mul (same products,
 * summed in the same order), inline for the per-frame paths; c must not alias a or b. */
static inline void fmt_kin_mat_mul_into(const double *a, const double *b, double *c)
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
				       a[3 * i + 2] * b[6 + j];
}

/* c = a * b for 3x3 matrices stored row-major as 9 doubles (pass &m[0][0]); c may alias a or b. */
void fmt_kin_mat_mul(const double *a, const double *b, double *c);

/* out = a * b (apply b first, then a); out may alias a or b. */
void fmt_kin_compose(const fmt_xform *a, const fmt_xform *b, fmt_xform *out);

#endif
