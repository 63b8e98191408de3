// The URL codec: round trips, the size targets of issue 5, and every malformed link.
// Every case runs on both codecs: the page's (the core's, src/link, in wasm, made as
// the page makes it: `LinkCodec.fromTable` of the page's table) and the independent
// reference (tests/js/codec.js, the page's former codec).
import { test as nodeTest } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { table } from './core-schema.mjs';
import { encodeState as encode, decodeState as decode, packCells, unpackCells, toBase64url, fromBase64url } from './codec.js';
import { WORLD_FIELDS } from '../../www/schema.js';

const pkg = fileURLToPath(new URL('../../target/pkg-node/options_playground.js', import.meta.url));
if (!existsSync(pkg)) throw new Error(`${pkg} is missing: run \`scripts/build-wasm.sh --node\` first (the page's codec is the core's, in wasm)`);
const { LinkCodec } = createRequire(import.meta.url)(pkg);
const pageCodec = LinkCodec.fromTable(table);
const CODECS = [
  ['the page\'s (core, wasm)', { encode: (s) => pageCodec.encode(s), decode: (f) => pageCodec.decode(f) }],
  ['the reference (tests/js/codec.js)', { encode: (s) => encode(table, s), decode: (f) => decode(table, f) }],
];
let codec = CODECS[0][1];
/** One test per codec. */
const test = (name, fn) => {
  for (const [label, c] of CODECS) nodeTest(`${name} [${label}]`, () => { codec = c; return fn(); });
};
const encodeState = (s) => codec.encode(s);
const decodeState = (f) => codec.decode(f);
/** A link either codec refused: an Error named LinkError (the core's is a JS Error with that name). */
const isLinkError = (e) => e instanceof Error && e.name === 'LinkError';
const defaultParams = () => table.defaults();
const PARAMS = table.params;
const LIMITS = table.limits;

// The shared test map (tests/data/README.md): four rooms, 13×13 with its outer walls.
const FOUR_ROOMS = readFileSync(new URL('../data/four-rooms.txt', import.meta.url), 'utf8').trim().split('\n');

function fourRooms(pond = true) {
  const cells = new Uint8Array(169);
  FOUR_ROOMS.forEach((row, r) => [...row].forEach((ch, c) => {
    const outer = r === 0 || c === 0 || r === 12 || c === 12;
    cells[r * 13 + c] = ch === '#' ? (pond && !outer ? 2 : 1) : 0;
  }));
  return { width: 13, height: 13, cells, destination: [1, 1], subgoals: [[3, 6], [6, 2], [7, 9], [10, 6]], handDemos: [], params: defaultParams() };
}

// A deterministic generator, so "hand-painted" grids are reproducible (xorshift32).
function rng(seed) {
  let x = seed >>> 0 || 1;
  return () => { x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0; return x / 2 ** 32; };
}

function painted(w, h, seed, density) {
  const rand = rng(seed);
  const cells = new Uint8Array(w * h);
  for (let i = 0; i < cells.length; i++) { const u = rand(); cells[i] = u < density ? 1 : u < 1.5 * density ? 2 : 0; }
  cells[0] = 0;
  return { width: w, height: h, cells, destination: [0, 0], subgoals: [], handDemos: [], params: defaultParams() };
}

function assertSameState(a, b) {
  assert.equal(b.width, a.width);
  assert.equal(b.height, a.height);
  assert.deepEqual([...b.cells], [...a.cells]);
  assert.deepEqual(b.destination, a.destination);
  assert.deepEqual(b.subgoals, a.subgoals);
  assert.deepEqual(b.handDemos, a.handDemos);
  assert.deepEqual(b.params, a.params);
}

const rejects = (fragment, pattern) => assert.throws(() => decodeState(fragment), (e) => isLinkError(e) && pattern.test(e.message), `fragment ${fragment.slice(0, 60)}`);

test('parameter keys are unique and never clash with the world fields', () => {
  const keys = PARAMS.map((p) => p.key);
  assert.equal(new Set(keys).size, keys.length);
  for (const k of keys) assert.ok(!WORLD_FIELDS.includes(k), `parameter key ${k} clashes with a world field`);
  for (const p of PARAMS) assert.doesNotThrow(() => decodeState(encodeState({ ...fourRooms(), params: defaultParams() })), p.name);
});

test('base64url round trips every length and byte value', () => {
  for (let n = 0; n < 40; n++) {
    const bytes = Uint8Array.from({ length: n }, (_, i) => (i * 97 + n * 31) & 255);
    assert.deepEqual([...fromBase64url(toBase64url(bytes))], [...bytes]);
  }
  const all = Uint8Array.from({ length: 256 }, (_, i) => i);
  assert.deepEqual([...fromBase64url(toBase64url(all))], [...all]);
  // The same text as Node's own base64url (RFC 4648 §5, no padding).
  for (let n = 0; n < 40; n++) {
    const bytes = Uint8Array.from({ length: n }, (_, i) => (i * 151 + n * 7) & 255);
    assert.equal(toBase64url(bytes), Buffer.from(bytes).toString('base64url'));
  }
});

test('cell packing round trips in both modes', () => {
  const uniform = new Uint8Array(500).fill(1);
  assert.equal(packCells(uniform)[0], 1, 'a uniform grid uses run lengths');
  assert.deepEqual([...unpackCells(packCells(uniform), 500)], [...uniform]);
  const noisy = painted(31, 17, 7, 0.4).cells;
  assert.equal(packCells(noisy)[0], 0, 'a noisy grid uses 2-bit packing');
  assert.deepEqual([...unpackCells(packCells(noisy), noisy.length)], [...noisy]);
});

test('the four-rooms default round trips and fits in 200 characters', () => {
  const s = fourRooms();
  const text = encodeState(s);
  assert.ok(text.length <= 200, `four-rooms default is ${text.length} characters: ${text}`);
  assertSameState(s, decodeState('#' + text));
});

test('a hand-painted 64×64 grid fits in 2000 characters, whatever its density', () => {
  for (const [seed, density] of [[1, 0.5], [2, 0.3], [3, 0.1], [4, 0.66]]) {
    const s = painted(64, 64, seed, density);
    const text = encodeState(s);
    assert.ok(text.length <= 2000, `64×64 at density ${density}: ${text.length} characters`);
    assertSameState(s, decodeState(text));
  }
});

test('every parameter survives a round trip at a non-default value', () => {
  const s = fourRooms(false);
  for (const p of PARAMS) {
    const v = p.type === 'int' ? p.max : p.type === 'float' ? p.min + (p.max - p.min) / 3
      : p.type === 'bool' ? !p.def : p.type === 'enum' ? p.options.find((o) => o !== p.def) : [p.options[p.options.length - 1]];
    s.params[p.name] = v;
  }
  s.params.seed = LIMITS.maxSeed;
  s.handDemos = [{ start: [1, 1], actions: [1, 1, 2, 2, 2, 0] }, { start: [11, 11], actions: [3] }];
  const back = decodeState(encodeState(s));
  assertSameState(s, back);
  assert.equal(back.params.seed, 2 ** 53 - 1);
});

test('a 128×128 grid round trips under the fragment limit', () => {
  const s = painted(128, 128, 9, 0.45);
  const text = encodeState(s);
  assert.ok(text.length < LIMITS.maxFragment);
  assertSameState(s, decodeState(text));
});

test('an empty fragment means no state', () => {
  assert.equal(decodeState(''), null);
  assert.equal(decodeState('#'), null);
});

test('malformed links are refused with a message that says what is wrong', () => {
  const good = encodeState(fourRooms());
  const g = /g=[^&]*/.exec(good)[0];
  rejects('#v2&' + good.slice(3), /format v2; this page reads format v1/);
  rejects('#hello', /not an Options Playground link/);
  rejects('#v1&g=13.13.AB*C&d=1.1', /not base64url/);
  rejects('#v1&g=13.13.ABCDE&d=1.1', /truncated/);
  rejects('#v1&g=10000.10000.AA&d=1.1', /10000×10000 is not allowed/);
  rejects('#v1&g=1.5.AA&d=0.0', /1×5 is not allowed/);
  rejects('#v1&g=13.13.AAAA&d=1.1', /runs cover|packed cells/);
  rejects('#v1&d=1.1', /no grid/);
  rejects(`#v1&${g}`, /no destination/);
  rejects(`#v1&${g}&d=0.0`, /destination \(0,0\) is on a wall/);
  rejects(`#v1&${g}&d=20.1`, /outside the 13×13 grid/);
  rejects(`#v1&${g}&d=1.1&h=3.6_3.6`, /listed twice/);
  rejects(`#v1&${g}&d=1.1&h=0.0`, /subgoal \(0,0\) is on a wall/);
  rejects(`#v1&${g}&d=1.1&p=NaN`, /not a number/);
  rejects(`#v1&${g}&d=1.1&p=Infinity`, /not a number/);
  rejects(`#v1&${g}&d=1.1&p=1.5`, /P\(intended move\) must be a number from 0 to 1 \(it is 1\.5\)/);
  rejects(`#v1&${g}&d=1.1&tr=0`, /Runs must be a whole number from 1 to 10000/);
  rejects(`#v1&${g}&d=1.1&tr=2.5`, /not an integer/);
  rejects(`#v1&${g}&d=1.1&s=9007199254740992`, /Seed must be a whole number/);
  rejects(`#v1&${g}&d=1.1&ok=loose`, /Consistency must be one of tied, strict/);
  rejects(`#v1&${g}&d=1.1&ts=A,Z`, /Option sets must be one or more of A, H/);
  rejects(`#v1&${g}&d=1.1&ts=`, /Option sets: tick at least one/);
  rejects(`#v1&${g}&d=1.1&vh=yes`, /must be 0 or 1/);
  rejects(`#v1&${g}&d=1.1&__proto__=1`, /unknown field "__proto__"/);
  rejects(`#v1&${g}&d=1.1&constructor=1`, /unknown field "constructor"/);
  rejects(`#v1&${g}&d=1.1&toString=1`, /unknown field "toString"/);
  // A long list gives a one-line message, not the list.
  assert.throws(() => decodeState(`#v1&${g}&d=1.1&ts=${Array(5000).fill('A').join(',')}`), (e) => isLinkError(e) && e.message.length < 400);
  rejects(`#v1&${g}&d=1.1&zz=1`, /unknown field "zz"/);
  rejects(`#v1&${g}&d=1.1&s=1&s=2`, /appears twice/);
  rejects(`#v1&${g}&d=1.1&junk`, /without a name or value/);
  rejects(`#v1&${g}&d=1.1&hd=1.1.3.AAA`, /3 moves need 1 bytes, the link has 2/);
  rejects(`#v1&${g}&d=1.1&hd=1.1.1.AA`, /move 1 \(0,1\) is on a wall/); // N from (1,1) hits the outer wall
  rejects(`#v1&${g}&d=1.1&hd=1.1.99999999.A`, /expected row.col.steps.moves/);
  rejects('#v1&g=13.13.%zz&d=1.1', /broken %-escape/);
});

test('a 1 MB fragment is refused at once, before any parsing', () => {
  const huge = '#v1&g=13.13.' + 'A'.repeat(1 << 20);
  rejects(huge, /characters long; the limit is/);
  // Before any parsing (not a timing: these machines are shared): a broken escape, a
  // wrong version and an unknown key, each refused by name in a short link, give way to
  // the length in a long one.
  for (const bad of ['#v1&g=13.13.%zz&d=1.1', '#v9&g=13.13.A', '#v1&zz=1&g=13.13.A']) {
    assert.throws(() => codec.decode(bad), (e) => !/characters long/.test(e.message), bad);
    rejects(bad + '&x=' + 'A'.repeat(1 << 20), /characters long; the limit is/);
  }
});

test('hostile run lengths cannot allocate past the grid', () => {
  // One run claiming 2^34 cells.
  const bytes = Uint8Array.from([1, 0xff, 0xff, 0xff, 0xff, 0x7f]);
  rejects(`#v1&g=13.13.${toBase64url(bytes)}&d=1.1`, /more than the 169 cells|too large/);
  const endless = Uint8Array.from([1, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80]);
  rejects(`#v1&g=13.13.${toBase64url(endless)}&d=1.1`, /too large|truncated/);
});

test('decoding random garbage never throws anything but LinkError', () => {
  const rand = rng(123);
  const alphabet = 'v1&=.g_dh,ABCxyz09-%#';
  const base = encodeState(fourRooms());
  for (let i = 0; i < 3000; i++) {
    let t;
    if (i % 2) {
      t = Array.from({ length: 1 + Math.floor(rand() * 60) }, () => alphabet[Math.floor(rand() * alphabet.length)]).join('');
    } else {
      const k = Math.floor(rand() * base.length);
      t = base.slice(0, k) + alphabet[Math.floor(rand() * alphabet.length)] + base.slice(k + 1 + Math.floor(rand() * 3));
    }
    try { decodeState(t); } catch (e) { assert.ok(isLinkError(e), `${t}: ${e}`); }
  }
});

test('the shown option sets and the paper switch survive a link, spaces escaped or not', () => {
  const s = fourRooms();
  s.params.sets = ['A', 'L', 'L shown', 'A+L shown'];
  s.params.paper_switches = true;
  const text = encodeState(s);
  for (const t of [text, text.replace(/ /g, '%20'), encodeURI(text)]) {
    const back = decodeState(t);
    assert.deepEqual(back.params.sets, ['A', 'L', 'L shown', 'A+L shown']);
    assert.equal(back.params.paper_switches, true);
  }
});

test('the moves come from the core: N, S, E, W as (Δrow, Δcol)', () => {
  assert.deepEqual(table.moves, [[-1, 0], [1, 0], [0, 1], [0, -1]]);
});

// Links the page wrote before its sets, presets and methods came from the core's schema
// (fragments as they were, and what each says): they must open exactly as before, and the
// page writes the same text for the same state.
const G = 'g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&h=3.6_6.2_7.9_10.6';
const WRITTEN = [
  [`v1&${G}`, {}],
  [`v1&${G}&p=0.8&ga=0.9&rf=-1&rp=-20&rd=500&s=99&dn=7&dc=500&dt=random&oc=20&ok=strict&ot=lowest&os=exact&ob=1000&oe=2.5&om=3&on=drop&oK=3&ts=A,L,A+L,L shown,A+L shown,V,A+E&tr=5&te=77&ta=0.3&tx=0.2&tc=900&tm=0&ti=0&tI=1&tw=7&mk=6&mi=reach&ps=1&pm=1`, {
    p_intended: 0.8, gamma: 0.9, r_free: -1, r_pond: -20, r_dest: 500, seed: 99, demo_count: 7, demo_cap: 500, demo_ties: 'random', c: 20, consistency: 'strict', tie_break: 'lowest', set: 'exact', exact_budget: 1000, eps: 2.5, min_points: 3, noise: 'drop', k: 3, sets: ['A', 'L', 'A+L', 'L shown', 'A+L shown', 'V', 'A+E'], repetitions: 5, episodes: 77, alpha: 0.3, epsilon: 0.2, cap: 900, smdp: false, intra: false, interruption: true, window: 7, method_k: 6, method_initiation: 'reach', paper_switches: true, paper_methods: true,
  }],
  [`v1&${G}&hd=9.2.4.Wg&du=hand&ts=A,L shown`, { demo_use: 'hand', sets: ['A', 'L shown'] }],
  [`v1&${G}&pr=maze&ms=123&ts=A,H,L,R,A+H,A+L,A+R,L shown,A+L shown,V,A+V,DD,A+DD,B,A+B,E,A+E,C,A+C&mv=E&pm=1&va=0`, {
    preset: 'maze', maze_seed: 123, sets: ['A', 'H', 'L', 'R', 'A+H', 'A+L', 'A+R', 'L shown', 'A+L shown', 'V', 'A+V', 'DD', 'A+DD', 'B', 'A+B', 'E', 'A+E', 'C', 'A+C'], method_view: 'E', paper_methods: true, show_arrows: false,
  }],
  [`v1&${G}&pr=four-rooms-wall&ts=A,R,L shown,A+L shown,DD,A+C&mv=L`, { preset: 'four-rooms-wall', sets: ['A', 'R', 'L shown', 'A+L shown', 'DD', 'A+C'], method_view: 'L' }],
];

test('every link the page has written opens as it did, and is written back the same', () => {
  for (const [fragment, params] of WRITTEN) {
    const s = decodeState(fragment);
    assert.deepEqual(s.params, { ...defaultParams(), ...params }, fragment.slice(-60));
    assert.equal(encodeState(s), fragment);
  }
  const hand = decodeState(WRITTEN[2][0]);
  assert.deepEqual(hand.handDemos, [{ start: [9, 2], actions: [2, 2, 1, 1] }]);
});

test("the option sets keep the order links list them in: the core's, the shown sets after its own seven", () => {
  // The order the page has always written `ts` in (a link lists its sets in it, and a
  // request sends them in it); the core's schema lists its sets in its request order.
  assert.deepEqual(table.byName.sets.options, ['A', 'H', 'L', 'R', 'A+H', 'A+L', 'A+R', 'L shown', 'A+L shown', 'V', 'A+V', 'DD', 'A+DD', 'B', 'A+B', 'E', 'A+E', 'C', 'A+C', 'EX', 'A+EX', 'BC', 'A+BC', 'DDO', 'A+DDO', 'CP', 'A+CP', 'BPE', 'A+BPE']);
  assert.deepEqual(table.byName.sets.def, ['A', 'H', 'L', 'A+H', 'A+L']);
  // A link with the sets in another order opens in this one.
  assert.deepEqual(decodeState(`v1&${G}&ts=A+C,L shown,A`).params.sets, ['A', 'L shown', 'A+C']);
});

test('the presets, methods and size limits in links are the core\'s', async () => {
  const { coreSchema } = await import('./core-schema.mjs');
  assert.deepEqual(table.byName.preset.options, [...coreSchema.presets.map((x) => x.name), 'custom']);
  assert.deepEqual(table.byName.method_view.options, ['none', 'H', 'L', ...coreSchema.methods.filter((m) => m.set).map((m) => m.set)]);
  assert.equal(table.limits.minSide, coreSchema.grid.min_side);
  assert.equal(table.limits.maxSide, coreSchema.grid.max_side);
  const g = (w, h) => `v1&g=${w}.${h}.${toBase64url(packCells(new Uint8Array(w * h)))}&d=0.0`;
  assert.equal(decodeState(g(coreSchema.grid.max_side, 2)).width, coreSchema.grid.max_side);
  rejects(g(coreSchema.grid.max_side + 1, 2), /not allowed: width and height must each be between 2 and 128/);
  rejects(g(2, coreSchema.grid.min_side - 1), /not allowed/);
});

test('the picked test goals (tg) and the protocol survive a link; a link without them opens with none', () => {
  const s = { ...fourRooms(), testGoals: [[3, 9], [10, 10]] };
  Object.assign(s.params, { protocol: 'switch', switch_episode: 30, level: 0.9 });
  const text = encodeState(s);
  assert.match(text, /&tg=3\.9_10\.10&.*pt=switch&se=30&il=0\.9/);
  const back = decodeState(text);
  assertSameState(s, back);
  assert.deepEqual(back.testGoals, [[3, 9], [10, 10]]);
  assert.deepEqual(decodeState(encodeState(fourRooms())).testGoals, []);
  const g = text.split('&').find((x) => x.startsWith('g='));
  rejects(`#v1&${g}&d=1.1&tg=0.0`, /^test goal \(0,0\) is on a wall$/);
  rejects(`#v1&${g}&d=1.1&tg=13.2`, /^test goal \(13,2\) is outside the 13×13 grid$/);
  rejects(`#v1&${g}&d=1.1&tg=3.3_3.3`, /^test goal \(3,3\) is listed twice$/);
  rejects(`#v1&${g}&d=1.1&tg=${Array(65).fill('1.1').join('_')}`, /^the link has 65 test goals; the limit is 64$/);
});

test('the waypoints (wp) survive a link in their order; a link without them opens with none', () => {
  const s = { ...fourRooms(), waypoints: [[10, 6], [6, 2], [3, 6]] };
  const text = encodeState(s);
  assert.match(text, /&wp=10\.6_6\.2_3\.6(&|$)/);
  const back = decodeState(text);
  assertSameState(s, back);
  assert.deepEqual(back.waypoints, [[10, 6], [6, 2], [3, 6]]);
  assert.deepEqual(decodeState(encodeState(fourRooms())).waypoints, []);
  assert.doesNotMatch(encodeState(fourRooms()), /wp=/);
  const g = text.split('&').find((x) => x.startsWith('g='));
  // The core's limit (its demos.waypoints list), not a number of the page's own.
  assert.equal(LIMITS.maxWaypoints, 16);
  rejects(`#v1&${g}&d=1.1&wp=0.0`, /^waypoint \(0,0\) is on a wall$/);
  rejects(`#v1&${g}&d=1.1&wp=13.2`, /^waypoint \(13,2\) is outside the 13×13 grid$/);
  rejects(`#v1&${g}&d=1.1&wp=3.3_3.3`, /^waypoint \(3,3\) is listed twice$/);
  rejects(`#v1&${g}&d=1.1&wp=${Array(17).fill('1.1').join('_')}`, /^the link has 17 waypoints; the limit is 16$/);
  rejects(`#v1&${g}&d=1.1&wp=3`, /^waypoint: "3" should be row\.col$/);
  // The destination is the core's to refuse (its message names demos.waypoints[i]).
  assert.deepEqual(decodeState(`#v1&${g}&d=1.1&wp=1.1`).waypoints, [[1, 1]]);
});

nodeTest("the page's codec refuses a table it cannot use, naming what is missing", () => {
  assert.throws(() => LinkCodec.fromTable({}), /the page's table has no params/);
  assert.throws(() => LinkCodec.fromTable(null), /the page's table has no params/);
  const params = table.params.map((p) => ({ ...p }));
  params[3].type = 'complex';
  assert.throws(() => LinkCodec.fromTable({ ...table, params }), /the page's table has no known type/);
  assert.throws(() => LinkCodec.fromTable({ ...table, limits: { ...table.limits, maxFragment: -1 } }), /maxFragment/);
  assert.throws(() => LinkCodec.fromTable({ ...table, moves: table.moves.slice(0, 3) }), /four moves/);
  const def = table.params.map((p) => ({ ...p }));
  const k = def.findIndex((p) => p.type === 'int');
  def[k].def = 'ten';
  assert.throws(() => LinkCodec.fromTable({ ...table, params: def }), new RegExp(`${def[k].label}.*not a value of type int`));
});
