/* hub/hub_log.c — see hub_log.h. */
#include <stdarg.h>
#include <stdio.h>
#include <unistd.h>

#include "config.h"
#include "hub/hub_log.h"

#if HAVE_LIBSYSTEMD
#include <systemd/sd-daemon.h>
#endif

static int log_verbose, log_tty;

void hub_log_init(int verbose)
{
	log_verbose = verbose;
	log_tty = isatty(2);
}

void hub_log(int prio, const char *fmt, ...)
{
	if (prio >= LOG_DEBUG && !log_verbose)
		return;
	char line[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(line, sizeof(line), fmt, ap);
	va_end(ap);
	if (log_tty)
		fprintf(stderr, "mocap-hub: %s\n", line);
	else
		fprintf(stderr, "<%d>mocap-hub: %s\n", prio, line);
}

#if HAVE_LIBSYSTEMD
void hub_notify_ready(void) { sd_notify(0, "READY=1\nSTATUS=running"); }
void hub_notify_stopping(void) { sd_notify(0, "STOPPING=1"); }
void hub_notify_watchdog(void) { sd_notify(0, "WATCHDOG=1"); }
uint64_t hub_notify_watchdog_usec(void)
{
	uint64_t usec = 0;
	return sd_watchdog_enabled(0, &usec) > 0 ? usec : 0;
}
#else
void hub_notify_ready(void) {}
void hub_notify_stopping(void) {}
void hub_notify_watchdog(void) {}
uint64_t hub_notify_watchdog_usec(void) { return 0; }
#endif
