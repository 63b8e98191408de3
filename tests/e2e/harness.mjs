// The harness of the end-to-end scenario files: a static server on a free port,
// Debian's headless Chromium (flags from ../shared/TOOLCHAIN.md) with a fresh profile,
// named steps that record PASS/FAIL with a screenshot on failure, and a report (steps
// and metrics) under test-output/e2e/<scenario>/. A scenario imports it, calls `step`
// for each check and `finish()` at the end, which exits non-zero if any step failed.
// Below it, the page helpers the scenarios share (open a page, read its state, paint,
// wait for a text, set a parameter) and the native command line for comparisons.
//
// Scenarios: first-use.mjs (the pipeline card by card, a link, the same numbers as the
// command line), paper.mjs, resilience.mjs (cancels, bad links, offline, crashes, a
// narrow screen), big.mjs (128² and the split goal solves), truth.mjs (results belong to
// the world on screen), compare.mjs (the other discovery methods, measured and trained),
// trap.mjs (a trapped module), subpath.mjs (the built site), python.mjs (a link made in
// Python opens in the page), transfer.mjs (the transfer protocols on the Train card),
// waypoints.mjs (the waypoint expert and the planted measures), and
// timing.mjs (the responsiveness checks, apart from the functional ones); edges.mjs holds
// the checks of issue 30's rough edges that first-use, truth, compare and resilience run.
import { chromium } from 'playwright-core';
import { mkdirSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer } from '../../scripts/serve.mjs';

export const root = fileURLToPath(new URL('../../', import.meta.url));
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export async function harness(name, { root: site = join(root, 'www') } = {}) {
  const out = join(root, 'test-output/e2e', name);
  rmSync(out, { recursive: true, force: true });
  mkdirSync(out, { recursive: true });
  if (!existsSync(join(site, 'pkg/options_playground_bg.wasm'))) {
    console.error(`${site}/pkg is missing: run scripts/build-wasm.sh first`);
    process.exit(2);
  }
  const server = await startServer(0, { root: site });
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS });
  const results = [];
  const metrics = {};
  let shots = 0;
  const h = {
    base,
    browser,
    out,
    metrics,
    /** The core's stages, as the first page opened by `openPage` lists them. */
    stages: [],
    check(cond, message) { if (!cond) throw new Error(message); },
    /** A page in a fresh context (its own storage) at `viewport`, ready to use. */
    async open(url = base, viewport = { width: 1440, height: 900 }) {
      const context = await browser.newContext({ viewport });
      return h.openPage(context, url, { unfold: false });
    },
    /** A new page of `context` at `url`, ready (see `openPage` below). */
    async openPage(context, url = base, options = {}) {
      const p = await openPage(context, url, options);
      if (!h.stages.length) h.stages = await p.evaluate(() => window.__playground.stages);
      return p;
    },
    /** A screenshot of the page (`opts` as Playwright's; `element`: a selector instead). */
    async snap(p, label, { element, ...opts } = {}) {
      const file = `${String(++shots).padStart(2, '0')}-${label.replace(/\W+/g, '-')}.png`;
      if (element) await p.locator(element).screenshot({ path: join(out, file) });
      else await p.screenshot({ path: join(out, file), ...opts });
      return file;
    },
    /** One named check; `needs`: core stages it cannot run without (it FAILs then). */
    async step(label, fn, { needs = [] } = {}) {
      const missing = needs.filter((x) => h.stages.length && !h.stages.includes(x));
      if (missing.length) {
        results.push({ name: label, status: 'FAIL', detail: `core lacks stage ${missing.join(', ')}` });
        console.log(`FAIL ${label} (core lacks ${missing.join(', ')})`);
        return;
      }
      const t0 = Date.now();
      try {
        const detail = await fn();
        results.push({ name: label, status: 'PASS', ms: Date.now() - t0, detail: detail ?? '' });
        console.log(`PASS ${label}${detail ? ` — ${detail}` : ''} (${Date.now() - t0} ms)`);
      } catch (e) {
        results.push({ name: label, status: 'FAIL', ms: Date.now() - t0, detail: e.message });
        console.log(`FAIL ${label}: ${e.message}`);
        if (h.page) await h.page.screenshot({ path: join(out, `fail-${label.replace(/\W+/g, '-')}.png`), fullPage: true }).catch(() => {});
      }
    },
    page: null,
    async finish() {
      writeFileSync(join(out, 'report.json'), JSON.stringify({ date: new Date().toISOString(), stages: h.stages, results, metrics }, null, 1));
      await browser.close();
      server.close();
      const failed = results.filter((r) => r.status === 'FAIL');
      console.log(`\n${name}: ${results.length - failed.length} passed, ${failed.length} failed`);
      process.exit(failed.length ? 1 : 0);
    },
  };
  return h;
}

/** Waits until the options card shows options of the world on screen. */
export const pipelineDone = (p, timeout = 30000) => p.waitForFunction(() => {
  const g = window.__playground;
  return g.status('options') === 'current' && g.status('note:options') === 'current';
}, null, { timeout });

/** Clicks Train and waits for the run to finish (its results or its failure). */
export async function train(p, timeout = 60000) {
  await p.waitForFunction(() => !document.getElementById('train').disabled, null, { timeout: 20000 });
  await p.click('#train');
  await p.waitForFunction(() => document.getElementById('cancel').disabled && window.__playground.status('note:experiment') === 'current', null, { timeout });
  return p.evaluate(() => ({ note: document.getElementById('progress-text').textContent, sets: window.__playground.result('experiment')?.sets.map((s) => s.name) ?? null }));
}

// ---------------------------------------------------------------- page helpers

// Long main-thread tasks, recorded from the first byte of every page.
const LONGTASK = `window.__longtasks = [];
  try { new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longtasks.push({ d: e.duration, t: e.startTime }); })
    .observe({ type: 'longtask', buffered: true }); } catch {}`;

/**
 * A new page of `context` at `url`: ready, its long tasks recorded, and (`unfold`) its
 * folded parameter groups open.
 */
export async function openPage(context, url, { unfold = true } = {}) {
  const p = await context.newPage();
  p.errors = [];
  p.on('pageerror', (e) => p.errors.push(e.message));
  p.on('console', (m) => { if (m.type() === 'error') p.errors.push(m.text()); });
  await p.addInitScript(LONGTASK);
  const t0 = Date.now();
  await p.goto(url);
  await p.waitForSelector('html[data-ready=true]', { timeout: 30000 });
  p.readyMs = Date.now() - t0;
  // The scenarios use parameters the page folds away (More option parameters, …).
  if (unfold) await p.evaluate(() => { for (const d of document.querySelectorAll('details.more')) d.open = true; });
  return p;
}

/** The page's world: size, cells, destination, hand-drawn demonstrations, its link. */
export const ui = (p) => p.evaluate(() => {
  const s = window.__playground.world();
  return { w: s.width, h: s.height, cells: Array.from(s.cells), dest: s.destination, hand: s.handDemos.length, encoded: window.__playground.link() };
});

/** The viewport point at the centre of grid cell (r, c). */
export async function cellCentre(p, r, c) {
  return p.evaluate(([r, c]) => {
    const cv = document.getElementById('grid');
    const b = cv.getBoundingClientRect();
    const s = window.__playground.world();
    const size = Math.min(b.width / s.width, b.height / s.height);
    const ox = (b.width - size * s.width) / 2;
    const oy = (b.height - size * s.height) / 2;
    return [b.left + ox + (c + 0.5) * size, b.top + oy + (r + 0.5) * size];
  }, [r, c]);
}

/** A mouse drag through the centres of `cells`. */
export async function drag(p, cells) {
  const pts = [];
  for (const [r, c] of cells) pts.push(await cellCentre(p, r, c));
  await p.mouse.move(...pts[0]);
  await p.mouse.down();
  for (const pt of pts.slice(1)) await p.mouse.move(pt[0], pt[1], { steps: 4 });
  await p.mouse.up();
}

export const text = (p, id) => p.$eval(`#${id}`, (e) => e.textContent);

/** Waits until element `id`'s text matches `re`; returns the text. */
export async function waitText(p, id, re, timeout = 15000) {
  await p.waitForFunction(([id, src]) => new RegExp(src).test(document.getElementById(id).textContent), [id, re.source], { timeout })
    .catch(async () => { throw new Error(`#${id} never matched ${re}: "${await text(p, id)}"`); });
  return text(p, id);
}

/** Sets parameter `name`'s control as a user would (a change event). */
export const setParam = (p, name, value) => p.evaluate(([name, value]) => {
  const el = document.getElementById(`param-${name}`);
  el.value = String(value);
  el.dispatchEvent(new Event('change'));
}, [name, value]);

/** Resizes the world to w × h with the World card's fields and waits for its plan. */
export async function resize(p, w, h) {
  await p.fill('#size-w', String(w));
  await p.fill('#size-h', String(h));
  await p.click('#resize');
  await waitText(p, 'plan-info', new RegExp(`${w}×${h}`));
}

/** One wall stroke across a 128×128 world: (20,20) → (20,100) → (90,100). */
export async function paintStroke128(p) {
  await p.click('label[title^="Paint walls"]');
  await drag(p, [[20, 20], [20, 100], [90, 100]]);
}

/** Ticks the option sets `names` (and only them). */
export const chooseSets = (p, names) => p.evaluate((names) => {
  for (const cb of document.querySelectorAll('input[data-multi="sets"]')) cb.checked = names.includes(cb.value);
  document.querySelector('input[data-multi="sets"]').dispatchEvent(new Event('change', { bubbles: true }));
}, names);

// ---------------------------------------------------------------- the command line

/** The native command line (scripts/test.sh builds it before the scenarios run). */
export const nativeBin = join(root, 'target/release/options-playground');

export function native(stage, request) {
  return JSON.parse(execFileSync(nativeBin, [stage, '-'], { input: JSON.stringify(request), maxBuffer: 1 << 28 }).toString());
}

/** The first place where `page` differs from `want` (every key of `want` must be in
 * `page` with the same value; numbers compared exactly), or null. */
export function firstDifference(want, page, path = '') {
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
