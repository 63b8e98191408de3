// Workers: one long-lived stage worker for the interactive stages (latest request wins),
// and a pool for experiments that splits the repetitions across the cores.

const WORKER_URL = new URL('./worker.js', import.meta.url);

export class CancelledError extends Error {
  constructor() { super('cancelled'); this.name = 'CancelledError'; }
}

/**
 * Whether `e` is a CancelledError, by name: a card loaded on its own (build-site.sh
 * bundles it with its own copy of this module) gets the page's errors, of the page's class.
 */
export const isCancelled = (e) => e?.name === 'CancelledError';

/**
 * The stages only the page's second module has (docs/page.md, Loading): a call of one
 * goes to the second module (StageWorker.call's `more`). The first has every other stage
 * the page calls.
 */
export const MORE_STAGES = Object.freeze(['discover', 'train', 'paper-setups', 'paper-verdicts']);

/**
 * A worker with promise-returning calls; a crash rejects every pending call. `module`:
 * the compiled wasm (a WebAssembly.Module), the first message of the worker and of every
 * replacement, so it neither fetches nor compiles the module; without one a worker
 * fetches and compiles the module itself. `more`: resolves to the page's second module
 * (core.js `more`), for a call that needs it (`{more: true}`): the worker is then
 * replaced, once it is idle, by one that instantiates the second module, which has every
 * stage of the first, and stays so.
 */
export class StageWorker {
  constructor(onFatal, module = null, more = null) {
    this.module = module instanceof WebAssembly.Module ? module : null;
    this.loadMore = more;
    /** Whether this worker runs the second module. */
    this.more = false;
    this.upgrading = null;
    this.onFatal = onFatal;
    this.pending = new Map();
    this.idle = [];
    this.nextId = 1;
    /** How often a worker was started: 1, and one more per replacement (crash, abort). */
    this.starts = 0;
    this.#spawn();
  }

  #spawn() {
    this.starts++;
    this.worker = new Worker(WORKER_URL, { type: 'module' });
    if (this.module) this.worker.postMessage({ wasmModule: this.module });
    this.worker.onmessage = (e) => {
      const { id, result, error, fatal, ms, progress } = e.data;
      const p = this.pending.get(id);
      if (progress !== undefined) { p?.onProgress?.(progress); return; }
      if (fatal) this.#crash(error);
      if (!p) return;
      this.pending.delete(id);
      if (error !== undefined) p.reject(Object.assign(new Error(error), { fatal }));
      else p.resolve({ result, ms });
      this.#settled();
    };
    this.worker.onerror = (e) => {
      e.preventDefault?.();
      this.#crash(`a worker crashed: ${e.message || 'unknown error (could its script not load?)'}`);
    };
  }

  #crash(message) {
    this.worker.terminate();
    const err = Object.assign(new Error(message), { fatal: true });
    for (const p of this.pending.values()) p.reject(err);
    this.pending.clear();
    this.#settled();
    this.onFatal?.(message);
    this.#spawn();
  }

  /** Wakes whoever waits for this worker to be idle. */
  #settled() {
    if (this.pending.size) return;
    for (const wake of this.idle.splice(0)) wake();
  }

  /** Replaces the worker by one on the second module, once no call is pending. */
  #upgrade() {
    this.upgrading ??= (async () => {
      if (!this.loadMore) throw new Error('this page has no second module to load');
      const module = await this.loadMore();
      while (this.pending.size) await new Promise((wake) => this.idle.push(wake));
      if (this.terminated) throw new CancelledError();
      this.module = module;
      this.more = true;
      this.worker.terminate();
      this.#spawn();
    })().finally(() => { this.upgrading = null; });
    return this.upgrading;
  }

  /**
   * Runs a stage; resolves to {result, ms}. With `onProgress`, an experiment stage calls
   * it with the episodes it has finished so far (a few times a second at most).
   */
  async call(stage, request, { parse = true, onProgress, more = MORE_STAGES.includes(stage) } = {}) {
    if (more && !this.more) await this.#upgrade();
    if (this.terminated) throw new CancelledError();
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, stage, request, parse, progress: !!onProgress });
    });
  }

  /**
   * Ends the running call at once (its caller and every pending one get a
   * CancelledError) and starts a fresh worker in its place: the way to stop a long
   * stage, since a wasm call cannot be interrupted.
   */
  abort() {
    if (this.terminated) return;
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new CancelledError());
    this.pending.clear();
    this.#settled();
    this.#spawn();
  }

  terminate() {
    this.terminated = true;
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new CancelledError());
    this.pending.clear();
    this.#settled();
  }
}

/**
 * The page's workers, each made with the compiled wasm `module` (core.js compiles it
 * once; `more` gives the second module when a call needs it) and counted, by role, while
 * it lives (the browser tests check that a cancel frees them).
 */
export function workerFactory(module, more = null) {
  const made = new Map(); // worker → role
  return {
    make(onFatal, role = '') { const w = new StageWorker(onFatal, module, more); made.set(w, role); return w; },
    /** Workers alive that run the second module. */
    onMore: () => [...made.keys()].filter((w) => !w.terminated && w.more).length,
    /** Workers made and not terminated (of `role`, when given). */
    live(role) {
      let n = 0;
      for (const [w, r] of made) if (w.terminated) made.delete(w); else if (role === undefined || r === role) n++;
      return n;
    },
  };
}

/**
 * Runs `run(stage, request)` on a worker, latest request wins: while one runs, newer
 * requests replace each other and only the newest runs next; superseded callers get
 * a CancelledError. Keeps the controls live without queueing stale work.
 */
export class LatestRunner {
  /**
   * `abortAfterMs`: a newer request ends a call that has run longer than this (the
   * worker is replaced: StageWorker.abort), instead of waiting for it. Only for a
   * worker of its own: an abort ends every call on that worker. `restMs(ms)`: after a
   * call that took `ms`, the next one waits this long after it ended (a request made
   * later than that starts at once), so back-to-back requests keep the worker busy
   * only part of the time.
   */
  constructor(worker, { abortAfterMs = Infinity, restMs = null } = {}) {
    this.worker = worker;
    this.busy = false;
    this.next = null;
    this.abortAfterMs = abortAfterMs;
    this.restMs = restMs;
    this.started = 0;
    this.resting = 0; // a timer while the worker rests between calls
  }

  run(stage, request, { onProgress, more } = {}) {
    return new Promise((resolve, reject) => {
      if (this.next) this.next.reject(new CancelledError());
      this.next = { stage, request, resolve, reject, onProgress, more };
      if (this.busy && performance.now() - this.started > this.abortAfterMs) this.worker.abort();
      this.#pump();
    });
  }

  /**
   * The running call's inputs are out of date and a newer request will follow: the call
   * ends now if it has run longer than `abortAfterMs`, as that request would end it.
   */
  stale() {
    if (this.busy && performance.now() - this.started > this.abortAfterMs) this.worker.abort();
  }

  /** Ends the running call (if any) and drops the queued one: both callers get a CancelledError. */
  cancel() {
    if (this.next) { this.next.reject(new CancelledError()); this.next = null; }
    if (this.busy) this.worker.abort();
  }

  async #pump() {
    if (this.busy || this.resting || !this.next) return;
    const job = this.next;
    this.next = null;
    this.busy = true;
    this.started = performance.now();
    try {
      job.resolve(await this.worker.call(job.stage, job.request, { onProgress: job.onProgress, more: job.more }));
    } catch (e) {
      job.reject(e);
    } finally {
      this.busy = false;
      const rest = this.restMs?.(performance.now() - this.started) ?? 0;
      if (rest > 0) this.resting = setTimeout(() => { this.resting = 0; this.#pump(); }, rest);
      else this.#pump();
    }
  }
}

/**
 * The repetitions of an experiment's next slice, with `left` still to hand out over
 * `workers`: a quarter of each worker's share of what is left, at least one. So few
 * partials to merge (a partial is the same size whatever it covers: ≈ 120 KB for the
 * paper's 3000 episodes × 5 sets, and merging 200 of them took a second), and single
 * repetitions at the end, so the workers finish together.
 */
export function chunkSize(left, workers) {
  return Math.max(1, Math.floor(left / (4 * workers)));
}

/**
 * An experiment split across the workers of `pool`: each runs `experiment-slice` for a
 * chunk of repetitions at a time ([`chunkSize`]); a last call to `experiment-merge`
 * combines the exact partial sums, so the result does not depend on the number of
 * workers or the chunks. The pool is its owner's (the training workers, kept warm from
 * one run to the next) and is left running, except by a cancel, which must end them.
 * Returns {promise, cancel}. onProgress(done, total, etaSeconds), where `done` counts the
 * finished repetitions plus the running slices' finished episodes as fractions of one.
 * `more`: the request needs the second module (a discovery method's set). `onPreview(partials,
 * n)`: called after each slice that extends the finished runs 0..n (their parsed partial
 * sums, for stats.js previewOf), so the curves can be drawn while the rest run (each
 * worker's first slice is then 2 runs); without it the partials are never parsed on the
 * main thread.
 */
export function runExperiment(request, { onProgress, pool: kept, more = false, onPreview = null }) {
  const total = request.repetitions;
  const n = Math.max(1, Math.min(kept.length, total));
  const pool = kept.slice(0, n);
  let cancelled = false;
  let rejectAll;
  const t0 = performance.now();
  const promise = new Promise((resolve, reject) => {
    rejectAll = reject;
    const partials = [];
    let nextRep = 0;
    let done = 0;
    // Episodes of one repetition (all its sets), to count the episodes the running
    // slices report as fractions of repetitions.
    const perRep = (request.sets?.length ?? 0) * (request.agent?.episodes ?? 0);
    const running = new Map(); // worker → episodes its slice has finished
    const finished = new Map(); // with onPreview: slice start → {end, parsed partial}
    let previewed = 0;
    const report = () => {
      let part = 0;
      if (perRep > 0) for (const e of running.values()) part += e / perRep;
      const runs = Math.min(total, done + part);
      const elapsed = (performance.now() - t0) / 1000;
      if (runs > 0) onProgress?.(runs, total, runs < total ? (elapsed / runs) * (total - runs) : 0);
    };
    const base = JSON.stringify(request);
    const sliceRequest = (start, end) => `${base.slice(0, -1)},"reps":[${start},${end}]}`;
    const feed = async (w) => {
      while (!cancelled && nextRep < total) {
        const start = nextRep;
        // Previewed: each worker's first slice is 2 runs, so the first curves come early.
        const size = onPreview && start < 2 * n ? 2 : chunkSize(total - start, n);
        const end = Math.min(total, start + size);
        nextRep = end;
        const onSlice = (episodes) => { running.set(w, Math.min(episodes, (end - start) * perRep)); report(); };
        const { result } = await w.call('experiment-slice', sliceRequest(start, end), { parse: false, onProgress: onSlice, more });
        running.delete(w);
        partials.push(result);
        done += end - start;
        report();
        if (onPreview && !cancelled) {
          finished.set(start, { end, parsed: JSON.parse(result) });
          let upTo = previewed;
          while (finished.has(upTo)) upTo = finished.get(upTo).end;
          if (upTo > previewed && upTo < total) {
            previewed = upTo;
            const list = [];
            for (let s = 0; s < upTo; s = finished.get(s).end) list.push(finished.get(s).parsed);
            onPreview(list, upTo);
          }
        }
      }
    };
    Promise.all(pool.map(feed)).then(async () => {
      if (cancelled) return;
      // The merge request is built by string concatenation: the partials are never
      // parsed on the main thread.
      const mergeReq = `${base.slice(0, -1)},"partials":[${partials.join(',')}]}`;
      const { result } = await pool[0].call('experiment-merge', mergeReq, { parse: true, more });
      resolve(result);
    }).catch(reject);
  });
  return {
    promise,
    cancel() {
      if (cancelled) return;
      cancelled = true;
      // A slice cannot be stopped otherwise; the pool's owner starts anew.
      pool.forEach((w) => w.terminate());
      rejectAll(new CancelledError());
    },
  };
}

/**
 * An experiment run for the live curves on the kept workers of `pool`: slices of `chunk`
 * repetitions handed out in order (the first slice of each worker a single run, so the
 * first curves come after one run per worker), `onPreview(partials, n)` after each slice that extends
 * the finished runs 0..n (the parsed partial sums, for results.js previewOf), and the
 * core's experiment-merge of all of them at the end (the promise's result, the same as
 * runExperiment's). `stop()` hands out no more slices and drops what comes back, without
 * ending the workers (a newer change starts on them as soon as their slice is done).
 */
export function runLive(request, { pool, more = false, chunk = 2, onPreview }) {
  const total = request.repetitions;
  const base = JSON.stringify(request);
  const sliceRequest = (start, end) => `${base.slice(0, -1)},"reps":[${start},${end}]}`;
  let stopped = false;
  let nextRep = 0;
  const done = new Map(); // start → {end, text, parsed}
  let shown = 0; // runs 0..shown previewed
  const feed = async (w) => {
    while (!stopped && nextRep < total) {
      const start = nextRep;
      const end = Math.min(total, start + (start < pool.length ? 1 : chunk));
      nextRep = end;
      const { result } = await w.call('experiment-slice', sliceRequest(start, end), { parse: false, more });
      if (stopped) return;
      done.set(start, { end, text: result, parsed: JSON.parse(result) });
      let n = shown;
      while (done.has(n)) n = done.get(n).end;
      if (n > shown && n < total) {
        shown = n;
        const list = [];
        for (let s = 0; s < n; s = done.get(s).end) list.push(done.get(s).parsed);
        onPreview?.(list, n);
      }
    }
  };
  const promise = Promise.all(pool.slice(0, Math.max(1, Math.min(pool.length, Math.ceil(total / chunk)))).map(feed)).then(async () => {
    if (stopped) throw new CancelledError();
    const parts = [...done.keys()].sort((a, b) => a - b).map((s) => done.get(s).text);
    const { result } = await pool[0].call('experiment-merge', `${base.slice(0, -1)},"partials":[${parts.join(',')}]}`, { parse: true, more });
    if (stopped) throw new CancelledError();
    return result;
  });
  return { promise, stop() { stopped = true; } };
}
