#!/usr/bin/python3
"""tests/daemon/test_sub_crash.py — mocap-sub -o FILE is crash-safe (issue 17 point 5). A real
mocap-feed replays the shared TRC in a loop at 120 Hz into mocapd; two mocap-sub recorders write
NDJSON and CSV. Once a watcher has seen frame S and then 240 more frames (two seconds of the
stream), both recorders are killed with SIGKILL: each file must end with a complete line, every
line must parse (JSON / as many CSV fields as the header) and frame S must be in it — so a crash
loses less than the last two seconds (the recorder writes every line as it gets it). Then
-o /dev/full (a full disk) for both formats: exit 1 and one error line naming the file.
Waits are on messages and process exits. Usage: test_sub_crash.py"""
import atexit
import json
import os
import signal
import subprocess
import sys
import time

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
subs = [subprocess.Popen([SUB, "-e", d.publish, "-t", "frame.rec", "-t", "event.rec", "--ndjson",
                          "-o", nd]),
        subprocess.Popen([SUB, "-e", d.publish, "--csv", "--tier", "live", "-o", cs])]
procs += subs
wait_for(lambda t, m: t == "stats", "a stats message (the subscribers are connected)")
feed = subprocess.Popen([FEED, "-e", d.ingest, "-s", "rec", "--loop", "--rate", "120", DATA])
procs.append(feed)
s = wait_for(lambda t, m: t == "frame.rec" and m["seq"] >= 300, "frame 300")
wait_for(lambda t, m: t == "frame.rec" and m["seq"] >= s["seq"] + 240, "240 frames more")
for p in subs:
    p.send_signal(signal.SIGKILL)
    p.wait()

text = open(nd).read()
lines = text.split("\n")
C(text.endswith("\n"), "NDJSON after kill -9: the file ends with a complete line")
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

text = open(cs).read()
rows = text.split("\n")
C(text.endswith("\n"), "CSV after kill -9: the file ends with a complete row")
hdr = rows[0].split(",")
body = rows[1:-1]
C(len(body) > 0 and all(len(r.split(",")) == len(hdr) for r in body),
  "CSV after kill -9: all %d rows have the header's %d fields" % (len(body), len(hdr)))
times = [float(r.split(",")[0]) for r in body]
C(any(abs(t - s["t"]) < 1e-6 for t in times),
  "CSV after kill -9: the row of frame %d (t %.4f) is there" % (s["seq"], s["t"]),
  "last t %r" % times[-1:])

for mode in (["--ndjson"], ["--csv", "--tier", "live"]):
    p = subprocess.run([SUB, "-e", d.publish] + mode + ["-o", "/dev/full",
                        "--count", "200"], stderr=subprocess.PIPE, text=True, timeout=60)
    err = p.stderr.strip().splitlines()
    C(p.returncode == 1 and len(err) == 1 and "/dev/full" in err[0] and "No space" in err[0],
      "%s -o /dev/full: exit 1, one line naming the file" % mode[0], "%d %r" % (p.returncode, err))
feed.send_signal(signal.SIGINT)
C(feed.wait(60) == 0, "mocap-feed exits 0")
C.finish()
