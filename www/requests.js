// Builds the core's JSON requests from the page state (pure: node:test runs it too).
// One builder, `buildRequest`: a stage's request holds every page parameter whose path
// the core's schema describes for that stage, at the parameter's value, and the keys the
// page derives from its world and cards (`extra`: the map, H, the sets, the method, given
// demonstrations), each of which the stage must describe. Every request names its world
// by an explicit ASCII `map` and explicit `subgoals`, so a link reproduces the same
// numbers whatever the presets become. tests/js/requests.test.mjs checks, stage by stage,
// that every parameter the schema describes is sent with its value and nothing else is.

import { SHOWN_SETS, setLabel } from './schema.js';
import { MORE_STAGES } from './pool.js';

/** The characters of free, wall and pond cells, and of the destination. */
const CODES = Object.freeze(['.'.charCodeAt(0), '#'.charCodeAt(0), '~'.charCodeAt(0)]);
const DEST_CODE = 'G'.charCodeAt(0);
/** The keys only the transfer protocols held-out and switch read (the second module's). */
const TRANSFER_KEYS = Object.freeze(['test_goals', 'switch_goal', 'switch_episode']);

/** The cells a demonstration visits, start included. */
export function demoCells(table, demo) {
  const out = [demo.start];
  let [r, c] = demo.start;
  for (const a of demo.actions) {
    r += table.moves[a][0];
    c += table.moves[a][1];
    out.push([r, c]);
  }
  return out;
}

/**
 * The grid as ASCII rows (`#` wall, `~` pond, `.` free, `G` destination). Each row is made
 * from its character codes at once (every key and request on a 128×128 world makes them).
 */
export function asciiRows(state) {
  const { width: w, height: h, cells, destination: [dr, dc] } = state;
  const row = new Uint16Array(w);
  const rows = [];
  for (let r = 0; r < h; r++) {
    for (let c = 0; c < w; c++) row[c] = CODES[cells[r * w + c]];
    if (r === dr && dc >= 0 && dc < w) row[dc] = DEST_CODE;
    rows.push(String.fromCharCode.apply(null, row));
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

/**
 * A request's `dynamics` as the five arguments of the core World's setDynamics (p, γ, the
 * rewards of a free cell, a pond and the destination), in the one place that knows them.
 */
export const dynamicsArgs = (d) => [d.p_intended, d.gamma, d.rewards.free, d.rewards.pond, d.rewards.destination];

/** Sets `value` at the dotted `path` of `obj`, making the objects on the way. */
function put(obj, path, value) {
  const keys = path.split('.');
  let o = obj;
  for (const k of keys.slice(0, -1)) o = o[k] ??= {};
  o[keys[keys.length - 1]] = Array.isArray(value) ? [...value] : value;
}

/**
 * The request of `stage` for `state`, from the page's table (schema.js pageSchema): each
 * parameter of `params` with a path is sent at its `path`, or at the first of its `or`
 * that the stage describes instead (so once), and at each of its `also` the stage
 * describes. `extra` keys come first and win over parameters of the same name; `drop`
 * names top-level keys left out (`demos`, where demonstrations are given: the core
 * takes one or the other). A parameter with `when` is sent only under those protocols.
 */
export function buildRequest(table, stage, state, { extra = {}, drop = [], params = table.params } = {}) {
  const described = table.stages[stage];
  if (!described) throw new Error(`the core has no ${stage} stage`);
  const req = {};
  for (const [k, v] of Object.entries(extra)) {
    if (!described.has(k)) throw new Error(`the core's ${stage} stage has no key ${k}`);
    req[k] = v;
  }
  for (const p of params) {
    if (!p.path || p.send === false || (p.when && !p.when.includes(state.params.protocol))) continue;
    const at = [p.path, ...(p.or ?? [])].find((x) => described.has(x));
    for (const path of [at, ...(p.also ?? [])]) {
      const top = path?.split('.')[0];
      if (path && described.has(path) && !drop.includes(top) && !(top in extra)) put(req, path, state.params[p.name]);
    }
  }
  return req;
}

/**
 * The requests the page sends, bound to its table. `mapOf(state)` gives each request's
 * `map`: the ASCII rows (asciiRows), or for the store's keys a short name of them
 * (`withMap`), so a key on a 128×128 world does not build and hash 16 384 characters.
 */
export function makeRequests(table, { mapOf = asciiRows } = {}) {
  const build = (stage, state, o) => buildRequest(table, stage, state, o);
  const world = (s) => ({ map: mapOf(s), subgoals: s.subgoals.map(([r, c]) => [r, c]) });
  /**
   * The waypoint expert's cells (the Waypoint tool's, in order) into a request's `demos`,
   * where it has one (none where demonstrations are given, or not read): without
   * waypoints the request is the plain expert's, as before.
   */
  const withWaypoints = (s, req) => {
    if (s.waypoints?.length && req.demos) req.demos.waypoints = s.waypoints.map(([r, c]) => [r, c]);
    return req;
  };
  /**
   * The transfer protocol's goals as request keys: held-out's `test_goals` (the picked
   * cells, or k drawn with the seed), the switch's `switch_goal` (the first picked cell,
   * or one drawn); none under same-task or while none is picked.
   */
  function transferKeys(s) {
    const { protocol, goals_from: from, test_draw: k } = s.params;
    const cells = (s.testGoals ?? []).map(([r, c]) => [r, c]);
    if (protocol === 'held-out') return from === 'drawn' ? { test_goals: { draw: k } } : cells.length ? { test_goals: cells } : {};
    if (protocol === 'switch') return from === 'drawn' ? { switch_goal: { draw: 1 } } : cells.length ? { switch_goal: cells[0] } : {};
    return {};
  }

  /** Hand-drawn demonstrations in the core's form ({states, actions, final_state}). */
  function handDemonstrations(s, maps = null) {
    if (!s.handDemos.length) return [];
    maps ??= stateMaps(s);
    const w = s.width;
    return s.handDemos.map((d) => {
      let [r, c] = d.start;
      const states = [];
      for (const a of d.actions) {
        states.push(maps.stateOfCell[r * w + c]);
        r += table.moves[a][0];
        c += table.moves[a][1];
      }
      return { states, actions: [...d.actions], final_state: maps.stateOfCell[r * w + c] };
    });
  }

  /**
   * The demonstrations the options card learns from, as request keys: none (the stage
   * generates them from `demos`), or `demonstrations` given: the hand-drawn ones, or the
   * generated ones (`generated`) and the hand-drawn ones, as `demo_use` says.
   */
  function demoKeys(s, generated) {
    const use = s.params.demo_use;
    const hand = handDemonstrations(s);
    if (use === 'generated' || (use === 'both' && !hand.length)) return {};
    return { demonstrations: use === 'hand' ? hand : [...(generated ?? []).map(({ states, actions, final_state }) => ({ states, actions, final_state })), ...hand] };
  }

  /**
   * Why a set cannot run in this world, in the page's words, by set name (absent: it
   * can). `shownCount`: how many subgoals the options card shows (the shown sets use
   * them), or null while none are learned.
   */
  function setReasons(s, shownCount) {
    const out = {};
    if (!s.subgoals.length) for (const x of table.sets) if (x.subgoals === 'hand') out[x.name] = 'H needs subgoals: mark some with the Subgoal H tool';
    if (shownCount === null) {
      for (const x of Object.keys(SHOWN_SETS)) out[x] = 'needs the options card to show learned subgoals first';
    } else if (shownCount === 0) {
      for (const [x, { primitives }] of Object.entries(SHOWN_SETS)) if (!primitives) out[x] = 'the options card chose no subgoals, so this set would be empty';
    }
    return out;
  }

  /**
   * The option sets of a request: the ticked sets that can run. The shown sets become
   * custom sets of `shown`, the [row, col] subgoals the options card shows, in its order,
   * the same in every run; L and A∪L stay the core's, each run learning its own (the
   * paper's way). Throws when no ticked set can run. `lenient` (for keys): the shown sets
   * are kept as names, whatever `shown` is.
   */
  function requestSets(s, sets, shown, { lenient = false } = {}) {
    const why = lenient ? setReasons(s, Infinity) : setReasons(s, shown ? shown.length : null);
    const ok = sets.filter((x) => !(x in why));
    if (!ok.length) {
      const first = sets.find((x) => x in why);
      throw new Error(first ? `${setLabel(first)} cannot run: ${why[first]}` : 'tick at least one option set');
    }
    if (lenient) return ok;
    return ok.map((x) => (x in SHOWN_SETS ? { name: x, primitives: SHOWN_SETS[x].primitives, subgoals: shown.map(([r, c]) => [r, c]) } : x));
  }

  /**
   * Whether a request of `stage` needs the second module (docs/page.md, Loading): the
   * stages only it has (MORE_STAGES: the comparison card's `discover`, the trained
   * agent's `train`, the paper view's `paper-setups` and `paper-verdicts`), a transfer protocol
   * other than the same task (held-out, switch, or one of their keys), or a set that a
   * discovery method makes.
   */
  function needsMore(stage, req) {
    if (MORE_STAGES.includes(stage)) return true;
    if ((req?.protocol !== undefined && req.protocol !== 'same-task') || TRANSFER_KEYS.some((k) => req?.[k] !== undefined)) return true;
    const sets = [...(req?.sets ?? []), ...(req?.set !== undefined ? [req.set] : []), ...(req?.change?.sets ?? [])];
    return sets.some((x) => typeof x === 'string' && table.moreSets.includes(x));
  }
  /**
   * `discover` (the methods' k and initiation) is sent only with a set that reads it, so
   * a request without one is the first module's, which has no methods (the core reads
   * the same defaults when it is absent).
   */
  const methodKeys = (sets) => (sets.some((x) => typeof x === 'string' && table.moreSets.includes(x)) ? [] : ['discover']);

  return {
    /** The same builders with each request's `map` given by `mapOf(state)` (the store's keys). */
    withMap: (f) => makeRequests(table, { mapOf: f }),
    buildRequest: build,
    transferKeys,
    handDemonstrations,
    setReasons,
    requestSets,
    /** The ticked sets that can run (setReasons), in the page's order. */
    runnableSets: (s, shownCount) => { const why = setReasons(s, shownCount); return s.params.sets.filter((x) => !(x in why)); },
    /** What the plan reads: the map and the dynamics. */
    plan(s) { const { map, dynamics } = build('demos', s, { extra: world(s) }); return { map, dynamics }; },
    demos: (s) => withWaypoints(s, build('demos', s, { extra: world(s) })),
    /** learn-options: from generated demonstrations, hand-drawn ones, or both. */
    options(s, generated) {
      const d = demoKeys(s, generated);
      return withWaypoints(s, build('learn-options', s, { extra: { ...world(s), ...d }, drop: d.demonstrations ? ['demos'] : [] }));
    },
    /** The Train card's experiment; `shown`: the subgoals the options card shows ([row, col]), for the shown sets. */
    experiment(s, shown, opts) {
      const sets = requestSets(s, s.params.sets, shown, opts);
      const req = withWaypoints(s, build('experiment-slice', s, { extra: { ...world(s), sets, ...transferKeys(s) }, drop: methodKeys(sets) }));
      // Live on: its runs are the experiment's (the page's live curves, docs/page.md).
      if (s.params.live) req.repetitions = s.params.live_runs;
      return req;
    },
    train(s, set, shown, opts) {
      const one = requestSets(s, [set], shown, opts)[0];
      return withWaypoints(s, build('train', s, { extra: { ...world(s), set: one }, drop: methodKeys([one]) }));
    },
    needsMore,
    /**
     * The comparison card's `discover` requests, [id, request] per row that can run: H
     * when the world has subgoals H, L when `shown` (the options card's subgoals, [row,
     * col]) has some. The methods that read demonstrations read those the options card
     * learns from (`generated`, and the hand-drawn ones, as `demo_use` says), so they
     * are compared on the same ones as L.
     */
    compare(s, shown, generated) {
      const out = [];
      const d = demoKeys(s, generated);
      for (const row of table.rows) {
        const own = row.id === 'H' ? (s.subgoals.length ? world(s).subgoals : null) : row.id === 'L' ? (shown?.length ? shown.map(([r, c]) => [r, c]) : null) : undefined;
        if (own === null) continue;
        const extra = { ...world(s), method: row.method, quality: true, ...(own ? { subgoals: own } : {}), ...(row.demonstrations ? d : {}) };
        out.push([row.id, withWaypoints(s, build('discover', s, { extra, drop: row.demonstrations && !d.demonstrations ? [] : ['demos'] }))]);
      }
      return out;
    },
    /**
     * The paper view's `change` (a merge patch for each of the six requests), or null
     * when it runs them as the paper sets them. With this page's settings: every
     * parameter the experiment reads except those the paper view keeps as its own
     * (`paperOwn`: its sets, sizes, window and seed). With the other methods:
     * `paperSets` (the paper's sets, as the core's setups list them) and A with each
     * method.
     */
    paperChange(s, paperSets = []) {
      const change = s.params.paper_switches ? build('experiment-slice', s, { params: table.params.filter((p) => !p.paperOwn), drop: s.params.paper_methods ? [] : ['discover'] }) : {};
      if (s.params.paper_methods) change.sets = [...paperSets.filter((x) => !table.methodSets.includes(x)), ...table.methodSets];
      return Object.keys(change).length ? change : null;
    },
  };
}
