// The transfer protocols on the page (issue 29 §5): test goals picked on the four-rooms
// grid with the Test goal tool, a held-out run whose per-goal and pooled tables and
// interval bands are the native command line's numbers for the request the page made, a
// goal switch with its marked curve and before/after columns, the bad inputs each with
// the core's message beside its field and Train blocked, a wall painted over a picked
// test goal, and the link that carries it all.
//   node tests/e2e/transfer.mjs          (needs www/pkg and target/release/options-playground)
import { existsSync } from 'node:fs';
import { harness, pipelineDone, train, cellCentre, chooseSets, setParam, text, native, firstDifference, nativeBin } from './harness.mjs';

const h = await harness('transfer');
const { check, step } = h;

/** Clicks cell (r, c) with the mouse, as a user does, with the tool whose title starts with `title`. */
async function clickCell(p, title, r, c) {
  await p.click(`label[title^="${title}"]`);
  await p.mouse.click(...(await cellCentre(p, r, c)));
}
const TEST = 'Pick / unpick a test goal';
/** What the page says about Train and the fields now. */
const why = (p) => p.evaluate(() => ({
  train: document.getElementById('train-why').textContent,
  disabled: document.getElementById('train').disabled,
  goals: document.getElementById('test-goals-error').hidden ? '' : document.getElementById('test-goals-error').textContent,
  switchEpisode: document.getElementById('param-switch_episode-error').hidden ? '' : document.getElementById('param-switch_episode-error').textContent,
  level: document.getElementById('param-level-error').hidden ? '' : document.getElementById('param-level-error').textContent,
}));
/**
 * Waits for the page's checks to settle: a frame or two, then the core's check of the
 * protocol's keys (a worker on the second module: #protocol-box says data-checking while
 * it is out), then a frame.
 */
const settle = async (p) => {
  const frames = () => p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await frames();
  await p.waitForFunction(() => !document.getElementById('protocol-box').hasAttribute('data-checking'), null, { timeout: 60000 });
  await frames();
};
/** The numbers of a result the page and the command line both give. */
const numbers = (r) => ({ sets: r.sets, comparisons: r.comparisons, goals: r.goals, runs: r.runs, repetitions: r.repetitions, episodes: r.episodes, protocol: r.protocol });
/** A table cell's mean and interval as the page prints them: `mean marks [lo, hi]`. */
const one = (v) => v.toFixed(Math.abs(v) >= 100 ? 0 : 1);

let page;
await step('two test goals picked on the four-rooms grid: markers, legend, protocol held-out', async () => {
  page = await h.open();
  h.page = page;
  await pipelineDone(page);
  // The Test goal tool is beside the goals, shown once a protocol reads picked goals.
  check(await page.isHidden(`label[title^="${TEST}"]`), 'the Test goal tool is shown under the same task');
  // The first module runs the same task alone: it refuses held-out, naming it (the
  // stage worker is on it), and the page has not asked for the second module yet.
  const first = await page.evaluate(async () => {
    const g = window.__playground;
    const req = { preset: 'four-rooms-pond', sets: ['A'], repetitions: 1, reps: [0, 0], protocol: 'held-out', test_goals: { draw: 1 } };
    const refused = await g.call('experiment-slice', req).then(() => 'ran', (e) => e.message);
    return { refused, more: g.more() };
  });
  check(/^protocol "held-out": this module lacks the transfer protocols/.test(first.refused), `the first module on held-out: ${first.refused}`);
  check(!first.more.asked, 'the second module was asked for under the same task');
  await page.selectOption('#param-protocol', 'held-out');
  await clickCell(page, TEST, 3, 9);
  await clickCell(page, TEST, 10, 10);
  await settle(page);
  const more = await page.evaluate(() => window.__playground.more());
  check(more.asked && more.workers >= 1, `held-out is checked on the second module: ${JSON.stringify(more)}`);
  const s = await page.evaluate(() => {
    const g = window.__playground;
    const { model } = g.frame();
    return { goals: g.world().testGoals, protocol: g.world().params.protocol, preset: g.world().params.preset, drawn: model.testGoals, legend: document.getElementById('grid-legend').textContent, line: document.getElementById('test-goals').textContent, req: g.request('experiment-slice') };
  });
  check(JSON.stringify(s.goals) === '[[3,9],[10,10]]', `picked ${JSON.stringify(s.goals)}`);
  check(s.protocol === 'held-out', `the protocol is ${s.protocol}`);
  check(s.preset === 'four-rooms-pond', `picking a goal changed the preset to ${s.preset}`);
  check(JSON.stringify(s.drawn) === '[[3,9],[10,10]]', 'the grid does not draw the test goals');
  check(/test goal T1/.test(s.legend), `the legend has no test goal entry: ${s.legend}`);
  check(/T1 \(3,9\), T2 \(10,10\)/.test(s.line), s.line);
  check(s.req.protocol === 'held-out' && JSON.stringify(s.req.test_goals) === '[[3,9],[10,10]]', `the request: ${JSON.stringify(s.req).slice(0, 200)}`);
  await h.snap(page, 'held-out-picked');
  return 'T1 (3,9), T2 (10,10)';
});

await step('held-out: per-goal and pooled tables with intervals, bands, and the command line\'s numbers', async () => {
  check(existsSync(nativeBin), `${nativeBin} is missing: build it with cargo build --release`);
  await chooseSets(page, ['A', 'A+L']);
  await setParam(page, 'repetitions', 6);
  await setParam(page, 'episodes', 60);
  const t = await train(page);
  check(/done in/.test(t.note), t.note);
  const got = await page.evaluate(() => {
    const res = window.__playground.result('experiment');
    const rows = (sel) => [...document.querySelectorAll(`${sel} tbody tr`)].map((tr) => [...tr.cells].map((c) => c.textContent));
    return {
      res, pooled: rows('#summary'), goals: [...document.querySelectorAll('#goal-tables table')].map((t) => rows(`#goal-tables table[data-goal="${t.dataset.goal}"]`)),
      caption: document.getElementById('summary-caption').textContent, chart: document.getElementById('chart-text').textContent,
      series: window.__playground.chartSeries(), band: document.querySelector('#legend .band-key')?.title ?? '', menu: [...document.getElementById('curves-of').options].map((o) => o.textContent),
    };
  });
  const want = native('experiment', got.res.request);
  const d = firstDifference(numbers(want), numbers(got.res));
  check(!d, `the page's result differs from the command line's: ${d}`);
  check(want.goals.length === 2 && want.runs === 12, `the command line gave ${want.goals?.length} goals and ${want.runs} runs`);
  // The tables print the command line's numbers: pooled, then each goal's.
  const cellOf = (iv) => `${one(iv.mean)}${iv.marks ? ` ${iv.marks}` : ''}[${one(iv.lower)}, ${one(iv.upper)}]`;
  const marks = (i) => `${i.best ? '↓' : ''}${i.vs_a ? '*' : ''}${i.vs_best ? '†' : ''}`;
  const expectRows = (sets) => sets.map((s) => ['first', 'last', 'all'].map((k) => cellOf({ ...s.summary.intervals[k], marks: marks(s.summary.intervals[k]) })));
  const shown = (rows) => rows.map((r) => r.slice(1, 4));
  check(JSON.stringify(shown(got.pooled)) === JSON.stringify(expectRows(want.sets)), `pooled table ${JSON.stringify(shown(got.pooled))} ≠ ${JSON.stringify(expectRows(want.sets))}`);
  check(got.goals.length === 2, `${got.goals.length} per-goal tables`);
  want.goals.forEach((g, j) => check(JSON.stringify(shown(got.goals[j])) === JSON.stringify(expectRows(g.sets)), `goal ${j} table ${JSON.stringify(shown(got.goals[j]))} ≠ ${JSON.stringify(expectRows(g.sets))}`));
  check(/Pooled over the 2 held-out test goals: 12 runs/.test(got.caption), got.caption);
  check(/pooled over 2 test goals \(T1 \(3,9\), T2 \(10,10\); 12 runs in all\)/.test(got.chart), got.chart);
  check(got.series.length === 2 && got.series.every((x) => x.points === 60 && x.finite), JSON.stringify(got.series));
  check(/over the 12 runs/.test(got.band), `the band is not over the pooled runs: ${got.band}`);
  check(got.menu.length === 3, `the curves menu: ${got.menu}`);
  // One goal's curves: its own bands, over its 6 runs.
  await page.selectOption('#curves-of', '1');
  const band = await page.$eval('#legend .band-key', (e) => e.title);
  check(/over the 6 runs/.test(band), band);
  await page.selectOption('#curves-of', '-1');
  await page.evaluate(() => document.getElementById('card-results').scrollIntoView());
  await h.snap(page, 'held-out-results');
  return `pooled ${got.pooled.map((r) => `${r[0].trim()} ${r[3]}`).join(', ')}; ${want.goals.length} goal tables; equal to the command line's`;
});

await step('a wall painted over a picked test goal drops it; the results go out of date', async () => {
  await clickCell(page, 'Paint walls', 10, 10);
  await settle(page);
  const s = await page.evaluate(() => ({ goals: window.__playground.world().testGoals, drawn: window.__playground.frame().model.testGoals, status: window.__playground.status('experiment'), stale: !document.getElementById('results-stale').hidden, line: document.getElementById('test-goals').textContent }));
  check(JSON.stringify(s.goals) === '[[3,9]]' && JSON.stringify(s.drawn) === '[[3,9]]', `after the wall: ${JSON.stringify(s)}`);
  check(s.status === 'stale' && s.stale, 'the held-out results are not marked out of date');
  check(/T1 \(3,9\)/.test(s.line) && !/10,10/.test(s.line), s.line);
  await page.click('#undo');
  await settle(page);
  const back = await page.evaluate(() => window.__playground.world().testGoals);
  check(JSON.stringify(back) === '[[3,9],[10,10]]', `Undo gave ${JSON.stringify(back)}`);
  return 'dropped, and back with Undo';
});

await step('Resize and a preset leave no test goal off the world or on a wall', async () => {
  const goals = () => page.evaluate(() => window.__playground.world().testGoals);
  // An edited world resized to 9×9: (10,10) is off it; (3,9) is outside too (col 9).
  await clickCell(page, 'Paint walls', 5, 5);
  await clickCell(page, TEST, 4, 4);
  await page.fill('#size-w', '9');
  await page.fill('#size-h', '9');
  await page.click('#resize');
  await settle(page);
  const resized = await goals();
  check(JSON.stringify(resized) === '[[4,4]]', `after Resize: ${JSON.stringify(resized)}`);
  // A preset brings none.
  await page.selectOption('#preset', 'four-rooms-wall');
  await settle(page);
  check(JSON.stringify(await goals()) === '[]', `after a preset: ${JSON.stringify(await goals())}`);
  for (let i = 0; i < 4; i++) await page.click('#undo');
  await settle(page);
  const back = await goals();
  check(JSON.stringify(back) === '[[3,9],[10,10]]', `Undo gave ${JSON.stringify(back)}`);
  return 'Resize kept (4,4) only; the preset none; Undo restored both';
});

await step('bad inputs: each the core\'s message beside its field, Train blocked with the reason', async () => {
  const out = [];
  // An unreachable test goal: wall in the corner (11,11), then pick it.
  await clickCell(page, 'Paint walls', 10, 11);
  await clickCell(page, 'Paint walls', 11, 10);
  await clickCell(page, TEST, 11, 11);
  await settle(page);
  let w = await why(page);
  check(/Test goal T3: cell \(11,11\) cannot be reached from the training destination/.test(w.goals), `unreachable: "${w.goals}"`);
  check(w.disabled && /^Test goal T3: cell \(11,11\) cannot be reached/.test(w.train), `Train: "${w.train}"`);
  out.push('unreachable');
  await h.snap(page, 'bad-unreachable');
  for (let i = 0; i < 3; i++) await page.click('#undo');
  await settle(page);
  w = await why(page);
  check(!w.goals && !w.disabled, `after Undo: ${JSON.stringify(w)}`);
  // The destination moved onto a test goal.
  await clickCell(page, 'Place the destination', 3, 9);
  await settle(page);
  w = await why(page);
  check(/Test goal T1: cell \(3,9\) is the training destination/.test(w.goals), `at the destination: "${w.goals}"`);
  check(w.disabled && /Test goal T1/.test(w.train), `Train: "${w.train}"`);
  out.push('at the destination');
  await page.click('#undo');
  // A switch past the run.
  await page.selectOption('#param-protocol', 'switch');
  await settle(page);
  w = await why(page);
  check(/moves to one new goal, but 2 are picked/.test(w.goals) && w.disabled, `two picked for the switch: ${JSON.stringify(w)}`);
  out.push('two goals for the switch');
  await clickCell(page, TEST, 10, 10); // unpick T2
  await setParam(page, 'switch_episode', 61);
  await settle(page);
  w = await why(page);
  check(/Switch at episode = 61 is out of range: must be at most Episodes = 60/.test(w.switchEpisode), `switch past the run: "${w.switchEpisode}"`);
  check(w.disabled && /Switch at episode/.test(w.train), `Train: "${w.train}"`);
  out.push('switch past the run');
  await h.snap(page, 'bad-switch-episode');
  await setParam(page, 'switch_episode', 30);
  // A level outside (0, 1).
  await setParam(page, 'level', 1);
  await settle(page);
  w = await why(page);
  check(/CI level must be a number between 0 and 1, both excluded/.test(w.level), `level: "${w.level}"`);
  check(w.disabled && /CI level/.test(w.train), `Train: "${w.train}"`);
  out.push('level 1');
  await setParam(page, 'level', 0.9);
  await settle(page);
  w = await why(page);
  check(!w.disabled && !w.level && !w.switchEpisode && !w.goals, `all fixed: ${JSON.stringify(w)}`);
  return out.join(', ');
});

await step('goal switch: the curve across the switch, marked, and the before/after summary', async () => {
  const t = await train(page);
  check(/done in/.test(t.note), t.note);
  const got = await page.evaluate(() => ({
    res: window.__playground.result('experiment'),
    head: [...document.querySelectorAll('#summary thead th')].map((x) => x.textContent),
    rows: [...document.querySelectorAll('#summary tbody tr')].map((tr) => [...tr.cells].map((c) => c.textContent)),
    chart: document.getElementById('chart-text').textContent, caption: document.getElementById('summary-caption').textContent,
    goalTables: document.querySelectorAll('#goal-tables table').length,
  }));
  check(got.res.request.protocol === 'switch' && got.res.request.switch_episode === 30 && JSON.stringify(got.res.request.switch_goal) === '[3,9]' && got.res.request.level === 0.9, JSON.stringify(got.res.request).slice(0, 300));
  const want = native('experiment', got.res.request);
  const d = firstDifference(numbers(want), numbers(got.res));
  check(!d, `the page's result differs from the command line's: ${d}`);
  check(got.head.slice(4, 6).join() === 'before,after', got.head.join());
  const fmt = (v) => (Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2));
  want.sets.forEach((s, i) => check(got.rows[i].slice(4, 6).join() === `${fmt(s.summary.before_switch)},${fmt(s.summary.after_switch)}`, `row ${i}: ${got.rows[i].slice(4, 6)} ≠ ${s.summary.before_switch}, ${s.summary.after_switch}`));
  check(/moving to a new goal at episode 31/.test(got.chart) && /before the switch/.test(got.chart), got.chart);
  check(/before \/ after/.test(got.caption) && /90 % percentile-bootstrap/.test(got.caption), got.caption);
  check(got.goalTables === 0, 'held-out tables left over from the run before');
  await page.evaluate(() => document.getElementById('card-results').scrollIntoView());
  await h.snap(page, 'switch-results');
  return got.rows.map((r) => `${r[0].trim()}: ${r.slice(4, 6).join(' → ')}`).join('; ');
});

await step('the link carries the protocol and the picked goals; it opens to the same request', async () => {
  const { link, req } = await page.evaluate(() => ({ link: window.__playground.link(), req: window.__playground.request('experiment-slice') }));
  check(/&tg=3\.9/.test(link) && /pt=switch/.test(link) && /se=30/.test(link) && /il=0\.9/.test(link), link);
  const p2 = await h.open(`${h.base}#${link}`);
  const again = await p2.evaluate(() => ({ req: window.__playground.request('experiment-slice'), protocol: document.getElementById('param-protocol').value, line: document.getElementById('test-goals').textContent }));
  check(JSON.stringify(again.req) === JSON.stringify(req), 'the opened link makes another request');
  check(again.protocol === 'switch' && /New goal: N \(3,9\)/.test(again.line), JSON.stringify(again));
  // A link made before the protocols opens as it did: same-task, nothing of them sent.
  const old = await h.open(`${h.base}#v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&h=3.6_6.2_7.9_10.6&tr=5`);
  const o = await old.evaluate(() => window.__playground.request('experiment-slice'));
  check(o.protocol === undefined && o.test_goals === undefined && o.switch_episode === undefined && o.repetitions === 5, JSON.stringify(o).slice(-200));
  return link.slice(link.indexOf('&tg'));
});

await step('drawn goals: held-out draws k with the seed, as the command line does', async () => {
  await page.selectOption('#param-protocol', 'held-out');
  await page.selectOption('#param-goals_from', 'drawn');
  await setParam(page, 'test_draw', 3);
  await setParam(page, 'repetitions', 3);
  const t = await train(page);
  check(/done in/.test(t.note), t.note);
  const { res, marks, legend } = await page.evaluate(() => ({ res: window.__playground.result('experiment'), marks: window.__playground.frame().model.testGoals, legend: document.getElementById('grid-legend').textContent }));
  check(JSON.stringify(res.request.test_goals) === '{"draw":3}', JSON.stringify(res.request.test_goals));
  const want = native('experiment', res.request);
  const d = firstDifference(numbers(want), numbers(res));
  check(!d, d);
  // The grid marks the goals the run drew, not the picked one the request does not read.
  check(JSON.stringify(marks) === JSON.stringify(want.goals.map((g) => g.destination)), `marked ${JSON.stringify(marks)}`);
  check(/drawn with the seed/.test(legend), legend);
  // Under the switch, drawn: the grid marks the one cell the run moved the goal to.
  await page.selectOption('#param-protocol', 'switch');
  const ts = await train(page);
  check(/done in/.test(ts.note), ts.note);
  const sw = await page.evaluate(() => ({ res: window.__playground.result('experiment'), marks: window.__playground.frame().model.testGoals, legend: document.getElementById('grid-legend').textContent }));
  check(JSON.stringify(sw.res.request.switch_goal) === '{"draw":1}', JSON.stringify(sw.res.request.switch_goal));
  const wantSwitch = native('experiment', sw.res.request);
  check(Array.isArray(wantSwitch.switch_goal) && JSON.stringify(sw.marks) === JSON.stringify([wantSwitch.switch_goal]), `switch marked ${JSON.stringify(sw.marks)}, drawn ${JSON.stringify(wantSwitch.switch_goal)}`);
  check(/new goal N of the goal switch, drawn with the seed/.test(sw.legend), sw.legend);
  await h.snap(page, 'switch-drawn');
  await page.selectOption('#param-protocol', 'held-out');
  return `drawn ${want.goals.map((g) => `(${g.destination})`).join(' ')}; switch to (${wantSwitch.switch_goal})`;
});

await step('Live runs the protocol: its previews pool the test goals\' runs; its result is the command line\'s', async () => {
  await page.evaluate(() => {
    performance.clearMarks();
    window.__captions = [];
    // Every text the caption was given (the replaced text nodes keep theirs), however
    // close together the changes came.
    new MutationObserver((records) => { for (const r of records) for (const n of r.addedNodes) window.__captions.push(n.textContent); }).observe(document.getElementById('summary-caption'), { childList: true });
    const el = document.querySelector('input[data-param=live]');
    el.checked = true;
    el.dispatchEvent(new Event('change'));
  });
  await setParam(page, 'live_runs', 6); // a change: Live trains
  await page.waitForFunction(() => performance.getEntriesByName('live:done').length > 0, null, { timeout: 180000 });
  const got = await page.evaluate(() => ({ res: window.__playground.result('experiment'), captions: window.__captions }));
  check(got.res.request.repetitions === 6 && got.res.goals.length === 3, `Live trained ${got.res.request.repetitions} runs on ${got.res.goals?.length} goals`);
  const want = native('experiment', got.res.request);
  const d = firstDifference(numbers(want), numbers(got.res));
  check(!d, d);
  const preview = got.captions.find((c) => /^Live: \d+ of 6 runs so far \(pooled over the test goals: \d+ runs\)/.test(c));
  check(preview, `no pooled preview among ${JSON.stringify(got.captions.slice(0, 4))}`);
  const [, n, pooled] = /^Live: (\d+) of 6 runs so far \(pooled over the test goals: (\d+) runs\)/.exec(preview);
  check(Number(pooled) === 3 * Number(n), preview);
  await page.evaluate(() => { const el = document.querySelector('input[data-param=live]'); el.checked = false; el.dispatchEvent(new Event('change')); });
  return preview;
});

await step('a newcomer\'s screens at 1440×900 and 1280×720', async () => {
  for (const viewport of [{ width: 1440, height: 900 }, { width: 1280, height: 720 }]) {
    const ctx = await h.browser.newContext({ viewport });
    const p = await h.openPage(ctx, `${h.base}#${await page.evaluate(() => window.__playground.link())}`, { unfold: false });
    await p.evaluate(() => document.getElementById('card-train').scrollIntoView());
    await h.snap(p, `train-card-${viewport.width}`);
    check(!p.errors.length, p.errors.join('; '));
    await ctx.close();
  }
  check(!page.errors.length, page.errors.join('; '));
});

await h.finish();
