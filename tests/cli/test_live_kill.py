#!/usr/bin/python3
"""A feeder killed with SIGKILL mid-stream (no `end` sent): the daemon stays healthy and ends the
stream by its idle timeout (config "idle_timeout_s": 3) with an `end` event.
Checks: `mocap-ctl status` ok while the stream hangs; `mocap-ctl streams` frames_in is stable
and equals the number of live frames a recorder got once the stream ended (every accepted input
frame is published, the 2-frame tail flushed at the end); the end event says "idle timeout" and
arrives after the kill; afterwards no stream is open and a new feed goes through.
"""
import json
import os
import signal
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, ndjson_lines, synth, topic_of, until, wait_for_line  # noqa: E402

C = Checks("live-kill")


def run(d):
    rec = synth(d.path("long.csv"), "--duration", "20", "--markers", "8")
    out = d.path("k.ndjson")
    sub = d.sub(out, "--ndjson", "--until-end", "--topic", "frame.k", "--topic", "event.k",
                "--topic", "stats")
    C.check(wait_for_line(out, '"topic":"stats"'), "recorder subscribed")
    feed = d.feed(rec, "--stream", "k", wait=False)

    def taken():
        s = d.ctl_json("streams")
        return next((x["frames_in"] for x in s["streams"] if x["stream"] == "k"), 0) if s else 0
    # mid-stream: the daemon took 60 frames (an event, not a second of wall time)
    C.check(until(lambda: taken() >= 60), "the daemon takes the feed's frames")
    feed.send_signal(signal.SIGKILL)
    feed.wait()
    t_kill = time.time()
    st = d.ctl("status")
    C.check(st.returncode == 0, "status ok while the killed stream hangs")
    # The daemon may still be taking frames that were on the way: poll until two readings
    # 0.1 s apart agree (well inside the 3 s idle timeout, which counts from the last frame).
    f1, f2 = [], None
    for _ in range(8):
        s = d.ctl_json("streams")
        f2, f1 = f1, [x["frames_in"] for x in s["streams"] if x["stream"] == "k"] if s else []
        if f1 and f1 == f2:
            break
        time.sleep(0.1)
    if f1 or time.time() - t_kill < 2.9:
        # (at least the 60 waited for; fewer than the recording's 2400: killed mid-stream)
        C.check(len(f1) == 1 and f1 == f2 and 60 <= f1[0] < 2400,
                "streams: k open, frames_in stable after the kill (%s)" % f1)
    else:  # the control calls alone outlasted the 3 s window (a heavily loaded machine)
        print("skip frames_in: stream closed before control could read it (%.2f s after the kill)"
              % (time.time() - t_kill))
    try:
        sub.wait(60)
    except Exception:
        sub.kill()
        sub.wait()
    t_end = time.time() - t_kill
    C.check(sub.returncode == 0, "recorder ended at the end event")
    lines = ndjson_lines(out)
    frames = [ln for ln in lines if topic_of(ln) == "frame.k"]
    ends = [json.loads(ln)["msg"] for ln in lines if topic_of(ln) == "event.k"
            and json.loads(ln)["msg"]["kind"] == "end"]
    # The idle timeout is named in an event detail (newer daemons publish it as its own event
    # before `end`) or at least in the daemon's log.
    details = [json.loads(ln)["msg"]["detail"] for ln in lines if topic_of(ln) == "event.k"]
    said = any("idle timeout" in x for x in details) or "idle timeout" in d.logtext()
    C.check(len(ends) == 1 and said, "one end event, caused by the idle timeout",
            "events: %s" % details)
    print("ended %.2f s after the kill (not asserted; idle_timeout_s 3 counts from the last frame)" % t_end)
    if f1:
        C.check(len(frames) == f1[0], "live frames published == frames_in (%d)" % len(frames),
                "frames_in %s" % f1)
    # the end event counts the frames the stream took: no race with the idle timeout
    import re
    took = [int(m.group(1)) for m in (re.search(r"after (\d+) frames", e.get("detail", "")) for e in ends) if m]
    C.check(took == [len(frames)], "live frames published == the frames the end event counts (%d)" % len(frames),
            "end says %s" % took)
    seqs = [json.loads(ln)["msg"]["seq"] for ln in frames]
    C.check(seqs == list(range(len(seqs))), "live frames seq 0..%d contiguous" % (len(seqs) - 1))
    s3 = d.ctl_json("status")
    C.check(s3 and s3["ok"] and s3["streams"] == 0, "status ok, no stream open")
    short = synth(d.path("again.csv"), "--duration", "1", "--markers", "3")
    out2 = d.path("again.ndjson")
    sub2 = d.sub(out2, "--ndjson", "--until-end", "--topic", "event.again", "--topic", "stats")
    C.check(wait_for_line(out2, '"topic":"stats"'), "second recorder subscribed")
    f = d.feed(short, "--fast")
    sub2.wait(60)
    kinds = [json.loads(ln)["msg"].get("kind") for ln in ndjson_lines(out2) if topic_of(ln) == "event.again"]
    C.check(f.returncode == 0 and sub2.returncode == 0 and kinds[0] == "start" and kinds[-1] == "end",
            "a new stream goes through afterwards (%s)" % kinds)


d = Daemon({"idle_timeout_s": 3})
try:
    run(d)
finally:
    d.stop()
C.done()
