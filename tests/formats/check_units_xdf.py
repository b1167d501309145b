#!/usr/bin/env python3
"""tests/formats/check_units_xdf.py — units where the file declares none, and XDF through the
tools.

1. The shared BVH files (no unit field): `mocap-convert --info` says "not declared, assumed mm"
   and warns that the skeleton is outside 1.2..2.2 m tall; with --units cm the warning goes and
   every coordinate is exactly 10x (relative 1e-15).
2. A synthetic recording (mocap-synth, mm) rewritten in each unit mm, cm, m, in: read with
   --units of its unit, every coordinate equals the original within 1e-12 relative (the
   rewrite prints 17 digits); read with a unit 1000x too large the markers spread over > 20 m
   and the warning says so; mocap-clean and mocap-feed take --units too (same warning).
3. `mocap-convert FILE.xdf -o out.ndjson` is byte for byte what `mocap-feed --dry-run --fast`
   prints, for the XDF fixture and a BVH; `--info` on XDF lists every stream.

usage: check_units_xdf.py MOCAP_CONVERT MOCAP_CLEAN MOCAP_FEED MOCAP_SYNTH FIXTURE_DIR
"""
import csv
import os
import subprocess
import sys
import tempfile

CONVERT, CLEAN, FEED, SYNTH, FIX = sys.argv[1:6]
SHARED = os.environ.get('MOCAP_SHARED', '../shared')
fails = []


def check(cond, what):
    print(('ok   ' if cond else 'FAIL ') + what)
    if not cond:
        fails.append(what)


def run(*a, ok=True):
    p = subprocess.run(list(a), capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise SystemExit('%s: exit %d: %s' % (' '.join(a), p.returncode, p.stderr))
    return p


def cells(path):
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(c) if c else None for c in r] for r in rows[1:]]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for b in ('test_mocapbank.bvh', 'test_freebvh.bvh'):
            p = os.path.join(SHARED, 'data', 'bvh', b)
            info = run(CONVERT, p, '--info').stdout
            check('units:    not declared, assumed mm (written as mm)' in info,
                  b + ': "not declared, assumed mm"')
            check('warning:  units not declared, assumed mm: the skeleton is' in info,
                  b + ': height warning in mm')
            info = run(CONVERT, p, '--info', '--units', 'cm').stdout
            check('assumed cm' in info and 'warning' not in info, b + ': --units cm, no warning')
            run(CONVERT, p, '-o', os.path.join(tmp, 'mm.csv'))
            run(CONVERT, p, '-o', os.path.join(tmp, 'cm.csv'), '--units', 'cm')
            _, a = cells(os.path.join(tmp, 'mm.csv'))
            _, c = cells(os.path.join(tmp, 'cm.csv'))
            bad = sum(1 for ra, rc in zip(a, c) for u, v in zip(ra[1:], rc[1:])
                      if u is not None and abs(v - 10 * u) > 1e-15 * abs(10 * u))
            check(len(a) == len(c) and bad == 0, b + ': --units cm = 10 x mm (%d bad)' % bad)
            p2 = run(CLEAN, p, '--csv', '-o', os.path.join(tmp, 'x.csv'), '-q')
            check('warning' in p2.stderr and 'skeleton' in p2.stderr, b + ': mocap-clean warns')
            p3 = run(CLEAN, p, '--csv', '-o', os.path.join(tmp, 'x.csv'), '-q', '--units', 'cm')
            check('warning' not in p3.stderr, b + ': mocap-clean --units cm: no warning')

        src = os.path.join(tmp, 'synth.csv')
        run(SYNTH, '--duration', '2', '--markers', '20', '-o', src)
        hdr, rows = cells(src)
        for unit, mm in (('mm', 1.0), ('cm', 10.0), ('m', 1000.0), ('in', 25.4)):
            p = os.path.join(tmp, 'synth_%s.csv' % unit)
            with open(p, 'w') as f:
                f.write(','.join(hdr) + '\n')
                for r in rows:
                    f.write(','.join(['%.17g' % r[0]] + ['' if v is None else '%.17g' % (v / mm)
                                                        for v in r[1:]]) + '\n')
            back = os.path.join(tmp, 'back_%s.csv' % unit)
            info = run(CONVERT, p, '--info', '--units', unit).stdout
            check('assumed %s' % unit in info and 'warning' not in info,
                  'synthetic in %s: --units %s, no warning' % (unit, unit))
            run(CONVERT, p, '-o', back, '--units', unit)
            _, got = cells(back)
            bad = sum(1 for ra, rg in zip(rows, got) for u, v in zip(ra[1:], rg[1:])
                      if (u is None) != (v is None) or (u is not None and
                                                        abs(u - v) > 1e-12 * abs(u) + 1e-12))
            check(len(got) == len(rows) and bad == 0,
                  'synthetic in %s read as %s = original mm (%d bad)' % (unit, unit, bad))
        info = run(CONVERT, os.path.join(tmp, 'synth_mm.csv'), '--info', '--units', 'm').stdout
        check('warning:  units not declared, assumed m: the markers spread over' in info,
              'mm file read as m: spread warning')
        fe = run(FEED, '--dry-run', '--fast', '--units', 'm', os.path.join(tmp, 'synth_mm.csv'))
        check('spread over' in fe.stderr, 'mocap-feed --units m: spread warning')
        bad = run(CONVERT, src, '--info', '--units', 'furlong', ok=False)
        check(bad.returncode == 2, '--units furlong: usage error (exit %d)' % bad.returncode)

        for p in (os.path.join(FIX, 'mocap.xdf'),
                  os.path.join(SHARED, 'data', 'bvh', 'test_mocapbank.bvh')):
            out = os.path.join(tmp, 'out.ndjson')
            run(CONVERT, p, '-o', out)
            fe = run(FEED, '--dry-run', '--fast', p).stdout
            check(open(out).read() == fe, os.path.basename(p) +
                  ': convert -o .ndjson == mocap-feed --dry-run (%d lines)' % fe.count('\n'))
        info = run(CONVERT, os.path.join(SHARED, 'data', 'xdf', 'empty_streams.xdf'), '--info')
        lines = info.stdout.splitlines()
        check(info.returncode == 0 and sum(1 for l in lines if l[:1].isdigit()) == 4 and
              any('Data stream: test stream 0 counter' in l and 'int32' in l and ' 10 ' in l
                  for l in lines), 'empty_streams.xdf --info lists 4 streams')
        info = run(CONVERT, os.path.join(FIX, 'formats.xdf'), '--info', '--stream', 'mocap_int16')
        check('markers:  2' in info.stdout and 'mocap_double64' in info.stdout,
              'formats.xdf --info --stream mocap_int16')
    return 1 if fails else 0


if __name__ == '__main__':
    sys.exit(main())
