// bench/web/bench_load.mjs — the bridge under load, measured (moved from the test suite, which
// must not depend on how fast or loaded the host is; tests/web/test_load.mjs keeps the functional
// checks): one browser tab first; then ten reading
// clients plus one that subscribes to everything and never reads, twice:
//  A. the browser tab + 9 bare WebSocket readers (the bridge's load as 10 tabs, without a second
//     browser tab's CPU): the daemon's processing latency (stats latency_p50_ms, median over the
//     window) within 20 % (or 30 us: one wake-up that waits for a core on the 2-core test host;
//     90 us under ASan, which runs the daemon ~3x slower) of the one-tab run, every reader's
//     update rate within 20 %;
//  B. 10 real browser tabs (pages of the one headless chromium running the dashboard: the first
//     in the foreground, drawing; nine as chromium runs background tabs — document.hidden, no
//     animation frames, which headless chromium never does by itself — handling every message
//     without drawing): every tab's update rate within 20 % of the one-tab run and at most 5 % of
//     its messages dropped, and the daemon's latency as in A (0.1 ms allowance below 4 CPUs,
//     where chromium itself starves the daemon of a core at times). Chromium takes about 1.5 of the
//     2-core test host's cores for ten tabs (printed: CPU per process kind); on a quiet host the
//     daemon's p50 stays put (measured 0.045 -> 0.042 ms), but when other work keeps the host
//     busy its threads wait for a core (its own CPU stays 3-5 %): 0.19 -> 0.70 ms and 0.19 -> 2.1
//     ms measured at host load 12-16, and the tabs may fall to 80 frames/s.
// Both: the never-reading client's drops are counted, the bridge's memory stays bounded and the
// daemon drops nothing. B's tab rates are judged on hosts with 4 CPUs or more (printed on the
// 2-core hosts, where ten tabs starve each other), its daemon latency unless the host was
// overloaded by other work before B began (load average above 4 per core).
//
// "Update rate" is the data messages a tab handled per second — window.mocap.recv.frame, the
// live-tier frame messages parsed and stored (120/s for this stream), on the page's own clock —
// not its redraws per second (background tabs do not draw; the redraw rates are printed).
import path from 'node:path';
import fs from 'node:fs';
import os from 'node:os';
import * as H from '../../tests/web/harness.mjs';

H.requireBrowser();
const d = new H.Daemon();
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '30', '--markers', '20']);
const feed = d.feed(file, 'load', ['--loop']);
const b = await H.browser();
// background: the page as chromium runs a tab in the background (document.hidden, no animation
// frames), which headless chromium never does by itself; such a tab handles every message but
// does not draw (and does not subscribe to spectrum rows).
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
const tabs = [await page(false)];
await tabs[0].goto(web.url);
await H.until(() => tabs[0].evaluate(() => window.mocap.recv.frame > 240), 15000);
// every tab has caught up with what queued for it (in the bridge, the sockets and the browser)
// while it loaded: its newest frame (stream time) within 0.25 s of the newest any tab handled
const caughtUp = () => H.until(async () => {
  const t = await Promise.all(tabs.map(p => p.evaluate(() => mocap.lastT)));
  return t.every(x => x != null && x >= Math.max(...t) - 0.25);
}, 30000, 500);
await caughtUp();

// Counters of every tab at one moment: frames handled, the page's clock, drops the bridge counted
// for it, redraws.
const sample = () => Promise.all(tabs.map(p => p.evaluate(() =>
  ({ n: mocap.recv.frame, t: performance.now(), dropped: mocap.bridge ? mocap.bridge.dropped : 0, draws: mocap.draws }))));
// A window of `s` seconds: per tab frames/s and redraws/s, drops; the daemon's latency p50 (the
// median of its once-a-second stats as the first tab received them).
async function measure(s, readers = []) {
  const c0 = cpuByKind(), w0 = Date.now();
  const r0 = readers.map(r => r.count);
  const a = await sample();
  const lat = [];
  for (let i = 0; i < s; i++) {
    await H.sleep(1000);
    const st = await tabs[0].evaluate(() => window.mocap.lastStats);
    const x = st && st.streams.find(v => v.stream === 'load');
    if (x && x.latency_p50_ms != null) lat.push(x.latency_p50_ms);
  }
  const z = await sample();
  const c1 = cpuByKind(), wall = Date.now() - w0;
  const readerRates = readers.map((r, i) => (r.count - r0[i]) * 1000 / wall);
  lat.sort((u, v) => u - v);
  return {
    cpu: ['mocapd', 'mocap-web', 'mocap-feed', 'chromium', 'renderer_main'].map(k => `${k} ${((c1[k] - c0[k]) / wall * 100).toFixed(0)} %`).join(', ') +
      ' of one core',
    rate: a.map((x, i) => (z[i].n - x.n) * 1000 / (z[i].t - x.t)),
    readerRates,
    fps: a.map((x, i) => (z[i].draws - x.draws) * 1000 / (z[i].t - x.t)),
    dropped: a.map((x, i) => z[i].dropped - x.dropped),
    p50: lat[lat.length >> 1],
  };
}
// CPU time (ms) so far of this test's processes by kind: mocapd, mocap-web, mocap-feed, chromium
// (all its processes) and the renderers' main threads.
function cpuByKind() {
  const proc = {}, out = { mocapd: 0, 'mocap-web': 0, 'mocap-feed': 0, chromium: 0, renderer_main: 0 };
  for (const pid of fs.readdirSync('/proc').filter(x => /^\d+$/.test(x))) {
    try {
      const st = fs.readFileSync(`/proc/${pid}/stat`, 'utf8'), r = st.slice(st.lastIndexOf(')') + 2).split(' ');
      proc[pid] = { ppid: +r[1], cpu: (+r[11] + +r[12]) * 10 };
    } catch (e) { /* exited */ }
  }
  for (const pid in proc) {
    let a = +pid;
    while (a > 1 && a !== process.pid) a = proc[a] ? proc[a].ppid : 0;
    if (a !== process.pid || +pid === process.pid) continue;
    let cmd = '';
    try { cmd = fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8'); } catch (e) { continue; }
    const kind = /chromium/.test(cmd) ? 'chromium' : path.basename(cmd.split('\0')[0]);
    if (!(kind in out)) continue;
    out[kind] += proc[pid].cpu;
    if (/--type=renderer/.test(cmd)) {
      try {
        const st = fs.readFileSync(`/proc/${pid}/task/${pid}/stat`, 'utf8'), r = st.slice(st.lastIndexOf(')') + 2).split(' ');
        out.renderer_main += (+r[11] + +r[12]) * 10;
      } catch (e) { /* exited */ }
    }
  }
  return out;
}
const rss = () => { try { return +/VmRSS:\s+(\d+)/.exec(fs.readFileSync(`/proc/${web.pid}/status`, 'utf8'))[1]; } catch (e) { return NaN; } };
const f1 = v => v.toFixed(1);
const one = await measure(6);
console.log(`# one tab: ${f1(one.rate[0])} frames/s handled, ${f1(one.fps[0])} redraws/s, daemon latency p50 ${one.p50} ms, bridge RSS ${rss()} kB, tab dropped ${one.dropped[0]}; load ${os.loadavg()[0].toFixed(2)}`);
console.log(`#   CPU: ${one.cpu}`);

const stuck = await H.rawWs(web.url, { read: false });
stuck.send(JSON.stringify({ op: 'sub', topics: ['frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand', 'spectrum.load.RightHand'] }));
const within20 = x => x >= 0.8 * one.rate[0] && x <= 1.2 * one.rate[0];
// Under AddressSanitizer the daemon runs ~3x slower (p50 0.12 ms for one tab, 0.12 -> 0.16 ms
// measured with ten readers while other tests ran beside it), so a wake-up that waits for a core
// costs ~3x too: the absolute allowance there is 0.09 ms. Freed memory sits in ASan's quarantine
// (up to 256 MB), so the memory bound there allows the quarantine too.
const sanitized = (process.env.MOCAP_SANITIZE || 'none') !== 'none';
const slackMs = sanitized ? 0.09 : 0.03;
const latencyOk = m => m.p50 <= one.p50 * 1.2 || m.p50 - one.p50 <= slackMs;
const rssLimitKb = sanitized ? 200000 + 262144 : 200000;
const fewDrops = x => x <= 0.05 * one.rate[0] * 8 * 2;   // both tiers' frames over the 8 s window

// A. nine bare readers (what ten tabs ask of the bridge) next to the browser tab
const readers = [];
for (let i = 0; i < 9; i++) {
  const r = await H.rawWs(web.url, { countOnly: '{"topic":"frame.load"' });
  r.send(JSON.stringify({ op: 'sub', topics: ['stream.', 'frame.load', 'settled.load', 'bands.load', 'event.', 'stats', 'spectrum.load.LeftHand'] }));
  readers.push(r);
}
await H.until(() => readers.every(r => r.count > 60), 20000);
await H.sleep(1000);
const A = await measure(8, readers);
let bridge = await tabs[0].evaluate(() => window.mocap.bridge);
console.log(`# A. browser tab + 9 bare readers + 1 never reading: frames/s ${f1(A.rate[0])} (readers ${A.readerRates.map(x => x.toFixed(0)).join(' ')}), ` +
  `daemon latency p50 ${A.p50} ms, bridge RSS ${rss()} kB, tabs ${bridge.tabs}, dropped over all tabs ${bridge.dropped_all_tabs}; load ${os.loadavg()[0].toFixed(2)}`);
console.log(`#   CPU: ${A.cpu}`);
H.check(bridge.tabs === 11, 'A: the bridge serves 11 tabs', bridge.tabs);
H.check(latencyOk(A), `A: daemon latency p50 within 20 % (or ${slackMs} ms) of the one-tab run`, `${A.p50} vs ${one.p50} ms`);
H.check(within20(A.rate[0]) && A.readerRates.every(within20), 'A: every reader\'s update rate within 20 % of the one-tab run',
  `${f1(A.rate[0])}, ${A.readerRates.map(f1).join(', ')} vs ${f1(one.rate[0])} frames/s`);
H.check(fewDrops(A.dropped[0]), 'A: the browser tab lost at most 5 % of its messages', A.dropped[0]);
for (const r of readers) r.close();

// B. the nine readers replaced by nine browser tabs (background)
// nine pages first, then all load the dashboard at once (one by one took minutes on a loaded host)
const tOpen = Date.now(), loadB = os.loadavg()[0];
const later = [];
for (let i = 1; i < 10; i++) later.push(await page(true));
await Promise.all(later.map(p => p.goto(web.url)));
tabs.push(...later);
await H.until(async () => (await sample()).every(x => x.n > 120), 60000);
const caught = await caughtUp();
console.log(`# B. nine background tabs loaded and caught up after ${Date.now() - tOpen} ms${caught ? '' : ' (still catching up)'}`);
await H.sleep(1500);
const B = await measure(8);
const rssB = rss();
bridge = await tabs[0].evaluate(() => window.mocap.bridge);
console.log(`# B. 10 browser tabs + 1 never reading: frames/s handled ${B.rate.map(f1).join(' ')}; redraws/s ${B.fps.map(x => x.toFixed(0)).join(' ')}; ` +
  `daemon latency p50 ${B.p50} ms; bridge RSS ${rssB} kB, tabs ${bridge.tabs}, dropped over all tabs ${bridge.dropped_all_tabs}; load ${os.loadavg()[0].toFixed(2)}`);
console.log(`#   CPU: ${B.cpu}`);
H.check(bridge.tabs === 11, 'B: the bridge serves 11 tabs (10 browser tabs + the never-reading client)', bridge.tabs);
// Ten browser tabs need ~1.5-1.7 cores of chromium. On a host with fewer than 4 CPUs (the 2-core
// CI and dev hosts) the tabs themselves then starve: all ten handled 119.9-120.2/s in a quiet
// standalone run, but 78-81/s with chromium at 163 % in a full-suite run at load 2.3, so there the
// tabs' rates and drops are printed, not judged — the bridge's own fan-out to ten clients is
// judged in A on every host. The daemon's latency in B is judged unless the host was already
// overloaded by other work (load average above 4 per core) before B began.
const cpus = os.cpus().length;
if (cpus >= 4) {
  H.check(B.rate.every(within20), 'B: every browser tab\'s update rate within 20 % of the one-tab run',
    `${B.rate.map(f1).join(', ')} vs ${f1(one.rate[0])} frames/s`);
  H.check(B.dropped.every(fewDrops), 'B: every browser tab lost at most 5 % of its messages', `${B.dropped.join(' ')} (one-tab run: ${one.dropped[0]})`);
} else {
  console.log(`# B: tab rates ${B.rate.every(within20) ? 'within' : 'NOT within'} 20 % of the one-tab run, drops ${B.dropped.every(fewDrops) ? 'within' : 'NOT within'} 5 % — printed, not asserted on ${cpus} CPUs (asserted from 4)`);
}
// With fewer than 4 CPUs chromium's ~1.6 cores for the ten tabs leave the daemon's threads
// waiting for a core now and then even on a quiet host (a CI run: 0.034 -> 0.069 ms at load
// ~2), so there the allowance is 0.1 ms — three such waits; still far below what per-tab work
// in the daemon would cost (milliseconds).
const slackB = cpus >= 4 ? slackMs : Math.max(slackMs, 0.1);
const latencyOkB = m => m.p50 <= one.p50 * 1.2 || m.p50 - one.p50 <= slackB;
if (loadB > 4 * cpus || sanitized) {
  console.log(`# B: daemon latency NOT ASSERTED: ${sanitized ? 'sanitizer build' : `host load ${loadB.toFixed(1)} on ${cpus} CPUs before the nine tabs (limit ${4 * cpus})`}: ${B.p50} vs ${one.p50} ms`);
} else {
  H.check(latencyOkB(B), `B: daemon latency p50 within 20 % (or ${slackB} ms) of the one-tab run`, `${B.p50} vs ${one.p50} ms`);
}
H.check(bridge.dropped_all_tabs > 0, 'the never-reading client\'s drops are counted', bridge.dropped_all_tabs);
H.check(rssB < rssLimitKb, `bridge memory stays bounded (< ${rssLimitKb / 1000} MB RSS${sanitized ? ', ASan quarantine included' : ''})`, rssB + ' kB');
const stats = await tabs[0].evaluate(() => window.mocap.lastStats.streams.find(v => v.stream === 'load'));
H.check(stats.dropped === 0, 'the daemon dropped nothing (publish high-water mark)', stats.dropped);
H.check(!!d.ctl('streams').streams.find(s => s.stream === 'load'), 'the stream is listed by the daemon');
stuck.close();
feed.kill();
await b.close();
H.done();
