// The link codec everywhere: the reference tests/js/codec.js (the page's former codec),
// the core's codec natively (`options-playground link decode -`) and in wasm under Node
// (`LinkCodec.fromTable`, made as the page makes its codec, www/link.js) over one
// corpus of links, which must give the same state or the same message in all three.
//   node tests/node/link.mjs <options-playground> <pkg-node/options_playground.js>
//   node tests/node/link.mjs <options-playground> --write FILE   (the corpus and the
//        reference's results only, for the Python tests)
// The corpus: the page's own links (its encoder over many varied states, each as written,
// with `#`, %-escaped and encodeURI'd), the links the page wrote before (tests/js), the
// malformed links of tests/js/codec.test.mjs and tests/e2e/resilience.mjs, and seeded
// mutations and garbage. The tables must agree too: the core's declarations of the
// page's parameters (src/link/table.rs) against www/schema.js's, field by field.
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { readFileSync, writeFileSync } from 'node:fs';
import assert from 'node:assert/strict';
import { pageSchema } from '../../www/schema.js';
import { encodeState, decodeState, toBase64url } from '../js/codec.js';
import { asciiRows, makeRequests } from '../../www/requests.js';

const [bin, pkg, out] = process.argv.slice(2);
if (!bin || !pkg) throw new Error('usage: node tests/node/link.mjs <options-playground> <pkg-node/options_playground.js | --write FILE>');
const coreSchema = JSON.parse(execFileSync(bin, ['schema'], { input: '{}' }).toString());
const table = pageSchema(coreSchema);

// xorshift32, so every corpus is the same.
let x = 20261224;
const rand = () => { x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0; return x / 2 ** 32; };
const below = (n) => Math.floor(rand() * n);
const pick = (a) => a[below(a.length)];

/** A random value of parameter `p`, in range mostly, at its edges often. */
function value(p) {
  switch (p.type) {
    case 'int': return pick([p.min, p.max, p.def, p.min + below(Math.min(p.max - p.min, 1e6) + 1), Math.floor(p.min + rand() * (p.max - p.min))]);
    case 'float': {
      const lo = p.min === -Number.MAX_VALUE ? -1e6 : p.min;
      const hi = p.max === Number.MAX_VALUE ? 1e6 : p.max;
      const v = pick([lo, hi, lo + rand() * (hi - lo), Number((lo + rand() * (hi - lo)).toPrecision(1 + below(4))), lo + (hi - lo) * 1e-7, p.def, 1e21, -1e21, 1.5e-7, -0]);
      try { return table.byName[p.name] && checkOk(p, v) ? v : p.def; } catch { return p.def; }
    }
    case 'bool': return rand() < 0.5;
    case 'enum': return pick(p.options);
    default: {
      const some = p.options.filter(() => rand() < 0.3);
      return some.length ? some : [pick(p.options)];
    }
  }
}
const checkOk = (p, v) => Number.isFinite(v) && v >= p.min && v <= p.max && !(p.minOpen && v === p.min) && !(p.maxOpen && v === p.max);

/** A random page state: a painted grid, a destination, subgoals H, walks drawn by hand. */
function state() {
  const side = () => pick([2, 3, 5, 13, 13, 17, 32, 64, 127, 128, 2 + below(60)]);
  const [width, height] = [side(), side()];
  const density = pick([0, 0.05, 0.2, 0.4, 0.66, 0.9]);
  const cells = new Uint8Array(width * height);
  for (let i = 0; i < cells.length; i++) { const u = rand(); cells[i] = u < density ? 1 : u < 1.4 * density ? 2 : 0; }
  const open = [...cells.keys()].filter((i) => cells[i] !== 1);
  if (!open.length) { cells[0] = 0; open.push(0); }
  const rc = (i) => [Math.floor(i / width), i % width];
  const destination = rc(pick(open));
  const subgoals = [...new Set(Array.from({ length: pick([0, 0, 1, 4, 12]) }, () => pick(open)))].map(rc);
  const handDemos = [];
  for (let k = pick([0, 0, 1, 3]); k > 0; k--) {
    let [r, c] = rc(pick(open));
    const start = [r, c];
    const actions = [];
    for (let n = 1 + below(pick([3, 40, 300])); n > 0; n--) {
      const a = below(4);
      const [nr, nc] = [r + table.moves[a][0], c + table.moves[a][1]];
      if (nr < 0 || nc < 0 || nr >= height || nc >= width || cells[nr * width + nc] === 1) continue;
      [r, c] = [nr, nc];
      actions.push(a);
    }
    if (actions.length) handDemos.push({ start, actions });
  }
  const testGoals = [...new Set(Array.from({ length: pick([0, 0, 0, 1, 2, 8]) }, () => pick(open)))].map(rc);
  const waypoints = [...new Set(Array.from({ length: pick([0, 0, 0, 1, 2, 16]) }, () => pick(open)))].map(rc);
  const params = table.defaults();
  for (const p of table.params) if (rand() < 0.3) params[p.name] = value(p);
  return { width, height, cells, destination, subgoals, handDemos, testGoals, waypoints, params };
}

// The links the page wrote before (tests/js/codec.test.mjs, WRITTEN).
const G = 'g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&h=3.6_6.2_7.9_10.6';
const written = [
  `v1&${G}`,
  `v1&${G}&p=0.8&ga=0.9&rf=-1&rp=-20&rd=500&s=99&dn=7&dc=500&dt=random&oc=20&ok=strict&ot=lowest&os=exact&ob=1000&oe=2.5&om=3&on=drop&oK=3&ts=A,L,A+L,L shown,A+L shown,V,A+E&tr=5&te=77&ta=0.3&tx=0.2&tc=900&tm=0&ti=0&tI=1&tw=7&mk=6&mi=reach&ps=1&pm=1`,
  `v1&${G}&hd=9.2.4.Wg&du=hand&ts=A,L shown`,
  `v1&${G}&pr=maze&ms=123&ts=A,H,L,R,A+H,A+L,A+R,L shown,A+L shown,V,A+V,DD,A+DD,B,A+B,E,A+E,C,A+C&mv=E&pm=1&va=0`,
  `v1&${G}&pr=four-rooms-wall&ts=A,R,L shown,A+L shown,DD,A+C&mv=L`,
  `v1&${G}&ts=A+C,L shown,A`,
];
// The malformed links of tests/js/codec.test.mjs and tests/e2e/resilience.mjs.
const g = /g=[^&]*/.exec(G)[0];
const bad = [
  // Test goals (tg): on a wall, outside, twice, too many, malformed; a protocol or draw not allowed.
  `#v1&${g}&d=1.1&tg=0.0`, `#v1&${g}&d=1.1&tg=13.2`, `#v1&${g}&d=1.1&tg=3.3_3.3`, `#v1&${g}&d=1.1&tg=${Array(65).fill('1.1').join('_')}`,
  `#v1&${g}&d=1.1&tg=3`, `#v1&${g}&d=1.1&tg=3.3_`,
  // Waypoints (wp): on a wall, outside, twice, too many, malformed, empty.
  `#v1&${g}&d=1.1&wp=0.0`, `#v1&${g}&d=1.1&wp=13.2`, `#v1&${g}&d=1.1&wp=3.3_3.3`, `#v1&${g}&d=1.1&wp=${Array(17).fill('1.1').join('_')}`,
  `#v1&${g}&d=1.1&wp=3`, `#v1&${g}&d=1.1&wp=3.3_`, `#v1&${g}&d=1.1&wp=`, `#v1&${g}&d=1.1&wp=3.3&wp=4.4`, `#v1&${g}&d=1.1&pt=room`, `#v1&${g}&d=1.1&gk=65`, `#v1&${g}&d=1.1&il=1`, `#v1&${g}&d=1.1&se=-1`,
  '#v2&' + written[0].slice(3), '#hello', '#v1&g=13.13.AB*C&d=1.1', '#v1&g=13.13.ABCDE&d=1.1', '#v1&g=10000.10000.AA&d=1.1',
  '#v1&g=1.5.AA&d=0.0', '#v1&g=13.13.AAAA&d=1.1', '#v1&d=1.1', `#v1&${g}`, `#v1&${g}&d=0.0`, `#v1&${g}&d=20.1`,
  `#v1&${g}&d=1.1&h=3.6_3.6`, `#v1&${g}&d=1.1&h=0.0`, `#v1&${g}&d=1.1&p=NaN`, `#v1&${g}&d=1.1&p=Infinity`, `#v1&${g}&d=1.1&p=1.5`,
  `#v1&${g}&d=1.1&tr=0`, `#v1&${g}&d=1.1&tr=2.5`, `#v1&${g}&d=1.1&s=9007199254740992`, `#v1&${g}&d=1.1&ok=loose`,
  `#v1&${g}&d=1.1&ts=A,Z`, `#v1&${g}&d=1.1&ts=`, `#v1&${g}&d=1.1&vh=yes`, `#v1&${g}&d=1.1&__proto__=1`,
  `#v1&${g}&d=1.1&constructor=1`, `#v1&${g}&d=1.1&toString=1`, `#v1&${g}&d=1.1&ts=${Array(5000).fill('A').join(',')}`,
  `#v1&${g}&d=1.1&zz=1`, `#v1&${g}&d=1.1&s=1&s=2`, `#v1&${g}&d=1.1&junk`, `#v1&${g}&d=1.1&hd=1.1.3.AAA`, `#v1&${g}&d=1.1&hd=1.1.1.AA`,
  `#v1&${g}&d=1.1&hd=1.1.99999999.A`, '#v1&g=13.13.%zz&d=1.1', `#v1&g=13.13.${'A'.repeat(1 << 20)}`,
  `#v1&g=13.13.${toBase64url(Uint8Array.from([1, 0xff, 0xff, 0xff, 0xff, 0x7f]))}&d=1.1`,
  `#v1&g=13.13.${toBase64url(Uint8Array.from([1, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80]))}&d=1.1`,
  '#v9&g=13.13.AA&d=1.1', '#v1&g=13.13.A*B!&d=1.1', '#v1&g=10000.10000.AAAA&d=1.1', `#v1&${g}&d=1.1`.slice(0, 30),
  // Beyond the page's tests: numbers JavaScript reads its own way, text it slices by
  // UTF-16 units, escapes and line terminators.
  '', '#', '##v1', `#v1&${g}&d=1.1&p=.5`, `#v1&${g}&d=1.1&p=1.`, `#v1&${g}&d=1.1&p=-0`, `#v1&${g}&d=1.1&p=1e-400`, `#v1&${g}&d=1.1&rf=1e400`,
  `#v1&${g}&d=1.1&rf=-1E+2`, `#v1&${g}&d=1.1&rf=0.1000000000000000055511151231257827`, `#v1&${g}&d=1.1&rf=2.2250738585072011e-308`,
  `#v1&${g}&d=1.1&rf=4.9e-324`, `#v1&${g}&d=1.1&rf=2.4703282292062328e-324`, `#v1&${g}&d=1.1&rf=1e+99999999999999999`, `#v1&${g}&d=1.1&rf=-1e-99999999999999999`,
  `#v1&${g}&d=1.1&rf=179769313486231580793728971405301e276`, `#v1&${g}&d=1.1&rf=9007199254740993`, `#v1&${g}&d=1.1&rf=.0000000000000000000000000000001`, `#v1&${g}&d=1.1&rf=1.e2`, `#v1&${g}&d=1.1&rf=0x10`, `#v1&${g}&d=1.1&rf=${'1'.repeat(33)}`, `#v1&${g}&d=1.1&s=-0`,
  `#v1&${g}&d=1.1&s=0000000000000001`, `#v1&${g}&d=1.1&s=99999999999999999`, `#v1&${g}&d=1.1&s=9999999999999999`, `#v1&${g}&d=1.1&tr=-5`,
  `#v1&${g}&d=1.1&ok=%F0%9F%98%80${'x'.repeat(70)}`, `#v1&${g}&d=1.1&ok=${'😀'.repeat(40)}`, `#v1&${g}&d=1.1&ok="\\\t\u0001`,
  `#v1&${g}&d=1.1&ts=${'😀'.repeat(40)}`, `#v1&${g}&d=1.1&ts=A,A`, `#v1&${g}&d=1.1&ts=A%2CL`, `#v1&${g}&d=1.1%26s=5`, `#v1&${g}&d=1.1&%F0%9F%98%80=1`,
  `#v1&${g}&d=1.1&s=%E0%80%80`, `#v1&${g}&d=1.1&s=%ED%A0%80`, `#v1&${g}&d=1.1&s=%C3`, `#v1&${g}&d=1.1&s=%`, `#v1&${g}&d=1.1&s=%4`,
  `#v1&g=13.13.AB\u2028C&d=1.1`, `#v1&g=13.13.AB\nC&d=1.1`, `#v1&${g}&d=1.1&ok=a\rb`, `#v1&g=13.13.A😀B&d=1.1`, `#v1&g=13.13.A😀&d=1.1`, `#v1&${g}&d=1.😀`, `#v1&${g}&d=%F0%9F%98%80${'1'.repeat(30)}`,
  '#v1&g=2.2.AA&d=0.0', '#v1&g=2.2.AP8&d=0.0', '#v1&g=2.2.AQ&d=0.0', '#v1&g=2.2.AQo&d=0.0', '#v1&g=2.2.Ag&d=0.0', '#v1&g=2.2.AAB&d=0.0',
  '#v1&g=2.2.AAF&d=0.0', `#v1&g=128.128.${toBase64url(Uint8Array.from([1, 0xfe, 0xff, 0x02]))}&d=0.0`, '#v1&g=2.2.AQk&d=0.0&hd=0.0.2.Dw',
  `#v1&${g}&d=1.1&hd=1.1.0.`, `#v1&${g}&d=1.1&hd=1.1.5000.${'A'.repeat(1667)}`, `#v1&${g}&d=1.1&hd=${Array(33).fill('1.1.1.Cg').join(',')}`,
  `#v1&${g}&d=1.1&h=${Array(257).fill('1.1').join('_')}`, `#v1&${g}&d=1.1&h=`, `#v1&${g}&d=1.1&hd=`, `#v1&${g}&d=1.1&h=1.1_`,
  `#v1&${g}&d=1.1&=5`, `#v1&${g}&d=1.1&&`, `#v1&${g}&d=1.1&s==5`, 'v0000001&g=2.2.AAA&d=0.0', 'v1234567', 'V1&g=2.2.AAA&d=0.0',
  `#v1&${g}&d=01.0001`, `#v1&${g}&d=1.12345`, `#v1&${g}&d=1.1.1`, `#v1&g=0013.13.${g.slice(8)}&d=1.1`, `#v1&g=1234567890.2.AA&d=0.0`,
];

const corpus = [];
const seen = new Set();
const add = (f) => { if (!seen.has(f)) { seen.add(f); corpus.push(f); } };
// Links whose requests need results first: hand-drawn and generated demonstrations
// together, shown sets, the paper view with the page's settings, sets that cannot run.
const needs = [
  `v1&${G}&hd=9.2.4.Wg,11.11.3.DA&du=both&ts=A,L shown,A+L shown&s=5`,
  `v1&${G}&du=both&ts=A+L shown&ps=1&ta=0.3&pm=1`,
  `v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&ts=H`,
  `v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&ts=H,L shown&oK=1&dn=1`,
  // The transfer protocols (issue 29): held-out on picked and drawn goals, a switch on a
  // picked and a drawn goal, and the goals of a protocol that does not read them.
  `v1&${G}&tg=3.9_10.10&ts=A,A+L&pt=held-out&il=0.9`,
  `v1&${G}&tg=3.9&pt=held-out&gf=drawn&gk=5`,
  `v1&${G}&tg=3.9_10.10&ts=A,A+L&tr=6&te=60&pt=switch&se=30`,
  `v1&${G}&pt=switch&gf=drawn&se=0`,
  `v1&${G}&tg=3.9&se=30&gk=2`,
  // The waypoint expert (issue 33): its cells in the demos, learn-options and experiment
  // requests; with hand-drawn demonstrations and both; on the destination (the core
  // refuses it, the link carries it); with a shown set.
  `v1&${G}&wp=10.6_6.2`,
  `v1&${G}&wp=10.6_6.2&hd=9.2.4.Wg&du=both&ts=A,L shown,A+L shown`,
  `v1&${G}&wp=7.9&du=hand&hd=9.2.4.Wg`,
  `v1&${G}&wp=1.1_3.6&tg=3.9&pt=held-out`,
];
for (const f of [...written, ...needs, ...bad]) add(f);
for (let i = 0; i < 400; i++) {
  const text = encodeState(table, state());
  add(text);
  if (i % 4 === 0) add(`#${text}`);
  if (i % 4 === 1) add(text.replace(/ /g, '%20'));
  if (i % 4 === 2) add(encodeURI(text));
}
// Mutations of the page's links and garbage, as tests/js/codec.test.mjs draws them.
const alphabet = 'v1&=.g_dh,ABCxyz09-%#~+ 😀é\u2028';
const links = [...corpus.slice(0, written.length), ...corpus.slice(-300)];
for (let i = 0; i < 3000; i++) {
  let t;
  if (i % 3 === 0) {
    t = Array.from({ length: 1 + below(60) }, () => pick([...alphabet])).join('');
  } else {
    const base = pick(links);
    const k = below(base.length);
    t = base.slice(0, k) + pick([...alphabet]) + base.slice(k + 1 + below(3));
  }
  add(t);
}

// One difference is allowed, and only this one: a message that cuts a value at its 57th
// UTF-16 unit, through a surrogate pair (`… (it is 😀😀…\ud83d…)`), holds the lone half
// in the page's text and U+FFFD in the core's (Rust text is always well-formed Unicode).
const wellFormed = (e) => (e.message ?? String(e)).toWellFormed();

/** The page's result for a fragment, in the core's JSON form (`link decode -`). */
function jsResult(f) {
  try {
    const s = decodeState(table, f);
    if (!s) return { state: null };
    return {
      state: {
        width: s.width, height: s.height, cells: [...s.cells], map: asciiRows(s), destination: s.destination, subgoals: s.subgoals,
        hand_demos: s.handDemos.map((d) => ({ start: d.start, actions: d.actions })), test_goals: s.testGoals, waypoints: s.waypoints, params: s.params,
      },
      link: encodeState(table, s),
    };
  } catch (e) {
    if (e.name !== 'LinkError') throw e;
    return { error: wellFormed(e) };
  }
}
const expected = corpus.map(jsResult);
const refused = expected.filter((r) => r.error).length;

if (pkg === '--write') {
  writeFileSync(out, JSON.stringify({ corpus, expected }));
  console.log(`link corpus: ${corpus.length} links (${refused} refused by the reference) written to ${out}`);
  process.exit(0);
}

let failures = 0;
const fail = (what) => { failures++; if (failures <= 10) console.error(what); };

// 1. The tables: the core's declarations of the page's parameters are the page's.
const project = (t) => ({
  params: t.params.map((p) => Object.fromEntries(Object.entries({
    key: p.key, name: p.name, type: p.type, label: p.label, def: p.def, path: p.path, or: p.or, also: p.also, send: p.send, paperOwn: p.paperOwn,
    ...(p.type === 'int' || p.type === 'float' ? { min: p.min, max: p.max } : {}),
    ...(p.type === 'float' ? { minOpen: p.minOpen, maxOpen: p.maxOpen } : {}),
    ...(p.type === 'enum' || p.type === 'multi' ? { options: p.options } : {}),
  }).filter(([, v]) => v !== undefined))),
  limits: t.limits,
  moves: t.moves,
  methodSets: t.methodSets,
});
const pageTable = JSON.parse(JSON.stringify(project(table)));
assert.deepStrictEqual(JSON.parse(execFileSync(bin, ['link', 'table']).toString()), pageTable, 'the native table differs from the page\'s');
const wasm = createRequire(import.meta.url)(pkg);
assert.deepStrictEqual(JSON.parse(new wasm.LinkCodec().table()), pageTable, 'the wasm table differs from the page\'s');
// The page's way: the codec holding the page's own table (its fields a link reads are
// the core's, checked just above); the corpus below runs through it.
const codec = wasm.LinkCodec.fromTable(table);
// The wasm module's own schema (the core the page would load) gives the same page table.
assert.deepStrictEqual(JSON.parse(JSON.stringify(project(pageSchema(JSON.parse(wasm.run('schema', '{}')))))), pageTable);

// 2. wasm: the same state objects (Object.is on every number: −0 stays −0) or the same
//    message, and the same text written back.
for (let i = 0; i < corpus.length; i++) {
  const f = corpus[i];
  let page;
  let core;
  try { page = { state: decodeState(table, f) }; } catch (e) { page = { error: wellFormed(e), name: e.name }; }
  try { core = { state: codec.decode(f) }; } catch (e) { core = { error: e.message, name: e.name }; }
  try {
    assert.deepStrictEqual(core, page);
    if (page.state) assert.equal(codec.encode(page.state), encodeState(table, page.state));
  } catch (e) {
    fail(`wasm, link ${i} ${JSON.stringify(f.slice(0, 80))}: ${e.message.slice(0, 600)}`);
  }
}

// 3. Native: one JSON line a link (links with a raw line break or CR cannot be lines).
const lineable = corpus.map((f, i) => [f, i]).filter(([f]) => !/[\n\r]/.test(f));
const native = execFileSync(bin, ['link', 'decode', '-'], { input: lineable.map(([f]) => f).join('\n') + '\n', maxBuffer: 1 << 30 })
  .toString().trim().split('\n').map((l) => JSON.parse(l));
assert.equal(native.length, lineable.length);
lineable.forEach(([f, i], k) => {
  try {
    assert.deepStrictEqual(native[k], JSON.parse(JSON.stringify(expected[i])));
  } catch (e) {
    fail(`native, link ${i} ${JSON.stringify(f.slice(0, 80))}: ${e.message.slice(0, 600)}`);
  }
});

// 4. The requests a link stands for (`link decode URL`) are the page's (www/requests.js),
//    with the results the page would feed them (its demonstrations, its shown subgoals)
//    from the native stages.
const requests = makeRequests(table);
const run = (stage, req) => JSON.parse(execFileSync(bin, [stage], { input: JSON.stringify(req), stdio: ['pipe', 'pipe', 'ignore'], maxBuffer: 1 << 30 }).toString());
// A stage the page's worker cannot run leaves its card without a result.
const tryRun = (stage, req) => { try { return run(stage, req); } catch { return null; } };
const paperSets = run('paper-setups', { scale: 'quick' }).setups[0].request.sets;
const opened = corpus.map((f, i) => [f, i]).filter(([, i]) => expected[i].state && !/[\n\r]/.test(corpus[i]));
let compared = 0;
const kinds = { shown: 0, both: 0, paper: 0, skipped: 0, waypoints: 0 };
for (const [f, i] of opened.filter(([, i], k) => i < written.length + needs.length || k % Math.ceil(opened.length / 40) === 0)) {
  const s = decodeState(table, f);
  const doc = JSON.parse(execFileSync(bin, ['link', 'decode', f.startsWith('#') ? f : `#${f}`], { maxBuffer: 1 << 30 }).toString());
  const page = { plan: requests.plan(s), demos: requests.demos(s) };
  const generated = s.params.demo_use === 'both' && s.handDemos.length ? tryRun('demos', page.demos)?.demonstrations : [];
  page['learn-options'] = requests.options(s, generated);
  const skipped = {};
  try {
    const shown = s.params.sets.some((x) => x.endsWith(' shown')) ? tryRun('learn-options', page['learn-options'])?.chosen ?? null : null;
    page.experiment = requests.experiment(s, shown);
  } catch (e) {
    skipped.experiment = e.message;
  }
  const change = requests.paperChange(s, paperSets);
  if (change) page.paper = { change };
  try {
    assert.deepStrictEqual(doc.requests, JSON.parse(JSON.stringify(page)));
    assert.deepStrictEqual(doc.skipped, skipped);
    assert.equal(doc.link, expected[i].link);
    compared++;
    kinds.shown += JSON.stringify(doc.requests.experiment?.sets ?? []).includes(' shown');
    kinds.both += s.params.demo_use === 'both' && s.handDemos.length > 0;
    kinds.paper += !!doc.requests.paper;
    kinds.skipped += !!doc.skipped.experiment;
    kinds.waypoints += !!doc.requests.demos.demos?.waypoints && !!doc.requests['learn-options'].demos?.waypoints === !doc.requests['learn-options'].demonstrations;
  } catch (e) {
    fail(`requests, link ${i} ${JSON.stringify(f.slice(0, 80))}: ${e.message.slice(0, 800)}`);
  }
}

if (failures) {
  console.error(`${failures} disagreements`);
  process.exit(1);
}
console.log(`link codec: ${corpus.length} links (${refused} refused, ${corpus.length - refused} opened) decode the same in tests/js/codec.js, wasm and natively (${lineable.length} links); the tables agree on ${table.params.length} parameters; ${compared} links stand for the page's requests (${kinds.shown} with shown sets, ${kinds.both} learning from both kinds of demonstrations, ${kinds.paper} with a paper change, ${kinds.skipped} whose sets cannot run, ${kinds.waypoints} with waypoints)`);
if (!kinds.shown || !kinds.both || !kinds.paper || !kinds.skipped || !kinds.waypoints) throw new Error('the requests were not compared on every kind of link');
