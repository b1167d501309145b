#!/usr/bin/python3
"""bench/clean/run_clean.py - offline cleaning, side by side: `mocap-clean --ndjson` against
bench/reference_clean.py (numpy/scipy) on the paper-scale synthetic corpus (58 markers x 9400
frames at 120 Hz, made by `mocap-synth --markers 58 --duration 78.3333`). Alternates the two,
3 repetitions, medians; wall time and peak RSS of each child (os.wait4 ru_maxrss).
Target: mocap-clean >= 10x faster. Exit status 0 (benchmarks do not fail).
Also, side by side in the same repetitions: mocap-clean with its frames read ahead on a second
thread (the default with 2+ CPUs) against MOCAP_READ_AHEAD=off (read in the cleaning thread),
on that CSV corpus and on the same recording as HTR (`mocap-synth --format htr`).
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd, env=None):
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    err = p.stderr.read()
    _, status, ru = os.wait4(p.pid, 0)
    dt = time.monotonic() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError('%s failed (%d): %s' % (cmd[0], p.returncode, err.decode()[-300:]))
    return dt, ru.ru_maxrss, ru.ru_utime + ru.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--synth', required=True)
    ap.add_argument('--clean', required=True)
    ap.add_argument('--reference', required=True)
    ap.add_argument('--convert', help='mocap-convert: its --info reads every frame, so its CPU '
                    'time is the reading share of mocap-clean')
    ap.add_argument('--repeat', type=int, default=3)
    a = ap.parse_args()
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    with tempfile.TemporaryDirectory(prefix='mocap-bench-clean-') as tmp:
        csv = os.path.join(tmp, 'corpus.csv')
        subprocess.run([a.synth, '--markers', '58', '--duration', '78.3333', '-o', csv], check=True)
        with open(csv) as f:
            rows = sum(1 for line in f) - 1
        print('corpus: %s, %d frames x 58 markers, %.1f MB' % (os.path.basename(csv), rows,
                                                               os.path.getsize(csv) / 1e6))
        htr = os.path.join(tmp, 'corpus.htr')
        subprocess.run([a.synth, '--markers', '58', '--duration', '78.3333', '--format', 'htr',
                        '-o', htr], check=True)
        serial = dict(os.environ, MOCAP_READ_AHEAD='off')
        ahead = {'csv': [], 'htr': []}
        share = {'csv': [], 'htr': []}
        out_c = os.path.join(tmp, 'c.ndjson')
        out_p = os.path.join(tmp, 'p.ndjson')
        tc, tp, rc, rp, ratios, cc, cp, cratios = [], [], [], [], [], [], [], []
        for r in range(a.repeat):
            dc, mc, uc = run([a.clean, csv, '--ndjson', '-o', out_c])
            dp, mp, up = run(['/usr/bin/python3', a.reference, csv, '-o', out_p])
            for kind, path in (('csv', csv), ('htr', htr)):
                don = run([a.clean, path, '--ndjson', '-o', out_c])[0]
                doff, _, coff = run([a.clean, path, '--ndjson', '-o', out_c], env=serial)
                ahead[kind].append((don, doff))
                if a.convert:
                    share[kind].append((run([a.convert, '--info', path])[2], coff))
            cc.append(uc)
            cp.append(up)
            cratios.append(up / uc)
            tc.append(dc)
            tp.append(dp)
            rc.append(mc)
            rp.append(mp)
            ratios.append(dp / dc)
            print('  rep %d: mocap-clean %.2f s wall %.2f s CPU (%d MB out), reference_clean.py %.2f s'
                  ' wall %.2f s CPU (%d MB out), ratio wall %.1f CPU %.1f'
                  % (r + 1, dc, uc, os.path.getsize(out_c) / 1e6, dp, up,
                     os.path.getsize(out_p) / 1e6, dp / dc, up / uc), flush=True)
        print()
        print('%-22s %10s %10s %14s' % ('program', 'wall s', 'CPU s', 'peak RSS MB'))
        print('%-22s %10.2f %10.2f %14.1f' % ('mocap-clean --ndjson', statistics.median(tc),
                                              statistics.median(cc), statistics.median(rc) / 1024))
        print('%-22s %10.2f %10.2f %14.1f' % ('reference_clean.py', statistics.median(tp),
                                              statistics.median(cp), statistics.median(rp) / 1024))
        ratio = statistics.median(ratios)
        cratio = statistics.median(cratios)
        print('%-22s %10.1fx  target >= 10x  %s' % ('speed-up, wall (median)', ratio,
                                                    'met' if ratio >= 10 else 'MISSED'))
        print('%-22s %10.1fx  target >= 10x  %s  (CPU time: less sensitive to other load)'
              % ('speed-up, CPU (median)', cratio, 'met' if cratio >= 10 else 'MISSED'))
        print()
        print('mocap-clean --ndjson, frames read ahead on a second thread vs MOCAP_READ_AHEAD=off'
              ' (wall, median of the repetitions):')
        for kind in ('csv', 'htr'):
            on = statistics.median(x[0] for x in ahead[kind])
            off = statistics.median(x[1] for x in ahead[kind])
            pair = statistics.median(x[1] / x[0] for x in ahead[kind])
            print('  %s: read ahead %.2f s, off %.2f s: %.2fx (median of per-repetition ratios)'
                  % (kind, on, off, pair))
        if a.convert:
            print('reading\'s share of mocap-clean --ndjson (CPU of `mocap-convert --info`, which'
                  ' reads every frame, over mocap-clean\'s CPU with MOCAP_READ_AHEAD=off):')
            for kind in ('csv', 'htr'):
                r = statistics.median(x[0] / x[1] for x in share[kind])
                print('  %s: %.0f%% (reading %.3f s of %.3f s CPU, medians)'
                      % (kind, 100 * r, statistics.median(x[0] for x in share[kind]),
                         statistics.median(x[1] for x in share[kind])))
    return 0


if __name__ == '__main__':
    sys.exit(main())
