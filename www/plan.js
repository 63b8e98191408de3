// The live plan (value iteration) of the world on screen, for the heatmap and the arrows.
// Grids up to WORKER_PLAN_CELLS cells (32×32) are planned on the main thread, where value
// iteration takes well under a millisecond at 13×13, so painting shows the new values in
// the same frame. Bigger grids (128×128: ~70 ms per solve) are planned in a worker of
// their own, latest edit wins: the page keeps drawing the last values while the next ones
// are computed, and the main thread never blocks on a solve.
import { $, setText } from './dom.js';
import { LatestRunner, CancelledError } from './pool.js';
import { dynamicsArgs } from './requests.js';

const WORKER_PLAN_CELLS = 32 * 32;
export const NO_PLAN = Object.freeze({ values: null, optimal: null, info: null });

/** The planner: owns the planning worker; files each plan in the store under its key. */
export function createPlanner(app) {
  const { store, state, core, table } = app;
  // The planning worker, started with the first grid over 32×32 (none on the paper's world).
  let latest = null;
  // Solves back to back (a stroke): the next waits as long as the last one took, so the worker
  // takes at most half a core from the page (on two cores, the main thread's frames are
  // not kept waiting behind it), and the values still follow the stroke.
  const runner = () => (latest ??= new LatestRunner(app.workers.make((msg) => app.msg.fatal(`The planning worker failed: ${msg}. It was restarted; your work is saved.`)), { restMs: (ms) => ms }));
  const text = (i, ms, where) => `${state.width}×${state.height}, ${i.n_states} states · value iteration: ${i.sweeps} sweeps, residual ${i.relative_residual.toExponential(1)} ${i.converged ? '(converged)' : '(NOT converged)'} · ${ms.toFixed(1)} ms${where}`;
  const failed = (key, e) => {
    store.put('plan', key, NO_PLAN);
    $('plan-info').textContent = `No plan: ${table.words(e.message)}`;
  };

  /** The main thread's World takes the dynamics of the state (after an edit of them). */
  const setDynamics = () => core.setDynamics(app.requests.plan(state).dynamics);

  /** Plans the world on screen unless its plan is current; redraws. */
  function replan() {
    const key = store.key('plan');
    if (store.status('plan') === 'current') { app.view.draw(); return; }
    if (state.width * state.height > WORKER_PLAN_CELLS) {
      setText($('plan-info'), `${state.width}×${state.height} · planning…`);
      const { map, dynamics } = app.requests.plan(state);
      runner().run('@plan', { map, dynamics: dynamicsArgs(dynamics) }).then(({ result, ms }) => {
        store.put('plan', key, result);
        if (store.status('plan') === 'current') setText($('plan-info'), text(result.info, ms, ' in a worker'));
        app.view.draw();
      }, (e) => {
        if (e instanceof CancelledError || key !== store.key('plan')) return;
        failed(key, e);
        app.view.draw();
      });
      app.view.draw();
      return;
    }
    try {
      const t0 = performance.now();
      const plan = core.plan();
      store.put('plan', key, plan);
      $('plan-info').textContent = text(plan.info, performance.now() - t0, '');
    } catch (e) {
      failed(key, e);
      if (core.hasPanicked()) app.msg.fatal('The simulation core panicked (a bug). Your work is saved; reload the page to continue.');
    }
    app.view.draw();
  }

  return {
    replan,
    setDynamics,
    /** The plan of the world on screen, or NO_PLAN while it is being computed. */
    current: () => store.current('plan') ?? NO_PLAN,
  };
}
