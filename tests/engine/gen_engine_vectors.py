#!/usr/bin/python3
"""Reference vectors for the engine tests (run with Debian's /usr/bin/python3: scipy 1.10, numpy 1.24).

zerophase_*.txt : input x and scipy.signal.sosfiltfilt(butter(order, fc, fs=100)) of the whole
                  recording, for orders 2 and 4 and cut-offs 0.25 and 2 Hz (settled-tier test).
live.txt        : scipy.signal.sosfilt with zi = sosfilt_zi * x[0] (live-tier test).
gradient.txt    : a 3-D track and numpy.gradient-based speed and change of speed (edge_order=1).
Usage: ./gen_engine_vectors.py   (writes into vectors/ beside this script)
"""
import os
import numpy as np
from scipy import signal

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "vectors")
os.makedirs(HERE, exist_ok=True)
rng = np.random.default_rng(20261213)

fs = 100.0
n = 4000
t = np.arange(n) / fs
# Movement-like input: slow gestures, a 5 Hz tremor, white sensor noise, an offset.
x = (300.0 + 40.0 * np.sin(2 * np.pi * 0.11 * t) + 15.0 * np.sin(2 * np.pi * 0.7 * t + 1.0)
     + 0.3 * np.sin(2 * np.pi * 5.0 * t) + 0.2 * rng.standard_normal(n))

with open(os.path.join(HERE, "zerophase.txt"), "w") as f:
    f.write("# fs n then x; then per case: order fc std(x) and n outputs of sosfiltfilt\n")
    f.write("%.17g %d\n" % (fs, n))
    f.write("\n".join("%.17g" % v for v in x) + "\n")
    for order in (2, 4):
        for fc in (0.25, 2.0):
            sos = signal.butter(order, fc, fs=fs, output="sos")
            y = signal.sosfiltfilt(sos, x)
            f.write("case %d %.17g %.17g\n" % (order, fc, np.std(x)))
            f.write("\n".join("%.10e" % v for v in y) + "\n")
    # live tier: causal, steady-state start
    sos = signal.butter(2, 2.0, fs=fs, output="sos")
    zi = signal.sosfilt_zi(sos) * x[0]
    y, _ = signal.sosfilt(sos, x, zi=zi)
    f.write("live 2 2 0\n")
    f.write("\n".join("%.17g" % v for v in y) + "\n")

m = 300
dt = 1.0 / 120.0
tt = np.arange(m) * dt
p = np.stack([100 * np.sin(2 * np.pi * 0.5 * tt) + rng.standard_normal(m) * 0.5,
              50 * np.cos(2 * np.pi * 1.3 * tt) + tt * 20,
              10 * tt ** 2 + rng.standard_normal(m) * 0.1], axis=1)
g = np.gradient(p, dt, axis=0, edge_order=1)
speed = np.linalg.norm(g, axis=1)
accel = np.gradient(speed, dt, edge_order=1)
with open(os.path.join(HERE, "gradient.txt"), "w") as f:
    f.write("# rows: x y z speed accel (dt = 1/120)\n%d\n" % m)
    for i in range(m):
        f.write("%.17g %.17g %.17g %.17g %.17g\n" % (p[i, 0], p[i, 1], p[i, 2], speed[i], accel[i]))
