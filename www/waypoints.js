// The waypoint expert's marks and words (issue 33; docs/page.md, Waypoints), loaded when
// the first waypoint is picked (a first visit without waypoints does not download it):
// the grid's layer of the waypoints, the demonstrations card's line about the switches,
// the options card's line about L against the planted structure, and a bad waypoint's
// message in the page's words, beside their line. It imports only the colours.
import { WAYPOINT_COLOUR } from './colours.js';

/**
 * The waypoint expert's cells: white discs ringed in magenta, numbered W1, W2, … in the
 * order the expert visits them, joined by a dotted line in that order. Drawn over L's
 * subgoals: on a cell L chose, a ring round L's disc and the number above it, so both show.
 */
export function waypointLayer(ctx, { s }, m, show) {
  const list = m.waypoints;
  if (!list?.length) return;
  const at = ([r, c]) => [c * s + s / 2, r * s + s / 2];
  const underL = (x) => show.options && m.chosen?.some((ch) => ch.cell[0] === x[0] && ch.cell[1] === x[1]);
  ctx.save();
  ctx.strokeStyle = WAYPOINT_COLOUR;
  ctx.lineWidth = Math.max(1, s / 14);
  ctx.setLineDash([Math.max(1.5, s / 10), Math.max(2, s / 6)]);
  ctx.beginPath();
  list.forEach((x, k) => ctx[k ? 'lineTo' : 'moveTo'](...at(x)));
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.lineWidth = Math.max(1.5, s / 9);
  ctx.fillStyle = '#fff';
  for (const x of list) {
    ctx.beginPath();
    ctx.arc(...at(x), s * (underL(x) ? 0.44 : 0.38), 0, 2 * Math.PI);
    if (!underL(x)) ctx.fill();
    ctx.stroke();
  }
  ctx.restore();
  if (s < 16) return;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  list.forEach((x, k) => {
    const [cx, cy] = at(x);
    const l = underL(x);
    ctx.font = `bold ${Math.round(s * (l ? 0.24 : 0.34))}px system-ui, sans-serif`;
    if (l) {
      ctx.fillStyle = WAYPOINT_COLOUR;
      ctx.fillRect(cx - s * 0.22, cy - s * 0.5, s * 0.44, s * 0.26);
    }
    ctx.fillStyle = l ? '#fff' : WAYPOINT_COLOUR;
    ctx.fillText(`W${k + 1}`, cx, l ? cy - s * 0.37 + 0.5 : cy + 0.5);
  });
}

/** With waypoints: whether every demonstration switched at each waypoint, in order. */
export function switchesText(result) {
  const n = result.planted?.length;
  if (!n) return '';
  const all = result.switches.filter((x) => x.length === n).length;
  const short = result.switches.length - all;
  return ` · the expert passed ${result.planted.map((_, k) => `W${k + 1}`).join(' → ')} in order in ${all} of ${result.switches.length}${short ? ` (${short} reached the destination first, on a noisy move)` : ''}`;
}

/** L against the planted structure (learn-options' `planted`, with waypoints). */
export function plantedText(p) {
  if (!p) return '';
  const b = p.boundaries;
  return ` · against the waypoints: boundary F1 ${b.f1.toFixed(2)} (precision ${b.precision.toFixed(2)}, recall ${b.recall.toFixed(2)}; ${b.matched} of ${b.planted} switches within ${p.boundary_tolerance} steps), ${p.recovered} of ${p.planted} waypoints recovered (an L subgoal within ${p.recovery_radius} move${p.recovery_radius === 1 ? '' : 's'})`;
}

/** What the grid view takes from here: the layer, and the legend's entry (icon, text). */
export const MARKS = {
  waypointLayer,
  waypointLegend: [`<circle cx="8" cy="8" r="6" fill="#fff" stroke="${WAYPOINT_COLOUR}" stroke-width="2"/>`, 'waypoint W1, W2, … (the expert visits them in order)'],
};

/**
 * The demonstrations card's line of the waypoints (W1 (r,c), …, with Clear), and a bad
 * waypoint's message beside it: the demos stage's refusal (`demos.waypoints[i] …`),
 * blocking Train and the comparison like a field's own message.
 */
export function renderLine(app) {
  const list = app.state.waypoints;
  const $ = (id) => document.getElementById(id);
  $('waypoints-text').textContent = `Waypoints: ${list.length ? list.map(([r, c], k) => `W${k + 1} (${r},${c})`).join(', ') : 'none (the plain expert)'}.`;
  $('clear-waypoints').hidden = !list.length;
  const m = list.length && /^No demonstrations: (demos\.waypoints\b.*)/.exec(app.store.current('note:demos'))?.[1];
  app.controls.flag('waypoints', m ? waypointWords(m) : null, $('waypoints'), $('waypoints-error'), 'demos');
}

/**
 * A core message about the waypoints in the page's words (another message as it is):
 * the core names the place (`demos.waypoints[1] = [4, 9] cannot reach …`), the page its
 * waypoint (`Waypoint W2 (4,9) cannot reach …`).
 */
export function waypointWords(message) {
  const m = /^demos\.waypoints(?:\[(\d+)\] = \[(\d+), (\d+)\])?(.*)$/.exec(message ?? '');
  return m ? (m[1] != null ? `Waypoint W${Number(m[1]) + 1} (${m[2]},${m[3]})${m[4]}` : `Waypoints${m[4]}`) : message;
}
