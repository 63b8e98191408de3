// Every user-facing parameter, declared once. The URL codec (codec.js) and the controls
// (playground.js builds them from this list) both read it, so a parameter cannot exist in
// one and be forgotten by the other. `key` is the short name used in the link.
//
// A parameter with a `path` is a key of the core's requests: its range, default, choices
// and help come from the core's `schema` stage (applyCoreSchema, called before anything
// reads them), so the page checks exactly what the core accepts. The page keeps only its
// labels, link keys, groups, slider steps and three deliberate choices of its own:
// `pageDefault` (Runs 8 and Episodes 200 for an interactive first run; the paper view
// runs the core's sizes) and `pageMax` (what a link may make the page compute on load:
// seeds that JavaScript numbers hold exactly, at most 100 demonstrations, …).
//
// Types: int, float, enum (one of `options`), bool, multi (a subset of `options`).
// The world itself (cells, destination, subgoals H, hand-drawn demonstrations) is not a
// parameter: codec.js encodes it in its own compact fields.

export const VERSION = 1;

/**
 * The moves N, S, E, W as (Δrow, Δcol), in the order the core numbers actions: filled
 * from the core's schema (`actions`) by applyCoreSchema, so the page holds no copy.
 */
export const MOVES = [];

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
export const SET_NAMES = ['A', 'H', 'L', 'R', 'A+H', 'A+L', 'A+R', 'L shown', 'A+L shown',
  'V', 'A+V', 'DD', 'A+DD', 'B', 'A+B', 'E', 'A+E', 'C', 'A+C'];

/**
 * What each option set is, in one plain sentence each (§4.2 of the paper compares A, H,
 * L, A∪H and A∪L; R is this playground's baseline).
 */
export const SET_HELP = Object.freeze({
  A: 'A: the four primitive moves only (N, S, E, W); plain Q-learning, the baseline.',
  H: 'H: options to hand-made subgoals (the Subgoal H cells; the hallways in four rooms), without primitive moves (§4.2).',
  L: 'L: options to the subgoals learned from demonstrations (§3); each run draws its own demonstrations and learns its own L, without primitive moves.',
  R: 'R: options to as many random cells as L has (k), a control for "any subgoals at all", without primitive moves.',
  'A+H': 'A∪H: the primitive moves and the options to the hand-made subgoals H (§4.2).',
  'A+L': 'A∪L: the primitive moves and the options to the learned subgoals L (§4.2).',
  'A+R': 'A∪R: the primitive moves and the options to random subgoals.',
  'L shown': 'L shown: options to exactly the subgoals the options card shows (from this page\'s demonstrations, hand-drawn ones included), the same in every run.',
  'A+L shown': 'A∪L shown: the primitive moves and the options to the subgoals the options card shows, the same in every run.',
  V: 'V: options to the k cells the run\'s demonstrations visit most (Stolle & Precup 2002), without primitive moves.',
  'A+V': 'A∪V: the primitive moves and V.',
  DD: 'DD: options to the peaks of diverse density of the run\'s demonstrations (McGovern & Barto 2001), without primitive moves.',
  'A+DD': 'A∪DD: the primitive moves and DD.',
  B: 'B: options to the k local maxima of betweenness on the transition graph (Şimşek & Barto 2009), without primitive moves.',
  'A+B': 'A∪B: the primitive moves and B.',
  E: 'E: eigenoptions, climbing the k smallest Laplacian eigenvectors both ways (Machado et al. 2017), without primitive moves.',
  'A+E': 'A∪E: the primitive moves and E.',
  C: 'C: covering options between the Fiedler vector\'s extremes, k rounds (Jinnai et al. 2019), without primitive moves.',
  'A+C': 'A∪C: the primitive moves and C.',
});

export const PARAMS = [
  // World dynamics (§4.1: p = 2/3, γ = 0.97, free 0, pond −10, destination 1000).
  { key: 'p', name: 'p_intended', path: 'dynamics.p_intended', group: 'world', type: 'float', step: 0.01, label: 'P(intended move)' },
  { key: 'ga', name: 'gamma', path: 'dynamics.gamma', group: 'world', type: 'float', step: 0.001, label: 'Discount γ' },
  { key: 'rf', name: 'r_free', path: 'dynamics.rewards.free', group: 'world', type: 'float', step: 1, label: 'Reward: free cell' },
  { key: 'rp', name: 'r_pond', path: 'dynamics.rewards.pond', group: 'world', type: 'float', step: 1, label: 'Reward: pond' },
  { key: 'rd', name: 'r_dest', path: 'dynamics.rewards.destination', group: 'world', type: 'float', step: 1, label: 'Reward: destination' },
  { key: 'pr', name: 'preset', group: 'world', type: 'enum', options: ['four-rooms-pond', 'four-rooms-wall', 'open-room', 'maze', 'custom'], def: 'four-rooms-pond', label: 'Preset', hidden: true },
  { key: 'ms', name: 'maze_seed', path: 'maze_seed', group: 'world', type: 'int', pageMax: LIMITS.maxSeed, label: 'Maze seed', hidden: true },

  // Demonstrations.
  { key: 's', name: 'seed', path: 'seed', group: 'demos', type: 'int', pageMax: LIMITS.maxSeed, label: 'Seed', help: 'Every random choice (demonstration starts, the agents\' exploration, R\'s subgoals) flows from this one number: the same seed gives the same numbers on every machine.' },
  { key: 'dn', name: 'demo_count', path: 'demos.count', group: 'demos', type: 'int', pageMax: 100, label: 'Demonstrations' },
  { key: 'dc', name: 'demo_cap', path: 'demos.cap', group: 'demos', type: 'int', pageMax: 10000, label: 'Steps cap' },
  // Which tied optimal move the expert takes: the first in N, S, E, W order, or one at
  // random (only deterministic or symmetric worlds have ties; p = 2/3 four rooms none).
  { key: 'dt', name: 'demo_ties', path: 'demos.ties', group: 'demos', type: 'enum', label: 'Expert ties' },
  { key: 'du', name: 'demo_use', group: 'demos', type: 'enum', options: ['generated', 'hand', 'both'], def: 'generated', label: 'Options learn from', help: "Which demonstrations the options card learns from: the expert's generated ones, the ones you drew with the Demo tool, or both. (Training runs always draw their own, except the L shown sets.)" },

  // Options (§3.1–3.2).
  { key: 'oc', name: 'c', more: true, path: 'options.c', group: 'options', type: 'float', step: 1, label: 'Option reward c' },
  { key: 'ok', name: 'consistency', more: true, path: 'options.consistency', group: 'options', type: 'enum', label: 'Consistency' },
  { key: 'ot', name: 'tie_break', more: true, path: 'options.tie_break', group: 'options', type: 'enum', label: 'Tie-break' },
  { key: 'os', name: 'set', more: true, path: 'options.set', group: 'options', type: 'enum', label: 'Cover' },
  { key: 'ob', name: 'exact_budget', more: true, path: 'options.exact_budget', group: 'options', type: 'int', pageMax: 1_000_000, label: 'Exact search budget' },
  { key: 'oe', name: 'eps', path: 'options.eps', group: 'options', type: 'float', step: 0.1, label: 'DBSCAN eps' },
  { key: 'om', name: 'min_points', path: 'options.min_points', group: 'options', type: 'int', pageMax: 1000, label: 'DBSCAN min_points' },
  { key: 'on', name: 'noise', more: true, path: 'options.noise', group: 'options', type: 'enum', label: 'Noise points' },
  { key: 'oK', name: 'k', path: 'options.k', group: 'options', type: 'int', pageMax: 64, label: 'Top-k clusters' },

  // Agents (§4.1: ε = 0.1) and the experiment (§4.2: 200 runs × 3000 episodes, window 20).
  { key: 'ts', name: 'sets', path: 'sets', group: 'train', type: 'multi', options: SET_NAMES, def: ['A', 'H', 'L', 'A+H', 'A+L'], label: 'Option sets' },
  { key: 'tr', name: 'repetitions', path: 'repetitions', group: 'train', type: 'int', def: 8, pageDefault: true, label: 'Runs' },
  { key: 'te', name: 'episodes', path: 'agent.episodes', group: 'train', type: 'int', def: 200, pageDefault: true, label: 'Episodes' },
  { key: 'ta', name: 'alpha', more: true, path: 'agent.alpha', group: 'train', type: 'float', step: 0.01, label: 'Learning rate α' },
  { key: 'tx', name: 'epsilon', more: true, path: 'agent.epsilon', group: 'train', type: 'float', step: 0.01, label: 'Exploration ε' },
  { key: 'tc', name: 'cap', more: true, path: 'agent.cap', group: 'train', type: 'int', label: 'Steps cap / episode' },
  { key: 'tm', name: 'smdp', more: true, path: 'agent.smdp', group: 'train', type: 'bool', label: 'SMDP update at option end' },
  { key: 'ti', name: 'intra', more: true, path: 'agent.intra', group: 'train', type: 'bool', label: 'Intra-option learning' },
  { key: 'tI', name: 'interruption', more: true, path: 'agent.interruption', group: 'train', type: 'bool', label: 'Interruption' },
  { key: 'tw', name: 'window', more: true, path: 'window', group: 'train', type: 'int', pageMax: 500, label: 'Smoothing window' },

  // Other ways to find options (the comparison card and the sets V, DD, B, E, C).
  { key: 'mk', name: 'method_k', path: 'discover.k', group: 'methods', type: 'int', label: 'Methods\' k' },
  { key: 'mi', name: 'method_initiation', path: 'discover.initiation', group: 'methods', type: 'enum', label: 'V\'s initiation set' },
  { key: 'mv', name: 'method_view', group: 'view', type: 'enum', options: ['none', 'H', 'L', 'V', 'DD', 'B', 'E', 'C'], def: 'none', label: 'Method on the grid', hidden: true },

  // The paper view: its six requests as the paper sets them, or changed to this page's
  // dynamics and demonstration, option and agent settings (sizes stay the paper view's).
  { key: 'ps', name: 'paper_switches', group: 'paper', type: 'bool', def: false, label: "Run them with this page's dynamics, demonstration, option and agent settings", help: 'Off: the six experiments exactly as the paper sets them. On: with the dynamics, demonstration, option and agent settings of the cards above (their sizes stay the paper view\'s).' },

  { key: 'pm', name: 'paper_methods', group: 'paper', type: 'bool', def: false, label: 'Add the other methods\' sets (A∪V, A∪DD, A∪B, A∪E, A∪C)', help: 'On: each of the six experiments also trains A with each option-discovery method of the comparison card, beside the paper\'s five sets (its claims are judged on those five as before).' },

  // View switches (kept in the link so a colleague sees the same picture).
  { key: 'vh', name: 'show_values', group: 'view', type: 'bool', def: true, label: 'Value heatmap', help: 'Colours each cell by its optimal value V (value iteration, §4.1): pale = low, dark purple = high.' },
  { key: 'va', name: 'show_arrows', group: 'view', type: 'bool', def: true, label: 'Policy arrows', help: 'Arrows for the expert\'s optimal moves in each cell (all of them where several tie).' },
  { key: 'vl', name: 'log_scale', group: 'view', type: 'bool', def: true, label: 'Log scale', help: 'Steps per episode on a logarithmic axis: early episodes take thousands of steps, late ones tens.' },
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

/** What a parameter allows, in the page's words. */
export function allowedText(p) {
  const num = (x) => (Math.abs(x) >= 1e6 ? x.toExponential(0).replace('e+', 'e') : String(Number(x.toPrecision(6))));
  switch (p.type) {
    case 'int': return `a whole number from ${num(p.min)} to ${num(p.max)}`;
    case 'float': {
      const [a, b] = [num(p.min), num(p.max)];
      if (p.max === Number.MAX_VALUE) return p.min === -Number.MAX_VALUE ? 'a finite number' : `a number ${p.minOpen ? 'above' : 'of at least'} ${a}`;
      if (p.minOpen && p.maxOpen) return `a number between ${a} and ${b}, both excluded`;
      if (p.minOpen) return `a number above ${a}, up to ${b}`;
      if (p.maxOpen) return `a number from ${a} to just below ${b}`;
      return `a number from ${a} to ${b}`;
    }
    case 'enum': return `one of ${p.options.join(', ')}`;
    case 'bool': return 'on or off';
    default: return `one or more of ${p.options.map((o) => o.replace(/\+/g, '∪')).join(', ')}`;
  }
}

/**
 * Checks one value against its declaration; returns the normalised value or throws an
 * Error that says, in the page's words, which field and what it allows.
 */
export function checkParam(p, v) {
  const whole = typeof v === 'number' && Number.isNaN(v) ? 'nothing' : Array.isArray(v) ? (v.length ? v.join(', ') : 'none') : JSON.stringify(v);
  const typed = whole.length > 60 ? `${whole.slice(0, 57)}…` : whole; // a message stays a line
  const bad = () => new Error(`${p.label} must be ${allowedText(p)}${p.type === 'multi' && Array.isArray(v) && !v.length ? '' : ` (it is ${typed})`}`);
  switch (p.type) {
    case 'int':
      if (typeof v !== 'number' || !Number.isSafeInteger(v) || v < p.min || v > p.max) throw bad();
      return v;
    case 'float':
      if (typeof v !== 'number' || !Number.isFinite(v) || v < p.min || v > p.max || (p.minOpen && v === p.min) || (p.maxOpen && v === p.max)) throw bad();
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

/** Request names the core's messages use, by path and by last segment, → page labels. */
const LABEL_OF = (() => {
  const out = new Map([['option_reward', 'Option reward c'], ['random_subgoals', 'Top-k clusters (|R|)'], ['subgoals', 'Subgoal H cells'], ['map', 'the grid'], ['destination', 'Goal']]);
  for (const p of PARAMS) {
    if (!p.path) continue;
    out.set(p.path, p.label);
    const last = p.path.split('.').pop();
    if (!out.has(last)) out.set(last, p.label);
  }
  return out;
})();

/**
 * A core message in the page's words: the request names it starts with or assigns
 * (`agent.cap: …`, `parameter agent.alpha = 2 is out of range: …`) become the labels of
 * the page's fields. The one place where core wording meets page wording.
 */
export function pageWords(message) {
  let m = String(message ?? '');
  m = m.replace(/^([a-z_]+(?:\.[a-z_]+)*(?:\[\d+\])?): /, (all, path) => {
    const label = LABEL_OF.get(path.replace(/\[\d+\]$/, ''));
    return label ? `${label}: ` : all;
  });
  m = m.replace(/(?:parameter )?\b([a-z_]+(?:\.[a-z_]+)*) = /g, (all, path) => {
    const label = LABEL_OF.get(path);
    return label ? `${label} = ` : all;
  });
  return m;
}

/**
 * Takes ranges, defaults, choices and help from the core's `schema` stage (its JSON:
 * {types: {Name: {fields: [{name, help, default, shape}]}}, stages: {stage: {fields}}}),
 * so the page's controls check exactly what the core accepts. The page keeps its own
 * labels, link keys, groups and the two defaults it overrides on purpose (Runs 8,
 * Episodes 200). Returns the names of the parameters the schema described.
 */
export function applyCoreSchema(schema) {
  const described = [];
  if (applied) return PARAMS.filter((p) => p.path).map((p) => p.name);
  const moves = schema?.actions?.map((a) => a.move);
  if (moves?.length !== 4 || !moves.every((m) => m?.length === 2 && m.every(Number.isInteger))) {
    throw new Error("the core's schema does not list the four actions' moves");
  }
  MOVES.splice(0, MOVES.length, ...moves);
  // The stage the page's Train sends: it reads every key the page has a control for.
  const stage = schema?.stages?.['experiment-slice'];
  if (!stage) throw new Error("the core's schema does not describe the experiment-slice stage");
  const typeFields = (name) => schema.types?.[name]?.fields ?? [];
  const find = (fields, path) => {
    const [head, ...rest] = path;
    const f = fields.find((x) => x.name === head);
    if (!f || !rest.length) return f;
    const obj = f.shape?.kind === 'object' ? f.shape : f.shape?.kind === 'one_of' ? f.shape.shapes.find((x) => x.kind === 'object') : null;
    return obj ? find(typeFields(obj.type), rest) : null;
  };
  const worldFields = schema.stages?.demos?.fields ?? [];
  for (const p of PARAMS) {
    if (!p.path) continue;
    const f = find(stage.fields, p.path.split('.')) ?? find(worldFields, p.path.split('.'));
    if (!f) continue;
    described.push(p.name);
    p.help ??= f.help; // the page's own words, where it has them, win
    const sh = f.shape?.kind === 'one_of' ? f.shape.shapes.find((x) => ['int', 'number', 'choice', 'bool'].includes(x.kind)) : f.shape;
    if (!sh) continue;
    if (sh.kind === 'int' && p.type === 'int') {
      p.min = Number(sh.min ?? 0);
      p.max = Math.min(Number(sh.max ?? Number.MAX_SAFE_INTEGER), p.pageMax ?? Infinity);
    } else if (sh.kind === 'number' && p.type === 'float') {
      // An unbounded end is the largest finite double, so every check stays a comparison.
      p.min = sh.min ?? -Number.MAX_VALUE;
      p.minOpen = sh.min != null && !!sh.min_open;
      p.max = sh.max ?? Number.MAX_VALUE;
      p.maxOpen = sh.max != null && !!sh.max_open;
    } else if (sh.kind === 'choice' && p.type === 'enum') {
      p.options = sh.values.map((x) => x.value);
      p.choiceHelp = Object.fromEntries(sh.values.map((x) => [x.value, x.help]));
    }
    if (!p.pageDefault && f.default != null && typeof f.default !== 'object') p.def = f.default;
  }
  const missing = PARAMS.filter((p) => p.path && !described.includes(p.name)).map((p) => p.path);
  if (missing.length) throw new Error(`the core's schema does not describe ${missing.join(', ')}`);
  applied = true;
  return described;
}
let applied = false;
