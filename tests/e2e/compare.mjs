// The comparison card (issue 20): the other option-discovery methods measured on the
// world on screen, in the browser's wasm, equal to the native command line byte for
// byte; drawn on the grid only while they belong to the world; their sets trained onto
// one chart; a bad parameter refused; a link that reopens the same view.
//   node tests/e2e/compare.mjs          (needs www/pkg and target/release)
import { harness, pipelineDone, train, native, firstDifference, setParam, waitText } from './harness.mjs';
import { roughEdges } from './edges.mjs';

const h = await harness('compare');
const { check } = h;

const compareDone = (p, timeout = 60000) => p.waitForFunction(() => {
  const c = window.__playground.result('compare');
  return c && c.done;
}, null, { timeout });
const rows = (p) => p.$$eval('#compare-body tr', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent.trim())));

const p = await h.open();
h.page = p;
await pipelineDone(p);

await h.step('opening the card measures every method on the world on screen', async () => {
  await p.click('#card-compare > summary');
  await compareDone(p);
  const r = await rows(p);
  // Columns: show, train, set, options, decisions with A, alone, cover time.
  const ids = r.map((x) => x[2]);
  check(ids.join(',') === 'A,H,L,V,DD,B,E,C,EX,BC,DDO,CP,BPE,none', `rows ${ids.join(',')}`);
  for (const x of r.slice(0, 10)) check(/\d/.test(x[4]) && /\d/.test(x[6]), `row ${x[2]} has no numbers: ${x.join(' | ')}`);
  check(r[0][3] === '0' && r[6][3] === '8', `options: A ${r[0][3]}, E ${r[6][3]} (k = 4 eigenvectors, two signs)`);
  // The card says what the full runs show, as the README does: same task against held-out goals.
  const findings = await p.textContent('#compare-findings');
  check(/same task/.test(findings) && /held-out/.test(findings) && /A∪C beats A in all six/.test(findings), `findings: ${findings}`);
  await h.snap(p, 'compare-card', { element: '#card-compare' });
  return r.slice(0, 9).map((x) => `${x[2]} ${x[4]}`).join(', ');
});

await h.step('every row equals the native command line, byte for byte', async () => {
  const reqs = await p.evaluate(() => window.__playground.request('discover'));
  const page = await p.evaluate(() => window.__playground.result('compare').results);
  check(reqs.length === 12, `${reqs.length} requests`);
  for (const [id, req] of reqs) {
    const want = native('discover', req);
    const diff = firstDifference(want, page[id]);
    check(!diff, `${id}: ${diff}`);
    check(JSON.stringify(want) === JSON.stringify(page[id]), `${id}: same values, other bytes`);
  }
  return `${reqs.length} methods`;
});

await h.step('a method on the grid: eigenoptions as a signed heat, one option\'s policy and termination', async () => {
  await p.check('input[name=method-view][value=E]');
  await p.selectOption('#compare-option', '0');
  const m = await p.evaluate(() => { const x = window.__playground.frame().model.method; return x && { id: x.id, signed: x.signed, heat: Array.from(x.heat).filter(Number.isFinite).length, arrows: Array.from(x.option.policy).filter((a) => a < 4).length, ends: Array.from(x.option.termination).filter(Boolean).length }; });
  check(m && m.id === 'E' && m.signed && m.heat > 50 && m.arrows > 0 && m.ends > 0, JSON.stringify(m));
  const legend = await p.textContent('#grid-legend');
  check(/eigenvector 1/.test(legend) && /terminates/.test(legend), `legend: ${legend}`);
  check(/mv=E/.test(await p.evaluate(() => window.__playground.link())), 'the link keeps the method shown');
  await h.snap(p, 'eigenoption-on-grid', { element: '#canvas-wrap' });
  await p.check('input[name=method-view][value=B]');
  const b = await p.evaluate(() => { const x = window.__playground.frame().model.method; return x && { signed: x.signed, subgoals: x.subgoals.length }; });
  check(b && !b.signed && b.subgoals >= 1 && b.subgoals <= 4, `B: ${JSON.stringify(b)}`);
  await h.snap(p, 'betweenness-on-grid', { element: '#canvas-wrap' });
  return `E: ${m.heat} cells, ${m.arrows} arrows, ${m.ends} ends`;
});

await h.step('an edit takes the method off the grid at once, and the card measures the new world', async () => {
  const before = await p.evaluate(() => window.__playground.key('compare'));
  await p.evaluate(() => window.__playground.paint('wall', 2, 2));
  const now = await p.evaluate(() => ({ method: window.__playground.frame().model.method, status: window.__playground.status('compare') }));
  check(now.status !== 'current' && now.method === null, `right after the edit: ${now.status}, method ${now.method ? 'drawn' : 'none'}`);
  await compareDone(p);
  const after = await p.evaluate(() => ({ key: window.__playground.key('compare'), method: !!window.__playground.frame().model.method }));
  check(after.key !== before && after.method, 'measured again and drawn');
});

await h.step('a bad k is refused with the allowed range; a k too big for E and C says so in their rows', async () => {
  await setParam(p, 'method_k', 99);
  await waitText(p, 'card-compare', /from 1 to 60/);
  await setParam(p, 'method_k', 40);
  await compareDone(p);
  const r = await rows(p);
  await setParam(p, 'method_k', 4);
  const e = r.find((x) => x[2] === 'E');
  check(e && /30/.test(e[3]), `E's row: ${e?.join(' | ')}`);
  check(/\d/.test(r.find((x) => x[2] === 'B')?.[4]), 'B still measured');
  await compareDone(p);
});

await h.step('Train A∪ the ticked puts every ticked method\'s curve on one chart', async () => {
  await p.evaluate(() => { document.getElementById('param-repetitions').value = '2'; document.getElementById('param-repetitions').dispatchEvent(new Event('change')); document.getElementById('param-episodes').value = '40'; document.getElementById('param-episodes').dispatchEvent(new Event('change')); });
  await p.uncheck('input[name=method-train][value=DD]');
  await p.click('#compare-train');
  await p.waitForFunction(() => document.getElementById('cancel').disabled && window.__playground.status('note:experiment') === 'current', null, { timeout: 120000 });
  const sets = await p.evaluate(() => window.__playground.result('experiment')?.sets.map((s) => s.name));
  const want = ['A', 'A+H', 'A+L', 'A+V', 'A+B', 'A+E', 'A+C', 'A+EX', 'A+BC', 'A+DDO', 'A+CP', 'A+BPE'];
  check(sets && sets.join() === want.join(), `trained ${sets}`);
  const series = await p.evaluate(() => window.__playground.chartSeries());
  check(series.length === want.length && series.every((x) => x.finite && x.points > 0), JSON.stringify(series));
  await h.snap(p, 'method-curves', { element: '#card-results' });
  return sets.join(' ');
});

await h.step('the link reopens the card with the same method on the grid and the same numbers', async () => {
  const link = `${h.base}#${await p.evaluate(() => window.__playground.link())}`;
  const want = await p.evaluate(() => window.__playground.result('compare').results);
  const q = await h.open(link, { width: 1280, height: 720 });
  await pipelineDone(q);
  await compareDone(q);
  const got = await q.evaluate(() => ({ open: document.getElementById('card-compare').open, results: window.__playground.result('compare').results, method: window.__playground.frame().model.method?.id }));
  check(got.open && got.method === 'B', `card open ${got.open}, method ${got.method}`);
  check(JSON.stringify(got.results) === JSON.stringify(want), 'other numbers');
  await h.snap(q, 'link-1280', { fullPage: false });
  check(!q.errors.length && !p.errors.length, `page errors: ${[...p.errors, ...q.errors].join('; ')}`);
});

await h.step("the paper view with the other methods' sets: fifteen curves a figure, the paper's 25 claims judged", async () => {
  await p.evaluate(() => { const el = document.getElementById('param-paper_methods'); el.checked = true; el.dispatchEvent(new Event('change')); });
  await p.click('#paper-quick');
  await waitText(p, 'paper-progress-text', /done in|Failed|Cancelled/, 300000);
  const msg = await p.textContent('#paper-progress-text');
  check(/120 \/ 120 runs · done in/.test(msg), `paper run: ${msg}`);
  const series = await p.evaluate(() => window.__playground.paperSeries());
  check(series.length === 6 && series.every((c) => c.length === 15), `paper charts: ${JSON.stringify(series)}`);
  const sets = await p.evaluate(() => window.__playground.paperRun().results[0].sets.map((x) => x.name));
  check(sets.join() === 'A,H,L,A+H,A+L,A+V,A+DD,A+B,A+E,A+C,A+EX,A+BC,A+DDO,A+CP,A+BPE', `sets ${sets}`);
  await p.waitForFunction(() => { const v = [...document.querySelectorAll('#paper-grid .verdicts .verdict')]; return v.length === 25 && v.every((e) => e.textContent !== 'not run'); }, null, { timeout: 10000 });
  check(/pm=1|pm=true/.test(await p.evaluate(() => window.__playground.link())), 'the switch is in the link');
  await h.snap(p, 'paper-with-methods', { element: '#paper' });
  return msg;
});

await h.step('at 64² every method is measured in the page (metrics: ms per method in the worker)', async () => {
  const q = await h.open(`${h.base}`, { width: 1440, height: 900 });
  h.page = q;
  await q.selectOption('#preset', 'four-rooms-wall');
  await q.fill('#size-w', '64');
  await q.fill('#size-h', '64');
  await q.click('#resize');
  await pipelineDone(q, 120000);
  await q.click('#card-compare > summary');
  await compareDone(q, 300000);
  const c = await q.evaluate(() => window.__playground.result('compare'));
  const bad = Object.entries(c.results).filter(([, r]) => r.error);
  check(!bad.length, `errors: ${bad.map(([id, r]) => `${id}: ${r.error}`).join('; ')}`);
  for (const [id, ms] of Object.entries(c.times)) h.metrics[`discover-64-${id}-ms`] = Math.round(ms);
  await h.snap(q, 'compare-64', { element: '#card-compare' });
  return Object.entries(c.times).map(([id, ms]) => `${id} ${ms.toFixed(0)} ms`).join(', ');
});

await roughEdges(h, 'compare');
await h.finish();
