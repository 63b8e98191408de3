// A stage worker: loads the wasm once and runs JSON stages off the main thread.
// In:  {id, stage, request (string or object), parse (bool)}
// Out: {id, result (string, or the parsed object when parse), ms} or {id, error, fatal}
// `fatal` means the module panicked: the page then replaces this worker with a new one.
//
// One extra, non-JSON stage: `@plan` {map: ASCII rows, dynamics: [p, γ, free, pond,
// destination]} → {values: Float64Array, optimal: Uint8Array, info} per cell, exactly
// what core.js computes on the main thread; the arrays are transferred, not copied. The
// page uses it for big grids, whose value iteration would block painting.
//
// `learn-options` with many goals to solve (a big grid whose expert walks round ponds
// the options do not know): this worker asks a helper worker of its own (the same
// script, started with the first learn-options call) to solve half of the goal groups while it solves the
// other half, imports the helper's rows into its kept bank, then runs the stage. The
// core solves goals in canonical groups, so the result is the same bytes either way;
// if the helper fails, the stage solves the rest itself. The helper's stage:
// `@solve-groups` {text, groups: Uint32Array} → packed rows (Uint8Array, transferred);
// `@ping` → true once its module is loaded.
import init, {
  run, hasPanicked, World, learnOptionsGroups, solveGoalGroups, importGoalGroups,
} from './pkg/options_playground.js';

const ready = init();

/** Fewer groups than this (4 goals each) are not worth a second worker. */
const SPLIT_MIN_GROUPS = 64;
let helper = null;
let helperNext = 1;
const helperPending = new Map();

function helperCall(stage, request, transfer = []) {
  if (!helper) {
    helper = new Worker(new URL(import.meta.url), { type: 'module' });
    helper.onmessage = (e) => {
      const { id, result, error } = e.data;
      const p = helperPending.get(id);
      if (!p) return;
      helperPending.delete(id);
      if (error !== undefined) p.reject(new Error(error));
      else p.resolve(result);
    };
    helper.onerror = (e) => {
      e.preventDefault?.();
      for (const p of helperPending.values()) p.reject(new Error('the helper worker failed'));
      helperPending.clear();
      helper.terminate();
      helper = null;
    };
  }
  const id = helperNext++;
  return new Promise((resolve, reject) => {
    helperPending.set(id, { resolve, reject });
    helper.postMessage({ id, stage, request }, transfer);
  });
}

async function learnOptions(text) {
  if ((self.navigator?.hardwareConcurrency ?? 1) >= 2) {
    // Start the helper with the first learn-options call of any size, in the
    // background, so that it is running (script and module loaded, ≈ 0.3 s) by the
    // time a big fill needs it: a visitor starts on a small preset, then paints.
    if (!helper) helperCall('@ping', null).catch(() => {});
    let groups = null;
    try {
      groups = learnOptionsGroups(text);
    } catch {
      // A bad request: `run` below reports it.
    }
    if (groups && groups.length >= SPLIT_MIN_GROUPS) {
      const half = groups.length >> 1;
      const mine = groups.slice(0, half);
      const theirs = groups.slice(half);
      // Wait until the helper runs (its script and module load through this worker's
      // event loop), then both halves are solved at the same time.
      let pending;
      try {
        await Promise.race([
          helperCall('@ping', null),
          new Promise((_, reject) => setTimeout(() => reject(new Error('the helper did not start')), 10000)),
        ]);
        const copy = theirs.slice();
        pending = helperCall('@solve-groups', { text, groups: copy }, [copy.buffer]);
      } catch {
        return run('learn-options', text); // no helper: this worker solves everything
      }
      importGoalGroups(text, mine, solveGoalGroups(text, mine));
      try {
        importGoalGroups(text, theirs, await pending);
      } catch {
        // The helper failed: learn-options solves its half too.
      }
    }
  }
  return run('learn-options', text);
}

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

self.onmessage = async (e) => {
  const { id, stage, request, parse } = e.data;
  try {
    await ready;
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
    const text = stage === 'learn-options' ? await learnOptions(req) : run(stage, req);
    self.postMessage({ id, result: parse ? JSON.parse(text) : text, ms: performance.now() - t0 });
  } catch (err) {
    self.postMessage({ id, error: String(err?.message ?? err), fatal: hasPanicked() });
  }
};
