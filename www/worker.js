// A stage worker: loads the wasm once and runs JSON stages off the main thread.
// In:  {id, stage, request (string or object), parse (bool)}
// Out: {id, result (string, or the parsed object when parse), ms} or {id, error, fatal}
// `fatal` means the module panicked: the page then replaces this worker with a new one.
//
// One extra, non-JSON stage: `@plan` {map: ASCII rows, dynamics: [p, γ, free, pond,
// destination]} → {values: Float64Array, optimal: Uint8Array, info} per cell, exactly
// what core.js computes on the main thread; the arrays are transferred, not copied. The
// page uses it for big grids, whose value iteration would block painting.
import init, { run, hasPanicked, World } from './pkg/options_playground.js';

const ready = init();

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
    const text = run(stage, typeof request === 'string' ? request : JSON.stringify(request));
    self.postMessage({ id, result: parse ? JSON.parse(text) : text, ms: performance.now() - t0 });
  } catch (err) {
    self.postMessage({ id, error: String(err?.message ?? err), fatal: hasPanicked() });
  }
};
