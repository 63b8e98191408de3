// The cheap stages, demonstrations → options, re-run by themselves after every edit (the
// latest edit wins), their cards' lines, and the wait for them that training with the
// shown sets needs. Learning options can take tens of seconds on a big grid: it has a
// worker of its own, and a newer request (an edit) or Cancel ends a call that has run for
// more than a moment instead of queueing behind it.
import { $, downloadText, setText } from './dom.js';
import { LatestRunner, CancelledError } from './pool.js';
import { SHOWN_SETS } from './schema.js';

const plural = (k, word) => `${k} ${word}${k === 1 ? '' : 's'}`;
function unreachableText(u) {
  const n = Array.isArray(u) ? u.length : Number(u) || 0;
  return n ? `; ${n} start${n > 1 ? 's' : ''} cannot reach the destination` : '';
}

/** The pipeline; owns the options worker, the schedule of runs and the callers waiting for one. */
export function createPipeline(app) {
  const { store, state, table, requests } = app;
  const words = table.words;
  const latestDemos = new LatestRunner(app.workers.stage);
  const latestOptions = new LatestRunner(app.workers.make((msg) => app.msg.fatal(`The options worker failed: ${msg}. It was restarted; your work is saved.`)), { abortAfterMs: 300 });
  let cancelled = false;
  let timer = 0;
  let gen = 0;
  // Callers waiting for the demonstrations and options of the current world (training with
  // L fixed to the options shown): settled when the latest run has finished.
  let pending = false;
  const waiters = [];
  // The waypoints' module (waypoints.js: their layer, line and words), loaded when the
  // first is picked; `wp` once it is.
  let wp = null;
  let wpLoading = null;
  const waypointsModule = () => (wpLoading ??= import('./waypoints.js').then((m) => { wp = m; app.view.draw(); return m; }, () => (wpLoading = null)));

  $('options-cancel').onclick = () => { cancelled = true; latestOptions.cancel(); };
  $('options-retry').onclick = () => { cancelled = false; $('options-cancelled').hidden = true; schedule(); };
  $('json-options').onclick = () => {
    const o = store.current('options');
    if (!o) { app.msg.say('No learned options for this world yet: wait for the options card.'); return; }
    downloadText('options.json', JSON.stringify({ link: location.href, request: requests.options(state, store.current('demos')?.demonstrations), result: o }, null, 1), 'application/json');
  };

  function schedule() {
    pending = true;
    clearTimeout(timer);
    timer = setTimeout(run, 40);
  }
  const idle = () => (pending ? new Promise((r) => waiters.push(r)) : Promise.resolve());
  async function run() {
    const mine = ++gen;
    try {
      await stages(mine);
    } finally {
      if (mine === gen && !pending) waiters.splice(0).forEach((r) => r());
    }
  }

  /** With the random-tie expert: in how many states its optimal moves tie (none at the
   * paper's p = 2/3 in four rooms, so the switch then changes nothing). */
  function tiesText(st) {
    const plan = app.plan.current();
    if (st.params.demo_ties !== 'random' || !plan.optimal) return '';
    const d = st.destination[0] * st.width + st.destination[1];
    let n = 0;
    plan.optimal.forEach((m, i) => { if (i !== d && m & (m - 1)) n++; });
    return n ? ` · the expert's moves tie in ${n} states` : ' · no state has tied moves here, so random ties change nothing';
  }

  function optionsText(result, st, ms) {
    const chosenCells = result.chosen ?? [];
    const chosen = chosenCells.map((cell) => `(${cell.join(',')})`).join(' ');
    const nClusters = result.clusters?.length ?? new Set((result.labels ?? []).filter((l) => l >= 0)).size;
    const noise = (result.labels ?? []).filter((l) => l < 0).length;
    const { k, eps, min_points: minPts } = st.params;
    const singletons = st.params.noise === 'singletons';
    // Why there is no cluster, when the candidates are all noise (the default four rooms:
    // four candidates, each far from the others).
    const why = !nClusters && noise > 1 ? `; no ${minPts} candidates lie within eps = ${eps} of one another` : '';
    // What L chooses from: the clusters, and the noise points when each is its own group.
    const groups = nClusters + (singletons ? noise : 0);
    const noun = nClusters && singletons && noise ? 'group' : singletons && !nClusters ? 'singleton' : 'cluster';
    const take = !groups ? 'nothing to choose from' : groups <= k
      ? `k = ${k}: one subgoal from each of the ${plural(groups, noun)}`
      : `one subgoal from each of the top ${k} of ${plural(groups, noun)}`;
    return `${plural(result.candidates.length, 'candidate subgoal')} (greedy cover ${result.greedy_size}${result.exact_size != null ? `, exact cover ${result.exact_size}${result.proven_optimal ? ', proven optimal' : ', budget ran out'}` : ''}`
      + `${result.primitive_steps ? `; ${plural(result.primitive_steps, 'primitive step')}` : ''}) → DBSCAN: ${plural(nClusters, 'cluster')} + ${plural(noise, 'noise point')}`
      + `${noise ? (singletons ? ` (kept as singletons${why})` : ` (dropped${why})`) : ''} → ${take} gives ${chosenCells.length ? `L = ${chosen}` : 'no subgoal'} · ${ms.toFixed(0)} ms in a worker`;
  }

  async function stages(mine) {
    pending = false;
    const st = structuredClone(state);
    // The keys of the inputs these requests are built from: results are filed under them,
    // so a reply that arrives after another edit is never taken for the new world's.
    const demosKey = store.key('demos');
    const optionsKey = store.key('options');
    // With waypoints, the words about them (their module).
    const wm = st.waypoints.length ? await waypointsModule() : null;
    app.render();
    try {
      const { result, ms } = await latestDemos.run('demos', requests.demos(st));
      if (mine !== gen) return;
      const lengths = result.demonstrations.map((d) => d.actions.length);
      store.put('demos', demosKey, result);
      store.put('note:demos', demosKey, `${plural(lengths.length, 'demonstration')}, ${lengths.join(' + ')} = ${lengths.reduce((a, b) => a + b, 0)} steps${unreachableText(result.unreachable)} · ${ms.toFixed(0)} ms in a worker` + (st.handDemos.length ? ` · ${st.handDemos.length} hand-drawn` : '') + tiesText(st) + (wm?.switchesText(result) ?? ''));
    } catch (e) {
      if (e instanceof CancelledError) return;
      store.put('demos', demosKey, null);
      store.put('note:demos', demosKey, `No demonstrations: ${words(e.message)}`);
      if (st.params.demo_use !== 'hand') {
        store.put('options', optionsKey, null);
        store.put('note:options', optionsKey, 'No options: there are no demonstrations to learn them from (see the card above).');
        return;
      }
    }
    if (st.params.demo_use === 'hand' && !st.handDemos.length) {
      store.put('options', optionsKey, null);
      store.put('note:options', optionsKey, 'Draw a demonstration with the Demo tool first (or let the options learn from generated demonstrations).');
      return;
    }
    try {
      const demos = store.results.get('demos');
      cancelled = false;
      $('options-cancelled').hidden = true;
      // Progress (goal groups solved) and Cancel appear when the stage takes a while.
      const t0 = performance.now();
      const onProgress = ({ done, total }) => {
        if (mine !== gen || performance.now() - t0 < 400) return;
        $('options-progress-wrap').hidden = false;
        $('options-progress').value = done / total;
        const secs = (performance.now() - t0) / 1000;
        const left = done ? (secs / done) * (total - done) : NaN;
        $('options-progress-text').textContent = `${done} / ${total} goal groups solved${Number.isFinite(left) && done < total ? ` · about ${Math.ceil(left)} s left` : ''}`;
      };
      let reply;
      try {
        // With waypoints, the second module (it measures L against the planted structure).
        const req = requests.options(st, demos?.key === demosKey ? demos.value?.demonstrations : []);
        reply = await latestOptions.run('learn-options', req, { onProgress, more: !!req.demos?.waypoints });
      } finally {
        if (mine === gen) $('options-progress-wrap').hidden = true;
      }
      if (mine !== gen) return;
      app.editor.forgetHover();
      store.put('options', optionsKey, reply.result);
      store.put('note:options', optionsKey, optionsText(reply.result, st, reply.ms) + (wm?.plantedText(reply.result.planted) ?? ''));
    } catch (e) {
      if (e instanceof CancelledError) {
        if (cancelled && mine === gen) {
          $('options-cancelled').hidden = false;
          store.put('note:options', optionsKey, 'Not learned: cancelled.');
        }
        return;
      }
      store.put('options', optionsKey, null);
      store.put('note:options', optionsKey, `Options could not be learned: ${words(e.message)}`);
    }
  }

  /** The cards' lines: each stage's message, or its last one greyed while it re-runs. */
  function render() {
    const note = (id, stage, waiting) => {
      const el = $(id);
      const cur = store.current(`note:${stage}`);
      const old = store.stale(`note:${stage}`);
      el.classList.toggle('stale', cur == null && old != null);
      setText(el, cur ?? (old != null ? `${waiting} (out of date: ${old})` : waiting));
    };
    note('demos-info', 'demos', 'Generating demonstrations for the world on screen…');
    note('options-info', 'options', 'Learning options for the world on screen…');
    // The waypoints' line (their module: the page's HTML says none until one is picked).
    if (wp) wp.renderLine(app); else if (state.waypoints.length) waypointsModule();
  }

  /**
   * A stroke has changed the world and goes on: the options being learned are of the
   * world before it, and the run for the world after it starts when it ends (`schedule`).
   * A call that has run a while ends now, as that run would end it, instead of keeping
   * the cores from the stroke; callers waiting for the options wait for that run.
   */
  function hold() {
    pending = true;
    latestOptions.stale();
  }

  return {
    schedule,
    hold,
    render,
    /** The waypoints' grid layer and legend entry ({waypointLayer, waypointLegend}), once their module is loaded. */
    waypointMarks: () => wp?.MARKS,
    /**
     * The subgoals the options card shows, as [row, col], once the pipeline is idle (null:
     * none learned), when `sets` has a shown set; null otherwise.
     */
    async shownSubgoals(sets) {
      if (!sets.some((s) => s in SHOWN_SETS)) return null;
      await idle();
      return app.view.shown();
    },
  };
}
