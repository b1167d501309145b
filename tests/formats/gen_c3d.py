#!/usr/bin/python3
"""tests/formats/gen_c3d.py — tiny synthetic C3D files: c3d/{intel,dec,mips}_{int,float}.c3d
(3 points x 4 frames of expected() values, point 1 missing at frame 2, 2 analog words/frame),
c3d/*70000_head.c3d (header + parameters for the >65535-frame conventions; the test appends the
frames) and the malformed C3Ds in bad/. Encoders written from the C3D format description,
independently of the C reader. Run with /usr/bin/python3; the outputs are checked in.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
NP, NF, NA = 3, 4, 2
RATE = 120.0


def expected(m, f):
    """Position of point m at frame f (mm); point 1 is missing at frame 2."""
    if m == 1 and f == 2:
        return None
    return (10.0 * m + f, -2.5 * m + 0.25 * f, 100.0 + 0.5 * f)


class Enc:
    def __init__(self, proc):
        self.proc = proc

    def i16(self, v):
        return struct.pack(">h" if self.proc == 86 else "<h", v)

    def u16(self, v):
        return struct.pack(">H" if self.proc == 86 else "<H", v)

    def f32(self, v):
        if self.proc == 84:
            return struct.pack("<f", v)
        if self.proc == 86:
            return struct.pack(">f", v)
        # DEC VAX F-floating: 16-bit little-endian words, high word first; value
        # 0.1fff.. x 2^(e-128) => bits of IEEE(v*4) with the two words swapped.
        if v == 0:
            return b"\0\0\0\0"
        b = struct.pack("<f", v * 4.0)
        return b[2:4] + b[0:2]


assert Enc(85).f32(1.0) == bytes([0x80, 0x40, 0, 0])  # VAX F 1.0 = word 0x4080


def record(enc, name, gid, body, last):
    """One group (gid < 0) or parameter (gid > 0) record."""
    nb = name.encode()
    nxt = 0 if last else 2 + len(body)
    return struct.pack("bb", len(nb), gid) + nb + enc.i16(nxt) + body


def param(enc, name, gid, ptype, dims, data, last=False):
    body = struct.pack("bB", ptype, len(dims)) + bytes(dims) + data + b"\0"  # no description
    return record(enc, name, gid, body, last)


def group(enc, name, gid):
    return record(enc, name, -gid, b"\0", False)


def build(proc, is_float, labels=("RWRA", "LWRA", "C7"), nframes_hdr=NF, nframes_data=NF,
          trial_end=None, scale=None, pblocks=None, units="mm", rate=RATE, extra=b"",
          na=NA, pad=True, frames_float=None):
    enc = Enc(proc)
    if scale is None:
        scale = -0.1 if is_float else 0.25
    recs = group(enc, "POINT", 1) + group(enc, "TRIAL", 2)
    recs += param(enc, "USED", 1, 2, [], enc.i16(NP))
    recs += param(enc, "SCALE", 1, 4, [], enc.f32(scale))
    recs += param(enc, "RATE", 1, 4, [], enc.f32(rate))
    ll = max(len(s) for s in labels)
    recs += param(enc, "LABELS", 1, -1, [ll, len(labels)],
                  b"".join(s.ljust(ll).encode() for s in labels))
    recs += param(enc, "UNITS", 1, -1, [len(units)], units.encode())
    if trial_end is not None:
        recs += param(enc, "ACTUAL_START_FIELD", 2, 2, [2], enc.u16(1) + enc.u16(0))
        recs += param(enc, "ACTUAL_END_FIELD", 2, 2, [2],
                      enc.u16(trial_end & 0xffff) + enc.u16(trial_end >> 16))
    if frames_float is not None:
        recs += param(enc, "FRAMES", 1, 4, [], enc.f32(frames_float))
    recs += extra
    recs += param(enc, "DATA_START", 1, 2, [], enc.i16(0), last=True)
    nblk = (4 + len(recs) + 511) // 512
    psec = bytes([1, 0x50, pblocks if pblocks is not None else nblk, proc]) + recs
    psec = psec.ljust(nblk * 512, b"\0")
    dstart = 2 + nblk
    hdr = bytes([2, 0x50]) + enc.u16(NP) + enc.u16(na) + enc.u16(1) + enc.u16(nframes_hdr)
    hdr += enc.u16(0) + enc.f32(scale) + enc.u16(dstart) + enc.u16(1) + enc.f32(rate)
    hdr = hdr.ljust(512, b"\0")
    data = b""
    for f in range(nframes_data):
        for m in range(NP):
            p = expected(m, f)
            if is_float:
                if p is None:
                    data += enc.f32(0) * 3 + enc.f32(-1.0)
                else:
                    data += b"".join(enc.f32(v) for v in p) + enc.f32(2.0)
            else:
                if p is None:
                    data += enc.i16(0) * 3 + enc.i16(-1)
                else:
                    data += b"".join(enc.i16(round(v / scale)) for v in p) + enc.i16(0x0102)
        for a in range(na):  # analog: garbage-like values that must be skipped
            data += enc.f32(12345.0 + a) if is_float else enc.i16(-32000 + a)
    if pad:
        data = data.ljust((len(data) + 511) // 512 * 512, b"\0")
    return hdr + psec + data


def main():
    os.makedirs(os.path.join(HERE, "c3d"), exist_ok=True)
    for proc, pname in ((84, "intel"), (85, "dec"), (86, "mips")):
        for is_float in (False, True):
            fn = "%s_%s.c3d" % (pname, "float" if is_float else "int")
            open(os.path.join(HERE, "c3d", fn), "wb").write(build(proc, is_float))
    # > 65535 frames: header saturated, count from TRIAL:ACTUAL_END_FIELD. The data holds
    # only NF frames, so this one must fail with "promises 70000 frames" (never read past EOF).
    open(os.path.join(HERE, "bad", "c3d_trial_70000_frames.c3d"), "wb").write(
        build(84, True, nframes_hdr=65535, trial_end=70000))
    # Heads (header + parameters, no data) for the >65535-frame conventions; test_c3d.c
    # appends 70000 frames of 3 int16 points (8 bytes each) at run time.
    open(os.path.join(HERE, "c3d", "trial70000_head.c3d"), "wb").write(
        build(84, False, nframes_hdr=65535, trial_end=70000, nframes_data=0, na=0, pad=False))
    open(os.path.join(HERE, "c3d", "frames70000_head.c3d"), "wb").write(
        build(84, False, nframes_hdr=65535, frames_float=70000.0, nframes_data=0, na=0,
              pad=False))
    bad = os.path.join(HERE, "bad")
    good = build(84, True)
    open(os.path.join(bad, "c3d_truncated_data.c3d"), "wb").write(build(84, True, nframes_data=2, pad=False))
    open(os.path.join(bad, "c3d_param_blocks_past_eof.c3d"), "wb").write(build(84, True, pblocks=9))
    open(os.path.join(bad, "c3d_bad_processor.c3d"), "wb").write(good[:515] + bytes([99]) + good[516:])
    open(os.path.join(bad, "c3d_short.c3d"), "wb").write(good[:100])
    # a parameter whose dimensions promise 255 x 255 label bytes inside a small record
    e = Enc(84)
    huge = param(e, "LABELS2", 1, -1, [255, 255], b"X" * 8)
    open(os.path.join(bad, "c3d_param_data_overrun.c3d"), "wb").write(build(84, True, extra=huge))
    # next-record offset pointing far past the parameter section
    rec = struct.pack("bb", 3, 1) + b"BAD" + e.i16(30000) + struct.pack("bB", 2, 0) + e.i16(1)
    open(os.path.join(bad, "c3d_record_past_section.c3d"), "wb").write(build(84, True, extra=rec))
    open(os.path.join(bad, "c3d_zero_rate.c3d"), "wb").write(build(84, True, rate=0.0))
    open(os.path.join(bad, "c3d_bad_units.c3d"), "wb").write(build(84, True, units="in"))
    d = bytearray(good)
    d[16:18] = e.u16(300)  # data start block far past EOF
    open(os.path.join(bad, "c3d_data_start_past_eof.c3d"), "wb").write(bytes(d))
    open(os.path.join(bad, "c3d_duplicate_label.c3d"), "wb").write(
        build(84, True, labels=("RWRA", "C7", "RWRA")))
    d = bytearray(good)
    d[2:4] = e.u16(0)
    open(os.path.join(bad, "c3d_no_points.c3d"), "wb").write(bytes(d))
    # signed bytes with no positive twin: name length -128 (byte 516) and group id -128
    # (byte 517) of the first record; each was a stack / heap buffer overflow once
    d = bytearray(good)
    d[516] = 0x80
    open(os.path.join(bad, "c3d_name_len_minus128.c3d"), "wb").write(bytes(d))
    d = bytearray(good)
    d[517] = 0x80
    open(os.path.join(bad, "c3d_group_id_minus128.c3d"), "wb").write(bytes(d))
    # POINT:LABELS2 with dimensions [4, 3, 0]: no data bytes although dim[0] x dim[1] = 12;
    # must load (the third point named M003), reading nothing past the record
    z = param(e, "LABELS2", 1, -1, [4, 3, 0], b"")
    open(os.path.join(bad, "c3d_labels_zero_dim.c3d"), "wb").write(
        build(84, True, labels=("RWRA", "LWRA"), extra=z))


if __name__ == "__main__":
    main()
