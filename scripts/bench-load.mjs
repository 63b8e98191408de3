// What loading the page costs in bytes: serves the page with scripts/serve.mjs, opens it
// in headless Chromium (Debian's /usr/bin/chromium, a fresh profile), waits for
// `data-ready`, then for the service worker and the workers to settle, and counts the
// bytes the server sent on the first visit and on a reload; then opens the comparison
// card, which loads the second module (the discovery methods: sent once), reloads, and
// opens the card again offline (the service worker has the module). Also the gzip -9 and
// brotli sizes of the page's files, the first screen's and the second module. Prints a
// table; exits 1 when a target is missed (first visit ≤ 250 KB, reload ≤ 10 KB, the
// second module sent once and working offline after that). Byte counts, not timings: the
// same build gives the same numbers.
//   node scripts/bench-load.mjs [--root DIR] [--base /sub/path/] [--verbose]
// "On the wire" is every byte the server wrote (headers and bodies, for the page, its
// workers and its service worker); "page (CDP)" is the page's own requests as Chromium's
// Network domain reports them (encodedDataLength; requests the service worker answers
// count there as what reached the page, not the network).
import { chromium } from 'playwright-core';
import { mkdtempSync, readdirSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { brotliCompressSync, gzipSync, constants as zlib } from 'node:zlib';
import { startServer } from './serve.mjs';

export const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
// Issue 30: the first screen's module without the discovery methods, which a card loads
// when it needs them; a first visit ≤ 250 KB on the wire (served with brotli, as
// scripts/serve.mjs does for a browser that accepts it), a reload ≤ 10 KB. The first
// screen's files in gzip -9 (a host without brotli) are reported beside it.
export const TARGETS = { firstKB: 250, reloadKB: 10, gzipKB: 350 };
// The first visit's hard limit in the test (tests/e2e/subpath.mjs): the first visit
// as it is (254.2 KB, the README's table) and under 1 KB, above the target, which
// issue 29's intervals and initiation sets and issue 31's link codec in the first module
// (20.8 KB brotli) took it past; a change that adds more fails the test command.
export const BUDGETS = { firstKB: 255 };
/** The second module's file: not part of the first screen. */
export const MORE_WASM = 'pkg/options_playground_more_bg.wasm';
const defaultRoot = fileURLToPath(new URL('../www/', import.meta.url));

/** gzip -9 and brotli sizes of the page's files (.html, .js, .css, .wasm, .json in root and root/pkg). */
export function gzipSizes(root = defaultRoot) {
  const sizes = {};
  for (const dir of ['', 'pkg']) {
    let names = [];
    try { names = readdirSync(join(root, dir)); } catch { continue; }
    for (const f of names.sort()) {
      const file = join(root, dir, f);
      if (!/\.(js|html|css|wasm|json)$/.test(f) || !statSync(file).isFile()) continue;
      const buf = readFileSync(file);
      const br = brotliCompressSync(buf, { params: { [zlib.BROTLI_PARAM_QUALITY]: zlib.BROTLI_MAX_QUALITY, [zlib.BROTLI_PARAM_SIZE_HINT]: buf.length } }).length;
      sizes[dir ? `${dir}/${f}` : f] = { raw: buf.length, gzip: gzipSync(buf, { level: 9 }).length, br };
    }
  }
  return sizes;
}

/**
 * Loads the page twice (a first visit in a fresh profile, then a reload) and returns
 * {first, reload, scope, errors}; each visit is {wire: bytes the server wrote, cdp: the
 * page's encodedDataLength sum, requests: [{method, path, status, bytes, encoding}]}.
 */
export async function measureLoad({ root = defaultRoot, base = '/', executablePath = '/usr/bin/chromium', offline = false, more = false } = {}) {
  const log = [];
  const server = await startServer(0, { root, base, log: (r) => log.push(r) });
  // Bytes written on every connection: closed ones summed, open ones read live.
  let closed = 0;
  const open = new Set();
  server.on('connection', (s) => {
    open.add(s);
    s.on('close', () => { closed += s.bytesWritten; open.delete(s); });
  });
  const wire = () => closed + [...open].reduce((a, s) => a + s.bytesWritten, 0);
  const url = `http://127.0.0.1:${server.address().port}${base.replace(/^\/?/, '/').replace(/\/?$/, '/')}`;
  const profile = mkdtempSync(join(tmpdir(), 'bench-load-'));
  const context = await chromium.launchPersistentContext(profile, { executablePath, args: FLAGS, viewport: { width: 1280, height: 900 } });
  const errors = [];
  try {
    const page = context.pages()[0] ?? await context.newPage();
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    const cdp = await context.newCDPSession(page);
    await cdp.send('Network.enable');
    let cdpBytes = 0;
    cdp.on('Network.loadingFinished', (e) => { cdpBytes += e.encodedDataLength; });

    /** Waits until the server has been idle for `quietMs` (the workers and the service worker done). */
    const settle = async (quietMs = 1500, maxMs = 20000) => {
      const t0 = Date.now();
      let n = -1;
      let since = Date.now();
      while (Date.now() - t0 < maxMs) {
        if (log.length !== n) { n = log.length; since = Date.now(); }
        if (Date.now() - since >= quietMs) return;
        await new Promise((r) => setTimeout(r, 100));
      }
    };
    const visit = async (go) => {
      const w0 = wire();
      const c0 = cdpBytes;
      const k0 = log.length;
      await go();
      await page.waitForFunction(() => document.documentElement.dataset.ready === 'true', null, { timeout: 60000 });
      // The service worker's install (its precache) and the workers' module loads.
      await page.evaluate(() => navigator.serviceWorker?.ready.then(() => true)).catch(() => {});
      await settle();
      return { wire: wire() - w0, cdp: cdpBytes - c0, requests: log.slice(k0) };
    };
    const first = await visit(() => page.goto(url));
    const scope = await page.evaluate(() => navigator.serviceWorker?.controller?.scriptURL ?? null);
    const reload = await visit(() => page.reload());
    let offlineVisit = null;
    if (offline) {
      await context.setOffline(true);
      offlineVisit = await visit(() => page.reload());
      await context.setOffline(false);
    }
    // The comparison card: the second module, fetched when the card first measures, then
    // a reload and the card again with the network off (the service worker's copy).
    let moreVisits = null;
    if (more) {
      const measure = async () => {
        const w0 = wire();
        const k0 = log.length;
        await page.evaluate(() => { document.getElementById('card-compare').open = true; });
        await page.waitForFunction(() => window.__playground.status('compare') === 'current' && window.__playground.result('compare')?.done, null, { timeout: 120000 });
        await settle();
        return { wire: wire() - w0, requests: log.slice(k0), rows: await page.evaluate(() => Object.keys(window.__playground.result('compare').results).length) };
      };
      const card = await measure();
      const again = await visit(() => page.reload());
      await context.setOffline(true);
      const offlineReload = await visit(() => page.reload());
      const offlineCard = await measure();
      await context.setOffline(false);
      moreVisits = { card, again, offlineReload, offlineCard };
    }
    return { url, first, reload, offline: offlineVisit, more: moreVisits, swScript: scope, errors };
  } finally {
    await context.close();
    server.close();
    rmSync(profile, { recursive: true, force: true });
  }
}

const kb = (b) => (b / 1024).toFixed(1);

/** A visit's line of the table. */
function row(name, v, target) {
  const count = (s) => v.requests.filter((r) => r.status === s).length;
  const wasm = v.requests.filter((r) => r.path.endsWith('.wasm'));
  return `| ${name} | ${v.requests.length} | ${count(200)} | ${count(304)} | ${wasm.length} (${wasm.filter((r) => r.status === 200).length} with a body) | ${kb(v.wire)} KB | ${kb(v.cdp)} KB | ≤ ${target} KB | ${v.wire <= target * 1024 ? 'met' : 'MISSED'} |`;
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const opt = (name, fallback) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : fallback; };
  const root = resolve(opt('--root', defaultRoot));
  const base = opt('--base', '/');
  const sizes = gzipSizes(root);
  if (!sizes['pkg/options_playground_bg.wasm']) {
    console.error(`${root}/pkg has no wasm: run scripts/build-wasm.sh first`);
    process.exit(2);
  }
  const r = await measureLoad({ root, base, more: true });
  console.log(`page at ${r.url} (service worker ${r.swScript ?? 'not controlling'})\n`);
  console.log('| visit | requests | 200 | 304 | wasm requests | on the wire | page (CDP) | target | |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---:|---|');
  console.log(row('first visit', r.first, TARGETS.firstKB));
  console.log(row('reload', r.reload, TARGETS.reloadKB));
  const m = r.more;
  const moreSent = m.card.requests.filter((q) => q.path.endsWith(MORE_WASM) && q.status === 200).length;
  console.log(`| the comparison card opened (second module) | ${m.card.requests.length} | ${m.card.requests.filter((q) => q.status === 200).length} | ${m.card.requests.filter((q) => q.status === 304).length} | ${moreSent} sent | ${kb(m.card.wire)} KB | | once | ${moreSent === 1 ? 'met' : 'MISSED'} |`);
  console.log(`| reload after it | ${m.again.requests.length} | | | ${m.again.requests.filter((q) => q.path.endsWith(MORE_WASM)).length} | ${kb(m.again.wire)} KB | | ≤ ${TARGETS.reloadKB} KB | ${m.again.wire <= TARGETS.reloadKB * 1024 ? 'met' : 'MISSED'} |`);
  console.log(`| offline: reload, the card again | ${m.offlineReload.requests.length + m.offlineCard.requests.length} | | | | ${kb(m.offlineCard.wire)} KB | | ${m.card.rows} rows measured | ${m.offlineCard.rows === m.card.rows ? 'met' : 'MISSED'} |`);
  // The first screen's files: the page and the service worker's shell; the rest (the
  // second module, the cards loaded when used) a visit downloads only when it uses them.
  const sw = readFileSync(join(root, 'sw.js'), 'utf8');
  const shell = new Set((/\[((?:\s*['"]\.\/[^'"]*['"]\s*,?)+)\]/.exec(sw)?.[1] ?? '').match(/\.\/[^'"]*/g)?.map((x) => x.slice(2)) ?? []);
  const first = Object.entries(sizes).filter(([f]) => f === 'index.html' || f === 'sw.js' || shell.has(f));
  const later = Object.entries(sizes).filter(([f]) => f !== MORE_WASM && !first.some(([g]) => g === f));
  const sum = (list, k) => list.reduce((a, [, s]) => a + s[k], 0);
  const wasm = sizes['pkg/options_playground_bg.wasm'];
  const moreW = sizes[MORE_WASM];
  console.log('\n| page files | gzip -9 KB | brotli KB |');
  console.log('|---|---:|---:|');
  console.log(`| first module (wasm) | ${kb(wasm.gzip)} | ${kb(wasm.br)} |`);
  console.log(`| page code and the schema patch (${first.length - 1} files: ${first.filter(([f]) => !f.endsWith('.wasm')).map(([f]) => f).join(', ')}) | ${kb(sum(first, 'gzip') - wasm.gzip)} | ${kb(sum(first, 'br') - wasm.br)} |`);
  console.log(`| the first screen | ${kb(sum(first, 'gzip'))} | ${kb(sum(first, 'br'))} |`);
  if (moreW) console.log(`| second module (wasm, fetched when a card needs it) | ${kb(moreW.gzip)} | ${kb(moreW.br)} |`);
  if (later.length) console.log(`| the cards loaded when used (${later.map(([f]) => f).join(', ')}) | ${kb(sum(later, 'gzip'))} | ${kb(sum(later, 'br'))} |`);
  const total = sum(first, 'gzip');
  if (args.includes('--verbose')) {
    for (const [name, v] of [['first visit', r.first], ['reload', r.reload]]) {
      console.log(`\n${name}:`);
      for (const q of v.requests) console.log(`  ${q.status} ${q.method} ${q.path} ${q.bytes} B ${q.encoding}`);
    }
  }
  if (r.errors.length) console.log(`\npage errors: ${r.errors.join('; ')}`);
  const ok = r.first.wire <= TARGETS.firstKB * 1024 && r.reload.wire <= TARGETS.reloadKB * 1024 && total < TARGETS.gzipKB * 1024 && !r.errors.length
    && moreSent === 1 && m.again.wire <= TARGETS.reloadKB * 1024 && m.offlineCard.rows === m.card.rows;
  process.exit(ok ? 0 : 1);
}
