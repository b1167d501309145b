/* tests/testutil.h — tiny assertion helpers shared by the C tests.
 * Every check prints what it compared and the tolerance it used; a test's exit status is
 * test_done(): 0 when every check passed, 1 otherwise (77 = skipped, by convention of meson).
 */
#ifndef MOCAP_TESTS_TESTUTIL_H
#define MOCAP_TESTS_TESTUTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static int test_failures;
static int test_checks;

#define CHECK(cond, ...)                                                        \
	do {                                                                    \
		test_checks++;                                                  \
		if (!(cond)) {                                                  \
			test_failures++;                                        \
			fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);    \
			fprintf(stderr, __VA_ARGS__);                           \
			fputc('\n', stderr);                                    \
		}                                                               \
	} while (0)

/* |got - want| <= tol (absolute). NaN never passes. */
#define CHECK_NEAR(got, want, tol, what)                                              \
	do {                                                                          \
		double g_ = (got), w_ = (want), t_ = (tol);                           \
		CHECK(fabs(g_ - w_) <= t_, "%s: got %.17g want %.17g (|diff| %.3g > tol %.3g)", \
		      (what), g_, w_, fabs(g_ - w_), t_);                            \
	} while (0)

/* A fresh directory $TMPDIR/mocap-<tag>-XXXXXX (TMPDIR default /tmp) into dir[n]: 0, or -1
 * with the reason printed. */
static inline int test_tmpdir(char *dir, size_t n, const char *tag)
{
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(dir, n, "%s/mocap-%s-XXXXXX", base, tag);
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return -1;
	}
	return 0;
}

/* xorshift64: the next pseudo-random 64-bit value of *state (never 0 if the seed is not). */
static inline uint64_t test_xorshift(uint64_t *state)
{
	*state ^= *state << 13;
	*state ^= *state >> 7;
	*state ^= *state << 17;
	return *state;
}

static inline int test_done(const char *name)
{
	fprintf(stderr, "%s: %d checks, %d failed\n", name, test_checks, test_failures);
	return test_failures ? 1 : 0;
}

#endif
