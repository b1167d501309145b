/* num/numfmt.h — doubles and integers to decimal text, the writing half of num/ (the reading half
 * is num/fastfloat.h). Used by proto/jsonw.c for every number of the wire protocol (and, through
 * proto_jsonw_fmt_double, by the CSV columns of mocap-clean and mocap-sub).
 *
 * Guarantees:
 * - num_fmt_double: 12 significant digits; strtod of the text is within one unit of the 12th
 *   digit of v (relative error <= 5e-12). Algorithm: decimal exponent estimated from the binary
 *   exponent (corrected by one comparison), scale by a power-of-ten table to [1e11, 1e12), round
 *   to a 12-digit integer, print its digits, trim trailing zeros. Fixed notation for
 *   1e-5 <= |v| < 1e15 after rounding ("0.125", "120", "-0.00001"), exponent notation otherwise,
 *   without leading zeros in the exponent ("1.5e-7", "2.5e+20").
 * - num_fmt_double_exact: the round trip: strtod of the text is v, bit for bit. 15 significant
 *   digits by the same routine when they read back to v (trailing zeros trimmed: "0.1",
 *   "1234.5678"), else the first of %.16g / %.17g that does.
 * - Both: -0 and 0 -> "0"; NaN and +-Inf -> "null" (the JSON spelling). One scalar form on every
 *   machine: no vector paths.
 * - num_fmt_u64: every digit, no sign, no padding.
 * Pure: no allocation, no global state; digits and '.' are written directly (only the rare
 * %.16g/%.17g fallback of num_fmt_double_exact calls snprintf).
 */
#ifndef MOCAP_NUM_NUMFMT_H
#define MOCAP_NUM_NUMFMT_H

#include <stddef.h>
#include <stdint.h>

/* Longest text a double formatter writes, incl. the NUL: "-d.ddddddddddddddde-308". */
#define NUM_FMT_DOUBLE_MAX 32

/* v with 12 significant digits into out[NUM_FMT_DOUBLE_MAX] (NUL-terminated; all
 * NUM_FMT_DOUBLE_MAX bytes may be used as scratch, so out must really be that large). Returns
 * the length. */
size_t num_fmt_double(double v, char *out);

/* v losslessly into out[NUM_FMT_DOUBLE_MAX] (NUL-terminated, the same scratch rule). Returns the
 * length. */
size_t num_fmt_double_exact(double v, char *out);

/* v's decimal digits into out[20] (not NUL-terminated). Returns the length, 1..20. */
size_t num_fmt_u64(uint64_t v, char *out);

#endif
