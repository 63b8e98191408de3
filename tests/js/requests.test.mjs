// The page's requests: one builder from the page's parameters and the core's schema,
// checked stage by stage against the schema the native core gives (every key the schema
// describes that the page has a control for is sent with the control's value, and nothing
// the schema does not describe is sent); the option sets fixed to the options shown; the
// paper view's change.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { table, requests, coreSchema } from './core-schema.mjs';
import { pageSchema, checkParam } from '../../www/schema.js';

const R = requests;

function world(params = {}) {
  // A 3×4 room, destination top left; state ids are row-major over non-wall cells.
  return {
    width: 4, height: 3, cells: new Uint8Array([0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 0]), destination: [0, 0],
    subgoals: [[2, 3]], handDemos: [{ start: [2, 0], actions: [0, 0] }], params: { ...table.defaults(), ...params },
  };
}

/**
 * Every parameter with a path at a value of its own, away from its default and from every
 * other parameter's value, so a value sent at another parameter's key is caught.
 */
function distinctParams() {
  const used = new Set();
  const out = {};
  let n = 0;
  for (const p of table.params) {
    if (!p.path || p.type === 'multi') continue;
    n++;
    let v;
    if (p.type === 'bool') v = !p.def;
    else if (p.type === 'enum') v = p.options.find((o) => o !== p.def);
    else if (p.type === 'int') for (v = p.def + n; used.has(v) || v === p.def || v > p.max; v = v > p.max ? p.min : v + 1);
    else v = p.max - p.min <= 1 ? p.min + (p.max - p.min) * (0.05 + ((n * 0.0617) % 0.9)) : p.def + n + 0.25;
    assert.doesNotThrow(() => checkParam(p, v), `${p.name} = ${v}`);
    used.add(v);
    out[p.name] = v;
  }
  out.sets = ['A', 'H', 'L', 'A+L', 'L shown', 'A+L shown', 'V', 'A+E'];
  return out;
}

const get = (obj, path) => path.split('.').reduce((o, k) => (o && typeof o === 'object' && !Array.isArray(o) ? o[k] : undefined), obj);
/** The dotted paths of a request's values (lists are values). */
function leaves(obj, prefix = '') {
  return Object.entries(obj).flatMap(([k, v]) => (v && typeof v === 'object' && !Array.isArray(v) ? [`${prefix}${k}`, ...leaves(v, `${prefix}${k}.`)] : [`${prefix}${k}`]));
}
// The keys the page derives from its world and cards, not from a parameter.
const DERIVED = ['map', 'subgoals', 'sets', 'set', 'method', 'quality', 'demonstrations', 'test_goals', 'switch_goal'];

/**
 * `req` for `stage`, against the core's schema: (1) every path the stage describes that a
 * parameter of `params` fills (its path, or `or` in a stage that reads it at the top,
 * and its `also`) holds that parameter's value, except the paths in `skip`; (2) a
 * parameter is sent once; (3) every key sent is described, and is a parameter's or one
 * the page derives (DERIVED).
 */
function checkRequest(stage, req, s, { params = table.params, skip = [] } = {}) {
  const fields = new Map();
  const walk = (list, prefix) => {
    for (const f of list) {
      fields.set(prefix + f.name, f);
      const obj = f.shape?.kind === 'object' ? f.shape : f.shape?.kind === 'one_of' ? f.shape.shapes.find((x) => x.kind === 'object') : null;
      if (obj) walk(coreSchema.types[obj.type].fields, `${prefix}${f.name}.`);
    }
  };
  walk(coreSchema.stages[stage].fields, '');
  const claimed = new Map();
  for (const p of params.filter((q) => q.path && q.send !== false)) {
    // A key of other protocols than the state's is not sent (`when`).
    if (p.when && !p.when.includes(s.params.protocol)) { assert.equal(get(req, p.path), undefined, `${stage}: ${p.path} sent under ${s.params.protocol}`); continue; }
    const alternatives = [p.path, ...(p.or ?? [])].filter((x) => fields.has(x));
    for (const x of [...alternatives.slice(0, 1), ...(p.also ?? []).filter((y) => fields.has(y))]) claimed.set(x, p);
    assert.ok(alternatives.filter((x) => get(req, x) !== undefined).length <= 1, `${stage}: ${p.name} is sent twice`);
  }
  for (const [path, p] of claimed) {
    if (skip.some((x) => path === x || path.startsWith(`${x}.`))) continue;
    assert.deepEqual(get(req, path), s.params[p.name], `${stage}: ${path} should be ${p.name}'s value`);
  }
  for (const path of leaves(req)) {
    assert.ok(fields.has(path), `${stage}: ${path} is not in the core's schema`);
    const mine = [...claimed.keys()].some((x) => x === path || x.startsWith(`${path}.`));
    assert.ok(mine || DERIVED.includes(path.split('.')[0]), `${stage}: ${path} is neither a parameter's nor one the page derives`);
  }
  // The world-building keys (maze_seed) are never sent: the world is its map.
  for (const p of table.params.filter((q) => q.send === false)) assert.equal(get(req, p.path), undefined, `${stage}: ${p.path} sent`);
}

test("every request carries every parameter the core's schema describes for its stage, and nothing else", () => {
  const s = world(distinctParams());
  const shown = [[1, 3]];
  const generated = [{ states: [1, 0], actions: [3], final_state: 0 }];
  checkRequest('demos', R.demos(s), s);
  checkRequest('learn-options', R.options(s, generated), s);
  // The methods' keys (`discover`) go only with a set a method makes (docs/page.md, Loading).
  // (The distinct parameters tick V and A∪E.)
  checkRequest('experiment-slice', R.experiment(s, shown), s, { skip: ['sets'] });
  const plain = { ...s, params: { ...s.params, sets: ['A', 'L', 'A+L shown'] } };
  checkRequest('experiment-slice', R.experiment(plain, shown), s, { skip: ['sets', 'discover'] });
  assert.equal(R.experiment(plain, shown).discover, undefined);
  for (const set of ['A+L', 'L shown']) {
    checkRequest('train', R.train(s, set, shown), s, { skip: ['discover'] });
    assert.equal(R.train(s, set, shown).discover, undefined, set);
  }
  checkRequest('train', R.train(s, 'A+E', shown), s);
  const rows = R.compare(s, shown, generated);
  assert.deepEqual(rows.map(([id]) => id), table.rows.map((r) => r.id));
  for (const [id, req] of rows) {
    // Only the methods that read demonstrations get the demonstration keys.
    const reads = table.rows.find((r) => r.id === id).demonstrations;
    checkRequest('discover', req, s, { skip: reads ? [] : ['demos'] });
    assert.equal('demos' in req, reads, `${id}: demos`);
  }
  // Given demonstrations replace the generated ones' keys (the core takes one or the other).
  for (const use of ['hand', 'both']) {
    const h = world({ ...distinctParams(), demo_use: use });
    const req = R.options(h, generated);
    checkRequest('learn-options', req, h, { skip: ['demos'] });
    assert.equal(req.demos, undefined);
    assert.equal(req.demonstrations.length, use === 'hand' ? 1 : 2);
    const v = Object.fromEntries(R.compare(h, shown, generated)).V;
    checkRequest('discover', v, h, { skip: ['demos'] });
    assert.deepEqual(v.demonstrations, req.demonstrations);
  }
  // The paper view's change: a patch of the experiments, without what it keeps its own.
  const change = R.paperChange({ ...s, params: { ...s.params, paper_switches: true } });
  checkRequest('experiment-slice', change, s, { params: table.params.filter((p) => !p.paperOwn), skip: ['discover'] });
  assert.equal(change.discover, undefined);
  const withMethods = R.paperChange({ ...s, params: { ...s.params, paper_switches: true, paper_methods: true } }, ['A']);
  checkRequest('experiment-slice', withMethods, s, { params: table.params.filter((p) => !p.paperOwn), skip: ['sets'] });
  for (const p of table.params.filter((q) => q.paperOwn)) assert.equal(get(change, p.path), undefined, p.path);
});

test("the methods' k and V's initiation are sent once: in discover at its top, elsewhere in `discover`", () => {
  const s = world({ method_k: 7, method_initiation: 'reach', k: 3 });
  const v = Object.fromEntries(R.compare(s, null, [])).V;
  assert.equal(v.k, 7);
  assert.equal(v.initiation, 'reach');
  assert.equal(v.discover, undefined);
  const t = R.experiment({ ...s, params: { ...s.params, sets: ['A', 'A+DD'] } }, null);
  assert.deepEqual(t.discover, { k: 7, initiation: 'reach' });
  // Without a method's set they are not sent: the first module has no methods.
  assert.equal(R.experiment(s, null).discover, undefined);
  assert.equal(R.train(s, 'A+V', null).discover.k, 7);
  assert.equal(R.train(s, 'A', null).discover, undefined);
  assert.equal(R.needsMore('experiment-slice', t), true);
  assert.equal(R.needsMore('experiment-slice', R.experiment(s, null)), false);
  assert.equal(R.needsMore('train', { set: 'V' }), true);
  // `train` (the trained agent's card) is the second module's stage, whatever the set.
  assert.equal(R.needsMore('train', { set: { name: 'L shown', primitives: false, subgoals: [] } }), true);
  assert.equal(R.needsMore('experiment-slice', { ...R.experiment(s, null), sets: [{ name: 'L shown', primitives: false, subgoals: [] }] }), false);
  assert.equal(R.needsMore('discover', {}), true);
  assert.equal(R.needsMore('paper-setups', { change: { sets: ['A', 'A+C'] } }), true);
  // The paper's setups are the second module's stage, with a change or without.
  assert.equal(R.needsMore('paper-setups', { change: null }), true);
  // So are the transfer protocols but the same task (the first module runs it alone).
  const held = R.experiment({ ...s, params: { ...s.params, protocol: 'held-out', goals_from: 'drawn', test_draw: 2 } }, null);
  assert.equal(held.protocol, 'held-out');
  assert.equal(R.needsMore('experiment-slice', held), true);
  assert.equal(R.needsMore('experiment-slice', R.experiment({ ...s, params: { ...s.params, protocol: 'switch' } }, null)), true);
  assert.equal(R.needsMore('experiment-slice', { ...R.experiment(s, null), protocol: 'same-task' }), false);
  assert.equal(R.needsMore('experiment-slice', { ...R.experiment(s, null), switch_goal: [1, 1] }), true);
  assert.equal(t.k, undefined);
  // The learner's k is also |R|, and its c the agents' option reward.
  assert.equal(t.options.k, 3);
  assert.equal(t.random_subgoals, 3);
  assert.equal(t.option_reward, t.options.c);
});

test("the page's table is the core's: a schema without a key the page sends stops the page", () => {
  const without = structuredClone(coreSchema);
  const agent = without.types.AgentParams;
  agent.fields = agent.fields.filter((f) => f.name !== 'alpha');
  assert.throws(() => pageSchema(without), /does not describe agent\.alpha/);
  const noSets = { ...structuredClone(coreSchema), sets: [] };
  assert.throws(() => pageSchema(noSets), /default for sets is not among the core's: Option sets/);
  const noGrid = { ...structuredClone(coreSchema), grid: undefined };
  assert.throws(() => pageSchema(noGrid), /size limits/);
  // A preset the page opens with must be the core's.
  const noPond = { ...structuredClone(coreSchema), presets: coreSchema.presets.filter((p) => p.name !== 'four-rooms-pond') };
  assert.throws(() => pageSchema(noPond), /default for preset/);
  // The table is a new frozen object each time; the declarations are not changed.
  assert.ok(Object.isFrozen(table) && Object.isFrozen(table.params[0]));
  assert.notEqual(pageSchema(coreSchema), table);
});

test('the core\'s sets are passed as named: each run learns its own L', () => {
  const s = world();
  const req = R.experiment(s, [[1, 3]]);
  assert.deepEqual(req.sets, ['A', 'H', 'L', 'A+H', 'A+L']);
  assert.equal(R.train(s, 'A+L', [[1, 3]]).set, 'A+L');
  assert.deepEqual(req.map, ['G...', '.#~.', '....']);
  assert.equal(req.discover, undefined);
});

test('"L shown" and "A+L shown" are custom sets of the shown subgoals, in order, beside L and A∪L', () => {
  const s = world({ sets: ['A', 'L', 'A+L', 'L shown', 'A+L shown'] });
  const shown = [[2, 1], [0, 3]];
  const req = R.experiment(s, shown);
  assert.deepEqual(req.sets, [
    'A',
    'L',
    'A+L',
    { name: 'L shown', primitives: false, subgoals: [[2, 1], [0, 3]] },
    { name: 'A+L shown', primitives: true, subgoals: [[2, 1], [0, 3]] },
  ]);
  // A copy: later edits of the shown list do not reach a request already built.
  shown[0][0] = 9;
  assert.deepEqual(req.sets[3].subgoals[0], [2, 1]);
  assert.deepEqual(R.train(s, 'L shown', [[1, 3]]).set, { name: 'L shown', primitives: false, subgoals: [[1, 3]] });
  assert.equal(R.train(s, 'H', null).set, 'H'); // no shown set: options not needed
});

test('a set that cannot run is left out with its reason; none left is a clear error', () => {
  const s = world();
  // Shown sets before the options card has learned anything: left out.
  assert.deepEqual(R.requestSets(s, ['A', 'A+L shown'], null), ['A']);
  assert.throws(() => R.requestSets(s, ['L shown'], null), /L shown cannot run: needs the options card/);
  assert.throws(() => R.requestSets(s, ['L shown'], []), /L shown cannot run: the options card chose no subgoals/);
  // A∪L shown with no subgoals is the primitives alone: allowed.
  assert.deepEqual(R.requestSets(s, ['A+L shown'], []), [{ name: 'A+L shown', primitives: true, subgoals: [] }]);
  assert.deepEqual(R.requestSets(s, ['A', 'L'], null), ['A', 'L']);
  // A world without H: H and A∪H (the core's sets of hand-made subgoals) say why and are left out of the default run.
  const open = { ...world(), subgoals: [] };
  assert.deepEqual(Object.keys(R.setReasons(open, 3)), ['H', 'A+H']);
  assert.match(R.setReasons(open, 3).H, /H needs subgoals: mark some with the Subgoal H tool/);
  assert.deepEqual(R.runnableSets(open, 3), ['A', 'L', 'A+L']);
  assert.deepEqual(R.experiment(open, null).sets, ['A', 'L', 'A+L']);
  assert.throws(() => R.requestSets(open, ['H'], null), /H cannot run: H needs subgoals/);
  assert.throws(() => R.requestSets(open, [], null), /tick at least one option set/);
});

test("the paper view's change carries this page's settings, not its sizes", () => {
  assert.equal(R.paperChange(world()), null);
  const s = world({ paper_switches: true, consistency: 'strict', p_intended: 0.8, alpha: 0.2, interruption: true, episodes: 77, repetitions: 3, k: 2, c: 20 });
  const ch = R.paperChange(s);
  assert.deepEqual(ch.dynamics, { p_intended: 0.8, gamma: 0.97, rewards: { free: 0, pond: -10, destination: 1000 } });
  assert.deepEqual(ch.agent, { alpha: 0.2, epsilon: 0.1, cap: 10000, smdp: true, intra: true, interruption: true });
  assert.equal(ch.options.consistency, 'strict');
  assert.equal(ch.options.k, 2);
  assert.equal(ch.option_reward, 20);
  assert.equal(ch.random_subgoals, 2);
  assert.deepEqual(ch.demos, { count: 4, cap: 1000, ties: 'first' });
  assert.equal(ch.discover, undefined);
  assert.deepEqual(R.paperChange({ ...s, params: { ...s.params, paper_methods: true } }, []).discover, { k: 4, initiation: 'precede' });
  // No world, sets or sizes: the paper's six keep theirs.
  for (const k of ['map', 'preset', 'destination', 'subgoals', 'sets', 'repetitions', 'seed', 'window']) assert.ok(!(k in ch), k);
  // The other methods: the paper's sets (as the core lists them), then A with each method (the core's sets of a method, with the primitives).
  const paper = ['A', 'H', 'L', 'A+H', 'A+L'];
  const methods = coreSchema.sets.filter((x) => x.subgoals === 'method' && x.primitives).map((x) => x.name);
  assert.deepEqual(methods, ['A+V', 'A+DD', 'A+B', 'A+E', 'A+C', 'A+EX', 'A+BC', 'A+DDO', 'A+CP', 'A+BPE']);
  assert.deepEqual(R.paperChange(world({ paper_methods: true }), paper), { sets: [...paper, ...methods] });
  assert.deepEqual(R.paperChange(world({ paper_methods: true, paper_switches: true }), paper).sets.length, 15);
  assert.match(table.byName.paper_methods.label, /\(A∪V, A∪DD, A∪B, A∪E, A∪C, A∪EX, A∪BC, A∪DDO, A∪CP, A∪BPE\)$/);
});

test('the transfer protocols: each sends its own keys and goals, same-task none of them', () => {
  const at = (protocol, extra = {}) => ({ ...world({ protocol, sets: ['A'], ...extra }), testGoals: [[2, 3], [1, 0]] });
  const same = R.experiment(at('same-task'), null);
  for (const k of ['protocol', 'switch_episode', 'test_goals', 'switch_goal']) assert.equal(same[k], undefined, k);
  assert.equal(same.level, table.byName.level.def);
  const held = R.experiment(at('held-out'), null);
  assert.equal(held.protocol, 'held-out');
  assert.deepEqual(held.test_goals, [[2, 3], [1, 0]]);
  assert.equal(held.switch_episode, undefined);
  assert.deepEqual(R.experiment(at('held-out', { goals_from: 'drawn', test_draw: 5 }), null).test_goals, { draw: 5 });
  const sw = R.experiment(at('switch', { switch_episode: 40 }), null);
  assert.deepEqual([sw.protocol, sw.switch_episode, sw.switch_goal, sw.test_goals], ['switch', 40, [2, 3], undefined]);
  assert.deepEqual(R.experiment(at('switch', { goals_from: 'drawn' }), null).switch_goal, { draw: 1 });
  // None picked: no goals key (the core's message then says what is missing).
  assert.equal(R.experiment({ ...at('held-out'), testGoals: [] }, null).test_goals, undefined);
});

test('the waypoints: in the demos of every request that generates demonstrations, in order, and nowhere else', () => {
  const wp = [[2, 3], [1, 0]];
  const s = { ...world({ sets: ['A', 'L', 'V', 'A+V'] }), waypoints: wp };
  const plain = { ...s, waypoints: [] };
  assert.deepEqual(R.demos(s).demos.waypoints, wp);
  assert.deepEqual(R.options(s, []).demos.waypoints, wp);
  assert.deepEqual(R.experiment(s, null).demos.waypoints, wp);
  assert.deepEqual(R.train(s, 'L', null).demos.waypoints, wp);
  // The comparison: only the rows that read demonstrations generate them.
  const rows = R.compare(s, [[1, 1]], []);
  for (const [id, req] of rows) {
    const row = table.rows.find((r) => r.id === id);
    assert.deepEqual(req.demos?.waypoints, row.demonstrations ? wp : undefined, id);
  }
  assert.ok(rows.some(([, req]) => req.demos?.waypoints));
  // Given demonstrations (hand-drawn): no demos, so no waypoints; the plan and the paper view never.
  assert.equal(R.options({ ...s, params: { ...s.params, demo_use: 'hand' } }, []).demos, undefined);
  assert.equal(R.plan(s).demos, undefined);
  assert.equal(R.paperChange({ ...s, params: { ...s.params, paper_switches: true } }, [])?.demos?.waypoints, undefined);
  // Without waypoints the requests are the plain expert's, key for key.
  for (const st of ['demos', 'options', 'experiment']) {
    const a = st === 'experiment' ? R.experiment(plain, null) : R[st](plain, []);
    const b = st === 'experiment' ? R.experiment(s, null) : R[st](s, []);
    delete b.demos.waypoints;
    assert.deepEqual(a, b, st);
  }
  // A copy: editing the state later does not change a request already built.
  const req = R.demos(s);
  s.waypoints[0][0] = 0;
  assert.deepEqual(req.demos.waypoints[0], [2, 3]);
});
