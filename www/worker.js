// A stage worker: loads the wasm once and runs JSON stages off the main thread.
// In:  {wasmModule: a compiled WebAssembly.Module}, as the first message: the module to
//      instantiate (pool.js posts the page's; no fetch, no compile). A worker whose first
//      message is a stage instead fetches and compiles the module itself.
// In:  {id, stage, request (string or object), parse (bool), progress (bool)}
// Out: {id, result (string, or the parsed object when parse), ms} or {id, error, fatal};
// with `progress`, before that {id, progress: episodes finished} now and then;
// a learn-options reply also says how many helpers solved a part (`helpers`) and, when
// one did, how many goal groups the fill left to the stage itself (`left`, 0 normally).
// `fatal` means the module panicked: the page then replaces this worker with a new one.
//
// One extra, non-JSON stage: `@plan` {map: ASCII rows, dynamics: [p, γ, free, pond,
// destination] (requests.js dynamicsArgs)} → {values: Float64Array, optimal: Uint8Array,
// info} per cell, exactly what core.js computes on the main thread; the arrays are
// transferred, not copied. The page uses it for big grids, whose value iteration would
// block painting.
//
// The worker owns one policy bank (`KeptBank`), created with the module and kept for
// the worker's life: every stage runs through it, so a request on the same transitions
// as an earlier one (a moved destination, painted ponds, the next experiment slice)
// solves no goal twice. Results are the same bytes as without it.
//
// `learn-options` with many goals to solve (a big grid whose expert walks round ponds
// the options do not know): this worker parses the request once (`LearnRequest`), asks
// helper workers of its own (the same script, one fewer than the cores and at most 3,
// started with the first learn-options call) to solve parts of the goal groups while
// it solves the first part, imports the helpers' rows into its bank, then runs the
// stage. Each helper gets this worker's compiled module as its first message. The
// core solves goals in canonical groups, so the result is the same bytes either way;
// if a helper fails, the stage solves the rest itself. The helper's stage:
// `@solve-groups` {text, groups: Uint32Array} → packed rows (Uint8Array, transferred);
// `@ping` → true once its module is loaded.
import init, {
  hasPanicked, World, KeptBank, LearnRequest, solveGoalGroups,
} from './pkg/options_playground.js';

const WASM_URL = new URL('./pkg/options_playground_bg.wasm', import.meta.url);

/** Fetches and compiles the module (as core.js does on the page). */
async function compileWasm() {
  if (WebAssembly.compileStreaming) {
    try {
      return await WebAssembly.compileStreaming(fetch(WASM_URL));
    } catch {
      // Fall through: fetch again and compile the bytes.
    }
  }
  const res = await fetch(WASM_URL);
  if (!res.ok) throw new Error(`${WASM_URL} answered ${res.status}`);
  return WebAssembly.compile(await res.arrayBuffer());
}

/** Fewer groups than this (8 goals each: the core's LANES) are not worth a second worker. */
const SPLIT_MIN_GROUPS = 32;
/** More groups than this (the paper's 13×13 world has 16) start the helpers in the background. */
const WARM_GROUPS = 16;
/** Each worker of a split gets at least this many groups. */
const PART_MIN_GROUPS = 16;
/**
 * Helper workers for big fills: one fewer than the cores (this worker is the other
 * one), at most 3. `?helpers=N` on this script's URL overrides it (0–7; the end-to-end
 * test uses it to run the split over more workers than the machine has cores).
 */
const HELPERS = (() => {
  const o = new URL(import.meta.url).searchParams.get('helpers');
  if (o !== null && /^[0-7]$/.test(o)) return Number(o);
  return Math.max(0, Math.min(3, (self.navigator?.hardwareConcurrency ?? 1) - 1));
})();

/** Groups this worker solves between two progress reports. */
const CHUNK_GROUPS = 8;

/** `@plan`: the world's values and optimal moves, as core.js plans them on the page. */
function plan({ map, dynamics }) {
  const w = World.fromAscii(map.join('\n'));
  try {
    w.setDynamics(...dynamics);
    const info = w.planInfo();
    return { values: w.values(), optimal: w.optimal(), info: info instanceof Map ? Object.fromEntries(info) : info };
  } finally {
    w.free();
  }
}

/**
 * This worker: its module (its parent's, or compiled here; helpers get it), its policy
 * bank and its helpers, owned by one closure; returns the message handler.
 */
function host() {
  let wasmModule = null;
  let ready = null;
  /** This worker's policy bank (see above), made once the module is loaded. */
  let bank = null;
  const helpers = [];

  /** Loads the module once: the given compiled one, or one fetched and compiled here. */
  function load(module) {
    ready ??= (async () => {
      wasmModule = module ?? await compileWasm();
      await init({ module_or_path: wasmModule });
      bank = new KeptBank();
    })();
    return ready;
  }

  /** The i-th helper, started if it is not running. */
  function helperAt(i) {
    if (!helpers[i]) {
      const h = { worker: new Worker(new URL(import.meta.url), { type: 'module' }), next: 1, pending: new Map() };
      // Helpers start once this worker's module is loaded: they instantiate the same one.
      if (wasmModule) h.worker.postMessage({ wasmModule });
      h.worker.onmessage = (e) => {
        const { id, result, error } = e.data;
        const p = h.pending.get(id);
        if (!p) return;
        h.pending.delete(id);
        if (error !== undefined) p.reject(new Error(error));
        else p.resolve(result);
      };
      h.worker.onerror = (e) => {
        e.preventDefault?.();
        for (const p of h.pending.values()) p.reject(new Error('a helper worker failed'));
        h.pending.clear();
        h.worker.terminate();
        if (helpers[i] === h) helpers[i] = null;
      };
      helpers[i] = h;
    }
    return helpers[i];
  }

  function helperCall(i, stage, request, transfer = []) {
    const h = helperAt(i);
    const id = h.next++;
    return new Promise((resolve, reject) => {
      h.pending.set(id, { resolve, reject });
      h.worker.postMessage({ id, stage, request }, transfer);
    });
  }

  /** Resolves once helper i runs (its script and module load through this worker's event loop). */
  function helperReady(i) {
    return Promise.race([
      helperCall(i, '@ping', null),
      new Promise((_, reject) => setTimeout(() => reject(new Error('a helper did not start')), 10000)),
    ]);
  }

  /**
   * Runs learn-options; returns {text, helpers: how many helpers delivered a part}. With
   * many goal groups to solve, `report({done, total})` hears how many are solved, after
   * each chunk of this worker's part and each helper's part.
   */
  async function learnOptions(text, report) {
    // Parsed once for every step below; a bad request throws the stage's own error.
    const req = new LearnRequest(text);
    // The bank is held while it fills over several calls (the parts, the helpers' rows,
    // then the stage): a bank too large to keep between requests (128²: 130 MB) would
    // otherwise be dropped after each call, and the stage would solve every goal again.
    bank.hold(true);
    try {
      return await learnParsed(req, text, report);
    } finally {
      bank.hold(false);
      req.free();
    }
  }

  /** learn-options on the parsed request `req` (its text for the helpers). */
  async function learnParsed(req, text, report) {
    let helpersUsed = 0;
    if (HELPERS === 0 && report) {
      // No helpers: solve the groups here, chunk by chunk, to say how far it is.
      let groups = null;
      try { groups = req.groups(bank); } catch { /* the stage below reports it */ }
      if (groups && groups.length >= SPLIT_MIN_GROUPS) solveChunked(req, groups, 0, groups.length, report);
    }
    if (HELPERS > 0) {
      let groups = null;
      try {
        groups = req.groups(bank);
      } catch {
        // The work is refused (too large, …): the stage below reports it.
      }
      // Start the helpers with the first learn-options call on a world bigger than the
      // paper's 13×13 (more than WARM_GROUPS groups to solve), in the background, so that
      // they are running (script and module loaded, ≈ 0.3 s) by the time a big fill needs
      // them; a first visit on the paper's world starts none.
      if (groups && groups.length > WARM_GROUPS) for (let i = 0; i < HELPERS; i++) if (!helpers[i]) helperCall(i, '@ping', null).catch(() => {});
      if (groups && groups.length >= SPLIT_MIN_GROUPS) {
        // Contiguous parts, this worker's first; each helper that is running solves one
        // at the same time. Whatever no helper delivers, learn-options solves itself.
        const parts = Math.min(HELPERS + 1, Math.floor(groups.length / PART_MIN_GROUPS));
        const cut = (k) => Math.round((k * groups.length) / parts);
        const started = await Promise.allSettled(
          Array.from({ length: parts - 1 }, (_, i) => helperReady(i)),
        );
        const pending = [];
        for (let i = 0; i < parts - 1; i++) {
          if (started[i].status !== 'fulfilled') continue;
          const theirs = groups.slice(cut(i + 1), cut(i + 2));
          const copy = theirs.slice();
          // Helpers take the text: they read only its world and options.
          pending.push([theirs, helperCall(i, '@solve-groups', { text, groups: copy }, [copy.buffer])]);
        }
        const mine = cut(1);
        let done = solveChunked(req, groups, 0, mine, report);
        for (const [theirs, rows] of pending) {
          try {
            req.importGroups(bank, theirs, await rows);
            helpersUsed++;
            done += theirs.length;
            report?.({ done, total: groups.length });
          } catch {
            // That helper failed: learn-options solves its part too.
          }
        }
      }
    }
    // The groups the fill left to the stage (0 when the parts all arrived).
    const left = helpersUsed > 0 ? req.groups(bank).length : undefined;
    return { text: req.run(bank), helpers: helpersUsed, left };
  }

  /**
   * Solves groups[from..to) of the parsed request into this worker's bank, CHUNK_GROUPS
   * at a time, telling `report` after each chunk; returns how many it solved. (The core
   * solves goals in canonical groups, so chunks give the same bytes as one call.)
   */
  function solveChunked(req, groups, from, to, report) {
    for (let a = from; a < to; a += CHUNK_GROUPS) {
      const part = groups.slice(a, Math.min(to, a + CHUNK_GROUPS));
      req.importGroups(bank, part, req.solveGroups(part));
      report?.({ done: Math.min(to, a + CHUNK_GROUPS) - from, total: groups.length });
    }
    return to - from;
  }

  /**
   * Runs a stage that reports the episodes it has finished (`runWithProgress`), posting
   * {id, progress} to the page at most every 100 ms. (The callback must not call back
   * into the module.)
   */
  function runReporting(id, stage, req) {
    let last = performance.now();
    return bank.runWithProgress(stage, req, (episodes) => {
      const now = performance.now();
      if (now - last < 100) return;
      last = now;
      self.postMessage({ id, progress: episodes });
    });
  }

  return async (e) => {
    if (e.data?.wasmModule !== undefined) {
      const m = e.data.wasmModule;
      // A failure is reported to the first stage that waits for the module.
      load(m instanceof WebAssembly.Module ? m : null).catch(() => {});
      return;
    }
    const { id, stage, request, parse, progress } = e.data;
    try {
      await load(null);
    } catch (err) {
      self.postMessage({ id, error: `the wasm module failed to load in a worker: ${err?.message ?? err}`, fatal: true });
      return;
    }
    try {
      const t0 = performance.now();
      if (stage === '@plan') {
        const result = plan(request);
        self.postMessage({ id, result, ms: performance.now() - t0 }, [result.values.buffer, result.optimal.buffer]);
        return;
      }
      if (stage === '@ping') {
        self.postMessage({ id, result: true, ms: 0 });
        return;
      }
      if (stage === '@solve-groups') {
        const rows = solveGoalGroups(request.text, request.groups);
        self.postMessage({ id, result: rows, ms: performance.now() - t0 }, [rows.buffer]);
        return;
      }
      const req = typeof request === 'string' ? request : JSON.stringify(request);
      const report = progress ? (p) => self.postMessage({ id, progress: p }) : null;
      const { text, helpers: used, left } = stage === 'learn-options' ? await learnOptions(req, report)
        : { text: progress ? runReporting(id, stage, req) : bank.run(stage, req) };
      const reply = { id, result: parse ? JSON.parse(text) : text, ms: performance.now() - t0 };
      if (used !== undefined) reply.helpers = used;
      if (left !== undefined) reply.left = left;
      self.postMessage(reply);
    } catch (err) {
      // A panic, or any trap (`unreachable` after an allocation failure, …), leaves the
      // module dead: fatal, so the page replaces this worker (and keeps the user's state).
      const trapped = err instanceof WebAssembly.RuntimeError;
      self.postMessage({ id, error: trapped ? `the core stopped (${err.message})` : String(err?.message ?? err), fatal: trapped || hasPanicked() });
    }
  };
}

self.onmessage = host();
