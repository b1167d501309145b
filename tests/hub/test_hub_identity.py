#!/usr/bin/python3
"""mocap-hub in front of three real mocapd (ipc:// in one temp dir):

1. 30 streams fed with one mocap-feed each over the list of the three ingest endpoints: each
   daemon runs exactly the streams the rendezvous hash (tests/proto/gen_hrw_vectors.py, the
   PROTOCOL.md rule in Python) gives it (its own log names them), every daemon gets some;
   `mocap-sub --ndjson` on the hub's publish endpoint records, per stream, lines byte-identical to
   `mocap-clean --ndjson` of the same file (the live round-trip rule of tests/cli:
   stream copies equal but for n); no event of the hub's own (no conflict, no end) among them.
2. Subscriptions flow upstream: a marker's spectrum is computed by the daemon (its own control
   `streams` lists the marker under "spectrum") only while a subscriber of the hub holds
   spectrum.<s>.<marker>, and spectrum messages come through the hub meanwhile.
3. Control on the hub: status merges (3 daemons up, stream count); streams lists every live
   stream with its daemon; profile/config/reset are answered by the owner (the same reply as
   the owner's own endpoint gives); an unknown stream is refused naming the field.
4. The same name fed to two daemons: one `conflict` event on event.<s>, with both daemon names.
5. mocap-web on the hub: its control relay lists every live stream, and a tab subscribing to
   stream. gets every live stream's description (re-sent by each daemon for the newcomer).
Tolerance: none (byte equality; exact lists).
"""
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hubutil import (Checks, Cluster, WebSocket, by_stream, clean_lines, compare_stream, exe,  # noqa: E402
                     ndjson_lines, schema_errors, synth, until, wait_for_line)

C = Checks("hub-identity")
N_STREAMS = 30


def part1(cl):
    files = [synth(cl.path("s%02d.csv" % i), "--duration", "2", "--markers", "6", "--seed", str(i + 1))
             for i in range(N_STREAMS)]
    rec = cl.path("rec.ndjson")
    sub = cl.sub(rec, "--ndjson", "--topic", "stream.", "--topic", "frame.", "--topic", "settled.",
                 "--topic", "bands.", "--topic", "event.", "--topic", "stats")
    cl.probe_subscribed(rec, "a")
    owners = {"s%02d" % i: cl.owner("s%02d" % i) for i in range(N_STREAMS)}
    counts = [list(owners.values()).count(k) for k in range(cl.n)]
    C.check(all(c > 0 for c in counts), "the hash spreads 30 streams over 3 daemons", str(counts))
    for batch in range(0, N_STREAMS, 10):
        # half the feeders name the endpoints comma-separated, half repeat --endpoint
        procs = []
        for i in range(batch, batch + 10):
            if i % 2:
                procs.append(subprocess.Popen([exe("mocap-feed"), "--fast"] + sum(
                    [["--endpoint", cl.ep(k, "in")] for k in range(cl.n)], []) + [files[i]],
                    stderr=subprocess.PIPE))
            else:
                procs.append(cl.feed(files[i], "--fast"))
        for i, p in zip(range(batch, batch + 10), procs):
            err = p.communicate(timeout=300)[1].decode()
            C.check(p.returncode == 0 and err == "", "mocap-feed s%02d exit 0, quiet" % i, err[:200])
    for i in range(N_STREAMS):
        until(lambda: has_end_event(rec, "s%02d" % i), 120, "end of s%02d" % i)
    sub.terminate()
    sub.wait(60)
    logs = [cl.daemon_log(k) for k in range(cl.n)]
    wrong = [s for s, k in owners.items() if ("stream %s: " % s) not in logs[k]
             or any(("stream %s: " % s) in logs[j] for j in range(cl.n) if j != k)]
    C.check(not wrong, "every stream ran on the daemon the hash names, and only there (%s per daemon)"
            % counts, "wrong: %s" % wrong)
    got = by_stream(ndjson_lines(rec))
    C.check(sorted(got) == sorted(owners), "the recording holds the 30 streams", str(sorted(got))[:200])
    for i in range(N_STREAMS):
        name = "s%02d" % i
        compare_stream(C, name, got.get(name, []), clean_lines(files[i]))
    hub_ev = [ln for lines in got.values() for ln in lines if b'"detail":"mocap-hub:' in ln]
    C.check(not hub_ev, "no event of the hub's own", hub_ev[0][:200].decode() if hub_ev else "")


def has_end_event(path, name):
    head = b'{"topic":"event.%s",' % name.encode()
    return any(ln.startswith(head) and b'"kind":"end"' in ln for ln in ndjson_lines(path))


def live_stream(cl, name, *extra):
    f = synth(cl.path(name + ".csv"), "--duration", "600", "--markers", "4", "--seed", "3")
    p = cl.feed(f, "--stream", name, *extra)
    until(lambda: any(s.get("stream") == name for s in cl.hub_call({"cmd": "streams"})["streams"]),
          60, "%s in the hub's streams" % name)
    return p


def part2_3(cl):
    # three names, one per daemon
    names, taken = [], set()
    for i in range(200):
        n = "live%d" % i
        if cl.owner(n) not in taken:
            taken.add(cl.owner(n))
            names.append(n)
        if len(names) == cl.n:
            break
    feeds = [live_stream(cl, n) for n in names]
    spec = names[0]
    own = cl.ep(cl.owner(spec), "ctl")

    def spectrum_of():
        st = cl.call(own, {"cmd": "streams"})
        return next(s for s in st["streams"] if s["stream"] == spec)["spectrum"]
    C.check(spectrum_of() == [], "no subscriber: the owner computes no spectrum of %s" % spec)
    s = cl.subscriber("spectrum.%s.Hips" % spec)
    until(lambda: spectrum_of() == ["Hips"], 60, "spectrum computed")
    C.check(True, "a hub subscriber of spectrum.%s.Hips: the owner computes it (streams: spectrum "
            "[\"Hips\"])" % spec)
    got = s.poll(60000) and s.recv_multipart()
    C.check(got and got[0] == b"spectrum.%s.Hips" % spec.encode() and json.loads(got[1])["type"] == "spectrum",
            "spectrum messages come through the hub")
    s.close()
    until(lambda: spectrum_of() == [], 60, "spectrum stopped")
    C.check(True, "the subscriber gone: the owner stops computing it (streams: spectrum [])")

    st = cl.hub_call({"cmd": "status"})
    C.check(st["ok"] and st["hub"] and st["daemons_up"] == 3 and st["streams"] == 3 and
            [d["state"] for d in st["daemons"]] == ["up"] * 3 and
            all(d["status"]["ok"] for d in st["daemons"]),
            "hub status: 3 daemons up, 3 streams, each daemon's own status", json.dumps(st)[:300])
    ss = cl.hub_call({"cmd": "streams"})["streams"]
    C.check(sorted((e["stream"], e["daemon"]) for e in ss) ==
            sorted((n, "d%d" % cl.owner(n)) for n in names), "hub streams: each live stream with its daemon",
            str([(e["stream"], e["daemon"]) for e in ss]))
    def fixed(r):  # profile: the region-2 RMS and the lever estimate move on as frames come in
        for m in r.get("markers", []):
            m.pop("region2_rms_mm", None)
            m.pop("lever_mm", None)
        r.pop("classes", None)
        return r
    for req in ({"cmd": "profile", "stream": spec}, {"cmd": "config", "stream": spec, "marker": "Hips"}):
        a, b = cl.hub_call(req), cl.call(own, req)
        C.check(a and a.get("ok") and fixed(a) == fixed(b),
                "%s through the hub = the owner's own reply (profile: but for the moving RMS and lever)" % req["cmd"],
                json.dumps(a)[:200])
    r = cl.hub_call({"cmd": "reset", "stream": names[1]})
    C.check(r and r.get("ok") and r.get("stream") == names[1], "reset routed to %s's daemon" % names[1],
            json.dumps(r))
    r = cl.hub_call({"cmd": "profile", "stream": "nosuch"})
    C.check(r == {"ok": False, "error": "stream: no stream 'nosuch'"}, "unknown stream refused", json.dumps(r))
    r = cl.hub_call({"cmd": "config"})
    C.check(not r["ok"] and r["error"].startswith("stream:"), "config without stream refused, naming the field",
            r["error"])
    r = cl.hub_call({"cmd": "stauts"})
    C.check(not r["ok"] and r["error"].startswith("cmd: unknown command 'stauts'"), "unknown command", r["error"])
    r = subprocess.run([exe("mocap-ctl"), "--endpoint", cl.hub_ctl, "--timeout", "60000", "streams"], capture_output=True, text=True,
                       timeout=60)
    C.check(r.returncode == 0 and all(n in r.stdout for n in names), "mocap-ctl streams on the hub lists them")

    # 5. mocap-web on the hub
    web = os.path.join(os.environ.get("MOCAP_BUILD_ROOT", ""), "client", "mocap-web")
    if os.path.exists(web):
        w = subprocess.Popen([web, "--endpoint", cl.hub_pub, "--control", cl.hub_ctl, "--listen", "127.0.0.1:0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = w.stdout.readline()
        port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        ws = WebSocket(port)
        ws.send({"op": "ctl", "id": 7, "req": {"cmd": "streams"}})
        m = ws.recv()
        while m.get("type") != "ctl":
            m = ws.recv()
        C.check(sorted(e["stream"] for e in m["reply"]["streams"]) == sorted(names),
                "mocap-web's control relay on the hub lists every live stream", json.dumps(m)[:200])
        ws.send({"op": "sub", "topics": ["stream."]})
        seen, deadline = set(), time.time() + 60
        while not seen >= set(names) and time.time() < deadline:
            m = ws.recv()
            if m.get("topic", "").startswith("stream.") and m["msg"]["type"] == "stream":
                seen.add(m["msg"]["stream"])
        C.check(seen == set(names), "a mocap-web tab subscribing to stream. gets all %d live streams' "
                "descriptions" % len(names), str(sorted(seen)))
        ws.close()
        w.terminate()
        w.wait(60)
    else:
        C.check(False, "mocap-web not built (libwebsockets-dev missing)")

    # 4. the same name on two daemons
    other = next(k for k in range(cl.n) if k != cl.owner(spec))
    f = synth(cl.path("dup.csv"), "--duration", "600", "--markers", "4")
    rec = cl.path("conflict.ndjson")
    sub = cl.sub(rec, "--ndjson", "--topic", "event.")
    cl.probe_subscribed(rec, "b")
    dup = cl.feed(f, "--stream", spec, endpoints=cl.ep(other, "in"))
    until(lambda: any(b'"kind":"conflict"' in ln for ln in ndjson_lines(rec)), 60, "conflict event")
    dup.terminate()
    dup.wait(60)
    until(lambda: not cl.hub_call({"cmd": "status"})["conflicts"], 60, "conflict resolved")
    sub.terminate()
    sub.wait(60)
    conf = [json.loads(ln)["msg"] for ln in ndjson_lines(rec) if b'"kind":"conflict"' in ln]
    C.check(len(conf) == 1 and conf[0]["stream"] == spec and "'d%d'" % cl.owner(spec) in conf[0]["detail"]
            and "'d%d'" % other in conf[0]["detail"], "one conflict event naming both daemons",
            json.dumps(conf)[:300])
    C.check(conf and not schema_errors(conf[0]), "the conflict event validates against proto/schema/event.json",
            str(conf and schema_errors(conf[0])))
    for p in feeds:
        p.terminate()
        p.wait(60)


def main():
    cl = Cluster(3)
    try:
        part1(cl)
        part2_3(cl)
    finally:
        rc = cl.stop()
    C.check(rc == 0, "mocap-hub stops on SIGTERM with exit 0", str(rc))
    C.done()


if __name__ == "__main__":
    main()
