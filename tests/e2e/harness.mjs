// A small harness for end-to-end scenario files: a static server on a free port,
// Debian's headless Chromium (flags from ../shared/TOOLCHAIN.md) with a fresh profile,
// named steps that record PASS/FAIL with a screenshot on failure, and a report under
// test-output/e2e/<scenario>/. A scenario imports it, calls `step` for each check and
// `finish()` at the end, which exits non-zero if any step failed.
import { chromium } from 'playwright-core';
import { mkdirSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer } from '../../scripts/serve.mjs';

export const root = fileURLToPath(new URL('../../', import.meta.url));
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export async function harness(name) {
  const out = join(root, 'test-output/e2e', name);
  rmSync(out, { recursive: true, force: true });
  mkdirSync(out, { recursive: true });
  if (!existsSync(join(root, 'www/pkg/options_playground_bg.wasm'))) {
    console.error('www/pkg is missing: run scripts/build-wasm.sh first');
    process.exit(2);
  }
  const server = await startServer(0);
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS });
  const results = [];
  let shots = 0;
  const h = {
    base,
    browser,
    out,
    check(cond, message) { if (!cond) throw new Error(message); },
    /** A page in a fresh context (its own storage) at `viewport`, ready to use. */
    async open(url = base, viewport = { width: 1440, height: 900 }) {
      const context = await browser.newContext({ viewport });
      const p = await context.newPage();
      p.errors = [];
      p.on('pageerror', (e) => p.errors.push(e.message));
      p.on('console', (m) => { if (m.type() === 'error') p.errors.push(m.text()); });
      await p.goto(url);
      await p.waitForSelector('html[data-ready=true]', { timeout: 20000 });
      return p;
    },
    async snap(p, label) {
      const file = `${String(++shots).padStart(2, '0')}-${label.replace(/\W+/g, '-')}.png`;
      await p.screenshot({ path: join(out, file) });
      return file;
    },
    async step(label, fn) {
      const t0 = Date.now();
      try {
        const detail = await fn();
        results.push({ name: label, status: 'PASS', ms: Date.now() - t0, detail: detail ?? '' });
        console.log(`PASS ${label}${detail ? ` — ${detail}` : ''} (${Date.now() - t0} ms)`);
      } catch (e) {
        results.push({ name: label, status: 'FAIL', ms: Date.now() - t0, detail: e.message });
        console.log(`FAIL ${label}: ${e.message}`);
        if (h.page) await h.page.screenshot({ path: join(out, `fail-${label.replace(/\W+/g, '-')}.png`) }).catch(() => {});
      }
    },
    page: null,
    async finish() {
      writeFileSync(join(out, 'report.json'), JSON.stringify(results, null, 1));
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
  return g.store.status('options') === 'current' && g.store.status('note:options') === 'current';
}, null, { timeout });

/** Clicks Train and waits for the run to finish (its results or its failure). */
export async function train(p, timeout = 60000) {
  await p.waitForFunction(() => !document.getElementById('train').disabled, null, { timeout: 20000 });
  await p.click('#train');
  await p.waitForFunction(() => document.getElementById('cancel').disabled && window.__playground.store.status('note:experiment') === 'current', null, { timeout });
  return p.evaluate(() => ({ note: document.getElementById('progress-text').textContent, sets: window.__playground.results?.sets.map((s) => s.name) ?? null }));
}
