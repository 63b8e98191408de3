// The chart's log-axis ticks (www/chart.js), against hand-listed cases.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { logTicks } from '../../www/chart.js';

test('three decades or more: the powers of ten alone', () => {
  assert.deepEqual(logTicks(1, 10000), [1, 10, 100, 1000, 10000]);
  assert.deepEqual(logTicks(5, 2000), [10, 100, 1000]);
});

test('fewer: 1-3 multiples, then 1-2-5, then 1-2-3-5-7', () => {
  // 12..9000 holds two powers of ten; 12..300 (the paper view's usual range) one.
  assert.deepEqual(logTicks(12, 9000), [30, 100, 300, 1000, 3000]);
  assert.deepEqual(logTicks(12, 300), [30, 100, 300]);
  assert.deepEqual(logTicks(1, 10), [1, 3, 10]);
  assert.deepEqual(logTicks(15, 60), [20, 30, 50]); // 1-3 gives one, 1-2-5 two
  assert.deepEqual(logTicks(13, 80), [20, 30, 50, 70]);
  assert.deepEqual(logTicks(14, 18), []); // nothing round inside: the axis has no ticks
});
