#!/usr/bin/python3
"""mocap-clean --method fft end to end against the numpy definition (fft_clean() of
tests/filter/gen_fftclean_vectors.py) over the issue-15 grid: for every rate (30/60/100/120/250)
and order (1-4) one marker CSV of 4 markers (cut-offs 0.25/1/4/12 Hz by per-marker override),
each axis a different ramp+sines+noise, each marker's column the 10 run lengths of the grid
{2, padlen+1, 50, 0.5 s, 3 s, L-1, L, L+1, 2L+B, 30 s} one after another, split by gaps longer
than max_gap_s (so each is its own gap-free run). The settled CSV (--csv --tier settled) must be
fft_clean() of every run at every sample within 1e-9·std(run) plus the output's rounding
(12 significant digits: 1e-11·|y|); nulls in the gaps; settled speed the central differences of
those positions (one-sided at run edges). filter.method "fft" from the config and --method fft
over a config's "iir" give the same bytes. Also: --summary's max |dev| and <1 mm for fft and iir
equal what the settled positions say against the input; --elan -o NEW/NESTED is made (mkdir -p)
and carries the fft positions; several inputs with --csv -o NEW make NEW; a file in the way is
exit 1 naming it; --report's settled positions are the fft ones; mocapd refuses "fft" at config
load (--check-config and a real start) with one line; the live tier is the same either way.
Usage: check_fftclean.py MOCAP_CLEAN MOCAPD
"""
import base64
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "filter"))
import pyutil  # noqa: E402
import gen_fftclean_vectors as ref  # noqa: E402

clean, mocapd = sys.argv[1:3]
check = pyutil.Checks(quiet=True)
NAMES = ["zz%d" % k for k in range(len(ref.CUTOFFS))]


def build(fs, order, seed):
    """Columns [rows, 3*markers] with NaN gaps; runs[m] = [(start, n, family)]."""
    G = math.floor(0.25 * fs + 1e-9)
    cols, runs = [], []
    for m, fc in enumerate(ref.CUTOFFS):
        lens = ref.lengths(order, fc, fs)
        parts, rr, pos = [], [], 0
        for j, (fam, n) in enumerate(lens.items()):
            cell = seed + 40 * m + j
            axes = np.stack([ref.signal(n, fs, 3 * cell + a) for a in range(3)], axis=1)
            parts.append(axes)
            rr.append((pos, n, fam))
            pos += n
            parts.append(np.full((G + 7, 3), np.nan))
            pos += G + 7
        cols.append(np.concatenate(parts))
        runs.append(rr)
    rows = max(len(c) for c in cols)
    data = np.full((rows, 3 * len(cols)), np.nan)
    for m, c in enumerate(cols):
        data[:len(c), 3 * m:3 * m + 3] = c
    return data, runs


def write_csv(path, data, fs):
    with open(path, "w") as f:
        f.write("time," + ",".join("%s_%s" % (n, a) for n in NAMES for a in "xyz") + "\n")
        for i, row in enumerate(data):
            f.write(repr(i / fs) + "," +
                    ",".join("" if math.isnan(v) else repr(float(v)) for v in row) + "\n")


def write_cfg(path, order, method):
    cfg = {"filter": {"order": order, "method": method},
           "markers": {n: {"cutoff_hz": fc} for n, fc in zip(NAMES, ref.CUTOFFS)}}
    with open(path, "w") as f:
        json.dump(cfg, f)


def read_out(path):
    """mocap-clean --csv: time, then per marker x,y,z,speed,accel -> (pos[rows,m,3], speed[rows,m])."""
    with open(path) as f:
        r = list(csv.reader(f))
    body = r[1:]
    v = np.array([[float(c) if c != "" else np.nan for c in row[1:]] for row in body])
    v = v.reshape(len(body), len(NAMES), 5)
    return v[:, :, :3], v[:, :, 3]


def run(args, want=0):
    p = subprocess.run(args, capture_output=True, text=True)
    check(p.returncode == want, "%s exit %d" % (" ".join(os.path.basename(a) for a in args[:6]), want),
          "got %d: %s" % (p.returncode, p.stderr.strip()[-300:]))
    return p


worst = {fam: 0.0 for fam in ref.FAMILIES}
worst_tol = 0.0  # worst |diff| / tolerance
worst_speed = 0.0
samples = 0
with tempfile.TemporaryDirectory(prefix="mocap-fftclean-") as tmp:
    seed = 0
    kept = None
    for fs in ref.RATES:
        for order in ref.ORDERS:
            seed += 1000
            data, runs = build(fs, order, seed)
            inp = os.path.join(tmp, "in_%g_%d.csv" % (fs, order))
            write_csv(inp, data, fs)
            # the method from the config, and --method over a config's "iir": the same bytes
            cfg_fft = os.path.join(tmp, "fft_%g_%d.json" % (fs, order))
            cfg_iir = os.path.join(tmp, "iir_%g_%d.json" % (fs, order))
            write_cfg(cfg_fft, order, "fft")
            write_cfg(cfg_iir, order, "iir")
            out, out2 = os.path.join(tmp, "out.csv"), os.path.join(tmp, "out2.csv")
            run([clean, inp, "--config", cfg_fft, "--rate", repr(fs), "--csv", "-q", "-o", out])
            run([clean, inp, "--config", cfg_iir, "--method", "fft", "--rate", repr(fs), "--csv",
                 "-q", "-o", out2])
            check(open(out).read() == open(out2).read(), "fs %g order %d: --method fft over "
                  "config iir == config fft" % (fs, order))
            pos, spd = read_out(out)
            check(pos.shape[0] == data.shape[0], "fs %g order %d: %d settled rows" % (fs, order, len(pos)),
                  "want %d" % data.shape[0])
            x = data.reshape(len(data), len(NAMES), 3)
            for m, fc in enumerate(ref.CUTOFFS):
                ends = [0]
                for start, n, fam in runs[m]:
                    yref = np.stack([ref.fft_clean(x[start:start + n, m, a], fs, fc, order)
                                     for a in range(3)], axis=1)
                    got = pos[start:start + n, m, :]
                    sd = np.std(x[start:start + n, m, :], axis=0)
                    err = np.abs(got - yref)
                    tol = 1e-9 * sd + 1e-11 * np.abs(yref)
                    ok = bool(np.all(err <= tol))
                    rel = float(np.max(err / np.where(sd > 0, sd, 1)))
                    worst[fam] = max(worst[fam], rel)
                    worst_tol = max(worst_tol, float(np.max(err / tol)))
                    samples += 3 * n
                    check(ok, "fs %g order %d fc %g run %s (n %d) == numpy fft_clean" %
                          (fs, order, fc, fam, n), "worst |diff|/std %.3g" % rel)
                    # speed from these positions: central, one-sided at the run's edges
                    if n >= 2:
                        g = np.gradient(yref, axis=0) * fs if n > 1 else None
                        sref = np.sqrt(((g) ** 2).sum(axis=1))
                        # gradient's edges are one-sided differences; the interior central
                        # differences |p[i+1]-p[i-1]|/(2dt) equal |gradient| per axis combined
                        es = np.abs(spd[start:start + n, m] - sref)
                        stol = 1e-9 * fs * max(float(np.max(sd)), 1e-3) + 1e-10 * np.abs(sref)
                        worst_speed = max(worst_speed, float(np.max(es / (fs * max(float(np.max(sd)), 1e-3)))))
                        check(bool(np.all(es <= stol)), "fs %g order %d fc %g run %s: settled "
                              "speed from the fft positions" % (fs, order, fc, fam),
                              "max diff %.3g" % float(np.max(es)))
                    gap = pos[start + n:start + n + 3, m, :]
                    check(bool(np.all(np.isnan(gap))), "fs %g order %d fc %g: null after run %s" %
                          (fs, order, fc, fam))
            if fs == 120.0 and order == 2:
                kept = (inp, cfg_fft, cfg_iir, data, pos, runs)

    print("mocap-clean --method fft vs numpy fft_clean, %d samples; worst |diff|/std(run) per "
          "family (tolerance 1e-9 + output rounding):" % samples)
    for fam in ref.FAMILIES:
        print("  %-9s %.3g" % (fam, worst[fam]))
    print("  (the output has 12 significant digits: at n = 2 the rounding of |y| ~ 300 mm is what"
          " shows; worst |diff| / (1e-9·std + 1e-11·|y|) = %.3g)" % worst_tol)
    print("  settled speed: worst |diff|/(fs·std) %.3g" % worst_speed)

    # --summary: max |dev| and <1 mm of both methods, against the settled positions vs the input
    inp, cfg_fft, cfg_iir, data, pos_fft, runs = kept
    x = data.reshape(len(data), len(NAMES), 3)

    def summary_row(method):
        p = run([clean, inp, "--config", cfg_iir, "--method", method, "--rate", "120", "--csv",
                 "-q", "--summary", "-o", os.path.join(tmp, "s.csv")])
        pos, _ = read_out(os.path.join(tmp, "s.csv"))
        d = np.sqrt(((pos - x) ** 2).sum(axis=2))
        valid = ~np.isnan(d)
        want_max, want_pct = float(np.max(d[valid])), 100.0 * float(np.mean(d[valid] < 1.0))
        row = [ln for ln in p.stderr.splitlines() if ln.strip().startswith("other")]
        check(len(row) == 1, "--summary --method %s: one 'other' row" % method, p.stderr[-400:])
        if row:
            f = row[0].split()
            got_max, got_pct = float(f[-2]), float(f[-1].rstrip("%"))
            check(abs(got_max - want_max) <= 1e-3 * want_max, "--summary --method %s: max |dev| "
                  "%g == settled vs input %.6g" % (method, got_max, want_max))
            check(abs(got_pct - want_pct) <= 0.006, "--summary --method %s: <1 mm %g%% == %.4f%%" %
                  (method, got_pct, want_pct))
        head = p.stderr.splitlines()[0] if p.stderr else ""
        check(("fft" in head) == (method == "fft"), "--summary --method %s names the tier" % method,
              head)
        return want_max
    dfft, diir = summary_row("fft"), summary_row("iir")
    check(abs(dfft - diir) > 1e-6, "the two methods' deviations differ (%g vs %g)" % (dfft, diir))

    # --elan -o NEW/NESTED: made as mkdir -p, and it carries the fft positions
    edir = os.path.join(tmp, "new", "nested", "elan")
    run([clean, inp, "--config", cfg_fft, "--rate", "120", "--elan", "-q", "-o", edir])
    ecsv = os.path.join(edir, os.path.basename(inp)[:-4] + ".csv")
    check(os.path.isfile(ecsv), "--elan -o made %s" % edir)
    if os.path.isfile(ecsv):
        rows = [ln.rstrip("\n").split(",") for ln in open(ecsv) if not ln.startswith("#")]
        ev = np.array([[float(c) for c in r[1:]] for r in rows]).reshape(len(rows), len(NAMES), 5)
        d = np.abs(ev[:, :, :3] - pos_fft)
        ok = bool(np.all((d <= 1e-5 + 1e-9 * np.abs(pos_fft)) | (np.isnan(ev[:, :, :3]) & np.isnan(pos_fft))))
        check(ok and len(rows) == len(pos_fft), "--elan CSV positions are the fft ones (%d rows)" % len(rows),
              "max diff %g" % float(np.nanmax(d)))
    # several inputs with --csv -o NEW: made; a file in the way: exit 1 naming it
    mdir = os.path.join(tmp, "multi", "out")
    run([clean, inp, inp, "--config", cfg_fft, "--rate", "120", "--csv", "-q", "-o", mdir])
    check(len(os.listdir(mdir)) == 2 if os.path.isdir(mdir) else False, "--csv -o NEW (2 inputs) made it")
    blocker = os.path.join(tmp, "file")
    open(blocker, "w").close()
    p = run([clean, inp, "--elan", "-q", "-o", os.path.join(blocker, "d")], want=1)
    check(len(p.stderr.strip().splitlines()) == 1 and "cannot create directory '%s'" % blocker in p.stderr,
          "a file in the way of -o DIR: one line naming it", p.stderr.strip())

    # the live tier stays the causal IIR filter: --tier live is the same bytes either way
    lv = []
    for method in ("fft", "iir"):
        o = os.path.join(tmp, "live_%s.csv" % method)
        run([clean, inp, "--config", cfg_iir, "--method", method, "--rate", "120", "--csv", "--tier",
             "live", "-q", "-o", o])
        lv.append(open(o).read())
    check(lv[0] == lv[1] and len(lv[0]) > 1000, "--tier live: the same bytes with --method fft and iir")

    # --ndjson: the stream message says "method":"fft" (and validates), one settled message per
    # input frame in seq order, with the --csv positions
    nd = os.path.join(tmp, "o.ndjson")
    run([clean, inp, "--config", cfg_fft, "--rate", "120", "--ndjson", "-q", "-o", nd])
    msgs = [json.loads(ln)["msg"] for ln in open(nd)]
    st = [m for m in msgs if m.get("type") == "stream"]
    check(len(st) == 1 and st[0].get("method") == "fft", "--ndjson stream message: method fft")
    try:
        import jsonschema
        schema = json.load(open(os.path.join(HERE, "..", "..", "proto", "schema", "stream.json")))
        errs = list(jsonschema.Draft202012Validator(schema).iter_errors(st[0])) if st else ["none"]
        check(not errs, "fft stream message validates against proto/schema/stream.json", str(errs[:1]))
    except ImportError:
        pass
    sm = [m for m in msgs if m.get("type") == "frame" and m.get("tier") == "settled"]
    check([m["seq"] for m in sm] == list(range(len(pos_fft))), "--ndjson: one settled message per "
          "frame, seq 0..%d in order" % (len(pos_fft) - 1), "got %d" % len(sm))
    if len(sm) == len(pos_fft):
        pj = np.array([[p if p is not None else [np.nan] * 3 for p in m["pos"]] for m in sm], dtype=float)
        same = (pj == pos_fft) | (np.isnan(pj) & np.isnan(pos_fft))
        check(bool(np.all(same)), "--ndjson settled positions == --csv settled positions")

    # --report carries the fft positions in its settled tier
    html = os.path.join(tmp, "r.html")
    run([clean, "--report", html, inp, "--config", cfg_fft, "--rate", "120"])
    text = open(html).read()
    mo = re.search(r'window\.MOCAP_REPORT=(\{.*?\});?</script>', text, re.S)
    check(mo is not None, "--report: window.MOCAP_REPORT found")
    if mo:
        rep = json.loads(mo.group(1))
        sp = np.frombuffer(base64.b64decode(rep["settled"]["pos"]), dtype=np.float32)
        sp = sp.reshape(-1, len(NAMES), 3).astype(float)
        d = np.abs(sp - pos_fft)
        ok = sp.shape == pos_fft.shape and bool(np.all((d <= 1e-6 * np.abs(pos_fft) + 1e-6) |
                                                       (np.isnan(sp) & np.isnan(pos_fft))))
        check(ok, "--report settled positions are the fft ones (float32)",
              "shape %s, max diff %g" % (sp.shape, float(np.nanmax(d)) if sp.shape == pos_fft.shape else -1))

    # mocapd refuses "fft" at config load: --check-config, and a real start, one line each
    for args in (["--check-config"], ["--ingest", "ipc://%s/i" % tmp, "--publish", "ipc://%s/p" % tmp,
                                      "--control", "ipc://%s/c" % tmp]):
        p = subprocess.run([mocapd, "--config", cfg_fft] + args, capture_output=True, text=True,
                           timeout=60)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        check(p.returncode == 1 and len(lines) == 1 and 'filter.method "fft" is offline only' in lines[0]
              and cfg_fft in lines[0], "mocapd %s refuses filter.method fft with one line" % args[0],
              "exit %d: %s" % (p.returncode, p.stderr.strip()))
    p = subprocess.run([mocapd, "--config", cfg_iir, "--check-config"], capture_output=True, text=True,
                       timeout=60)
    check(p.returncode == 0, "mocapd --check-config takes filter.method iir", p.stderr.strip())
check.done()
