// The comparison card's pure part: its requests, the table's rows and the grid overlay,
// against hand-built results.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { table, requests } from './core-schema.mjs';
import { metricRows as rowsOf, overlayOf, fmtEstimate, optionLabels, variantText } from '../../www/compare.js';

const compareRequests = (...a) => requests.compare(...a);
const defaultParams = () => table.defaults();
const metricRows = (results) => rowsOf(results, table.rows);

function world(params = {}, subgoals = [[2, 3]], handDemos = []) {
  return {
    width: 4, height: 3, cells: new Uint8Array([0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 0]), destination: [0, 0],
    subgoals, handDemos, params: { ...defaultParams(), ...params },
  };
}

test('the comparison measures H and L only when they have subgoals, and V and DD on the options card\'s demonstrations', () => {
  const ids = (reqs) => reqs.map(([id]) => id).join(',');
  assert.equal(ids(compareRequests(world(), null, [])), 'H,V,DD,B,E,C,EX,BC,DDO,CP,BPE');
  assert.equal(ids(compareRequests(world({}, []), [[1, 3]], [])), 'L,V,DD,B,E,C,EX,BC,DDO,CP,BPE');
  const reqs = Object.fromEntries(compareRequests(world({ method_k: 3 }), [[1, 3]], []));
  assert.deepEqual(reqs.L.subgoals, [[1, 3]]);
  assert.equal(reqs.L.method, 'subgoals');
  assert.deepEqual(reqs.H.subgoals, [[2, 3]]);
  assert.equal(reqs.V.k, 3);
  assert.equal(reqs.V.initiation, 'precede');
  // (Only V reads its initiation and only H and L do not read k; the core ignores them
  // elsewhere, so every row gets the discover stage's keys.)
  assert.equal(reqs.B.k, 3);
  assert.deepEqual(reqs.V.demos, { count: 4, cap: 1000, ties: 'first' });
  assert.equal(reqs.B.demos, undefined);
  for (const r of Object.values(reqs)) assert.equal(r.quality, true);
  // Hand-drawn demonstrations only: V and DD get them as given demonstrations.
  const hand = world({ demo_use: 'hand' }, [], [{ start: [2, 0], actions: [0, 0] }]);
  const v = Object.fromEntries(compareRequests(hand, null, [])).V;
  assert.equal(v.demos, undefined);
  assert.deepEqual(v.demonstrations, [{ states: [7, 4], actions: [0, 0], final_state: 0 }]);
});

const est = (value, exact = true, extra = {}) => ({ value, exact, samples: exact ? 0 : 64, stderr: exact ? 0 : 1.5, capped: 0, ...extra });
const quality = (w, a, c) => ({
  with_primitives: { decisions: est(w), cover_time: est(c, false), unreachable_pairs: 0 },
  alone: { decisions: est(a), cover_time: est(c, false), unreachable_pairs: 6 },
  primitives_only: { decisions: est(10), cover_time: est(40, false), unreachable_pairs: 0 },
});

test("the card's rows: H and L, then every method of the core that has a set, with its label", async () => {
  const { coreSchema } = await import('./core-schema.mjs');
  const methods = coreSchema.methods.filter((m) => m.set);
  assert.deepEqual(table.rows.map((r) => r.id), ['H', 'L', ...methods.map((m) => m.set)]);
  assert.deepEqual(table.rows.slice(2).map((r) => r.label), methods.map((m) => `${m.set}: ${m.label}`));
  assert.deepEqual(table.rows.filter((r) => r.demonstrations).map((r) => r.id), methods.filter((m) => m.demonstrations).map((m) => m.set));
  assert.deepEqual(table.rows.slice(0, 2).map((r) => r.method), ['subgoals', 'subgoals']);
});

test('the table: A from the primitives alone, then each method in order, errors as their rows', () => {
  const results = {
    E: { options: [{}, {}], quality: quality(30, 7, 90) },
    B: { error: 'betweenness found no subgoal' },
    H: { options: [{}], quality: quality(12, 3, 50) },
  };
  const rows = metricRows(results);
  assert.deepEqual(rows.map((r) => r.id), ['A', 'H', 'B', 'E']);
  assert.equal(rows[0].withA.value, 10);
  assert.equal(rows[0].options, 0);
  assert.equal(rows[1].alone.value, 3);
  assert.equal(rows[1].unreachable, 6);
  assert.equal(rows[2].error, 'betweenness found no subgoal');
  assert.equal(rows[3].options, 2);
  assert.deepEqual(metricRows({}), []);
  assert.equal(fmtEstimate(est(337.2)), '337');
  assert.equal(fmtEstimate(est(7.04)), '7.0');
  assert.equal(fmtEstimate(est(1786.3, false)), '≈1786');
  assert.equal(fmtEstimate(est(2.04e7)), '2.0e7');
  assert.equal(fmtEstimate(est(500, false, { capped: 3 })), '≈500+');
});

test('the overlay: an eigenoption\'s signed eigenvector, its policy and termination; a score\'s heat and subgoals', () => {
  const e = {
    eigenvalues: [0.25],
    eigenvectors: [[[0, 0, 0.5], [0, 1, -0.25], [2, 3, 0.1]]],
    options: [
      { subgoal: null, initiation: [[0, 1]], policy: [[0, 1, 3]], termination: [[0, 0]] },
      { subgoal: null, initiation: [[0, 0]], policy: [[0, 0, 2]], termination: [[0, 1], [2, 3]] },
    ],
  };
  const plus = overlayOf('E', e, -1, 4, 3);
  assert.equal(plus.signed, true);
  assert.deepEqual([plus.heat[0], plus.heat[1], plus.heat[11]], [0.5, -0.25, 0.1]);
  assert.ok(Number.isNaN(plus.heat[5]));
  assert.equal(plus.option, null);
  const minus = overlayOf('E', e, 1, 4, 3);
  assert.deepEqual([minus.heat[0], minus.heat[1]], [-0.5, 0.25]); // the second option climbs −e₁
  assert.deepEqual([minus.option.policy[0], minus.option.policy[1]], [2, 255]);
  assert.deepEqual(Array.from(minus.option.termination), [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
  assert.deepEqual(Array.from(minus.option.initiation).indexOf(1), 0);
  assert.deepEqual(optionLabels('E', e), ['+e1', '−e1']);
  const b = { subgoals: [[1, 3]], scores: [[0, 0, 0], [1, 3, 4], [2, 3, null]], options: [{ subgoal: [1, 3], initiation: [], policy: [], termination: [[1, 3]] }] };
  const ob = overlayOf('B', b, -1, 4, 3);
  assert.equal(ob.signed, false);
  assert.deepEqual(ob.subgoals, [[1, 3]]);
  assert.deepEqual([ob.heat[0], ob.heat[7]], [0, 4]);
  assert.ok(Number.isNaN(ob.heat[11])); // null: not scored
  assert.deepEqual(optionLabels('B', b), ['→ (1,3)']);
  // H and L have no score: no heat, only their subgoals.
  assert.ok(Array.from(overlayOf('H', b, -1, 4, 3).heat).every(Number.isNaN));
  // Point options (C, EX): their scores are 0, so no heat; their starts as rings.
  const ex = { subgoals: [[1, 3], [0, 0]], origins: [[0, 0], [1, 3]], scores: [[0, 0, 0], [1, 3, 0]], options: [] };
  for (const id of ['C', 'EX']) {
    const o = overlayOf(id, ex, -1, 4, 3);
    assert.ok(Array.from(o.heat).every(Number.isNaN), id);
    assert.deepEqual(o.origins, [[0, 0], [1, 3]], id);
  }
  assert.equal(overlayOf('B', b, -1, 4, 3).origins, undefined);
});

test('a row names the variant its result says it ran', () => {
  assert.equal(variantText({ name: 'authors', laplacian: 'combinatorial', k_counts: 'options' }), 'authors (laplacian combinatorial, k_counts options)');
  assert.equal(variantText({ pairs: 'unordered', radius: 2 }), 'pairs unordered, radius 2');
  assert.equal(variantText(undefined), '');
  const q = { decisions: { value: 3 }, cover_time: { value: 9 }, unreachable_pairs: 0 };
  const quality = { with_primitives: q, alone: q, primitives_only: q };
  const rows = rowsOf({ C: { options: [], quality, variant: { name: 'project', solver: 'cold' } }, V: { options: [], quality } }, [{ id: 'V', label: 'V' }, { id: 'C', label: 'C' }]);
  assert.deepEqual(rows.map((r) => [r.id, r.variant]), [['A', undefined], ['V', ''], ['C', 'project (solver cold)']]);
});

test('the table: a method\'s planted measures from its result, L\'s from the options card, none without waypoints', () => {
  const planted = (f1) => ({ waypoints: [[1, 2]], boundary_tolerance: 2, recovery_radius: 1, boundaries: { matched: 1, found: 2, planted: 1, precision: 0.5, recall: 1, f1 }, recovered: 1, planted: 1 });
  const results = {
    L: { options: [{}], quality: quality(12, 3, 50) },
    V: { options: [{}], quality: quality(20, 4, 60), planted: planted(0.5) },
    B: { options: [{}], quality: quality(30, 5, 70) },
  };
  const rows = rowsOf(results, table.rows, { L: planted(0.25) });
  assert.deepEqual(rows.map((r) => [r.id, r.planted?.boundaries.f1 ?? null]), [['A', null], ['L', 0.25], ['V', 0.5], ['B', null]]);
  // A method's own result wins over a measure from elsewhere; without either, none.
  assert.equal(rowsOf(results, table.rows, { V: planted(0.9) }).find((r) => r.id === 'V').planted.boundaries.f1, 0.5);
  assert.equal(metricRows(results).find((r) => r.id === 'L').planted, null);
});
