#!/usr/bin/python3
"""tests/web/test_origin.py — mocap-web refuses WebSocket upgrades from pages of other origins
(cross-site WebSocket hijacking): a real mocap-web on a free loopback port, raw HTTP upgrade
requests with various Origin headers; only its own origins (and --allow-origin ones) get
"101 Switching Protocols". Usage: test_origin.py MOCAP_WEB"""
import os
import shutil
import socket
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from pyutil import Checks  # noqa: E402

WEB = sys.argv[1]
C = Checks("web-origin")
tmp = tempfile.mkdtemp(prefix="mocap-origin-")


def start(*extra):
    p = subprocess.Popen([WEB, "--listen", "127.0.0.1:0", "--endpoint", "ipc://%s/pub" % tmp,
                          "--control", "ipc://%s/ctl" % tmp] + list(extra),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = p.stdout.readline()   # waits for the ready line, no sleep
    if "listening on http://127.0.0.1:" not in line:
        p.kill()
        raise SystemExit("mocap-web did not start: %r %s" % (line, p.stderr.read()))
    port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
    return p, port


def upgrade(port, origin, host=None):
    """Status line of the answer to a WebSocket upgrade with this Origin (None: no header)."""
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(60)
    req = ("GET / HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
           "Sec-WebSocket-Protocol: mocap\r\n" % (host or "127.0.0.1:%d" % port))
    if origin is not None:
        req += "Origin: %s\r\n" % origin
    s.sendall((req + "\r\n").encode())
    data = b""
    try:
        while b"\r\n" not in data:
            k = s.recv(4096)
            if not k:
                break
            data += k
    except OSError:
        pass
    s.close()
    return data.split(b"\r\n")[0].decode("latin-1")


try:
    p, port = start()
    own = "http://127.0.0.1:%d" % port
    for origin, ok in [(own, True), (own + "/", True), ("http://localhost:%d" % port, True),
                       ("HTTP://LOCALHOST:%d" % port, True), ("http://[::1]:%d" % port, True),
                       (None, True), ("", True),   # an empty header reads as none
                       ("https://evil.example.com", False), ("http://evil.example.com:%d" % port, False),
                       ("http://127.0.0.1:%d" % (port + 1 if port < 65535 else 1), False),
                       ("https://127.0.0.1:%d" % port, False), ("null", False),
                       ("http://127.0.0.1:%d.evil.example.com" % port, False),
                       ("http://127.0.0.1:%d@evil.example.com" % port, False),
                       ("x" * 5000, False)]:
        st = upgrade(port, origin)
        C(("101" in st) == ok, "Origin %r -> %s" % ((origin or "")[:60] if origin is not None else None,
                                                    "upgrade" if ok else "refused"), st)
    # DNS rebinding: a stranger's name pointing at 127.0.0.1 still carries its own Origin
    st = upgrade(port, "http://rebind.example:%d" % port, host="rebind.example:%d" % port)
    C("101" not in st, "rebinding page (Host and Origin rebind.example) refused", st)
    p.terminate()
    err = p.communicate(timeout=60)[1]
    C("refused a WebSocket from origin 'https://evil.example.com'" in err,
      "a refusal is logged with the origin", err.splitlines()[0] if err else "")
    C(err.count("refused a WebSocket") <= 20, "at most 20 refusal lines", str(err.count("\n")))

    p, port = start("--allow-origin", "http://lab-pc.example:8080",
                    "--allow-origin", "https://Dash.Example")
    for origin, ok in [("http://lab-pc.example:8080", True), ("https://dash.example:443", True),
                       ("http://dash.example", False), ("http://127.0.0.1:%d" % port, True),
                       ("https://evil.example.com", False)]:
        st = upgrade(port, origin)
        C(("101" in st) == ok, "with --allow-origin: Origin %r -> %s" % (origin, "upgrade" if ok else "refused"), st)
    p.terminate()
    p.communicate(timeout=60)

    p, port = start("--allow-origin", "*")
    C("101" in upgrade(port, "https://evil.example.com"), "--allow-origin '*' accepts any page")
    p.terminate()
    p.communicate(timeout=60)

    for bad in ["evil.example.com", "ftp://x", "http://", "http://h:0", "http://h:99999",
                "http://h/path"]:
        r = subprocess.run([WEB, "--allow-origin", bad], capture_output=True, text=True, timeout=60)
        C(r.returncode == 2 and "--allow-origin" in r.stderr and r.stderr.count("\n") == 1,
          "--allow-origin %r: usage error, one line" % bad, r.stderr.strip())
finally:
    shutil.rmtree(tmp, ignore_errors=True)
C.finish()
