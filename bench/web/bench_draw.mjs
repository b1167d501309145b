// bench/web/bench_draw.mjs — drawing rate of the dashboard in headless Debian chromium
// (--disable-gpu: software rasterising), 58 markers at 120 Hz:
//  1. the report of a 60 s recording (the page holds 60 s x 58 markers of every series),
//     full redraws on every animation frame, windows 10 s / 60 s;
//  2. live: mocapd + mocap-feed (real time) + mocap-web, the page redrawing as data arrives,
//     measured once it holds 60 s of history, windows 20 s / 60 s.
// Prints redraws per second (target >= 50 on a laptop-class machine) and, because the host may be
// shared, the CPU time per redraw from /proc: the renderer's main thread (script, canvas
// rasterising: what limits the rate) and all of chromium's processes (compositing included);
// 1000 / main-thread ms is the rate the page could sustain on one free core.
import path from 'node:path';
import fs from 'node:fs';
import os from 'node:os';
import { spawnSync } from 'node:child_process';
import * as H from '../../tests/web/harness.mjs';
import { chromiumCpu } from './cpu.mjs';

H.requireBrowser();

const perDraw = (c0, c1, n) => `CPU per redraw: main thread ${((c1.main - c0.main) / n).toFixed(1)} ms, all chromium ${((c1.all - c0.all) / n).toFixed(1)} ms`;
const d = new H.Daemon();
await d.ready();
const csv = d.synth(path.join(d.dir, 'signer58.csv'), ['--duration', '60', '--markers', '58']);
const out = path.join(d.dir, 'report.html');
let t = Date.now();
const r = spawnSync(H.bin('mocap-clean'), ['--report', out, csv], { encoding: 'utf8' });
if (r.status !== 0) throw new Error(r.stderr);
console.log(`report: 60 s x 58 markers at 120 Hz -> ${(fs.statSync(out).size / 1e6).toFixed(1)} MB in ${Date.now() - t} ms`);
const b = await H.browser();
const cpu = () => chromiumCpu(process.pid);
const page = await b.newPage({ viewport: { width: 1400, height: 1750 } });
t = Date.now();
await page.goto('file://' + out);
await H.until(() => page.evaluate(() => window.mocap && window.mocap.draws > 0), 30000);
console.log(`report: loaded and first drawn in ${Date.now() - t} ms`);
for (const w of ['10', '60']) {
  await page.selectOption('#win', w);
  const c0 = cpu();
  const fps = await page.evaluate(() => mocap.animate(4000));
  const c1 = cpu();
  const ms = await page.evaluate(() => mocap.benchDraw(20));
  console.log(`report, ${w} s window: ${fps.toFixed(1)} redraws/s on animation frames, ${ms.toFixed(1)} ms script per redraw; ${perDraw(c0, c1, fps * 4)}`);
}
await page.close();

const web = await d.web();
const feed = d.feed(csv, 'live58', ['--loop']);
const live = await b.newPage({ viewport: { width: 1400, height: 1750 } });
await live.goto(web.url);
await H.until(() => live.evaluate(() => window.mocap.recv.spectrum > 5), 20000);
// the page's rings full: 60 s of every marker's history held (the feed is real time)
const held = await H.until(async () => { const s = await live.evaluate(() => mocap.historyS()); return s >= 59.9 ? s : 0; }, 90000, 500);
console.log(`live: ${held ? held.toFixed(1) : 'less than 60'} s x 58 markers of history held`);
for (const w of ['20', '60']) {
  await live.selectOption('#win', w);
  await H.sleep(1500);
  const s = [];
  const c0 = cpu(), n0 = await live.evaluate(() => window.mocap.draws);
  for (let i = 0; i < 5; i++) { await H.sleep(1000); s.push(await live.evaluate(() => window.mocap.fps)); }
  const c1 = cpu(), n1 = await live.evaluate(() => window.mocap.draws);
  const m = await live.evaluate(() => ({ f: mocap.recv.frame, drop: mocap.bridge && mocap.bridge.dropped }));
  console.log(`live, ${w} s window: ${s.join(' ')} redraws/s (frames received ${m.f}, dropped by the bridge ${m.drop}); ` +
    `${perDraw(c0, c1, n1 - n0)} (message handling included)`);
}
console.log(`host: ${os.cpus().length} CPUs, load average ${os.loadavg().map(x => x.toFixed(2)).join(' ')}`);
feed.kill();
await b.close();
H.stopAll();
