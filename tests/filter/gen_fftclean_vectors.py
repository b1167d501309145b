#!/usr/bin/python3
"""tests/filter/gen_fftclean_vectors.py — reference vectors for the seed's FFT cleaning
(filter.method "fft", DESIGN.md §3 "The seed's method"), from numpy.

Run with Debian's interpreter (numpy 1.24 / scipy 1.10):
    /usr/bin/python3 tests/filter/gen_fftclean_vectors.py
    /usr/bin/python3 tests/filter/gen_fftclean_vectors.py --check DIR   (regenerate into DIR and
                                               compare with the checked-in file; exit 1 if stale)
fft_clean() below is the definition, written as plainly as numpy allows (rfft of the odd
extension, not the sine transform dsp/fftclean.c uses); tests/cli/check_fftclean.py imports it.

Writes tests/filter/vectors/fftclean.txt: for every cell of the issue-15 grid — rates
30/60/100/120/250 Hz x orders 1-4 x cut-offs 0.25/1/4/12 Hz x run lengths {2, padlen+1, 50,
0.5 s, 3 s, L-1, L, L+1, 2L+B, 30 s} (padlen of sosfiltfilt; L = ceil(8·tau·fs), B = (L+1)/2,
as dsp/engine.c makes them for one marker) — the line
    cell <fs> <order> <fc> <n> <family> <k>
then k lines "<i> <y[i]>": every sample of runs up to 40 samples, else the first 12, the last
12 and 16 spread between. The input is signal(n, fs, cell) (a ramp plus three sines plus LCG
noise, moving at both ends), which test_fftclean.c regenerates.
"""
import math
import os
import sys

import numpy as np
import scipy.signal as sg

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "vectors")

RATES = [30.0, 60.0, 100.0, 120.0, 250.0]
ORDERS = [1, 2, 3, 4]
CUTOFFS = [0.25, 1.0, 4.0, 12.0]
FAMILIES = ["2", "padlen+1", "50", "0.5s", "3s", "L-1", "L", "L+1", "2L+B", "30s"]

LCG_MUL = 6364136223846793005
LCG_ADD = 1442695040888963407
MASK64 = (1 << 64) - 1


def fft_clean(x, fs, fc, order):
    """The definition: one gap-free run x (1-D, finite) -> cleaned run."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n <= 2:
        return x.copy()
    i = np.arange(n)
    line = x[0] + (x[n - 1] - x[0]) / (n - 1) * i
    d = x - line
    e = np.concatenate([d, -d[n - 2:0:-1]])          # period 2n-2
    f = np.fft.rfftfreq(2 * n - 2, 1.0 / fs)
    h = 1.0 / np.sqrt(1.0 + (f / fc) ** (2 * order))
    return np.fft.irfft(np.fft.rfft(e) * h, 2 * n - 2)[:n] + line


def lcg_noise(n, seed):
    """Uniform [-0.5, 0.5) from a 64-bit LCG; every value is exact in binary64."""
    s = seed & MASK64
    out = np.empty(n)
    for k in range(n):
        s = (s * LCG_MUL + LCG_ADD) & MASK64
        out[k] = (s >> 11) / float(1 << 53) - 0.5
    return out


def signal(n, fs, cell):
    """Ramp + sines + noise; test_fftclean.c computes the same expression in the same order."""
    t = np.arange(n) / fs
    return (-300.0 + 41.3 * t + 25.0 * np.sin(2.0 * np.pi * 0.37 * t + 0.2 * cell)
            + 6.0 * np.sin(2.0 * np.pi * 2.9 * t + 1.3) + 1.5 * np.sin(2.0 * np.pi * 9.1 * t)
            + lcg_noise(n, cell + 1))


def padlen(order, fc, fs):
    sos = sg.butter(order, fc, output="sos", fs=fs)
    ntaps = 2 * len(sos) + 1
    ntaps -= min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return 3 * ntaps


def settle_L(order, fc, fs, settle=8.0):
    wa = 2.0 * fs * math.tan(math.pi * fc / fs)
    tau = 1.0 / (wa * math.sin(math.pi / (2 * order)))
    return int(math.ceil(settle * tau * fs - 1e-9))


def lengths(order, fc, fs):
    L = settle_L(order, fc, fs)
    B = (L + 1) // 2 if L > 1 else 1
    return dict(zip(FAMILIES, [2, padlen(order, fc, fs) + 1, 50, round(0.5 * fs), round(3 * fs),
                               L - 1, L, L + 1, 2 * L + B, round(30 * fs)]))


def grid():
    """(cell, fs, order, fc, family, n) over the whole grid, in file order."""
    cell = 0
    for fs in RATES:
        for order in ORDERS:
            for fc in CUTOFFS:
                for fam, n in lengths(order, fc, fs).items():
                    yield cell, fs, order, fc, fam, n
                    cell += 1


def picks(n):
    if n <= 40:
        return list(range(n))
    mid = np.linspace(12, n - 13, 16).round().astype(int).tolist()
    return sorted(set(list(range(12)) + mid + list(range(n - 12, n))))


def write(path):
    lines = ["# numpy %s: fft_clean() of gen_fftclean_vectors.py on signal(n, fs, cell)" %
             np.__version__,
             "# cell <fs> <order> <fc> <n> <family> <k>, then k rows <i> <y[i]>"]
    for cell, fs, order, fc, fam, n in grid():
        y = fft_clean(signal(n, fs, cell), fs, fc, order)
        p = picks(n)
        lines.append("cell %g %d %g %d %s %d" % (fs, order, fc, n, fam, len(p)))
        lines += ["%d %.17g" % (i, y[i]) for i in p]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    if len(argv) == 3 and argv[1] == "--check":
        os.makedirs(argv[2], exist_ok=True)
        fresh = os.path.join(argv[2], "fftclean.txt")
        write(fresh)
        same = open(fresh).read() == open(os.path.join(OUT, "fftclean.txt")).read()
        print("fftclean.txt:", "up to date" if same else "STALE")
        return 0 if same else 1
    if len(argv) != 1:
        print("usage: gen_fftclean_vectors.py [--check DIR]", file=sys.stderr)
        return 2
    os.makedirs(OUT, exist_ok=True)
    write(os.path.join(OUT, "fftclean.txt"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
