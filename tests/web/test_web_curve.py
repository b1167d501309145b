#!/usr/bin/python3
"""tests/web/test_web_curve.py — mocap-web end to end with CURVE (issue 17 point 2), no browser:
mocapd with `security`; mocap-feed --server-key --key with a feed key; mocap-web --server-key
--key with a read key; a WebSocket client (plain socket: the RFC 6455 handshake with the page's own
Origin, masked text frames out, frames in) subscribes to the stream and receives its frame
messages, the seqs the feeder sent and the marker count of the file.
A second mocap-web with a key the daemon does not list gets nothing — its tab sees bridge status
messages but no frame, "relayed" stays 0 and "handshake_failed" grows — and says so in one stderr
line; a third one with a wrong --server-key says that instead. The stream is live all the while
(the good mocap-web keeps receiving it). Every wait is for a message or a line.
Usage: test_web_curve.py MOCAP_WEB MOCAP_FEED MOCAP_CTL"""
import base64
import json
import os
import queue
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from pyutil import Checks  # noqa: E402
import dutil  # noqa: E402

WEB, FEED, CTL = sys.argv[1:4]
C = Checks("web-curve")
LIMIT = float(os.environ.get("WAIT_LIMIT", "60"))  # only stops a hung test
tmp = tempfile.mkdtemp(prefix="mocap-web-curve-")
procs = []


def keygen(name):
    out = os.path.join(tmp, name + ".key")
    r = subprocess.run([CTL, "keygen", out], capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise SystemExit("keygen failed: " + r.stderr)
    pub = r.stdout.split()[1]
    sec = [ln.split()[1] for ln in open(out).read().splitlines() if ln.startswith("secret ")][0]
    return {"pair": out, "pub_file": out + ".pub", "pub": pub, "sec": sec}


class Lines:
    """A process's stderr, read on a thread: wait() for a line holding a text."""

    def __init__(self, stream):
        self.q, self.seen = queue.Queue(), []
        threading.Thread(target=self._read, args=(stream,), daemon=True).start()

    def _read(self, stream):
        for ln in stream:
            self.q.put(ln)

    def wait(self, text):
        t0 = time.monotonic()
        for ln in self.seen:
            if text in ln:
                return ln
        while time.monotonic() - t0 < LIMIT:
            try:
                ln = self.q.get(timeout=1)
            except queue.Empty:
                continue
            self.seen.append(ln)
            if text in ln:
                return ln
        return None

    def all(self):
        while True:
            try:
                self.seen.append(self.q.get_nowait())
            except queue.Empty:
                return "".join(self.seen)


def start_web(d, server_pub_file, key_file):
    p = subprocess.Popen([WEB, "--listen", "127.0.0.1:0", "--endpoint", d.publish, "--control", d.control,
                          "--server-key", server_pub_file, "--key", key_file],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    procs.append(p)
    line = p.stdout.readline()  # waits for the ready line
    if "listening on http://127.0.0.1:" not in line:
        p.kill()
        raise SystemExit("mocap-web did not start: %r %s" % (line, p.stderr.read()))
    return p, int(line.split("http://127.0.0.1:")[1].split("/")[0]), Lines(p.stderr)


class WS:
    """A minimal RFC 6455 client: the upgrade, masked text frames out, text frames in."""

    def __init__(self, port):
        self.s = socket.create_connection(("127.0.0.1", port))
        self.s.settimeout(LIMIT)
        key = base64.b64encode(os.urandom(16)).decode()
        req = ("GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: mocap\r\n"
               "Origin: http://127.0.0.1:%d\r\n\r\n" % (port, key, port))
        self.s.sendall(req.encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            k = self.s.recv(4096)
            if not k:
                break
            self.buf += k
        head, _, self.buf = self.buf.partition(b"\r\n\r\n")
        self.status = head.split(b"\r\n")[0].decode("latin-1")

    def send(self, obj):
        data = json.dumps(obj).encode()
        mask = os.urandom(4)
        n = len(data)
        hdr = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack(">H", n))
        self.s.sendall(hdr + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _need(self, n):
        while len(self.buf) < n:
            k = self.s.recv(65536)
            if not k:
                raise EOFError("WebSocket closed")
            self.buf += k

    def recv(self):
        """The next text message, parsed (fragments joined; pings and others skipped)."""
        parts = []
        while True:
            self._need(2)
            b0, b1 = self.buf[0], self.buf[1]
            n, off = b1 & 0x7F, 2
            if n == 126:
                self._need(4)
                n, off = struct.unpack(">H", self.buf[2:4])[0], 4
            elif n == 127:
                self._need(10)
                n, off = struct.unpack(">Q", self.buf[2:10])[0], 10
            self._need(off + n)
            payload, self.buf = self.buf[off:off + n], self.buf[off + n:]
            op = b0 & 0x0F
            if op == 8:
                raise EOFError("WebSocket close frame")
            if op in (1, 0):
                parts.append(payload)
                if b0 & 0x80:
                    return json.loads(b"".join(parts))

    def until(self, cond):
        """Messages until cond(msg) is true: (that msg or None, every message read)."""
        got = []
        t0 = time.monotonic()
        while time.monotonic() - t0 < LIMIT:
            m = self.recv()
            got.append(m)
            if cond(m):
                return m, got
        return None, got


try:
    keys = {n: keygen(n) for n in ("server", "feed", "web", "admin", "stranger", "other")}
    with open(os.path.join(tmp, "clients.keys"), "w") as f:
        for role, name in (("feed", "feed"), ("read", "web"), ("admin", "admin")):
            f.write("%s %s the %s client\n" % (role, keys[name]["pub"], name))
    cfg = {"security": {"server_key": keys["server"]["pair"], "clients": os.path.join(tmp, "clients.keys")},
           "idle_timeout_s": 0}
    d = dutil.Daemon(config=cfg, curve=(keys["server"]["pub"], keys["admin"]["pub"], keys["admin"]["sec"]))

    # a small recording: 4 markers, 240 frames at 120 Hz
    markers = ("HipsW", "KneeW", "AnkleW", "ToeW")
    csv_path = os.path.join(tmp, "web.csv")
    with open(csv_path, "w") as f:
        f.write("time," + ",".join("%s_%s" % (m, a) for m in markers for a in "xyz") + "\n")
        for i in range(240):
            f.write("%.17g," % (i / 120.0) + ",".join("%.6f" % (100 * m + 10 * (i % 17) + a)
                                                     for m in range(4) for a in range(3)) + "\n")

    good, gport, glog = start_web(d, keys["server"]["pub_file"], keys["web"]["pair"])
    ws = WS(gport)
    C("101" in ws.status, "WebSocket upgrade with the dashboard's Origin", ws.status)
    ws.send({"op": "sub", "topics": ["frame.webcurve", "stream.webcurve"]})
    m, _ = ws.until(lambda m: m.get("type") == "subscribed")
    C(m is not None and m.get("topics") == 2, "subscribed to the stream's topics", str(m))

    feed = subprocess.Popen([FEED, "--endpoint", d.ingest, "--stream", "webcurve", "--loop", "--speed", "4",
                             "--server-key", keys["server"]["pub_file"], "--key", keys["feed"]["pair"],
                             csv_path], stderr=subprocess.PIPE, text=True)
    procs.append(feed)
    frames = []
    t0 = time.monotonic()
    while len(frames) < 40 and time.monotonic() - t0 < LIMIT:
        x = ws.recv()
        if x.get("topic") == "frame.webcurve":
            frames.append(x["msg"])
    C(len(frames) == 40, "feed key -> mocapd -> mocap-web (read key) -> WebSocket: 40 frame messages",
      "%d frames; mocap-web stderr: %s" % (len(frames), glog.all()[:300]))
    seqs = [f["seq"] for f in frames]
    C(all(b == a + 1 for a, b in zip(seqs, seqs[1:])) and seqs[0] < 240,
      "the frames are the feeder's, in order", str(seqs[:8]))
    C(all(f.get("stream") == "webcurve" and len(f.get("pos", [])) == 4 for f in frames),
      "each frame: the stream's name and its 4 markers", json.dumps(frames[0])[:200] if frames else "")
    C(not any("refused" in ln or "failed" in ln for ln in glog.all().splitlines()),
      "the good mocap-web says nothing about a refusal", glog.all()[:300])

    # a key the daemon does not list: nothing, and one clear stderr line
    bad, bport, blog = start_web(d, keys["server"]["pub_file"], keys["stranger"]["pair"])
    bws = WS(bport)
    bws.send({"op": "sub", "topics": ["frame.webcurve", "stream.webcurve"]})
    ln = blog.wait("refused this client's CURVE key")
    C(ln is not None and d.publish in ln and "read or admin" in ln,
      "unlisted --key: one stderr line naming the endpoint and the cause", (ln or blog.all())[:300])
    m, got = bws.until(lambda m: m.get("type") == "bridge" and m.get("handshake_failed", 0) >= 1)
    C(m is not None and m.get("relayed") == 0, "unlisted --key: bridge status handshake_failed %s, relayed %s"
      % (m and m.get("handshake_failed"), m and m.get("relayed")), str(m))
    # the stream is live meanwhile: the good tab gets more frames; the bad one none (two more
    # bridge messages, one second apart, are the bound of "none")
    more = 0
    while more < 10:
        if ws.recv().get("topic") == "frame.webcurve":
            more += 1
    n_bridge = 0
    while n_bridge < 2:
        x = bws.recv()
        got.append(x)
        n_bridge += x.get("type") == "bridge"
    C(not any(x.get("topic", "").startswith(("frame.", "stream.")) for x in got),
      "unlisted --key: the tab receives no stream data while the good one does",
      str([x.get("topic") or x.get("type") for x in got][:10]))
    C(blog.all().count("refused this client's CURVE key") == 1, "... said once, not per retry",
      blog.all()[:500])
    st = subprocess.run([CTL, "--endpoint", d.control, "--json", "--server-key", keys["server"]["pub_file"],
                         "--key", keys["admin"]["pair"], "status"], capture_output=True, text=True, timeout=60)
    C(st.returncode == 0, "the daemon still answers its admin", st.stderr)

    # a wrong --server-key: a different line
    with open(os.path.join(tmp, "wrong.pub"), "w") as f:
        f.write("public %s\n" % keys["other"]["pub"])
    wrong, wport, wlog = start_web(d, os.path.join(tmp, "wrong.pub"), keys["web"]["pair"])
    ln = wlog.wait("CURVE handshake with")
    C(ln is not None and "wrong --server-key" in ln and d.publish in ln,
      "wrong --server-key: one stderr line naming the endpoint and the cause", (ln or wlog.all())[:300])

    for p in (bad, wrong, good):
        p.terminate()
        C(p.wait(timeout=LIMIT) == 0, "mocap-web exits 0 on SIGTERM")
    feed.terminate()
    feed.wait(timeout=LIMIT)
    C(d.stop() == 0, "mocapd exits 0")
finally:
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()
    shutil.rmtree(tmp, ignore_errors=True)
C.finish()
