/* tests/num/test_numrow.c — num_numrow_parse against a naive reference: a byte-by-byte
 * tokenizer with the shape rule of numrow.h (optional '-', 1..15 digits, at most one '.' with a
 * digit on each side, 16 bytes at most) and strtod for the values, compared bit for bit.
 * Rows are random mixes of numbers printed as "%.{0..15}f", "%.{16..19}f", "%.17g" (the CSV
 * writer's) and "%d" of magnitudes 1e-6..1e15 (both signs, leading zeros, signed zeros), tokens
 * the fast form must leave to the caller ("1e5", "+1", ".5", "5.", "1.2.3", "-", "nan", 20
 * digits, 25 bytes, integers above 2^53, "1#", empty cells), in all three separator kinds with
 * runs of blanks, CRs and trailing separators; above 2^53 the reference declines what
 * num_fastfloat_wide_frac declines (near halfway). Each
 * row is placed twice: with 100 readable bytes after its NUL, where the run must stop exactly
 * where the reference stops (count, values, end), and as the last bytes of an exact-size
 * allocation (limit = NUL + 1), where it may stop earlier but must agree on what it parsed and
 * never read past the limit (the sanitizer build checks that). max is sometimes small.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "num/fastfloat.h"
#include "num/numrow.h"
#include "tests/testutil.h"

static uint64_t rng = 0x9e3779b97f4a7c15ull;

static uint64_t next_u(void)
{
	return test_xorshift(&rng);
}

static int is_sep(char c, num_numrow_sep sep)
{
	if (sep == NUM_NUMROW_BLANKS)
		return c == ' ' || c == '\t' || c == '\r';
	return c == (sep == NUM_NUMROW_TAB ? '\t' : ',');
}

/* 1 when the token t[0..len) is numrow's: the shape, and for a value above 2^53 (longer than
 * 16 bytes or 16 digits) the 128-bit conversion certain of its rounding (the vector form
 * leaves the near-halfway cases to strtod: the same decision function, num_fastfloat_wide_frac,
 * itself checked against strtod in test_fastfloat). */
static int ref_shape(const char *t, size_t len)
{
	if (len < 1 || len > 24)
		return 0;
	size_t i = t[0] == '-', nd = 0, points = 0, k = 0, nf = 0;
	uint64_t m = 0;
	for (; i < len; i++) {
		if (t[i] >= '0' && t[i] <= '9') {
			nd++;
			nf += points;
			if (nd <= 19)
				m = m * 10 + (uint64_t)(t[i] - '0');
		} else if (t[i] == '.') {
			points++;
			k = i;
		} else {
			return 0;
		}
	}
	size_t first = t[0] == '-';
	if (points > 1 || nd < 1 || nd > 19)
		return 0;
	if (points && (k == first || k == len - 1))
		return 0;
	if ((len > 16 || nd > 15) && m > (uint64_t)1 << 53) {
		double x;
		return nf > 0 && num_fastfloat_wide_frac(m, (unsigned)nf, t[0] == '-', &x);
	}
	return 1;
}

/* The reference run: count, values, end. */
static size_t ref_parse(const char *s, num_numrow_sep sep, double *out, size_t max,
			const char **end)
{
	const char *p = s;
	size_t n = 0;
	*end = s;
	while (n < max) {
		size_t len = 0;
		while (p[len] && !is_sep(p[len], sep))
			len++;
		if (!ref_shape(p, len))
			break;
		out[n++] = strtod(p, NULL);
		p += len;
		*end = p;
		if (!*p || n == max)
			break;
		if (sep == NUM_NUMROW_BLANKS)
			while (is_sep(*p, sep))
				p++;
		else
			p++;
	}
	return n;
}

static void put_number(char *b, size_t cap)
{
	int kind = (int)(next_u() % 60);
	static const char *const odd[] = { "1e5", "+1", ".5", "5.", "1.2.3", "-", "nan",
					   "12345678901.2345678901", "123456789012345678901",
					   "-0.00000000000000000000001", "12345678901234567",
					   "-9007199254740993",
					   "1#", "", "-.5", "1-2", "0x10", "--1", "inf" };
	if (kind == 0) {
		snprintf(b, cap, "%s", odd[next_u() % (sizeof(odd) / sizeof(odd[0]))]);
		return;
	}
	double mag = 1e-6;
	unsigned top = next_u() % 8 ? 14 : 22; /* (separate statements: one order of the draws) */
	for (int e = (int)(next_u() % top); e > 0; e--)
		mag *= 10.0;
	double v = (double)(next_u() % 1000000007u) / 1000000007.0 * mag;
	if (next_u() % 3 == 0)
		v = -v;
	if (kind >= 40) { /* long: %.17g as our CSV writer, or 16..19 decimals */
		if (kind >= 50) {
			snprintf(b, cap, "%.17g", v);
		} else {
			int prec = 16 + (int)(next_u() % 4);
			snprintf(b, cap, "%.*f", prec, v / mag);
		}
		return;
	}
	if (kind == 1) {
		const char *sign = next_u() % 2 ? "-" : "";
		snprintf(b, cap, "%s0.%0*d", sign, (int)(next_u() % 8 + 1), 0);
	} else if (kind == 2) {
		snprintf(b, cap, "%lld", (long long)(v / 1e6));
	} else if (kind == 3) {
		snprintf(b, cap, "00%.3f", v < 0 ? -v / 1e9 : v / 1e9);
	} else {
		unsigned prec = next_u() % 4 ? 8 : 16;
		snprintf(b, cap, "%.*f", (int)(next_u() % prec), v);
	}
}

static void make_row(char *row, size_t cap, num_numrow_sep sep)
{
	size_t len = 0, cells = 1 + next_u() % 40;
	row[0] = '\0';
	for (size_t c = 0; c < cells && len + 64 < cap; c++) {
		if (c) {
			if (sep == NUM_NUMROW_BLANKS) {
				static const char bl[3] = { ' ', '\t', '\r' };
				int runs = 1 + (int)(next_u() % 4 == 0 ? next_u() % 70 : 0);
				for (int r = 0; r < runs; r++)
					row[len++] = bl[next_u() % 3];
			} else {
				row[len++] = sep == NUM_NUMROW_TAB ? '\t' : ',';
			}
		}
		char num[64];
		put_number(num, sizeof(num));
		memcpy(row + len, num, strlen(num));
		len += strlen(num);
	}
	if (next_u() % 5 == 0)
		row[len++] = sep == NUM_NUMROW_COMMA ? ',' : '\t';
	row[len] = '\0';
}

static int same_bits(double a, double b)
{
	return memcmp(&a, &b, sizeof(a)) == 0;
}

int main(void)
{
	if (!num_numrow_available()) {
		const char *s = "1.5 2.5", *end = NULL;
		double v[2];
		CHECK(num_numrow_parse(s, s + 8, NUM_NUMROW_BLANKS, v, 2, &end) == 0 && end == s,
		      "without AVX2: nothing parsed, end = s");
		fprintf(stderr, "test_numrow: no AVX2 on this CPU: only the fallback checked\n");
		return test_done("test_numrow");
	}
	enum { ROWS = 60000, CAP = 2048 };
	static char row[CAP];
	static double got[64], want[64];
	long numbers = 0, mismatch = 0, fewer = 0;
	for (int i = 0; i < ROWS; i++) {
		num_numrow_sep sep = (num_numrow_sep)(i % 3);
		make_row(row, CAP, sep);
		size_t len = strlen(row), max = 64;
		if (next_u() % 8 == 0)
			max = next_u() % 5;
		const char *rend, *gend;
		size_t rn = ref_parse(row, sep, want, max, &rend);
		/* roomy: 100 readable bytes after the NUL, filled with more numbers of the row's
		 * kind ("7,7,..."): they must not be read */
		char *a = malloc(len + 101);
		memcpy(a, row, len + 1);
		const char fill_sep = sep == NUM_NUMROW_COMMA ? ',' : sep == NUM_NUMROW_TAB ? '\t' : ' ';
		for (size_t q = 0; q < 100; q++)
			a[len + 1 + q] = q % 2 ? fill_sep : '7';
		size_t gn = num_numrow_parse(a, a + len + 101, sep, got, max, &gend);
		int bad = gn != rn || gend - a != rend - row;
		for (size_t k = 0; k < gn && k < rn && !bad; k++)
			bad = !same_bits(got[k], want[k]);
		if (bad && mismatch++ < 10)
			CHECK(0, "row %d (sep %d, max %zu) '%s': got %zu numbers, end %td; want %zu, "
			      "end %td", i, (int)sep, max, row, gn, gend - a, rn, rend - row);
		numbers += (long)gn;
		free(a);
		/* tight: the row's NUL is the last readable byte */
		char *b = malloc(len + 1);
		memcpy(b, row, len + 1);
		gn = num_numrow_parse(b, b + len + 1, sep, got, max, &gend);
		bad = gn > rn;
		for (size_t k = 0; k < gn && !bad; k++)
			bad = !same_bits(got[k], want[k]);
		if (!bad && gn == rn)
			bad = gend - b != rend - row;
		if (gn < rn)
			fewer++;
		if (bad && mismatch++ < 10)
			CHECK(0, "tight row %d '%s': got %zu numbers, want <= %zu, same bits", i, row,
			      gn, rn);
		free(b);
	}
	CHECK(mismatch == 0, "%ld of %d rows x 2 placements differ from the reference", mismatch,
	      ROWS);
	/* the fast form must take the bulk: a test where it declined everything would pass above */
	CHECK(numbers > 5L * ROWS, "numbers parsed by the vector form: %ld (want > %ld)", numbers,
	      5L * ROWS);
	fprintf(stderr, "test_numrow: %d rows, %ld numbers equal to strtod's bits; %ld tight rows "
		"stopped early (allowed)\n", ROWS, numbers, fewer);
	/* fixed cases */
	{
		static const char s[100] = "-0.000 0 12.5 -7 00012.50 123456789012345 1.5e3";
		double v[8];
		const char *e;
		size_t n = num_numrow_parse(s, s + 100, NUM_NUMROW_BLANKS, v, 8, &e);
		CHECK(n == 6 && e == strstr(s, " 1.5e3"), "fixed row: %zu numbers, end %td (want 6, %td)",
		      n, e - s, strstr(s, " 1.5e3") - s);
		CHECK(n >= 6 && same_bits(v[0], -0.0) && v[1] == 0 && v[2] == 12.5 && v[3] == -7 &&
		      v[4] == 12.5 && v[5] == 123456789012345.0, "fixed row values");
		static const char t[100] = "1.5\t\t2";
		n = num_numrow_parse(t, t + 100, NUM_NUMROW_TAB, v, 8, &e);
		CHECK(n == 1 && e == t + 3, "empty TAB cell ends the run: %zu, end %td", n, e - t);
	}
	return test_done("test_numrow");
}
