#!/usr/bin/python3
"""mocap-hub when a daemon dies and comes back: three real mocapd behind the hub, 9 streams fed in
real time through mocap-feed's endpoint list (rendezvous hash; names picked so that each daemon
gets three), recorded by `mocap-sub --ndjson`
on the hub. Mid-run the daemon holding the most streams is killed (-9):
- the others' streams are unaffected: every line, every seq (frame.<s> seq 0..N-1) byte-identical
  to `mocap-clean` of the same file;
- each of the dead daemon's streams ends with an `end` event from the hub naming the daemon; the
  hub's status shows it down, the other two up;
- restarted on its endpoints, it rejoins by itself: the hub shows it up again; its feeders
  resume (a `restart` event of each of its streams comes through the hub, then frames, then its
  own end); a stream started on it after the restart comes through the hub complete,
  byte-identical to mocap-clean.
Then another daemon leaves cleanly (SIGTERM) while it runs a stream: the stream ends with the
daemon's own shutdown and end events, the hub adds none, shows the daemon down, and up again once
it is restarted.
Every wait is on a message in the recording or a control reply. Tolerance: none (byte equality).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hubutil import (Checks, Cluster, by_stream, clean_lines, compare_stream, ndjson_lines,  # noqa: E402
                     schema_errors, synth, topic_of, until)

C = Checks("hub-failover")
# 12 s: the dead daemon's feeders must still be running when it is killed, once the recording
# shows 60 frames of every stream; a lagging recorder on a loaded machine eats into that margin
SECONDS = 12
FRAMES = SECONDS * 120


def events(lines, name):
    return [json.loads(ln)["msg"] for ln in lines if topic_of(ln) == "event." + name]


def run(cl):
    # three names per daemon (the hash of the temp dir's endpoints decides which names)
    names, per_d = [], [0] * cl.n
    for i in range(1000):
        n = "s%02d" % i
        if per_d[cl.owner(n)] < 3:
            per_d[cl.owner(n)] += 1
            names.append(n)
        if len(names) == 9:
            break
    owners = {n: cl.owner(n) for n in names}
    per = [sum(1 for n in names if owners[n] == k) for k in range(cl.n)]
    C.check(per == [3, 3, 3], "9 streams, 3 on each daemon by the hash", str(per))
    victim = per.index(max(per))
    dead = [n for n in names if owners[n] == victim]
    alive = [n for n in names if owners[n] != victim]
    files = {n: synth(cl.path(n + ".csv"), "--duration", str(SECONDS), "--markers", "6", "--seed", str(i + 1))
             for i, n in enumerate(names)}
    rec = cl.path("rec.ndjson")
    sub = cl.sub(rec, "--ndjson", "--topic", "stream.", "--topic", "frame.", "--topic", "settled.",
                 "--topic", "bands.", "--topic", "event.", "--topic", "stats")
    cl.probe_subscribed(rec, "a")
    feeds = {n: cl.feed(files[n]) for n in names}

    def frames_of(n):
        head = b'{"topic":"frame.%s",' % n.encode()
        return sum(1 for ln in ndjson_lines(rec) if ln.startswith(head))
    until(lambda: all(frames_of(n) > 60 for n in names), 60, "frames of all 9 streams")
    listed = {e["stream"]: e["daemon"] for e in cl.hub_call({"cmd": "streams"})["streams"]}
    C.check(listed == {n: "d%d" % owners[n] for n in names}, "hub streams: all 9, each on its hashed daemon",
            str(listed))

    cl.kill_daemon(victim)
    gone = "mocap-hub: daemon 'd%d'" % victim

    def hub_ends():
        lines = ndjson_lines(rec)
        return all(any(e["kind"] == "end" and e["detail"].startswith(gone) for e in events(lines, n))
                   for n in dead)
    until(hub_ends, 60, "the hub's end events")
    C.check(True, "killed d%d: each of its %d streams ends with the hub's end event" % (victim, len(dead)))
    st = cl.hub_call({"cmd": "status"})
    C.check([d["state"] for d in st["daemons"]] == ["down" if k == victim else "up" for k in range(3)]
            and st["streams"] == len(alive), "hub status: d%d down, the others up, %d streams"
            % (victim, len(alive)), json.dumps([d["state"] for d in st["daemons"]]))

    cl.start_daemon(victim)
    until(lambda: cl.hub_call({"cmd": "status"})["daemons"][victim]["state"] == "up", 60, "rejoin")
    C.check(True, "restarted d%d rejoins: the hub shows it up" % victim)
    fresh = next("new%d" % i for i in range(1000) if cl.owner("new%d" % i) == victim)
    ffile = synth(cl.path(fresh + ".csv"), "--duration", "2", "--markers", "6", "--seed", "99")
    fp = cl.feed(ffile)
    for n, p in list(feeds.items()) + [(fresh, fp)]:
        err = p.communicate(timeout=120)[1].decode()
        C.check(p.returncode == 0, "mocap-feed %s exit 0" % n, err.strip()[-200:])

    def all_ended():
        lines = ndjson_lines(rec)
        ok = all(any(e["kind"] == "end" and e["seq"] == FRAMES - 1 for e in events(lines, n)) for n in names)
        return ok and any(e["kind"] == "end" for e in events(lines, fresh))
    until(all_ended, 120, "every stream's own end event")
    sub.terminate()
    sub.wait(60)

    lines = ndjson_lines(rec)
    got = by_stream(lines)
    for n in alive:
        seqs = [json.loads(ln)["msg"]["seq"] for ln in got.get(n, []) if topic_of(ln) == "frame." + n]
        C.check(seqs == list(range(FRAMES)), "%s (on d%d): frame seq 0..%d, every one" % (n, owners[n], FRAMES - 1),
                "%d frames" % len(seqs))
        compare_stream(C, n, got.get(n, []), clean_lines(files[n]))
    for n in dead:
        ev = events(lines, n)
        kinds = [e["kind"] for e in ev]
        k_end = next(i for i, e in enumerate(ev) if e["detail"].startswith(gone))
        after = kinds[k_end + 1:]
        C.check(kinds[0] == "start" and "start" in after and "restart" in after and after[-1] == "end",
                "%s (on d%d): start, the hub's end, then start, restart (resumed) and its own end" % (n, victim),
                str(kinds))
        C.check(not schema_errors(ev[k_end]), "%s: the hub's end event validates against the event schema" % n,
                str(schema_errors(ev[k_end])))
        rs = next(e for e in ev[k_end:] if e["kind"] == "restart")
        C.check(rs["seq"] > 0 and rs["lost"] >= 0, "%s: the restart event says where it resumed (seq %d, %d lost)"
                % (n, rs["seq"], rs["lost"]))
    compare_stream(C, fresh + " (started on d%d after its restart)" % victim, got.get(fresh, []), clean_lines(ffile))
    st = cl.hub_call({"cmd": "status"})
    C.check(st["daemons_up"] == 3 and st["streams"] == 0, "hub status at the end: 3 up, no stream open",
            "%d up, %d streams" % (st["daemons_up"], st["streams"]))
    log = cl.hub_logtext()
    C.check(log.count("daemon 'd%d'" % victim + " (") >= 2 and log.count("is down") == 1,
            "the hub logged the death once and the rejoin", log[-300:])

    # a daemon that leaves cleanly (SIGTERM) ends its streams itself: the hub adds no end event
    leaver = (victim + 1) % cl.n
    name = next("leave%d" % i for i in range(1000) if cl.owner("leave%d" % i) == leaver)
    lfile = synth(cl.path(name + ".csv"), "--duration", "600", "--markers", "4")
    rec2 = cl.path("leave.ndjson")
    sub2 = cl.sub(rec2, "--ndjson", "--topic", "event.")
    cl.probe_subscribed(rec2, "b")
    lp = cl.feed(lfile)
    until(lambda: any(e["stream"] == name for e in cl.hub_call({"cmd": "streams"})["streams"]), 60,
          name + " listed")
    cl.procs[leaver].terminate()
    cl.procs[leaver].wait(60)
    until(lambda: cl.hub_call({"cmd": "status"})["daemons"][leaver]["state"] == "down", 60, "leaver down")
    until(lambda: any(e["kind"] == "end" for e in events(ndjson_lines(rec2), name)), 60, "leaver's end")
    lp.terminate()
    lp.wait(60)
    cl.start_daemon(leaver)
    until(lambda: cl.hub_call({"cmd": "status"})["daemons"][leaver]["state"] == "up", 60, "leaver back")
    sub2.terminate()
    sub2.wait(60)
    kinds = [(e["kind"], e["detail"].startswith("mocap-hub:")) for e in events(ndjson_lines(rec2), name)]
    C.check([k for k, _ in kinds] == ["start", "shutdown", "end"] and not any(h for _, h in kinds),
            "d%d stopped cleanly: its stream's own shutdown and end events, none from the hub; it rejoins"
            % leaver, str(kinds))


def main():
    cl = Cluster(3)
    try:
        run(cl)
    finally:
        rc = cl.stop()
    C.check(rc == 0, "mocap-hub exits 0 on SIGTERM", str(rc))
    C.done()


if __name__ == "__main__":
    main()
