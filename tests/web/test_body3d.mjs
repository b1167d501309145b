// tests/web/test_body3d.mjs — panel (i), the body in 3D, in the report (mocap-clean --report)
// opened from disk in Debian's chromium. Fixtures written here: a still pose of 12 markers at
// 100 Hz for 3 s, once Y-up and once Z-up (the same body: Z-up (x, y, z) = Y-up (x, -z, y));
// LeftHand is missing from 1.5 s on (longer than a fillable gap), RightHand for 5 frames at 0.5 s
// (gap-filled). A still pose comes out of both tiers as it went in (the filters start at steady
// state), so the expected pixel of a marker is computed here from the fixture's numbers and the
// projection the page states (centroid recomputed here; yaw, pitch, up -> rotation recomputed
// here; the scale taken from the page). Checks: the dots are inked where the projection puts
// them, a click on a dot chooses that marker for every panel, dragging turns the picture,
// double-click resets, both fixtures stand upright (head above hips) and look the same, the flip
// control turns the body upside down, a missing marker is not drawn, a gap-filled one is drawn
// as a ring, play moves the time and pause stops it.
import path from 'node:path';
import fs from 'node:fs';
import { spawnSync } from 'node:child_process';
import * as H from './harness.mjs';

H.requireBrowser();
const dir = H.tmpDir('mocap-body3d-');
const POSE = {   // Y-up, mm
  Hips: [0, 1000, 0], Spine: [0, 1200, 10], Neck: [0, 1450, 0], Head: [0, 1600, 20],
  LeftShoulder: [150, 1400, 0], LeftArm: [200, 1350, 0], LeftForeArm: [230, 1100, 60], LeftHand: [240, 900, 120],
  RightShoulder: [-150, 1400, 0], RightArm: [-200, 1350, 0], RightForeArm: [-230, 1100, 60], RightHand: [-240, 900, 120],
};
const NAMES = Object.keys(POSE), RATE = 100, N = 300;
const zup = p => [p[0], -p[2], p[1]];
const present = (name, i) => !(name === 'LeftHand' && i >= 150) && !(name === 'RightHand' && i >= 50 && i < 55);
function fixture(file, conv) {
  const rows = ['time,' + NAMES.map(n => `${n}_x,${n}_y,${n}_z`).join(',')];
  for (let i = 0; i < N; i++)
    rows.push([(i / RATE).toFixed(4), ...NAMES.map(n => present(n, i) ? conv(POSE[n]).join(',') : ',,')].join(','));
  fs.writeFileSync(file, rows.join('\n') + '\n');
  const out = file.replace(/\.csv$/, '.html');
  const r = spawnSync(H.bin('mocap-clean'), ['--report', out, file], { encoding: 'utf8' });
  H.check(r.status === 0, `mocap-clean --report ${path.basename(file)}`, r.stderr.trim());
  return out;
}
const yFile = fixture(path.join(dir, 'yup.csv'), p => p), zFile = fixture(path.join(dir, 'zup.csv'), zup);

// the projection as body3d.js documents it, recomputed here
const BASIS = { y: [1, 0, 0, 0, 1, 0, 0, 0, 1], z: [1, 0, 0, 0, 0, 1, 0, -1, 0], '-y': [-1, 0, 0, 0, -1, 0, 0, 0, 1], '-z': [-1, 0, 0, 0, 0, -1, 0, -1, 0] };
function rotation(v) {
  const B = BASIS[v.up], R = [], cy = Math.cos(v.yaw), sy = Math.sin(v.yaw), cp = Math.cos(v.pitch), sp = Math.sin(v.pitch);
  for (let a = 0; a < 3; a++) {
    const X = B[a], U = B[3 + a], D = B[6 + a], x1 = X * cy + D * sy, d1 = -X * sy + D * cy;
    R[a] = x1; R[3 + a] = U * cp - d1 * sp; R[6 + a] = U * sp + d1 * cp;
  }
  return R;
}
// expected CSS pixel of a marker at frame i (fixture positions through conv; the centre: the
// centroid of the markers the page drew, gap-filled ones at their filled = still position)
function expected(v, name, i, conv) {
  const c = [0, 0, 0];
  let n = 0;
  for (const m of v.drawn) { const p = conv(POSE[m]); c[0] += p[0]; c[1] += p[1]; c[2] += p[2]; n++; }
  c[0] /= n; c[1] /= n; c[2] /= n;
  const R = rotation(v), p = conv(POSE[name]), d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
  return { x: v.cx + v.s * (R[0] * d[0] + R[1] * d[1] + R[2] * d[2]), y: v.cy - v.s * (R[3] * d[0] + R[4] * d[1] + R[5] * d[2]), c };
}

const b = await H.browser();
const ctx = await b.newContext({ viewport: { width: 1400, height: 2000 } });
const errors = [];
async function open(file) {
  const page = await ctx.newPage();
  page.on('pageerror', e => errors.push(e.message));
  await page.goto('file://' + file);
  await H.until(() => page.evaluate(() => window.mocap && window.mocap.draws > 0), 10000);
  return page;
}
const view = page => page.evaluate(() => mocap.body3d());
// show frame i (the view end at its time) and wait for the redraw that shows it
async function showFrame(page, i) {
  await page.evaluate(u => mocap.setViewEnd(u), (i + 0.5) / (N - 1));   // frame i's time plus half a frame
  return H.until(async () => { const v = await view(page); return v.t !== null && Math.abs(v.t - i / RATE) < 1e-9 ? v : null; }, 10000, 50);
}
// the RGBA of canvas pixel (x, y) (CSS px)
const pixel = (page, x, y) => page.evaluate(([x, y]) => {
  const c = document.getElementById('pi-c'), d = window.devicePixelRatio || 1;
  return Array.from(c.getContext('2d').getImageData(Math.round(x * d), Math.round(y * d), 1, 1).data);
}, [x, y]);
const near = (p, css, tol) => { const n = parseInt(css.slice(1), 16); return Math.abs(p[0] - (n >> 16)) <= tol && Math.abs(p[1] - (n >> 8 & 255)) <= tol && Math.abs(p[2] - (n & 255)) <= tol; };
const white = p => p[0] > 235 && p[1] > 235 && p[2] > 235;
const canvasBox = page => page.evaluate(() => { const r = document.getElementById('pi-c').getBoundingClientRect(); return { x: r.left, y: r.top }; });

// 1. Y-up: expected pixels of two markers, from the same projection
const py = await open(yFile);
let v = await showFrame(py, 100);
H.check(!!v && v.up === 'y', 'Y-up file: the up axis found is y', v && v.up);
H.check(v.drawn.length === 12, 'frame 100: all 12 markers drawn', v.drawn.length);
for (const [name, col] of [['Head', '#911eb4'], ['LeftForeArm', '#b8860b']]) {
  const e = expected(v, name, 100, p => p);
  const got = await py.evaluate(n => mocap.bodyScreen(n), name);
  H.check(got && Math.hypot(got[0] - e.x, got[1] - e.y) < 0.5, `${name}: the page projects it where the projection puts it (tol 0.5 px)`, got && `${got.map(x => x.toFixed(1))} vs ${e.x.toFixed(1)},${e.y.toFixed(1)}`);
  const px = await pixel(py, e.x, e.y);
  H.check(near(px, col, 40), `${name}: the canvas is inked in its class colour ${col} at the expected pixel (tol 40/255)`, px.join(','));
}
H.check(Math.hypot(...v.c.map((x, a) => x - expected(v, 'Head', 100, p => p).c[a])) < 1e-3, 'the view centre is the centroid of the frame\'s markers (tol 1 µm)');

// 2. a click on Head's dot chooses Head for every panel
let box = await canvasBox(py);
let e = expected(v, 'Head', 100, p => p);
let d0 = await py.evaluate(() => mocap.draws);
await py.mouse.click(box.x + e.x, box.y + e.y);
await H.until(() => py.evaluate(x => mocap.draws > x && mocap.marker === 'Head', d0), 5000, 50);
const sel = await py.evaluate(() => ({ m: mocap.marker, opt: document.getElementById('marker').selectedOptions[0].textContent, drawn: mocap.drawn }));
H.check(sel.m === 'Head' && /^Head \(/.test(sel.opt), 'a click on Head\'s dot chooses Head (the marker list follows)', `${sel.m}, ${sel.opt}`);
// (a still pose has no spectrum: panels d-g stay empty for any marker here; test_report checks them)
H.check(['a', 'b', 'c', 'i'].every(p => sel.drawn[p] > 0), 'the position panels redrew for the new marker', JSON.stringify(sel.drawn));

// 3. rotation: a drag turns the picture; the projection stays consistent; double-click resets
const snap = page => page.evaluate(() => { const c = document.getElementById('pi-c'); return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data.filter((_, i) => i % 4 === 0)); });
const before = await snap(py);
d0 = await py.evaluate(() => mocap.draws);
await py.mouse.move(box.x + 500, box.y + 390);   // bottom right: no marker, no legend
await py.mouse.down();
await py.mouse.move(box.x + 560, box.y + 390, { steps: 5 });
await py.mouse.move(box.x + 600, box.y + 370, { steps: 5 });
await py.mouse.up();
await H.until(() => py.evaluate(x => mocap.draws > x, d0), 5000, 50);
v = await view(py);
const after = await snap(py);
let changed = 0;
for (let i = 0; i < before.length; i++) if (Math.abs(before[i] - after[i]) > 30) changed++;
H.check(Math.abs(v.yaw - 1.0) < 0.05 && Math.abs(v.pitch + 0.2) < 0.05, 'a drag of 100 px across, 20 px up turns yaw by 1 rad and pitch by -0.2 rad', `${v.yaw.toFixed(3)}, ${v.pitch.toFixed(3)}`);
H.check(changed > 300, 'rotation changes the picture (> 300 pixels differ)', changed);
e = expected(v, 'LeftForeArm', 100, p => p);
const gotR = await py.evaluate(() => mocap.bodyScreen('LeftForeArm'));
H.check(Math.hypot(gotR[0] - e.x, gotR[1] - e.y) < 0.5 && near(await pixel(py, e.x, e.y), '#b8860b', 40), 'turned: LeftForeArm inked where the turned projection puts it');
await py.screenshot({ path: path.join(H.ART, 'body3d-turned.png'), clip: { ...(await canvasBox(py)), width: 660, height: 400 } });
await py.mouse.dblclick(box.x + 500, box.y + 390);
v = await H.until(async () => { const x = await view(py); return x.yaw === 0 && x.pitch === 0 ? x : null; }, 5000, 50);
H.check(!!v, 'double-click resets the view');

// 4. missing and gap-filled markers (the raw overlay off: its dot would sit in a ring's centre)
await py.click('#b3raw');
v = await showFrame(py, 200);
H.check(v && v.drawn.length === 11 && !v.drawn.includes('LeftHand'), 'frame 200: LeftHand (missing in the input) is not drawn, the 11 others are', v && v.drawn.length);
e = expected(v, 'LeftHand', 200, p => p);
H.check(white(await pixel(py, e.x, e.y)), 'no ink where LeftHand would be');
H.check(near(await pixel(py, expected(v, 'RightHand', 200, p => p).x, expected(v, 'RightHand', 200, p => p).y), '#f58231', 40), '... while RightHand is inked');
v = await showFrame(py, 52);
H.check(v && v.filled.length === 1 && v.filled[0] === 'RightHand' && v.drawn.length === 12, 'frame 52: RightHand (in a 5-frame gap) is drawn as gap-filled', v && JSON.stringify(v.filled));
e = expected(v, 'RightHand', 52, p => p);
const ctr = await pixel(py, e.x, e.y + 2), rim = await pixel(py, e.x + 4, e.y);
H.check(white(ctr) && near(rim, '#f58231', 60), 'a gap-filled marker is a ring: hollow inside (2 px below the centre; the segment ends at the centre), inked rim', `${ctr} / ${rim}`);
await py.screenshot({ path: path.join(H.ART, 'body3d-report.png'), fullPage: true });

// 5. Z-up: stands upright too and looks the same; the flip control
const pz = await open(zFile);
await showFrame(pz, 100);
const dz = await pz.evaluate(() => mocap.draws);
await pz.mouse.dblclick((await canvasBox(pz)).x + 500, (await canvasBox(pz)).y + 390);   // reset: scaled from frame 100, as py was
await H.until(() => pz.evaluate(x => mocap.draws > x, dz), 5000, 50);
const vz = await view(pz), vy = await showFrame(py, 100);
H.check(vz && vz.up === 'z', 'Z-up file: the up axis found is z', vz && vz.up);
const up = async page => page.evaluate(() => [mocap.bodyScreen('Head'), mocap.bodyScreen('Hips')]);
const [hy, hipy] = await up(py), [hz, hipz] = await up(pz);
H.check(hy[1] < hipy[1] - 100, 'Y-up: the head is above the hips on screen', `head y ${hy[1].toFixed(0)}, hips y ${hipy[1].toFixed(0)}`);
H.check(hz[1] < hipz[1] - 100, 'Z-up: the head is above the hips on screen', `head y ${hz[1].toFixed(0)}, hips y ${hipz[1].toFixed(0)}`);
H.check(Math.hypot(hy[0] - hz[0], hy[1] - hz[1]) < 0.5 && Math.hypot(hipy[0] - hipz[0], hipy[1] - hipz[1]) < 0.5 && Math.abs(vz.s - vy.s) < 1e-9,
  'the Y-up and Z-up files give the same picture (tol 0.5 px)');
e = expected(vz, 'Head', 100, zup);
H.check(near(await pixel(pz, e.x, e.y), '#911eb4', 40), 'Z-up: Head inked where the projection puts it');
await pz.selectOption('#b3up', '-z');
const flipped = await H.until(async () => { const x = await view(pz); return x.up === '-z' ? await up(pz) : null; }, 5000, 50);
H.check(flipped && flipped[0][1] > flipped[1][1] + 100, 'the up control turns it over (Z-down: head below hips)');
await pz.selectOption('#b3up', 'auto');
// colour by region-2 RMS: the legend's scale, every dot still drawn
await pz.selectOption('#b3col', 'r2');
await H.until(async () => (await view(pz)).drawn.length === 12, 5000, 50);
await pz.screenshot({ path: path.join(H.ART, 'body3d-zup-r2.png'), clip: { ...(await canvasBox(pz)), width: 660, height: 400 } });

// 6. play moves the time, pause stops it
await showFrame(py, 10);
const t0 = (await view(py)).t;
await py.click('#play');
const moved = await H.until(async () => { const x = await view(py); return x.t > t0 + 0.3 ? x.t : 0; }, 20000, 50);
const slider = await py.evaluate(() => +document.getElementById('viewend').value);
H.check(moved > t0 + 0.3 && slider > 10 / (N - 1) * 1000 + 50, 'play moves the time (panel (i) and the view-end slider)', `t ${t0} -> ${moved}, slider ${slider}`);
await py.click('#play');
const tp = await H.until(() => py.evaluate(() => !mocap.playing && mocap.body3d().t), 5000, 50);
const dp = await py.evaluate(() => mocap.draws);
await py.evaluate(() => { document.getElementById('b3raw').click(); });
await H.until(() => py.evaluate(x => mocap.draws > x, dp), 5000, 50);
H.check((await view(py)).t === tp && await py.evaluate(() => document.getElementById('play').textContent) === 'play', 'pause stops it (a later redraw shows the same instant)');
const tn = await py.textContent('#tnow');
H.check(/^t = \d+\.\d\d s$/.test(tn), 'the time is shown beside the slider', tn);
H.check(errors.length === 0, 'no page errors', errors.join('; '));
await b.close();
H.done();
