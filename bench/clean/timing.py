"""bench/clean/timing.py — one timed run of a command for the clean benchmarks: wall seconds,
CPU seconds (user + system of the child) and peak RSS (KiB); raises when it fails."""
import os
import subprocess
import time


def run(cmd):
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = p.stderr.read()
    _, status, ru = os.wait4(p.pid, 0)
    dt = time.monotonic() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError('%s failed: %s' % (cmd[0], err.decode()[-300:]))
    return dt, ru.ru_utime + ru.ru_stime, ru.ru_maxrss
