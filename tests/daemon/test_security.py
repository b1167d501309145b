#!/usr/bin/env python3
"""tests/daemon/test_security.py — CURVE authentication, encryption and roles (issue 17 point 2),
with pyzmq as an independent client against the real mocapd:

1. roles on ipc://: feed key feeds, read key subscribes and reads control, admin key changes a
   marker and resets; a read key's config set / reset is refused with a reply naming the role;
   a feed key on the publish or control socket, a read key on ingest, an unknown key, a plain
   client and a wrong server key get nothing (no data, no reply); every refusal is counted in
   `stats.refused` by reason and logged once per peer (on the publish socket too, whose one
   monitor the ZAP handler shares with the subscriber counts); 20 stops right as 30 refused
   clients let go exit 0 (under ASan: no event leaked by a monitor that outlived its reader);
2. bad key files stop the daemon with one line naming file:line; a `subscribe` upstream that is
   a CURVE server is read through security.upstream_key;
3. the bytes on the wire (a TCP relay between clients and daemon) hold no marker name and no
   JSON with security on, and do hold them with security off (so the check can fail);
4. a non-loopback endpoint without `security` stops the daemon with one line naming it.
"""
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time

import zmq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dutil  # noqa: E402

FAILS = []


def check(cond, what, detail=""):
    print(("ok   " if cond else "FAIL ") + what + ("" if cond else "  " + str(detail)[:600]))
    if not cond:
        FAILS.append(what)


keypair = dutil.curve_keypair


def write_keyfiles(d):
    srv = keypair()
    roles = {r: keypair() for r in ("feed", "read", "admin")}
    path = os.path.join(d, "server.key")
    with open(path, "w") as f:
        f.write("# test server\npublic %s\nsecret %s\n" % srv)
    os.chmod(path, 0o600)
    with open(os.path.join(d, "clients.keys"), "w") as f:
        f.write("# role key comment\n\n")
        for r, (p, _) in roles.items():
            f.write("%s %s the %s client\n" % (r, p, r))
    return srv, roles


MARKERS = ["PLAINTEXTMARKER_A", "PLAINTEXTMARKER_B"]


def frames(name, seq0, n):
    return [dutil.frame_msg(name, s, dutil.signal_pos(s, len(MARKERS))) for s in range(seq0, seq0 + n)]


LAST_STATS = {}


def stats_until(sub, cond, timeout=60.0):
    """The first stats message (parsed) for which cond(msg) holds, or None; the last stats
    message seen is kept in LAST_STATS["m"] for the failure report."""
    got = dutil.collect(sub, lambda out: any(t == "stats" and cond(json.loads(b)) for t, b in out),
                        timeout=timeout)
    for t, b in got:
        if t == "stats":
            LAST_STATS["m"] = json.loads(b)
            if cond(LAST_STATS["m"]):
                return LAST_STATS["m"]
    return None


def null_greeting(ep):
    """A raw ZMTP 3.0 client on ipc endpoint ep offering the NULL mechanism: it sends its whole
    64-byte greeting (signature, version 3.0, "NULL", as-server 0, filler) and then waits, so the
    daemon always reads the mechanism and refuses it as not_curve."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(ep[len("ipc://"):])
    s.sendall(b"\xff" + b"\0" * 8 + b"\x7f" + b"\x03\x00" + b"NULL".ljust(20, b"\0") + b"\0" * 32)
    return s


def wait_log(d, pred, timeout=60.0):
    """The daemon's log lines for which pred holds, once there is one (or [] after timeout,
    which only a hung daemon reaches)."""
    deadline = time.monotonic() + timeout
    while True:
        got = [ln for ln in d.logtext().splitlines() if pred(ln)]
        if got or time.monotonic() > deadline:
            return got
        time.sleep(0.05)


def refused(m, reason):
    return m.get("refused", {}).get(reason, 0)


def no_reply(sock):
    return sock.poll(0) == 0


def test_roles(keydir, srv, roles):
    spub = srv[0]
    cfg = {"security": {"server_key": "server.key", "clients": "clients.keys"}, "idle_timeout_s": 0}
    # relative key paths resolve against $CREDENTIALS_DIRECTORY (systemd LoadCredential=)
    d = dutil.Daemon(config=cfg, curve=(spub,) + roles["admin"],
                     env={"CREDENTIALS_DIRECTORY": keydir})
    ctx = d.ctx
    try:
        def client(kind, role_keys, ep, server=spub):
            s = ctx.socket(kind)
            s.setsockopt(zmq.LINGER, 0)
            if role_keys is not None:
                d.secure(s, (server,) + tuple(role_keys))
            s.connect(ep)
            return s

        rsub = client(zmq.SUB, roles["read"], d.publish)
        rsub.setsockopt(zmq.RCVHWM, 0)
        rsub.setsockopt_string(zmq.SUBSCRIBE, "")
        check(stats_until(rsub, lambda m: True) is not None, "read key: stats arrive on the publish socket")

        push = client(zmq.PUSH, roles["feed"], d.ingest)
        push.send_string(dutil.stream_msg("s1", MARKERS))
        for f in frames("s1", 0, 40):
            push.send_string(f)
        got = dutil.collect(rsub, lambda out: sum(t == "frame.s1" for t, _ in out) >= 38)
        check(sum(t == "frame.s1" for t, _ in got) >= 38, "feed key feeds, read key receives frames",
              [t for t, _ in got][:10])

        rreq = client(zmq.REQ, roles["read"], d.control)

        def rcall(req):
            rreq.send_string(json.dumps(req))
            if not rreq.poll(60000):
                return None
            return json.loads(rreq.recv_string())

        for req in ({"cmd": "status"}, {"cmd": "streams"}, {"cmd": "config"},
                    {"cmd": "config", "stream": "s1", "marker": MARKERS[0]},
                    {"cmd": "profile", "stream": "s1"}):
            r = rcall(req)
            check(r is not None and r.get("ok") is True, "read key may %s" % json.dumps(req), r)
        before = rcall({"cmd": "config", "stream": "s1", "marker": MARKERS[0]})["cutoff_hz"]
        r = rcall({"cmd": "config", "stream": "s1", "marker": MARKERS[0], "cutoff_hz": 3.25})
        check(r is not None and r.get("ok") is False and "needs the admin role" in r.get("error", ""),
              "read key: config set refused with a reply naming the role", r)
        r = rcall({"cmd": "reset", "stream": "s1"})
        check(r is not None and r.get("ok") is False and "admin" in r.get("error", ""),
              "read key: reset refused", r)
        after = rcall({"cmd": "config", "stream": "s1", "marker": MARKERS[0]})["cutoff_hz"]
        check(after == before, "read key's config set changed nothing", (before, after))

        r = d.call({"cmd": "config", "stream": "s1", "marker": MARKERS[0], "cutoff_hz": 3.25})
        check(r.get("ok") is True and abs(r.get("cutoff_hz", 0) - 3.25) < 1e-12,
              "admin key: config set", r)
        check(d.call({"cmd": "reset", "stream": "s1"}).get("ok") is True, "admin key: reset")

        # ---- peers that must get nothing ----
        stranger = keypair()
        wrong_server = keypair()[0]
        fsub = client(zmq.SUB, roles["feed"], d.publish)
        fsub.setsockopt_string(zmq.SUBSCRIBE, "")
        freq = client(zmq.REQ, roles["feed"], d.control)
        freq.send_string('{"cmd":"status"}')
        rpush = client(zmq.PUSH, roles["read"], d.ingest)
        rpush.send_string(dutil.stream_msg("intruder", MARKERS))
        ureq = client(zmq.REQ, stranger, d.control)
        ureq.send_string('{"cmd":"status"}')
        usub = client(zmq.SUB, stranger, d.publish)
        usub.setsockopt_string(zmq.SUBSCRIBE, "")
        preq = client(zmq.REQ, None, d.control)
        preq.send_string('{"cmd":"status"}')
        psub = client(zmq.SUB, None, d.publish)
        psub.setsockopt_string(zmq.SUBSCRIBE, "")
        ppush = client(zmq.PUSH, None, d.ingest)
        ppush.send_string(dutil.stream_msg("plain", MARKERS))
        wreq = client(zmq.REQ, roles["admin"], d.control, server=wrong_server)
        wreq.send_string('{"cmd":"status"}')
        raw = null_greeting(d.control)

        # plain clients are not_curve, the wrong server key bad_handshake; libzmq may report a
        # plain client's attempt as a failed handshake too (it tells a mechanism mismatch only
        # when it had read the peer's greeting; a pyzmq client that read the daemon's greeting
        # first may hang up before: under load every one did), so those two are counted
        # together, and the raw client (whole greeting sent, then waiting) is the not_curve one
        want = {"wrong_role": 3, "unknown_key": 2, "request_role": 2}
        m = stats_until(rsub, lambda m: all(refused(m, k) >= v for k, v in want.items()) and
                        refused(m, "not_curve") >= 1 and
                        refused(m, "not_curve") + refused(m, "bad_handshake") >= 9)
        # with security the ZAP handler holds the publish socket's one monitor and passes its
        # connection events on to the subscriber counts (daemon/peers.h): rsub is counted
        check(m is not None and m.get("subscribers", {}).get("connected", 0) >= 1,
              "with security the publish socket's connections are counted",
              m and m.get("subscribers"))
        check(m is not None, "every refusal counted in stats.refused by reason (%s, not_curve >= 1, "
              "not_curve + bad_handshake >= 9)" % want,
              "last stats' refused: %s" % LAST_STATS.get("m", {}).get("refused"))
        # more good data after the refusals: the refused peers still have nothing
        for f in frames("s1", 40, 20):
            push.send_string(f)
        got = dutil.collect(rsub, lambda out: sum(t == "frame.s1" for t, _ in out) >= 18)
        check(sum(t == "frame.s1" for t, _ in got) >= 18, "data still flows to the read key",
              [(t, b[:200]) for t, b in got if not t.startswith("stats")][:8])
        check(all(t.split(".")[-1] not in ("intruder", "plain") for t, _ in got),
              "a read key and a plain client could not feed", [t for t, _ in got if "s1" not in t][:5])
        for name, s in (("feed key on publish", fsub), ("unknown key on publish", usub),
                        ("plain client on publish", psub)):
            check(no_reply(s), name + ": no data")
        for name, s in (("feed key on control", freq), ("unknown key on control", ureq),
                        ("plain client on control", preq), ("wrong server key on control", wreq)):
            check(no_reply(s), name + ": no reply")
        streams = [x["stream"] for x in d.call({"cmd": "streams"})["streams"]]
        check(streams == ["s1"], "only the feed key's stream is open", streams)

        # the plain subscriber reconnects all along; its refusal on the publish socket (seen by
        # the monitor that socket shares with the subscriber counts) is logged
        pub_plain = wait_log(d, lambda ln: "refused publish" in ln and
                             ("not_curve" in ln or "bad_handshake" in ln))
        check(len(pub_plain) >= 1, "log: the plain client on the publish socket is refused and logged",
              pub_plain)
        log = d.logtext()
        lines = [ln for ln in log.splitlines() if "security: refused" in ln]
        check(any("unknown_key" in ln and stranger[0][:8] in ln for ln in lines),
              "log: the unknown key is named by its prefix", lines)
        # the plain client and the wrong-server-key one, both of this process and reconnecting
        # all along: each logged once (with its address; at most once more as peer "?" when its
        # connection closed before the daemon read the address), while refused many times.
        # libzmq reports a plain client as a mechanism mismatch only when it had read the peer's
        # greeting; under load it may come as a failed handshake instead (hub-security too)
        plain_ctl = [ln for ln in lines if "refused control" in ln and
                     ("not_curve" in ln or "bad_handshake" in ln)]
        check(1 <= len(plain_ctl) <= 4,
              "log: the reconnecting plain and wrong-server-key clients are logged once each",
              plain_ctl)
        check(any("request_role" in ln and roles["read"][0][:8] in ln for ln in lines),
              "log: the read key's refused request names the key", lines)
        for s in (rsub, push, rreq, fsub, freq, rpush, ureq, usub, preq, psub, ppush, wreq):
            s.close(0)
        raw.close()
    finally:
        rc = d.stop()
        check(rc == 0, "daemon exits 0", "exit %s; log tail: %s" % (rc, d.logtext()[-500:]))


def test_upstream(keydir, srv, roles):
    """security.upstream_key: the daemon SUB-connects to a CURVE PUB upstream with its own pair
    (the upstream, a pyzmq CURVE server, accepts only CURVE clients: a plain SUB cannot join)."""
    up = keypair()
    upfile = os.path.join(keydir, "upstream.pub")
    with open(upfile, "w") as f:
        f.write("public %s\n" % up[0])
    ctx = zmq.Context()
    pub = ctx.socket(zmq.PUB)
    pub.setsockopt(zmq.LINGER, 0)
    pub.curve_server = True
    pub.curve_secretkey = up[1].encode()
    tmpd = tempfile.mkdtemp(prefix="mocapd-up-")
    upep = "ipc://%s/up" % tmpd
    pub.bind(upep)
    cfg = {"security": {"server_key": os.path.join(keydir, "server.key"),
                        "clients": os.path.join(keydir, "clients.keys"), "upstream_key": upfile},
           "subscribe": [upep], "idle_timeout_s": 0}
    d = dutil.Daemon(config=cfg, curve=(srv[0],) + roles["admin"])
    try:
        sub = d.subscriber("frame.up1")
        dutil.wait_subscribed(sub)
        # a PUB drops what no one has subscribed to yet: repeat the stream message until the
        # daemon has the stream open (event-driven: each round waits for a control reply)
        def up1_open():
            pub.send_string(dutil.stream_msg("up1", MARKERS))
            return any(s["stream"] == "up1" for s in d.call({"cmd": "streams"})["streams"])
        check(dutil.until(up1_open, step=0.01), "the daemon opened the upstream's stream")
        for f in frames("up1", 0, 30):
            pub.send_string(f)
        got = dutil.collect(sub, lambda out: len(out) >= 28)
        check(len(got) >= 28, "upstream over CURVE (security.upstream_key): %d frames published" % len(got))
        sub.close(0)
    finally:
        rc = d.stop()
        check(rc == 0, "daemon exits 0 (upstream)", "exit %s; log tail: %s" % (rc, d.logtext()[-500:]))
        ctx.destroy(0)


run_mocapd = dutil.run_mocapd


def test_bad_files(keydir, srv, roles):
    base = {"server_key": os.path.join(keydir, "server.key"),
            "clients": os.path.join(keydir, "clients.keys")}
    with tempfile.TemporaryDirectory(prefix="mocapd-badkeys-") as t:
        def case(name, text, expect, mode=0o644, key="clients"):
            p = os.path.join(t, name)
            with open(p, "w") as f:
                f.write(text)
            os.chmod(p, mode)
            rc, err = run_mocapd({"security": dict(base, **{key: p})})
            check(rc == 1 and expect in err, "bad key file %s: exit 1, '%s'" % (name, expect), (rc, err))

        good = roles["read"][0]
        case("role.keys", "# c\nreader %s\n" % good, "role.keys:2: unknown role 'reader' (feed, read, admin)")
        case("short.keys", "read %s\n" % good[:39], "short.keys:1: a key is 40 Z85 characters (got 39)")
        case("chars.keys", "read %s\n" % (good[:10] + "\"" + good[11:]),
             "chars.keys:1: '\"' at column 11 is not a Z85 character")
        case("dup.keys", "read %s\nadmin %s\n" % (good, good), "dup.keys:2: key %s... is already listed at" % good[:8])
        case("empty.keys", "# nobody\n", "no client keys")
        case("nokey.keys", "feed\n", "nokey.keys:1: role 'feed' without a key")
        case("open.key", "public %s\nsecret %s\n" % srv, "mode 0644 lets group or others reach a secret key",
             mode=0o644, key="server_key")
        case("half.key", "public %s\n" % srv[0], "needs a 'public' and a 'secret' line", mode=0o600,
             key="server_key")
        rc, err = run_mocapd({"security": dict(base, clients=os.path.join(t, "absent"))})
        check(rc == 1 and "absent: No such file or directory" in err, "missing clients file named", err)
        # a directory of client files is read in name order
        kd = os.path.join(t, "clients.d")
        os.mkdir(kd)
        with open(os.path.join(kd, "a.keys"), "w") as f:
            f.write("read %s\n" % good)
        with open(os.path.join(kd, "b.keys"), "w") as f:
            f.write("feed %s\n" % good)
        with open(os.path.join(kd, ".hidden"), "w") as f:
            f.write("junk\n")
        rc, err = run_mocapd({"security": dict(base, clients=kd)})
        check(rc == 1 and "b.keys:1: key %s... is already listed at %s/a.keys:1" % (good[:8], kd) in err,
              "a clients directory: files in name order, dot files skipped", err)


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


class Relay:
    """A TCP forwarder on 127.0.0.1 that records every byte in both directions."""

    def __init__(self, target_port):
        self.target = target_port
        self.lsock = socket.socket()
        self.lsock.bind(("127.0.0.1", 0))
        self.lsock.listen(8)
        self.port = self.lsock.getsockname()[1]
        self.data = bytearray()
        self.lock = threading.Lock()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                c, _ = self.lsock.accept()
            except OSError:
                return
            u = socket.create_connection(("127.0.0.1", self.target))
            threading.Thread(target=self._pump, args=(c, u), daemon=True).start()
            threading.Thread(target=self._pump, args=(u, c), daemon=True).start()

    def _pump(self, a, b):
        while True:
            try:
                buf = a.recv(65536)
            except OSError:
                buf = b""
            if not buf:
                for s in (a, b):
                    try:
                        s.shutdown(socket.SHUT_RDWR)
                    except OSError:
                        pass
                return
            with self.lock:
                self.data += buf
            try:
                b.sendall(buf)
            except OSError:
                return

    def seen(self):
        with self.lock:
            return bytes(self.data)


def test_wire(keydir, srv, roles, secure):
    ports = [free_port() for _ in range(3)]
    eps = tuple("tcp://127.0.0.1:%d" % p for p in ports)
    cfg = {"security": {"server_key": os.path.join(keydir, "server.key"),
                        "clients": os.path.join(keydir, "clients.keys")}} if secure else {}
    d = dutil.Daemon(config=cfg, endpoints=eps, curve=((srv[0],) + roles["admin"]) if secure else None)
    try:
        rin, rpub = Relay(ports[0]), Relay(ports[1])
        sub = d.ctx.socket(zmq.SUB)
        sub.setsockopt(zmq.RCVHWM, 0)
        if secure:
            d.secure(sub, (srv[0],) + roles["read"])
        sub.connect("tcp://127.0.0.1:%d" % rpub.port)
        sub.setsockopt_string(zmq.SUBSCRIBE, "")
        stats_until(sub, lambda m: True)
        push = d.ctx.socket(zmq.PUSH)
        push.setsockopt(zmq.LINGER, 2000)
        if secure:
            d.secure(push, (srv[0],) + roles["feed"])
        push.connect("tcp://127.0.0.1:%d" % rin.port)
        push.send_string(dutil.stream_msg("wire", MARKERS))
        for f in frames("wire", 0, 30):
            push.send_string(f)
        got = dutil.collect(sub, lambda out: sum(t == "frame.wire" for t, _ in out) >= 28)
        n = sum(t == "frame.wire" for t, _ in got)
        label = "security on" if secure else "security off"
        check(n >= 28, "%s: frames flow through the relays (%d)" % (label, n))
        wire = rin.seen() + rpub.seen()
        leaks = [w for w in (b"PLAINTEXTMARKER", b'"type"', b'"pos"', b"frame.wire") if w in wire]
        check(len(wire) > 10000, "%s: the relays carried %d bytes" % (label, len(wire)))
        if secure:
            check(not leaks, "security on: no marker name, topic or JSON key on the wire", leaks)
        else:
            check(len(leaks) == 4, "security off: the same check sees the plaintext", leaks)
        sub.close(0)
        push.close(0)
    finally:
        rc = d.stop()
        check(rc == 0, "daemon exits 0 (%s)" % ("secure" if secure else "plain"),
              "exit %s; log tail: %s" % (rc, d.logtext()[-500:]))


def test_refuse_start():
    port = free_port()
    for which, ep in (("ingest", "tcp://0.0.0.0:%d" % port), ("ingest", "tcp://*:%d" % port),
                      ("publish", "tcp://[::]:%d" % port), ("control", "tcp://192.168.1.10:%d" % port),
                      ("ingest", "tcp://eth0:%d" % port), ("ingest", "tcp://127.0.0.1;10.0.0.1:%d" % port)):
        extra = ["--" + which, ep]
        rc, err = run_mocapd({}, extra)
        lines = [ln for ln in err.splitlines() if "not loopback" in ln]
        check(rc == 1 and len(lines) == 1 and ("%s endpoint %s is not loopback" % (which, ep)) in lines[0],
              "refused to start on %s %s without security" % (which, ep), err)
    with tempfile.TemporaryDirectory(prefix="mocapd-chk-") as t:
        cp = os.path.join(t, "c.json")
        with open(cp, "w") as f:
            json.dump({"security": {"server_key": "server.key", "clients": "absent.keys"}}, f)
        with open(os.path.join(t, "server.key"), "w") as f:
            f.write("public %s\nsecret %s\n" % keypair())
        os.chmod(os.path.join(t, "server.key"), 0o600)
        r = subprocess.run([dutil.MOCAPD, "--check-config", "--config", cp], capture_output=True, text=True)
        check(r.returncode == 1 and "%s/absent.keys: No such file" % t in r.stderr,
              "--check-config loads the key files (relative to the config's directory)", r.stderr)
        r = subprocess.run([dutil.MOCAPD, "--check-config", "--config", cp, "--ingest",
                            "tcp://0.0.0.0:%d" % port], capture_output=True, text=True)
        check(r.returncode == 1 and "not loopback" not in r.stderr,
              "--check-config: with security a non-local endpoint is fine (keys still checked)", r.stderr)
        with open(cp, "w") as f:
            f.write("{}")
        r = subprocess.run([dutil.MOCAPD, "--check-config", "--config", cp, "--ingest",
                            "tcp://0.0.0.0:%d" % port], capture_output=True, text=True)
        check(r.returncode == 1 and "ingest endpoint tcp://0.0.0.0:%d is not loopback" % port in r.stderr,
              "--check-config applies the start-up rule", r.stderr)
        with open(cp, "w") as f:
            f.write('{"insecure": true}')
        r = subprocess.run([dutil.MOCAPD, "--check-config", "--config", cp, "--ingest",
                            "tcp://0.0.0.0:%d" % port], capture_output=True, text=True)
        check(r.returncode == 0 and r.stdout.endswith(": ok\n"),
              "--check-config: \"insecure\": true allows a non-local endpoint (checked, not bound)",
              r.stdout + r.stderr)
    rc, err = run_mocapd({"subscribe": ["tcp://10.1.2.3:%d" % port]})
    check(rc == 1 and "subscribe endpoint tcp://10.1.2.3:%d is not loopback" % port in err,
          "refused a non-local subscribe upstream without security", err)
    # loopback forms are accepted: bound (ingest) and connected (subscribe; libzmq binds only
    # addresses and interface names, so "localhost" is a connect form)
    for ep, cfg in (("tcp://127.0.0.1:%d" % port, {}), ("tcp://127.3.4.5:%d" % port, {}),
                    (None, {"subscribe": ["tcp://localhost:%d" % port, "tcp://[::1]:%d" % port]})):
        d = dutil.Daemon(config=cfg, endpoints=(ep, None, None) if ep else None)
        if ep:
            d.ingest = ep
        ok = d.call({"cmd": "status"}).get("ok")
        rc = d.stop()
        check(ok and rc == 0 and "not loopback" not in d.logtext(),
              "loopback endpoint accepted: %s" % (ep or cfg["subscribe"]), d.logtext())


def test_stop_amid_refusals(keydir, srv, roles, rounds=20):
    """Stop the daemon right as refused clients let go: libzmq 4.3 leaks an event its monitor
    cannot deliver, so a monitor must not outlive the daemon's reader (net_zap_unwatch). Before
    that was so, ASan reported a leak at exit in ~1 round of 13 here."""
    cfg = {"security": {"server_key": "server.key", "clients": "clients.keys"}, "idle_timeout_s": 0}
    stranger = keypair()
    bad = []
    for k in range(rounds):
        d = dutil.Daemon(config=cfg, curve=(srv[0],) + roles["admin"],
                         env={"CREDENTIALS_DIRECTORY": keydir})
        socks = []
        for ep, kind in ((d.ingest, zmq.PUSH), (d.control, zmq.REQ), (d.publish, zmq.SUB)) * 5:
            for keys in (None, stranger):  # plain (monitor events), unknown key (ZAP as well)
                s = d.ctx.socket(kind)
                s.setsockopt(zmq.LINGER, 0)
                s.setsockopt(zmq.RECONNECT_IVL, 1)
                d.secure(s, keys and (srv[0],) + keys)
                s.connect(ep)
                socks.append(s)
        logged = wait_log(d, lambda ln: "security: refused" in ln)
        for s in socks:
            s.close(0)
        rc = d.stop()
        if rc != 0 or not logged:
            bad.append((k, rc, len(logged), d.logtext()[-300:]))
    check(not bad, "%d stops, each right as 30 refused clients let go: exit 0 every time" % rounds,
          bad[:2])


def main():
    keydir = tempfile.mkdtemp(prefix="mocapd-keys-")
    srv, roles = write_keyfiles(keydir)
    test_roles(keydir, srv, roles)
    test_stop_amid_refusals(keydir, srv, roles)
    test_bad_files(keydir, srv, roles)
    test_upstream(keydir, srv, roles)
    test_wire(keydir, srv, roles, secure=True)
    test_wire(keydir, srv, roles, secure=False)
    test_refuse_start()
    print("%d failed" % len(FAILS))
    sys.exit(1 if FAILS else 0)


if __name__ == "__main__":
    main()
