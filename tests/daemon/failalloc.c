/* tests/daemon/failalloc.c — LD_PRELOAD shim for the allocation-failure test: makes exactly one
 * allocation of the daemon's main thread fail, the FAILALLOC_NTH-th one (1-based) counted from
 * the moment that thread receives a ZeroMQ message containing FAILALLOC_ARM (a byte string,
 * e.g. the test stream's name). Counting on one thread after a message makes the sequence
 * deterministic although libzmq's own threads allocate at any time. Counting stops for good
 * at a message containing FAILALLOC_DISARM (optional). When the failure happens
 * the shim writes "failalloc: failed allocation N of S bytes" to stderr. FAILALLOC_NTH=0 only
 * counts, and writes "failalloc: N allocations after arming" at exit.
 * Test code only: never linked into a program.
 */
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <zmq.h>

void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t k);
void *__libc_realloc(void *p, size_t n);
void *__libc_memalign(size_t align, size_t n);

static long nth = -1;             /* which allocation fails; -1: none */
static const char *arm;           /* bytes that arm the counter */
static const char *disarm;        /* bytes that stop it for good (optional) */
static long count;                /* main-thread allocations since armed */
static int armed, disarmed, configured;
static __thread int main_thread = -1;

static void configure(void)
{
	if (configured)
		return;
	configured = 1;
	const char *n = getenv("FAILALLOC_NTH");
	arm = getenv("FAILALLOC_ARM");
	disarm = getenv("FAILALLOC_DISARM");
	if (n && arm && *arm)
		nth = atol(n);   /* 0: count only (the total is printed at exit) */
}

static int is_main(void)
{
	if (main_thread < 0)
		main_thread = syscall(SYS_gettid) == getpid();
	return main_thread;
}

/* 1 when this allocation is the one to fail */
static int fail_now(size_t size)
{
	if (!armed || !is_main())
		return 0;
	if (++count != nth)
		return 0;
	char line[96];
	int k = snprintf(line, sizeof(line), "failalloc: failed allocation %ld of %zu bytes\n",
			 count, size);
	if (write(2, line, (size_t)k) < 0)
		return 1;
	return 1;
}

void *malloc(size_t n)
{
	if (fail_now(n)) {
		errno = ENOMEM;
		return NULL;
	}
	return __libc_malloc(n);
}

void *calloc(size_t n, size_t k)
{
	if (fail_now(n * k)) {
		errno = ENOMEM;
		return NULL;
	}
	return __libc_calloc(n, k);
}

void *realloc(void *p, size_t n)
{
	if (fail_now(n)) {
		errno = ENOMEM;
		return NULL;
	}
	return __libc_realloc(p, n);
}

int posix_memalign(void **p, size_t align, size_t n)
{
	if (fail_now(n))
		return ENOMEM;
	void *q = __libc_memalign(align, n);
	if (!q)
		return ENOMEM;
	*p = q;
	return 0;
}

void *aligned_alloc(size_t align, size_t n)
{
	if (fail_now(n)) {
		errno = ENOMEM;
		return NULL;
	}
	return __libc_memalign(align, n);
}

int zmq_msg_recv(zmq_msg_t *msg, void *s, int flags)
{
	static int (*real)(zmq_msg_t *, void *, int);
	if (!real)
		*(void **)&real = dlsym(RTLD_NEXT, "zmq_msg_recv");
	int rc = real(msg, s, flags);
	configure();
	if (rc >= 0 && !disarmed && nth >= 0 && is_main()) {
		size_t len = zmq_msg_size(msg);
		const char *key = armed ? disarm : arm;
		size_t kl = key ? strlen(key) : 0;
		if (kl && len >= kl && memmem(zmq_msg_data(msg), len, key, kl)) {
			disarmed = armed;
			armed = !armed;
		}
	}
	return rc;
}

__attribute__((destructor)) static void report(void)
{
	if (nth != 0)
		return;
	char line[64];
	int k = snprintf(line, sizeof(line), "failalloc: %ld allocations after arming\n", count);
	if (write(2, line, (size_t)k) < 0)
		return;
}
