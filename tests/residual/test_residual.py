#!/usr/bin/python3
"""tests/residual/test_residual.py - mocap-clean --suggest-cutoffs against the numpy reference
(ref_residual.py, the definition in proto/PROTOCOL.md) on mocap-synth recordings (with --truth:
a known band; with holes; a still pose) and on every real file in ../shared/data that has a gap-free
run of at least 2 s. Per marker: the same status, the cut-off within one grid step (0.1 Hz; the
implementations agree to ~1e-9 Hz, one step is the target), noise RMS within 1e-6 mm + 1e-6 rel,
power share within 1e-6. Also: short input says "short", --config-out writes a config that
mocap-clean loads with the class medians, usage errors exit 2.
Usage: test_residual.py MOCAP_SYNTH MOCAP_CLEAN MOCAP_CONVERT
"""
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import numpy as np  # noqa: E402
import ref_residual  # noqa: E402
from pyutil import Checks  # noqa: E402

STEP = 0.1
check = Checks('residual')


def run(cmd, code=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != code:
        raise RuntimeError('%s: exit %d (want %d): %s' % (' '.join(cmd), p.returncode, code, p.stderr[-400:]))
    return p


def close(a, b, tol):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol


def compare(label, c_json, ref, stats):
    """c_json: mocap-clean's object; ref: ref_residual.analyse list. Returns mismatches."""
    bad = []
    worst = 0.0
    for cm, rm in zip(c_json['markers'], ref):
        st = cm['status'] == rm['status']
        fc = close(cm['suggested_hz'], rm['suggested_hz'], STEP)
        if cm['suggested_hz'] is not None and rm['suggested_hz'] is not None:
            worst = max(worst, abs(cm['suggested_hz'] - rm['suggested_hz']))
        nz = close(cm['noise_mm'], rm['noise_mm'],
                   1e-6 + 1e-6 * abs(rm['noise_mm'] or 0))
        pw = close(cm['power_below'], rm['power_below'], 1e-6)
        stats['markers'] += 1
        stats['ok'] += cm['status'] == 'ok'
        if not (st and fc and nz and pw):
            bad.append('%s: C %s %s %s %s, ref %s %s %s %s' % (
                cm['name'], cm['status'], cm['suggested_hz'], cm['noise_mm'], cm['power_below'],
                rm['status'], rm['suggested_hz'], rm['noise_mm'], rm['power_below']))
    check(len(c_json['markers']) == len(ref) and not bad,
          '%s: %d markers agree with the numpy reference (status, cut-off within %.1f Hz, noise, power share)'
          % (label, len(ref), STEP), '; '.join(bad[:3]) + (' (largest cut-off difference %.2g Hz)' % worst))
    stats['worst'] = max(stats['worst'], worst)
    return bad


def main():
    synth, clean, convert = sys.argv[1:4]
    shared = os.environ.get('MOCAP_SHARED', os.path.join(os.path.dirname(__file__), '..', '..', '..', 'shared'))
    stats = {'markers': 0, 'ok': 0, 'worst': 0.0}
    with tempfile.TemporaryDirectory(prefix='mocap-residual-') as tmp:
        # synthetic recordings with a known band
        cases = [('synth', ['--duration', '20']), ('synth-gaps', ['--duration', '20', '--gaps', '--seed', '3']),
                 ('synth-still', ['--duration', '10', '--still', '--markers', '8'])]
        for name, extra in cases:
            csv = os.path.join(tmp, name + '.csv')
            truth = os.path.join(tmp, name + '.json')
            run([synth, '-o', csv, '--truth', truth] + extra)
            c = json.loads(run([clean, '--suggest-cutoffs', '--ndjson', csv]).stdout)
            names, frames = ref_residual.read_csv(csv)
            compare(name, c, ref_residual.analyse(frames, c['rate']), stats)
            if name == 'synth':
                t = json.load(open(truth))
                a = [m['noise_mm'] for m in c['markers']]
                r3 = [math.sqrt(sum(v * v for v in m['region3']) / 3) for m in t['markers']]
                check(all(0.8 * r <= x <= 1.5 * r for x, r in zip(a, r3)),
                      'synth: the noise RMS a is within [0.8, 1.5] x the injected region-3 RMS (%.3g mm)'
                      % r3[0], 'a = %s' % a[:4])
                # class table is the median of the marker table
                for cl in c['classes']:
                    v = sorted(m['suggested_hz'] for m in c['markers']
                               if m['class'] == cl['class'] and m['status'] == 'ok')
                    med = (v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])) if v else None
                    check(close(cl['suggested_hz'], med, 1e-9), 'synth: class %s is the median of its %d markers'
                          % (cl['class'], len(v)))
                # --config-out loads and carries the class medians and the marker values
                cfg = os.path.join(tmp, 'suggested.json')
                table = run([clean, '--suggest-cutoffs', csv, '--config-out', cfg]).stdout
                check('suggested_hz' in table and 'Hips' in table, 'synth: the table names markers and the suggestion')
                conf = json.load(open(cfg))
                ok = all(abs(conf['classes'][cl['class']]['cutoff_hz'] - cl['suggested_hz']) < 1e-9
                         for cl in c['classes'] if cl['suggested_hz'] is not None)
                ok = ok and all(abs(conf['markers'][m['name']]['cutoff_hz'] - m['suggested_hz']) < 1e-9
                                for m in c['markers'] if m['suggested_hz'] is not None)
                check(ok, '--config-out: classes take the class medians, markers their own cut-offs')
                s = run([clean, csv, '--config', cfg, '--ndjson', '-o', os.path.join(tmp, 'o.ndjson')])
                first = json.loads(open(os.path.join(tmp, 'o.ndjson')).readline())
                check(s.returncode == 0 and all(abs(x - m['suggested_hz']) < 1e-9 for x, m in
                                                zip(first['msg']['cutoff_hz'], c['markers'])),
                      '--config-out: mocap-clean loads it and cleans with the suggested cut-offs')
        # with the spike stage on, the analysis reads the despiked input (dsp_hampel_apply)
        csv = os.path.join(tmp, 'synth.csv')
        names, frames = ref_residual.read_csv(csv)
        rng = np.random.default_rng(5)
        for m in range(frames.shape[1]):
            i = int(rng.integers(20, len(frames) - 20))
            frames[i, m, int(rng.integers(0, 3))] += 50.0
        sp = os.path.join(tmp, 'spiked.csv')
        with open(sp, 'w') as fh:
            fh.write('time,' + ','.join('%s_%s' % (n, a) for n in names for a in 'xyz') + '\n')
            for i, row in enumerate(frames.reshape(len(frames), -1)):
                fh.write(repr(i / 120.0) + ',' + ','.join(repr(float(v)) for v in row) + '\n')
        scfg = os.path.join(tmp, 'spikes.json')
        with open(scfg, 'w') as fh:
            json.dump({'spikes': {}}, fh)
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'spikes'))
        import ref_hampel
        c = json.loads(run([clean, '--suggest-cutoffs', '--ndjson', sp, '--config', scfg]).stdout)
        _, sframes = ref_residual.read_csv(sp)
        flat, _ = ref_hampel.hampel(sframes.reshape(len(sframes), -1), 3, 3.0, 5.0)
        compare('synth + spikes, spikes stage on', c, ref_residual.analyse(flat.reshape(sframes.shape), c['rate']), stats)
        c0 = json.loads(run([clean, '--suggest-cutoffs', '--ndjson', sp]).stdout)
        hi = sum(1 for a, b in zip(c0['markers'], c['markers']) if a['noise_mm'] > b['noise_mm'])
        check(hi == len(c['markers']), 'spikes raise the noise estimate of every marker when the stage is off (%d of %d)'
              % (hi, len(c['markers'])))
        # a recording shorter than 2 s: every marker "short", no number
        csv = os.path.join(tmp, 'short.csv')
        run([synth, '-o', csv, '--duration', '1.5', '--markers', '4'])
        c = json.loads(run([clean, '--suggest-cutoffs', '--ndjson', csv]).stdout)
        check(all(m['status'] == 'short' and m['suggested_hz'] is None for m in c['markers']),
              'a 1.5-s recording: every marker says short, no number')
        check('short' in run([clean, '--suggest-cutoffs', csv]).stdout, 'the table says short')
        # usage
        run([clean, csv, '--config-out', os.path.join(tmp, 'x.json')], code=2)
        run([clean, '--suggest-cutoffs', '--csv', csv], code=2)
        check(True, 'usage errors exit 2 (--config-out alone, --suggest-cutoffs with --csv)')

        # every real file with a run of at least 2 s
        files = sorted(f for f in glob.glob(os.path.join(shared, 'data', '*', '*'))
                       if os.path.splitext(f)[1].lower() in ('.htr', '.bvh', '.trc', '.c3d', '.csv', '.gtr'))
        analysed = 0
        for f in files:
            c = json.loads(run([clean, '--suggest-cutoffs', '--ndjson', f]).stdout)
            csv = os.path.join(tmp, 'real.csv')
            run([convert, f, '-o', csv])
            names, frames = ref_residual.read_csv(csv)
            ref = ref_residual.analyse(frames, c['rate'])
            has_run = any(a['runs'] for m in ref for a in m['axes'])
            if not has_run:
                check(all(m['status'] == 'short' for m in c['markers']),
                      '%s: no run of 2 s: every marker short' % os.path.basename(f))
                continue
            analysed += 1
            compare(os.path.basename(f), c, ref, stats)
        check(analysed >= 5, 'real files with a run of 2 s analysed: %d of %d' % (analysed, len(files)))
    print('markers compared: %d (%d with a cut-off), largest cut-off difference C vs numpy %.3g Hz'
          % (stats['markers'], stats['ok'], stats['worst']))
    check.finish()


if __name__ == '__main__':
    main()
