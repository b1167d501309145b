#!/usr/bin/python3
"""Where a stream runs does not change what it publishes. A stream starts on mocapd's I/O thread
(`worker` -1 in the streams reply); a burst of input that outruns that thread moves it to a
worker thread, and once its input is back at real time for a second it returns. The same 100-
marker recording is fed twice, to two daemons: paced at ~1 kHz (never a backlog: the stream stays
on the I/O thread, unless the machine stalls it) and as a burst of 3000 frames followed by 3 s paced at 120 Hz
(moved out and back: both moves are checked in the log and the streams reply). Every frame,
settled, bands and event message of the two runs must be byte-identical, and the `n` counters
must run 1, 2, 3, ... per topic (nothing lost or duplicated across the moves). Tolerance: none.
"""
import json
import math
import os
import sys
import time

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks("daemon-placement")
M = 100
BURST = 3000
PACED = 360  # 3 s at 120 Hz
MARKERS = ["m%d" % i for i in range(M)]


def frames():
    out = []
    for seq in range(BURST + PACED):
        t = seq / 120.0
        pos = [[100.0 * m + 30 * math.sin(0.5 * t + m) + 0.3 * math.sin(2 * math.pi * 7 * t + m),
                50 * math.cos(1.3 * t * (1 + 0.01 * m)), 0.05 * math.sin(2 * math.pi * 21 * t + m)]
               for m in range(M)]
        out.append(dutil.frame_msg("p1", seq, pos, t).encode())
    return out


def worker_of(d):
    st = d.call({"cmd": "streams"})
    return next((s["worker"] for s in st["streams"] if s["stream"] == "p1"), None)


threads = []  # the daemon's thread names, both runs


def thread_names(pid):
    out = []
    for t in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/comm" % (pid, t)) as f:
                out.append(f.read().strip())
        except OSError:
            pass
    return out


def run(msgs, burst):
    """Feed msgs to a fresh daemon; returns (messages received, log, worker after the burst,
    worker at the end)."""
    d = dutil.Daemon()
    try:
        sub = d.subscriber("frame.p1", "settled.p1", "bands.p1", "event.p1")
        dutil.wait_subscribed(sub)
        push = d.pusher()
        push.send_string(dutil.stream_msg("p1", MARKERS))
        dutil.until(lambda: worker_of(d) is not None)  # the daemon has the stream
        w_start = worker_of(d)
        got = []
        w_burst = None
        if burst:
            for m in msgs[:BURST]:
                push.send(m)
            got += dutil.collect(sub, lambda o: sum(t == "frame.p1" for t, _ in o) >= BURST - 2,
                                 timeout=60)
            w_burst = worker_of(d)
            for m in msgs[BURST:]:  # pacing, not a wait: input at (at most) real time again
                push.send(m)
                time.sleep(1 / 120.0)
            dutil.until(lambda: worker_of(d) == -1, step=0.1)
        else:
            for m in msgs:  # pacing at ~1 kHz (the outcome is only printed for this run)
                push.send(m)
                time.sleep(0.001)
        w_end = worker_of(d)
        threads.extend(thread_names(d.proc.pid))
        push.send_string(dutil.end_msg("p1"))
        got += dutil.collect(sub, lambda o: any(t == "event.p1" and '"kind":"end"' in b for t, b in o),
                             timeout=60)
        push.close()
        sub.close()
        return got, d.logtext(), w_start, w_burst, w_end
    finally:
        d.stop()


def counters_ok(msgs):
    n = {}
    for t, b in msgs:
        k = json.loads(b)["n"]
        if k != n.get(t, 0) + 1:
            return "%s: n %d after %d" % (t, k, n.get(t, 0))
        n[t] = k
    return ""


def main():
    msgs = frames()
    ref, ref_log, ref_w0, _, ref_w1 = run(msgs, burst=False)
    got, log, w0, wb, w1 = run(msgs, burst=True)
    check(ref_w0 == -1 and w0 == -1, "a new stream runs on the I/O thread (worker %s, %s)" % (ref_w0, w0))
    # (informative: a loaded machine may stall the daemon long enough for a backlog; the
    # comparison below holds either way)
    print("reference run: %s, worker %s at the end" % (
        "moved by a backlog" if "moved to worker" in ref_log else "never moved", ref_w1))
    check("moved to worker" in log and wb is not None and wb >= 0,
          "a burst of %d frames moves it to a worker thread (worker %s)" % (BURST, wb))
    check("back on the I/O thread" in log and w1 == -1,
          "paced at 120 Hz again it comes back (worker %s at the end)" % w1)
    n_frames = sum(t == "frame.p1" for t, _ in got)
    check("mocapd-w0" in threads and "mocapd-w1" in threads,
          "the worker threads are named mocapd-w0, mocapd-w1 (top -H, perf)", " ".join(sorted(set(threads))))
    check(n_frames == BURST + PACED, "every input completed a frame message (%d of %d)"
          % (n_frames, BURST + PACED))
    bad = counters_ok(got)
    check(not bad, "n counters run 1, 2, 3, ... per topic", bad)
    first = next((i for i, (a, b) in enumerate(zip(got, ref)) if a != b), None)
    check(len(got) == len(ref) and first is None,
          "%d messages byte-identical to the run that never moved (%d)" % (len(got), len(ref)),
          "" if first is None else "message %d: %s vs %s" % (first, got[first][1][:160], ref[first][1][:160]))
    check.finish()


if __name__ == "__main__":
    main()
