// The chart's log-axis ticks (www/chart.js), against hand-listed cases.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { logDomain, logTicks } from '../../www/chart.js';
import { rateText, totalSteps } from '../../www/results.js';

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

test('the axis range: at least a decade, ends moved out to a close tick only', () => {
  // The paper view's pond [0] figure: H at 8 500 steps gets the 10k line above it.
  assert.deepEqual(logDomain(15, 8500), [15, 10000]);
  assert.deepEqual(logTicks(...logDomain(15, 8500)), [100, 1000, 10000]);
  // Curves down to 12 steps get a labelled 10 at the bottom; 500 is far from 1000.
  assert.deepEqual(logDomain(12, 500), [10, 500]);
  assert.deepEqual(logTicks(...logDomain(12, 500)), [10, 30, 100, 300]);
  // Already on ticks, or too far from one (a factor over 1.26): unchanged.
  assert.deepEqual(logDomain(10, 1000), [10, 1000]);
  assert.deepEqual(logDomain(14, 1400), [14, 1400]);
  // Less than a decade, or below 1: widened first.
  assert.deepEqual(logDomain(0.2, 3), [1, 10]);
  // (40..400 is ticked 50-100-200, so 400 then goes out to 500, a factor 1.25.)
  assert.deepEqual(logDomain(40, 90), [40, 500]);
  // The factor is a parameter: 2.2 reaches 10 from 14 and 3000 (the next 1-3 tick)
  // from 1400, 2 only the first.
  assert.deepEqual(logDomain(14, 1400, 2.2), [10, 3000]);
  assert.deepEqual(logDomain(14, 1400, 2), [10, 1400]);
});

test('a result\'s primitive steps and the rate line', () => {
  // Two sets over 3 repetitions: per-episode sums 30 + 7 (A) and 4 + 5 (B) steps, as
  // means; 10/3 and 7/3 are not exact in binary, their products with 3 round back.
  const res = { repetitions: 3, sets: [{ mean: [10, 7 / 3] }, { mean: [4 / 3, 5 / 3] }] };
  assert.equal(totalSteps(res), 30 + 7 + 4 + 5);
  // Held-out: the pooled means are over repetitions × test goals runs (`runs`).
  assert.equal(totalSteps({ ...res, runs: 6 }), 2 * (30 + 7 + 4 + 5));
  assert.equal(rateText(46, 0), '46 steps');
  assert.equal(rateText(1_234_567, 0.5), '1.2 M steps at 2.5 M steps/s');
  assert.equal(rateText(1.02e10, 72), '10.20 billion steps at 141.7 M steps/s');
});
