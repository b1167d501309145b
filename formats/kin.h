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

/* c = a * b for 3x3 matrices stored row-major as 9 doubles (pass &m[0][0]); c may alias a or b. */
void fmt_kin_mat_mul(const double *a, const double *b, double *c);

/* out = a * b (apply b first, then a); out may alias a or b. */
void fmt_kin_compose(const fmt_xform *a, const fmt_xform *b, fmt_xform *out);

#endif
