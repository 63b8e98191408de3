// Reading an experiment's results (pure): its curves as the chart's series, the set whose
// subgoals are each run's L, how often a cell was one of them, and the steps a run took.
import { PALETTE } from './colours.js';
import { setLabel } from './schema.js';

// The paper's sets, R, the shown sets (lighter shades of L's and A∪L's colours) and the
// discovery methods' sets (the method alone lighter, with the primitives darker); any
// other set takes the palette's colour of its place.
const SET_COLOURS = Object.freeze({
  A: '#344054', H: '#7a2fd0', L: '#e4572e', R: '#98a2b3', 'A+H': '#1f77b4', 'A+L': '#2ca02c', 'A+R': '#bcbd22',
  'L shown': '#f2a07b', 'A+L shown': '#8fd18f',
  V: '#f5b971', 'A+V': '#d9822b', DD: '#9edae5', 'A+DD': '#17becf', B: '#d2b48c', 'A+B': '#7c5a2e',
  E: '#f4a6b7', 'A+E': '#c2185b', C: '#b8d98d', 'A+C': '#5f8a1f',
});
export const setColour = (name, i) => SET_COLOURS[name] ?? PALETTE[i % PALETTE.length];

/** An experiment's curves, one series per set, for the chart. */
export function seriesOf(res) {
  return res.sets.map((s, i) => ({ name: setLabel(s.name), colour: setColour(s.name, i), mean: s.mean, stderr: s.stderr, visible: true }));
}

/** The set of an experiment's results whose subgoals are each run's L: L, or A∪L where L was not run (they share them). */
export function learnedSet(res) { return res.sets.find((x) => x.name === 'L') ?? res.sets.find((x) => x.name === 'A+L'); }

/** In how many runs a `subgoal_runs` list ([row, col, runs]) has the cell [r, c]. */
export function runsAt(runs, [r, c]) { return runs.find(([gr, gc]) => gr === r && gc === c)?.[2] ?? 0; }

/** A number as the summary prints it. */
export function fmtNum(v) {
  if (typeof v !== 'number') return v == null ? '–' : String(v);
  return Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2);
}

/**
 * The primitive steps an experiment result took: every set's per-episode means times the
 * runs, summed (each product is an integer sum of steps, up to rounding); a held-out
 * result's means are over its `runs` (repetitions × test goals).
 */
export function totalSteps(result) {
  let n = 0;
  for (const s of result.sets) {
    let sum = 0;
    for (const m of s.mean) sum += m;
    n += Math.round(sum * (result.runs ?? result.repetitions));
  }
  return n;
}

/** "1.2 M steps at 61.0 M steps/s": a run's work and its rate over `seconds` of wall time. */
export function rateText(steps, seconds) {
  const size = steps >= 1e9 ? `${(steps / 1e9).toFixed(2)} billion` : steps >= 1e5 ? `${(steps / 1e6).toFixed(1)} M` : String(steps);
  return seconds > 0 ? `${size} steps at ${(steps / seconds / 1e6).toFixed(1)} M steps/s` : `${size} steps`;
}
