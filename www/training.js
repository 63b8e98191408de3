// The Train card and the learning curves: the experiment split over the training
// workers (kept between runs so their wasm stays compiled and optimised), its progress,
// its curves and summary, and whether Train can start. The one run at a time (an
// experiment, the paper view's six or one agent) is this controller's: `track` it, and
// Cancel ends it.
import { $, download, downloadText, setText, setProp } from './dom.js';
import { runExperiment, CancelledError } from './pool.js';
import { setLabel } from './schema.js';
import { setColour, fmtNum, totalSteps, rateText } from './results.js';
import { paintEmpty } from './canvasframe.js';
import * as statsModule from './stats.js';

export function progressText(done, total, eta) {
  return `${Math.floor(done)} / ${total} runs${done < total ? ` · about ${eta < 90 ? `${Math.ceil(eta)} s` : `${Math.ceil(eta / 60)} min`} left` : ' · merging'}`;
}

/**
 * The summary table's body: the core's summary lines (the `summary` stage), as HTML;
 * `extra`: more columns after `all`, [[heading, (line index) → cell HTML]].
 */
function summaryRows(sum, extra = []) {
  const k = sum.summary_episodes ?? 20;
  const cols = [['first', `first ${k}`], ['last', `last ${k}`], ['all', 'all'], ['capped_fraction', 'capped'], ['mean_subgoals', 'subgoals'], ['destination_runs', 'dest.']];
  const fmt = (key, v) => (key === 'capped_fraction' ? `${(100 * v).toFixed(v && v < 0.01 ? 2 : 0)} %` : fmtNum(v));
  const one = (v) => v.toFixed(Math.abs(v) >= 100 ? 0 : 1);
  const cell = (line, key) => {
    const runs = line.subgoal_runs;
    const iv = line.intervals?.[key];
    if (iv) {
      // The mean, its interval over the runs and the marks of the paired tests (the core's
      // summary lines: ↓ the column's best, * differs from A, † differs from the best).
      const marks = iv.marks ? ` <span class="marks">${iv.marks}</span>` : '';
      return `<td title="${sum.level} interval over the ${sum.repetitions} runs: ${one(iv.lower)} to ${one(iv.upper)}">${one(iv.mean)}${marks}<span class="ci">[${one(iv.lower)}, ${one(iv.upper)}]</span></td>`;
    }
    if (key === 'mean_subgoals') {
      // What the set held across the runs, most frequent first (e.g. what L learned).
      const top = runs.slice(0, 6).map(([r, c, n]) => `(${r},${c}) in ${n}`).join(', ');
      return `<td${top ? ` title="subgoals across the ${sum.repetitions} runs: ${top}${runs.length > 6 ? ', …' : ''}"` : ''}>${fmt(key, line[key])}</td>`;
    }
    if (key === 'destination_runs') {
      if (!runs.length || line.destination_runs == null) return '<td>–</td>';
      const n = line.destination_runs;
      return `<td title="runs whose set has the destination as a subgoal: ${n} of ${sum.repetitions}">${Math.round((100 * n) / sum.repetitions)} %</td>`;
    }
    return `<td>${fmt(key, line[key])}</td>`;
  };
  const [means, rest] = [cols.slice(0, 3), cols.slice(3)];
  return {
    head: `<tr><th>Set</th>${means.map(([, h]) => `<th>${h}</th>`).join('')}${extra.map(([h]) => `<th>${h}</th>`).join('')}${rest.map(([, h]) => `<th>${h}</th>`).join('')}</tr>`,
    body: sum.lines.map((line, i) => `<tr><td><i class="sw" style="background:${setColour(line.set, i)}"></i> ${setLabel(line.set)}</td>${means.map(([key]) => cell(line, key)).join('')}${extra.map(([, f]) => f(i)).join('')}${rest.map(([key]) => cell(line, key)).join('')}</tr>`).join(''),
  };
}

/** The `summary` stage's lines for `sets` of a result (its level in words beside them). */
function summaryOf(core, res, sets, repetitions) {
  const sum = core.run('summary', { results: { repetitions, destination: res.destination, intervals: res.intervals, sets: sets.map(({ name, summary }) => ({ name, summary })) } });
  sum.level = res.intervals ? `${Math.round(1000 * res.intervals.level) / 10} %` : '';
  return sum;
}

/** The runs behind a result's pooled curves and table: repetitions × test goals under held-out. */
export const pooledRuns = (res) => res.runs ?? res.repetitions;

/** The training controller; owns the chart, the training workers and the run going on. */
export function createTraining(app) {
  const { store, state, table, requests } = app;
  // The chart's code (chart.js) is loaded when the first curves are drawn: a first visit
  // has none to draw until Train. Until then the canvas shows the chart's empty state.
  let chart = null;
  let chartLoading = null;
  const empty = new ResizeObserver(() => paintEmpty($('chart'), 'Train to see the curves'));
  empty.observe($('chart'));
  const loadChart = () => (chartLoading ??= import('./chart.js').then((m) => { empty.disconnect(); chart = new m.LineChart($('chart'), $('chart-tip')); }, (e) => {
    chartLoading = null;
    app.msg.say(`The chart could not be loaded (${e.message ?? e}): reload the page to see the curves.`);
    throw e;
  }));
  let running = null;
  let started = 0;
  let pool = null;
  const failed = (m) => app.msg.fatal(`A training worker failed: ${m}`);

  /** The Workers field, or the cores. */
  function workers() {
    const n = Number($('workers').value);
    return Number.isInteger(n) && n >= 1 ? Math.min(n, 32) : navigator.hardwareConcurrency || 2;
  }
  /**
   * The training workers: made on the first run, made anew when the worker count changes
   * or after a cancel, which has to end them (a fresh worker runs its first slices in V8's
   * baseline code, so they are kept otherwise).
   */
  function trainingPool() {
    const n = workers();
    if (!pool || pool.length !== n || pool.some((w) => w.terminated)) {
      pool?.forEach((w) => w.terminate());
      pool = Array.from({ length: n }, () => app.workers.make(failed, 'training'));
    }
    return pool;
  }
  function setRunning(on) {
    for (const id of ['cancel', 'paper-cancel', 'agent-cancel']) $(id).disabled = !on;
    $('agent-train').disabled = on;
    app.render(); // Train and the paper's buttons
  }
  /** Makes `job` ({cancel}) the run going on until `promise` settles; returns that promise. */
  function track(job, promise) {
    running = job;
    started = performance.now();
    setRunning(true);
    return promise.finally(() => { running = null; setRunning(false); });
  }
  /**
   * Runs the experiment `request` on the training workers (`kept`: the ones the paper view
   * took for all six); `onPreview` as runExperiment's (the curves of the runs done so far).
   */
  function startExperiment(request, onProgress, kept = trainingPool(), onPreview = null) {
    const job = runExperiment(request, { onProgress, pool: kept, more: requests.needsMore('experiment-slice', request), onPreview });
    return track(job, job.promise);
  }

  /**
   * Draws curves (the chart, its legend and text alternative) of `res` ({repetitions,
   * sets: [{name, mean, stderr}]}); `stats`: stats.js (its interval bands).
   */
  function showCurves(res, stats) {
    // Drawn in call order once the chart is loaded (the last call's curves stay).
    if (!chart) { loadChart().then(() => showCurves(res, stats), () => {}); return; }
    const series = stats.intervalSeriesOf(res);
    // The goal switch: a line before its first episode on the new goal.
    const at = res.protocol === 'switch' ? res.request?.switch_episode : null;
    chart.set(series, { log: state.params.log_scale, window: state.params.window, marks: at ? [{ at, label: `goal switch (episode ${at + 1})` }] : [] });
    $('legend').replaceChildren(...series.map((s) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.setAttribute('aria-pressed', 'true');
      b.innerHTML = `<i style="background:${s.colour}"></i>${s.name}`;
      b.onclick = () => { s.visible = !s.visible; b.setAttribute('aria-pressed', String(s.visible)); chart.draw(); };
      return b;
    }), Object.assign(document.createElement('span'), { className: 'band-key muted small', textContent: '▒ 95 % t-CI', title: `The band is a 95 % confidence interval of the mean over the ${res.repetitions} runs (Student's t with ${res.repetitions - 1} degrees of freedom × the standard error), smoothed like the curve.` }));
  }

  /** Draws an experiment's curves and summary (once per new result; render greys them when out of date). */
  /**
   * The curves the chart shows of a result: the pooled ones, or under held-out those of
   * the test goal chosen in the menu beside the legend (`goal`: its index, or -1).
   */
  function curvesOf(res, goal) {
    const g = res.goals?.[goal];
    return g ? { repetitions: res.repetitions, sets: g.sets, protocol: res.protocol, request: res.request } : { ...res, repetitions: pooledRuns(res) };
  }

  /** Draws an experiment's curves and summary (once per new result; render greys them when out of date). */
  function showResults(res) {
    app.view.draw();
    const runs = pooledRuns(res);
    const goals = res.goals ?? [];
    const goalName = (g, j) => `T${j + 1} (${g.destination.join(',')})`;
    // Held-out: which curves the chart shows, pooled or one test goal's.
    const menu = $('curves-of');
    menu.hidden = !goals.length;
    menu.replaceChildren(new Option(`pooled over the ${goals.length} test goals`, '-1'), ...goals.map((g, j) => new Option(`test goal ${goalName(g, j)}`, String(j))));
    menu.onchange = () => showCurves(curvesOf(res, Number(menu.value)), statsModule);
    showCurves(curvesOf(res, -1), statsModule);
    // The core's summary lines (the same as the command line's table): first/last = mean
    // steps of the first/last `summary_episodes` episodes over all runs, all = of every
    // episode; the runs whose set held the destination.
    let sum;
    let perGoal;
    try {
      sum = summaryOf(app.core, res, res.sets, runs);
      perGoal = goals.map((g) => summaryOf(app.core, res, g.sets, res.repetitions));
    } catch (e) {
      $('summary').tBodies[0].innerHTML = `<tr><td class="why">The summary could not be made: ${table.words(e.message)}</td></tr>`;
      $('goal-tables').replaceChildren();
      return;
    }
    // The goal switch: each set's mean steps before and after it (the core's summary).
    const at = res.protocol === 'switch' ? res.request?.switch_episode : null;
    const switchCols = at == null ? [] : [['before', (i) => `<td>${fmtNum(res.sets[i].summary.before_switch)}</td>`], ['after', (i) => `<td>${fmtNum(res.sets[i].summary.after_switch)}</td>`]];
    // The chart's text alternative: each curve's first and last mean, in words (the table
    // below has the numbers in full).
    const k = sum.summary_episodes ?? 20;
    const where = goals.length ? `, pooled over ${goals.length} test goals (${goals.map(goalName).join(', ')}; ${runs} runs in all)`
      : at != null ? `, the destination moving to a new goal at episode ${at + 1}` : '';
    $('chart-text').textContent = `Learning curves, mean steps per episode over ${res.repetitions} runs of ${res.episodes} episodes${where} (lower is better): `
      + sum.lines.map((l, i) => `${setLabel(l.set)} from ${fmtNum(l.first)} in the first ${k} episodes to ${fmtNum(l.last)} in the last ${k}${at != null ? ` (${fmtNum(res.sets[i].summary.before_switch)} before the switch, ${fmtNum(res.sets[i].summary.after_switch)} after)` : ''}`).join('; ') + '.';
    const { head, body } = summaryRows(sum, switchCols);
    $('summary').tHead.innerHTML = head;
    $('summary').tBodies[0].innerHTML = body;
    const ivs = res.intervals ? ` [lower, upper]: ${sum.level} percentile-bootstrap interval over the runs; paired sign-flip tests, Holm-corrected per column: ↓ the column's best, * differs from A, † differs from the best (p < ${(1 - res.intervals.level).toFixed(2)});` : '';
    const what = goals.length ? `Pooled over the ${goals.length} held-out test goals: ${runs} runs (${res.repetitions} repetitions × ${goals.length} goals)` : `${res.repetitions} runs`;
    const switched = at != null ? ` before / after = mean steps per episode on the destination (episodes 1–${at}) and on the new goal (from episode ${at + 1});` : '';
    $('summary-caption').textContent = `${what} × ${res.episodes} episodes: mean steps per episode (the chart's band: a 95 % t-interval of the mean over the ${runs} runs);${ivs}${switched} capped = episodes cut at the cap; subgoals = mean number of subgoal options in the set (hover: which ones); dest. = runs in which the destination is one of them.`;
    // Held-out: one table per test goal, over its own runs (one per repetition).
    $('goal-tables').replaceChildren(...goals.map((g, j) => {
      const d = document.createElement('details');
      d.className = 'goal-table';
      d.open = goals.length <= 2;
      const rows = summaryRows(perGoal[j]);
      d.innerHTML = `<summary>Test goal ${goalName(g, j)}: ${res.repetitions} runs</summary><div class="table-scroll"><table class="summary" data-goal="${j}"><thead>${rows.head}</thead><tbody>${rows.body}</tbody></table></div>`;
      return d;
    }));
  }

  /** Why each set cannot run now (setReasons, with the subgoals the options card shows). */
  const setsWhy = () => requests.setReasons(state, app.view.shown()?.length ?? null);
  /**
   * Why Train cannot start now, in the page's words ('' when it can): a field it needs
   * holds a value that is not allowed, or no ticked option set can run.
   */
  function blocked(why = setsWhy()) {
    const ticked = state.params.sets;
    if (!ticked.length || app.controls.invalid('sets')) return 'Tick at least one option set.';
    const field = app.controls.blocking();
    if (field) return field;
    if (store.maps.cellOfState.length - store.reach.unreachable <= 1) return 'The destination is walled in: no cell can reach it. Open a way to it first.';
    if (ticked.every((x) => x in why)) return `No ticked set can run: ${ticked.map((x) => `${setLabel(x)}: ${why[x]}`).join('; ')}.`;
    return '';
  }

  $('train').onclick = async () => {
    if (blocked()) { app.render(); return; }
    app.live.stop(); // a Train click takes over from a live run
    let req;
    let key;
    try {
      const shown = await app.pipeline.shownSubgoals(state.params.sets);
      key = store.key('experiment');
      req = requests.experiment(state, shown);
    } catch (e) {
      store.put('note:experiment', store.key('experiment'), `Not started: ${table.words(e.message)}`);
      return;
    }
    $('progress').value = 0;
    $('progress-text').textContent = `0 / ${req.repetitions} runs · starting ${Math.min(workers(), req.repetitions)} workers`;
    const t0 = performance.now();
    try {
      const res = await startExperiment(req, (done, total, eta) => { $('progress').value = done / total; $('progress-text').textContent = progressText(done, total, eta); });
      $('progress').value = 1;
      const secs = (performance.now() - t0) / 1000;
      res.request = req;
      store.put('experiment', key, res);
      const goals = res.goals ? ` × ${res.goals.length} test goals` : '';
      store.put('note:experiment', key, `${req.repetitions} / ${req.repetitions} runs${goals} · done in ${secs.toFixed(1)} s · ${rateText(totalSteps(res), secs)}`);
      showResults(res);
    } catch (e) {
      $('progress').value = 0;
      // A cancel is said about the page as it is now; a failure belongs to the run's inputs.
      if (e instanceof CancelledError) { store.put('note:experiment', store.key('experiment'), 'Cancelled'); return; }
      store.put('note:experiment', key, `Failed: ${table.words(e.message)}`);
    }
  };
  const cancel = () => running?.cancel();
  for (const id of ['cancel', 'paper-cancel']) $(id).onclick = cancel;
  $('stale-train').onclick = () => $('train').click();
  $('csv').onclick = () => {
    const results = store.any('experiment');
    if (!results) { app.msg.say('Train first: there are no curves yet.'); return; }
    const head = ['episode', ...results.sets.flatMap((s) => [`${s.name} mean`, `${s.name} stderr`])];
    const n = Math.max(...results.sets.map((s) => s.mean.length));
    const rows = [head.join(',')];
    for (let i = 0; i < n; i++) rows.push([i + 1, ...results.sets.flatMap((s) => [s.mean[i], s.stderr[i]])].join(','));
    downloadText('learning-curves.csv', rows.join('\n') + '\n', 'text/csv');
  };
  $('json-results').onclick = () => {
    const results = store.any('experiment');
    if (!results) { app.msg.say('Train first: there are no results yet.'); return; }
    // The request is in the file, so results that are out of date still say what they are of.
    downloadText('results.json', JSON.stringify({ link: location.href, current: store.status('experiment') === 'current', ...results }, null, 1), 'application/json');
  };
  $('png-chart').onclick = () => { if (chart) download('learning-curves.png', chart.png()); };
  // Closing or reloading while a run is going asks first (the run would be lost).
  window.addEventListener('beforeunload', (e) => {
    if (running && performance.now() - started > 3000) { e.preventDefault(); e.returnValue = ''; }
  });

  /** The card: which sets cannot run and why, whether Train can start, the run's line, the curves greyed when out of date. */
  function render() {
    const why = setsWhy();
    for (const cb of document.querySelectorAll('input[data-multi=sets]')) {
      const reason = why[cb.value];
      setProp(cb, 'disabled', !!reason);
      cb.parentElement.classList.toggle('unavailable', !!reason);
      setProp(cb.parentElement, 'title', reason ? `${setLabel(cb.value)} cannot run: ${reason}` : table.setHelp[cb.value] ?? '');
    }
    const left = state.params.sets.filter((x) => x in why);
    setProp($('sets-why'), 'hidden', !left.length);
    setText($('sets-why'), left.length ? `Left out of the run: ${[...new Set(left.map((x) => why[x]))].map((r) => `${left.filter((x) => why[x] === r).map(setLabel).join(' and ')} (${r})`).join('; ')}.` : '');
    const reason = blocked(why);
    setProp($('train'), 'disabled', !!running || !!reason || !app.ready);
    setProp($('train'), 'title', !app.ready ? 'Loading the simulation core…' : reason || 'Train every ticked set that can run');
    setText($('train-why'), reason);
    setProp($('train-why'), 'hidden', !reason);
    // The training's note (done / failed / cancelled) belongs to its inputs.
    setProp($('param-repetitions'), 'disabled', state.params.live);
    setProp($('param-repetitions'), 'title', state.params.live ? `Live is on: it trains the Live runs (${state.params.live_runs}, under Agent parameters)` : '');
    if (!running && !app.live.busy()) {
      const n = store.current('note:experiment');
      setText($('progress-text'), n ?? '');
      if (n == null) setProp($('progress'), 'value', 0);
    }
    const stale = store.status('experiment') === 'stale';
    setProp($('results-stale'), 'hidden', !stale);
    $('card-results').classList.toggle('stale', stale);
  }

  return {
    render,
    track,
    showResults,
    /** Live: the curves of the runs done so far (stats.js previewOf, `stats` that module), while the rest run. */
    showLive(preview, req, stats, n = preview.repetitions) {
      showCurves(preview, stats);
      $('summary-caption').textContent = `Live: ${n} of ${req.repetitions} runs so far${preview.repetitions !== n ? ` (pooled over the test goals: ${preview.repetitions} runs)` : ''}…`;
    },
    blocked: () => blocked(),
    trainingPool,
    startExperiment,
    cancel,
    busy: () => !!running,
    /** The chart follows the log-scale switch and the smoothing window. */
    chartOptions() { chart?.options({ log: state.params.log_scale, window: state.params.window }); app.paper.chartOptions(); },
    /** For the test API: the chart's series (points drawn, all finite?). */
    series: () => (chart?.series ?? []).map((x) => ({ name: x.name, points: x.sm?.length ?? 0, finite: Array.from(x.sm ?? []).every(Number.isFinite) })),
    /** For the test API: the training workers that are alive, kept, and asked for. */
    kept: () => pool?.filter((w) => !w.terminated).length ?? 0,
    workers,
  };
}
