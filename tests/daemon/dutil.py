"""tests/daemon/dutil.py — start the real mocapd on ipc:// endpoints in a temp dir, talk to it with
pyzmq, and stop it. Used by the daemon integration tests (run with /usr/bin/python3)."""
import atexit
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time

import zmq

import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from pyutil import until  # noqa: E402,F401  (re-exported for the daemon tests)

BUILD = os.environ.get("MOCAP_BUILD_ROOT", os.path.join(os.path.dirname(__file__), "../../build"))
MOCAPD = os.path.join(BUILD, "daemon", "mocapd")


class Daemon:
    def __init__(self, config=None, workers=None, extra=(), env=None, curve=None, endpoints=None):
        """curve: (server public, client public, client secret) Z85 keys for the sockets this
        object makes; endpoints: (ingest, publish, control) instead of ipc:// in the temp dir."""
        self.curve = curve
        self.dir = tempfile.mkdtemp(prefix="mocapd-test-")
        if os.environ.get("MOCAP_KEEP_TMP") is None:  # removed when the test exits
            atexit.register(shutil.rmtree, self.dir, True)
        self.ingest = "ipc://%s/ingest" % self.dir
        self.publish = "ipc://%s/publish" % self.dir
        self.control = "ipc://%s/control" % self.dir
        if endpoints:  # None keeps that one's ipc:// default
            self.ingest, self.publish, self.control = [
                e or d for e, d in zip(endpoints, (self.ingest, self.publish, self.control))]
        self.config_path = os.path.join(self.dir, "config.json")
        with open(self.config_path, "w") as f:
            json.dump(config or {}, f)
        args = [MOCAPD, "--config", self.config_path, "--ingest", self.ingest,
                "--publish", self.publish, "--control", self.control]
        if workers:
            args += ["--workers", str(workers)]
        self.log = open(os.path.join(self.dir, "mocapd.log"), "w+")
        self.proc = subprocess.Popen(args + list(extra), stderr=self.log,
                                     env=dict(os.environ, **env) if env else None)
        self.ctx = zmq.Context()
        self.req = None
        self._wait_ready()

    def _wait_ready(self, timeout=120.0):
        deadline = time.monotonic() + timeout  # only a hung start gets there
        while time.monotonic() < deadline:
            try:
                if self.call({"cmd": "status"}, timeout=200).get("ok"):
                    return
            except TimeoutError:
                pass
            if self.proc.poll() is not None:
                raise RuntimeError("mocapd exited: " + self.logtext())
        raise RuntimeError("mocapd not ready")

    def logtext(self):
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()

    def call(self, req, timeout=60000):  # ms; a reply that must come (only a hung daemon waits it out)
        if self.req is None:
            self.req = self.ctx.socket(zmq.REQ)
            self.req.setsockopt(zmq.LINGER, 0)
            self.secure(self.req)
            self.req.connect(self.control)
        self.req.send_string(json.dumps(req))
        if not self.req.poll(timeout):
            self.req.close()
            self.req = None
            raise TimeoutError("control: no reply to %r" % (req,))
        return json.loads(self.req.recv_string())

    def pusher(self):
        s = self.ctx.socket(zmq.PUSH)
        s.setsockopt(zmq.LINGER, 2000)
        self.secure(s)
        s.connect(self.ingest)
        return s

    def subscriber(self, *prefixes):
        s = self.ctx.socket(zmq.SUB)
        s.setsockopt(zmq.RCVHWM, 0)
        self.secure(s)
        s.connect(self.publish)
        for p in prefixes or ("",):
            s.setsockopt_string(zmq.SUBSCRIBE, p)
        _PREFIXES[id(s)] = tuple(prefixes or ("",))
        return s

    def secure(self, s, curve=None):
        """Make s a CURVE client with curve (or this daemon's default keys), if any."""
        keys = curve or self.curve
        if keys:
            s.curve_serverkey, s.curve_publickey, s.curve_secretkey = [
                k.encode() if isinstance(k, str) else k for k in keys]
        return s

    def signal(self, sig):
        self.proc.send_signal(sig)

    def stop(self, timeout=60.0):  # a flush under ASan on a loaded box may take seconds
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.req is not None:
            self.req.close()
        self.ctx.destroy(linger=0)
        return self.proc.returncode


def run_mocapd(cfg, extra=(), timeout=60):
    """mocapd run to its end with config cfg (a dict) on ipc:// endpoints in a temp dir, for the
    cases where it must refuse to start or only check its config: (exit status, stderr)."""
    with tempfile.TemporaryDirectory(prefix="mocapd-run-") as t:
        p = os.path.join(t, "c.json")
        with open(p, "w") as f:
            json.dump(cfg, f)
        args = [MOCAPD, "--config", p, "--ingest", "ipc://%s/i" % t, "--publish",
                "ipc://%s/p" % t, "--control", "ipc://%s/c" % t] + list(extra)
        r = subprocess.run(args, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, timeout=timeout)
        return r.returncode, r.stderr.decode()


def curve_keypair():
    """A fresh CURVE key pair, Z85 text: (public, secret)."""
    pub, sec = zmq.curve_keypair()
    return pub.decode(), sec.decode()


def stream_msg(name, markers, rate=120.0, classes=None):
    m = {"type": "stream", "v": 1, "stream": name, "rate": rate, "units": "mm", "markers": markers}
    if classes:
        m["classes"] = classes
    return json.dumps(m)


def frame_msg(name, seq, pos, t=None):
    m = {"type": "frame", "v": 1, "stream": name, "seq": seq, "pos": pos}
    if t is not None:
        m["t"] = t
    return json.dumps(m)


def end_msg(name):
    return json.dumps({"type": "end", "v": 1, "stream": name})


_PREFIXES = {}      # id(SUB socket made by Daemon.subscriber) -> its prefixes
_DROP_STATS = set()  # id(SUB socket) whose stats came only from wait_subscribed


def collect(sub, until, timeout=60.0, idle=None):
    """Receive [topic, msg] pairs until until(list) is true or timeout; returns the list. For a
    wait on what must come, the timeout only stops a hung test (keep it >= 60 s)."""
    out = []
    t0 = time.time()
    last = time.time()
    while time.time() - t0 < timeout:
        if sub.poll(50):
            while True:
                try:
                    topic, body = sub.recv_multipart(zmq.NOBLOCK)
                except zmq.Again:
                    break
                if id(sub) in _DROP_STATS and topic == b"stats":
                    continue  # still on the way after wait_subscribed dropped its subscription
                out.append((topic.decode(), body.decode()))
                last = time.time()
            if until(out):
                return out
        elif idle is not None and time.time() - last > idle:
            return out
    return out


def wait_subscribed(sub, timeout=60.0):
    """Wait until the daemon has applied every subscription sub made so far (an event, not a
    sleep): subscribe to "stats" too, wait for one (the daemon sends it every second), then drop
    that subscription again. ZeroMQ carries one connection's subscriptions in order, so the daemon
    sending us a stats message means it had the earlier ones too. Returns what else arrived
    meanwhile; raises TimeoutError after timeout (only a hung daemon gets there)."""
    prefixes = _PREFIXES.get(id(sub))
    sub.setsockopt_string(zmq.SUBSCRIBE, "stats")
    _DROP_STATS.discard(id(sub))
    got = collect(sub, lambda out: any(t == "stats" for t, _ in out), timeout=timeout)
    sub.setsockopt_string(zmq.UNSUBSCRIBE, "stats")
    if prefixes is not None and not any("stats".startswith(p) for p in prefixes):
        _DROP_STATS.add(id(sub))  # the test did not ask for stats: later collects skip them
    if not any(t == "stats" for t, _ in got):
        raise TimeoutError("no stats message within %g s: subscription not confirmed" % timeout)
    return [(t, b) for t, b in got if t != "stats"]


def signal_pos(seq, n, k=0):
    import math
    t = seq / 120.0
    return [[100.0 * (m + 1) + 20 * math.sin(0.7 * t + m + k), 5 * math.cos(3.1 * t * (m + 1)),
             0.1 * math.sin(2 * math.pi * 17 * t) + k] for m in range(n)]
