#!/usr/bin/python3
"""bench/reference_clean.py - what `mocap-clean --ndjson` computes, the way a researcher would write it
with numpy/scipy (the side-by-side baseline of the benchmarks). Written from DESIGN.md sections 3/4
and dsp/engine.h only: per-marker Butterworth low-pass at the class cut-off (live: sosfilt from
steady state; settled: sosfiltfilt over the whole recording), linear gap fill up to max_gap_s,
speed/accel with numpy.gradient, bands every round(0.1 fs) frames from a Hann-windowed rfft of the
last round(4 fs) raw samples with the mean removed. Run with /usr/bin/python3 (scipy 1.10).

Usage: reference_clean.py INPUT.csv [-o OUT.ndjson] [--no-write] [--rate HZ]
Timings (read / compute / write) go to stderr.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
from scipy import signal

ORDER = 2
NOISE_FLOOR_HZ = 12.0
WINDOW_S = 4.0
BANDS_EVERY_S = 0.1
PROBES_HZ = [5.0]
SETTLE = 8.0
MAX_GAP_S = 0.25

# DESIGN section 1: class -> cut-off (Hz).
CUTOFF = {'hips': 0.25, 'waist': 0.5, 'upper_spine': 0.5, 'neck': 1.0, 'shoulder': 1.0,
          'elbow': 2.0, 'wrist': 2.0, 'hand': 4.0, 'other': 2.0}


def marker_class(name):
    """Simple name rules for the HTR/BVH and Vicon names mocap-synth writes (first match wins)."""
    n = name.lower()
    if any(s in n for s in ('index', 'thumb', 'middle', 'ring', 'pinky', 'finger')) or n.endswith('fin'):
        return 'hand'
    if n.endswith('hand') or 'wrist' in n or n[1:3] == 'wr':
        return 'wrist'
    if 'forearm' in n or 'elbow' in n or n[1:] in ('elb', 'frm'):
        return 'elbow'
    if 'shoulder' in n or n.endswith('arm') or 'upperarm' in n or n[1:] in ('sho', 'upa'):
        return 'shoulder'
    if 'neck' in n or 'head' in n or n[1:] in ('fhd', 'bhd'):
        return 'neck'
    if n[:-1].endswith('spine') and n[-1].isdigit() or 'chest' in n or n in ('c7', 't10', 'clav', 'strn'):
        return 'upper_spine'
    if n.endswith('spine'):
        return 'waist'
    if 'hips' in n or n[1:] in ('asi', 'psi'):
        return 'hips'
    return 'other'


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(',')
    names = [h[:-2] for h in header[1::3]]
    data = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2,
                      converters=lambda s: float(s) if s else np.nan)
    t = data[:, 0]
    pos = data[:, 1:].reshape(len(t), len(names), 3)
    return names, t, pos


def runs(mask):
    """(start, stop) of the runs of True in a 1-d boolean array."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def fill_gaps(x, max_gap):
    """x: (T, 3) with NaN rows. Interior holes of <= max_gap frames are interpolated linearly.
    Returns filled x, the filled mask, the first frame of each filled hole and the (start, stop)
    of the remaining valid segments."""
    x = x.copy()
    missing = np.isnan(x).any(axis=1)
    filled = np.zeros(len(x), bool)
    good = np.flatnonzero(~missing)
    starts = []
    for a, b in runs(missing):
        if a > 0 and b < len(x) and b - a <= max_gap:
            for k in range(3):
                x[a:b, k] = np.interp(np.arange(a, b), good, x[good, k])
            filled[a:b] = True
            starts.append(int(a))
    return x, filled, starts, runs(~np.isnan(x).any(axis=1))


def derivatives(p, dt):
    """speed = |d p / dt| (central differences, one-sided at the ends), accel = d speed / dt."""
    if len(p) < 2:
        return np.full(len(p), np.nan), np.full(len(p), np.nan)
    speed = np.linalg.norm(np.gradient(p, dt, axis=0), axis=1)
    return speed, np.gradient(speed, dt)


def group_delay(fc, fs, order=ORDER):
    wa = 2 * fs * math.tan(math.pi * fc / fs)
    return 1.0 / (wa * math.sin(math.pi / (2 * order)))


def clean(names, t, pos, fs):
    T, M = pos.shape[:2]
    dt = 1.0 / fs
    classes = [marker_class(n) for n in names]
    cutoffs = [CUTOFF[c] for c in classes]
    max_gap = int(math.floor(MAX_GAP_S * fs + 1e-9))
    out = {k: np.full((T, M, 3), np.nan) for k in ('raw', 'live', 'settled')}
    der = {k: np.full((T, M, 2), np.nan) for k in ('raw', 'live', 'settled')}
    filled = np.zeros((T, M), bool)
    events = []
    for m in range(M):
        sos = signal.butter(ORDER, cutoffs[m], fs=fs, output='sos')
        zi = signal.sosfilt_zi(sos)
        x, filled[:, m], starts, segs = fill_gaps(pos[:, m, :], max_gap)
        events += [(a, 'filled', m) for a in starts]
        for a, b in segs:
            seg = x[a:b]
            live, _ = signal.sosfilt(sos, seg, axis=0, zi=zi[:, :, None] * seg[0][None, None, :])
            ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
            padlen = min(3 * ntaps, len(seg) - 1)
            settled = signal.sosfiltfilt(sos, seg, axis=0, padlen=padlen) if len(seg) > 1 else seg
            for key, val in (('raw', seg), ('live', live), ('settled', settled)):
                out[key][a:b, m] = val
                der[key][a:b, m, 0], der[key][a:b, m, 1] = derivatives(val, dt)
            if a > 0:
                events.append((int(a), 'reset', m))
        for a, b in runs(np.isnan(x).any(axis=1)):
            events.append((int(a), 'gap', m))
    delays = [group_delay(fc, fs) for fc in cutoffs]
    info = {'classes': classes, 'cutoff_hz': cutoffs, 'delay_s': delays,
            'settle_frames': max(int(math.ceil(SETTLE * max(delays) * fs - 1e-9)), 40)}
    return out, der, filled, events, info


def bands(raw, cutoffs, fs):
    """{frame index: (region1, region2, region3, probe amplitudes)} arrays (M, 3), NaN = null."""
    T, M = raw.shape[:2]
    N = int(round(WINDOW_S * fs))
    every = int(round(BANDS_EVERY_S * fs))
    w = signal.get_window('hann', N)      # periodic Hann
    k = np.arange(N // 2 + 1)
    c = np.where((k == 0) | (2 * k == N), 1.0, 2.0)
    fc = np.repeat(np.asarray(cutoffs), 3)  # per channel
    edges = [(np.zeros(3 * M), fc), (fc, np.full(3 * M, NOISE_FLOOR_HZ)),
             (np.full(3 * M, NOISE_FLOOR_HZ), np.full(3 * M, fs / 2))]
    masks = [(k[:, None] >= 1) & (k[:, None] > lo * N / fs + 1e-9) & (k[:, None] <= hi * N / fs + 1e-9)
             for lo, hi in edges]
    probe_k = [min(max(int(round(hz * N / fs)), 0), N // 2) for hz in PROBES_HZ]
    x = raw.reshape(T, 3 * M)
    # A channel is ready once it has N valid samples since it (re)started.
    valid = ~np.isnan(x)
    run_len = np.zeros_like(x)
    acc = np.zeros(3 * M)
    for i in range(T):
        acc = np.where(valid[i], acc + 1, 0)
        run_len[i] = acc
    res = {}
    for i in range(every - 1, T, every):
        r = [np.full(3 * M, np.nan) for _ in range(3)]
        amp = [np.full(3 * M, np.nan) for _ in probe_k]
        ready = run_len[i] >= N
        if ready.any():
            seg = x[i - N + 1:i + 1][:, ready]
            X = np.fft.rfft((seg - seg.mean(axis=0)) * w[:, None], axis=0)
            P = c[:, None] * np.abs(X) ** 2 / (N * np.sum(w ** 2))
            for j in range(3):
                r[j][ready] = np.sqrt(np.sum(P * masks[j][:, ready], axis=0))
            for j, kk in enumerate(probe_k):
                amp[j][ready] = c[kk] * np.abs(X[kk]) / np.sum(w)
        res[i] = ([v.reshape(M, 3) for v in r], [a.reshape(M, 3) for a in amp])
    return res, [kk * fs / N for kk in probe_k], N


def xyz(a):
    """(M, 3) array -> [[x, y, z] or None, ...] (JSON null for a missing marker)."""
    return [None if bad else row for row, bad in zip(a.tolist(), np.isnan(a).any(axis=1).tolist())]


def num(a):
    return [None if v != v else v for v in a.tolist()]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('input')
    ap.add_argument('-o', '--output')
    ap.add_argument('--no-write', action='store_true', help='compute only')
    ap.add_argument('--rate', type=float, default=0.0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    names, t, pos = read_csv(args.input)
    fs = args.rate if args.rate > 0 else (len(t) - 1) / (t[-1] - t[0])
    t1 = time.perf_counter()
    out, der, filled, events, info = clean(names, t, pos, fs)
    bnd, probe_hz, N = bands(out['raw'], info['cutoff_hz'], fs)
    t2 = time.perf_counter()
    if not args.no_write:
        stream = os.path.splitext(os.path.basename(args.input))[0]
        f = open(args.output, 'w') if args.output else sys.stdout
        counts = {}

        def emit(topic, msg):
            counts[topic] = counts.get(topic, 0) + 1
            msg['n'] = counts[topic]
            f.write(json.dumps({'topic': topic, 'msg': msg}) + '\n')

        emit('stream.' + stream, {
            'v': 1, 'type': 'stream', 'stream': stream, 'rate': fs, 'units': 'mm', 'markers': names,
            'classes': info['classes'], 'cutoff_hz': info['cutoff_hz'], 'order': ORDER,
            'delay_s': info['delay_s'], 'settle_frames': info['settle_frames'],
            'window': {'n': N, 'kind': 'hann'}, 'noise_floor_hz': NOISE_FLOOR_HZ})
        ev = 'event.' + stream
        emit(ev, {'v': 1, 'type': 'event', 'stream': stream, 'kind': 'start', 'seq': 0, 't': float(t[0]),
                  'marker': None, 'detail': 'stream started'})
        by_frame = {}
        for i, kind, m in events:
            by_frame.setdefault(i, []).append((kind, m))
        for i in range(len(t)):
            for kind, m in by_frame.get(i, ()):
                emit(ev, {'v': 1, 'type': 'event', 'stream': stream, 'kind': kind, 'seq': i,
                          't': float(t[i]), 'marker': names[m], 'detail': kind})
            fl = filled[i].tolist()
            for tier in ('live', 'settled'):
                msg = {'v': 1, 'type': 'frame', 'stream': stream, 'tier': tier, 'seq': i, 't': float(t[i]),
                       'pos': xyz(out[tier][i]), 'speed': num(der[tier][i, :, 0]),
                       'accel': num(der[tier][i, :, 1]), 'filled': fl}
                if tier == 'live':
                    msg['raw'] = xyz(out['raw'][i])
                    msg['raw_speed'] = num(der['raw'][i, :, 0])
                    msg['raw_accel'] = num(der['raw'][i, :, 1])
                emit(('frame.' if tier == 'live' else 'settled.') + stream, msg)
            if i in bnd:
                (r1, r2, r3), amps = bnd[i]
                emit('bands.' + stream, {
                    'v': 1, 'type': 'bands', 'stream': stream, 'seq': i, 't': float(t[i]),
                    'region1': xyz(r1), 'region2': xyz(r2), 'region3': xyz(r3),
                    'probes': [{'hz': hz, 'amp': xyz(a)} for hz, a in zip(probe_hz, amps)]})
        emit(ev, {'v': 1, 'type': 'event', 'stream': stream, 'kind': 'end', 'seq': len(t) - 1,
                  't': float(t[-1]), 'marker': None, 'detail': 'stream ended'})
        if f is not sys.stdout:
            f.close()
    t3 = time.perf_counter()
    print('reference_clean: %d markers x %d frames at %g Hz: read %.3f s, compute %.3f s, write %.3f s,'
          ' total %.3f s' % (len(names), len(t), fs, t1 - t0, t2 - t1, t3 - t2, t3 - t0), file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
