#!/usr/bin/python3
"""mocap-clean end to end on a mocap-synth recording (with occlusion holes):
every NDJSON message validates against proto/schema/<type>.json, topics match the message,
counts per topic are as the engine promises (one frame and one settled message per input frame,
one bands message every 12 frames at 120 Hz, spectrum rows of the requested marker once its window
is full), n counts 1, 2, 3 ... per topic, seq runs 0..F-1 in order per tier, start first and end
last; --csv gives one row per frame with the same numbers as the NDJSON of its tier; two inputs
become two streams; -o onto a FIFO writes in place (a device or FIFO is never replaced by a
renamed temporary file). Usage: check_clean.py MOCAP_SYNTH MOCAP_CLEAN SCHEMA_DIR
"""
import collections
import json
import math
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

try:
    import jsonschema
except ImportError:
    print("python3-jsonschema missing: skip")
    sys.exit(77)

synth, clean, schema_dir = sys.argv[1:4]
check = pyutil.Checks(quiet=True)


validators = {}


def validate(msg):
    kind = msg.get("type")
    if kind not in validators:
        with open(os.path.join(schema_dir, kind + ".json")) as f:
            validators[kind] = jsonschema.Draft202012Validator(json.load(f))
    errs = list(validators[kind].iter_errors(msg))
    return errs[0].message if errs else None


RATE, SECONDS = 120, 12
F = RATE * SECONDS
with tempfile.TemporaryDirectory() as tmp:
    rec = os.path.join(tmp, "signer.csv")
    subprocess.run([synth, "--duration", str(SECONDS), "--gaps", "--seed", "7", "-o", rec], check=True)
    out = subprocess.run([clean, rec, "--ndjson", "--spectrum", "Hips", "-q"], check=True,
                         capture_output=True, text=True).stdout
    lines = out.splitlines()
    by_topic = collections.defaultdict(list)
    bad_schema = 0
    for ln in lines:
        d = json.loads(ln)
        topic, msg = d["topic"], d["msg"]
        e = validate(msg)
        if e:
            bad_schema += 1
            if bad_schema < 5:
                print("schema:", topic, e)
        by_topic[topic].append(msg)
        t = msg["type"]
        want = {"frame": ("settled" if msg.get("tier") == "settled" else "frame") + ".signer",
                "stream": "stream.signer", "bands": "bands.signer", "event": "event.signer",
                "spectrum": "spectrum.signer." + str(msg.get("marker"))}.get(t)
        if want != topic:
            bad_schema += 1
            print("topic", topic, "for", t)
    check(bad_schema == 0, "%d messages fail their schema or topic (of %d)" % (bad_schema, len(lines)))
    print("validated %d messages against their schemas" % len(lines))
    check(len(by_topic["stream.signer"]) == 1, "one stream message")
    check(json.loads(lines[0])["topic"] == "stream.signer", "stream message first")
    for tier in ("frame.signer", "settled.signer"):
        msgs = by_topic[tier]
        check(len(msgs) == F, "%s: %d messages, want %d" % (tier, len(msgs), F))
        check([m["seq"] for m in msgs] == list(range(F)), "%s: seq 0..F-1 in order" % tier)
    bands = by_topic["bands.signer"]
    check(len(bands) == F // 12, "bands: %d, want %d" % (len(bands), F // 12))
    check(all(b["seq"] == 12 * i + 11 for i, b in enumerate(bands)), "bands every 12 frames")
    full = [b for b in bands if b["seq"] + 1 >= 480]
    check(all(b["region1"][0] is not None for b in full), "Hips bands once the window is full")
    check(all(b["region1"][0] is None for b in bands if b["seq"] + 1 < 480), "bands null before")
    spec = by_topic["spectrum.signer.Hips"]
    check(len(spec) == len(full), "spectrum rows %d, want %d" % (len(spec), len(full)))
    check(all(len(s["amp"]["x"]) == 241 for s in spec), "241 bins per axis")
    for topic, msgs in by_topic.items():
        check([m["n"] for m in msgs] == list(range(1, len(msgs) + 1)), "%s: n counts 1.." % topic)
    ev = by_topic["event.signer"]
    kinds = collections.Counter(e["kind"] for e in ev)
    check(ev[0]["kind"] == "start" and ev[-1]["kind"] == "end", "start first, end last")
    check(kinds["filled"] >= 1 and kinds["gap"] >= 1 and kinds["reset"] >= 1,
          "synth --gaps gives filled, gap and reset events: %s" % dict(kinds))
    filled = sum(sum(1 for f in m["filled"] if f) for m in by_topic["frame.signer"])
    check(filled > 0, "some samples flagged filled (%d)" % filled)
    nulls = sum(sum(1 for p in m["pos"] if p is None) for m in by_topic["frame.signer"])
    check(nulls >= 120 - 30, "the 1 s hole publishes null (%d null samples)" % nulls)
    check(all("raw" in m and "raw_speed" in m for m in by_topic["frame.signer"]), "live frames carry raw")

    # CSV of each tier carries the same numbers as the NDJSON of that tier.
    stream = by_topic["stream.signer"][0]
    nm = len(stream["markers"])
    for tier, topic in (("settled", "settled.signer"), ("live", "frame.signer")):
        csv = subprocess.run([clean, rec, "--csv", "--tier", tier, "-q"], check=True,
                             capture_output=True, text=True).stdout.splitlines()
        check(len(csv) == F + 1, "csv %s rows %d, want %d" % (tier, len(csv) - 1, F))
        hdr = csv[0].split(",")
        check(len(hdr) == 1 + 5 * nm and hdr[1] == stream["markers"][0] + "_x"
              and hdr[5] == stream["markers"][0] + "_accel", "csv header layout")
        worst = 0.0
        for row, m in zip(csv[1:], by_topic[topic]):
            cells = row.split(",")
            for k in range(nm):
                p = m["pos"][k]
                got = cells[1 + 5 * k: 4 + 5 * k]
                if p is None:
                    if any(got):
                        worst = math.inf
                    continue
                for a in range(3):
                    worst = max(worst, abs(float(got[a]) - p[a]))
                sp = m["speed"][k]
                if sp is not None:
                    worst = max(worst, abs(float(cells[4 + 5 * k]) - sp) / max(1.0, abs(sp)))
        check(worst <= 1e-9, "csv %s equals ndjson %s (max diff %.3g)" % (tier, topic, worst))

    # Two inputs: two streams with distinct names, in one output.
    rec2 = os.path.join(tmp, "other.csv")
    subprocess.run([synth, "--duration", "5", "--markers", "22", "-o", rec2], check=True)
    two = subprocess.run([clean, rec, rec2, "-q"], check=True, capture_output=True, text=True).stdout
    topics = collections.Counter(json.loads(ln)["topic"].split(".")[0] + "." +
                                 json.loads(ln)["topic"].split(".")[1] for ln in two.splitlines())
    check(topics["frame.signer"] == F and topics["frame.other"] == 600, "two streams: %s" % dict(topics))

    # -o onto a FIFO (as onto /dev/null): written in place, never replaced by a renamed file;
    # the reader gets the same bytes as stdout does, and a regular -o file holds them too.
    fifo = os.path.join(tmp, "out.fifo")
    os.mkfifo(fifo)
    got = os.path.join(tmp, "from_fifo")
    with open(got, "wb") as sink:  # the reader drains into a file: no pipe to fill up
        reader = subprocess.Popen(["cat", fifo], stdout=sink)
        rc = subprocess.run([clean, rec2, "-q", "-o", fifo], timeout=60).returncode
        reader.wait(timeout=60)
    with open(got) as f:
        piped = f.read()
    check(rc == 0 and os.path.exists(fifo) and os.path.stat.S_ISFIFO(os.stat(fifo).st_mode),
          "-o FIFO: exit %d, still a FIFO" % rc)
    direct = subprocess.run([clean, rec2, "-q"], check=True, capture_output=True, text=True).stdout
    check(piped == direct and len(direct) > 0, "-o FIFO: the same %d bytes as stdout" % len(direct))
    outf = os.path.join(tmp, "out.ndjson")
    subprocess.run([clean, rec2, "-q", "-o", outf], check=True)
    with open(outf) as f:
        check(f.read() == direct, "-o FILE: the same bytes as stdout")
    check(not [n for n in os.listdir(tmp) if ".tmp." in n], "no temporary files left")

    # Frames read ahead on a second thread (the default on a machine with 2+ CPUs) or in the
    # cleaning thread (MOCAP_READ_AHEAD=off): the same bytes, for --ndjson, --csv and --elan;
    # and a file that fails mid-way: the same message and exit status both ways.
    serial = dict(os.environ, MOCAP_READ_AHEAD="off")
    for mode in (["--ndjson", "--spectrum", "Hips"], ["--csv"]):
        a = subprocess.run([clean, rec, "-q"] + mode, check=True, capture_output=True).stdout
        b = subprocess.run([clean, rec, "-q"] + mode, check=True, capture_output=True,
                           env=serial).stdout
        check(a == b and len(a) > 0, "%s: %d bytes read ahead, %d without (equal)" %
              (mode[0], len(a), len(b)))
    for tag, env in (("ahead", None), ("serial", serial)):
        d = os.path.join(tmp, "elan_" + tag)
        os.mkdir(d)
        subprocess.run([clean, rec, "-q", "--elan", "-o", d], check=True, env=env)
    for name in sorted(os.listdir(os.path.join(tmp, "elan_ahead"))):
        with open(os.path.join(tmp, "elan_ahead", name), "rb") as f1, \
                open(os.path.join(tmp, "elan_serial", name), "rb") as f2:
            # the URLs differ, and the date stamps when the two runs straddle a second
            stamp = lambda b: re.sub(rb'(date|DATE)="[^"]*"', b'\\1=""', b)
            same = stamp(f1.read().replace(b"elan_ahead", b"elan_serial")) == stamp(f2.read())
            check(same, "--elan %s: the same bytes read ahead or not" % name)
    with open(rec) as f:
        rows = f.read().splitlines()
    rows[1000] = rows[1000].replace(",", ",oops,", 1)  # frame 999: one column too many
    broken = os.path.join(tmp, "broken.csv")
    with open(broken, "w") as f:
        f.write("\n".join(rows) + "\n")
    ra = subprocess.run([clean, broken, "--csv", "-q", "-o", os.path.join(tmp, "b1.csv")],
                        capture_output=True, text=True)
    rs = subprocess.run([clean, broken, "--csv", "-q", "-o", os.path.join(tmp, "b2.csv")],
                        capture_output=True, text=True, env=serial)
    check(ra.returncode == 1 and rs.returncode == 1 and ra.stderr == rs.stderr and
          "broken.csv:1001" in ra.stderr,
          "a bad row: exit %d / %d, '%s' / '%s'" % (ra.returncode, rs.returncode,
                                                     ra.stderr.strip(), rs.stderr.strip()))

check.finish()
