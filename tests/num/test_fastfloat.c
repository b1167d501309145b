/* tests/num/test_fastfloat.c — the fast decimal parser against strtod, bit for bit: random
 * doubles of every magnitude printed as %.17g, %.16g, %.15g, %.12g, %.6f, %g and %e, random digit
 * strings with random exponents and leading/trailing zeros, 16..19-digit decimals (the 128-bit
 * path) including ones a hair from halfway between two doubles, and hand-picked edge cases.
 * Every input the fast path accepts must give exactly strtod's double; the test also reports how
 * often the fast path applied (it must be most of the time for writer-like numbers, or it is
 * useless). The prefix form is checked on the same texts followed by a delimiter, in heap
 * buffers that end right at the limit it is given (ASan sees any load past it): its length must
 * be strtod's end and its value strtod's; also in long buffers whose bytes after the cell are
 * more number-like text ("i.f" shapes of every length), and in buffers that end right after the
 * number with no NUL at all (the contract: nothing past limit is read; ASan checks it). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "num/fastfloat.h"
#include "tests/testutil.h"

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint64_t next(void)
{
	return test_xorshift(&rng);
}

static long taken, tried, wrong, ptaken, pwrong, nonul, nonul_wrong;

/* The prefix parser on b (s and what follows it, readable up to limit) against strtod: when it
 * takes a number, its length must be strtod's end and its value strtod's, bit for bit. */
static void prefix_check(const char *b, const char *limit, const char *s, const char *after)
{
	double got;
	size_t used = num_fastfloat_prefix(b, limit, &got);
	if (!used)
		return;
	char *end;
	double want = strtod(b, &end);
	ptaken++;
	if ((size_t)(end - b) != used || memcmp(&got, &want, sizeof(double)) != 0) {
		if (pwrong < 10)
			fprintf(stderr, "prefix mismatch: '%s' + '%s': fast %zu %.17g, strtod %zu %.17g\n",
				s, after, used, got, (size_t)(end - b), want);
		pwrong++;
	}
}

/* s alone in a heap buffer of exactly its length (no NUL, limit = its end): when the prefix form
 * takes it, all of it, with strtod's value; num_fastfloat_parse likewise. */
static void prefix_nonul(const char *s)
{
	size_t n = strlen(s);
	char *b = malloc(n ? n : 1);
	memcpy(b, s, n);
	char *end;
	double want = strtod(s, &end), got;
	size_t used = num_fastfloat_prefix(b, b + n, &got);
	if (used) {
		nonul++;
		if (used != (size_t)(end - s) || memcmp(&got, &want, sizeof(double)) != 0) {
			if (nonul_wrong < 10)
				fprintf(stderr, "no-NUL prefix mismatch: '%s': fast %zu %.17g\n", s,
					used, got);
			nonul_wrong++;
		}
	}
	if (num_fastfloat_parse(b, n, &got) == 1 &&
	    (*end || memcmp(&got, &want, sizeof(double)) != 0))
		nonul_wrong++;
	free(b);
}

/* s followed by each delimiter, the buffer ending at the given readable limit. */
static void prefix_one(const char *s)
{
	static const char delim[] = { ',', '\t', ' ', '\0', 'x', ']' };
	size_t n = strlen(s);
	for (size_t k = 0; k < sizeof(delim); k++) {
		for (size_t pad = 0; pad < 3; pad++) {
			char *b = malloc(n + 2 + pad);
			memcpy(b, s, n);
			b[n] = delim[k];
			memset(b + n + 1, 0, pad + 1); /* NUL right after, then pad readable bytes */
			char what[32];
			snprintf(what, sizeof(what), "%d", delim[k]);
			prefix_check(b, b + n + 2 + pad, s, what);
			free(b);
		}
	}
}

/* s, a delimiter and 40 random bytes of number-like text (digits, '.', 'e', signs, commas,
 * blanks) before the NUL and the limit: the readers' case, where the buffer goes on after the
 * cell and the wide loads of the fast path see the next cells. */
static void prefix_tail(const char *s)
{
	static const char delim[] = { ',', '\t', ' ', 'e', 'E', '.', '-', '0' };
	static const char tail[] = "0123456789.eE-+, ";
	size_t n = strlen(s);
	for (size_t k = 0; k < sizeof(delim); k++) {
		char *b = malloc(n + 42);
		memcpy(b, s, n);
		b[n] = delim[k];
		for (size_t j = 0; j < 40; j++)
			b[n + 1 + j] = tail[next() % (sizeof(tail) - 1)];
		b[n + 41] = '\0';
		prefix_check(b, b + n + 42, s, b + n);
		free(b);
	}
}

static void one(const char *s)
{
	double got, want = strtod(s, NULL);
	tried++;
	if (num_fastfloat_parse(s, strlen(s), &got) == 1) {
		taken++;
		if (memcmp(&got, &want, sizeof(double)) != 0) {
			if (wrong < 10)
				fprintf(stderr, "mismatch: '%s' fast %.17g strtod %.17g\n", s, got, want);
			wrong++;
		}
	}
	if ((tried & 7) == 0) {
		prefix_one(s);
		prefix_nonul(s);
	}
}

/* The writers' formats: %.17g (lossless), %.16g, %.15g, %.12g (published JSON), %.6f (HTR/TRC,
 * ELAN), %g, %e. */
static void print(char *buf, size_t len, int f, double v)
{
	switch (f) {
	case 0: snprintf(buf, len, "%.17g", v); break;
	case 1: snprintf(buf, len, "%.16g", v); break;
	case 2: snprintf(buf, len, "%.15g", v); break;
	case 3: snprintf(buf, len, "%.12g", v); break;
	case 4: snprintf(buf, len, "%.6f", v); break;
	case 5: snprintf(buf, len, "%g", v); break;
	default: snprintf(buf, len, "%e", v); break;
	}
}

int main(void)
{
	static const char *const edge[] = {
		"0", "-0", "0.0", "00000", "1", "-1", "1e0", "1E5", "1e-5", ".5", "5.", "-.5e-3",
		"+3.25", "123456789012345678", "1234567890123456789", "12345678901234567890",
		"0.000000000000000000001", "9007199254740993", "9007199254740992.5", "1e27", "1e28",
		"1e-27", "1e-28", "4.9406564584124654e-324", "1.7976931348623157e308", "2.2250738585072014e-308",
		"0.1", "0.2", "0.3", "2.675", "1.0000000000000002", "0.99999999999999989",
		"123.456e-2", "1000000000000000000000", "0.000000000000000000000000000001",
	};
	for (size_t i = 0; i < sizeof(edge) / sizeof(edge[0]); i++)
		one(edge[i]);
	static const char *const bad[] = { "", "-", "+", ".", "e5", "1e", "1e+", "1.2.3", "1x", "--1",
					   "nan", "inf", "0x10", " 1", "1 " };
	int bad_taken = 0;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		double d;
		bad_taken += num_fastfloat_parse(bad[i], strlen(bad[i]), &d) == 1;
	}
	CHECK(bad_taken == 0, "fast path declines malformed text (%d taken)", bad_taken);
	char buf[128];
	long writer_tried = 0, writer_taken = 0;
	for (int i = 0; i < 300000; i++) {
		uint64_t b = next();
		double v;
		memcpy(&v, &b, sizeof(v));
		if (!isfinite(v))
			continue;
		/* also positions-like values */
		double p = ((double)(next() >> 11) / 9007199254740992.0 - 0.5) * 4000.0;
		for (int f = 0; f < 7; f++) {
			print(buf, sizeof(buf), f, v);
			one(buf);
			long before = taken;
			print(buf, sizeof(buf), f, p);
			one(buf);
			writer_tried++;
			writer_taken += taken > before;
		}
	}
	for (int i = 0; i < 300000; i++) {
		int nd = 1 + (int)(next() % 22), k = 0;
		if (next() & 1)
			buf[k++] = '-';
		int lead = (int)(next() % 3);
		for (int j = 0; j < lead; j++)
			buf[k++] = '0';
		int dot = (int)(next() % (unsigned)(nd + 1));
		for (int j = 0; j < nd; j++) {
			if (j == dot)
				buf[k++] = '.';
			buf[k++] = (char)('0' + next() % 10);
		}
		if (next() & 1)
			k += snprintf(buf + k, sizeof(buf) - (size_t)k, "e%d", (int)(next() % 80) - 40);
		buf[k] = 0;
		one(buf);
	}
	/* The 128-bit path: 16..19 significant digits, exponents -27..27; and decimals within a
	 * few units of the 20th digit of the halfway point between two neighbouring doubles. */
	for (int i = 0; i < 300000; i++) {
		int nd = 16 + (int)(next() % 4), k = 0, dot = (int)(next() % (unsigned)(nd + 1));
		buf[k++] = (char)('1' + next() % 9);
		for (int j = 1; j < nd; j++) {
			if (j == dot)
				buf[k++] = '.';
			buf[k++] = (char)('0' + next() % 10);
		}
		k += snprintf(buf + k, sizeof(buf) - (size_t)k, "e%d", (int)(next() % 55) - 27);
		one(buf);
	}
	for (int i = 0; i < 100000; i++) {
		double p = ((double)(next() >> 11) / 9007199254740992.0) * 4000.0 + 1e-3;
		long double mid = ((long double)p + (long double)nextafter(p, INFINITY)) / 2;
		snprintf(buf, sizeof(buf), "%.18Le", mid); /* 19 digits: at or next to halfway */
		one(buf);
		snprintf(buf, sizeof(buf), "%.17Le", mid);
		one(buf);
	}
	/* "i.f" with 1..9 integer and 0..20 fraction digits, around the limits of the loop-free
	 * shape (7 integer digits; 14 digits in the first 16 bytes, 19 in all), signs and leading
	 * zeros, in long buffers: the prefix form's value and length against strtod's. */
	long shape_before = ptaken;
	for (int i = 0; i < 200000; i++) {
		int ni = 1 + (int)(next() % 9), nf = (int)(next() % 21), k = 0;
		if (next() % 3 == 0)
			buf[k++] = next() & 1 ? '-' : '+';
		for (int j = 0; j < ni; j++)
			buf[k++] = (char)('0' + (j == 0 && next() % 4 == 0 ? 0 : next() % 10));
		buf[k++] = '.';
		for (int j = 0; j < nf; j++)
			buf[k++] = (char)('0' + (next() % 5 == 0 ? 0 : next() % 10));
		buf[k] = 0;
		prefix_tail(buf);
		prefix_nonul(buf);
		if (i % 16 == 0)
			one(buf);
	}
	for (int i = 0; i < 50000; i++) { /* writer texts in long buffers too */
		double p = ((double)(next() >> 11) / 9007199254740992.0 - 0.5) * 4000.0;
		print(buf, sizeof(buf), (int)(next() % 7), p);
		prefix_tail(buf);
	}
	CHECK(nonul > 100000 && nonul_wrong == 0,
	      "buffers without a NUL: %ld taken, %ld differ from strtod", nonul, nonul_wrong);
	CHECK(ptaken - shape_before > 1000000, "long-buffer prefix checks taken: %ld",
	      ptaken - shape_before);
	CHECK(pwrong == 0, "prefix form equals strtod (length and bits; %ld of %ld differ)", pwrong,
	      ptaken);
	CHECK(wrong == 0, "fast path equals strtod bit for bit (%ld of %ld accepted differ)", wrong, taken);
	CHECK(writer_taken > writer_tried * 9 / 10,
	      "the fast path takes writer-like position values (%ld of %ld)", writer_taken, writer_tried);
	fprintf(stderr, "fastfloat: %ld inputs, %ld taken by the fast path (%.1f%%), %ld differ; "
			"position-like values: %.1f%% fast; prefix form %ld taken, %ld differ\n",
		tried, taken, 100.0 * (double)taken / (double)tried, wrong,
		100.0 * (double)writer_taken / (double)writer_tried,
		ptaken, pwrong);
	return test_done("test_fastfloat");
}
