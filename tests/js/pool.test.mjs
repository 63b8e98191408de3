// The experiment pool's chunks (www/pool.js), against hand-computed schedules.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { chunkSize } from '../../www/pool.js';

/** The chunks one worker after another takes, as the pool hands them out. */
function schedule(total, workers) {
  const out = [];
  for (let next = 0; next < total;) {
    const end = Math.min(total, next + chunkSize(total - next, workers));
    out.push([next, end]);
    next = end;
  }
  return out;
}

test('chunks cover every repetition once, shrink, and end with single repetitions', () => {
  for (const [total, workers] of [[200, 2], [200, 3], [8, 2], [1, 4], [37, 1], [10_000, 16]]) {
    const s = schedule(total, workers);
    assert.equal(s[0][0], 0);
    assert.equal(s[s.length - 1][1], total);
    for (let i = 1; i < s.length; i++) assert.equal(s[i][0], s[i - 1][1]);
    for (let i = 1; i < s.length; i++) assert.ok(s[i][1] - s[i][0] <= s[i - 1][1] - s[i - 1][0]);
    assert.equal(s[s.length - 1][1] - s[s.length - 1][0], 1);
  }
});

test('the paper\'s 200 runs on two workers: 25, 21, 19, … by hand; few partials', () => {
  const sizes = schedule(200, 2).map(([a, b]) => b - a);
  // 200/8 = 25, 175/8 → 21, 154/8 → 19, 135/8 → 16, 119/8 → 14, 105/8 → 13.
  assert.deepEqual(sizes.slice(0, 6), [25, 21, 19, 16, 14, 13]);
  assert.ok(sizes.length < 40, `${sizes.length} partials`);
  // A small training (8 runs, 2 workers) keeps one repetition per call.
  assert.deepEqual(schedule(8, 2).map(([a, b]) => b - a), [1, 1, 1, 1, 1, 1, 1, 1]);
});
