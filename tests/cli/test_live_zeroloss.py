#!/usr/bin/python3
"""Zero loss under load: `mocap-feed --fast` of 58 markers x 20000 frames (mocap-synth, 166.7 s at
120 Hz, ~67 MB of CSV) into the real mocapd, recorded by `mocap-sub --until-end` (topics frame.
settled. bands. event. stats; unlimited receive queue).
Checks (exact): the feeder sent 20000 frames (its --dry-run count); the recorder got exactly 20000
live and 20000 settled frames with seq 0..19999 and reported nothing missed; no `rejected` event;
every `stats` message of the stream has frames_in <= 20000, non-decreasing, dropped 0, rejected 0,
and frames_out <= frames_in. While the stream is open, `mocap-ctl streams` frames_in never exceeds
20000 either. (The final frames_in is not observable through control once the stream has ended:
closed streams leave `streams` and `stats`, so the live-frame count stands in for it — the daemon
publishes one live frame per accepted input frame, the tail flushed at `end`.)
"""
import json
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, exe, synth, wait_for_line  # noqa: E402

C = Checks("live-zeroloss")
FRAMES = 20000


def run(d):
    rec = synth(d.path("big.csv"), "--markers", "58", "--duration", "166.6667", "--seed", "11")
    r = subprocess.run([exe("mocap-feed"), "--dry-run", "--fast", rec], capture_output=True, timeout=600)
    sent = r.stdout.count(b'"type":"frame"')
    del r
    C.check(sent == FRAMES, "feeder sends %d frames" % sent)
    out = d.path("big.ndjson")
    sub = d.sub(out, "--ndjson", "--until-end", "--topic", "frame.big", "--topic", "settled.big",
                "--topic", "bands.big", "--topic", "event.big", "--topic", "stats")
    C.check(wait_for_line(out, '"topic":"stats"'), "recorder subscribed")
    polled = []
    stop = threading.Event()

    def poll():
        while not stop.is_set():
            s = d.ctl_json("streams")
            if s:
                polled.extend(x["frames_in"] for x in s["streams"] if x["stream"] == "big")
            time.sleep(0.2)

    th = threading.Thread(target=poll, daemon=True)
    th.start()
    t0 = time.monotonic()
    f = d.feed(rec, "--fast")
    el = time.monotonic() - t0
    C.check(f.returncode == 0 and f.stderr == "", "mocap-feed --fast exit 0 (%.1f s, %.0f frames/s)"
            % (el, FRAMES / el), f.stderr[:200])
    sub.wait(600)
    stop.set()
    th.join(60)
    err = sub.stderr.read().decode()
    C.check(sub.returncode == 0 and err == "", "recorder ended at the end event, nothing missed", err[:300])
    live, settled, stats, rejected = [], [], [], 0
    with open(out, "rb") as fh:
        for ln in fh:
            if ln.startswith(b'{"topic":"frame.big"'):
                live.append(json.loads(ln)["msg"]["seq"])
            elif ln.startswith(b'{"topic":"settled.big"'):
                settled.append(json.loads(ln)["msg"]["seq"])
            elif ln.startswith(b'{"topic":"stats"'):
                for s in json.loads(ln)["msg"]["streams"]:
                    if s["stream"] == "big":
                        stats.append(s)
            elif ln.startswith(b'{"topic":"event.big"'):
                rejected += json.loads(ln)["msg"]["kind"] == "rejected"
    C.check(live == list(range(FRAMES)), "%d live frames, seq 0..%d" % (len(live), FRAMES - 1))
    C.check(settled == list(range(FRAMES)), "%d settled frames, seq 0..%d" % (len(settled), FRAMES - 1))
    C.check(rejected == 0, "no rejected input")
    fin = [s["frames_in"] for s in stats]
    C.check(all(s["dropped"] == 0 and s["rejected"] == 0 and s["frames_out"] <= s["frames_in"] <= FRAMES
                for s in stats) and fin == sorted(fin),
            "%d stats messages: frames_in non-decreasing <= %d, dropped 0, rejected 0" % (len(stats), FRAMES),
            "frames_in %s" % fin[-5:])
    C.check(all(x <= FRAMES for x in polled) and polled == sorted(polled),
            "mocap-ctl streams frames_in <= %d while open (%d polls, last %s)"
            % (FRAMES, len(polled), polled[-1] if polled else None))


d = Daemon()
try:
    run(d)
finally:
    d.stop()
C.done()
