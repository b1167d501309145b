#!/usr/bin/python3
"""bench/residual/run_residual.py - residual analysis on the paper corpus (58 markers x 9400 frames
at 120 Hz: 540 grid points x 174 axes of sosfiltfilt), side by side in one run:
`mocap-clean --suggest-cutoffs` on 2 threads (the default on 2 CPUs), on 1 thread
(MOCAP_THREADS=1), and the numpy/scipy reference tests/residual/ref_residual.py (axes with the same
runs filtered together by sosfiltfilt along axis -1). Alternates them, medians of --repeat runs, and
checks that C and numpy agree (cut-off within one 0.1 Hz grid step). Target: <= 10 s on 2 cores.
Exit status 0 (benchmarks do not fail).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd, env=None):
    """Wall time, CPU time (user + sys of the child, from wait4) and stdout."""
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err, env=env)
        _, status, ru = os.wait4(p.pid, 0)
        dt = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        if os.waitstatus_to_exitcode(status) != 0:
            raise RuntimeError('%s failed: %s' % (cmd[0], err.read().decode()[-300:]))
        return dt, ru.ru_utime + ru.ru_stime, out.read().decode()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--synth', required=True)
    ap.add_argument('--clean', required=True)
    ap.add_argument('--convert', required=True)
    ap.add_argument('--reference', required=True)
    ap.add_argument('--repeat', type=int, default=3)
    a = ap.parse_args()
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    with tempfile.TemporaryDirectory(prefix='mocap-bench-residual-') as tmp:
        csv = os.path.join(tmp, 'corpus.csv')
        subprocess.run([a.synth, '--markers', '58', '--duration', '78.3333', '-o', csv], check=True)
        conv = os.path.join(tmp, 'corpus17.csv')
        subprocess.run([a.convert, csv, '-o', conv], check=True)
        t2, t1, tp, c2, c1, cp = [], [], [], [], [], []
        c_json = ref_json = None
        for r in range(a.repeat):
            d2, u2, out = run([a.clean, '--suggest-cutoffs', '--ndjson', csv],
                              env=dict(os.environ, MOCAP_THREADS='2'))
            c_json = json.loads(out)
            d1, u1, _ = run([a.clean, '--suggest-cutoffs', '--ndjson', csv],
                            env=dict(os.environ, MOCAP_THREADS='1'))
            dp, up, out = run(['/usr/bin/python3', a.reference, conv, '--rate', str(c_json['rate'])])
            ref_json = json.loads(out)
            t2.append(d2)
            t1.append(d1)
            tp.append(dp)
            c2.append(u2)
            c1.append(u1)
            cp.append(up)
            print('  rep %d: mocap-clean 2 threads %.2f s wall %.2f s CPU, 1 thread %.2f s wall %.2f s CPU,'
                  ' numpy reference %.2f s wall %.2f s CPU (load %.1f)'
                  % (r + 1, d2, u2, d1, u1, dp, up, os.getloadavg()[0]), flush=True)
        n = len(c_json['markers'])
        worst = max(abs(x['suggested_hz'] - y['suggested_hz'])
                    for x, y in zip(c_json['markers'], ref_json['markers'])
                    if x['suggested_hz'] is not None and y['suggested_hz'] is not None)
        same = all(x['status'] == y['status'] for x, y in zip(c_json['markers'], ref_json['markers']))
        print()
        print('corpus: %d markers x %d frames at %g Hz, %d grid points x %d axes'
              % (n, c_json['frames'], c_json['rate'], int(0.45 * c_json['rate'] / 0.1 + 1e-9), 3 * n))
        med = statistics.median
        print('%-38s %10s %10s' % ('program (medians)', 'wall s', 'CPU s'))
        print('%-38s %10.2f %10.2f' % ('mocap-clean --suggest-cutoffs, 2 thr', med(t2), med(c2)))
        print('%-38s %10.2f %10.2f' % ('mocap-clean --suggest-cutoffs, 1 thr', med(t1), med(c1)))
        print('%-38s %10.2f %10.2f' % ('ref_residual.py (numpy/scipy)', med(tp), med(cp)))
        print('ratio numpy / C in CPU time: %.1f; 2 threads on 2 idle cores need about CPU/2 = %.2f s'
              % (med(cp) / med(c2), med(c2) / 2))
        print('ratio numpy / C (2 threads): %.1f; 1 thread / 2 threads: %.2f'
              % (statistics.median(tp) / statistics.median(t2), statistics.median(t1) / statistics.median(t2)))
        print('C vs numpy: statuses %s, largest cut-off difference %.3g Hz (limit 0.1)'
              % ('equal' if same else 'DIFFER', worst))
        print('target <= 10 s on 2 cores: wall %s (%.2f s at this load), CPU/2 %s (%.2f s)'
              % ('met' if med(t2) <= 10 else 'NOT met', med(t2), 'met' if med(c2) / 2 <= 10 else 'NOT met', med(c2) / 2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
