/* formats/fastfloat.h — exact decimal-to-double conversion for the common case, faster than strtod.
 *
 * A plain decimal [+-]digits[.digits][(e|E)[+-]digits] with at most 19 significant digits and a
 * decimal exponent within +-27 is m * 10^e with m < 2^64. Conversion: when m <= 2^53 and |e| <= 22
 * both m and 10^|e| are exact doubles, so one IEEE multiplication or division is correctly
 * rounded (Clinger's fast path). Otherwise the 128-bit product of m with 5^e (exact) or with
 * 2^n / 5^-e rounded to 64 bits is within two units of the exact value's top 64 bits; rounding
 * those to double is then exact unless their 11 dropped bits sit within three units of the
 * halfway pattern. Those rare cases, and everything else, are left to strtod by the caller.
 */
#ifndef MOCAP_FORMATS_FASTFLOAT_H
#define MOCAP_FORMATS_FASTFLOAT_H

#include <stddef.h>

/* Parse s[0..n) (no surrounding blanks). Returns 1 with *out set when the fast path applies and
 * the result is certainly the correctly rounded double (as strtod gives); 0 when the caller must
 * use strtod (syntax it does not cover, too many digits, large exponents, subnormal or overflowing
 * results, or a near-halfway case). Never reads past s + n. */
int fmt_fastfloat_parse(const char *s, size_t n, double *out);

/* Parse the number at the start of the NUL-terminated s: the longest prefix of the form above.
 * Returns the number of bytes it spans (> 0) with *out the correctly rounded double, or 0 when
 * there is no such prefix or the fast path declines it (the caller then finds the cell's end
 * itself and uses fmt_fastfloat_parse / strtod). A prefix that ends in an incomplete exponent
 * ("1e", "1e+") is declined, not shortened. [s, limit) must be readable (limit >= the NUL + 1):
 * digits are loaded eight at a time where they fit below limit; bytes after the number's end
 * may be loaded but do not change the result. */
size_t fmt_fastfloat_prefix(const char *s, const char *limit, double *out);

#endif
