/* num/fastfloat.h — exact decimal text to double: what strtod gives, bit for bit, faster.
 *
 * Guarantee: whenever a function here returns a value, it is the double strtod returns for the
 * same text (correctly rounded, round-half-even; signed zeros kept). When it cannot be sure it
 * declines (returns 0) and the caller uses strtod, so the pair is always strtod-exact.
 * Accepted: a plain decimal [+-]digits[.digits][(e|E)[+-]digits] (digits on at least one side of
 * the point) with at most 19 significant digits and a decimal exponent within +-27 after
 * folding, a normal (not subnormal, not overflowing) result. That is m * 10^e with m < 2^64:
 * when m <= 2^53 and |e| <= 22 both m and 10^|e| are exact doubles and one IEEE multiplication
 * or division is correctly rounded (Clinger's fast path); otherwise the 128-bit product of m
 * with 5^e (exact) or with 2^n / 5^-e rounded to 64 bits is within two units of the exact
 * value's top 64 bits, and rounding those to double is exact unless their 11 dropped bits sit
 * within three units of the halfway pattern: those cases are declined (the idea of Clinger's and
 * Lemire's fast paths). Declined as well: infinity, nan, hex floats, anything longer.
 * One scalar form on every machine (no vector paths: issue 16 measured them within noise end to
 * end, bench/clean/run_numbers.py). Both functions read only the bytes they are given: no NUL
 * terminator is needed and nothing past the end is loaded. Pure: no I/O, no allocation, no
 * global state; the ground floor (includes only the C library), used by formats/ and proto/.
 */
#ifndef MOCAP_NUM_FASTFLOAT_H
#define MOCAP_NUM_FASTFLOAT_H

#include <stddef.h>

/* Parse all of s[0..n) (no surrounding blanks). Returns 1 with *out set to strtod's double, or
 * 0 when the text is not of the accepted form or the conversion declines (the caller uses
 * strtod, which also words the error). */
int num_fastfloat_parse(const char *s, size_t n, double *out);

/* Parse the longest number of the accepted form at the start of [s, limit). Returns the number
 * of bytes it spans (> 0) with *out strtod's double, or 0 when there is none or the conversion
 * declines (the caller then finds the cell's end itself and uses num_fastfloat_parse / strtod).
 * A prefix that ends in an incomplete exponent ("1e", "1e+") is declined, not shortened. A
 * number that runs up to limit ends there. */
size_t num_fastfloat_prefix(const char *s, const char *limit, double *out);

#endif
