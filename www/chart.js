// The learning-curve chart: one line per option set with a band (the caller's: a 95 % t-interval in the Train card, ±1 standard error in the paper view),
// linear or log y, hover readout. Data comes in through `set()`; nothing global.
import { canvasFrame, centredText } from './canvasframe.js';

/** Trailing moving average over `window` points (the paper smooths with 20, §4.2). */
export function smooth(values, window) {
  if (window <= 1) return Float64Array.from(values);
  const out = new Float64Array(values.length);
  let sum = 0;
  for (let i = 0; i < values.length; i++) {
    sum += values[i];
    if (i >= window) sum -= values[i - window];
    out[i] = sum / Math.min(i + 1, window);
  }
  return out;
}

function niceTicks(lo, hi, n) {
  const span = hi - lo || 1;
  const step0 = span / n;
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((k) => span / k <= n) ?? 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}

const LOG_MULTS = [[1], [1, 3], [1, 2, 5], [1, 2, 3, 5, 7]];

function logTicksWith(lo, hi, mults) {
  const t = [];
  for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++) {
    for (const m of mults) {
      const v = m * 10 ** e;
      if (v >= lo && v <= hi) t.push(v);
    }
  }
  return t;
}

/** The first of 1, 1-3, 1-2-5 and 1-2-3-5-7 multiples that gives three ticks (or the last). */
function logMults(lo, hi) {
  return LOG_MULTS.find((m) => logTicksWith(lo, hi, m).length >= 3) ?? LOG_MULTS[LOG_MULTS.length - 1];
}

/**
 * Ticks for a log axis over [lo, hi] (lo ≥ 1): the powers of ten inside it, or, when
 * that gives fewer than three (a range of one to three decades, as most learning curves
 * here), the first of 1-3, 1-2-5 and 1-2-3-5-7 multiples of them that gives three.
 */
export function logTicks(lo, hi) {
  return logTicksWith(lo, hi, logMults(lo, hi));
}

/**
 * The log axis's range for data over [lo, hi]: at least a decade from lo ≥ 1, and each end
 * moved out to the next tick when that is within a factor `stretch`, so that an end close
 * to a round value is labelled (H's 8 500 steps under a 10k line, not above a 3000 one).
 */
export function logDomain(lo, hi, stretch = 1.26) {
  lo = Math.max(1, lo);
  hi = Math.max(lo * 10, hi);
  const mults = logMults(lo, hi);
  const seq = logTicksWith(lo / 10, hi * 10, mults);
  const below = seq.filter((v) => v <= lo).pop();
  const above = seq.find((v) => v >= hi);
  if (below !== undefined && lo / below <= stretch) lo = below;
  if (above !== undefined && above / hi <= stretch) hi = above;
  return [lo, hi];
}

/** A tick's label: whole numbers as they are (20, not 20.0), round thousands as 10k. */
function tickText(v) {
  if (Number.isInteger(v) && Math.abs(v) < 1e4) return String(v);
  return Number.isInteger(v / 1000) ? `${v / 1000}k` : fmt(v);
}

function fmt(v) {
  if (!Number.isFinite(v)) return '–';
  const a = Math.abs(v);
  if (a >= 1e4) return `${(v / 1000).toFixed(a >= 1e5 ? 0 : 1)}k`;
  if (a >= 100) return v.toFixed(0);
  if (a >= 10) return v.toFixed(1);
  return v.toFixed(2);
}

export class LineChart {
  constructor(canvas, tip, { compact = false } = {}) {
    this.canvas = canvas;
    this.tip = tip;
    this.compact = compact;
    this.series = [];
    this.log = false;
    this.window = 1;
    this.hoverX = null;
    this.emptyText = 'Train to see the curves';
    canvas.addEventListener('pointermove', (e) => this.#hover(e));
    canvas.addEventListener('pointerleave', () => { this.hoverX = null; this.tip.hidden = true; this.draw(); });
    new ResizeObserver(() => this.draw()).observe(canvas);
  }

  /**
   * series: [{name, colour, mean, stderr, visible}] (raw per-episode values); `marks`:
   * [{at, label}], a dashed vertical line before episode index `at` (the goal switch).
   */
  set(series, { log = this.log, window = this.window, marks = [] } = {}) {
    this.series = series;
    this.marks = marks;
    this.log = log;
    this.window = window;
    // A tooltip of the old curves would be stale: hidden until the pointer moves again.
    this.hoverX = null;
    this.tip.hidden = true;
    this.#prepare();
    this.draw();
  }

  options({ log = this.log, window = this.window }) {
    this.log = log;
    this.window = window;
    this.#prepare();
    this.draw();
  }

  #prepare() {
    for (const s of this.series) {
      s.sm = smooth(s.mean, this.window);
      s.se = smooth(s.stderr, this.window);
    }
  }

  #frame() {
    return canvasFrame(this.canvas);
  }

  draw() {
    const { ctx, w, h } = this.#frame();
    ctx.clearRect(0, 0, w, h);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, w, h);
    const pad = this.compact ? { l: 46, r: 16, t: 8, b: 34 } : { l: 52, r: 18, t: 10, b: 34 }; // r: room for the last x label
    const pw = w - pad.l - pad.r;
    const ph = h - pad.t - pad.b;
    const vis = this.series.filter((s) => s.visible !== false && s.mean.length);
    if (!vis.length || pw < 20 || ph < 20) {
      centredText(ctx, w, h, this.series.length ? 'All series hidden' : this.emptyText);
      this.geom = null;
      return;
    }
    ctx.font = '11px system-ui, sans-serif';
    const n = Math.max(...vis.map((s) => s.mean.length));
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of vis) {
      for (let i = 0; i < s.sm.length; i++) {
        const a = s.sm[i] - s.se[i];
        const b = s.sm[i] + s.se[i];
        if (a < lo) lo = a;
        if (b > hi) hi = b;
      }
    }
    const log = this.log;
    if (log) [lo, hi] = logDomain(lo, hi); else { lo = 0; if (hi <= lo) hi = 1; } // steps per episode: a linear axis starts at 0
    const ty = log ? (v) => Math.log10(Math.max(v, lo)) : (v) => v;
    const tlo = ty(lo);
    const thi = log ? Math.log10(hi) : hi * 1.04;
    const X = (i) => pad.l + (n <= 1 ? 0 : (i / (n - 1)) * pw);
    const Y = (v) => pad.t + ph - ((ty(v) - tlo) / (thi - tlo)) * ph;
    this.geom = { X, n, pad, pw, ph };

    // Axes and ticks.
    ctx.strokeStyle = '#eaecf0';
    ctx.fillStyle = '#667085';
    ctx.lineWidth = 1;
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    const yt = log ? logTicks(lo, hi) : niceTicks(lo, hi * 1.04, this.compact ? 4 : 6);
    for (const v of yt) {
      const y = Math.round(Y(v)) + 0.5;
      ctx.beginPath(); ctx.moveTo(pad.l, y); ctx.lineTo(pad.l + pw, y); ctx.stroke();
      ctx.fillText(tickText(v), pad.l - 5, y);
    }
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    for (const v of niceTicks(1, n, this.compact ? 4 : 7)) {
      const x = X(v - 1);
      if (x < pad.l - 1 || x > pad.l + pw + 1) continue;
      ctx.fillText(String(v), x, pad.t + ph + 5);
    }
    // Axis titles, in the compact charts of the paper view too.
    ctx.fillText('episode', pad.l + pw / 2, pad.t + ph + 19);
    ctx.save();
    ctx.translate(12, pad.t + ph / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText(this.compact ? 'steps / episode' : 'steps per episode', 0, -6);
    ctx.restore();
    ctx.strokeStyle = '#98a2b3';
    ctx.beginPath(); ctx.moveTo(pad.l + 0.5, pad.t); ctx.lineTo(pad.l + 0.5, pad.t + ph); ctx.lineTo(pad.l + pw, pad.t + ph + 0.5); ctx.stroke();

    // Bands, then lines on top. Large series are decimated to about one point per pixel.
    ctx.save();
    ctx.beginPath(); ctx.rect(pad.l, pad.t, pw, ph); ctx.clip();
    const stride = Math.max(1, Math.floor(n / pw));
    for (const s of vis) {
      ctx.beginPath();
      for (let i = 0; i < s.sm.length; i += stride) ctx.lineTo(X(i), Y(s.sm[i] + s.se[i]));
      for (let i = s.sm.length - 1; i >= 0; i -= stride) ctx.lineTo(X(i), Y(Math.max(s.sm[i] - s.se[i], log ? lo : 0)));
      ctx.closePath();
      ctx.globalAlpha = 0.16;
      ctx.fillStyle = s.colour;
      ctx.fill();
      ctx.globalAlpha = 1;
    }
    for (const s of vis) {
      ctx.beginPath();
      for (let i = 0; i < s.sm.length; i += stride) ctx.lineTo(X(i), Y(s.sm[i]));
      ctx.lineTo(X(s.sm.length - 1), Y(s.sm[s.sm.length - 1]));
      ctx.strokeStyle = s.colour;
      ctx.lineWidth = this.compact ? 1.4 : 1.8;
      ctx.stroke();
    }
    ctx.restore();
    for (const { at, label } of this.marks ?? []) {
      if (at <= 0 || at >= n) continue;
      const x = Math.round(X(at - 0.5)) + 0.5;
      ctx.strokeStyle = '#101828';
      ctx.setLineDash([5, 3]);
      ctx.beginPath(); ctx.moveTo(x, pad.t); ctx.lineTo(x, pad.t + ph); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = '#101828';
      ctx.textAlign = x > pad.l + pw - 80 ? 'right' : 'left';
      ctx.textBaseline = 'top';
      ctx.fillText(label, x + (ctx.textAlign === 'left' ? 4 : -4), pad.t + 2);
    }

    if (this.hoverX !== null) {
      const i = this.hoverX;
      const x = X(i);
      ctx.strokeStyle = '#98a2b3';
      ctx.setLineDash([3, 3]);
      ctx.beginPath(); ctx.moveTo(x, pad.t); ctx.lineTo(x, pad.t + ph); ctx.stroke();
      ctx.setLineDash([]);
      for (const s of vis) {
        if (i >= s.sm.length) continue;
        ctx.beginPath(); ctx.arc(x, Y(s.sm[i]), 3, 0, 2 * Math.PI); ctx.fillStyle = s.colour; ctx.fill();
      }
    }
  }

  #hover(e) {
    if (!this.geom) return;
    const rect = this.canvas.getBoundingClientRect();
    const { pad, pw, n } = this.geom;
    const fx = (e.clientX - rect.left - pad.l) / pw;
    if (fx < -0.02 || fx > 1.02) { this.hoverX = null; this.tip.hidden = true; this.draw(); return; }
    this.hoverX = Math.max(0, Math.min(n - 1, Math.round(fx * (n - 1))));
    this.draw();
    const i = this.hoverX;
    const rows = this.series.filter((s) => s.visible !== false && i < s.sm.length)
      .map((s) => `<div><i style="background:${s.colour}"></i>${s.name}: ${fmt(s.sm[i])} ± ${fmt(s.se[i])}</div>`).join('');
    this.tip.innerHTML = `<div><b>episode ${i + 1}</b>${this.window > 1 ? ` (mean of last ${Math.min(i + 1, this.window)})` : ''}</div>${rows}`;
    this.tip.hidden = false;
    const x = e.clientX - rect.left;
    this.tip.style.left = `${Math.min(x + 12, rect.width - this.tip.offsetWidth - 4)}px`;
    this.tip.style.top = `${Math.max(4, e.clientY - rect.top - this.tip.offsetHeight - 10)}px`;
  }

  /** The chart as a PNG data URL (white background, current size × devicePixelRatio). */
  png() {
    return this.canvas.toDataURL('image/png');
  }
}
