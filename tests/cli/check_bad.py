#!/usr/bin/python3
"""Bad input for mocap-clean: every malformed CSV in bad/ (and every bad config, used with a good
CSV) must give exactly one line on stderr that starts with "mocap-clean: " and contains the
expected text (file:line or the config key), the expected exit code (1 input, 2 usage), and
nothing at all on stdout. Expectations sit in bad/NAME.expect as "<exit> <substring>".
Usage: check_bad.py MOCAP_CLEAN_EXE
"""
import glob
import os
import subprocess
import sys
import tempfile

exe = sys.argv[1]
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bad")
failures = 0
checked = 0


def run(args, want_code, want_text, name):
    global failures, checked
    checked += 1
    p = subprocess.run([exe] + args, capture_output=True, text=True, timeout=60)
    lines = p.stderr.splitlines()
    problems = []
    if p.returncode != want_code:
        problems.append("exit %d, want %d" % (p.returncode, want_code))
    if p.stdout:
        problems.append("stdout not empty (%d bytes)" % len(p.stdout))
    if len(lines) != 1:
        problems.append("%d stderr lines, want 1: %r" % (len(lines), p.stderr[:300]))
    elif not lines[0].startswith("mocap-clean: ") or want_text not in lines[0]:
        problems.append("stderr %r lacks %r" % (lines[0], want_text))
    if problems:
        failures += 1
        print("FAIL %s: %s" % (name, "; ".join(problems)))
    else:
        print("ok   %s: %s" % (name, lines[0]))


with tempfile.TemporaryDirectory() as tmp:
    good = os.path.join(tmp, "good.csv")
    with open(good, "w") as f:
        f.write("time,A_x,A_y,A_z\n")
        for i in range(300):
            f.write("%.17g,%d,2,3\n" % (i / 100.0, i % 7))
    for exp in sorted(glob.glob(os.path.join(here, "*.expect"))):
        name = os.path.basename(exp)[:-len(".expect")]
        code, text = open(exp).read().strip().split(" ", 1)
        if name.startswith("cfg_"):
            args = ["--config", os.path.join(here, name + ".json"), good]
        else:
            args = [os.path.join(here, name + ".csv")]
        # bad output must not appear in -o files either
        run(args, int(code), text, name)
        out = os.path.join(tmp, "out.ndjson")
        if os.path.exists(out):
            os.unlink(out)
        p = subprocess.run([exe] + args + ["-o", out], capture_output=True, timeout=60)
        checked += 1
        if os.path.exists(out) or glob.glob(out + ".tmp*"):
            failures += 1
            print("FAIL %s: -o left a file behind" % name)
    usage = [
        (["--bogus", good], "unknown option"),
        (["--tier", "raw", good], "--tier"),
        ([], "no input"),
        (["--rate", "x", good], "--rate"),
        (["--format", "xyz", good], "--format"),
        (["--ndjson", "--csv", good], "one of"),
        (["--eaf", good], "go with --elan"),
        (["--csv", good, good], "DIRECTORY"),
        (["--stream", "a.b", good], "--stream"),
        (["-o"], "needs a value"),
    ]
    for args, text in usage:
        run(args, 2, text, "usage " + " ".join(args))
    run([os.path.join(tmp, "missing.csv")], 1, "missing.csv", "missing file")
    run(["--config", os.path.join(tmp, "nope.json"), good], 1, "nope.json", "missing config")

print("%d passed, %d failed" % (checked - failures, failures))
sys.exit(1 if failures else 0)
