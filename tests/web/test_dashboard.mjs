// tests/web/test_dashboard.mjs — the live dashboard end to end in Debian's chromium: mocapd on
// ipc://, a synthetic recording replayed by mocap-feed, mocap-web on a free loopback port.
// Checks: every panel receives data (window.mocap counters), the heatmap is not blank, choosing
// another marker moves the daemon's spectrum subscription, the cut-off slider changes the next
// stream message, killing the feeder shows the stream ending in the event log; drawing rate.
// Screenshots go to the artifacts directory (doc/dashboard.png is made from the first one).
import path from 'node:path';
import fs from 'node:fs';
import * as H from './harness.mjs';

H.requireBrowser();
const d = new H.Daemon({ idle_timeout_s: 2 });
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '120', '--markers', '20', '--seed', '3']);
const b = await H.browser();
const page = await b.newPage({ viewport: { width: 1400, height: 2000 } });
const pageErrors = [];
page.on('pageerror', e => pageErrors.push(e.message));
await page.goto(web.url);
await H.until(() => page.evaluate(() => window.mocap && window.mocap.ws === 'open'), 5000);
const feed = d.feed(file, 'sig');
const M = () => page.evaluate(() => JSON.parse(JSON.stringify({ recv: mocap.recv, drawn: mocap.drawn, marker: mocap.marker,
  stream: mocap.stream, subs: mocap.subs, heatRows: mocap.heatRows, fps: mocap.fps, events: mocap.events, lastStream: mocap.lastStream,
  bridge: mocap.bridge, errors: mocap.errors })));

// 1. every panel receives data: wait for a full SDFT window (4 s) and some spectrum rows
await H.until(async () => { const m = await M(); return m.recv.spectrum > 15 && m.recv.settled > 50 && m.recv.stats > 0; }, 20000);
// a redraw after all of that arrived
const d0 = await page.evaluate(() => mocap.draws);
await H.until(() => page.evaluate(x => mocap.draws > x + 1, d0), 10000);
let m = await M();
H.check(m.stream === 'sig', 'the page picked the stream', m.stream);
for (const k of ['stream', 'frame', 'settled', 'bands', 'spectrum', 'event', 'stats'])
  H.check(m.recv[k] > 0, `received ${k} messages`, m.recv[k]);
for (const p of ['a', 'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i'])
  H.check(m.drawn[p] > 0, `panel (${p}) drew data`, m.drawn[p]);
const ink = await page.evaluate(() => mocap.heatInk());
H.check(ink > 0.2, 'heatmap canvas is not blank (fraction of inked pixels > 0.2)', ink.toFixed(3));
H.check(m.events.some(e => e.kind === 'start'), 'event log shows the stream start');
await page.screenshot({ path: path.join(H.ART, 'dashboard.png'), fullPage: true });

// drawing rate while the stream runs at 120 Hz x 20 markers: rAF-driven redraws per second
const dr0 = await page.evaluate(() => mocap.draws);
const redrew = await H.until(() => page.evaluate(x => mocap.draws >= x + 20 ? mocap.draws - x : 0, dr0), 20000);
const perDraw = await page.evaluate(() => mocap.benchDraw(30));
console.log(`# drawing: ${(await M()).fps} redraws/s (rAF), full redraw ${perDraw.toFixed(2)} ms (bench/web: web-draw measures it)`);
H.check(redrew >= 20, 'the page redraws while data arrives (20 more redraws)', redrew);

// 2. another marker: the daemon's spectrum subscription moves
const before = d.ctl('streams').streams.find(s => s.stream === 'sig');
const first = m.marker;
const other = before.markers.find(x => x !== first && /Head/.test(x)) || before.markers[0];
await page.selectOption('#marker', String(before.markers.indexOf(other)));
const moved = await H.until(() => {
  const s = d.ctl('streams').streams.find(x => x.stream === 'sig');
  return s && s.spectrum.includes(other) && !s.spectrum.includes(first) ? s : null;
}, 5000);
H.check(!!moved, `spectrum subscription moved ${first} -> ${other}`, moved ? JSON.stringify(moved.spectrum) : JSON.stringify(before.spectrum));
const nSpec = (await M()).recv.spectrum;
await H.until(async () => (await M()).recv.spectrum > nSpec + 3, 3000);
m = await M();
H.check(m.marker === other && m.recv.spectrum > nSpec, 'spectrum rows of the new marker arrive', m.recv.spectrum - nSpec);

// 2b. panel (i): the live body is drawn; a click on a marker's dot chooses it, and the daemon's
// spectrum subscription moves as with the list (the dot moves with the live data and the view
// refits: the click is where it was drawn last, the pick radius is 10 px, so on a slow machine a
// redraw between reading the place and the mouse-up can move the dot away; the click is then
// made again at the new place until the page has chosen the marker)
const b3 = await page.evaluate(() => mocap.body3d());
H.check(b3.drawn.length === 20 && b3.tier === 'live', 'panel (i) draws all 20 live markers', b3.drawn.length);
const pick = 'Hips';
let clicks = 0;
await H.until(async () => {
  const at = await page.evaluate(n => { const r = document.getElementById('pi-c').getBoundingClientRect(), p = mocap.bodyScreen(n); return p && [r.left + p[0], r.top + p[1]]; }, pick);
  if (!at) return false;
  clicks++;
  await page.mouse.click(at[0], at[1]);
  return page.evaluate(n => mocap.marker === n, pick);
}, 30000, 200);
console.log(`# panel (i): ${clicks} click(s) on ${pick}'s dot`);
const moved3 = await H.until(() => {
  const s = d.ctl('streams').streams.find(x => x.stream === 'sig');
  return s && s.spectrum.includes(pick) && !s.spectrum.includes(other) ? s : null;
}, 5000);
H.check(!!moved3 && (await M()).marker === pick, `a click on ${pick}'s dot in panel (i) chooses it and moves the spectrum subscription`, moved3 ? JSON.stringify(moved3.spectrum) : (await M()).marker);
await page.selectOption('#marker', String(before.markers.indexOf(other)));
const back = await H.until(() => { const s = d.ctl('streams').streams.find(x => x.stream === 'sig'); return s && s.spectrum.includes(other) ? s : null; }, 5000);
H.check(!!back && (await M()).marker === other, `the marker list chooses ${other} again`, (await M()).marker);
m = await M();

// 3. the cut-off slider: the next stream message carries the new cut-off
const idx = before.markers.indexOf(other);
const oldFc = m.lastStream.cutoff_hz[idx];
const want = oldFc === 3.5 ? 3.0 : 3.5;
const nStream = m.recv.stream;
await page.evaluate(v => mocap.setCutoff(v), want);
const got = await H.until(async () => {
  const x = await M();
  // (a stream message also comes with every re-subscription: wait for one with the change)
  return x.recv.stream > nStream && x.lastStream.stream === 'sig' && Math.abs(x.lastStream.cutoff_hz[idx] - want) < 1e-9 ? x.lastStream : null;
}, 5000);
H.check(got && Math.abs(got.cutoff_hz[idx] - want) < 1e-9, `next stream message has cutoff_hz ${want} (was ${oldFc})`,
  got ? got.cutoff_hz[idx] : 'no stream message');
const cfg = d.ctl('config', 'get', 'sig', other);
H.check(cfg.ok && Math.abs(cfg.cutoff_hz - want) < 1e-9, 'the daemon reports the new cut-off', cfg.cutoff_hz);
await page.screenshot({ path: path.join(H.ART, 'dashboard-cutoff.png'), fullPage: true });

// 3b. the class picker: the marker's class changes in the daemon (control call through the bridge)
await page.selectOption('#cls', 'hand');
const cls = await H.until(() => { const c = d.ctl('config', 'get', 'sig', other); return c.ok && c.class === 'hand' ? c : null; }, 5000);
H.check(!!cls, `the class picker changed ${other}'s class to hand in the daemon`, cls ? cls.class + ', ' + cls.cutoff_hz + ' Hz' : 'unchanged');

// 4. kill the feeder: the stream ends (idle timeout 2 s) and the event log says so
feed.kill('SIGKILL');
const ended = await H.until(async () => (await M()).events.find(e => e.kind === 'end' && e.stream === 'sig'), 8000);
H.check(!!ended, 'event log shows the stream ending after the feeder was killed', ended ? ended.detail : '');
const logText = await page.textContent('#log');
H.check(/sig end/.test(logText), 'the end event is visible in the log panel');
await page.screenshot({ path: path.join(H.ART, 'dashboard-ended.png'), fullPage: true });
H.check(pageErrors.length === 0, 'no page errors', pageErrors.join('; '));

if (process.env.MOCAP_WEB_DOC_PNG) fs.copyFileSync(path.join(H.ART, 'dashboard.png'), process.env.MOCAP_WEB_DOC_PNG);
await b.close();
H.done();
