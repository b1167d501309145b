/* client/web/plot.js — the dashboard's small canvas plotting kit (no library): time-series line
 * plots read straight from ring buffers with min/max decimation per pixel column (so 60 s at
 * 120 Hz draws as fast as 1 s), a spectrum plot with shaded bands on a log amplitude axis, a
 * scrolling heatmap kept in an offscreen canvas (one row blitted per update), and bar charts.
 * Every plot draws its own axes, ticks and labels with units.
 */
'use strict';

const Plot = (() => {
  const PAD = { l: 62, r: 10, t: 22, b: 34 };
  const FONT = '11px system-ui, sans-serif';

  // Canvas sizes are read from layout only after a resize (reading clientWidth forces layout).
  let sizeGen = 1;
  window.addEventListener('resize', () => { sizeGen++; });
  function fit(cv) {
    const dpr = window.devicePixelRatio || 1;
    if (cv._gen !== sizeGen) { cv._gen = sizeGen; cv._w = cv.clientWidth; cv._h = cv.clientHeight; }
    const w = Math.max(50, cv._w), h = Math.max(40, cv._h);
    if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) {
      cv.width = Math.round(w * dpr);
      cv.height = Math.round(h * dpr);
    }
    // opaque canvases: the compositor need not blend them (much cheaper without a GPU)
    const g = cv.getContext('2d', { alpha: false });
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { g, w, h };
  }

  /* "nice" tick values covering [lo, hi] */
  function ticks(lo, hi, n) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map(k => k * p).find(s => s >= raw) || raw;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(v);
    return out;
  }

  function fmt(v) {
    const a = Math.abs(v);
    if (a === 0) return '0';
    if (a >= 1e5 || a < 1e-3) return v.toExponential(0);
    return +v.toPrecision(4) + '';
  }

  function frame(g, w, h, o) {
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    g.font = FONT;
    g.fillStyle = '#222';
    g.textBaseline = 'alphabetic';
    g.textAlign = 'left';
    if (o.title) g.fillText(o.title, PAD.l, 14);
    g.textAlign = 'center';
    if (o.xlabel) g.fillText(o.xlabel, PAD.l + (w - PAD.l - PAD.r) / 2, h - 4);
    if (o.ylabel) {
      g.save();
      g.translate(12, PAD.t + (h - PAD.t - PAD.b) / 2);
      g.rotate(-Math.PI / 2);
      g.fillText(o.ylabel, 0, 0);
      g.restore();
    }
  }

  function axes(g, w, h, x0, x1, y0, y1, logy) {
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    const X = v => PAD.l + (v - x0) / (x1 - x0) * pw;
    const Y = logy ? v => PAD.t + (1 - (Math.log10(v) - y0) / (y1 - y0)) * ph
                   : v => PAD.t + (1 - (v - y0) / (y1 - y0)) * ph;
    g.strokeStyle = '#eee';
    g.fillStyle = '#444';
    g.lineWidth = 1;
    g.font = FONT;
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (const v of ticks(x0, x1, Math.max(2, pw / 80))) {
      const x = X(v);
      g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, PAD.t + ph); g.stroke();
      g.fillText(fmt(v), x, PAD.t + ph + 3);
    }
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    const yt = logy ? ticks(Math.ceil(y0), Math.floor(y1), Math.max(2, ph / 30)).filter(Number.isInteger)
                    : ticks(y0, y1, Math.max(2, ph / 30));
    for (const v of yt) {
      const y = logy ? Y(Math.pow(10, v)) : Y(v);
      g.beginPath(); g.moveTo(PAD.l, y); g.lineTo(PAD.l + pw, y); g.stroke();
      g.fillText(logy ? '1e' + v : fmt(v), PAD.l - 4, y);
    }
    g.strokeStyle = '#888';
    g.strokeRect(PAD.l, PAD.t, pw, ph);
    return { X, Y, pw, ph };
  }

  function legend(g, w, series) {
    g.font = FONT;
    g.textAlign = 'right';
    g.textBaseline = 'alphabetic';
    let x = w - PAD.r;
    for (let i = series.length - 1; i >= 0; i--) {
      const s = series[i];
      g.fillStyle = s.color;
      g.fillText(s.name, x, 14);
      x -= g.measureText(s.name).width + 6;
      g.fillRect(x - 10, 9, 10, 3);
      x -= 16;
    }
  }

  /* Time series. src: { n (samples stored), cap (ring size), t: time ring (Float64Array),
   * get(series, i): value at ring slot i (NaN = none) }; o: { t0, t1 (s), series:[{name,color}],
   * title, xlabel, ylabel }. Returns the number of points drawn (0 = nothing to show). */
  // Scratch per-column aggregates (reused: no allocation per redraw).
  let colMn = new Float64Array(0), colMx = colMn, colLast = colMn;

  function lines(cv, src, o) {
    const { g, w, h } = fit(cv);
    frame(g, w, h, o);
    const cap = src.cap, tt = src.t, first = Math.max(0, src.n - cap);
    // Find the slots inside [t0, t1] (times grow with the write index).
    const T = k => tt[k % cap];
    let lo, hi;
    { let a = first, b = src.n; while (a < b) { const m = (a + b) >> 1; if (T(m) < o.t0) a = m + 1; else b = m; } lo = a; }
    { let a = lo, b = src.n; while (a < b) { const m = (a + b) >> 1; if (T(m) <= o.t1) a = m + 1; else b = m; } hi = a; }
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    const ncol = Math.max(1, Math.ceil(pw)), sx = pw / (o.t1 - o.t0);
    const live = o.series.map((x, i) => x.legendOnly ? -1 : i).filter(i => i >= 0);
    const decim = (hi - lo) / pw > 1;
    // Pass 1: the y range, and (when several samples share a pixel column) min/max/last per
    // column and series, so the data is read once per redraw.
    if (decim && colMn.length < ncol * live.length) {
      colMn = new Float64Array(ncol * live.length); colMx = new Float64Array(ncol * live.length);
      colLast = new Float64Array(ncol * live.length);
    }
    let ymin = Infinity, ymax = -Infinity;
    for (let si = 0; si < live.length; si++) {
      const s = live[si], base = si * ncol;
      if (decim) { colMn.fill(Infinity, base, base + ncol); colMx.fill(-Infinity, base, base + ncol); colLast.fill(NaN, base, base + ncol); }
      for (let k = lo; k < hi; k++) {
        const slot = k % cap, v = src.get(s, slot);
        if (v !== v) continue;
        if (v < ymin) ymin = v;
        if (v > ymax) ymax = v;
        if (decim) {
          let c = ((tt[slot] - o.t0) * sx) | 0;
          if (c >= ncol) c = ncol - 1;
          const q = base + c;
          if (v < colMn[q]) colMn[q] = v;
          if (v > colMx[q]) colMx[q] = v;
          colLast[q] = v;
        }
      }
    }
    if (!(ymax >= ymin)) { ymin = 0; ymax = 1; }
    if (ymax - ymin < 1e-9 * Math.max(1, Math.abs(ymax))) { ymin -= 0.5; ymax += 0.5; }
    const padv = (ymax - ymin) * 0.05;
    const A = axes(g, w, h, o.t0, o.t1, ymin - padv, ymax + padv, false);
    cv._scale = [ymin - padv, ymax + padv];   // for overlays drawn on the same axes
    legend(g, w, o.series);
    g.save();
    g.beginPath(); g.rect(PAD.l, PAD.t, A.pw, A.ph); g.clip();
    let drawn = 0;
    for (let si = 0; si < live.length; si++) {
      const s = live[si], base = si * ncol;
      if (decim) {
        // One 1-px rectangle per column from its min to its max, extended to the previous
        // column's last value so the trace stays connected, all in one filled path: far cheaper
        // to rasterise than a zig-zag stroke.
        g.fillStyle = o.series[s].color;
        g.beginPath();
        let prev = NaN;
        for (let c = 0; c < ncol; c++) {
          let a = colMn[base + c], b = colMx[base + c];
          if (!(b >= a)) { prev = NaN; continue; }
          if (prev === prev) { if (prev < a) a = prev; if (prev > b) b = prev; }
          const y0 = A.Y(b), y1 = A.Y(a);
          g.rect(PAD.l + c, y0, 1, Math.max(1, y1 - y0));
          prev = colLast[base + c];
          drawn++;
        }
        g.fill();
        continue;
      }
      g.strokeStyle = o.series[s].color;
      g.lineWidth = o.series[s].width || 1;   // 1 px: hairlines are the fast path of software rasterisers
      g.beginPath();
      let pen = false;
      for (let k = lo; k < hi; k++) {
        const v = src.get(s, k % cap);
        if (v !== v) { pen = false; continue; }
        const x = A.X(T(k)), y = A.Y(v);
        if (!pen) g.moveTo(x, y); else g.lineTo(x, y);
        pen = true; drawn++;
        if ((drawn & 127) === 0) { g.stroke(); g.beginPath(); g.moveTo(x, y); }
      }
      g.stroke();
    }
    g.restore();
    return drawn;
  }

  /* Spectrum: rows [[...x],[...y],[...z]] amplitude per bin, df Hz; shade: [{f0,f1,color,label}],
   * vlines: [{f,color,label}]. Log amplitude axis. */
  function spectrum(cv, rows, df, o) {
    const { g, w, h } = fit(cv);
    frame(g, w, h, o);
    const nb = rows.length ? rows[0].length : 0;
    const f1 = nb > 1 ? (nb - 1) * df : 1;
    let mx = -Infinity, mn = Infinity;
    for (const r of rows) for (let k = 1; k < r.length; k++) {
      const v = r[k];
      if (v > 0) { if (v > mx) mx = v; if (v < mn) mn = v; }
    }
    if (!(mx > 0)) { mx = 1; mn = 1e-4; }
    const y1 = Math.ceil(Math.log10(mx) + 0.05), y0 = Math.max(y1 - 7, Math.floor(Math.log10(mn)));
    const A = axes(g, w, h, 0, f1, y0, y1, true);
    for (const s of o.shade || []) {
      const a = A.X(Math.max(0, s.f0)), b = A.X(Math.min(f1, s.f1));
      if (b <= a) continue;
      g.fillStyle = s.color;
      g.fillRect(a, PAD.t, b - a, A.ph);
      g.fillStyle = '#333';
      g.textAlign = 'center';
      g.textBaseline = 'top';
      g.fillText(s.label, (a + b) / 2, PAD.t + 2);
    }
    for (const v of o.vlines || []) {
      const x = A.X(v.f);
      g.strokeStyle = v.color;
      g.setLineDash([4, 3]);
      g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, PAD.t + A.ph); g.stroke();
      g.setLineDash([]);
      g.fillStyle = v.color;
      g.textAlign = 'left';
      g.fillText(v.label, x + 3, PAD.t + 14);
    }
    legend(g, w, o.series);
    g.save();
    g.beginPath(); g.rect(PAD.l, PAD.t, A.pw, A.ph); g.clip();
    let drawn = 0;
    const floor = Math.pow(10, y0);
    rows.forEach((r, s) => {
      g.strokeStyle = o.series[s].color;
      g.lineWidth = 1;
      g.beginPath();
      for (let k = 1; k < r.length; k++) {
        const x = A.X(k * df), y = A.Y(Math.max(floor, r[k] > 0 ? r[k] : floor));
        if (k === 1) g.moveTo(x, y); else g.lineTo(x, y);
        drawn++;
      }
      g.stroke();
    });
    g.restore();
    return drawn;
  }

  /* Colour for a level 0..1 (log amplitude): white -> light blue -> dark navy (darker = stronger). */
  function shade(u) {
    u = u < 0 ? 0 : u > 1 ? 1 : u;
    const r = 255 * (1 - u) ** 1.2, gg = 255 * (1 - 0.85 * u) ** 1.1, b = 255 * (1 - 0.55 * u);
    return [r | 0, gg | 0, b | 0];
  }
  const LUT = new Uint8Array(256 * 3);
  for (let i = 0; i < 256; i++) LUT.set(shade(i / 255), i * 3);

  /* A scrolling heatmap: rows of bytes (level 0..255), frequency across, time down (newest at the
   * bottom). Keeps up to `rows` rows in an offscreen canvas. */
  class Heatmap {
    constructor(rows) {
      this.maxRows = rows;
      this.bins = 0;
      this.n = 0;
      this.off = document.createElement('canvas');
      this.t = new Float64Array(rows);
    }
    reset(bins) {
      this.bins = bins;
      this.n = 0;
      this.off.width = Math.max(1, bins);
      this.off.height = this.maxRows;
      const g = this.off.getContext('2d');
      g.fillStyle = '#fff';
      g.fillRect(0, 0, this.off.width, this.off.height);
      this.img = g.createImageData(Math.max(1, bins), 1);
    }
    push(levels, t) {
      if (levels.length !== this.bins) this.reset(levels.length);
      const d = this.img.data;
      for (let k = 0; k < levels.length; k++) {
        const i = levels[k] * 3;
        d[k * 4] = LUT[i]; d[k * 4 + 1] = LUT[i + 1]; d[k * 4 + 2] = LUT[i + 2]; d[k * 4 + 3] = 255;
      }
      this.off.getContext('2d').putImageData(this.img, 0, this.n % this.maxRows);
      this.t[this.n % this.maxRows] = t;
      this.n++;
    }
    /* o: {df, title, xlabel, ylabel, lo, hi (log10 mm of levels 0 and 255)}. */
    draw(cv, o) {
      const { g, w, h } = fit(cv);
      frame(g, w, h, o);
      const rows = Math.min(this.n, this.maxRows);
      const f1 = this.bins > 1 ? (this.bins - 1) * o.df : 1;
      const tNew = rows ? this.t[(this.n - 1) % this.maxRows] : 0;
      const tOld = rows ? this.t[(this.n - rows) % this.maxRows] : 0;
      const pw = w - PAD.l - PAD.r - 46, ph = h - PAD.t - PAD.b;
      // axes: frequency across, time down (older at the top)
      const A = axes(g, w - 46, h, 0, f1, 0, 1, false);
      g.fillStyle = '#fff';
      g.fillRect(PAD.l - 60, PAD.t - 1, 58, ph + 2);
      g.fillStyle = '#444';
      g.textAlign = 'right';
      g.textBaseline = 'middle';
      for (const v of ticks(tOld, tNew, Math.max(2, ph / 30))) {
        const y = PAD.t + (rows > 1 ? (v - tOld) / (tNew - tOld || 1) : 0) * ph;
        g.fillText(fmt(v), PAD.l - 4, y);
      }
      g.imageSmoothingEnabled = false;
      if (rows) {
        const start = (this.n - rows) % this.maxRows;
        const firstPart = Math.min(rows, this.maxRows - start);
        const rh = ph / rows;
        g.drawImage(this.off, 0, start, this.bins, firstPart, PAD.l, PAD.t, A.pw, firstPart * rh);
        if (firstPart < rows)
          g.drawImage(this.off, 0, 0, this.bins, rows - firstPart, PAD.l, PAD.t + firstPart * rh,
                      A.pw, (rows - firstPart) * rh);
      }
      g.strokeStyle = '#888';
      g.strokeRect(PAD.l, PAD.t, pw, ph);
      // colour bar (log scale)
      const bx = w - PAD.r - 30, by = PAD.t, bh = ph;
      for (let i = 0; i < bh; i++) {
        const c = shade(1 - i / bh);
        g.fillStyle = `rgb(${c[0]},${c[1]},${c[2]})`;
        g.fillRect(bx, by + i, 10, 1.5);
      }
      g.strokeRect(bx, by, 10, bh);
      g.fillStyle = '#444';
      g.textAlign = 'left';
      g.font = '10px system-ui, sans-serif';
      for (let e = Math.ceil(o.lo); e <= o.hi; e++)
        g.fillText('1e' + e, bx + 12, by + (1 - (e - o.lo) / (o.hi - o.lo)) * bh);
      g.fillText('mm', bx - 2, by - 8);
      return rows;
    }
  }

  /* Bars: values per label (NaN = none), log axis when o.logy. Returns the bars drawn. */
  function bars(cv, labels, values, o) {
    const { g, w, h } = fit(cv);
    frame(g, w, h, o);
    let mx = -Infinity, mn = Infinity;
    for (const v of values) if (v > 0) { if (v > mx) mx = v; if (v < mn) mn = v; }
    if (!(mx > 0)) { mx = 1; mn = 0.1; }
    const y1 = Math.ceil(Math.log10(mx) + 0.01), y0 = Math.min(y1 - 1, Math.floor(Math.log10(mn)));
    const A = axes(g, w, h, 0, labels.length, y0, y1, true);
    g.fillStyle = '#fff';
    g.fillRect(0, PAD.t + A.ph + 1, w, PAD.b - 14);
    const bw = A.pw / Math.max(1, labels.length);
    let drawn = 0;
    g.save();
    for (let i = 0; i < labels.length; i++) {
      const v = values[i];
      const x = PAD.l + i * bw;
      if (v > 0) {
        const y = A.Y(v);
        g.fillStyle = i === o.highlight ? '#d35400' : '#2e86c1';
        g.fillRect(x + bw * 0.1, y, bw * 0.8, PAD.t + A.ph - y);
        drawn++;
      }
      if (bw >= 9) {
        g.save();
        g.translate(x + bw / 2 + 3, PAD.t + A.ph + 3);
        g.rotate(-Math.PI / 2);
        g.fillStyle = '#333';
        g.font = '9px system-ui, sans-serif';
        g.textAlign = 'right';
        g.textBaseline = 'middle';
        g.fillText(labels[i].slice(0, 8), 0, -3);
        g.restore();
      }
    }
    g.restore();
    return drawn;
  }

  return { lines, spectrum, bars, Heatmap, PAD, size: cv => { fit(cv); return [cv._w, cv._h]; } };
})();
