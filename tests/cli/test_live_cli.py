#!/usr/bin/python3
"""Command lines of mocap-feed, mocap-sub and mocap-ctl: --help (usage on stdout, exit 0),
--version ("<prog> <version>", exit 0), and bad arguments (exit 2, exactly one line on stderr
starting "<prog>: ", nothing on stdout). Runtime errors that need no daemon: a missing input
file (mocap-feed, exit 1, one line naming the file), an unwritable -o (mocap-sub, exit 1).
"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, exe  # noqa: E402

C = Checks("live-cli")
VERSION = "0.1.0"
tmp = tempfile.mkdtemp(prefix="mocap-cli-")
f = os.path.join(tmp, "x.csv")
with open(f, "w") as fh:
    fh.write("time,a_x,a_y,a_z\n0,1,2,3\n0.01,1,2,3\n")


def run(prog, args, code, text=None, stdout_has=None):
    r = subprocess.run([exe(prog)] + args, capture_output=True, text=True, timeout=60)
    lines = r.stderr.splitlines()
    if code == 0:
        ok = r.returncode == 0 and r.stderr == "" and (stdout_has is None or stdout_has in r.stdout)
    else:
        ok = (r.returncode == code and len(lines) == 1 and lines[0].startswith(prog + ": ") and
              (text is None or text in lines[0]) and r.stdout == "")
    C.check(ok, "%s %s: exit %d%s" % (prog, " ".join(args), code, (" " + repr(text)) if text else ""),
            "rc %d out %r err %r" % (r.returncode, r.stdout[:120], r.stderr[:200]))


for prog, first in (("mocap-feed", "Usage: mocap-feed"), ("mocap-sub", "Usage: mocap-sub"),
                    ("mocap-ctl", "Usage: mocap-ctl")):
    run(prog, ["--help"], 0, stdout_has=first)
    run(prog, ["-h"], 0, stdout_has=first)
    run(prog, ["--version"], 0, stdout_has="%s %s\n" % (prog, VERSION))
    run(prog, ["--frobnicate"], 2, "unknown option '--frobnicate'")
    run(prog, ["--endpoint"], 2, "needs a value")
    run(prog, ["--endpoint", "udp://x", "status" if prog == "mocap-ctl" else f] if prog != "mocap-sub"
        else ["--endpoint", "udp://x"], 2, "not a tcp://, ipc:// or inproc:// endpoint")

run("mocap-feed", [], 2, "no input file")
run("mocap-feed", [f, f], 2, "unexpected argument")
run("mocap-feed", ["--speed", "0", f], 2, "--speed")
run("mocap-feed", ["--speed", "x", f], 2, "--speed")
run("mocap-feed", ["--speed", "2", "--fast", f], 2, "choose one of --speed and --fast")
run("mocap-feed", ["--rate", "-5", f], 2, "--rate")
run("mocap-feed", ["--format", "xyz", f], 2, "--format")
run("mocap-feed", ["--stream", "a.b", f], 2, "--stream")
run("mocap-feed", ["--stream", "x" * 101, f], 2, "--stream")
run("mocap-feed", ["--dry-run", os.path.join(tmp, "missing.csv")], 1, os.path.join(tmp, "missing.csv"))
run("mocap-sub", ["extra"], 2, "unexpected argument 'extra'")
run("mocap-sub", ["--ndjson", "--csv"], 2, "choose one of")
run("mocap-sub", ["--tier", "live"], 2, "--tier goes with --csv")
run("mocap-sub", ["--csv", "--tier", "raw"], 2, "--tier")
run("mocap-sub", ["--count", "0"], 2, "--count")
run("mocap-sub", ["--count", "-3"], 2, "--count")
run("mocap-sub", ["--duration", "soon"], 2, "--duration")
run("mocap-sub", ["--hwm", "x"], 2, "--hwm")
# --elan DIR is made like mkdir -p (a missing DIR is made: tests/cli/check_clean.py); a file in
# the way is a runtime error naming it
run("mocap-sub", ["--elan", os.path.join(f, "sub")], 1, "cannot create directory '%s'" % f)
run("mocap-sub", ["--elan", tmp, "-o", f], 2, "leave out -o")
run("mocap-sub", ["--eaf"], 2, "--eaf goes with --elan")
run("mocap-sub", ["--elan", tmp, "--csv"], 2, "choose one of")
run("mocap-sub", ["-o", os.path.join(tmp, "no", "such", "dir.ndjson"), "--count", "1"], 1, "dir.ndjson")
run("mocap-ctl", ["--json"], 2, "no command")
run("mocap-ctl", ["--timeout", "abc", "status"], 2, "--timeout")
os.unlink(f)
os.rmdir(tmp)
C.done()
