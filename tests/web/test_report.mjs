// tests/web/test_report.mjs — mocap-clean --report: one self-contained HTML file, opened from
// disk (file://) in Debian's chromium with every network request refused: all panels render with
// data, the heatmap is inked, another marker redraws every panel, and the embedded numbers are the
// engine's (the report's settled positions equal mocap-clean --csv's within float32 rounding).
import path from 'node:path';
import fs from 'node:fs';
import { spawnSync } from 'node:child_process';
import * as H from './harness.mjs';

H.requireBrowser();
const dir = H.tmpDir('mocap-report-');
const csv = path.join(dir, 'signer.csv');
let r = spawnSync(H.bin('mocap-synth'), ['--duration', '20', '--markers', '12', '--gaps', '--seed', '5', '-o', csv], { encoding: 'utf8' });
H.check(r.status === 0, 'mocap-synth wrote a recording', r.stderr);
const out = path.join(dir, 'out.html');
r = spawnSync(H.bin('mocap-clean'), ['--report', out, csv], { encoding: 'utf8' });
H.check(r.status === 0 && fs.existsSync(out), 'mocap-clean --report exits 0 and writes out.html', r.stderr.trim());
const html = fs.readFileSync(out, 'utf8');
H.check(!/<script[^>]+src=|<link[^>]+href=/i.test(html), 'no external scripts or stylesheets (self-contained)');
console.log(`# report size: ${(html.length / 1e6).toFixed(2)} MB for 20 s x 12 markers at 120 Hz`);
// usage errors
r = spawnSync(H.bin('mocap-clean'), ['--report', out, csv, csv], { encoding: 'utf8' });
H.check(r.status === 2 && /--report takes one input/.test(r.stderr), '--report with two inputs is a usage error (2)', r.stderr.trim());
r = spawnSync(H.bin('mocap-clean'), ['--report', path.join(dir, 'no', 'such', 'x.html'), csv], { encoding: 'utf8' });
H.check(r.status === 1 && /x\.html/.test(r.stderr) && !fs.existsSync(path.join(dir, 'no')), 'an unwritable output is an error naming the file (1)', r.stderr.trim());

const b = await H.browser();
const ctx = await b.newContext({ viewport: { width: 1400, height: 2000 } });
let external = 0;
await ctx.route('**/*', route => { if (route.request().url().startsWith('file:')) route.continue(); else { external++; route.abort(); } });
const page = await ctx.newPage();
const errors = [];
page.on('pageerror', e => errors.push(e.message));
await page.goto('file://' + out);
await H.until(() => page.evaluate(() => window.mocap && window.mocap.draws > 0), 5000);
const M = () => page.evaluate(() => JSON.parse(JSON.stringify({ recv: mocap.recv, drawn: mocap.drawn, marker: mocap.marker, mode: mocap.mode, events: mocap.events })));
let m = await M();
H.check(m.mode === 'report', 'the page runs in report mode');
for (const k of ['frame', 'settled', 'bands', 'spectrum', 'event'])
  H.check(m.recv[k] > 0, `report carries ${k} data`, m.recv[k]);
H.check(m.recv.frame === 2400 && m.recv.settled === 2400, 'every frame of both tiers is embedded (2400)', `${m.recv.frame}/${m.recv.settled}`);
for (const p of ['a', 'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i'])
  H.check(m.drawn[p] > 0, `panel (${p}) drew data`, m.drawn[p]);
const ink = await page.evaluate(() => mocap.heatInk());
H.check(ink > 0.2, 'heatmap is not blank (inked fraction > 0.2)', ink.toFixed(3));
H.check(m.events.some(e => e.kind === 'gap' || e.kind === 'filled'), 'the gaps of the recording are in the event log');
await page.screenshot({ path: path.join(H.ART, 'report.png'), fullPage: true });

// any marker: choose another, all panels redraw
const other = await page.evaluate(() => { const s = document.getElementById('marker'); return s.options[s.options.length - 1].value; });
const draws0 = await page.evaluate(() => mocap.draws);
await page.selectOption('#marker', other);
await H.until(() => page.evaluate(d0 => mocap.draws > d0, draws0), 10000);
m = await M();
H.check(m.marker !== 'LeftHand' && ['a', 'b', 'c', 'd', 'e', 'f', 'g'].every(p => m.drawn[p] > 0), `another marker (${m.marker}) draws every panel`);
await page.screenshot({ path: path.join(H.ART, 'report-other.png'), fullPage: true });

// numbers: the settled x of marker 0 at frame 1000 equals mocap-clean --csv (settled tier)
r = spawnSync(H.bin('mocap-clean'), ['--csv', csv], { encoding: 'utf8', maxBuffer: 1 << 28 });
const rows = r.stdout.split('\n').filter(l => l && !l.startsWith('#'));
const hdr = rows[0].split(','), row = rows.find(l => l.split(',')[0] !== 'time' && Math.abs(+l.split(',')[0] - 1000 / 120) < 1e-6);
const col = hdr.findIndex(h => /_x$/.test(h));
const want = row ? +row.split(',')[col] : NaN;
const got = await page.evaluate(() => {
  const R = window.MOCAP_REPORT, bin = atob(R.settled.pos), u = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  const t = new Float64Array(Uint8Array.from(atob(R.settled.t), c => c.charCodeAt(0)).buffer);
  const k = t.findIndex(v => Math.abs(v - 1000 / 120) < 1e-6);
  return new Float32Array(u.buffer)[k * R.stream.markers.length * 3];
});
H.check(Math.abs(got - want) <= 1e-6 * Math.abs(want) + 1e-4, `settled ${hdr[col]} at t=8.333 s matches mocap-clean --csv within float32 rounding (tol 1e-6 rel + 1e-4 mm)`, `${got} vs ${want}`);
H.check(external === 0, 'no network request from the report', external);
H.check(errors.length === 0, 'no page errors', errors.join('; '));
await b.close();
H.done();
