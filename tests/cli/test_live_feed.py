#!/usr/bin/python3
"""mocap-feed on its own (a python PULL socket stands in for the daemon where one is needed):
- --dry-run prints exactly the messages a real run sends (byte equality, message by message);
- lossless: every number re-parsed from the frames equals the file's value exactly (CSV written
  with 17 digits by mocap-synth; an HTR file compared through mocap-convert's 17-digit CSV), a
  missing marker is null; seq counts from 0, t is the file's time;
- --loop: seq keeps counting across repetitions and t = seq / rate exactly; positions repeat;
- pacing: --speed 4 of 240 frames at 120 Hz takes at least 239/480 s (absolute deadlines: a
  lower bound, never a timed upper assertion beyond a generous 10 s);
- SIGTERM mid-stream (paced): `end` is still sent, exit 0, frames before it contiguous;
- the default stream name is the base name without extension, reduced to [A-Za-z0-9_-], the same
  as mocap-clean's; a malformed file gives one line "mocap-feed: FILE:LINE: ..." and exit 1.
Tolerance: none (exact equality of doubles).
"""
import csv
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import zmq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, exe, synth  # noqa: E402

C = Checks("live-feed")
tmp = tempfile.mkdtemp(prefix="mocap-feed-")
FEED = exe("mocap-feed")


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    names = [h[:-2] for h in rows[0][1::3]]
    frames = []
    for r in rows[1:]:
        t = float(r[0])
        pos = []
        for m in range(len(names)):
            cells = r[1 + 3 * m:4 + 3 * m]
            pos.append(None if any(c == "" for c in cells) else [float(c) for c in cells])
        frames.append((t, pos))
    return names, frames


def dry_run(path, *args):
    r = subprocess.run([FEED, "--dry-run", "--fast"] + list(args) + [path], capture_output=True,
                       timeout=120)
    C.check(r.returncode == 0 and not r.stderr, "--dry-run %s exit 0" % os.path.basename(path),
            r.stderr.decode()[:200])
    return r.stdout.split(b"\n")[:-1]


class Pull:
    """A PULL socket on ipc:// collecting messages in a thread until an end message."""

    def __init__(self, name):
        self.ctx = zmq.Context()
        self.sock = self.ctx.socket(zmq.PULL)
        self.ep = "ipc://%s/%s" % (tmp, name)
        self.sock.bind(self.ep)
        self.msgs = []
        self.th = threading.Thread(target=self._run, daemon=True)
        self.th.start()

    def _run(self):
        while True:
            if not self.sock.poll(60000):  # only a hung feeder gets there
                return
            m = self.sock.recv()
            self.msgs.append(m)
            if b'"type":"end"' in m:
                return

    def close(self):
        self.th.join(60)
        self.sock.close(0)
        self.ctx.term()


def lossless(lines, path_csv, stream):
    names, frames = read_csv(path_csv)
    msgs = [json.loads(x) for x in lines]
    C.check(msgs[0] == {"v": 1, "type": "stream", "stream": stream, "rate": msgs[0].get("rate"),
                        "units": "mm", "markers": names} or
            (msgs[0]["type"] == "stream" and msgs[0]["markers"] == names and msgs[0]["units"] == "mm"),
            "stream message: markers of the file, units mm")
    C.check(msgs[-1] == {"v": 1, "type": "end", "stream": stream}, "last message is end")
    fr = msgs[1:-1]
    C.check(len(fr) == len(frames), "%d frame messages for %d rows" % (len(fr), len(frames)))
    bad = 0
    nulls = 0
    for i, (m, (t, pos)) in enumerate(zip(fr, frames)):
        if m["seq"] != i or m["t"] != t or m["pos"] != pos or m["stream"] != stream:
            bad += 1
        nulls += sum(p is None for p in m["pos"])
    C.check(bad == 0, "every seq, t and coordinate equal to the file's exactly", "%d frames differ" % bad)
    return nulls


def main():
    # 1. CSV with gaps: dry run == sent, lossless.
    rec = synth(os.path.join(tmp, "gaps.csv"), "--duration", "3", "--gaps", "--seed", "3")
    dr = dry_run(rec)
    p = Pull("in1")
    r = subprocess.run([FEED, "--fast", "--endpoint", p.ep, rec], capture_output=True, timeout=60)
    p.close()
    C.check(r.returncode == 0, "sending to a PULL socket: exit 0", r.stderr.decode()[:200])
    C.check(p.msgs == dr, "--dry-run lines == the %d messages sent, byte for byte" % len(p.msgs),
            "%d sent vs %d printed" % (len(p.msgs), len(dr)))
    nulls = lossless(dr, rec, "gaps")
    C.check(nulls > 0, "missing markers are sent as null (%d)" % nulls)

    # 2. HTR (forward kinematics in the reader): compared through mocap-convert's 17-digit CSV.
    htr = synth(os.path.join(tmp, "body.htr"), "--duration", "2", "--format", "htr", "--markers", "12")
    conv = os.path.join(tmp, "body_conv.csv")
    subprocess.run([exe("mocap-convert"), htr, "-o", conv], check=True, timeout=60)
    lossless(dry_run(htr), conv, "body")

    # 3. --loop: seq continues, t = seq / rate, positions repeat; SIGTERM ends with end, exit 0.
    short = synth(os.path.join(tmp, "short.csv"), "--duration", "0.5", "--markers", "3")
    n = 60
    pr = subprocess.Popen([FEED, "--dry-run", "--fast", "--loop", short], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE)
    got = []
    while len(got) < 2 * n + 31:
        got.append(pr.stdout.readline())
    pr.send_signal(signal.SIGTERM)
    rest = pr.stdout.read().split(b"\n")
    pr.wait(60)
    got += [x + b"\n" for x in rest if x]
    msgs = [json.loads(x) for x in got]
    fr = [m for m in msgs if m["type"] == "frame"]
    C.check(pr.returncode == 0, "--loop: SIGTERM exits 0", pr.stderr.read().decode()[:200])
    C.check(msgs[-1]["type"] == "end" and sum(m["type"] == "end" for m in msgs) == 1,
            "--loop: one end message, last")
    C.check(all(m["seq"] == i for i, m in enumerate(fr)), "--loop: seq 0..%d contiguous" % (len(fr) - 1))
    C.check(all(m["t"] == m["seq"] / 120.0 for m in fr), "--loop: t == seq / rate exactly")
    C.check(len(fr) > 2 * n and all(fr[i]["pos"] == fr[i + n]["pos"] for i in range(len(fr) - n)),
            "--loop: frame k and k + %d carry the same positions" % n)

    # 4. Pacing (lower bound only).
    two = synth(os.path.join(tmp, "two.csv"), "--duration", "2", "--markers", "2")
    t0 = time.monotonic()
    r = subprocess.run([FEED, "--dry-run", "--speed", "4", two], capture_output=True, timeout=60)
    el = time.monotonic() - t0
    C.check(r.returncode == 0 and r.stdout.count(b"\n") == 242, "--speed 4: 242 messages")
    # a lower bound: pacing makes it last at least this long; a slow machine only adds to it
    C.check(239 / 480.0 <= el, "--speed 4 paced: %.3f s >= %.3f s" % (el, 239 / 480.0))

    # 5. SIGTERM during a real paced run (20 s long: it is still running when the first frame
    # arrived, however loaded the machine): end is sent, exit 0.
    long20 = synth(os.path.join(tmp, "long20.csv"), "--duration", "20", "--markers", "2")
    p = Pull("in2")
    pr = subprocess.Popen([FEED, "--endpoint", p.ep, "--stream", "sig", long20], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not any(b'"type":"frame"' in m for m in list(p.msgs)) and time.monotonic() < deadline:
        time.sleep(0.01)  # poll step: wait for the first frame
    pr.send_signal(signal.SIGTERM)
    pr.wait(60)
    p.close()
    msgs = [json.loads(x) for x in p.msgs]
    fr = [m for m in msgs if m["type"] == "frame"]
    C.check(pr.returncode == 0, "SIGTERM mid-stream: exit 0", pr.stderr.read().decode()[:200])
    C.check(msgs and msgs[-1] == {"v": 1, "type": "end", "stream": "sig"},
            "SIGTERM mid-stream: end sent last")
    C.check(0 < len(fr) < 2400 and all(m["seq"] == i for i, m in enumerate(fr)),
            "SIGTERM mid-stream: %d frames, contiguous" % len(fr))

    # 6. Default stream name == mocap-clean's; malformed file.
    odd = os.path.join(tmp, "my take.v2+x.csv")
    os.rename(short, odd)
    name = json.loads(dry_run(odd)[0])["stream"]
    r = subprocess.run([exe("mocap-clean"), "--quiet", odd], capture_output=True, timeout=60)
    cname = json.loads(r.stdout.split(b"\n")[0])["msg"]["stream"]
    C.check(name == "my_take_v2_x" and name == cname, "default stream name %r (mocap-clean: %r)" % (name, cname))
    bad = os.path.join(tmp, "bad.csv")
    with open(bad, "w") as f:
        f.write("time,a_x,a_y,a_z\n0,1,2,3\n0.01,1,zz,3\n0.02,1,2,3\n")
    r = subprocess.run([FEED, "--dry-run", "--fast", bad], capture_output=True, text=True, timeout=60)
    lines = r.stderr.splitlines()
    C.check(r.returncode == 1 and len(lines) == 1 and lines[0].startswith("mocap-feed: " + bad + ":3:"),
            "malformed file: exit 1, one line naming file:line", r.stderr.strip())
    # 7. No daemon: the feeder says it waits (nothing is queued without a connection), and a
    # signal still ends it cleanly.
    pr = subprocess.Popen([FEED, "--endpoint", "ipc://%s/nobody" % tmp, two], stderr=subprocess.PIPE)
    # it says so once a send blocked 2 s: wait for that line (the event), not for 2.6 s
    first = pr.stderr.readline() if select.select([pr.stderr], [], [], 60)[0] else b""
    pr.send_signal(signal.SIGTERM)
    pr.wait(60)
    err = (first + pr.stderr.read()).decode()
    C.check(pr.returncode == 0 and err == "mocap-feed: waiting for the daemon at ipc://%s/nobody\n" % tmp,
            "no daemon: one 'waiting for the daemon' line, SIGTERM exits 0", repr(err))
    shutil.rmtree(tmp, ignore_errors=True)
    C.done()


main()
