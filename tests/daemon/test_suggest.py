#!/usr/bin/python3
"""The control request `suggest` and the spike stage in the real daemon: a stream of a mocap-synth
recording (22 s) with single-sample spikes injected, config {"spikes":{}}: the stream message says
spike_frames 3, the `stats` message counts exactly the injected spikes, and `suggest` answers with
the residual analysis of the last 10 s of raw input, equal to the numpy reference
(tests/residual/ref_residual.py after tests/spikes/ref_hampel.py on the same frames) within one
grid step, with the same statuses; an unknown stream is an error."""
import json
import os
import random
import subprocess
import sys
import tempfile

import dutil

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "residual"))
sys.path.insert(0, os.path.join(HERE, "..", "spikes"))
import numpy as np  # noqa: E402
import pyutil  # noqa: E402
import ref_hampel  # noqa: E402
import ref_residual  # noqa: E402

check = pyutil.Checks()
SYNTH = os.path.join(os.environ.get("MOCAP_BUILD_ROOT", "build"), "client", "mocap-synth")

with tempfile.TemporaryDirectory(prefix="mocap-suggest-") as tmp:
    csv = os.path.join(tmp, "s.csv")
    subprocess.run([SYNTH, "--duration", "22", "--markers", "8", "-o", csv], check=True)
    names, frames = ref_residual.read_csv(csv)
n, nm = frames.shape[0], frames.shape[1]
rng = random.Random(7)
spikes = set()
while len(spikes) < 12:
    i, m = rng.randrange(10, n - 10), rng.randrange(nm)
    if any(abs(i - j) <= 8 and m == k for j, k in spikes):
        continue
    frames[i, m, rng.randrange(3)] += rng.choice((-1, 1)) * rng.uniform(30, 80)
    spikes.add((i, m))

d = dutil.Daemon({"idle_timeout_s": 60, "spikes": {}})
try:
    sub = d.subscriber("stream.", "stats")
    push = d.pusher()
    push.send_string(dutil.stream_msg("sg", names))
    for i in range(n):
        push.send_string(json.dumps({"type": "frame", "v": 1, "stream": "sg", "seq": i,
                                     "pos": frames[i].tolist()}))

    def done(out):
        for t, b in out:
            if t == "stats":
                s = [x for x in json.loads(b)["streams"] if x["stream"] == "sg"]
                if s and s[0]["frames_in"] == n:
                    return True
        return False
    got = dutil.collect(sub, done, timeout=60)
    stats = [json.loads(b) for t, b in got if t == "stats"]
    last = [x for x in stats[-1]["streams"] if x["stream"] == "sg"] if stats else []
    check(last and last[0]["frames_in"] == n, "all %d frames are in (stats)" % n)
    sm = [json.loads(b) for t, b in got if t == "stream.sg"]
    check(sm and sm[-1]["spike_frames"] == 3, "stream message: spike_frames 3 (the latency the stage adds)",
          str(sm[-1].get("spike_frames") if sm else None))
    # the last 3 frames are still inside the spike stage; the spikes are further back
    check(last and last[0]["spikes"] == len(spikes), "stats: spikes counts the %d injected spikes" % len(spikes),
          str(last[0].get("spikes") if last else None))
    r = d.call({"cmd": "suggest", "stream": "sg"}, timeout=120000)
    check(r.get("ok") is True and r.get("type") == "suggest" and r.get("frames") == 1200,
          "suggest: ok, over the last 1200 frames (10 s at 120 Hz)", str({k: r.get(k) for k in ("ok", "frames", "error")}))
    win = frames[n - 1200:].reshape(1200, 3 * nm)
    win, _ = ref_hampel.hampel(win, 3, 3.0, 5.0)
    ref = ref_residual.analyse(win.reshape(1200, nm, 3), 120.0)
    bad = []
    for cm, rm in zip(r.get("markers", []), ref):
        if cm["status"] != rm["status"] or (rm["suggested_hz"] is not None and
                                            abs(cm["suggested_hz"] - rm["suggested_hz"]) > 0.1):
            bad.append("%s: %s %s vs %s %s" % (cm["name"], cm["status"], cm["suggested_hz"],
                                                 rm["status"], rm["suggested_hz"]))
    check(len(r.get("markers", [])) == nm and not bad,
          "suggest: %d markers equal the numpy reference within one grid step" % nm, "; ".join(bad))
    check(len(r.get("classes", [])) >= 1 and all("suggested_hz" in c for c in r["classes"]),
          "suggest: per-class medians present")
    e = d.call({"cmd": "suggest", "stream": "nope"})
    check(e.get("ok") is False and "nope" in e.get("error", ""), "suggest on an unknown stream: error", str(e))
finally:
    check(d.stop() == 0, "mocapd exits 0 on SIGTERM")
check.finish()
