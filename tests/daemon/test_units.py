#!/usr/bin/python3
"""A value finite in the stream's unit but out of range once scaled to mm (1e306 m) is refused
with a "rejected" event naming the entry, counted, and the marker's output goes on: before, the
daemon multiplied after its finiteness check, the filter state became NaN and that marker
published null for the rest of the stream, without an event."""
import json
import os
import sys

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

C = pyutil.Checks("daemon-units")
NF, BAD_SEQ = 240, 120


def pos(i):
    return [[1.0 + 0.01 * (i % 7), 0.5, 0.25], [0.2, 1.1, 0.3 + 0.001 * i]]


d = dutil.Daemon({"idle_timeout_s": 60})
try:
    sub = d.subscriber()
    push = d.pusher()
    m = json.loads(dutil.stream_msg("met", ["RWRA", "LWRA"]))
    m["units"] = "m"
    push.send_string(json.dumps(m))
    # the stream message reaches us on start or when our subscription joins: no sleep
    dutil.collect(sub, lambda out: any(t == "stream.met" for t, _ in out), timeout=60)
    for i in range(NF):
        p = pos(i)
        if i == BAD_SEQ:
            p[0][1] = 1e306          # 1e309 mm: overflows
        if i == BAD_SEQ + 1:
            p[1][2] = -2e9           # -2e12 mm: past the bound
        push.send_string(dutil.frame_msg("met", i, p))
    push.send_string(dutil.end_msg("met"))
    out = dutil.collect(sub, lambda o: any(t == "event.met" and '"end"' in b for t, b in o),
                        timeout=60)
    ev = [json.loads(b) for t, b in out if t == "event.met"]
    rej = [e for e in ev if e.get("kind") == "rejected"]
    C(len(rej) == 2, "two rejected events", str(len(rej)))
    C(any("pos[0][1]" in e.get("detail", "") and "outside" in e.get("detail", "") for e in rej),
      "1e306 m refused naming pos[0][1]", json.dumps(rej)[:300])
    C(any("pos[1][2]" in e.get("detail", "") for e in rej), "-2e9 m refused naming pos[1][2]")
    live = [json.loads(b) for t, b in out if t == "frame.met"]
    settled = [json.loads(b) for t, b in out if t == "settled.met"]
    # the two refused frames are a seq gap, filled by interpolation (flagged) like any other
    C(len(live) == NF, "every instant published live", str(len(live)))
    C(len(settled) == NF, "every instant published settled", str(len(settled)))
    filled = sorted(f["seq"] for f in live if any(f.get("filled") or []))
    C(filled == [BAD_SEQ, BAD_SEQ + 1], "exactly the refused instants are gap-filled", str(filled))
    C(all(f["pos"][0] is not None and f["pos"][1] is not None for f in live),
      "no marker goes null after the refused frames")
    C(all(abs(f["pos"][0][0] - 1030) < 40 for f in live[-20:]),
      "positions still in mm range at the end", str(live[-1]["pos"][0]))
    st = d.call({"cmd": "status"})
    C(st.get("ok") is True, "daemon answers status after the bad frames")
finally:
    rc = d.stop()
C(rc == 0, "daemon exits 0", str(rc))
C.finish()
