#!/usr/bin/python3
"""Big frames parsed on the worker thread (daemon/server_raw.h) give what the I/O thread gives.
Two streams of 300 markers (a big stream: on a worker from its open) get the same frames: "c"
compact (about 10 kB a message: parsed on the I/O thread) and "p" each padded with 20 KiB of
whitespace (16 KiB or more: handed to the worker unparsed, which parses it there). Among 700
frames, the same bad ones in both: a repeated seq, a seq going back, 299 markers, a string among
the numbers, a value that overflows in mm (units "m"), an unknown key (the fast scan declines it,
the full decoder takes it), null markers, and a truncated message. Checks: every frame, settled
and bands message of "p" is byte-identical to that of "c" but for the stream's name; the
rejected events say the same (the truncated one: a JSON error in both, its position differs);
frames_in and rejected agree; the n counters run without a gap. Tolerance: none.
"""
import json
import math
import os
import sys

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks("daemon-bigframes")
M = 300
N = 700
PAD = 20 * 1024
MARKERS = ["m%d" % i for i in range(M)]


def pos_text(seq, nm=M, bad=None):
    t = seq / 120.0
    out = []
    for m in range(nm):
        if m == 7 and seq % 50 == 3:
            out.append("null")
            continue
        v = [0.1 * m + 0.03 * math.sin(0.5 * t + m) + 0.0004 * math.sin(2 * math.pi * 7 * t + m),
             0.05 * math.cos(1.3 * t), 0.00005 * math.sin(2 * math.pi * 21 * t + m)]
        out.append("[%.5f,%.5f,%.6f]" % tuple(v))
    if bad == "string":
        out[5] = '[1,"2",3]'
    if bad == "overflow":
        out[9] = "[1e306,0,0]"
    return "[" + ",".join(out) + "]"


def frame(name, seq, pad, **kw):
    extra = kw.get("extra", "")
    body = '{"type":"frame","v":1,"stream":"%s","seq":%d,"t":%.6f%s,"pos":%s' % (
        name, seq, seq / 120.0, extra, pos_text(seq, kw.get("nm", M), kw.get("bad")))
    tail = " " * PAD + "}" if pad else "}"
    msg = body + tail
    if kw.get("truncate"):
        msg = msg[:len(body) - 40] if not pad else body[:len(body) - 40] + " " * PAD
    return msg.encode()


def plan():
    """(seq, kind) in sending order: the same for both streams."""
    # after the good frame of seq k, a bad one: (its seq, what is wrong with it)
    bad_after = {100: (100, "repeat"), 200: (150, "back"), 250: (251, "markers"),
                 300: (301, "string"), 350: (351, "overflow"), 400: (401, "truncate")}
    out = []
    for seq in range(N):
        out.append((seq, None))
        if seq in bad_after:
            out.append(bad_after[seq])
    return out


def message(name, seq, kind, pad):
    if kind == "markers":
        return frame(name, seq, pad, nm=M - 1)
    if kind in ("string", "overflow"):
        return frame(name, seq, pad, bad=kind)
    if kind == "truncate":
        return frame(name, seq, pad, truncate=True)
    if seq % 100 == 60:  # an unknown key: the fast scan declines it, the full decoder takes it
        return frame(name, seq, pad, extra=',"note":"x"')
    return frame(name, seq, pad)


def main():
    d = dutil.Daemon({"idle_timeout_s": 600})
    try:
        sub = d.subscriber("frame.", "settled.", "bands.", "event.", "stream.")
        dutil.wait_subscribed(sub)
        push = d.pusher()
        for s in ("c", "p"):
            push.send_string(json.dumps({"type": "stream", "v": 1, "stream": s, "rate": 120.0,
                                         "units": "m", "markers": MARKERS}))
        sizes = {"c": [], "p": []}
        for seq, kind in plan():
            for s, pad in (("c", False), ("p", True)):
                m = message(s, seq, kind, pad)
                sizes[s].append(len(m))
                push.send(m)
        check(max(sizes["c"]) < 16384 <= min(sizes["p"]),
              "compact frames under 16 KiB (the I/O thread parses them), padded ones 16 KiB or more "
              "(the worker does): %d..%d vs %d..%d bytes" % (min(sizes["c"]), max(sizes["c"]),
                                                            min(sizes["p"]), max(sizes["p"])))
        st = dutil.until(lambda: (lambda r: r if all(x["frames_in"] >= N for x in r) and len(r) == 2
                                  else None)(d.call({"cmd": "streams"})["streams"]))
        check(st is not None, "both streams took their frames")
        by = {x["stream"]: x for x in st or []}
        check(by.get("c", {}).get("worker", -1) >= 0 and by.get("p", {}).get("worker", -1) >= 0,
              "both big streams run on a worker thread",
              str({k: v.get("worker") for k, v in by.items()}))
        check(by.get("c", {}).get("frames_in") == N == by.get("p", {}).get("frames_in") and
              by["c"]["rejected"] == by["p"]["rejected"] == 6,
              "frames_in %d and rejected 6 in both" % N,
              str({k: (v.get("frames_in"), v.get("rejected")) for k, v in by.items()}))
        for s in ("c", "p"):
            push.send_string(dutil.end_msg(s))
        ends = set()
        seen = [0]

        def done(out):  # every message once, however many arrive between two calls
            for t, b in out[seen[0]:]:
                if t.startswith("event.") and '"kind":"end"' in b:
                    ends.add(t)
            seen[0] = len(out)
            return len(ends) == 2
        got = dutil.collect(sub, done)
        check(len(ends) == 2, "both streams ended")
        per = {"c": [], "p": []}
        for t, b in got:
            parts = t.split(".")
            if parts[0] in ("frame", "settled", "bands") and parts[1] in per:
                per[parts[1]].append((parts[0], b))
        norm = [(k, b.replace('"stream":"c"', '"stream":"p"')) for k, b in per["c"]]
        check(len(per["p"]) > 3 * N // 2 and norm == per["p"],
              "frame, settled and bands of the padded stream byte-identical to the compact one's "
              "(%d and %d messages)" % (len(per["c"]), len(per["p"])),
              next(("first difference at %d: %s | %s" % (i, a[1][:120], b[1][:120])
                    for i, (a, b) in enumerate(zip(norm, per["p"])) if a != b), ""))
        for kind in ("frame", "settled", "bands"):
            for s in ("c", "p"):
                ns = [json.loads(b)["n"] for k, b in per[s] if k == kind]
                check(ns == list(range(1, len(ns) + 1)) and ns, "%s.%s: n runs 1..%d" %
                      (kind, s, len(ns)))
        rej = {s: [json.loads(b)["detail"] for t, b in got
                   if t == "event." + s and '"kind":"rejected"' in b] for s in ("c", "p")}
        check(len(rej["c"]) == 6 and len(rej["p"]) == 6, "6 frames rejected in each stream",
              json.dumps(rej)[:600])
        check(rej["c"] == rej["p"] and any("invalid JSON" in x for x in rej["p"]),
              "the same words for each rejection, the truncated message's JSON error included",
              json.dumps(rej)[:800])
        for want in ("seq: 100 is not after the previous frame's 100",
                     "seq: 150 is not after the previous frame's 200"):
            check(want in rej["p"], "said: %s" % want)
        fin = d.call({"cmd": "status"})
        check(fin.get("ok"), "the daemon is well after all that")
    finally:
        rc = d.stop()
    check(rc == 0, "mocapd exits 0 on SIGTERM (rc %s)" % rc)
    return check.finish()


if __name__ == "__main__":
    sys.exit(main())
