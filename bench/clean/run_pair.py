#!/usr/bin/python3
"""bench/clean/run_pair.py - mocap-clean of this build against another build of it (a previous
commit), side by side on the paper-scale corpus (58 markers x 9400 frames at 120 Hz,
`mocap-synth --markers 58 --duration 78.3333`, CSV): `--ndjson` (both tiers, bands), alternating
the two programs, REPEAT repetitions, medians of wall and CPU time and of the per-repetition
ratios. The previous build comes from --base or the environment variable MOCAP_BASE_CLEAN (for
example `git archive b99876a | tar -x -C /tmp/base && meson setup /tmp/base/build /tmp/base &&
meson compile -C /tmp/base/build mocap-clean`); without one it says so and exits 0.
Target (issue 15): this build within 10 % of the previous one. Exit status 0 (benchmarks do not
fail).
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import timing


def run(cmd):
    """wall and CPU seconds of one run"""
    return timing.run(cmd)[:2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--synth', required=True)
    ap.add_argument('--clean', required=True)
    ap.add_argument('--base', default=os.environ.get('MOCAP_BASE_CLEAN'))
    ap.add_argument('--repeat', type=int, default=7)
    a = ap.parse_args()
    if not a.base:
        print('no previous build given (--base or MOCAP_BASE_CLEAN): nothing to compare')
        return 0
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    with tempfile.TemporaryDirectory(prefix='mocap-bench-pair-') as tmp:
        csv = os.path.join(tmp, 'corpus.csv')
        subprocess.run([a.synth, '--markers', '58', '--duration', '78.3333', '-o', csv], check=True)
        out = os.path.join(tmp, 'o.ndjson')
        new, old = [], []
        for r in range(a.repeat):
            pair = [(a.clean, new), (a.base, old)]
            if r % 2:
                pair.reverse()
            for exe, acc in pair:
                acc.append(run([exe, csv, '--ndjson', '-o', out]))
            print('  rep %d: this build %.3f s wall %.3f s CPU, previous %.3f s wall %.3f s CPU'
                  % (r + 1, new[-1][0], new[-1][1], old[-1][0], old[-1][1]), flush=True)
        for i, what in ((0, 'wall'), (1, 'CPU')):
            mn = statistics.median(x[i] for x in new)
            mo = statistics.median(x[i] for x in old)
            rat = statistics.median(n[i] / o[i] for n, o in zip(new, old))
            print('%-4s: this build %.3f s, previous %.3f s (medians); this/previous %.3f '
                  '(median of per-repetition ratios), target <= 1.10 %s'
                  % (what, mn, mo, rat, 'met' if rat <= 1.10 else 'MISSED'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
