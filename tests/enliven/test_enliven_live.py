#!/usr/bin/python3
"""tests/enliven/test_enliven_live.py — mocap-enliven against the real daemon (ipc:// in a temp
dir, tests/daemon/dutil.py): a mocap-synth --still CSV is pushed into mocapd at ~4x real time
while `mocap-enliven profile --endpoint --stream` asks the daemon's profile call and listens to
frame.<s> for lever arms. Checks: rms_mm per class within 10 % of the recording's truth, rms_deg
within 10 % of the offline profile of the same file (both guess parents the same way: a live
stream has no hierarchy). Also `generate --publish`: a SUB socket receives the NDJSON messages.
argv: mocap-enliven mocap-synth"""
import atexit, csv, json, math, os, shutil, subprocess, sys, tempfile, threading, time
sys.path.insert(0, os.path.join(os.environ["MOCAP_SOURCE_ROOT"], "tests", "daemon"))
import zmq
from dutil import Daemon

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402


ENL, SYNTH = sys.argv[1:3]
check = pyutil.Checks()

tmp = tempfile.mkdtemp(prefix="enliven_live_")
if os.environ.get("MOCAP_KEEP_TMP") is None:  # removed when the test exits
    atexit.register(shutil.rmtree, tmp, True)
rec, truth, off = (os.path.join(tmp, n) for n in ("still.csv", "truth.json", "off.json"))
subprocess.run([SYNTH, "--still", "--duration", "20", "--seed", "4", "-o", rec, "--truth", truth],
               check=True)
subprocess.run([ENL, "profile", rec, "-o", off], check=True, capture_output=True)
rows = list(csv.reader(open(rec)))
names = [h[:-2] for h in rows[0][1::3]]
frames = [[[float(r[1 + 3 * k + a]) for a in range(3)] for k in range(len(names))] for r in rows[1:]]

d = Daemon(config={"idle_timeout_s": 0})
try:
    push = d.pusher()
    push.send_string(json.dumps({"type": "stream", "v": 1, "stream": "s1", "rate": 120,
                                 "units": "mm", "markers": names}))
    HEAD = 1200                      # 10 s of stream time before the profile call
    ready, done = threading.Event(), threading.Event()

    def feeder():
        """10 s of stream at ~4x real time, then (once the test saw the profile) real time
        until mocap-enliven is done: frames flow for all of its --listen window, however late
        it starts (the recording's remaining 10 s are the margin of a hung start only)."""
        for i, f in enumerate(frames):
            if i == HEAD:
                ready.wait(120)
            if done.is_set():
                return
            push.send_string(json.dumps({"type": "frame", "v": 1, "stream": "s1", "seq": i,
                                         "pos": f}))
            if i < HEAD and i % 48 == 0:
                time.sleep(0.1)      # pacing: 480 frames per second of wall time, 4x real time
            elif i >= HEAD:
                time.sleep(1 / 120)  # pacing: real time while mocap-enliven listens
    th = threading.Thread(target=feeder)
    th.start()

    def profiled():                  # > 4 s of stream time: the bands window is full
        st = d.call({"cmd": "streams"})["streams"]
        if not st or st[0]["frames_in"] < HEAD:
            return False
        p = d.call({"cmd": "profile", "stream": "s1"})
        return p.get("ok") and all(m.get("region2_rms_mm") is not None for m in p["markers"])
    deadline = time.monotonic() + 60
    while not profiled() and time.monotonic() < deadline:
        time.sleep(0.05)             # poll step
    ready.set()
    r = subprocess.run([ENL, "profile", "--endpoint", d.control, "--stream", "s1",
                        "--publish-endpoint", d.publish, "--listen", "1.5"],
                       capture_output=True, text=True, timeout=120)
    done.set()
    th.join()
    check(r.returncode == 0, "profile --endpoint exits 0 (%s)" % r.stderr.strip()[-200:])
    live = json.loads(r.stdout) if r.returncode == 0 else {}
    offl = json.load(open(off))
    t = json.load(open(truth))
    byc = {}
    for m in t["markers"]:
        byc.setdefault(m["class"], []).append(m)
    for c, ms in byc.items():
        want = math.sqrt(sum((sum(m["region2"]) / 3) ** 2 for m in ms) / len(ms))
        got = live.get(c, {}).get("rms_mm") or 0
        check(abs(got / want - 1) <= 0.10, "live %s rms_mm %.5g vs truth %.5g (10 %%)" % (c, got, want))
        gd, od = live.get(c, {}).get("rms_deg") or 0, offl[c]["rms_deg"]
        check(abs(gd / od - 1) <= 0.10, "live %s rms_deg %.5g vs offline %.5g (10 %%)" % (c, gd, od))
finally:
    if "done" in globals():          # a failure above must not leave the feeder waiting
        done.set()
        ready.set()
    d.stop()

# generate --publish: the same messages on a PUB socket.
ep = "ipc://%s/enliven" % tmp
ctx = zmq.Context()
sub = ctx.socket(zmq.SUB)
sub.setsockopt_string(zmq.SUBSCRIBE, "")
sub.connect(ep)
# (6 s at 50 Hz: the SUB may join late on a loaded machine; 40 messages in order is the check,
# the process's remaining messages are the margin)
p = subprocess.Popen([ENL, "generate", "--rate", "50", "--duration", "6", "--publish", ep])
got = []
end = time.time() + 60
while time.time() < end and len(got) < 40 and (p.poll() is None or sub.poll(0)):
    if sub.poll(200):
        got.append(json.loads(sub.recv_string()))
p.wait(timeout=60)
check(p.returncode == 0, "generate --publish exits 0")
check(len(got) >= 40 and "hips" in got[-1]["joints"], "PUB stream: %d messages with classes" % len(got))
ts = [m["t"] for m in got]
check(all(abs(b - a - 0.02) < 1e-9 for a, b in zip(ts, ts[1:])), "PUB messages in order, 1/rate apart")
sub.close(); ctx.term()
check.finish()
