#!/usr/bin/python3
"""tests/cli/synth/test_synth_cli.py - mocap-synth as a command: options, errors, bytes, holes, truth.

Checks exit codes (0 ok / 1 runtime / 2 usage) and the exact one-line messages, --version, the CSV
layout of DESIGN section 5 (header, time = i/rate printed with %.17g, 17-digit round-trip numbers,
empty cells in holes), same seed -> same bytes, truth JSON contents (exact values: region-2 RMS per
axis = sqrt(sum a^2/2) of its listed terms to 1e-12 relative, terms strictly inside (fc, 12) Hz).
Usage: test_synth_cli.py MOCAP_SYNTH VERSION. Standard library only.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
import pyutil  # noqa: E402

check = pyutil.Checks(quiet=True)


def run(args):
    p = subprocess.run([SYNTH] + args, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def main():
    global SYNTH
    SYNTH, version = sys.argv[1], sys.argv[2]
    rc, out, err = run(['--version'])
    check(rc == 0 and out.strip() == 'mocap-synth ' + version, '--version: %r' % out)
    rc, out, err = run(['--help'])
    check(rc == 0 and '--markers' in out and '--truth' in out, '--help')
    usage = [
        (['--rate', 'x'], "mocap-synth: --rate: expected a number > 0 (at most 100000), got 'x'"),
        (['--rate', '0'], "mocap-synth: --rate: expected a number > 0 (at most 100000), got '0'"),
        (['--duration', '-1'], "mocap-synth: --duration: expected a number of seconds > 0, got '-1'"),
        (['--markers', '0'], "mocap-synth: --markers: expected an integer from 1 to 1024, got '0'"),
        (['--markers', '5x'], "mocap-synth: --markers: expected an integer from 1 to 1024, got '5x'"),
        (['--seed', '-3'], "mocap-synth: --seed: expected a non-negative integer, got '-3'"),
        (['--format', 'c3d'], "mocap-synth: --format: expected csv or htr, got 'c3d'"),
        (['--bogus'], 'mocap-synth: --bogus: unknown option'),
        (['--rate'], 'mocap-synth: --rate: missing argument'),
        (['--gaps', '--format', 'htr'],
         'mocap-synth: --gaps: not available with --format htr (HTR has no missing samples)'),
        (['file.csv'], 'mocap-synth: file.csv: unexpected argument (this tool reads no files)'),
    ]
    for args, msg in usage:
        rc, out, err = run(args)
        first = err.splitlines()[0] if err else ''
        check(rc == 2 and first == msg, '%s: rc %d, stderr %r, want %r' % (args, rc, first, msg))
    rc, out, err = run(['--duration', '1', '-o', '/nonexistent-dir/x.csv'])
    check(rc == 1 and err.startswith('mocap-synth: /nonexistent-dir/x.csv: '), 'unwritable -o: %r' % err)

    with tempfile.TemporaryDirectory() as d:
        a, b, c, t = (os.path.join(d, n) for n in ('a.csv', 'b.csv', 'c.csv', 't.json'))
        base = ['--rate', '100', '--duration', '10', '--gaps', '--markers', '30']
        check(run(base + ['-o', a, '--truth', t])[0] == 0, 'write a')
        check(run(base + ['-o', b])[0] == 0, 'write b')
        check(run(base + ['-o', c, '--seed', '2'])[0] == 0, 'write c')
        A, B, C = (open(p, 'rb').read() for p in (a, b, c))
        check(A == B, 'same seed -> same bytes')
        check(A != C, 'seed 2 differs from seed 1')
        rc, out, err = run(base)
        check(rc == 0 and out.encode() == A, 'stdout equals -o output')
        lines = A.decode().split('\n')
        check(lines[-1] == '', 'file ends with a newline')
        lines = lines[:-1]
        truth = json.load(open(t))
        names = [m['name'] for m in truth['markers']]
        hdr = lines[0].split(',')
        want = ['time'] + [n + s for n in names for s in ('_x', '_y', '_z')]
        check(hdr == want, 'header is time,<m>_x,<m>_y,<m>_z,...')
        check(len(names) == 30 and len(lines) == 1 + 1000, '30 markers, 1000 rows')
        check(names[:6] == ['Hips', 'Spine', 'Spine1', 'Spine2', 'Neck', 'Head'], 'names start with Hips')
        holes = {}
        for g in truth['gaps']:
            for i in range(g['start'], g['start'] + g['frames']):
                holes.setdefault(i, set()).add(names.index(g['marker']))
        bad_t = bad_num = bad_hole = 0
        for i, ln in enumerate(lines[1:]):
            cells = ln.split(',')
            if cells[0] != '%.17g' % (i / 100.0):
                bad_t += 1
            for j, v in enumerate(cells[1:]):
                inhole = (j // 3) in holes.get(i, ())
                if inhole != (v == ''):
                    bad_hole += 1
                elif v and '%.17g' % float(v) != v:
                    bad_num += 1
        check(bad_t == 0, 'time column = i/rate with %%.17g (%d wrong)' % bad_t)
        check(bad_num == 0, 'numbers round-trip as %%.17g (%d wrong)' % bad_num)
        check(bad_hole == 0, 'empty cells exactly in the truth holes (%d wrong)' % bad_hole)
        lens = sorted(g['frames'] for g in truth['gaps'])
        check(lens[-1] == 100 and all(5 <= n <= 20 for n in lens[:-1]) and len(lens) == 9,
              'holes: eight of 0.05-0.2 s and one of 1 s: %s' % lens)
        worst = 0.0
        for m in truth['markers']:
            for ax in range(3):
                terms = m['region2_terms'][ax]
                rms = math.sqrt(sum(a * a / 2 for f, a in terms))
                worst = max(worst, abs(rms - m['region2'][ax]) / m['region2'][ax])
                check(all(m['cutoff_hz'] < f < 12.0 for f, a in terms),
                      '%s: region-2 terms inside (fc, 12) Hz' % m['name'])
                check(len(terms) >= 3, '%s: >= 3 region-2 terms' % m['name'])
            want = m['strength_deg'] * math.pi / 180 * m['lever_mm']
            check(abs(m['region2'][0] - want) <= 1e-12 * want, '%s: region2 = strength x lever' % m['name'])
            check(m['region3'] == [0.1, 0.1, 0.1], '%s: region3 0.1 mm' % m['name'])
        check(worst <= 1e-12, 'region2 equals sqrt(sum a^2/2) of its terms (rel. %.3g, tol 1e-12)' % worst)
        print('truth: region2 vs terms rel. error %.3g (tol 1e-12)' % worst)
    check.finish()


if __name__ == '__main__':
    sys.exit(main())
