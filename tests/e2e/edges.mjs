// The rough edges a newcomer found (issue 30 §4), one check each, in the scenario they
// belong to: `roughEdges(h, group)` adds that group's steps to a scenario (first-use,
// truth, compare, resilience call it before they finish). Run alone, every group at once:
//   node tests/e2e/edges.mjs [--root DIR] [--only GROUP]   (DIR: another copy of www/)
import { harness, pipelineDone, train, chooseSets, cellCentre, native, firstDifference, openPage } from './harness.mjs';

/** The grid legend's text. */
const legendText = (p) => p.$eval('#grid-legend', (e) => e.textContent);

/** Opens the comparison card and waits for every row measured on the world on screen. */
async function measured(p) {
  await p.evaluate(() => { document.getElementById('card-compare').open = true; });
  await p.waitForFunction(() => window.__playground.status('compare') === 'current' && window.__playground.result('compare')?.done, null, { timeout: 60000 });
}

/** Types `value` into the field `id` as a person does (input, then change). */
const type = (p, id, value) => p.evaluate(([id, value]) => {
  const el = document.getElementById(id);
  el.value = value;
  el.dispatchEvent(new Event('input', { bubbles: true }));
  el.dispatchEvent(new Event('change', { bubbles: true }));
}, [id, value]);

/** Whether element `id` is shown: not hidden, with a box of its own inside the viewport. */
const shown = (p, id) => p.evaluate((id) => {
  const el = document.getElementById(id);
  if (!el || el.hidden) return false;
  const b = el.getBoundingClientRect();
  return b.width > 0 && b.height > 0 && b.right <= innerWidth + 0.5 && b.left >= -0.5;
}, id);

const GROUPS = {
  async compare(h) {
    const { step, check } = h;
    const p = await h.open();
    h.page = p;
    await pipelineDone(p);
    await step('§4.1 the comparison card says what each measure counts, with a log-scale figure and 12 px captions', async () => {
      await measured(p);
      const r = await p.evaluate(() => {
        const notes = document.getElementById('compare-notes');
        const px = (el) => parseFloat(getComputedStyle(el).fontSize);
        return {
          notes: notes?.textContent ?? '',
          caption: px(document.querySelector('#compare-table caption')),
          notesPx: notes ? px(notes) : 0,
          bars: [...document.querySelectorAll('#compare-body tr')].filter((tr) => tr.querySelector('.logbar')).length,
          rows: document.querySelectorAll('#compare-body input[name=method-train]').length,
        };
      });
      check(/stops in/.test(r.notes) && /entered on the way/.test(r.notes) && /predicts/.test(r.notes), `the card does not say what the measures count: "${r.notes.slice(0, 80)}"`);
      check(r.caption >= 12 && r.notesPx >= 12, `caption ${r.caption} px, notes ${r.notesPx} px (want ≥ 12)`);
      check(r.bars === r.rows && r.rows >= 8, `${r.bars} of ${r.rows} rows have a log-scale bar`);
      return `caption ${r.caption} px; ${r.bars} rows with a log-scale bar`;
    });
    await step("§4.2 an invalid methods' k blocks Train with its reason, and the card measures nothing with the old k", async () => {
      await type(p, 'param-method_k', '0');
      const r = await p.evaluate(() => ({ train: document.getElementById('train').disabled, why: document.getElementById('train-why').textContent, card: document.getElementById('compare-status').textContent }));
      check(r.train, 'Train is enabled with k = 0');
      check(/Methods' k/.test(r.why), `Train's reason: "${r.why}"`);
      check(/Not measured/.test(r.card), `the card says "${r.card}"`);
      await type(p, 'param-method_k', '4');
      await p.waitForFunction(() => !document.getElementById('train').disabled);
      return `"${r.why}"; the card: "${r.card}"`;
    });
    await step("§4.7 one heat at a time, and C's start rings over its subgoal squares", async () => {
      await measured(p);
      await p.check('#compare-body input[name=method-view][value=B]');
      await p.waitForFunction(() => window.__playground.frame().model.method?.id === 'B');
      const b = await legendText(p);
      check(!/value V from/.test(b), `B's heat and the values' are both in the legend: "${b}"`);
      check(/B: betweenness/.test(b), `B's scale is not in the legend: "${b}"`);
      await p.check('#compare-body input[name=method-view][value=C]');
      await p.waitForFunction(() => window.__playground.frame().model.method?.id === 'C');
      const ring = await p.evaluate(() => {
        const f = window.__playground.frame();
        const m = f.model.method;
        const cv = document.getElementById('grid');
        const ctx = cv.getContext('2d');
        const k = cv.width / cv.getBoundingClientRect().width;
        // An origin that is also a subgoal if there is one (the ring must show round the square).
        const both = m.origins.find(([r, c]) => m.subgoals.some(([a, b]) => a === r && b === c)) ?? m.origins[0];
        const [r, c] = both;
        const x = (f.ox + (c + 0.5) * f.s + 0.44 * f.s) * k;
        const y = (f.oy + (r + 0.5) * f.s) * k;
        return { cell: both, onSquare: both !== m.origins[0] || m.subgoals.some(([a, b]) => a === r && b === c), px: Array.from(ctx.getImageData(Math.round(x) - 1, Math.round(y), 1, 1).data) };
      });
      const [R, G, B] = ring.px;
      check(R > 200 && G > 100 && G < 190 && B < 80, `no orange ring at C's origin ${ring.cell} (pixel ${ring.px})`);
      const c = await legendText(p);
      check(/where C's options start/.test(c), `the legend does not explain the rings: "${c}"`);
      await p.check('#compare-body input[name=method-view][value=none]');
      return `ring at (${ring.cell}) ${ring.onSquare ? 'round a subgoal square' : ''}: pixel ${ring.px.slice(0, 3)}`;
    });
    await p.context().close();
  },

  async truth(h) {
    const { step, check } = h;
    const p = await h.open();
    h.page = p;
    await pipelineDone(p);
    await step('§4.4 a bad maze seed or size gets its reason and range beside the field, and no banner', async () => {
      await type(p, 'maze-seed', '-5');
      check(await shown(p, 'maze-seed-error'), 'no message beside Maze seed');
      const seed = await p.$eval('#maze-seed-error', (e) => e.textContent);
      check(/from 0 to/.test(seed), `Maze seed's message: "${seed}"`);
      check(!(await shown(p, 'message')), 'a banner opened at the top');
      await type(p, 'maze-seed', '5');
      check(!(await shown(p, 'maze-seed-error')), 'the message stays after the seed is fixed');
      const sizes = [];
      for (const v of ['0', '1', '200', '2.5', '']) {
        await type(p, 'size-w', v);
        check(await shown(p, 'size-error'), `Width ${JSON.stringify(v)}: no message shown`);
        const t = await p.$eval('#size-error', (e) => e.textContent);
        check(/from 2 to 128/.test(t), `Width ${JSON.stringify(v)}: "${t}"`);
        check(await p.$eval('#resize', (e) => e.disabled), `Width ${JSON.stringify(v)}: Resize enabled`);
        sizes.push(t);
      }
      await type(p, 'size-w', '13');
      check(!(await shown(p, 'size-error')), 'the size message stays after the width is fixed');
      return `"${seed}"; "${sizes[2]}"`;
    });
    await step('§4.6 the Preset menu shows the paper setup loaded', async () => {
      await p.selectOption('#preset', 'paper:wall:45');
      await p.waitForTimeout(200);
      const t = await p.$eval('#preset', (e) => e.selectedOptions[0]?.textContent ?? '');
      check(/45/.test(t), `the menu shows "${t}"`);
      return `"${t}"`;
    });
    await step('§4.9 the options card says what L chooses from (0 or 1 clusters); no set ticked says so', async () => {
      await p.click('#reset');
      await pipelineDone(p);
      const info = await p.$eval('#options-info', (e) => e.textContent);
      const clusters = Number(/DBSCAN: (\d+) cluster/.exec(info)?.[1]);
      check(!/the top \d+ clusters? give/.test(info) || clusters >= 4, `with ${clusters} clusters: "${info}"`);
      if (clusters === 0) check(/within eps/.test(info), `no reason why there is no cluster: "${info}"`);
      await chooseSets(p, []);
      await p.waitForTimeout(100);
      const why = await p.$eval('#train-why', (e) => e.textContent);
      check(why === 'Tick at least one option set.', `no set ticked: "${why}"`);
      await chooseSets(p, ['A', 'H', 'L', 'A+H', 'A+L']);
      return `"${info.slice(0, 160)}…"; "${why}"`;
    });
    await step('§4.8 the destination walled in: Train blocked with the reason, no moves or values in the legend', async () => {
      await p.click('#reset');
      await pipelineDone(p);
      const [r, c] = await p.evaluate(() => window.__playground.world().destination);
      await p.evaluate(([r, c]) => { for (const [a, b] of [[r - 1, c], [r + 1, c], [r, c - 1], [r, c + 1]]) window.__playground.paint('wall', a, b); }, [r, c]);
      await p.waitForTimeout(300);
      const s = await p.evaluate(() => ({ train: document.getElementById('train').disabled, why: document.getElementById('train-why').textContent, legend: document.getElementById('grid-legend').textContent }));
      check(s.train, 'Train is enabled');
      check(/walled in/.test(s.why), `Train's reason: "${s.why}"`);
      check(!/expert's optimal move/.test(s.legend) && !/value V from/.test(s.legend), `the legend: "${s.legend}"`);
      await p.click('#reset');
      return `"${s.why}"`;
    });
    await p.context().close();
  },

  async 'first-use'(h) {
    const { step, check } = h;
    await step('§4.3 keyboard focus on the grid shows a ring and the cursor cell at once', async () => {
      const p = await h.open();
      h.page = p;
      let n = 0;
      while (n++ < 40 && !(await p.evaluate(() => document.activeElement?.id === 'grid'))) await p.keyboard.press('Tab');
      check(n < 40, 'Tab never reached the grid');
      const r = await p.evaluate(() => ({ cursor: window.__playground.frame().model.cursor, ring: getComputedStyle(document.getElementById('canvas-wrap')).outlineStyle }));
      check(r.cursor, 'no cursor cell until an arrow is pressed');
      check(r.ring !== 'none', 'no focus ring round the grid');
      await h.snap(p, 'grid focused');
      await p.context().close();
      return `${n} Tabs; cursor (${r.cursor}); ring ${r.ring}`;
    });
    for (const [w, hh] of [[1280, 720], [1440, 900]]) {
      await step(`§4.5 at ${w}×${hh} the whole main loop is on the first screen after training; a banner does not move it`, async () => {
        const p = await h.open(undefined, { width: w, height: hh });
        h.page = p;
        await pipelineDone(p);
        const top = await p.$eval('#grid', (e) => e.getBoundingClientRect().top);
        await p.click('#share');
        await p.waitForFunction(() => !document.getElementById('message').hidden);
        const moved = await p.$eval('#grid', (e) => e.getBoundingClientRect().top) - top;
        check(Math.abs(moved) < 1, `the banner moved the grid by ${moved} px`);
        await p.click('#message-close');
        await train(p);
        const b = await p.evaluate(() => {
          const box = (id) => document.getElementById(id).getBoundingClientRect();
          const world = box('card-world');
          const pad = parseFloat(getComputedStyle(document.getElementById('card-world')).paddingRight);
          return { grid: box('grid').bottom, train: box('train').bottom, chart: box('chart').bottom, legend: box('legend').bottom, preset: box('preset').right, inner: world.right - pad, scrollX: document.documentElement.scrollWidth - innerWidth };
        });
        for (const k of ['grid', 'train', 'chart', 'legend']) check(b[k] <= hh, `${k} ends at ${b[k].toFixed(0)} px, below the fold (${hh})`);
        check(b.preset <= b.inner + 0.5, `the Preset menu overflows the World card by ${(b.preset - b.inner).toFixed(1)} px`);
        // Every choice of the Train card's paired menus reads in full, with the protocol's
        // longest label (Test goals drawn) shown.
        await p.selectOption('#param-protocol', 'held-out');
        await p.selectOption('#param-goals_from', 'drawn');
        const clipped = await p.evaluate(() => {
          const out = [];
          for (const s of document.querySelectorAll('.params.pairs select')) {
            if (!s.offsetParent) continue;
            const cs = getComputedStyle(s);
            // The text's room: the box less its padding and the menu's arrow (16 px).
            const room = s.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - 16;
            for (const o of s.options) {
              const span = Object.assign(document.createElement('span'), { textContent: o.text });
              Object.assign(span.style, { font: cs.font, position: 'absolute', whiteSpace: 'pre' });
              document.body.append(span);
              const need = span.getBoundingClientRect().width;
              span.remove();
              if (need > room) out.push(`${s.id} "${o.text}" needs ${need.toFixed(0)} px, has ${room.toFixed(0)}`);
            }
          }
          return out;
        });
        check(!clipped.length, `a menu cuts its choice short: ${clipped.join('; ')}`);
        await p.selectOption('#param-goals_from', 'picked');
        await p.selectOption('#param-protocol', 'same-task');
        await h.snap(p, `main loop ${w}x${hh}`);
        await p.context().close();
        return `chart ends at ${b.chart.toFixed(0)} px of ${hh}`;
      });
    }
    await step('§3 Live: a change retrains the curves in the background, newest change wins, the same numbers as the command line; a dragged label scrubs its value; the link keeps Live', async () => {
      const p = await h.open(undefined, { width: 1280, height: 720 });
      h.page = p;
      await pipelineDone(p);
      const marks = () => p.evaluate(() => performance.getEntriesByType('mark').filter((m) => m.name.startsWith('live:')).map((m) => ({ name: m.name, ...m.detail })));
      const doneFor = (key) => p.waitForFunction((key) => performance.getEntriesByType('mark').some((m) => m.name === 'live:done' && m.detail.key === key), key, { timeout: 60000 });
      await p.check('label.live input');
      await doneFor(await p.evaluate(() => window.__playground.key('experiment')));
      // Three quick changes of α: only the newest is trained to the end.
      const keys = [];
      for (const a of ['0.2', '0.25', '0.3']) {
        await p.evaluate((a) => { const e = document.getElementById('param-alpha'); e.value = a; e.dispatchEvent(new Event('input')); }, a);
        keys.push(await p.evaluate(() => window.__playground.key('experiment')));
        await p.waitForTimeout(30);
      }
      await doneFor(keys[2]);
      const m = await marks();
      check(!m.some((x) => x.name === 'live:done' && (x.key === keys[0] || x.key === keys[1])), 'an older change was trained to the end');
      const got = await p.evaluate(() => ({ req: window.__playground.result('experiment').request, res: window.__playground.result('experiment'), series: window.__playground.chartSeries(), legend: document.getElementById('legend').textContent, status: window.__playground.status('experiment') }));
      check(got.status === 'current', `the live result is ${got.status}`);
      check(got.req.repetitions === 32 && got.res.repetitions === 32, `${got.res.repetitions} runs (want Live's 32)`);
      check(/95 % t-CI/.test(got.legend), `the legend does not say which interval: "${got.legend}"`);
      const want = native('experiment', got.req);
      const d = firstDifference({ sets: want.sets, repetitions: want.repetitions }, { sets: got.res.sets, repetitions: got.res.repetitions });
      check(!d, `live result vs the command line: ${d}`);
      // Drag the Episodes label 60 px to the right: 10 steps more, and Live retrains.
      const box = await p.$eval('label[for="param-episodes"]', (e) => { const b = e.getBoundingClientRect(); return [b.x + 8, b.y + b.height / 2]; });
      await p.mouse.move(...box);
      await p.mouse.down();
      await p.mouse.move(box[0] + 30, box[1], { steps: 5 });
      await p.mouse.move(box[0] + 61, box[1], { steps: 5 });
      await p.mouse.up();
      const episodes = await p.$eval('#param-episodes', (e) => Number(e.value));
      check(episodes === 210, `after a 61 px drag Episodes is ${episodes} (want 210)`);
      await doneFor(await p.evaluate(() => window.__playground.key('experiment')));
      const link = await p.evaluate(() => window.__playground.link());
      check(/(^|&)lv=/.test(link), `the link does not record Live: ${link}`);
      const first = m.filter((x) => x.name === 'live:first' && x.key === keys[2])[0];
      const done = m.filter((x) => x.name === 'live:done' && x.key === keys[2])[0];
      // The link opens with Live on, waiting for a change (press Train to reproduce).
      const ctx = await h.browser.newContext({ viewport: { width: 1280, height: 720 } });
      const q = await openPage(ctx, `${h.base}#${link}`, { unfold: false });
      const on = await q.$eval('label.live input', (e) => e.checked);
      check(on, 'the link opens with Live off');
      await q.waitForTimeout(1500);
      check(!(await q.evaluate(() => performance.getEntriesByType('mark').some((x) => x.name.startsWith('live:')))), 'a link started a live run by itself');
      await ctx.close();
      await h.snap(p, 'live curves');
      await p.context().close();
      return `newest of 3 changes trained; first curves ${first ? `${first.runs} runs at ${first.ms.toFixed(0)} ms` : 'none'}, all 32 at ${done?.ms.toFixed(0)} ms; ${want.sets.length} sets equal to the command line's; scrubbed to ${episodes}`;
    });
    await step("§4.6 the article's unstated-choice link unfolds and highlights the field it changes", async () => {
      const p = await h.open();
      h.page = p;
      await p.$eval('#about', (e) => e.scrollIntoView());
      await p.click('a[data-try=strict]');
      await p.waitForFunction(() => document.getElementById('param-consistency').value === 'strict');
      // The page scrolls smoothly: on a loaded machine that takes longer than a frame or two.
      await p.waitForFunction(() => {
        const b = document.getElementById('param-consistency').getBoundingClientRect();
        return b.top >= 0 && b.bottom <= innerHeight;
      }, null, { timeout: 3000 }).catch(() => {});
      const r = await p.evaluate(() => {
        const el = document.getElementById('param-consistency');
        const b = el.getBoundingClientRect();
        return { open: !el.closest('details:not([open])'), marked: el.classList.contains('changed'), inView: b.top >= 0 && b.bottom <= innerHeight };
      });
      check(r.open, 'the field is in a folded section');
      check(r.marked, 'the field is not highlighted');
      check(r.inView, 'the field is not scrolled into view');
      await p.context().close();
      return 'consistency: strict, unfolded and highlighted';
    });
  },

  async resilience(h) {
    const { step, check } = h;
    await step('§4.10 phone: summary cells do not wrap, the chart has a text alternative, a hovered subgoal\'s arrows are in the legend', async () => {
      const ctx = await h.browser.newContext({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, hasTouch: true, isMobile: true });
      const p = await h.openPage(ctx, h.base, { unfold: false });
      h.page = p;
      await pipelineDone(p);
      await train(p);
      const wrapped = await p.evaluate(() => [...document.querySelectorAll('#summary td')].filter((td) => {
        const range = document.createRange();
        range.selectNodeContents(td);
        // Two pieces on different lines: one starts below where another ends (a chip and
        // its text on one line overlap vertically).
        const rects = [...range.getClientRects()].filter((r) => r.width > 0 && r.height > 0);
        return rects.some((a) => rects.some((b) => b.top >= a.bottom - 1));
      }).map((td) => td.textContent.trim()));
      check(!wrapped.length, `summary cells wrap: ${wrapped.join(' | ')}`);
      const alt = await p.evaluate(() => {
        const id = document.getElementById('chart').getAttribute('aria-describedby');
        return id ? document.getElementById(id)?.textContent ?? '' : '';
      });
      check(/A∪L from \d/.test(alt) && /last 20/.test(alt), `the chart's text alternative: "${alt}"`);
      // Hover the first learned subgoal: its option's arrows, and the legend says what they are.
      const cell = await p.evaluate(() => window.__playground.frame().model.chosen?.[0]?.cell);
      check(cell, 'no learned subgoal to hover');
      await p.$eval('#grid', (e) => e.scrollIntoView({ block: 'center' }));
      await p.mouse.move(...await cellCentre(p, ...cell));
      await p.waitForTimeout(200);
      const legend = await legendText(p);
      check(/hovered subgoal's option/.test(legend), `the legend while a subgoal is hovered: "${legend}"`);
      await h.snap(p, 'phone after training', { fullPage: true });
      await ctx.close();
      return `text alternative: "${alt.slice(0, 90)}…"`;
    });
  },
};

/** Adds the rough-edge checks of `group` (first-use, truth, compare, resilience) to the scenario `h`. */
export async function roughEdges(h, group) {
  await GROUPS[group](h);
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const at = process.argv.indexOf('--root');
  const h = await harness('edges', at > 0 ? { root: process.argv[at + 1] } : {});
  const only = process.argv.indexOf('--only');
  for (const g of Object.keys(GROUPS)) if (only < 0 || process.argv[only + 1] === g) await roughEdges(h, g);
  await h.finish();
}
