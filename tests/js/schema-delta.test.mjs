// The second module's schema travels as a patch of the first's (www/schema.js
// schemaDelta / withDelta; scripts/build-wasm.sh writes it and checks it on the real
// schemas): hand-made cases of every kind of change, and the round trip on the core's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { schemaDelta, withDelta, pageTarget, pageSchema } from '../../www/schema.js';
import { coreSchema, table } from './core-schema.mjs';

test('a patch gives the second schema exactly, for every kind of change', () => {
  const first = { version: 1, sets: [{ name: 'A', help: 'a' }, { name: 'L', help: 'l' }], stages: { train: { fields: [{ name: 'seed' }] } }, gone: 3, list: [1, 2] };
  const full = { version: 1, sets: [{ name: 'A', help: 'a' }, { name: 'L', help: 'l2' }, { name: 'V', help: 'v' }], stages: { train: { fields: [{ name: 'seed' }, { name: 'discover' }] }, discover: { fields: [] } }, list: [1, 2, 3] };
  const d = schemaDelta(first, full);
  assert.deepEqual(withDelta(first, d), full);
  // Unchanged named entries are kept by name only; the first schema is not changed.
  assert.deepEqual(d['@obj'].sets['@named'][0], ['A', null]);
  assert.equal(first.sets.length, 2);
  assert.ok(!('version' in d['@obj']));
  assert.equal(schemaDelta(full, full), undefined);
  assert.deepEqual(withDelta(full, undefined), full);
  // A patch that keeps an entry the first schema does not have is refused.
  assert.throws(() => withDelta({ sets: [] }, d), /keeps A/);
  assert.throws(() => withDelta({}, { nope: 1 }), /not a schema patch/);
});

test("the core's schema round-trips through a patch from a schema without the methods", () => {
  const first = structuredClone(coreSchema);
  first.methods = [];
  first.sets = first.sets.filter((s) => s.subgoals !== 'method');
  delete first.stages.discover;
  const d = schemaDelta(first, coreSchema);
  assert.deepEqual(withDelta(first, d), coreSchema);
  assert.ok(JSON.stringify(d).length < JSON.stringify(coreSchema).length / 4);
});

test('the patch leaves out only help the page does not show: the same table either way', () => {
  const first = structuredClone(coreSchema);
  first.methods = [];
  first.sets = first.sets.filter((s) => s.subgoals !== 'method');
  delete first.stages.discover;
  delete first.stages.train;
  // (The first module lacks the methods' parameter types too.)
  for (const t of ['DiscoverParams', 'DdParams', 'BetweennessParams', 'EigenoptionsParams', 'CoveringParams', 'DdoParams', 'ChangepointParams', 'BpeParams']) {
    assert.ok(first.types[t], t);
    delete first.types[t];
  }
  const target = pageTarget(first, coreSchema);
  const plain = (t) => JSON.parse(JSON.stringify({ ...t, stages: Object.fromEntries(Object.entries(t.stages).map(([k, m]) => [k, [...m.keys()]])) }));
  assert.deepEqual(plain(pageSchema(withDelta(first, schemaDelta(first, target)))), plain(pageSchema(coreSchema)));
  // The core's schema itself is unchanged.
  assert.ok(coreSchema.stages.train.help);
  // A new stage's words go; a field a control shows keeps its help (Methods' k:
  // discover.k, read from the discover stage's type); one no control shows loses it,
  // with its choices' help, where the first schema does not have it.
  assert.equal(target.stages.train.help, undefined);
  assert.equal(target.stages.discover.help, undefined);
  const k = table.byName.method_k;
  assert.ok(k.help && k.help.length > 10, 'Methods\' k shows its help');
  const typed = Object.values(target.types).flatMap((t) => t.fields).filter((f) => f.help !== undefined);
  assert.ok(typed.some((f) => f.help === k.help), 'the help Methods\' k shows is kept');
  const quality = target.stages.discover.fields.find((f) => f.name === 'quality');
  assert.ok(quality && quality.help === undefined, 'discover.quality (no control) keeps no help');
  // A text the first schema has stays (dropping it would only lengthen the patch).
  const seed = (st) => st.fields.find((f) => f.name === 'seed');
  assert.equal(seed(target.stages['experiment-slice']).help, seed(coreSchema.stages['experiment-slice']).help);
  // Without the choices' help the patch is shorter, and still gives the table above.
  assert.ok(JSON.stringify(schemaDelta(first, target)).length < JSON.stringify(schemaDelta(first, coreSchema)).length * 0.8);
});
