#!/usr/bin/python3
"""tests/spikes/ref_hampel.py - numpy reference of the Hampel spike stage exactly as
proto/PROTOCOL.md ("Spike removal") defines it: per channel, window = the measured samples j with
|j - i| <= k inside the segment; with at least 3, med = median, MAD = median |x_j - med|; x_i is a
spike when |x_i - med| > max(t * 1.4826 * MAD, min_mm); it becomes med. Windows read the input
as received. hampel(x) -> (out, flags) for x of shape (n_frames, n_channels), NaN = missing.
"""
import numpy as np


def hampel(x, k=3, t=3.0, min_mm=1.0):
    x = np.asarray(x, dtype=float)
    n = len(x)
    out = x.copy()
    flags = np.zeros(x.shape, dtype=bool)
    for i in range(n):
        w = x[max(0, i - k):min(n, i + k + 1)]
        for c in range(x.shape[1]):
            xi = x[i, c]
            if not np.isfinite(xi):
                continue
            v = w[:, c][np.isfinite(w[:, c])]
            if len(v) < 3:
                continue
            med = np.median(v)
            mad = np.median(np.abs(v - med))
            if abs(xi - med) > max(t * 1.4826 * mad, min_mm):
                out[i, c] = med
                flags[i, c] = True
    return out, flags
