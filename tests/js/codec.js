// The page's former link codec, kept as the independent second implementation that the
// core's codec (src/link, which the page now reads and writes its links with through
// wasm) is held against: tests/node/link.mjs runs both over one corpus, and
// tests/js/codec.test.mjs runs its cases on both.
//
// The URL fragment codec: the whole experiment (grid, destination, hand-made subgoals H,
// hand-drawn demonstrations, every parameter of schema.js, the seed) as one short string.
//
//   #v1&g=13.13.<cells>&d=1.1&h=3.6_6.2_7.9_10.6&s=42&tr=20 …
//
// - `v1` first: the format version. Another version is refused with a clear message.
// - `g` width.height.cells: one mode byte then either 2-bit packing (4 cells a byte) or
//   run lengths (LEB128 varints of (run−1)·3 + code), whichever is shorter, in base64url.
//   The four-rooms default is ~70 characters; any 64×64 grid at most 1 380.
// - `d` destination row.col; `h` subgoals row.col joined by `_`; `hd` hand-drawn
//   demonstrations, each row.col.steps.<moves packed 2 bits each>, joined by `,`; `tg`
//   the test goals picked on the grid (the transfer protocols), row.col joined by `_`;
//   `wp` the waypoint expert's cells, in their order, row.col joined by `_`.
// - every other key is a parameter of schema.js, written only when it differs from its
//   default (floats in JS's shortest round-trip form, booleans as 0/1, lists with `,` in
//   the order of the parameter's options: for the option sets, the order in which the
//   page has always listed them, tests/js/codec.test.mjs).
//
// Decoding checks sizes before it allocates, validates every field, and throws a
// `LinkError` whose message says what was wrong; it never returns a half-valid state.
// Pure module: no DOM, so node:test can run it (tests/js/codec.test.mjs). Every function
// that reads parameters takes the page's table (schema.js pageSchema) first.

import { VERSION, WORLD_FIELDS, checkParam } from '../../www/schema.js';

export class LinkError extends Error {
  constructor(message) {
    super(message);
    this.name = 'LinkError';
  }
}

/** Bytes → base64url without padding (the browser's base64, URL-safe letters). */
export function toBase64url(bytes) {
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

/** Base64url (no padding) → bytes; throws LinkError on any other character or length. */
export function fromBase64url(text, what = 'data') {
  if (text.length % 4 === 1) throw new LinkError(`${what}: base64 text of length ${text.length} is truncated`);
  const bad = text.search(/[^A-Za-z0-9_-]/);
  if (bad >= 0) throw new LinkError(`${what}: character ${JSON.stringify(text[bad])} at position ${bad} is not base64url (A–Z a–z 0–9 - _)`);
  return Uint8Array.from(atob(text.replace(/-/g, '+').replace(/_/g, '/')), (c) => c.charCodeAt(0));
}

function pushVarint(out, n) {
  while (n >= 128) {
    out.push((n & 127) | 128);
    n = Math.floor(n / 128);
  }
  out.push(n);
}

/** Cells (codes 0..2) → the bytes of `g`: mode 0 packed, mode 1 run lengths. */
export function packCells(cells) {
  const packed = [0];
  for (let i = 0; i < cells.length; i += 4) {
    let b = 0;
    for (let j = 0; j < 4 && i + j < cells.length; j++) b |= (cells[i + j] & 3) << (2 * j);
    packed.push(b);
  }
  const rle = [1];
  for (let i = 0; i < cells.length;) {
    let j = i + 1;
    while (j < cells.length && cells[j] === cells[i]) j++;
    pushVarint(rle, (j - i - 1) * 3 + cells[i]);
    i = j;
  }
  return Uint8Array.from(rle.length < packed.length ? rle : packed);
}

/** The inverse of packCells for a grid of `n` cells; throws LinkError on bad data. */
export function unpackCells(bytes, n) {
  if (bytes.length === 0) throw new LinkError('grid: no cell data');
  const cells = new Uint8Array(n);
  const mode = bytes[0];
  if (mode === 0) {
    if (bytes.length !== 1 + Math.ceil(n / 4)) throw new LinkError(`grid: ${bytes.length - 1} bytes of packed cells, but ${n} cells need ${Math.ceil(n / 4)}`);
    for (let i = 0; i < n; i++) {
      const v = (bytes[1 + (i >> 2)] >> (2 * (i & 3))) & 3;
      if (v === 3) throw new LinkError(`grid: cell ${i} has code 3; codes are 0 free, 1 wall, 2 pond`);
      cells[i] = v;
    }
    return cells;
  }
  if (mode !== 1) throw new LinkError(`grid: unknown cell encoding ${mode}`);
  let at = 0;
  let k = 1;
  while (k < bytes.length) {
    let v = 0;
    let scale = 1;
    for (;;) {
      if (k >= bytes.length) throw new LinkError('grid: run-length data is truncated');
      const b = bytes[k++];
      v += (b & 127) * scale;
      scale *= 128;
      if (!(b & 128)) break;
      if (scale > 2 ** 35) throw new LinkError('grid: a run length is too large');
    }
    const code = v % 3;
    const run = Math.floor(v / 3) + 1;
    if (at + run > n) throw new LinkError(`grid: the runs cover more than the ${n} cells of the grid`);
    cells.fill(code, at, at + run);
    at += run;
  }
  if (at !== n) throw new LinkError(`grid: the runs cover ${at} of ${n} cells`);
  return cells;
}


function formatParam(p, v) {
  switch (p.type) {
    case 'bool': return v ? '1' : '0';
    case 'multi': return v.join(',');
    default: return String(v);
  }
}

function sameValue(a, b) {
  if (Array.isArray(a)) return Array.isArray(b) && a.length === b.length && a.every((x, i) => x === b[i]);
  return a === b;
}

/**
 * Encodes a state: {width, height, cells, destination: [r, c], subgoals: [[r, c]…],
 * handDemos: [{start: [r, c], actions: [0..3…]}], params} → fragment text (no `#`).
 */
export function encodeState(table, state) {
  const parts = [`v${VERSION}`];
  parts.push(`g=${state.width}.${state.height}.${toBase64url(packCells(state.cells))}`);
  parts.push(`d=${state.destination[0]}.${state.destination[1]}`);
  if (state.subgoals.length) parts.push(`h=${state.subgoals.map(([r, c]) => `${r}.${c}`).join('_')}`);
  if (state.handDemos?.length) {
    parts.push(`hd=${state.handDemos.map((d) => {
      const bytes = new Uint8Array(Math.ceil(d.actions.length / 4));
      d.actions.forEach((a, i) => { bytes[i >> 2] |= a << (2 * (i & 3)); });
      return `${d.start[0]}.${d.start[1]}.${d.actions.length}.${toBase64url(bytes)}`;
    }).join(',')}`);
  }
  if (state.testGoals?.length) parts.push(`tg=${state.testGoals.map(([r, c]) => `${r}.${c}`).join('_')}`);
  if (state.waypoints?.length) parts.push(`wp=${state.waypoints.map(([r, c]) => `${r}.${c}`).join('_')}`);
  const defs = table.defaults();
  for (const p of table.params) {
    const v = state.params[p.name];
    if (v !== undefined && !sameValue(v, defs[p.name])) parts.push(`${p.key}=${formatParam(p, v)}`);
  }
  return parts.join('&');
}

function parseIntField(text, what, min, max) {
  if (!/^\d{1,16}$/.test(text)) throw new LinkError(`${what}: ${JSON.stringify(text.slice(0, 20))} is not a whole number`);
  const n = Number(text);
  if (n < min || n > max) throw new LinkError(`${what}: ${n} is outside ${min}..${max}`);
  return n;
}

function parseParam(p, text) {
  let v;
  switch (p.type) {
    case 'int':
      if (!/^-?\d{1,16}$/.test(text)) throw new LinkError(`${p.label} (${p.key}): ${JSON.stringify(text.slice(0, 30))} is not an integer`);
      v = Number(text);
      break;
    case 'float':
      if (!/^-?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$/i.test(text) || text.length > 32) throw new LinkError(`${p.label} (${p.key}): ${JSON.stringify(text.slice(0, 30))} is not a number`);
      v = Number(text);
      break;
    case 'bool':
      if (text !== '0' && text !== '1') throw new LinkError(`${p.label} (${p.key}): ${JSON.stringify(text.slice(0, 30))} must be 0 or 1`);
      v = text === '1';
      break;
    case 'multi':
      v = text === '' ? [] : text.split(',');
      break;
    default:
      v = text;
  }
  try {
    return checkParam(p, v);
  } catch (e) {
    throw new LinkError(e.message);
  }
}

/**
 * Decodes fragment text (with or without the leading `#`). Returns null for an empty
 * fragment, the state for a valid one, and throws LinkError for anything else.
 */
export function decodeState(table, fragment) {
  const { limits, moves } = table;
  if (typeof fragment !== 'string') throw new LinkError('the link fragment is not text');
  if (fragment.length > limits.maxFragment) {
    throw new LinkError(`the link's state is ${fragment.length} characters long; the limit is ${limits.maxFragment}`);
  }
  let text = fragment.startsWith('#') ? fragment.slice(1) : fragment;
  if (text === '') return null;
  if (text.includes('%')) {
    try { text = decodeURIComponent(text); } catch { throw new LinkError('the link has a broken %-escape'); }
  }
  const parts = text.split('&');
  const version = parts[0];
  if (!/^v\d{1,6}$/.test(version)) throw new LinkError(`this is not an Options Playground link (it should start with v${VERSION})`);
  if (version !== `v${VERSION}`) throw new LinkError(`the link was made by format ${version}; this page reads format v${VERSION}`);
  const fields = new Map();
  for (const part of parts.slice(1)) {
    const eq = part.indexOf('=');
    if (eq <= 0) throw new LinkError(`the link has a field without a name or value: ${JSON.stringify(part.slice(0, 30))}`);
    const key = part.slice(0, eq);
    if (fields.has(key)) throw new LinkError(`the field ${JSON.stringify(key.slice(0, 20))} appears twice in the link`);
    fields.set(key, part.slice(eq + 1));
  }

  // The grid: size first, so a 10 000 × 10 000 claim is refused before any allocation.
  const g = fields.get('g');
  if (g === undefined) throw new LinkError('the link has no grid (field g)');
  const gm = /^(\d{1,9})\.(\d{1,9})\.(.*)$/.exec(g);
  if (!gm) throw new LinkError('grid (g): expected width.height.cells');
  const width = Number(gm[1]);
  const height = Number(gm[2]);
  if (width < limits.minSide || width > limits.maxSide || height < limits.minSide || height > limits.maxSide) {
    throw new LinkError(`grid size ${width}×${height} is not allowed: width and height must each be between ${limits.minSide} and ${limits.maxSide}`);
  }
  const cells = unpackCells(fromBase64url(gm[3], 'grid'), width * height);
  const inside = (r, c, what) => {
    if (r >= height || c >= width) throw new LinkError(`${what} (${r},${c}) is outside the ${width}×${height} grid`);
    if (cells[r * width + c] === 1) throw new LinkError(`${what} (${r},${c}) is on a wall`);
  };
  const coord = (t, what) => {
    const m = /^(\d{1,4})\.(\d{1,4})$/.exec(t);
    if (!m) throw new LinkError(`${what}: ${JSON.stringify(t.slice(0, 20))} should be row.col`);
    const r = Number(m[1]);
    const c = Number(m[2]);
    inside(r, c, what);
    return [r, c];
  };
  const d = fields.get('d');
  if (d === undefined) throw new LinkError('the link has no destination (field d)');
  const destination = coord(d, 'destination');

  // Cells joined by `_` (the subgoals H, the test goals, the waypoints), each on the grid, open, once.
  const cellList = (field, what, plural, limit) => {
    const out = [];
    const text = fields.get(field);
    if (text === undefined || text === '') return out;
    const list = text.split('_');
    if (list.length > limit) throw new LinkError(`the link has ${list.length} ${plural}; the limit is ${limit}`);
    const seen = new Set();
    for (const t of list) {
      const rc = coord(t, what);
      const k = rc[0] * width + rc[1];
      if (seen.has(k)) throw new LinkError(`${what} (${rc[0]},${rc[1]}) is listed twice`);
      seen.add(k);
      out.push(rc);
    }
    return out;
  };
  const subgoals = cellList('h', 'subgoal', 'subgoals', limits.maxSubgoals);

  const handDemos = [];
  const hd = fields.get('hd');
  if (hd !== undefined && hd !== '') {
    const list = hd.split(',');
    if (list.length > limits.maxHandDemos) throw new LinkError(`the link has ${list.length} hand-drawn demonstrations; the limit is ${limits.maxHandDemos}`);
    list.forEach((t, i) => {
      const what = `hand-drawn demonstration ${i + 1}`;
      const m = /^(\d{1,4})\.(\d{1,4})\.(\d{1,6})\.([A-Za-z0-9_-]*)$/.exec(t);
      if (!m) throw new LinkError(`${what}: expected row.col.steps.moves`);
      let r = Number(m[1]);
      let c = Number(m[2]);
      inside(r, c, `${what} start`);
      const n = parseIntField(m[3], `${what} steps`, 1, limits.maxHandSteps);
      const bytes = fromBase64url(m[4], what);
      if (bytes.length !== Math.ceil(n / 4)) throw new LinkError(`${what}: ${n} moves need ${Math.ceil(n / 4)} bytes, the link has ${bytes.length}`);
      const start = [r, c];
      const actions = [];
      for (let k = 0; k < n; k++) {
        const a = (bytes[k >> 2] >> (2 * (k & 3))) & 3;
        r += moves[a][0];
        c += moves[a][1];
        if (r < 0 || c < 0) throw new LinkError(`${what}: move ${k + 1} leaves the grid`);
        inside(r, c, `${what} move ${k + 1}`);
        actions.push(a);
      }
      handDemos.push({ start, actions });
    });
  }

  const testGoals = cellList('tg', 'test goal', 'test goals', limits.maxTestGoals);
  const waypoints = cellList('wp', 'waypoint', 'waypoints', limits.maxWaypoints);

  const params = table.defaults();
  for (const [key, value] of fields) {
    if (WORLD_FIELDS.includes(key)) continue;
    const p = Object.hasOwn(table.byKey, key) ? table.byKey[key] : null; // not __proto__, constructor, …
    if (!p) throw new LinkError(`the link has an unknown field ${JSON.stringify(key.slice(0, 20))}`);
    params[p.name] = parseParam(p, value);
  }
  return { width, height, cells, destination, subgoals, handDemos, testGoals, waypoints, params };
}

