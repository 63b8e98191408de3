// The wasm benchmark suite under Node: the same kernels as `cargo run --release
// --example bench`, timed here with process.hrtime. Needs `scripts/build-wasm.sh --bench`
// (the module with the `bench` feature, whose benchKernel export the page's lacks).
//   node scripts/bench.mjs [--big]
import { createRequire } from 'node:module';

const wasm = createRequire(import.meta.url)('../target/pkg-bench/options_playground.js');
const big = process.argv.includes('--big');
// The policy bank the kernels may keep between calls (only learn-all-warm uses it), one
// for the run, as the page's worker keeps one.
const bank = new wasm.KeptBank();
const kernel = (name, grid, reps) => wasm.benchKernel(name, grid, reps, bank);

function time(budgetMs, f) {
  const now = () => Number(process.hrtime.bigint()) / 1e6;
  let t = now();
  f(1);
  const once = now() - t;
  const reps = Math.max(1, Math.min(1000, Math.floor(budgetMs / Math.max(once, 1e-3))));
  const per = Math.max(1, Math.ceil(reps / 5));
  const samples = [];
  for (let i = 0; i < 5; i++) {
    t = now();
    f(per);
    samples.push((now() - t) / per);
  }
  samples.sort((a, b) => a - b);
  return samples[2];
}

console.log('| kernel | grid | wasm ms |');
console.log('|---|---|---:|');
for (const g of ['four-rooms-pond', 'four-rooms-wall']) {
  console.log(`| value iteration (task, 1e-10) | ${g} | ${time(300, (r) => kernel('plan', g, r)).toFixed(4)} |`);
}
const grids = ['four-rooms-pond', 'open-16', 'maze-16', 'open-32', 'maze-32', 'rooms-32'];
if (big) grids.push('open-64', 'maze-64', 'rooms-64', 'open-128', 'maze-128');
for (const g of grids) {
  console.log(`| all goal solves (1e-8) | ${g} | ${time(300, (r) => kernel('goals', g, r)).toFixed(2)} |`);
}

const worlds = ['four-rooms-pond', 'open-32', 'maze-32', 'pondrooms-32'];
if (big) worlds.push('open-64', 'maze-64', 'pondrooms-64', 'open-128', 'maze-128', 'rooms-128', 'pondrooms-128');
for (const g of worlds) {
  console.log(`| options pipeline, cold | ${g} | ${time(300, (r) => kernel('learn', g, r)).toFixed(2)} |`);
}
for (const g of ['four-rooms-pond', 'open-32', 'pondrooms-32', 'rooms-32'].concat(big ? ['pondrooms-64', 'rooms-64'] : [])) {
  console.log(`| options pipeline, every goal solved | ${g} | ${time(300, (r) => kernel('learn-all', g, r)).toFixed(2)} |`);
}
for (const g of ['four-rooms-pond', 'pondrooms-32'].concat(big ? ['pondrooms-64'] : [])) {
  // The first call fills the kept bank; the timed ones reuse it.
  console.log(`| options pipeline, every goal needed, bank kept from the call before | ${g} | ${time(300, (r) => kernel('learn-all-warm', g, r)).toFixed(2)} |`);
}
console.log('');
console.log('| Q-learning on four-rooms-pond | M primitive steps/s (wasm, one core) |');
console.log('|---|---:|');
for (const set of ['A', 'A+H', 'A+L', 'H']) {
  // One untimed call first: V8 starts the module in its baseline compiler and swaps in
  // the optimised code of the big learning-loop function when its background compile
  // ends, which on a busy host can take longer than the timed rounds (the experiments,
  // which run for seconds to minutes, see the optimised code).
  kernel(`agent-${set}`, 'four-rooms-pond', 10);
  let best = 0;
  for (let round = 0; round < 5; round++) {
    const t = process.hrtime.bigint();
    const steps = kernel(`agent-${set}`, 'four-rooms-pond', 10);
    best = Math.max(best, steps / (Number(process.hrtime.bigint() - t) / 1e9));
  }
  console.log(`| ${set} | ${(best / 1e6).toFixed(1)} |`);
}

// The option-discovery methods (issue 20): the whole `discover` stage (its request read,
// demonstrations drawn for visits and diverse density, the options built, the JSON
// written), k = 4, as the CLI and a page would call it.
console.log('');
console.log('| discover, k = 4 | world | wasm ms |');
console.log('|---|---|---:|');
const methods = ['visits', 'diverse-density', 'betweenness', 'eigenoptions', 'covering'];
const discoverWorlds = [['four-rooms-pond', { preset: 'four-rooms-pond' }]];
if (big) discoverWorlds.push(['open 64²', { preset: 'open-room', size: [64, 64] }]);
for (const [name, world] of discoverWorlds) {
  for (const method of methods) {
    const req = JSON.stringify({ ...world, method });
    const ms = time(name === 'open 64²' ? 3000 : 300, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', req); });
    console.log(`| ${method} | ${name} | ${ms.toFixed(name === 'open 64²' ? 0 : 2)} |`);
  }
}
// Issue 33's tabular DDO (K = 4, EM to its tolerance or 100 iterations) on four rooms
// with 50 demonstrations, the size (target ≤ 50 ms).
{
  const req = JSON.stringify({ preset: 'four-rooms-wall', method: 'ddo', demos: { count: 50 } });
  const ms = time(300, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', req); });
  console.log(`| ddo, 50 demonstrations | four-rooms-wall | ${ms.toFixed(2)} |`);
  // Behavioural cloning, the same size (target ≤ 50 ms).
  const bc = JSON.stringify({ preset: 'four-rooms-wall', seed: 1, method: 'bc', demos: { count: 50 } });
  const msBc = time(300, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', bc); });
  console.log(`| bc, 50 demonstrations | four-rooms-wall | ${msBc.toFixed(2)} |`);
}
// Issue 33's DDO and behavioural cloning at 64² (target ≤ 2 s), with --big: the whole
// stage with its quality measures, as the comparison card asks for it, 50 demonstrations,
// seed 1, four rooms by walls / maze / open room.
if (big) {
  for (const method of ['ddo', 'bc']) {
    for (const [name, world] of [['four rooms 64²', { preset: 'four-rooms-wall' }], ['maze 64²', { preset: 'maze' }], ['open 64²', { preset: 'open-room' }]]) {
      const req = JSON.stringify({ ...world, size: [64, 64], seed: 1, method, quality: true, demos: { count: 50 } });
      const ms = time(3000, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', req); });
      console.log(`| ${method} with quality, 50 demonstrations | ${name} | ${ms.toFixed(0)} |`);
    }
  }
}
// Issue 33's compression skills (BPE, 10 merges, 4 macros) on 50 demonstrations (target
// ≤ 50 ms): the whole stage, the demonstrations drawn in it; and the stage on the same
// demonstrations given in the request (read from its JSON instead of drawn).
{
  const world = { preset: 'four-rooms-wall', seed: 1 };
  const req = JSON.stringify({ ...world, method: 'bpe', demos: { count: 50 } });
  const ms = time(300, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', req); });
  console.log(`| bpe, 50 demonstrations | four-rooms-wall | ${ms.toFixed(2)} |`);
  const demonstrations = JSON.parse(wasm.run('discover', req)).demonstrations;
  const given = JSON.stringify({ ...world, method: 'bpe', demonstrations });
  const msGiven = time(300, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', given); });
  console.log(`| bpe, 50 demonstrations given | four-rooms-wall | ${msGiven.toFixed(2)} |`);
}
// Issue 33's changepoint segmentation (hazard 0.05, β 4) on 50 demonstrations, seed 1,
// the whole stage: four rooms by walls (target ≤ 50 ms) and, with --big, open 64² and
// maze 64² (target ≤ 2 s).
{
  const cpWorlds = [['four-rooms-wall', { preset: 'four-rooms-wall' }]];
  if (big) {
    cpWorlds.push(['open 64²', { preset: 'open-room', size: [64, 64] }]);
    cpWorlds.push(['maze 64²', { preset: 'maze', size: [64, 64] }]);
  }
  for (const [name, world] of cpWorlds) {
    const req = JSON.stringify({ ...world, seed: 1, method: 'changepoint', demos: { count: 50 } });
    const ms = time(name === 'four-rooms-wall' ? 300 : 3000, (r) => { for (let i = 0; i < r; i++) wasm.run('discover', req); });
    console.log(`| changepoint, 50 demonstrations | ${name} | ${ms.toFixed(name === 'four-rooms-wall' ? 2 : 0)} |`);
  }
}
