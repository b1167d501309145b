#!/usr/bin/python3
"""THE core guarantee of the live pipeline: a recording replayed with `mocap-feed --fast` through
the real mocapd and recorded with `mocap-sub --until-end` is byte-identical to `mocap-clean` of the
same file. Recording: mocap-synth --gaps, 20 s at 120 Hz, 20 markers (short gaps are filled, the
1 s gap is published as null and restarts the marker).

Recorders (all started and subscribed before the feed starts):
  A --ndjson, topics stream. frame. settled. bands. event. stats   vs  mocap-clean --ndjson
  B --ndjson, topic spectrum.rec.RightHand (+stats)                vs  mocap-clean --spectrum RightHand
  C --ndjson, all topics (default; the daemon then publishes the spectrum of every marker)
                                                                   vs  mocap-clean --spectrum all
  D --csv (settled tier), E --csv --tier live                      vs  mocap-clean --csv [--tier live]
  F --elan DIR --eaf                                               vs  mocap-clean --elan -o DIR --eaf
The ELAN CSV is the one comparison that is not byte-exact: ELAN cells have 6 fixed decimals, and
mocap-sub rounds numbers that crossed the wire with 12 significant digits, so a cell may differ
by one unit of the 6th decimal (tolerance 1.0000001e-6 absolute; the count of such cells is
printed); rows, header, tsconf and eaf (paths aside) must be identical.
Excluded, being live by nature: the `stats` topic (uptime, latency, counters at the moment) — it
is not in mocap-clean's output at all. `stream.<s>` lines: the first one must be byte-identical
(it is published when the stream starts, n 1); copies the daemon re-publishes for a subscriber that
joins later would differ only in "n", so any further copies are compared with "n" removed.
Everything else (frame, settled, bands, spectrum, event lines, their order within each topic, and
the line count) must match exactly. Tolerance: none (byte equality).
Usage: test_live_roundtrip.py   (MOCAP_BUILD_ROOT from meson's test env)
"""
import json
import os
import re
from decimal import Decimal
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon, exe, ndjson_lines, synth, topic_of, until, wait_for_line  # noqa: E402

C = Checks("live-roundtrip")
MARKER = "RightHand"


def split_stream(lines):
    """(stream lines, other non-stats lines), order kept."""
    st, rest = [], []
    for ln in lines:
        t = topic_of(ln)
        if t.startswith("stream."):
            st.append(ln)
        elif t != "stats":
            rest.append(ln)
    return st, rest


def without_n(line):
    d = json.loads(line)
    d["msg"].pop("n", None)
    return d


def compare(name, got, want):
    gs, gr = split_stream(got)
    ws, wr = split_stream(want)
    C.check(len(gr) == len(wr), "%s: %d frame/settled/bands/spectrum/event lines" % (name, len(gr)),
            "want %d" % len(wr))
    first_bad = next((i for i, (a, b) in enumerate(zip(gr, wr)) if a != b), None)
    C.check(first_bad is None and len(gr) == len(wr), "%s: every line byte-identical" % name,
            "" if first_bad is None else "line %d differs:\n  live  %s\n  clean %s"
            % (first_bad, gr[first_bad][:240], wr[first_bad][:240]))
    if ws:
        C.check(len(gs) >= 1 and gs[0] == ws[0], "%s: first stream message byte-identical" % name,
                gs[0][:200].decode() if gs else "none received")
        C.check(all(without_n(g) == without_n(ws[0]) for g in gs[1:]),
                "%s: %d re-published stream copies equal but for n" % (name, len(gs) - 1))


def main():
    d = Daemon()
    try:
        run(d)
    finally:
        d.stop()
    C.done()


def run(d):
    if True:
        rec = synth(d.path("rec.csv"), "--duration", "20", "--gaps", "--seed", "7")
        outs = {k: d.path("sub_%s.out" % k) for k in "ABCDE"}
        elan_live, elan_clean = d.path("elan_live"), d.path("elan_clean")
        os.mkdir(elan_live)
        os.mkdir(elan_clean)
        subs = {
            "F": d.sub(None, "--elan", elan_live, "--eaf", "--until-end"),
            "D": d.sub(outs["D"], "--csv", "--until-end"),
            "E": d.sub(outs["E"], "--csv", "--tier", "live", "--until-end"),
            "A": d.sub(outs["A"], "--ndjson", "--until-end", "--topic", "stream.", "--topic", "frame.",
                       "--topic", "settled.", "--topic", "bands.", "--topic", "event.", "--topic",
                       "stats"),
            "B": d.sub(outs["B"], "--ndjson", "--until-end", "--topic", "spectrum.rec." + MARKER,
                       "--topic", "stats"),
            "C": d.sub(outs["C"], "--ndjson", "--until-end"),
        }
        for k in "ABC":
            C.check(wait_for_line(outs[k], '"topic":"stats"'),
                    "recorder %s subscribed (got the daemon's first stats message)" % k)

        def all_connected():  # D, E, F write no stats: the daemon counts their connections
            return any(topic_of(ln) == "stats" and
                       json.loads(ln)["msg"].get("subscribers", {}).get("connected", 0) >= len(subs)
                       for ln in ndjson_lines(outs["A"]))
        C.check(until(all_connected, step=0.1), "the daemon counts all %d recorders connected" % len(subs))
        f = d.feed(rec, "--fast")
        C.check(f.returncode == 0 and f.stderr == "", "mocap-feed --fast exit 0, quiet",
                "rc %d %s" % (f.returncode, f.stderr.strip()))
        for k, p in subs.items():
            try:
                p.wait(120)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            err = p.stderr.read().decode()
            C.check(p.returncode == 0 and err == "", "recorder %s stopped at the end event, exit 0, "
                    "nothing missed" % k, "rc %s stderr %r" % (p.returncode, err[:300]))
        st = d.ctl("status")
        C.check(st.returncode == 0, "daemon healthy after the run")

    def clean(*args):
        r = subprocess.run([exe("mocap-clean"), "--quiet"] + list(args) + [rec], capture_output=True,
                           timeout=300)
        C.check(r.returncode == 0, "mocap-clean %s" % " ".join(args), r.stderr.decode()[:200])
        return r.stdout

    def lines(b):
        return b.split(b"\n")[:-1]

    clean_plain = lines(clean("--ndjson"))
    compare("A vs mocap-clean --ndjson", ndjson_lines(outs["A"]), clean_plain)
    clean_one = lines(clean("--ndjson", "--spectrum", MARKER))
    want_spec = [ln for ln in clean_one if topic_of(ln).startswith("spectrum.")]
    # The prefix also matches RightHandIndex1 & co. (ZeroMQ filters by prefix): keep the exact topic.
    got_b = [ln for ln in ndjson_lines(outs["B"]) if topic_of(ln) != "stats"]
    got_spec = [ln for ln in got_b if topic_of(ln) == "spectrum.rec." + MARKER]
    C.check(all(topic_of(ln).startswith("spectrum.rec." + MARKER) for ln in got_b),
            "B received only spectrum.rec.%s* topics (%d lines)" % (MARKER, len(got_b)))
    C.check(len(want_spec) > 100, "mocap-clean --spectrum %s: %d spectrum lines" % (MARKER, len(want_spec)))
    C.check(got_spec == want_spec, "B spectrum.rec.%s: %d lines byte-identical" % (MARKER, len(got_spec)),
            "want %d" % len(want_spec))
    compare("C (all topics) vs mocap-clean --spectrum all", ndjson_lines(outs["C"]),
            lines(clean("--ndjson", "--spectrum", "all")))
    for k, tier in (("D", "settled"), ("E", "live")):
        want = clean("--csv", "--tier", tier)
        with open(outs[k], "rb") as fh:
            got = fh.read()
        C.check(got == want and want.count(b"\n") == 2401,
                "%s --csv --tier %s: %d rows byte-identical to mocap-clean --csv" % (k, tier,
                                                                                     got.count(b"\n") - 1),
                "sizes %d vs %d" % (len(got), len(want)))
    clean("--elan", "-o", elan_clean, "--eaf")
    compare_elan(elan_live, elan_clean)


def compare_elan(live, clean):
    def read(p):
        with open(p) as fh:
            return fh.read()
    names = sorted(os.listdir(live))
    C.check(names == ["rec.csv", "rec.eaf", "rec_tsconf.xml"] and names == sorted(os.listdir(clean)),
            "F --elan: the same files %s" % names, str(sorted(os.listdir(clean))))
    if names != ["rec.csv", "rec.eaf", "rec_tsconf.xml"]:
        return
    for n in ("rec_tsconf.xml", "rec.eaf"):
        x = norm(read(os.path.join(live, n)).replace(live, "DIR"))
        y = norm(read(os.path.join(clean, n)).replace(clean, "DIR"))
        C.check(close(x, y), "F --elan: %s identical but for directory, creation date and the "
                "range digits of the data (one unit of the 6th decimal)" % n)
    a = read(os.path.join(live, "rec.csv")).splitlines()
    b = read(os.path.join(clean, "rec.csv")).splitlines()
    C.check(len(a) == len(b) == 2401 and a[0] == b[0], "F --elan: header and %d rows" % (len(a) - 1))
    off, worst, cells = 0, 0, 0
    for x, y in zip(a[1:], b[1:]):
        for u, v in zip(x.split(","), y.split(",")):
            cells += 1
            if u != v:
                off += 1
                worst = max(worst, units6(u, v))
    C.check(worst <= 1, "F --elan: %d cells, %d differ by one unit of the 6th decimal "
            "(max %d units)" % (cells, off, worst))


def units6(u, v):
    """Difference of two fixed-6-decimal numbers in units of the 6th decimal (exact, via Decimal)."""
    if "NaN" in (u, v):
        return 0 if u == v else 10 ** 9
    return int(abs(Decimal(u) - Decimal(v)) * 1000000)


def norm(text):
    return re.sub(r'(date|DATE)="[^"]*"', r'\1="-"', text)


def close(x, y):
    num = r"-?[0-9]+\.[0-9]{6}"
    if re.split(num, x) != re.split(num, y):
        return False
    return all(units6(u, v) <= 1 for u, v in zip(re.findall(num, x), re.findall(num, y)))


main()
