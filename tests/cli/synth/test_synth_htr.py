#!/usr/bin/python3
"""tests/cli/synth/test_synth_htr.py - mocap-synth --format htr against its CSV, by an independent FK.

Parses the HTR text (DESIGN section 5 layout) with plain Python, applies
global = global(parent) * T(base_t + frame_t) * R(base_r) * R(frame_r), R = Rz*Ry*Rx (column vectors,
degrees), and compares every segment origin with the CSV of the same seed. Tolerance: 1e-9 mm
(both files carry 17 significant digits; the difference is rounding in two FK evaluations).
With --convert MOCAP_CONVERT it also reads the HTR through the project's own reader (formats/htr.c)
and compares that CSV with the synth CSV (same tolerance).
Usage: test_synth_htr.py MOCAP_SYNTH [--convert MOCAP_CONVERT] [extra synth args...]  (numpy only).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

TOL_MM = 1e-9


def rot_zyx(deg):
    x, y, z = np.radians(deg)
    cx, sx, cy, sy, cz, sz = np.cos(x), np.sin(x), np.cos(y), np.sin(y), np.cos(z), np.sin(z)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def read_htr(path):
    sec, header, hier, base, frames = None, {}, [], {}, {}
    with open(path) as f:
        for line in f:
            line = line.split('#', 1)[0].strip()
            if not line:
                continue
            if line.startswith('['):
                sec = line[1:-1]
                if sec.lower() == 'endoffile':
                    break
                continue
            parts = line.split()
            if sec.lower() == 'header':
                header[parts[0].lower()] = parts[1]
            elif sec.lower() == 'segmentnames&hierarchy':
                hier.append((parts[0], parts[1]))
            elif sec.lower() == 'baseposition':
                base[parts[0]] = [float(v) for v in parts[1:8]]
            else:
                frames.setdefault(sec, []).append([float(v) for v in parts[1:8]])
    return header, hier, base, {k: np.array(v) for k, v in frames.items()}


def main():
    synth = sys.argv[1]
    extra = sys.argv[2:]
    convert = None
    if extra[:1] == ['--convert']:
        convert, extra = extra[1], extra[2:]
    fails = 0
    with tempfile.TemporaryDirectory() as d:
        csv, htr = os.path.join(d, 's.csv'), os.path.join(d, 's.htr')
        common = ['--duration', '3', '--rate', '100', '--seed', '7'] + extra
        subprocess.run([synth, '-o', csv] + common, check=True)
        subprocess.run([synth, '--format', 'htr', '-o', htr] + common, check=True)
        header, hier, base, frames = read_htr(htr)
        data = np.genfromtxt(csv, delimiter=',', names=True)
        nf = int(header['numframes'])
        checks = [
            (header['filetype'].lower() == 'htr', 'FileType htr'),
            (header['eulerrotationorder'] == 'ZYX', 'EulerRotationOrder ZYX'),
            (int(header['numsegments']) == len(hier), 'NumSegments matches the hierarchy'),
            (nf == len(data), 'NumFrames %d == CSV rows %d' % (nf, len(data))),
            (float(header['dataframerate']) == 100.0, 'DataFrameRate 100'),
        ]
        for ok, what in checks:
            if not ok:
                print('FAIL', what)
                fails += 1
        worst = 0.0
        for i in range(nf):
            g = {}
            for name, parent in hier:
                b = base[name]
                fr = frames[name][i]
                local = np.eye(4)
                local[:3, 3] = np.array(b[0:3]) + fr[0:3]
                local[:3, :3] = rot_zyx(b[3:6]) @ rot_zyx(fr[3:6])
                g[name] = local if parent == 'GLOBAL' else g[parent] @ local
                want = np.array([data[name + '_x'][i], data[name + '_y'][i], data[name + '_z'][i]])
                worst = max(worst, float(np.max(np.abs(g[name][:3, 3] - want))))
        print('HTR FK vs CSV: %d segments x %d frames, max |diff| %.3g mm (tol %.1g)'
              % (len(hier), nf, worst, TOL_MM))
        if not worst <= TOL_MM:
            print('FAIL HTR positions differ from the CSV')
            fails += 1
        if convert:
            conv = os.path.join(d, 'conv.csv')
            subprocess.run([convert, htr, '-o', conv], check=True)
            c = np.genfromtxt(conv, delimiter=',', names=True)
            names = [n for n, _ in hier]
            ok = len(c) == len(data) and list(c.dtype.names) == ['time'] + [
                n + s for n in names for s in ('_x', '_y', '_z')]
            cw = max(float(np.max(np.abs(c[k] - data[k]))) for k in c.dtype.names) if ok else float('inf')
            print('mocap-convert of the HTR vs CSV: max |diff| %.3g mm (tol %.1g)' % (cw, TOL_MM))
            if not cw <= TOL_MM:
                print('FAIL mocap-convert (formats/htr.c) disagrees with the synth CSV')
                fails += 1
    print('test_synth_htr: %d failed' % fails)
    return 1 if fails else 0


if __name__ == '__main__':
    sys.exit(main())
