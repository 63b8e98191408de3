// Big worlds: painting on 128×128 (the plan in its worker, the link's size), and the
// goal solves of learn-options split over two and four workers giving the same bytes.
//   node tests/e2e/big.mjs   (needs www/pkg: scripts/build-wasm.sh)
import { harness, ui, waitText, resize, paintStroke128, drag } from './harness.mjs';

const h = await harness('big');
const { browser, base, check, step, metrics } = h;
const openPage = (context, url) => h.openPage(context, url);
const snap = (p, label, opts = {}) => h.snap(p, label, { fullPage: true, ...opts });
const context = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
const page = await openPage(context, base);
h.page = page;

// (How long the main thread is busy while painting here: timing.mjs.)
await step('big grid: 128×128 paints and plans in its worker', async () => {
  await resize(page, 128, 128);
  await paintStroke128(page);
  // The plan of the painted grid arrives from the plan worker.
  const info = await waitText(page, 'plan-info', /128×128.*converged.* in a worker$/, 20000);
  const walls = await page.evaluate(() => { const s = window.__playground.world(); return s.cells[20 * 128 + 60]; });
  check(walls === 1, 'the stroke did not paint (20,60)');
  const encoded = (await ui(page)).encoded;
  metrics.link128Chars = encoded.length;
  await snap(page, 'grid-128', { fullPage: false });
  await page.click('#undo');
  await page.click('#undo');
  return `link ${encoded.length} chars; ${info.replace(/^.*· value/, 'value')}`;
});

await step('128×128: the painter recolours only changed cells, and its frames equal a fresh painter\'s; a reload right after a stroke opens the painted world', async () => {
  const p = await h.open(base, { width: 1280, height: 720 });
  try {
    const same = (label) => p.evaluate((label) => {
      const g = window.__playground;
      const own = g.frame().hash;
      const fresh = g.frame({ fresh: true }).hash;
      return own === fresh ? '' : `${label}: the painter's frame ${own} differs from a fresh painter's ${fresh}`;
    }, label);
    await resize(p, 128, 128);
    let bad = await same('right after Resize');
    check(!bad, bad);
    await p.waitForFunction(() => window.__playground.status('plan') === 'current', null, { timeout: 30000 });
    bad = await same('with the plan drawn');
    check(!bad, bad);
    // Edits between two plans: the base layer keeps the frame before's pixels and
    // recolours the cells that changed: walls, ponds, erased cells, and a walled-off
    // corner whose cells turn unreachable (grey). All in one task, so no plan arrives.
    const res = await p.evaluate(() => {
      const g = window.__playground;
      const before = g.frame().hash;
      g.paint('wall', 5, 5);
      g.frame();
      for (let c = 0; c < 12; c++) g.paint('wall', 110, 115 + c);
      for (let r = 110; r < 127; r++) g.paint('wall', r, 115);
      for (let c = 30; c < 60; c++) g.paint('pond', 64, c);
      for (let c = 40; c < 45; c++) g.paint('erase', 64, c);
      g.paint('erase', 5, 5);
      const own = g.frame().hash;
      const fresh = g.frame({ fresh: true }).hash;
      return { changed: own !== before, own, fresh, unreachable: g.unreachable(), stale: g.status('plan') };
    });
    check(res.changed, 'the edits did not change the frame');
    check(res.stale === 'stale', `the plan was ${res.stale} while the edits were drawn: the values were not kept between them`);
    check(res.unreachable > 0, 'the walled-off corner has no unreachable cell');
    check(res.own === res.fresh, `after edits between two plans, the painter's frame ${res.own} differs from a fresh painter's ${res.fresh}`);
    // A mouse stroke, then a reload at once: the link is written when the stroke ends.
    await paintStroke128(p);
    await p.reload();
    await p.waitForSelector('html[data-ready=true]', { timeout: 30000 });
    const after = await p.evaluate(() => {
      const s = window.__playground.world();
      return { w: s.width, walls: [[20, 20], [20, 60], [20, 100], [60, 100], [90, 100]].map(([r, c]) => s.cells[r * s.width + c]), corner: s.cells[120 * s.width + 115], saved: localStorage.getItem('options-playground/state') === window.__playground.link() };
    });
    check(after.w === 128, `the reloaded world is ${after.w} wide`);
    check(after.walls.every((x) => x === 1), `the reloaded world lacks the stroke's walls: ${after.walls}`);
    check(after.corner === 1, 'the reloaded world lacks the edits before the stroke');
    check(after.saved, 'the saved work is not the painted world');
    // After the reload the painter starts again; a second stroke, then the same check.
    await p.waitForFunction(() => window.__playground.status('plan') === 'current', null, { timeout: 30000 });
    await p.click('label[title^="Paint ponds"]');
    await drag(p, [[100, 10], [100, 60], [40, 60]]);
    bad = await same('after a pond stroke');
    check(!bad, bad);
    return `frames equal a fresh painter's after Resize, ${res.unreachable} unreachable cells painted between plans, a stroke; the reload kept the stroke`;
  } finally {
    await p.context().close();
  }
});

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


/**
 * learn-options on `request` (JSON text) in a fresh stage worker of the page, after a
 * small world first, which starts its helper as on the page: the worker's reply
 * ({result, ms, helpers, left}) and the page's cores.
 */
const learnInWorker = (request) => page.evaluate(async (req) => {
  const call = (w, stage, r) => new Promise((resolve, reject) => {
    w.onmessage = (e) => (e.data.error !== undefined ? reject(new Error(e.data.error)) : resolve(e.data));
    w.postMessage({ id: 1, stage, request: r, parse: false });
  });
  const w = new Worker('worker.js', { type: 'module' });
  await call(w, 'learn-options', JSON.stringify({ map: ['######', '#G...#', '#....#', '######'], seed: 0 }));
  await new Promise((r) => setTimeout(r, 1000));
  const reply = await call(w, 'learn-options', req);
  w.terminate();
  return { ...reply, cores: navigator.hardwareConcurrency };
}, request);

await step('a 64×64 maze with every goal forced (tie-break lowest): split over two workers, the same bytes', async () => {
  const req = await page.evaluate(async () => {
    const m = await import('./pkg/options_playground.js');
    await m.default();
    const world = m.World.fromPreset('maze', 64, 64, 1);
    const map = world.exportAscii().trim().split('\n');
    world.free();
    return JSON.stringify({ map, seed: 2, options: { tie_break: 'lowest' } });
  });
  const split = await learnInWorker(req);
  const res = await page.evaluate(async (r) => {
    const m = await import('./pkg/options_playground.js');
    const groups = new m.LearnRequest(r).groups(new m.KeptBank()).length;
    const t0 = performance.now();
    const direct = m.run('learn-options', r);
    return { direct, directMs: performance.now() - t0, groups };
  }, req);
  Object.assign(res, { same: split.result === res.direct, splitMs: split.ms, helpers: split.helpers, cores: split.cores });
  check(res.same, 'the split fill changed the result');
  check(res.groups >= 64, `only ${res.groups} goal groups needed`);
  check(res.cores < 2 || res.helpers === 1, `the split used ${res.helpers} helpers, not 1`);
  metrics.maze64SplitMs = Math.round(res.splitMs);
  metrics.maze64DirectMs = Math.round(res.directMs);
  return `${res.groups} goal groups; ${res.splitMs.toFixed(0)} ms in a worker with a helper (${res.cores} cores), ${res.directMs.toFixed(0)} ms in one thread; identical`;
});

await step('four rooms by ponds at 128² (every goal): the helper\'s part stays in the bank, so the stage solves no goal again', async () => {
  // A bank at 128² (130 MB were it full) is too large to keep between requests; the
  // worker holds it while the parts fill it and the stage runs.
  const res = await learnInWorker(JSON.stringify({ preset: 'four-rooms-pond', size: [128, 128], seed: 1 }));
  check(res.cores < 2 || res.helpers === 1, `the split used ${res.helpers} helpers, not 1`);
  check(res.cores < 2 || res.left === 0, `the stage had ${res.left} goal groups left to solve after the fill: the filled bank was dropped`);
  metrics.pondrooms128SplitMs = Math.round(res.ms);
  return `${res.ms.toFixed(0)} ms in a worker with a helper (${res.cores} cores); ${res.left} groups left to the stage`;
});


await h.finish();
