// The grid view: draws a world and whatever the pipeline has produced on it, from the
// data it is given (no globals). One call draws one frame; the caller decides when.

export const PALETTE = ['#e4572e', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#d62728', '#8c564b', '#e377c2', '#bcbd22', '#7f7f7f', '#393b79'];
export const colourAt = (i) => (i < 0 ? '#888' : PALETTE[i % PALETTE.length]);

const WALL = '#2b2f3a';
const POND = '#5b9bd5';
const DEST = '#f2b705';
const H_COLOUR = '#7a2fd0';
const DIRS = [[0, -1], [0, 1], [1, 0], [-1, 0]]; // N S E W as (dx, dy)

// A light "magma"-like ramp: pale yellow (low value) → deep purple (high value).
const RAMP = [[252, 253, 191], [254, 176, 120], [241, 96, 93], [183, 55, 121], [114, 31, 129]];
/** The ramp's colour at t in [0, 1], as [r, g, b] (written into `out`). */
export function heatRgb(t, out = [0, 0, 0]) {
  t = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(t));
  const f = t - i;
  const a = RAMP[i];
  const b = RAMP[i + 1];
  for (let k = 0; k < 3; k++) out[k] = Math.round(a[k] + (b[k] - a[k]) * f);
  return out;
}
export function heat(t) {
  const [r, g, b] = heatRgb(t);
  return `rgb(${r},${g},${b})`;
}

const hexRgb = (h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16));
const WALL_RGB = hexRgb(WALL);
const POND_RGB = hexRgb(POND);
// One pixel per cell, scaled up without smoothing: the base layer of a 128×128 grid is
// then one drawImage (about a millisecond) instead of 16 384 fillRects (tens of ms).
let baseCanvas = null;
const LOST_RGB = [208, 213, 221]; // a cell that cannot reach the destination
function baseLayer(w, h, cells, values, vmin, span, reach, washed) {
  if (!baseCanvas) baseCanvas = typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  if (baseCanvas.width !== w || baseCanvas.height !== h) { baseCanvas.width = w; baseCanvas.height = h; }
  const bctx = baseCanvas.getContext('2d');
  const img = bctx.createImageData(w, h);
  const px = img.data;
  const rgb = [255, 255, 255];
  for (let i = 0; i < w * h; i++) {
    const code = cells[i];
    const v = values ? values[i] : NaN;
    const lost = reach && code !== 1 && !reach[i];
    if (code === 1) { rgb[0] = WALL_RGB[0]; rgb[1] = WALL_RGB[1]; rgb[2] = WALL_RGB[2]; }
    else if (lost) { rgb[0] = LOST_RGB[0]; rgb[1] = LOST_RGB[1]; rgb[2] = LOST_RGB[2]; }
    else if (Number.isFinite(v)) {
      heatRgb((v - vmin) / span, rgb);
      // Values of the world before an edit, kept while the new ones are computed: washed out.
      if (washed) for (let k = 0; k < 3; k++) rgb[k] = Math.round(rgb[k] * 0.35 + 255 * 0.65);
    }
    else { rgb[0] = 255; rgb[1] = 255; rgb[2] = 255; }
    if (code === 2) {
      // Pond: its blue over the value colour (alpha 0.72), or plain blue without values.
      const a = values ? 0.72 : 1;
      for (let k = 0; k < 3; k++) rgb[k] = Math.round(POND_RGB[k] * a + rgb[k] * (1 - a));
    }
    px[4 * i] = rgb[0]; px[4 * i + 1] = rgb[1]; px[4 * i + 2] = rgb[2]; px[4 * i + 3] = 255;
  }
  bctx.putImageData(img, 0, 0);
  return baseCanvas;
}

/** Geometry of the grid inside a canvas of css size (w, h). */
// The shown method's heat, one pixel per cell like the base layer: over the values, a
// white wash and the method's colour in one pixel (wash 0.7, then the colour at its
// alpha a: alpha 1 − 0.3·(1 − a) in all). Its range is kept on `meth` for the legend.
// Drawn anew only when the overlay object changes (compare.js keeps it per result).
let methodCanvas = null;
let methodDrawn = null;
const HEAT_POS = [214, 39, 40];
const HEAT_NEG = [31, 119, 180];
const HEAT_ONE = [14, 116, 144];
function methodLayer(w, h, cells, meth) {
  if (methodDrawn === meth && methodCanvas?.width === w && methodCanvas.height === h) return methodCanvas;
  if (!methodCanvas) methodCanvas = typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  if (methodCanvas.width !== w || methodCanvas.height !== h) { methodCanvas.width = w; methodCanvas.height = h; }
  let lo = Infinity;
  let hi = -Infinity;
  for (const x of meth.heat) if (Number.isFinite(x)) { if (x < lo) lo = x; if (x > hi) hi = x; }
  const amp = Math.max(Math.abs(lo), Math.abs(hi)) || 1;
  meth.range = lo <= hi ? [lo, hi] : null;
  const mctx = methodCanvas.getContext('2d');
  const img = mctx.createImageData(w, h);
  const px = img.data;
  for (let i = 0; i < w * h; i++) {
    if (cells[i] === 1) continue; // transparent over walls
    const x = meth.heat[i];
    let a = 0;
    let col = HEAT_ONE;
    if (Number.isFinite(x)) {
      if (meth.signed) { col = x >= 0 ? HEAT_POS : HEAT_NEG; a = 0.85 * Math.abs(x) / amp; }
      else a = 0.08 + 0.8 * (hi > lo ? (x - lo) / (hi - lo) : 1);
    }
    const alpha = 1 - 0.3 * (1 - a);
    for (let k = 0; k < 3; k++) px[4 * i + k] = Math.round((255 * 0.7 * (1 - a) + col[k] * a) / alpha);
    px[4 * i + 3] = Math.round(255 * alpha);
  }
  mctx.putImageData(img, 0, 0);
  methodDrawn = meth;
  return methodCanvas;
}

export function layout(cssW, cssH, width, height) {
  const s = Math.max(1, Math.min(cssW / width, cssH / height));
  return { s, ox: (cssW - s * width) / 2, oy: (cssH - s * height) / 2 };
}

/** The cell under a css point, or null. */
export function cellAt(geom, x, y, width, height) {
  const c = Math.floor((x - geom.ox) / geom.s);
  const r = Math.floor((y - geom.oy) / geom.s);
  return r >= 0 && c >= 0 && r < height && c < width ? [r, c] : null;
}

function arrow(ctx, cx, cy, a, len, head) {
  const [dx, dy] = DIRS[a];
  const x1 = cx + dx * len;
  const y1 = cy + dy * len;
  ctx.moveTo(cx - dx * len * 0.35, cy - dy * len * 0.35);
  ctx.lineTo(x1, y1);
  ctx.moveTo(x1 - dx * head + dy * head * 0.8, y1 - dy * head + dx * head * 0.8);
  ctx.lineTo(x1, y1);
  ctx.lineTo(x1 - dx * head - dy * head * 0.8, y1 - dy * head - dx * head * 0.8);
}

function diamond(ctx, cx, cy, r) {
  ctx.moveTo(cx, cy - r); ctx.lineTo(cx + r, cy); ctx.lineTo(cx, cy + r); ctx.lineTo(cx - r, cy); ctx.closePath();
}

function star(ctx, cx, cy, r) {
  for (let i = 0; i < 10; i++) {
    const rad = i % 2 ? r * 0.45 : r;
    const t = -Math.PI / 2 + (i * Math.PI) / 5;
    const x = cx + rad * Math.cos(t);
    const y = cy + rad * Math.sin(t);
    if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y);
  }
  ctx.closePath();
}

/**
 * Draws a frame. `m` holds: width, height, cells, destination, and optionally values,
 * optimal (bitmask per cell), subgoals, demos [{cells, colour, segments:[{from,to,colour}]}],
 * candidates, clusters [{cells, colour}], noise, chosen [{cell, colour, label}],
 * optionPolicy {policy, target, colour}, greedy {option per cell (-1 none), colours and
 * dirs per option (0..3 for a primitive N S E W, -1 for a subgoal option)}, agent [r,c],
 * lRuns [{cell, share}] (how often a cell was one of L's subgoals across a training's
 * runs), hover, cursor, draft (a demonstration being drawn). `show` switches layers.
 */
export function drawGrid(ctx, cssW, cssH, m, show) {
  const { width: w, height: h, cells } = m;
  const geom = layout(cssW, cssH, w, h);
  const { s, ox, oy } = geom;
  ctx.save();
  ctx.clearRect(0, 0, cssW, cssH);
  ctx.translate(ox, oy);

  // Values: scale over the non-wall cells.
  let vmin = Infinity;
  let vmax = -Infinity;
  if (show.values && m.values) {
    for (let i = 0; i < m.values.length; i++) {
      if (m.reach && !m.reach[i]) continue; // unreachable cells are not on the scale
      const v = m.values[i];
      if (Number.isFinite(v)) { if (v < vmin) vmin = v; if (v > vmax) vmax = v; }
    }
  }
  const span = vmax - vmin || 1;
  const values = show.values && m.values && m.values.length === w * h ? m.values : null;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(baseLayer(w, h, cells, values, vmin, span, m.reach, m.valuesStale), 0, 0, w * s, h * s);
  geom.valueRange = values && vmax >= vmin ? [vmin, vmax] : null;
  // Cells that cannot reach the destination: hatched over their grey.
  if (m.reach && s >= 5) {
    ctx.strokeStyle = 'rgba(71,84,103,0.55)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let i = 0; i < w * h; i++) {
      if (cells[i] === 1 || m.reach[i]) continue;
      const x = (i % w) * s;
      const y = Math.floor(i / w) * s;
      ctx.moveTo(x, y + s * 0.5); ctx.lineTo(x + s * 0.5, y);
      ctx.moveTo(x, y + s); ctx.lineTo(x + s, y);
      ctx.moveTo(x + s * 0.5, y + s); ctx.lineTo(x + s, y + s * 0.5);
    }
    ctx.stroke();
  }
  // Waves on the ponds when cells are big enough to show them.
  if (s >= 10) {
    ctx.strokeStyle = 'rgba(255,255,255,0.55)';
    ctx.lineWidth = Math.max(1, s / 20);
    ctx.beginPath();
    for (let i = 0; i < w * h; i++) {
      if (cells[i] !== 2) continue;
      const r = Math.floor(i / w);
      const c = i % w;
      for (const f of [0.38, 0.68]) {
        ctx.moveTo(c * s + s * 0.2, r * s + s * f);
        ctx.quadraticCurveTo(c * s + s * 0.35, r * s + s * (f - 0.1), c * s + s * 0.5, r * s + s * f);
        ctx.quadraticCurveTo(c * s + s * 0.65, r * s + s * (f + 0.1), c * s + s * 0.8, r * s + s * f);
      }
    }
    ctx.stroke();
  }
  // Grid lines when cells are big enough to need them.
  if (s >= 7) {
    ctx.strokeStyle = 'rgba(0,0,0,0.08)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let c = 0; c <= w; c++) { ctx.moveTo(Math.round(c * s) + 0.5, 0); ctx.lineTo(Math.round(c * s) + 0.5, h * s); }
    for (let r = 0; r <= h; r++) { ctx.moveTo(0, Math.round(r * s) + 0.5); ctx.lineTo(w * s, Math.round(r * s) + 0.5); }
    ctx.stroke();
  }

  // The greedy option per state after training: the values are washed out, a state
  // whose greedy choice is an option is filled with the option's colour, and a
  // primitive choice gets its arrow (below), so the two read apart at a glance.
  const greedy = show.agent && m.greedy ? m.greedy : null;
  if (greedy) {
    for (let i = 0; i < greedy.option.length; i++) {
      if (cells[i] === 1) continue;
      const o = greedy.option[i];
      ctx.fillStyle = o >= 0 && greedy.dirs[o] < 0 ? greedy.colours[o] + 'c0' : 'rgba(255,255,255,0.62)';
      ctx.fillRect((i % w) * s, Math.floor(i / w) * s, s + 0.5, s + 0.5);
    }
  }

  // A discovery method on the grid (the comparison card): the values washed out, its
  // score as a heat (an eigenvector diverging blue − / red +), its subgoals as squares
  // (below), and a chosen option's policy (arrows) and termination cells (crosses).
  const meth = m.method;
  if (meth) {
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(methodLayer(w, h, cells, meth), 0, 0, w * s, h * s);
    if (meth.option) {
      ctx.strokeStyle = '#111';
      ctx.lineWidth = Math.max(1, s / 14);
      ctx.beginPath();
      const t = meth.option.termination;
      const d = s * 0.16;
      for (let i = 0; i < t.length; i++) {
        if (!t[i] || cells[i] === 1) continue;
        const cx = (i % w) * s + s / 2;
        const cy = Math.floor(i / w) * s + s / 2;
        ctx.moveTo(cx - d, cy - d); ctx.lineTo(cx + d, cy + d);
        ctx.moveTo(cx + d, cy - d); ctx.lineTo(cx - d, cy + d);
      }
      ctx.stroke();
    }
  }

  // Arrows: an option's policy when one is hovered, else the greedy agent's primitive
  // moves, else the expert's optimal actions (all of the tied ones).
  const len = s * 0.32;
  const head = Math.max(2, s * 0.14);
  ctx.lineCap = 'round';
  ctx.lineJoin = 'round';
  if (meth?.option) {
    ctx.strokeStyle = '#1d2433';
    ctx.lineWidth = Math.max(1, s / 12);
    ctx.beginPath();
    const p = meth.option.policy;
    for (let i = 0; i < p.length; i++) if (p[i] < 4) arrow(ctx, (i % w) * s + s / 2, Math.floor(i / w) * s + s / 2, p[i], len, head);
    ctx.stroke();
  } else if (m.optionPolicy) {
    ctx.strokeStyle = m.optionPolicy.colour;
    ctx.lineWidth = Math.max(1, s / 12);
    ctx.beginPath();
    const p = m.optionPolicy.policy;
    for (let i = 0; i < p.length; i++) if (p[i] < 4) arrow(ctx, (i % w) * s + s / 2, Math.floor(i / w) * s + s / 2, p[i], len, head);
    ctx.stroke();
  } else if (greedy && s >= 4) {
    ctx.strokeStyle = '#1d2433';
    ctx.lineWidth = Math.max(1, s / 13);
    ctx.beginPath();
    for (let i = 0; i < greedy.option.length; i++) {
      const o = greedy.option[i];
      if (o >= 0 && greedy.dirs[o] >= 0 && cells[i] !== 1) arrow(ctx, (i % w) * s + s / 2, Math.floor(i / w) * s + s / 2, greedy.dirs[o], len, head);
    }
    ctx.stroke();
  } else if (show.arrows && m.optimal && s >= 6) {
    ctx.strokeStyle = 'rgba(20,24,35,0.55)';
    ctx.lineWidth = Math.max(1, s / 16);
    ctx.beginPath();
    for (let i = 0; i < m.optimal.length; i++) {
      const mask = m.optimal[i];
      if (!mask || (m.reach && !m.reach[i])) continue; // no move helps where the destination cannot be reached
      for (let a = 0; a < 4; a++) if (mask & (1 << a)) arrow(ctx, (i % w) * s + s / 2, Math.floor(i / w) * s + s / 2, a, len, head);
    }
    ctx.stroke();
  }

  // Demonstrations: polylines through cell centres, coloured per segment when known.
  const centre = ([r, c], jitter = 0) => [c * s + s / 2 + jitter, r * s + s / 2 + jitter];
  if (show.demos && m.demos) {
    m.demos.forEach((d, k) => {
      const jitter = ((k % 5) - 2) * s * 0.06;
      const pieces = d.segments?.length ? d.segments : [{ from: 0, to: d.cells.length - 1, colour: d.colour }];
      for (const seg of pieces) {
        const pts = d.cells.slice(seg.from, seg.to + 1).map((x) => centre(x, jitter));
        if (pts.length < 2) continue;
        ctx.beginPath();
        pts.forEach(([x, y], j) => (j ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
        ctx.strokeStyle = 'rgba(255,255,255,0.85)';
        ctx.lineWidth = Math.max(2, s / 5);
        ctx.stroke();
        ctx.strokeStyle = seg.colour;
        ctx.lineWidth = Math.max(1.2, s / 9);
        if (d.hand) ctx.setLineDash([s / 4, s / 6]);
        ctx.stroke();
        ctx.setLineDash([]);
      }
      const [sx, sy] = centre(d.cells[0], jitter);
      ctx.fillStyle = d.colour;
      ctx.beginPath();
      ctx.arc(sx, sy, Math.max(2, s * 0.16), 0, 2 * Math.PI);
      ctx.fill();
    });
  }
  if (m.draft && m.draft.length) {
    ctx.beginPath();
    m.draft.map((x) => centre(x)).forEach(([x, y], j) => (j ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    ctx.strokeStyle = '#111';
    ctx.lineWidth = Math.max(1.5, s / 8);
    ctx.setLineDash([s / 4, s / 6]);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  // Options: candidates L (small dots), clusters (rings), noise (×), chosen (discs).
  if (show.options) {
    if (m.clusters) {
      for (const cl of m.clusters) {
        ctx.strokeStyle = cl.colour;
        ctx.lineWidth = Math.max(1.5, s / 10);
        for (const [r, c] of cl.cells) { ctx.beginPath(); ctx.arc(c * s + s / 2, r * s + s / 2, s * 0.36, 0, 2 * Math.PI); ctx.stroke(); }
      }
    }
    if (m.noise) {
      ctx.strokeStyle = '#555';
      ctx.lineWidth = Math.max(1.2, s / 12);
      ctx.beginPath();
      for (const [r, c] of m.noise) {
        const q = s * 0.2;
        ctx.moveTo(c * s + s / 2 - q, r * s + s / 2 - q); ctx.lineTo(c * s + s / 2 + q, r * s + s / 2 + q);
        ctx.moveTo(c * s + s / 2 + q, r * s + s / 2 - q); ctx.lineTo(c * s + s / 2 - q, r * s + s / 2 + q);
      }
      ctx.stroke();
    }
    if (m.candidates) {
      ctx.fillStyle = '#111';
      for (const [r, c] of m.candidates) { ctx.beginPath(); ctx.arc(c * s + s / 2, r * s + s / 2, Math.max(1.5, s * 0.08), 0, 2 * Math.PI); ctx.fill(); }
    }
  }

  // Hand-made subgoals H: purple diamonds.
  if (m.subgoals) {
    ctx.strokeStyle = H_COLOUR;
    ctx.lineWidth = Math.max(1.5, s / 10);
    ctx.beginPath();
    for (const [r, c] of m.subgoals) diamond(ctx, c * s + s / 2, r * s + s / 2, s * 0.42);
    ctx.stroke();
  }

  // The shown method's subgoals: dark squares with the method's name and number (C's
  // origins, the Fiedler extremes its options start from, as rings).
  if (meth) {
    ctx.lineWidth = Math.max(1.5, s / 10);
    ctx.strokeStyle = '#101828';
    for (const [r, c] of meth.origins ?? []) { ctx.beginPath(); ctx.arc(c * s + s / 2, r * s + s / 2, s * 0.3, 0, 2 * Math.PI); ctx.stroke(); }
    meth.subgoals.forEach(([r, c], k) => {
      const chosen = meth.option?.subgoal && meth.option.subgoal[0] === r && meth.option.subgoal[1] === c;
      ctx.fillStyle = chosen ? '#d92d20' : '#101828';
      ctx.fillRect(c * s + s * 0.18, r * s + s * 0.18, s * 0.64, s * 0.64);
      if (s >= 16) {
        ctx.fillStyle = '#fff';
        ctx.font = `bold ${Math.round(s * 0.26)}px system-ui, sans-serif`;
        ctx.textAlign = 'center';
        ctx.textBaseline = 'middle';
        ctx.fillText(`${meth.id}${k + 1}`, c * s + s / 2, r * s + s / 2 + 0.5);
      }
    });
  }

  // The destination: a gold star.
  {
    const [r, c] = m.destination;
    ctx.beginPath();
    star(ctx, c * s + s / 2, r * s + s / 2, s * 0.42);
    ctx.fillStyle = DEST;
    ctx.fill();
    ctx.strokeStyle = '#7a5c00';
    ctx.lineWidth = Math.max(1, s / 20);
    ctx.stroke();
  }

  // Chosen subgoals after the star: one on the destination (the learner often picks
  // it) becomes a badge in the cell's lower right corner instead of hiding under it.
  if (show.options && m.chosen) {
    const [dr, dc] = m.destination;
    for (const ch of m.chosen) {
      const [r, c] = ch.cell;
      const onDest = r === dr && c === dc;
      const cx = c * s + (onDest ? s * 0.78 : s / 2);
      const cy = r * s + (onDest ? s * 0.78 : s / 2);
      const rad = s * (onDest ? 0.24 : 0.3);
      ctx.beginPath();
      ctx.arc(cx, cy, rad, 0, 2 * Math.PI);
      ctx.fillStyle = ch.colour;
      ctx.fill();
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = Math.max(1.5, s / 14);
      ctx.stroke();
      if (s >= 16) {
        ctx.fillStyle = '#fff';
        ctx.font = `bold ${Math.round(s * (onDest ? 0.24 : 0.3))}px system-ui, sans-serif`;
        ctx.textAlign = 'center';
        ctx.textBaseline = 'middle';
        ctx.fillText(ch.label, cx, cy + 0.5);
      }
    }
  }

  // L across runs: a ring per cell that was one of L's subgoals in some run, its dark arc
  // the share of the runs (a full circle: every run), drawn over the star.
  if (show.lruns && m.lRuns) {
    const lw = Math.max(2, s / 9);
    for (const { cell: [r, c], share } of m.lRuns) {
      const cx = c * s + s / 2;
      const cy = r * s + s / 2;
      const rad = s * 0.45;
      const end = -Math.PI / 2 + 2 * Math.PI * Math.min(1, share);
      ctx.lineWidth = lw;
      ctx.strokeStyle = 'rgba(255,255,255,0.35)';
      ctx.beginPath(); ctx.arc(cx, cy, rad, 0, 2 * Math.PI); ctx.stroke();
      // The share's arc, dark on a white halo.
      for (const [width, colour] of [[lw + 2, '#fff'], [lw, '#0e7490']]) {
        ctx.lineWidth = width;
        ctx.strokeStyle = colour;
        ctx.beginPath(); ctx.arc(cx, cy, rad, -Math.PI / 2, end); ctx.stroke();
      }
    }
  }

  if (show.agent && m.agent) {
    const [r, c] = m.agent;
    ctx.beginPath();
    ctx.arc(c * s + s / 2, r * s + s / 2, s * 0.3, 0, 2 * Math.PI);
    ctx.fillStyle = m.agentColour ?? '#111';
    ctx.fill();
    ctx.strokeStyle = '#fff';
    ctx.lineWidth = Math.max(2, s / 8);
    ctx.stroke();
  }

  for (const [cell, style] of [[m.hover, 'rgba(31,111,235,0.9)'], [m.cursor, '#111']]) {
    if (!cell) continue;
    ctx.strokeStyle = style;
    ctx.lineWidth = 2;
    ctx.strokeRect(cell[1] * s + 1, cell[0] * s + 1, s - 2, s - 2);
  }
  ctx.restore();
  return geom;
}

/**
 * The legend of what a frame drew: one entry per kind of mark present in the model `m`
 * with the layers `show`, as {icon: SVG markup, text}. `valueRange` [min, max] of the
 * heatmap when it is drawn.
 */
export function legendItems(m, show, valueRange) {
  const svg = (body) => `<svg viewBox="0 0 16 16" width="16" height="16" aria-hidden="true">${body}</svg>`;
  const items = [];
  const add = (icon, text) => items.push({ icon: svg(icon), text });
  add(`<polygon points="8,1 10,6 15,6 11,9.5 12.5,15 8,11.5 3.5,15 5,9.5 1,6 6,6" fill="${DEST}" stroke="#7a5c00"/>`, 'destination (+1000)');
  add(`<rect width="16" height="16" fill="${WALL}"/>`, 'wall');
  if (m.cells.includes(2)) add(`<rect width="16" height="16" fill="${POND}"/>`, 'pond (−10 per step in it)');
  if (m.reach && m.cells.some((c, i) => c !== 1 && !m.reach[i])) add(`<rect width="16" height="16" fill="rgb(${LOST_RGB})"/><path d="M0 8L8 0M0 16L16 0M8 16L16 8" stroke="#475467" stroke-width="1"/>`, 'cannot reach the destination');
  if (show.values && valueRange) {
    const stops = RAMP.map((c, i) => `<stop offset="${i / (RAMP.length - 1)}" stop-color="rgb(${c})"/>`).join('');
    items.push({ icon: `<svg viewBox="0 0 48 16" width="48" height="16" aria-hidden="true"><defs><linearGradient id="lg-ramp">${stops}</linearGradient></defs><rect width="48" height="16" fill="url(#lg-ramp)"/></svg>`, text: `value V from ${fmt(valueRange[0])} to ${fmt(valueRange[1])}${m.valuesStale ? ' (being recomputed)' : ''}` });
  }
  if (m.method) {
    const mm = m.method;
    const fmt = (x) => (Math.abs(x) >= 1000 || (Math.abs(x) < 0.01 && x !== 0) ? x.toExponential(1) : x.toFixed(2));
    if (mm.range && mm.signed) add('<rect width="8" height="16" fill="rgba(31,119,180,0.85)"/><rect x="8" width="8" height="16" fill="rgba(214,39,40,0.85)"/>', `${mm.id}: ${mm.heatLabel} (blue −, red +; ${fmt(mm.range[0])} to ${fmt(mm.range[1])})`);
    else if (mm.range) add('<rect width="16" height="16" fill="rgba(14,116,144,0.7)"/>', `${mm.id}: ${mm.heatLabel} (pale ${fmt(mm.range[0])} to dark ${fmt(mm.range[1])})`);
    if (mm.subgoals.length) add('<rect x="3" y="3" width="10" height="10" fill="#101828"/>', `${mm.id}'s subgoal${mm.origins?.length ? ' (ring: where its option starts)' : ''}`);
    if (mm.option) add('<path d="M3 8H13M9.5 4.5L13 8L9.5 11.5" stroke="#1d2433" stroke-width="1.6" fill="none"/>', "the chosen option's policy (where it can start)");
    if (mm.option) add('<path d="M4 4L12 12M12 4L4 12" stroke="#111" stroke-width="1.6"/>', 'where the chosen option terminates');
  }
  if (show.arrows && m.optimal && !m.greedy && !m.method?.option) add('<path d="M3 8H13M9.5 4.5L13 8L9.5 11.5" stroke="#1d2433" stroke-width="1.6" fill="none"/>', "expert's optimal move");
  if (m.subgoals?.length) add(`<polygon points="8,1.5 14.5,8 8,14.5 1.5,8" fill="none" stroke="${H_COLOUR}" stroke-width="2"/>`, 'hand-made subgoal H');
  if (show.demos && m.demos?.length) add('<path d="M2 13L7 8L14 8" stroke="#e4572e" stroke-width="2.2" fill="none"/><circle cx="2.5" cy="13" r="2" fill="#e4572e"/>', 'demonstration (dot: start; colour: option segment)');
  if (show.demos && m.demos?.some((d) => d.hand)) add('<path d="M2 8H14" stroke="#111" stroke-width="2" stroke-dasharray="3 2"/>', 'hand-drawn demonstration');
  if (show.options && m.candidates?.length) add('<circle cx="8" cy="8" r="2" fill="#111"/>', 'candidate subgoal (end of a segment)');
  if (show.options && m.clusters?.length) add(`<circle cx="8" cy="8" r="5.5" fill="none" stroke="${PALETTE[1]}" stroke-width="2"/>`, 'DBSCAN cluster (ring colour)');
  if (show.options && m.noise?.length) add('<path d="M4.5 4.5L11.5 11.5M11.5 4.5L4.5 11.5" stroke="#555" stroke-width="1.6"/>', 'noise point (in no cluster)');
  if (show.options && m.chosen?.length) add(`<circle cx="8" cy="8" r="6" fill="${PALETTE[0]}" stroke="#fff"/><text x="8" y="11" font-size="8" text-anchor="middle" fill="#fff" font-family="sans-serif">L1</text>`, 'learned subgoal L (hover: its option)');
  if (show.lruns && m.lRuns?.length) add('<circle cx="8" cy="8" r="6" fill="none" stroke="#ccc" stroke-width="2"/><path d="M8 2A6 6 0 0 1 14 8" stroke="#0e7490" stroke-width="2.4" fill="none"/>', 'in L across the runs (arc: share of runs)');
  if (show.agent && m.greedy) add(`<rect width="16" height="16" fill="${PALETTE[0]}c0"/>`, "trained agent's greedy option (tile colour; arrow: a primitive move)");
  if (show.agent && m.agent) add('<circle cx="8" cy="8" r="5" fill="#111" stroke="#fff" stroke-width="2"/>', 'agent in the played episode');
  return items;
}
const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(1));
