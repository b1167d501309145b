#!/usr/bin/python3
"""The man pages in doc/ tell the truth about the tools and the config:
- every long option a tool lists in its --help appears in its page as *--option*;
- every key of the default config (systemd/mocapd.json; per-class keys as
  classes.NAME.KEY) appears in mocapd.conf.5.scd, and so does every default class name;
- with scdoc installed, every page converts without error.
Usage: test_live_docs.py (MOCAP_SOURCE_ROOT / MOCAP_BUILD_ROOT from the test env)
"""
import json
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import SOURCE, Checks, exe  # noqa: E402

C = Checks("live-docs")
DOC = os.path.join(SOURCE, "doc")


def page(name):
    with open(os.path.join(DOC, name + ".scd")) as f:
        return f.read()


for tool, man in (("mocapd", "mocapd.8"), ("mocap-feed", "mocap-feed.1"), ("mocap-sub", "mocap-sub.1"),
                  ("mocap-ctl", "mocap-ctl.1"), ("mocap-clean", "mocap-clean.1"),
                  ("mocap-synth", "mocap-synth.1"), ("mocap-convert", "mocap-convert.1")):
    h = subprocess.run([exe(tool), "--help"], capture_output=True, text=True, timeout=60).stdout
    opts = sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", h)))
    text = page(man)
    missing = [o for o in opts if "*%s*" % o not in text]
    C.check(opts and not missing, "%s: %d options of --help documented" % (man, len(opts)),
            "missing %s" % missing)

with open(os.path.join(SOURCE, "systemd", "mocapd.json")) as f:
    cfg = json.load(f)
keys = []
for k, v in cfg.items():
    if k == "classes":
        for cls in v.values():
            keys += ["classes.*_NAME_*.%s" % x for x in cls]
    elif k == "markers":
        keys += ["markers.*_NAME_*.class", "markers.*_NAME_*.cutoff_hz"]
    elif isinstance(v, dict):
        keys += ["%s.%s" % (k, x) for x in v]
    else:
        keys.append(k)
conf = page("mocapd.conf.5")
missing = sorted({k for k in keys if "*%s*" % k not in conf})
C.check(not missing, "mocapd.conf.5: all %d config keys documented" % len(set(keys)), "missing %s" % missing)
missing = [c for c in cfg["classes"] if not re.search(r"^\|  %s$" % c, conf, re.M)]
C.check(not missing, "mocapd.conf.5: the %d default classes in the table" % len(cfg["classes"]),
        "missing %s" % missing)
sc = shutil.which("scdoc")
if sc:
    for name in sorted(os.listdir(DOC)):
        if name.endswith(".scd"):
            with open(os.path.join(DOC, name), "rb") as f:
                r = subprocess.run([sc], stdin=f, capture_output=True, timeout=60)
            C.check(r.returncode == 0 and r.stdout.startswith(b".\\\""), "scdoc %s" % name,
                    r.stderr.decode()[:200])
C.done()
