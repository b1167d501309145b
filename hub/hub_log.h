/* hub/hub_log.h — mocap-hub's log lines on stderr, with the syslog priority prefix ("<3>" error
 * ... "<7>" debug) journald reads (plain on a terminal), and its systemd notifications (READY,
 * STOPPING, WATCHDOG; no-ops without libsystemd). */
#ifndef MOCAP_HUB_LOG_H
#define MOCAP_HUB_LOG_H

#include <stdint.h>
#include <syslog.h>

void hub_log_init(int verbose);
void hub_log(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

void hub_notify_ready(void);
void hub_notify_stopping(void);
void hub_notify_watchdog(void);
/* The watchdog period systemd asked for (µs), 0 when none. */
uint64_t hub_notify_watchdog_usec(void);

#endif
