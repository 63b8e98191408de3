// The page's requests: where L comes from in training (`l_source`).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { experimentRequest, trainRequest, requestSets, SHOWN_NAMES } from '../../www/requests.js';
import { defaultParams } from '../../www/schema.js';

function world(params = {}) {
  // A 3×4 room, destination top left; state ids are row-major over non-wall cells.
  return {
    width: 4, height: 3, cells: new Uint8Array([0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 0]), destination: [0, 0],
    subgoals: [[2, 3]], handDemos: [], params: { ...defaultParams(), ...params },
  };
}

test("by default each run learns its own L (the sets are passed as named)", () => {
  const s = world();
  assert.equal(s.params.l_source, 'runs');
  const req = experimentRequest(s, [[1, 3]]);
  assert.deepEqual(req.sets, ['A', 'H', 'L', 'A+H', 'A+L']);
  assert.equal(trainRequest(s, 'A+L', [[1, 3]]).set, 'A+L');
  assert.deepEqual(req.map, ['G...', '.#~.', '....']);
});

test('with "shown", L and A∪L become custom sets of the shown subgoals, in order', () => {
  const s = world({ l_source: 'shown', sets: ['A', 'L', 'A+H', 'A+L'] });
  const shown = [[2, 1], [0, 3]];
  const req = experimentRequest(s, shown);
  assert.deepEqual(req.sets, [
    'A',
    { name: 'L shown', primitives: false, subgoals: [[2, 1], [0, 3]] },
    'A+H',
    { name: 'A+L shown', primitives: true, subgoals: [[2, 1], [0, 3]] },
  ]);
  // A copy: later edits of the shown list do not reach a request already built.
  shown[0][0] = 9;
  assert.deepEqual(req.sets[1].subgoals[0], [2, 1]);
  assert.deepEqual(trainRequest(s, 'L', [[1, 3]]).set, { name: 'L shown', primitives: false, subgoals: [[1, 3]] });
  assert.equal(trainRequest(s, 'H', null).set, 'H'); // no L: options not needed
  assert.deepEqual(Object.values(SHOWN_NAMES), ['L shown', 'A+L shown']);
});

test('"shown" without options, or with none chosen for L, is a clear error', () => {
  const s = world({ l_source: 'shown' });
  assert.throws(() => experimentRequest(s, null), /no options are learned yet/);
  assert.throws(() => requestSets(s, ['L'], []), /none were chosen, so L would be empty/);
  // A∪L with no subgoals is the primitives alone: allowed.
  assert.deepEqual(requestSets(s, ['A+L'], []), [{ name: 'A+L shown', primitives: true, subgoals: [] }]);
  assert.deepEqual(requestSets(s, ['A', 'H'], null), ['A', 'H']);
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
  assert.deepEqual(ch.demos, { count: 4, cap: 1000 });
  // No world, sets or sizes: the paper's six keep theirs.
  for (const k of ['map', 'preset', 'destination', 'subgoals', 'sets', 'repetitions', 'seed']) assert.ok(!(k in ch), k);
});
