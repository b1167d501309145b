#!/usr/bin/python3
"""tests/enliven/noise_spectrum.py — the figure for doc/enliven.md: spectrum of the generated
noise per class (mocap-enliven generate, seed table, 120 Hz, 300 s, x axis), as text: power per
third-octave band in dB relative to the class's peak, and the share of power inside the band.
usage: noise_spectrum.py MOCAP-ENLIVEN [extra generate args]"""
import json, subprocess, sys
import numpy as np

enl = sys.argv[1]
out = subprocess.run([enl, "generate", "--rate", "120", "--duration", "300"] + sys.argv[2:],
                     capture_output=True, text=True, check=True).stdout.splitlines()
rows = [json.loads(l)["joints"] for l in out]
classes = list(rows[0])
bands = {"hips": 0.25, "waist": 0.5, "upper_spine": 0.5, "neck": 1, "shoulder": 1, "elbow": 2,
         "wrist": 2, "hand": 4, "other": 2}
edges = 0.125 * 2 ** (np.arange(0, 27) / 3)          # 0.125 .. 50 Hz, third octaves
print("%-12s %8s %7s  PSD per third octave, dB re peak (0.125 Hz .. 50 Hz; '|' = band edges)"
      % ("class", "rms deg", "in band"))
for c in classes:
    x = np.array([r[c][0] for r in rows])
    X = np.abs(np.fft.rfft(x - x.mean())) ** 2
    f = np.fft.rfftfreq(len(x), 1 / 120)
    lo = bands.get(c, 2)
    inb = X[(f >= lo) & (f <= 12)].sum() / X[1:].sum()
    p = np.array([X[(f >= a) & (f < b)].mean() if ((f >= a) & (f < b)).any() else 0
                  for a, b in zip(edges[:-1], edges[1:])])
    db = 10 * np.log10(np.maximum(p / p.max(), 1e-12))
    chars = " .:-=+*#%@"
    s = ""
    for k, d in enumerate(db):
        if abs(edges[k] - lo) < 1e-9 or abs(edges[k] - 12.7) < 0.5 and edges[k] < 12.8 and edges[k] > 12:
            s += "|"
        s += chars[int(np.clip((d + 40) / 40 * 9, 0, 9))]
    print("%-12s %8.3g %6.1f%%  %s" % (c, x.std(), 100 * inb, s))
print("scale: ' ' < -40 dB ... '@' = 0 dB, steps of 4.4 dB")
