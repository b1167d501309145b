"""tests/hub/hubutil.py - three (or N) real mocapd and one mocap-hub on ipc:// endpoints in one temp
dir, for the hub's integration tests: start, kill -9 and restart a daemon on its own endpoints,
talk to any control endpoint, feed through mocap-feed's endpoint list (rendezvous hash), record
through the hub with mocap-sub, and a bare WebSocket client for mocap-web. Everything waits on a
message, a file's content or a reply, never on a sleep. Run with /usr/bin/python3."""
import base64
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

import zmq

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "proto"))
sys.path.insert(0, os.path.join(HERE, "..", "cli", "live"))
from pyutil import Checks  # noqa: E402,F401
from gen_hrw_vectors import pick  # noqa: E402,F401  (the Python reference of proto/hrw.c)
from liveutil import exe, ndjson_lines, synth, topic_of, wait_for_line  # noqa: E402,F401

BUILD = os.environ.get("MOCAP_BUILD_ROOT") or os.path.join(HERE, "../../build")
HUB = os.path.join(BUILD, "hub", "mocap-hub")


def until(cond, timeout=60.0, what="condition"):
    """Re-evaluate cond (a reply or a file read each time) until true; raise after timeout (the
    bound only stops a hung test: >= 60 s for what must happen)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = cond()
        if v:
            return v
        time.sleep(0.02)
    raise TimeoutError("timed out waiting for " + what)


class Cluster:
    # timeout_ms: how long the hub waits for a daemon's poll reply before it calls it down; 5 s
    # so that a daemon slowed down by a loaded machine (ASan) is not failed over by mistake
    def __init__(self, n=3, poll_ms=100, timeout_ms=5000):
        self.dir = tempfile.mkdtemp(prefix="mocap-hub-")
        self.n = n
        self.ctx = zmq.Context()
        self.procs = [None] * n
        self.logs = [None] * n
        self.hub_pub = "ipc://%s/hub-pub" % self.dir
        self.hub_ctl = "ipc://%s/hub-ctl" % self.dir
        for i in range(n):
            self.start_daemon(i)
        self.config_path = os.path.join(self.dir, "hub.json")
        with open(self.config_path, "w") as f:
            json.dump({"publish": self.hub_pub, "control": self.hub_ctl, "poll_ms": poll_ms,
                       "timeout_ms": timeout_ms,
                       "daemons": [{"name": "d%d" % i, "publish": self.ep(i, "pub"),
                                    "control": self.ep(i, "ctl")} for i in range(n)]}, f)
        self.hub_log = open(os.path.join(self.dir, "hub.log"), "w+")
        self.hub = subprocess.Popen([HUB, "--config", self.config_path], stderr=self.hub_log)
        until(lambda: (self.call(self.hub_ctl, {"cmd": "status"}, 300) or {}).get("daemons_up") == n,
              60, "the hub to see %d daemons up" % n)

    def ep(self, i, kind):
        return "ipc://%s/d%d-%s" % (self.dir, i, kind)

    def ingest_list(self):
        return ",".join(self.ep(i, "in") for i in range(self.n))

    def path(self, name):
        return os.path.join(self.dir, name)

    def start_daemon(self, i):
        self.logs[i] = open(os.path.join(self.dir, "d%d.log" % i), "a+")
        self.procs[i] = subprocess.Popen(
            [exe("mocapd"), "--ingest", self.ep(i, "in"), "--publish", self.ep(i, "pub"),
             "--control", self.ep(i, "ctl"), "--workers", "1"], stderr=self.logs[i])
        until(lambda: (self.call(self.ep(i, "ctl"), {"cmd": "status"}, 300) or {}).get("ok"), 60,
              "mocapd d%d" % i)

    def kill_daemon(self, i):
        self.procs[i].send_signal(signal.SIGKILL)
        self.procs[i].wait()

    def daemon_log(self, i):
        self.logs[i].flush()
        with open(self.logs[i].name) as f:
            return f.read()

    def hub_logtext(self):
        self.hub_log.flush()
        with open(self.hub_log.name) as f:
            return f.read()

    def call(self, ep, req, timeout=60000):
        """One request on a fresh REQ; the decoded reply, or None without one in time."""
        s = self.ctx.socket(zmq.REQ)
        s.setsockopt(zmq.LINGER, 0)
        s.connect(ep)
        try:
            s.send_string(json.dumps(req))
            if not s.poll(timeout):
                return None
            return json.loads(s.recv_string())
        finally:
            s.close()

    def hub_call(self, req, timeout=60000):
        return self.call(self.hub_ctl, req, timeout)

    def owner(self, stream):
        """Index of the daemon mocap-feed's rendezvous hash sends stream to."""
        return pick([self.ep(i, "in") for i in range(self.n)], stream)

    def feed(self, path, *args, wait=False, endpoints=None):
        cmd = [exe("mocap-feed"), "--endpoint", endpoints or self.ingest_list()] + list(args) + [path]
        if wait:
            return subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        return subprocess.Popen(cmd, stderr=subprocess.PIPE)

    def sub(self, out, *args):
        cmd = [exe("mocap-sub"), "--endpoint", self.hub_pub] + list(args)
        if out:
            cmd += ["-o", out]
        return subprocess.Popen(cmd, stderr=subprocess.PIPE)

    def subscriber(self, *prefixes):
        s = self.ctx.socket(zmq.SUB)
        s.setsockopt(zmq.RCVHWM, 0)
        s.setsockopt(zmq.LINGER, 0)
        s.connect(self.hub_pub)
        for p in prefixes:
            s.setsockopt_string(zmq.SUBSCRIBE, p)
        return s

    def probe_subscribed(self, rec, tag):
        """Prove the recorder's subscriptions reached every daemon: a short stream fed to each
        daemon directly must show up in the recording, end event included."""
        f = synth(self.path("probe.csv"), "--duration", "0.1", "--markers", "2")
        for i in range(self.n):
            name = "probe%s%d" % (tag, i)
            for _ in range(50):
                r = self.feed(f, "--fast", "--stream", name, wait=True, endpoints=self.ep(i, "in"))
                assert r.returncode == 0, r.stderr
                if until_ended(rec, name, timeout=2):
                    break
                name += "x"
            else:
                raise RuntimeError("recorder not subscribed to d%d" % i)

    def stop(self):
        for p in [self.hub] + self.procs:
            if p is not None and p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(60)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.ctx.destroy(linger=0)
        rc = self.hub.returncode
        if os.environ.get("MOCAP_KEEP_TMP") is None:
            shutil.rmtree(self.dir, ignore_errors=True)
        return rc


def schema_errors(msg):
    """jsonschema errors of an event message against proto/schema/event.json ([] when valid)."""
    import jsonschema
    src = os.environ.get("MOCAP_SOURCE_ROOT") or os.path.join(HERE, "../..")
    with open(os.path.join(src, "proto", "schema", "event.json")) as f:
        schema = json.load(f)
    return [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(msg)]


def has_end(path, name):
    try:
        lines = ndjson_lines(path)
    except FileNotFoundError:
        return False
    head = b'{"topic":"event.%s",' % name.encode()
    return any(ln.startswith(head) and b'"kind":"end"' in ln for ln in lines)


def until_ended(path, name, timeout):
    try:
        return until(lambda: has_end(path, name), timeout, "end of " + name)
    except TimeoutError:
        return False


def by_stream(lines, skip=("probe",)):
    """{stream: [line, ...]} of an NDJSON recording, in order; stats and probe streams left out."""
    out = {}
    for ln in lines:
        t = topic_of(ln)
        if t == "stats":
            continue
        s = t.split(".")[1]
        if s.startswith(skip):
            continue
        out.setdefault(s, []).append(ln)
    return out


def compare_stream(C, name, got, want):
    """tests/cli/test_live_roundtrip.py's rule: every non-stream line byte-identical, in order;
    the first stream line byte-identical; re-published copies equal but for n."""
    def split(lines):
        st = [ln for ln in lines if topic_of(ln).startswith("stream.")]
        rest = [ln for ln in lines if not topic_of(ln).startswith("stream.")]
        return st, rest
    gs, gr = split(got)
    ws, wr = split(want)
    bad = next((i for i, (a, b) in enumerate(zip(gr, wr)) if a != b), None)
    ok = bad is None and len(gr) == len(wr) and gs and gs[0] == ws[0]

    def no_n(ln):
        d = json.loads(ln)
        d["msg"].pop("n", None)
        return d
    ok = ok and all(no_n(g) == no_n(ws[0]) for g in gs[1:])
    return C.check(ok, "%s: %d lines byte-identical to mocap-clean" % (name, len(gr)),
                   "got %d want %d%s" % (len(gr), len(wr), "" if bad is None else
                                         "; line %d:\n  hub   %s\n  clean %s" % (bad, gr[bad][:200], wr[bad][:200])))


def clean_lines(path):
    r = subprocess.run([exe("mocap-clean"), "--quiet", "--ndjson", path], capture_output=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout.split(b"\n")[:-1]


class WebSocket:
    """A bare RFC 6455 client (text frames, masked) for mocap-web's /ws."""

    def __init__(self, port):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=60)
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\n"
                        "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n"
                        "Sec-WebSocket-Protocol: mocap\r\n\r\n" % (port, key)).encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            k = self.s.recv(4096)
            if not k:
                raise RuntimeError("mocap-web closed the WebSocket handshake")
            self.buf += k
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError("no upgrade: %r" % head[:100])

    def send(self, obj):
        p = json.dumps(obj).encode()
        mask = os.urandom(4)
        if len(p) < 126:
            h = struct.pack("!BB", 0x81, 0x80 | len(p))
        else:
            h = struct.pack("!BBH", 0x81, 0x80 | 126, len(p))
        self.s.sendall(h + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(p)))

    def recv(self):
        """The next text message, decoded (JSON)."""
        while True:
            while True:
                if len(self.buf) >= 2:
                    n, off = self.buf[1] & 127, 2
                    if n == 126 and len(self.buf) >= 4:
                        n, off = struct.unpack("!H", self.buf[2:4])[0], 4
                    elif n == 127 and len(self.buf) >= 10:
                        n, off = struct.unpack("!Q", self.buf[2:10])[0], 10
                    if (n < 126 or off > 2) and len(self.buf) >= off + n:
                        break
                k = self.s.recv(65536)
                if not k:
                    raise RuntimeError("mocap-web closed the WebSocket")
                self.buf += k
            op, data = self.buf[0] & 15, self.buf[off:off + n]
            self.buf = self.buf[off + n:]
            if op == 1:
                return json.loads(data.decode())

    def close(self):
        self.s.close()
