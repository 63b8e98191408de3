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
function baseLayer(w, h, cells, values, vmin, span) {
  if (!baseCanvas) baseCanvas = typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  if (baseCanvas.width !== w || baseCanvas.height !== h) { baseCanvas.width = w; baseCanvas.height = h; }
  const bctx = baseCanvas.getContext('2d');
  const img = bctx.createImageData(w, h);
  const px = img.data;
  const rgb = [255, 255, 255];
  for (let i = 0; i < w * h; i++) {
    const code = cells[i];
    const v = values ? values[i] : NaN;
    if (code === 1) { rgb[0] = WALL_RGB[0]; rgb[1] = WALL_RGB[1]; rgb[2] = WALL_RGB[2]; }
    else if (Number.isFinite(v)) heatRgb((v - vmin) / span, rgb);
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
      const v = m.values[i];
      if (Number.isFinite(v)) { if (v < vmin) vmin = v; if (v > vmax) vmax = v; }
    }
  }
  const span = vmax - vmin || 1;
  const values = show.values && m.values && m.values.length === w * h ? m.values : null;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(baseLayer(w, h, cells, values, vmin, span), 0, 0, w * s, h * s);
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

  // Arrows: an option's policy when one is hovered, else the greedy agent's primitive
  // moves, else the expert's optimal actions (all of the tied ones).
  const len = s * 0.32;
  const head = Math.max(2, s * 0.14);
  ctx.lineCap = 'round';
  ctx.lineJoin = 'round';
  if (m.optionPolicy) {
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
      if (!mask) continue;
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
