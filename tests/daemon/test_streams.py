#!/usr/bin/python3
"""Several streams at once against the real daemon: 2 and then 8 concurrent streams at different
rates and configs publish exactly what mocap-clean computes for each one alone (byte for byte per
topic, the daemon and the offline tool are one engine); a stream ended by `end` and one ended by
the idle timeout both flush their settled tier; a subscriber that joins mid-stream gets
stream.<s> at once; spectrum rows exist only while someone subscribes to them."""
import atexit
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks()


CLEAN = os.path.join(dutil.BUILD, "client", "mocap-clean")
MARKERS = ["Hips", "Spine1", "Neck", "RightArm", "RightForeArm", "RightHand", "RightHandIndex1", "M3"]


def recording(k, rate, n):
    rows = []
    for i in range(n):
        t = i / rate
        pos = []
        for m in range(len(MARKERS)):
            pos.append([100.0 * m + 30 * math.sin(0.5 * t + m + k) + 0.2 * math.sin(2 * math.pi * 6 * t),
                        50 * math.cos(1.3 * t * (1 + 0.1 * m)) + k,
                        0.05 * math.sin(2 * math.pi * 0.4 * rate * t + m)])
        rows.append((t, pos))
    return rows


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write("time," + ",".join("%s_x,%s_y,%s_z" % (m, m, m) for m in MARKERS) + "\n")
        for t, pos in rows:
            f.write(repr(t) + "," + ",".join(",".join(repr(v) for v in p) for p in pos) + "\n")


def offline(path, name, cfgpath):
    out = subprocess.run([CLEAN, path, "--stream", name, "--config", cfgpath, "-q"], check=True,
                         capture_output=True, text=True).stdout
    by = {}
    for ln in out.splitlines():
        d = json.loads(ln)
        by.setdefault(d["topic"], []).append(json.dumps(d["msg"], separators=(",", ":")))
    return by


def live_by_topic(got, name):
    by = {}
    for t, b in got:
        if t.split(".")[1:2] == [name]:
            by.setdefault(t, []).append(json.dumps(json.loads(b), separators=(",", ":")))
    return by


CFG = {"markers": {"M3": {"cutoff_hz": 3.0}}, "idle_timeout_s": 1.0}
tmp = tempfile.mkdtemp(prefix="mocapd-streams-")
if os.environ.get("MOCAP_KEEP_TMP") is None:  # removed when the test exits
    atexit.register(shutil.rmtree, tmp, True)
cfgpath = os.path.join(tmp, "cfg.json")
with open(cfgpath, "w") as f:
    json.dump(CFG, f)

for nstreams in (2, 8):
    rates = [60.0, 100.0, 120.0, 240.0, 120.0, 100.0, 60.0, 240.0][:nstreams]
    lens = [int(r * 6) + 37 * k for k, r in enumerate(rates)]
    # idle timeout long enough for a slow (sanitizer) build: short streams wait for their end
    d = dutil.Daemon(dict(CFG, idle_timeout_s=120))
    try:
        sub = d.subscriber()
        dutil.wait_subscribed(sub)
        push = d.pusher()
        recs = [recording(k, rates[k], lens[k]) for k in range(nstreams)]
        names = ["s%d_%d" % (nstreams, k) for k in range(nstreams)]
        for k in range(nstreams):
            push.send_string(dutil.stream_msg(names[k], MARKERS, rate=rates[k]))
        for i in range(max(lens)):
            for k in range(nstreams):
                if i < lens[k]:
                    push.send_string(dutil.frame_msg(names[k], i, recs[k][i][1], recs[k][i][0]))
        for k in range(nstreams):
            push.send_string(dutil.end_msg(names[k]))
        got = dutil.collect(sub, lambda out: sum(1 for t, b in out if t.startswith("event.") and
                                                 '"kind":"end"' in b) >= nstreams, timeout=300)
    finally:
        check(d.stop() == 0, "daemon stops cleanly (%d streams)" % nstreams)
    same = 0
    for k in range(nstreams):
        path = os.path.join(tmp, names[k] + ".csv")
        write_csv(path, recs[k])
        ref = offline(path, names[k], cfgpath)
        live = live_by_topic(got, names[k])
        topics_ok = all(live.get(t) == ref[t] for t in ref if not t.startswith("stream."))
        if not topics_ok:
            for t in ref:
                if not t.startswith("stream.") and live.get(t) != ref[t]:
                    lv = live.get(t, [])
                    diff = next((i for i in range(min(len(lv), len(ref[t]))) if lv[i] != ref[t][i]), None)
                    print("   %s: live %d msgs, offline %d, first difference at %s" % (t, len(lv), len(ref[t]), diff))
                    if diff is not None:
                        print("   live   ", lv[diff][:300])
                        print("   offline", ref[t][diff][:300])
                    break
        same += topics_ok
        st = json.loads(live["stream." + names[k]][0])
        check(st["rate"] == rates[k] and st["cutoff_hz"][MARKERS.index("M3")] == 3.0,
              "%s: rate %g and the per-marker override (M3 3 Hz) in its stream message" % (names[k], rates[k]))
    check(same == nstreams, "%d concurrent streams: every frame/settled/bands/event message equals "
          "mocap-clean's for the same input (%d of %d streams identical)" % (nstreams, same, nstreams))

# end vs idle timeout, mid-stream join, spectrum subscriptions; idle timeout 5 s: byidle must
# end by it, byend must not between its two runs of frames (the spectrum checks between them
# take well under a second, but not on every loaded machine)
d = dutil.Daemon(dict(CFG, idle_timeout_s=5.0))
try:
    sub = d.subscriber("event.", "settled.")
    dutil.wait_subscribed(sub)
    push = d.pusher()
    push.send_string(dutil.stream_msg("byend", MARKERS))
    push.send_string(dutil.stream_msg("byidle", MARKERS))
    for i in range(700):
        push.send_string(dutil.frame_msg("byend", i, dutil.signal_pos(i, len(MARKERS))))
        push.send_string(dutil.frame_msg("byidle", i, dutil.signal_pos(i, len(MARKERS))))
    # a subscriber joining now, mid-stream, gets stream.<s> (re-sent because it joined: the
    # stream started before it subscribed, so it is no replay of the start)
    def out_of(name):
        return next((s.get("frames_out", 0) for s in d.call({"cmd": "streams"})["streams"] if s["stream"] == name), 0)
    # a live frame is out, so the stream's own stream.byend (its start) went before late joined
    check(dutil.until(lambda: out_of("byend") > 0), "byend is publishing frames")
    late = d.subscriber("stream.byend")
    t0 = time.monotonic()
    g = dutil.collect(late, lambda out: len(out) >= 1, timeout=60)
    check(len(g) == 1 and g[0][0] == "stream.byend",
          "a subscriber joining mid-stream receives stream.byend (%.0f ms)" % (1e3 * (time.monotonic() - t0)))
    # spectrum: only the subscribed marker is computed, and only while subscribed
    st = d.call({"cmd": "streams"})
    spec0 = {s["stream"]: s["spectrum"] for s in st["streams"]}
    check(spec0.get("byend") == [], "no spectrum computed while nobody subscribes (%s)" % spec0.get("byend"))
    def spectra():
        return {s["stream"]: s["spectrum"] for s in d.call({"cmd": "streams"})["streams"]}
    ssub = d.subscriber("spectrum.byend.RightForeArm")
    # the daemon learns subscriptions from XPUB: wait for it to list the marker
    dutil.until(lambda: spectra().get("byend") == ["RightForeArm"])
    spec1 = spectra()
    # (byidle may have ended by its 1 s idle timeout already on a slow machine: then it computes none either)
    check(spec1.get("byend") == ["RightForeArm"] and spec1.get("byidle", []) == [],
          "subscribing to spectrum.byend.RightForeArm computes exactly that one (%s)" % spec1)
    psub = d.subscriber("spectrum.byend.RightHand")
    dutil.until(lambda: spectra().get("byend") == ["RightForeArm", "RightHand", "RightHandIndex1"])
    spec3 = spectra()
    check(spec3.get("byend") == ["RightForeArm", "RightHand", "RightHandIndex1"],
          "a prefix covers every marker it matches, as ZeroMQ delivers them (%s)" % spec3.get("byend"))
    psub.close()
    for i in range(700, 1300):
        push.send_string(dutil.frame_msg("byend", i, dutil.signal_pos(i, len(MARKERS))))
    rows = dutil.collect(ssub, lambda out: len(out) >= 5, timeout=60)
    check(len(rows) >= 5 and all(t == "spectrum.byend.RightForeArm" for t, b in rows) and
          len(json.loads(rows[0][1])["amp"]["x"]) == 241, "spectrum rows arrive for that marker (%d)" % len(rows))
    ssub.close()
    dutil.until(lambda: spectra().get("byend") == [])
    spec2 = spectra()
    check(spec2.get("byend") == [], "after unsubscribing it is no longer computed (%s)" % spec2.get("byend"))
    push.send_string(dutil.end_msg("byend"))
    got = dutil.collect(sub, lambda out: sum(1 for t, b in out if t.startswith("event.") and
                                             '"kind":"end"' in b) >= 2, timeout=60)
    ends = {t: json.loads(b) for t, b in got if '"kind":"end"' in b}
    check("event.byend" in ends and "event.byidle" in ends, "both streams ended (%s)" % sorted(ends))
    idle = [json.loads(b)["detail"] for t, b in got if t == "event.byidle" and '"kind":"idle_timeout"' in b]
    check(any("idle timeout" in x for x in idle), "byidle ended by the idle timeout with an event (%s)" % idle)
    n_end = sum(1 for t, b in got if t == "settled.byend")
    n_idle = sum(1 for t, b in got if t == "settled.byidle")
    check(n_end == 1300 and n_idle == 700, "both flushed their settled tier (%d/1300, %d/700)" % (n_end, n_idle))
    check(dutil.until(lambda: d.call({"cmd": "streams"})["streams"] == []), "no stream left open")
finally:
    check(d.stop() == 0, "daemon exits 0")

check.finish()
