#!/usr/bin/python3
"""tests/formats/check_bounded.py — a text reader bounds a line before it allocates it: a 150 MB
header line (CSV, TRC, HTR, BVH) is refused at the 64 MiB line limit with file:line, and the
tool's peak memory stays well below the line's size (before, getline(3) took the whole line
first: a 300 MB header-only CSV reached 295 MB RSS before the error).
Usage: check_bounded.py MOCAP_CONVERT"""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from pyutil import Checks  # noqa: E402

CONVERT = sys.argv[1]
C = Checks("formats-bounded")
tmp = tempfile.mkdtemp(prefix="mocap-bounded-")
SIZE = 150 << 20
try:
    for fmt, head in [("csv", b"time,"), ("trc", b"PathFileType\t4\t"), ("htr", b"#"),
                      ("bvh", b"HIERARCHY ")]:
        path = os.path.join(tmp, "long." + fmt)
        with open(path, "wb") as f:
            f.write(head)
            block = b"a" * (1 << 20)
            for _ in range(SIZE >> 20):
                f.write(block)
            f.write(b"\n")
        p = subprocess.Popen([CONVERT, path, "--info", "--format", fmt],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        err = p.stderr.read().decode()
        _, status, ru = os.wait4(p.pid, 0)
        rc = os.waitstatus_to_exitcode(status)
        peak_mb = ru.ru_maxrss / 1024.0
        C(rc == 1 and "long.%s:1: line longer than 67108864 bytes" % fmt in err
          and err.count("\n") == 1, "%s: 150 MB line refused with file:line" % fmt, err.strip())
        # the limit is 64 MiB: the buffer may reach it, never the line's 150 MB (sanitizer
        # builds add their shadow memory, hence the wider bound there)
        bound = 200 if os.environ.get("MOCAP_SANITIZE", "none") not in ("", "none") else 100
        C(peak_mb < bound, "%s: peak RSS %.0f MB < %d MB" % (fmt, peak_mb, bound))
        os.unlink(path)
finally:
    shutil.rmtree(tmp, ignore_errors=True)
C.finish()
