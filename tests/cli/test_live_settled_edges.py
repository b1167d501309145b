#!/usr/bin/python3
"""The settled tier at the edges, end to end (issue 15): through `mocap-clean` and through the real
mocapd (`mocap-feed --fast` -> `mocap-sub --until-end`), the live daemon's flushed settled tail is
byte-identical to the offline one, and both equal scipy.signal.sosfiltfilt of every gap-free run
at every sample.

Recordings (mocap-synth, 120 Hz, 20 markers, default cut-offs 0.25 .. 6 Hz so L = 865 frames):
  clip  3.2 s  (384 frames, shorter than L: the whole settled tier is the tail flushed at `end`)
  gaps 20 s --gaps (short holes filled, a 1 s hole published as null: runs split there)
Checks: mocap-sub's settled.<s> lines == mocap-clean --ndjson's, byte for byte, one per frame;
the same for a stream ended by the daemon's idle timeout instead of an `end` message (the ingest
messages of `mocap-feed --dry-run` without the last, pushed on a PUSH socket) and for one ended by
SIGTERM (the daemon's shutdown flush); every settled
position of mocap-clean within 5e-4 x std(x) (+ 1e-9 x |x| for the 12-digit JSON) of
sosfiltfilt(butter(order, cutoff_hz[m], fs), run, padlen=min(3 x ntaps, n - 1)) of each
gap-free run of each axis, the run taken from the live tier's gap-filled `raw`; the stream
message's settled_cutoff_hz is the closed form; `--summary` shows it per class.
Usage: test_live_settled_edges.py   (MOCAP_BUILD_ROOT from meson's test env)
"""
import json
import math
import os
import subprocess
import sys

import numpy as np
from scipy import signal

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, exe, ndjson_lines, synth, topic_of, wait_for_line  # noqa: E402

C = Checks("live-settled-edges")
TOL = 5e-4


def clean(rec, *args):
    r = subprocess.run([exe("mocap-clean"), "--quiet"] + list(args) + [rec], capture_output=True,
                       timeout=300)
    C.check(r.returncode == 0, "mocap-clean %s %s" % (" ".join(args), os.path.basename(rec)),
            r.stderr.decode()[:200])
    return r


def settled_lines(lines):
    return [ln for ln in lines if topic_of(ln).startswith("settled.")]


def padlen_of(sos):
    ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return 3 * ntaps


def check_reference(name, lines):
    msgs = [json.loads(ln) for ln in lines]
    stream = next(m["msg"] for m in msgs if m["topic"].startswith("stream."))
    live = [m["msg"] for m in msgs if m["topic"].startswith("frame.")]
    sett = [m["msg"] for m in msgs if m["topic"].startswith("settled.")]
    C.check(len(sett) == len(live) and [m["seq"] for m in sett] == list(range(len(live))),
            "%s: %d settled frames, seq 0..n-1" % (name, len(sett)))
    fs, order = stream["rate"], stream["order"]
    Cw = (math.sqrt(2) - 1) ** (1 / (2 * order))
    s3 = [fs / math.pi * math.atan(Cw * math.tan(math.pi * fc / fs)) for fc in stream["cutoff_hz"]]
    C.check(all(abs(a - b) <= 1e-9 * b for a, b in zip(stream["settled_cutoff_hz"], s3)),
            "%s: settled_cutoff_hz is the closed form" % name)
    worst, edge_worst, runs = 0.0, 0.0, 0
    for m, fc in enumerate(stream["cutoff_hz"]):
        sos = signal.butter(order, fc, fs=fs, output="sos")
        ok = np.array([s["pos"][m] is not None for s in sett])
        edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            runs += 1
            for ax in range(3):
                x = np.array([live[i]["raw"][m][ax] for i in range(a, b)])
                y = np.array([sett[i]["pos"][m][ax] for i in range(a, b)])
                ref = x.copy() if len(x) == 1 else signal.sosfiltfilt(
                    sos, x, padlen=min(padlen_of(sos), len(x) - 1))
                sd = np.std(x)
                d = np.abs(y - ref)
                e = float(np.max(d))
                C.check(e <= TOL * sd + 1e-9 * np.max(np.abs(x)), "%s marker %d axis %d run [%d, %d): "
                        "max |diff| %.3g mm (tol %.3g)" % (name, m, ax, a, b, e, TOL * sd))
                if sd > 0:
                    worst = max(worst, e / sd)
                    k = int(fs)
                    edge_worst = max(edge_worst, float(np.max(np.r_[d[:k], d[-k:]])) / sd)
    print("%s: %d runs x 3 axes, settled vs sosfiltfilt worst %.2e std (first/last second %.2e)"
          % (name, runs, worst, edge_worst))


def main():
    # 3 s: the idle case below needs it, and a --fast feeder descheduled for a second on a
    # loaded machine must not end its stream early
    with Daemon(config={"idle_timeout_s": 3.0}) as d:
        clip = synth(d.path("clip.csv"), "--duration", "3.2", "--seed", "5")
        gaps = synth(d.path("gaps.csv"), "--duration", "20", "--gaps", "--seed", "7")
        for rec in (clip, gaps):
            name = os.path.basename(rec)
            out = d.path(name + ".sub")
            s = d.sub(out, "--ndjson", "--until-end", "--topic", "stream.", "--topic", "settled.",
                      "--topic", "event.", "--topic", "stats")
            C.check(wait_for_line(out, '"topic":"stats"'), "%s: recorder subscribed" % name)
            f = d.feed(rec, "--fast")
            C.check(f.returncode == 0, "%s: mocap-feed --fast exit 0" % name, f.stderr[:200])
            s.wait(120)
            C.check(s.returncode == 0, "%s: mocap-sub stopped at the end event" % name)
            offline = clean(rec, "--ndjson").stdout.split(b"\n")[:-1]
            want = settled_lines(offline)
            got = settled_lines(ndjson_lines(out))
            C.check(len(want) > 300 and got == want, "%s: mocapd's settled lines == mocap-clean's, "
                    "byte for byte (%d lines, want %d)" % (name, len(got), len(want)))
            check_reference(name, offline)
        # the idle timeout ends the stream instead of an end message
        msgs = subprocess.run([exe("mocap-feed"), "--dry-run", "--fast", "--stream", "idle", clip],
                              capture_output=True, timeout=60, check=True).stdout.split(b"\n")[:-1]
        C.check(json.loads(msgs[-1])["type"] == "end", "dry run ends with the end message")
        out = d.path("idle.sub")
        s = d.sub(out, "--ndjson", "--until-end", "--topic", "settled.idle", "--topic", "event.idle",
                  "--topic", "stats")
        C.check(wait_for_line(out, '"topic":"stats"'), "idle: recorder subscribed")
        import zmq
        ctx = zmq.Context()
        push = ctx.socket(zmq.PUSH)
        push.setsockopt(zmq.LINGER, 5000)
        push.connect(d.ingest)
        for m in msgs[:-1]:
            push.send(m)
        push.close()
        ctx.term()
        s.wait(120)
        C.check(s.returncode == 0, "idle: mocap-sub stopped at the end event of the idle timeout")
        want = [ln.replace(b'"settled.clip"', b'"settled.idle"').replace(b'"stream":"clip"',
                                                                          b'"stream":"idle"')
                for ln in settled_lines(clean(clip, "--ndjson").stdout.split(b"\n")[:-1])]
        got = settled_lines(ndjson_lines(out))
        C.check(len(want) == 384 and got == want, "idle timeout: the flushed settled tail == "
                "mocap-clean's, byte for byte (%d lines, want %d)" % (len(got), len(want)))
        # SIGTERM ends the stream: the daemon's shutdown flush publishes the settled tail
        with Daemon(config={"idle_timeout_s": 600}) as d2:
            msgs_t = [m.replace(b'"stream":"idle"', b'"stream":"term"') for m in msgs[:-1]]
            out = d2.path("term.sub")
            s = d2.sub(out, "--ndjson", "--until-end", "--topic", "settled.term", "--topic",
                       "event.term", "--topic", "frame.term", "--topic", "stats")
            C.check(wait_for_line(out, '"topic":"stats"'), "sigterm: recorder subscribed")
            ctx = zmq.Context()
            push = ctx.socket(zmq.PUSH)
            push.setsockopt(zmq.LINGER, 5000)
            push.connect(d2.ingest)
            for m in msgs_t:
                push.send(m)
            push.close()
            ctx.term()
            # every input frame is in once the live tier has published the last it can (2-frame
            # lag: seq 381 of 384) — then stop the daemon
            C.check(wait_for_line(out, '"tier":"live","n":382,', timeout=60),
                    "sigterm: the live tier published up to its last frame")
            d2.proc.terminate()
            d2.proc.wait(60)
            C.check(d2.proc.returncode == 0, "sigterm: mocapd exits 0", str(d2.proc.returncode))
            s.wait(120)
            C.check(s.returncode == 0, "sigterm: mocap-sub stopped at the end event of the flush")
            want = [ln.replace(b'"settled.clip"', b'"settled.term"').replace(b'"stream":"clip"',
                                                                              b'"stream":"term"')
                    for ln in settled_lines(clean(clip, "--ndjson").stdout.split(b"\n")[:-1])]
            got = settled_lines(ndjson_lines(out))
            C.check(len(want) == 384 and got == want, "SIGTERM: the flushed settled tail == "
                    "mocap-clean's, byte for byte (%d lines, want %d)" % (len(got), len(want)))
        # --summary: the settled -3 dB column
        r = clean(clip, "--summary", "-o", os.devnull)
        st = json.loads(clean(clip, "--ndjson").stdout.split(b"\n")[0])["msg"]
        rows = {}
        for ln in r.stderr.decode().splitlines():
            p = ln.split()
            if len(p) >= 4 and p[0] in st["classes"]:
                rows[p[0]] = p[3]
        for cls in set(st["classes"]):
            m = st["classes"].index(cls)
            C.check(rows.get(cls) == "%.4g" % st["settled_cutoff_hz"][m],
                    "--summary %s: settled -3 dB %s Hz" % (cls, rows.get(cls)))
    C.done()


if __name__ == "__main__":
    main()
