// The page's World handle (the wasm export it edits grids through) under random and
// hostile calls: every call returns or throws an Error with a message; wasm never traps
// (a trap would be a panic, and would kill the page's module).
//   node tests/node/world.mjs <path/to/pkg-node/options_playground.js>
import { createRequire } from 'node:module';

const w = createRequire(import.meta.url)(process.argv[2]);
let x = 7; // xorshift32: a failure reproduces
const below = (n) => { x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0; return x % n; };
const NUMS = [0, 1, -1, 2, 3, 12, 13, 127, 128, 129, 2 ** 31, -(2 ** 31), 2 ** 32, 1e300, -1e300, NaN, Infinity, -Infinity, 0.5, 1e-300];
const num = () => NUMS[below(NUMS.length)];
const STRS = ['', 'G', '#', 'G.\n..', '...\n...', `G${'.'.repeat(200000)}`, 'G.#~\n....', 'four-rooms-pond', 'maze', 'open-room', 'nope', '\u0000', 'G\n.....\n..'];
const str = () => STRS[below(STRS.length)];
let world = w.World.fromPreset('four-rooms-pond', 0, 0, 0);
const ops = [
  ['setCell', () => world.setCell(num(), num(), num())],
  ['setCells', () => world.setCells(Array.from({ length: below(3) ? world.cells().length : below(400) }, () => below(4)))],
  ['setDestination', () => world.setDestination(num(), num())],
  ['resize', () => world.resize(num(), num())],
  ['setDynamics', () => world.setDynamics(num(), num(), num(), num(), num())],
  ['importAscii', () => world.importAscii(str())],
  ['loadPreset', () => world.loadPreset(str(), num() % 200, num() % 200, num())],
  ['values', () => world.values()], ['policy', () => world.policy()], ['optimal', () => world.optimal()],
  ['planInfo', () => world.planInfo()], ['stateCount', () => world.stateCount()], ['exportAscii', () => world.exportAscii()],
  ['fromAscii', () => { world = w.World.fromAscii(str()); }],
  ['fromPreset', () => { world = w.World.fromPreset(str(), num() % 200, num() % 200, num()); }],
];
const CALLS = 4000;
let ok = 0;
let refused = 0;
let longest = 0;
for (let i = 0; i < CALLS; i++) {
  const [name, op] = ops[below(ops.length)];
  try {
    op();
    ok++;
  } catch (e) {
    if (!(e instanceof Error) || e instanceof WebAssembly.RuntimeError || !e.message) {
      console.log(`FAIL call ${i} ${name}: ${e?.name} ${e?.message}`);
      process.exit(1);
    }
    longest = Math.max(longest, e.message.length);
    refused++;
  }
  if (w.hasPanicked()) {
    console.log(`FAIL call ${i} ${name}: the module panicked`);
    process.exit(1);
  }
}
// Messages stay readable: a 200 000-character paste is cut in them.
if (longest > 300) {
  console.log(`FAIL a message of ${longest} characters`);
  process.exit(1);
}
if (ok < CALLS / 5 || refused < CALLS / 5) {
  console.log(`FAIL the calls did not reach both outcomes: ${ok} returned, ${refused} refused`);
  process.exit(1);
}
console.log(`${CALLS} World calls: ${ok} returned, ${refused} refused with an Error (longest message ${longest} characters), no trap`);
