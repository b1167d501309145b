#!/usr/bin/python3
"""tests/hub/test_hub_security.py - mocap-hub with CURVE (issue 19 point 3) in front of two CURVE
mocapd on ipc:// in a temp dir, pyzmq as the independent client:
- the hub is a CURVE client of its daemons (its own pair, admin on both; d0's public key from
  daemons[0].server_key, d1's from security.upstream_key): both come up in the hub's status;
- a read key subscribes through the hub and gets both daemons' frames;
- a client without CURVE, an unknown key and a client with the wrong server key get nothing on the
  hub's publish socket, a plain REQ no reply on its control socket; each is counted by reason in
  the hub's status ("refused") and logged once per peer (two tries of the unknown key: one line);
- read key on the hub's control: status, streams, config get, profile answered; config set and
  reset refused ("needs the admin role", counted as request_role), the daemon's cutoff unchanged;
  the admin key's config set through the hub reaches the daemon;
- mocap-sub --server-key --key (read key) records frames through the hub;
- the hub without security on a non-loopback endpoint refuses to start (exit 1, one line naming
  it), and so for a non-loopback daemon; nothing is bound or connected there.
Every wait is on a message or a reply. Run with /usr/bin/python3."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import zmq

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
import dutil  # noqa: E402
from hubutil import HUB, Checks, exe, until  # noqa: E402

C = Checks("hub-security")


def chk(cond, what, detail=""):
    return C.check(cond, what, "" if cond else str(detail)[:600])


MARKERS = ["M_A", "M_B"]
tmp = tempfile.mkdtemp(prefix="mocap-hub-sec-")


def keypair(name, mode=0o600):
    pub, sec = [k.decode() for k in zmq.curve_keypair()]
    path = os.path.join(tmp, name + ".key")
    with open(path, "w") as f:
        f.write("public %s\nsecret %s\n" % (pub, sec))
    os.chmod(path, mode)
    with open(path + ".pub", "w") as f:
        f.write("public %s\n" % pub)
    return {"pub": pub, "sec": sec, "path": path, "pubpath": path + ".pub"}


K = {n: keypair(n) for n in ("d0", "d1", "hub", "read", "admin", "feed", "stranger")}
with open(os.path.join(tmp, "daemon.clients"), "w") as f:
    f.write("admin %s the hub\nadmin %s\nfeed %s\n" % (K["hub"]["pub"], K["admin"]["pub"], K["feed"]["pub"]))
with open(os.path.join(tmp, "hub.clients"), "w") as f:
    f.write("read %s reader\nadmin %s operator\n" % (K["read"]["pub"], K["admin"]["pub"]))

ctx = zmq.Context()


def sock(kind, ep, client=None, server=None):
    s = ctx.socket(kind)
    s.setsockopt(zmq.LINGER, 0)
    if kind == zmq.REQ:  # a request that timed out (status polled every 500 ms) may be re-sent
        s.setsockopt(zmq.REQ_RELAXED, 1)
        s.setsockopt(zmq.REQ_CORRELATE, 1)
    if client:
        s.curve_serverkey = server.encode()
        s.curve_publickey = client["pub"].encode()
        s.curve_secretkey = client["sec"].encode()
    s.connect(ep)
    return s


def call(s, req, timeout=60000):  # ms; only a hung hub waits it out
    s.send_string(json.dumps(req))
    if not s.poll(timeout):
        return None
    return json.loads(s.recv_string())


daemons = []
hub = None
try:
    for i in range(2):
        cfg = {"security": {"server_key": K["d%d" % i]["path"], "clients": os.path.join(tmp, "daemon.clients")},
               "idle_timeout_s": 0}
        daemons.append(dutil.Daemon(config=cfg, workers=1,
                                    curve=(K["d%d" % i]["pub"], K["admin"]["pub"], K["admin"]["sec"])))
    hub_pub, hub_ctl = "ipc://%s/hub-pub" % tmp, "ipc://%s/hub-ctl" % tmp
    # (timeout_ms 5 s: a daemon slowed down by a loaded machine is not called down by mistake)
    hcfg = {"publish": hub_pub, "control": hub_ctl, "poll_ms": 100, "timeout_ms": 5000,
            "security": {"server_key": "hub.key", "clients": "hub.clients", "upstream_key": "d1.key.pub"},
            "daemons": [{"name": "d0", "publish": daemons[0].publish, "control": daemons[0].control,
                         "server_key": "d0.key.pub"},
                        {"name": "d1", "publish": daemons[1].publish, "control": daemons[1].control}]}
    hcfg_path = os.path.join(tmp, "hub.json")
    with open(hcfg_path, "w") as f:
        json.dump(hcfg, f)
    hub_log = open(os.path.join(tmp, "hub.log"), "w+")
    hub = subprocess.Popen([HUB, "--config", hcfg_path], stderr=hub_log)
    hp = K["hub"]["pub"]
    areq = sock(zmq.REQ, hub_ctl, K["admin"], hp)
    st = until(lambda: (lambda r: r if r and r.get("daemons_up") == 2 else None)(call(areq, {"cmd": "status"}, 500)),
               60, "the hub to see both CURVE daemons up")
    chk(st.get("daemons_up") == 2, "hub is a CURVE client of both daemons (per-daemon server_key, upstream_key)")
    chk(set(st.get("refused", {})) == {"unknown_key", "wrong_role", "not_curve", "bad_handshake",
                                           "request_role"}, "status has refusal counters by reason", st.get("refused"))

    rsub = sock(zmq.SUB, hub_pub, K["read"], hp)
    rsub.setsockopt(zmq.RCVHWM, 0)
    rsub.setsockopt_string(zmq.SUBSCRIBE, "frame.")
    bad = {"plain": sock(zmq.SUB, hub_pub),
           "unknown": sock(zmq.SUB, hub_pub, K["stranger"], hp),
           "wrongserver": sock(zmq.SUB, hub_pub, K["read"], K["d0"]["pub"])}
    for s in bad.values():
        s.setsockopt_string(zmq.SUBSCRIBE, "")
    plain_req = sock(zmq.REQ, hub_ctl)
    plain_req.send_string(json.dumps({"cmd": "status"}))
    unk_reqs = [sock(zmq.REQ, hub_ctl, K["stranger"], hp) for _ in range(2)]
    for s in unk_reqs:
        s.send_string(json.dumps({"cmd": "status"}))

    pushes = [sock(zmq.PUSH, d.ingest, K["feed"], K["d%d" % i]["pub"]) for i, d in enumerate(daemons)]
    seq = [0, 0]

    def feed(n):
        for i, p in enumerate(pushes):
            if seq[i] == 0:
                p.send_string(dutil.stream_msg("s%d" % i, MARKERS))
            for s in range(seq[i], seq[i] + n):
                p.send_string(dutil.frame_msg("s%d" % i, s, dutil.signal_pos(s, len(MARKERS))))
            seq[i] += n

    got = []

    def frames_of(name):
        return sum(t == "frame." + name for t, _ in got)

    def pump(want):
        """Feed 10 frames per daemon until the read subscriber holds want frames of each."""
        for _ in range(200):
            if frames_of("s0") >= want and frames_of("s1") >= want:
                return True
            feed(10)
            got.extend(dutil.collect(rsub, lambda out: len(out) >= 20, timeout=2.0))
        return False

    chk(pump(30), "read key through the hub: frames of both daemons",
            (frames_of("s0"), frames_of("s1")))

    def counts():
        r = call(areq, {"cmd": "status"})
        return (r or {}).get("refused", {})

    last = {}

    def counted():
        last.update(counts())
        # the 2 plain clients count as not_curve, or as bad_handshake when libzmq saw their
        # connection fail before it read the greeting's mechanism (seen once under load: not_curve
        # stayed 0 while the wrong-server-key client reconnected hundreds of times)
        return dict(last) if (last.get("unknown_key", 0) >= 3 and last.get("bad_handshake", 0) >= 1
                              and last.get("not_curve", 0) + last.get("bad_handshake", 0) >= 3) else None
    try:
        c = until(counted, 60, "the refusals to be counted")
    except TimeoutError:
        print("refused counters at the timeout:", last, flush=True)
        print(open(os.path.join(tmp, "hub.log")).read()[-3000:], flush=True)
        raise
    chk(True, "plain, unknown-key and wrong-server-key clients counted: %s" % json.dumps(c))
    n0 = frames_of("s0")
    chk(pump(n0 + 20), "frames still flow to the read key after the refused clients came")
    for name, s in bad.items():
        chk(s.poll(0) == 0, "%s subscriber got nothing from the hub" % name)
    chk(plain_req.poll(0) == 0 and all(s.poll(0) == 0 for s in unk_reqs),
            "plain and unknown-key control requests got no reply")
    hub_log.flush()
    log = open(hub_log.name).read()
    k8 = K["stranger"]["pub"][:8]
    ctl_lines = [ln for ln in log.splitlines() if "refused control" in ln and k8 in ln and "unknown_key" in ln]
    chk(len(ctl_lines) == 1, "two unknown-key tries on control from one peer: logged once", ctl_lines)
    plain_seen = "not_curve" in log if c.get("not_curve", 0) else "bad_handshake" in log
    chk("refused publish" in log and plain_seen, "the plain subscriber's refusal is logged (as %s)" %
        ("not_curve" if c.get("not_curve", 0) else "bad_handshake"), log[-600:])

    rreq = sock(zmq.REQ, hub_ctl, K["read"], hp)
    for req in ({"cmd": "status"}, {"cmd": "streams"},
                {"cmd": "config", "stream": "s0", "marker": MARKERS[0]}, {"cmd": "profile", "stream": "s0"}):
        r = call(rreq, req)
        chk(r is not None and r.get("ok") is True, "read key on the hub may %s" % json.dumps(req), r)
    before = daemons[0].call({"cmd": "config", "stream": "s0", "marker": MARKERS[0]})["cutoff_hz"]
    r = call(rreq, {"cmd": "config", "stream": "s0", "marker": MARKERS[0], "cutoff_hz": 3.25})
    chk(r is not None and r.get("ok") is False and "needs the admin role" in r.get("error", ""),
            "read key's config set through the hub refused, naming the role", r)
    r = call(rreq, {"cmd": "reset", "stream": "s0"})
    chk(r is not None and r.get("ok") is False and "admin" in r.get("error", ""), "read key's reset refused", r)
    after = daemons[0].call({"cmd": "config", "stream": "s0", "marker": MARKERS[0]})["cutoff_hz"]
    chk(after == before and before != 3.25, "the daemon's cutoff unchanged", (before, after))
    chk(counts().get("request_role", 0) == 2, "the two refused requests counted as request_role")
    r = call(areq, {"cmd": "config", "stream": "s0", "marker": MARKERS[0], "cutoff_hz": 3.25})
    chk(r is not None and r.get("ok") is True, "admin key's config set through the hub", r)
    after = daemons[0].call({"cmd": "config", "stream": "s0", "marker": MARKERS[0]})["cutoff_hz"]
    chk(abs(after - 3.25) < 1e-12, "the admin's cutoff reached the daemon (|diff| < 1e-12)", after)

    rec = os.path.join(tmp, "rec.ndjson")
    sub = subprocess.Popen([exe("mocap-sub"), "--endpoint", hub_pub, "--topic", "frame.s1", "--count", "20",
                            "--ndjson", "-o", rec, "--server-key", K["hub"]["pubpath"], "--key", K["read"]["path"]],
                           stderr=subprocess.PIPE, text=True)
    for _ in range(300):
        if sub.poll() is not None:
            break
        n1 = frames_of("s1")
        pump(n1 + 10)
    if sub.poll() is None:
        sub.kill()
    rc = sub.wait()
    lines = [json.loads(ln) for ln in open(rec).read().splitlines()] if os.path.exists(rec) else []
    fr = [x for x in lines if x.get("topic") == "frame.s1"]
    chk(rc == 0 and len(fr) == 20 and fr[0]["msg"]["stream"] == "s1",
            "mocap-sub --server-key --key (read key) through the hub: 20 frames of s1",
            (rc, len(fr), sub.stderr.read()[:300]))
finally:
    if hub is not None:
        hub.terminate()
        try:
            hub.wait(60)
        except subprocess.TimeoutExpired:
            hub.kill()
            hub.wait()
        chk(hub.returncode == 0, "the secured hub stops cleanly on SIGTERM", hub.returncode)
    for d in daemons:
        d.stop()

# the local-endpoint rule at start-up: the hub refuses before binding or connecting anything
for what, cfg, want in [
        ("hub publish", {"publish": "tcp://0.0.0.0:5581"},
         "publish endpoint tcp://0.0.0.0:5581 is not loopback or ipc"),
        ("daemon", {"daemons": [{"name": "far", "publish": "tcp://192.0.2.7:5571",
                                 "control": "ipc://%s/x-ctl" % tmp}]},
         "daemon 'far' publish endpoint tcp://192.0.2.7:5571 is not loopback or ipc")]:
    full = {"publish": "ipc://%s/p2" % tmp, "control": "ipc://%s/c2" % tmp,
            "daemons": [{"publish": "ipc://%s/x-pub" % tmp, "control": "ipc://%s/x-ctl" % tmp}]}
    full.update(cfg)
    p = os.path.join(tmp, "plain.json")
    with open(p, "w") as f:
        json.dump(full, f)
    r = subprocess.run([HUB, "--config", p], capture_output=True, text=True, timeout=60)
    chk(r.returncode == 1 and want in r.stderr and r.stderr.count("\n") == 1,
            "no security, non-loopback %s: exit 1, one line naming it" % what, (r.returncode, r.stderr))
    full["insecure"] = True
    with open(p, "w") as f:
        json.dump(full, f)
    r = subprocess.run([HUB, "--config", p, "--check-config"], capture_output=True, text=True, timeout=60)
    chk(r.returncode == 0, "... accepted with \"insecure\": true (--check-config)", r.stderr)

ctx.destroy(0)
shutil.rmtree(tmp, True)
C.finish()
