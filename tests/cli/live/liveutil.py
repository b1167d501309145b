"""tests/cli/live/liveutil.py — helpers for the live-pipeline tests (mocap-feed, mocap-sub,
mocap-ctl against the real mocapd): start the daemon on ipc:// endpoints in a private temp dir and
always stop it, run the client tools, start a recorder and wait until it is subscribed, and the
check/summary harness of tests/pyutil.py. Run with /usr/bin/python3 (python3-zmq for the
test-side sockets)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

BUILD = os.environ.get("MOCAP_BUILD_ROOT") or os.path.join(os.path.dirname(__file__), "../../../build")
SOURCE = os.environ.get("MOCAP_SOURCE_ROOT") or os.path.join(os.path.dirname(__file__), "../../..")

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from pyutil import Checks, until  # noqa: E402,F401  (re-exported for the live tests)


def exe(name):
    sub = "daemon" if name == "mocapd" else "client"
    return os.path.join(BUILD, sub, name)


class Daemon:
    """The real mocapd on ipc:// endpoints in a temp dir. Use as a context manager."""

    def __init__(self, config=None, workers=2):
        self.dir = tempfile.mkdtemp(prefix="mocap-live-")
        self.ingest = "ipc://%s/ingest" % self.dir
        self.publish = "ipc://%s/publish" % self.dir
        self.control = "ipc://%s/control" % self.dir
        self.config_path = os.path.join(self.dir, "config.json")
        with open(self.config_path, "w") as f:
            json.dump(config or {}, f)
        self.log = open(os.path.join(self.dir, "mocapd.log"), "w+")
        self.proc = subprocess.Popen(
            [exe("mocapd"), "--config", self.config_path, "--ingest", self.ingest, "--publish",
             self.publish, "--control", self.control, "--workers", str(workers)],
            stderr=self.log)
        deadline = time.time() + 120  # only a hung start gets there
        while time.time() < deadline:
            r = self.ctl("status", timeout=300)
            if r.returncode == 0:
                return
            if self.proc.poll() is not None:
                raise RuntimeError("mocapd exited: " + self.logtext())
        self.stop()
        raise RuntimeError("mocapd not ready: " + self.logtext())

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.stop()

    def path(self, name):
        return os.path.join(self.dir, name)

    def logtext(self):
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()

    def ctl(self, *args, timeout=60000, json_out=False):  # ms: a reply that must come
        cmd = [exe("mocap-ctl"), "--endpoint", self.control, "--timeout", str(timeout)]
        if json_out:
            cmd.append("--json")
        return subprocess.run(cmd + list(args), capture_output=True, text=True,
                              timeout=timeout / 1000.0 + 30)

    def ctl_json(self, *args):
        r = self.ctl(*args, json_out=True)
        return json.loads(r.stdout) if r.stdout.strip() else None

    def feed(self, path, *args, wait=True, **kw):
        cmd = [exe("mocap-feed"), "--endpoint", self.ingest] + list(args) + [path]
        if wait:
            return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)
        return subprocess.Popen(cmd, stderr=subprocess.PIPE, **kw)

    def sub(self, out, *args, stdout=None):
        """Start mocap-sub writing to out (-o) with args; stats are always subscribed too, so that
        wait_subscribed() can see the daemon's first message."""
        cmd = [exe("mocap-sub"), "--endpoint", self.publish] + list(args)
        if out:
            cmd += ["-o", out]
        return subprocess.Popen(cmd, stdout=stdout, stderr=subprocess.PIPE)

    def stop(self, timeout=60.0):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        rc = self.proc.returncode
        if os.environ.get("MOCAP_KEEP_TMP") is None:
            shutil.rmtree(self.dir, ignore_errors=True)
        return rc


def wait_for_line(path, needle, timeout=60.0):
    """Wait until the file at path contains needle (the recorder flushes whenever it is idle).
    The bound only stops a hung test: keep it >= 60 s for what must come."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with open(path, "rb") as f:
                if needle.encode() in f.read():
                    return True
        except FileNotFoundError:
            pass
        time.sleep(0.02)
    return False


def synth(path, *args):
    subprocess.run([exe("mocap-synth")] + list(args) + ["-o", path], check=True, timeout=600)
    return path


def ndjson_lines(path):
    with open(path, "rb") as f:
        return f.read().split(b"\n")[:-1]


def topic_of(line):
    # Lines start with {"topic":"<topic>","msg": (proto_msg_ndjson_begin); topics need no escapes.
    assert line.startswith(b'{"topic":"'), line[:60]
    return line[10:line.index(b'"', 10)].decode()
