#!/usr/bin/python3
"""tests/filter/gen_filter_vectors.py — reference vectors for the filter tests, from scipy.

Run with Debian's interpreter (it has scipy 1.10 / numpy 1.24):
    /usr/bin/python3 tests/filter/gen_filter_vectors.py
    /usr/bin/python3 tests/filter/gen_filter_vectors.py --check DIR   (regenerate into DIR and
                                           compare with the checked-in files; exit 1 if stale)
Writes, as text with %.17g numbers, into tests/filter/vectors/:
  butter_sos.txt  scipy.signal.butter(N, Wn, btype, output='sos', fs=fs) for the design grid
  sosfilt.txt     sosfilt_zi(sos) and sosfilt(sos, x, zi=sosfilt_zi(sos)*x[0]) on white noise and
                  on a step; the noise is an LCG that test_sos.c regenerates bit for bit.
"""
import os
import sys

import numpy as np
import scipy
import scipy.signal as sg

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "vectors")

RATES = [60.0, 100.0, 120.0, 240.0]
CUTOFFS = [0.25, 0.5, 1.0, 2.0, 4.0, 12.0, 20.0]
BANDS = [(2.0, 12.0), (0.5, 4.0), (1.0, 20.0)]
# Off-grid designs whose poles sit left of the imaginary axis or near Nyquist, where the
# "nearest zero" choice of zpk2sos matters (none is symmetric about fs/4: see dsp/butter.h).
EXTRA = [("bp", 10.0, 25.0, 60.0), ("bp", 20.0, 45.0, 100.0), ("bp", 30.0, 55.0, 120.0),
         ("bp", 60.0, 110.0, 240.0), ("bp", 3.3, 17.7, 120.0), ("lp", 24.0, 0.0, 60.0),
         ("hp", 24.0, 0.0, 60.0), ("lp", 45.0, 0.0, 100.0), ("hp", 45.0, 0.0, 100.0),
         ("lp", 7.77, 0.0, 240.0), ("hp", 0.123, 0.0, 60.0)]
BTYPE = {"lp": "lowpass", "hp": "highpass", "bp": "bandpass"}

LCG_MUL = 6364136223846793005
LCG_ADD = 1442695040888963407
MASK64 = (1 << 64) - 1


def g(v):
    return "%.17g" % v


def design(kind, order, f1, f2, fs):
    wn = [f1, f2] if kind == "bp" else f1
    return sg.butter(order, wn, btype=BTYPE[kind], output="sos", fs=fs)


def lcg_noise(n, seed):
    """Uniform [-0.5, 0.5) from a 64-bit LCG; every value is exact in binary64."""
    s = seed & MASK64
    out = np.empty(n)
    for i in range(n):
        s = (s * LCG_MUL + LCG_ADD) & MASK64
        out[i] = (s >> 11) / float(1 << 53) - 0.5
    return out


def write_designs(path):
    lines = ["# scipy %s numpy %s: butter(N, Wn, btype, output='sos', fs=fs)" %
             (scipy.__version__, np.__version__),
             "# design <lp|hp|bp> <order> <f1> <f2> <fs> <nsec>, then nsec rows b0 b1 b2 a0 a1 a2"]
    count = 0
    for fs in RATES:
        for kind in ("lp", "hp"):
            for fc in CUTOFFS:
                if not fc < fs / 2:
                    continue
                for order in range(1, 9):
                    sos = design(kind, order, fc, 0.0, fs)
                    lines.append("design %s %d %s 0 %s %d" % (kind, order, g(fc), g(fs), len(sos)))
                    lines += [" ".join(g(v) for v in row) for row in sos]
                    count += 1
        for f1, f2 in BANDS:
            for order in range(1, 9):
                sos = design("bp", order, f1, f2, fs)
                lines.append("design bp %d %s %s %s %d" % (order, g(f1), g(f2), g(fs), len(sos)))
                lines += [" ".join(g(v) for v in row) for row in sos]
                count += 1
    for kind, f1, f2, fs in EXTRA:
        for order in range(1, 9):
            sos = design(kind, order, f1, f2, fs)
            lines.append("design %s %d %s %s %s %d" % (kind, order, g(f1), g(f2), g(fs), len(sos)))
            lines += [" ".join(g(v) for v in row) for row in sos]
            count += 1
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return count


# name, kind, order, f1, f2, fs, input, n, seed (noise: x = offset + u; step: lo then hi at 50)
FILT_CASES = [
    ("lp2_2hz_100", "lp", 2, 2.0, 0.0, 100.0, "noise", 2000, 1),
    ("lp8_0p5hz_240", "lp", 8, 0.5, 0.0, 240.0, "noise", 2000, 2),
    ("lp5_12hz_60", "lp", 5, 12.0, 0.0, 60.0, "noise", 2000, 3),
    ("hp4_1hz_120", "hp", 4, 1.0, 0.0, 120.0, "noise", 2000, 4),
    ("bp3_2_12hz_60", "bp", 3, 2.0, 12.0, 60.0, "noise", 2000, 5),
    ("lp2_0p25hz_100_step", "lp", 2, 0.25, 0.0, 100.0, "step", 800, 0),
    ("lp7_4hz_60_step", "lp", 7, 4.0, 0.0, 60.0, "step", 800, 0),
    ("bp6_0p5_4hz_240_step", "bp", 6, 0.5, 4.0, 240.0, "step", 800, 0),
]
NOISE_OFFSET = 0.25
STEP_LO, STEP_HI, STEP_AT = 2.5, -1.0, 50


def write_filtered(path):
    lines = ["# scipy %s numpy %s: y = sosfilt(sos, x, zi=sosfilt_zi(sos)*x[0])" %
             (scipy.__version__, np.__version__),
             "# case <name> <lp|hp|bp> <order> <f1> <f2> <fs> <noise|step> <n> <seed>",
             "# then nsec rows 'zi z0 z1' (sosfilt_zi), then n values of y",
             "# noise: x = %s + u, u from the LCG (mul %d, add %d, u = (s>>11)*2^-53 - 0.5)" %
             (g(NOISE_OFFSET), LCG_MUL, LCG_ADD),
             "# step: x = %s for i < %d, else %s" % (g(STEP_LO), STEP_AT, g(STEP_HI))]
    for name, kind, order, f1, f2, fs, inp, n, seed in FILT_CASES:
        sos = design(kind, order, f1, f2, fs)
        if inp == "noise":
            x = NOISE_OFFSET + lcg_noise(n, seed)
        else:
            x = np.where(np.arange(n) < STEP_AT, STEP_LO, STEP_HI)
        zi = sg.sosfilt_zi(sos)
        y, _ = sg.sosfilt(sos, x, zi=zi * x[0])
        lines.append("case %s %s %d %s %s %s %s %d %d" %
                     (name, kind, order, g(f1), g(f2), g(fs), inp, n, seed))
        lines += ["zi %s %s" % (g(r[0]), g(r[1])) for r in zi]
        lines += [g(v) for v in y]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return len(FILT_CASES)


FILES = ("butter_sos.txt", "sosfilt.txt")


def main(argv):
    out = OUT
    if len(argv) == 3 and argv[1] == "--check":
        out = argv[2]
    elif len(argv) != 1:
        print("usage: gen_filter_vectors.py [--check DIR]", file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    nd = write_designs(os.path.join(out, FILES[0]))
    nf = write_filtered(os.path.join(out, FILES[1]))
    print("wrote %d designs, %d filter cases into %s" % (nd, nf, out))
    if out == OUT:
        return 0
    stale = [f for f in FILES
             if open(os.path.join(out, f)).read() != open(os.path.join(OUT, f)).read()]
    for f in stale:
        print("stale: tests/filter/vectors/%s differs from this scipy's output" % f)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
