/* daemon/notify.h — systemd integration (Type=notify): READY=1, WATCHDOG=1, STATUS=, STOPPING=1.
 * Without libsystemd (meson -Dsystemd=disabled) these do nothing. */
#ifndef MOCAP_DAEMON_NOTIFY_H
#define MOCAP_DAEMON_NOTIFY_H

#include <stdint.h>

void notify_ready(void);
void notify_stopping(void);
void notify_status(const char *status);
void notify_watchdog(void);
/* The watchdog interval systemd asked for (WatchdogSec=), 0 when none. */
uint64_t notify_watchdog_usec(void);

#endif
