// The page's requests: the option sets fixed to the options shown, and the paper view's change.
import './core-schema.mjs'; // first: the parameters' ranges and defaults are the core's
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { experimentRequest, trainRequest, requestSets, SHOWN_SETS } from '../../www/requests.js';
import { defaultParams, SET_NAMES } from '../../www/schema.js';

function world(params = {}) {
  // A 3×4 room, destination top left; state ids are row-major over non-wall cells.
  return {
    width: 4, height: 3, cells: new Uint8Array([0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 0]), destination: [0, 0],
    subgoals: [[2, 3]], handDemos: [], params: { ...defaultParams(), ...params },
  };
}

test('the core\'s sets are passed as named: each run learns its own L', () => {
  const s = world();
  const req = experimentRequest(s, [[1, 3]]);
  assert.deepEqual(req.sets, ['A', 'H', 'L', 'A+H', 'A+L']);
  assert.equal(trainRequest(s, 'A+L', [[1, 3]]).set, 'A+L');
  assert.deepEqual(req.map, ['G...', '.#~.', '....']);
  // The shown sets come after the core's seven, so older links keep their meaning.
  assert.deepEqual(SET_NAMES.slice(0, 7), ['A', 'H', 'L', 'R', 'A+H', 'A+L', 'A+R']);
  assert.deepEqual(SET_NAMES.slice(7, 9), Object.keys(SHOWN_SETS));
  // Then the discovery methods' sets, each alone and with the primitives.
  assert.deepEqual(SET_NAMES.slice(9), ['V', 'A+V', 'DD', 'A+DD', 'B', 'A+B', 'E', 'A+E', 'C', 'A+C']);
  assert.deepEqual(req.discover, { k: 4, initiation: 'precede' });
});

test('"L shown" and "A+L shown" are custom sets of the shown subgoals, in order, beside L and A∪L', () => {
  const s = world({ sets: ['A', 'L', 'A+L', 'L shown', 'A+L shown'] });
  const shown = [[2, 1], [0, 3]];
  const req = experimentRequest(s, shown);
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
  assert.deepEqual(trainRequest(s, 'L shown', [[1, 3]]).set, { name: 'L shown', primitives: false, subgoals: [[1, 3]] });
  assert.equal(trainRequest(s, 'H', null).set, 'H'); // no shown set: options not needed
});

test('a set that cannot run is left out with its reason; none left is a clear error', async () => {
  const { setReasons, runnableSets } = await import('../../www/requests.js');
  const s = world();
  // Shown sets before the options card has learned anything: left out.
  assert.deepEqual(requestSets(s, ['A', 'A+L shown'], null), ['A']);
  assert.throws(() => requestSets(s, ['L shown'], null), /L shown cannot run: needs the options card/);
  assert.throws(() => requestSets(s, ['L shown'], []), /L shown cannot run: the options card chose no subgoals/);
  // A∪L shown with no subgoals is the primitives alone: allowed.
  assert.deepEqual(requestSets(s, ['A+L shown'], []), [{ name: 'A+L shown', primitives: true, subgoals: [] }]);
  assert.deepEqual(requestSets(s, ['A', 'L'], null), ['A', 'L']);
  // A world without H: H and A∪H say why and are left out of the default run.
  const open = { ...world(), subgoals: [] };
  assert.deepEqual(Object.keys(setReasons(open, 3)), ['H', 'A+H']);
  assert.match(setReasons(open, 3).H, /H needs subgoals: mark some with the Subgoal H tool/);
  assert.deepEqual(runnableSets(open, 3), ['A', 'L', 'A+L']);
  assert.deepEqual(experimentRequest(open, null).sets, ['A', 'L', 'A+L']);
  assert.throws(() => requestSets(open, ['H'], null), /H cannot run: H needs subgoals/);
  assert.throws(() => requestSets(open, [], null), /tick at least one option set/);
});

test("the paper view's change carries this page's settings, not its sizes", async () => {
  const { paperChange } = await import('../../www/requests.js');
  assert.equal(paperChange(world()), null);
  const s = world({ paper_switches: true, consistency: 'strict', p_intended: 0.8, alpha: 0.2, interruption: true, episodes: 77, repetitions: 3, k: 2, c: 20 });
  const ch = paperChange(s);
  assert.deepEqual(ch.dynamics, { p_intended: 0.8, gamma: 0.97, rewards: { free: 0, pond: -10, destination: 1000 } });
  assert.deepEqual(ch.agent, { alpha: 0.2, epsilon: 0.1, cap: 10000, smdp: true, intra: true, interruption: true });
  assert.equal(ch.options.consistency, 'strict');
  assert.equal(ch.options.k, 2);
  assert.equal(ch.option_reward, 20);
  assert.equal(ch.random_subgoals, 2);
  assert.deepEqual(ch.demos, { count: 4, cap: 1000, ties: 'first' });
  assert.deepEqual(ch.discover, { k: 4, initiation: 'precede' });
  // No world, sets or sizes: the paper's six keep theirs.
  for (const k of ['map', 'preset', 'destination', 'subgoals', 'sets', 'repetitions', 'seed']) assert.ok(!(k in ch), k);
  // The other methods: the paper's sets (as the core lists them), then A with each.
  const paper = ['A', 'H', 'L', 'A+H', 'A+L'];
  assert.deepEqual(paperChange(world({ paper_methods: true }), paper), { sets: [...paper, 'A+V', 'A+DD', 'A+B', 'A+E', 'A+C'] });
  assert.deepEqual(paperChange(world({ paper_methods: true, paper_switches: true }), paper).sets.length, 10);
});
