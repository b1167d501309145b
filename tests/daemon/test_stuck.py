#!/usr/bin/python3
"""tests/daemon/test_stuck.py — subscribers that stop reading (issue 17 point 4, the counting;
the load itself is bench/overload). mocapd runs with limits.publish_hwm 2000. Three stuck
subscribers (separate processes, so `stats.subscribers.peers` names each by its pid) subscribe
to every topic but spectra and never read (receive queue of 1 message, small socket buffer); this process is
the normal subscriber (the same topics, unlimited queue) and the feeder: 2 streams x 40 markers x
4000 frames pushed in blocks of 50 (the next block once the normal subscriber has the last
one's live frames: the point here is the counting, not the load), then their end messages. Checks, waiting
on messages only:
- the normal subscriber misses nothing: every seq of both tiers of both streams, contiguous,
  and no gap in any topic's n counter; the daemon took every frame (frames_in, rejected 0);
- stats lists the 3 stuck peers, each stalled (by pid), the normal one not stalled at the end
  (on a loaded machine it may have been slow for a second: listed, with a stall in its past);
- then the stuck ones read what they have until a stats message newer than the go: each got
  fewer frame/settled/bands messages than the normal one (some were dropped) and the messages it
  lacks are at most its missed_max (the upper bound holds).
Usage: test_stuck.py  (or test_stuck.py --stuck ENDPOINT: one stuck subscriber)"""
import json
import os
import subprocess
import sys
import time

import zmq

TOPICS = ("frame.", "settled.", "bands.", "event.", "stream.", "stats")

if len(sys.argv) == 3 and sys.argv[1] == "--stuck":
    # a stuck subscriber: connect, say so, read nothing until a line on stdin, then read until a
    # stats message with n >= that line's number; print {topic: count} of what it got
    ctx = zmq.Context()
    s = ctx.socket(zmq.SUB)
    s.setsockopt(zmq.RCVHWM, 1)
    s.setsockopt(zmq.RCVBUF, 4096)
    s.connect(sys.argv[2])
    for t in TOPICS:
        s.setsockopt_string(zmq.SUBSCRIBE, t)
    print("connected", flush=True)
    want = int(sys.stdin.readline())
    got = {}
    while True:
        topic, body = s.recv_multipart()
        t = topic.decode()
        got[t] = got.get(t, 0) + 1
        if t == "stats" and json.loads(body)["n"] >= want:
            break
    print(json.dumps(got), flush=True)
    sys.stdin.readline()  # stay connected (the daemon's counts of this peer) until told
    sys.exit(0)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from dutil import Daemon, end_msg, frame_msg, signal_pos, stream_msg  # noqa: E402
from pyutil import Checks  # noqa: E402

C = Checks("daemon-stuck")
HWM = 2000
NM, NF, STREAMS = 40, 4000, ("a", "b")
d = Daemon(config={"idle_timeout_s": 60, "limits": {"publish_hwm": HWM}})
stuck = []
try:
    normal = d.subscriber(*TOPICS)
    for _ in range(3):
        p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--stuck", d.publish],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        stuck.append(p)
        p.stdout.readline()  # "connected"
    got = {}     # topic -> count, the normal subscriber
    last_n = {}  # topic -> last n
    n_gaps = 0
    seqs = {}    # topic -> list of seq (frame./settled.)
    stats = []

    def take(topic, body):
        global n_gaps
        m = json.loads(body)
        got[topic] = got.get(topic, 0) + 1
        n = m.get("n")
        if isinstance(n, int):
            if topic in last_n and n != last_n[topic] + 1 and not topic.startswith("stream."):
                n_gaps += 1
            last_n[topic] = n
        if topic.startswith(("frame.", "settled.")):
            seqs.setdefault(topic, []).append(m["seq"])
        if topic == "stats":
            stats.append(m)
        return m

    def wait(pred, what, limit=120):
        """Read the normal subscriber until pred(topic, msg) (a message ends it; the limit only
        stops a broken run)."""
        t0 = time.time()
        while time.time() - t0 < limit:
            if normal.poll(500):
                while True:
                    try:
                        topic, body = normal.recv_multipart(zmq.NOBLOCK)
                    except zmq.Again:
                        break
                    t = topic.decode()
                    m = take(t, body)
                    if pred(t, m):
                        return m
        C(False, "waited for " + what, "last seq %r" % {t: q[-1] for t, q in seqs.items()})
        raise SystemExit(C.finish())

    # every subscriber counted by the daemon (3 stuck + this one)
    wait(lambda t, m: t == "stats" and m["subscribers"]["connected"] == 4, "4 connected subscribers")
    push = d.pusher()
    for s in STREAMS:
        push.send_string(stream_msg(s, ["m%d" % i for i in range(NM)]))
    for k in range(NF):
        for j, s in enumerate(STREAMS):
            push.send_string(frame_msg(s, k, signal_pos(k, NM, j)))
        if k % 50 == 49:  # in blocks: this subscriber is never the slow one (the test's point
            # is the counting, not the load: bench/overload); the live tier may hold a few
            # frames (spike stage), so the block before this one
            wait(lambda t, m: t == "frame.b" and m["seq"] >= k - 50, "frame %d" % (k - 50))
    # ingest lost nothing: the daemon took every frame (before the ends, which close the streams)
    taken = {}
    while any(taken.get(s) != NF for s in STREAMS):
        rep = d.call({"cmd": "streams"})
        taken = {x["stream"]: x["frames_in"] for x in rep["streams"]}
        rejected = sum(x["rejected"] for x in rep["streams"])
        if any(taken.get(s) != NF for s in STREAMS):
            wait(lambda t, m: t == "stats", "a stats message")
    C(rejected == 0, "the daemon took every frame of both streams (frames_in %d, rejected 0)" % NF)
    for s in STREAMS:
        push.send_string(end_msg(s))
    ended = set()

    def both_ended(t, m):
        if t.startswith("event.") and m.get("kind") == "end":
            ended.add(m["stream"])
        return len(ended) == len(STREAMS)
    wait(both_ended, "the end events of both streams")
    # the stats after the end: every stuck peer stalled, named by pid
    pids = ["ipc pid %d" % p.pid for p in stuck]

    def settled_stats(t, m):  # the 3 stuck ones stalled, and this one (which reads) not
        if t != "stats" or m["subscribers"]["stalled"] < 3:
            return False
        ps = {p["peer"]: p["stalled"] for p in m["subscribers"]["peers"]}
        return all(ps.get(k) for k in pids) and not any(v for k, v in ps.items() if k not in pids)
    st = wait(settled_stats, "a stats message with the 3 stuck peers stalled and no other")
    sb = st["subscribers"]
    import jsonschema
    sch = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                      "proto", "schema", "stats.json")))
    try:
        jsonschema.validate(st, sch)
        C(True, "the stats message with subscribers matches proto/schema/stats.json")
    except jsonschema.ValidationError as e:
        C(False, "the stats message with subscribers matches proto/schema/stats.json", e.message)
    peers = {p["peer"]: p for p in sb["peers"]}
    pids = ["ipc pid %d" % p.pid for p in stuck]
    # this process may itself have been slow for a second on a loaded machine (ASan, a shared
    # CI box): then it is listed too, with a stall in its past, but it has read everything, so
    # it is not stalled now; the 3 stuck ones are, and nothing else is listed
    others = [k for k in peers if k not in pids]
    C(all(k in peers and peers[k]["stalled"] for k in pids) and len(others) <= 1 and
      not any(peers[k]["stalled"] for k in others),
      "stats.subscribers lists the 3 stuck subscribers, stalled (by pid); the normal one, if at "
      "all, not stalled now", "%r vs %r" % (sorted(peers), sorted(pids)))
    C(sb["stalled"] == 3 and 3 <= sb["ever_stalled"] <= 4 and sb["hwm"] == HWM,
      "stats.subscribers: stalled 3, ever_stalled 3 (4 if the normal one was slow once), hwm %d" % HWM,
      json.dumps(sb)[:300])

    # the normal subscriber: every seq, every n
    for s in STREAMS:
        for tier in ("frame.", "settled."):
            q = seqs.get(tier + s, [])
            C(len(q) > 0 and q == list(range(q[0], q[0] + len(q))) and q[-1] >= NF - 3,
              "normal subscriber: %s%s seq contiguous, %d messages up to %r" %
              (tier, s, len(q), q[-1:]))
    C(n_gaps == 0, "normal subscriber: no gap in any topic's n counter", "%d gaps" % n_gaps)
    # the stuck ones read what they have, up to a stats message newer than now
    go = st["n"] + 2
    for p in stuck:
        p.stdin.write("%d\n" % go)
        p.stdin.flush()
    res = [json.loads(p.stdout.readline()) for p in stuck]
    # the stats that followed the go (the interval in which they moved again is counted)
    last = wait(lambda t, m: t == "stats" and m["n"] >= go + 1, "stats after the go")
    peers = {p["peer"]: p for p in last["subscribers"]["peers"]}
    for p, r in zip(stuck, res):
        lack = sum(got[t] - r.get(t, 0) for t in got if t.startswith(("frame.", "settled.", "bands.")))
        mm = peers.get("ipc pid %d" % p.pid, {}).get("missed_max", -1)
        C(0 < lack <= mm, "stuck pid %d: lacks %d messages (dropped), at most its missed_max %d"
          % (p.pid, lack, mm))
    for p in stuck:
        p.stdin.close()
        C(p.wait(60) == 0, "stuck subscriber pid %d exits 0" % p.pid)
finally:
    for p in stuck:
        if p.poll() is None:
            p.kill()
            p.wait()
    d.stop()
sys.exit(C.finish())
