#!/usr/bin/env python3
"""tests/formats/gen_xdf.py — the project's own XDF writer: motion-capture fixtures in
tests/formats/xdf/ and the corrupt XDF files of the bad corpus (tests/formats/bad/xdf_*.xdf,
with their lines for bad/EXPECTED printed on stdout).

Written from the XDF specification (chunks [NumLengthBytes][Length][Tag][content], little
endian, varlen counts of 1, 4 or 8 bytes). Run: python3 tests/formats/gen_xdf.py; the fixtures
are committed, so tests do not need Python.

Fixture values: sample k of marker m, axis a holds val(m, a, k) = 10*m + a + k (mm unless the
stream says otherwise); test_xdf_mocap.c recomputes them.
"""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FMT = {'int8': 'b', 'int16': 'h', 'int32': 'i', 'int64': 'q', 'float32': 'f',
       'double64': 'd'}


def varlen(n, width=None):
    if width is None:
        width = 1 if n < 256 else 4 if n < 2**32 else 8
    return bytes([width]) + n.to_bytes(width, 'little')


def chunk(tag, content, width=None):
    body = struct.pack('<H', tag) + content
    return varlen(len(body), width) + body


def file_header():
    return chunk(1, b'<?xml version="1.0"?><info><version>1.0</version></info>')


def stream_header(sid, name, typ, nch, srate, fmt, channels=None):
    desc = '<desc/>'
    if channels:
        parts = []
        for c in channels:
            parts.append('<channel>' + ''.join('<%s>%s</%s>' % (k, v, k) for k, v in c) +
                         '</channel>')
        desc = '<desc><channels>' + ''.join(parts) + '</channels></desc>'
    xml = ('<?xml version="1.0"?><info><name>%s</name><type>%s</type>'
           '<channel_count>%d</channel_count><nominal_srate>%g</nominal_srate>'
           '<channel_format>%s</channel_format><created_at>100</created_at>%s'
           '<uid>fixture-%d</uid></info>' % (name, typ, nch, srate, fmt, desc, sid))
    return chunk(2, struct.pack('<I', sid) + xml.encode())


def samples(sid, fmt, rows, stamps, count_width=None, len_width=None):
    """rows: list of lists of values; stamps: list of float or None (deduced)."""
    out = bytearray(struct.pack('<I', sid))
    out += varlen(len(rows), count_width)
    for r, t in zip(rows, stamps):
        if t is None:
            out += b'\x00'
        else:
            out += b'\x08' + struct.pack('<d', t)
        if fmt == 'string':
            for v in r:
                b = v.encode()
                out += varlen(len(b)) + b
        else:
            out += struct.pack('<%d%s' % (len(r), FMT[fmt]), *r)
    return chunk(3, bytes(out), len_width)


def clock_offset(sid, t, v):
    return chunk(4, struct.pack('<Idd', sid, t, v))


def boundary():
    return chunk(5, bytes(range(16)))


def footer(sid, n):
    return chunk(6, struct.pack('<I', sid) +
                 ('<?xml version="1.0"?><info><sample_count>%d</sample_count></info>' % n)
                 .encode())


def val(m, a, k):
    return 10 * m + a + k


def mocap_channels(names, unit='millimeters', with_conf=True):
    ch = []
    for n in names:
        for a in 'XYZ':
            ch.append([('label', '%s_%s' % (n, a)), ('marker', n), ('type', 'Position' + a),
                       ('unit', unit)])
        if with_conf:
            ch.append([('label', n + '_Conf'), ('marker', n), ('type', 'Confidence')])
    return ch


def main_fixture():
    """mocap.xdf: MoCap stream 1 (3 markers + confidence, float32, 100 Hz, 40 samples, samples
    12 and 13 dropped, marker 1 NaN at sample 20, some stamps omitted), an EEG stream 2
    interleaved, constant clock offset +0.5 s on stream 1, a boundary, footers."""
    names = ['LASI', 'RASI', 'head']
    f = bytearray(b'XDF:') + file_header()
    f += stream_header(1, 'Mocap', 'MoCap', 12, 100, 'float32', mocap_channels(names))
    f += stream_header(2, 'EEG-amp', 'EEG', 2, 200, 'int16')
    rows, st = [], []
    for k in range(40):
        if k in (12, 13):
            continue
        r = []
        for m in range(3):
            xyz = [float(val(m, a, k)) for a in range(3)]
            if m == 1 and k == 20:
                xyz = [float('nan')] * 3
            r += xyz + [1.0]
        rows.append(r)
        st.append(None if k % 5 == 3 else 10.0 + k / 100)
    f += clock_offset(1, 9.0, 0.5)
    f += samples(1, 'float32', rows[:20], st[:20], count_width=4)
    f += samples(2, 'int16', [[k, -k] for k in range(10)], [10.0 + k / 200 for k in range(10)])
    f += boundary()
    f += clock_offset(1, 11.0, 0.5)
    f += samples(1, 'float32', rows[20:], st[20:], count_width=8, len_width=8)
    f += footer(1, len(rows))
    f += footer(2, 10)
    return bytes(f)


def formats_fixture():
    """formats.xdf: one MoCap stream per numeric format (2 markers, labels only, 50 Hz, 5
    samples), named mocap_<format>, plus a string stream."""
    f = bytearray(b'XDF:') + file_header()
    for i, fmt in enumerate(FMT):
        ch = [[('label', '%s.%s' % (n, a.lower()))] for n in ('p', 'q') for a in 'XYZ']
        f += stream_header(i + 1, 'mocap_' + fmt, 'MoCap', 6, 50, fmt, ch)
    f += stream_header(20, 'notes', 'Markers', 1, 0, 'string')
    for i, fmt in enumerate(FMT):
        rows = [[(float if fmt in ('float32', 'double64') else int)(val(m, a, k))
                 for m in range(2) for a in range(3)] for k in range(5)]
        f += samples(i + 1, fmt, rows, [1.0 + k / 50 for k in range(5)])
    f += samples(20, 'string', [['start'], ['stop']], [1.0, 1.1])
    return bytes(f)


def plain_fixture(unit_m=False):
    """plain.xdf: a MoCap stream without channel meta-data (x,y,z triples), double64, values in
    metres (val / 1000), no unit declared; and two MoCap streams (twomocap.xdf)."""
    f = bytearray(b'XDF:') + file_header()
    f += stream_header(1, 'rig', 'MoCap', 6, 60, 'double64')
    rows = [[val(m, a, k) / 1000.0 for m in range(2) for a in range(3)] for k in range(6)]
    f += samples(1, 'double64', rows, [5.0 + k / 60 for k in range(6)])
    return bytes(f)


def two_fixture():
    f = bytearray(b'XDF:') + file_header()
    for sid, name in ((1, 'left'), (2, 'right')):
        f += stream_header(sid, name, 'MoCap', 3, 30, 'float32')
        f += samples(sid, 'float32', [[1.0 * sid, 2.0, 3.0]] * 3, [1.0, None, None])
    return bytes(f)


def bad_files(good):
    """(name, bytes, offset, what) for the corrupt corpus; offsets computed here."""
    out = []
    fh = file_header()
    hdr_off = 4 + len(fh)
    sh = stream_header(1, 'Mocap', 'MoCap', 3, 100, 'float32')
    base = b'XDF:' + fh + sh
    smp_off = len(base)

    def add(name, data, off):
        out.append((name, data, off))

    add('xdf_no_magic.xdf', b'XDG:' + good[4:], 0)
    add('xdf_only_magic.xdf', b'XDF:', 4)
    add('xdf_bad_lenlen.xdf', b'XDF:' + b'\x03' + fh[1:], 4)
    add('xdf_len_past_end.xdf', b'XDF:' + b'\x01\xff' + fh[2:], 4)
    add('xdf_len_short.xdf', b'XDF:' + b'\x01\x01\x01', 4)
    add('xdf_cut_length.xdf', b'XDF:' + b'\x04\x10\x00', 4)
    add('xdf_bad_tag.xdf', b'XDF:' + fh + chunk(9, b'abcd'), hdr_off)
    add('xdf_no_file_header.xdf', b'XDF:' + sh, 4)
    add('xdf_two_file_headers.xdf', b'XDF:' + fh + fh, hdr_off)
    add('xdf_samples_no_header.xdf', b'XDF:' + fh +
        samples(7, 'float32', [[1.0, 2.0, 3.0]], [1.0]), hdr_off)
    add('xdf_dup_header.xdf', base + sh, smp_off)
    add('xdf_no_channel_count.xdf', b'XDF:' + fh + chunk(2, struct.pack('<I', 1) +
        b'<info><name>a</name><channel_format>float32</channel_format></info>'), hdr_off + 8)
    add('xdf_zero_channels.xdf', b'XDF:' + fh + stream_header(1, 'a', 'MoCap', 0, 10, 'float32'),
        hdr_off + 8)
    add('xdf_bad_format.xdf', b'XDF:' + fh + stream_header(1, 'a', 'MoCap', 3, 10, 'float16'),
        hdr_off + 8)
    add('xdf_bad_srate.xdf', b'XDF:' + fh + stream_header(1, 'a', 'MoCap', 3, -5, 'float32'),
        hdr_off + 8)
    # samples chunk: [len 1+1][tag 2][id 4][count varlen]...
    s = samples(1, 'float32', [[1.0, 2.0, 3.0]] * 2, [1.0, 1.01])
    lw = 1 + s[0]
    cnt_off = smp_off + lw + 2 + 4
    add('xdf_too_many_samples.xdf', base + s[:lw + 6] + b'\x01\x09' + s[lw + 8:], cnt_off)
    add('xdf_bad_count_len.xdf', base + s[:lw + 6] + b'\x02' + s[lw + 7:], cnt_off)
    ts_off = cnt_off + 2
    bad_ts = bytearray(s)
    bad_ts[lw + 8] = 4
    add('xdf_bad_stamp_byte.xdf', base + bytes(bad_ts), ts_off)
    nan_ts = bytearray(s)
    nan_ts[lw + 9:lw + 17] = struct.pack('<d', float('inf'))
    add('xdf_inf_stamp.xdf', base + bytes(nan_ts), ts_off + 1)
    extra = samples(1, 'float32', [[1.0, 2.0, 3.0]], [1.0])
    ext = bytearray(extra[:1 + extra[0]])
    body = extra[1 + extra[0]:] + b'\x00\x00'
    ext = varlen(len(body)) + body
    add('xdf_trailing_bytes.xdf', base + ext, smp_off + 2 + 2 + 4 + 2 + 1 + 8 + 12)
    cut = samples(1, 'float32', [[1.0, 2.0, 3.0]] * 2, [1.0, 1.01])
    # the chunk says 2 samples but is cut inside the second: shorten its length by 5 bytes
    body = cut[2:-5]
    add('xdf_cut_sample.xdf', base + varlen(len(body)) + body,
        smp_off + 2 + 2 + 4 + 2 + 21)
    add('xdf_short_offset.xdf', base + chunk(4, struct.pack('<Id', 1, 1.0)), smp_off + 2 + 2 + 4)
    add('xdf_nan_offset.xdf', base + chunk(4, struct.pack('<Idd', 1, float('nan'), 0.0)),
        smp_off + 2 + 2 + 4)
    add('xdf_short_boundary.xdf', base + chunk(5, b'\x01\x02'), smp_off)
    add('xdf_short_streamid.xdf', base + chunk(3, b'\x01\x00'), smp_off)
    add('xdf_dup_footer.xdf', base + footer(1, 0) + footer(1, 0), smp_off + len(footer(1, 0)))
    st = b'XDF:' + fh + stream_header(1, 's', 'Markers', 1, 0, 'string')
    so = len(st)
    sc = samples(1, 'string', [['hello']], [1.0])
    lw2 = 1 + sc[0]
    bad_str = bytearray(sc)
    bad_str[lw2 + 6 + 2 + 9 + 1] = 200  # string length 200 > what is left
    add('xdf_string_past_chunk.xdf', st + bytes(bad_str), so + lw2 + 6 + 2 + 9 + 1 + 1)
    return out


def main():
    xdir = os.path.join(HERE, 'xdf')
    os.makedirs(xdir, exist_ok=True)
    good = main_fixture()
    for name, data in (('mocap.xdf', good), ('formats.xdf', formats_fixture()),
                       ('plain.xdf', plain_fixture()), ('twomocap.xdf', two_fixture())):
        with open(os.path.join(xdir, name), 'wb') as f:
            f.write(data)
    lines = []
    for name, data, off in bad_files(good):
        with open(os.path.join(HERE, 'bad', name), 'wb') as f:
            f.write(data)
        lines.append('%s\t offset %d:' % (name, off))
    sys.stdout.write('\n'.join(lines) + '\n')


if __name__ == '__main__':
    main()
