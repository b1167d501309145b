#!/usr/bin/python3
"""Allocation failures inside the daemon: for each N, the N-th allocation of mocapd's main
thread after it receives the stream message of "victim" fails (LD_PRELOAD shim
tests/daemon/failalloc.c). Whatever fails (the stream registry, a marker name, the engine, a
frame), the daemon must not crash or leak into other streams: a second stream opened afterwards
publishes every frame, control answers, and SIGTERM exits 0.
Usage: test_failalloc.py LIBFAILALLOC [MAX_RUNS]"""
import json
import os
import sys
import time

import zmq

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

SHIM = sys.argv[1]
MAX_RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 400
C = pyutil.Checks("daemon-failalloc", quiet=True)
NF = 12
VICTIM = ["Hips", "RightHand", "LeftHand", "RWRA"]
AFTER = ["Neck", "LELB", "C7"]


def collect(sub, until, timeout):
    """Like dutil.collect, but a published message that is not [topic, JSON] is kept as
    ("<N parts>", first bytes) instead of raising."""
    out, t0 = [], time.time()
    while time.time() - t0 < timeout:
        if sub.poll(50):
            while True:
                try:
                    parts = sub.recv_multipart(zmq.NOBLOCK)
                except zmq.Again:
                    break
                if len(parts) == 2:
                    out.append((parts[0].decode(), parts[1].decode()))
                else:
                    out.append(("<%d parts>" % len(parts), repr([p[:60] for p in parts])))
            if until(out):
                break
    return out


def run(nth):
    """One daemon whose nth allocation after the victim's stream message fails; returns
    (stderr text, victim frames published)."""
    env = {"LD_PRELOAD": SHIM, "FAILALLOC_ARM": '"victim"', "FAILALLOC_DISARM": '"after"', "FAILALLOC_NTH": str(nth)}
    d = dutil.Daemon({"idle_timeout_s": 60}, env=env)
    rc = None
    try:
        sub = d.subscriber("event.", "frame.", "stream.")
        push = d.pusher()
        # stream.<s> is published at the start and again when a subscriber joins: once it
        # arrives, our subscription is in place (no sleep)
        push.send_string(dutil.stream_msg("probe", ["a"]))
        collect(sub, lambda o: any(t == "stream.probe" for t, _ in o), timeout=60)
        push.send_string(dutil.stream_msg("victim", VICTIM))
        for i in range(NF):
            push.send_string(dutil.frame_msg("victim", i, dutil.signal_pos(i, len(VICTIM))))
        push.send_string(dutil.end_msg("victim"))
        push.send_string(dutil.stream_msg("after", AFTER))
        for i in range(NF):
            push.send_string(dutil.frame_msg("after", i, dutil.signal_pos(i, len(AFTER))))
        push.send_string(dutil.end_msg("after"))
        out = collect(sub, lambda o: any(t == "event.after" and '"end"' in b for t, b in o),
                      timeout=60)
        broken = [b for t, b in out if t.startswith("<")]
        alive = d.proc.poll() is None
        after = [json.loads(b) for t, b in out if t == "frame.after"]
        victim = sum(1 for t, _ in out if t == "frame.victim")
        vev = [json.loads(b) for t, b in out if t == "event.victim"]
        if os.environ.get("FAILALLOC_ONLY"):
            print("\n".join(t + " " + b for t, b in out if t.startswith("event.") and "unknown" not in b))
        ok = alive and len(after) == NF and all(all(p is not None for p in f["pos"]) for f in after)
        st = d.call({"cmd": "status"}).get("ok") if alive else False
    finally:
        rc = d.stop(timeout=60)
    log = d.logtext()
    C(ok, "N=%d: daemon alive, the next stream publishes all %d frames" % (nth, NF),
      "alive %s, frames %d; log: %s" % (alive, len(after) if alive else -1, log[-400:]))
    C(st is True, "N=%d: control answers" % nth)
    # the victim either runs (all its frames, or all but a refused one) or a message of it is
    # refused with an event saying why, or its end event counts what could not be published
    why = [e.get("detail", "") for e in vev if e.get("kind") == "rejected" or
           "could not be published" in e.get("detail", "")]
    C(victim >= NF - 1 or why, "N=%d: the victim runs or is refused with an event" % nth,
      "frames %d, events %s" % (victim, json.dumps(vev)[:300]))
    C(not broken, "N=%d: every published message is [topic, JSON]" % nth, " ".join(broken)[:300])
    C(rc == 0, "N=%d: SIGTERM exits 0" % nth, "rc %s; log: %s" % (rc, log[-400:]))
    if nth and victim < NF:
        said = [ln for ln in log.splitlines() if ln.startswith(("failalloc", "<3>", "<4>"))]
        print("N=%d: victim published %d frames; rejected: %s; log: %s"
              % (nth, victim, "; ".join(sorted(set(why)))[:200], " | ".join(said)[:300]))
    return log, victim


log, _ = run(0)
total = int(log.split("failalloc: ")[-1].split()[0]) if "allocations after arming" in log else 0
C(total > 0, "the shim counts the daemon's allocations", log[-300:])
# every allocation up to MAX_RUNS, and beyond it an even sample up to the total;
# FAILALLOC_ONLY=N (by hand) runs one injection point
ns = list(range(1, min(total, MAX_RUNS) + 1))
if total > MAX_RUNS:
    ns += [MAX_RUNS + (total - MAX_RUNS) * k // 40 for k in range(1, 41)]
if os.environ.get("FAILALLOC_ONLY"):
    ns = [int(os.environ["FAILALLOC_ONLY"])]
hit = 0
for n in sorted(set(ns)):
    log, victim = run(n)
    hit += "failalloc: failed allocation %d " % n in log
print("allocations after the victim's stream message: %d; runs %d; failures injected %d"
      % (total, len(set(ns)), hit))
C(hit == len(set(ns)), "every run injected its failure", "%d of %d" % (hit, len(set(ns))))
C.finish()
