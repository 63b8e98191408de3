// Every user-facing parameter, declared once, and the page's table of them merged with the
// core's `schema` stage. The link codec (the core's, link.js), the controls (controls.js) and the
// request builder (requests.js) all read the one table `pageSchema` returns, so a
// parameter cannot exist in one and be forgotten by another. `key` is the short name
// used in the link.
//
// A parameter with a `path` is a key of the core's requests: its range, default, choices
// and help come from the core's schema, and requests.js sends it to every stage whose
// schema describes that path (or, where a stage reads it at its top level, the first of
// `or`; `also`: keys the page fills with the same value on purpose). The page keeps only
// its labels, link keys, groups, slider steps and a few choices of its own: `pageDefault`
// (Runs 8 and Episodes 200 for an interactive first run), `pageMax` (what a link may make
// the page compute on load), `send: false` (a key that builds the world, which the page
// does itself: requests carry the world as a map) and `paperOwn` (what the paper view
// keeps as its own when it runs with this page's settings: its sets, sizes and seed).
//
// The option sets, the comparison card's rows, the presets, the grid's size limits and
// the moves are the core's too (its schema's `sets`, `methods`, `presets`, `grid`,
// `actions`); the page adds only its two sets fixed to the options shown (SHOWN_SETS).
//
// Types: int, float, enum (one of `options`), bool, multi (a subset of `options`).
// The world itself (cells, destination, subgoals H, hand-drawn demonstrations) is not a
// parameter: the link codec encodes it in its own compact fields.

export const VERSION = 1;

/** `o` and everything in it frozen (a Map keeps its contents; no typed arrays in here). */
const frozen = (o) => {
  if (o && typeof o === 'object' && !Object.isFrozen(o)) {
    Object.freeze(o);
    for (const v of Object.values(o)) frozen(v);
  }
  return o;
};

/** Limits the codec enforces before it allocates anything (the grid's sides: the core's). */
export const PAGE_LIMITS = frozen({
  maxFragment: 32768, // characters; a 128×128 grid packs into ~5.5 k
  maxSubgoals: 256,
  maxTestGoals: 64, // the core's MAX_TEST_GOALS
  maxHandDemos: 32,
  maxHandSteps: 4096,
  maxSeed: 2 ** 53 - 1,
});

/**
 * The page's own option sets: L and A∪L fixed to the subgoals the options card shows
 * (learned from this page's demonstrations, hand-drawn ones included), the same in every
 * run; requests.js sends them as custom sets. They sit after the core's sets that do
 * not come from a discovery method, where the page has always listed them (a link names
 * sets in this order).
 */
export const SHOWN_SETS = frozen({
  'L shown': { primitives: false, help: 'L shown: options to exactly the subgoals the options card shows (from this page\'s demonstrations, hand-drawn ones included), the same in every run.' },
  'A+L shown': { primitives: true, help: 'A∪L shown: the primitive moves and the options to the subgoals the options card shows, the same in every run.' },
});

/** The comparison card's rows of its own: H and L, measured through the core's `subgoals` method. */
const OWN_ROWS = [
  { id: 'H', label: 'H: hand-made subgoals' },
  { id: 'L', label: 'L: learned from the demonstrations (§3)' },
];

export const PARAMS = frozen([
  // World dynamics (§4.1: p = 2/3, γ = 0.97, free 0, pond −10, destination 1000).
  { key: 'p', name: 'p_intended', path: 'dynamics.p_intended', group: 'world', type: 'float', step: 0.01, label: 'P(intended move)' },
  { key: 'ga', name: 'gamma', path: 'dynamics.gamma', group: 'world', type: 'float', step: 0.001, label: 'Discount γ' },
  { key: 'rf', name: 'r_free', path: 'dynamics.rewards.free', group: 'world', type: 'float', step: 1, label: 'Reward: free cell' },
  { key: 'rp', name: 'r_pond', path: 'dynamics.rewards.pond', group: 'world', type: 'float', step: 1, label: 'Reward: pond' },
  { key: 'rd', name: 'r_dest', path: 'dynamics.rewards.destination', group: 'world', type: 'float', step: 1, label: 'Reward: destination' },
  // The world the page shows: one of the core's presets (the World card's menu), or edited.
  { key: 'pr', name: 'preset', group: 'world', type: 'enum', def: 'four-rooms-pond', label: 'Preset', hidden: true },
  { key: 'ms', name: 'maze_seed', path: 'maze_seed', send: false, group: 'world', type: 'int', pageMax: PAGE_LIMITS.maxSeed, label: 'Maze seed', hidden: true },

  // Demonstrations.
  { key: 's', name: 'seed', path: 'seed', paperOwn: true, group: 'demos', type: 'int', pageMax: PAGE_LIMITS.maxSeed, label: 'Seed' },
  { key: 'dn', name: 'demo_count', path: 'demos.count', group: 'demos', type: 'int', pageMax: 100, label: 'Demonstrations' },
  { key: 'dc', name: 'demo_cap', path: 'demos.cap', group: 'demos', type: 'int', pageMax: 10000, label: 'Steps cap' },
  // Which tied optimal move the expert takes: the first in N, S, E, W order, or one at
  // random (only deterministic or symmetric worlds have ties; p = 2/3 four rooms none).
  { key: 'dt', name: 'demo_ties', path: 'demos.ties', group: 'demos', type: 'enum', label: 'Expert ties' },
  { key: 'du', name: 'demo_use', group: 'demos', type: 'enum', options: ['generated', 'hand', 'both'], def: 'generated', label: 'Options learn from', help: "Which demonstrations the options card learns from: the expert's generated ones, the ones you drew with the Demo tool, or both. (Training runs always draw their own, except the L shown sets.)" },

  // Options (§3.1–3.2). The agents' option reward and |R| are the learner's c and k, so
  // L, H and R of a run are built exactly as the options card shows them.
  { key: 'oc', name: 'c', more: true, path: 'options.c', also: ['option_reward'], group: 'options', type: 'float', step: 1, label: 'Option reward c' },
  { key: 'ok', name: 'consistency', more: true, path: 'options.consistency', group: 'options', type: 'enum', label: 'Consistency' },
  { key: 'ot', name: 'tie_break', more: true, path: 'options.tie_break', group: 'options', type: 'enum', label: 'Tie-break' },
  { key: 'os', name: 'set', more: true, path: 'options.set', group: 'options', type: 'enum', label: 'Cover' },
  { key: 'ob', name: 'exact_budget', more: true, path: 'options.exact_budget', group: 'options', type: 'int', pageMax: 1_000_000, label: 'Exact search budget' },
  { key: 'oe', name: 'eps', path: 'options.eps', group: 'options', type: 'float', step: 0.1, label: 'DBSCAN eps' },
  { key: 'om', name: 'min_points', path: 'options.min_points', group: 'options', type: 'int', pageMax: 1000, label: 'DBSCAN min_points' },
  { key: 'on', name: 'noise', more: true, path: 'options.noise', group: 'options', type: 'enum', label: 'Noise points' },
  { key: 'oK', name: 'k', path: 'options.k', also: ['random_subgoals'], group: 'options', type: 'int', pageMax: 64, label: 'Top-k clusters' },

  // Agents (§4.1: ε = 0.1) and the experiment (§4.2: 200 runs × 3000 episodes, window 20).
  // The option sets: the core's, with the page's shown sets (pageSchema).
  { key: 'ts', name: 'sets', path: 'sets', paperOwn: true, group: 'train', type: 'multi', label: 'Option sets' },
  { key: 'tr', name: 'repetitions', path: 'repetitions', paperOwn: true, group: 'train', type: 'int', def: 8, pageDefault: true, label: 'Runs' },
  { key: 'te', name: 'episodes', path: 'agent.episodes', paperOwn: true, group: 'train', type: 'int', def: 200, pageDefault: true, label: 'Episodes' },
  { key: 'ta', name: 'alpha', more: true, path: 'agent.alpha', group: 'train', type: 'float', step: 0.01, label: 'Learning rate α' },
  { key: 'tx', name: 'epsilon', more: true, path: 'agent.epsilon', group: 'train', type: 'float', step: 0.01, label: 'Exploration ε' },
  { key: 'tc', name: 'cap', more: true, path: 'agent.cap', group: 'train', type: 'int', label: 'Steps cap / episode' },
  { key: 'tm', name: 'smdp', more: true, path: 'agent.smdp', group: 'train', type: 'bool', label: 'SMDP update at option end' },
  { key: 'ti', name: 'intra', more: true, path: 'agent.intra', group: 'train', type: 'bool', label: 'Intra-option learning' },
  { key: 'tI', name: 'interruption', more: true, path: 'agent.interruption', group: 'train', type: 'bool', label: 'Interruption' },
  { key: 'tw', name: 'window', more: true, path: 'window', paperOwn: true, group: 'train', type: 'int', pageMax: 500, label: 'Smoothing window' },
  // The transfer protocol (issue 29; docs/agents.md): the paper's same task, held-out test
  // goals, or a goal switch. The cells picked with the Test goal tool are the world's (the
  // link's `tg`); `when`: the protocols whose requests carry the key (none: every one).
  { key: 'pt', name: 'protocol', path: 'protocol', when: ['held-out', 'switch'], paperOwn: true, group: 'protocol', type: 'enum', label: 'Protocol', labels: { 'same-task': 'same task', 'held-out': 'held-out', switch: 'goal switch' }, help: 'Same task (the paper\'s): trained and scored on the destination the demonstrations go to. Held-out goals: options built for the destination, every set then trained and scored on each test goal. Goal switch: the destination moves to a new goal at the switch episode; the agents keep their Q and options.' },
  { key: 'gf', name: 'goals_from', group: 'protocol', type: 'enum', options: ['picked', 'drawn'], def: 'picked', label: 'New goals', help: 'picked: the cells marked with the Test goal tool on the grid; drawn: cells drawn with the seed from the open cells that reach the destination.' },
  { key: 'gk', name: 'test_draw', group: 'protocol', type: 'int', def: 8, min: 1, max: 64, label: 'Test goals drawn', help: 'How many test goals the held-out protocol draws with the seed (New goals: drawn).' },
  { key: 'se', name: 'switch_episode', path: 'switch_episode', when: ['switch'], paperOwn: true, group: 'protocol', type: 'int', def: 100, pageDefault: true, label: 'Switch at episode' },
  { key: 'il', name: 'level', path: 'level', paperOwn: true, group: 'protocol', type: 'float', step: 0.01, input: 'number', label: 'CI level', help: "The level of the tables' intervals (percentile bootstrap over the runs); differences are marked significant where Holm's adjusted p of the paired test is below 1 − level." },
  // Live curves (the switch beside Train): every change retrains `live_runs` runs in the
  // background, newest change wins; those runs are the experiment's while it is on.
  { key: 'lv', name: 'live', group: 'train', type: 'bool', def: false, hidden: true, label: 'Live', help: 'On: every change of a parameter, a set or the world retrains the curves in the background with Live runs runs (the newest change wins); the band is a 95 % t-interval of the mean over those runs.' },
  { key: 'lr', name: 'live_runs', more: true, group: 'train', type: 'int', def: 32, min: 2, max: 64, label: 'Live runs', help: 'How many runs Live trains after each change (2 to 64; the Runs field is for Train with Live off).' },

  // Other ways to find options (the comparison card and the sets V, DD, B, E, C, EX); the
  // discover stage reads them at its top level.
  { key: 'mk', name: 'method_k', path: 'discover.k', or: ['k'], group: 'methods', type: 'int', label: 'Methods\' k' },
  { key: 'mi', name: 'method_initiation', path: 'discover.initiation', or: ['initiation'], group: 'methods', type: 'enum', label: 'V\'s initiation set' },
  // The comparison row drawn on the grid: none, or a row's id (pageSchema).
  { key: 'mv', name: 'method_view', group: 'view', type: 'enum', def: 'none', label: 'Method on the grid', hidden: true },

  // The paper view: its six requests as the paper sets them, or changed to this page's
  // dynamics and demonstration, option and agent settings (sizes stay the paper view's).
  { key: 'ps', name: 'paper_switches', group: 'paper', type: 'bool', def: false, label: "Run them with this page's dynamics, demonstration, option and agent settings", help: 'Off: the six experiments exactly as the paper sets them. On: with the dynamics, demonstration, option and agent settings of the cards above (their sizes stay the paper view\'s).' },
  { key: 'pm', name: 'paper_methods', group: 'paper', type: 'bool', def: false, label: 'Add the other methods\' sets', help: 'On: each of the six experiments also trains A with each option-discovery method of the comparison card, beside the paper\'s five sets (its claims are judged on those five as before).' },

  // View switches (kept in the link so a colleague sees the same picture).
  { key: 'vh', name: 'show_values', group: 'view', type: 'bool', def: true, label: 'Value heatmap', help: 'Colours each cell by its optimal value V (value iteration, §4.1): pale = low, dark purple = high.' },
  { key: 'va', name: 'show_arrows', group: 'view', type: 'bool', def: true, label: 'Policy arrows', help: 'Arrows for the expert\'s optimal moves in each cell (all of them where several tie).' },
  { key: 'vl', name: 'log_scale', group: 'view', type: 'bool', def: true, label: 'Log scale', help: 'Steps per episode on a logarithmic axis: early episodes take thousands of steps, late ones tens.' },
]);

/** Field names the codec uses for the world; no parameter may take them. */
export const WORLD_FIELDS = frozen(['g', 'd', 'h', 'hd', 'tg', 'wp']);

/** A set's name as the page writes it (A+L → A∪L). */
export const setLabel = (name) => name.replace(/\+/g, '∪');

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
    default: return `one or more of ${p.options.map(setLabel).join(', ')}`;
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
      // None ticked: the one thing to do, not the list of everything allowed.
      if (Array.isArray(v) && v.length === 0) throw new Error(`${p.label}: tick at least one`);
      if (!Array.isArray(v) || v.some((x) => !p.options.includes(x)) || new Set(v).size !== v.length) throw bad();
      return p.options.filter((x) => v.includes(x)); // canonical order
    }
    default:
      throw new Error(`unknown parameter type ${p.type}`);
  }
}

/**
 * The paths a stage's schema describes: every field, and inside every field whose shape
 * is an object (or may be one), that type's fields, as dotted paths ('agent',
 * 'agent.alpha', 'dynamics.rewards.free', …). Lists are described whole.
 */
function describedPaths(schema, fields, prefix = '', out = new Map()) {
  for (const f of fields) {
    const path = prefix + f.name;
    out.set(path, f);
    const obj = f.shape?.kind === 'object' ? f.shape : f.shape?.kind === 'one_of' ? f.shape.shapes.find((x) => x.kind === 'object') : null;
    if (obj) describedPaths(schema, schema.types?.[obj.type]?.fields ?? [], `${path}.`, out);
  }
  return out;
}

/**
 * The core field a declaration with a `path` takes its range, choices, help and default
 * from: the first stage that describes one of its paths, experiment-slice (what Train
 * sends) first. `stages`: stage name → describedPaths.
 */
function coreFieldOf(schema, stages) {
  const order = ['experiment-slice', ...(schema.stage_order ?? Object.keys(stages)).filter((x) => x !== 'experiment-slice' && stages[x])];
  return (p) => order.map((st) => [p.path, ...(p.or ?? [])].map((x) => stages[st]?.get(x)).find(Boolean)).find(Boolean);
}

/** The range, choices, help and default of a declaration `p`, from its core field `f`. */
function merged(p, f) {
  const q = { ...p, help: p.help ?? f.help }; // the page's own words, where it has them, win
  const sh = f.shape?.kind === 'one_of' ? f.shape.shapes.find((x) => ['int', 'number', 'choice', 'bool'].includes(x.kind)) : f.shape;
  if (sh?.kind === 'int' && p.type === 'int') {
    q.min = Number(sh.min ?? 0);
    q.max = Math.min(Number(sh.max ?? Number.MAX_SAFE_INTEGER), p.pageMax ?? Infinity);
  } else if (sh?.kind === 'number' && p.type === 'float') {
    // An unbounded end is the largest finite double, so every check stays a comparison.
    q.min = sh.min ?? -Number.MAX_VALUE;
    q.minOpen = sh.min != null && !!sh.min_open;
    q.max = sh.max ?? Number.MAX_VALUE;
    q.maxOpen = sh.max != null && !!sh.max_open;
  } else if (sh?.kind === 'choice' && p.type === 'enum') {
    q.options = sh.values.map((x) => x.value);
    q.choiceHelp = Object.fromEntries(sh.values.map((x) => [x.value, x.help]));
  }
  if (!p.pageDefault && f.default != null && typeof f.default !== 'object') q.def = f.default;
  if (p.type === 'multi' && Array.isArray(f.default) && f.default.every((x) => typeof x === 'string')) q.def = f.default;
  return q;
}

/**
 * The page's table: the declarations above merged with the core's `schema` stage (its
 * JSON: {actions, presets, grid, sets, methods, stages: {stage: {fields}}, types}), so
 * the controls check exactly what the core accepts and offer exactly its sets, methods
 * and presets. Throws when the core does not describe something the page needs (the
 * page and its core are from different builds). Pure: a new frozen object each call.
 */
export function pageSchema(schema) {
  const need = (ok, what) => { if (!ok) throw new Error(`the core's schema does not ${what}`); };
  const moves = schema?.actions?.map((a) => a.move);
  const actions = schema?.actions?.map((a) => a.name);
  need(moves?.length === 4 && moves.every((m) => m?.length === 2 && m.every(Number.isInteger)), "list the four actions' moves");
  const { min_side: minSide, max_side: maxSide } = schema.grid ?? {};
  need(Number.isInteger(minSide) && Number.isInteger(maxSide), "give the grid's size limits");
  const stages = {};
  for (const [name, st] of Object.entries(schema.stages ?? {})) stages[name] = describedPaths(schema, st.fields ?? []);
  need(stages['experiment-slice'], 'describe the experiment-slice stage');

  // The sets: the core's in its order, the page's shown sets after those that do not
  // come from a discovery method.
  // (Without sets or presets the page's defaults are not among them: checked below.)
  const core = (schema.sets ?? []).map((s) => ({ name: s.name, help: `${setLabel(s.name)}: ${s.help}`, primitives: s.primitives, subgoals: s.subgoals, method: s.method ?? null }));
  const at = core.findIndex((s) => s.subgoals === 'method');
  const shown = Object.entries(SHOWN_SETS).map(([name, s]) => ({ name, help: s.help, primitives: s.primitives, subgoals: 'shown', method: null }));
  const sets = [...core.slice(0, at < 0 ? core.length : at), ...shown, ...(at < 0 ? [] : core.slice(at))];
  // The comparison card's rows: H and L through the method without a set of its own,
  // then every method that has one (its set's name is the row's id).
  const methods = schema.methods ?? [];
  const own = methods.find((m) => m.set == null);
  const rows = [
    ...(own ? OWN_ROWS.map((r) => ({ ...r, method: own.name, demonstrations: false })) : []),
    ...methods.filter((m) => m.set != null).map((m) => ({ id: m.set, method: m.name, label: `${m.set}: ${m.label}`, demonstrations: !!m.demonstrations })),
  ];
  const methodSets = sets.filter((s) => s.subgoals === 'method' && s.primitives).map((s) => s.name);

  // Each declaration, merged with the first stage that describes one of its paths (the
  // stage Train sends first; maze_seed is the world's).
  const fieldOf = coreFieldOf(schema, stages);
  const missing = [];
  const params = PARAMS.map((p) => {
    let q = { ...p };
    if (p.path) {
      const f = fieldOf(p);
      if (!f) { missing.push(p.path); return null; }
      q = merged(p, f);
    }
    if (p.name === 'preset') q.options = [...(schema.presets ?? []).map((x) => x.name), 'custom'];
    if (p.name === 'sets') q = { ...q, options: sets.map((s) => s.name) };
    if (p.name === 'method_view') q.options = ['none', ...rows.map((r) => r.id)];
    if (p.name === 'paper_methods') q.label = `${p.label} (${methodSets.map(setLabel).join(', ')})`;
    if (p.type === 'multi' && Array.isArray(q.def)) q.def = q.options.filter((x) => q.def.includes(x)); // canonical order
    return q;
  });
  need(!missing.length, `describe ${missing.join(', ')}`);
  for (const p of params) {
    try { checkParam(p, p.def); } catch (e) { throw new Error(`the page's default for ${p.name} is not among the core's: ${e.message}`); }
  }
  const byName = Object.fromEntries(params.map((p) => [p.name, p]));

  // Request names the core's messages use (by path, then by last segment) → page labels.
  const labels = new Map([['subgoals', 'Subgoal H cells'], ['map', 'the grid'], ['destination', 'Goal']]);
  for (const p of params) for (const x of p.path ? [p.path, ...(p.or ?? []), ...(p.also ?? [])] : []) if (!labels.has(x)) labels.set(x, p.label);
  for (const p of params) if (p.path) { const last = p.path.split('.').pop(); if (!labels.has(last)) labels.set(last, p.label); }

  return frozen({
    params,
    byName,
    byKey: Object.fromEntries(params.map((p) => [p.key, p])),
    moves: moves.map((m) => [...m]),
    /** The primitive actions' names (N, S, E, W), in the order of `moves`. */
    actions,
    // The waypoint expert's most cells: the core's, from its demos' `waypoints` list.
    limits: { ...PAGE_LIMITS, minSide, maxSide, maxWaypoints: stages.demos?.get('demos.waypoints')?.shape?.max_len ?? 0 },
    sets,
    setHelp: Object.fromEntries(sets.map((s) => [s.name, s.help])),
    rows,
    methodSets,
    /** Every set a discovery method makes (with A or alone): they need the second module. */
    moreSets: sets.filter((s) => s.subgoals === 'method').map((s) => s.name),
    presets: (schema.presets ?? []).map((x) => ({ name: x.name, help: x.help })),
    /** Stage name → Map of the dotted paths its request may have → the core's field. */
    stages,
    /** A fresh object with every parameter at its default. */
    defaults() {
      const out = {};
      for (const p of params) out[p.name] = Array.isArray(p.def) ? [...p.def] : p.def;
      return out;
    },
    /**
     * A core message in the page's words: the request names it starts with or assigns
     * (`agent.cap: …`, `parameter agent.alpha = 2 is out of range: …`) become the labels
     * of the page's fields. The one place where core wording meets page wording.
     */
    words(message) {
      let m = String(message ?? '');
      m = m.replace(/^([a-z_]+(?:\.[a-z_]+)*(?:\[\d+\])?): /, (all, path) => {
        const label = labels.get(path.replace(/\[\d+\]$/, ''));
        return label ? `${label}: ` : all;
      });
      return m.replace(/(?:parameter )?\b([a-z_]+(?:\.[a-z_]+)*) = /g, (all, path) => {
        const label = labels.get(path);
        return label ? `${label} = ` : all;
      });
    },
  });
}

// The second module's schema travels as a patch of the first module's (pkg/schema-more.json,
// written by scripts/build-wasm.sh, which checks that the patched schema gives the page
// the table the second's own gives): the first screen then downloads only what the second
// adds (its sets, methods, the discover and train stages and the keys that go with them),
// not every description twice, and not the help the page never shows (pageTarget).
const isObject = (x) => x !== null && typeof x === 'object' && !Array.isArray(x);
const named = (list) => Array.isArray(list) && list.every((e) => isObject(e) && typeof e.name === 'string') && new Set(list.map((e) => e.name)).size === list.length;

/**
 * The patch that turns `first` into `full` (undefined when they are equal): objects key
 * by key ({'@obj': {key: patch or {'@del': true}}}), lists of named entries entry by entry
 * in `full`'s order ({'@named': [[name, patch, or null when unchanged]]}), anything else
 * whole ({'@set': value}).
 */
export function schemaDelta(first, full) {
  if (JSON.stringify(first) === JSON.stringify(full)) return undefined;
  if (isObject(first) && isObject(full)) {
    const out = {};
    for (const k of new Set([...Object.keys(first), ...Object.keys(full)])) {
      if (!(k in full)) out[k] = { '@del': true };
      else { const d = schemaDelta(first[k], full[k]); if (d !== undefined) out[k] = d; }
    }
    return { '@obj': out };
  }
  if (named(first) && named(full)) {
    return { '@named': full.map((e) => { const old = first.find((x) => x.name === e.name); return [e.name, old ? schemaDelta(old, e) ?? null : { '@set': e }]; }) };
  }
  return { '@set': full };
}

/**
 * What the first screen needs of the second module's schema `full`, given the first's:
 * `full` without the words the page never shows that only the second module has. Those
 * are the help of every field no declaration above takes its help from (PARAMS' own
 * help wins, and a field no control shows is only read for its path), the choices' help
 * of a new field no declaration reads, and the help of the stages and types the first
 * module lacks; a text the first
 * module's schema has is kept as it is (dropping it would only lengthen the patch).
 * The page's table is the same from either (scripts/build-wasm.sh checks it on the real
 * schemas): every parameter's words, range and default, the sets' and methods' help.
 * A new value; `full` is not changed.
 */
export function pageTarget(first, full) {
  const out = structuredClone(full);
  const stages = {};
  for (const [name, st] of Object.entries(out.stages ?? {})) stages[name] = describedPaths(out, st.fields ?? []);
  const fieldOf = coreFieldOf(out, stages);
  const bound = (ps) => new Set(ps.filter((p) => p.path).map(fieldOf).filter(Boolean));
  const used = bound(PARAMS);
  const helpShown = bound(PARAMS.filter((p) => p.help === undefined));
  const strip = (fields, old) => {
    for (const f of fields ?? []) {
      const o = old?.find((x) => x.name === f.name);
      if (!helpShown.has(f) && f.help !== undefined && o?.help !== f.help) delete f.help;
      if (!used.has(f) && !o) for (const v of f.shape?.values ?? []) delete v.help;
    }
  };
  for (const [name, st] of Object.entries(out.stages ?? {})) {
    strip(st.fields, first.stages?.[name]?.fields);
    if (!first.stages?.[name]) delete st.help;
  }
  for (const [name, t] of Object.entries(out.types ?? {})) {
    strip(t.fields, first.types?.[name]?.fields);
    if (!first.types?.[name]) delete t.help;
  }
  return out;
}

/** `first` with the patch `delta` (schemaDelta) applied: a new value, `first` unchanged. */
export function withDelta(first, delta) {
  if (delta === undefined) return first;
  if ('@set' in delta) return delta['@set'];
  if ('@obj' in delta) {
    const out = { ...(isObject(first) ? first : {}) };
    for (const [k, d] of Object.entries(delta['@obj'])) {
      if (d['@del']) delete out[k]; else out[k] = withDelta(out[k], d);
    }
    return out;
  }
  if ('@named' in delta) {
    const list = Array.isArray(first) ? first : [];
    return delta['@named'].map(([name, d]) => {
      const old = list.find((x) => x.name === name);
      if (d === null && old === undefined) throw new Error(`the schema patch keeps ${name}, which the core does not describe`);
      return d === null ? old : withDelta(old, d);
    });
  }
  throw new Error('not a schema patch');
}
