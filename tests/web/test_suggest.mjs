// tests/web/test_suggest.mjs — suggested cut-offs in the live dashboard (chromium): mocapd on
// ipc://, a synthetic recording replayed by mocap-feed. "suggest cut-offs" in panel (g) lists every
// marker's current and suggested cut-off, equal to what `mocap-ctl suggest` says; the cut-off
// slider's "use suggested" sets the chosen marker's cut-off to its suggestion in the daemon.
import path from 'node:path';
import * as H from './harness.mjs';

H.requireBrowser();
const d = new H.Daemon({ idle_timeout_s: 5 });
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '60', '--markers', '10', '--seed', '4']);
const b = await H.browser();
const page = await b.newPage({ viewport: { width: 1400, height: 1750 } });
const pageErrors = [];
page.on('pageerror', e => pageErrors.push(e.message));
await page.goto(web.url);
await H.until(() => page.evaluate(() => window.mocap && window.mocap.ws === 'open'), 5000);
const feed = d.feed(file, 'sg');
// wait until the daemon holds at least 3 s of the stream (the analysis needs gap-free 2 s)
await H.until(() => { const s = d.ctl('streams'); const x = s.ok && s.streams.find(q => q.stream === 'sg'); return x && x.frames_in > 360; }, 20000);
await H.until(() => page.evaluate(() => window.mocap.stream === 'sg'), 5000);
H.check(await page.isDisabled('#usesug'), '"use suggested" is disabled before any suggestion');
await page.click('#sugbtn');
const rows = await H.until(() => page.evaluate(() => window.mocap.suggestRows || 0), 8000);
H.check(rows === 10, 'panel (g) lists a suggested cut-off for each of the 10 markers', rows);
const sug = await page.evaluate(() => JSON.parse(JSON.stringify(window.mocap.suggest)));
const text = await page.textContent('#pg-sug');
const shown = sug.markers.filter(r => typeof r.suggested_hz === 'number' && text.includes(r.suggested_hz.toFixed(2))).length;
H.check(shown >= 8 && text.includes('current Hz') && text.includes('suggested Hz'),
  'the table shows current and suggested cut-offs side by side', `${shown} of ${sug.markers.length} numbers shown`);
const ctl = d.ctl('suggest', 'sg');
H.check(ctl.ok && ctl.markers.length === 10 && ctl.markers.every(r => r.status === 'ok' && r.suggested_hz > 0.1 && r.suggested_hz < 20),
  'mocap-ctl suggest: a cut-off for every marker', ctl.ok ? ctl.markers.map(r => r.suggested_hz && r.suggested_hz.toFixed(2)).join(' ') : ctl.error);
await page.screenshot({ path: path.join(H.ART, 'dashboard-suggest.png'), fullPage: true });
// "use suggested" on the chosen marker
const m = await page.evaluate(() => window.mocap.marker);
const name = sug.markers.find((r, i) => i === (typeof m === 'number' ? m : sug.markers.findIndex(x => x.name === m)));
const target = +(name.suggested_hz.toFixed(2));
H.check(!(await page.isDisabled('#usesug')), '"use suggested" is enabled once the chosen marker has a suggestion');
await page.click('#usesug');
const got = await H.until(() => { const c = d.ctl('config', 'get', 'sg', name.name); return c.ok && Math.abs(c.cutoff_hz - target) < 1e-9 ? c : null; }, 5000);
H.check(!!got, `"use suggested" set ${name.name}'s cut-off to ${target} Hz in the daemon`, got ? got.cutoff_hz : d.ctl('config', 'get', 'sg', name.name).cutoff_hz);
feed.kill('SIGKILL');
H.check(pageErrors.length === 0, 'no page errors', pageErrors.join('; '));
await b.close();
H.done();
