// The page's one state owner. It holds the world and the parameters the user edits (the
// `state` the link encodes), the numbering of the world's cells as the core's states,
// which cells can reach the destination, and every derived result (plan,
// demonstrations, learned options, experiment results, the trained agent, and the
// messages those stages gave), each filed under the key of exactly the inputs it was
// computed from.
//
// A result is *current* when its key equals the key of today's inputs for its stage;
// views ask for current results only (`current`), so nothing computed for another world
// or other parameters is ever drawn as if it belonged to this one. A result that is no
// longer current can still be asked for as `stale` (to show it greyed with "out of
// date"), but never drawn on the grid: its cells belong to another world. Keys are the
// stage's request itself (the JSON the core would be sent), hashed: the request is, by
// construction, everything the core reads. Its `map` (the ASCII rows, made of the size,
// the cells and the destination alone) enters the key by name: the size, the destination
// and a 64-bit hash of the cells (`mapName`), so a key on a 128×128 world costs a hash of
// the cells' words, not 16 384 characters built, written as JSON and hashed twice.
//
// Pure: no DOM, no wasm. The page's view (view.js) subscribes and redraws; node:test
// runs it too (tests/js/store.test.mjs).

import { stateMaps } from './requests.js';
import { SHOWN_SETS } from './schema.js';

/**
 * FNV-1a (32-bit) of a string (its UTF-16 code units) or of an array of bytes, from
 * offset basis `basis`: the one hash of the page (keys, fingerprints, test pixels).
 */
export function fnv(data, basis = 0x811c9dc5) {
  let h = basis;
  const text = typeof data === 'string';
  for (let i = 0; i < data.length; i++) h = Math.imul(h ^ (text ? data.charCodeAt(i) : data[i]), 0x01000193) >>> 0;
  return h;
}
const hex = (h) => h.toString(16).padStart(8, '0');
/** FNV-1a of a string, as 8 hex digits: short keys for long requests. */
export const hashText = (text) => hex(fnv(text));
/**
 * A hash of the cells' bytes, four at a time (FNV-1a's mixing over 32-bit words, then
 * the bytes past the last whole word): the fingerprint below takes it on every key
 * asked for, so on a 128×128 world it must cost far less than a byte-wise FNV-1a.
 */
export function cellsHash(cells, basis = 0x811c9dc5) {
  let h = basis;
  const n = cells.length >> 2;
  const words = cells.byteOffset % 4 === 0 ? new Uint32Array(cells.buffer, cells.byteOffset, n) : null;
  for (let i = 0; i < n; i++) {
    const w = words ? words[i] : cells[4 * i] | (cells[4 * i + 1] << 8) | (cells[4 * i + 2] << 16) | (cells[4 * i + 3] << 24);
    h = Math.imul(h ^ w, 0x01000193) >>> 0;
  }
  for (let i = 4 * n; i < cells.length; i++) h = Math.imul(h ^ cells[i], 0x01000193) >>> 0;
  return h;
}
/** 64 bits of the cells: cellsHash from two offset bases, as 16 hex digits. */
const cellsSig = (cells) => `${hex(cellsHash(cells))}${hex(cellsHash(cells, 0x01000193 ^ 0x9e3779b9))}`;
/** A key of 64 bits: FNV-1a from two offset bases, and the length. */
const keyOf = (value) => { const t = JSON.stringify(value); return `${hashText(t)}${hex(fnv(t, 0x01000193 ^ 0x9e3779b9))}:${t.length}`; };

/**
 * Cells from which the destination can be reached: 4-connected to it through non-wall
 * cells. Every move of the grid world has a positive probability of going each way the
 * agent asks (p intended, the rest shared), so reachability is the grid's connectivity
 * and does not depend on the dynamics. Returns {mask: Uint8Array per cell (1 =
 * reaches), unreachable: count of non-wall cells that cannot}.
 */
export function reachability(state) {
  const { width: w, height: h, cells } = state;
  const mask = new Uint8Array(w * h);
  const d = state.destination[0] * w + state.destination[1];
  // A flood fill from the destination; each cell is pushed once, so the stack holds at
  // most w·h cells.
  const stack = new Int32Array(w * h);
  let top = 0;
  stack[top++] = d;
  mask[d] = 1;
  const visit = (j) => { if (!mask[j] && cells[j] !== 1) { mask[j] = 1; stack[top++] = j; } };
  while (top) {
    const i = stack[--top];
    const c = i % w;
    if (i >= w) visit(i - w);
    if (i + w < w * h) visit(i + w);
    if (c > 0) visit(i - 1);
    if (c + 1 < w) visit(i + 1);
  }
  let unreachable = 0;
  for (let i = 0; i < w * h; i++) if (cells[i] !== 1 && !mask[i]) unreachable++;
  return { mask, unreachable };
}

export class Store {
  /** `requests`: the page's request builders (requests.js makeRequests), the keys' source. */
  constructor(state, requests) {
    this.state = state;
    this.requests = requests;
    this.results = new Map(); // stage → {key, value, extra}
    this.listeners = new Set();
    this.world = { sig: null, maps: null, reach: null };
    this.memo = { fp: null, keys: new Map() };
    // The keys' requests: the stage's request with its map named (mapName).
    this.keyed = requests?.withMap ? requests.withMap(() => this.mapName()) : requests;
  }

  /**
   * The name of today's map in keys: the size, the destination and FNV-1a of the cells'
   * words from two offset bases (64 bits, as strong as the key's hash of the request).
   */
  mapName() { return `cells:${this.worldNow().sig}`; }

  /**
   * A fingerprint of the whole state (FNV-1a over the cells' bytes, the size and
   * destination, and the JSON of the parameters, H, hand-drawn demonstrations, test goals and waypoints),
   * cheap enough to take on every call: keys are memoised under it, so a frame that
   * asks for many keys builds each request once, and any change of the state, however
   * made, gives another fingerprint.
   */
  fingerprint() {
    const s = this.state;
    const rest = JSON.stringify([s.width, s.height, s.destination, s.subgoals, s.handDemos, s.testGoals, s.waypoints, s.params]);
    return `${cellsSig(s.cells)}:${s.cells.length}:${hashText(rest)}:${rest.length}`;
  }

  subscribe(f) { this.listeners.add(f); return () => this.listeners.delete(f); }
  notify() { for (const f of this.listeners) f(); }

  /**
   * The maps and reachability of today's world, recomputed when its cells or
   * destination differ from the last call's. Nothing has to announce an edit: keys and
   * maps are always derived from `state` as it is now.
   */
  worldNow() {
    const s = this.state;
    const sig = `${s.width}x${s.height}:${s.destination}:${cellsSig(s.cells)}`;
    if (sig !== this.world.sig) this.world = { sig, maps: null, reach: null };
    return this.world;
  }

  /** Row-major numbering of the non-wall cells (the core's state ids) of this world. */
  get maps() {
    const w = this.worldNow();
    w.maps ??= stateMaps(this.state);
    return w.maps;
  }

  /** reachability(state) of this world. */
  get reach() {
    const w = this.worldNow();
    w.reach ??= reachability(this.state);
    return w.reach;
  }

  /**
   * The key of today's inputs for `stage`: a hash of the request the stage would send.
   * `extra` names what else it reads: the set, for `agent`. A stage with a "shown" set
   * folds in the options' key, since those sets take the options card's subgoals.
   */
  key(stage, extra = '') {
    if (stage.startsWith('note:')) return this.key(stage.slice(5), extra); // a stage's message
    const fp = this.fingerprint();
    if (this.memo.fp !== fp) this.memo = { fp, keys: new Map() };
    const name = `${stage}|${extra}`;
    let k = this.memo.keys.get(name);
    if (k === undefined) { k = this.keyNow(stage, extra); this.memo.keys.set(name, k); }
    return k;
  }

  keyNow(stage, extra) {
    const s = this.state;
    const R = this.keyed;
    switch (stage) {
      case 'plan': return keyOf(R.plan(s));
      case 'demos': return keyOf(R.demos(s));
      case 'options': return keyOf({ request: R.options(s, []), demos: s.params.demo_use === 'both' ? this.key('demos') : '' });
      case 'experiment': {
        let req;
        try { req = R.experiment(s, [], { lenient: true }); } catch (e) { return `none:${e.message}`; }
        delete req.window; // smoothing is drawn by the chart, not computed by the core
        const shown = s.params.sets.some((x) => x in SHOWN_SETS) ? this.key('options') : '';
        return keyOf({ req, shown });
      }
      // The comparison card: its requests, and the options card's result (L's row
      // measures the subgoals it shows; V and DD read its demonstrations).
      case 'compare': return keyOf({ reqs: R.compare(s, null, []), options: this.key('options') });
      case 'agent': {
        let req;
        try { req = R.train(s, extra, [], { lenient: true }); } catch (e) { return `none:${e.message}`; }
        return keyOf({ req, shown: extra in SHOWN_SETS ? this.key('options') : '' });
      }
      default: throw new Error(`unknown stage ${stage}`);
    }
  }

  /** Files `value` as the result of `stage` for the inputs whose key is `key`. */
  put(stage, key, value, extra = '') {
    this.results.set(stage, { key, value, extra });
    this.notify();
  }

  /** Forgets the result of `stage`. */
  drop(stage) {
    if (this.results.delete(stage)) this.notify();
  }

  /** 'none', 'current' or 'stale'. */
  status(stage) {
    const r = this.results.get(stage);
    if (!r) return 'none';
    return r.key === this.key(stage, r.extra) ? 'current' : 'stale';
  }

  /** The result of `stage` if it belongs to today's inputs, else null. */
  current(stage) {
    return this.status(stage) === 'current' ? this.results.get(stage).value : null;
  }

  /** The result of `stage` if it exists but belongs to other inputs, else null. */
  stale(stage) {
    return this.status(stage) === 'stale' ? this.results.get(stage).value : null;
  }

  /** The result of `stage` whatever its inputs (for downloads that say which they are). */
  any(stage) { return this.results.get(stage)?.value ?? null; }
}
