#!/usr/bin/python3
"""mocap-clean over a corpus (issue 19 point 1 and --shard/--merge-summaries of point 2).

A corpus of mocap-synth recordings in nested folders, real files of ../shared/data (read in
place, given as file arguments: outputs at their base names), an HTR file
named .dat (found by content), a text file and a hidden file (not recordings: ignored) and two
bad files from tests/formats/bad. Checks: outputs at the inputs' relative paths; each output
byte-identical to `mocap-clean INPUT -o OUT` (NDJSON and --csv); the summary CSV's columns and
values (frames = duration x rate, markers, gaps_filled = the output's "filled" events, status,
error); exit 1 with the bad files listed; resume (all skipped, nothing rewritten, the summary's
numbers kept), a touched input or config redone, --force redoes all; SIGINT after the first
output appears: exit 1, no temporary or partial output, the summary lists what finished, a
second run completes it; --shard K/N: disjoint, union = all, file i of the sorted list in shard
i mod N; --merge-summaries = the unsharded summary, a missing shard named (exit 1); --manifest;
two inputs onto one output refused; usage errors exit 2.
Usage: test_corpus.py MOCAP_CLEAN MOCAP_SYNTH
"""
import csv
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

clean, synth = [os.path.abspath(a) for a in sys.argv[1:3]]
here = os.path.dirname(os.path.abspath(__file__))
data = os.path.join(os.environ.get("MOCAP_SHARED") or os.path.join(here, "..", "..", "..", "shared"),
                    "data")
badd = os.path.join(here, "..", "formats", "bad")
check = pyutil.Checks()
COLS = ["input", "output", "frames", "markers", "gaps_filled", "seconds", "status", "error"]


def run(*args, **kw):
    return subprocess.run([clean] + list(args), capture_output=True, text=True, **kw)


def rows(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        return head, [dict(zip(head, x)) for x in r]


def tree(d):
    out = set()
    for root, _, files in os.walk(d):
        for f in files:
            out.add(os.path.relpath(os.path.join(root, f), d))
    return out


def wait_for(cond, cap):
    end = time.monotonic() + cap
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.01)
    return False


def same_as_single(inp, outp, extra=()):
    with tempfile.TemporaryDirectory() as t:
        one = os.path.join(t, os.path.basename(outp))
        r = run(inp, "-o", one, "-q", *extra)
        return r.returncode == 0 and open(one, "rb").read() == open(outp, "rb").read()


tmp = tempfile.mkdtemp(prefix="mocap-corpus-")
try:
    c = os.path.join(tmp, "corpus")
    os.makedirs(os.path.join(c, "s1", "deep"))
    os.makedirs(os.path.join(c, "s2"))
    os.makedirs(os.path.join(c, ".hidden"))
    synth_files = {}
    for i, rel in enumerate(["s1/a.csv", "s1/deep/b.csv", "s2/c.csv", "d.csv"]):
        subprocess.run([synth, "--duration", "3", "--seed", str(i + 1), "--gaps", "-o",
                        os.path.join(c, rel)], check=True)
        synth_files[rel] = 360
    subprocess.run([synth, "--duration", "2", "--format", "htr", "-o", os.path.join(c, "s2", "h.dat")],
                   check=True)
    shutil.copy(os.path.join(c, "d.csv"), os.path.join(c, ".hidden", "x.csv"))
    open(os.path.join(c, "README.txt"), "w").write("not a recording\n")
    realp = [os.path.join(data, rel) for rel in ("c3d/Eb015pi.c3d", "trc/T.trc", "htr/jab.HTR",
                                                 "bvh/test_mocapbank.bvh")
             if os.path.exists(os.path.join(data, rel))]
    real = [os.path.basename(p) for p in realp]
    check(len(real) == 4, "real files of ../shared/data", str(real))
    ins = [c] + realp
    shutil.copy(os.path.join(badd, "bvh_bad_channel.bvh"), os.path.join(c, "s1", "bad.bvh"))
    shutil.copy(os.path.join(badd, "c3d_short.c3d"), os.path.join(c, "s2", "short.c3d"))
    expect = {"s1/a.ndjson", "s1/deep/b.ndjson", "s2/c.ndjson", "d.ndjson", "s2/h.ndjson",
              "s1/bad.ndjson", "s2/short.ndjson"}
    expect |= {os.path.splitext(r)[0] + ".ndjson" for r in real}
    bad = {"s1/bad.ndjson", "s2/short.ndjson"}

    out = os.path.join(tmp, "out")
    r = run(*ins, "-o", out, "--jobs", "2")
    check(r.returncode == 1, "a bad file: exit 1", "rc %d" % r.returncode)
    tail = r.stderr[r.stderr.find("files failed:"):]
    check("2 of %d files failed:" % len(expect) in r.stderr and "bad.bvh:5" in tail and
          "short.c3d" in tail, "the failed files listed", r.stderr[-400:])
    check("\r" not in r.stderr and "ETA" not in r.stderr, "no progress bar when stderr is no terminal")
    got = tree(out)
    check(got == (expect - bad) | {"mocap-clean-summary.csv"}, "outputs at the relative paths",
          str(sorted(got)))
    head, rs = rows(os.path.join(out, "mocap-clean-summary.csv"))
    check(head == COLS, "summary columns", str(head))
    by = {x["output"]: x for x in rs}
    check(set(by) == expect, "one summary row per file", str(sorted(by)))
    check(all(by[o]["status"] == "failed" and by[o]["error"] for o in bad) and
          "Wrotation" in by["s1/bad.ndjson"]["error"], "bad files: status failed with the reason",
          str([by[o]["error"] for o in bad if o in by]))
    good = sorted(expect - bad)
    check(all(by[o]["status"] == "ok" and by[o]["error"] == "" and float(by[o]["seconds"]) >= 0
              for o in good), "good files: status ok, no error, seconds")
    for rel, n in synth_files.items():
        o = rel[:-4] + ".ndjson"
        body = open(os.path.join(out, o)).read()
        check(by[o]["frames"] == str(n) and by[o]["markers"] == "20" and
              by[o]["gaps_filled"] == str(body.count('"kind":"filled"')) and
              int(by[o]["gaps_filled"]) > 0, "summary of %s: frames, markers, gaps filled" % rel,
              str(by[o]))
    check(by["s2/h.ndjson"]["status"] == "ok" and by["s2/h.ndjson"]["frames"] == "240",
          "an HTR named .dat is found and read by content", str(by["s2/h.ndjson"]))
    ident = [o for o in good if same_as_single(by[o]["input"], os.path.join(out, o))]
    check(ident == good, "NDJSON byte-identical to one mocap-clean per file",
          "%d of %d" % (len(ident), len(good)))

    # --csv: the same for the CSV tier output
    outc = os.path.join(tmp, "outcsv")
    r = run(os.path.join(c, "s1"), *realp, "-o", outc, "--csv", "--jobs", "2", "-q")
    _, rc_ = rows(os.path.join(outc, "mocap-clean-summary.csv"))
    okc = [x for x in rc_ if x["status"] == "ok"]
    check(len(okc) == 2 + len(real) and
          all(same_as_single(x["input"], os.path.join(outc, x["output"]), ["--csv"]) for x in okc),
          "--csv outputs (file arguments: base names) byte-identical to single runs",
          str([x["output"] for x in rc_]))

    # --to trc and --to c3d: the marker files too
    outt = os.path.join(tmp, "outtrc")
    r = run(*realp, os.path.join(c, "d.csv"), "-o", outt, "--to", "trc", "--jobs", "1", "-q")
    _, rt = rows(os.path.join(outt, "mocap-clean-summary.csv"))
    check(r.returncode == 0 and len(rt) == len(real) + 1 and
          all(same_as_single(x["input"], os.path.join(outt, x["output"])) for x in rt),
          "--to trc outputs byte-identical to single runs (-o NAME.trc)", r.stderr[-300:])

    # a terminal: one progress line for the corpus
    import pty
    master, slave = pty.openpty()
    p = subprocess.Popen([clean] + ins + ["-o", os.path.join(tmp, "outtty"), "--jobs", "2"],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    tty = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        tty += chunk
    p.wait()
    os.close(master)
    bar = tty.decode(errors="replace")
    check("\r[" in bar and "/%d files" % len(expect) in bar and "frames/s" in bar and
          ("ETA" in bar or "done" in bar), "on a terminal: the corpus progress line", bar[-300:])

    # resume: everything up to date is skipped, nothing rewritten, numbers kept
    mt = {o: os.stat(os.path.join(out, o)).st_mtime_ns for o in good}
    r = run(*ins, "-o", out, "--jobs", "2")
    _, rs2 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    by2 = {x["output"]: x for x in rs2}
    check(all(by2[o]["status"] == "skipped" for o in good) and
          all(by2[o]["status"] == "failed" for o in bad), "second run: good files skipped, bad retried")
    check(all(os.stat(os.path.join(out, o)).st_mtime_ns == mt[o] for o in good), "skipped outputs untouched")
    check(all(by2[o][k] == by[o][k] for o in good for k in ("frames", "markers", "gaps_filled")),
          "skipped rows keep the previous numbers")
    past = time.time() - 100  # outputs made older than their inputs, not inputs dated ahead
    os.utime(os.path.join(out, "s2", "c.ndjson"), (past, past))
    r = run(*ins, "-o", out, "--jobs", "2")
    _, rs3 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    redone = sorted(x["output"] for x in rs3 if x["status"] == "ok")
    check(redone == ["s2/c.ndjson"], "an input newer than its output is redone", str(redone))
    cfg = os.path.join(tmp, "mocapd.json")
    open(cfg, "w").write("{}\n")
    # each output 1 ms newer than its own input, the config 1 ms newer than every output: the
    # times come from the inputs' own mtimes, since a fresh copy of ../shared may be seconds old
    # (the shared files are never touched), and the outputs redone below must be newer again
    ms = 1000000
    latest = 0
    for o in good:
        if by[o]["input"].startswith(tmp):
            os.utime(by[o]["input"], ns=(int(past - 100) * 10**9,) * 2)
        t = os.stat(by[o]["input"]).st_mtime_ns + ms
        os.utime(os.path.join(out, o), ns=(t, t))
        latest = max(latest, t)
    os.utime(cfg, ns=(latest + ms, latest + ms))
    r = run(*ins, "-o", out, "-q")
    _, rs4 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    check(all(x["status"] != "ok" for x in rs4), "outputs newer than inputs: skipped without --config")
    r = run(*ins, "-o", out, "--config", cfg, "-q")
    _, rs4 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    check(sorted(x["output"] for x in rs4 if x["status"] == "ok") == good,
          "a config newer than the outputs: all redone")
    r = run(*ins, "-o", out, "--config", cfg, "-q")
    _, rs5 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    check(all(x["status"] != "ok" for x in rs5), "then up to date again")
    r = run(*ins, "-o", out, "--config", cfg, "--force", "-q")
    _, rs6 = rows(os.path.join(out, "mocap-clean-summary.csv"))
    check(sorted(x["output"] for x in rs6 if x["status"] == "ok") == good, "--force redoes all")

    # interruption: SIGINT once the first output exists (20 files of ~0.2 s each: the signal lands
    # while the later ones are still to do however slowly this process notices the first)
    NBIG = 20
    big = os.path.join(tmp, "big")
    os.mkdir(big)
    for i in range(NBIG):
        subprocess.run([synth, "--duration", "60", "--seed", str(i + 10), "-o",
                        os.path.join(big, "t%d.csv" % i)], check=True)
    outi = os.path.join(tmp, "outi")
    p = subprocess.Popen([clean, big, "-o", outi, "--jobs", "1", "-q"], stderr=subprocess.PIPE,
                         text=True)

    def first_output():
        return os.path.isdir(outi) and any(f.endswith(".ndjson") for f in os.listdir(outi))
    appeared = wait_for(first_output, 60)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    check(appeared and p.returncode == 1 and "interrupted" in err,
          "SIGINT after the first output: exit 1, 'interrupted'", "rc %s: %s" % (p.returncode, err[-300:]))
    left = tree(outi)
    check(not any(".tmp." in f for f in left), "no temporary file left", str(sorted(left)))
    done = sorted(f for f in left if f.endswith(".ndjson"))
    check(0 < len(done) < NBIG, "some files done, not all", str(done))
    check(all(same_as_single(os.path.join(big, f[:-7] + ".csv"), os.path.join(outi, f)) for f in done),
          "every output left is complete (identical to a single run)")
    _, ri = rows(os.path.join(outi, "mocap-clean-summary.csv"))
    check(sorted(x["output"] for x in ri) == done and all(x["status"] == "ok" for x in ri),
          "the summary lists what finished", str(ri))
    r = run(big, "-o", outi, "--jobs", "2", "-q")
    _, ri2 = rows(os.path.join(outi, "mocap-clean-summary.csv"))
    check(r.returncode == 0 and sorted(x["status"] for x in ri2) ==
          sorted(["skipped"] * len(done) + ["ok"] * (NBIG - len(done))),
          "a second run completes it, skipping what was done")

    # Ctrl-C on a terminal: SIGINT to the whole process group, the workers die of it directly
    outg = os.path.join(tmp, "outg")
    p = subprocess.Popen([clean, big, "-o", outg, "--jobs", "2", "-q"], stderr=subprocess.PIPE,
                         text=True, start_new_session=True)

    def first_output_g():
        return os.path.isdir(outg) and any(f.endswith(".ndjson") for f in os.listdir(outg))
    appeared = wait_for(first_output_g, 60)
    os.killpg(p.pid, signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    left = tree(outg)
    _, rg = rows(os.path.join(outg, "mocap-clean-summary.csv"))
    done = sorted(f for f in left if f.endswith(".ndjson"))
    check(appeared and p.returncode == 1 and "interrupted" in err and "failed" not in err and
          not any(".tmp." in f for f in left) and sorted(x["output"] for x in rg) == done,
          "SIGINT to the process group: interrupted, no failure reported, no temporary, summary "
          "= the outputs", "rc %s %s %s" % (p.returncode, err[-200:], sorted(left)))

    # shards: stable partition of the sorted list; merge
    outs = os.path.join(tmp, "outs")
    order = sorted(expect)
    parts = []
    for k in range(3):
        r = run(*ins, "-o", outs, "--shard", "%d/3" % k, "-q")
        _, rk = rows(os.path.join(outs, "mocap-clean-summary.shard-%d-of-3.csv" % k))
        parts.append(sorted(x["output"] for x in rk))
    flat = sorted(x for pp in parts for x in pp)
    check(flat == order and len(set(flat)) == len(flat), "--shard K/3: disjoint, union = all")
    check(all(parts[k] == [order[i] for i in range(len(order)) if i % 3 == k] for k in range(3)),
          "--shard: file i of the sorted list in shard i mod N", str(parts))
    merged = os.path.join(tmp, "merged.csv")
    r = run("--merge-summaries", outs, "-o", merged)
    _, rm = rows(merged)
    _, ru = rows(os.path.join(out, "mocap-clean-summary.csv"))
    key = ["input", "output", "status", "error"]
    check(r.returncode == 1 and [[x[k] for k in key] for x in rm] ==
          [[x[k] for k in key] for x in sorted(rs, key=lambda x: x["output"])],
          "--merge-summaries: the rows of the unsharded run; exit 1 (bad files)", r.stderr[-300:])
    check("2 of %d files failed" % len(expect) in r.stderr and "bad.bvh" in r.stderr,
          "--merge-summaries lists the failures")
    os.unlink(os.path.join(outs, "mocap-clean-summary.shard-1-of-3.csv"))
    r = run("--merge-summaries", outs)
    check(r.returncode == 1 and "shard-1-of-3.csv is missing" in r.stderr,
          "--merge-summaries names a missing shard", r.stderr[-300:])

    # the summary CSV's quoting: commas, doubled quotes, line breaks survive a merge (against
    # Python's csv module); a malformed file is named with its line
    q = os.path.join(tmp, "quoted.csv")
    tricky = [["in,1.csv", "o1.ndjson", "1", "2", "3", "0.5", "failed", 'say "no", twice\nthen stop'],
              ["in2.csv", "o0.ndjson", "4", "5", "6", "0.25", "ok", ""]]
    with open(q, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLS)
        w.writerows(tricky)
    mq = os.path.join(tmp, "merged-q.csv")
    r = run("--merge-summaries", q, "-o", mq)
    with open(mq, newline="") as f:
        back = list(csv.reader(f))
    check(r.returncode == 1 and back == [COLS] + sorted(tricky, key=lambda x: x[1]),
          "--merge-summaries: quoted fields kept exactly, sorted by output", str(back))
    with open(q, "w") as f:
        f.write(",".join(COLS) + "\n" + "a,b,1,2,3,4,ok,\n" + 'a,b,1,2,3,4,ok,"open\n')
    r = run("--merge-summaries", q)
    check(r.returncode == 1 and "quoted.csv:3:" in r.stderr, "a malformed summary: file:line",
          r.stderr.strip())

    # --manifest: relative paths kept under OUTDIR
    man = os.path.join(tmp, "list.txt")
    open(man, "w").write("# two files\ncorpus/s1/a.csv\n\n./corpus/s2/c.csv\n")
    outm = os.path.join(tmp, "outm")
    r = run("--manifest", man, "-o", outm, "-q", cwd=tmp)
    check(r.returncode == 0 and tree(outm) == {"corpus/s1/a.ndjson", "corpus/s2/c.ndjson",
                                                "mocap-clean-summary.csv"},
          "--manifest: outputs at the listed relative paths", r.stderr + str(tree(outm)))
    open(man, "w").write("corpus/../corpus/d.csv\n")
    r = run("--manifest", man, "-o", outm, "-q", cwd=tmp)
    check(r.returncode == 1 and "list.txt:1:" in r.stderr, "--manifest: '..' refused with file:line",
          r.stderr)

    # two inputs, one output; usage errors
    col = os.path.join(tmp, "col")
    os.mkdir(col)
    shutil.copy(os.path.join(c, "d.csv"), os.path.join(col, "x.csv"))
    shutil.copy(os.path.join(data, "trc", "T.trc"), os.path.join(col, "x.trc"))
    r = run(col, "-o", os.path.join(tmp, "outx"))
    check(r.returncode == 1 and "would both be written to x.ndjson" in r.stderr,
          "two inputs onto one output refused", r.stderr)
    for args, what in [([c], "corpus without -o"), ([c, "-o", out, "--jobs", "0"], "--jobs 0"),
                       ([c, "-o", out, "--shard", "3/3"], "--shard 3/3"),
                       ([c, "-o", out, "--shard", "1"], "--shard 1"),
                       ([c, "-o", out, "--elan"], "--elan in corpus mode"),
                       (["--merge-summaries"], "--merge-summaries without input")]:
        r = run(*args)
        check(r.returncode == 2 and "try --help" in r.stderr, "usage error: " + what,
              "rc %d %s" % (r.returncode, r.stderr.strip()))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
check.finish()
