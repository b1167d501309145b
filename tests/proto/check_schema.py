#!/usr/bin/python3
"""tests/proto/check_schema.py — validate every sample message printed by proto_msg_samples
against proto/schema/<kind>.json (JSON Schema draft 2020-12, python3-jsonschema), check the topic
of each sample, and check that each schema is not vacuous: a copy of a sample with a required
field removed, or "v" changed to 2, must be rejected.

usage: check_schema.py SAMPLES_EXE SCHEMA_DIR [--engine]   (exit 0 ok, 1 failures, 77 skip)
--engine: the samples come from the real engine (engine_samples.c): only published kinds are
expected, and the null rules and counters are checked on real data.
"""
import json
import os
import subprocess
import sys

try:
    import jsonschema
except ImportError:
    print("python3-jsonschema missing: skip")
    sys.exit(77)

exe, schema_dir = sys.argv[1], sys.argv[2]
engine = "--engine" in sys.argv[3:]
out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
failures = 0
checked = {}
counters = {}
frames = {}
validators = {}


def validator(kind):
    if kind not in validators:
        with open(os.path.join(schema_dir, kind + ".json")) as f:
            schema = json.load(f)
        jsonschema.Draft202012Validator.check_schema(schema)
        validators[kind] = jsonschema.Draft202012Validator(schema)
    return validators[kind]


def fail(msg):
    global failures
    failures += 1
    print("FAIL", msg)


for line in out.splitlines():
    kind, topic, text = line.split("\t", 2)
    try:
        msg = json.loads(text)
    except ValueError as e:
        fail(f"{kind}: not JSON ({e}): {text[:200]}")
        continue
    v = validator(kind)
    errs = list(v.iter_errors(msg))
    for e in errs:
        fail(f"{kind}: {e.message} at {list(e.path)} in {text[:200]}")
    checked[kind] = checked.get(kind, 0) + 1
    # topic of published messages
    if topic != "-":
        t = msg["type"]
        if t == "frame":
            want = ("frame." if msg["tier"] == "live" else "settled.") + msg["stream"]
        elif t == "spectrum":
            want = "spectrum." + msg["stream"] + "." + msg["marker"]
        elif t == "stats":
            want = "stats"
        else:
            want = t + "." + msg["stream"]
        if topic != want:
            fail(f"{kind}: topic {topic!r}, want {want!r}")
    if engine:
        # counters: n grows by one per topic, from 1
        last = counters.get(topic, 0)
        if msg.get("n") is not None and msg["n"] != last + 1:
            fail(f"{topic}: n {msg['n']} after {last}")
        counters[topic] = msg.get("n", 0)
        if kind == "frame":
            frames.setdefault(msg["tier"], {})[msg["seq"]] = msg
    # the schema must reject a broken copy
    if kind != "config":
        required = v.schema.get("required", [])
        for key in required:
            broken = dict(msg)
            del broken[key]
            if v.is_valid(broken):
                fail(f"{kind}: schema accepts a message without {key!r}")
        broken = dict(msg)
        broken["v"] = 2
        if v.is_valid(broken):
            fail(f"{kind}: schema accepts v=2")
    else:
        broken = dict(msg)
        broken["sdft"] = dict(msg["sdft"], windw_s=4)
        if v.is_valid(broken):
            fail("config: schema accepts an unknown key")

want_kinds = ["stream", "frame", "bands", "spectrum", "event", "stats",
              "ingest_stream", "ingest_frame", "ingest_end", "config"]
if engine:
    want_kinds = ["stream", "frame", "bands", "spectrum", "event"]
for k in want_kinds:
    if k not in checked:
        fail(f"no sample of {k}")
if engine:
    # engine_samples.c: 600 frames; marker 3 misses 100..109 (filled) and 300..399 (null);
    # marker 1 misses one coordinate at 200 (filled)
    for tier in ("live", "settled"):
        fr = frames.get(tier, {})
        if sorted(fr) != list(range(600)):
            fail(f"{tier}: seqs are not 0..599 exactly once ({len(fr)} frames)")
            continue
        want_raw = tier == "live"  # output.raw defaults to true; raw is live-tier only
        if ("raw" in fr[0]) != want_raw:
            fail(f"{tier}: raw fields {'missing' if want_raw else 'present'}")
        if not all(fr[i]["filled"][3] for i in range(100, 110)):
            fail(f"{tier}: marker 3 not flagged filled over 100..109")
        if not fr[200]["filled"][1] or fr[200]["pos"][1] is None:
            fail(f"{tier}: marker 1 at seq 200 should be filled, not null")
        if not all(fr[i]["pos"][3] is None for i in range(300, 400)):
            fail(f"{tier}: marker 3 not null over the long gap 300..399")
        if any(fr[i]["pos"][0] is None for i in range(600)):
            fail(f"{tier}: marker 0 has a null position")
        # PROTOCOL.md: speed/accel are null exactly where the position is null
        for i in range(600):
            for m, p in enumerate(fr[i]["pos"]):
                if (p is None) != (fr[i]["speed"][m] is None) or \
                        (p is None) != (fr[i]["accel"][m] is None):
                    fail(f"{tier} seq {i} marker {m}: pos/speed/accel nulls disagree")
    print("engine checks: tiers, seqs, filled and null flags")
print("validated:", ", ".join(f"{k} x{n}" for k, n in sorted(checked.items())))
print("failures:", failures)
sys.exit(1 if failures else 0)
