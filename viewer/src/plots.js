// Plots over time of the avatar's ray errors (HE, VE, degrees) and fingertip
// distance to its target (cm). The curves are drawn once into an offscreen
// layer (a min/max envelope per pixel column, so 18,000 frames cost a few
// hundred line segments); each frame only the cursor is redrawn.
import { css } from './palette.js';

const PAD_L = 58, PAD_R = 10, PAD_T = 16, PAD_B = 16;

export class Plot {
  /// series: Float64Array per frame; `scale` multiplies values for display; `unit` is shown on every number.
  constructor(container, title, unit, color, scale = 1) {
    this.title = title; this.unit = unit; this.color = color; this.scale = scale;
    this.el = document.createElement('div');
    this.el.className = 'plot';
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', `${title} over time`);
    this.hover = document.createElement('div');
    this.hover.className = 'plot-hover';
    this.el.append(this.canvas, this.hover);
    container.appendChild(this.el);
    this.layer = document.createElement('canvas');
    this.series = null;
    this.marks = [];
    this.hoverFrame = -1;
    this.onSeek = null;
    const frameAt = (ev) => {
      const r = this.canvas.getBoundingClientRect();
      return this.frameAtX(ev.clientX - r.left);
    };
    this.canvas.addEventListener('mousemove', (ev) => { this.hoverFrame = frameAt(ev); this.drawCursor(this.cursor); if (ev.buttons & 1 && this.onSeek) this.onSeek(this.hoverFrame); });
    this.canvas.addEventListener('mouseleave', () => { this.hoverFrame = -1; this.drawCursor(this.cursor); });
    this.canvas.addEventListener('mousedown', (ev) => { if (this.onSeek) this.onSeek(frameAt(ev)); });
  }

  setData(series, time, marks) {
    this.series = series; this.time = time; this.marks = marks || [];
    this.resize();
  }

  frameAtX(x) {
    if (!this.series) return -1;
    const n = this.series.length;
    const w = this.w - PAD_L - PAD_R;
    return Math.max(0, Math.min(n - 1, Math.round(((x - PAD_L) / w) * (n - 1))));
  }
  xOf(i) { return PAD_L + (i / Math.max(1, this.series.length - 1)) * (this.w - PAD_L - PAD_R); }
  yOf(v) { return PAD_T + (1 - (v * this.scale - this.lo) / (this.hi - this.lo)) * (this.h - PAD_T - PAD_B); }

  resize() {
    const r = this.el.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    this.w = Math.max(100, Math.floor(r.width));
    this.h = Math.max(40, Math.floor(r.height));
    for (const c of [this.canvas, this.layer]) { c.width = this.w * dpr; c.height = this.h * dpr; }
    this.canvas.style.width = `${this.w}px`;
    this.canvas.style.height = `${this.h}px`;
    this.drawLayer();
    this.drawCursor(this.cursor);
  }

  drawLayer() {
    const g = this.layer.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, this.w, this.h);
    g.fillStyle = '#ffffff';
    g.fillRect(0, 0, this.w, this.h);
    g.font = '11px system-ui, sans-serif';
    g.fillStyle = '#222';
    g.fillText(`${this.title} (${this.unit})`, PAD_L, 11);
    const s = this.series;
    if (!s || s.length === 0) {
      g.fillText('not available: needs the session CSV and the output CSV', PAD_L, this.h / 2);
      return;
    }
    let lo = Infinity, hi = -Infinity;
    for (let i = 0; i < s.length; ++i) { const v = s[i] * this.scale; if (v < lo) lo = v; if (v > hi) hi = v; }
    const fromZero = lo >= 0 && this.unit !== '°';  // a distance: the axis starts at 0
    if (fromZero) lo = 0;
    if (hi - lo < 1e-9) { hi += 1; if (!fromZero) lo -= 1; }
    const pad = 0.05 * (hi - lo);
    this.lo = fromZero ? 0 : lo - pad; this.hi = hi + pad;
    // Axes: zero line, the range's ends with units.
    g.strokeStyle = '#999'; g.lineWidth = 1;
    g.strokeRect(PAD_L, PAD_T, this.w - PAD_L - PAD_R, this.h - PAD_T - PAD_B);
    g.fillStyle = '#444';
    g.fillText(`${(this.hi).toFixed(1)} ${this.unit}`, 2, PAD_T + 8);
    g.fillText(`${(this.lo).toFixed(1)} ${this.unit}`, 2, this.h - PAD_B);
    if (this.lo < 0 && this.hi > 0) {
      g.strokeStyle = '#ccc'; g.beginPath(); g.moveTo(PAD_L, this.yOf(0)); g.lineTo(this.w - PAD_R, this.yOf(0)); g.stroke();
    }
    // Completion states: dashed verticals.
    g.setLineDash([3, 3]); g.strokeStyle = '#000';
    for (const m of this.marks) { const x = this.xOf(m); g.beginPath(); g.moveTo(x, PAD_T); g.lineTo(x, this.h - PAD_B); g.stroke(); }
    g.setLineDash([]);
    // The curve as a min/max envelope per pixel column.
    g.strokeStyle = this.color; g.lineWidth = 1.5;
    g.beginPath();
    const w = this.w - PAD_L - PAD_R, n = s.length;
    const columns = Math.max(1, Math.min(n, Math.floor(w)));
    for (let c = 0; c < columns; ++c) {
      const a = Math.floor((c * n) / columns), b = Math.max(a + 1, Math.floor(((c + 1) * n) / columns));
      let mn = Infinity, mx = -Infinity;
      for (let i = a; i < b; ++i) { if (s[i] < mn) mn = s[i]; if (s[i] > mx) mx = s[i]; }
      const x = this.xOf(a);
      if (c === 0) g.moveTo(x, this.yOf(mn)); else g.lineTo(x, this.yOf(mn));
      if (mx !== mn) g.lineTo(x, this.yOf(mx));
    }
    g.stroke();
  }

  /// Redraws the cursor at frame `i` and the hover readout.
  drawCursor(i) {
    this.cursor = i;
    const g = this.canvas.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.drawImage(this.layer, 0, 0);
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (!this.series || !this.series.length) { this.hover.textContent = ''; return; }
    const line = (k, color, width) => {
      const x = this.xOf(k);
      g.strokeStyle = color; g.lineWidth = width;
      g.beginPath(); g.moveTo(x, PAD_T); g.lineTo(x, this.h - PAD_B); g.stroke();
    };
    if (i >= 0) line(i, '#000', 2);
    if (this.hoverFrame >= 0) {
      line(this.hoverFrame, '#777', 1);
      const k = this.hoverFrame;
      this.hover.textContent = `t ${this.time[k].toFixed(2)} s, frame ${k}: ${(this.series[k] * this.scale).toFixed(2)} ${this.unit}`;
    } else if (i >= 0) {
      this.hover.textContent = `t ${this.time[i].toFixed(2)} s: ${(this.series[i] * this.scale).toFixed(2)} ${this.unit}`;
    }
  }
}

export const plotColor = (c) => css(c);
