// The grid view: draws a world and whatever the pipeline has produced on it, from the
// data it is given (no globals). A painter (`gridPainter`) owns the off-screen canvases
// it reuses from frame to frame; one call of its `draw` draws one frame, layer by layer
// (the base layer of one pixel per cell, then gridlayers.js's, bottom to top); the caller
// decides when.

import { WALL, POND, LOST_RGB, heatRgb } from './colours.js';
import {
  unreachableLayer, pondLayer, gridLineLayer, greedyLayer, terminationLayer, arrowLayer, demoLayer, draftLayer,
  candidateLayer, handLayer, testGoalLayer, methodSubgoalLayer, destinationLayer, chosenLayer, lRunsLayer, agentLayer, cursorLayer,
} from './gridlayers.js';

const hexRgb = (h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16));
const WALL_RGB = hexRgb(WALL);
const POND_RGB = hexRgb(POND);
const HEAT_POS = [214, 39, 40];
const HEAT_NEG = [31, 119, 180];
const HEAT_ONE = [14, 116, 144];

/** A canvas of one pixel per cell, w × h (kept, and resized when the grid is). */
function pixelCanvas(canvas, w, h) {
  canvas ??= typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  return canvas;
}

/**
 * The base layer's pixels, one per cell: walls, unreachable cells, the values' heat (washed
 * out while they are the world before an edit) and ponds over it.
 */
function basePixels(canvas, w, h, cells, values, vmin, span, reach, washed, last = null) {
  const bctx = canvas.getContext('2d');
  // The last frame's pixels, when only cells changed since (a stroke between two plans):
  // those cells are coloured again, the others kept.
  const same = last && last.w === w && last.h === h && last.values === values && last.vmin === vmin && last.span === span && last.washed === washed && !!last.reach === !!reach;
  const img = same ? last.img : bctx.createImageData(w, h);
  const px = img.data;
  const rgb = [255, 255, 255];
  for (let i = 0; i < w * h; i++) {
    const code = cells[i];
    if (same && last.cells[i] === code && (!reach || last.reach[i] === reach[i])) continue;
    const v = values ? values[i] : NaN;
    const lost = reach && code !== 1 && !reach[i];
    if (code === 1) { rgb[0] = WALL_RGB[0]; rgb[1] = WALL_RGB[1]; rgb[2] = WALL_RGB[2]; }
    else if (lost) { rgb[0] = LOST_RGB[0]; rgb[1] = LOST_RGB[1]; rgb[2] = LOST_RGB[2]; }
    else if (Number.isFinite(v)) {
      heatRgb((v - vmin) / span, rgb);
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
  return { w, h, values, vmin, span, washed, img, cells: Uint8Array.from(cells), reach: reach ? Uint8Array.from(reach) : null };
}

/**
 * The shown method's heat, one pixel per cell like the base layer: over the values, a
 * white wash and the method's colour in one pixel (wash 0.7, then the colour at its
 * alpha a: alpha 1 − 0.3·(1 − a) in all). Its range is kept on `meth` for the legend.
 */
function methodPixels(canvas, w, h, cells, meth) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const x of meth.heat) if (Number.isFinite(x)) { if (x < lo) lo = x; if (x > hi) hi = x; }
  const amp = Math.max(Math.abs(lo), Math.abs(hi)) || 1;
  meth.range = lo <= hi ? [lo, hi] : null;
  const mctx = canvas.getContext('2d');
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

/**
 * A painter of frames, owning the one-pixel-per-cell canvases it scales up without
 * smoothing: the base layer of a 128×128 grid is then one drawImage (about a millisecond)
 * instead of 16 384 fillRects, and the shown method's heat is drawn anew only when its
 * overlay object changes (compare.js keeps it per result).
 */
export function gridPainter() {
  let base = null;
  /** What the base layer's pixels were made of (basePixels: only changed cells are redone). */
  let lastBase = null;
  let method = null;
  let methodDrawn = null;

  /** Values, walls, ponds and unreachable cells; returns the values' range on the scale. */
  function baseLayer(ctx, { s, w, h, cells }, m, show) {
    let vmin = Infinity;
    let vmax = -Infinity;
    // One heat at a time: a discovery method's heat (the comparison card) replaces the
    // values' while it is shown, and the legend gives its scale instead.
    const methodHeat = m.method?.heat?.some(Number.isFinite);
    const values = show.values && !methodHeat && m.values?.length === w * h ? m.values : null;
    for (let i = 0; values && i < values.length; i++) {
      if (m.reach && !m.reach[i]) continue; // unreachable cells are not on the scale
      if (Number.isFinite(values[i])) { vmin = Math.min(vmin, values[i]); vmax = Math.max(vmax, values[i]); }
    }
    base = pixelCanvas(base, w, h);
    lastBase = basePixels(base, w, h, cells, values, vmin, vmax - vmin || 1, m.reach, m.valuesStale, lastBase);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(base, 0, 0, w * s, h * s);
    return values && vmax >= vmin ? [vmin, vmax] : null;
  }

  /** A discovery method on the grid (the comparison card): its score as a heat. */
  function methodLayer(ctx, { s, w, h, cells }, m) {
    if (!m.method) return;
    if (methodDrawn !== m.method || method?.width !== w || method.height !== h) {
      method = pixelCanvas(method, w, h);
      methodPixels(method, w, h, cells, m.method);
      methodDrawn = m.method;
    }
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(method, 0, 0, w * s, h * s);
  }

  // The waypoints' layer comes with the switches (waypoints.js, loaded when one is picked).
  const waypointLayer = (ctx, g, m, show) => show.waypointLayer?.(ctx, g, m, show);
  const layers = [unreachableLayer, pondLayer, gridLineLayer, greedyLayer, methodLayer, terminationLayer, arrowLayer,
    demoLayer, draftLayer, candidateLayer, handLayer, testGoalLayer, methodSubgoalLayer, destinationLayer, chosenLayer, waypointLayer, lRunsLayer,
    agentLayer, cursorLayer];

  /**
   * Draws a frame; returns its geometry ({s, ox, oy}) and the values' range
   * (`valueRange`, for the legend). `m` holds: width, height, cells, destination, and
   * optionally values, optimal (bitmask per cell), reach, subgoals, demos [{cells,
   * colour, segments: [{from, to, colour}]}], candidates, clusters [{cells, colour}],
   * noise, chosen [{cell, colour, label}], optionPolicy {policy, colour}, greedy {option
   * per cell (-1 none), colours and dirs per option (0..3 for a primitive N S E W, -1 for
   * a subgoal option)}, method (compare.js overlayOf), agent [r, c], lRuns [{cell,
   * share}], hover, cursor, draft (a demonstration being drawn), waypoints [[r, c]].
   * `show` switches layers, and brings the waypoints' painter (`waypointLayer`).
   */
  function draw(ctx, cssW, cssH, m, show) {
    const geom = layout(cssW, cssH, m.width, m.height);
    const g = { s: geom.s, w: m.width, h: m.height, cells: m.cells };
    ctx.save();
    ctx.clearRect(0, 0, cssW, cssH);
    ctx.translate(geom.ox, geom.oy);
    geom.valueRange = baseLayer(ctx, g, m, show);
    for (const layer of layers) layer(ctx, g, m, show);
    ctx.restore();
    return geom;
  }

  return { draw };
}
