#!/usr/bin/python3
"""bench/clean/run_numbers.py - what the number-parsing paths are worth end to end: `mocap-clean
--ndjson` and `mocap-feed --dry-run --fast` on the paper-scale corpus (58 markers x 9400 frames
at 120 Hz from `mocap-synth`, as CSV with the writer's 17 digits, as HTR with %f), for several
builds side by side. Each build is LABEL=DIR (a meson build directory holding client/mocap-*),
optionally LABEL=DIR:ENV=VALUE for a run-time switch. Alternates the builds within every
repetition, in an order that rotates (the machine is shared and noisy), reports medians of CPU time (user + system) and
each build's ratio to the first one. Also checks that every build writes the same bytes.
Exit status 0 (benchmarks do not fail); 1 when outputs differ.
Used for issue 16 point 6 (which number-parsing paths stay). The meson benchmark 'numbers' runs
it on this build, beside the build directory in MOCAP_BENCH_BASE when that is set (e.g. a build
of an older commit: `git worktree add /tmp/old <commit>`, `meson setup /tmp/old/build /tmp/old`).
"""
import argparse
import hashlib
import os
import statistics
import subprocess
import sys
import tempfile


def run(cmd, env, out):
    with open(out, 'wb') as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.PIPE, env=env)
        err = p.stderr.read()
        _, status, ru = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError('%s failed: %s' % (cmd[0], err.decode()[-300:]))
    with open(out, 'rb') as f:
        h = hashlib.sha256(f.read()).hexdigest()
    return ru.ru_utime + ru.ru_stime, h


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('build', nargs='+', help='LABEL=BUILDDIR[:VAR=VALUE]')
    ap.add_argument('--repeat', type=int, default=5)
    ap.add_argument('--cases', default='clean:csv,clean:htr,feed:csv,feed:htr',
                    help='which of tool:corpus to run (comma-separated)')
    a = ap.parse_args()
    builds = []
    extra = [('base=' + os.environ['MOCAP_BENCH_BASE'])] if os.environ.get('MOCAP_BENCH_BASE') else []
    for b in extra + a.build:
        label, rest = b.split('=', 1)
        env = dict(os.environ)
        if ':' in rest:
            rest, kv = rest.split(':', 1)
            k, v = kv.split('=', 1)
            env[k] = v
        builds.append((label, rest, env))
    print('load average at start: %.1f %.1f %.1f on %d CPUs' % (*os.getloadavg(), os.cpu_count()))
    synth = os.path.join(builds[0][1], 'client', 'mocap-synth')
    with tempfile.TemporaryDirectory(prefix='mocap-bench-numbers-') as tmp:
        corpus = {}
        for kind in ('csv', 'htr'):
            corpus[kind] = os.path.join(tmp, 'corpus.' + kind)
            subprocess.run([synth, '--markers', '58', '--duration', '78.3333', '--format', kind,
                            '-o', corpus[kind]], check=True)
        cases = [tuple(c.split(':')) for c in a.cases.split(',')]
        times = {(c, k, b[0]): [] for c, k in cases for b in builds}
        hashes = {}
        out = os.path.join(tmp, 'out')
        for r in range(a.repeat):
            for c, k in cases:
                # the order rotates with the repetition: no build always runs first (cold)
                for label, d, env in builds[r % len(builds):] + builds[:r % len(builds)]:
                    if c == 'clean':
                        cmd = [os.path.join(d, 'client', 'mocap-clean'), corpus[k], '--ndjson',
                               '--quiet']
                    else:
                        cmd = [os.path.join(d, 'client', 'mocap-feed'), '--dry-run', '--fast',
                               corpus[k]]
                    t, h = run(cmd, env, out)
                    times[(c, k, label)].append(t)
                    hashes.setdefault((c, k), set()).add(h)
        print('CPU s (median of %d), ratio to %s:' % (a.repeat, builds[0][0]))
        bad = 0
        for c, k in cases:
            ref = statistics.median(times[(c, k, builds[0][0])])
            row = ['mocap-%-5s %s:' % (c, k)]
            for label, _, _ in builds:
                m = statistics.median(times[(c, k, label)])
                row.append('%s %.3f (%.2fx)' % (label, m, m / ref))
            same = len(hashes[(c, k)]) == 1
            bad |= not same
            row.append('outputs %s' % ('identical' if same else 'DIFFER'))
            print('  ' + '  '.join(row))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
