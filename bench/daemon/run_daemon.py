#!/usr/bin/python3
"""bench/daemon/run_daemon.py - drives the live-pipeline benchmarks of issue 4 on loopback TCP:
bench_feeder -> server -> bench_sub, where server is mocapd, bench_relay (parse+encode, no DSP) or
bench/reference_daemon.py (pyzmq+numpy/scipy). Free ports come from binding port 0. Modes:
  throughput  marker-frames/s at full speed, 1 x 58 and 20 x 58 markers, the three servers side by
              side, repeated 5x (medians); ratios per repetition, then their median; timed
              after 480 untimed frames per stream (windows full: the steady state)
  latency     one 58-marker stream paced at 120 Hz, one subscriber to everything: the daemon's own
              ingest->publish p50/p99 (stats topic) and the feeder->subscriber wall latency
  soak        one hour of session time at 10x (1200 frames/s for 360 s): mocapd VmRSS start/end
  curve       throughput as above, mocapd with CURVE on every socket (config security; feeder and
              subscriber as CURVE clients) against mocapd without, side by side, 5x (issue 17)
Prints a table with the target and met/MISSED per line. Exit status 0 (benchmarks do not fail).
"""
import argparse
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
from benchutil import MARKERS, PRIME, SUB_TOPICS, free_port, ep  # noqa: E402,F401


def curve_files(tmp):
    """Key files and a config with security in tmp: (config path, client env, client keys)."""
    srv = [k.decode() for k in zmq.curve_keypair()]
    cli = [k.decode() for k in zmq.curve_keypair()]
    sk = os.path.join(tmp, 'server.key')
    with open(sk, 'w') as f:
        f.write('public %s\nsecret %s\n' % tuple(srv))
    os.chmod(sk, 0o600)
    ck = os.path.join(tmp, 'clients.keys')
    with open(ck, 'w') as f:
        f.write('admin %s bench\n' % cli[0])
    cfg = os.path.join(tmp, 'curve.json')
    with open(cfg, 'w') as f:
        json.dump({'security': {'server_key': sk, 'clients': ck}}, f)
    return cfg, {'BENCH_CURVE': '%s %s %s' % (srv[0], cli[0], cli[1])}, (srv[0], cli[0], cli[1])


class Server:
    def __init__(self, kind, a, log):
        self.kind = kind
        self.env, self.keys, self.tmp = {}, None, None
        self.ing, self.pub, self.ctl = free_port(), free_port(), free_port()
        if kind in ('mocapd', 'curve'):
            cmd = [a.mocapd, '--ingest', ep(self.ing), '--publish', ep(self.pub),
                   '--control', ep(self.ctl)]
            if kind == 'curve':
                self.tmp = tempfile.mkdtemp(prefix='mocap-bench-keys-')
                cfg, self.env, self.keys = curve_files(self.tmp)
                cmd += ['--config', cfg]
        elif kind == 'relay':
            cmd = [a.relay, '--ingest', ep(self.ing), '--publish', ep(self.pub)]
        else:
            cmd = ['/usr/bin/python3', a.reference, '--ingest', ep(self.ing), '--publish', ep(self.pub)]
        self.p = subprocess.Popen(cmd, stderr=log, stdout=log)
        time.sleep(0.5 if kind != 'python' else 1.5)
        if self.p.poll() is not None:
            raise RuntimeError('%s did not start (exit %s)' % (kind, self.p.returncode))

    def streams(self):
        ctx = zmq.Context.instance()
        s = ctx.socket(zmq.REQ)
        s.setsockopt(zmq.LINGER, 0)
        s.setsockopt(zmq.RCVTIMEO, 3000)
        if self.keys:
            s.curve_serverkey, s.curve_publickey, s.curve_secretkey = [k.encode() for k in self.keys]
        s.connect(ep(self.ctl))
        s.send(b'{"cmd":"streams"}')
        r = json.loads(s.recv())
        s.close()
        return r['streams']

    def rss_kb(self, key='VmRSS'):
        with open('/proc/%d/status' % self.p.pid) as f:
            for line in f:
                if line.startswith(key + ':'):
                    return int(line.split()[1])
        return -1

    def cpu_s(self):
        """User + system CPU seconds of the server process so far (all its threads)."""
        with open('/proc/%d/stat' % self.p.pid) as f:
            fields = f.read().rsplit(')', 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')

    def stop(self):
        self.p.send_signal(signal.SIGTERM)
        try:
            self.p.wait(10)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
        if self.tmp:
            for f in os.listdir(self.tmp):
                os.unlink(os.path.join(self.tmp, f))
            os.rmdir(self.tmp)


def run_once(a, kind, streams, frames, pace=0.0, topics=None, stamps=True, log=None, rss=None,
             timeout=300, prime=0):
    """One feeder -> server -> subscriber run. Returns the subscriber's summary plus extras.
    prime > 0: each stream first gets that many untimed frames (4-s windows filled, every tier
    running); the clock and the server's CPU count start once their outputs are all in."""
    tmp = tempfile.mkdtemp(prefix='mocap-bench-')
    st = os.path.join(tmp, 'stamps')
    stats = os.path.join(tmp, 'stats.ndjson')
    with open(st, 'wb') as f:
        f.truncate(streams * frames * 8)
    srv = Server(kind, a, log)
    try:
        sub_cmd = [a.sub, '--endpoint', ep(srv.pub), '--expect',
                   str(streams * (frames - 2 + (prime if prime > 2 else 0))), '--prime', str(prime),
                   '--streams', str(streams), '--frames', str(frames), '--timeout', str(timeout),
                   '--idle', '10', '--stats-out', stats]
        if stamps:
            sub_cmd += ['--stamps', st]
        for t in (SUB_TOPICS if topics is None else topics):
            sub_cmd += ['--topic', t]
        env = dict(os.environ, **srv.env) if srv.env else None
        sub = subprocess.Popen(sub_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env)
        sub.stderr.readline()  # "ready"
        feed_cmd = [a.feeder, '--endpoint', ep(srv.ing), '--streams', str(streams), '--markers',
                    str(MARKERS), '--frames', str(frames), '--pace', str(pace),
                    '--warmup', '1.5',  # stream set-up (engines, FFTW plans, butter) off the clock
                    '--prime', str(prime)]
        if stamps:
            feed_cmd += ['--stamps', st]
        cpu0 = srv.cpu_s()
        feed = subprocess.Popen(feed_cmd, stdout=subprocess.PIPE, text=True, env=env)
        if prime > 2:
            line = sub.stderr.readline()  # "primed": all priming frames are through
            if 'primed' not in line:
                raise RuntimeError('%s: priming did not complete (%r)' % (kind, line))
            cpu0 = srv.cpu_s()
            feed.send_signal(signal.SIGUSR1)
        rss_samples = []
        if rss is not None:
            t_begin = time.monotonic()
            t_next = t_begin + 10  # first sample once the stream runs
            while feed.poll() is None:
                time.sleep(0.5)
                if time.monotonic() >= t_next:
                    fin = sum(x['frames_in'] for x in srv.streams()) if kind == 'mocapd' else -1
                    rss_samples.append((time.monotonic() - t_begin, srv.rss_kb(), fin))
                    t_next += rss
        fout = json.loads(feed.communicate()[0])
        out, _ = sub.communicate()
        cpu1 = srv.cpu_s()
        res = json.loads(out)
        res['server_cpu_s'] = cpu1 - cpu0
        res['feeder'] = fout
        res['rss'] = rss_samples
        if kind in ('mocapd', 'curve'):
            res['frames_in'] = sum(s['frames_in'] for s in srv.streams())
            res['hwm_kb'] = srv.rss_kb('VmHWM')
        res['stats'] = []
        if os.path.exists(stats):
            with open(stats) as f:
                res['stats'] = [json.loads(l) for l in f if l.strip()]
    finally:
        srv.stop()
        for f in (st, stats):
            if os.path.exists(f):
                os.unlink(f)
        os.rmdir(tmp)
    elapsed = res['t_last_frame'] - res['t_first_send']
    res['elapsed'] = elapsed
    res['mfps'] = streams * frames * MARKERS / elapsed if elapsed > 0 else float('nan')
    # marker-frames per CPU-second of the server itself: what it costs, whatever bounds the
    # wall rate (on 2 cores the feeder and subscriber share the machine with it)
    res['cpu_mfps'] = (streams * frames * MARKERS / res['server_cpu_s'] if res['server_cpu_s'] > 0
                       else float('nan'))
    res['complete'] = (res['frame'] == streams * (frames - 2 + (prime if prime > 2 else 0)) and
                       res['missed'] == 0)
    if kind in ('mocapd', 'curve'):
        res['complete'] = res['complete'] and res['frames_in'] == streams * (frames + prime)
    return res


def mark(ok):
    return 'met' if ok else 'MISSED'


def throughput(a, log):
    # frames per stream: every run a few seconds long (mocapd and relay ~2 s, Python ~6 s),
    # so a run is not one scheduling hiccup; five repetitions, each ratio taken within one.
    # Every stream is primed with PRIME untimed frames first, so all three servers are timed in
    # the same steady state: 4-s windows full, bands computed every 0.1 s (Python's baseline
    # starts its bands only then; with 120 frames a stream it would never compute one).
    plan = [('1 x 58', 1, {'mocapd': 24000, 'relay': 24000, 'python': 2400}),
            ('20 x 58', 20, {'mocapd': 1200, 'relay': 1200, 'python': 120})]
    reps = a.repeat if a.repeat else 5
    rows = {}
    for r in range(reps):
        for label, streams, fr in plan:
            for kind in ('mocapd', 'relay', 'python'):
                res = run_once(a, kind, streams, fr[kind], log=log, prime=PRIME)
                rows.setdefault((label, kind), []).append(res)
                print('  rep %d %-8s %-7s %6d frames  %10.0f marker-frames/s  server CPU %6.2f s'
                      '  complete=%s' % (r + 1, label, kind, streams * fr[kind], res['mfps'],
                                         res['server_cpu_s'], res['complete']), flush=True)
    print()
    print('%-8s %-7s %16s %16s %9s %22s' % ('streams', 'server', 'marker-frames/s', 'frames/s',
                                             'loss', 'marker-frames/CPU-s'))
    for label, streams, fr in plan:
        for kind in ('mocapd', 'relay', 'python'):
            v = statistics.median(x['mfps'] for x in rows[(label, kind)])
            c = statistics.median(x['cpu_mfps'] for x in rows[(label, kind)])
            lost = sum(0 if x['complete'] else 1 for x in rows[(label, kind)])
            print('%-8s %-7s %16.0f %16.0f %9s %22.0f' % (label, kind, v, v / MARKERS,
                                                          'none' if lost == 0 else '%d runs' % lost,
                                                          c))
    print()
    print('%-8s %-22s %10s %10s %s' % ('streams', 'ratio (median of reps)', 'value', 'target', ''))
    for label, streams, fr in plan:
        m = rows[(label, 'mocapd')]
        rr = statistics.median(m[i]['mfps'] / rows[(label, 'relay')][i]['mfps'] for i in range(reps))
        rp = statistics.median(m[i]['mfps'] / rows[(label, 'python')][i]['mfps'] for i in range(reps))
        print('%-8s %-22s %10.2f %10s %s' % (label, 'mocapd / relay', rr, '>= 0.7', mark(rr >= 0.7)))
        print('%-8s %-22s %10.1f %10s %s' % (label, 'mocapd / python', rp, '>= 30', mark(rp >= 30)))
        cp = statistics.median(m[i]['cpu_mfps'] / rows[(label, 'python')][i]['cpu_mfps']
                               for i in range(reps))
        print('%-8s %-22s %10.1f %10s %s' % (label, '  same, per server CPU', cp, '', '(not the target;'
                                             ' the cost of each server alone)'))
    zero = all(x['complete'] for k, v in rows.items() if k[1] == 'mocapd' for x in v)
    print('%-8s %-22s %10s %10s %s' % ('all', 'mocapd ingest loss', 'none' if zero else 'LOSS',
                                       'none', mark(zero)))


def curve(a, log):
    """CURVE on every socket vs off: the same feeder -> mocapd -> subscriber runs, alternating,
    ratios taken within each repetition (the machine is shared), then their median."""
    plan = [('1 x 58', 1, 24000), ('20 x 58', 20, 1200)]
    reps = a.repeat if a.repeat else 5
    rows = {}
    for r in range(reps):
        for label, streams, fr in plan:
            for kind in ('mocapd', 'curve'):
                res = run_once(a, kind, streams, fr, log=log, prime=PRIME)
                rows.setdefault((label, kind), []).append(res)
                print('  rep %d %-8s %-7s %6d frames  %10.0f marker-frames/s  server CPU %6.2f s'
                      '  complete=%s' % (r + 1, label, 'CURVE' if kind == 'curve' else 'plain',
                                         streams * fr, res['mfps'], res['server_cpu_s'],
                                         res['complete']), flush=True)
    print()
    print('%-8s %-7s %16s %22s %9s' % ('streams', 'sockets', 'marker-frames/s', 'marker-frames/CPU-s',
                                       'loss'))
    for label, streams, fr in plan:
        for kind in ('mocapd', 'curve'):
            xs = rows[(label, kind)]
            lost = sum(0 if x['complete'] else 1 for x in xs)
            print('%-8s %-7s %16.0f %22.0f %9s' % (
                label, 'CURVE' if kind == 'curve' else 'plain',
                statistics.median(x['mfps'] for x in xs), statistics.median(x['cpu_mfps'] for x in xs),
                'none' if lost == 0 else '%d runs' % lost))
    print()
    for label, streams, fr in plan:
        m, c = rows[(label, 'mocapd')], rows[(label, 'curve')]
        rr = statistics.median(c[i]['mfps'] / m[i]['mfps'] for i in range(reps))
        rc = statistics.median(c[i]['cpu_mfps'] / m[i]['cpu_mfps'] for i in range(reps))
        print('%-8s %-30s %6.2f %8s %s' % (label, 'CURVE / plain throughput', rr, '>= 0.8', mark(rr >= 0.8)))
        print('%-8s %-30s %6.2f %8s %s' % (label, '  same, per mocapd CPU-s', rc, '', '(the cost in mocapd alone)'))
    zero = all(x['complete'] for v in rows.values() for x in v)
    print('%-8s %-30s %6s %8s %s' % ('all', 'ingest loss', 'none' if zero else 'LOSS', 'none', mark(zero)))


def latency_run(a, log, topics):
    frames = int(a.seconds * 120)
    res = run_once(a, 'mocapd', 1, frames, pace=120.0, topics=topics, log=log,
                   timeout=a.seconds + 60)
    res['p50'] = [s['latency_p50_ms'] * 1e3 for m in res['stats'] for s in m.get('streams', [])
                  if s.get('latency_p50_ms') is not None]
    res['p99'] = [s['latency_p99_ms'] * 1e3 for m in res['stats'] for s in m.get('streams', [])
                  if s.get('latency_p99_ms') is not None]
    res['ok'] = res['missed'] == 0 and res['frames_in'] == frames
    return res


def latency(a, log):
    frames = int(a.seconds * 120)
    # the session as issue 4 states it (a dashboard subscribed to everything, spectra included),
    # then the same without spectra, to show what the spectra cost
    runs = [('everything', latency_run(a, log, [''])), ('no spectra', latency_run(a, log, None))]
    print('session load: 1 stream x 58 markers, 120 Hz, %d frames (%.0f s), bands every 0.1 s'
          % (frames, a.seconds))
    for name, r in runs:
        print('  subscriber to %-10s: %d frame, %d settled, %d bands, %d spectrum msgs, %.1f MB'
              % (name, r['frame'], r['settled'], r['bands'], r['spectrum'], r['bytes'] / 1e6))
    print()
    print('%-48s %12s %12s %10s' % ('measure (us)', runs[0][0], runs[1][0], 'target'))
    med = [statistics.median(r['p50']) if r['p50'] else float('nan') for _, r in runs]
    m99 = [statistics.median(r['p99']) if r['p99'] else float('nan') for _, r in runs]
    w99 = [max(r['p99']) if r['p99'] else float('nan') for _, r in runs]
    print('%-48s %12.0f %12.0f' % ('mocapd ingest->publish p50 (median of 1-s windows)', *med))
    print('%-48s %12.0f %12.0f %10s %s' % ('mocapd ingest->publish p99 (median of 1-s windows)',
                                           *m99, '<= 200', mark(m99[0] <= 200)))
    print('%-48s %12.0f %12.0f' % ('mocapd ingest->publish p99 (worst 1-s window)', *w99))
    for q in ('p50', 'p99', 'max'):
        print('%-48s %12.0f %12.0f' % ('wall feeder send -> subscriber recv ' + q,
                                       runs[0][1]['lat_%s_us' % q], runs[1][1]['lat_%s_us' % q]))
    print('%-48s %12s %12s %10s %s' % ('messages missed, ingest loss', *[
        '%d, %d' % (r['missed'], frames - r['frames_in']) for _, r in runs], '0, 0',
        mark(runs[0][1]['ok'] and runs[1][1]['ok'])))


def soak(a, log):
    frames = int(a.seconds * 1200)
    res = run_once(a, 'mocapd', 1, frames, pace=1200.0, stamps=False, log=log, rss=30,
                   timeout=a.seconds + 120)
    print('soak: 1 stream x 58 markers at 10x (1200 frames/s), %d frames = %.0f min of session time'
          % (frames, frames / 120 / 60))
    # backlog = frames the feeder has sent (paced: 1200/s after its 1.5 s warm-up, and
    # ~0.1 s of set-up) that mocapd's engine has not taken yet: queued input costs memory
    print('%10s %12s %12s %12s' % ('wall s', 'VmRSS kB', 'frames_in', 'backlog'))
    for t, kb, fin in res['rss']:
        sent = max(0, min(frames, int((t - 1.6) * 1200)))
        print('%10.0f %12d %12d %12d' % (t, kb, fin, max(0, sent - fin)))
    if len(res['rss']) >= 6:
        kb = [x[1] for x in res['rss']]
        first, last = statistics.median(kb[1:4]), statistics.median(kb[-3:])
        growth = last - first
        ok = growth <= max(2048, first // 20)
        print('mocapd RSS: first sample %d kB, end %d kB; median of samples 2-4 %d kB -> median of '
              'the last 3 %d kB (%+d kB); target flat (<= max(2 MiB, 5%%)) %s'
              % (kb[0], kb[-1], first, last, growth, mark(ok)))
    print('mocapd VmHWM %d kB; frames_in %d of %d; subscriber missed %d; complete %s' % (
        res['hwm_kb'], res['frames_in'], frames, res['missed'], res['complete']))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--mocapd', required=True)
    ap.add_argument('--feeder', required=True)
    ap.add_argument('--sub', required=True)
    ap.add_argument('--relay', required=True)
    ap.add_argument('--reference', required=True)
    ap.add_argument('--repeat', type=int, default=0,
                    help='repetitions (default: throughput 5, soak and latency 1)')
    ap.add_argument('--seconds', type=float, default=None,
                    help='latency: session length (default 45); soak: wall seconds (default 360)')
    ap.add_argument('mode', choices=['throughput', 'latency', 'soak', 'curve'])
    a = ap.parse_args()
    log = open(os.devnull, 'w') if not os.environ.get('BENCH_VERBOSE') else None
    print('load average at start: %.1f %.1f %.1f on %d CPUs (a shared machine: tails are scheduling)'
          % (*os.getloadavg(), os.cpu_count()), flush=True)
    if a.seconds is None:
        a.seconds = {'latency': 45.0, 'soak': 360.0}.get(a.mode, 0)
    {'throughput': throughput, 'latency': latency, 'soak': soak, 'curve': curve}[a.mode](a, log)
    return 0


if __name__ == '__main__':
    sys.exit(main())
