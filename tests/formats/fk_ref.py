#!/usr/bin/python3
"""tests/formats/fk_ref.py — independent reference positions for the files in $MOCAP_SHARED/data:
a separate minimal HTR/BVH parser with forward kinematics on scipy Rotation (intrinsic Euler =
order string read left to right as a matrix product), TRC and C3D (Intel) parsed with plain
Python/struct. Writes ref/<kind>_<file>.txt: "frames rate markers", then "frame marker x y z"
(mm) for the first, middle and last frame. Run with /usr/bin/python3 (scipy 1.10, numpy 1.24).
"""
import math
import os
import struct
import sys

import numpy as np
from scipy.spatial.transform import Rotation

HERE = os.path.dirname(os.path.abspath(__file__))
UNITS = {"mm": 1.0, "cm": 10.0, "m": 1000.0}


def rot(order, angles_by_axis, degrees):
    """R = R_{order[0]} R_{order[1]} R_{order[2]} (scipy: upper case = intrinsic)."""
    a = [angles_by_axis["XYZ".index(c)] for c in order.upper()]
    return Rotation.from_euler(order.upper(), a, degrees=degrees).as_matrix()


def htr_positions(path):
    lines = open(path, "rb").read().decode("latin-1").splitlines()
    sec, hdr, hier, base, rows = None, {}, [], {}, {}
    for raw in lines:
        l = raw.split("#", 1)[0].strip()
        if not l:
            continue
        if l.startswith("["):
            sec = l[1:l.index("]")]
            if sec.lower() == "endoffile":
                break
            if sec.lower() not in ("header", "segmentnames&hierarchy", "baseposition"):
                rows[sec] = []
            continue
        f = l.split()
        s = sec.lower()
        if s == "header":
            hdr[f[0].lower()] = f[1]
        elif s == "segmentnames&hierarchy":
            hier.append((f[0], f[1]))
        elif s == "baseposition":
            base[f[0]] = [float(x) for x in f[1:7]]
        else:
            rows[sec].append([float(x) for x in f[1:7]])
    nf = int(hdr["numframes"])
    rate = float(hdr["dataframerate"])
    order = hdr.get("eulerrotationorder", "ZYX")
    deg = hdr.get("rotationunits", "Degrees").lower() == "degrees"
    sc = UNITS[hdr.get("calibrationunits", "mm").lower()]
    names = [h[0] for h in hier]
    parent = {h[0]: h[1] for h in hier}
    out = np.zeros((nf, len(names), 3))
    for fr in range(nf):
        g = {}

        def glob(n):
            if n in g:
                return g[n]
            b, v = base[n], rows[n][fr]
            m = np.eye(4)
            m[:3, :3] = rot(order, b[3:6], deg) @ rot(order, v[3:6], deg)
            m[:3, 3] = [(b[i] + v[i]) * sc for i in range(3)]
            p = parent[n]
            g[n] = m if p.upper() == "GLOBAL" else glob(p) @ m
            return g[n]

        for i, n in enumerate(names):
            out[fr, i] = glob(n)[:3, 3]
    return names, [parent[n] for n in names], rate, out


def bvh_positions(path):
    toks = open(path, "rb").read().decode("latin-1").split()
    i = 0
    names, parents, offsets, chans = [], [], [], []
    stack = []
    last = -1
    while True:
        t = toks[i]
        if t in ("ROOT", "JOINT"):
            names.append(toks[i + 1])
            parents.append(stack[-1] if stack else -1)
            offsets.append(None)
            chans.append([])
            last = len(names) - 1
            i += 2
        elif t == "End":
            names.append(names[stack[-1]] + "_End")
            parents.append(stack[-1])
            offsets.append(None)
            chans.append([])
            last = len(names) - 1
            i += 2
        elif t == "{":
            stack.append(last)
            i += 1
        elif t == "}":
            stack.pop()
            i += 1
        elif t == "OFFSET":
            offsets[stack[-1]] = [float(x) for x in toks[i + 1:i + 4]]
            i += 4
        elif t == "CHANNELS":
            n = int(toks[i + 1])
            chans[stack[-1]] = toks[i + 2:i + 2 + n]
            i += 2 + n
        elif t == "MOTION":
            i += 1
            break
        else:
            i += 1
    assert toks[i] == "Frames:"
    nf = int(toks[i + 1])
    assert toks[i + 2] == "Frame" and toks[i + 3] == "Time:"
    ft = float(toks[i + 4])
    vals = np.array([float(x) for x in toks[i + 5:]])
    nch = sum(len(c) for c in chans)
    assert len(vals) == nf * nch, (len(vals), nf, nch)
    vals = vals.reshape(nf, nch)
    out = np.zeros((nf, len(names), 3))
    for fr in range(nf):
        k = 0
        g = []
        for j in range(len(names)):
            m = np.eye(4)
            t = np.array(offsets[j])
            r = np.eye(3)
            for c in chans[j]:
                v = vals[fr, k]
                k += 1
                if c.endswith("position"):
                    t["XYZ".index(c[0])] += v
                else:
                    r = r @ Rotation.from_euler(c[0], v, degrees=True).as_matrix()
            m[:3, :3] = r
            m[:3, 3] = t
            g.append(m if parents[j] < 0 else g[parents[j]] @ m)
            out[fr, j] = g[j][:3, 3]
    return names, parents, 1.0 / ft, out


def trc_positions(path):
    """TRC: positions as written (tab-separated), scaled by Units; empty = NaN."""
    lines = open(path, "rb").read().decode("latin-1").splitlines()
    keys = [k.strip() for k in lines[1].split("\t")]
    vals = [v.strip() for v in lines[2].split("\t")]
    hdr = dict(zip(keys, vals))
    nm, nf = int(hdr["NumMarkers"]), int(hdr["NumFrames"])
    sc = UNITS[hdr["Units"].lower()]
    rows = [l.split("\t") for l in lines[5:] if l.strip()]
    out = np.full((nf, nm, 3), np.nan)
    for fr in range(nf):
        cells = rows[fr][2:2 + 3 * nm]
        for m in range(nm):
            xyz = cells[3 * m:3 * m + 3]
            if len(xyz) == 3 and all(c.strip() for c in xyz):
                out[fr, m] = [float(c) * sc for c in xyz]
    return float(hdr["DataRate"]), out


def c3d_positions(path):
    """C3D (Intel files only, as in the shared data): header + parameter walk with struct."""
    d = open(path, "rb").read()
    ps = (d[0] - 1) * 512
    assert d[ps + 3] == 84, "only Intel files in the shared data"
    npts, nan_w, first, last = struct.unpack_from("<HHHH", d, 2)
    scale, = struct.unpack_from("<f", d, 12)
    dstart, = struct.unpack_from("<H", d, 16)
    rate, = struct.unpack_from("<f", d, 20)
    groups, params = {}, {}
    pos = ps + 4
    while True:
        nlen, gid = struct.unpack_from("<bb", d, pos)
        if nlen == 0:
            break
        name = d[pos + 2:pos + 2 + abs(nlen)].decode("latin-1").upper()
        op = pos + 2 + abs(nlen)
        nxt, = struct.unpack_from("<h", d, op)
        if gid < 0:
            groups[-gid] = name
        else:
            t, nd = struct.unpack_from("<bB", d, op + 2)
            dims = list(d[op + 4:op + 4 + nd])
            params[(gid, name)] = (t, dims, op + 4 + nd)
        if nxt == 0:
            break
        pos = op + nxt

    def get(g, n):
        for (gid, name), v in params.items():
            if name == n and groups.get(gid) == g:
                return v
        return None

    v = get("POINT", "SCALE")
    if v:
        scale, = struct.unpack_from("<f", d, v[2])
    v = get("POINT", "RATE")
    if v:
        rate, = struct.unpack_from("<f", d, v[2])
    nf = last - first + 1
    isf = scale < 0
    out = np.full((nf, npts, 3), np.nan)
    fb = (4 * npts + nan_w) * (4 if isf else 2)
    for f in range(nf):
        o = (dstart - 1) * 512 + f * fb
        for m in range(npts):
            if isf:
                x, y, z, r = struct.unpack_from("<ffff", d, o + 16 * m)
                k = 1.0
            else:
                x, y, z, r = struct.unpack_from("<hhhh", d, o + 8 * m)
                k = abs(scale)
            if r >= 0:
                out[f, m] = [x * k, y * k, z * k]
    return rate, out


def write_ref(name, rate, pos):
    nf, nm = pos.shape[0], pos.shape[1]
    with open(os.path.join(HERE, "ref", name + ".txt"), "w") as f:
        f.write("# frames rate markers (reference positions by fk_ref.py)\n")
        f.write("%d %.17g %d\n" % (nf, rate, nm))
        for fr in sorted({0, nf // 2, nf - 1}):
            for m in range(nm):
                f.write("%d %d %.17g %.17g %.17g\n" % (fr, m, *pos[fr, m]))


def main():
    shared = os.environ.get("MOCAP_SHARED", os.path.join(HERE, "..", "..", "..", "shared"))
    data = os.path.join(shared, "data")
    os.makedirs(os.path.join(HERE, "ref"), exist_ok=True)
    for fn in sorted(os.listdir(os.path.join(data, "htr"))):
        names, parents, rate, pos = htr_positions(os.path.join(data, "htr", fn))
        write_ref("htr_" + fn, rate, pos)
        # bone-length spread over frames (for the test's stated tolerance)
        idx = {n: i for i, n in enumerate(names)}
        spread = 0.0
        for i, p in enumerate(parents):
            if p.upper() != "GLOBAL":
                d = np.linalg.norm(pos[:, i] - pos[:, idx[p]], axis=1)
                spread = max(spread, d.max() - d.min())
        print("htr", fn, len(names), pos.shape[0], rate, "bone length spread %.3g mm" % spread)
    for fn in sorted(os.listdir(os.path.join(data, "bvh"))):
        names, parents, rate, pos = bvh_positions(os.path.join(data, "bvh", fn))
        write_ref("bvh_" + fn, rate, pos)
        print("bvh", fn, len(names), pos.shape[0], rate)
    for fn in sorted(os.listdir(os.path.join(data, "trc"))):
        rate, pos = trc_positions(os.path.join(data, "trc", fn))
        write_ref("trc_" + fn, rate, pos)
        print("trc", fn, pos.shape[1], pos.shape[0], rate)
    for fn in sorted(os.listdir(os.path.join(data, "c3d"))):
        rate, pos = c3d_positions(os.path.join(data, "c3d", fn))
        write_ref("c3d_" + fn, rate, pos)
        print("c3d", fn, pos.shape[1], pos.shape[0], rate, "missing",
              int(np.isnan(pos[:, :, 0]).sum()))


if __name__ == "__main__":
    sys.exit(main())
