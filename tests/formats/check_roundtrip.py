#!/usr/bin/python3
"""Every real recording in ../shared/data through two routes gives the same engine output:
mocap-clean FILE  versus  mocap-convert FILE -> marker CSV -> mocap-clean CSV --rate <file's rate>
(byte-identical NDJSON: the CSV writer is lossless and the CSV reader reads the time column back
exactly). Files with fewer than 2 frames are skipped (a marker CSV needs 2 rows). Also: jab.HTR is
a standing skeleton with y up (GlobalAxisofGravity Y): its toes stay within 100 mm of the floor,
its ankles 100..350 mm above it, its head above 1.2 m in every frame.
Usage: check_roundtrip.py MOCAP_CONVERT MOCAP_CLEAN   (exit 77 when ../shared/data is absent)"""
import csv
import glob
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

convert, clean = sys.argv[1:3]
shared = os.environ.get("MOCAP_SHARED", os.path.join(os.path.dirname(__file__), "../../../shared"))
data = os.path.join(shared, "data")
if not os.path.isdir(data):
    print("no %s: skip" % data)
    sys.exit(77)
check = pyutil.Checks()


files = sorted(f for f in glob.glob(os.path.join(data, "*", "*"))
               if not f.endswith(".md") and os.path.basename(f) != "LICENSE")
with tempfile.TemporaryDirectory() as tmp:
    tried = 0
    for f in files:
        info = subprocess.run([convert, "--info", f], capture_output=True, text=True)
        if info.returncode != 0:
            check(False, "%s: --info failed: %s" % (f, info.stderr.strip()))
            continue
        m = re.search(r"^frames:\s+(\d+)", info.stdout, re.M)
        if m is None and f.endswith(".xdf"):
            print("skip %s: no motion-capture stream" % os.path.basename(f))
            continue
        frames = int(m.group(1))
        rate = re.search(r"^rate:\s+(\S+)", info.stdout, re.M).group(1)
        if frames < 2:
            print("skip %s: %d frame(s)" % (os.path.basename(f), frames))
            continue
        tried += 1
        c = os.path.join(tmp, "x.csv")
        subprocess.run([convert, f, "-o", c], check=True)
        direct = subprocess.run([clean, f, "--stream", "x", "-q"], capture_output=True, text=True)
        via = subprocess.run([clean, c, "--rate", rate, "--stream", "x", "-q"], capture_output=True, text=True)
        same = direct.returncode == 0 and via.returncode == 0 and direct.stdout == via.stdout
        n = direct.stdout.count("\n")
        if not same and direct.returncode == 0 and via.returncode == 0:
            a, b = direct.stdout.splitlines(), via.stdout.splitlines()
            k = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]), min(len(a), len(b)))
            print("   first difference at line %d:\n   %s\n   %s" % (k, a[k][:200] if k < len(a) else "-",
                                                                     b[k][:200] if k < len(b) else "-"))
        check(same, "%s (%d frames at %s Hz): direct and via marker CSV give the same %d messages %s"
              % (os.path.basename(f), frames, rate, n, direct.stderr.strip() + via.stderr.strip()))
    check(tried >= 12, "%d real files went through both routes" % tried)

    jab = os.path.join(data, "htr", "jab.HTR")
    c = os.path.join(tmp, "jab.csv")
    subprocess.run([convert, jab, "-o", c], check=True)
    rows = list(csv.reader(open(c)))
    h = rows[0]

    def ys(name):
        i = h.index(name + "_y")
        return [float(r[i]) for r in rows[1:]]
    toes = ys("LeftToeBase") + ys("RightToeBase")
    ankles = ys("LeftFoot") + ys("RightFoot")
    check(min(toes) > -20 and max(toes) < 100, "jab.HTR: toes within 100 mm of the floor (%.1f .. %.1f)"
          % (min(toes), max(toes)))
    check(min(ankles) > 100 and max(ankles) < 350, "jab.HTR: ankles 100..350 mm up (%.1f .. %.1f)"
          % (min(ankles), max(ankles)))
    check(min(ys("Head")) > 1200, "jab.HTR: head above 1.2 m (min %.1f)" % min(ys("Head")))

check.finish()
