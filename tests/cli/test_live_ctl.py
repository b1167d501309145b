#!/usr/bin/python3
"""mocap-ctl against a running mocapd (a looping mocap-feed keeps stream "c" alive):
every command (status, streams, config, config get, config set cutoff_hz / class, reset, profile)
in table form and with --json (the reply verbatim, "ok":true), the effect of config set (the next
config get and the re-published stream message show it), the daemon's errors (unknown stream,
unknown marker, bad cut-off, unknown class: exit 1, the daemon's message on stderr as one line),
no daemon (exit 1, "no reply within 3000 ms"), and usage errors (exit 2, one line, stdout empty).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, exe, ndjson_lines, synth, topic_of, until, wait_for_line  # noqa: E402

C = Checks("live-ctl")
CTL = exe("mocap-ctl")


def ok_run(d, args, want_stdout=None):
    r = d.ctl(*args)
    C.check(r.returncode == 0 and r.stderr == "" and (want_stdout is None or want_stdout in r.stdout),
            "mocap-ctl %s: exit 0%s" % (" ".join(args), ", shows %r" % want_stdout if want_stdout else ""),
            "rc %d out %r err %r" % (r.returncode, r.stdout[:200], r.stderr[:200]))
    j = d.ctl(*args, json_out=True)
    try:
        rep = json.loads(j.stdout)
    except ValueError:
        rep = None
    C.check(j.returncode == 0 and rep is not None and rep.get("ok") is True and j.stdout.count("\n") == 1,
            "mocap-ctl --json %s: one JSON line, ok true" % " ".join(args), j.stdout[:200])
    return r.stdout, rep


def err_run(d, args, code, text, endpoint=None, timeout=None):
    cmd = [CTL, "--endpoint", endpoint or d.control]
    if timeout:
        cmd += ["--timeout", str(timeout)]
    elif code == 1 and endpoint is None:  # the daemon's error reply must come: no 3 s default
        cmd += ["--timeout", "60000"]
    r = subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=60)
    lines = r.stderr.splitlines()
    C.check(r.returncode == code and len(lines) == 1 and lines[0].startswith("mocap-ctl: ")
            and text in lines[0] and (code != 2 or r.stdout == ""),
            "mocap-ctl %s: exit %d, %r" % (" ".join(args), code, text),
            "rc %d stderr %r" % (r.returncode, r.stderr[:300]))


def run(d):
    rec = synth(d.path("c.csv"), "--duration", "6", "--markers", "6")
    out = d.path("stream.ndjson")
    sub = d.sub(out, "--ndjson", "--topic", "stream.c", "--topic", "stats")
    C.check(wait_for_line(out, '"topic":"stats"'), "recorder subscribed")
    feed = d.feed(rec, "--stream", "c", "--speed", "4", "--loop", wait=False)

    def profiled():  # a full 4 s window went by: bands, hence a profile, exist
        p = d.ctl_json("profile", "c")
        return p and p.get("ok") and any(isinstance(m.get("region2_rms_mm"), float) and m["region2_rms_mm"] > 0
                                         for m in p.get("markers", []))
    C.check(until(profiled, step=0.1), "stream c has a profile")
    out_s, rep = ok_run(d, ["status"], "version")
    C.check(rep and rep["streams"] == 1 and rep["control"] == d.control, "status: 1 stream, our endpoint")
    out_s, rep = ok_run(d, ["streams"], "frames_in")
    C.check(rep and rep["streams"][0]["stream"] == "c" and rep["streams"][0]["n_markers"] == 6
            and " c " in out_s.replace("\n", " "), "streams: stream c with 6 markers, in the table")
    out_s, rep = ok_run(d, ["config"], '"noise_floor_hz": 12')
    C.check(rep and rep["config"]["filter"]["order"] == 2 and json.loads(out_s)["sdft"]["window_s"] == 4,
            "config: the effective config, printed as JSON that loads back")
    ok_run(d, ["config", "get"], '"filter"')
    out_s, rep = ok_run(d, ["config", "get", "c", "Neck"], "class neck")
    C.check(rep and rep.get("cutoff_hz") == 1 and rep.get("class") == "neck", "config get: Neck neck 1 Hz")
    out_s, rep = ok_run(d, ["config", "set", "c", "Neck", "cutoff_hz", "3.5"], "cutoff_hz 3.5")
    out_s, rep = ok_run(d, ["config", "get", "c", "Neck"], "cutoff_hz 3.5")
    out_s, rep = ok_run(d, ["config", "set", "c", "Head", "class", "hand"], "class hand")
    C.check(rep and rep.get("class") == "hand" and rep.get("cutoff_hz") == 4, "config set class: Head is hand, 4 Hz")

    def republished():
        streams = [json.loads(ln)["msg"] for ln in ndjson_lines(out) if topic_of(ln) == "stream.c"]
        last = streams[-1] if streams else {}
        mk = last.get("markers", [])
        return ("Neck" in mk and "Head" in mk and last["cutoff_hz"][mk.index("Neck")] == 3.5
                and last["classes"][mk.index("Head")] == "hand"), streams
    until(lambda: republished()[0])  # the recorder wrote the stream message of the last change
    ok, streams = republished()
    C.check(ok,
            "the re-published stream message shows both changes (%d stream messages)" % len(streams))
    ok_run(d, ["reset", "c"], "stream c")
    out_s, rep = ok_run(d, ["profile", "c"], "region2_rms_mm")
    C.check(rep and len(rep["markers"]) == 6 and all(
        set(m) >= {"marker", "class", "cutoff_hz", "region2_rms_mm"} for m in rep["markers"]) and
        any(isinstance(m["region2_rms_mm"], float) and m["region2_rms_mm"] > 0 for m in rep["markers"]),
        "profile: 6 markers with class, cut-off and a region-2 RMS > 0")
    C.check(out_s.count("\n") == 8, "profile table: title, header, 6 rows")

    err_run(d, ["reset", "nope"], 1, "stream: no stream 'nope'")
    err_run(d, ["profile", "nope"], 1, "stream: no stream 'nope'")
    err_run(d, ["config", "get", "c", "NoSuch"], 1, "marker")
    err_run(d, ["config", "set", "c", "Neck", "cutoff_hz", "-1"], 1, "cutoff_hz")
    err_run(d, ["config", "set", "c", "Neck", "class", "wirst"], 1, "class")
    r = subprocess.run([CTL, "--endpoint", d.control, "--timeout", "60000", "--json", "reset", "nope"],
                       capture_output=True, text=True, timeout=120)
    C.check(r.returncode == 1 and json.loads(r.stdout)["ok"] is False, "--json of an error: the reply, exit 1")

    nodir = tempfile.mkdtemp(prefix="mocap-ctl-none-")
    t0 = time.monotonic()
    err_run(d, ["status"], 1, "no reply within 3000 ms", endpoint="ipc://%s/none" % nodir)
    C.check(time.monotonic() - t0 >= 2.9, "no daemon: waited the default 3000 ms")
    err_run(d, ["status"], 1, "no reply within 200 ms", endpoint="ipc://%s/none" % nodir, timeout=200)
    os.rmdir(nodir)
    for args, text in [([], "no command"), (["stauts"], "unknown command 'stauts'"),
                       (["reset"], "needs STREAM"), (["status", "x"], "unexpected argument"),
                       (["config", "get", "c"], "config get"), (["config", "set", "c", "Neck", "cutoff_hz"], "config set"),
                       (["config", "set", "c", "Neck", "cutoff_hz", "fast"], "expected a number"),
                       (["config", "set", "c", "Neck", "colour", "red"], "unknown key 'colour'"),
                       (["config", "frob"], "unknown subcommand"), (["--timeout", "0", "status"], "--timeout"),
                       (["--bogus", "status"], "unknown option '--bogus'"), (["--timeout"], "needs a value")]:
        err_run(d, args, 2, text)
    feed.terminate()
    feed.wait(60)
    sub.terminate()
    sub.wait(60)


d = Daemon()
try:
    run(d)
finally:
    d.stop()
C.done()
