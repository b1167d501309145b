// tests/web/test_load.mjs — the bridge under load: one tab first, then 10 tabs plus a client that
// subscribes to everything and never reads. The daemon's processing latency (stats
// latency_p50_ms) and the first tab's update rate (frame messages per second) must stay within
// 20 % of the one-tab run (latency: or within 0.1 ms, the timer noise floor on a busy host); the
// never-reading client's drops are counted, and the bridge's memory stays bounded.
import path from 'node:path';
import fs from 'node:fs';
import * as H from './harness.mjs';

H.skipWithoutBrowser();
const d = new H.Daemon();
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '30', '--markers', '20']);
const feed = d.feed(file, 'load', ['--loop']);
const b = await H.browser();
const open = async () => {
  const p = await b.newPage({ viewport: { width: 1000, height: 700 } });
  await p.goto(web.url);
  return p;
};
const tab1 = await open();
await H.until(() => tab1.evaluate(() => window.mocap.recv.frame > 240), 15000);

// A window of `s` seconds: frames/s seen by tab1, daemon latency p50 (median of its stats).
async function measure(s) {
  const f0 = await tab1.evaluate(() => window.mocap.recv.frame), t0 = Date.now();
  const d0 = (await tab1.evaluate(() => window.mocap.bridge)).dropped;
  const lat = [];
  for (let i = 0; i < s; i++) {
    await H.sleep(1000);
    const st = await tab1.evaluate(() => window.mocap.lastStats);
    const x = st && st.streams.find(v => v.stream === 'load');
    if (x && x.latency_p50_ms != null) lat.push(x.latency_p50_ms);
  }
  const f1 = await tab1.evaluate(() => window.mocap.recv.frame);
  lat.sort((a, b) => a - b);
  const d1 = (await tab1.evaluate(() => window.mocap.bridge)).dropped;
  return { rate: (f1 - f0) * 1000 / (Date.now() - t0), p50: lat[lat.length >> 1], dropped: d1 - d0 };
}
const rss = () => { try { return +/VmRSS:\s+(\d+)/.exec(fs.readFileSync(`/proc/${web.pid}/status`, 'utf8'))[1]; } catch (e) { return NaN; } };
const one = await measure(6);
console.log(`# one tab: ${one.rate.toFixed(1)} frames/s, daemon latency p50 ${one.p50} ms, bridge RSS ${rss()} kB, tab dropped ${one.dropped}`);

const stuck = await H.rawWs(web.url, { read: false });
stuck.send(JSON.stringify({ op: 'sub', topics: ['frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand', 'spectrum.load.RightHand'] }));
// Nine more tabs that read everything they subscribe to (bare WebSocket clients: one browser on a
// 2-core test machine cannot run ten dashboards at 120 Hz, and the browser's CPU is not what this
// measures), so 10 reading tabs in all.
const readers = [];
for (let i = 0; i < 9; i++) {
  const r = await H.rawWs(web.url, { countOnly: '{"topic":"frame.load"' });
  r.send(JSON.stringify({ op: 'sub', topics: ['stream.', 'frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand'] }));
  readers.push(r);
}
const frames = r => r.count;
await H.until(() => readers.every(r => frames(r) > 60), 20000);
await H.sleep(1000);
const r0 = readers.map(frames), rt0 = Date.now();
const many = await measure(8);
const readerRates = readers.map((r, i) => (frames(r) - r0[i]) * 1000 / (Date.now() - rt0));
const rssMany = rss();
const rates = readerRates;
const bridge = await tab1.evaluate(() => window.mocap.bridge);
console.log(`# 10 tabs + 1 never reading: ${many.rate.toFixed(1)} frames/s (other tabs ${readerRates.map(x => x.toFixed(0)).join(' ')}), daemon latency p50 ${many.p50} ms, bridge RSS ${rssMany} kB, tabs ${bridge.tabs}, dropped over all tabs ${bridge.dropped_all_tabs}`);
H.check(bridge.tabs === 11, 'the bridge serves 11 tabs', bridge.tabs);
H.check(many.rate >= 0.8 * one.rate && many.rate <= 1.2 * one.rate, 'tab update rate within 20 % of the one-tab run',
  `${many.rate.toFixed(1)} vs ${one.rate.toFixed(1)} frames/s`);
H.check(many.p50 <= one.p50 * 1.2 || many.p50 - one.p50 <= 0.1, 'daemon latency p50 within 20 % (or 0.1 ms) of the one-tab run', `${many.p50} vs ${one.p50} ms`);
// the browser tab drops only what it is itself too slow to read (a busy 2-core host)
H.check(many.dropped <= 0.05 * many.rate * 8 * 2, 'the browser tab lost at most 5 % of its messages while loaded',
  `${many.dropped} (one-tab run: ${one.dropped})`);
H.check(bridge.dropped_all_tabs > 0, 'the never-reading client\'s drops are counted', bridge.dropped_all_tabs);
H.check(rssMany < 200000, 'bridge memory stays bounded (< 200 MB RSS)', rssMany + ' kB');
const st = d.ctl('streams').streams.find(s => s.stream === 'load');
const stats = await tab1.evaluate(() => window.mocap.lastStats.streams.find(v => v.stream === 'load'));
H.check(stats.dropped === 0, 'the daemon dropped nothing (publish high-water mark)', stats.dropped);
H.check(readerRates.every(x => x >= 0.8 * one.rate && x <= 1.2 * one.rate), 'the other tabs\' update rates within 20 % too',
  readerRates.map(x => x.toFixed(1)).join(', '));
H.check(!!st, 'the stream is listed by the daemon');
for (const r of readers) r.close();
stuck.close();
feed.kill();
await b.close();
H.done();
