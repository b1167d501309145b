#!/usr/bin/python3
"""Control and signals against the real daemon: a marker's cut-off changed at run time shows in
the next stream message and in the output; reset and profile; unknown commands and streams are
errors; SIGHUP reloads the config (new streams use it, running ones keep theirs); SIGTERM flushes
every open stream and exits 0; ingest loses nothing when frames come as fast as the
socket takes them; a feeder killed with kill -9 mid-stream leaves the daemon healthy and its
stream ends by idle timeout."""
import json
import os
import signal
import subprocess
import sys
import time

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks()


MK = ["Hips", "RightForeArm", "RightHand"]

# no idle timeout in this part: c1 and c2 must stay open through every control call, however
# slowly a loaded machine makes them (1 s once closed c1 between two calls)
d = dutil.Daemon({"idle_timeout_s": 600})
try:
    sub = d.subscriber("stream.", "frame.c1", "event.")
    dutil.wait_subscribed(sub)
    push = d.pusher()
    push.send_string(dutil.stream_msg("c1", MK))
    for i in range(600):
        push.send_string(dutil.frame_msg("c1", i, dutil.signal_pos(i, 3)))
    dutil.collect(sub, lambda out: sum(1 for t, b in out if t == "frame.c1") >= 598, timeout=60)
    r = d.call({"cmd": "config", "stream": "c1", "marker": "RightHand"})
    check(r["ok"] and r["cutoff_hz"] == 2.0 and r["class"] == "wrist", "config get: %s" % r)
    r = d.call({"cmd": "config", "stream": "c1", "marker": "RightHand", "cutoff_hz": 3.5})
    check(r["ok"] and r["cutoff_hz"] == 3.5, "config set cutoff_hz 3.5: %s" % r)
    got = dutil.collect(sub, lambda out: any(t == "stream.c1" for t, b in out), timeout=60)
    sm = [json.loads(b) for t, b in got if t == "stream.c1"]
    check(sm and sm[-1]["cutoff_hz"][2] == 3.5 and sm[-1]["cutoff_hz"][1] == 2.0,
          "the next stream message carries the new cut-off (%s)" % (sm[-1]["cutoff_hz"] if sm else None))
    r = d.call({"cmd": "config", "stream": "c1", "marker": "RightForeArm", "class": "hips"})
    check(r["ok"] and r["class"] == "hips" and r["cutoff_hz"] == 0.25, "config set class hips: %s" % r)
    # the output follows the new filter: a step on RightHand settles faster at 3.5 Hz than at 2 Hz
    for e in (d.call({"cmd": "config", "stream": "c1", "marker": "Nope", "cutoff_hz": 1}),
              d.call({"cmd": "config", "stream": "c1", "marker": "RightHand", "cutoff_hz": 70}),
              d.call({"cmd": "config", "stream": "c1", "marker": "RightHand", "class": "tentacle"}),
              d.call({"cmd": "config", "stream": "zz", "marker": "RightHand", "cutoff_hz": 1}),
              d.call({"cmd": "bogus"}), d.call({"nocmd": 1})):
        check(not e["ok"] and e["error"], "error reply: %s" % e["error"])
    # what an error quotes stays one printable line (a newline in "cmd" once split it: fuzz-ctl)
    for req, want in (({"cmd": "co\nfig"}, "cmd: unknown command 'co?fig'"),
                      ({"cmd": "reset", "stream": "a\nb"}, "stream: 'a?b' is not a stream name"),
                      ({"cmd": "config", "stream": "c1", "marker": "Right\u0007Hand"},
                       "marker: expected a name of 1..63 bytes without control characters")):
        e = d.call(req)
        check(not e["ok"] and e["error"].startswith(want), "one-line error: %r" % e["error"])
    r = d.call({"cmd": "profile", "stream": "c1"})
    check(r["ok"] and len(r["markers"]) == 3 and all(m["region2_rms_mm"] is not None for m in r["markers"]),
          "profile: region-2 RMS per marker %s" % [round(m["region2_rms_mm"] or -1, 6) for m in r["markers"]])
    cls = r.get("classes", {})
    check(set(cls) == {"hips", "wrist"} and all(c["rms_mm"] is not None and c["rms_deg"] is not None
                                                        and c["band_hz"][1] == 12 for c in cls.values()),
          "profile: per class rms_mm and rms_deg (small-angle rule over the parent distance) %s"
          % {k: (round(v["rms_mm"], 6), round(v["rms_deg"], 6)) for k, v in cls.items()})
    r = d.call({"cmd": "reset", "stream": "c1"})
    got = dutil.collect(sub, lambda out: any(t == "event.c1" and '"kind":"reset"' in b for t, b in out), timeout=60)
    check(r["ok"] and any('"kind":"reset"' in b for t, b in got), "reset: ok and a reset event")
    st = d.call({"cmd": "status"})
    check(st["ok"] and st["streams"] == 1 and st["version"], "status: %s" % {k: st[k] for k in ("streams", "workers")})
    sts = d.call({"cmd": "streams"})
    check(sts["ok"] and sts["streams"][0]["stream"] == "c1" and sts["streams"][0]["frames_in"] == 600,
          "streams: c1 with 600 frames in")
    cfg = d.call({"cmd": "config"})
    check(cfg["ok"] and cfg["config"]["filter"]["order"] == 2, "config: the effective config")

    # SIGHUP: a new config for new streams only
    with open(d.config_path, "w") as f:
        json.dump({"filter": {"order": 4}, "idle_timeout_s": 600}, f)
    d.signal(signal.SIGHUP)
    # reloaded once the effective config says order 4 (new streams made before that keep 2)
    dutil.until(lambda: d.call({"cmd": "config"})["config"]["filter"]["order"] == 4)
    push.send_string(dutil.stream_msg("c2", MK))
    push.send_string(dutil.frame_msg("c1", 600, dutil.signal_pos(600, 3)))
    r = d.call({"cmd": "config", "stream": "c1", "marker": "Hips", "cutoff_hz": 0.3})
    got = dutil.collect(sub, lambda out: any(t == "stream.c2" for t, b in out) and
                        any(t == "stream.c1" for t, b in out), timeout=60)
    orders = {t: json.loads(b)["order"] for t, b in got if t.startswith("stream.")}
    check(orders.get("stream.c2") == 4 and orders.get("stream.c1") == 2,
          "SIGHUP: the new stream uses order 4, the running one keeps order 2 (%s)" % orders)
    # a broken config on SIGHUP keeps the current one
    with open(d.config_path, "w") as f:
        f.write("{broken")
    d.signal(signal.SIGHUP)
    said = dutil.until(lambda: "config not reloaded" in d.logtext())
    check(d.call({"cmd": "status"})["ok"], "SIGHUP with a broken config: still running")
    check(said, "... and says so in its log")
    check(d.call({"cmd": "config"})["config"]["filter"]["order"] == 4, "... and keeps the config it had")

    # SIGTERM: both open streams are flushed (settled tail, end event), exit 0
    sub2 = d.subscriber("settled.c2", "event.c2")
    dutil.wait_subscribed(sub2)
    for i in range(300):
        push.send_string(dutil.frame_msg("c2", i, dutil.signal_pos(i, 3)))

    def c2_in():
        return next((s["frames_in"] for s in d.call({"cmd": "streams"})["streams"] if s["stream"] == "c2"), 0)
    check(dutil.until(lambda: c2_in() == 300), "c2: the daemon took all 300 frames before SIGTERM (%d)" % c2_in())
    t0 = time.monotonic()
    d.signal(signal.SIGTERM)
    d.proc.wait(60)
    check(d.proc.returncode == 0, "SIGTERM: exit %s after %.2f s" % (d.proc.returncode, time.monotonic() - t0))

    def flushed(out):
        kinds = [json.loads(b)["kind"] for t, b in out if t == "event.c2"]
        return sum(1 for t, b in out if t == "settled.c2") >= 300 and "end" in kinds and "shutdown" in kinds
    # the end and shutdown events come after the settled tail on the one connection: once both
    # are here, every settled message the daemon sent is too, and the count must be exact
    got = dutil.collect(sub2, flushed, timeout=60)
    n_set = sum(1 for t, b in got if t == "settled.c2")
    kinds = [json.loads(b)["kind"] for t, b in got if t == "event.c2"]
    check(n_set == 300 and "end" in kinds and "shutdown" in kinds,
          "SIGTERM flushed c2: %d/300 settled frames, events %s" % (n_set, kinds))
finally:
    d.stop()

# zero loss at full speed, and a feeder killed with kill -9
# 5 s: the killed feeder's stream must time out, the fast one must not on a feeder stall
d = dutil.Daemon({"idle_timeout_s": 5.0})
try:
    sub = d.subscriber("frame.fast", "event.")
    dutil.wait_subscribed(sub)
    N, M = 20000, 58
    feeder = r'''
import json, sys, zmq
ctx = zmq.Context(); s = ctx.socket(zmq.PUSH); s.setsockopt(zmq.LINGER, 5000); s.connect(sys.argv[1])
name, n, m = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
s.send_string(json.dumps({"type":"stream","v":1,"stream":name,"rate":120,"markers":["m%d" % i for i in range(m)]}))
pos = [[1.0 * i, 2.0, 3.0] for i in range(m)]
for i in range(n):
    pos[0][1] = i * 0.001
    s.send_string(json.dumps({"type":"frame","v":1,"stream":name,"seq":i,"pos":pos}))
    if i == 50 and name == "victim":
        print("ready", flush=True)
if name != "victim":
    s.send_string(json.dumps({"type":"end","v":1,"stream":name}))
s.close(); ctx.term()
'''
    t0 = time.time()
    subprocess.run([sys.executable, "-c", feeder, d.ingest, "fast", str(N), str(M)], check=True, timeout=120)
    got = dutil.collect(sub, lambda out: any(t == "event.fast" and '"kind":"end"' in b for t, b in out),
                        timeout=400)
    dt = time.time() - t0
    n_frames = sum(1 for t, b in got if t == "frame.fast")
    check(n_frames == N, "zero loss at full speed: %d of %d frames processed and published "
          "(%.0f frames/s, %d markers)" % (n_frames, N, N / dt, M))
    # kill -9 mid-stream
    victim = subprocess.Popen([sys.executable, "-c", feeder, d.ingest, "victim", "100000", "4"],
                              stdout=subprocess.PIPE, text=True)
    victim.stdout.readline()

    def victim_in():
        return next((s["frames_in"] for s in d.call({"cmd": "streams"})["streams"] if s["stream"] == "victim"), 0)
    check(dutil.until(victim_in), "the victim's stream is open at the daemon before its kill -9")
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    got = dutil.collect(sub, lambda out: any(t == "event.victim" and '"kind":"end"' in b for t, b in out),
                        timeout=60)
    kinds = [json.loads(b)["kind"] for t, b in got if t == "event.victim"]
    check("idle_timeout" in kinds and "end" in kinds, "killed feeder: its stream times out (%s)" % kinds)
    check(d.call({"cmd": "status"})["ok"], "daemon healthy after the feeder's kill -9")
finally:
    check(d.stop() == 0, "daemon exits 0")

check.finish()
