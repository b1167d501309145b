#!/usr/bin/python3
"""mocap-sub against the real mocapd.
- missed-message report: two recorders of frame.m whose output pipes are not read during a burst
  of 150000 frames (so they cannot keep up; the daemon is told to queue 100000 per subscriber,
  limits.publish_hwm, its default: a burst of 150000 overflows it only for a reader whose own
  queue is bounded): the default (unlimited receive queue) misses nothing
  and gets all 150100 live frames; --hwm 100 misses some, and its report line
  "mocap-sub: frame.m: M of N messages missed" has N = 150100 and M = N - lines received exactly;
- SIGINT while recording to -o FILE: exit 0, the file ends with a complete line, every line parses;
- --count N stops after N messages; --duration S stops after S s (lower bound only);
- --human prints one short line per message (frame: seq, t, a marker's position in mm, speed).
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import zmq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, exe, ndjson_lines, synth, topic_of, until, wait_for_line  # noqa: E402

C = Checks("live-sub")
BURST, TAIL = 150000, 100


def frame(seq):
    return ('{"v":1,"type":"frame","stream":"m","seq":%d,"pos":[[%d.5,2,3]]}' % (seq, seq % 1000)).encode()


def missed(d):
    # --duration: a safety net so a recorder that missed the end event never outlives the test
    # frame.m first, stream.m second: a recorder's subscriptions reach the daemon in that order,
    # and the daemon publishes stream.m when the stream starts and again to each subscriber
    # that joins, so a recorder that has printed stream.m is subscribed to frame.m too
    cmd = [exe("mocap-sub"), "--endpoint", d.publish, "--ndjson", "--until-end", "--duration", "250",
           "--topic", "frame.m", "--topic", "stream.m"]
    subs = {"default": subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE),
            "hwm100": subprocess.Popen(cmd + ["--hwm", "100"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)}
    ctx = zmq.Context()
    push = ctx.socket(zmq.PUSH)
    push.setsockopt(zmq.LINGER, 5000)
    push.connect(d.ingest)
    push.send(b'{"v":1,"type":"stream","stream":"m","rate":120,"markers":["M1"]}')
    head = {}
    for k, p in subs.items():  # wait for each recorder's subscription: no sleep
        head[k] = b""
        while b'"topic":"stream.m"' not in head[k]:
            ln = p.stdout.readline()
            if not ln:
                break
            head[k] += ln
    for i in range(BURST):
        push.send(frame(i))
    deadline = time.time() + 120
    while time.time() < deadline:  # all of the burst published (2-frame lag)
        s = d.ctl_json("streams")
        if s and s["streams"] and s["streams"][0]["frames_out"] >= BURST - 2:
            break
        time.sleep(0.1)
    res = {}
    last = {}

    def drain(k, p):
        chunks = []
        while True:
            b = p.stdout.read1(1 << 16)
            if not b:
                break
            chunks.append(b)
            last[k] = time.time()
        p.wait(60)
        res[k] = (head[k] + b"".join(chunks), p.stderr.read())

    ths = [threading.Thread(target=drain, args=kv) for kv in subs.items()]
    for t in ths:
        t.start()
    # Send the tail only once both recorders have caught up: otherwise the daemon's queue for
    # the small-HWM one may still be full and drop the tail and the end event. Caught up: no
    # output for 1 s, and a stats message made after that shows no connection with bytes
    # queued in the kernel (a recorder descheduled for a second on a loaded machine still has
    # them). The bound only stops a hung run.
    st = ctx.socket(zmq.SUB)
    st.setsockopt(zmq.RCVHWM, 0)
    st.connect(d.publish)
    st.setsockopt_string(zmq.SUBSCRIBE, "stats")

    def nothing_queued():
        """Drop the stats already queued, then read two more (the second made after this call
        began); true if it lists no peer with queued bytes."""
        while st.poll(0):
            st.recv_multipart()
        seen = 0
        deadline = time.time() + 60
        while time.time() < deadline:
            if st.poll(500):
                m = json.loads(st.recv_multipart()[1])
                seen += 1
                if seen == 2:
                    peers = m.get("subscribers", {}).get("peers", [])
                    return all(p.get("queued_bytes", 0) == 0 for p in peers)
        return False
    deadline = time.time() + 240
    while time.time() < deadline:
        if len(last) == 2 and time.time() - max(last.values()) > 1.0 and nothing_queued() \
                and time.time() - max(last.values()) > 1.0:
            break
        time.sleep(0.1)
    st.close(0)
    for i in range(BURST, BURST + TAIL):
        push.send(frame(i))
    push.send(b'{"v":1,"type":"end","stream":"m"}')
    for t in ths:
        t.join(300)
    if len(res) != 2:
        for p in subs.values():
            p.kill()
        C.check(False, "both recorders ended after the tail", "only %s" % sorted(res))
        return
    push.close()
    ctx.term()
    total = BURST + TAIL
    frames = lambda out: [ln for ln in out.split(b"\n") if b'"topic":"frame.m"' in ln]
    out, err = res["default"]
    got = len(frames(out))
    C.check(subs["default"].returncode == 0 and got == total and err == b"",
            "unlimited queue, slow reader: all %d live frames, nothing reported missed" % got,
            err.decode()[:200])
    out, err = res["hwm100"]
    got = len(frames(out))
    ns = [json.loads(ln)["msg"]["n"] for ln in frames(out)]
    lines = err.decode().splitlines()
    want = "mocap-sub: frame.m: %d of %d messages missed" % (total - got, total)
    ranges = [ln.split("frames ")[1].split(" missing")[0].split("..") for ln in lines[:-1]
              if ln.startswith("mocap-sub: frame.m: frames ")]
    C.check(subs["hwm100"].returncode == 0 and 0 < got < total and lines[-1:] == [want] and
            len(ranges) == len(lines) - 1 and
            sum(int(q) - int(p) + 1 for p, q in ranges) == total - got,
            "--hwm 100, slow reader: report %r, after the missing seq ranges (as many frames)" % want,
            "stderr %r, %d received" % (err.decode()[:300], got))
    C.check(ns == sorted(ns) and ns[0] == 1 and ns[-1] == total, "received n increasing, 1 .. %d" % total)


def sigint(d):
    rec = synth(d.path("s.csv"), "--duration", "6", "--markers", "4")
    out = d.path("sig.ndjson")
    sub = d.sub(out, "--ndjson")
    C.check(wait_for_line(out, '"topic":"stats"'), "SIGINT: recorder subscribed")
    feed = d.feed(rec, "--stream", "s", wait=False)

    def lines_so_far():
        with open(out, "rb") as f:
            return f.read().count(b"\n")
    # interrupted once it recorded more than 100 lines (an event, not 1.5 s of recording)
    until(lambda: lines_so_far() > 100)
    sub.send_signal(signal.SIGINT)
    sub.wait(60)
    feed.terminate()
    feed.wait(60)
    with open(out, "rb") as f:
        data = f.read()
    ok = True
    try:
        for ln in data.split(b"\n")[:-1]:
            json.loads(ln)
    except ValueError:
        ok = False
    C.check(sub.returncode == 0 and sub.stderr.read() == b"", "SIGINT: exit 0, nothing on stderr")
    C.check(data.endswith(b"\n") and ok and data.count(b"\n") > 100,
            "SIGINT: file ends with a complete line, %d lines all parse" % data.count(b"\n"))


def small(d):
    rec = synth(d.path("h.csv"), "--duration", "3", "--markers", "3")
    outc, outh = d.path("count.ndjson"), d.path("human.txt")
    pc = d.sub(outc, "--ndjson", "--count", "5", "--topic", "frame.h")
    ph = d.sub(outh, "--human", "--count", "4", "--topic", "frame.h")
    # a looping paced feed: each recorder counts the frames that come once it is subscribed,
    # however long subscribing takes (no sleep), then the feed is stopped (SIGTERM: exit 0)
    f = d.feed(rec, "--loop", wait=False)
    pc.wait(60)
    ph.wait(60)
    f.terminate()
    f.wait(60)
    lines = ndjson_lines(outc)
    C.check(f.returncode == 0 and pc.returncode == 0 and len(lines) == 5 and
            all(topic_of(ln) == "frame.h" for ln in lines), "--count 5: 5 frame.h lines, exit 0")
    with open(outh) as fh:
        human = fh.read().splitlines()
    C.check(ph.returncode == 0 and len(human) == 4 and all(
        x.startswith("frame.h  seq ") and " mm  speed " in x and x.endswith("(+2 markers)") for x in human),
        "--human: 4 lines 'frame.h  seq N  t T  Hips x y z mm  speed S mm/s'", human[0] if human else "")
    t0 = time.monotonic()
    r = subprocess.run([exe("mocap-sub"), "--endpoint", d.publish, "--ndjson", "--duration", "0.5",
                        "--topic", "nothing."], capture_output=True, timeout=60)
    el = time.monotonic() - t0
    C.check(r.returncode == 0 and r.stdout == b"" and el >= 0.5, "--duration 0.5: exit 0 after %.2f s" % el)


# this test is about mocap-sub's queue: the daemon's is the default's, stated here
d = Daemon({"limits": {"publish_hwm": 100000}})
try:
    missed(d)
    sigint(d)
    small(d)
finally:
    d.stop()
C.done()
