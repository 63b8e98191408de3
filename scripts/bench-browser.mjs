// The paper's whole experiment set (6 experiments × A, H, L, A∪H, A∪L × 200 runs ×
// 3000 episodes) run by the page in headless Chromium, split across Web Workers
// (navigator.hardwareConcurrency of them). Prints the wall time, and for each
// experiment's figure when its first curves were drawn (the runs done so far) and when
// it was complete (the paper view draws it again as soon as that experiment is done). Needs the web build (scripts/build-wasm.sh) and Debian's chromium.
// Prints the machine's load average before and after (the cores may be shared).
// `held-out` instead: the Train card's held-out run on four rooms with 8 test goals
// drawn with the seed, 300 runs × 200 episodes of the page's default sets (issue 29's
// target: at most 30 s), from the Train click to its result.
//   node scripts/bench-browser.mjs [quick|full|held-out] [sets, comma-separated]
import { chromium } from 'playwright-core';
import { loadavg } from 'node:os';
import { startServer } from './serve.mjs';

const scale = process.argv[2] ?? 'full';
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
const load = () => loadavg().map((x) => x.toFixed(2)).join(' ');
const server = await startServer(0);
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS });
try {
  const page = await browser.newPage();
  page.on('dialog', (d) => d.accept());
  await page.goto(`http://127.0.0.1:${server.address().port}/`);
  await page.waitForFunction(() => document.documentElement.dataset.ready === 'true' && !document.getElementById('paper-quick').disabled, null, { timeout: 60000 });
  const workers = await page.evaluate(() => navigator.hardwareConcurrency);
  const before = load();
  if (scale === 'held-out') {
    await page.waitForFunction(() => window.__playground.status('options') === 'current', null, { timeout: 60000 });
    const sets = process.argv[3]?.split(',');
    await page.evaluate((sets) => {
      const set = (name, v) => { const el = document.getElementById(`param-${name}`); el.value = String(v); el.dispatchEvent(new Event('change')); };
      if (sets) {
        for (const cb of document.querySelectorAll('input[data-multi="sets"]')) cb.checked = sets.includes(cb.value);
        document.querySelector('input[data-multi="sets"]').dispatchEvent(new Event('change', { bubbles: true }));
      }
      set('protocol', 'held-out');
      set('goals_from', 'drawn');
      set('test_draw', 8);
      set('repetitions', 300);
      set('episodes', 200);
    }, sets);
    await page.waitForFunction(() => !document.getElementById('train').disabled, null, { timeout: 60000 });
    const t1 = Date.now();
    await page.click('#train');
    await page.waitForFunction(() => /done in|Failed|Cancelled/.test(document.getElementById('progress-text').textContent), null, { timeout: 3600000, polling: 250 });
    const r = await page.evaluate(() => { const res = window.__playground.result('experiment'); return { text: document.getElementById('progress-text').textContent, sets: res?.sets.map((x) => x.name), goals: res?.goals?.length, runs: res?.runs }; });
    console.log(`held-out run (four rooms, ${r.goals} test goals, ${r.runs} runs × 200 episodes, sets ${r.sets?.join(' ')}) in headless Chromium, ${workers} workers: ${((Date.now() - t1) / 1000).toFixed(1)} s wall — ${r.text}`);
    console.log(`load average (1, 5, 15 min) before: ${before}; after: ${load()}`);
    process.exitCode = /done in/.test(r.text) ? 0 : 1;
  }
  const t0 = Date.now();
  if (scale !== 'held-out') await page.click(scale === 'full' ? '#paper-full' : '#paper-quick');
  // When each chart first has curves (paperSeries: points per curve of each chart), and
  // when it says what its complete run measured.
  const drawn = [];
  const complete = [];
  for (; scale !== 'held-out';) {
    const s = await page.evaluate(() => ({
      series: window.__playground.paperSeries(),
      measured: [...document.querySelectorAll('.paper-item .measured')].map((e) => e.textContent),
      text: document.getElementById('paper-progress-text').textContent,
    }));
    s.series.forEach((c, k) => { if (drawn[k] === undefined && c.length && c.every((n) => n > 0)) drawn[k] = (Date.now() - t0) / 1000; });
    s.measured.forEach((m, k) => { if (complete[k] === undefined && m && !m.startsWith('Running')) complete[k] = (Date.now() - t0) / 1000; });
    if (/done in|Failed|Cancelled/.test(s.text)) break;
    await new Promise((r) => setTimeout(r, 250));
  }
  if (scale !== 'held-out') {
    const secs = (Date.now() - t0) / 1000;
    const msg = await page.textContent('#paper-progress-text');
    console.log(`paper set (${scale}) in headless Chromium, ${workers} workers: ${secs.toFixed(1)} s wall — ${msg}`);
    console.log(`figures, first curves at: ${drawn.map((t, k) => `${k + 1}: ${t?.toFixed(1) ?? '—'} s`).join(', ')}`);
    console.log(`figures complete at: ${complete.map((t, k) => `${k + 1}: ${t?.toFixed(1) ?? '—'} s`).join(', ')}`);
    console.log(`load average (1, 5, 15 min) before: ${before}; after: ${load()}`);
  }
} finally {
  await browser.close();
  server.close();
}
