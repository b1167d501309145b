/* tests/proto/test_jsonw.c — the JSON writer: exact text of numbers (12 significant digits,
 * fixed/exponent switch at 1e-5 and 1e15, -0, NaN/Inf, extremes), 1e6 random doubles of all
 * magnitudes parsed back with strtod (relative error <= 5e-12, and within one unit of the 12th
 * digit of snprintf("%.12g")), string escaping and UTF-8 handling (checked through jansson),
 * structure/commas, exact 64-bit integers, and no reallocation once the buffer is warm.
 */
#include <errno.h>
#include <float.h>
#include <jansson.h>
#include <stdint.h>
#include <string.h>

#include "proto/jsonw.h"
#include "testutil.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rng(void)
{
	return test_xorshift(&rng_state);
}

static void check_fmt(double v, const char *want)
{
	char buf[PROTO_JSONW_DOUBLE_MAX];
	size_t n = proto_jsonw_fmt_double(v, buf);
	CHECK(strcmp(buf, want) == 0 && n == strlen(want), "fmt(%.17g) = \"%s\", want \"%s\"", v, buf,
	      want);
}

static void test_fixed_numbers(void)
{
	check_fmt(0.0, "0");
	check_fmt(-0.0, "0");
	check_fmt(1.0, "1");
	check_fmt(-1.0, "-1");
	check_fmt(120.0, "120");
	check_fmt(0.125, "0.125");
	check_fmt(0.1, "0.1");
	check_fmt(-2.5, "-2.5");
	check_fmt(1.0 / 3.0, "0.333333333333");
	check_fmt(2.0 / 3.0, "0.666666666667");
	check_fmt(123456789012.345, "123456789012");
	check_fmt(1234567.891, "1234567.891");
	check_fmt(1e14, "100000000000000");
	check_fmt(123456789012345.0, "123456789012000");
	check_fmt(999999999999999.0, "1e+15");     /* rounds to 1e15: exponent form */
	check_fmt(1e15, "1e+15");
	check_fmt(2.5e20, "2.5e+20");
	check_fmt(1e-5, "0.00001");
	check_fmt(1.5e-5, "0.000015");
	check_fmt(9.99999e-6, "9.99999e-6");
	check_fmt(9.9999999999999e-6, "0.00001");  /* rounds up into fixed range */
	check_fmt(1.5e-7, "1.5e-7");
	check_fmt(-3.25e-100, "-3.25e-100");
	check_fmt(0.00239, "0.00239");
	check_fmt(9.5, "9.5");
	check_fmt(0.9999999999996, "1");
	check_fmt(DBL_MAX, "1.79769313486e+308");
	check_fmt(-DBL_MAX, "-1.79769313486e+308");
	check_fmt(DBL_MIN, "2.22507385851e-308");
	check_fmt(4.9406564584124654e-324, "4.94065645841e-324"); /* smallest denormal */
	check_fmt(1e-310, "1e-310");
	check_fmt(NAN, "null");
	check_fmt(INFINITY, "null");
	check_fmt(-INFINITY, "null");
}

/* Decimal exponent of |v| (v != 0) from the reference text of "%.11e". */
static int dec_exp(double v)
{
	char b[64];
	snprintf(b, sizeof b, "%.11e", v);
	return atoi(strchr(b, 'e') + 1);
}

static double pow10d(int e)
{
	char b[16];
	snprintf(b, sizeof b, "1e%d", e);
	return strtod(b, NULL);
}

static void test_random_numbers(void)
{
	const size_t N = 1000000;
	double worst_rel = 0, worst_v = 0;
	size_t same_as_printf = 0, bad_unit = 0, bad_form = 0, bad_json = 0;
	char buf[PROTO_JSONW_DOUBLE_MAX];
	for (size_t i = 0; i < N; i++) {
		double v;
		uint64_t r = rng();
		if (i & 1) {
			memcpy(&v, &r, sizeof v); /* any bit pattern: every exponent, denormals */
			if (!isfinite(v) || v == 0) {
				i--;
				continue;
			}
		} else {
			/* uniform in log10 over [1e-30, 1e30], random sign */
			double u = (double)(r >> 11) / 9007199254740992.0;
			v = pow(10.0, -30.0 + 60.0 * u) * ((r & 1) ? -1 : 1);
		}
		size_t n = proto_jsonw_fmt_double(v, buf);
		double back = strtod(buf, NULL);
		double rel = fabs(back - v) / fabs(v);
		if (rel > worst_rel) {
			worst_rel = rel;
			worst_v = v;
		}
		char ref[64];
		snprintf(ref, sizeof ref, "%.12g", v);
		double refv = strtod(ref, NULL);
		if (refv == back)
			same_as_printf++;
		/* within one unit of the 12th significant digit of the correctly rounded value;
		 * the 0.1% slack covers the binary representation of the two decimal texts
		 * (each off by <= 1.1e-16 relative, i.e. <= 2.2e-4 of a unit). */
		double unit = pow10d(dec_exp(refv) - 11);
		if (!(fabs(back - refv) <= unit * 1.001))
			bad_unit++;
		/* notation: exponent form exactly when |value| < 1e-5 or >= 1e15 */
		int has_e = strchr(buf, 'e') != NULL;
		double a = fabs(back);
		if (has_e != (a < 1e-5 || a >= 1e15) || n >= PROTO_JSONW_DOUBLE_MAX)
			bad_form++;
		if (i % 10 == 0) { /* a JSON number by jansson's grammar */
			json_error_t je;
			char arr[PROTO_JSONW_DOUBLE_MAX + 2];
			snprintf(arr, sizeof arr, "[%s]", buf);
			json_t *j = json_loads(arr, 0, &je);
			if (!j || !json_is_number(json_array_get(j, 0)) ||
			    json_number_value(json_array_get(j, 0)) != back)
				bad_json++;
			json_decref(j);
		}
	}
	fprintf(stderr, "random doubles: %zu, worst relative error %.3g (at %.17g), identical to "
		"%%.12g: %zu (%.4f%%)\n", N, worst_rel, worst_v, same_as_printf,
		100.0 * (double)same_as_printf / (double)N);
	CHECK(worst_rel <= 5e-12, "worst relative error %.3g > 5e-12 at %.17g", worst_rel, worst_v);
	CHECK(bad_unit == 0, "%zu values off by more than one unit of the 12th digit", bad_unit);
	CHECK(bad_form == 0, "%zu values in the wrong notation", bad_form);
	CHECK(bad_json == 0, "%zu values not parsed back by jansson", bad_json);
	/* rounding ties aside, the digits are those of printf */
	CHECK(same_as_printf >= N - N / 10000, "only %zu of %zu identical to %%.12g", same_as_printf,
	      N);
}

static void test_structure(void)
{
	proto_jsonw *w = proto_jsonw_create(1); /* force growth */
	CHECK(w != NULL, "create");
	proto_jsonw_obj_begin(w);
	proto_jsonw_key(w, "a");
	proto_jsonw_arr_begin(w);
	proto_jsonw_u64(w, 1);
	proto_jsonw_i64(w, -2);
	proto_jsonw_obj_begin(w);
	proto_jsonw_key(w, "b");
	proto_jsonw_null(w);
	proto_jsonw_obj_end(w);
	proto_jsonw_arr_begin(w);
	proto_jsonw_arr_end(w);
	proto_jsonw_double(w, NAN);
	proto_jsonw_arr_end(w);
	proto_jsonw_kv_bool(w, "c", true);
	proto_jsonw_kv_bool(w, "d", false);
	proto_jsonw_kv_i64(w, "i", INT64_MIN);
	proto_jsonw_kv_double(w, "x", 0.5);
	proto_jsonw_kv_str(w, "s", NULL);
	proto_jsonw_key(w, "r");
	proto_jsonw_raw(w, "{\"z\":[]}", 8);
	proto_jsonw_obj_end(w);
	const char *want = "{\"a\":[1,-2,{\"b\":null},[],null],\"c\":true,\"d\":false,"
			   "\"i\":-9223372036854775808,\"x\":0.5,"
			   "\"s\":null,\"r\":{\"z\":[]}}";
	const char *got = proto_jsonw_cstr(w);
	CHECK(got && strcmp(got, want) == 0, "structure:\n got %s\nwant %s", got, want);
	CHECK(proto_jsonw_error(w) == 0, "no error");
	json_error_t je;
	json_t *j = json_loads(got, 0, &je);
	CHECK(j != NULL, "jansson parses it: %s", je.text);
	CHECK(j && (uint64_t)json_integer_value(json_object_get(j, "i")) == (uint64_t)INT64_MIN,
	      "INT64_MIN exact");
	json_decref(j);

	/* uint64 beyond INT64_MAX: exact text (jansson itself cannot hold it) */
	proto_jsonw_reset(w);
	proto_jsonw_u64(w, UINT64_MAX);
	proto_jsonw_u64(w, 0);
	proto_jsonw_u64(w, 10);
	CHECK(strcmp(proto_jsonw_cstr(w), "18446744073709551615,0,10") == 0, "u64: %s", w->data);

	/* reuse: no reallocation once warm */
	char *data = w->data;
	size_t cap = w->cap;
	for (int k = 0; k < 100; k++) {
		proto_jsonw_reset(w);
		proto_jsonw_arr_begin(w);
		for (int i = 0; i < 20; i++)
			proto_jsonw_double(w, 1.0 / (i + 1));
		proto_jsonw_arr_end(w);
		if (k == 0) {
			data = w->data;
			cap = w->cap;
		}
	}
	CHECK(w->data == data && w->cap == cap, "buffer reallocated after warm-up");
	CHECK(w->len > 0 && w->data[0] == '[', "reset restarts the text without a comma");
	proto_jsonw_destroy(&w);
	CHECK(w == NULL, "destroy nulls the pointer");
	proto_jsonw_destroy(&w);
	proto_jsonw_destroy(NULL);
}

/* Encode s (n bytes) as a JSON string, check the exact text, and that jansson decodes it to
 * decoded (dn bytes). */
static void check_str(const char *s, size_t n, const char *want, const char *decoded, size_t dn)
{
	proto_jsonw *w = proto_jsonw_create(0);
	proto_jsonw_arr_begin(w);
	proto_jsonw_strn(w, s, n);
	proto_jsonw_arr_end(w);
	const char *got = proto_jsonw_cstr(w);
	CHECK(strcmp(got, want) == 0, "string: got %s want %s", got, want);
	json_error_t je;
	json_t *j = json_loads(got, JSON_ALLOW_NUL, &je);
	CHECK(j != NULL, "jansson rejects %s: %s", got, je.text);
	if (j) {
		json_t *e = json_array_get(j, 0);
		CHECK(json_string_length(e) == dn && memcmp(json_string_value(e), decoded, dn) == 0,
		      "decoded string differs for %s", want);
	}
	json_decref(j);
	proto_jsonw_destroy(&w);
}

static void test_strings(void)
{
	check_str("plain", 5, "[\"plain\"]", "plain", 5);
	check_str("", 0, "[\"\"]", "", 0);
	check_str("a\"b\\c/", 6, "[\"a\\\"b\\\\c/\"]", "a\"b\\c/", 6);
	check_str("\n\t\r\b\f", 5, "[\"\\n\\t\\r\\b\\f\"]", "\n\t\r\b\f", 5);
	check_str("\x01\x1f\x7f", 3, "[\"\\u0001\\u001f\x7f\"]", "\x01\x1f\x7f", 3);
	check_str("a\0b", 3, "[\"a\\u0000b\"]", "a\0b", 3);
	/* valid UTF-8 passes through: 2, 3 and 4-byte sequences */
	const char *u = "\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80 \xf4\x8f\xbf\xbf";
	char want[64];
	snprintf(want, sizeof want, "[\"%s\"]", u);
	check_str(u, strlen(u), want, u, strlen(u));
	/* invalid UTF-8: each bad byte -> U+FFFD */
#define FFFD "\xef\xbf\xbd"
	check_str("\xff", 1, "[\"" FFFD "\"]", FFFD, 3);
	check_str("\xc0\xaf", 2, "[\"" FFFD FFFD "\"]", FFFD FFFD, 6);          /* overlong */
	check_str("\xed\xa0\x80", 3, "[\"" FFFD FFFD FFFD "\"]", FFFD FFFD FFFD, 9); /* surrogate */
	check_str("x\xe2\x82", 3, "[\"x" FFFD FFFD "\"]", "x" FFFD FFFD, 7);    /* truncated */
	check_str("\xf4\x90\x80\x80", 4, "[\"" FFFD FFFD FFFD FFFD "\"]", FFFD FFFD FFFD FFFD, 12);
	check_str("\x80z", 2, "[\"" FFFD "z\"]", FFFD "z", 4);                  /* lone continuation */

	/* keys are escaped too */
	proto_jsonw *w = proto_jsonw_create(0);
	proto_jsonw_obj_begin(w);
	proto_jsonw_kv_str(w, "k\"1", "v");
	proto_jsonw_obj_end(w);
	CHECK(strcmp(proto_jsonw_cstr(w), "{\"k\\\"1\":\"v\"}") == 0, "key escape: %s", w->data);

	/* a long string through a growing buffer */
	size_t big = 100000;
	char *s = malloc(big);
	for (size_t i = 0; i < big; i++)
		s[i] = (char)('a' + i % 26);
	proto_jsonw_reset(w);
	proto_jsonw_strn(w, s, big);
	CHECK(w->len == big + 2 && w->data[0] == '"' && w->data[big + 1] == '"' &&
	      memcmp(w->data + 1, s, big) == 0, "long string copied (len %zu)", w->len);
	free(s);
	proto_jsonw_destroy(&w);
}

/* Allocation failure is sticky: nothing more is written, every call reports it. (Provoked by a
 * size the writer refuses before calling realloc, so it also runs under ASan.) */
static void test_oom(void)
{
	proto_jsonw *w = proto_jsonw_create(8);
	proto_jsonw_arr_begin(w);
	size_t len = w->len;
	CHECK(proto_jsonw_reserve(w, SIZE_MAX - 4) == -ENOMEM, "huge reserve -> -ENOMEM");
	CHECK(proto_jsonw_u64(w, 1) == -ENOMEM && proto_jsonw_str(w, "x") == -ENOMEM &&
	      proto_jsonw_double(w, 1.5) == -ENOMEM && proto_jsonw_arr_end(w) == -ENOMEM,
	      "calls after the failure report it");
	CHECK(w->len == len, "nothing written after the failure");
	CHECK(proto_jsonw_cstr(w) == NULL && proto_jsonw_error(w) == -ENOMEM, "cstr NULL");
	proto_jsonw_reset(w);
	CHECK(proto_jsonw_error(w) == 0 && proto_jsonw_u64(w, 7) == 0 &&
	      strcmp(proto_jsonw_cstr(w), "7") == 0, "reset clears the error");
	proto_jsonw_destroy(&w);
}

/* Lossless doubles (ingest): every value reads back bit-exact; values with <= 15 significant
 * digits (file data) come out as their shortest text; no text is longer than 24 bytes (the
 * longest %.17g form, "-1.2345678901234567e-308"; between 1e15 and 1e17 our exponent form may
 * be a few bytes longer than %.17g's digits, which is fine). */
static void test_exact(void)
{
	proto_jsonw *w = proto_jsonw_create(0);
	const size_t N = 300000;
	size_t not_exact = 0, longer = 0, short_ok = 0, short_n = 0;
	for (size_t i = 0; i < N; i++) {
		double v;
		uint64_t r = rng();
		if (i % 3 == 0) {
			memcpy(&v, &r, sizeof v);
			if (!isfinite(v)) {
				i--;
				continue;
			}
		} else if (i % 3 == 1) {
			double u = (double)(r >> 11) / 9007199254740992.0;
			v = pow(10.0, -30.0 + 60.0 * u) * ((r & 1) ? -1 : 1);
		} else { /* file-like: mm with 6 decimals, as HTR/TRC/CSV hold them */
			char b[64];
			snprintf(b, sizeof b, "%.6f", ((double)(r >> 11) / 9007199254740992.0 - 0.5) * 4000);
			v = strtod(b, NULL);
		}
		proto_jsonw_reset(w);
		proto_jsonw_double_exact(w, v);
		const char *t = proto_jsonw_cstr(w);
		double back = strtod(t, NULL);
		if (!(back == v))
			not_exact++;
		char ref[64];
		if (w->len > 24)
			longer++;
		if (i % 3 == 2) {
			/* shortest: %.15g of a <= 15-digit value, as printf trims it */
			snprintf(ref, sizeof ref, "%.15g", v);
			short_n++;
			short_ok += strcmp(ref, t) == 0;
		}
	}
	fprintf(stderr, "lossless doubles: %zu, not exact %zu, longer than 24 bytes %zu, file-like "
		"values identical to %%.15g: %zu of %zu\n", N, not_exact, longer, short_ok, short_n);
	CHECK(not_exact == 0, "%zu values do not read back exactly", not_exact);
	CHECK(longer == 0, "%zu texts longer than 24 bytes", longer);
	CHECK(short_ok == short_n, "%zu file-like values not in shortest form", short_n - short_ok);
	proto_jsonw_reset(w);
	proto_jsonw_double_exact(w, -0.0);
	proto_jsonw_double_exact(w, NAN);
	proto_jsonw_double_exact(w, 0.1);
	proto_jsonw_double_exact(w, 1e22);
	proto_jsonw_double_exact(w, 5e-324);
	CHECK(strcmp(proto_jsonw_cstr(w), "0,null,0.1,1e+22,4.94065645841247e-324") == 0,
	      "exact: %s", w->data);
	proto_jsonw_destroy(&w);
}

/* proto_jsonw_doubles writes exactly what proto_jsonw_double writes value by value, in an array
 * and after other values (commas), for special values and random ones of any magnitude, and
 * grows the buffer when the run does not fit. */
static void test_doubles(void)
{
	enum { N = 5000 };
	static double v[N];
	const double special[] = { 0.0, -0.0, NAN, INFINITY, -INFINITY, 5e-324, 1.7976931348623157e308,
				   1e-5, 9.999999999995e-6, 999999999999.5, 1e15, 123.456, -0.1 };
	const size_t ns = sizeof(special) / sizeof(special[0]);
	for (size_t i = 0; i < N; i++) {
		if (i < ns) {
			v[i] = special[i];
			continue;
		}
		uint64_t bits = rng();
		memcpy(&v[i], &bits, sizeof(bits));
		if (i % 2)
			v[i] = (double)(bits >> 11) / 9007199254740992.0 * pow10d((int)(rng() % 40) - 20);
	}
	proto_jsonw *a = proto_jsonw_create(16), *b = proto_jsonw_create(16);
	CHECK(a && b, "create");
	if (!a || !b)
		return;
	for (int run = 0; run < 2; run++) {
		size_t n = run ? N : ns;
		proto_jsonw_reset(a);
		proto_jsonw_reset(b);
		proto_jsonw_arr_begin(a);
		proto_jsonw_arr_begin(b);
		proto_jsonw_u64(a, 7);
		proto_jsonw_u64(b, 7);
		for (size_t i = 0; i < n; i++)
			proto_jsonw_double(a, v[i]);
		CHECK(proto_jsonw_doubles(b, v, n) == 0, "doubles: no error");
		proto_jsonw_doubles(b, v, 0);
		proto_jsonw_arr_end(a);
		proto_jsonw_arr_end(b);
		const char *ta = proto_jsonw_cstr(a), *tb = proto_jsonw_cstr(b);
		CHECK(ta && tb && a->len == b->len && strcmp(ta, tb) == 0,
		      "doubles == double one by one (%zu values, %zu vs %zu bytes)", n, a->len, b->len);
	}
	CHECK(strncmp(b->data, "[7,0,0,null,null,null,4.94065645841e-324,", 41) == 0,
	      "special values: %.60s", b->data);
	proto_jsonw_destroy(&a);
	proto_jsonw_destroy(&b);
}

int main(void)
{
	test_doubles();
	test_oom();
	test_exact();
	test_fixed_numbers();
	test_random_numbers();
	test_structure();
	test_strings();
	return test_done("proto_jsonw");
}
