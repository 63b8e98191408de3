// Painting a 128×128 world (issue 30 §1): the page's long main-thread tasks
// (PerformanceObserver `longtask`, Chromium's 50 ms threshold) during a wall stroke of 200
// pointer moves 20 ms apart across the grid, and in the 3 s after a Resize to 128×128,
// in headless Chromium (www/, 1280×720). Prints how many long tasks there were, the
// longest, and their sum; the target is none. With them, what each pointer move costs:
// the page's pointermove handling (from the event's first listener to its last) and its
// animation frames (the grid's frame and the cards), median and longest, and the main
// thread's busy time over the stroke (CDP Performance.getMetrics TaskDuration) per move;
// and from a trace of the main thread (category `toplevel`), its tasks' CPU time: the
// longest, and how many took over 50 ms of CPU. Prints the machine's load average (the
// cores may be shared: a task's wall time then includes the time its thread waited for a
// core, which its CPU time does not).
//   node scripts/bench-paint.mjs [--repeat N]
import { chromium } from 'playwright-core';
import { loadavg } from 'node:os';
import { startServer } from './serve.mjs';

const args = process.argv.slice(2);
const repeat = Number(args[args.indexOf('--repeat') + 1] || 3);
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
// The long tasks; the pointermove handling (a capturing listener on window runs first, a
// bubbling one last); the animation frames' callbacks (requestAnimationFrame wrapped).
const PROBES = `window.__longtasks = [];
  new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longtasks.push({ d: e.duration, t: e.startTime }); })
    .observe({ type: 'longtask', buffered: true });
  window.__moves = []; window.__frames = [];
  let moveT0 = 0;
  addEventListener('pointermove', () => { moveT0 = performance.now(); }, true);
  addEventListener('pointermove', () => { window.__moves.push({ t: moveT0, d: performance.now() - moveT0 }); });
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => raf((ts) => { const t = performance.now(); try { cb(ts); } finally { window.__frames.push({ t, d: performance.now() - t }); } });`;
const load = () => loadavg().map((x) => x.toFixed(2)).join(' ');
const server = await startServer(0);
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: FLAGS });
const summary = (ts) => `${ts.length} long task${ts.length === 1 ? '' : 's'}${ts.length ? `, longest ${Math.max(...ts).toFixed(0)} ms, ${ts.reduce((a, b) => a + b, 0).toFixed(0)} ms in all` : ''}`;
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length ? s[(s.length - 1) >> 1] : NaN; };
const spread = (xs) => `median ${median(xs).toFixed(1)} ms, longest ${Math.max(0, ...xs).toFixed(1)} ms`;
try {
  const before = load();
  const rows = [];
  for (let k = 0; k < repeat; k++) {
    const page = await (await browser.newContext({ viewport: { width: 1280, height: 720 } })).newPage();
    await page.addInitScript(PROBES);
    await page.goto(`http://127.0.0.1:${server.address().port}/`);
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true' && window.__playground.status('options') === 'current', null, { timeout: 60000 });
    await page.waitForTimeout(1000);
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Performance.enable');
    const busy = async () => (await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value * 1000;
    // The main thread's top-level tasks in a trace, as their thread CPU times (ms).
    const events = [];
    cdp.on('Tracing.dataCollected', (d) => events.push(...d.value));
    const trace = () => { events.length = 0; return cdp.send('Tracing.start', { categories: 'toplevel', transferMode: 'ReportEvents' }); };
    const traced = async () => {
      const done = new Promise((r) => cdp.once('Tracing.tracingComplete', r));
      await cdp.send('Tracing.end');
      await done;
      const main = events.find((e) => e.name === 'thread_name' && e.args.name === 'CrRendererMain');
      const tasks = events.filter((e) => e.ph === 'X' && e.pid === main.pid && e.tid === main.tid && /RunTask$/.test(e.name)).sort((a, b) => a.ts - b.ts);
      const cpu = [];
      let end = 0;
      for (const e of tasks) if (e.ts >= end) { cpu.push((e.tdur ?? 0) / 1000); end = e.ts + e.dur; }
      return cpu;
    };
    const since = () => page.evaluate(() => performance.now());
    const within = (list, t0, t1) => page.evaluate(([name, a, b]) => window[name].filter((x) => x.t >= a && x.t < b).map((x) => x.d), [list, t0, t1]);
    // Resize to 128×128 and watch the next 3 s.
    await page.fill('#size-w', '128');
    await page.fill('#size-h', '128');
    await trace();
    const r0 = await since();
    await page.click('#resize');
    await page.waitForTimeout(3000);
    const resize = await within('__longtasks', r0, await since());
    const resizeCpu = await traced();
    await page.waitForFunction(() => window.__playground.status('plan') === 'current', null, { timeout: 60000 });
    await page.waitForTimeout(500);
    // The stroke: a zig-zag over the grid, 200 moves 20 ms apart (each move waits for the
    // page to take it, so a slow page makes a longer stroke).
    await page.click('label[title^="Paint walls"]');
    const b = await page.$eval('#grid', (e) => { const r = e.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });
    await trace();
    const s0 = await since();
    const busy0 = await busy();
    await page.mouse.move(b.x + b.w * 0.1, b.y + b.h * 0.1);
    await page.mouse.down();
    for (let i = 0; i < 200; i++) {
      const f = i / 199;
      await page.mouse.move(b.x + b.w * (0.1 + 0.8 * f), b.y + b.h * (0.1 + 0.8 * Math.abs(Math.sin(f * Math.PI * 3))));
      await page.waitForTimeout(20);
    }
    await page.mouse.up();
    const s1 = await since();
    const busyStroke = (await busy()) - busy0;
    const strokeCpu = await traced();
    await page.waitForTimeout(1000);
    const stroke = await within('__longtasks', s0, s1);
    const after = await within('__longtasks', s1, await since());
    rows.push({ resize, stroke, after, ms: s1 - s0, moves: await within('__moves', s0, s1), frames: await within('__frames', s0, s1), busy: busyStroke, resizeCpu, strokeCpu });
    await page.context().close();
  }
  console.log('128×128 world, headless Chromium 1280×720, long main-thread tasks (> 50 ms):');
  rows.forEach((r, k) => console.log(`  run ${k + 1}: 3 s after Resize: ${summary(r.resize)}; during a ${(r.ms / 1000).toFixed(1)} s stroke: ${summary(r.stroke)}; 1 s after it: ${summary(r.after)}`));
  console.log('what the stroke costs the main thread (wall time):');
  rows.forEach((r, k) => console.log(`  run ${k + 1}: pointermove handling ${spread(r.moves)} (${r.moves.length} events); animation frames ${spread(r.frames)} (${r.frames.length}); busy ${(r.busy / 1000).toFixed(1)} s of ${(r.ms / 1000).toFixed(1)} s, ${(r.busy / 200).toFixed(1)} ms a move`));
  const cpu = (xs) => `longest ${Math.max(0, ...xs).toFixed(1)} ms, ${xs.filter((x) => x > 50).length} over 50 ms`;
  console.log('the main thread\'s tasks in CPU time (a trace):');
  rows.forEach((r, k) => console.log(`  run ${k + 1}: 3 s after Resize: ${cpu(r.resizeCpu)}; during the stroke: ${cpu(r.strokeCpu)}`));
  console.log(`load average (1, 5, 15 min) before: ${before}; after: ${load()}`);
} finally {
  await browser.close();
  server.close();
}
