// The paper's whole experiment set (6 experiments × A, H, L, A∪H, A∪L × 200 runs ×
// 3000 episodes) run by the page in headless Chromium, split across Web Workers
// (navigator.hardwareConcurrency of them). Prints the wall time. Needs the web build
// (scripts/build-wasm.sh) and Debian's chromium.
//   node scripts/bench-browser.mjs [quick|full]
import { chromium } from 'playwright-core';
import { startServer } from './serve.mjs';

const scale = process.argv[2] ?? 'full';
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
const server = await startServer(0);
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS });
try {
  const page = await browser.newPage();
  page.on('dialog', (d) => d.accept());
  await page.goto(`http://127.0.0.1:${server.address().port}/`);
  await page.waitForFunction(() => !document.getElementById(`paper-${'quick'}`).disabled, null, { timeout: 60000 });
  const workers = await page.evaluate(() => navigator.hardwareConcurrency);
  const t0 = Date.now();
  await page.click(scale === 'full' ? '#paper-full' : '#paper-quick');
  await page.waitForFunction(() => /done in|Failed|Cancelled/.test(document.getElementById('paper-progress-text').textContent),
    null, { timeout: 30 * 60 * 1000, polling: 1000 });
  const msg = await page.textContent('#paper-progress-text');
  console.log(`paper set (${scale}) in headless Chromium, ${workers} workers: ${((Date.now() - t0) / 1000).toFixed(1)} s wall — ${msg}`);
} finally {
  await browser.close();
  server.close();
}
