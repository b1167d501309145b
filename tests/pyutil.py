"""Shared by the Python tests: a check counter that prints each result and ends the run with the
"N passed, M failed" line tools/test.sh and meson read, exiting 1 when anything failed."""
import sys
import time


def until(cond, timeout=60.0, step=0.02):
    """Poll cond() until it returns a true value (returned) or timeout s pass (returns the last
    value). The bound only stops a hung test; it is never reached when things work."""
    deadline = time.monotonic() + timeout
    while True:
        v = cond()
        if v or time.monotonic() > deadline:
            return v
        time.sleep(step)


class Checks:
    """check(cond, what[, detail]) records one assertion and returns cond; quiet=True prints only
    the failures; name (optional) prefixes the summary line."""

    def __init__(self, name=None, quiet=False):
        self.name = name
        self.quiet = quiet
        self.checks = 0
        self.failures = 0

    def __call__(self, cond, what, detail=""):
        self.checks += 1
        if not cond:
            self.failures += 1
        if not cond or not self.quiet:
            print(("ok   " if cond else "FAIL ") + what + ((": " + detail) if detail else ""),
                  flush=True)
        return bool(cond)

    check = __call__

    def finish(self):
        """Print the summary line and exit: 0 when every check passed, else 1."""
        print("%s%d passed, %d failed" % (self.name + ": " if self.name else "",
                                          self.checks - self.failures, self.failures))
        sys.exit(1 if self.failures else 0)

    done = finish
