/* client/web/body3d.js — panel (i): the body in 3D on a 2D canvas, drawn by its own code (no
 * library): every marker of one frame as a dot, the raw input overlaid as small grey dots,
 * segments along the skeleton (the stream's `parents`, else the class chain), an orthographic
 * projection the user turns (drag), zooms (wheel) and resets (double-click); a click picks the
 * nearest marker. Colour by class, speed or region-2 RMS, with a legend; gap-filled samples are
 * drawn as rings, missing ones not at all.
 *
 * The projection: world (x, y, z) in mm -> body axes (right X, up U, toward the viewer D) by the
 * up axis (Y-up: X=x, U=y, D=z; Z-up: X=x, U=z, D=-y; "down" flips U and X), then a turn by yaw
 * about U and a tilt by pitch about X. Screen: sx = cx + s·(X' − X'c), sy = cy − s·(U' − U'c),
 * c the centroid of the frame's drawn markers, s = zoom · 0.48 · min(w, h) / extent (extent: the
 * largest distance of a marker from the centroid in the first frame drawn after a reset).
 * `view` holds these numbers after every draw (tests compute the expected pixels from them).
 * A draw allocates nothing: screen positions and colour indices live in typed arrays sized per
 * stream.
 */
'use strict';

const Body3D = (() => {
  const CHAIN = ['hand', 'wrist', 'elbow', 'shoulder', 'neck', 'upper_spine', 'waist', 'hips'];
  const CLASS_COL = { hand: '#e6194b', wrist: '#f58231', elbow: '#b8860b', shoulder: '#3cb44b', neck: '#911eb4',
    upper_spine: '#4363d8', waist: '#008080', hips: '#000075', other: '#808080' };
  // a sequential scale (dark blue -> teal -> yellow), 8 steps, for speed and region-2 RMS
  const RAMP = ['#30123b', '#4145ab', '#2f8bbe', '#1fb7a2', '#63d06a', '#b5de2b', '#f3c63a', '#f7742f'];
  const NICE = [10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000, 100000];
  const NICE_S = NICE.map(v => String(v));
  const DECADE = {};
  for (let e = -8; e <= 8; e++) DECADE[e] = '1e' + e;
  const FONT = '11px system-ui, sans-serif';
  // body axes (rows: right X, up U, toward the viewer D) in world coordinates, per up axis
  const BASIS = { y: [1, 0, 0, 0, 1, 0, 0, 0, 1], z: [1, 0, 0, 0, 0, 1, 0, -1, 0],
    '-y': [-1, 0, 0, 0, -1, 0, 0, 0, 1], '-z': [-1, 0, 0, 0, 0, -1, 0, -1, 0] };
  const R_DOT = 4, R_SEL = 6.5, R_RAW = 2;

  let sizeGen = 1;
  window.addEventListener('resize', () => { sizeGen++; });

  class View {
    /* cv: the canvas; onSelect(i): a marker was clicked; onChange(): the picture must be redrawn. */
    constructor(cv, onSelect, onChange) {
      this.cv = cv;
      this.onSelect = onSelect;
      this.onChange = onChange;
      this.up = 'auto';          // 'auto' | 'y' | 'z' | '-y' | '-z'
      this.colour = 'class';     // 'class' | 'speed' | 'r2'
      this.showRaw = true;
      this.hover = -1;
      this.view = { yaw: 0, pitch: 0, zoom: 1, up: 'y', s: 1, cx: 0, cy: 0, c: [0, 0, 0], R: new Float64Array(9), w: 0, h: 0, dpr: 1 };
      this.info = null;
      this.nm = 0;
      this.drawn = 0;
      this.filledDrawn = 0;
      this.ext = 0;
      this.speedMax = 0;
      this.listen();
    }

    /* A new stream description: marker classes, skeleton edges, typed arrays; the view resets.
     * keep: the same markers with new classes or cut-offs (a re-published description): only
     * the classes are taken, the view and the skeleton stay. */
    setStream(info, keep) {
      const nm = info.markers.length;
      if (keep && this.info && nm === this.nm) {
        this.info = info;
        const names = this.classNames, cls = info.classes || [];
        for (let m = 0; m < nm; m++) { const k = names.indexOf(cls[m]); this.classOf[m] = k < 0 ? names.length - 1 : k; }
        return;
      }
      this.nm = nm;
      this.info = info;
      this.sx = new Float32Array(nm);
      this.sy = new Float32Array(nm);
      this.ci = new Uint8Array(nm);       // colour index per marker at the last draw
      this.on = new Uint8Array(nm);       // 1 drawn, 2 drawn as gap-filled
      const cls = info.classes || [];
      this.classOf = new Uint8Array(nm);
      const names = Object.keys(CLASS_COL);
      for (let m = 0; m < nm; m++) { const k = names.indexOf(cls[m]); this.classOf[m] = k < 0 ? names.length - 1 : k; }
      this.classNames = names;
      this.classCols = names.map(n => CLASS_COL[n]);
      this.edges = null;                  // made from the first frame with data (class chain)
      this.parentsByName = info.parents || null;
      this.autoUp = null;
      this.reset();
    }

    reset() {
      const v = this.view;
      v.yaw = 0; v.pitch = 0; v.zoom = 1;
      this.ext = 0;
      this.speedMax = 0;
      this.onChange();
    }

    /* Skeleton edges [child, parent] as an Int16Array: from `parents` when the stream has them,
     * else each marker of a chain class to the nearest marker (in this frame) of the next class
     * up the chain that the stream has (hand -> wrist -> elbow -> ... -> hips). */
    makeEdges(pos, off) {
      const nm = this.nm, info = this.info, e = [];
      if (this.parentsByName) {
        for (let m = 0; m < nm; m++) {
          const p = info.markers.indexOf(this.parentsByName[info.markers[m]]);
          if (p >= 0 && p !== m) e.push(m, p);
        }
      } else {
        const rank = new Int8Array(nm).fill(-1);
        for (let m = 0; m < nm; m++) rank[m] = CHAIN.indexOf((info.classes || [])[m]);
        for (let m = 0; m < nm; m++) {
          if (rank[m] < 0) continue;
          let best = -1, bd = Infinity;
          for (let r = rank[m] + 1; r < CHAIN.length && best < 0; r++)
            for (let k = 0; k < nm; k++) {
              if (rank[k] !== r) continue;
              const o = off + k * 3, q = off + m * 3;
              const dx = pos[o] - pos[q], dy = pos[o + 1] - pos[q + 1], dz = pos[o + 2] - pos[q + 2];
              const d = dx * dx + dy * dy + dz * dz;
              if (d < bd) { bd = d; best = k; }
            }
          if (best >= 0) e.push(m, best);
        }
      }
      this.edges = Int16Array.from(e);
    }

    /* The up axis 'auto': from the hips-class markers toward the neck/shoulder ones (else the
     * axis along which the frame is longest), decided once per stream. */
    guessUp(pos, off) {
      const nm = this.nm, cls = this.info.classes || [];
      const lo = [0, 0, 0], hi = [0, 0, 0];
      let nl = 0, nh = 0;
      for (let m = 0; m < nm; m++) {
        const o = off + m * 3;
        if (pos[o] !== pos[o]) continue;
        const c = cls[m];
        if (c === 'hips' || c === 'waist') { lo[0] += pos[o]; lo[1] += pos[o + 1]; lo[2] += pos[o + 2]; nl++; }
        else if (c === 'neck' || c === 'shoulder') { hi[0] += pos[o]; hi[1] += pos[o + 1]; hi[2] += pos[o + 2]; nh++; }
      }
      let d;
      if (nl && nh) d = [hi[0] / nh - lo[0] / nl, hi[1] / nh - lo[1] / nl, hi[2] / nh - lo[2] / nl];
      else {
        const mn = [Infinity, Infinity, Infinity], mx = [-Infinity, -Infinity, -Infinity];
        for (let m = 0; m < nm; m++)
          for (let a = 0; a < 3; a++) { const v = pos[off + m * 3 + a]; if (v < mn[a]) mn[a] = v; if (v > mx[a]) mx[a] = v; }
        d = [0, mx[1] - mn[1], mx[2] - mn[2]];
      }
      if (!(d[1] === d[1]) || !(d[2] === d[2])) return null;
      const ay = Math.abs(d[1]), az = Math.abs(d[2]);
      return az > ay ? (d[2] >= 0 ? 'z' : '-z') : (d[1] >= 0 ? 'y' : '-y');
    }

    /* The rotation: rows = screen right, screen up, toward the viewer, in world coordinates. */
    matrix() {
      const v = this.view, R = v.R, B = BASIS[v.up] || BASIS.y;
      const cy = Math.cos(v.yaw), sy = Math.sin(v.yaw), cp = Math.cos(v.pitch), sp = Math.sin(v.pitch);
      for (let a = 0; a < 3; a++) {
        const X = B[a], U = B[3 + a], D = B[6 + a];
        const x1 = X * cy + D * sy, d1 = -X * sy + D * cy;
        R[a] = x1;
        R[3 + a] = U * cp - d1 * sp;
        R[6 + a] = U * sp + d1 * cp;
      }
    }

    /* Draw one frame. f = { pos, off (index of marker 0's x), raw, roff (or raw null), fil, foff
     * (gap-filled flags, or null), spd, soff (speeds, or null), r2 (per marker, or null), sel
     * (chosen marker), t (time, s, for the caption), tier ('live' | 'settled') }. Returns the
     * markers drawn. */
    draw(f) {
      const cv = this.cv, nm = this.nm;
      const dpr = window.devicePixelRatio || 1;
      if (cv._gen !== sizeGen) { cv._gen = sizeGen; cv._w = cv.clientWidth; cv._h = cv.clientHeight; }
      const w = Math.max(50, cv._w), h = Math.max(40, cv._h);
      if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) { cv.width = Math.round(w * dpr); cv.height = Math.round(h * dpr); }
      const g = this.g || (this.g = cv.getContext('2d', { alpha: false }));
      g.setTransform(dpr, 0, 0, dpr, 0, 0);
      g.fillStyle = '#fff';
      g.fillRect(0, 0, w, h);
      const v = this.view;
      v.w = w; v.h = h; v.dpr = dpr;
      this.drawn = 0; this.filledDrawn = 0;
      const pos = f.pos, off = f.off;
      if (!pos || !nm) { this.caption(g, w, h, f); return 0; }
      // centroid and extent of the markers present
      let cx = 0, cy = 0, cz = 0, n = 0;
      for (let m = 0; m < nm; m++) {
        const o = off + m * 3;
        if (pos[o] === pos[o] && pos[o + 1] === pos[o + 1] && pos[o + 2] === pos[o + 2]) { cx += pos[o]; cy += pos[o + 1]; cz += pos[o + 2]; n++; }
      }
      if (!n) { this.caption(g, w, h, f); return 0; }
      cx /= n; cy /= n; cz /= n;
      if (!this.edges) this.makeEdges(pos, off);
      if (this.up === 'auto' && !this.autoUp) this.autoUp = this.guessUp(pos, off);
      v.up = this.up === 'auto' ? this.autoUp || 'y' : this.up;
      if (!(this.ext > 0)) {
        let e = 0;
        for (let m = 0; m < nm; m++) {
          const o = off + m * 3, dx = pos[o] - cx, dy = pos[o + 1] - cy, dz = pos[o + 2] - cz, d = dx * dx + dy * dy + dz * dz;
          if (d > e) e = d;
        }
        this.ext = Math.sqrt(e) || 1;
      }
      this.matrix();
      const R = v.R, top = 22, bottom = 30;
      const s = v.s = v.zoom * 0.48 * Math.min(w, h - top - bottom) / this.ext;
      v.cx = w / 2; v.cy = top + (h - top - bottom) / 2;
      v.c[0] = cx; v.c[1] = cy; v.c[2] = cz;
      const SX = this.sx, SY = this.sy, ON = this.on, CI = this.ci;
      const X0 = v.cx, Y0 = v.cy;
      for (let m = 0; m < nm; m++) {
        const o = off + m * 3, px = pos[o] - cx, py = pos[o + 1] - cy, pz = pos[o + 2] - cz;
        if (px !== px || py !== py || pz !== pz) { ON[m] = 0; continue; }
        SX[m] = X0 + s * (R[0] * px + R[1] * py + R[2] * pz);
        SY[m] = Y0 - s * (R[3] * px + R[4] * py + R[5] * pz);
        ON[m] = f.fil && f.fil[f.foff + m] ? 2 : 1;
      }
      // segments
      const E = this.edges;
      g.strokeStyle = '#b8bec6';
      g.lineWidth = 1.5;
      g.beginPath();
      for (let i = 0; i < E.length; i += 2) {
        const a = E[i], b = E[i + 1];
        if (!ON[a] || !ON[b]) continue;
        g.moveTo(SX[a], SY[a]); g.lineTo(SX[b], SY[b]);
      }
      g.stroke();
      // the raw input, small grey dots
      if (this.showRaw && f.raw) {
        const raw = f.raw, ro = f.roff;
        g.fillStyle = '#8a8a8a';
        g.beginPath();
        for (let m = 0; m < nm; m++) {
          const o = ro + m * 3, px = raw[o] - cx, py = raw[o + 1] - cy, pz = raw[o + 2] - cz;
          if (px !== px || py !== py || pz !== pz) continue;
          const x = X0 + s * (R[0] * px + R[1] * py + R[2] * pz), y = Y0 - s * (R[3] * px + R[4] * py + R[5] * pz);
          g.rect(x - R_RAW / 2, y - R_RAW / 2, R_RAW, R_RAW);
        }
        g.fill();
      }
      // colour per marker
      const cols = this.colourIndices(f);
      // the markers, one path per colour (discs; gap-filled: rings)
      for (let k = 0; k < cols.length; k++) {
        g.fillStyle = cols[k];
        g.beginPath();
        let any = false;
        for (let m = 0; m < nm; m++) {
          if (ON[m] !== 1 || CI[m] !== k) continue;
          g.moveTo(SX[m] + R_DOT, SY[m]);
          g.arc(SX[m], SY[m], R_DOT, 0, 2 * Math.PI);
          any = true;
          this.drawn++;
        }
        if (any) g.fill();
        g.strokeStyle = cols[k];
        g.lineWidth = 2;
        g.beginPath();
        any = false;
        for (let m = 0; m < nm; m++) {
          if (ON[m] !== 2 || CI[m] !== k) continue;
          g.moveTo(SX[m] + R_DOT, SY[m]);
          g.arc(SX[m], SY[m], R_DOT, 0, 2 * Math.PI);
          any = true;
          this.drawn++; this.filledDrawn++;
        }
        if (any) g.stroke();
      }
      g.font = FONT;
      g.textBaseline = 'middle';
      g.textAlign = 'left';
      const sel = f.sel;
      if (sel >= 0 && sel < nm && ON[sel]) {
        g.strokeStyle = '#111';
        g.lineWidth = 2;
        g.beginPath();
        g.arc(SX[sel], SY[sel], R_SEL, 0, 2 * Math.PI);
        g.stroke();
        this.label(g, sel, '#111');
      }
      const hv = this.hover;
      if (hv >= 0 && hv < nm && hv !== sel && ON[hv]) this.label(g, hv, '#444');
      this.legend(g, w, h, cols);
      this.triad(g, h);
      this.caption(g, w, h, f);
      return this.drawn;
    }

    label(g, m, col) {
      const name = this.info.markers[m], x = this.sx[m] + 9, y = this.sy[m] - 9;
      const tw = g.measureText(name).width;
      g.fillStyle = 'rgba(255,255,255,0.85)';
      g.fillRect(x - 2, y - 7, tw + 4, 14);
      g.fillStyle = col;
      g.fillText(name, x, y);
    }

    /* Fills this.ci; returns the colours (CSS strings) the indices refer to. */
    colourIndices(f) {
      const nm = this.nm, CI = this.ci;
      if (this.colour === 'class') { CI.set(this.classOf); return this.classCols; }
      if (this.colour === 'speed' && f.spd) {
        let mx = 0;
        for (let m = 0; m < nm; m++) { const v = f.spd[f.soff + m]; if (v > mx) mx = v; }
        // the scale's top: a nice number at or above the fastest marker, lowered only slowly
        this.speedMax = Math.max(mx, this.speedMax * 0.995);
        let k = 0;
        while (k < NICE.length - 1 && NICE[k] < this.speedMax) k++;
        this.scaleTop = k;
        const top = NICE[k];
        for (let m = 0; m < nm; m++) {
          const v = f.spd[f.soff + m];
          CI[m] = v === v ? Math.min(RAMP.length - 1, Math.floor(v / top * RAMP.length)) : 0;
        }
        return RAMP;
      }
      if (this.colour === 'r2' && f.r2) {
        let lo = Infinity, hi = -Infinity;
        for (let m = 0; m < nm; m++) { const v = f.r2[m]; if (v > 0) { const l = Math.log10(v); if (l < lo) lo = l; if (l > hi) hi = l; } }
        lo = Math.floor(lo); hi = Math.ceil(hi);
        if (!(hi > lo)) { lo = -3; hi = 1; }
        this.r2lo = lo; this.r2hi = hi;
        for (let m = 0; m < nm; m++) {
          const v = f.r2[m];
          CI[m] = v > 0 ? Math.min(RAMP.length - 1, Math.floor((Math.log10(v) - lo) / (hi - lo) * RAMP.length)) : 0;
        }
        return RAMP;
      }
      CI.fill(0);
      return this.classCols;
    }

    legend(g, w, h, cols) {
      g.font = FONT;
      g.textAlign = 'left';
      g.textBaseline = 'middle';
      let y = 30;
      const x = w - 118;
      if (cols === this.classCols && this.colour === 'class') {
        const seen = this.seen || (this.seen = new Uint8Array(16));
        seen.fill(0);
        for (let m = 0; m < this.nm; m++) seen[this.classOf[m]] = 1;
        for (let k = 0; k < this.classNames.length; k++) {
          if (!seen[k]) continue;
          g.fillStyle = cols[k];
          g.beginPath(); g.arc(x + 5, y, R_DOT, 0, 2 * Math.PI); g.fill();
          g.fillStyle = '#333';
          g.fillText(this.classNames[k], x + 14, y);
          y += 15;
        }
      } else if (cols === RAMP) {
        const speed = this.colour === 'speed';
        g.fillStyle = '#333';
        g.fillText(speed ? 'speed (mm/s)' : 'region-2 RMS (mm)', x, y);
        y += 14;
        for (let k = RAMP.length - 1; k >= 0; k--) {
          g.fillStyle = RAMP[k];
          g.fillRect(x, y + (RAMP.length - 1 - k) * 10, 12, 10);
        }
        g.fillStyle = '#333';
        g.fillText(speed ? NICE_S[this.scaleTop] : DECADE[this.r2hi] || '', x + 16, y + 4);
        g.fillText(speed ? '0' : DECADE[this.r2lo] || '', x + 16, y + RAMP.length * 10 - 4);
        y += RAMP.length * 10 + 8;
      }
      // the marks
      g.strokeStyle = '#555'; g.lineWidth = 2;
      g.beginPath(); g.arc(x + 5, y, R_DOT, 0, 2 * Math.PI); g.stroke();
      g.fillStyle = '#333';
      g.fillText('gap-filled', x + 14, y);
      y += 15;
      if (this.showRaw) {
        g.fillStyle = '#8a8a8a'; g.fillRect(x + 4, y - 1, R_RAW, R_RAW);
        g.fillStyle = '#333'; g.fillText('raw input', x + 14, y);
      }
    }

    /* The world axes as seen now, bottom left. */
    triad(g, h) {
      const R = this.view.R, x0 = 24, y0 = h - 24, L = 16;
      const names = ['x', 'y', 'z'], cols = ['#c0392b', '#27ae60', '#2e4aa8'];
      g.lineWidth = 1.5;
      g.font = '10px system-ui, sans-serif';
      for (let a = 0; a < 3; a++) {
        const ex = x0 + L * R[a], ey = y0 - L * R[3 + a];
        g.strokeStyle = cols[a];
        g.beginPath(); g.moveTo(x0, y0); g.lineTo(ex, ey); g.stroke();
        g.fillStyle = cols[a];
        g.fillText(names[a], ex + (R[a] >= 0 ? 2 : -8), ey);
      }
    }

    caption(g, w, h, f) {
      g.font = FONT;
      g.fillStyle = '#222';
      g.textAlign = 'left';
      g.textBaseline = 'alphabetic';
      g.fillText(this.captionText(f), 8, 14);
    }
    captionText(f) {
      // one string per (tier, up, time in 0.01 s): cached, a redraw of the same frame builds none
      const up = this.view.up, t = f.t == null ? null : Math.round(f.t * 100);
      if (this._capT === t && this._capUp === up && this._capTier === f.tier && this._capN === this.drawn) return this._cap;
      this._capT = t; this._capUp = up; this._capTier = f.tier; this._capN = this.drawn;
      this._cap = `${f.tier || 'live'} tier, ${up.toUpperCase()}-up${t == null ? '' : ', t = ' + (t / 100).toFixed(2) + ' s'}, ${this.drawn} of ${this.nm} markers` +
        (this.filledDrawn ? ` (${this.filledDrawn} gap-filled)` : '');
      return this._cap;
    }

    /* The marker whose dot is nearest (x, y) (CSS pixels in the canvas), within 10 px; -1 none. */
    pick(x, y) {
      let best = -1, bd = 100;
      for (let m = 0; m < this.nm; m++) {
        if (!this.on[m]) continue;
        const dx = this.sx[m] - x, dy = this.sy[m] - y, d = dx * dx + dy * dy;
        if (d <= bd) { bd = d; best = m; }
      }
      return best;
    }

    listen() {
      const cv = this.cv, v = this.view;
      let drag = null;
      const at = e => { const r = cv.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
      cv.addEventListener('mousedown', e => { const [x, y] = at(e); drag = { x, y, x0: x, y0: y, moved: false }; e.preventDefault(); });
      window.addEventListener('mousemove', e => {
        const [x, y] = at(e);
        if (drag) {
          const dx = x - drag.x, dy = y - drag.y;
          if (Math.abs(x - drag.x0) + Math.abs(y - drag.y0) > 3) drag.moved = true;
          if (drag.moved) {
            v.yaw += dx * 0.01;
            v.pitch = Math.max(-1.55, Math.min(1.55, v.pitch + dy * 0.01));
            this.onChange();
          }
          drag.x = x; drag.y = y;
        } else if (e.target === cv) {
          const h = this.pick(x, y);
          if (h !== this.hover) {
            this.hover = h;
            cv.title = h >= 0 ? this.info.markers[h] : '';
            this.onChange();
          }
        }
      });
      window.addEventListener('mouseup', e => {
        if (!drag) return;
        const d = drag;
        drag = null;
        if (d.moved || e.target !== cv) return;
        const [x, y] = at(e), m = this.pick(x, y);
        if (m >= 0) this.onSelect(m);
      });
      cv.addEventListener('wheel', e => {
        e.preventDefault();
        v.zoom = Math.max(0.1, Math.min(20, v.zoom * Math.exp(-e.deltaY * 0.001)));
        this.onChange();
      }, { passive: false });
      cv.addEventListener('dblclick', () => this.reset());
    }
  }

  return { View, CLASS_COL, RAMP };
})();
