// The paper view: the paper's six experiments (the core's `paper-setups`, as the paper
// sets them or with this page's settings), run one after the other on the training
// workers, each chart beside the paper's claims about it, and the claims judged on the run
// by the core's rules (`paper-verdicts`: the claims' words and rules are the core's,
// src/experiment/claims.rs; before a run each says "not run").
import { $, downloadText } from './dom.js';
import { LineChart } from './chart.js';
import { isCancelled } from './pool.js';
import { setLabel } from './schema.js';
import { seriesOf, learnedSet, runsAt, fmtNum, totalSteps, rateText } from './results.js';
import { previewOf } from './stats.js';
import { progressText } from './training.js';

/** The paper's claims, unjudged (see `unjudged` below). */
const CLAIMS_URL = new URL('./pkg/paper-claims.json', import.meta.url);

/** One verdict as a list item: the verdict, the claim, why, and the rule as its tooltip. */
function verdictItem(c) {
  const li = document.createElement('li');
  const v = document.createElement('b');
  v.className = `verdict v-${c.verdict.replace(/ /g, '-')}`;
  v.textContent = c.verdict;
  li.append(v, ` ${c.number}. ${c.claim} `);
  const why = document.createElement('span');
  why.className = 'muted small';
  why.textContent = c.verdict === 'not run' ? '' : `(${c.because})`;
  li.append(why);
  li.title = `Rule: ${c.rule}`;
  return li;
}

/** The paper view; owns its six charts and its last run (its requests and results so far). */
export function createPaperView(app) {
  const { state, table } = app;
  const { say } = app.msg;
  const charts = [];
  let run = null;

  const box = $('paper-grid');
  for (const s of app.paperSetups) {
    const item = document.createElement('article');
    item.className = 'paper-item';
    item.innerHTML = `<h3>${s.title}</h3><div class="chart-wrap"><canvas aria-label="Figure ${s.figure} curves"></canvas><div class="chart-tip" hidden></div></div><div class="legend"></div><p class="claim measured"></p><ul class="verdicts" aria-label="The paper's claims about figure ${s.figure}"></ul>`;
    box.append(item);
    const c = new LineChart(item.querySelector('canvas'), item.querySelector('.chart-tip'), { compact: true });
    c.emptyText = 'Run the paper experiments';
    charts.push({ chart: c, item, figure: s.figure });
  }
  const general = document.createElement('article');
  general.className = 'paper-item paper-general';
  general.innerHTML = '<h3>The general claims (end of §4.2 and §5), judged when all six experiments have run</h3><ul class="verdicts" aria-label="The paper\'s general claims"></ul>';
  box.append(general);

  /** The claims, each under its figure's chart and the general ones below the six. */
  function showClaims(claims) {
    for (const c of charts) c.item.querySelector('.verdicts').replaceChildren(...claims.filter((x) => x.figures.includes(c.figure)).map(verdictItem));
    general.querySelector('.verdicts').replaceChildren(...claims.filter((x) => !x.figures.length).map(verdictItem));
  }
  // The paper's claims before any run: the core's words, each "not run" (the second
  // module's `paper-verdicts` on no outcomes, written by scripts/build-wasm.sh, so the
  // paper view does not load that module before a run ends).
  let unjudged = [];
  fetch(CLAIMS_URL).then((r) => {
    if (!r.ok) throw new Error(`${r.status} ${r.statusText}`);
    return r.json();
  }).then((doc) => {
    unjudged = doc.claims;
    if (!run?.results.length) showClaims(unjudged);
  }).catch((e) => say(`The paper's claims could not be loaded: ${e.message ?? e}. Are you offline? They load once, then work offline.`, 'error'));

  /** The paper's claims judged on the run so far. */
  async function showVerdicts() {
    if (!run) return;
    const outcomes = run.results.map((results, k) => ({ id: run.setups[k].id, results }));
    try {
      showClaims((await app.workers.stage.call('paper-verdicts', { outcomes }, { more: true })).result.claims);
    } catch (e) { say(`The claims could not be judged: ${table.words(e.message)}`, 'error'); }
  }

  /** One experiment's chart, legend and measured line. */
  function showOne(k, setup, req, res) {
    const c = charts[app.paperSetups.findIndex((x) => x.figure === setup.figure)] ?? charts[k];
    const series = seriesOf(res);
    c.chart.set(series, { log: state.params.log_scale, window: req.window ?? 20 });
    c.item.querySelector('.legend').innerHTML = series.map((s) => `<span class="small"><i style="background:${s.colour}"></i> ${s.name}</span>`).join(' ');
    const finals = res.sets.map((s) => `${setLabel(s.name)} ${fmtNum(s.summary.last)}`).join(', ');
    const how = state.params.paper_switches ? ", with this page's settings" : '';
    // Whether L holds the destination decides most of the paper's claims about L.
    const l = learnedSet(res);
    const held = l ? ` L held the destination in ${runsAt(l.summary.subgoal_runs, req.destination)} of ${res.repetitions} runs.` : '';
    c.item.querySelector('.measured').textContent = `Here (${res.repetitions} runs × ${res.episodes} episodes${how}), mean steps over the last ${res.sets[0]?.summary.summary_episodes ?? 20} episodes: ${finals}.${held}`;
  }

  async function start(scale) {
    let setups;
    const change = app.requests.paperChange(state, app.paperSetups[0]?.sets ?? []);
    // The kept training workers for all six experiments: they stay warm (compiled,
    // optimised code) from one experiment to the next. With the methods' sets, the
    // first of them (on the second module) lays out the six.
    const pool = app.training.trainingPool();
    const more = app.requests.needsMore('paper-setups', { change });
    try {
      ({ result: setups } = await (more ? pool[0] : app.workers.stage).call('paper-setups', change ? { scale, change } : { scale }, { more }));
    } catch (e) { say(`The paper setups could not be loaded: ${e.message}`, 'error'); return; }
    const list = setups.setups;
    run = { id: (run?.id ?? 0) + 1, change, setups: list, requests: list.map((x) => x.request ?? x), results: [] };
    showClaims(unjudged);
    const total = list.reduce((a, x) => a + (x.request ?? x).repetitions, 0);
    const t0 = performance.now();
    let doneBefore = 0;
    for (let k = 0; k < list.length; k++) {
      const req = list[k].request ?? list[k];
      try {
        // The figure is drawn as its runs come in (the first runs' curves), then once more
        // from the core's merge of all of them.
        const c = charts[app.paperSetups.findIndex((x) => x.figure === list[k].figure)] ?? charts[k];
        const preview = (partials, n) => {
          c.chart.set(seriesOf(previewOf(partials, n)), { log: state.params.log_scale, window: req.window ?? 20 });
          c.item.querySelector('.measured').textContent = `Running: the curves of ${n} of ${req.repetitions} runs so far…`;
        };
        const res = await app.training.startExperiment(req, (done) => {
          const all = doneBefore + done;
          const el = (performance.now() - t0) / 1000;
          $('paper-progress').value = all / total;
          $('paper-progress-text').textContent = progressText(all, total, (el / all) * (total - all));
        }, pool, preview);
        doneBefore += req.repetitions;
        run.results.push(res);
        $('paper-json').disabled = false;
        showOne(k, list[k], req, res);
        await showVerdicts();
      } catch (e) {
        if (!isCancelled(e)) say(`Paper experiment ${k + 1} failed: ${e.message}`, 'error');
        $('paper-progress-text').textContent = isCancelled(e) ? 'Cancelled' : 'Failed';
        return;
      }
    }
    $('paper-progress').value = 1;
    const secs = (performance.now() - t0) / 1000;
    const steps = run.results.reduce((a, r) => a + totalSteps(r), 0);
    $('paper-progress-text').textContent = `${total} / ${total} runs · done in ${secs.toFixed(1)} s · ${rateText(steps, secs)}`;
  }

  $('paper-quick').onclick = () => start('quick');
  $('paper-full').onclick = () => {
    if (confirm('The full size is the paper\'s 200 runs × 3000 episodes for each of the six experiments: several minutes on all cores. Run it?')) start('full');
  };
  // The six requests and what each gave (as far as the run got), with the link.
  $('paper-json').onclick = () => {
    if (!run?.results.length) { say('Run the paper experiments first.'); return; }
    const runs = run.results.map((result, k) => ({ id: run.setups[k].id, figure: run.setups[k].figure, request: run.requests[k], result }));
    downloadText('paper-experiments.json', JSON.stringify({ link: location.href, change: run.change, runs }, null, 1), 'application/json');
  };

  return {
    /** Its buttons: it runs its own sets; with this page's settings it reads their fields too. */
    render() {
      const blocked = state.params.paper_switches ? app.controls.blocking() : '';
      $('paper-quick').disabled = app.training.busy() || !!blocked || !app.ready;
      $('paper-full').disabled = $('paper-quick').disabled;
    },
    chartOptions() { for (const c of charts) c.chart.options({ log: state.params.log_scale }); },
    /** For the test API: points per curve of each chart, and the last run. */
    series: () => charts.map((c) => c.chart.series.map((x) => x.mean.length)),
    run: () => run,
  };
}
