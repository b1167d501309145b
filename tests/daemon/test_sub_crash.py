#!/usr/bin/python3
"""tests/daemon/test_sub_crash.py — mocap-sub -o FILE is crash-safe (issue 17 point 5). A real
mocap-feed replays the shared TRC in a loop at 120 Hz into mocapd; two mocap-sub recorders write
NDJSON and CSV. Once a watcher has seen frame S and then 240 more frames (two seconds of the
stream), both recorders are killed with SIGKILL: each file must end with a complete line, every
line must parse (JSON / as many CSV fields as the header) and frame S must be in it — so a crash
loses less than the last two seconds (the recorder writes every line as it gets it). Then
-o /dev/full (a full disk) for both formats: exit 1 and one error line naming the file.
A third recorder writes --elan DIR --eaf (live tier) beside them and is killed first: its
<stream>.eaf and _tsconf.xml must parse (xml.etree), its CSV end with a whole row whose time is
within 1 s of the last frame the NDJSON recorder (killed just after) got, and the tsconf ranges
must hold every row but the last second's (the tsconf is rewritten each second). --elan into a
DIR whose <stream>.csv is a link to /dev/full: exit 1, one line naming that file.
A line is one write(2), but Linux ends a write that spans pages of the file early when a fatal
signal is pending, so a kill that lands inside a write may leave its line torn: the checks allow
one incomplete last line (no newline after it) and read everything before it.
Waits are on messages and process exits. Usage: test_sub_crash.py"""
import atexit
import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import zmq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from dutil import BUILD, Daemon  # noqa: E402
from pyutil import Checks  # noqa: E402

C = Checks("daemon-sub-crash")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "..", "shared", "data", "trc", "T.trc")
FEED = os.path.join(BUILD, "client", "mocap-feed")
SUB = os.path.join(BUILD, "client", "mocap-sub")

d = Daemon(config={"idle_timeout_s": 60})
procs = []


@atexit.register
def _cleanup():
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()
    d.stop()


watch = d.subscriber("frame.rec", "stats")


def wait_for(pred, what, limit=60.0):
    t0 = time.time()
    while time.time() - t0 < limit:
        if watch.poll(200):
            topic, body = watch.recv_multipart()
            m = json.loads(body)
            if pred(topic.decode(), m):
                return m
    C(False, "waited for " + what)
    raise SystemExit(C.finish())


nd = os.path.join(d.dir, "rec.ndjson")
cs = os.path.join(d.dir, "rec.csv")
ed = os.path.join(d.dir, "elan")
elan = subprocess.Popen([SUB, "-e", d.publish, "--elan", ed, "--eaf", "--tier", "live"])
procs.append(elan)
subs = [subprocess.Popen([SUB, "-e", d.publish, "-t", "frame.rec", "-t", "event.rec", "--ndjson",
                          "-o", nd]),
        subprocess.Popen([SUB, "-e", d.publish, "--csv", "--tier", "live", "-o", cs])]
procs += subs
# the three mocap-sub and watch are connected (the daemon counts its publish connections)
wait_for(lambda t, m: t == "stats" and m.get("subscribers", {}).get("connected", 0) >= 1 + len(subs) + 1,
         "a stats message counting the subscribers connected")
feed = subprocess.Popen([FEED, "-e", d.ingest, "-s", "rec", "--loop", "--rate", "120", DATA])
procs.append(feed)
s = wait_for(lambda t, m: t == "frame.rec" and m["seq"] >= 300, "frame 300")
wait_for(lambda t, m: t == "frame.rec" and m["seq"] >= s["seq"] + 240, "240 frames more")
elan.send_signal(signal.SIGKILL)  # then the others at once: both got about the same frames
elan.wait()
for p in subs:
    p.send_signal(signal.SIGKILL)
    p.wait()

def whole(path):
    """The file's text up to its last newline, and the length of a torn last line after it."""
    text = open(path).read()
    cut = text.rfind("\n") + 1
    return text[:cut], len(text) - cut


text, torn = whole(nd)
lines = text.split("\n")
C(len(lines) > 1 and torn < 1 << 20, "NDJSON after kill -9: complete lines (%d), then at most one torn "
  "by the kill (%d bytes)" % (len(lines) - 1, torn))
bad = 0
seqs = []
for ln in lines[:-1]:
    try:
        m = json.loads(ln)
        if m["topic"] == "frame.rec":
            seqs.append(m["msg"]["seq"])
    except ValueError:
        bad += 1
C(bad == 0, "NDJSON after kill -9: all %d lines parse" % (len(lines) - 1), "%d bad" % bad)
C(s["seq"] in seqs, "NDJSON after kill -9: frame %d (two seconds before the kill) is there" % s["seq"],
  "last %r" % seqs[-1:])
C(seqs == list(range(seqs[0], seqs[-1] + 1)), "NDJSON: frames contiguous up to the last line")

text, torn = whole(cs)
rows = text.split("\n")
C(len(rows) > 2 and torn < 1 << 20, "CSV after kill -9: complete rows (%d), then at most one torn by "
  "the kill (%d bytes)" % (len(rows) - 1, torn))
hdr = rows[0].split(",")
body = rows[1:-1]
C(len(body) > 0 and all(len(r.split(",")) == len(hdr) for r in body),
  "CSV after kill -9: all %d rows have the header's %d fields" % (len(body), len(hdr)))
times = [float(r.split(",")[0]) for r in body]
C(any(abs(t - s["t"]) < 1e-6 for t in times),
  "CSV after kill -9: the row of frame %d (t %.4f) is there" % (s["seq"], s["t"]),
  "last t %r" % times[-1:])

# ELAN, killed just before the NDJSON recorder: valid XML, whole rows up to about the last frame
for f in ("rec.eaf", "rec_tsconf.xml"):
    try:
        root = ET.parse(os.path.join(ed, f)).getroot()
        C(True, "ELAN after kill -9: %s parses (%s)" % (f, root.tag))
    except (OSError, ET.ParseError) as e:
        C(False, "ELAN after kill -9: %s parses" % f, str(e))
        root = None
    if f == "rec_tsconf.xml" and root is not None:
        tracks = root.findall("./tracksource/track")
text, torn = whole(os.path.join(ed, "rec.csv"))
rows = text.split("\n")
hdr = rows[0].split(",")
body = [r.split(",") for r in rows[1:-1]]
C(torn < 1 << 20 and hdr[0] == "#time" and len(body) > 0 and
  all(len(r) == len(hdr) for r in body),
  "ELAN CSV after kill -9: whole rows (then at most one torn); all %d rows have the header's %d fields" %
  (len(body), len(hdr)))
last_nd = None
for ln in reversed(lines[:-1]):
    m = json.loads(ln)
    if m["topic"] == "frame.rec":
        last_nd = m["msg"]["t"]
        break
last_el = float(body[-1][0]) if body else float("nan")
C(last_nd is not None and abs(last_el - last_nd) <= 1.0,
  "ELAN CSV after kill -9: last row t %.4f within 1 s of the NDJSON recording's last frame t %r"
  % (last_el, last_nd))
C(any(abs(float(r[0]) - s["t"]) < 1e-6 for r in body),
  "ELAN CSV after kill -9: the row of frame %d is there" % s["seq"])
# the tsconf was rewritten within the last second of rows: its ranges hold all earlier rows
old = body[:max(0, len(body) - 120)]
bad = []
C(len(tracks) == len(hdr) - 1, "ELAN tsconf: one track per data column (%d)" % len(tracks))
for i, tr in enumerate(tracks):
    rg = tr.find("range")
    lo, hi = float(rg.get("min")), float(rg.get("max"))
    vals = [float(r[i + 1]) for r in old if r[i + 1] != "NaN"]
    if vals and not (lo <= min(vals) + 1e-6 and max(vals) <= hi + 1e-6):
        bad.append((tr.get("name"), lo, hi, min(vals), max(vals)))
C(len(old) > 0 and not bad, "ELAN tsconf after kill -9: ranges hold the %d rows before the last "
  "second's 120" % len(old), repr(bad[:3]))

full = os.path.join(d.dir, "full")
os.mkdir(full)
os.symlink("/dev/full", os.path.join(full, "rec.csv"))
p = subprocess.run([SUB, "-e", d.publish, "--elan", full, "--tier", "live", "--count", "200"],
                   stderr=subprocess.PIPE, text=True, timeout=60)
err = p.stderr.strip().splitlines()
want = os.path.join(os.path.realpath(full), "rec.csv")
C(p.returncode == 1 and len(err) == 1 and want in err[0] and "No space" in err[0],
  "--elan DIR with DIR/rec.csv on a full disk: exit 1, one line naming the file",
  "%d %r" % (p.returncode, err))

for mode in (["--ndjson"], ["--csv", "--tier", "live"]):
    p = subprocess.run([SUB, "-e", d.publish] + mode + ["-o", "/dev/full",
                        "--count", "200"], stderr=subprocess.PIPE, text=True, timeout=60)
    err = p.stderr.strip().splitlines()
    C(p.returncode == 1 and len(err) == 1 and "/dev/full" in err[0] and "No space" in err[0],
      "%s -o /dev/full: exit 1, one line naming the file" % mode[0], "%d %r" % (p.returncode, err))
feed.send_signal(signal.SIGINT)
C(feed.wait(60) == 0, "mocap-feed exits 0")
C.finish()
