// The waypoint expert on the page (issue 33): two waypoints picked on the four-rooms grid
// with the Waypoint tool, demonstrations that pass through them in order, L's planted
// measures in the options card and every demonstration method's in the comparison card,
// each the native command line's numbers for the request the page made; a wall painted
// over a waypoint, a waypoint cut off from the destination (the core's message beside the
// line, Train and the comparison blocked), and the link that carries them.
//   node tests/e2e/waypoints.mjs          (needs www/pkg and target/release/options-playground)
import { existsSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { harness, pipelineDone, native, firstDifference, nativeBin } from './harness.mjs';

const h = await harness('waypoints');
const { check, step } = h;

const TOOL = 'Add a waypoint';
/** Clicks cell (r, c) with the mouse, as a user does, with the tool whose title starts with `title`. */
async function clickCell(p, title, r, c) {
  await p.click(`label[title^="${title}"]`);
  const [x, y] = await p.evaluate(([r, c]) => {
    const b = document.getElementById('grid').getBoundingClientRect();
    const s = window.__playground.world();
    const size = Math.min(b.width / s.width, b.height / s.height);
    return [b.left + (b.width - size * s.width) / 2 + (c + 0.5) * size, b.top + (b.height - size * s.height) / 2 + (r + 0.5) * size];
  }, [r, c]);
  await p.mouse.click(x, y);
}
/** Waits for the page's checks to settle (a frame or two). */
const settle = (p) => p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
const compareDone = (p, timeout = 120000) => p.waitForFunction(() => window.__playground.result('compare')?.done, null, { timeout });
/** What the page says on the waypoints' line and about Train. */
const why = (p) => p.evaluate(() => ({
  line: document.getElementById('waypoints-text').textContent,
  error: document.getElementById('waypoints-error').hidden ? '' : document.getElementById('waypoints-error').textContent,
  train: document.getElementById('train-why').textContent,
  disabled: document.getElementById('train').disabled,
}));
const W1 = [10, 6];
const W2 = [6, 2];
const same = (a, b) => a[0] === b[0] && a[1] === b[1];

let page;
await step('two waypoints picked with the mouse: numbered on the grid, in the legend and the line', async () => {
  page = await h.open();
  h.page = page;
  await pipelineDone(page);
  check(!(await page.evaluate(() => window.__playground.request('demos').demos.waypoints)), 'the plain expert\'s request carries waypoints');
  await clickCell(page, TOOL, ...W1);
  await clickCell(page, TOOL, ...W2);
  await settle(page);
  const s = await page.evaluate(() => {
    const g = window.__playground;
    return { wp: g.world().waypoints, preset: g.world().params.preset, drawn: g.frame().model.waypoints, legend: document.getElementById('grid-legend').textContent, req: g.request('demos') };
  });
  check(JSON.stringify(s.wp) === JSON.stringify([W1, W2]), `picked ${JSON.stringify(s.wp)}`);
  check(s.preset === 'four-rooms-pond', `a waypoint changed the preset to ${s.preset}`);
  check(JSON.stringify(s.drawn) === JSON.stringify([W1, W2]), 'the grid does not draw the waypoints');
  check(/waypoint W1, W2/.test(s.legend), `the legend has no waypoint entry: ${s.legend}`);
  check(JSON.stringify(s.req.demos.waypoints) === JSON.stringify([W1, W2]), `the demos request: ${JSON.stringify(s.req.demos)}`);
  const w = await why(page);
  check(w.line === 'Waypoints: W1 (10,6), W2 (6,2).', w.line);
  // A click on a waypoint takes it away; a click on the destination is refused.
  await clickCell(page, TOOL, ...W1);
  await clickCell(page, TOOL, 1, 1);
  await settle(page);
  check(JSON.stringify(await page.evaluate(() => window.__playground.world().waypoints)) === JSON.stringify([W2]), 'a click on W1 did not take it away');
  await page.click('#undo');
  await settle(page);
  check(JSON.stringify(await page.evaluate(() => window.__playground.world().waypoints)) === JSON.stringify([W1, W2]), 'Undo did not bring W1 back first');
  return w.line;
});

await step('the demonstrations pass through W1 then W2; the card says so, with the command line\'s switches', async () => {
  await pipelineDone(page, 60000);
  const got = await page.evaluate(() => ({ d: window.__playground.result('demos'), req: window.__playground.request('demos'), note: document.getElementById('demos-info').textContent }));
  check(existsSync(nativeBin), `${nativeBin} is missing: build it with cargo build --release`);
  const want = native('demos', got.req);
  const diff = firstDifference(want, got.d);
  check(!diff, `the page's demonstrations differ from the command line's: ${diff}`);
  check(JSON.stringify(got.d.planted) === JSON.stringify([W1, W2]), `planted ${JSON.stringify(got.d.planted)}`);
  const dest = [1, 1];
  let full = 0;
  got.d.demonstrations.forEach((d, i) => {
    // Independently of `switches`: the first visit of W1, then of W2 after it.
    const a = d.cells.findIndex((x) => same(x, W1));
    const b = a < 0 ? -1 : d.cells.findIndex((x, k) => k > a && same(x, W2));
    const sw = got.d.switches[i];
    if (sw.length === 2) {
      full++;
      check(a >= 0 && b > a, `demonstration ${i} does not visit W1 then W2`);
      check(same(d.cells[sw[0]], W1) && same(d.cells[sw[1]], W2) && sw[0] < sw[1], `demonstration ${i}: switches ${sw} are not at W1, W2`);
    } else {
      check(same(d.cells[d.cells.length - 1], dest), `demonstration ${i} switched ${sw.length} times without reaching the destination`);
    }
  });
  const n = got.d.demonstrations.length;
  check(new RegExp(`passed W1 → W2 in order in ${full} of ${n}`).test(got.note), got.note);
  return `${full} of ${n} through both, in order; ${got.note.slice(got.note.indexOf('the expert'))}`;
});

/** L's planted measures as the options card prints them. */
const plantedLine = (p) => {
  const b = p.boundaries;
  return `boundary F1 ${b.f1.toFixed(2)} (precision ${b.precision.toFixed(2)}, recall ${b.recall.toFixed(2)}; ${b.matched} of ${b.planted} switches within ${p.boundary_tolerance} steps), ${p.recovered} of ${p.planted} waypoints recovered`;
};

let lPlanted;
await step('the options card: L\'s boundary F1 and recovery, the command line\'s for the page\'s request', async () => {
  const got = await page.evaluate(() => ({ o: window.__playground.result('options'), req: window.__playground.request('learn-options'), note: document.getElementById('options-info').textContent }));
  check(JSON.stringify(got.req.demos?.waypoints) === JSON.stringify([W1, W2]), `learn-options request: ${JSON.stringify(got.req.demos)}`);
  const want = native('learn-options', got.req);
  check(want.planted, 'the command line gives no planted measures');
  const diff = firstDifference(want.planted, got.o.planted);
  check(!diff, `the page's planted measures differ: ${diff}`);
  check(got.note.includes(plantedLine(want.planted)), `the card says "${got.note}", not "${plantedLine(want.planted)}"`);
  lPlanted = want.planted;
  await h.snap(page, 'options-planted');
  return plantedLine(want.planted);
});

await step('the comparison card: each demonstration method\'s F1 and recovery, equal to the command line\'s', async () => {
  await page.click('#card-compare > summary');
  await compareDone(page);
  const got = await page.evaluate(() => ({
    reqs: window.__playground.request('discover'), results: window.__playground.result('compare').results,
    head: [...document.querySelectorAll('#compare-table thead th')].filter((x) => getComputedStyle(x).display !== 'none').map((x) => x.textContent),
    rows: [...document.querySelectorAll('#compare-body tr')].map((tr) => [...tr.children].map((td) => td.textContent.trim())),
  }));
  check(got.head.slice(-2).join() === 'F1,Rec.', `columns ${got.head.join(',')}`);
  const out = [];
  let measured = 0;
  for (const [id, req] of got.reqs) {
    const want = native('discover', req);
    const diff = firstDifference(want, got.results[id]);
    check(!diff, `${id}: the page's result differs from the command line's: ${diff}`);
    const row = got.rows.find((r) => r[2] === id);
    const p = id === 'L' ? lPlanted : want.planted;
    if (!p) { check(row[7] === '' && row[8] === '', `${id} shows planted numbers it has not: ${row.join(' | ')}`); continue; }
    // L's row measures the options card's subgoals; its planted measures are learn-options'.
    check(id === 'L' || !!req.demos?.waypoints, `${id} was measured against waypoints its request does not carry`);
    check(row[7] === p.boundaries.f1.toFixed(2) && row[8] === `${p.recovered} / ${p.planted}`, `${id}: the table shows ${row[7]}, ${row[8]}; the command line ${p.boundaries.f1}, ${p.recovered} / ${p.planted}`);
    measured++;
    out.push(`${id} ${row[7]} ${row[8]}`);
  }
  for (const id of ['L', 'V', 'DD', 'BC', 'DDO', 'CP']) check(out.some((x) => x.startsWith(`${id} `)), `${id} has no planted measures`);
  await h.snap(page, 'compare-planted', { element: '#card-compare' });
  return `${measured} rows: ${out.join(', ')}`;
});

await step('a wall painted over a waypoint takes it away (nothing else goes); Undo brings it back', async () => {
  const before = await page.evaluate(() => ({ h: window.__playground.world().subgoals, hd: window.__playground.world().handDemos }));
  await clickCell(page, 'Paint walls', ...W2);
  await settle(page);
  const s = await page.evaluate(() => ({ w: window.__playground.world(), drawn: window.__playground.frame().model.waypoints, req: window.__playground.request('demos') }));
  check(JSON.stringify(s.w.waypoints) === JSON.stringify([W1]) && JSON.stringify(s.drawn) === JSON.stringify([W1]), `after the wall: ${JSON.stringify(s.w.waypoints)}`);
  check(JSON.stringify(s.req.demos.waypoints) === JSON.stringify([W1]), JSON.stringify(s.req.demos));
  // W2 is a hallway, an H subgoal too: the wall takes that one (a subgoal is open), no other.
  check(JSON.stringify(s.w.subgoals) === JSON.stringify(before.h.filter((x) => !same(x, W2))), `the wall left H ${JSON.stringify(s.w.subgoals)}`);
  check(JSON.stringify(s.w.handDemos) === JSON.stringify(before.hd), 'the wall took hand-drawn demonstrations away');
  check(/W1 \(10,6\)\./.test((await why(page)).line), (await why(page)).line);
  // The destination moved onto a waypoint takes it away too.
  await clickCell(page, 'Place the destination', ...W1);
  await settle(page);
  check(JSON.stringify(await page.evaluate(() => window.__playground.world().waypoints)) === '[]', 'the destination did not take W1 away');
  await page.click('#undo');
  await page.click('#undo');
  await settle(page);
  const back = await page.evaluate(() => window.__playground.world().waypoints);
  check(JSON.stringify(back) === JSON.stringify([W1, W2]), `Undo gave ${JSON.stringify(back)}`);
  return 'dropped by the wall and by the destination; back with Undo';
});

await step('a waypoint cut off from the destination: the core\'s message beside the line, Train and the comparison blocked', async () => {
  await clickCell(page, 'Paint walls', 10, 11);
  await clickCell(page, 'Paint walls', 11, 10);
  await clickCell(page, TOOL, 11, 11);
  await page.waitForFunction(() => !document.getElementById('waypoints-error').hidden, null, { timeout: 20000 });
  await settle(page);
  const w = await why(page);
  const req = await page.evaluate(() => window.__playground.request('demos'));
  let core = '';
  try { execFileSync(nativeBin, ['demos', '-'], { input: JSON.stringify(req), stdio: ['pipe', 'pipe', 'pipe'] }); } catch (e) { core = String(e.stderr ?? e.message); }
  check(/demos\.waypoints\[2\] = \[11, 11\] cannot reach the destination/.test(core), `the command line says "${core.trim()}"`);
  check(w.error === 'Waypoint W3 (11,11) cannot reach the destination', `beside the line: "${w.error}"`);
  check(w.disabled && /^Waypoint W3 \(11,11\) cannot reach the destination/.test(w.train), `Train: ${w.disabled} "${w.train}"`);
  const status = await page.textContent('#compare-status');
  check(/^Not measured: Waypoint W3/.test(status), `the comparison card: "${status}"`);
  await h.snap(page, 'bad-waypoint');
  await page.click('#clear-waypoints');
  await settle(page);
  await pipelineDone(page, 60000);
  await settle(page);
  const cleared = await why(page);
  check(cleared.line === 'Waypoints: none (the plain expert).' && !cleared.error && !cleared.disabled, `after Clear: ${JSON.stringify(cleared)}`);
  for (let i = 0; i < 4; i++) await page.click('#undo');
  await settle(page);
  const back = await page.evaluate(() => window.__playground.world().waypoints);
  check(JSON.stringify(back) === JSON.stringify([W1, W2]), `Undo gave ${JSON.stringify(back)}`);
  await pipelineDone(page, 60000);
  return w.error;
});

await step('the link carries the waypoints; a fresh page opens to the same requests', async () => {
  const stages = ['demos', 'learn-options', 'experiment-slice', 'discover'];
  const { link, reqs } = await page.evaluate((stages) => ({ link: window.__playground.link(), reqs: stages.map((s) => window.__playground.request(s)) }), stages);
  check(/&wp=10\.6_6\.2(&|$)/.test(link), link);
  const p2 = await h.open(`${h.base}#${link}`);
  await pipelineDone(p2, 60000);
  const again = await p2.evaluate((stages) => ({ wp: window.__playground.world().waypoints, reqs: stages.map((s) => window.__playground.request(s)), line: document.getElementById('waypoints-text').textContent }), stages);
  check(JSON.stringify(again.wp) === JSON.stringify([W1, W2]), `the opened link has ${JSON.stringify(again.wp)}`);
  stages.forEach((s, i) => check(JSON.stringify(again.reqs[i]) === JSON.stringify(reqs[i]), `the opened link makes another ${s} request`));
  check(again.reqs[2].demos.waypoints && again.reqs[3].some(([, r]) => r.demos?.waypoints), 'the experiment or discover requests carry no waypoints');
  // A link made before waypoints opens as it did: the plain expert.
  const old = await h.open(`${h.base}#v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&h=3.6_6.2_7.9_10.6`);
  const o = await old.evaluate(() => ({ d: window.__playground.request('demos'), wp: window.__playground.world().waypoints }));
  check(o.d.demos.waypoints === undefined && JSON.stringify(o.wp) === '[]', JSON.stringify(o));
  // A bad waypoint in a link is refused with the codec's message.
  const bad = await h.open(`${h.base}#v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&wp=0.0`);
  const said = await bad.textContent('#message');
  check(/waypoint \(0,0\) is on a wall/.test(said), `the page said "${said}"`);
  // One at the destination opens (a link may carry it), and the core's message says why it cannot be.
  const atDest = await h.open(`${h.base}#v1&g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&wp=1.1`);
  await atDest.waitForFunction(() => !document.getElementById('waypoints-error').hidden, null, { timeout: 30000 });
  const d = await why(atDest);
  check(/^Waypoint W1 \(1,1\) is the destination/.test(d.error) && d.disabled, `at the destination: ${JSON.stringify(d)}`);
  await p2.close();
  await old.close();
  await bad.close();
  await atDest.close();
  return link.slice(link.indexOf('&wp'));
});

await step('a newcomer\'s screens at 1440×900 and 1280×720', async () => {
  const link = await page.evaluate(() => window.__playground.link());
  for (const viewport of [{ width: 1440, height: 900 }, { width: 1280, height: 720 }]) {
    const ctx = await h.browser.newContext({ viewport });
    const p = await h.openPage(ctx, `${h.base}#${link}`, { unfold: false });
    await pipelineDone(p, 60000);
    await h.snap(p, `waypoints-${viewport.width}`);
    await p.evaluate(() => document.getElementById('card-demos').scrollIntoView());
    await h.snap(p, `demos-card-${viewport.width}`);
    check(!p.errors.length, p.errors.join('; '));
    await ctx.close();
  }
  check(!page.errors.length, page.errors.join('; '));
});

await h.finish();
