#!/usr/bin/python3
"""bench/reference_daemon.py - the Python baseline of the live benchmarks: what mocapd does per
frame, written the way a researcher would with pyzmq + numpy/scipy. PULL ingest JSON (json.loads),
per stream and marker a causal Butterworth low-pass (scipy.signal.sosfilt, one call per marker on
its x,y,z with the carried zi, started at steady state), speed and change of speed by
numpy.gradient over a 3-frame buffer, every round(0.1 fs) frames band RMS from numpy.fft.rfft of
a Hann-windowed, mean-removed 480-sample ring, json.dumps, PUB frame.<s> and bands.<s>.
No settled tier, no spectra. Run with /usr/bin/python3. SIGTERM stops it.

Usage: reference_daemon.py --ingest EP --publish EP
"""
import argparse
import json
import signal
import sys

import numpy as np
import zmq
from scipy import signal as sig

CUTOFF = {'hips': 0.25, 'waist': 0.5, 'upper_spine': 0.5, 'neck': 1.0, 'shoulder': 1.0,
          'elbow': 2.0, 'wrist': 2.0, 'hand': 4.0, 'other': 2.0}


class Stream:
    def __init__(self, msg):
        self.name = msg['stream']
        self.rate = float(msg['rate'])
        self.markers = msg['markers']
        classes = msg.get('classes', {})
        self.sos = []
        for m in self.markers:
            fc = CUTOFF.get(classes.get(m, 'other'), 2.0)
            self.sos.append(sig.butter(2, fc, 'low', output='sos', fs=self.rate))
        self.zi = None
        self.n_win = int(round(4.0 * self.rate))
        self.ring = np.zeros((len(self.markers) * 3, self.n_win))
        self.win = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(self.n_win) / self.n_win)
        self.freqs = np.fft.rfftfreq(self.n_win, 1.0 / self.rate)
        self.bands_every = max(1, int(round(0.1 * self.rate)))
        self.buf = []        # last 3 (seq, t, filtered, raw)
        self.count = 0
        self.n_frame = 0
        self.n_bands = 0

    def push(self, msg, pub):
        pos = np.array([p if p is not None else [np.nan] * 3 for p in msg['pos']], dtype=float)
        if self.zi is None:
            self.zi = [sig.sosfilt_zi(s)[:, None, :] * pos[i][None, :, None]
                       for i, s in enumerate(self.sos)]
        out = np.empty_like(pos)
        for i, s in enumerate(self.sos):
            y, self.zi[i] = sig.sosfilt(s, pos[i][:, None], axis=1, zi=self.zi[i])
            out[i] = y[:, 0]
        self.ring[:, self.count % self.n_win] = pos.ravel()
        self.count += 1
        self.buf.append((msg['seq'], msg.get('t'), out, pos))
        if len(self.buf) > 3:
            self.buf.pop(0)
        if len(self.buf) == 3:
            dt = 1.0 / self.rate
            f = np.stack([b[2] for b in self.buf])
            r = np.stack([b[3] for b in self.buf])
            speed = np.linalg.norm(np.gradient(f, dt, axis=0), axis=2)
            accel = np.gradient(speed, dt, axis=0)
            rspeed = np.linalg.norm(np.gradient(r, dt, axis=0), axis=2)
            raccel = np.gradient(rspeed, dt, axis=0)
            seq, t, fpos, rpos = self.buf[1]
            self.n_frame += 1
            frame = {'v': 1, 'type': 'frame', 'stream': self.name, 'tier': 'live',
                     'n': self.n_frame, 'seq': seq, 't': t,
                     'pos': fpos.tolist(), 'speed': speed[1].tolist(), 'accel': accel[1].tolist(),
                     'filled': [False] * len(self.markers), 'raw': rpos.tolist(),
                     'raw_speed': rspeed[1].tolist(), 'raw_accel': raccel[1].tolist()}
            pub.send_multipart([('frame.' + self.name).encode(), json.dumps(frame).encode()])
        if self.count % self.bands_every == 0 and self.count >= self.n_win:
            k = self.count % self.n_win
            x = np.roll(self.ring, -k, axis=1)
            x = x - x.mean(axis=1, keepdims=True)
            X = np.fft.rfft(x * self.win, axis=1)
            c = np.full(len(self.freqs), 2.0)
            c[0] = 1.0
            if self.n_win % 2 == 0:
                c[-1] = 1.0
            p = c * np.abs(X) ** 2 / (self.n_win * np.sum(self.win ** 2))
            fc = np.repeat([CUTOFF['other']], len(self.markers) * 3)
            r1 = np.sqrt(np.sum(p * ((self.freqs > 0) & (self.freqs <= fc[:, None])), axis=1))
            r2 = np.sqrt(np.sum(p * ((self.freqs > fc[:, None]) & (self.freqs <= 12.0)), axis=1))
            r3 = np.sqrt(np.sum(p * (self.freqs > 12.0), axis=1))
            amp = c * np.abs(X) / np.sum(self.win)
            probe = amp[:, np.argmin(np.abs(self.freqs - 5.0))]
            self.n_bands += 1
            bands = {'v': 1, 'type': 'bands', 'stream': self.name, 'n': self.n_bands,
                     'seq': msg['seq'], 't': msg.get('t'),
                     'region1': r1.reshape(-1, 3).tolist(), 'region2': r2.reshape(-1, 3).tolist(),
                     'region3': r3.reshape(-1, 3).tolist(),
                     'probes': [{'hz': 5.0, 'amp': probe.reshape(-1, 3).tolist()}]}
            pub.send_multipart([('bands.' + self.name).encode(), json.dumps(bands).encode()])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--ingest', required=True)
    ap.add_argument('--publish', required=True)
    a = ap.parse_args()
    ctx = zmq.Context()
    pull = ctx.socket(zmq.PULL)
    pull.bind(a.ingest)
    pub = ctx.socket(zmq.PUB)
    pub.setsockopt(zmq.SNDHWM, 100000)
    pub.bind(a.publish)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    streams = {}
    frames = 0
    while not stop:
        if not pull.poll(200):
            continue
        msg = json.loads(pull.recv())
        kind = msg.get('type')
        if kind == 'stream':
            streams[msg['stream']] = Stream(msg)
        elif kind == 'frame' and msg['stream'] in streams:
            streams[msg['stream']].push(msg, pub)
            frames += 1
        elif kind == 'end':
            streams.pop(msg['stream'], None)
    print('reference_daemon: %d frames' % frames, file=sys.stderr)
    pull.close(0)
    pub.close(0)
    ctx.term()


if __name__ == '__main__':
    main()
