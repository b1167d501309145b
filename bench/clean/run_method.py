#!/usr/bin/python3
"""bench/clean/run_method.py - the settled tier's two methods side by side: `mocap-clean
--method iir` against `--method fft` on the paper-scale corpus (58 markers x 9400 frames at
120 Hz, `mocap-synth --markers 58 --duration 78.3333`), --ndjson to a file and --csv (settled
tier) to a file, alternated in the same repetitions (5), medians of wall time, CPU time and peak
RSS (os.wait4). No target: it states what --method fft costs. Exit status 0.
"""
import argparse
import os
import statistics
import subprocess
import tempfile

from timing import run


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--synth', required=True)
    ap.add_argument('--clean', required=True)
    ap.add_argument('--repeat', type=int, default=5)
    a = ap.parse_args()
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    with tempfile.TemporaryDirectory(prefix='mocap-bench-method-') as tmp:
        csv = os.path.join(tmp, 'corpus.csv')
        subprocess.run([a.synth, '--markers', '58', '--duration', '78.3333', '-o', csv], check=True)
        out = os.path.join(tmp, 'out')
        res = {}
        for r in range(a.repeat):
            for mode in ('--ndjson', '--csv'):
                for method in ('iir', 'fft'):
                    res.setdefault((mode, method), []).append(
                        run([a.clean, csv, mode, '--method', method, '-q', '-o', out]))
        print('mocap-clean on %s (58 markers x 9400 frames), medians of %d alternated runs:' %
              (os.path.basename(csv), a.repeat))
        print('  %-8s %-4s %9s %9s %9s' % ('output', 'meth', 'wall s', 'cpu s', 'RSS MB'))
        for mode in ('--ndjson', '--csv'):
            med = {}
            for method in ('iir', 'fft'):
                v = res[(mode, method)]
                med[method] = [statistics.median(x[i] for x in v) for i in range(3)]
                print('  %-8s %-4s %9.3f %9.3f %9.1f' % (mode[2:], method, med[method][0],
                                                        med[method][1], med[method][2] / 1024))
            print('  %-8s fft/iir: wall %.2fx, cpu %.2fx, RSS %.2fx' % (
                mode[2:], med['fft'][0] / med['iir'][0], med['fft'][1] / med['iir'][1],
                med['fft'][2] / med['iir'][2]))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
