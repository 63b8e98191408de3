// End-to-end tests of the playground in headless Chromium (Debian's /usr/bin/chromium
// driven by playwright-core; flags from ../shared/TOOLCHAIN.md). Starts its own static
// server, writes screenshots and report.json under test-output/e2e/, prints a summary
// and exits non-zero on any failure.
//   node tests/e2e/run.mjs            (needs www/pkg: scripts/build-wasm.sh, and for the
//                                      page-against-native step target/release/options-playground)
// A step that needs a core stage this build lacks FAILS (every stage is in main now).
import { chromium } from 'playwright-core';
import { mkdirSync, writeFileSync, readFileSync, readdirSync, existsSync, rmSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { startServer } from '../../scripts/serve.mjs';

const root = fileURLToPath(new URL('../../', import.meta.url));
const out = join(root, 'test-output/e2e');
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
if (!existsSync(join(root, 'www/pkg/options_playground_bg.wasm'))) {
  console.error('www/pkg is missing: run scripts/build-wasm.sh first');
  process.exit(2);
}

const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
const results = [];
const metrics = {};
let shot = 0;

function check(cond, message) { if (!cond) throw new Error(message); }

async function step(name, fn, { needs = [] } = {}) {
  const missing = needs.filter((s) => !stages.includes(s));
  if (missing.length) {
    results.push({ name, status: 'FAIL', detail: `core lacks stage ${missing.join(', ')}` });
    console.log(`FAIL ${name} (core lacks ${missing.join(', ')})`);
    return;
  }
  const t0 = Date.now();
  try {
    const detail = await fn();
    results.push({ name, status: 'PASS', ms: Date.now() - t0, detail: detail ?? '' });
    console.log(`PASS ${name}${detail ? ` — ${detail}` : ''} (${Date.now() - t0} ms)`);
  } catch (e) {
    results.push({ name, status: 'FAIL', ms: Date.now() - t0, detail: e.message });
    console.log(`FAIL ${name}: ${e.message}`);
    if (page) await page.screenshot({ path: join(out, `fail-${name.replace(/\W+/g, '-')}.png`), fullPage: true }).catch(() => {});
  }
}

async function snap(p, name, opts = {}) {
  shot++;
  const file = `${String(shot).padStart(2, '0')}-${name}.png`;
  await p.screenshot({ path: join(out, file), fullPage: true, ...opts });
  return file;
}

const server = await startServer(0);
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS }); // fresh temporary profile

// Long main-thread tasks, recorded from the first byte of every page.
const LONGTASK = `window.__longtasks = [];
  try { new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longtasks.push({ d: e.duration, t: e.startTime }); })
    .observe({ type: 'longtask', buffered: true }); } catch {}`;

async function openPage(context, url) {
  const p = await context.newPage();
  p.errors = [];
  p.on('pageerror', (e) => p.errors.push(e.message));
  p.on('console', (m) => { if (m.type() === 'error') p.errors.push(m.text()); });
  await p.addInitScript(LONGTASK);
  const t0 = Date.now();
  await p.goto(url);
  await p.waitForSelector('html[data-ready=true]', { timeout: 30000 });
  p.readyMs = Date.now() - t0;
  // The steps below use parameters the page folds away (More option parameters, …).
  await p.evaluate(() => { for (const d of document.querySelectorAll('details.more')) d.open = true; });
  return p;
}
const ui = (p) => p.evaluate(() => {
  const s = window.__playground.state;
  return { w: s.width, h: s.height, cells: Array.from(s.cells), dest: s.destination, hand: s.handDemos.length, encoded: window.__playground.encode() };
});
async function cellCentre(p, r, c) {
  return p.evaluate(([r, c]) => {
    const cv = document.getElementById('grid');
    const b = cv.getBoundingClientRect();
    const s = window.__playground.state;
    const size = Math.min(b.width / s.width, b.height / s.height);
    const ox = (b.width - size * s.width) / 2;
    const oy = (b.height - size * s.height) / 2;
    return [b.left + ox + (c + 0.5) * size, b.top + oy + (r + 0.5) * size];
  }, [r, c]);
}
async function drag(p, cells) {
  const pts = [];
  for (const [r, c] of cells) pts.push(await cellCentre(p, r, c));
  await p.mouse.move(...pts[0]);
  await p.mouse.down();
  for (const pt of pts.slice(1)) await p.mouse.move(pt[0], pt[1], { steps: 4 });
  await p.mouse.up();
}
const text = (p, id) => p.$eval(`#${id}`, (e) => e.textContent);
async function waitText(p, id, re, timeout = 15000) {
  await p.waitForFunction(([id, src]) => new RegExp(src).test(document.getElementById(id).textContent), [id, re.source], { timeout })
    .catch(async () => { throw new Error(`#${id} never matched ${re}: "${await text(p, id)}"`); });
  return text(p, id);
}
const setParam = (p, name, value) => p.evaluate(([name, value]) => {
  const el = document.getElementById(`param-${name}`);
  el.value = String(value);
  el.dispatchEvent(new Event('change'));
}, [name, value]);

let context = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
let page = null;
let stages = [];

await step('load the page: four rooms on screen with its plan', async () => {
  page = await openPage(context, base);
  stages = await page.evaluate(() => window.__playground.stages);
  const info = await waitText(page, 'plan-info', /converged/);
  check(/13×13, 121 states/.test(info), `plan info: ${info}`);
  check(page.errors.length === 0, `errors: ${page.errors.join('; ')}`);
  metrics.readyMs = page.readyMs;
  const hash = await page.evaluate(() => location.hash);
  metrics.defaultLinkChars = hash.length - 1;
  check(hash.length - 1 <= 200, `default link is ${hash.length - 1} characters`);
  await snap(page, 'load');
  return `ready in ${page.readyMs} ms; stages: ${stages.join(', ')}; default link ${hash.length - 1} chars`;
});

await step('paint a wall by dragging, undo and redo', async () => {
  const before = await ui(page);
  const plan0 = await text(page, 'plan-info');
  await page.click('label[title^="Paint walls"]');
  await drag(page, [[2, 2], [2, 5]]);
  const after = await ui(page);
  for (let c = 2; c <= 5; c++) check(after.cells[2 * 13 + c] === 1, `cell (2,${c}) is not a wall after the drag`);
  check(before.cells[2 * 13 + 3] === 0, 'cell (2,3) was a wall before');
  await page.waitForFunction((p0) => document.getElementById('plan-info').textContent !== p0, plan0);
  await page.click('#undo');
  check((await ui(page)).cells[2 * 13 + 3] === 0, 'undo did not restore the cell');
  await page.click('#redo');
  check((await ui(page)).cells[2 * 13 + 3] === 1, 'redo did not repaint the cell');
  // Saved once the debounce after the last edit (the redo) has run.
  await page.waitForFunction(() => /g=13\.13/.test(location.hash) && localStorage.getItem('options-playground/state') === window.__playground.encode());
  const saved = await page.evaluate(() => localStorage.getItem('options-playground/state'));
  check(saved === (await ui(page)).encoded, 'autosave differs from the state');
  await snap(page, 'painted-wall');
  return 'cells (2,2)–(2,5) walls; plan updated; saved';
});

await step('keyboard: move the cursor and paint with Space', async () => {
  await page.focus('#grid');
  await page.keyboard.press('p'); // pond tool
  // The cursor starts at the centre (6,6): three down and two right is the free cell (9,8).
  for (let k = 0; k < 3; k++) await page.keyboard.press('ArrowDown');
  for (let k = 0; k < 2; k++) await page.keyboard.press('ArrowRight');
  check((await ui(page)).cells[9 * 13 + 8] === 0, '(9,8) should start free');
  await page.keyboard.press('Space');
  check((await ui(page)).cells[9 * 13 + 8] === 2, 'Space did not paint a pond at the cursor');
  await page.keyboard.press('Control+z');
  check((await ui(page)).cells[9 * 13 + 8] === 0, 'Ctrl+Z did not undo the pond');
  await page.keyboard.press('w');
  return 'cursor + Space painted, Ctrl+Z undid it';
});

await step('generate demonstrations and draw them', async () => {
  await setParam(page, 'demo_count', 6);
  const info = await waitText(page, 'demos-info', /^6 demonstrations/);
  await snap(page, 'demonstrations');
  return info;
});

await step('draw a demonstration by hand (only possible moves)', async () => {
  await page.click('label[title^="Draw a demonstration"]');
  // From (9,2) right to (9,4), then up through the wall row (2,*) is not on the path.
  await drag(page, [[9, 2], [9, 4], [11, 4]]);
  const s = await page.evaluate(() => window.__playground.state.handDemos);
  check(s.length === 1, `expected 1 hand-drawn demonstration, got ${s.length}`);
  check(s[0].actions.length === 4, `expected 4 moves, got ${s[0].actions.length}`);
  // Dragging into the outer wall stops the path at the last free cell.
  await drag(page, [[11, 1], [11, 0]]);
  const s2 = await page.evaluate(() => window.__playground.state.handDemos);
  check(s2.length === 1, 'a path into a wall was accepted');
  await page.click('label[title^="Paint walls"]');
  return `moves ${s[0].actions.join('')}; a path into a wall was refused`;
});

await step('learn options and see the subgoals drawn', async () => {
  const info = await waitText(page, 'options-info', /give (L = |no subgoal)/, 20000);
  const o = await page.evaluate(() => window.__playground.pipe.options);
  check(o && Array.isArray(o.chosen) && o.chosen.length > 0, 'no chosen subgoals');
  check(Array.isArray(o.segments) && o.segments.length > 0, 'no segments');
  // Hover the first chosen subgoal: its option's policy is shown.
  const [r, c] = await page.evaluate((s) => { const m = window.__playground.state; let k = -1; for (let i = 0; i < m.cells.length; i++) if (m.cells[i] !== 1 && ++k === s) return [Math.floor(i / m.width), i % m.width]; }, o.chosen[0]);
  // The chosen subgoals are drawn: the pixel just below each disc's centre (clear of
  // its label) has the disc's colour; one on the destination is a badge, skipped here.
  const drawn = await page.evaluate(() => {
    const pg = window.__playground;
    const cv = document.getElementById('grid');
    const ctx = cv.getContext('2d');
    const dpr = cv.width / cv.clientWidth;
    const out = [];
    for (const ch of pg.gridModel().chosen) {
      const [r, c] = ch.cell;
      const d = pg.state.destination;
      if (r === d[0] && c === d[1]) continue;
      const [x, y] = pg.cellCentreCss(r, c);
      const px = ctx.getImageData(Math.round(x * dpr), Math.round((y + pg.cellSize() * 0.22) * dpr), 1, 1).data;
      const want = ch.colour.match(/[0-9a-f]{2}/gi).map((h) => parseInt(h, 16));
      out.push({ label: ch.label, ok: want.every((v, k) => Math.abs(v - px[k]) <= 8), px: [...px].slice(0, 3), want });
    }
    return out;
  });
  check(drawn.length > 0 && drawn.every((d) => d.ok), `chosen subgoals not drawn: ${JSON.stringify(drawn)}`);
  await page.mouse.move(...(await cellCentre(page, r, c)));
  await waitText(page, 'readout', /option/);
  await snap(page, 'options');
  // A switch re-runs the stage at once.
  await page.selectOption('#param-consistency', 'strict');
  await waitText(page, 'options-info', /give (L = |no subgoal)/);
  return info;
}, { needs: ['learn-options'] });

let trained = null;
await step('train a small experiment in workers: chart has data, progress 100 %', async () => {
  await page.evaluate(() => {
    for (const cb of document.querySelectorAll('input[data-multi=sets]')) cb.checked = ['A', 'A+H', 'A+L'].includes(cb.value);
    document.querySelector('input[data-multi=sets]').dispatchEvent(new Event('change', { bubbles: true }));
  });
  await page.evaluate(() => document.querySelector('.multi').dispatchEvent(new Event('change')));
  await setParam(page, 'repetitions', 6);
  await setParam(page, 'episodes', 60);
  const lt0 = await page.evaluate(() => window.__longtasks.length);
  await page.click('#train');
  await waitText(page, 'progress-text', /done in/, 120000);
  const progress = await page.$eval('#progress', (e) => e.value);
  check(progress === 1, `progress is ${progress}`);
  trained = await page.evaluate(() => window.__playground.results);
  check(trained.sets.length === 3 && trained.sets.every((s) => s.mean.length === 60 && s.mean.every(Number.isFinite)), 'the results lack curves');
  // The status line's work: every set's 6 × 60 episodes, summed from the means here.
  const steps = trained.sets.reduce((a, s) => a + Math.round(s.mean.reduce((x, m) => x + m, 0) * 6), 0);
  const line = await text(page, 'progress-text');
  const shown = line.match(/· ([\d.]+) M steps at ([\d.]+) M steps\/s$/);
  check(shown && Math.abs(Number(shown[1]) - steps / 1e6) <= 0.05 && Number(shown[2]) > 0, `status line "${line}" for ${steps} steps`);
  const during = await page.evaluate((k) => window.__longtasks.slice(k).map((x) => x.d), lt0);
  metrics.longestTaskDuringTrainingMs = Math.max(0, ...during);
  const view = await page.evaluate(() => ({ series: window.__playground.chartSeries(), rows: document.querySelectorAll('#summary tbody tr').length, legend: document.querySelectorAll('#legend button').length }));
  check(view.series.length === 3 && view.series.every((x) => x.points === 60 && x.finite), `chart data: ${JSON.stringify(view.series)}`);
  check(view.rows === 3 && view.legend === 3, `summary rows ${view.rows}, legend entries ${view.legend}`);
  // The destination column: A has no subgoals, A∪H's hallways never include the
  // destination, A∪L's share is its runs' (the experiment's subgoal_runs).
  const table = await page.evaluate(() => [...document.querySelectorAll('#summary tbody tr')].map((tr) => [...tr.cells].map((c) => c.textContent.trim())));
  const dest = await page.evaluate(() => window.__playground.state.destination);
  const inL = trained.sets[2].summary.subgoal_runs.find(([r, c]) => r === dest[0] && c === dest[1])?.[2] ?? 0;
  check(table[0][6] === '–' && table[1][6] === '0 %' && table[2][6] === `${Math.round((100 * inL) / 6)} %`, `destination column: ${table.map((r) => r[6]).join(' | ')}`);
  check(trained.sets[1].summary.subgoal_runs.length === 4 && trained.sets[1].summary.subgoal_runs.every((g) => g[2] === 6), 'A∪H does not hold its four hallways in every run');
  // The grid's "L across runs" layer draws A∪L's subgoals with their share of the runs.
  const lRuns = await page.evaluate(() => window.__playground.gridModel().lRuns);
  const want = trained.sets[2].summary.subgoal_runs.map(([r, c, n]) => ({ cell: [r, c], share: n / 6 }));
  check(JSON.stringify(lRuns) === JSON.stringify(want), `L across runs: ${JSON.stringify(lRuns)}`);
  await page.hover('#chart', { position: { x: 200, y: 120 } });
  check(!(await page.$eval('#chart-tip', (e) => e.hidden)), 'no hover readout on the chart');
  await snap(page, 'trained');
  return `${trained.sets.map((s) => s.name).join(', ')}; longest task while training ${metrics.longestTaskDuringTrainingMs.toFixed(0)} ms`;
}, { needs: ['experiment-slice', 'experiment-merge'] });

await step('cancel a run without freezing the page', async () => {
  await setParam(page, 'repetitions', 1000);
  await setParam(page, 'episodes', 2000);
  await page.click('#train');
  await page.waitForFunction(() => !document.getElementById('cancel').disabled);
  // While it runs the main thread answers at once: ten animation frames, timed.
  const frames = await page.evaluate(() => new Promise((done) => {
    const t = [performance.now()];
    const tick = () => { t.push(performance.now()); if (t.length > 10) done(t.slice(1).map((x, i) => x - t[i])); else requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
  }));
  metrics.longestFrameWhileTrainingMs = Math.max(...frames);
  check(metrics.longestFrameWhileTrainingMs < 100, `a frame took ${metrics.longestFrameWhileTrainingMs.toFixed(0)} ms while training`);
  // The bar runs ahead of the finished runs (slices of 125 here): the running slices
  // report the episodes they have finished.
  const moved = await page.waitForFunction(() => {
    const v = document.getElementById('progress').value;
    const m = document.getElementById('progress-text').textContent.match(/^(\d+) \/ 1000 runs · about/);
    return m && v * 1000 - Number(m[1]) > 0.01 && [v, Number(m[1])];
  }, null, { timeout: 10000 }).then((h) => h.jsonValue(), () => null);
  check(moved !== null, `the progress bar never ran ahead of the finished runs: ${await text(page, 'progress-text')}`);
  await page.waitForTimeout(300);
  const t0 = Date.now();
  await page.click('#cancel');
  await waitText(page, 'progress-text', /Cancelled/, 5000);
  check(Date.now() - t0 < 2000, 'cancelling took over 2 s');
  check(!(await page.$eval('#train', (e) => e.disabled)), 'Train is still disabled after cancelling');
  await setParam(page, 'repetitions', 6);
  await setParam(page, 'episodes', 60);
  const leftover = await page.evaluate(() => window.__playground.runningWorkers());
  check(leftover === 0, `${leftover} training workers still alive after cancelling`);
  return `progress ${(100 * moved[0]).toFixed(2)} % with ${moved[1]} runs finished; cancelled in ${Date.now() - t0} ms; longest frame while running ${metrics.longestFrameWhileTrainingMs.toFixed(0)} ms`;
}, { needs: ['experiment-slice', 'experiment-merge'] });

let agent = null;
await step('train one agent: greedy policy drawn, an episode played', async () => {
  await page.selectOption('#agent-set', 'A+L');
  await page.click('#agent-train');
  await waitText(page, 'agent-info', /run 1 of the experiment/, 60000);
  agent = await page.evaluate(() => { const { frames, ...a } = window.__playground.pipe.agent; return a; });
  check(agent.set === 'A+L' && agent.steps.length === 60, `agent: set ${agent.set}, ${agent.steps.length} episodes`);
  check(agent.greedy.length === agent.q.length && agent.greedy.some((g) => g !== null && g >= 4), 'no state prefers a subgoal option');
  const legend = await page.$$eval('#agent-legend span', (l) => l.map((e) => e.textContent));
  check(legend.length === agent.option_names.length - 3, `legend: ${legend.join(' | ')}`);
  await page.click('#agent-play');
  await waitText(page, 'agent-info', /reached the destination|without reaching/, 20000);
  check(agent.rollout_end.reached, 'the greedy A∪L episode did not reach the destination');
  await snap(page, 'agent');
  return `${agent.option_names.join(' ')}; episode of ${agent.rollout.length} steps`;
}, { needs: ['train'] });

await step('copy the link, open it in a fresh context: the same numbers', async () => {
  await page.click('#share');
  await waitText(page, 'message-text', /Link copied|Copy this link/);
  const url = await page.evaluate(() => location.href);
  const mine = { ui: await ui(page), plan: await text(page, 'plan-info'), demos: (await text(page, 'demos-info')).replace(/ · \d+ ms.*/, '') };
  const fresh = await browser.newContext({ viewport: { width: 1200, height: 900 } });
  const p2 = await openPage(fresh, url);
  await waitText(p2, 'demos-info', /demonstrations/);
  const theirs = { ui: await ui(p2), plan: await text(p2, 'plan-info'), demos: (await text(p2, 'demos-info')).replace(/ · \d+ ms.*/, '') };
  check(theirs.ui.encoded === mine.ui.encoded, 'the state differs after opening the link');
  check(theirs.plan.replace(/ · [\d.]+ ms$/, '') === mine.plan.replace(/ · [\d.]+ ms$/, ''), `plan differs: ${theirs.plan} vs ${mine.plan}`);
  check(theirs.demos === mine.demos, `demonstrations differ: ${theirs.demos} vs ${mine.demos}`);
  const v = (p) => p.evaluate(() => { const s = window.__playground; return Array.from(s.pipe.demos.demonstrations.flatMap((d) => d.states)); });
  check(JSON.stringify(await v(p2)) === JSON.stringify(await v(page)), 'demonstration states differ');
  let detail = `link ${url.length} chars; plan and demonstrations identical`;
  if (stages.includes('learn-options')) {
    await waitText(p2, 'options-info', /give (L = |no subgoal)/);
    const o1 = await page.evaluate(() => JSON.stringify(window.__playground.pipe.options));
    const o2 = await p2.evaluate(() => JSON.stringify(window.__playground.pipe.options));
    check(o1 === o2, 'learned options differ');
    detail += '; options identical';
  }
  if (trained) {
    await p2.click('#train');
    await waitText(p2, 'progress-text', /done in/, 120000);
    const r2 = await p2.evaluate(() => window.__playground.results);
    check(JSON.stringify(r2.sets) === JSON.stringify(trained.sets), 'training results differ between the two contexts');
    detail += `; training identical (${await p2.$eval('#workers', (e) => e.value)} workers)`;
  }
  if (agent) {
    await p2.selectOption('#agent-set', 'A+L');
    await p2.click('#agent-train');
    await waitText(p2, 'agent-info', /run 1 of the experiment/, 60000);
    const a2 = await p2.evaluate(() => { const { frames, ...a } = window.__playground.pipe.agent; return a; });
    check(JSON.stringify(a2) === JSON.stringify(agent), 'the trained agent differs between the two contexts');
    // The train stage is repetition 0 of the experiment: its steps are that run's.
    detail += '; agent identical';
  }
  check(trained && agent, 'nothing trained to compare');
  await snap(p2, 'fresh-context-from-link');
  await fresh.close();
  return detail;
});

// The native command line, for the page-against-native step (scripts/test.sh builds
// it before this runs).
const nativeBin = join(root, 'target/release/options-playground');
function native(stage, request) {
  return JSON.parse(execFileSync(nativeBin, [stage, '-'], { input: JSON.stringify(request), maxBuffer: 1 << 28 }).toString());
}
/** The first place where `page` differs from `want` (every key of `want` must be in
 * `page` with the same value; numbers compared exactly), or null. */
function firstDifference(want, page, path = '') {
  if (typeof want === 'number' || typeof page === 'number') {
    return want === page ? null : `${path}: native ${want}, page ${page}`;
  }
  if (want === null || typeof want !== 'object') return want === page ? null : `${path}: native ${JSON.stringify(want)}, page ${JSON.stringify(page)}`;
  if (page === null || typeof page !== 'object' || Array.isArray(want) !== Array.isArray(page)) return `${path}: native ${JSON.stringify(want).slice(0, 80)}, page ${JSON.stringify(page)?.slice(0, 80)}`;
  if (Array.isArray(want) && want.length !== page.length) return `${path}: native has ${want.length} entries, page ${page.length}`;
  for (const k of Object.keys(want)) {
    const d = firstDifference(want[k], page[k], `${path}${Array.isArray(want) ? `[${k}]` : `.${k}`}`);
    if (d) return d;
  }
  return null;
}

await step('the page\'s numbers are the native command line\'s, for the same requests', async () => {
  check(existsSync(nativeBin), `${nativeBin} is missing: build it with cargo build --release`);
  const got = await page.evaluate(() => {
    const { state, pipe, results, requests } = window.__playground;
    const { frames, ...agent } = pipe.agent;
    return {
      demos: [requests.demosRequest(state), pipe.demos],
      options: [requests.optionsRequest(state, pipe.demos.demonstrations), pipe.options],
      experiment: [results.request, { sets: results.sets, repetitions: results.repetitions, episodes: results.episodes }],
      train: [requests.trainRequest(state, agent.set), agent],
    };
  });
  const stages = { demos: 'demos', options: 'learn-options', experiment: 'experiment', train: 'train' };
  let numbers = 0;
  const count = (v) => (typeof v === 'number' ? 1 : v && typeof v === 'object' ? Object.values(v).reduce((n, x) => n + count(x), 0) : 0);
  for (const [what, [request, pageResult]] of Object.entries(got)) {
    const want = native(stages[what], request);
    const d = firstDifference(what === 'experiment' ? { sets: want.sets, repetitions: want.repetitions, episodes: want.episodes } : want, pageResult);
    check(!d, `${stages[what]}: ${d}`);
    numbers += count(want);
  }
  check(got.train[1].set === 'A+L' && got.options[1].chosen.length > 0, 'nothing learned to compare');
  return `demos, learn-options, experiment (${got.experiment[0].repetitions} runs, ${got.experiment[1].sets.length} sets) and train (A∪L) identical: ${numbers} numbers`;
});

await step('the expert\'s ties: at p = 1 a random-tie expert draws other demonstrations, the same as natively', async () => {
  // A page of its own (a fresh context: its own saved work), so this page's world stays.
  const ctx = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  try {
    const p = await openPage(ctx, base);
    const demosAfter = async (old) => {
      await p.waitForFunction((o) => window.__playground.pipe.demos && JSON.stringify(window.__playground.pipe.demos) !== o, old, { timeout: 20000 });
      return p.evaluate(() => ({ request: window.__playground.requests.demosRequest(window.__playground.state), demos: window.__playground.pipe.demos }));
    };
    const start = await demosAfter('');
    // At the paper's p = 2/3 four rooms has no tied moves: the same demonstrations, and
    // the card says why.
    await setParam(p, 'demo_ties', 'random');
    await waitText(p, 'demos-info', /no state has tied moves here/, 20000);
    check(JSON.stringify(await p.evaluate(() => window.__playground.pipe.demos)) === JSON.stringify(start.demos), 'random ties changed the demonstrations at p = 2/3');
    // (A slider: it listens for input events.)
    await p.evaluate(() => { const el = document.getElementById('param-p_intended'); el.value = '1'; el.dispatchEvent(new Event('input')); });
    const random = await demosAfter(JSON.stringify(start.demos));
    const tied = Number((await waitText(p, 'demos-info', /moves tie in \d+ states/, 20000)).match(/tie in (\d+) states/)[1]);
    check(tied >= 50, `only ${tied} states with tied moves at p = 1`);
    await setParam(p, 'demo_ties', 'first');
    const first = await demosAfter(JSON.stringify(random.demos));
    check(first.request.demos.ties === 'first' && random.request.demos.ties === 'random' && random.request.dynamics.p_intended === 1,
      `requests: ${JSON.stringify([first.request.demos, random.request.demos, random.request.dynamics])}`);
    for (const [what, got] of [['first', first], ['random', random]]) {
      const d = firstDifference(native('demos', got.request), got.demos);
      check(!d, `demos with ties ${what}: ${d}`);
    }
    // The switch is in the link (set back to first: the default, which the link leaves out).
    check(!/(^|&)dt=/.test(await p.evaluate(() => window.__playground.encode())), 'the link keeps dt at its default');
    await setParam(p, 'demo_ties', 'random');
    check(/(^|&)dt=random(&|$)/.test(await p.evaluate(() => window.__playground.encode())), 'the link lacks dt=random');
    const moves = (x) => x.demos.demonstrations.map((d) => d.actions.join('')).join(' ');
    return `p = 2/3: unchanged; p = 1, ${tied} states tie: first ${moves(first).slice(0, 24)}…, random ${moves(random).slice(0, 24)}…, both the command line's`;
  } finally {
    await ctx.close();
  }
});

await step('L shown: the agents use the subgoals the options card shows, beside each run\'s own L', async () => {
  const before = await page.evaluate(() => ({ du: window.__playground.state.params.demo_use, hand: window.__playground.state.handDemos.length, sets: [...window.__playground.state.params.sets] }));
  // Learn from the generated and the hand-drawn demonstrations, and train at once: the
  // requests must wait for those options rather than use stale ones.
  if (before.hand) await setParam(page, 'demo_use', 'both');
  await page.evaluate(() => {
    for (const cb of document.querySelectorAll('input[data-multi="sets"]')) cb.checked = ['A', 'L', 'A+L', 'L shown', 'A+L shown'].includes(cb.value);
    document.querySelector('input[data-multi="sets"]').dispatchEvent(new Event('change', { bubbles: true }));
  });
  await page.selectOption('#agent-set', 'A+L shown');
  await page.click('#agent-train');
  await waitText(page, 'agent-info', /L = the options shown/, 60000);
  const got = await page.evaluate(() => {
    const s = window.__playground;
    const { cellOfState } = s.requests.stateMaps(s.state);
    const w = s.state.width;
    const chosen = (s.pipe.options.chosen ?? []).map((x) => [Math.floor(cellOfState[x] / w), cellOfState[x] % w]);
    const { frames, ...a } = s.pipe.agent;
    return { chosen, agent: a, demos: s.pipe.options.demonstrations?.length, sets: s.state.params.sets };
  });
  check(JSON.stringify(got.sets) === JSON.stringify(['A', 'L', 'A+L', 'L shown', 'A+L shown']), `sets ${got.sets}`);
  check(got.chosen.length > 0, 'no subgoals chosen');
  check(got.agent.set === 'A+L shown', `agent set ${got.agent.set}`);
  check(JSON.stringify(got.agent.subgoals) === JSON.stringify(got.chosen), `agent subgoals ${JSON.stringify(got.agent.subgoals)} vs shown ${JSON.stringify(got.chosen)}`);
  check(got.agent.option_names.length === 4 + got.chosen.length, `options ${got.agent.option_names.join(' ')}`);
  await page.click('#train');
  await waitText(page, 'progress-text', /done in/, 120000);
  const res = await page.evaluate(() => window.__playground.results);
  check(JSON.stringify(res.sets.map((x) => x.name)) === JSON.stringify(got.sets), `sets ${res.sets.map((x) => x.name).join(', ')}`);
  // Fixed subgoals: every run has exactly the shown ones.
  for (const x of res.sets.filter((x) => x.name.endsWith(' shown'))) check(x.summary.mean_subgoals === got.chosen.length, `${x.name}: mean subgoals ${x.summary.mean_subgoals}`);
  const legend = await page.$$eval('#legend button', (l) => l.map((e) => e.textContent));
  check(legend.includes('A∪L shown') && legend.includes('A∪L'), `legend ${legend.join(' | ')}`);
  // The hover readout of the earlier curves does not outlive them.
  check(await page.$eval('#chart-tip', (e) => e.hidden), 'a stale hover readout is still on the chart');
  await snap(page, 'l-shown');
  await page.evaluate((sets) => {
    for (const cb of document.querySelectorAll('input[data-multi="sets"]')) cb.checked = sets.includes(cb.value);
    document.querySelector('input[data-multi="sets"]').dispatchEvent(new Event('change', { bubbles: true }));
  }, before.sets);
  await setParam(page, 'demo_use', before.du);
  return `L shown = ${JSON.stringify(got.chosen)} from ${got.demos ?? '?'} demonstrations (${before.hand} hand-drawn); agent and experiment use it, beside L and A∪L`;
}, { needs: ['train', 'experiment-slice', 'learn-options'] });

await step("the page's defaults are the core's (one source of truth)", async () => {
  // Default state in a fresh context: a request the page builds equals the same request
  // with the option keys left out, result for result.
  const fresh = await browser.newContext();
  const p = await openPage(fresh, base);
  const same = await p.evaluate(async () => {
    const { stageWorker: w, requests: R, state } = window.__playground;
    const call = async (stage, req) => JSON.stringify((await w.call(stage, req)).result);
    const o1 = await call('learn-options', R.optionsRequest(state));
    const bare = R.optionsRequest(state);
    delete bare.options; bare.demos = {};
    const o2 = await call('learn-options', bare);
    const t = R.trainRequest(state, 'A+L');
    t.agent.episodes = 30;
    const t1 = await call('train', t);
    const t2 = await call('train', { ...R.worldRequest(state), set: 'A+L', agent: { episodes: 30 } });
    // (The DBSCAN keys are among learn-options' options; the page's module has no
    // separate dbscan stage.)
    return { options: o1 === o2, train: t1 === t2 };
  });
  await fresh.close();
  check(same.options && same.train, `defaults differ from the core's: ${JSON.stringify(same)}`);
  return 'learn-options and train give identical results with the keys left out';
}, { needs: ['learn-options', 'train'] });

await step("the paper view's quick run draws six charts, and again with the page's settings", async () => {
  const fresh = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  const p = await openPage(fresh, base);
  await waitText(p, 'options-info', /give (L = |no subgoal)/, 20000); // the start-up work is over
  await p.waitForTimeout(500);
  const lt0 = await p.evaluate(() => window.__longtasks.length);
  const t0 = Date.now();
  await p.click('#paper-quick');
  await waitText(p, 'paper-progress-text', /done in|Failed|Cancelled/, 240000);
  const msg = await text(p, 'paper-progress-text');
  check(/120 \/ 120 runs · done in/.test(msg), `paper run: ${msg}`);
  const series = await p.evaluate(() => window.__playground.paperSeries());
  check(series.length === 6 && series.every((c) => c.length === 5 && c.every((n) => n === 300)), `paper charts: ${JSON.stringify(series)}`);
  const measured = await p.$$eval('.paper-item .measured', (l) => l.map((e) => e.textContent));
  check(measured.every((m) => /20 runs × 300 episodes/.test(m)), `measured lines: ${measured[0]}`);
  // In the wall worlds L is the destination in every run (§4.2, and docs/paper-results.md).
  const held = (m) => Number(/L held the destination in (\d+) of 20 runs/.exec(m)?.[1] ?? NaN);
  check([1, 3, 5].every((i) => held(measured[i]) === 20), `wall cards: ${[1, 3, 5].map((i) => measured[i]).join(' / ')}`);
  // Every one of the paper's 25 claims gets a verdict for this run, by the core's rules.
  await p.waitForFunction(() => document.querySelectorAll('#paper-grid .verdicts .verdict').length === 25, null, { timeout: 10000 })
    .catch(async () => { throw new Error(`verdicts: ${await p.$$eval('#paper-grid .verdicts .verdict', (l) => l.length)} of 25`); });
  const verdicts = await p.$$eval('#paper-grid .verdicts .verdict', (l) => l.map((e) => e.textContent));
  check(verdicts.every((v) => ['holds', 'partly', 'does not hold'].includes(v)), `verdicts: ${verdicts.join(', ')}`);
  const during = await p.evaluate((k) => window.__longtasks.slice(k).map((x) => x.d), lt0);
  metrics.paperQuickSeconds = +((Date.now() - t0) / 1000).toFixed(1);
  metrics.longestTaskDuringPaperMs = Math.max(0, ...during);
  await p.locator('#paper').screenshot({ path: join(out, `${String(++shot).padStart(2, '0')}-paper-quick.png`) });
  const paperL = (run) => run.results[0].sets.find((x) => x.name === 'L').summary.last;
  const first = await p.evaluate(() => window.__playground.paperRun());
  check(first.requests.every((r) => !('options' in r)), 'the plain run carries no page settings');
  // Again with this page's settings: strict consistency and interruption.
  await setParam(p, 'consistency', 'strict');
  await p.evaluate(() => { const c = document.getElementById('param-interruption'); c.checked = true; c.dispatchEvent(new Event('change')); });
  await p.evaluate(() => { const c = document.getElementById('param-paper_switches'); c.checked = true; c.dispatchEvent(new Event('change')); });
  await p.click('#paper-quick');
  // (The progress line still says "done in" from the first run: wait for this one's results.)
  await p.waitForFunction((id) => { const r = window.__playground.paperRun(); return r.id > id && (r.results.length === 6 || /Failed|Cancelled/.test(document.getElementById('paper-progress-text').textContent)); },
    first.id, { timeout: 240000 }).catch(() => {});
  const second = await p.evaluate(() => window.__playground.paperRun());
  check(second.requests.every((r) => r.options?.consistency === 'strict' && r.agent.interruption === true && r.agent.episodes === 300 && r.repetitions === 20),
    `changed requests: ${JSON.stringify(second.requests[0]).slice(0, 300)}`);
  check(second.results.length === 6, `${second.results.length} results`);
  check(paperL(second) !== paperL(first), `pond [0]: L ${paperL(first)} both ways`);
  // The download holds the six requests and results, with the change.
  const [dl] = await Promise.all([p.waitForEvent('download'), p.click('#paper-json')]);
  const saved = JSON.parse(readFileSync(await dl.path(), 'utf8'));
  check(saved.runs.length === 6 && saved.change.options.consistency === 'strict' && saved.runs[0].id === 'pond-0'
    && JSON.stringify(saved.runs[0].result.sets) === JSON.stringify(second.results[0].sets), 'the paper download differs from the run');
  const measured2 = await p.$$eval('.paper-item .measured', (l) => l.map((e) => e.textContent));
  check(measured2.every((m) => /with this page's settings/.test(m)), `measured lines: ${measured2[0]}`);
  // Strict consistency keeps the destination out of pond [0]'s L far more often.
  check(held(measured2[0]) < held(measured[0]), `pond [0]: L held the destination in ${held(measured[0])} → ${held(measured2[0])} of 20 runs`);
  await fresh.close();
  return `${msg}; longest task ${metrics.longestTaskDuringPaperMs.toFixed(0)} ms; with the page's settings (strict, interruption): pond [0] L last 20 ${paperL(first).toFixed(1)} → ${paperL(second).toFixed(1)}, destination in L ${held(measured[0])} → ${held(measured2[0])} of 20 runs`;
}, { needs: ['paper-setups', 'experiment-slice', 'experiment-merge'] });

await step('cancel the paper view\'s full run: its workers go, and it runs again', async () => {
  const fresh = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  try {
    const p = await openPage(fresh, base);
    p.on('dialog', (d) => d.accept());
    await p.click('#paper-full');
    await p.waitForFunction(() => window.__playground.runningWorkers() > 0, null, { timeout: 20000 });
    await p.waitForTimeout(1000);
    await p.click('#paper-cancel');
    await waitText(p, 'paper-progress-text', /Cancelled/, 5000);
    await p.waitForFunction(() => window.__playground.runningWorkers() === 0, null, { timeout: 5000 })
      .catch(async () => { throw new Error(`${await p.evaluate(() => window.__playground.runningWorkers())} workers left after cancel`); });
    await p.click('#paper-quick');
    const msg = await waitText(p, 'paper-progress-text', /done in|Failed/, 120000);
    check(/120 \/ 120 runs · done in/.test(msg), `after cancel: ${msg}`);
    // The training workers are kept (warm) for the next run, and only they are left.
    const kept = await p.evaluate(() => [window.__playground.runningWorkers(), window.__playground.keptWorkers(), window.__playground.workerCount()]);
    check(kept[0] === kept[2] && kept[1] === kept[2], `after the quick run ${kept[0]} workers are alive and ${kept[1]} kept, for ${kept[2]} asked`);
    // A training run reuses them.
    await setParam(p, 'repetitions', 4);
    await setParam(p, 'episodes', 50);
    await p.click('#train');
    await waitText(p, 'progress-text', /done in|Failed/, 60000);
    const after = await p.evaluate(() => window.__playground.runningWorkers());
    check(after === kept[2], `a training run after the paper view left ${after} workers alive, for ${kept[2]} kept`);
    return `cancelled, no workers left; then ${msg}; its ${kept[2]} workers kept and reused`;
  } finally {
    await fresh.close();
  }
});

await step('cancel a long agent training: the page stays live, the agent card trains again', async () => {
  const fresh = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  try {
    const p = await openPage(fresh, base);
    // H alone at the corner: nearly every episode runs to the cap, 10⁹ steps in all.
    await setParam(p, 'episodes', 100000);
    await setParam(p, 'cap', 10000);
    await p.selectOption('#agent-set', 'H');
    await p.click('#agent-train');
    await p.waitForFunction(() => !document.getElementById('agent-cancel').disabled, null, { timeout: 20000 });
    check(await p.$eval('#train', (e) => e.disabled), 'Train is enabled while the agent trains');
    // The card counts the episodes as they pass.
    const counted = await waitText(p, 'agent-info', /: [1-9]\d* of 100000 episodes/, 10000);
    // The other cards' stages still answer: new demonstrations while the agent trains.
    const before = await text(p, 'demos-info');
    await p.click('#new-seed');
    await p.waitForFunction((b) => { const t = document.getElementById('demos-info').textContent; return t !== b && /demonstrations/.test(t); }, before, { timeout: 10000 })
      .catch(() => { throw new Error('no new demonstrations while the agent trained'); });
    await p.waitForTimeout(300);
    const t0 = Date.now();
    await p.click('#agent-cancel');
    await waitText(p, 'agent-info', /Cancelled/, 5000);
    const ms = Date.now() - t0;
    check(ms < 2000, `cancelling took ${ms} ms`);
    check(!(await p.$eval('#agent-train', (e) => e.disabled)) && !(await p.$eval('#train', (e) => e.disabled)), 'a button stays disabled after cancelling');
    await setParam(p, 'episodes', 40);
    await p.click('#agent-train');
    await waitText(p, 'agent-info', /run 1 of the experiment\): 40 episodes/, 30000);
    const alive = await p.evaluate(() => [window.__playground.runningWorkers(), window.__playground.workerCount()]);
    check(alive[0] === alive[1], `${alive[0]} training workers alive after cancel and retrain, for ${alive[1]}`);
    return `"${counted}"; cancelled in ${ms} ms; demonstrations drawn meanwhile; trained again; ${alive[0]} workers alive`;
  } finally {
    await fresh.close();
  }
}, { needs: ['train'] });

await step('malformed links: a clear message, saved work survives', async () => {
  const saved = await page.evaluate(() => localStorage.getItem('options-playground/state'));
  check(saved && saved.includes('g=13.13'), 'nothing saved to protect');
  const cases = [
    ['wrong version', '#v9&g=13.13.AA&d=1.1', /format v9/],
    ['bad base64', '#v1&g=13.13.A*B!&d=1.1', /not base64url/],
    ['10 000 × 10 000 grid', '#v1&g=10000.10000.AAAA&d=1.1', /10000×10000 is not allowed/],
    ['NaN parameter', `#${saved}&p=NaN`, /not a number/],
    ['truncated', `#${saved.slice(0, 30)}`, /grid|destination|truncated/],
    ['1 MB fragment', `#v1&g=13.13.${'A'.repeat(1 << 20)}`, /characters long/],
  ];
  for (const [name, frag, re] of cases) {
    const p = await openPage(context, base + frag);
    const msg = await text(p, 'message-text');
    check(re.test(msg), `${name}: message "${msg.slice(0, 120)}" does not match ${re}`);
    check(/saved work was loaded/.test(msg), `${name}: the message does not say the saved work was loaded`);
    check(p.readyMs < 8000, `${name}: took ${p.readyMs} ms to load`);
    const now = await p.evaluate(() => localStorage.getItem('options-playground/state'));
    check(now === saved, `${name}: saved work was overwritten`);
    const s = await ui(p);
    check(s.encoded === saved, `${name}: the page does not show the saved work`);
    if (name === '1 MB fragment') await snap(p, 'malformed-link');
    await p.close();
  }
  return `${cases.length} links refused; saved work intact`;
});

await step('works offline once loaded (service worker)', async () => {
  const p = await openPage(context, base);
  await p.evaluate(() => navigator.serviceWorker.ready);
  await p.waitForFunction(() => navigator.serviceWorker.controller !== null || location.reload(), null, { timeout: 5000 }).catch(() => {});
  await p.reload();
  await p.waitForSelector('html[data-ready=true]');
  await p.evaluate(() => navigator.serviceWorker.ready);
  await context.setOffline(true);
  await p.reload();
  await p.waitForSelector('html[data-ready=true]', { timeout: 10000 });
  const info = await waitText(p, 'plan-info', /converged/);
  await context.setOffline(false);
  await p.close();
  return `reloaded offline: ${info.slice(0, 40)}…`;
});

await step('a worker crash shows an error panel', async () => {
  await page.evaluate(() => window.__playground.stageWorker.worker.onerror(new ErrorEvent('error', { message: 'simulated crash' })));
  check(!(await page.$eval('#fatal', (e) => e.hidden)), 'no error panel');
  check(/simulated crash/.test(await text(page, 'fatal-text')), 'the panel does not show the message');
  await snap(page, 'error-panel', { fullPage: false });
  await page.evaluate(() => { document.getElementById('fatal').hidden = true; });
  // The worker was replaced: the pipeline still runs.
  await setParam(page, 'demo_count', 5);
  await waitText(page, 'demos-info', /^5 demonstrations/);
  return 'panel shown; worker replaced';
});

await step('narrow screen: one column, no horizontal scrolling', async () => {
  const narrow = await browser.newContext({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, hasTouch: true, isMobile: true });
  const p = await openPage(narrow, base);
  const overflow = await p.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  check(overflow <= 1, `the page is ${overflow}px wider than the screen`);
  // Touch painting: a tap with the wall tool.
  const [x, y] = await cellCentre(p, 5, 3);
  await p.touchscreen.tap(x, y);
  check((await ui(p)).cells[5 * 13 + 3] === 1, 'a tap did not paint');
  await snap(p, 'narrow');
  await narrow.close();
  return 'fits 390 px; tap paints';
});

await step('big grid: 128×128 stays responsive', async () => {
  await page.fill('#size-w', '128');
  await page.fill('#size-h', '128');
  await page.click('#resize');
  await waitText(page, 'plan-info', /128×128/);
  const lt0 = await page.evaluate(() => window.__longtasks.length);
  await page.click('label[title^="Paint walls"]');
  await drag(page, [[20, 20], [20, 100], [90, 100]]);
  await page.waitForTimeout(300);
  const during = await page.evaluate((k) => window.__longtasks.slice(k).map((x) => x.d), lt0);
  metrics.longestTaskPainting128Ms = Math.max(0, ...during);
  // The plan of the painted grid arrives from the plan worker.
  const info = await waitText(page, 'plan-info', /128×128.*converged.* in a worker$/, 20000);
  const walls = await page.evaluate(() => { const s = window.__playground.state; return s.cells[20 * 128 + 60]; });
  check(walls === 1, 'the stroke did not paint (20,60)');
  const encoded = (await ui(page)).encoded;
  metrics.link128Chars = encoded.length;
  await snap(page, 'grid-128', { fullPage: false });
  await page.click('#undo');
  await page.click('#undo');
  return `longest task while painting ${metrics.longestTaskPainting128Ms.toFixed(0)} ms; link ${encoded.length} chars; ${info.replace(/^.*· value/, 'value')}`;
});

// Longest main-thread task over the whole first page's life.
if (page) {
  const all = await page.evaluate(() => window.__longtasks.map((x) => x.d)).catch(() => []);
  metrics.longestTaskMs = Math.max(0, ...all);
  metrics.longTasks = all.length;
}

await step('a 64×64 pond world: the goal solves split over two (and four) workers, the same bytes', async () => {
  // A 64×64 room crossed by ponds with four gaps: the expert walks round the ponds,
  // which the options' MDPs do not know, so learn-options needs every goal. Then a
  // wall stroke (the transitions change, so every goal is solved again) with the
  // helper already running, as when a visitor paints. The worker first gets a small
  // world, as on the page, which starts its helper.
  const res = await page.evaluate(async () => {
    const world = (wall, n = 64) => {
      const rows = [];
      for (let r = 0; r < n; r++) {
        let line = '';
        for (let c = 0; c < n; c++) {
          const border = r === 0 || c === 0 || r === n - 1 || c === n - 1;
          const pond = (r === n / 2 && c !== n / 4 && c !== 3 * n / 4) || (c === n / 2 && r !== n / 4 && r !== 3 * n / 4);
          const stroke = wall && r === 12 && c >= 40 && c < 52;
          line += border || stroke ? '#' : r === 5 && c === 5 ? 'G' : pond ? '~' : '.';
        }
        rows.push(line);
      }
      return JSON.stringify({ map: rows, seed: 1, dynamics: { rewards: { pond: -50 } } });
    };
    const req = world(false);
    const stroke = world(true);
    const call = (w, stage, request) => new Promise((resolve, reject) => {
      w.onmessage = (e) => (e.data.error !== undefined ? reject(new Error(e.data.error)) : resolve(e.data));
      w.postMessage({ id: 1, stage, request, parse: false });
    });
    const w = new Worker('worker.js', { type: 'module' });
    // A visitor starts small: the first learn-options call starts the helper.
    await call(w, 'learn-options', world(false, 16));
    await new Promise((r) => setTimeout(r, 1000));
    const split = await call(w, 'learn-options', req);
    const again = await call(w, 'learn-options', req);
    const painted = await call(w, 'learn-options', stroke);
    w.terminate();
    // The same split over four workers (three helpers; more than this machine's cores,
    // so not faster here, but the parts must still give the same bytes).
    const w4 = new Worker('worker.js?helpers=3', { type: 'module' });
    const four = await call(w4, 'learn-options', req);
    w4.terminate();
    // The reference: the stage run directly, in one thread (here on the main thread,
    // after the page's long-task metric was taken).
    const m = await import('./pkg/options_playground.js');
    await m.default();
    // The groups a fresh bank needs (the request parsed once, as the worker does).
    const groupsOf = (text) => new m.LearnRequest(text).groups(new m.KeptBank()).length;
    const groups = groupsOf(req);
    const strokeGroups = groupsOf(stroke);
    const t0 = performance.now();
    const direct = m.run('learn-options', req);
    const directMs = performance.now() - t0;
    const directStroke = m.run('learn-options', stroke);
    return {
      same: split.result === direct && again.result === direct,
      sameFour: four.result === direct,
      helpers: [split.helpers, painted.helpers, four.helpers],
      sameStroke: painted.result === directStroke,
      splitMs: split.ms, againMs: again.ms, strokeMs: painted.ms, fourMs: four.ms, directMs, groups, strokeGroups,
      cores: navigator.hardwareConcurrency,
    };
  });
  check(res.same, 'the split fill changed the result');
  check(res.sameFour, 'the split over four workers changed the result');
  check(res.cores < 2 || (res.helpers[0] === 1 && res.helpers[1] === 1), `the two-worker splits used ${res.helpers[0]} / ${res.helpers[1]} helpers, not 1`);
  check(res.helpers[2] === 3, `the four-worker split used ${res.helpers[2]} helpers, not 3`);
  check(res.sameStroke, 'the split fill after a wall stroke changed the result');
  check(res.groups >= 64 && res.strokeGroups >= 64, `only ${res.groups} / ${res.strokeGroups} goal groups needed: the test world does not exercise the split`);
  metrics.pond64SplitMs = Math.round(res.splitMs);
  metrics.pond64DirectMs = Math.round(res.directMs);
  metrics.pond64KeptMs = Math.round(res.againMs);
  metrics.pond64StrokeMs = Math.round(res.strokeMs);
  return `${res.groups} goal groups; ${res.splitMs.toFixed(0)} ms in a worker with a helper (${res.cores} cores), ${res.directMs.toFixed(0)} ms in one thread; again ${res.againMs.toFixed(0)} ms (kept bank); after a wall stroke ${res.strokeMs.toFixed(0)} ms (${res.strokeGroups} groups, helper running); four workers ${res.fourMs.toFixed(0)} ms; identical`;
});


await step('a 64×64 maze with every goal forced (tie-break lowest): split over two workers, the same bytes', async () => {
  const res = await page.evaluate(async () => {
    const m = await import('./pkg/options_playground.js');
    await m.default();
    const world = m.World.fromPreset('maze', 64, 64, 1);
    const map = world.exportAscii().trim().split('\n');
    world.free();
    const req = JSON.stringify({ map, seed: 2, options: { tie_break: 'lowest' } });
    const call = (w, stage, request) => new Promise((resolve, reject) => {
      w.onmessage = (e) => (e.data.error !== undefined ? reject(new Error(e.data.error)) : resolve(e.data));
      w.postMessage({ id: 1, stage, request, parse: false });
    });
    const w = new Worker('worker.js', { type: 'module' });
    // As on the page: a small world first, which starts the helper.
    await call(w, 'learn-options', JSON.stringify({ map: ['######', '#G...#', '#....#', '######'], seed: 0 }));
    await new Promise((r) => setTimeout(r, 1000));
    const split = await call(w, 'learn-options', req);
    w.terminate();
    const groups = new m.LearnRequest(req).groups(new m.KeptBank()).length;
    const t0 = performance.now();
    const direct = m.run('learn-options', req);
    return { same: split.result === direct, splitMs: split.ms, directMs: performance.now() - t0, groups, helpers: split.helpers, cores: navigator.hardwareConcurrency };
  });
  check(res.same, 'the split fill changed the result');
  check(res.groups >= 64, `only ${res.groups} goal groups needed`);
  check(res.cores < 2 || res.helpers === 1, `the split used ${res.helpers} helpers, not 1`);
  metrics.maze64SplitMs = Math.round(res.splitMs);
  metrics.maze64DirectMs = Math.round(res.directMs);
  return `${res.groups} goal groups; ${res.splitMs.toFixed(0)} ms in a worker with a helper (${res.cores} cores), ${res.directMs.toFixed(0)} ms in one thread; identical`;
});


// Sizes: what a visitor downloads, gzip-compressed.
const sizes = {};
for (const dir of ['www', 'www/pkg']) {
  for (const f of readdirSync(join(root, dir))) {
    if (!/\.(js|html|css|wasm)$/.test(f)) continue;
    const buf = readFileSync(join(root, dir, f));
    sizes[`${dir.slice(4) ? 'pkg/' : ''}${f}`] = { raw: buf.length, gzip: gzipSync(buf, { level: 9 }).length };
  }
}
const total = Object.values(sizes).reduce((a, s) => a + s.gzip, 0);
metrics.gzipTotalKB = +(total / 1024).toFixed(1);
metrics.gzipWasmKB = +(sizes['pkg/options_playground_bg.wasm'].gzip / 1024).toFixed(1);
metrics.gzipPageKB = +((total - sizes['pkg/options_playground_bg.wasm'].gzip) / 1024).toFixed(1);

await browser.close();
server.close();
const failed = results.filter((r) => r.status === 'FAIL');
writeFileSync(join(out, 'report.json'), JSON.stringify({ date: new Date().toISOString(), stages, results, metrics, sizes }, null, 2));
console.log('\n--- summary ---');
console.log(`${results.filter((r) => r.status === 'PASS').length} passed, ${failed.length} failed, ${results.filter((r) => r.status === 'SKIP').length} skipped`);
console.log(`ready ${metrics.readyMs} ms · longest main-thread task ${metrics.longestTaskMs?.toFixed(0)} ms (${metrics.longTasks} long tasks)`
  + (metrics.longestTaskDuringTrainingMs !== undefined ? ` · while training ${metrics.longestTaskDuringTrainingMs.toFixed(0)} ms` : '')
  + (metrics.longestTaskPainting128Ms !== undefined ? ` · painting 128×128 ${metrics.longestTaskPainting128Ms.toFixed(0)} ms` : '')
  + (metrics.longestTaskDuringPaperMs !== undefined ? ` · paper quick run ${metrics.paperQuickSeconds} s, longest task ${metrics.longestTaskDuringPaperMs.toFixed(0)} ms` : ''));
console.log(`gzip: wasm ${metrics.gzipWasmKB} KB + page ${metrics.gzipPageKB} KB = ${metrics.gzipTotalKB} KB (target < 300 KB)`);
console.log(`screenshots and report.json in ${out}`);
process.exit(failed.length ? 1 : 0);
