// The page's colours: the palette of clusters and subgoals, the world's cells and the
// values' ramp (the grid, its legend and the curves share them).

export const PALETTE = ['#e4572e', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#d62728', '#8c564b', '#e377c2', '#bcbd22', '#7f7f7f', '#393b79'];
export const colourAt = (i) => (i < 0 ? '#888' : PALETTE[i % PALETTE.length]);

export const WALL = '#2b2f3a';
export const POND = '#5b9bd5';
export const DEST = '#f2b705';
export const H_COLOUR = '#7a2fd0';
export const LOST_RGB = [208, 213, 221]; // a cell that cannot reach the destination

// A light "magma"-like ramp: pale yellow (low value) → deep purple (high value).
export const RAMP = [[252, 253, 191], [254, 176, 120], [241, 96, 93], [183, 55, 121], [114, 31, 129]];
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
/** The transfer protocols' test goals on the grid (dashed squares, white underneath). */
export const TEST_COLOUR = '#0f766e';
/** The ring of where C's options start (the comparison card's covering options). */
export const ORIGIN_COLOUR = '#f79009';
/** The waypoint expert's cells on the grid (numbered W1, W2, … in order). */
export const WAYPOINT_COLOUR = '#be185d';
