#!/usr/bin/python3
"""tests/proto/check_doc.py — keep proto/PROTOCOL.md honest: the joint-class table between the
classes:begin/end markers must equal the default table of dsp/classes.c (order, names, cut-offs,
strengths, patterns; taken from the config dump printed by proto_msg_samples), and every JSON
example preceded by <!-- schema: NAME --> must validate against proto/schema/NAME.json.

usage: check_doc.py SAMPLES_EXE PROTOCOL_MD SCHEMA_DIR   (exit 0 ok, 1 failures, 77 skip)
"""
import json
import os
import re
import subprocess
import sys

try:
    import jsonschema
except ImportError:
    print("python3-jsonschema missing: skip")
    sys.exit(77)

exe, doc_path, schema_dir = sys.argv[1:4]
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL", msg)


out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout
config = None
for line in out.splitlines():
    kind, _, text = line.split("\t", 2)
    if kind == "config":
        config = json.loads(text)
doc = open(doc_path, encoding="utf-8").read()

# 1. class table
m = re.search(r"<!-- classes:begin.*?-->\n(.*?)<!-- classes:end -->", doc, re.S)
if not m:
    fail("no classes:begin/end block in PROTOCOL.md")
else:
    rows = [r for r in m.group(1).splitlines() if r.startswith("| ") and not r.startswith("| order")]
    want = list(config["classes"].items())
    if len(rows) != len(want):
        fail(f"class table has {len(rows)} rows, code has {len(want)} classes")
    for i, (row, (name, cls)) in enumerate(zip(rows, want)):
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        order, cname, fc, st, match = cells
        pats = re.findall(r"`([^`]*)`", match)
        if int(order) != i + 1 or cname.strip("`") != name:
            fail(f"row {i + 1}: {order} {cname}, code has {i + 1} {name}")
        if abs(float(fc) - cls["cutoff_hz"]) > 0 or abs(float(st) - cls["strength_deg"]) > 0:
            fail(f"{name}: doc cutoff {fc} strength {st}, code {cls['cutoff_hz']} {cls['strength_deg']}")
        if pats != cls["match"]:
            fail(f"{name}: doc patterns {pats}\n   code patterns {cls['match']}")
    print(f"class table: {len(rows)} rows compared")

# 2. schema-tagged examples
n = 0
for sm in re.finditer(r"<!-- schema: (\w+) -->\s*```json\n(.*?)```", doc, re.S):
    name, text = sm.group(1), sm.group(2)
    with open(os.path.join(schema_dir, name + ".json")) as f:
        v = jsonschema.Draft202012Validator(json.load(f))
    try:
        msg = json.loads(text)
    except ValueError as e:
        fail(f"example for {name} is not JSON: {e}")
        continue
    for e in v.iter_errors(msg):
        fail(f"example for {name}: {e.message} at {list(e.path)}")
    n += 1
print(f"examples validated: {n}")
if n < 9:
    fail(f"only {n} schema-tagged examples (want one per message kind: 9)")
sys.exit(1 if failures else 0)
