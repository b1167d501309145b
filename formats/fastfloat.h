/* formats/fastfloat.h — exact decimal-to-double conversion for the common case, faster than strtod.
 *
 * A plain decimal [+-]digits[.digits][(e|E)[+-]digits] with at most 19 significant digits and a
 * decimal exponent within +-27 is m * 10^e with m < 2^64 and 10^|e| exact in x87 extended
 * precision: one multiplication or division there is correctly rounded to 64 bits, which is
 * within half a unit of the 64-bit result of the exact value, so rounding that result to double
 * is exact unless its 11 dropped bits sit within one unit of the halfway pattern. Those rare
 * cases, and everything else, are left to strtod by the caller.
 */
#ifndef MOCAP_FORMATS_FASTFLOAT_H
#define MOCAP_FORMATS_FASTFLOAT_H

#include <stddef.h>

/* Parse s[0..n) (no surrounding blanks). Returns 1 with *out set when the fast path applies and
 * the result is certainly the correctly rounded double (as strtod gives); 0 when the caller must
 * use strtod (syntax it does not cover, too many digits, large exponents, subnormal or overflowing
 * results, or a near-halfway case). Never reads past s + n. */
int fmt_fastfloat_parse(const char *s, size_t n, double *out);

#endif
