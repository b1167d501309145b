#!/usr/bin/python3
"""mocap-hub's command line, config errors, shipped config and systemd unit:
- --help / --version exit 0; an unknown option, a missing value, a bad endpoint, a bad --daemon,
  and mocap-feed's bad --endpoint lists (an empty item, a bad endpoint, more than 64)
  exit 2 with one line naming it;
- config errors exit 1 with one line: JSON syntax as FILE:line:column, a bad field by its path
  (daemons[1].publish), an unknown key by name, duplicate names, no daemon at all, security
  and insecure (mocapd's parser and messages), a daemon's server_key, and the local-endpoint rule
  under --check-config;
- systemd/mocap-hub.json passes --check-config;
- the generated unit has mocapd's hardening, and systemd-analyze security --offline rates it
  <= 1.0 (when systemd-analyze is installed).
Tolerance: exact messages (substrings)."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hubutil import HUB, Checks  # noqa: E402

C = Checks("hub-cli")
SRC = os.environ.get("MOCAP_SOURCE_ROOT") or os.path.join(os.path.dirname(__file__), "../..")
BUILD = os.environ.get("MOCAP_BUILD_ROOT") or os.path.join(SRC, "build")
tmp = tempfile.mkdtemp(prefix="mocap-hub-cli-")


def run(*args):
    return subprocess.run([HUB] + list(args), capture_output=True, text=True, timeout=60)


r = run("--help")
C.check(r.returncode == 0 and "--daemon" in r.stdout and "--config" in r.stdout, "--help exits 0")
C.check(all(k in r.stdout for k in ('"security"', '"server_key"', '"clients"', '"upstream_key"',
                                    'daemons[].server_key', '"insecure"', "feed|read|admin")),
        "--help names the CURVE config keys and roles", r.stdout)
r = run("--version")
C.check(r.returncode == 0 and re.match(r"^mocap-hub \d+\.\d+", r.stdout), "--version", r.stdout.strip())
for args, want in [(["--bogus"], "unknown option '--bogus'"), (["--config"], "option '--config' needs a value"),
                   (["--publish", "http://x"], "--publish: 'http://x' is not a tcp://"),
                   (["--daemon", "nonsense"], "--daemon: expected [NAME=]PUBLISH,CONTROL"),
                   (["--daemon", "bad name=ipc:///a,ipc:///b"], "--daemon: name 'bad name'"),
                   (["extra"], "unexpected argument 'extra'")]:
    r = run(*args)
    C.check(r.returncode == 2 and want in r.stderr and r.stderr.count("\n") == 1,
            "usage error %s -> exit 2, one line" % args, r.stderr.strip())

# mocap-feed's endpoint lists: an empty item or a bad endpoint in the list is a usage error
from hubutil import exe  # noqa: E402
for args, want in [(["-e", "tcp://a:1,,tcp://b:2"], "--endpoint: expected EP[,EP...] without empty items"),
                   (["-e", "tcp://a:1,"], "--endpoint: expected EP[,EP...]"),
                   (["-e", "tcp://a:1", "-e", "udp://b"], "--endpoint: 'udp://b' is not a tcp://"),
                   (["-e", ",".join("tcp://h:%d" % i for i in range(65))], "at most 64 in all")]:
    r = subprocess.run([exe("mocap-feed")] + args + ["x.csv"], capture_output=True, text=True, timeout=60)
    C.check(r.returncode == 2 and want in r.stderr, "mocap-feed %s -> exit 2" % " ".join(args)[:60],
            r.stderr.strip()[:200])

D = {"name": "a", "publish": "ipc:///tmp/x-pub", "control": "ipc:///tmp/x-ctl"}
cases = [
    ('{"daemons": [\n  {"name": "a",\n   "publish": }]}', "cfg.json:3:15: unexpected token"),
    (json.dumps({"daemons": [D, {"name": "b", "publish": "http://h", "control": "ipc:///c"}]}),
     "cfg.json: daemons[1].publish: endpoint \"http://h\" must start with tcp://"),
    (json.dumps({"daemons": [D], "pol_ms": 10}), "cfg.json: unknown key \"pol_ms\""),
    (json.dumps({"daemons": [D], "poll_ms": 5}), "cfg.json: poll_ms: expected an integer 10..60000"),
    (json.dumps({"daemons": [{"publish": "ipc:///p"}]}), "cfg.json: daemons[0]: \"control\" is missing"),
    (json.dumps({"daemons": [D, dict(D, publish="ipc:///o", control="ipc:///o2")]}),
     "daemons[1].name: 'a' is also daemons[0]'s"),
    (json.dumps({}), "no daemon to front"),
    (json.dumps({"daemons": [D], "security": {}}), "cfg.json: 'security.server_key' is missing (a key file path)"),
    (json.dumps({"daemons": [D], "security": {"server_key": "k", "clients": "c", "x": 1}}),
     "cfg.json: security: unknown key \"x\""),
    (json.dumps({"daemons": [D], "insecure": 1}), "cfg.json: 'insecure' must be a boolean"),
    (json.dumps({"daemons": [dict(D, server_key="")]}), "cfg.json: daemons[0].server_key: expected a key file path"),
    (json.dumps({"daemons": [dict(D, server_key="d.key")]}), "daemons[0].server_key: needs \"security\""),
    (json.dumps({"daemons": [D], "publish": "tcp://0.0.0.0:5581"}),
     "publish endpoint tcp://0.0.0.0:5581 is not loopback or ipc: refusing to run it without \"security\""),
    ('[1]', "cfg.json: the top level must be a JSON object"),
]
for text, want in cases:
    p = os.path.join(tmp, "cfg.json")
    with open(p, "w") as f:
        f.write(text)
    r = run("--config", p, "--check-config")
    err = r.stderr.replace(tmp + "/", "")
    C.check(r.returncode == 1 and want in err and err.count("\n") == 1, "config error -> exit 1: %s" % want,
            err.strip())
r = run("--config", os.path.join(tmp, "missing.json"))
C.check(r.returncode == 1 and "missing.json: No such file or directory" in r.stderr, "missing config file",
        r.stderr.strip())
r = run("--daemon", "ipc:///a,ipc:///b", "--check-config")
C.check(r.returncode == 0 and "(command line): ok, 1 daemon(s)" in r.stdout, "--daemon alone is a config",
        r.stdout.strip())
r = run("--daemon", "ipc:///%s/a,ipc:///%s/b" % (tmp, tmp), "--publish", "ipc:///nonexistent/dir/p",
        "--control", "ipc://%s/c" % tmp)
C.check(r.returncode == 1 and "publish: cannot bind ipc:///nonexistent/dir/p" in r.stderr,
        "an endpoint that cannot be bound: exit 1, said", r.stderr.strip()[-200:])

shipped = os.path.join(SRC, "systemd", "mocap-hub.json")
r = run("--config", shipped, "--check-config")
C.check(r.returncode == 0 and r.stdout.strip().endswith("ok, 1 daemon(s)"), "systemd/mocap-hub.json passes --check-config",
        (r.stdout + r.stderr).strip())
with open(shipped) as f:
    cfg = json.load(f)
C.check(cfg["daemons"][0]["publish"] == "tcp://127.0.0.1:5571" and cfg["daemons"][0]["control"] == "tcp://127.0.0.1:5572"
        and cfg["publish"] == "tcp://127.0.0.1:5581", "the shipped config fronts the local mocapd's default endpoints")

unit = os.path.join(BUILD, "systemd", "mocap-hub.service")
with open(unit) as f:
    text = f.read()
with open(os.path.join(BUILD, "systemd", "mocapd.service")) as f:
    dtext = f.read()
hard = [ln for ln in dtext.splitlines() if re.match(r"^(Protect|Private|Restrict|SystemCall|Capability|"
                                                    r"NoNewPrivileges|MemoryDeny|LockPersonality|IPAddress|"
                                                    r"DynamicUser|UMask|RemoveIPC|KeyringMode|DevicePolicy|ProcSubset)", ln)]
missing = [ln for ln in hard if ln not in text.splitlines()]
C.check(len(hard) > 25 and not missing, "the unit has every hardening line of mocapd.service (%d)" % len(hard),
        str(missing))
C.check("Type=notify" in text and "WatchdogSec=10s" in text and
        re.search(r"^ExecStart=/\S+/mocap-hub --config /\S+/mocapd/mocap-hub.json$", text, re.M),
        "Type=notify, watchdog, ExecStart with the prefix's paths")
C.check(re.search(r"^LoadCredential=mocap-hub:/\S+/mocapd/hub-keys$", text, re.M),
        "LoadCredential= hands the hub its CURVE keys directory")
sa = shutil.which("systemd-analyze")
if sa:
    d = os.path.join(tmp, "unit")
    os.makedirs(d)
    shutil.copy(unit, d)
    r = subprocess.run([sa, "security", "--offline=true", os.path.join(d, "mocap-hub.service")],
                       capture_output=True, text=True, timeout=60)
    m = re.search(r"Overall exposure level for mocap-hub.service: ([0-9.]+)", r.stdout)
    C.check(m is not None and float(m.group(1)) <= 1.0, "systemd-analyze security exposure <= 1.0",
            m.group(0) if m else (r.stdout + r.stderr)[-300:])
else:
    print("skip systemd-analyze not installed")
shutil.rmtree(tmp, ignore_errors=True)
C.done()
