#!/usr/bin/python3
"""bench/clients/bench_live.py — throughput of the live pipeline tools (a benchmark, not a test:
it prints numbers and asserts nothing about time).
1. mocap-feed --dry-run --fast: encoding speed of the feeder alone (file read + lossless JSON),
   58 markers x 20000 frames;
2. mocap-feed --fast -> mocapd -> mocap-sub --ndjson --until-end (topics frame. settled. bands.
   event.): end-to-end frames per second through the real daemon on ipc://, same file;
3. the same with 20 markers (mocap-synth's default skeleton).
Usage: bench_live.py   (MOCAP_BUILD_ROOT from meson's benchmark env)
"""
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests",
                                "cli", "live"))
from liveutil import Daemon, exe, synth, wait_for_line  # noqa: E402


def best(n, f):
    return min(f() for _ in range(n))


def main():
    d = Daemon()
    try:
        for markers, dur in ((58, "166.6667"), (20, "166.6667")):
            rec = synth(d.path("b%d.csv" % markers), "--markers", str(markers), "--duration", dur)
            size = os.path.getsize(rec)
            frames = 20000

            def dry():
                t0 = time.monotonic()
                r = subprocess.run([exe("mocap-feed"), "--dry-run", "--fast", rec],
                                   stdout=subprocess.DEVNULL, check=True)
                del r
                return time.monotonic() - t0

            t = best(3, dry)
            print("mocap-feed --dry-run --fast  %2d markers x %d frames: %.2f s  %8.0f frames/s  "
                  "%6.1f MB/s of CSV" % (markers, frames, t, frames / t, size / t / 1e6), flush=True)

            def e2e():
                out = d.path("e2e.ndjson")
                sub = d.sub(out, "--ndjson", "--until-end", "--topic", "frame.", "--topic",
                            "settled.", "--topic", "bands.", "--topic", "event.", "--topic", "stats")
                wait_for_line(out, '"topic":"stats"')
                t0 = time.monotonic()
                f = d.feed(rec, "--fast", "--stream", "b")
                sub.wait(600)
                el = time.monotonic() - t0
                assert f.returncode == 0 and sub.returncode == 0
                os.unlink(out)
                return el

            t = best(2, e2e)
            print("feed --fast -> mocapd -> sub %2d markers x %d frames: %.2f s  %8.0f frames/s  "
                  "(frame+settled+bands+event recorded)" % (markers, frames, t, frames / t), flush=True)
    finally:
        d.stop()


main()
