#!/usr/bin/python3
"""tests/spikes/test_spikes.py - the Hampel spike stage (config "spikes") end to end through
mocap-clean, against the numpy reference ref_hampel.py on the same input:
- a mocap-synth signing recording (and one with occlusion holes) with single-sample spikes of
  30..80 mm injected: at the defaults every injected spike is found and nothing else (per marker
  sample), and the live frames' raw positions equal the reference's output (1e-6 mm);
- the clean recordings: no spike at the defaults, and the output is then the same as without the
  stage apart from k frames of delay nothing (flags equal the gap-filled ones);
- the stream message states spike_frames = k and the latency includes it; --summary counts;
- the reference itself on an analytic case (a ramp with one spike).
Usage: test_spikes.py MOCAP_SYNTH MOCAP_CLEAN
"""
import json
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import numpy as np  # noqa: E402
from ref_hampel import hampel  # noqa: E402
from pyutil import Checks  # noqa: E402

check = Checks('spikes')
K, T, MIN_MM = 3, 3.0, 5.0   # the defaults (proto/PROTOCOL.md)


def read_csv(path):
    with open(path) as fh:
        head = fh.readline().rstrip('\n').split(',')
        rows = [[float(v) if v not in ('', 'NaN') else np.nan for v in line.rstrip('\n').split(',')]
                for line in fh if line.strip()]
    return head, np.array(rows)


def write_csv(path, head, a):
    with open(path, 'w') as fh:
        fh.write(','.join(head) + '\n')
        for r in a:
            fh.write(','.join('' if not np.isfinite(v) else repr(float(v)) for v in r) + '\n')


def clean(exe, csv, cfg, tmp):
    out = os.path.join(tmp, 'out.ndjson')
    p = subprocess.run([exe, csv, '--config', cfg, '--ndjson', '-o', out, '--summary'],
                       capture_output=True, text=True, check=True)
    stream, live = None, {}
    with open(out) as fh:
        for line in fh:
            m = json.loads(line)
            if m['topic'].startswith('stream.'):
                stream = m['msg']
            elif m['topic'].startswith('frame.'):
                live[m['msg']['seq']] = m['msg']
    return stream, live, p.stderr


def main():
    synth, exe = sys.argv[1:3]
    # analytic: a ramp with one spike, one missing sample
    x = np.arange(20.0)[:, None] * 2.0
    x[7, 0] += 40
    x[12, 0] = np.nan
    o, f = hampel(x, K, T, MIN_MM)
    check(f[:, 0].tolist() == [i == 7 for i in range(20)] and o[7, 0] == 16.0 and np.isnan(o[12, 0]),
          'reference: a ramp with one 40-mm spike: only it is flagged and it becomes the window median')
    rng = random.Random(21)
    with tempfile.TemporaryDirectory(prefix='mocap-spikes-') as tmp:
        cfg = os.path.join(tmp, 'spikes.json')
        with open(cfg, 'w') as fh:
            json.dump({'spikes': {}}, fh)
        off = os.path.join(tmp, 'off.json')
        with open(off, 'w') as fh:
            json.dump({}, fh)
        for name, extra in (('signing', []), ('signing-holes', ['--gaps', '--seed', '5'])):
            csv = os.path.join(tmp, name + '.csv')
            subprocess.run([synth, '--duration', '20', '-o', csv] + extra, check=True)
            head, a = read_csv(csv)
            nm = (len(head) - 1) // 3
            # clean signing: nothing flagged beyond the gap-filled samples
            st, live, err = clean(exe, csv, cfg, tmp)
            _, live0, _ = clean(exe, csv, off, tmp)
            same = all(live[s]['filled'] == live0[s]['filled'] for s in live0)
            check(st['spike_frames'] == K and st['latency_frames'][0] == st['settle_frames'] + K,
                  '%s: stream message states spike_frames %d and the settled latency includes it' % (name, K),
                  'spike_frames %s latency %s L %s' % (st.get('spike_frames'), st['latency_frames'], st['settle_frames']))
            check(same and 'spikes: 0 marker samples' in err,
                  '%s, clean: no false positives at the defaults (k %d, t %g, min %g mm)' % (name, K, T, MIN_MM),
                  err.strip().splitlines()[-3] if err else '')
            # inject spikes: single samples, 30..80 mm, on measured samples, >= 2k+1 apart per marker
            b = a.copy()
            pos = b[:, 1:]
            injected = set()
            last = {}
            while len(injected) < 60:
                i = rng.randrange(K + 1, len(b) - K - 1)
                m = rng.randrange(nm)
                c = 3 * m + rng.randrange(3)
                if not np.isfinite(pos[i, c]) or abs(i - last.get(m, -100)) <= 2 * K + 1:
                    continue
                if not np.all(np.isfinite(pos[i - K:i + K + 1, c])):
                    continue
                pos[i, c] += rng.choice((-1, 1)) * rng.uniform(30, 80)
                injected.add((i, m))
                last[m] = i
            sp = os.path.join(tmp, name + '-spiked.csv')
            write_csv(sp, head, b)
            _, b2 = read_csv(sp)
            ref_out, ref_flag = hampel(b2[:, 1:], K, T, MIN_MM)
            ref_mark = {(i, m) for i, m in zip(*np.nonzero(ref_flag.reshape(len(b2), nm, 3).any(axis=2)))}
            st, live, err = clean(exe, sp, cfg, tmp)
            found = set()
            worst = 0.0
            for s, fr in live.items():
                for m in range(nm):
                    measured = np.all(np.isfinite(b2[s, 1 + 3 * m:4 + 3 * m]))
                    if not measured:
                        continue
                    if fr['filled'][m]:
                        found.add((s, m))
                    raw = fr['raw'][m]
                    if raw is not None:
                        worst = max(worst, max(abs(raw[k] - ref_out[s, 3 * m + k]) for k in range(3)))
            check(ref_mark == injected, '%s: the numpy reference finds the %d injected spikes and nothing else'
                  % (name, len(injected)), 'missed %d, extra %d' % (len(injected - ref_mark), len(ref_mark - injected)))
            check(found == injected, '%s: mocap-clean flags exactly the %d injected spikes' % (name, len(injected)),
                  'missed %s, extra %s' % (sorted(injected - found)[:5], sorted(found - injected)[:5]))
            check(worst <= 1e-6, '%s: despiked raw positions equal the reference (max diff %.2g mm, limit 1e-6)'
                  % (name, worst))
            check('spikes: %d marker samples' % len(injected) in err, '%s: --summary counts %d spikes'
                  % (name, len(injected)), err.strip().splitlines()[-3] if err else '')
        # bad config
        bad = os.path.join(tmp, 'bad.json')
        with open(bad, 'w') as fh:
            json.dump({'spikes': {'k': 0}}, fh)
        p = subprocess.run([exe, csv, '--config', bad, '-o', os.devnull], capture_output=True, text=True)
        check(p.returncode == 1 and 'spikes.k' in p.stderr, 'spikes.k = 0 is rejected naming the key', p.stderr.strip())
    check.finish()


if __name__ == '__main__':
    main()
