// bench/web/bench_body.mjs — panel (i), the body in 3D, in headless Debian chromium
// (--disable-gpu: software rasterising), 83 markers at 120 Hz (mocap-synth's upper body, fingers
// and surface markers), in the live page: mocapd + mocap-feed (real time, looping) + mocap-web.
//  1. panel (i) alone redrawn on every animation frame (mocap.animateBody), by colour mode;
//  2. the whole page's full redraws on every animation frame (mocap.animate), panel (i) included;
//  3. the page as a user has it: redraws as data arrives (mocap.fps);
//  4. the report of the same 83 markers: panel (i) alone without any message handling (the
//     drawing's own cost), playing and still.
// Prints redraws per second (target >= 50) and the CPU time per redraw from /proc: the renderer's
// main thread (script and canvas rasterising) and all of chromium's processes (compositing too);
// 1000 / main-thread ms is the rate one free core could sustain (the host is shared).
import path from 'node:path';
import fs from 'node:fs';
import os from 'node:os';
import * as H from '../../tests/web/harness.mjs';
import { chromiumCpu } from './cpu.mjs';

H.requireBrowser();
const cpu = () => chromiumCpu(process.pid);
const perDraw = (c0, c1, n) => `CPU per redraw: main thread ${((c1.main - c0.main) / n).toFixed(2)} ms, all chromium ${((c1.all - c0.all) / n).toFixed(2)} ms`;
const d = new H.Daemon();
await d.ready();
const csv = d.synth(path.join(d.dir, 'signer83.csv'), ['--duration', '30', '--markers', '83']);
const web = await d.web();
const feed = d.feed(csv, 'live83', ['--loop']);
const b = await H.browser();
const page = await b.newPage({ viewport: { width: 1400, height: 2000 } });
await page.goto(web.url);
await H.until(() => page.evaluate(() => window.mocap && window.mocap.recv.frame > 600 && mocap.drawn.i > 0), 30000);
const nm = await page.evaluate(() => mocap.body3d().drawn.length);
console.log(`live: 83 markers at 120 Hz, ${nm} drawn in panel (i)`);
for (const col of ['class', 'speed', 'r2']) {
  await page.selectOption('#b3col', col);
  const c0 = cpu();
  const fps = await page.evaluate(() => mocap.animateBody(4000));
  const c1 = cpu();
  const ms = await page.evaluate(() => mocap.panelMs.i);
  console.log(`panel (i) alone, colour ${col}: ${fps.toFixed(1)} redraws/s on animation frames (last redraw ${ms.toFixed(2)} ms script); ${perDraw(c0, c1, fps * 4)} (message handling included)`);
}
await page.selectOption('#b3col', 'class');
{
  const c0 = cpu();
  const fps = await page.evaluate(() => mocap.animate(4000));
  const c1 = cpu();
  console.log(`whole page, full redraws: ${fps.toFixed(1)} redraws/s on animation frames; ${perDraw(c0, c1, fps * 4)}; panel (i) ${(await page.evaluate(() => mocap.panelMs.i)).toFixed(2)} ms script`);
}
{
  const s = [];
  const c0 = cpu(), n0 = await page.evaluate(() => mocap.draws);
  for (let i = 0; i < 5; i++) { await H.sleep(1000); s.push(await page.evaluate(() => mocap.fps)); }
  const c1 = cpu(), n1 = await page.evaluate(() => mocap.draws);
  console.log(`live page as data arrives: ${s.join(' ')} redraws/s; ${perDraw(c0, c1, n1 - n0)}`);
}
feed.kill();
const out = path.join(d.dir, 'report83.html');
const { spawnSync } = await import('node:child_process');
const r = spawnSync(H.bin('mocap-clean'), ['--report', out, csv], { encoding: 'utf8' });
if (r.status !== 0) throw new Error(r.stderr);
const rp = await b.newPage({ viewport: { width: 1400, height: 2000 } });
await rp.goto('file://' + out);
await H.until(() => rp.evaluate(() => window.mocap && window.mocap.draws > 0), 30000);
for (const play of [false, true]) {
  if (play) await rp.click('#play');
  const c0 = cpu();
  const fps = await rp.evaluate(() => mocap.animateBody(4000));
  const c1 = cpu();
  const main = (c1.main - c0.main) / (fps * 4);
  console.log(`report, panel (i) alone${play ? ', playing' : ''}: ${fps.toFixed(1)} redraws/s on animation frames; ${perDraw(c0, c1, fps * 4)} (one free core: ${(1000 / Math.max(main, 0.01)).toFixed(0)} redraws/s)`);
}
console.log(`host: ${os.cpus().length} CPUs, load average ${os.loadavg().map(x => x.toFixed(2)).join(' ')}`);
await b.close();
H.stopAll();
