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
process.on('exit', stopAll);

export class Daemon {
  constructor(config = {}) {
    this.dir = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-'));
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
      if (r.status !== 0) throw new Error('npm ci failed in ' + here);
    }
  } finally { fs.rmSync(lock, { recursive: true, force: true }); }
}

export function skipWithoutBrowser() {
  const exe = process.env.MOCAP_CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(exe)) { console.log('SKIP: no ' + exe + ' (apt-get install chromium)'); process.exit(77); }
  if (!fs.existsSync(bin('mocap-web'))) { console.log('SKIP: mocap-web not built (libwebsockets-dev missing)'); process.exit(77); }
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
export async function until(fn, ms, step = 100) {
  const end = Date.now() + ms;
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
