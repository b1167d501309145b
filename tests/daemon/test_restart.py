#!/usr/bin/python3
"""tests/daemon/test_restart.py — a live session survives daemon crashes (issue 17 point 1).
A real mocap-feed replays tests' shared TRC in a loop at 120 Hz into mocapd; a real mocap-sub
records frame./settled./event. of the stream to NDJSON. Three times: once frames flow, mocapd is
killed with SIGKILL and started again on the same ipc:// endpoints. Each time the feeder must
re-announce its stream by itself (no user action), the daemon publishes an event of kind
"restart" whose lost/missing agree with its seq numbers and with stats "restart_lost", and frames
flow again. At the end the feeder is stopped (SIGINT: it sends end) and the recording is checked:
every line JSON; live and settled frames contiguous within each daemon's life; the gaps exactly
the ranges mocap-sub reported on stderr; each gap ending right before the restart event's first
frame. Waits are on messages and process exits only (pyzmq polls with generous limits).
Usage: test_restart.py"""
import atexit
import json
import os
import signal
import subprocess
import sys
import time

import zmq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from dutil import BUILD, MOCAPD, Daemon  # noqa: E402
from pyutil import Checks  # noqa: E402

C = Checks("daemon-restart")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "..", "shared", "data", "trc", "T.trc")
if not os.path.exists(DATA):
    DATA = "/work/shared/data/trc/T.trc"
FEED = os.path.join(BUILD, "client", "mocap-feed")
SUB = os.path.join(BUILD, "client", "mocap-sub")
RESTARTS = 3

d = Daemon(config={"idle_timeout_s": 60})
args = [MOCAPD, "--config", d.config_path, "--ingest", d.ingest, "--publish", d.publish,
        "--control", d.control]
rec = os.path.join(d.dir, "rec.ndjson")
sub_err = open(os.path.join(d.dir, "sub.err"), "w+")
feed_err = open(os.path.join(d.dir, "feed.err"), "w+")
sub = subprocess.Popen([SUB, "-e", d.publish, "-t", "frame.rec", "-t", "settled.rec", "-t",
                        "event.rec", "--until-end", "--ndjson", "-o", rec], stderr=sub_err)
watch = d.ctx.socket(zmq.SUB)
watch.setsockopt(zmq.RCVHWM, 0)
watch.setsockopt(zmq.RECONNECT_IVL, 10)  # as mocap-sub: back before the feeder resumes
watch.connect(d.publish)
for pfx in ("frame.rec", "settled.rec", "event.rec", "stats"):
    watch.setsockopt_string(zmq.SUBSCRIBE, pfx)
procs = [sub]


@atexit.register
def _cleanup():
    for p in procs + [d.proc]:
        if p.poll() is None:
            p.kill()
            p.wait()


def wait_for(pred, what, limit=float(os.environ.get("WAIT_LIMIT", "60"))):
    """Messages from watch until pred(topic, msg) is true; returns that msg (None: not seen)."""
    t0 = time.time()
    while time.time() - t0 < limit:
        if watch.poll(200):
            topic, body = watch.recv_multipart()
            m = json.loads(body)
            if pred(topic.decode(), m):
                return m
    C(False, "waited for " + what)
    return None


def wait_control():
    """The restarted daemon answers status (dutil's readiness poll, on the same endpoints)."""
    if d.req is not None:
        d.req.close()
        d.req = None
    d._wait_ready()


def subscribers_back(what):
    """watch and mocap-sub are connected to the (new) daemon: its stats count both connections."""
    wait_for(lambda t, m: t == "stats" and m.get("subscribers", {}).get("connected", 0) >= 2, what)


# the subscribers are connected before the feeder starts
subscribers_back("a stats message counting both subscribers before feeding")
feed = subprocess.Popen([FEED, "-e", d.ingest, "-s", "rec", "--loop", "--rate", "120", DATA],
                        stderr=feed_err)
procs.append(feed)
first = wait_for(lambda t, m: t == "frame.rec", "the first live frame")
restarts = []
for k in range(RESTARTS):
    seen = wait_for(lambda t, m: t == "settled.rec" and m["seq"] >= first["seq"] + 10,
                    "settled frames before restart %d" % (k + 1))
    # The feeder is held (SIGSTOP) across the restart until both subscribers are back on the
    # new daemon: mocap-feed re-announces 100 ms after it reconnects, and what the daemon
    # publishes before a subscriber re-subscribed is dropped. On a loaded machine 100 ms is no
    # promise; the test waits for the event instead. What the daemon had taken but not yet
    # published still dies with it, so each restart still leaves a gap.
    feed.send_signal(signal.SIGSTOP)
    d.proc.send_signal(signal.SIGKILL)
    d.proc.wait()
    d.log.write("---- killed (SIGKILL), restarting ----\n")
    d.log.flush()
    t_start = time.time()
    d.proc = subprocess.Popen(args, stderr=d.log)
    wait_control()
    subscribers_back("both subscribers back after restart %d" % (k + 1))
    feed.send_signal(signal.SIGCONT)
    ev = wait_for(lambda t, m: t == "event.rec" and m.get("kind") == "restart",
                  "the restart event after restart %d" % (k + 1))
    t_resumed = time.time() - t_start
    if ev is None:
        break
    fr = wait_for(lambda t, m: t == "frame.rec", "a live frame after restart %d" % (k + 1))
    lost, miss = ev.get("lost"), ev.get("missing")
    ok = isinstance(lost, int) and (miss is None if lost == 0 else
                                    miss[1] == ev["seq"] - 1 and miss[1] - miss[0] + 1 == lost)
    C(ok, "restart %d: the event's lost and missing agree with its seq" % (k + 1),
      "lost %r missing %r seq %r" % (lost, miss, ev.get("seq")))
    C(fr is not None and fr["seq"] == ev["seq"],
      "restart %d: the first live frame after it is the event's seq" % (k + 1),
      "%r vs %r" % (fr and fr["seq"], ev["seq"]))
    st = wait_for(lambda t, m: t == "stats" and any(s["stream"] == "rec" for s in m["streams"]),
                  "stats with the stream after restart %d" % (k + 1))
    srec = [s for s in st["streams"] if s["stream"] == "rec"][0] if st else {}
    C(srec.get("restart_lost") == lost, "restart %d: stats restart_lost = the event's lost" % (k + 1),
      "%r vs %r" % (srec.get("restart_lost"), lost))
    restarts.append(ev)
    first = fr
    print("restart %d: daemon start -> restart event %.3f s (not asserted), lost %d, "
          "settled frame %d seen before the kill" % (k + 1, t_resumed, lost, seen["seq"]),
          flush=True)

wait_for(lambda t, m: t == "settled.rec" and m["seq"] >= first["seq"] + 10,
         "settled frames after the last restart")
feed.send_signal(signal.SIGINT)
C(feed.wait(60) == 0, "mocap-feed exits 0 after SIGINT")
sub_rc = sub.wait(60)  # --until-end: the feeder's end reached the recorder
C(sub_rc == 0, "mocap-sub exits 0 at the stream's end", str(sub_rc))
C(d.stop() == 0, "the restarted mocapd stops cleanly")
feed_err.seek(0)
ftxt = feed_err.read()
C(ftxt.count("sending the stream message again") == RESTARTS,
  "mocap-feed re-announced its stream %d times by itself" % RESTARTS, ftxt.strip()[-300:])

# the recording
lines = open(rec).read().split("\n")
C(lines[-1] == "", "the recording ends with a newline")
msgs, bad = [], 0
for ln in lines[:-1]:
    try:
        msgs.append(json.loads(ln))
    except ValueError:
        bad += 1
C(bad == 0 and len(msgs) > 0, "every line of the recording is JSON", "%d bad of %d" % (bad, len(lines)))
C(len([m for m in msgs if m["topic"] == "event.rec" and m["msg"]["kind"] == "restart"]) == RESTARTS,
  "the recording holds the %d restart events" % RESTARTS)
sub_err.seek(0)
stext = sub_err.read()
reported = {}
for ln in stext.splitlines():
    if ": frames " in ln and " missing (" in ln:
        topic = ln.split(": ")[1]
        a, b = ln.split(": frames ")[1].split(" missing")[0].split("..")
        reported.setdefault(topic, []).append((int(a), int(b)))
starts = [ev["seq"] for ev in restarts]
for topic in ("frame.rec", "settled.rec"):
    seqs = [m["msg"]["seq"] for m in msgs if m["topic"] == topic]
    gaps = [(p + 1, q - 1) for p, q in zip(seqs, seqs[1:]) if q != p + 1]
    C(all(q > p for p, q in zip(seqs, seqs[1:])), topic + ": seq only increases")
    C(gaps == reported.get(topic, []), topic + ": the gaps are exactly the ranges mocap-sub reported",
      "%r vs %r" % (gaps, reported.get(topic)))
    C(len(gaps) == RESTARTS and [g[1] + 1 for g in gaps] == starts,
      topic + ": one gap per restart, each ending right before the restart's first frame",
      "gaps %r, restart seqs %r" % (gaps, starts))
    ends = [m["msg"]["seq"] for m in msgs if m["topic"] == topic][-1]
    C(len(seqs) > 0 and seqs[-1] == ends, topic + ": frames up to the end")
live = [m["msg"]["seq"] for m in msgs if m["topic"] == "frame.rec"]
settled = [m["msg"]["seq"] for m in msgs if m["topic"] == "settled.rec"]
C(len(live) > 0 and live[-1] == settled[-1],
  "the settled tier restarted cleanly: it ends on the same last frame as the live tier",
  "%r vs %r" % (live[-1:], settled[-1:]))
C(set(s for s in settled if s >= starts[-1]) == set(range(starts[-1], settled[-1] + 1)),
  "every settled frame after the last restart is there")
C(any(m["topic"] == "event.rec" and m["msg"]["kind"] == "end" for m in msgs),
  "the end event is recorded")
C.finish()
