/* client/web/plot.js — the dashboard's small canvas plotting kit (no library).
 *
 * Time-series plots read straight from ring buffers and rasterise their lines themselves, per
 * device-pixel column, into one reused ImageData: a column holds the span of the samples that
 * fall in it plus the line to its neighbours, so 60 s at 120 Hz (7200 samples) costs 7200 min/max
 * updates and one short span per column, not a 7200-vertex path for the canvas to rasterise —
 * and it looks like the line through every sample. Also a spectrum plot with shaded bands on a
 * log amplitude axis, a scrolling heatmap kept in an offscreen canvas (one row written per
 * update), and bar charts. Every plot draws its own axes, ticks and labels with units; what does
 * not change between redraws (background, title, axis names, legend, colour bar, bar labels) is
 * painted once into an offscreen "static layer" per canvas and blitted.
 *
 * Callers pass an options object `o` per plot and keep it while its static content holds: the
 * static layer is repainted when `o` is a different object or the canvas changed size.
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
    const f = cv._fit || (cv._fit = { g: cv.getContext('2d', { alpha: false }), w: 0, h: 0, dpr: 1 });
    f.w = w; f.h = h; f.dpr = dpr;
    f.g.setTransform(dpr, 0, 0, dpr, 0, 0);
    return f;
  }

  /* Tick step for about n "nice" ticks over [lo, hi] (1, 2 or 5 times a power of ten). */
  function tickStep(lo, hi, n) {
    const raw = (hi - lo) / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    return raw <= p ? p : raw <= 2 * p ? 2 * p : raw <= 5 * p ? 5 * p : 10 * p;
  }

  // Tick labels, formatted once per value (the same few values recur redraw after redraw).
  const labels = new Map();
  function fmt(v) {
    let s = labels.get(v);
    if (s !== undefined) return s;
    const a = Math.abs(v);
    s = a === 0 ? '0' : a >= 1e5 || a < 1e-3 ? v.toExponential(0) : +v.toPrecision(4) + '';
    if (labels.size > 4000) labels.clear();
    labels.set(v, s);
    return s;
  }

  function frame(g, w, h, o) {
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    g.font = FONT;
    g.fillStyle = '#222';
    g.textBaseline = 'alphabetic';
    g.textAlign = 'left';
    if (o.title) g.fillText(o.series ? fitText(g, o.title, w - PAD.l - PAD.r - legendWidth(g, o.series) - 8) : o.title, PAD.l, 14);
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

  function legendWidth(g, series) {
    let x = 0;
    for (let i = 0; i < series.length; i++) x += g.measureText(series[i].name).width + 22;
    return x;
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

  /* The static layer: painted when `o` or the canvas size changed, then blitted. `extra(g, w, h,
   * o)` paints plot-specific static parts. Leaves the context in CSS pixels. */
  function base(cv, f, o, extra) {
    if (cv._bgO !== o || cv._bgW !== cv.width || cv._bgH !== cv.height) {
      const off = cv._bg || (cv._bg = document.createElement('canvas'));
      off.width = cv.width;
      off.height = cv.height;
      const g = off.getContext('2d', { alpha: false });
      g.setTransform(f.dpr, 0, 0, f.dpr, 0, 0);
      frame(g, f.w, f.h, o);
      if (o.series) legend(g, f.w, o.series);
      if (extra) extra(g, f.w, f.h, o);
      cv._bgO = o; cv._bgW = cv.width; cv._bgH = cv.height;
    }
    f.g.setTransform(1, 0, 0, 1, 0, 0);
    f.g.drawImage(cv._bg, 0, 0);
    f.g.setTransform(f.dpr, 0, 0, f.dpr, 0, 0);
  }

  /* Axes over the plot area: grid lines (unless o.grid === false), tick labels, the frame.
   * flags: logy (y0, y1 are log10 values; ticks at the integer decades), noX, noY. */
  function axes(g, w, h, x0, x1, y0, y1, flags) {
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    const logy = flags & LOGY;
    g.strokeStyle = '#eee';
    g.fillStyle = '#444';
    g.lineWidth = 1;
    g.font = FONT;
    if (!(flags & NOX) && x1 > x0) {
      g.textAlign = 'center';
      g.textBaseline = 'top';
      const step = tickStep(x0, x1, Math.max(2, pw / 80));
      for (let i = Math.ceil(x0 / step); i * step <= x1 + step * 1e-9; i++) {
        const v = i * step, x = PAD.l + (v - x0) / (x1 - x0) * pw;
        if (!(flags & NOGRID)) { g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, PAD.t + ph); g.stroke(); }
        g.fillText(fmt(v), x, PAD.t + ph + 3);
      }
    }
    if (!(flags & NOY) && y1 > y0) {
      g.textAlign = 'right';
      g.textBaseline = 'middle';
      const step = logy ? Math.max(1, Math.ceil(tickStep(y0, y1, Math.max(2, ph / 30)))) : tickStep(y0, y1, Math.max(2, ph / 30));
      for (let i = Math.ceil(y0 / step); i * step <= y1 + step * 1e-9; i++) {
        const v = i * step, y = PAD.t + (1 - (v - y0) / (y1 - y0)) * ph;
        if (!(flags & NOGRID)) { g.beginPath(); g.moveTo(PAD.l, y); g.lineTo(PAD.l + pw, y); g.stroke(); }
        g.fillText(logy ? DECADE[v + 40] || '1e' + v : fmt(v), PAD.l - 4, y);
      }
    }
    g.strokeStyle = '#888';
    g.strokeRect(PAD.l - 0.5, PAD.t - 0.5, pw + 1, ph + 1);
    return { pw, ph };
  }
  const LOGY = 1, NOX = 2, NOY = 4, NOGRID = 8;
  const DECADE = [];
  for (let e = -40; e <= 40; e++) DECADE.push('1e' + e);

  // ---------- time series ----------

  // Scratch per-column spans of every series of the plot being drawn (reused, never shrunk).
  let colLo = new Float32Array(0), colHi = colLo;

  /* Ring index range [lo, hi) of the samples with time in [t0, t1] (times grow with the index). */
  function lowerBound(R, a, b, t) {
    while (a < b) { const m = (a + b) >> 1; if (R.t[m % R.cap] < t) a = m + 1; else b = m; }
    return a;
  }
  function upperBound(R, a, b, t) {
    while (a < b) { const m = (a + b) >> 1; if (R.t[m % R.cap] <= t) a = m + 1; else b = m; }
    return a;
  }

  /* One series into the column spans colLo/colHi[q0 .. q0+ncol): value-space min and max per
   * column of the line through the samples (x in columns from the plot's left edge). Returns the
   * number of samples read. */
  function spans(s, t0, sx, t1, ncol, q0) {
    const R = s.ring, cap = R.cap, tt = R.t, arr = s.arr, stride = s.stride, off = s.off;
    const first = Math.max(0, R.n - cap);
    let lo = lowerBound(R, first, R.n, t0), hi = upperBound(R, lo, R.n, t1);
    if (lo > first) lo--;        // one sample beyond each edge: the line runs to the plot's edges
    if (hi < R.n) hi++;
    let px = NaN, pv = 0;
    for (let k = lo; k < hi; k++) {
      const slot = k % cap, v = arr[slot * stride + off];
      if (v !== v) { px = NaN; continue; }
      const x = (tt[slot] - t0) * sx;
      const c1 = Math.floor(x);
      if (px !== px || Math.floor(px) === c1) {
        if (c1 >= 0 && c1 < ncol) {
          const q = q0 + c1;
          if (v < colLo[q]) colLo[q] = v;
          if (v > colHi[q]) colHi[q] = v;
          if (px === px) { if (pv < colLo[q]) colLo[q] = pv; if (pv > colHi[q]) colHi[q] = pv; }
        }
      } else {
        // the segment from the previous sample crosses columns: each column gets the part of
        // the line inside it (its values where the line enters and leaves)
        let xa = px, va = pv, xb = x, vb = v;
        if (xb < xa) { xa = x; va = v; xb = px; vb = pv; }
        const ca = Math.floor(xa), cb = Math.floor(xb), slope = (vb - va) / (xb - xa);
        const from = ca < 0 ? 0 : ca, to = cb >= ncol ? ncol - 1 : cb;
        for (let c = from; c <= to; c++) {
          const ve = c > ca ? va + (c - xa) * slope : va, vl = c < cb ? va + (c + 1 - xa) * slope : vb;
          const q = q0 + c;
          const mn = ve < vl ? ve : vl, mx = ve < vl ? vl : ve;
          if (mn < colLo[q]) colLo[q] = mn;
          if (mx > colHi[q]) colHi[q] = mx;
        }
      }
      px = x; pv = v;
    }
    return hi - lo;
  }

  /* "#rrggbb" as a little-endian RGBA pixel (ImageData byte order R, G, B, A). */
  function pixel(css) {
    const n = parseInt(css.slice(1), 16);
    return (0xff000000 | (n & 255) << 16 | (n & 0xff00) | (n >> 16 & 255)) >>> 0;
  }
  function blend(p, c, a) {
    const r = p & 255, g = p >> 8 & 255, b = p >> 16 & 255;
    return (0xff000000 | (b + ((c >> 16 & 255) - b) * a) << 16 | (g + ((c >> 8 & 255) - g) * a) << 8 |
      (r + ((c & 255) - r) * a)) >>> 0;
  }
  const WHITE = 0xffffffff, GRID = pixel('#eeeeee');

  /* Time series: o = { series: [{ name, color, ring: { n, cap, t (Float64Array of times, s) },
   * arr, stride, off }], title, xlabel, ylabel }; the value at ring slot i is
   * arr[i * stride + off] (NaN = none). Draws the window [t0, t1] with the series in order (later
   * ones on top), the y axis fitted to what is visible. Returns the columns drawn (0 = nothing). */
  function lines(cv, t0, t1, o) {
    const f = fit(cv), g = f.g, w = f.w, h = f.h, dpr = f.dpr;
    base(cv, f, o);
    const pl = Math.round(PAD.l * dpr), pt = Math.round(PAD.t * dpr);
    const ncol = Math.max(1, Math.round((w - PAD.r) * dpr) - pl), nrow = Math.max(1, Math.round((h - PAD.b) * dpr) - pt);
    const S = o.series, ns = S.length, nq = ns * ncol;
    if (colLo.length < nq) { colLo = new Float32Array(nq); colHi = new Float32Array(nq); }
    colLo.fill(Infinity, 0, nq);
    colHi.fill(-Infinity, 0, nq);
    const sx = ncol / (t1 - t0);
    for (let si = 0; si < ns; si++) if (t1 > t0) spans(S[si], t0, sx, t1, ncol, si * ncol);
    let ymin = Infinity, ymax = -Infinity;
    for (let q = 0; q < nq; q++) {
      if (colLo[q] < ymin) ymin = colLo[q];
      if (colHi[q] > ymax) ymax = colHi[q];
    }
    if (!(ymax >= ymin)) { ymin = 0; ymax = 1; }
    if (ymax - ymin < 1e-9 * Math.max(1, Math.abs(ymax))) { ymin -= 0.5; ymax += 0.5; }
    const padv = (ymax - ymin) * 0.05, y0 = ymin - padv, y1 = ymax + padv;

    // the plot area in device pixels: background, grid, then the lines
    let img = cv._img;
    if (!img || img.width !== ncol || img.height !== nrow) {
      img = cv._img = g.createImageData(ncol, nrow);
      cv._px = new Uint32Array(img.data.buffer);
    }
    const P = cv._px;
    P.fill(WHITE);
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    {
      const step = tickStep(t0, t1, Math.max(2, pw / 80));
      for (let i = Math.ceil(t0 / step); i * step <= t1; i++) {
        const c = Math.round(((i * step - t0) * sx));
        if (c >= 0 && c < ncol) for (let r = 0; r < nrow; r++) P[r * ncol + c] = GRID;
      }
      const ys = tickStep(y0, y1, Math.max(2, ph / 30));
      for (let i = Math.ceil(y0 / ys); i * ys <= y1; i++) {
        const r = Math.round((y1 - i * ys) / (y1 - y0) * nrow);
        if (r >= 0 && r < nrow) P.fill(GRID, r * ncol, (r + 1) * ncol);
      }
    }
    const sy = nrow / (y1 - y0), half = 0.5 * dpr;
    let drawn = 0;
    for (let si = 0; si < ns; si++) {
      const s = S[si];
      if (s._px === undefined || s._css !== s.color) { s._px = pixel(s.color); s._css = s.color; }
      const col = s._px, q0 = si * ncol;
      for (let c = 0; c < ncol; c++) {
        const lo = colLo[q0 + c], hi = colHi[q0 + c];
        if (!(hi >= lo)) continue;
        // rows a..b (floats, top down) covered by a line 1 device pixel thick; partial rows at
        // the ends are blended by their coverage
        let a = (y1 - hi) * sy - half, b = (y1 - lo) * sy + half;
        if (a < 0) a = 0;
        if (b > nrow) b = nrow;
        if (b <= a) continue;
        drawn++;
        const ra = Math.floor(a), rb = Math.ceil(b) - 1;
        if (ra === rb) { const i = ra * ncol + c; P[i] = blend(P[i], col, b - a); continue; }
        const ca = ra + 1 - a, cb = b - rb;
        P[ra * ncol + c] = ca >= 0.999 ? col : blend(P[ra * ncol + c], col, ca);
        for (let r = ra + 1; r < rb; r++) P[r * ncol + c] = col;
        P[rb * ncol + c] = cb >= 0.999 ? col : blend(P[rb * ncol + c], col, cb);
      }
    }
    g.putImageData(img, pl, pt);
    axes(g, w, h, t0, t1, y0, y1, NOGRID);
    return drawn;
  }

  // ---------- spectrum ----------

  /* Spectrum: rows [x, y, z] of amplitude per bin (bin k at k*df Hz), drawn from bin 1 on a log
   * amplitude axis; o.shade: [{f0, f1, color, label}], o.vlines: [{f, color, label}]. */
  function spectrum(cv, rows, df, o) {
    const f = fit(cv), g = f.g, w = f.w, h = f.h;
    base(cv, f, o);
    const nb = rows.length ? rows[0].length : 0;
    const f1 = nb > 1 ? (nb - 1) * df : 1;
    let mx = -Infinity, mn = Infinity;
    for (let s = 0; s < rows.length; s++) {
      const r = rows[s];
      for (let k = 1; k < r.length; k++) {
        const v = r[k];
        if (v > 0) { if (v > mx) mx = v; if (v < mn) mn = v; }
      }
    }
    if (!(mx > 0)) { mx = 1; mn = 1e-4; }
    const y1 = Math.ceil(Math.log10(mx) + 0.05), y0 = Math.max(y1 - 7, Math.floor(Math.log10(mn)));
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    const X = v => PAD.l + v / f1 * pw;
    const sh = o.shade || [];
    g.font = FONT;
    for (let i = 0; i < sh.length; i++) {
      const s = sh[i], a = X(Math.max(0, s.f0)), b = X(Math.min(f1, s.f1));
      if (b <= a) continue;
      g.fillStyle = s.color;
      g.fillRect(a, PAD.t, b - a, ph);
    }
    axes(g, w, h, 0, f1, y0, y1, LOGY);
    g.textAlign = 'center';
    g.textBaseline = 'top';
    g.fillStyle = '#333';
    for (let i = 0; i < sh.length; i++) {
      const s = sh[i], a = X(Math.max(0, s.f0)), b = X(Math.min(f1, s.f1));
      if (b > a) g.fillText(s.label, (a + b) / 2, PAD.t + 2);
    }
    const vl = o.vlines || [];
    g.textAlign = 'left';
    for (let i = 0; i < vl.length; i++) {
      const v = vl[i], x = X(v.f);
      g.strokeStyle = v.color;
      g.setLineDash(DASH);
      g.beginPath(); g.moveTo(x, PAD.t); g.lineTo(x, PAD.t + ph); g.stroke();
      g.setLineDash(NODASH);
      g.fillStyle = v.color;
      g.fillText(v.label, x + 3, PAD.t + 14);
    }
    g.save();
    g.beginPath(); g.rect(PAD.l, PAD.t, pw, ph); g.clip();
    let drawn = 0;
    const floor = Math.pow(10, y0), ly = ph / (y1 - y0);
    for (let s = 0; s < rows.length; s++) {
      const r = rows[s];
      g.strokeStyle = o.series[s].color;
      g.lineWidth = 1;
      g.beginPath();
      for (let k = 1; k < r.length; k++) {
        const v = r[k] > floor ? r[k] : floor;
        const x = X(k * df), y = PAD.t + (y1 - Math.log10(v)) * ly;
        if (k === 1) g.moveTo(x, y); else g.lineTo(x, y);
        drawn++;
      }
      g.stroke();
    }
    g.restore();
    return drawn;
  }
  const DASH = [4, 3], NODASH = [];

  // ---------- heatmap ----------

  /* Colour for a level 0..1 (log amplitude): white -> light blue -> dark navy (darker = stronger). */
  function shade(u) {
    u = u < 0 ? 0 : u > 1 ? 1 : u;
    const r = 255 * (1 - u) ** 1.2, gg = 255 * (1 - 0.85 * u) ** 1.1, b = 255 * (1 - 0.55 * u);
    return [r | 0, gg | 0, b | 0];
  }
  const LUT = new Uint8Array(256 * 3);
  for (let i = 0; i < 256; i++) LUT.set(shade(i / 255), i * 3);
  const HEAT_BAR = 46;   // the colour bar's strip at the right of the heatmap

  function colourBar(g, w, h, o) {
    const bx = w - PAD.r - 30, by = PAD.t, bh = h - PAD.t - PAD.b;
    for (let i = 0; i < bh; i++) {
      const c = shade(1 - i / bh);
      g.fillStyle = `rgb(${c[0]},${c[1]},${c[2]})`;
      g.fillRect(bx, by + i, 10, 1.5);
    }
    g.strokeStyle = '#888';
    g.strokeRect(bx, by, 10, bh);
    g.fillStyle = '#444';
    g.textAlign = 'left';
    g.textBaseline = 'middle';
    g.font = '10px system-ui, sans-serif';
    for (let e = Math.ceil(o.lo); e <= o.hi; e++)
      g.fillText('1e' + e, bx + 12, by + (1 - (e - o.lo) / (o.hi - o.lo)) * bh);
    g.textBaseline = 'alphabetic';
    g.fillText('mm', bx - 2, by - 8);
  }

  /* A scrolling heatmap: rows of bytes (level 0..255), frequency across, time down (newest at the
   * bottom). Keeps up to `rows` rows in an offscreen canvas used as a ring: a new row is one
   * putImageData of one line, drawing is two blits. */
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
    /* o: {df, title, xlabel, ylabel, lo, hi (log10 mm of levels 0 and 255)}. Returns the rows. */
    draw(cv, o) {
      const f = fit(cv), g = f.g, w = f.w, h = f.h;
      base(cv, f, o, colourBar);
      const rows = Math.min(this.n, this.maxRows);
      const f1 = this.bins > 1 ? (this.bins - 1) * o.df : 1;
      const tNew = rows ? this.t[(this.n - 1) % this.maxRows] : 0;
      const tOld = rows ? this.t[(this.n - rows) % this.maxRows] : 0;
      const pw = w - PAD.l - PAD.r - HEAT_BAR, ph = h - PAD.t - PAD.b;
      g.imageSmoothingEnabled = false;
      if (rows) {
        const start = (this.n - rows) % this.maxRows;
        const firstPart = Math.min(rows, this.maxRows - start);
        const rh = ph / rows;
        g.drawImage(this.off, 0, start, this.bins, firstPart, PAD.l, PAD.t, pw, firstPart * rh);
        if (firstPart < rows)
          g.drawImage(this.off, 0, 0, this.bins, rows - firstPart, PAD.l, PAD.t + firstPart * rh,
                      pw, (rows - firstPart) * rh);
      }
      // frequency across (ticks below), time down (older at the top)
      axes(g, w - HEAT_BAR, h, 0, f1, 0, 1, NOY | NOGRID);
      if (rows > 1 && tNew > tOld) {
        g.fillStyle = '#444';
        g.textAlign = 'right';
        g.textBaseline = 'middle';
        const step = tickStep(tOld, tNew, Math.max(2, ph / 30));
        for (let i = Math.ceil(tOld / step); i * step <= tNew; i++)
          g.fillText(fmt(i * step), PAD.l - 4, PAD.t + (i * step - tOld) / (tNew - tOld) * ph);
      }
      return rows;
    }
  }

  // ---------- bars ----------

  /* s shortened from the middle ("LeftHa…dex1") to fit maxW pixels in g's font; whole if it fits. */
  function fitText(g, s, maxW) {
    if (g.measureText(s).width <= maxW) return s;
    let a = Math.ceil(s.length / 2), b = s.length - a;   // keep s[0, a) and s[s.length - b, end)
    while (a + b > 1) {
      if (a >= b) a--; else b--;
      const t = s.slice(0, a) + '…' + s.slice(s.length - b);
      if (g.measureText(t).width <= maxW) return t;
    }
    return '…';
  }
  const BAR_FONT = '10px system-ui, sans-serif', BAR_LABEL_MAX = 96;

  /* The height (CSS px) under the bars that their rotated labels need: the longest name, at most
   * BAR_LABEL_MAX (longer ones are shortened from the middle). Once per options object. */
  function barLabelSpace(g, o) {
    if (o._lh !== undefined) return o._lh;
    g.font = BAR_FONT;
    let mx = 0;
    for (let i = 0; i < o.labels.length; i++) mx = Math.max(mx, g.measureText(o.labels[i]).width);
    return (o._lh = Math.min(BAR_LABEL_MAX, Math.ceil(mx)) + 8);
  }

  function barLabels(g, w, h, o) {
    const n = o.labels.length, bw = (w - PAD.l - PAD.r) / Math.max(1, n);
    const lh = barLabelSpace(g, o), hb = h - Math.max(0, lh - PAD.b);
    // every k-th label when the bars are narrower than a line of text (hover names every bar)
    const k = Math.max(1, Math.ceil(11 / bw));
    g.fillStyle = '#333';
    g.font = BAR_FONT;
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    for (let i = 0; i < n; i += k) {
      g.save();
      g.translate(PAD.l + i * bw + bw / 2, hb - PAD.b + 4);
      g.rotate(-Math.PI / 2);
      g.fillText(fitText(g, o.labels[i], lh - 8), 0, 0);
      g.restore();
    }
  }

  /* Bars: one per o.labels entry, values (NaN = none) on a log axis; o.highlight: the index drawn
   * in orange. Returns the bars drawn. */
  function bars(cv, values, o) {
    const f = fit(cv), g = f.g, w = f.w;
    base(cv, f, o, barLabels);
    const h = f.h - Math.max(0, barLabelSpace(g, o) - PAD.b);   // the labels' room below
    let mx = -Infinity, mn = Infinity;
    for (let i = 0; i < values.length; i++) { const v = values[i]; if (v > 0) { if (v > mx) mx = v; if (v < mn) mn = v; } }
    if (!(mx > 0)) { mx = 1; mn = 0.1; }
    const y1 = Math.ceil(Math.log10(mx) + 0.01), y0 = Math.min(y1 - 1, Math.floor(Math.log10(mn)));
    const pw = w - PAD.l - PAD.r, ph = h - PAD.t - PAD.b;
    axes(g, w, h, 0, 1, y0, y1, LOGY | NOX);
    const bw = pw / Math.max(1, o.labels.length);
    let drawn = 0;
    for (let i = 0; i < o.labels.length; i++) {
      const v = values[i];
      if (!(v > 0)) continue;
      const y = PAD.t + (y1 - Math.log10(v)) / (y1 - y0) * ph;
      g.fillStyle = i === o.highlight ? '#d35400' : '#2e86c1';
      g.fillRect(PAD.l + i * bw + bw * 0.1, y, bw * 0.8, PAD.t + ph - y);
      drawn++;
    }
    cv._barW = bw; cv._barN = o.labels.length;
    return drawn;
  }

  /* The bar under x (CSS px in the canvas) at the last bars() draw, or -1. */
  function barAt(cv, x) {
    const i = Math.floor((x - PAD.l) / cv._barW);
    return cv._barW > 0 && i >= 0 && i < cv._barN ? i : -1;
  }

  return { lines, spectrum, bars, barAt, fitText, Heatmap, PAD, HEAT_BAR, size: cv => { fit(cv); return [cv._w, cv._h]; } };
})();
