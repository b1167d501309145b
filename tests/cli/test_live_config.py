#!/usr/bin/python3
"""The shipped default config (systemd/mocapd.json) and the generated systemd unit.
- `mocapd --check-config --config systemd/mocapd.json` exits 0 and says ok;
- the file holds every key at its default: it equals the effective config a daemon started
  without any config reports (`mocap-ctl config`), after the file's loopback endpoints are put in;
- the endpoints are the loopback defaults tcp://127.0.0.1:5570/5571/5572;
- the unit has the directives the service contract names, and when systemd-analyze is installed,
  `systemd-analyze security --offline=true` rates its overall exposure <= 1.0 (issue 17).
Usage: test_live_config.py MOCAPD CONFIG UNIT
"""
import json
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, Daemon  # noqa: E402

mocapd, config, unit = sys.argv[1:4]
C = Checks("live-default-config")

r = subprocess.run([mocapd, "--check-config", "--config", config], capture_output=True, text=True,
                   timeout=60)
C.check(r.returncode == 0 and r.stdout.strip().endswith(": ok"), "mocapd --check-config on %s"
        % os.path.basename(config), (r.stdout + r.stderr).strip())
with open(config) as f:
    cfg = json.load(f)
C.check(cfg.get("ingest") == ["tcp://127.0.0.1:5570"] and cfg.get("publish") == "tcp://127.0.0.1:5571"
        and cfg.get("control") == "tcp://127.0.0.1:5572", "loopback default endpoints")
d = Daemon()
try:
    eff = d.ctl_json("config")
finally:
    d.stop()
C.check(eff is not None and eff.get("ok") is True, "mocap-ctl config of a default daemon")
if eff:
    e = eff["config"]
    e["ingest"], e["publish"], e["control"] = cfg["ingest"], cfg["publish"], cfg["control"]
    diff = sorted(set(e) ^ set(cfg)) + sorted(k for k in set(e) & set(cfg) if e[k] != cfg[k])
    C.check(not diff, "every key of the effective default config, at its default value",
            "differs: %s" % diff)

with open(unit) as f:
    text = f.read()
for directive in ["Type=notify", "WatchdogSec=10s", "Restart=on-failure", "DynamicUser=yes",
                  "ExecReload=/bin/kill -HUP $MAINPID", "ProtectSystem=strict", "ProtectHome=yes",
                  "PrivateTmp=yes", "PrivateDevices=yes", "NoNewPrivileges=yes",
                  "MemoryDenyWriteExecute=yes", "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6",
                  "SystemCallFilter=@system-service", "SystemCallArchitectures=native",
                  "RuntimeDirectory=mocapd", "CapabilityBoundingSet=\n", "PrivateUsers=yes",
                  "LoadCredential=mocapd:"]:
    C.check(directive in text, "unit has %s" % directive.strip())
m = re.search(r"^ExecStart=(\S+)/mocapd --config (\S+)/mocapd/mocapd.json$", text, re.M)
C.check(m is not None and "@SBINDIR@" not in text and "@SYSCONFDIR@" not in text, "ExecStart paths filled in from the prefix",
        m.group(0) if m else "")
sa = shutil.which("systemd-analyze")
if sa:
    tmp = os.path.join(d.dir + "-unit")
    os.makedirs(tmp, exist_ok=True)
    path = os.path.join(tmp, "mocapd.service")
    shutil.copy(unit, path)
    r = subprocess.run([sa, "security", "--offline=true", path], capture_output=True, text=True,
                       timeout=60)
    shutil.rmtree(tmp, ignore_errors=True)
    m = re.search(r"Overall exposure level for mocapd.service: ([0-9.]+)", r.stdout)
    C.check(m is not None and float(m.group(1)) <= 1.0, "systemd-analyze security exposure <= 1.0",
            m.group(0) if m else (r.stdout + r.stderr)[-300:])
else:
    print("skip systemd-analyze not installed")
C.done()
