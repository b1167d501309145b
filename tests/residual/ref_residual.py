#!/usr/bin/python3
"""tests/residual/ref_residual.py - numpy/scipy reference of the residual analysis (Winter), exactly
as proto/PROTOCOL.md ("Residual analysis") defines it; mocap-clean --suggest-cutoffs must agree.

As a module: analyse(frames, fs, order, noise_floor_hz) -> per-marker dicts. As a program:
ref_residual.py FILE.csv --rate HZ [--order N] [--noise-floor HZ] prints one JSON object like
`mocap-clean --suggest-cutoffs --ndjson` (markers only). FILE.csv is marker CSV as mocap-convert
writes it (time, then m_x, m_y, m_z per marker; empty = missing).
"""
import argparse
import json
import math
import sys

import numpy as np
from scipy import signal

STEP = 0.1
MIN_RUN_S = 2.0


def grid(fs):
    g = int(math.floor(0.45 * fs / STEP + 1e-9))
    return np.arange(1, g + 1) * STEP


def padlen(sos):
    ntaps = 2 * len(sos) + 1
    ntaps -= min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum())
    return 3 * ntaps


def runs(x, fs, edge):
    """Gap-free runs (start, stop) of at least 2 s and longer than scipy's padlen."""
    ok = np.isfinite(x)
    out, i, n = [], 0, len(x)
    min_run = int(math.ceil(MIN_RUN_S * fs - 1e-9))
    while i < n:
        while i < n and not ok[i]:
            i += 1
        s = i
        while i < n and ok[i]:
            i += 1
        if i - s >= min_run and i - s > edge:
            out.append((s, i))
    return out


def curves(X, fs, order, sos_grid):
    """R(fc) of every column of X (n_frames, n_axes): runs with the same bounds are filtered
    together (sosfiltfilt along the time axis), which is the same arithmetic per column."""
    f = grid(fs)
    edge = padlen(sos_grid[0])
    ss = np.zeros((X.shape[1], len(f)))
    xmax = np.zeros(X.shape[1])
    used = np.zeros(X.shape[1], dtype=int)
    nruns = np.zeros(X.shape[1], dtype=int)
    groups = {}
    for c in range(X.shape[1]):
        for a, b in runs(X[:, c], fs, edge):
            groups.setdefault((a, b), []).append(c)
            xmax[c] = max(xmax[c], np.max(np.abs(X[a:b, c])))
            used[c] += b - a
            nruns[c] += 1
    for (a, b), cols in groups.items():
        xr = X[a:b, cols].T
        for g, sos in enumerate(sos_grid):
            ss[cols, g] += np.sum((xr - signal.sosfiltfilt(sos, xr, axis=-1)) ** 2, axis=-1)
    return f, ss, used, nruns, xmax


def axis_result(f, ss, used, nruns, nf, fs, xmax):
    res = {'status': 'short', 'suggested_hz': None, 'noise_mm': None,
           'samples': int(used), 'runs': int(nruns), 'curve': None}
    if not nruns:
        return res
    R = np.sqrt(ss / used)
    res['curve'] = R
    sel = f >= min(nf, fs / 4) - 1e-9
    slope, a = np.polyfit(f[sel], R[sel], 1)
    res['noise_mm'] = float(a)
    res['status'] = 'noise'
    if not R[0] > a or R[0] <= 1e-9 * (1 + xmax):
        return res
    below = np.nonzero(R[1:] <= a)[0]
    if len(below):
        g = below[0] + 1
        res['suggested_hz'] = float(f[g - 1] + (f[g] - f[g - 1]) * (R[g - 1] - a) / (R[g - 1] - R[g]))
        res['status'] = 'ok'
    return res


def power_below(x, fs, fc, edge):
    num = den = 0.0
    for a, b in runs(x, fs, edge):
        xr = x[a:b] - np.mean(x[a:b])
        n = len(xr)
        X = np.fft.rfft(xr)
        k = np.arange(len(X))
        c = np.where(2 * k == n, 1.0, 2.0)
        p = c * np.abs(X) ** 2
        sel = k >= 1
        den += p[sel].sum()
        num += p[sel & (k <= fc * n / fs + 1e-9)].sum()
    return num, den


def analyse(frames, fs, order=2, nf=12.0):
    """frames: (n_frames, n_markers, 3) mm, NaN = missing. Returns a list of marker dicts."""
    f = grid(fs)
    sos_grid = [signal.butter(order, fc, output='sos', fs=fs) for fc in f]
    edge = padlen(sos_grid[0])
    nm = frames.shape[1]
    f, ss, used, nruns, xmax = curves(frames.reshape(len(frames), 3 * nm), fs, order, sos_grid)
    out = []
    for m in range(nm):
        ax = [axis_result(f, ss[3 * m + a], used[3 * m + a], nruns[3 * m + a], nf, fs, xmax[3 * m + a]) for a in range(3)]
        ok = [a for a in range(3) if ax[a]['status'] == 'ok']
        noise = [ax[a]['noise_mm'] for a in range(3) if ax[a]['noise_mm'] is not None]
        r = {'axes': ax, 'noise_mm': math.sqrt(sum(v * v for v in noise) / len(noise)) if noise else None}
        if ok:
            best = max(ok, key=lambda a: (ax[a]['suggested_hz'], -a))
            # the first axis with the highest value (as the C code keeps the first of equals)
            best = min(a for a in ok if ax[a]['suggested_hz'] == ax[best]['suggested_hz'])
            r.update(status='ok', suggested_hz=ax[best]['suggested_hz'], axis='xyz'[best])
            num = den = 0.0
            for a in range(3):
                n1, d1 = power_below(frames[:, m, a], fs, r['suggested_hz'], edge)
                num += n1
                den += d1
            r['power_below'] = num / den if den > 0 else None
        else:
            r.update(status='short' if all(a['status'] == 'short' for a in ax) else 'noise',
                     suggested_hz=None, axis=None, power_below=None)
        out.append(r)
    return out


def read_csv(path):
    with open(path) as fh:
        head = fh.readline().strip().split(',')
        rows = [[float(v) if v not in ('', 'NaN', 'nan') else np.nan for v in line.rstrip('\n').split(',')]
                for line in fh if line.strip()]
    names = [h[:-2] for h in head[1::3]]
    a = np.array(rows, dtype=float)
    return names, a[:, 1:].reshape(len(a), len(names), 3)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('csv')
    ap.add_argument('--rate', type=float, required=True)
    ap.add_argument('--order', type=int, default=2)
    ap.add_argument('--noise-floor', type=float, default=12.0)
    a = ap.parse_args()
    names, frames = read_csv(a.csv)
    res = analyse(frames, a.rate, a.order, a.noise_floor)
    for n, r in zip(names, res):
        r['name'] = n
        for x in r['axes']:
            x.pop('curve')
    json.dump({'type': 'suggest', 'rate': a.rate, 'frames': len(frames), 'markers': res}, sys.stdout)
    print()


if __name__ == '__main__':
    main()
