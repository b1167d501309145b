#!/usr/bin/python3
"""bench/hub/run_hub.py - what mocap-hub adds (issue 19), measured in one run with both paths side
by side: bench_feeder -> mocapd -> { bench_sub direct on mocapd's publish endpoint,
                                     bench_sub through mocap-hub }
on loopback TCP. The two subscribers get the same messages of the same run at the same moment, so
the machine's load (shared, 2 cores) weighs on both alike. Modes:
  latency     one stream of 58 markers paced at 120 Hz (the session), both subscribers to every
              topic but spectra: per live frame, hub receive time - direct receive time (both
              CLOCK_MONOTONIC, bench_sub --recv-out): p50/p99 of that difference = the hub's
              added latency (target p99 <= 100 us); plus each path's feeder->subscriber p50/p99.
              With --proxy (bench/hub/bare_proxy: libzmq's zmq_proxy with the hub's socket
              options and nothing else) a third subscriber goes through it, side by side: what
              libzmq's proxy itself adds on this machine, the floor under the hub's figure
  throughput  20 streams x 58 markers at full speed (primed with 480 untimed frames each, as
              bench/daemon's throughput), both subscribers: marker-frames/s each received, the
              ratio hub / direct per repetition and its median (target >= 0.8), messages missed
Prints a table with the target and met/MISSED per line. Exit status 0 (benchmarks do not fail).
"""
import argparse
import array
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import zmq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from benchutil import MARKERS, PRIME, SUB_TOPICS, free_port  # noqa: E402,F401


TRANSPORT = {'kind': 'tcp', 'dir': None}


def ep(port):
    if TRANSPORT['kind'] == 'ipc':
        return 'ipc://%s/%d' % (TRANSPORT['dir'], port)
    return 'tcp://127.0.0.1:%d' % port


def call(endpoint, req, timeout=3000):
    s = zmq.Context.instance().socket(zmq.REQ)
    s.setsockopt(zmq.LINGER, 0)
    s.connect(endpoint)
    try:
        s.send_string(json.dumps(req))
        return json.loads(s.recv_string()) if s.poll(timeout) else None
    finally:
        s.close()


def wait_for(cond, timeout, what):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if cond():
            return
        time.sleep(0.05)
    raise RuntimeError('timed out waiting for ' + what)


def pct(v, q):
    v = sorted(v)
    if not v:
        return float('nan')
    k = max(0, min(len(v) - 1, int(-(-q * len(v) // 1)) - 1))
    return v[k]


class Rig:
    """mocapd and mocap-hub on free loopback ports, stopped by stop()."""

    def __init__(self, a, log, proxy=False):
        self.ing, self.pub, self.ctl = ep(free_port()), ep(free_port()), ep(free_port())
        self.proxy = self.ppub = None
        self.hpub, self.hctl = ep(free_port()), ep(free_port())
        self.d = subprocess.Popen([a.mocapd, '--ingest', self.ing, '--publish', self.pub, '--control',
                                   self.ctl], stderr=log)
        wait_for(lambda: (call(self.ctl, {'cmd': 'status'}, 300) or {}).get('ok'), 20, 'mocapd')
        self.h = subprocess.Popen([a.hub, '--daemon', 'd=%s,%s' % (self.pub, self.ctl), '--publish',
                                   self.hpub, '--control', self.hctl], stderr=log)
        wait_for(lambda: (call(self.hctl, {'cmd': 'status'}, 300) or {}).get('daemons_up') == 1, 20,
                 'mocap-hub')
        if proxy:
            self.ppub = ep(free_port())
            self.proxy = subprocess.Popen([a.proxy, self.pub, self.ppub], stderr=log)

    def cpu_s(self, p):
        with open('/proc/%d/stat' % p.pid) as f:
            fields = f.read().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')

    def stop(self):
        for p in ([self.proxy] if self.proxy else []) + [self.h, self.d]:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def run_once(a, log, streams, frames, pace, prime, timeout, proxy=False):
    tmp = tempfile.mkdtemp(prefix='mocap-bench-hub-')
    st = os.path.join(tmp, 'stamps')
    with open(st, 'wb') as f:
        f.truncate(streams * frames * 8)
    rig = Rig(a, log, proxy)
    try:
        subs = {}
        paths = [('direct', rig.pub), ('hub', rig.hpub)] + ([('proxy', rig.ppub)] if proxy else [])
        for name, endpoint in paths:
            cmd = [a.sub, '--endpoint', endpoint, '--expect',
                   str(streams * (frames - 2 + (prime if prime > 2 else 0))), '--prime', str(prime),
                   '--streams', str(streams), '--frames', str(frames), '--timeout', str(timeout),
                   '--idle', '10', '--stamps', st, '--recv-out', os.path.join(tmp, name + '.recv')]
            for t in SUB_TOPICS:
                cmd += ['--topic', t]
            subs[name] = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for p in subs.values():
            p.stderr.readline()  # "ready"
        feed = subprocess.Popen([a.feeder, '--endpoint', rig.ing, '--streams', str(streams), '--markers',
                                 str(MARKERS), '--frames', str(frames), '--pace', str(pace),
                                 '--warmup', '1.5', '--prime', str(prime), '--stamps', st],
                                stdout=subprocess.PIPE, text=True)
        if prime > 2:
            for name, p in subs.items():
                line = p.stderr.readline()
                if 'primed' not in line:
                    raise RuntimeError('%s: priming did not complete (%r)' % (name, line))
            feed.send_signal(signal.SIGUSR1)
        hub_cpu0 = rig.cpu_s(rig.h)
        feed.communicate()
        res = {name: json.loads(p.communicate()[0]) for name, p in subs.items()}
        res['hub_cpu_s'] = rig.cpu_s(rig.h) - hub_cpu0
        recv = {}
        for name in subs:
            r = array.array('d')
            with open(os.path.join(tmp, name + '.recv'), 'rb') as f:
                r.frombytes(f.read())
            recv[name] = r
        res['added_us'] = [1e6 * (h - d) for h, d in zip(recv['hub'], recv['direct']) if h > 0 and d > 0]
        if proxy:
            res['proxy_added_us'] = [1e6 * (p - d) for p, d in zip(recv['proxy'], recv['direct'])
                                     if p > 0 and d > 0]
            res['hub_minus_proxy_us'] = [1e6 * (h - p) for h, p, d in
                                         zip(recv['hub'], recv['proxy'], recv['direct'])
                                         if h > 0 and p > 0 and d > 0]
    finally:
        rig.stop()
        for f in os.listdir(tmp):
            os.unlink(os.path.join(tmp, f))
        os.rmdir(tmp)
    for name in [n for n, _ in paths]:
        r = res[name]
        el = r['t_last_frame'] - r['t_first_frame']
        r['mfps'] = (r['frame'] - streams * max(0, prime - 2)) * MARKERS / el if el > 0 else float('nan')
        r['complete'] = r['frame'] == streams * (frames - 2 + (prime if prime > 2 else 0)) and r['missed'] == 0
    return res


def mark(ok):
    return 'met' if ok else 'MISSED'


def latency(a, log):
    frames = int(a.seconds * 120)
    res = run_once(a, log, 1, frames, 120.0, 0, a.seconds + 60, proxy=bool(a.proxy))
    add = res['added_us']
    print('session load: 1 stream x 58 markers at 120 Hz, %d frames (%.0f s); both subscribers to '
          'frame. settled. bands. event. stream. stats' % (frames, a.seconds))
    print('%-52s %10s %10s %10s' % ('measure (us)', 'p50', 'p99', 'target'))
    for name in ('direct', 'hub', 'proxy') if a.proxy else ('direct', 'hub'):
        r = res[name]
        print('%-52s %10.0f %10.0f' % ('feeder send -> %s subscriber receive' % name, r['lat_p50_us'],
                                       r['lat_p99_us']))
    p50, p99 = pct(add, 0.5), pct(add, 0.99)
    print('%-52s %10.0f %10.0f %10s %s' % ('added by the hub, per frame (hub - direct recv)', p50, p99,
                                           'p99<=100', mark(p99 <= 100)))
    print('%-52s %10.0f' % ('added by the hub, worst frame', max(add) if add else float('nan')))
    if a.proxy:
        pa = res['proxy_added_us']
        print('%-52s %10.0f %10.0f %10s' % ('added by bare zmq_proxy, per frame (proxy - direct)',
                                            pct(pa, 0.5), pct(pa, 0.99), '(floor)'))
        both = res['hub_minus_proxy_us']
        print('%-52s %10.0f %10.0f' % ('hub - bare zmq_proxy, per frame', pct(both, 0.5),
                                       pct(both, 0.99)))
    print('frames compared %d of %d; missed: direct %d, hub %d; hub CPU %.2f s over the run'
          % (len(add), frames - 2, res['direct']['missed'], res['hub']['missed'], res['hub_cpu_s']))
    if a.proxy:
        print('bare zmq_proxy: frames compared %d of %d, missed %d'
              % (len(res['proxy_added_us']), frames - 2, res['proxy']['missed']))


def throughput(a, log):
    reps = a.repeat or 3
    streams, frames = 20, 1200
    ratios, rows = [], []
    for r in range(reps):
        res = run_once(a, log, streams, frames, 0.0, PRIME, 300)
        d, h = res['direct'], res['hub']
        ratios.append(h['mfps'] / d['mfps'])
        rows.append(res)
        print('  rep %d: direct %10.0f marker-frames/s (complete %s), hub %10.0f (complete %s), ratio %.3f,'
              ' hub CPU %.2f s' % (r + 1, d['mfps'], d['complete'], h['mfps'], h['complete'], ratios[-1],
                                   res['hub_cpu_s']), flush=True)
    rm = statistics.median(ratios)
    print()
    print('20 streams x 58 markers at full speed, %d timed frames per stream, %d repetitions' % (frames, reps))
    print('%-44s %14s %10s %s' % ('measure', 'value', 'target', ''))
    print('%-44s %14.0f' % ('direct: marker-frames/s (median)', statistics.median(x['direct']['mfps'] for x in rows)))
    print('%-44s %14.0f' % ('through the hub: marker-frames/s (median)', statistics.median(x['hub']['mfps'] for x in rows)))
    print('%-44s %14.3f %10s %s' % ('hub / direct (median of per-run ratios)', rm, '>= 0.8', mark(rm >= 0.8)))
    lost = sum(0 if x['hub']['complete'] and x['direct']['complete'] else 1 for x in rows)
    print('%-44s %14s %10s %s' % ('runs with a message missed (either path)', str(lost), '0', mark(lost == 0)))


def main():
    ap = argparse.ArgumentParser()
    for k in ('mocapd', 'hub', 'feeder', 'sub'):
        ap.add_argument('--' + k, required=True)
    ap.add_argument('--proxy', default=None,
                    help='latency: bench/hub/bare_proxy, run beside the hub (libzmq\'s floor)')
    ap.add_argument('--repeat', type=int, default=0)
    ap.add_argument('--seconds', type=float, default=30.0, help='latency: session length')
    ap.add_argument('--transport', choices=['tcp', 'ipc'], default='tcp',
                    help='between feeder, mocapd, hub and subscribers (default tcp loopback)')
    ap.add_argument('mode', choices=['latency', 'throughput'])
    a = ap.parse_args()
    TRANSPORT['kind'] = a.transport
    if a.transport == 'ipc':
        TRANSPORT['dir'] = tempfile.mkdtemp(prefix='mocap-bench-hub-ipc-')
    log = open(os.devnull, 'w') if not os.environ.get('BENCH_VERBOSE') else None
    print('load average at start: %.1f %.1f %.1f on %d CPUs (a shared machine: tails are scheduling)'
          % (*os.getloadavg(), os.cpu_count()), flush=True)
    try:
        {'latency': latency, 'throughput': throughput}[a.mode](a, log)
    finally:
        if TRANSPORT['dir']:
            import shutil
            shutil.rmtree(TRANSPORT['dir'], ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
