// A stage worker: loads the wasm once and runs JSON stages off the main thread.
// In:  {id, stage, request (string or object), parse (bool)}
// Out: {id, result (string, or the parsed object when parse), ms} or {id, error, fatal}
// `fatal` means the module panicked: the page then replaces this worker with a new one.
import init, { run, hasPanicked } from './pkg/options_playground.js';

const ready = init();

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
    const text = run(stage, typeof request === 'string' ? request : JSON.stringify(request));
    self.postMessage({ id, result: parse ? JSON.parse(text) : text, ms: performance.now() - t0 });
  } catch (err) {
    self.postMessage({ id, error: String(err?.message ?? err), fatal: hasPanicked() });
  }
};
