// tests/web/test_load.mjs — the bridge under load, functionally: one browser tab, then nine bare
// WebSocket readers and one client that subscribes to everything and never reads, then nine more
// browser tabs (run as chromium runs background tabs: document.hidden, no animation frames).
// Checks: the bridge serves every client, every reader and every tab keeps receiving the stream's
// frames, the never-reading client's drops are counted (its queue is bounded, nobody waits for
// it), the bridge's memory stays bounded, the daemon drops nothing. Every wait is on an event
// (a counter reaching a value), never on elapsed time; rates and latencies are not judged here —
// they depend on the host: bench/web/bench_load.mjs (`meson test --benchmark web-load`) measures
// them against the one-tab run.
import path from 'node:path';
import fs from 'node:fs';
import * as H from './harness.mjs';

H.requireBrowser();
const d = new H.Daemon();
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '30', '--markers', '20']);
const feed = d.feed(file, 'load', ['--loop']);
const b = await H.browser();
const page = async background => {
  const p = await b.newPage({ viewport: { width: 1000, height: 700 } });
  if (background) {
    await p.addInitScript(() => {
      Object.defineProperty(Document.prototype, 'hidden', { get: () => true });
      Object.defineProperty(Document.prototype, 'visibilityState', { get: () => 'hidden' });
      window.requestAnimationFrame = () => 0;
    });
  }
  return p;
};
const WAIT = 120000;   // generous upper bounds for a loaded host; the waits end on the event
const tabs = [await page(false)];
await tabs[0].goto(web.url);
H.check(!!await H.until(() => tabs[0].evaluate(() => window.mocap.recv.frame > 240), WAIT), 'the first tab receives frames');
const frames = () => Promise.all(tabs.map(p => p.evaluate(() => mocap.recv.frame)));
const bridge = () => tabs[0].evaluate(() => window.mocap.bridge);
// every tab handles `more` further frames
const allMore = async more => { const f0 = await frames(); return H.until(async () => (await frames()).every((x, i) => x >= f0[i] + more), WAIT, 200); };

const stuck = await H.rawWs(web.url, { read: false });
stuck.send(JSON.stringify({ op: 'sub', topics: ['frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand', 'spectrum.load.RightHand'] }));
const readers = [];
for (let i = 0; i < 9; i++) {
  const r = await H.rawWs(web.url, { countOnly: '{"topic":"frame.load"' });
  r.send(JSON.stringify({ op: 'sub', topics: ['stream.', 'frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand'] }));
  readers.push(r);
}
const tabsA = await H.until(async () => { const x = await bridge(); return x && x.tabs === 11 ? x : null; }, WAIT, 200);
H.check(!!tabsA, 'A: the bridge serves 11 clients (the tab, 9 readers, the never-reading one)', tabsA && tabsA.tabs);
H.check(!!await H.until(() => readers.every(r => r.count > 240), WAIT, 200), 'A: every bare reader receives the frames', readers.map(r => r.count).join(' '));
H.check(!!await allMore(240), 'A: the browser tab keeps receiving frames beside them');
for (const r of readers) r.close();

// B. nine browser tabs (background) instead of the readers
const later = [];
for (let i = 1; i < 10; i++) later.push(await page(true));
await Promise.all(later.map(p => p.goto(web.url)));
tabs.push(...later);
H.check(!!await H.until(async () => (await frames()).every(x => x > 120), WAIT, 200), 'B: all ten browser tabs receive frames');
const tabsB = await H.until(async () => { const x = await bridge(); return x && x.tabs === 11 ? x : null; }, WAIT, 200);
H.check(!!tabsB, 'B: the bridge serves 11 clients (10 browser tabs + the never-reading one)', tabsB && tabsB.tabs);
H.check(!!await allMore(240), 'B: every tab keeps receiving frames');
const drops = await H.until(async () => { const x = await bridge(); return x && x.dropped_all_tabs > 0 ? x.dropped_all_tabs : 0; }, WAIT, 200);
H.check(drops > 0, 'the never-reading client\'s drops are counted (its queue is bounded)', drops);
const sanitized = (process.env.MOCAP_SANITIZE || 'none') !== 'none';
const rssLimitKb = sanitized ? 200000 + 262144 : 200000;   // ASan keeps freed memory in quarantine
const rss = +/VmRSS:\s+(\d+)/.exec(fs.readFileSync(`/proc/${web.pid}/status`, 'utf8'))[1];
H.check(rss < rssLimitKb, `bridge memory stays bounded (< ${rssLimitKb / 1000} MB RSS)`, rss + ' kB');
const stats = await H.until(() => tabs[0].evaluate(() => window.mocap.lastStats && window.mocap.lastStats.streams.find(v => v.stream === 'load')), WAIT, 200);
H.check(stats && stats.dropped === 0, 'the daemon dropped nothing (publish high-water mark)', stats && stats.dropped);
H.check(!!d.ctl('streams').streams.find(s => s.stream === 'load'), 'the stream is listed by the daemon');
stuck.close();
feed.kill();
await b.close();
H.done();
