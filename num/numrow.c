/* num/numrow.c — num_numrow_parse: a row's plain decimals many at a time (see numrow.h).
 *
 * Per 64-byte window at p (80 readable bytes: a number's 16-byte load may start at byte 63):
 * bit masks of the digits, points, minus signs, separators and NULs; from them the first byte
 * of every token (S) and the byte that ends it (E: its separator or the row's NUL), and every
 * byte that breaks the shape (anything but digits, points and a leading minus; a point first,
 * after the minus or last; a lone minus). Tokens are then taken from S and E lowest bit first:
 * two one-cycle bit chains, so one token's conversion does not wait for the last one's end.
 * Shape: only digits, at most one point with a digit on each side, a minus sign only first, 1..19
 * digits. Its value (up to 16 bytes and 15 digits): the 16 bytes from its start, each minus '0'
 * (saturating: '-' and '.' become 0); one shuffle moves the fraction digits to the top lanes
 * (the last digit to lane 15) and the integer digits to the lanes just below them (skipping the
 * point), lanes without a source cleared (pshufb clears lanes whose index is negative); then
 * pairs x10, x100, x10000 (multiply-adds) leave the two 8-digit halves, m = hi * 10^8 + lo, and
 * the double is m / (+-10^f) (f fraction digits, the sign in the divisor). A longer token is folded
 * as its last 16 bytes and the bytes before them, then converted as numrow.h says. A token that
 * does not end inside the window starts the next window (tokens of 64 bytes are not ours).
 * Most windows (the readers' "%f" rows) hold only short, well-formed tokens: that is checked for
 * the whole window on the masks, and then its tokens are converted in a loop of known length
 * without checks of their own, the shuffle from a table by length and fraction digits.
 */
#include "num/numrow.h"

#include "num/fastfloat.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

static const double NUMROW_POW10[2][16] = {
	{ 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15 },
	{ -1e0, -1e1, -1e2, -1e3, -1e4, -1e5, -1e6, -1e7, -1e8, -1e9, -1e10, -1e11, -1e12, -1e13,
	  -1e14, -1e15 },
};

/* Loaded 16 bytes at a time from an offset: NUMROW_IOTA + len holds j + len - 16 in lane j
 * (the shuffle's source lanes for a right-aligned token of len bytes), NUMROW_LOWER + 16 - b
 * holds -1 in the lanes j < b (those take their digit from one lane lower: the point). */
static const signed char NUMROW_IOTA[32] = {
	-16, -15, -14, -13, -12, -11, -10, -9, -8, -7, -6, -5, -4, -3, -2, -1,
	0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15,
};
static const signed char NUMROW_LOWER[32] = {
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
};

#define NUMROW_AVX2 __attribute__((target("avx2,bmi,bmi2")))

/* A window's bit masks (bit i = byte p[i]). */
typedef struct numrow_masks {
	uint64_t dig, pt, sp, nul, minus;
} numrow_masks;

NUMROW_AVX2 static inline uint64_t numrow_eq2(__m256i a, __m256i b, char c)
{
	__m256i k = _mm256_set1_epi8(c);
	uint32_t lo = (uint32_t)_mm256_movemask_epi8(_mm256_cmpeq_epi8(a, k));
	uint32_t hi = (uint32_t)_mm256_movemask_epi8(_mm256_cmpeq_epi8(b, k));
	return (uint64_t)hi << 32 | lo;
}

NUMROW_AVX2 static inline __attribute__((always_inline)) numrow_masks
numrow_window_avx2(const char *p, num_numrow_sep sep)
{
	__m256i a = _mm256_loadu_si256((const __m256i *)(const void *)p);
	__m256i b = _mm256_loadu_si256((const __m256i *)(const void *)(p + 32));
	__m256i c0 = _mm256_set1_epi8('0'), nine = _mm256_set1_epi8(9);
	__m256i da = _mm256_sub_epi8(a, c0), db = _mm256_sub_epi8(b, c0);
	numrow_masks m;
	m.dig = (uint64_t)(uint32_t)_mm256_movemask_epi8(
			_mm256_cmpeq_epi8(_mm256_min_epu8(db, nine), db)) << 32 |
		(uint32_t)_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_min_epu8(da, nine), da));
	m.pt = numrow_eq2(a, b, '.');
	m.nul = numrow_eq2(a, b, '\0');
	m.minus = numrow_eq2(a, b, '-');
	if (sep == NUM_NUMROW_BLANKS)
		m.sp = numrow_eq2(a, b, ' ') | numrow_eq2(a, b, '\t') | numrow_eq2(a, b, '\r');
	else
		m.sp = numrow_eq2(a, b, sep == NUM_NUMROW_TAB ? '\t' : ',');
	return m;
}

/* The 16 bytes at t as digits shuffled by idx (see numrow_fold), then folded: dword 0 = the
 * value of the top 8 digit lanes, dword 1 = of the low 8. */
NUMROW_AVX2 static inline __attribute__((always_inline)) __m128i
numrow_fold_idx(const char *t, __m128i idx)
{
	__m128i d = _mm_subs_epu8(_mm_loadu_si128((const __m128i *)(const void *)t),
				  _mm_set1_epi8('0')); /* '-' and '.' saturate to 0 */
	__m128i x = _mm_shuffle_epi8(d, idx);
	x = _mm_maddubs_epi16(x, _mm_set1_epi16(0x010a));
	x = _mm_madd_epi16(x, _mm_set1_epi32(0x00010064));
	x = _mm_packs_epi32(x, x);
	return _mm_madd_epi16(x, _mm_set1_epi32(0x00012710));
}

/* The digits of the len (<= 16) bytes at t, right-aligned, with the point squeezed out when b
 * > 0 (lanes j < b take their digit from one lane lower: b = 16 - digits after the point),
 * folded as numrow_fold_idx does (see the file comment). */
NUMROW_AVX2 static inline __attribute__((always_inline)) __m128i
numrow_fold(const char *t, unsigned len, unsigned b)
{
	return numrow_fold_idx(t, _mm_add_epi8(
		_mm_loadu_si128((const __m128i *)(const void *)(NUMROW_IOTA + len)),
		_mm_loadu_si128((const __m128i *)(const void *)(NUMROW_LOWER + 16 - b))));
}

/* *out = m / (+-10^nf) for the folded halves x of numrow_fold (m < 10^15 < 2^52, so m | 2^52's
 * exponent bits read as a double is 2^52 + m exactly; -(m / d) = m / -d exactly). */
NUMROW_AVX2 static inline __attribute__((always_inline)) void
numrow_finish(__m128i x, unsigned nf, uint64_t neg, double *out)
{
	__m128i m = _mm_add_epi64(_mm_mul_epu32(x, _mm_set1_epi64x(100000000)),
				  _mm_srli_epi64(x, 32));
	__m128d r = _mm_sub_sd(_mm_castsi128_pd(_mm_or_si128(m, _mm_set1_epi64x(0x4330000000000000))),
			       _mm_set_sd(4503599627370496.0));
	r = _mm_div_sd(r, _mm_load_sd(&NUMROW_POW10[neg][nf]));
	_mm_store_sd(out, r);
}

/* NUMROW_SHUF[len][nf]: the shuffle of numrow_fold for a token of len <= 15 bytes with nf
 * digits after its point (0: no point), filled at start-up: lane j takes byte j + len - 16, the
 * lanes below the fraction (j < 16 - nf, when nf > 0) one byte lower (the point skipped);
 * negative indices clear the lane. One load instead of two and an add. */
static signed char NUMROW_SHUF[16][16][16] __attribute__((aligned(16)));

static void numrow_shuf_init(void)
{
	for (int len = 0; len < 16; len++)
		for (int nf = 0; nf < 16; nf++)
			for (int j = 0; j < 16; j++) {
				int src = j + len - 16 - (nf > 0 && j < 16 - nf);
				NUMROW_SHUF[len][nf][j] = (signed char)(src < 0 ? -1 : src);
			}
}

/* numrow_value for the windows whose tokens are all short (see numrow_run): len <= 15, the
 * shuffle from NUMROW_SHUF. */
NUMROW_AVX2 static inline __attribute__((always_inline)) void
numrow_value_short(const char *t, unsigned len, unsigned nf, uint64_t neg, double *out)
{
	numrow_finish(numrow_fold_idx(t, _mm_load_si128((const __m128i *)(const void *)
							 NUMROW_SHUF[len][nf])),
		      nf, neg, out);
}

/* The value of a token of len <= 16 bytes with at most 15 digits, nf of them after its point
 * (point: 1 when it has one), its sign neg. */
NUMROW_AVX2 static inline __attribute__((always_inline)) void
numrow_value(const char *t, unsigned len, unsigned nf, int point, uint64_t neg, double *out)
{
	numrow_finish(numrow_fold(t, len, point ? 16 - nf : 0), nf, neg, out);
}

/* The value of a longer token (16 < len <= 24 bytes, or 16 digits; at most 19 digits), its point
 * at k (len when none): the last 16 bytes and the h = len - 16 before them folded apart, m =
 * head * 10^(tail digits) + tail < 10^19. Up to 2^53 Clinger's division; above, the 128-bit
 * product of num_fastfloat_wide_frac, which declines near-halfway cases (returns 0: the run
 * stops before this token and strtod decides). */
NUMROW_AVX2 static inline __attribute__((always_inline)) int
numrow_value_long(const char *t, unsigned len, unsigned k, unsigned nf, uint64_t neg,
		  double *out)
{
	unsigned h = len - 16, in_tail = k >= h && k < len;
	__m128i xt = numrow_fold(t + h, 16, in_tail ? 16 - nf : 0);
	__m128i xh = numrow_fold(t, h, k < h ? 16 - (h - 1 - k) : 0);
	uint64_t qt = (uint64_t)_mm_cvtsi128_si64(xt), qh = (uint64_t)_mm_cvtsi128_si64(xh);
	uint64_t tail = (qt & 0xffffffffu) * 100000000u + (qt >> 32);
	uint64_t m = (qh >> 32) * NUM_FASTFLOAT_POW10U[16 - in_tail] + tail;
	if (m <= (uint64_t)1 << 53) {
		double r = (double)(int64_t)m / NUM_FASTFLOAT_POW10D[nf]; /* nf <= 19: exact 10^nf */
		uint64_t bits;
		memcpy(&bits, &r, sizeof(bits));
		bits |= neg << 63;
		memcpy(out, &bits, sizeof(bits));
		return 1;
	}
	return nf && num_fastfloat_wide_frac(m, nf, (int)neg, out);
}

/* The run for one separator kind (a constant after inlining). Per window, from the masks: T
 * the token bytes (neither separator nor NUL), S the first byte of each token, E the byte that
 * ends each token (its separator or the row's NUL), both up to the row's first NUL; bad the
 * bytes no number of the shape has (anything but digits, points and a leading minus; a point
 * first, after the minus or last; a lone minus). Tokens are taken in order from S and E (two
 * independent bit chains, so their conversions overlap); a token that holds a bad byte, or two
 * points, or is empty, too long or has 20 digits, ends the run before it. A token that does not
 * end inside the window starts the next one (tokens of 64 bytes are not ours). */
NUMROW_AVX2 static inline __attribute__((always_inline)) size_t
numrow_run(const char *s, const char *limit, num_numrow_sep sep, double *out, size_t max,
	   const char **end)
{
	const char *p = s, *done = s;
	double *o = out, *o_end = out + max;
	int first = 1;
	while (o < o_end && limit - p >= 80) {
		numrow_masks w = numrow_window_avx2(p, sep);
		uint64_t lim = _blsmsk_u64(w.nul); /* bits up to the first NUL (all without one) */
		uint64_t T = ~(w.sp | w.nul), S, E;
		if (sep == NUM_NUMROW_BLANKS) {
			if (first && !(T & 1))
				break; /* s on a blank: no number here */
			S = T & ~(T << 1) & lim;
			E = ~T & (T << 1) & lim;
		} else {
			S = (w.sp << 1 | 1) & lim;
			E = (w.sp | w.nul) & lim;
		}
		first = 0;
		uint64_t lead = w.minus & S, last = E >> 1;
		uint64_t bad = (T & lim & ~(w.dig | w.pt | lead)) |
			       (w.pt & (S | lead << 1 | last)) | (lead & last);
		unsigned badpos = (unsigned)_tzcnt_u64(bad);
		/* The common window: every token that ends in it before the first bad byte is short
		 * (no run of 16 token bytes), none is empty, none has two points (the points and ends
		 * in order, compressed by pext: no two points in a row). Its tokens need no check of
		 * their own: a loop of known length over them. */
		uint64_t eok = E & _bzhi_u64(~(uint64_t)0, badpos + 1);
		if (eok) {
			uint64_t r = T & (T >> 1);
			r &= r >> 2;
			r &= r >> 4;
			r &= r >> 8;
			uint64_t upto = _bzhi_u64(~(uint64_t)0, 63 - (unsigned)__builtin_clzll(eok));
			uint64_t pts = w.pt & upto, c;
			if (!(r & upto) && !(S & eok) && /* cheapest first: long tokens (CSV) fail here */
			    (c = _pext_u64(pts, pts | eok), !(c & (c >> 1)))) {
				size_t n = (size_t)__builtin_popcountll(eok), room = (size_t)(o_end - o);
				if (n > room)
					n = room;
				unsigned en = 0;
				for (size_t i = 0; i < n; i++) {
					unsigned st = (unsigned)_tzcnt_u64(S);
					en = (unsigned)_tzcnt_u64(E);
					S = _blsr_u64(S);
					E = _blsr_u64(E);
					unsigned len = en - st;
					uint64_t ptk = _bzhi_u64(w.pt >> st, len);
					unsigned k = (unsigned)_tzcnt_u64(ptk | (uint64_t)1 << len);
					unsigned nf = ptk ? len - 1 - k : 0;
					numrow_value_short(p + st, len, nf, (w.minus >> st) & 1, o++);
				}
				done = p + en;
				if (o == o_end)
					goto stop; /* E keeps the tokens after: a bad one stops below */
			}
		}
		while (E) {
			unsigned st = (unsigned)_tzcnt_u64(S), en = (unsigned)_tzcnt_u64(E);
			S = _blsr_u64(S);
			E = _blsr_u64(E);
			unsigned len = en - st;
			if (en > badpos || len - 1 > 23)
				goto stop; /* another byte, or empty, or longer than 24 bytes */
			uint64_t ptk = _bzhi_u64(w.pt >> st, len);
			if (ptk & (ptk - 1))
				goto stop; /* two points */
			uint64_t neg = (w.minus >> st) & 1;
			unsigned hp = ptk != 0;
			unsigned nd = len - (unsigned)neg - hp;
			unsigned k = (unsigned)_tzcnt_u64(ptk | (uint64_t)1 << len);
			unsigned nf = hp ? len - 1 - k : 0;
			if (nd > 19)
				goto stop;
			if (len <= 16 && nd <= 15)
				numrow_value(p + st, len, nf, (int)hp, neg, o);
			else if (!numrow_value_long(p + st, len, k, nf, neg, o))
				goto stop;
			o++;
			done = p + en;
			if (o == o_end)
				goto stop;
		}
		if (w.nul & lim)
			goto stop; /* the row ends in this window */
		unsigned next = S ? (unsigned)_tzcnt_u64(S) : 64;
		if (next == 0)
			goto stop; /* a token of 64 bytes or more */
		p += next;
	}
stop:
	*end = done;
	return (size_t)(o - out);
}

#define NUMROW_VARIANT(name, sep)                                                              \
	NUMROW_AVX2 static size_t name(const char *s, const char *limit, double *out,         \
				       size_t max, const char **end)                          \
	{                                                                                      \
		return numrow_run(s, limit, sep, out, max, end);                               \
	}
NUMROW_VARIANT(numrow_blanks, NUM_NUMROW_BLANKS)
NUMROW_VARIANT(numrow_tab, NUM_NUMROW_TAB)
NUMROW_VARIANT(numrow_comma, NUM_NUMROW_COMMA)

/* 1 with AVX2 (and BMI1/2), 0 without or when MOCAP_NUMROW=off is in the environment (tests and
 * benchmarks compare the readers with and without it). An AVX-512BW form (one 64-byte compare
 * per class) measured 20 % slower than this one on the AMD EPYC of our hosts, so there is none. */
static int numrow_use = -1; /* set once, before main (no race) */

__attribute__((constructor)) static void numrow_init(void)
{
	numrow_shuf_init();
	const char *e = getenv("MOCAP_NUMROW");
	numrow_use = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") &&
		     __builtin_cpu_supports("bmi2") && !(e && !strcmp(e, "off"));
}

int num_numrow_available(void)
{
	if (numrow_use < 0)
		numrow_init();
	return numrow_use;
}

size_t num_numrow_parse(const char *s, const char *limit, num_numrow_sep sep, double *out,
			size_t max, const char **end)
{
	switch (numrow_use * 3 + (int)sep) {
	case 3: return numrow_blanks(s, limit, out, max, end);
	case 4: return numrow_tab(s, limit, out, max, end);
	case 5: return numrow_comma(s, limit, out, max, end);
	default:
		*end = s;
		return 0;
	}
}

#else

int num_numrow_available(void)
{
	return 0;
}

size_t num_numrow_parse(const char *s, const char *limit, num_numrow_sep sep, double *out,
			size_t max, const char **end)
{
	(void)limit;
	(void)sep;
	(void)out;
	(void)max;
	*end = s;
	return 0;
}

#endif
