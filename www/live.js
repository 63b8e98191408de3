// Live curves (issue 30 §3): while the Train card's Live switch is on, every change that
// makes the curves out of date (a parameter, the sets, a painted wall, …) retrains them in
// the background with the Live runs (at most 64) on the kept training workers, the
// newest change winning: the run of an older change hands out no more slices and its
// results are dropped. The curves are drawn as the runs come in (the first runs' curves
// from the slices' partial sums, stats.js previewOf) and once more from the core's
// merge of all of them, which is then the experiment's result like a Train click's. The
// band is a 95 % t-interval of the mean over the runs. Live runs the Train card's
// protocol: held-out curves pool every test goal's runs, the switch's are marked.
//
// A link that opens with Live on waits for the first change (its training is one click
// away, as every link's is). Each drawing is marked for the benchmark
// (scripts/bench-live.mjs): performance marks `live:first` and `live:done`, whose detail
// says {key, runs, ms since the change}.
import { runLive, isCancelled } from './pool.js';
import * as stats from './stats.js';

/** The live controller; owns the live run going on and when its change was seen. */
export function createLive(app) {
  const { state, store, requests, table } = app;
  /** The run going on: {key, stop(), t0}. */
  let job = null;
  /** Whether a change was made on this page since Live was switched on. */
  let armed = false;

  function stop() {
    job?.stop();
    job = null;
  }

  /** Starts the live run of the inputs of `key` (the experiment's key now). */
  async function start(key) {
    const t0 = performance.now();
    const mine = { key, t0, stopped: false, run: null, stop() { this.stopped = true; this.run?.stop(); } };
    job = mine;
    let req;
    try {
      const shown = await app.pipeline.shownSubgoals(state.params.sets);
      if (mine.stopped) return;
      req = requests.experiment(state, shown);
    } catch (e) {
      if (job === mine) { store.put('note:experiment', key, `Live: not started: ${table.words(e.message)}`); job = null; }
      return;
    }
    const pool = app.training.trainingPool();
    let first = true;
    const run = runLive(req, {
      pool,
      more: requests.needsMore('experiment-slice', req),
      onPreview: (partials, n) => {
        if (mine.stopped || store.key('experiment') !== key) return;
        // Held-out: the slices' pooled sums are over each repetition's run on every test
        // goal (n × goals runs); the switch's curves run across it as the merge's do.
        const goals = partials[0].goals?.length || 1;
        app.training.showLive({ ...stats.previewOf(partials, n * goals), protocol: req.protocol, request: req }, req, stats, n);
        if (first) performance.mark('live:first', { detail: { key, runs: n, ms: performance.now() - t0 } });
        first = false;
        showProgress(n, req.repetitions);
      },
    });
    mine.run = run;
    if (mine.stopped) run.stop();
    try {
      const res = await run.promise;
      if (mine.stopped) return;
      res.request = req;
      store.put('experiment', key, res);
      const secs = (performance.now() - t0) / 1000;
      store.put('note:experiment', key, `Live: ${req.repetitions} runs × ${req.agent?.episodes} episodes, drawn ${secs.toFixed(2)} s after the change`);
      app.training.showResults(res);
      performance.mark('live:done', { detail: { key, runs: req.repetitions, ms: performance.now() - t0 } });
    } catch (e) {
      if (!isCancelled(e) && job === mine) store.put('note:experiment', key, `Live: failed: ${table.words(e.message)}`);
    } finally {
      if (job === mine) job = null;
    }
  }

  function showProgress(n, total) {
    const el = document.getElementById('progress');
    el.value = n / total;
    document.getElementById('progress-text').textContent = `Live: ${n} / ${total} runs…`;
  }

  return {
    /** Called on every frame: starts, or restarts, the live run when the curves are out of date. */
    tick() {
      if (!state.params.live) { if (job) stop(); armed = false; return; }
      if (!armed || app.training.busy() || !app.ready) return;
      const key = store.key('experiment');
      if (job?.key === key) return;
      if (store.status('experiment') === 'current') { if (job) stop(); return; }
      if (app.training.blocked()) { if (job) stop(); return; }
      stop();
      start(key);
    },
    /** A change of the page's world or parameters (the link's `edited`): Live may run. */
    changed() { if (state.params.live) armed = true; },
    /** A Train click takes over. */
    stop,
    busy: () => !!job,
  };
}
