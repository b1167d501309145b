/* client/web/dash.js — the mocap dashboard: live (WebSocket to mocap-web, which relays mocapd's
 * topics; PROTOCOL.md has every field) or offline (window.MOCAP_REPORT, embedded by
 * `mocap-clean --report`). Per stream it keeps ring buffers of 60 s of every marker (raw, live and
 * settled positions, speed, change of speed; bands; spectrum rows) so switching markers shows
 * history at once, and redraws on animation frames only when something changed.
 * Test hooks and counters: window.mocap (see doc/dashboard.md).
 */
'use strict';

(() => {
  const HISTORY_S = 60;          // seconds of history kept per stream
  const LO = -4, HI = 1;         // heatmap levels 0 and 255: log10 of the amplitude in mm
  const REPORT = window.MOCAP_REPORT || null;
  const CLASSES = ['hand', 'wrist', 'elbow', 'shoulder', 'neck', 'upper_spine', 'waist', 'hips', 'other'];
  const COL = { raw: '#9a9a9a', live: '#1f77b4', settled: '#e67e22', x: '#c0392b', y: '#27ae60', z: '#2e4aa8' };

  const M = window.mocap = {
    mode: REPORT ? 'report' : 'live',
    ws: 'closed', recv: { stream: 0, frame: 0, settled: 0, bands: 0, spectrum: 0, event: 0, stats: 0, ctl: 0, error: 0 },
    drawn: {}, draws: 0, fps: 0, heatRows: 0, subs: [], bridge: null, errors: [], events: [],
    lastCtl: null, lastStream: null, missed: 0, stream: null, marker: null,
    handled: 0,                  // topic messages handled (parsed and stored), all types
    lastT: null,                 // stream time (s) of the newest live-tier frame handled
  };

  // ---------- per-stream store ----------
  class Store {
    constructor(info, frames) {
      this.info = info;
      const nm = this.nm = info.markers.length;
      const cap = this.cap = frames || Math.max(2, Math.round(HISTORY_S * info.rate));
      const F = n => new Float32Array(n).fill(NaN);
      this.live = { n: 0, cap, t: new Float64Array(cap), pos: F(cap * nm * 3), raw: F(cap * nm * 3),
        spd: F(cap * nm), rspd: F(cap * nm), acc: F(cap * nm), racc: F(cap * nm), fil: new Uint8Array(cap * nm) };
      this.set = { n: 0, cap, t: new Float64Array(cap), pos: F(cap * nm * 3), spd: F(cap * nm), acc: F(cap * nm) };
      const bcap = this.bcap = REPORT ? Math.max(1, REPORT.bands.n) : Math.max(2, Math.ceil(HISTORY_S * info.rate / (info.bands_every || 12)));
      this.bands = { n: 0, cap: bcap, t: new Float64Array(bcap), r2: F(bcap * nm * 3), probe: F(bcap * nm * 3) };
      this.r2now = F(nm * 3);
      this.spec = null;            // {rows:[x,y,z], df, marker}
      this.heat = new Plot.Heatmap(REPORT ? Math.max(1, REPORT.spectrum.rows) : bcap);
      this.lastN = {};
    }
    frame(msg) {
      const L = msg.tier === 'settled' ? this.set : this.live;
      const nm = this.nm, s = L.n % L.cap;
      L.t[s] = msg.t != null ? msg.t : msg.seq / this.info.rate;
      const put3 = (dst, arr) => {
        for (let m = 0; m < nm; m++) {
          const p = arr ? arr[m] : null, o = (s * nm + m) * 3;
          if (p) { dst[o] = p[0]; dst[o + 1] = p[1]; dst[o + 2] = p[2]; } else dst[o] = dst[o + 1] = dst[o + 2] = NaN;
        }
      };
      const put1 = (dst, arr) => { for (let m = 0; m < nm; m++) { const v = arr ? arr[m] : null; dst[s * nm + m] = v == null ? NaN : v; } };
      put3(L.pos, msg.pos); put1(L.spd, msg.speed); put1(L.acc, msg.accel);
      if (L === this.live) {
        put3(L.raw, msg.raw); put1(L.rspd, msg.raw_speed); put1(L.racc, msg.raw_accel);
        const fl = msg.filled;
        for (let m = 0; m < nm; m++) L.fil[s * nm + m] = fl && fl[m] ? 1 : 0;
      }
      L.n++;
    }
    band(msg) {
      const B = this.bands, nm = this.nm, s = B.n % B.cap;
      B.t[s] = msg.t != null ? msg.t : msg.seq / this.info.rate;
      const pr = msg.probes && msg.probes[0] ? msg.probes[0].amp : null;
      for (let m = 0; m < nm; m++)
        for (let a = 0; a < 3; a++) {
          const r = msg.region2[m], p = pr ? pr[m] : null;
          const v = r && r[a] != null ? r[a] : NaN;
          B.r2[(s * nm + m) * 3 + a] = v;
          this.r2now[m * 3 + a] = v;
          B.probe[(s * nm + m) * 3 + a] = p && p[a] != null ? p[a] : NaN;
        }
      if (msg.probes && msg.probes[0]) this.probeHz = msg.probes[0].hz;
      B.n++;
    }
    spectrum(msg) {
      const rows = [msg.amp.x, msg.amp.y, msg.amp.z];
      this.spec = { rows, df: msg.df, marker: msg.marker };
      const nb = rows[0].length, lev = new Uint8Array(nb);
      for (let k = 0; k < nb; k++) {
        const x = rows[0][k] || 0, y = rows[1][k] || 0, z = rows[2][k] || 0;
        lev[k] = level(Math.sqrt(x * x + y * y + z * z));
      }
      this.heat.push(lev, msg.t != null ? msg.t : msg.seq / this.info.rate);
      this.heatDf = msg.df;
    }
  }
  function level(a) {
    if (!(a > 0)) return 0;
    const u = (Math.log10(a) - LO) / (HI - LO);
    return u <= 0 ? 0 : u >= 1 ? 255 : Math.round(u * 255);
  }

  // ---------- DOM ----------
  const $ = id => document.getElementById(id);
  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const k in attrs || {}) if (k === 'class') e.className = attrs[k]; else e.setAttribute(k, attrs[k]);
    for (const c of kids) e.append(c);
    return e;
  };
  function panel(id, title, help, ...body) {
    return el('section', { class: 'panel', id }, el('h2', {}, title), el('p', { class: 'help' }, help), ...body);
  }
  const cv = (id, cls) => el('canvas', { id, class: cls || 'plot' });

  function build() {
    document.title = REPORT ? 'mocap report — ' + REPORT.stream.stream : 'mocap dashboard';
    const bar = el('header', {},
      el('strong', {}, REPORT ? 'mocap report' : 'mocap live'),
      el('label', {}, 'stream ', el('select', { id: 'stream' })),
      el('label', {}, 'marker ', el('select', { id: 'marker' })),
      el('label', {}, 'cut-off ', el('input', { id: 'cutoff', type: 'range', min: '0.1', max: '20', step: '0.05', value: '2' }),
        el('span', { id: 'cutoffv' }, '–'), suggestButton()),
      el('label', {}, 'class ', el('select', { id: 'cls' })),
      el('label', {}, 'window ', el('select', { id: 'win' })),
      REPORT ? el('label', {}, 'view end ', el('input', { id: 'viewend', type: 'range', min: '0', max: '1000', value: '1000' })) : '',
      REPORT ? el('button', { id: 'play', type: 'button' }, 'play') : '',
      REPORT ? el('span', { id: 'tnow' }, '') : '',
      el('span', { id: 'conn', class: 'conn' }, REPORT ? 'offline report' : 'connecting…'));
    const sel = (id, opts) => { const e = el('select', { id }); for (const [v, t] of opts) e.append(el('option', { value: v }, t)); return e; };
    const grid = el('main', {},
      panel('pi', '(i) The body in 3D',
        'Every marker of the frame (report: at the view end; live: the newest), grey dots the raw input, lines the skeleton. Drag to turn, wheel to zoom, double-click to reset; click a marker to choose it. Rings: gap-filled samples; missing markers are not drawn.',
        el('div', { class: 'ctl3d' },
          el('label', {}, 'tier ', sel('b3tier', [['live', 'live'], ['settled', 'settled']])),
          el('label', {}, 'colour ', sel('b3col', [['class', 'class'], ['speed', 'speed'], ['r2', 'region-2 RMS']])),
          el('label', {}, 'up ', sel('b3up', [['auto', 'auto'], ['y', 'Y-up'], ['z', 'Z-up'], ['-y', 'Y-down'], ['-z', 'Z-down']])),
          el('label', {}, el('input', { id: 'b3raw', type: 'checkbox', checked: '' }), ' raw')),
        cv('pi-c', 'plot body')),
      panel('pa', '(a) Position per axis: raw vs live vs settled',
        'Grey: the input as received (gaps filled). Blue: live tier (causal filter, lags by its group delay). Orange: settled tier (zero-phase, arrives L frames later).',
        cv('pa-x', 'plot small'), cv('pa-y', 'plot small'), cv('pa-z', 'plot small')),
      panel('pb', '(b) Speed: raw vs clean', 'Central differences of the positions. The raw curve is spiky with sensor noise; the cleaned ones are smooth.', cv('pb-c')),
      panel('pc', '(c) Change of speed: raw vs clean', 'Central differences of the speed. Noise is amplified twice in the raw curve.', cv('pc-c')),
      panel('pd', '(d) Amplitude spectrum', 'Sliding-DFT amplitude per axis, log scale. Region 1 (movement) up to the cut-off, region 2 (living micro-motion) up to 12 Hz, region 3 (equipment noise) above.', cv('pd-c')),
      panel('pe', '(e) Sliding-DFT heatmap', 'Frequency across, time down (newest at the bottom), darker = stronger (log colour scale, amplitude of the x/y/z norm). Region 3 shows as a constant band.', cv('pe-c', 'plot tall')),
      panel('pf', '(f) Amplitude at the probe frequency', 'The amplitude of the bin nearest the probe (5 Hz by default) per axis: it rises while the person signs.', cv('pf-c')),
      panel('pg', '(g) Region-2 RMS of every marker', 'Living micro-motion per marker (mean over the axes, log scale): which joints are alive. The chosen marker is orange.', cv('pg-c'), ...suggestPanel()),
      panel('ph', '(h) Stream stats and event log', 'Daemon counters (once a second), bridge counters, and events: stream start/end, gaps, resets, rejected input.',
        el('div', { id: 'stats', class: 'stats' }), el('div', { id: 'log', class: 'log' })));
    document.body.append(bar, grid);
    for (const s of [2, 5, 10, 20, 30, 60]) $('win').append(el('option', { value: s }, s + ' s'));
    if (REPORT) $('win').append(el('option', { value: 'all' }, 'whole file'));
    $('win').value = REPORT ? 'all' : '20';
    $('win').onchange = () => { winS = $('win').value; dirty = true; };
    if (REPORT) $('viewend').oninput = () => { viewEnd = +$('viewend').value / 1000; dirty = true; };
    if (REPORT) $('viewend').onchange = $('viewend').oninput;
    $('stream').onchange = () => chooseStream($('stream').value);
    body = new Body3D.View($('pi-c'), i => chooseMarker(i), () => { dirtyI = true; });
    $('b3tier').onchange = () => { dirtyI = true; };
    $('b3col').onchange = () => { body.colour = $('b3col').value; dirtyI = true; };
    $('b3up').onchange = () => { body.up = $('b3up').value; body.ext = 0; dirtyI = true; };
    $('b3raw').onchange = () => { body.showRaw = $('b3raw').checked; dirtyI = true; };
    if (REPORT) $('play').onclick = () => setPlaying(!playing);
    // panel (g): the full name and value of the bar under the pointer
    $('pg-c').addEventListener('mousemove', e => {
      const st = stores[cur], r = e.target.getBoundingClientRect(), i = Plot.barAt(e.target, e.clientX - r.left);
      const t = st && i >= 0 ? `${st.info.markers[i]}: ${V && V.vals[i] === V.vals[i] ? (+V.vals[i]).toPrecision(3) + ' mm' : 'no data'}` : '';
      if (e.target.title !== t) e.target.title = t;
    });
    $('marker').onchange = () => chooseMarker(+$('marker').value);
    for (const c of CLASSES) $('cls').append(el('option', { value: c }, c));
    $('cls').onchange = () => {
      const st = stores[cur];
      if (st) control({ cmd: 'config', stream: cur, marker: st.info.markers[marker], class: $('cls').value });
    };
    if (REPORT) $('cls').disabled = true;
    $('cutoff').oninput = cutoffInput;
    $('cutoff').onchange = cutoffInput;
    if (REPORT) $('cutoff').disabled = true;
    suggestWire();
  }

  // ---------- suggested cut-offs (residual analysis, control request `suggest`) ----------
  // Panel (g) lists each marker's current and suggested cut-off (over the stream's last 10 s);
  // the cut-off slider's "use suggested" applies the chosen marker's suggestion.
  function suggestButton() {
    return el('button', { id: 'usesug', type: 'button', disabled: '', title: 'no suggestion yet: "suggest cut-offs" in panel (g)' }, 'use suggested');
  }
  function suggestPanel() {
    return [el('div', { class: 'sugbar' }, el('button', { id: 'sugbtn', type: 'button' }, 'suggest cut-offs'),
      el('span', { id: 'sugnote', class: 'help' }, ' residual analysis of the last 10 s: suggested cut-off beside the current one')),
      el('div', { id: 'pg-sug', class: 'sug' })];
  }
  function suggestWire() {
    if (REPORT) { $('sugbtn').disabled = true; return; }
    $('sugbtn').onclick = () => { if (cur) { $('sugnote').textContent = ' analysing…'; control({ cmd: 'suggest', stream: cur }); } };
    $('usesug').onclick = () => {
      const v = suggestedFor(marker), st = stores[cur];
      if (v == null) return;
      // the slider snaps to its 0.05 Hz step: send the suggestion itself (to 0.01 Hz)
      $('cutoff').value = v;
      $('cutoffv').textContent = v.toFixed(2) + ' Hz…';
      control({ cmd: 'config', stream: cur, marker: st.info.markers[marker], cutoff_hz: +v.toFixed(2) });
    };
  }
  function suggestedFor(m) {
    const st = stores[cur], s = st && st.suggest;
    const r = s && s.markers && s.markers[m];
    return r && typeof r.suggested_hz === 'number' && st.info.markers[m] === r.name ? r.suggested_hz : null;
  }
  function suggestReply(req, rep) {
    const st = stores[req.stream];
    if (st) st.suggest = rep;
    M.suggest = rep;
    $('sugnote').textContent = ` ${rep.frames} frames analysed (line fit ${rep.fit_hz[0]}…${rep.fit_hz[1]} Hz)`;
    renderSuggest();
  }
  function renderSuggest() {
    const st = stores[cur], box = $('pg-sug'), b = $('usesug');
    if (!box) return;
    const s = st && st.suggest;
    box.textContent = '';
    const v = suggestedFor(marker);
    b.disabled = v == null || REPORT;
    b.title = v != null ? `set the cut-off to the suggested ${v.toFixed(2)} Hz` : 'no suggestion for this marker';
    if (!s) return;
    const t = el('table', {}, el('tr', {}, el('th', {}, 'marker'), el('th', {}, 'class'), el('th', {}, 'current Hz'), el('th', {}, 'suggested Hz'), el('th', {}, 'noise mm')));
    s.markers.forEach((r, i) => {
      const cur = st.info.cutoff_hz[i];
      const sug = typeof r.suggested_hz === 'number' ? r.suggested_hz.toFixed(2) : r.status;
      t.append(el('tr', { class: i === marker ? 'sel' : '' }, el('td', {}, r.name), el('td', {}, r.class),
        el('td', {}, cur != null ? (+cur).toFixed(2) : '–'), el('td', {}, sug),
        el('td', {}, typeof r.noise_mm === 'number' ? r.noise_mm.toFixed(3) : '–')));
    });
    box.append(t);
    M.suggestRows = s.markers.length;
  }

  // ---------- state ----------
  const stores = {};          // stream -> Store
  // dirty: redraw everything; dirtyT: the time-series panels (a-c) got frames; dirtyB: bands or
  // spectrum rows (d-g, 10 per second) arrived.
  let cur = null, marker = 0, dirty = true, dirtyT = false, dirtyB = false, ws = null, ctlId = 0;
  let body = null, dirtyI = false, playing = false, playAt = 0;   // panel (i); the report's player
  const pending = {};

  function logEvent(kind, stream, detail, seq) {
    // live: wall-clock time of arrival; report: the stream time of the frame concerned
    const st = stores[stream];
    const at = REPORT ? (seq != null && st ? 't=' + (seq / st.info.rate).toFixed(2) + ' s' : '') : new Date().toISOString().slice(11, 19);
    const e = { kind, stream, detail, seq, at };
    M.events.push(e);
    if (M.events.length > 500) M.events.shift();
    const row = el('div', { class: 'ev ev-' + kind }, `${e.at} ${stream || ''} ${kind}${seq != null ? ' @' + seq : ''}: ${detail || ''}`);
    const log = $('log');
    log.prepend(row);
    while (log.childNodes.length > 200) log.lastChild.remove();
  }

  function setStreamInfo(info) {
    const old = stores[info.stream];
    const same = old && old.info.rate === info.rate && old.info.markers.join('\n') === info.markers.join('\n');
    if (same) old.info = info; else stores[info.stream] = new Store(info);
    const sel = $('stream');
    if (![...sel.options].some(o => o.value === info.stream)) sel.append(el('option', { value: info.stream }, info.stream));
    if (!cur) chooseStream(info.stream);
    else if (cur === info.stream) { if (!same) fillMarkers(); updateCutoff(); }
  }

  function fillMarkers() {
    const st = stores[cur], sel = $('marker');
    if (body.info !== st.info) body.setStream(st.info);
    sel.textContent = '';
    st.info.markers.forEach((n, i) => sel.append(el('option', { value: i }, `${n} (${st.info.classes[i]})`)));
    // Default: a hand or wrist marker, the most lively in the seed's figures.
    let pick = st.info.classes.indexOf('wrist');
    if (pick < 0) pick = st.info.classes.indexOf('hand');
    chooseMarker(marker < st.nm && M.marker === st.info.markers[marker] ? marker : Math.max(0, pick));
  }

  function chooseStream(name) {
    cur = name;
    M.stream = name;
    $('stream').value = name;
    fillMarkers();
  }

  function chooseMarker(i) {
    marker = i;
    const st = stores[cur];
    M.marker = st.info.markers[i];
    $('marker').value = i;
    st.spec = null;
    st.heat.reset(0);
    if (REPORT) loadReportSpectrum(st);
    updateCutoff();
    subscribe();
    dirty = true;
  }

  function updateCutoff() {
    const st = stores[cur];
    if (!st) return;
    const fc = st.info.cutoff_hz[marker];
    const max = Math.min(30, st.info.rate / 2 * 0.95);
    const s = $('cutoff');
    s.max = max.toFixed(2);
    if (document.activeElement !== s || REPORT) s.value = fc;
    $('cutoffv').textContent = fc.toFixed(2) + ' Hz';
    const cls = st.info.classes[marker];
    if (![...$('cls').options].some(o => o.value === cls)) $('cls').append(el('option', { value: cls }, cls));
    $('cls').value = cls;
    const opt = $('marker').options[marker];
    if (opt) opt.textContent = `${st.info.markers[marker]} (${cls})`;
    renderSuggest();
    dirty = true;
  }

  let cutTimer = null;
  function cutoffInput() {
    const v = +$('cutoff').value;
    $('cutoffv').textContent = v.toFixed(2) + ' Hz…';
    if (cutTimer) return;
    cutTimer = setTimeout(() => {
      cutTimer = null;
      const st = stores[cur];
      control({ cmd: 'config', stream: cur, marker: st.info.markers[marker], cutoff_hz: +$('cutoff').value });
    }, 150);
  }

  // ---------- live connection ----------
  let wantSpectrum = true;
  function subscribe() {
    if (REPORT || !ws || ws.readyState !== 1) return;
    const t = ['stream.', 'event.', 'stats'];
    if (cur) {
      t.push('frame.' + cur, 'settled.' + cur, 'bands.' + cur);
      if (wantSpectrum && stores[cur]) t.push('spectrum.' + cur + '.' + stores[cur].info.markers[marker]);
    }
    M.subs = t;
    ws.send(JSON.stringify({ op: 'sub', topics: t }));
  }

  function control(req) {
    const id = ++ctlId;
    pending[id] = req;
    if (ws && ws.readyState === 1) ws.send(JSON.stringify({ op: 'ctl', id, req }));
    return id;
  }

  function onMessage(ev) {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { M.errors.push('bad JSON from bridge'); return; }
    if (m.topic) {
      M.handled++;
      const msg = m.msg, type = msg.type;
      if (type === 'stream') { M.recv.stream++; M.lastStream = msg; setStreamInfo(msg); return; }
      if (type === 'stats') { M.recv.stats++; showStats(msg); return; }
      if (type === 'event') {
        M.recv.event++;
        logEvent(msg.kind, msg.stream, (msg.marker ? msg.marker + ': ' : '') + msg.detail, msg.seq);
        return;
      }
      const st = stores[msg.stream];
      if (!st) return;
      if (type === 'frame') {
        const key = m.topic;
        if (st.lastN[key] && msg.n > st.lastN[key] + 1) M.missed += msg.n - st.lastN[key] - 1;
        st.lastN[key] = msg.n;
        if (msg.tier === 'settled') M.recv.settled++; else { M.recv.frame++; M.lastT = msg.t != null ? msg.t : msg.seq / st.info.rate; }
        st.frame(msg);
      } else if (type === 'bands') { M.recv.bands++; st.band(msg); }
      else if (type === 'spectrum') {
        if (msg.stream === cur && msg.marker === st.info.markers[marker]) { M.recv.spectrum++; st.spectrum(msg); }
      }
      if (msg.stream === cur) { if (type === 'frame') dirtyT = true; else dirtyB = true; }
      return;
    }
    if (m.type === 'ctl') {
      M.recv.ctl++;
      M.lastCtl = m;
      const req = pending[m.id];
      delete pending[m.id];
      if (!m.reply.ok) logEvent('control', cur, (req ? req.cmd + ': ' : '') + m.reply.error);
      else if (req && req.cmd === 'suggest') suggestReply(req, m.reply);
      else if (req && req.cmd === 'config' && req.class)
        logEvent('control', req.stream, `${req.marker}: class ${m.reply.class}, cut-off ${m.reply.cutoff_hz} Hz`);
      else if (req && req.cmd === 'config' && req.cutoff_hz)
        logEvent('control', req.stream, `${req.marker}: cut-off ${m.reply.cutoff_hz} Hz (delay ${(+m.reply.delay_s).toFixed(3)} s)`);
    } else if (m.type === 'error') {
      M.recv.error++;
      M.errors.push(m.error);
      logEvent('bridge', '', m.error);
    } else if (m.type === 'bridge') {
      M.bridge = m;
      showBridge();
    } else if (m.type === 'hello') {
      M.tab = m.tab;
    }
  }

  function connect() {
    M.ws = 'connecting';
    ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws', 'mocap');
    ws.onopen = () => { M.ws = 'open'; $('conn').textContent = 'connected'; subscribe(); };
    ws.onmessage = onMessage;
    ws.onclose = () => {
      M.ws = 'closed';
      $('conn').textContent = 'disconnected: retrying';
      setTimeout(connect, 1000);
    };
  }

  // Panels on screen (IntersectionObserver; panel ids are 'p' + letter): the others are not
  // redrawn until they scroll into view. Spectrum rows are subscribed only while panel (d) or
  // (e) is on screen and the tab is visible.
  const onScreen = { a: true, b: true, c: true, d: true, e: true, f: true, g: true, h: true, i: true };
  function watchVisibility() {
    const update = () => {
      const w = !document.hidden && (onScreen.d || onScreen.e);
      if (!REPORT && w !== wantSpectrum) { wantSpectrum = w; subscribe(); }
    };
    if ('IntersectionObserver' in window) {
      const io = new IntersectionObserver(es => {
        for (const e of es) {
          const k = e.target.id[1];
          if (e.isIntersecting && !onScreen[k]) dirty = true;
          onScreen[k] = e.isIntersecting;
        }
        update();
      }, { rootMargin: '100px' });
      for (const k in onScreen) io.observe($('p' + k));
    }
    document.addEventListener('visibilitychange', update);
  }

  // ---------- stats ----------
  let lastStats = null;
  function showStats(msg) { lastStats = msg; M.lastStats = msg; }
  function showBridge() { }
  function renderStats() {
    const rows = [];
    const s = lastStats && lastStats.streams ? lastStats.streams.find(x => x.stream === cur) : null;
    const f = v => v == null ? '–' : (+v).toFixed(3).replace(/\.?0+$/, '');
    if (REPORT) {
      const r = REPORT.summary;
      rows.push(['frames', r.frames], ['rate', r.rate + ' Hz'], ['duration', f(r.duration_s) + ' s'],
        ['markers', r.markers], ['gap-filled samples', r.filled], ['settle L', REPORT.stream.settle_frames + ' frames']);
    } else {
      if (s) rows.push(['frames in / out', `${s.frames_in} / ${s.frames_out}`], ['settled out', s.settled_out],
        ['rejected', s.rejected], ['gap-filled', s.filled], ['dropped (daemon)', s.dropped],
        ['latency p50 / p99', `${f(s.latency_p50_ms)} / ${f(s.latency_p99_ms)} ms`]);
      else rows.push(['stream', cur ? 'no stats yet' : 'waiting for a stream']);
      const b = M.bridge;
      if (b) rows.push(['bridge sent / dropped (this tab)', `${b.sent} / ${b.dropped}`], ['bridge queued', b.queued], ['tabs', b.tabs]);
      rows.push(['missed frames (n gaps)', M.missed]);
    }
    rows.push(['drawing', M.fps + ' frames/s']);
    const t = $('stats');
    t.textContent = '';
    const tb = el('table');
    for (const [k, v] of rows) tb.append(el('tr', {}, el('th', {}, k), el('td', {}, String(v))));
    t.append(tb);
    M.drawn.h = rows.length;
  }

  // ---------- drawing ----------
  // The time window [winT0, winT1] of panels a-c and f: the last `win` seconds of the live tier
  // (report: of the file, ending at the "view end" slider).
  let winT0 = 0, winT1 = 1, winS = REPORT ? 'all' : '20', viewEnd = 1;
  function timeRange(L) {
    const last = L.n ? L.t[(L.n - 1) % L.cap] : 0;
    if (REPORT) {
      const first = L.n ? L.t[Math.max(0, L.n - L.cap) % L.cap] : 0;
      if (winS === 'all') { winT0 = first; winT1 = last; return; }
      const end = first + (last - first) * viewEnd;
      winT0 = Math.max(first, end - +winS); winT1 = Math.max(first + +winS, end);
      return;
    }
    winT0 = last - +winS; winT1 = last;
  }

  // The panels' plot options for the current stream and marker: built once per (store, stream
  // description, marker, probe frequency), so a redraw allocates nothing and the plots keep
  // their static layers (Plot.* repaint those when handed a different options object).
  let V = null;
  function view(st) {
    const m = marker;
    if (V && V.st === st && V.info === st.info && V.m === m && V.probeHz === st.probeHz) return V;
    const nm = st.nm, Lv = st.live, Ls = st.set, B = st.bands;
    const name = st.info.markers[m], unit = st.info.units || 'mm';
    const ser = (nameS, color, ring, arr, stride, off) => ({ name: nameS, color, ring, arr, stride, off });
    const tiers = (raw, live, set, stride, off) => [ser('raw', COL.raw, Lv, raw, stride, off),
      ser('live', COL.live, Lv, live, stride, off), ser('settled', COL.settled, Ls, set, stride, off)];
    const fc = st.info.cutoff_hz[m], nf = st.info.noise_floor_hz || 12, fs2 = st.info.rate / 2;
    V = { st, info: st.info, m, probeHz: st.probeHz,
      a: ['x', 'y', 'z'].map((ax, a) => ({ title: `${name} ${ax}`, xlabel: 'time (s)', ylabel: ax + ' (' + unit + ')',
        series: tiers(Lv.raw, Lv.pos, Ls.pos, nm * 3, m * 3 + a) })),
      b: { title: name + ' speed', xlabel: 'time (s)', ylabel: 'speed (mm/s)', series: tiers(Lv.rspd, Lv.spd, Ls.spd, nm, m) },
      c: { title: name + ' change of speed', xlabel: 'time (s)', ylabel: 'change of speed (mm/s²)', series: tiers(Lv.racc, Lv.acc, Ls.acc, nm, m) },
      d: { title: `${name} amplitude spectrum${REPORT ? ' (mean over the file)' : ''}`, xlabel: 'frequency (Hz)', ylabel: 'amplitude (mm)',
        series: [{ name: 'x', color: COL.x }, { name: 'y', color: COL.y }, { name: 'z', color: COL.z }],
        shade: [{ f0: 0, f1: fc, color: 'rgba(46,134,193,0.10)', label: 'region 1' },
                { f0: fc, f1: nf, color: 'rgba(39,174,96,0.12)', label: 'region 2' },
                { f0: nf, f1: fs2, color: 'rgba(192,57,43,0.08)', label: 'region 3' }],
        vlines: [{ f: fc, color: '#1f4e79', label: 'fc ' + fc.toFixed(2) + ' Hz' }, { f: nf, color: '#7b241c', label: nf + ' Hz' }] },
      e: { df: 1, lo: LO, hi: HI, title: name + ' sliding DFT, |A| of x/y/z', xlabel: 'frequency (Hz)', ylabel: 'time (s)' },
      f: { title: `${name} amplitude at ${st.probeHz != null ? (+st.probeHz).toFixed(2) : (st.info.probes_hz || [5])[0]} Hz`,
        xlabel: 'time (s)', ylabel: 'amplitude (mm)',
        series: ['x', 'y', 'z'].map((ax, a) => ser(ax, COL[ax], B, B.probe, nm * 3, m * 3 + a)) },
      g: { labels: st.info.markers, highlight: m, ylabel: 'RMS (mm)',
        title: `region-2 RMS (fc … ${nf} Hz)${REPORT ? ', mean over the file' : ', latest window'}` },
      vals: new Float64Array(nm), noRows: [],
      cv: { a: ['x', 'y', 'z'].map(ax => $('pa-' + ax)), b: $('pb-c'), c: $('pc-c'), d: $('pd-c'), e: $('pe-c'), f: $('pf-c'), g: $('pg-c') } };
    return V;
  }

  // Panels drawn, with the script time of each at the last redraw (ms) in M.panelMs.
  M.panelMs = { a: 0, b: 0, c: 0, d: 0, e: 0, f: 0, g: 0, i: 0 };
  const on = p => onScreen[p] && (!M.skip || !M.skip.includes(p));   // M.skip: panels left out (profiling)

  function draw(parts) {
    const st = stores[cur];
    if (!st) return;
    const all = !parts, v = view(st), nm = st.nm, P = M.panelMs;
    timeRange(st.live);
    const t0 = winT0, t1 = winT1;
    let t = performance.now(), u;
    if ((all || parts.t || parts.i) && on('i')) { M.drawn.i = drawBody(st, v); u = performance.now(); P.i = u - t; t = u; }
    if (all || parts.t) {
      if (on('a')) {
        M.drawn.a = Plot.lines(v.cv.a[0], t0, t1, v.a[0]) + Plot.lines(v.cv.a[1], t0, t1, v.a[1]) + Plot.lines(v.cv.a[2], t0, t1, v.a[2]);
        u = performance.now(); P.a = u - t; t = u;
      }
      if (on('b')) { M.drawn.b = Plot.lines(v.cv.b, t0, t1, v.b); u = performance.now(); P.b = u - t; t = u; }
      if (on('c')) { M.drawn.c = Plot.lines(v.cv.c, t0, t1, v.c); u = performance.now(); P.c = u - t; t = u; }
    }
    if (all || parts.b) {
      const sp = st.spec;
      if (on('d')) {
        M.drawn.d = Plot.spectrum(v.cv.d, sp ? sp.rows : v.noRows, sp ? sp.df : 1, v.d);
        u = performance.now(); P.d = u - t; t = u;
      }
      if (on('e')) {
        v.e.df = st.heatDf || (sp ? sp.df : 1);
        M.drawn.e = M.heatRows = st.heat.draw(v.cv.e, v.e);
        u = performance.now(); P.e = u - t; t = u;
      }
      if (on('f')) { M.drawn.f = Plot.lines(v.cv.f, t0, t1, v.f); u = performance.now(); P.f = u - t; t = u; }
      if (on('g')) {
        const r2 = REPORT ? st.r2mean : st.r2now, vals = v.vals;
        for (let k = 0; k < nm; k++) vals[k] = (r2[k * 3] + r2[k * 3 + 1] + r2[k * 3 + 2]) / 3;
        M.drawn.g = Plot.bars(v.cv.g, vals, v.g);
        u = performance.now(); P.g = u - t; t = u;
      }
    }
    // the stats table: on the first redraw, then at most twice a second
    if (!(M.drawn.h > 0) || t - statsAt > 500) { statsAt = t; renderStats(); }
  }
  let statsAt = -Infinity;

  // Panel (i): the frame to show. Report: the live-tier instant at the view end (the time
  // slider), live: the newest of the chosen tier; raw input and gap-filled flags of the same
  // instant from the live ring. BF is reused: a redraw allocates nothing.
  const BF = { pos: null, off: 0, raw: null, roff: 0, fil: null, foff: 0, spd: null, soff: 0, r2: null, sel: 0, t: null, tier: 'live' };
  // the ring index (absolute) of the newest sample at or before time t; -1 none
  function atOrBefore(R, t) {
    let a = Math.max(0, R.n - R.cap), b = R.n;
    if (b === a || R.t[a % R.cap] > t) return -1;
    while (b - a > 1) { const m = (a + b) >> 1; if (R.t[m % R.cap] <= t) a = m; else b = m; }
    return a;
  }
  function bodyTime(st) {
    const L = st.live;
    if (!L.n) return null;
    const last = L.t[(L.n - 1) % L.cap], first = L.t[Math.max(0, L.n - L.cap) % L.cap];
    return REPORT ? first + (last - first) * viewEnd : last;
  }
  function drawBody(st, v) {
    if (body.info !== st.info) body.setStream(st.info, true);   // re-published: new classes
    const nm = st.nm, L = st.live, S = st.set, tier = $('b3tier').value;
    let T = bodyTime(st);
    const R = tier === 'settled' ? S : L;
    let k = T == null ? -1 : REPORT ? atOrBefore(R, T) : R.n - 1;
    if (k >= 0 && tier === 'settled') T = S.t[k % S.cap];
    const kl = T == null ? -1 : tier === 'settled' ? atOrBefore(L, T) : k;
    BF.tier = tier; BF.sel = marker; BF.t = k >= 0 ? R.t[k % R.cap] : T;
    if (k < 0) { BF.pos = null; return body.draw(BF); }
    const sr = k % R.cap;
    BF.pos = R.pos; BF.off = sr * nm * 3; BF.spd = R.spd; BF.soff = sr * nm;
    if (kl >= 0 && L.t[kl % L.cap] === BF.t) {
      const sl = kl % L.cap;
      BF.raw = L.raw; BF.roff = sl * nm * 3; BF.fil = L.fil; BF.foff = sl * nm;
    } else { BF.raw = null; BF.fil = null; }
    const r2 = REPORT ? st.r2mean : st.r2now, vals = v.r2b || (v.r2b = new Float64Array(nm));
    for (let m = 0; m < nm; m++) vals[m] = (r2[m * 3] + r2[m * 3 + 1] + r2[m * 3 + 2]) / 3;
    BF.r2 = vals;
    return body.draw(BF);
  }
  // the report's player: the view end moves at real time; at the end it stops
  function setPlaying(on) {
    const st = stores[cur];
    if (!REPORT || !st) return;
    if (on && viewEnd >= 0.9999) { viewEnd = 0; $('viewend').value = 0; }
    playing = on;
    playAt = performance.now();
    $('play').textContent = on ? 'pause' : 'play';
    M.playing = on;
  }
  function playStep(now) {
    const st = stores[cur], L = st && st.live;
    if (!playing || !L || L.n < 2) return;
    const dur = L.t[(L.n - 1) % L.cap] - L.t[0];
    viewEnd = Math.min(1, viewEnd + (now - playAt) / 1000 / (dur > 0 ? dur : 1));
    playAt = now;
    $('viewend').value = Math.round(viewEnd * 1000);
    if (viewEnd >= 1) setPlaying(false);
    if (winS === 'all') dirtyI = true; else dirty = true;
  }
  function showTime() {
    const st = stores[cur];
    if (!REPORT || !st) return;
    const T = bodyTime(st);
    const s = T == null ? '' : 't = ' + T.toFixed(2) + ' s';
    if ($('tnow').textContent !== s) $('tnow').textContent = s;
  }
  // Frame loop: draw when something changed; count draws per second.
  let fpsCount = 0, fpsT = performance.now();
  function loop() {
    if (playing) playStep(performance.now());
    if (dirty || dirtyT || dirtyB || dirtyI) {
      draw(dirty ? null : { t: dirtyT, b: dirtyB, i: dirtyI });
      if (REPORT) showTime();
      dirty = dirtyT = dirtyB = dirtyI = false;
      M.draws++; fpsCount++;
    }
    const now = performance.now();
    if (now - fpsT >= 1000) { M.fps = Math.round(fpsCount * 1000 / (now - fpsT)); fpsCount = 0; fpsT = now; }
    requestAnimationFrame(loop);
  }
  // Benchmark hook: n full redraws back to back, ms per redraw.
  M.benchDraw = n => { const t = performance.now(); for (let i = 0; i < n; i++) draw(); return (performance.now() - t) / n; };
  // Benchmark hook: full redraws on every animation frame for ms milliseconds; resolves to the
  // redraws per second achieved (what a user sees, compositing included).
  M.animate = ms => new Promise(res => {
    const t0 = performance.now();
    let n = 0;
    const step = () => {
      draw(); n++;
      const t = performance.now() - t0;
      if (t < ms) requestAnimationFrame(step); else res(n * 1000 / t);
    };
    requestAnimationFrame(step);
  });
  // Seconds of history the current stream's live ring holds (60 s once full).
  M.historyS = () => {
    const L = stores[cur] && stores[cur].live;
    return L && L.n ? L.t[(L.n - 1) % L.cap] - L.t[Math.max(0, L.n - L.cap) % L.cap] : 0;
  };
  M.control = control;
  // panel (i) for tests: the projection of the last draw, a marker's screen position (CSS px in
  // the canvas, null when not drawn), the markers drawn and those drawn as gap-filled
  M.body3d = () => {
    const v = body.view, on = [], filled = [];
    for (let m = 0; m < body.nm; m++) { if (body.on[m]) on.push(body.info.markers[m]); if (body.on[m] === 2) filled.push(body.info.markers[m]); }
    return { yaw: v.yaw, pitch: v.pitch, zoom: v.zoom, up: v.up, s: v.s, cx: v.cx, cy: v.cy, c: Array.from(v.c), R: Array.from(v.R),
      w: v.w, h: v.h, dpr: v.dpr, drawn: on, filled, t: BF.t, tier: BF.tier };
  };
  M.bodyScreen = name => { const m = body.info.markers.indexOf(name); return m >= 0 && body.on[m] ? [body.sx[m], body.sy[m]] : null; };
  M.setViewEnd = u => { viewEnd = u; if (REPORT) $('viewend').value = Math.round(u * 1000); dirty = true; };
  M.animateBody = ms => new Promise(res => {   // benchmark: panel (i) alone on every animation frame
    const t0 = performance.now(), st = stores[cur], v = view(st);
    let n = 0;
    const step = () => {
      drawBody(st, v); n++;
      const t = performance.now() - t0;
      if (t < ms) requestAnimationFrame(step); else res(n * 1000 / t);
    };
    requestAnimationFrame(step);
  });
  M.chooseMarker = name => { const i = stores[cur].info.markers.indexOf(name); if (i >= 0) chooseMarker(i); return i; };
  M.setCutoff = v => { $('cutoff').value = v; cutoffInput(); };
  M.send = text => ws.send(text);
  M.heatInk = () => {   // fraction of non-white pixels inside the heatmap's plot area
    const c = $('pe-c'), g = c.getContext('2d'), P = Plot.PAD, d = window.devicePixelRatio || 1;
    const [cw, ch] = Plot.size(c);
    const x = Math.round(P.l * d) + 2, y = Math.round(P.t * d) + 2, w = Math.round((cw - P.l - P.r - 46) * d) - 4, h = Math.round((ch - P.t - P.b) * d) - 4;
    if (w <= 0 || h <= 0) return 0;
    const px = g.getImageData(x, y, w, h).data;
    let ink = 0;
    for (let i = 0; i < px.length; i += 4) if (px[i] < 235 || px[i + 1] < 235) ink++;
    return ink / (px.length / 4);
  };

  // ---------- offline report ----------
  function b64(s, T) {
    const bin = atob(s), u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new T(u.buffer);
  }
  function loadReport() {
    const R = REPORT, info = R.stream;
    const st = stores[info.stream] = new Store(info, Math.max(1, R.frames.n));
    const L = st.live;
    L.n = R.frames.n;
    L.t.set(b64(R.frames.t, Float64Array));
    for (const [k, f] of [['pos', 'pos'], ['raw', 'raw'], ['spd', 'speed'], ['rspd', 'raw_speed'], ['acc', 'accel'], ['racc', 'raw_accel']])
      L[k].set(b64(R.frames[f], Float32Array));
    if (R.frames.filled) L.fil.set(b64(R.frames.filled, Uint8Array));
    const S = st.set;
    S.n = R.settled.n;
    S.t.set(b64(R.settled.t, Float64Array));
    for (const [k, f] of [['pos', 'pos'], ['spd', 'speed'], ['acc', 'accel']]) S[k].set(b64(R.settled[f], Float32Array));
    const B = st.bands;
    B.n = R.bands.n;
    if (B.n) {
      B.t.set(b64(R.bands.t, Float64Array));
      B.r2.set(b64(R.bands.region2, Float32Array));
      B.probe.set(b64(R.bands.probe, Float32Array));
    }
    st.probeHz = R.bands.probe_hz;
    st.r2mean = new Float32Array(st.nm * 3).fill(NaN);
    for (let k = 0; k < st.nm * 3; k++) {
      let s = 0, c = 0;
      for (let i = 0; i < B.n; i++) { const v = B.r2[i * st.nm * 3 + k]; if (v === v) { s += v; c++; } }
      st.r2mean[k] = c ? s / c : NaN;
    }
    for (const e of R.events) logEvent(e.kind, info.stream, (e.marker ? e.marker + ': ' : '') + e.detail, e.seq);
    M.recv.frame = L.n; M.recv.settled = S.n; M.recv.bands = B.n; M.recv.event = R.events.length; M.recv.stream = 1;
    setStreamInfo(info);
  }
  function loadReportSpectrum(st) {
    const R = REPORT.spectrum, nm = st.nm;
    if (!R.rows || !R.levels[marker]) { st.spec = null; return; }
    const lev = b64(R.levels[marker], Uint8Array), t = b64(R.t, Float64Array);
    st.heat = new Plot.Heatmap(R.rows);
    st.heat.reset(R.bins);
    for (let r = 0; r < R.rows; r++) st.heat.push(lev.subarray(r * R.bins, (r + 1) * R.bins), t[r]);
    st.heatDf = R.df;
    const mean = b64(R.mean[marker], Float32Array);
    st.spec = { rows: [0, 1, 2].map(a => Array.from(mean.subarray(a * R.bins, (a + 1) * R.bins))), df: R.df };
    M.recv.spectrum = R.rows;
    void nm;
  }

  build();
  if (REPORT) loadReport(); else connect();
  watchVisibility();
  window.addEventListener('resize', () => { dirty = true; });
  requestAnimationFrame(loop);
})();
