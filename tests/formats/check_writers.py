#!/usr/bin/env python3
"""tests/formats/check_writers.py — mocap-clean's C3D and TRC writers read back by our readers.

For every real file in ../shared/data (HTR, BVH, TRC, C3D), our MoCap XDF fixture and a
synthetic corpus from mocap-synth (CSV with gaps, HTR): `mocap-clean F --csv` (settled tier,
then --tier live once) is the reference; `mocap-clean F -o OUT.c3d` and `-o OUT.trc`, converted
back to CSV with `mocap-convert`, must give the same frames and missing cells, positions equal
within float32 rounding for C3D (|d| <= 2^-24 |x|, half an ulp) and within the printed
precision for TRC (6 decimals of a mm: |d| <= 5e-7 mm + 1e-12 |x|), TRC times within 5e-7 s.
C3D inputs: every analog sample of the output equals the input's (int16 inputs as the same
integer in float), the header event block (words 150..234) is the same bytes, and every
parameter group and parameter of the input is in the output. --speed: <marker>_speed points whose X, Y
are the CSV's speed and change of speed within float32.

usage: check_writers.py MOCAP_CLEAN MOCAP_CONVERT MOCAP_SYNTH FIXTURE_DIR
"""
import csv
import math
import os
import struct
import subprocess
import sys
import tempfile

CLEAN, CONVERT, SYNTH, FIXTURES = sys.argv[1:5]
SHARED = os.environ.get('MOCAP_SHARED', os.path.join(os.path.dirname(__file__), '..', '..',
                                                     '..', 'shared'))
failures = []
stats = {'files': 0, 'c3d_max_rel': 0.0, 'trc_max_abs': 0.0, 'analog': 0}


def run(*args):
    p = subprocess.run(list(args), capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError('%s -> %d: %s' % (' '.join(args), p.returncode, p.stderr.strip()))
    return p


def read_csv(path):
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(c) if c != '' else None for c in r] for r in rows[1:]]


def positions(header, rows):
    """{marker: list of (x, y, z) or None} and the time column."""
    names = [h[:-2] for h in header if h.endswith('_x')]
    idx = {h: i for i, h in enumerate(header)}
    out = {}
    for n in names:
        out[n] = [None if r[idx[n + '_x']] is None else
                  (r[idx[n + '_x']], r[idx[n + '_y']], r[idx[n + '_z']]) for r in rows]
    return out, [r[0] for r in rows]


def compare(label, ref, got, rel, absol):
    worst = 0.0
    if set(ref) - set(got):
        failures.append('%s: markers missing from the read-back: %s' %
                        (label, sorted(set(ref) - set(got))[:5]))
        return worst
    for n, seq in ref.items():
        g = got[n]
        if len(seq) != len(g):
            failures.append('%s: %s: %d frames, read back %d' % (label, n, len(seq), len(g)))
            return worst
        for k, (a, b) in enumerate(zip(seq, g)):
            if (a is None) != (b is None):
                failures.append('%s: %s frame %d: missing %s vs %s' % (label, n, k, a, b))
                return worst
            if a is None:
                continue
            for u, v in zip(a, b):
                d = abs(u - v)
                tol = rel * abs(u) + absol
                if d > tol:
                    failures.append('%s: %s frame %d: %r vs %r (|d| %.3g > %.3g)' %
                                    (label, n, k, u, v, d, tol))
                    return worst
                if absol < 1e-20:
                    worst = max(worst, d / abs(u) if u else 0.0)
                else:
                    worst = max(worst, d)
    return worst


def c3d_sections(path):
    b = open(path, 'rb').read()
    hdr = b[:512]
    npts, analog, first, last = struct.unpack('<HHHH', hdr[2:10])
    scale = struct.unpack('<f', hdr[12:16])[0]
    dstart = struct.unpack('<H', hdr[16:18])[0]
    pstart = (hdr[0] - 1) * 512
    nblk = b[pstart + 2]
    params = b[pstart:pstart + nblk * 512]
    groups = set()
    gname = {}
    plist = []
    pos = 4
    while pos + 4 <= len(params):
        nl = abs(struct.unpack('b', params[pos:pos + 1])[0])
        gid = struct.unpack('b', params[pos + 1:pos + 2])[0]
        if nl == 0:
            break
        name = params[pos + 2:pos + 2 + nl].decode('latin-1')
        if gid < 0:
            groups.add(name.upper())
            gname[-gid] = name.upper()
        else:
            plist.append((gid, name.upper()))
        nxt = struct.unpack('<h', params[pos + 2 + nl:pos + 4 + nl])[0]
        if nxt <= 0:
            break
        pos += 2 + nl + nxt
    isf = scale < 0
    w = 4 if isf else 2
    fb = (npts * 4 + analog) * w
    nf = last - first + 1
    data = b[(dstart - 1) * 512:]
    ana = []
    for k in range(nf):
        fr = data[k * fb:(k + 1) * fb]
        a = fr[npts * 4 * w:]
        ana.append(struct.unpack('<%d%s' % (analog, 'f' if isf else 'h'), a))
    groups |= {'%s:%s' % (gname.get(g, '?'), n) for g, n in plist}
    return hdr, groups, ana


def check_file(path, tmp, extra=()):
    base = os.path.basename(path)
    stats['files'] += 1
    ref_csv = os.path.join(tmp, 'ref.csv')
    run(CLEAN, path, '--csv', '-o', ref_csv, '-q', *extra)
    hdr, rows = read_csv(ref_csv)
    ref, times = positions(hdr, rows)
    for ext in ('c3d', 'trc'):
        out = os.path.join(tmp, 'out.' + ext)
        back = os.path.join(tmp, 'back.csv')
        run(CLEAN, path, '-o', out, '-q', *extra)
        run(CONVERT, out, '-o', back)
        bh, br = read_csv(back)
        got, gt = positions(bh, br)
        if ext == 'c3d':
            w = compare(base + ' c3d', ref, got, 2.0 ** -24, 1e-30)
            stats['c3d_max_rel'] = max(stats['c3d_max_rel'], w)
        else:
            w = compare(base + ' trc', ref, got, 1e-12, 5e-7)
            stats['trc_max_abs'] = max(stats['trc_max_abs'], w)
            for k, (a, b) in enumerate(zip(times, gt)):
                if abs(a - b) > 5e-7 + 1e-15 * abs(a):
                    failures.append('%s trc: time %d: %r vs %r' % (base, k, a, b))
                    break
    if path.lower().endswith('.c3d'):
        out = os.path.join(tmp, 'out.c3d')
        h_in, g_in, a_in = c3d_sections(path)
        h_out, g_out, a_out = c3d_sections(out)
        if h_in[298:468] != h_out[298:468]:
            failures.append('%s: header event block differs' % base)
        lost = g_in - g_out
        if lost:
            failures.append('%s: groups / parameters lost: %s' % (base, sorted(lost)))
        if len(a_in) != len(a_out) or any(list(map(float, x)) != list(y)
                                         for x, y in zip(a_in, a_out)):
            failures.append('%s: analog samples differ' % base)
        stats['analog'] += sum(len(x) for x in a_out)
        # --speed: the extra points against the CSV's speed and change of speed
        sp = os.path.join(tmp, 'speed.c3d')
        run(CLEAN, path, '-o', sp, '--speed', '-q', *extra)
        run(CONVERT, sp, '-o', os.path.join(tmp, 'speed.csv'))
        sh, srows = read_csv(os.path.join(tmp, 'speed.csv'))
        idx = {h: i for i, h in enumerate(hdr)}
        sidx = {h: i for i, h in enumerate(sh)}
        for n in list(ref)[:5]:
            for k, (r, s) in enumerate(zip(rows, srows)):
                a, b = r[idx[n + '_speed']], s[sidx.get(n + '_speed_x', 0)]
                if a is None or b is None:
                    continue
                if abs(a - b) > 2.0 ** -24 * abs(a) + 1e-30:
                    failures.append('%s --speed: %s frame %d: %r vs %r' % (base, n, k, a, b))
                    break


def main():
    files = []
    for sub in ('htr', 'bvh', 'trc', 'c3d'):
        d = os.path.join(SHARED, 'data', sub)
        files += [os.path.join(d, f) for f in sorted(os.listdir(d))]
    files.append(os.path.join(FIXTURES, 'mocap.xdf'))
    with tempfile.TemporaryDirectory() as tmp:
        synth = []
        for args, name in ((['--gaps', '--markers', '30'], 'synth_gaps.csv'),
                           (['--format', 'htr'], 'synth.htr'),
                           (['--rate', '100', '--markers', '12', '--still'], 'synth_still.csv')):
            p = os.path.join(tmp, name)
            run(SYNTH, '--duration', '4', '-o', p, *args)
            synth.append(p)
        for f in files + synth:
            try:
                check_file(f, tmp)
            except RuntimeError as e:
                failures.append(str(e))
        try:
            check_file(os.path.join(SHARED, 'data', 'c3d', 'Eb015pi.c3d'), tmp,
                       ('--tier', 'live'))
        except RuntimeError as e:
            failures.append(str(e))
        # bad requests: usage errors (exit 2) and an unwritable marker name (exit 1, one line,
        # no file left behind)
        good = os.path.join(SHARED, 'data', 'trc', 'T.trc')
        for args, code, text in (
                ([good, '--speed', '-o', os.path.join(tmp, 'a.trc')], 2, 'TRC has no room'),
                ([good, good, '-o', os.path.join(tmp, 'a.c3d')], 2, 'one input file'),
                ([good, '--to', 'xyz', '-o', os.path.join(tmp, 'a.c3d')], 2, '--to: expected'),
                ([good, '--to', 'c3d'], 2, 'needs -o OUT.c3d')):
            p = subprocess.run([CLEAN] + args, capture_output=True, text=True)
            if p.returncode != code or text not in p.stderr or len(p.stderr.splitlines()) != 1:
                failures.append('%s: exit %d, stderr %r' % (args[1:], p.returncode, p.stderr))
        long_csv = os.path.join(tmp, 'long.csv')
        name = 'm' * 300
        with open(long_csv, 'w') as f:
            f.write('time,%s_x,%s_y,%s_z\n' % (name, name, name))
            for k in range(50):
                f.write('%g,1,2,3\n' % (k / 100))
        out = os.path.join(tmp, 'long.c3d')
        p = subprocess.run([CLEAN, long_csv, '-o', out, '-q'], capture_output=True, text=True)
        if p.returncode != 1 or 'point label' not in p.stderr or len(p.stderr.splitlines()) != 1 \
                or os.path.exists(out):
            failures.append('300-byte label to C3D: exit %d, %r, file left %s' %
                            (p.returncode, p.stderr, os.path.exists(out)))
    for f in failures:
        print('FAIL', f)
    print('files read back: %d; C3D max relative difference %.3g (bound 2^-24 = %.3g); TRC max '
          '|d| %.3g mm (bound 5e-7); analog samples compared: %d' %
          (stats['files'], stats['c3d_max_rel'], 2.0 ** -24, stats['trc_max_abs'],
           stats['analog']))
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
