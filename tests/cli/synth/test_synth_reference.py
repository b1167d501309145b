#!/usr/bin/python3
"""tests/cli/synth/test_synth_reference.py - bench/reference_clean.py (numpy/scipy) against mocap-clean.

Keeps the benchmark baseline honest: on a 58-marker mocap-synth recording with holes, both must give
the same stream description (delay_s to 1e-9 relative), the same null/filled pattern, live and raw positions within 1e-6 mm,
speeds within 1e-6 mm/s and accelerations within 1e-5 mm/s^2 (+ 1e-9 relative), bands region RMS
within 1e-6 relative (|q| + 1e-12 mm), and settled positions at every sample (the ends and
the edges of nulls included) within 5e-4 x std(x) (DESIGN section 3).
Usage: test_synth_reference.py MOCAP_SYNTH MOCAP_CLEAN REFERENCE_CLEAN_PY
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
import pyutil  # noqa: E402

check = pyutil.Checks()


def load(path):
    topics = {}
    with open(path) as f:
        for line in f:
            d = json.loads(line)
            topics.setdefault(d['topic'].split('.')[0], []).append(d['msg'])
    return topics


def xyz(rows):
    return np.array([[np.nan] * 3 if p is None else [np.nan if q is None else q for q in p] for p in rows])


def vec(row):
    return np.array([np.nan if v is None else v for v in row])


def series(msgs, key):
    return np.array([xyz(m[key]) if key in ('pos', 'raw') else vec(m[key]) for m in msgs])


def main():
    synth, clean, ref = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as d:
        rec = os.path.join(d, 'rec.csv')
        subprocess.run([synth, '--markers', '58', '--duration', '24', '--gaps', '--seed', '3', '-o', rec],
                       check=True)
        subprocess.run([clean, rec, '--ndjson', '-q', '-o', os.path.join(d, 'a.ndjson')], check=True)
        subprocess.run([sys.executable, ref, rec, '-o', os.path.join(d, 'b.ndjson')], check=True)
        A, B = load(os.path.join(d, 'a.ndjson')), load(os.path.join(d, 'b.ndjson'))
        raw_in = np.genfromtxt(rec, delimiter=',', skip_header=1)[:, 1:]
    sa, sb = A['stream'][0], B['stream'][0]
    for k in ('markers', 'classes', 'cutoff_hz', 'settle_frames', 'window', 'rate', 'order'):
        check(sa.get(k) == sb.get(k), 'stream %s equal' % k)
    dd = float(np.max(np.abs(np.subtract(sa['delay_s'], sb['delay_s'])) / np.abs(sb['delay_s'])))
    check(dd <= 1e-9, 'stream delay_s: max rel. diff %.3g (tol 1e-9)' % dd)
    for topic in ('frame', 'settled', 'bands'):
        check(len(A[topic]) == len(B[topic]), '%s: %d vs %d messages' % (topic, len(A[topic]), len(B[topic])))
    fa = sorted(A['frame'], key=lambda m: m['seq'])
    fb = sorted(B['frame'], key=lambda m: m['seq'])
    check([m['seq'] for m in fa] == [m['seq'] for m in fb], 'frame seqs equal')
    check([m['filled'] for m in fa] == [m['filled'] for m in fb], 'filled flags equal')
    tol = {'pos': 1e-6, 'raw': 1e-6, 'speed': 1e-6, 'raw_speed': 1e-6, 'accel': 1e-5, 'raw_accel': 1e-5}
    for key, t in tol.items():
        x, y = series(fa, key), series(fb, key)
        same_null = np.array_equal(np.isnan(x), np.isnan(y))
        diff = np.nanmax(np.abs(x - y))
        over = np.nanmax(np.abs(x - y) - (t + 1e-9 * np.abs(y)))
        check(same_null and over <= 0, 'live %s: nulls equal %s, max |diff| %.3g (tol %g + 1e-9 rel.)'
              % (key, same_null, diff, t))
    sa_ = sorted(A['settled'], key=lambda m: m['seq'])
    sb_ = sorted(B['settled'], key=lambda m: m['seq'])
    x, y = series(sa_, 'pos'), series(sb_, 'pos')
    check(np.array_equal(np.isnan(x), np.isnan(y)), 'settled nulls equal')
    T, M = x.shape[:2]
    sd = np.nanstd(raw_in.reshape(T, M, 3), axis=0)
    worst = 0.0
    for m in range(M):
        ok = ~np.isnan(y[:, m, 0])
        if ok.any():
            worst = max(worst, float(np.max(np.abs(x[ok, m] - y[ok, m]) / sd[m])))
    check(worst <= 5e-4, 'settled, every sample (edges and runs cut by nulls included): '
          'max |diff|/std(x) %.3g (tol 5e-4)' % worst)
    ba = {m['seq']: m for m in A['bands']}
    bb = {m['seq']: m for m in B['bands']}
    check(sorted(ba) == sorted(bb), 'bands at the same seqs')
    worst, nullmis = 0.0, 0
    for s in set(ba) & set(bb):
        for r in ('region1', 'region2', 'region3'):
            p, q = xyz(ba[s][r]), xyz(bb[s][r])
            nullmis += int(np.sum(np.isnan(p) != np.isnan(q)))
            both = ~np.isnan(p) & ~np.isnan(q)
            if both.any():
                worst = max(worst, float(np.max(np.abs(p - q)[both] / (np.abs(q[both]) + 1e-12))))
    check(nullmis == 0 and worst <= 1e-6, 'bands: null mismatches %d, max rel. diff %.3g (tol 1e-6)' % (nullmis, worst))
    check.finish()


if __name__ == '__main__':
    sys.exit(main())
