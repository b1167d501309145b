#!/usr/bin/env python3
"""tests/daemon/test_security_reload.py — SIGHUP rereads mocapd's CURVE client list (PROTOCOL.md
"Security: CURVE and roles"), with pyzmq as an independent client:

1. a key added to the clients file is refused before SIGHUP (no reply, stats.refused.unknown_key
   grows) and answered after it;
2. a key removed from the file is refused for new connections after SIGHUP, while a connection it
   made before (a REQ socket and a PUSH socket that keeps feeding) keeps going: libzmq asks the
   ZAP handler once per connection, at the handshake;
3. a clients file that does not parse on SIGHUP (a line over the 1024-byte limit) keeps the list
   read before, with one log line naming file:line, and the daemon keeps running;
4. a new server key pair in the key file is not used before a restart, and the SIGHUP log line
   says so; clients of the running pair still connect;
5. an over-long line (the limit is 1024 bytes) in the clients file or the server key file stops
   mocapd at start (and --check-config) with exit 1 and one line naming file:line (at start
   followed by the general "mocapd could not start").
Every wait is for an event: a reply, a stats message, a log line (bounded only so a hung daemon
fails the test instead of hanging it).
"""
import json
import os
import signal
import sys
import tempfile
import time

import zmq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dutil  # noqa: E402

import pyutil  # noqa: E402  (on the path dutil set)

LIMIT = float(os.environ.get("WAIT_LIMIT", "60"))  # only stops a hung test
C = pyutil.Checks("daemon-security-reload")


def check(cond, what, detail=""):
    return C(cond, what, "" if cond else str(detail)[:800])


keypair = dutil.curve_keypair


def write_clients(path, entries, extra=""):
    with open(path, "w") as f:
        f.write("# role key comment\n")
        for role, (pub, _), comment in entries:
            f.write("%s %s %s\n" % (role, pub, comment))
        f.write(extra)


def write_pair(path, pair):
    with open(path, "w") as f:
        f.write("public %s\nsecret %s\n" % pair)
    os.chmod(path, 0o600)


def until(cond, what):
    """Poll cond() (a file's content, a counter) until it holds; False if LIMIT passes first."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < LIMIT:
        v = cond()
        if v:
            return v
        time.sleep(0.02)  # the poll interval of a condition, not a wait for time to pass
    print("gave up waiting for " + what)
    return None


def reload_lines(d, n):
    """Wait for the n-th 'security: SIGHUP' client-list line (reloaded or kept) of the log."""
    def lines():
        ls = [ln for ln in d.logtext().splitlines()
              if "security: SIGHUP: " in ln and "client list" in ln]
        return ls if len(ls) >= n else None
    return until(lines, "SIGHUP line %d" % n) or []


def stats_refused(stats_sub, reason, above):
    """Wait for a stats message whose refused[reason] > above; return that count (or None)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < LIMIT:
        if stats_sub.poll(500):
            _, body = stats_sub.recv_multipart()
            c = json.loads(body).get("refused", {}).get(reason, 0)
            if c > above:
                return c
    return None


def last_refused(stats_sub, reason):
    """refused[reason] of the next stats message."""
    if not stats_sub.poll(int(LIMIT * 1000)):
        return None
    while True:  # the newest one queued
        _, body = stats_sub.recv_multipart()
        if not stats_sub.poll(0):
            return json.loads(body).get("refused", {}).get(reason, 0)


def test_reload():
    keydir = tempfile.mkdtemp(prefix="mocapd-reload-keys-")
    srv = keypair()
    admin, reader, feeder, newcomer = keypair(), keypair(), keypair(), keypair()
    server_key = os.path.join(keydir, "server.key")
    clients = os.path.join(keydir, "clients.keys")
    write_pair(server_key, srv)
    base = [("admin", admin, "the test's control client"), ("read", reader, "analysis PC")]
    write_clients(clients, base + [("feed", feeder, "capture PC")])
    cfg = {"security": {"server_key": server_key, "clients": clients}, "idle_timeout_s": 0}
    d = dutil.Daemon(config=cfg, curve=(srv[0],) + admin)
    socks = []

    def client(kind, keys, ep, server=srv[0]):
        s = d.ctx.socket(kind)
        s.setsockopt(zmq.LINGER, 0)
        d.secure(s, (server,) + tuple(keys))
        s.connect(ep)
        socks.append(s)
        return s

    def answered(keys, server=srv[0]):
        """A fresh REQ with keys: its status reply, or None when a refusal was counted first."""
        before = last_refused(stats, "unknown_key")
        s = client(zmq.REQ, keys, d.control, server)
        s.send_string('{"cmd":"status"}')
        t0 = time.monotonic()
        while time.monotonic() - t0 < LIMIT:
            if s.poll(200):
                return json.loads(s.recv_string())
            if stats.poll(0):
                _, body = stats.recv_multipart()
                if json.loads(body).get("refused", {}).get("unknown_key", 0) > before:
                    # refused: it must still have no reply
                    return None if s.poll(0) == 0 else json.loads(s.recv_string())
        return None

    try:
        stats = d.subscriber("stats")
        sub = d.subscriber("frame.")
        check(last_refused(stats, "unknown_key") == 0, "stats arrive, nothing refused yet")

        # an existing read connection and an existing feed connection, made before any reload
        old_req = client(zmq.REQ, reader, d.control)
        old_req.send_string('{"cmd":"status"}')
        check(old_req.poll(int(LIMIT * 1000)) and json.loads(old_req.recv_string())["ok"],
              "read key answered before the reload")
        push = client(zmq.PUSH, feeder, d.ingest)
        push.send_string(dutil.stream_msg("live", ["A", "B"]))
        seq = [0]

        def feed_and_see(n):
            """Feed n frames on the connection made first; True when they are published (the
            daemon holds a stream's newest 2 frames back until the next ones arrive)."""
            first, last = seq[0], seq[0] + n - 3
            for _ in range(n):
                push.send_string(dutil.frame_msg("live", seq[0], dutil.signal_pos(seq[0], 2)))
                seq[0] += 1
            got = dutil.collect(sub, lambda out: any(json.loads(b)["seq"] >= last
                                                     for t, b in out if t == "frame.live"),
                                timeout=LIMIT)
            seqs = [json.loads(b)["seq"] for t, b in got if t == "frame.live"]
            return bool(seqs) and max(seqs) >= last and min(seqs) <= max(first, 2)

        check(feed_and_see(20), "feed key's frames published before the reload")

        # 1. a key not listed yet is refused; added + SIGHUP: answered
        check(answered(newcomer) is None, "an unlisted key: no reply, counted as unknown_key")
        write_clients(clients, base + [("feed", feeder, "capture PC"), ("read", newcomer, "new PC")])
        d.signal(signal.SIGHUP)
        ls = reload_lines(d, 1)
        check(ls and "reloaded: 4 client key(s), was 3" in ls[-1], "SIGHUP: the added key is loaded", ls)
        r = answered(newcomer)
        check(r is not None and r.get("ok") is True, "the added key is answered after SIGHUP", r)

        # 2. the feed key revoked: new connections refused, the existing ones keep going
        write_clients(clients, base + [("read", newcomer, "new PC")])
        d.signal(signal.SIGHUP)
        ls = reload_lines(d, 2)
        check(ls and "reloaded: 3 client key(s), was 4" in ls[-1] and
              "connections already made keep their role" in ls[-1], "SIGHUP: the removed key is gone", ls)
        check(answered(feeder) is None,
              "the removed key: a new connection gets no reply (unknown_key)")
        before = last_refused(stats, "unknown_key")
        push2 = client(zmq.PUSH, feeder, d.ingest)
        push2.send_string(dutil.stream_msg("revoked", ["A", "B"]))
        for s in range(10):
            push2.send_string(dutil.frame_msg("revoked", s, dutil.signal_pos(s, 2)))
        check(stats_refused(stats, "unknown_key", before) is not None,
              "the removed key on ingest: refused and counted")
        check(feed_and_see(20), "the feed connection made before the reload keeps feeding")
        names = [x["stream"] for x in d.call({"cmd": "streams"})["streams"]]
        check(names == ["live"], "nothing from the removed key's new connection opened a stream", names)
        old_req.send_string('{"cmd":"status"}')
        check(old_req.poll(int(LIMIT * 1000)) and json.loads(old_req.recv_string())["ok"],
              "the read connection made before the reloads is still answered")

        # 3. a clients file that does not parse: the list read before stays, one line file:line
        long_comment = "x" * 1100
        write_clients(clients, base + [("feed", feeder, long_comment)])
        d.signal(signal.SIGHUP)
        ls = reload_lines(d, 3)
        want = "%s:4: line longer than 1024 bytes" % clients
        bad = [ln for ln in d.logtext().splitlines() if want in ln]
        check(len(bad) == 1 and "keeping the client list read before" in bad[0],
              "SIGHUP with an over-long line: one line naming file:line, old list kept", bad or ls)
        check(d.call({"cmd": "status"})["ok"] and d.proc.poll() is None, "... and the daemon runs on")
        r = answered(newcomer)
        check(r is not None and r.get("ok") is True, "... the kept list still admits the added key", r)
        check(answered(feeder) is None, "... and still refuses the removed one")

        # 4. a new server pair: not used before a restart, and the log says so
        write_clients(clients, base)
        write_pair(server_key, keypair())
        d.signal(signal.SIGHUP)
        ls = reload_lines(d, 4)
        pair = [ln for ln in d.logtext().splitlines() if "server key pair" in ln]
        check(len(pair) == 1 and "needs a restart" in pair[0] and srv[0][:8] in pair[0],
              "SIGHUP with a new server pair: one line saying it needs a restart", pair)
        r = answered(reader)
        check(r is not None and r.get("ok") is True, "... clients of the running pair still connect", r)
        check(ls and "reloaded: 2 client key(s), was 3" in ls[-1], "... while the client list is reloaded", ls)
    finally:
        for s in socks:
            s.close(0)
        check(d.stop() == 0, "daemon exits 0")


run_mocapd = dutil.run_mocapd


def test_long_lines():
    with tempfile.TemporaryDirectory(prefix="mocapd-longkeys-") as t:
        srv, cl = keypair(), keypair()
        sk, ck = os.path.join(t, "server.key"), os.path.join(t, "clients.keys")
        write_pair(sk, srv)
        # exactly 1024 bytes (without the newline) is within the limit, 1025 is not
        pre = "read %s " % cl[0]
        write_clients(ck, [], pre + "y" * (1024 - len(pre)) + "\n")
        cfg = {"security": {"server_key": sk, "clients": ck}}
        rc, err = run_mocapd(cfg, ["--check-config"])
        check(rc == 0, "a 1024-byte clients line is accepted", (rc, err))
        write_clients(ck, [], pre + "y" * (1025 - len(pre)) + "\n")
        for extra in ((), ("--check-config",)):
            rc, err = run_mocapd(cfg, extra)
            lines = [ln for ln in err.splitlines() if "clients.keys" in ln]
            check(rc == 1 and len(lines) == 1 and "%s:2: line longer than 1024 bytes" % ck in lines[0],
                  "a 1025-byte clients line: exit 1, one line naming file:line %s" % (extra,), (rc, err))
        write_clients(ck, [("read", cl, "ok")])
        with open(sk, "w") as f:
            f.write("# %s\npublic %s\nsecret %s\n" % ("z" * 1100, srv[0], srv[1]))
        rc, err = run_mocapd(cfg)
        lines = [ln for ln in err.splitlines() if "server.key" in ln]
        check(rc == 1 and len(lines) == 1 and "%s:1: line longer than 1024 bytes" % sk in lines[0],
              "an over-long line in the server key file: exit 1, one line naming file:line", (rc, err))


if __name__ == "__main__":
    test_reload()
    test_long_lines()
    C.finish()
