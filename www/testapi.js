// The page's test API, `window.__playground`, for the browser tests (tests/e2e) and the
// curious console user; documented in docs/page.md. It answers with copies of plain data
// (results as the stages gave them), and its only actions are the ones a user has: paint
// a cell, draw a frame, run a stage in the stage worker. Nothing of the controllers'
// state is reachable through it.

/** The test API of the page `app` (playground.js's context). */
export function testApi(app) {
  const { store, state } = app;
  const copy = (x) => (x == null ? null : structuredClone(x));
  return Object.freeze({
    /** The core's stages: the first module's, then those only the second has (loaded when a card needs them). */
    stages: [...app.core.stages, ...(app.core.schema.stage_order ?? []).filter((x) => !app.core.stages.includes(x))],
    /** The second module: whether it was asked for, and the workers that run it. */
    more: () => ({ asked: app.core.moreAsked(), workers: app.workers.onMore() }),
    /** The world and the parameters, as the link encodes them. */
    world: () => copy({ ...state, cells: Array.from(state.cells) }),
    /** The link's fragment (without `#`). */
    link: () => app.link.encode(),
    /** 'none', 'current' or 'stale': whether `stage`'s result (or its `note:` message) belongs to the world on screen. */
    status: (stage) => store.status(stage),
    /** The result of `stage` (demos, options, experiment, agent, compare, plan, note:…) when current, else null. */
    result: (stage) => copy(store.current(stage)),
    /** The key of today's inputs of `stage` (`extra`: the set, for agent). */
    key: (stage, extra) => store.key(stage, extra),
    /** How many non-wall cells cannot reach the destination. */
    unreachable: () => store.reach.unreachable,
    /**
     * The request the page sends to `stage` now: demos, learn-options, experiment-slice
     * (without its slice), train (`set`), discover (every row: [[id, request]…]).
     */
    request(stage, set) {
      const R = app.requests;
      const shown = app.view.shown();
      const generated = store.current('demos')?.demonstrations ?? [];
      switch (stage) {
        case 'demos': return R.demos(state);
        case 'learn-options': return R.options(state, generated);
        case 'experiment-slice': return R.experiment(state, shown);
        case 'train': return R.train(state, set, shown);
        case 'discover': return R.compare(state, shown, generated);
        default: throw new Error(`no request of ${stage}`);
      }
    },
    /** One click of tool `t` (free, wall, pond, erase, dest, subgoal, test, waypoint) on cell (r, c). */
    paint: (t, r, c) => app.editor.paint(t, r, c),
    /**
     * Draws a frame now: {model: what the grid draws (gridview.js's model of the current
     * results), hash: FNV-1a of the canvas's pixels, s, ox, oy: the cell size and the
     * grid's corner in the canvas, css pixels}. `{fresh: true}`: drawn by a new painter,
     * every cell coloured anew (the frames before only recolour the cells that changed).
     */
    frame: (opts) => app.view.frame(opts),
    /** Runs `stage` in the stage worker: {result, ms}, or an error ({message, fatal}). */
    call: (stage, request) => app.workers.stage.call(stage, request),
    /** How often the stage worker has been started (1 + its replacements after crashes and aborts). */
    stageStarts: () => app.workers.stage.starts,
    /** Makes the stage worker report a crash, as a failing worker would. */
    crashStageWorker: (message) => app.workers.stage.worker.onerror(new ErrorEvent('error', { message })),
    /** The learning curves drawn: [{name, points, finite}]. */
    chartSeries: () => app.training.series(),
    /** The paper view's charts: points per curve of each; its last run ({id, change, setups, requests, results}). */
    paperSeries: () => app.paper.series(),
    paperRun: () => copy(app.paper.run()),
    /** Workers: training (alive, of the training role), kept (in the training pool), asked (the Workers field or the cores). */
    workers: () => ({ training: app.workers.live('training'), kept: app.training.kept(), asked: app.training.workers() }),
  });
}
