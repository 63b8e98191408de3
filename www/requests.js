// Builds the core's JSON requests from the page state (pure: node:test runs it too).
// Every request names its world by an explicit ASCII `map` and explicit `subgoals`, so
// a link reproduces the same numbers whatever the presets become.

import { MOVES } from './schema.js'; // the moves N, S, E, W as (Δrow, Δcol): the core's

const CH = ['.', '#', '~'];

/** The grid as ASCII rows (`#` wall, `~` pond, `.` free, `G` destination). */
export function asciiRows(state) {
  const rows = [];
  for (let r = 0; r < state.height; r++) {
    let row = '';
    for (let c = 0; c < state.width; c++) {
      row += r === state.destination[0] && c === state.destination[1] ? 'G' : CH[state.cells[r * state.width + c]];
    }
    rows.push(row);
  }
  return rows;
}

/** Row-major numbering of the non-wall cells: the core's state ids. */
export function stateMaps(state) {
  const n = state.width * state.height;
  const stateOfCell = new Int32Array(n).fill(-1);
  const cellOfState = [];
  for (let i = 0; i < n; i++) {
    if (state.cells[i] !== 1) {
      stateOfCell[i] = cellOfState.length;
      cellOfState.push(i);
    }
  }
  return { stateOfCell, cellOfState: Int32Array.from(cellOfState) };
}

export function worldRequest(state) {
  const p = state.params;
  return {
    map: asciiRows(state),
    dynamics: { p_intended: p.p_intended, gamma: p.gamma, rewards: { free: p.r_free, pond: p.r_pond, destination: p.r_dest } },
    subgoals: state.subgoals.map(([r, c]) => [r, c]),
    seed: p.seed,
  };
}

export function demosParams(state) {
  return { count: state.params.demo_count, cap: state.params.demo_cap, ties: state.params.demo_ties };
}

export function optionsParams(state) {
  const p = state.params;
  return {
    c: p.c, consistency: p.consistency, tie_break: p.tie_break, set: p.set, exact_budget: p.exact_budget,
    eps: p.eps, min_points: p.min_points, noise: p.noise, k: p.k,
  };
}

export function agentParams(state) {
  const p = state.params;
  return { alpha: p.alpha, epsilon: p.epsilon, cap: p.cap, episodes: p.episodes, smdp: p.smdp, intra: p.intra, interruption: p.interruption };
}

/**
 * The keys an experiment shares with the options stage: the option reward c of the
 * agents' options and |R| are the same c and k the learner uses, so L, H and R of a
 * run are built exactly as the options card shows them.
 */
function experimentOptions(state) {
  return { option_reward: state.params.c, random_subgoals: state.params.k, demos: demosParams(state), options: optionsParams(state), discover: discoverParams(state) };
}

/** The discovery methods' parameters (the sets V, DD, B, E, C and the comparison card). */
export function discoverParams(state) {
  return { k: state.params.method_k, initiation: state.params.method_initiation };
}

/**
 * The comparison card's rows: the page's id (its set names are the id and A+id), the
 * core's `discover` method, and the row's label. H and L are measured through the
 * `subgoals` method (H's cells, and the subgoals the options card shows).
 */
export const COMPARE_METHODS = Object.freeze([
  { id: 'H', method: 'subgoals', label: 'H: hand-made subgoals' },
  { id: 'L', method: 'subgoals', label: 'L: learned from the demonstrations (§3)' },
  { id: 'V', method: 'visits', label: 'V: visit frequency (Stolle & Precup 2002)' },
  { id: 'DD', method: 'diverse-density', label: 'DD: diverse density (McGovern & Barto 2001)' },
  { id: 'B', method: 'betweenness', label: 'B: betweenness (Şimşek & Barto 2009)' },
  { id: 'E', method: 'eigenoptions', label: 'E: eigenoptions (Machado et al. 2017)' },
  { id: 'C', method: 'covering', label: 'C: covering options (Jinnai et al. 2019)' },
]);

/**
 * The comparison card's `discover` requests, [id, request] per row that can run: H
 * when the world has subgoals H, L when `shown` (the options card's subgoals, [row,
 * col]) has some. V and DD read the demonstrations the options card learns from (the
 * generated ones, `generated`, and the hand-drawn ones, as `demo_use` says), so the
 * methods that read demonstrations are compared on the same ones as L.
 */
export function compareRequests(state, shown, generated) {
  const base = { ...worldRequest(state), option_reward: state.params.c, quality: true };
  const out = [];
  for (const m of COMPARE_METHODS) {
    if (m.id === 'H') {
      if (state.subgoals.length) out.push([m.id, { ...base, method: m.method }]);
    } else if (m.id === 'L') {
      if (shown?.length) out.push([m.id, { ...base, subgoals: shown.map(([r, c]) => [r, c]), method: m.method }]);
    } else {
      const req = { ...base, method: m.method, k: state.params.method_k };
      if (m.id === 'V') req.initiation = state.params.method_initiation;
      if (m.id === 'V' || m.id === 'DD') {
        const { demos, demonstrations } = optionsRequest(state, generated);
        if (demos) req.demos = demos;
        else req.demonstrations = demonstrations;
      }
      out.push([m.id, req]);
    }
  }
  return out;
}

/** Hand-drawn demonstrations in the core's form ({states, actions, final_state}). */
export function handDemonstrations(state, maps = stateMaps(state)) {
  const w = state.width;
  return state.handDemos.map((d) => {
    let [r, c] = d.start;
    const states = [];
    for (const a of d.actions) {
      states.push(maps.stateOfCell[r * w + c]);
      r += MOVES[a][0];
      c += MOVES[a][1];
    }
    return { states, actions: [...d.actions], final_state: maps.stateOfCell[r * w + c] };
  });
}

export function demosRequest(state) {
  return { ...worldRequest(state), demos: demosParams(state) };
}

/** learn-options: from generated demonstrations, hand-drawn ones, or both. */
export function optionsRequest(state, generated) {
  const req = { ...worldRequest(state), options: optionsParams(state) };
  const use = state.params.demo_use;
  const hand = handDemonstrations(state);
  if (use === 'generated' || (use === 'both' && !hand.length) ) req.demos = demosParams(state);
  else if (use === 'hand') req.demonstrations = hand;
  else req.demonstrations = [...(generated ?? []).map(({ states, actions, final_state }) => ({ states, actions, final_state })), ...hand];
  return req;
}

/** The page's sets fixed to the options shown, and whether each has the primitives. */
export const SHOWN_SETS = Object.freeze({ 'L shown': false, 'A+L shown': true });

/**
 * Why a set cannot run in this world, in the page's words, by set name (absent: it can).
 * `shownCount`: how many subgoals the options card shows (the "shown" sets use them), or
 * null while none are learned.
 */
export function setReasons(state, shownCount) {
  const out = {};
  if (!state.subgoals.length) {
    for (const s of ['H', 'A+H']) out[s] = 'H needs subgoals: mark some with the Subgoal H tool';
  }
  if (shownCount === null) {
    for (const s of Object.keys(SHOWN_SETS)) out[s] = 'needs the options card to show learned subgoals first';
  } else if (shownCount === 0) {
    out['L shown'] = 'the options card chose no subgoals, so this set would be empty';
  }
  return out;
}

/** The ticked sets that can run (setReasons), in the page's order. */
export function runnableSets(state, shownCount) {
  const why = setReasons(state, shownCount);
  return state.params.sets.filter((s) => !(s in why));
}

/**
 * The option sets of a request: the ticked sets that can run. "L shown" and "A+L shown"
 * become custom sets of `shown`, the [row, col] subgoals the options card shows, in its
 * order, the same in every run; L and A+L stay the core's, each run learning its own
 * (the paper's way). Throws when no ticked set can run. `lenient` (for keys): the shown
 * sets are kept as names, whatever `shown` is.
 */
export function requestSets(state, sets, shown, { lenient = false } = {}) {
  const why = lenient ? setReasons(state, Infinity) : setReasons(state, shown ? shown.length : null);
  const ok = sets.filter((s) => !(s in why));
  if (!ok.length) {
    const first = sets.find((s) => s in why);
    throw new Error(first ? `${first.replace(/\+/g, '∪')} cannot run: ${why[first]}` : 'tick at least one option set');
  }
  if (lenient) return ok;
  return ok.map((s) => (s in SHOWN_SETS ? { name: s, primitives: SHOWN_SETS[s], subgoals: shown.map(([r, c]) => [r, c]) } : s));
}

/** `shown`: the subgoals the options card shows ([row, col]), for the "shown" sets. */
export function experimentRequest(state, shown, opts) {
  return {
    ...worldRequest(state),
    sets: requestSets(state, state.params.sets, shown, opts),
    repetitions: state.params.repetitions,
    window: state.params.window,
    agent: agentParams(state),
    ...experimentOptions(state),
  };
}

export function trainRequest(state, set, shown, opts) {
  return { ...worldRequest(state), set: requestSets(state, [set], shown, opts)[0], agent: agentParams(state), ...experimentOptions(state) };
}

/** The sets the paper view adds with its "other methods" switch: A with each method. */
export const PAPER_METHOD_SETS = Object.freeze(['A+V', 'A+DD', 'A+B', 'A+E', 'A+C']);

/**
 * The paper view's `change` (a merge patch for each of the six requests), or null when
 * it runs them as the paper sets them. With this page's settings: dynamics,
 * demonstrations, options, c and |R| = k, the discovery methods' parameters and the
 * agent's switches; episodes and runs stay the paper view's size. With the other
 * methods: `paperSets` (the paper's sets, as the core's setups list them) and A with
 * each method.
 */
export function paperChange(state, paperSets = []) {
  const change = {};
  if (state.params.paper_switches) {
    const agent = agentParams(state);
    delete agent.episodes;
    const { dynamics } = worldRequest(state);
    Object.assign(change, { dynamics, agent, ...experimentOptions(state) });
  }
  if (state.params.paper_methods) change.sets = [...paperSets.filter((x) => !PAPER_METHOD_SETS.includes(x)), ...PAPER_METHOD_SETS];
  return Object.keys(change).length ? change : null;
}
