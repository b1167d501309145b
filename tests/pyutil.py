"""Shared by the Python tests: a check counter that prints each result and ends the run with the
"N passed, M failed" line tools/test.sh and meson read, exiting 1 when anything failed."""
import sys


class Checks:
    """check(cond, what) records one assertion; quiet=True prints only the failures."""

    def __init__(self, quiet=False):
        self.quiet = quiet
        self.checks = 0
        self.failures = 0

    def __call__(self, cond, what):
        self.checks += 1
        if not cond:
            self.failures += 1
        if not cond or not self.quiet:
            print(("ok   " if cond else "FAIL ") + what)
        return bool(cond)

    def finish(self):
        """Print the summary line and exit: 0 when every check passed, else 1."""
        print("%d passed, %d failed" % (self.checks - self.failures, self.failures))
        sys.exit(1 if self.failures else 0)
