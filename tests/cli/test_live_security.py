#!/usr/bin/python3
"""Our clients with CURVE end to end (issue 17 point 2), against the real mocapd with `security`:
- mocap-ctl keygen writes OUT (mode 0600: public + secret) and OUT.pub (0644), prints the public
  line, refuses to overwrite (exit 1, files unchanged);
- mocap-feed --server-key --key (feed key) -> mocapd -> mocap-sub --server-key --key (read key)
  records the frames (NDJSON, count exact);
- mocap-ctl: status with the read key (exit 0); config set with the read key refused (exit 1,
  "needs the admin role"), with the admin key done; a feed key on control gets no reply (exit 1);
  mocap-enliven profile --endpoint with the read key gets the profile;
- usage and key-file errors: --key without --server-key (exit 2), a group-readable key pair
  (exit 1, "chmod 600"), a malformed --server-key file (exit 1, file:line).
"""
import json
import os
import stat
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "live"))
from liveutil import Checks, exe  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "daemon"))
import dutil  # noqa: E402

C0 = Checks("live-security")


class _C:
    def check(self, cond, what, detail=""):
        return C0.check(cond, what, str(detail)[:400] if detail else "")

    def finish(self):
        C0.finish()


C = _C()
tmp = tempfile.mkdtemp(prefix="mocap-sec-cli-")
CTL, FEED, SUB = exe("mocap-ctl"), exe("mocap-feed"), exe("mocap-sub")


def run(args, timeout=60):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout)


keys = {}
for name in ("server", "feed", "read", "admin"):
    out = os.path.join(tmp, name + ".key")
    r = run([CTL, "keygen", out])
    with open(out + ".pub") as f:
        pubtext = f.read()
    pub = [ln.split()[1] for ln in pubtext.splitlines() if ln.startswith("public ")][0]
    keys[name] = (out, out + ".pub", pub)
    if name == "server":
        C.check(r.returncode == 0 and r.stdout == "public %s\n" % pub, "keygen: exit 0, prints the public line",
                (r.returncode, r.stdout, r.stderr))
        C.check(stat.S_IMODE(os.stat(out).st_mode) == 0o600, "keygen: key pair mode 0600",
                oct(os.stat(out).st_mode))
        C.check(stat.S_IMODE(os.stat(out + ".pub").st_mode) == 0o644, "keygen: .pub mode 0644")
        with open(out) as f:
            before = f.read()
        C.check("secret " in before and len(pub) == 40, "keygen: the pair file holds both lines")
        r = run([CTL, "keygen", out])
        with open(out) as f:
            after = f.read()
        C.check(r.returncode == 1 and "not overwritten" in r.stderr and after == before,
                "keygen: refuses to overwrite (exit 1, file unchanged)", r.stderr)

with open(os.path.join(tmp, "clients.keys"), "w") as f:
    for role in ("feed", "read", "admin"):
        f.write("%s %s %s's key\n" % (role, keys[role][2], role))

# a small recording: 3 markers, 240 frames at 120 Hz
csv_path = os.path.join(tmp, "sec.csv")
with open(csv_path, "w") as f:
    f.write("time," + ",".join("%s_%s" % (m, a) for m in ("HipsS", "WristS", "HandS") for a in "xyz") + "\n")
    for i in range(240):
        t = i / 120.0
        f.write("%.17g," % t + ",".join("%.6f" % (100 * m + 10 * (i % 17) + a) for m in range(3)
                                          for a in range(3)) + "\n")


def keyargs(role):
    return ["--server-key", keys["server"][1], "--key", keys[role][0]]


cfg = {"security": {"server_key": keys["server"][0], "clients": os.path.join(tmp, "clients.keys")},
       "idle_timeout_s": 0}
adm = keys["admin"]
adm_sec = [ln.split()[1] for ln in open(adm[0]).read().splitlines() if ln.startswith("secret ")][0]
d = dutil.Daemon(config=cfg, curve=(keys["server"][2], adm[2], adm_sec))
try:
    rec = os.path.join(tmp, "rec.ndjson")
    sub = subprocess.Popen([SUB, "--endpoint", d.publish, "--topic", "frame.sec", "--count", "50",
                            "--ndjson", "-o", rec] + keyargs("read"), stderr=subprocess.PIPE, text=True)
    feed = subprocess.Popen([FEED, "--endpoint", d.ingest, "--stream", "sec", "--loop", "--speed", "4",
                             csv_path] + keyargs("feed"), stderr=subprocess.PIPE, text=True)
    try:
        sub_rc = sub.wait(timeout=60)
    except subprocess.TimeoutExpired:
        sub.kill()
        sub_rc = sub.wait()
    lines = open(rec).read().splitlines() if os.path.exists(rec) else []
    frames = [json.loads(ln) for ln in lines if json.loads(ln)["topic"] == "frame.sec"]
    C.check(sub_rc == 0 and len(frames) == 50, "feed key -> mocapd -> read key: mocap-sub recorded 50 frames",
            (sub_rc, len(frames), sub.stderr.read()[:300]))
    C.check(frames and frames[0]["msg"]["stream"] == "sec", "the frames are the feeder's stream")

    # (mocap-ctl takes its options before the command word)
    r = run([CTL, "--endpoint", d.control, "--timeout", "60000", "--json"] + keyargs("read") + ["status"])
    C.check(r.returncode == 0 and json.loads(r.stdout).get("ok") is True, "mocap-ctl status with the read key",
            r.stderr)
    r = run([CTL, "--endpoint", d.control, "--timeout", "60000"] + keyargs("read") + ["config", "set", "sec", "WristS", "cutoff_hz", "3"])
    C.check(r.returncode == 1 and "needs the admin role" in r.stderr, "mocap-ctl config set with the read key refused",
            (r.returncode, r.stderr))
    r = run([CTL, "--endpoint", d.control, "--timeout", "60000", "--json"] + keyargs("admin") +
            ["config", "set", "sec", "WristS", "cutoff_hz", "3"])
    C.check(r.returncode == 0 and json.loads(r.stdout).get("cutoff_hz") == 3,
            "mocap-ctl config set with the admin key", (r.returncode, r.stdout, r.stderr))
    r = run([CTL, "--endpoint", d.control, "--timeout", "1500"] + keyargs("feed") + ["status"])
    C.check(r.returncode == 1 and "no reply" in r.stderr, "mocap-ctl with a feed key: no reply (exit 1)",
            (r.returncode, r.stderr))
    r = run([CTL, "--endpoint", d.control, "--timeout", "1500", "status"])
    C.check(r.returncode == 1 and "no reply" in r.stderr, "mocap-ctl without keys: no reply (exit 1)",
            (r.returncode, r.stderr))
    prof = os.path.join(tmp, "profile.json")
    r = run([exe("mocap-enliven"), "profile", "--endpoint", d.control, "--publish-endpoint", d.publish,
             "--stream", "sec", "--listen", "0.2", "-o", prof] + keyargs("read"))
    C.check(r.returncode == 0 and os.path.exists(prof), "mocap-enliven profile --endpoint with the read key",
            (r.returncode, r.stderr[:300]))
    # mocap-web: its publish connection with a feed key is refused (counted), with a read key not
    web = exe("mocap-web")
    if os.path.exists(web):
        st = d.subscriber("stats")

        def refused_total(until):
            got = dutil.collect(st, lambda out: any(t == "stats" and until(json.loads(b)) for t, b in out),
                                timeout=60)
            ms = [json.loads(b) for t, b in got if t == "stats"]
            return ms[-1].get("refused", {}) if ms else {}

        base = refused_total(lambda m: True)
        for role, want_refused in (("feed", True), ("read", False)):
            w = subprocess.Popen([web, "--endpoint", d.publish, "--control", d.control, "--listen",
                                  "127.0.0.1:0"] + keyargs(role), stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
            line = w.stdout.readline()
            if want_refused:
                r = refused_total(lambda m: m.get("refused", {}).get("wrong_role", 0) > base.get("wrong_role", 0))
                C.check("listening on" in line and r.get("wrong_role", 0) > base.get("wrong_role", 0),
                        "mocap-web with a feed key: refused on the publish socket (counted)", (line, r, base))
                base = r
            else:
                # three more stats messages with the read key's relay connected: no new refusal
                got = dutil.collect(st, lambda out: sum(t == "stats" for t, _ in out) >= 3, timeout=60)
                ms = [json.loads(b) for t, b in got if t == "stats"]
                r = ms[-1].get("refused", {}) if len(ms) >= 3 else None
                C.check("listening on" in line and r == base and w.poll() is None,
                        "mocap-web with a read key: connected, nothing refused", (line, r, base))
            w.terminate()
            w.wait(timeout=60)
        st.close(0)
    feed.terminate()
    feed.wait(timeout=60)
finally:
    C.check(d.stop() == 0, "daemon exits 0")

r = run([CTL, "--key", keys["read"][0], "status"])
C.check(r.returncode == 2 and "--key needs --server-key" in r.stderr, "--key alone: usage error (exit 2)", r.stderr)
os.chmod(keys["read"][0], 0o640)
r = run([SUB, "--count", "1"] + keyargs("read"))
C.check(r.returncode == 1 and "chmod 600" in r.stderr and keys["read"][0] in r.stderr,
        "a group-readable key pair: exit 1 naming the file", r.stderr)
bad = os.path.join(tmp, "bad.pub")
with open(bad, "w") as f:
    f.write("# x\npublik %s\n" % keys["server"][2])
r = run([FEED, "--server-key", bad, "--key", keys["feed"][0], csv_path])
C.check(r.returncode == 1 and "%s:2: expected 'public KEY'" % bad in r.stderr,
        "a malformed --server-key file: exit 1 naming file:line", r.stderr)
for tool in ("mocap-feed", "mocap-sub", "mocap-ctl"):
    h = run([exe(tool), "--help"]).stdout
    C.check("--server-key FILE" in h and "--key FILE" in h, "%s --help lists --server-key and --key" % tool)
C.finish()
