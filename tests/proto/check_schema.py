#!/usr/bin/python3
"""tests/proto/check_schema.py — validate every sample message printed by proto_msg_samples
against proto/schema/<kind>.json (JSON Schema draft 2020-12, python3-jsonschema), check the topic
of each sample, and check that each schema is not vacuous: a copy of a sample with a required
field removed, or "v" changed to 2, must be rejected.

usage: check_schema.py SAMPLES_EXE SCHEMA_DIR   (exit 0 ok, 1 failures, 77 skip)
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
out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
failures = 0
checked = {}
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
for k in want_kinds:
    if k not in checked:
        fail(f"no sample of {k}")
print("validated:", ", ".join(f"{k} x{n}" for k, n in sorted(checked.items())))
print("failures:", failures)
sys.exit(1 if failures else 0)
