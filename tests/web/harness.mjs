// tests/web/harness.mjs — start the real mocapd (ipc:// in a temp dir), mocap-web (127.0.0.1,
// port 0 = a free one, read back from its first line), feeders, and Debian's chromium through
// playwright-core; plus a tiny check/report kit that prints "N passed, N failed".
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
export const SRC = process.env.MOCAP_SOURCE_ROOT || path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
export const BUILD = process.env.MOCAP_BUILD_ROOT || path.join(SRC, 'build');
export const ART = process.env.MOCAP_WEB_ARTIFACTS || path.join(BUILD, 'tests', 'web', 'artifacts');
fs.mkdirSync(ART, { recursive: true });
export const bin = name => path.join(BUILD, name === 'mocapd' ? 'daemon' : 'client', name);
export const sleep = ms => new Promise(r => setTimeout(r, ms));

const procs = [];
export function start(cmd, args, opts = {}) {
  const p = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'], ...opts });
  p.out = '';
  p.err = '';
  p.stdout.on('data', d => { p.out += d; });
  p.stderr.on('data', d => { p.err += d; });
  p.exited = new Promise(r => p.on('exit', (code, sig) => r({ code, sig })));
  procs.push(p);
  return p;
}
export function stopAll() {
  for (const p of procs) if (p.exitCode === null && p.signalCode === null) p.kill('SIGKILL');
}
// Temporary directories of a run: removed when the process exits, unless a check failed (then
// they are kept for a look, and their paths printed).
const tmpDirs = [];
export function tmpDir(prefix) {
  const d = fs.mkdtempSync(path.join(process.env.TMPDIR || os.tmpdir(), prefix));
  tmpDirs.push(d);
  return d;
}
process.on('exit', code => {
  stopAll();
  for (const d of tmpDirs) {
    if (code === 0) fs.rmSync(d, { recursive: true, force: true });
    else console.log(`# kept ${d}`);
  }
});

export class Daemon {
  constructor(config = {}) {
    this.dir = tmpDir('mocap-web-');
    this.ingest = `ipc://${this.dir}/ingest`;
    this.publish = `ipc://${this.dir}/publish`;
    this.control = `ipc://${this.dir}/control`;
    const cfg = path.join(this.dir, 'config.json');
    fs.writeFileSync(cfg, JSON.stringify(config));
    this.proc = start(bin('mocapd'), ['--config', cfg, '--ingest', this.ingest, '--publish', this.publish, '--control', this.control]);
  }
  ctl(...words) {
    const r = spawnSync(bin('mocap-ctl'), ['--endpoint', this.control, '--json', '--timeout', '2000', ...words], { encoding: 'utf8' });
    try { return JSON.parse(r.stdout); } catch (e) { return { ok: false, error: r.stderr || r.stdout }; }
  }
  async ready() {
    for (let i = 0; i < 100; i++) {
      if (this.ctl('status').ok) return;
      if (this.proc.exitCode !== null) throw new Error('mocapd exited: ' + this.proc.err);
      await sleep(100);
    }
    throw new Error('mocapd not ready');
  }
  feed(file, stream, extra = []) {
    return start(bin('mocap-feed'), ['--endpoint', this.ingest, '--stream', stream, ...extra, file]);
  }
  async web() {
    const p = start(bin('mocap-web'), ['--endpoint', this.publish, '--control', this.control, '--listen', '127.0.0.1:0']);
    for (let i = 0; i < 100; i++) {
      const m = /listening on (http:\/\/\S+)/.exec(p.out);
      if (m) { p.url = m[1]; return p; }
      if (p.exitCode !== null) throw new Error('mocap-web exited: ' + p.err);
      await sleep(50);
    }
    throw new Error('mocap-web did not start: ' + p.err);
  }
  synth(file, args) {
    const r = spawnSync(bin('mocap-synth'), [...args, '-o', file], { encoding: 'utf8' });
    if (r.status !== 0) throw new Error('mocap-synth: ' + r.stderr);
    return file;
  }
}

// playwright-core from npm into tests/web/node_modules (npm ci from package-lock.json), once;
// a directory lock keeps parallel tests from installing at the same time.
function ensurePlaywright() {
  const here = path.dirname(new URL(import.meta.url).pathname);
  const mod = path.join(here, 'node_modules', 'playwright-core', 'package.json');
  if (fs.existsSync(mod)) return;
  const lock = path.join(here, '.npm-lock');
  for (let i = 0; i < 600; i++) {
    try { fs.mkdirSync(lock); break; } catch (e) { spawnSync('sleep', ['0.5']); if (fs.existsSync(mod)) return; }
  }
  try {
    if (!fs.existsSync(mod)) {
      const r = spawnSync('npm', ['ci', '--no-audit', '--no-fund', '--loglevel=error'], { cwd: here, stdio: 'inherit' });
      if (r.error) throw new Error('npm: ' + r.error.message + ' (apt-get install npm)');
      if (r.status !== 0) throw new Error('npm ci failed in ' + here);
    }
  } finally { fs.rmSync(lock, { recursive: true, force: true }); }
}

// What the browser tests need, or a failure (exit 1) naming the Debian package to install: a
// missing browser fails the suite instead of quietly shrinking it.
export function requireBrowser() {
  const exe = process.env.MOCAP_CHROMIUM || '/usr/bin/chromium';
  const missing = [];
  if (!fs.existsSync(exe)) missing.push(`no ${exe}: apt-get install chromium (or set MOCAP_CHROMIUM)`);
  if (!fs.existsSync(bin('mocap-web'))) missing.push('mocap-web not built: apt-get install libwebsockets-dev, then meson setup --reconfigure');
  if (spawnSync('npm', ['--version']).status !== 0 && !fs.existsSync(path.join(path.dirname(new URL(import.meta.url).pathname), 'node_modules', 'playwright-core')))
    missing.push('no npm (to install playwright-core): apt-get install npm');
  if (missing.length) {
    for (const m of missing) console.log('FAIL ' + m + ' (tools/deps.sh installs it)');
    console.log(`0 passed, ${missing.length} failed`);
    process.exit(1);
  }
}

export async function browser() {
  ensurePlaywright();
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: process.env.MOCAP_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
}

let passed = 0, failed = 0;
export function check(ok, what, detail) {
  if (ok) { passed++; console.log('ok   ' + what + (detail !== undefined ? ' (' + detail + ')' : '')); }
  else { failed++; console.log('FAIL ' + what + (detail !== undefined ? ' (' + detail + ')' : '')); }
  return ok;
}
// Polls fn until it returns something truthy, and returns that. Every wait is for an event; the
// bound only stops a hung test, so it is never under MIN_WAIT_MS whatever the caller says (a
// loaded 2-core CI box under ASan runs the daemon, chromium and the clients many times slower).
export const MIN_WAIT_MS = 60000;
export async function until(fn, ms, step = 100) {
  const end = Date.now() + Math.max(ms, MIN_WAIT_MS);
  for (;;) {
    const v = await fn();
    if (v || Date.now() > end) return v;
    await sleep(step);
  }
}
export function done() {
  console.log(`${passed} passed, ${failed} failed`);
  stopAll();
  process.exit(failed ? 1 : 0);
}

// A bare WebSocket client on a TCP socket (RFC 6455: handshake, masked client frames), for the
// tab that never reads and for hand-made bad frames. opts.read false: pause after the handshake.
import net from 'node:net';
import crypto from 'node:crypto';
export function rawWs(url, opts = {}) {
  const u = new URL(url);
  return new Promise((resolve, reject) => {
    const sock = net.connect(+u.port, u.hostname);
    const key = crypto.randomBytes(16).toString('base64');
    let buf = Buffer.alloc(0), open = false;
    const ws = { sock, texts: [], count: 0, send: (data, opcode = 1) => sock.write(frame(data, opcode)), close: () => sock.destroy() };
    sock.on('connect', () => sock.write(`GET /ws HTTP/1.1\r\nHost: ${u.host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
      `Sec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: mocap\r\n\r\n`));
    sock.on('data', d => {
      buf = Buffer.concat([buf, d]);
      if (!open) {
        const e = buf.indexOf('\r\n\r\n');
        if (e < 0) return;
        if (!/^HTTP\/1\.1 101/.test(buf.slice(0, e).toString())) { reject(new Error('no upgrade: ' + buf.slice(0, e))); return; }
        buf = buf.slice(e + 4);
        open = true;
        if (opts.read === false) sock.pause();
        resolve(ws);
      }
      for (;;) {   // server frames are unmasked
        if (buf.length < 2) return;
        let len = buf[1] & 127, off = 2;
        if (len === 126) { if (buf.length < 4) return; len = buf.readUInt16BE(2); off = 4; }
        else if (len === 127) { if (buf.length < 10) return; len = Number(buf.readBigUInt64BE(2)); off = 10; }
        if (buf.length < off + len) return;
        if ((buf[0] & 15) === 1) {
          if (opts.countOnly) { if (buf.slice(off, off + 40).toString().startsWith(opts.countOnly)) ws.count++; }
          else ws.texts.push(buf.slice(off, off + len).toString());
        }
        buf = buf.slice(off + len);
      }
    });
    sock.on('error', reject);
  });
}
function frame(data, opcode) {
  const p = Buffer.isBuffer(data) ? data : Buffer.from(data);
  const mask = crypto.randomBytes(4);
  const head = p.length < 126 ? Buffer.from([0x80 | opcode, 0x80 | p.length])
    : p.length < 65536 ? Buffer.from([0x80 | opcode, 0x80 | 126, p.length >> 8, p.length & 255])
    : Buffer.concat([Buffer.from([0x80 | opcode, 0x80 | 127]), (() => { const b = Buffer.alloc(8); b.writeBigUInt64BE(BigInt(p.length)); return b; })()]);
  const body = Buffer.alloc(p.length);
  for (let i = 0; i < p.length; i++) body[i] = p[i] ^ mask[i & 3];
  return Buffer.concat([head, mask, body]);
}
