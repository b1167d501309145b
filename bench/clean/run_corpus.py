#!/usr/bin/python3
"""bench/clean/run_corpus.py - a corpus at once (issue 19): `mocap-clean DIR -o OUT --jobs 2`
against `--jobs 1` and against GNU parallel running one `mocap-clean FILE -o OUT` per file
(`parallel -j 2`), side by side in one run on the same corpus: FILES mocap-synth recordings
(20 markers, 10..20 s at 120 Hz, with gaps, in 10 folders), cleaned to --csv by default (what a
corpus team keeps; --out ndjson for the daemon's messages, 5 kB a frame, which makes the run
wait on the disk). Corpus and outputs live in /dev/shm when it exists, so the shared disk is
not what is measured; each run's outputs are removed before the next (untimed). Each round runs
the three, in an order that rotates from round to round; medians of wall and CPU time (children
included) and of the per-round ratios. The outputs of the three are checked byte-identical
first. Targets: --jobs 2 >= 1.7x --jobs 1 on 2 cores; --jobs 2 >= 1.0x
the parallel loop. Exit status 0 (benchmarks do not fail), 77 without GNU parallel.
"""
import argparse
import filecmp
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

import timing


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--synth', required=True)
    ap.add_argument('--clean', required=True)
    ap.add_argument('--files', type=int, default=200)
    ap.add_argument('--rounds', type=int, default=5)
    ap.add_argument('--out', choices=['csv', 'ndjson'], default='csv')
    a = ap.parse_args()
    par = shutil.which('parallel')
    if not par:
        print('GNU parallel missing (Debian package parallel, tools/deps.sh): skip')
        return 77
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    try:  # with autogroups, a session's processes share one session's CPU share when it is busy
        with open('/proc/sys/kernel/sched_autogroup_enabled') as f:
            print('scheduler autogroups: %s' % ('on' if f.read().strip() == '1' else 'off'))
    except OSError:
        pass
    shm = '/dev/shm' if os.path.isdir('/dev/shm') else None
    with tempfile.TemporaryDirectory(prefix='mocap-bench-corpus-', dir=shm) as tmp:
        corpus = os.path.join(tmp, 'corpus')
        files, frames = [], 0
        for i in range(a.files):
            d = os.path.join(corpus, 'session%02d' % (i % 10))
            os.makedirs(d, exist_ok=True)
            p = os.path.join(d, 'take%03d.csv' % i)
            dur = 10 + (i * 7) % 11
            subprocess.run([a.synth, '--duration', str(dur), '--seed', str(i + 1), '--gaps',
                            '-o', p], check=True)
            files.append(p)
            frames += dur * 120
        mb = sum(os.path.getsize(f) for f in files) / 1e6
        print('corpus: %d files, %d frames, %.0f MB of CSV (20 markers, 120 Hz) in %s' %
              (len(files), frames, mb, shm or tempfile.gettempdir()))
        listing = os.path.join(tmp, 'files.txt')
        with open(listing, 'w') as f:
            f.write(''.join(p + '\n' for p in files))
        outp = os.path.join(tmp, 'out-parallel')
        fmt = ['--csv'] if a.out == 'csv' else []

        def cmd(kind):
            if kind == 'parallel':
                # one single-file run per input, at its relative path (as the corpus run writes)
                return [par, '--will-cite', '-j', '2', '-a', listing, 'mkdir -p ' + outp +
                        '/$(basename {//}) && ' + a.clean + ' {} ' + ' '.join(fmt) + ' -q -o ' +
                        outp + '/$(basename {//})/{/.}.' + a.out]
            return [a.clean, corpus, '-o', os.path.join(tmp, 'out-' + kind), '--jobs',
                    kind[-1], '-q'] + fmt

        def clear(kind):
            shutil.rmtree(os.path.join(tmp, 'out-' + kind), ignore_errors=True)

        kinds = ['jobs1', 'jobs2', 'parallel']
        for k in kinds:  # warm-up, and the outputs compared
            timing.run(cmd(k))
        same = 0
        for p in files:
            rel = os.path.relpath(p, corpus)[:-4] + '.' + a.out
            o = [os.path.join(tmp, 'out-' + k, rel) for k in kinds]
            same += filecmp.cmp(o[0], o[1], shallow=False) and filecmp.cmp(o[0], o[2], shallow=False)
        print('outputs byte-identical across the three: %d of %d files (%s)' % (same, len(files), a.out))
        wall = {k: [] for k in kinds}
        cpu = {k: [] for k in kinds}
        for r in range(a.rounds):
            order = kinds[r % 3:] + kinds[:r % 3]
            for k in order:
                clear(k)
                w, c, _ = timing.run(cmd(k))
                wall[k].append(w)
                cpu[k].append(c)
            print('round %d: jobs1 %.2f s, jobs2 %.2f s, parallel %.2f s: jobs2 %.2fx jobs1, '
                  '%.2fx parallel (load %.1f)' %
                  (r + 1, wall['jobs1'][-1], wall['jobs2'][-1], wall['parallel'][-1],
                   wall['jobs1'][-1] / wall['jobs2'][-1], wall['parallel'][-1] / wall['jobs2'][-1],
                   os.getloadavg()[0]))
        for k in kinds:
            print('%-9s wall median %.2f s (%.0f frames/s), CPU %.2f s, %.2f CPUs busy' %
                  (k, statistics.median(wall[k]), frames / statistics.median(wall[k]),
                   statistics.median(cpu[k]),
                   statistics.median([c / w for c, w in zip(cpu[k], wall[k])])))
        r12 = statistics.median([x / y for x, y in zip(wall['jobs1'], wall['jobs2'])])
        r2p = statistics.median([x / y for x, y in zip(wall['parallel'], wall['jobs2'])])
        best = max(x / y for x, y in zip(wall['jobs1'], wall['jobs2']))
        print('--jobs 2 vs --jobs 1: %.2fx wall (median of the rounds\' ratios, best %.2fx; '
              'target >= 1.7x)' % (r12, best))
        print('--jobs 2 vs parallel -j 2 of single runs: %.2fx wall (target >= 1.0x)' % r2p)
        print('load average at end: %.1f %.1f %.1f' % os.getloadavg())
    return 0


if __name__ == '__main__':
    sys.exit(main())
