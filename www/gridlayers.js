// The grid's vector layers, bottom to top after the base layer and the method's heat
// (gridview.js draws those pixel layers and calls these in its order). Each draws one
// kind of mark: (ctx, g, m, show), with g = {s: cell size, w, h, cells} in grid
// coordinates (the painter has translated to the grid's corner), m the frame's model and
// show the layer switches.
import { DEST, H_COLOUR, ORIGIN_COLOUR, TEST_COLOUR } from './colours.js';

const DIRS = [[0, -1], [0, 1], [1, 0], [-1, 0]]; // N S E W as (dx, dy)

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

const centreX = (g, i) => (i % g.w) * g.s + g.s / 2;
const centreY = (g, i) => Math.floor(i / g.w) * g.s + g.s / 2;
/** A circle's path of radius `rad` around a point (from the angle `from` to `to`). */
function circle(ctx, x, y, rad, from = 0, to = 2 * Math.PI) {
  ctx.beginPath();
  ctx.arc(x, y, rad, from, to);
}

/** Arrows of one policy per cell (`dir(i)`: 0..3, or anything else for none). */
function arrows(ctx, g, n, dir, style, width) {
  ctx.strokeStyle = style;
  ctx.lineWidth = width;
  ctx.beginPath();
  for (let i = 0; i < n; i++) {
    const a = dir(i);
    if (a >= 0 && a < 4) arrow(ctx, centreX(g, i), centreY(g, i), a, g.s * 0.32, Math.max(2, g.s * 0.14));
  }
  ctx.stroke();
}

/** Cells that cannot reach the destination: hatched over their grey. */
export function unreachableLayer(ctx, { s, w, h, cells }, m) {
  if (!m.reach || s < 5) return;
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

/** Waves on the ponds when cells are big enough to show them. */
export function pondLayer(ctx, { s, w, h, cells }) {
  if (s < 10) return;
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

/** Grid lines when cells are big enough to need them. */
export function gridLineLayer(ctx, { s, w, h }) {
  if (s < 7) return;
  ctx.strokeStyle = 'rgba(0,0,0,0.08)';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let c = 0; c <= w; c++) { ctx.moveTo(Math.round(c * s) + 0.5, 0); ctx.lineTo(Math.round(c * s) + 0.5, h * s); }
  for (let r = 0; r <= h; r++) { ctx.moveTo(0, Math.round(r * s) + 0.5); ctx.lineTo(w * s, Math.round(r * s) + 0.5); }
  ctx.stroke();
}

/**
 * The greedy option per state after training: the values are washed out, a state whose
 * greedy choice is an option is filled with the option's colour, and a primitive choice
 * gets its arrow (arrowLayer), so the two read apart at a glance.
 */
export function greedyLayer(ctx, { s, w, cells }, m, show) {
  const greedy = show.agent && m.greedy;
  if (!greedy) return;
  for (let i = 0; i < greedy.option.length; i++) {
    if (cells[i] === 1) continue;
    const o = greedy.option[i];
    ctx.fillStyle = o >= 0 && greedy.dirs[o] < 0 ? greedy.colours[o] + 'c0' : 'rgba(255,255,255,0.62)';
    ctx.fillRect((i % w) * s, Math.floor(i / w) * s, s + 0.5, s + 0.5);
  }
}

/** The shown method's option: crosses where it terminates (its policy: arrowLayer). */
export function terminationLayer(ctx, g, m) {
  const t = m.method?.option?.termination;
  if (!t) return;
  ctx.strokeStyle = '#111';
  ctx.lineWidth = Math.max(1, g.s / 14);
  ctx.beginPath();
  const d = g.s * 0.16;
  for (let i = 0; i < t.length; i++) {
    if (!t[i] || g.cells[i] === 1) continue;
    const cx = centreX(g, i);
    const cy = centreY(g, i);
    ctx.moveTo(cx - d, cy - d); ctx.lineTo(cx + d, cy + d);
    ctx.moveTo(cx + d, cy - d); ctx.lineTo(cx - d, cy + d);
  }
  ctx.stroke();
}

/**
 * Arrows: the shown method's option's policy, else a hovered option's, else the greedy
 * agent's primitive moves, else the expert's optimal actions (all of the tied ones).
 */
export function arrowLayer(ctx, g, m, show) {
  const { s, cells } = g;
  ctx.lineCap = 'round';
  ctx.lineJoin = 'round';
  const greedy = show.agent && m.greedy;
  if (m.method?.option) {
    const p = m.method.option.policy;
    arrows(ctx, g, p.length, (i) => p[i], '#1d2433', Math.max(1, s / 12));
  } else if (m.optionPolicy) {
    const p = m.optionPolicy.policy;
    arrows(ctx, g, p.length, (i) => p[i], m.optionPolicy.colour, Math.max(1, s / 12));
  } else if (greedy && s >= 4) {
    arrows(ctx, g, greedy.option.length, (i) => (greedy.option[i] >= 0 && cells[i] !== 1 ? greedy.dirs[greedy.option[i]] : -1), '#1d2433', Math.max(1, s / 13));
  } else if (show.arrows && m.optimal && s >= 6) {
    // Every tied move of the expert; none where the destination cannot be reached.
    ctx.strokeStyle = 'rgba(20,24,35,0.55)';
    ctx.lineWidth = Math.max(1, s / 16);
    ctx.beginPath();
    for (let i = 0; i < m.optimal.length; i++) {
      const mask = m.optimal[i];
      if (!mask || (m.reach && !m.reach[i])) continue;
      for (let a = 0; a < 4; a++) if (mask & (1 << a)) arrow(ctx, centreX(g, i), centreY(g, i), a, s * 0.32, Math.max(2, s * 0.14));
    }
    ctx.stroke();
  }
}

const centre = (s, [r, c], jitter = 0) => [c * s + s / 2 + jitter, r * s + s / 2 + jitter];

/** Demonstrations: polylines through cell centres, coloured per segment when known. */
export function demoLayer(ctx, { s }, m, show) {
  if (!show.demos || !m.demos) return;
  m.demos.forEach((d, k) => {
    const jitter = ((k % 5) - 2) * s * 0.06;
    const pieces = d.segments?.length ? d.segments : [{ from: 0, to: d.cells.length - 1, colour: d.colour }];
    for (const seg of pieces) {
      const pts = d.cells.slice(seg.from, seg.to + 1).map((x) => centre(s, x, jitter));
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
    const [sx, sy] = centre(s, d.cells[0], jitter);
    ctx.fillStyle = d.colour;
    circle(ctx, sx, sy, Math.max(2, s * 0.16));
    ctx.fill();
  });
}

/** A demonstration being drawn (the Demo tool): dashed. */
export function draftLayer(ctx, { s }, m) {
  if (!m.draft?.length) return;
  ctx.beginPath();
  m.draft.map((x) => centre(s, x)).forEach(([x, y], j) => (j ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  ctx.strokeStyle = '#111';
  ctx.lineWidth = Math.max(1.5, s / 8);
  ctx.setLineDash([s / 4, s / 6]);
  ctx.stroke();
  ctx.setLineDash([]);
}

/** Learned options: DBSCAN clusters (rings), noise (×) and candidates L (small dots). */
export function candidateLayer(ctx, { s }, m, show) {
  if (!show.options) return;
  for (const cl of m.clusters ?? []) {
    ctx.strokeStyle = cl.colour;
    ctx.lineWidth = Math.max(1.5, s / 10);
    for (const cell of cl.cells) { circle(ctx, ...centre(s, cell), s * 0.36); ctx.stroke(); }
  }
  if (m.noise) {
    ctx.strokeStyle = '#555';
    ctx.lineWidth = Math.max(1.2, s / 12);
    ctx.beginPath();
    const q = s * 0.2;
    for (const [r, c] of m.noise) {
      ctx.moveTo(c * s + s / 2 - q, r * s + s / 2 - q); ctx.lineTo(c * s + s / 2 + q, r * s + s / 2 + q);
      ctx.moveTo(c * s + s / 2 + q, r * s + s / 2 - q); ctx.lineTo(c * s + s / 2 - q, r * s + s / 2 + q);
    }
    ctx.stroke();
  }
  ctx.fillStyle = '#111';
  for (const cell of m.candidates ?? []) { circle(ctx, ...centre(s, cell), Math.max(1.5, s * 0.08)); ctx.fill(); }
}

/** Hand-made subgoals H: purple diamonds. */
export function handLayer(ctx, { s }, m) {
  if (!m.subgoals) return;
  ctx.strokeStyle = H_COLOUR;
  ctx.lineWidth = Math.max(1.5, s / 10);
  ctx.beginPath();
  for (const [r, c] of m.subgoals) diamond(ctx, c * s + s / 2, r * s + s / 2, s * 0.42);
  ctx.stroke();
}

/**
 * The transfer protocols' test goals (held-out; the switch's new goal): dashed blue
 * squares numbered T1, T2, … in the request's order.
 */
export function testGoalLayer(ctx, { s }, m) {
  if (!m.testGoals?.length) return;
  ctx.save();
  const d = s * 0.8;
  const lw = Math.max(1.5, s / 9);
  if (s >= 16) {
    ctx.fillStyle = 'rgba(255,255,255,0.85)';
    for (const [r, c] of m.testGoals) ctx.fillRect(c * s + (s - d) / 2, r * s + (s - d) / 2, d, d);
  }
  for (const [colour, width, dash] of [['#fff', lw + 2, []], [TEST_COLOUR, lw, [Math.max(2, s / 6), Math.max(1.5, s / 10)]]]) {
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.setLineDash(dash);
    for (const [r, c] of m.testGoals) ctx.strokeRect(c * s + (s - d) / 2, r * s + (s - d) / 2, d, d);
  }
  ctx.restore();
  m.testGoals.forEach(([r, c], k) => {
    if (s < 16) return;
    ctx.fillStyle = TEST_COLOUR;
    ctx.font = `bold ${Math.round(s * 0.36)}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(m.switchGoal ? 'N' : `T${k + 1}`, c * s + s / 2, r * s + s / 2 + 0.5);
  });
}

/** A label in a mark, when cells are big enough to read it. */
function markText(ctx, s, text, x, y, size) {
  if (s < 16) return;
  ctx.fillStyle = '#fff';
  ctx.font = `bold ${Math.round(s * size)}px system-ui, sans-serif`;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.fillText(text, x, y + 0.5);
}

/**
 * The shown method's subgoals: dark squares with the method's name and number; C's
 * origins, the Fiedler extremes its options start from, as orange rings drawn after the
 * squares and round them (an origin is often a subgoal too), so they always show.
 */
export function methodSubgoalLayer(ctx, { s }, m) {
  const meth = m.method;
  if (!meth) return;
  meth.subgoals.forEach(([r, c], k) => {
    const chosen = meth.option?.subgoal && meth.option.subgoal[0] === r && meth.option.subgoal[1] === c;
    ctx.fillStyle = chosen ? '#d92d20' : '#101828';
    ctx.fillRect(c * s + s * 0.18, r * s + s * 0.18, s * 0.64, s * 0.64);
    markText(ctx, s, `${meth.id}${k + 1}`, c * s + s / 2, r * s + s / 2, 0.26);
  });
  ctx.lineWidth = Math.max(2, s / 8);
  ctx.strokeStyle = ORIGIN_COLOUR;
  for (const cell of meth.origins ?? []) { circle(ctx, ...centre(s, cell), s * 0.44); ctx.stroke(); }
}

/** The destination: a gold star. */
export function destinationLayer(ctx, { s }, m) {
  const [r, c] = m.destination;
  ctx.beginPath();
  star(ctx, c * s + s / 2, r * s + s / 2, s * 0.42);
  ctx.fillStyle = DEST;
  ctx.fill();
  ctx.strokeStyle = '#7a5c00';
  ctx.lineWidth = Math.max(1, s / 20);
  ctx.stroke();
}

/**
 * Chosen subgoals, after the star: one on the destination (the learner often picks it)
 * becomes a badge in the cell's lower right corner instead of hiding under it.
 */
export function chosenLayer(ctx, { s }, m, show) {
  if (!show.options || !m.chosen) return;
  const [dr, dc] = m.destination;
  for (const ch of m.chosen) {
    const [r, c] = ch.cell;
    const onDest = r === dr && c === dc;
    const cx = c * s + (onDest ? s * 0.78 : s / 2);
    const cy = r * s + (onDest ? s * 0.78 : s / 2);
    circle(ctx, cx, cy, s * (onDest ? 0.24 : 0.3));
    ctx.fillStyle = ch.colour;
    ctx.fill();
    ctx.strokeStyle = '#fff';
    ctx.lineWidth = Math.max(1.5, s / 14);
    ctx.stroke();
    markText(ctx, s, ch.label, cx, cy, onDest ? 0.24 : 0.3);
  }
}

/**
 * L across runs: a ring per cell that was one of L's subgoals in some run, its dark arc
 * the share of the runs (a full circle: every run), drawn over the star.
 */
export function lRunsLayer(ctx, { s }, m, show) {
  if (!show.lruns || !m.lRuns) return;
  const lw = Math.max(2, s / 9);
  for (const { cell: [r, c], share } of m.lRuns) {
    const cx = c * s + s / 2;
    const cy = r * s + s / 2;
    const rad = s * 0.45;
    const end = -Math.PI / 2 + 2 * Math.PI * Math.min(1, share);
    ctx.lineWidth = lw;
    ctx.strokeStyle = 'rgba(255,255,255,0.35)';
    circle(ctx, cx, cy, rad);
    ctx.stroke();
    // The share's arc, dark on a white halo.
    for (const [width, colour] of [[lw + 2, '#fff'], [lw, '#0e7490']]) {
      ctx.lineWidth = width;
      ctx.strokeStyle = colour;
      circle(ctx, cx, cy, rad, -Math.PI / 2, end);
      ctx.stroke();
    }
  }
}

/** The agent in the played episode: a disc in its option's colour. */
export function agentLayer(ctx, { s }, m, show) {
  if (!show.agent || !m.agent) return;
  circle(ctx, ...centre(s, m.agent), s * 0.3);
  ctx.fillStyle = m.agentColour ?? '#111';
  ctx.fill();
  ctx.strokeStyle = '#fff';
  ctx.lineWidth = Math.max(2, s / 8);
  ctx.stroke();
}

/** The hovered cell and the keyboard cursor. */
export function cursorLayer(ctx, { s }, m) {
  for (const [cell, style] of [[m.hover, 'rgba(31,111,235,0.9)'], [m.cursor, '#111']]) {
    if (!cell) continue;
    ctx.strokeStyle = style;
    ctx.lineWidth = 2;
    ctx.strokeRect(cell[1] * s + 1, cell[0] * s + 1, s - 2, s - 2);
  }
}
