/* daemon/log.h — logging to stderr, one line per call, with the syslog priority prefix
 * ("<3>" error ... "<7>" debug) that journald reads; plain when stderr is a terminal. */
#ifndef MOCAP_DAEMON_LOG_H
#define MOCAP_DAEMON_LOG_H

#include <syslog.h>

void daemon_log_init(int verbose);
void daemon_log(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
