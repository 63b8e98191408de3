// Every user-facing parameter, declared once. The URL codec (codec.js) and the controls
// (playground.js builds them from this list) both read it, so a parameter cannot exist in
// one and be forgotten by the other. `key` is the short name used in the link.
//
// Defaults are the core's (src/options/learn.rs LearnParams, src/agents/params.rs
// AgentParams, src/demos DemoParams, src/mdp Dynamics), so a request the page builds
// means the same as one that leaves the key out; tests/e2e checks this against the
// wasm build. Two deliberate exceptions, for an interactive first run: Runs (8, core
// 200) and Episodes (200, core 3000); the paper view runs the core's own sizes.
//
// Types: int, float, enum (one of `options`), bool, multi (a subset of `options`).
// The world itself (cells, destination, subgoals H, hand-drawn demonstrations) is not a
// parameter: codec.js encodes it in its own compact fields.

export const VERSION = 1;

/** Limits the codec enforces before it allocates anything. */
export const LIMITS = Object.freeze({
  minSide: 2,
  maxSide: 128,
  maxFragment: 32768, // characters; a 128×128 grid packs into ~5.5 k
  maxSubgoals: 256,
  maxHandDemos: 32,
  maxHandSteps: 4096,
  maxSeed: 2 ** 53 - 1,
});

/**
 * The option sets the page offers: the core's seven, then L and A∪L *shown*, whose
 * subgoals are the ones the options card shows (learned from this page's
 * demonstrations, hand-drawn ones included), fixed across runs; requests.js sends
 * them as custom sets. (Appended, so older links keep their meaning.)
 */
export const SET_NAMES = ['A', 'H', 'L', 'R', 'A+H', 'A+L', 'A+R', 'L shown', 'A+L shown'];

export const PARAMS = [
  // World dynamics (§4.1: p = 2/3, γ = 0.97, free 0, pond −10, destination 1000).
  { key: 'p', name: 'p_intended', group: 'world', type: 'float', min: 0, max: 1, step: 0.01, def: 2 / 3, label: 'P(intended move)' },
  { key: 'ga', name: 'gamma', group: 'world', type: 'float', min: 0, max: 0.999, step: 0.001, def: 0.97, label: 'Discount γ' },
  { key: 'rf', name: 'r_free', group: 'world', type: 'float', min: -1000, max: 1000, step: 1, def: 0, label: 'Reward: free cell' },
  { key: 'rp', name: 'r_pond', group: 'world', type: 'float', min: -1000, max: 1000, step: 1, def: -10, label: 'Reward: pond' },
  { key: 'rd', name: 'r_dest', group: 'world', type: 'float', min: -1e6, max: 1e6, step: 1, def: 1000, label: 'Reward: destination' },
  { key: 'pr', name: 'preset', group: 'world', type: 'enum', options: ['four-rooms-pond', 'four-rooms-wall', 'open-room', 'maze', 'custom'], def: 'four-rooms-pond', label: 'Preset', hidden: true },
  { key: 'ms', name: 'maze_seed', group: 'world', type: 'int', min: 0, max: LIMITS.maxSeed, def: 0, label: 'Maze seed', hidden: true },

  // Demonstrations.
  { key: 's', name: 'seed', group: 'demos', type: 'int', min: 0, max: LIMITS.maxSeed, def: 0, label: 'Seed' },
  { key: 'dn', name: 'demo_count', group: 'demos', type: 'int', min: 1, max: 100, def: 4, label: 'Demonstrations' },
  { key: 'dc', name: 'demo_cap', group: 'demos', type: 'int', min: 1, max: 10000, def: 1000, label: 'Steps cap' },
  // Which tied optimal move the expert takes: the first in N, S, E, W order, or one at
  // random (only deterministic or symmetric worlds have ties; p = 2/3 four rooms none).
  { key: 'dt', name: 'demo_ties', group: 'demos', type: 'enum', options: ['first', 'random'], def: 'first', label: 'Expert ties' },
  { key: 'du', name: 'demo_use', group: 'demos', type: 'enum', options: ['generated', 'hand', 'both'], def: 'generated', label: 'Options learn from' },

  // Options (§3.1–3.2).
  { key: 'oc', name: 'c', group: 'options', type: 'float', min: 0.001, max: 1e9, step: 1, def: 50, label: 'Option reward c' },
  { key: 'ok', name: 'consistency', group: 'options', type: 'enum', options: ['tied', 'strict'], def: 'tied', label: 'Consistency' },
  { key: 'ot', name: 'tie_break', group: 'options', type: 'enum', options: ['nearest', 'lowest', 'random'], def: 'nearest', label: 'Tie-break' },
  { key: 'os', name: 'set', group: 'options', type: 'enum', options: ['greedy', 'exact'], def: 'greedy', label: 'Cover' },
  { key: 'ob', name: 'exact_budget', group: 'options', type: 'int', min: 1, max: 100_000_000, def: 200000, label: 'Exact search budget' },
  { key: 'oe', name: 'eps', group: 'options', type: 'float', min: 0.01, max: 1e6, step: 0.1, def: 3, label: 'DBSCAN eps' },
  { key: 'om', name: 'min_points', group: 'options', type: 'int', min: 1, max: 1000, def: 2, label: 'DBSCAN min_points' },
  { key: 'on', name: 'noise', group: 'options', type: 'enum', options: ['singletons', 'drop'], def: 'singletons', label: 'Noise points' },
  { key: 'oK', name: 'k', group: 'options', type: 'int', min: 1, max: 64, def: 4, label: 'Top-k clusters' },

  // Agents (§4.1: ε = 0.1) and the experiment (§4.2: 200 runs × 3000 episodes, window 20).
  { key: 'ts', name: 'sets', group: 'train', type: 'multi', options: SET_NAMES, def: ['A', 'H', 'L', 'A+H', 'A+L'], label: 'Option sets' },
  { key: 'tr', name: 'repetitions', group: 'train', type: 'int', min: 1, max: 10_000, def: 8, label: 'Runs' },
  { key: 'te', name: 'episodes', group: 'train', type: 'int', min: 1, max: 100_000, def: 200, label: 'Episodes' },
  { key: 'ta', name: 'alpha', group: 'train', type: 'float', min: 0.001, max: 1, step: 0.01, def: 0.1, label: 'Learning rate α' },
  { key: 'tx', name: 'epsilon', group: 'train', type: 'float', min: 0, max: 1, step: 0.01, def: 0.1, label: 'Exploration ε' },
  { key: 'tc', name: 'cap', group: 'train', type: 'int', min: 1, max: 1_000_000, def: 10000, label: 'Steps cap / episode' },
  { key: 'tm', name: 'smdp', group: 'train', type: 'bool', def: true, label: 'SMDP update at option end' },
  { key: 'ti', name: 'intra', group: 'train', type: 'bool', def: true, label: 'Intra-option learning' },
  { key: 'tI', name: 'interruption', group: 'train', type: 'bool', def: false, label: 'Interruption' },
  { key: 'tw', name: 'window', group: 'train', type: 'int', min: 1, max: 500, def: 20, label: 'Smoothing window' },

  // The paper view: its six requests as the paper sets them, or changed to this page's
  // dynamics and demonstration, option and agent settings (sizes stay the paper view's).
  { key: 'ps', name: 'paper_switches', group: 'paper', type: 'bool', def: false, label: "Run them with this page's dynamics, demonstration, option and agent settings" },

  // View switches (kept in the link so a colleague sees the same picture).
  { key: 'vh', name: 'show_values', group: 'view', type: 'bool', def: true, label: 'Value heatmap' },
  { key: 'va', name: 'show_arrows', group: 'view', type: 'bool', def: true, label: 'Policy arrows' },
  { key: 'vl', name: 'log_scale', group: 'view', type: 'bool', def: true, label: 'Log scale' },
];

/** Field names the codec uses for the world; no parameter may take them. */
export const WORLD_FIELDS = Object.freeze(['g', 'd', 'h', 'hd']);

export const BY_NAME = Object.freeze(Object.fromEntries(PARAMS.map((p) => [p.name, p])));
export const BY_KEY = Object.freeze(Object.fromEntries(PARAMS.map((p) => [p.key, p])));

/** A fresh object with every parameter at its default. */
export function defaultParams() {
  const out = {};
  for (const p of PARAMS) out[p.name] = Array.isArray(p.def) ? [...p.def] : p.def;
  return out;
}

/**
 * Checks one value against its declaration; returns the normalised value or throws an
 * Error naming the parameter and what is allowed.
 */
export function checkParam(p, v) {
  const allowed = () => {
    switch (p.type) {
      case 'int': return `an integer from ${p.min} to ${p.max}`;
      case 'float': return `a number from ${p.min} to ${p.max}`;
      case 'enum': return `one of ${p.options.join(', ')}`;
      case 'bool': return 'true or false';
      default: return `a list drawn from ${p.options.join(', ')}`;
    }
  };
  const bad = () => new Error(`${p.label} (${p.name}) = ${JSON.stringify(v)} is not allowed: give ${allowed()}`);
  switch (p.type) {
    case 'int':
      if (typeof v !== 'number' || !Number.isSafeInteger(v) || v < p.min || v > p.max) throw bad();
      return v;
    case 'float':
      if (typeof v !== 'number' || !Number.isFinite(v) || v < p.min || v > p.max) throw bad();
      return v;
    case 'enum':
      if (!p.options.includes(v)) throw bad();
      return v;
    case 'bool':
      if (typeof v !== 'boolean') throw bad();
      return v;
    case 'multi': {
      if (!Array.isArray(v) || v.length === 0 || v.some((x) => !p.options.includes(x)) || new Set(v).size !== v.length) throw bad();
      return p.options.filter((x) => v.includes(x)); // canonical order
    }
    default:
      throw new Error(`unknown parameter type ${p.type}`);
  }
}
