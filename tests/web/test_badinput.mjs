// tests/web/test_badinput.mjs — bad WebSocket input to mocap-web: garbage frames, binary frames,
// unknown ops and control commands, an oversized message, a subscribe to 10,000 topics. Each is
// answered with an error to that tab only; the tab stays connected and usable, and a second tab
// watching the same stream sees no error and keeps receiving frames.
import path from 'node:path';
import * as H from './harness.mjs';

H.requireBrowser();
import { spawnSync } from 'node:child_process';
import net from 'node:net';
// command line: help, version, usage errors (2), runtime errors (1) with one clear line
const run = (...a) => spawnSync(H.bin('mocap-web'), a, { encoding: 'utf8', timeout: 5000 });
let r = run('--help');
H.check(r.status === 0 && /--listen/.test(r.stdout), 'mocap-web --help exits 0');
r = run('--version');
H.check(r.status === 0 && /^mocap-web \d/.test(r.stdout), 'mocap-web --version', r.stdout.trim());
r = run('--listen', 'nonsense');
H.check(r.status === 2 && /--listen: expected ADDR:PORT/.test(r.stderr), 'a bad --listen is a usage error (2)', r.stderr.trim());
r = run('--bogus');
H.check(r.status === 2 && /unknown option '--bogus'/.test(r.stderr), 'an unknown option is a usage error (2)', r.stderr.trim());
r = run('--web-root', '/nonexistent', '--listen', '127.0.0.1:0');
H.check(r.status === 1 && /--web-root: no index.html in '\/nonexistent'/.test(r.stderr), 'a missing web root is an error (1)', r.stderr.trim());
const busy = net.createServer().listen(0, '127.0.0.1');
await new Promise(res => busy.on('listening', res));
r = run('--listen', '127.0.0.1:' + busy.address().port, '--endpoint', 'ipc:///nonexistent/x', '--control', 'ipc:///nonexistent/y');
H.check(r.status === 1 && /cannot listen on .*Address already in use/.test(r.stderr) && r.stderr.trim().split('\n').length === 1,
  'a port in use is one clear error line (1)', r.stderr.trim());
busy.close();
const d = new H.Daemon();
await d.ready();
const web = await d.web();
const file = d.synth(path.join(d.dir, 'signer.csv'), ['--duration', '60', '--markers', '8']);
const feed = d.feed(file, 'bad');
const b = await H.browser();
const watcher = await b.newPage({ viewport: { width: 1200, height: 900 } });
await watcher.goto(web.url);
await H.until(() => watcher.evaluate(() => window.mocap.recv.frame > 20), 10000);

const ws = await H.rawWs(web.url);
ws.send(JSON.stringify({ op: 'sub', topics: ['frame.bad'] }));
await H.until(() => ws.texts.some(t => t.includes('"topic":"frame.bad"')), 5000);
H.check(ws.texts.some(t => t.includes('"topic":"frame.bad"')), 'the raw client receives frames after subscribing');
const cases = [
  ['garbage text', () => ws.send('\x00\x01garbage{{{'), /not JSON/],
  ['binary frame', () => ws.send(Buffer.from([1, 2, 3, 255]), 2), /binary frames are not accepted/],
  ['unknown op', () => ws.send('{"op":"explode"}'), /op: unknown 'explode'/],
  ['unknown control command', () => ws.send('{"op":"ctl","id":3,"req":{"cmd":"shutdown"}}'), /req\.cmd: unknown command 'shutdown'/],
  ['unknown topic', () => ws.send('{"op":"sub","topics":["passwords"]}'), /topics\[0\]: unknown topic/],
  ['all spectra at once', () => ws.send('{"op":"sub","topics":["spectrum."]}'), /one stream and one marker/],
  ['oversized message (1 MiB)', () => ws.send('{"op":"sub","topics":["' + 'x'.repeat(1 << 20) + '"]}'), /message too large: at most 262144 bytes/],
  ['10,000 topics', () => ws.send(JSON.stringify({ op: 'sub', topics: Array.from({ length: 10000 }, (_, i) => 'frame.s' + i) })), /topics: at most 32 per tab \(got 10000\)/],
];
for (const [what, send, want] of cases) {
  const n = ws.texts.length;
  send();
  const err = await H.until(() => ws.texts.slice(n).find(t => t.startsWith('{"type":"error"')), 3000);
  H.check(err && want.test(err), `${what}: refused with a message to that tab`, err ? JSON.parse(err).error.slice(0, 100) : 'no reply');
}
// a control call for a stream that does not exist: the daemon's error comes back to this tab
let n = ws.texts.length;
ws.send('{"op":"ctl","id":41,"req":{"cmd":"config","stream":"nope","marker":"x","cutoff_hz":2}}');
const rep = await H.until(() => ws.texts.slice(n).find(t => t.startsWith('{"type":"ctl","id":41')), 4000);
H.check(rep && /"ok":false/.test(rep) && /stream/.test(rep), 'a control call for no stream: the daemon error reaches the tab', rep);
// still usable: the earlier subscription is intact, a ping answers
n = ws.texts.length;
ws.send('{"op":"ping","id":5}');
H.check(await H.until(() => ws.texts.slice(n).some(t => t === '{"type":"pong","id":5}'), 3000), 'the tab is still connected and answered');
H.check(await H.until(() => ws.texts.slice(n).some(t => t.includes('"topic":"frame.bad"')), 3000), 'the tab still receives its frames');
// the other tab: no errors, frames keep coming
const w0 = await watcher.evaluate(() => window.mocap.recv.frame);
await H.until(() => watcher.evaluate(x => window.mocap.recv.frame > x + 60, w0), 30000);
const w = await watcher.evaluate(() => ({ errors: window.mocap.errors.length, frame: window.mocap.recv.frame, ws: window.mocap.ws }));
H.check(w.errors === 0, 'the other tab saw none of these errors', w.errors);
H.check(w.ws === 'open' && w.frame - w0 > 60, 'the other tab kept receiving frames (60 more)', w.frame - w0);
H.check(d.proc.exitCode === null && web.exitCode === null, 'mocapd and mocap-web still run');
feed.kill();
ws.close();
await b.close();
// SIGTERM: mocap-web closes its tabs and sockets and exits 0 (under ASan: with no leak report)
web.kill('SIGTERM');
const ex = await Promise.race([web.exited, H.sleep(30000).then(() => null)]);
H.check(ex && ex.code === 0, 'mocap-web exits 0 on SIGTERM', ex ? `code ${ex.code} signal ${ex.sig}` : 'still running after 30 s');
H.check(!/Sanitizer/.test(web.err), 'no sanitizer report from mocap-web', web.err.slice(0, 300));
H.done();
