#!/usr/bin/python3
"""tests/engine/check_settled_grid.py — the settled tier against scipy.signal.sosfiltfilt at every
sample (DESIGN.md section 3), edges and short clips included. This script generates the reference
vectors (scipy 1.10 / numpy 1.24 of Debian's /usr/bin/python3) and feeds the same inputs to the
engine through tests/engine/settled_dump.c.

Grid: orders 1-4 x cut-offs 0.25 .. 12 Hz (below fs/2) x rates 30/60/100/120/250 Hz x run lengths
{1, 2, padlen+1, 50, 0.5 s, 3 s, L-1, L, L+1, 2L+B, 30 s}, on a ramp plus sines (the signal moves
at both ends), settle 8. Reference: sosfiltfilt(butter(order, fc, fs, output='sos'), x,
padlen=min(3*ntaps, n-1)) with scipy's own ntaps (its zero-coefficient adjustment); a clip of one
sample is the sample itself. Tolerance: 5e-4 x std(x) of the run (plus 1e-9 x max|x| for
rounding, which only matters where std(x) is ~0) at every sample, on the x axis and on the y
axis (2x - 100, so linearity is checked too).
Also: pure tones at 0.99 and 1.01 x settled_cutoff_hz (steady amplitude by least squares over the
middle half) are above and below 1/sqrt(2), without and with settled.two_pass_correct.
And: runs split by long gaps (> max_gap_s, each run equals sosfiltfilt of that run, a short gap
in between filled linearly first, a 1-sample run and a run shorter than padlen among them); a
run-time cut-off change (PROTOCOL.md: the settled run splits there, each side is sosfiltfilt of
its own filter over its own part); the settled -3 dB point
(settled_cutoff_hz) without and with settled.two_pass_correct, against the closed form.
Prints the worst error per (order, length) and per rate. Usage: check_settled_grid.py SETTLED_DUMP
"""
import math
import os
import struct
import subprocess
import sys
import tempfile

import numpy as np
from scipy import signal

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pyutil  # noqa: E402

check = pyutil.Checks(quiet=True)
ORDERS = (1, 2, 3, 4)
CUTOFFS = (0.25, 0.5, 1.0, 2.0, 4.0, 6.0, 8.0, 12.0)
RATES = (30.0, 60.0, 100.0, 120.0, 250.0)
TOL = 5e-4
L_MIN = 40          # DSP_SETTLE_MIN_FRAMES
SETTLE = 8.0


def settle_frames(order, fc, fs):
    wa = 2 * fs * math.tan(math.pi * fc / fs)
    tau = 1.0 / (wa * math.sin(math.pi / (2 * order)))
    L = max(math.ceil(SETTLE * tau * fs - 1e-9), L_MIN)
    return L, (L + 1) // 2


def padlen_of(sos):
    ntaps = 2 * len(sos) + 1
    ntaps -= min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return 3 * ntaps


def ref_run(sos, x):
    if len(x) == 1:
        return x.copy()
    return signal.sosfiltfilt(sos, x, padlen=min(padlen_of(sos), len(x) - 1))


def moving(n, fs, fc, rng):
    """A ramp plus sines in, at and above the pass band, plus a little noise."""
    t = np.arange(n) / fs
    ph = rng.uniform(0, 2 * np.pi, 3)
    x = 250.0 + 40.0 * t + 30.0 * np.sin(2 * np.pi * 0.5 * fc * t + ph[0])
    x += 10.0 * np.sin(2 * np.pi * fc * t + ph[1])
    x += 3.0 * np.sin(2 * np.pi * min(3 * fc, 0.45 * fs) * t + ph[2])
    return x + 0.3 * rng.standard_normal(n)


class Case:
    def __init__(self, family, order, fs, fc, x, gap=0.25, change=-1, fc2=0.0, tpc=0):
        self.family, self.order, self.fs, self.fc, self.x = family, order, fs, fc, x
        self.gap, self.change, self.fc2, self.tpc = gap, change, fc2, tpc

    def pack(self):
        return (struct.pack('<iidddqdQ', self.order, self.tpc, self.fs, self.fc,
                            self.gap, self.change, self.fc2, len(self.x)) +
                np.asarray(self.x, '<f8').tobytes())


def run_all(dump, cases):
    with tempfile.TemporaryDirectory() as d:
        fin, fout = os.path.join(d, 'in.bin'), os.path.join(d, 'out.bin')
        with open(fin, 'wb') as f:
            for c in cases:
                f.write(c.pack())
        with open(fin, 'rb') as i, open(fout, 'wb') as o:
            r = subprocess.run([dump], stdin=i, stdout=o)
        if r.returncode != 0:
            check(False, 'settled_dump exited %d' % r.returncode)
            return None
        data = open(fout, 'rb').read()
    res, off = [], 0
    for c in cases:
        L, B, s3 = struct.unpack_from('<QQd', data, off)
        off += 24
        n = len(c.x)
        y = np.frombuffer(data, '<f8', n, off)
        y2 = np.frombuffer(data, '<f8', n, off + 8 * n)
        off += 16 * n
        res.append((L, B, s3, y, y2))
    return res


def err_of(y, ref, x):
    scale = np.std(x)
    tol = TOL * scale + 1e-9 * np.max(np.abs(x))
    e = float(np.max(np.abs(y - ref)))
    return e, tol, (e / scale if scale > 0 else 0.0)


def main():
    dump = sys.argv[1]
    rng = np.random.default_rng(20261219)
    cases = []
    for order in ORDERS:
        for fs in RATES:
            for fc in CUTOFFS:
                if fc >= fs / 2:
                    continue
                sos = signal.butter(order, fc, fs=fs, output='sos')
                L, B = settle_frames(order, fc, fs)
                P = padlen_of(sos)
                lens = {'1': 1, '2': 2, 'padlen+1': P + 1, '50': 50, '0.5 s': int(0.5 * fs),
                        '3 s': int(3 * fs), 'L-1': L - 1, 'L': L, 'L+1': L + 1, '2L+B': 2 * L + B,
                        '30 s': int(30 * fs)}
                for lab, n in lens.items():
                    c = Case(lab, order, fs, fc, moving(n, fs, fc, rng))
                    c.L = L
                    cases.append(c)
    # Runs split by long gaps: 12 s, a 2 s occlusion, 6 s with a short (filled) gap, 1 s hole,
    # a single sample, 1 s hole, 5 samples (shorter than padlen), 1 s hole, 4 s to the end.
    gcases = []
    for order in ORDERS:
        for fs in RATES:
            for fc in (1.0, 6.0):
                segs = [int(12 * fs), -int(2 * fs), int(6 * fs), -int(1 * fs), 1, -int(fs), 5,
                        -int(fs), int(4 * fs)]
                n = sum(abs(s) for s in segs)
                x = moving(n, fs, fc, rng)
                mask = np.ones(n, bool)
                pos = 0
                for s in segs:
                    if s < 0:
                        mask[pos:pos - s] = False
                    pos += abs(s)
                xs = x.copy()
                xs[~mask] = np.nan
                short = int(12 * fs) + int(2 * fs) + int(3 * fs)
                xs[short:short + 3] = np.nan    # 3 frames < max_gap_s: filled
                c = Case('gaps', order, fs, fc, xs)
                c.mask = mask
                gcases.append(c)
    # Run-time cut-off change at half of 30 s: up (2 -> 4 Hz) and down (4 -> 3 Hz).
    ccases = []
    for order in ORDERS:
        for fs in (60.0, 120.0):
            for fc, fc2 in ((2.0, 4.0), (4.0, 3.0)):
                n = int(30 * fs)
                c = Case('change', order, fs, fc, moving(n, fs, fc, rng), change=n // 2, fc2=fc2)
                ccases.append(c)
    # settled_cutoff_hz, both ways
    tcases = [Case('3db', order, fs, fc, moving(10, fs, fc, rng), tpc=tpc)
              for order in ORDERS for fs in RATES for fc in (0.25, 2.0, 6.0, 12.0) if fc < fs / 2
              for tpc in (0, 1)]
    # pure tones 1 % below and above the stated -3 dB point, both ways
    tones = []
    for order in ORDERS:
        for fs, fc in ((120.0, 2.0), (120.0, 6.0), (30.0, 6.0), (250.0, 0.5)):
            C = (math.sqrt(2) - 1) ** (1 / (2 * order))
            for tpc in (0, 1):
                f3 = fc if tpc else fs / math.pi * math.atan(C * math.tan(math.pi * fc / fs))
                for k in (0.99, 1.01):
                    n = int(60 * fs)
                    t = np.arange(n) / fs
                    c = Case('tone', order, fs, fc, 500 + 100 * np.sin(2 * np.pi * k * f3 * t + 0.3),
                             tpc=tpc)
                    c.f, c.k = k * f3, k
                    tones.append(c)
    allc = cases + gcases + ccases + tcases + tones
    res = run_all(dump, allc)
    if res is None:
        return check.done()
    worst_ol, worst_rate, worst_fam = {}, {}, {}
    nfail = 0
    for c, (L, B, s3, y, y2) in zip(allc, res):
        if c.family in ('gaps', 'change', '3db', 'tone'):
            continue
        check(L == c.L, 'order %d fc %g fs %g: L %d == %d' % (c.order, c.fc, c.fs, L, c.L))
        sos = signal.butter(c.order, c.fc, fs=c.fs, output='sos')
        ref = ref_run(sos, c.x)
        e, tol, rel = err_of(y, ref, c.x)
        e2, tol2, rel2 = err_of(y2, 2 * ref - 100, 2 * c.x - 100)
        ok = e <= tol and e2 <= tol2
        if ok:
            check.checks += 1
        else:
            nfail += 1
            if nfail <= 20:
                check(False, 'order %d fc %g fs %g n %d (%s): max |diff| %.3g std (x), %.3g (y)'
                      % (c.order, c.fc, c.fs, len(c.x), c.family, rel, rel2))
            else:
                check.checks += 1
                check.failures += 1
        k = (c.order, c.family)
        worst_ol[k] = max(worst_ol.get(k, 0), rel, rel2)
        worst_rate[c.fs] = max(worst_rate.get(c.fs, 0), rel, rel2)
        worst_fam[c.family] = max(worst_fam.get(c.family, 0), rel, rel2)
    # gap-split runs
    gw = 0.0
    for c, (L, B, s3, y, y2) in zip(allc, res):
        if c.family != 'gaps':
            continue
        sos = signal.butter(c.order, c.fc, fs=c.fs, output='sos')
        mask = c.mask
        check(bool(np.all(np.isnan(y[~mask]))), 'gaps order %d fs %g fc %g: null where occluded'
              % (c.order, c.fs, c.fc))
        edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            seg = c.x[a:b].copy()
            bad = np.isnan(seg)
            if bad.any():
                idx = np.arange(len(seg))
                seg[bad] = np.interp(idx[bad], idx[~bad], seg[~bad])
            ref = ref_run(sos, seg)
            e, tol, rel = err_of(y[a:b], ref, seg)
            check(e <= tol, 'gaps order %d fs %g fc %g run [%d, %d): max |diff| %.3g std (tol %g)'
                  % (c.order, c.fs, c.fc, a, b, rel, TOL))
            gw = max(gw, rel)
    worst_fam['gap-split runs'] = gw
    # run-time cut-off change: the settled run splits at the change
    cw, jump = 0.0, 0.0
    for c, (L, B, s3, y, y2) in zip(allc, res):
        if c.family != 'change':
            continue
        k = c.change
        old = ref_run(signal.butter(c.order, c.fc, fs=c.fs, output='sos'), c.x[:k])
        new = ref_run(signal.butter(c.order, c.fc2, fs=c.fs, output='sos'), c.x[k:])
        e1, tol1, r1 = err_of(y[:k], old, c.x[:k])
        e2, tol2, r2 = err_of(y[k:], new, c.x[k:])
        check(e1 <= tol1 and e2 <= tol2, 'change order %d fs %g %g -> %g Hz: before %.3g, after '
              '%.3g std (tol %g)' % (c.order, c.fs, c.fc, c.fc2, r1, r2, TOL))
        cw = max(cw, r1, r2)
        jump = max(jump, abs(y[k] - y[k - 1]) / np.std(c.x))
    worst_fam['cut-off change (each side its own run)'] = cw
    print('largest settled step at a cut-off change: %.2e std(x)' % jump)
    # settled_cutoff_hz
    sw = 0.0
    for c, (L, B, s3, y, y2) in zip(allc, res):
        if c.family != '3db':
            continue
        C = (math.sqrt(2) - 1) ** (1 / (2 * c.order))
        want = c.fc if c.tpc else c.fs / math.pi * math.atan(C * math.tan(math.pi * c.fc / c.fs))
        check(abs(s3 - want) <= 1e-9 * want, 'settled_cutoff_hz order %d fs %g fc %g tpc %d: %.12g'
              ' == %.12g' % (c.order, c.fs, c.fc, c.tpc, s3, want))
        sw = max(sw, abs(s3 - want) / want)
    # steady response to the tones: least-squares amplitude over the middle half
    tw = 0.0
    for c, (L, B, s3, y, y2) in zip(allc, res):
        if c.family != 'tone':
            continue
        n = len(c.x)
        t = np.arange(n)[n // 4:3 * n // 4] / c.fs
        A = np.stack([np.sin(2 * np.pi * c.f * t), np.cos(2 * np.pi * c.f * t), np.ones_like(t)], 1)
        coef = np.linalg.lstsq(A, y[n // 4:3 * n // 4], rcond=None)[0]
        gain = math.hypot(coef[0], coef[1]) / 100.0
        want_above = c.k < 1
        ok = (gain > 2 ** -0.5) if want_above else (gain < 2 ** -0.5)
        check(ok, 'tone order %d fs %g fc %g tpc %d at %.4g x -3 dB: gain %.5f %s 1/sqrt(2)'
              % (c.order, c.fs, c.fc, c.tpc, c.k, gain, '>' if want_above else '<'))
        tw = max(tw, abs(gain - 2 ** -0.5))
    print('tones at 0.99 and 1.01 x settled_cutoff_hz bracket 1/sqrt(2) (gain within %.4f of it)' % tw)
    print('settled tier vs sosfiltfilt, worst max|diff| / std(x) per order and run length:')
    labs = ['1', '2', 'padlen+1', '50', '0.5 s', '3 s', 'L-1', 'L', 'L+1', '2L+B', '30 s']
    print('order ' + ' '.join('%9s' % s for s in labs))
    for o in ORDERS:
        print('%5d ' % o + ' '.join('%9.2e' % worst_ol.get((o, s), float('nan')) for s in labs))
    print('per rate: ' + ', '.join('%g Hz %.2e' % (r, worst_rate[r]) for r in RATES))
    for k, v in worst_fam.items():
        if k not in labs:
            print('%s: %.2e' % (k, v))
    print('settled_cutoff_hz vs closed form: max rel. diff %.2e' % sw)
    print('%d grid cases, %d gap cases, %d change cases, %d failed' %
          (len(cases), len(gcases), len(ccases), nfail))
    return check.done()


if __name__ == '__main__':
    sys.exit(main())
