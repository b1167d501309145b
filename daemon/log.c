/* daemon/log.c — see log.h. A mutex keeps lines from several threads whole. */
#include "daemon/log.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <unistd.h>

static int log_tty;
static int log_verbose;
static pthread_mutex_t log_lock = PTHREAD_MUTEX_INITIALIZER;

void daemon_log_init(int verbose)
{
	log_tty = isatty(2);
	log_verbose = verbose;
}

void daemon_log(int prio, const char *fmt, ...)
{
	if (prio >= LOG_DEBUG && !log_verbose)
		return;
	static const char *const names[8] = { "emerg", "alert", "crit", "error", "warning",
					      "notice", "info", "debug" };
	char line[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(line, sizeof(line), fmt, ap);
	va_end(ap);
	pthread_mutex_lock(&log_lock);
	if (log_tty)
		fprintf(stderr, "mocapd: %s: %s\n", names[prio & 7], line);
	else
		fprintf(stderr, "<%d>%s\n", prio & 7, line);
	pthread_mutex_unlock(&log_lock);
}
