// The legend under the grid: what a frame drew, one entry per kind of mark, each with
// its icon (the same colours as gridview.js).
import { DEST, WALL, POND, H_COLOUR, LOST_RGB, RAMP, PALETTE, ORIGIN_COLOUR, TEST_COLOUR } from './colours.js';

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
  if (m.reach && (m.unreachable ?? m.cells.filter((c, i) => c !== 1 && !m.reach[i]).length) > 0) add(`<rect width="16" height="16" fill="rgb(${LOST_RGB})"/><path d="M0 8L8 0M0 16L16 0M8 16L16 8" stroke="#475467" stroke-width="1"/>`, 'cannot reach the destination');
  // Cells other than the destination that reach it: none when it is walled in, and then
  // there are no moves to show and no values to scale.
  const reaching = m.reaching ?? Infinity;
  if (show.values && valueRange && reaching > 0) {
    const stops = RAMP.map((c, i) => `<stop offset="${i / (RAMP.length - 1)}" stop-color="rgb(${c})"/>`).join('');
    items.push({ icon: `<svg viewBox="0 0 48 16" width="48" height="16" aria-hidden="true"><defs><linearGradient id="lg-ramp">${stops}</linearGradient></defs><rect width="48" height="16" fill="url(#lg-ramp)"/></svg>`, text: `value V from ${fmt(valueRange[0])} to ${fmt(valueRange[1])}${m.valuesStale ? ' (being recomputed)' : ''}` });
  }
  if (m.method) {
    const mm = m.method;
    const fmt = (x) => (Math.abs(x) >= 1000 || (Math.abs(x) < 0.01 && x !== 0) ? x.toExponential(1) : x.toFixed(2));
    if (mm.range && mm.signed) add('<rect width="8" height="16" fill="rgba(31,119,180,0.85)"/><rect x="8" width="8" height="16" fill="rgba(214,39,40,0.85)"/>', `${mm.id}: ${mm.heatLabel} (blue −, red +; ${fmt(mm.range[0])} to ${fmt(mm.range[1])})`);
    else if (mm.range) add('<rect width="16" height="16" fill="rgba(14,116,144,0.7)"/>', `${mm.id}: ${mm.heatLabel} (pale ${fmt(mm.range[0])} to dark ${fmt(mm.range[1])})`);
    if (mm.subgoals.length) add('<rect x="3" y="3" width="10" height="10" fill="#101828"/>', `${mm.id}'s subgoal`);
    if (mm.origins?.length) add(`<circle cx="8" cy="8" r="6" fill="none" stroke="${ORIGIN_COLOUR}" stroke-width="2.2"/>`, `where ${mm.id}'s options start`);
    if (mm.option) add('<path d="M3 8H13M9.5 4.5L13 8L9.5 11.5" stroke="#1d2433" stroke-width="1.6" fill="none"/>', "the chosen option's policy (where it can start)");
    if (mm.option) add('<path d="M4 4L12 12M12 4L4 12" stroke="#111" stroke-width="1.6"/>', 'where the chosen option terminates');
  }
  if (m.optionPolicy && !m.method?.option) add('<path d="M3 8H13M9.5 4.5L13 8L9.5 11.5" stroke="#1d2433" stroke-width="1.6" fill="none"/>', "the hovered subgoal's option: its policy");
  if (show.arrows && m.optimal && !m.greedy && !m.method?.option && !m.optionPolicy && reaching > 0) add('<path d="M3 8H13M9.5 4.5L13 8L9.5 11.5" stroke="#1d2433" stroke-width="1.6" fill="none"/>', "expert's optimal move");
  if (m.subgoals?.length) add(`<polygon points="8,1.5 14.5,8 8,14.5 1.5,8" fill="none" stroke="${H_COLOUR}" stroke-width="2"/>`, 'hand-made subgoal H');
  if (m.testGoals?.length) add(`<rect x="2" y="2" width="12" height="12" fill="none" stroke="${TEST_COLOUR}" stroke-width="2" stroke-dasharray="3 2"/>`, m.switchGoal ? `new goal N of the goal switch${m.testDrawn ? ', drawn with the seed' : ''}` : `test goal T1, T2, … (held-out protocol${m.testDrawn ? ', drawn with the seed' : ''})`);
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
