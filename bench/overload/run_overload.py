#!/usr/bin/python3
"""bench/overload/run_overload.py - issue 17 point 4: mocapd under hostile load, on loopback TCP.
Modes:
  stuck    20 streams x 58 markers fed at full speed (bench_feeder, blocking PUSH) with one normal
           subscriber (bench_sub: every topic but spectra, unlimited queue), twice with the same
           binary: alone, then beside 10 subscribers that never read (one helper process, 10 SUB
           sockets: the same topics, a receive queue of 1 message, 4 KiB socket buffer). Per run:
           ingest (every frame taken, nothing rejected: control `streams`), the normal
           subscriber (every live frame, no gap in any topic's n counter = seq continuity per
           stream), the stuck ones in the last stats message (subscribers: stalled, missed_max
           per peer), mocapd peak RSS (VmHWM) against the bound
           base + 10 x publish_hwm x (largest message + 64 B).
  hostile  one normal stream (58 markers, paced at 120 Hz; frame send -> live frame receive
           wall latency) next to a feeder that opens max_streams 1024-marker streams (the
           daemon takes max_streams - 1 beside the normal one, at the highest rate
           limits.max_marker_rate lets them have) and sends them frames padded to
           limits.max_message_bytes as fast as the daemon takes them. The normal stream runs
           15 s alone, then beside the hostile feeder (its set-up, until the daemon has taken
           a frame of every hostile stream, and the 15 s after it, reported apart; then 15 s
           measured), then
           15 s alone again: latency p99 per phase (loaded / alone) and mocapd peak RSS against
           the bound
           base + markers x (per-marker engine memory, measured with one 1024-marker stream)
           x 1.25 + the hostile connection's ingest queue (1000 x max_message_bytes) + the
           worker queues (2 x 4096 frames of max_markers) + the big frames queued unparsed
           to the 2 workers (2 x 64 MiB, daemon/server_raw.h) + 64 MB.
           --hostile-idle runs the hostile feeder under SCHED_IDLE: it then takes only CPU time
           nothing else wants, as a peer on another machine would; on this 2-core box its
           Python loop building 1 MiB strings otherwise takes one of the two cores.
           --normal c feeds and receives the normal stream with bench_feeder (paced) and
           bench_sub (per-frame stamps) instead of two threads of this Python process, so that
           no interpreter lock is in the path measured.
           --hostile-mbs M paces the hostile feeder at M MB/s (118: a 1 Gb/s link's payload
           rate, the most a peer elsewhere on a gigabit lab network can send); 0, the default:
           as fast as the daemon takes them (loopback).
           Beside the wall latency, mocapd's own ingest -> publish p99 of the normal stream (its
           stats messages, one per second) is reported per phase: the part of the latency spent
           between the daemon's I/O thread taking a frame and handing its live frame to ZeroMQ.
Prints a table with the target and met/MISSED per line; exit status 0 (benchmarks do not fail).
"""
import argparse
import array
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

import zmq

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from benchutil import MARKERS, SUB_TOPICS, free_port, ep  # noqa: E402,F401


class Daemon:
    def __init__(self, mocapd, config, log):
        self.ing, self.pub, self.ctl = free_port(), free_port(), free_port()
        self.dir = tempfile.mkdtemp(prefix='mocapd-overload-')
        cfgp = os.path.join(self.dir, 'config.json')
        with open(cfgp, 'w') as f:
            json.dump(config, f)
        self.p = subprocess.Popen([mocapd, '--config', cfgp, '--ingest', ep(self.ing),
                                   '--publish', ep(self.pub), '--control', ep(self.ctl)],
                                  stderr=log, stdout=log)
        self.ctx = zmq.Context()
        self.call({'cmd': 'status'})  # ready

    def call(self, req, timeout=10000):
        s = self.ctx.socket(zmq.REQ)
        s.setsockopt(zmq.LINGER, 0)
        s.connect(ep(self.ctl))
        s.send_json(req)
        if not s.poll(timeout):
            s.close()
            raise RuntimeError('control: no reply to %r' % req)
        r = s.recv_json()
        s.close()
        return r

    def status_kb(self, key):
        with open('/proc/%d/status' % self.p.pid) as f:
            for line in f:
                if line.startswith(key + ':'):
                    return int(line.split()[1])
        return -1

    def stop(self):
        self.p.terminate()
        try:
            self.p.wait(10)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
        self.ctx.destroy(linger=0)
        for f in os.listdir(self.dir):
            os.unlink(os.path.join(self.dir, f))
        os.rmdir(self.dir)


STUCK_HELPER = r'''
import sys, zmq
ctx = zmq.Context()
socks = []
for i in range(int(sys.argv[2])):
    s = ctx.socket(zmq.SUB)
    s.setsockopt(zmq.RCVHWM, 1)
    s.setsockopt(zmq.RCVBUF, 4096)
    s.connect(sys.argv[1])
    for t in sys.argv[3:]:
        s.setsockopt_string(zmq.SUBSCRIBE, t)
    socks.append(s)
print("connected", flush=True)
sys.stdin.readline()  # never reads the sockets; leaves when told
'''


def wait_connected(d, n, limit=30):
    """Read stats until the daemon counts n publish-socket connections (bench_sub excluded)."""
    s = d.ctx.socket(zmq.SUB)
    s.connect(ep(d.pub))
    s.setsockopt(zmq.SUBSCRIBE, b'stats')
    t0 = time.monotonic()
    try:
        while time.monotonic() - t0 < limit:
            if s.poll(500):
                m = json.loads(s.recv_multipart()[1])
                if m.get('subscribers', {}).get('connected', 0) >= n + 1:
                    return True
        return False
    finally:
        s.close()


def run_stuck(a, n_stuck, log):
    # publish_hwm 10000 (the default is 100000): the bound below is stated for this value
    cfg = {'idle_timeout_s': 600, 'limits': {'publish_hwm': 10000}}
    d = Daemon(a.mocapd, cfg, log)
    hwm = d.call({'cmd': 'config'})['config']['limits']['publish_hwm']
    tmp = tempfile.mkdtemp(prefix='overload-stuck-')
    stats = os.path.join(tmp, 'stats.ndjson')
    helper = None
    try:
        base_kb = d.status_kb('VmRSS')
        if n_stuck:
            helper = subprocess.Popen([sys.executable, '-c', STUCK_HELPER, ep(d.pub), str(n_stuck)]
                                      + SUB_TOPICS, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      text=True)
            helper.stdout.readline()
        sub_cmd = [a.sub, '--endpoint', ep(d.pub), '--expect', str(a.streams * (a.frames - 2)),
                   '--streams', str(a.streams), '--frames', str(a.frames), '--timeout', '600',
                   '--idle', '20', '--stats-out', stats]
        for t in SUB_TOPICS:
            sub_cmd += ['--topic', t]
        sub = subprocess.Popen(sub_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        sub.stderr.readline()  # "ready"
        if not wait_connected(d, n_stuck + 1):
            raise RuntimeError('the subscribers did not all connect')
        feed = subprocess.Popen([a.feeder, '--endpoint', ep(d.ing), '--streams', str(a.streams),
                                 '--markers', str(MARKERS), '--frames', str(a.frames),
                                 '--pace', '0', '--warmup', '1.5'], stdout=subprocess.PIPE,
                                text=True)
        peak_rss = 0
        while feed.poll() is None:
            time.sleep(0.25)
            peak_rss = max(peak_rss, d.status_kb('VmRSS'))
        t_fed = time.monotonic()
        fout = json.loads(feed.communicate()[0])
        out, _ = sub.communicate()
        res = json.loads(out)
        sts = d.call({'cmd': 'streams'})['streams']
        res['frames_in'] = sum(s['frames_in'] for s in sts)
        res['rejected'] = sum(s['rejected'] for s in sts)
        res['hwm_kb'] = d.status_kb('VmHWM')
        res['base_kb'] = base_kb
        res['peak_rss_kb'] = peak_rss
        res['publish_hwm'] = hwm
        res['feeder'] = fout
        res['feed_s'] = t_fed
        with open(stats) as f:
            res['stats_n'] = sum(1 for ln in f if ln.strip())
        # the stuck peers' counts now, after the last frames (a fresh stats message)
        w = d.ctx.socket(zmq.SUB)
        w.connect(ep(d.pub))
        w.setsockopt(zmq.SUBSCRIBE, b'stats')
        res['subscribers'] = (json.loads(w.recv_multipart()[1]).get('subscribers')
                              if w.poll(5000) else None)
        w.close()
    finally:
        if helper:
            helper.stdin.close()
            helper.wait(10)
        d.stop()
        for f in os.listdir(tmp):
            os.unlink(os.path.join(tmp, f))
        os.rmdir(tmp)
    return res


def mark(ok):
    return 'met' if ok else 'MISSED'


def stuck(a):
    log = open(os.devnull, 'w')
    rows = []
    base = run_stuck(a, 0, log)
    load = run_stuck(a, 10, log)
    total = a.streams * a.frames
    print('overload-stuck: %d streams x %d markers x %d frames at full speed, 1 normal subscriber '
          '(all topics but spectra), publish_hwm %d' % (a.streams, MARKERS, a.frames,
                                                       load['publish_hwm']))
    for name, r in (('alone', base), ('10 stuck', load)):
        print('  %-9s ingest %d/%d rejected %d | normal: live frames %d/%d, n gaps %d, max msg %d B '
              '| mocapd RSS base %.1f MB peak %.1f MB (VmHWM %.1f MB)' %
              (name, r['frames_in'], total, r['rejected'], r['frame'],
               a.streams * (a.frames - 2), r['missed'], r['max_bytes'], r['base_kb'] / 1024,
               r['peak_rss_kb'] / 1024, r['hwm_kb'] / 1024))
    sb = load['subscribers'] or {}
    peers = sb.get('peers', [])
    print('  stats.subscribers (10 stuck): connected %s stalled %s ever_stalled %s missed_max %s' %
          (sb.get('connected'), sb.get('stalled'), sb.get('ever_stalled'), sb.get('missed_max')))
    for p in peers:
        print('    %-20s stalled %-5s stalled_s %6.1f queued %8d B missed_max %d' %
              (p['peer'], p['stalled'], p['stalled_s'], p['queued_bytes'], p['missed_max']))
    # messages the normal subscriber got = what each stuck one would have had
    got = sum(load[k] for k in ('frame', 'settled', 'bands', 'stats', 'event', 'stream'))
    bound_kb = base['hwm_kb'] + 10 * load['publish_hwm'] * (load['max_bytes'] + 64) / 1024
    rows.append(('ingest loses nothing (both runs)',
                 base['frames_in'] == total and load['frames_in'] == total and
                 base['rejected'] == 0 and load['rejected'] == 0,
                 'frames_in %d, %d of %d' % (base['frames_in'], load['frames_in'], total)))
    rows.append(('normal subscriber misses nothing beside 10 stuck',
                 load['frame'] == a.streams * (a.frames - 2) and load['missed'] == 0,
                 'live frames %d of %d, n gaps %d' % (load['frame'], a.streams * (a.frames - 2),
                                                       load['missed'])))
    rows.append(('the 10 stuck ones named and stalled in stats',
                 len(peers) == 10 and all(p['stalled'] for p in peers),
                 '%d listed, %d stalled; missed_max %d..%d each, of %d messages the normal one got'
                 % (len(peers), sum(1 for p in peers if p['stalled']),
                    min([p['missed_max'] for p in peers] or [0]),
                    max([p['missed_max'] for p in peers] or [0]), got)))
    rows.append(('mocapd peak RSS under the bound base + 10 x hwm x (max msg + 64 B)',
                 load['hwm_kb'] <= bound_kb,
                 '%.1f MB (alone %.1f MB) <= %.1f MB' % (load['hwm_kb'] / 1024,
                                                         base['hwm_kb'] / 1024, bound_kb / 1024)))
    table(rows)


def table(rows):
    print()
    print('| check | figure | result |')
    print('|---|---|---|')
    for what, ok, fig in rows:
        print('| %s | %s | %s |' % (what, fig, mark(ok)))
    sys.stdout.flush()


# ---- hostile ----

class Normal:
    """One 58-marker stream paced at 120 Hz; wall latency send(seq+2) -> receive(live frame seq)."""

    def __init__(self, d, name='norm'):
        self.d, self.name = d, name
        self.ctx = zmq.Context()
        self.push = self.ctx.socket(zmq.PUSH)
        self.push.connect(ep(d.ing))
        self.sub = self.ctx.socket(zmq.SUB)
        self.sub.setsockopt(zmq.RCVHWM, 0)
        self.sub.connect(ep(d.pub))
        self.sub.setsockopt_string(zmq.SUBSCRIBE, 'frame.' + name)
        self.sent = {}
        self.lat = []  # (recv time, latency s)
        self.stop = False
        self.seq = 0

    def pos(self, k):
        import math
        return ','.join('[%.3f,%.3f,%.3f]' % (100.0 * (m + 1) + 30 * math.sin(0.05 * k + m),
                                              20 * math.cos(0.03 * k), m) for m in range(MARKERS))

    def feed(self):
        self.push.send_json({'type': 'stream', 'v': 1, 'stream': self.name, 'rate': 120,
                             'markers': ['m%d' % i for i in range(MARKERS)]})
        poss = [self.pos(k) for k in range(480)]
        t0 = time.monotonic() + 0.5
        while not self.stop:
            t = t0 + self.seq / 120.0
            dt = t - time.monotonic()
            if dt > 0:
                time.sleep(dt)
            msg = '{"type":"frame","v":1,"stream":"%s","seq":%d,"pos":[%s]}' % (
                self.name, self.seq, poss[self.seq % 480])
            self.sent[self.seq] = time.monotonic()
            self.push.send_string(msg)
            self.seq += 1

    def receive(self):
        while not self.stop:
            if self.sub.poll(200):
                _, body = self.sub.recv_multipart()
                now = time.monotonic()
                i = body.find(b'"seq":')
                seq = int(body[i + 6:body.index(b',', i)])
                ts = self.sent.get(seq + 2)
                if ts is not None:
                    self.lat.append((now, now - ts))

    def start(self):
        self.threads = [threading.Thread(target=self.feed), threading.Thread(target=self.receive)]
        for t in self.threads:
            t.start()

    def finish(self):
        self.stop = True
        for t in self.threads:
            t.join()
        self.ctx.destroy(linger=0)


class CNormal:
    """The same 58-marker stream at 120 Hz, fed and received by our C clients (bench_feeder
    paced, bench_sub with per-frame send and receive stamps): no Python interpreter, whose one
    lock the feeding and receiving threads share, in the path measured. Same .lat and .seq."""

    def __init__(self, d, a, seconds, name='norm'):
        self.d, self.a = d, a
        self.frames = int(seconds * 120)
        self.tmp = tempfile.mkdtemp(prefix='mocap-overload-')
        self.st = os.path.join(self.tmp, 'stamps')
        self.ro = os.path.join(self.tmp, 'recv')
        with open(self.st, 'wb') as f:
            f.truncate(self.frames * 8)
        self.name = name
        self.lat = []
        self.seq = 0

    def start(self):
        self.sub = subprocess.Popen([self.a.sub, '--endpoint', ep(self.d.pub), '--topic',
                                     'frame.' + self.name + '0', '--stamps', self.st, '--streams',
                                     '1', '--frames', str(self.frames), '--recv-out', self.ro,
                                     '--expect', str(self.frames - 2), '--idle', '3',
                                     '--timeout', str(self.frames / 120.0 + 600)],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.sub.stderr.readline()  # "ready"
        self.feed = subprocess.Popen([self.a.feeder, '--endpoint', ep(self.d.ing), '--streams', '1',
                                      '--markers', str(MARKERS), '--frames', str(self.frames),
                                      '--pace', '120', '--prefix', self.name, '--stamps', self.st],
                                     stdout=subprocess.PIPE, text=True)

    def finish(self):
        """Stop feeding now; the latencies of every frame sent so far."""
        self.feed.kill()
        self.feed.wait()
        self.sub.communicate()
        sent, recv = array.array('d'), array.array('d')
        with open(self.st, 'rb') as f:
            sent.frombytes(f.read())
        with open(self.ro, 'rb') as f:
            recv.frombytes(f.read())
        self.seq = sum(1 for x in sent if x > 0)
        for k in range(len(recv)):  # recv[k]: the live frame that input k completes (seq k - 2)
            if recv[k] > 0 and sent[k] > 0:
                self.lat.append((recv[k], recv[k] - sent[k]))
        for f in (self.st, self.ro):
            os.unlink(f)
        os.rmdir(self.tmp)


HOSTILE_HELPER = r'''
import json, sys, time, zmq
ep, n_streams, n_markers, size, rate = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
mbs = float(sys.argv[6])  # > 0: paced at that many MB/s
ctx = zmq.Context()
push = ctx.socket(zmq.PUSH)
push.setsockopt(zmq.SNDHWM, 4)
push.connect(ep)
names = ["h%02d" % i for i in range(n_streams)]
for s in names:
    push.send_json({"type": "stream", "v": 1, "stream": s, "rate": rate,
                    "markers": ["m%d" % i for i in range(n_markers)]})
pos = ",".join("[%d.25,%d.5,-%d.75]" % (m, m + 1, m + 2) for m in range(n_markers))
print("opened", flush=True)
seq = 0
sent = 0
t0 = time.monotonic()
import select
while True:
    for s in names:
        head = '{"type":"frame","v":1,"stream":"%s","seq":%d,"pos":[%s]' % (s, seq, pos)
        push.send_string(head + " " * (size - len(head) - 1) + "}")
        sent += 1
        if mbs > 0:
            dt = t0 + sent * size / (mbs * 1e6) - time.monotonic()
            if dt > 0:
                time.sleep(dt)
    seq += 1
    if select.select([sys.stdin], [], [], 0)[0]:
        break
print(json.dumps({"frames": sent, "bytes": size}), flush=True)
'''


class StatsWatch:
    """mocapd's stats messages (one a second): (receive time, the named stream's
    latency_p99_ms) — the daemon's own ingest -> publish p99 over the second before."""

    def __init__(self, d):
        self.ctx = zmq.Context()
        self.sub = self.ctx.socket(zmq.SUB)
        self.sub.setsockopt(zmq.SUBSCRIBE, b'stats')
        self.sub.connect(ep(d.pub))
        self.msgs = []
        self.stop = False
        # a daemon thread: an exception in the run before finish() does not hang the exit
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.stop:
            if self.sub.poll(200):
                _, body = self.sub.recv_multipart()
                self.msgs.append((time.monotonic(), json.loads(body)))

    def finish(self):
        self.stop = True
        self.thread.join()
        self.ctx.destroy(linger=0)

    def p99s(self, name, t_from, t_to):
        """Per-second p99s (ms) of stream name from the messages whose whole second lies in
        [t_from, t_to)."""
        return [x['latency_p99_ms'] for t, m in self.msgs if t_from + 1.0 <= t < t_to
                for x in m.get('streams', []) if x.get('stream') == name and
                x.get('latency_p99_ms') is not None]


def med(v):
    return sorted(v)[len(v) // 2] if v else float('nan')


def p99(v):
    v = sorted(v)
    return v[min(len(v) - 1, int(0.99 * len(v)))] if v else float('nan')


def idle_sched():
    os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))


def hostile(a):
    log = open(os.environ.get('OVERLOAD_LOG', os.devnull), 'w')
    d = Daemon(a.mocapd, {'idle_timeout_s': 600}, log)
    lim = d.call({'cmd': 'config'})['config']['limits']
    rows = []
    try:
        base_kb = d.status_kb('VmRSS')
        norm = CNormal(d, a, 6 * a.phase + 60) if a.normal == 'c' else Normal(d)
        norm.start()
        watch = StatsWatch(d)
        phase = a.phase
        time.sleep(phase)
        t1 = time.monotonic()
        # how many 1024-marker streams fit at the rate: the hostile feeder picks the rate that
        # lets it open max_streams - 1 of them (or 1 Hz)
        per = lim['max_marker_rate'] - MARKERS * 120.0
        n_h = lim['max_streams'] - 1
        rate = max(1.0, float(int(per / (n_h * lim['max_markers']))))
        size = lim['max_message_bytes'] - 16
        h = subprocess.Popen([sys.executable, '-c', HOSTILE_HELPER, ep(d.ing), str(lim['max_streams']),
                              str(lim['max_markers']), str(size), str(rate), str(a.hostile_mbs)],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                             preexec_fn=idle_sched if a.hostile_idle else None)
        h.stdout.readline()
        peak = 0
        # set-up: until every stream the daemon opened for it has taken a frame (engines made)
        while True:
            time.sleep(0.25)
            peak = max(peak, d.status_kb('VmRSS'))
            opened = [s for s in d.call({'cmd': 'streams'})['streams'] if s['stream'].startswith('h')]
            if opened and all(s['frames_in'] > 0 for s in opened):
                break
        t_ready = time.monotonic()
        f_ready = sum(s['frames_in'] for s in opened)
        t_meas = t_ready + phase  # the normal stream's backlog from the set-up drains first
        t_end = t_meas + phase
        while time.monotonic() < t_end:
            time.sleep(0.25)
            peak = max(peak, d.status_kb('VmRSS'))
        opened = [s for s in d.call({'cmd': 'streams'})['streams'] if s['stream'].startswith('h')]
        f_end = sum(s['frames_in'] for s in opened)
        t2 = time.monotonic()
        h.stdin.write('\n')
        h.stdin.flush()
        hout = json.loads(h.stdout.readline())
        h.wait(30)
        time.sleep(phase)
        norm.finish()
        watch.finish()
        hwm_kb = d.status_kb('VmHWM')
        streams = d.call({'cmd': 'streams'})['streams']
    finally:
        d.stop()
    # per-marker engine memory at the hostile rate, measured alone: one 1024-marker stream
    d = Daemon(a.mocapd, {'idle_timeout_s': 600}, log)
    try:
        r0 = d.status_kb('VmRSS')
        ctx = zmq.Context()
        push = ctx.socket(zmq.PUSH)
        push.connect(ep(d.ing))
        push.send_json({'type': 'stream', 'v': 1, 'stream': 'one', 'rate': rate,
                        'markers': ['m%d' % i for i in range(lim['max_markers'])]})
        pos = ','.join('[%d.25,%d.5,-%d.75]' % (m, m + 1, m + 2) for m in range(lim['max_markers']))
        nfr = int(rate * 8) + 10  # a full window (and the settled tier's) of frames
        for k in range(nfr):
            push.send_string('{"type":"frame","v":1,"stream":"one","seq":%d,"pos":[%s]}' % (k, pos))
        while d.call({'cmd': 'streams'})['streams'][0]['frames_in'] < nfr:
            time.sleep(0.2)
        per_marker_kb = (d.status_kb('VmRSS') - r0) / lim['max_markers']
        ctx.destroy(linger=0)
    finally:
        d.stop()
    un = [x for t, x in norm.lat if t < t1 or t >= t2 + 1.0]   # alone (before, after +1 s)
    su = [x for t, x in norm.lat if t1 <= t < t_ready]          # while the hostile streams open
    rc = [x for t, x in norm.lat if t_ready <= t < t_meas]      # its backlog from that drains
    lo = [x for t, x in norm.lat if t_meas <= t < t2]           # beside the hostile feeder
    p_un, p_lo = p99(un), p99(lo)
    wname = norm.name + ('0' if a.normal == 'c' else '')  # bench_feeder numbers its streams
    w_un = watch.p99s(wname, 0, t1) + watch.p99s(wname, t2 + 1.0, float('inf'))
    w_lo = watch.p99s(wname, t_meas, t2)
    markers = sum(s['n_markers'] for s in opened)
    # engines (+25 %), the ingest queue of the hostile connection (libzmq's RCVHWM 1000 x the
    # largest message), the worker queues (2 x 4096 frame items of max_markers), the big frames
    # queued unparsed (SERVER_RAW_INFLIGHT, 64 MiB per worker), 64 MB slack
    bound_kb = (base_kb + (markers + MARKERS) * per_marker_kb * 1.25 +
                1000 * lim['max_message_bytes'] / 1024 +
                2 * 4096 * 3 * 8 * lim['max_markers'] / 1024 +
                2 * 64 * 1024 + 64 * 1024)  # + big frames queued unparsed: 64 MiB per worker
    nrm = [s for s in streams if s['stream'] == wname]
    print('overload-hostile: limits max_streams %d, max_markers %d, max_message_bytes %d, '
          'max_marker_rate %g; hostile feeder %s, %s' % (
              lim['max_streams'], lim['max_markers'], lim['max_message_bytes'],
              lim['max_marker_rate'], 'under SCHED_IDLE (as if on another machine)' if a.hostile_idle
              else 'at normal priority, on the same 2 cores',
              'paced at %g MB/s' % a.hostile_mbs if a.hostile_mbs > 0 else 'unpaced'))
    print('  hostile feeder: %d streams tried at %g Hz, %d opened (%d markers), %d frames of %d B '
          'sent in %.1f s (%.1f MB/s)' % (lim['max_streams'], rate, len(opened), markers,
                                          hout['frames'], hout['bytes'], t2 - t1,
                                          hout['frames'] * hout['bytes'] / (t2 - t1) / 1e6))
    print('  hostile set-up (the daemon makes the %d engines): %.1f s; the normal stream\'s '
          'latency meanwhile p50/p99 %.0f/%.0f ms (%d frames); then %d hostile frames taken in '
          '%.1f s (%.1f MB/s parsed)' % (len(opened), t_ready - t1,
                                         1e3 * sorted(su)[len(su) // 2] if su else 0, 1e3 * p99(su),
                                         len(su), f_end - f_ready, t2 - t_ready,
                                         (f_end - f_ready) * size / (t2 - t_ready) / 1e6))
    print('  the %.0f s after the set-up (its backlog drains): normal latency p50/p99 %.0f/%.0f ms'
          % (t_meas - t_ready, 1e3 * sorted(rc)[len(rc) // 2] if rc else 0, 1e3 * p99(rc)))
    print('  normal stream: %d frames; wall latency p50/p99 alone %.2f/%.2f ms (%d), beside the '
          'hostile feeder %.2f/%.2f ms (%d)' % (norm.seq, 1e3 * sorted(un)[len(un) // 2] if un else 0,
                                                1e3 * p_un, len(un),
                                                1e3 * sorted(lo)[len(lo) // 2] if lo else 0,
                                                1e3 * p_lo, len(lo)))
    print('  mocapd\'s own ingest -> publish p99 of the normal stream (stats, per second): alone '
          'median %.3f max %.3f ms (%d s), beside the hostile feeder median %.3f max %.3f ms (%d s)'
          % (med(w_un), max(w_un, default=float('nan')), len(w_un), med(w_lo),
             max(w_lo, default=float('nan')), len(w_lo)))
    print('  mocapd RSS: base %.1f MB, peak %.1f MB (VmHWM %.1f MB); engine memory %.1f kB per '
          'marker at %g Hz' % (base_kb / 1024, peak / 1024, hwm_kb / 1024, per_marker_kb, rate))
    rows.append(('normal stream: nothing lost', bool(nrm) and nrm[0]['rejected'] == 0 and
                 nrm[0]['frames_in'] == norm.seq,
                 'frames_in %s of %d sent' % (nrm[0]['frames_in'] if nrm else None, norm.seq)))
    rows.append(('normal stream latency p99 beside the hostile feeder <= 2x alone',
                 p_lo <= 2 * p_un, '%.2f ms vs %.2f ms (%.2fx)' % (1e3 * p_lo, 1e3 * p_un,
                                                                   p_lo / p_un)))
    rows.append(('(not the target) mocapd\'s own ingest -> publish p99, median of the per-second '
                 'p99s, beside <= 2x alone', med(w_lo) <= 2 * med(w_un),
                 '%.3f ms vs %.3f ms (%.2fx)' % (med(w_lo), med(w_un), med(w_lo) / med(w_un))))
    rows.append(('mocapd peak RSS under the bound base + markers x per-marker x 1.25 + ingest '
                 'queue 1000 x max msg + worker queues (+ 64 MiB unparsed each) + 64 MB',
                 hwm_kb <= bound_kb, '%.1f MB <= %.1f MB' % (hwm_kb / 1024, bound_kb / 1024)))
    table(rows)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('mode', choices=['stuck', 'hostile'])
    ap.add_argument('--mocapd', required=True)
    ap.add_argument('--feeder')
    ap.add_argument('--sub')
    ap.add_argument('--normal', choices=['python', 'c'], default='python',
                    help='hostile: the normal stream\'s feeder and subscriber: threads of this '
                    'Python process (default) or bench_feeder + bench_sub')
    ap.add_argument('--streams', type=int, default=20)
    ap.add_argument('--frames', type=int, default=2400)
    ap.add_argument('--phase', type=float, default=15.0)
    ap.add_argument('--hostile-idle', action='store_true',
                    help='hostile: run the hostile feeder under SCHED_IDLE (a peer elsewhere)')
    ap.add_argument('--hostile-mbs', type=float, default=0.0,
                    help='hostile: pace the hostile feeder at this many MB/s (118: a 1 Gb/s '
                    'link); 0 (default): unpaced')
    a = ap.parse_args()
    stuck(a) if a.mode == 'stuck' else hostile(a)


if __name__ == '__main__':
    main()
