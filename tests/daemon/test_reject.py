#!/usr/bin/python3
"""Every rejection reason of the ingest contract, against the real daemon: each bad message gives
an event (kind "rejected", reason naming the field) on event.<stream> (event._ when no stream can
be named), is counted, and a clean stream fed in parallel publishes byte-for-byte what it
publishes in a run without any bad input."""
import json
import os
import sys

import dutil

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks(quiet=True)


CFG = {"limits": {"max_message_bytes": 20000, "max_streams": 3, "max_markers": 10,
                  "max_marker_rate": 2000},
       "idle_timeout_s": 30}
GOOD = ["Hips", "Spine1", "RightHand", "RWRA"]
BAD = ["Hips", "Neck", "LeftHand", "LELB"]
NF = 700


def bad_inputs():
    """(message, topic the rejection must appear on, substring of the reason)"""
    big = json.dumps({"type": "frame", "v": 1, "stream": "bad", "seq": 999999,
                      "pos": [[1, 2, 3]] * 4, "pad": "x" * 21000})
    return [
        # first, while only good and bad are open (8 markers at 120 Hz = 960): one more marker
        # at 1500 Hz is beyond 2000
        (dutil.stream_msg("fast", ["a"], rate=1500), "event.fast", "limit is 2000 (limits.max_marker_rate)"),
        ("garbage{", "event._", "invalid JSON at 1:7"),
        # a broken stream message is still routed by its "stream" key, not by the value
        # "stream" of its "type" that comes first
        ('{"type":"stream","v":1,"stream":"bad","rate":120,"markers":[', "event.bad", "expected near end of file"),
        ('{"type":"frame","v":1,"stream":"bad","seq":"x","pos":[]}', "event.bad", "seq: expected a non-negative integer"),
        (dutil.frame_msg("ghost", 0, [[1, 2, 3]]), "event.ghost", "unknown stream"),
        (dutil.frame_msg("bad", 100000, [[1, 2, 3]] * 3), "event.bad", "pos: 3 entries"),
        (dutil.frame_msg("bad", 5, [[1, 2, 3]] * 4), "event.bad", "seq: 5 is not after"),
        ('{"type":"frame","v":1,"stream":"bad","seq":200000,"pos":[[NaN,1,2],[1,2,3],[1,2,3],[1,2,3]]}',
         "event.bad", "near 'NaN'"),
        ('{"type":"frame","v":1,"stream":"bad","seq":200001,"pos":[[1e999,1,2],[1,2,3],[1,2,3],[1,2,3]]}',
         "event.bad", "overflow"),
        (big, "event.bad", "exceeds the limit of 20000"),
        (dutil.stream_msg("x2", ["a"]), "event.x2", "limit is 3"),
        (dutil.stream_msg("many", ["m%d" % i for i in range(11)]), "event.many", "markers: 11 markers"),
        ('{"type":"frame","v":1,"stream":"bad","seq":300000,"pos":[[1,2,3],"a",[1,2,3],[1,2,3]]}',
         "event.bad", "pos[1]: expected [x,y,z] or null"),
        ('{"type":"frame","v":1,"stream":"bad","seq":300001,"pos":[[1,2,3],[1,"b",3],[1,2,3],[1,2,3]]}',
         "event.bad", "pos[1][1]"),
        ('{"type":"dance","v":1,"stream":"bad"}', "event.bad", "type: unknown"),
        ('{"type":"frame","v":2,"stream":"bad","seq":1,"pos":[]}', "event.bad", "v: unsupported protocol version"),
        (dutil.frame_msg("a.b", 0, [[1, 2, 3]]), "event._", "stream: 'a.b'"),
        ('[1,2,3]', "event._", "expected a JSON object"),
        ('{"type":"frame","v":1,"seq":1,"pos":[]}', "event._", "stream: expected a string"),
        ('{"type":"stream","v":1,"stream":"x3","rate":-5,"markers":["a"]}', "event.x3", "rate"),
        ('{"type":"stream","v":1,"stream":"x4","rate":120,"markers":["a","a"]}', "event.x4", "duplicate"),
        ('{"type":"stream","v":1,"stream":"x5","rate":120,"units":"furlong","markers":["a"]}',
         "event.x5", "units"),
    ]


def run(with_bad):
    d = dutil.Daemon(CFG)
    try:
        sub = d.subscriber()
        dutil.wait_subscribed(sub)
        push = d.pusher()
        push.send_string(dutil.stream_msg("good", GOOD))
        push.send_string(dutil.stream_msg("bad", BAD))
        bads = bad_inputs()
        for i in range(NF):
            push.send_string(dutil.frame_msg("good", i, dutil.signal_pos(i, len(GOOD))))
            push.send_string(dutil.frame_msg("bad", i, dutil.signal_pos(i, len(BAD), 1)))
            if with_bad and i % 30 == 10 and bads:
                msg, _, _ = bads[0]
                push.send_string(msg)
                bads.pop(0)
            if with_bad and i == 200:
                push.send_string(dutil.stream_msg("x1", ["a"]))  # third stream: at the limit
        # a stats message while both streams are open, made after the daemon took every frame of
        # 'bad' (one ingest socket, in order: the bad inputs sent between them are counted too),
        # then the ends
        def all_in(out):
            return any(t == "stats" and any(x["stream"] == "bad" and x["frames_in"] == NF
                                            for x in json.loads(b)["streams"]) for t, b in out)
        got = dutil.collect(sub, all_in, timeout=60)
        push.send_string(dutil.end_msg("good"))
        push.send_string(dutil.end_msg("bad"))
        got += dutil.collect(sub, lambda out: sum(1 for t, b in out if t.startswith("event.good")
                                                 and '"kind":"end"' in b) >= 1
                            and sum(1 for t, b in out if t.startswith("event.bad") and '"kind":"end"' in b) >= 1,
                            timeout=60)
        streams = d.call({"cmd": "streams"})
        stats = [json.loads(b) for t, b in got if t == "stats"]
        return got, streams, stats
    finally:
        rc = d.stop()
        check(rc == 0, "daemon exits 0 after SIGTERM (run with_bad=%s)" % with_bad)


ref, _, _ = run(False)
bad, streams, stats = run(True)
good_ref = [(t, b) for t, b in ref if t.split(".")[1:2] == ["good"]]
good_bad = [(t, b) for t, b in bad if t.split(".")[1:2] == ["good"]]
check(len(good_ref) > 2 * NF, "clean stream published %d messages" % len(good_ref))
check(good_ref == good_bad, "clean stream byte-for-byte identical with and without bad input "
      "(%d vs %d messages)" % (len(good_ref), len(good_bad)))
events = [(t, json.loads(b)) for t, b in bad if t.startswith("event.")]
rejected = [(t, e) for t, e in events if e["kind"] == "rejected"]
for msg, topic, text in bad_inputs():
    hit = [e for t, e in rejected if t == topic and text in e["detail"]]
    check(len(hit) == 1, "rejected on %s with %r (%s)" % (topic, text, hit[0]["detail"] if hit else
                                                           [e["detail"] for t, e in rejected if t == topic]))
bad_frames = [b for t, b in bad if t == "frame.bad"]
check(len(bad_frames) == NF, "the stream with bad input still published all %d frames" % len(bad_frames))
n_bad = sum(1 for t, e in rejected if t == "event.bad")
last = [s for s in stats if any(x["stream"] == "bad" for x in s.get("streams", []))]
if last:
    rb = [x for x in last[-1]["streams"] if x["stream"] == "bad"][0]["rejected"]
    check(rb == n_bad, "stats count the rejections of stream 'bad' (%d == %d)" % (rb, n_bad))
else:
    check(False, "a stats message listed stream 'bad'")
check.finish()
