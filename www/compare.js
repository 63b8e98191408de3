// The comparison card (issue 20): the options of other discovery methods beside H and
// L, drawn on the grid and measured without learning (the core's `discover` stage with
// `quality`), and their sets sent to the learning curves.
//
// The pure part (node:test runs it): `overlayOf` turns one method's result into what
// the grid draws, `metricRows` turns the results into the table's rows. The card itself
// (`mountCompare`) runs the requests in a worker of its own, latest world wins, and
// files the results in the store under the key of exactly the inputs they came from,
// so nothing measured on another world is ever drawn or listed as this one's.

// It imports nothing of the page: the page loads it only when the card is opened, and
// it brings no code of its own that the first screen would also load.

/** A number of decisions, as the table prints it ("≈" for an estimate). */
export function fmtEstimate(e) {
  if (!e || !Number.isFinite(e.value)) return '—';
  const v = e.value >= 1e5 ? e.value.toExponential(1).replace('e+', 'e') : e.value >= 100 ? e.value.toFixed(0) : e.value.toFixed(1);
  return `${e.exact ? '' : '≈'}${v}${e.capped ? '+' : ''}`;
}

/**
 * A number on a log scale, as a bar (the robust figure beside the mean: the means span
 * 10¹–10⁷, and one large mean is not read as the others being zero): its width is
 * log10(value) over log10(`max`), the column's largest, 0.15 em at least.
 */
export function logBar(e, max) {
  if (!e || !Number.isFinite(e.value) || !(max > 1)) return '';
  const f = Math.max(0, Math.log10(Math.max(1, e.value)) / Math.log10(max));
  return `<span class="logbar" style="width:${(0.15 + 1.2 * f).toFixed(2)}em" title="log scale: 10^${Math.log10(Math.max(1, e.value)).toFixed(1)}"></span>`;
}

/** What an estimate is, in words (the cell's tooltip). */
export function estimateText(e, what) {
  if (!e) return '';
  if (e.exact) return `${what}: exact (linear solves)`;
  return `${what}: estimated from ${e.samples} simulated walk${e.samples === 1 ? '' : 's'} (± ${e.stderr.toPrecision(2)} standard error)`
    + `${e.capped ? `; ${e.capped} cut at the cap, so the value is a lower bound` : ''}`;
}

/**
 * The variant a `discover` result says it ran (its `variant`: the reading's `name`
 * and the resolved fields), as text: "authors (laplacian combinatorial, k_counts
 * options, …)"; '' for a method without variants.
 */
export function variantText(variant) {
  if (!variant || typeof variant !== 'object') return '';
  const { name, ...fields } = variant;
  const list = Object.entries(fields).map(([k, v]) => `${k} ${v}`).join(', ');
  return name ? (list ? `${name} (${list})` : name) : list;
}

/**
 * The table's rows from the results by id ({id: result or {error}}): A first (the
 * primitives alone, from any result), then each method that ran, in the order of
 * `methods` (the page table's comparison rows, [{id, label}]).
 * Each row: {id, label, variant (variantText), options, withA, alone, cover,
 * unreachable, error, planted}. `planted`: on the waypoint expert's demonstrations, the
 * method's match to the planted structure (its result's `planted`, or `own[id]` for a
 * row measured elsewhere: L's from learn-options).
 */
export function metricRows(results, methods, own = {}) {
  const rows = [];
  const any = methods.map((m) => results[m.id]).find((r) => r?.quality);
  if (any) {
    const q = any.quality.primitives_only;
    rows.push({ id: 'A', label: 'A: the four primitive moves only', options: 0, withA: q.decisions, alone: null, cover: q.cover_time, unreachable: 0 });
  }
  for (const m of methods) {
    const r = results[m.id];
    if (!r) continue;
    if (r.error) { rows.push({ id: m.id, label: m.label, error: r.error }); continue; }
    const q = r.quality;
    rows.push({
      id: m.id, label: m.label, variant: variantText(r.variant), options: r.options.length,
      withA: q.with_primitives.decisions, alone: q.alone.decisions, cover: q.with_primitives.cover_time,
      unreachable: q.alone.unreachable_pairs, planted: r.planted ?? own[m.id] ?? null,
    });
  }
  return rows;
}

/**
 * What the grid draws for one method's result in a `width`×`height` world:
 * {heat: Float64Array per cell (NaN: none), signed, heatLabel, subgoals: [[r, c]],
 * option: {initiation, termination: Uint8Array per cell, policy: Uint8Array per cell
 * (255: none)} when `optionIndex` ≥ 0}. The heat is the method's score (visits, ln DD,
 * betweenness), or for eigenoptions the eigenvector of the chosen option (its sign).
 */
export function overlayOf(id, result, optionIndex, width, height) {
  const n = width * height;
  const heat = new Float64Array(n).fill(NaN);
  const at = (r, c) => (r >= 0 && r < height && c >= 0 && c < width ? r * width + c : -1);
  let signed = false;
  let heatLabel = '';
  const opts = result.options ?? [];
  const chosen = optionIndex >= 0 && optionIndex < opts.length ? optionIndex : -1;
  if (id === 'E' && result.eigenvectors?.length) {
    const e = chosen >= 0 ? chosen >> 1 : 0;
    const sign = chosen >= 0 && chosen % 2 ? -1 : 1;
    for (const [r, c, x] of result.eigenvectors[e] ?? []) { const i = at(r, c); if (i >= 0) heat[i] = sign * x; }
    signed = true;
    heatLabel = `${sign < 0 ? '−' : ''}eigenvector ${e + 1} (λ = ${Number(result.eigenvalues?.[e] ?? NaN).toPrecision(3)})`;
  } else if (result.scores && id !== 'H' && id !== 'L' && !result.origins) {
    for (const [r, c, x] of result.scores) { const i = at(r, c); if (i >= 0 && x != null) heat[i] = x; }
    heatLabel = { V: 'visits by the demonstrations', DD: 'ln diverse density', B: 'betweenness' }[id] ?? 'score';
  }
  const out = { heat, signed, heatLabel, subgoals: (result.subgoals ?? []).map(([r, c]) => [r, c]), option: null };
  // Point options' starts (C, EX), whose scores are all 0: their rings, no heat.
  if (result.origins) out.origins = result.origins.map(([r, c]) => [r, c]);
  if (chosen >= 0) {
    const o = opts[chosen];
    const initiation = new Uint8Array(n);
    const termination = new Uint8Array(n);
    const policy = new Uint8Array(n).fill(255);
    for (const [r, c] of o.initiation) { const i = at(r, c); if (i >= 0) initiation[i] = 1; }
    for (const [r, c] of o.termination) { const i = at(r, c); if (i >= 0) termination[i] = 1; }
    for (const [r, c, a] of o.policy) { const i = at(r, c); if (i >= 0 && a < 4) policy[i] = a; }
    out.option = { initiation, termination, policy, subgoal: o.subgoal };
  }
  return out;
}

/** The option choices of a result, for the card's option menu. */
export function optionLabels(id, result) {
  return (result.options ?? []).map((o, i) => (id === 'E'
    ? `${i % 2 ? '−' : '+'}e${(i >> 1) + 1}`
    : o.subgoal ? `→ (${o.subgoal.join(',')})` : `option ${i + 1}`));
}

/** The card's body below its fields, put in when the card first opens (index.html keeps a placeholder). */
const CARD_HINT = `
      <p class="hint">The same world, with options found other ways beside H and the L shown above (hover a row's set for its method). Each is measured without learning: the expected number of <i>decisions</i> (picks of a move or an option, uniformly at random) to get from one cell to another, and the <i>cover time</i> (decisions until every cell has been entered); lower is quicker to get about. Pick a row to draw its options on the grid; <b>Train A∪ the ticked</b> puts their learning curves on one chart.</p>
`;
const CARD_HTML = `
      <div class="table-scroll"><table class="summary compare" id="compare-table">
        <caption class="muted">Expected decisions between two cells, mean over all pairs (≈ estimated from simulated walks, + a lower bound, * some pairs never reached and left out); the bar beside each mean is on a log scale</caption>
        <thead><tr><th scope="col" title="Draw this method's options on the grid">Grid</th><th scope="col" title="Train A with these options (A∪…) when you press Train A∪ the ticked">Train</th><th scope="col">Set</th><th scope="col" title="Options besides the four primitive moves">Opts</th><th scope="col" title="Expected decisions between two cells with the primitive moves (the set A∪…)">With A</th><th scope="col" title="Expected decisions between two cells with the options alone">Alone</th><th scope="col" title="Cover time: decisions until every cell has been entered, with the primitive moves">Cover</th><th scope="col" class="planted" hidden title="Waypoint demonstrations: F1 of the method's segment boundaries against the expert's switches at its waypoints (precision, recall in the tooltip)">F1</th><th scope="col" class="planted" hidden title="Waypoint demonstrations: the waypoints recovered, those with a subgoal of the method near them">Rec.</th></tr></thead>
        <tbody id="compare-body"></tbody>
      </table></div>
      <div class="row">
        <label for="compare-option">Option</label><select id="compare-option" disabled></select>
        <button type="button" id="compare-train" title="Train A and A∪ each ticked method (A∪H, A∪L, A∪V, …) with the train card's settings: their curves on one chart">Train A∪ the ticked</button>
      </div>
      <p class="muted small" id="compare-status" aria-live="polite"></p>
      <p class="compare-notes muted" id="compare-notes">What the numbers count: a <i>decision</i> ends only when the walk <b>stops in</b> the target cell, so an option that runs through the target without stopping there does not count, and long options (L's) can need millions of decisions between two cells while L trains best. The <i>cover time</i> counts every cell <b>entered on the way</b>, so it is far below the decisions between two cells. Both measure getting about at random, without learning: neither predicts how fast an agent learns (train to see that). The means are dominated by the hardest pairs; the log-scale bars show the orders of magnitude.</p>
      <p class="compare-notes muted" id="compare-findings">What the full runs show (docs/beyond-the-paper.md, the paper's six setups, 200 paired runs, 95 % intervals and Holm-corrected paired tests): scored on the destination the demonstrations went to (the paper's <i>same task</i>), a set built from L is best in all six. On <i>held-out</i> goals A∪L is best in 2 of the 6 and significantly worse than A in two, while A∪C beats A in all six; after a <i>goal switch</i> into another room A∪L is never best. Same-task scores favour the methods that read the task's demonstrations: pick the train card's Protocol to test the world on screen on other goals.</p>
`;

/**
 * Mounts the card. `deps`: {$, esc, store, state, table (the page's), requests, runner() → a
 * LatestRunner of its own, ready() → whether the core (with `discover`) is loaded,
 * optionsSettled() → whether the options card has its result for the world on screen,
 * shown() → its subgoals ([row, col]) or null, lPlanted() → its L against the planted
 * structure (learn-options' `planted`) or null, generated() → the demonstrations it
 * learned from, draw, viewChanged() (the method shown changed: save and redraw),
 * trainSets(sets)}. Returns {tick, overlay}: `tick` (called on every redraw) starts a run
 * when the card is open and its results are not those of the world on screen; `overlay`
 * is what the grid draws (null when nothing is chosen or the results are not current).
 */
export function mountCompare(deps) {
  const { $, store, state, table, esc } = deps;
  $('compare-content').innerHTML = CARD_HTML;
  $('card-compare').querySelector('summary').insertAdjacentHTML('afterend', CARD_HINT);
  let runningKey = null;
  let optionIndex = -1;
  const untick = new Set(); // rows left out of "Train A∪ the ticked"

  async function run(key) {
    runningKey = key;
    const reqs = deps.requests.compare(state, deps.shown(), deps.generated());
    const results = {};
    const times = {}; // ms in the worker, per row
    const t0 = performance.now();
    for (const [id, req] of reqs) {
      try {
        const { result, ms } = await deps.runner().run('discover', req);
        results[id] = result;
        times[id] = ms;
      } catch (e) {
        if (e?.name === 'CancelledError') { if (runningKey === key) runningKey = null; return; }
        results[id] = { error: table.words(e.message) };
      }
      if (store.key('compare') !== key) { if (runningKey === key) runningKey = null; return; }
      store.put('compare', key, { results: { ...results }, times: { ...times }, done: false, ms: performance.now() - t0 });
    }
    store.put('compare', key, { results, times, done: true, ms: performance.now() - t0 });
    if (runningKey === key) runningKey = null;
  }

  function tick() {
    const open = $('card-compare').open;
    // A field the methods read holds a value that is not allowed (the methods' k): the
    // card says so and measures nothing until it is fixed.
    const blocked = deps.blocked();
    if (open && deps.ready() && deps.optionsSettled() && !blocked) {
      const key = store.key('compare');
      const cur = store.current('compare');
      if ((!cur || !cur.done) && runningKey !== key) run(key);
    }
    render();
  }

  // The table is rebuilt only when what it shows changes (tick runs every frame).
  let rendered = [];
  function render() {
    const cur = store.current('compare');
    const old = store.stale('compare');
    const blocked = deps.blocked();
    const inputs = [cur, old, state.params.method_view, [...untick].join(), $('card-compare').open, blocked];
    if (inputs.every((x, i) => x === rendered[i])) return;
    rendered = inputs;
    const res = cur ?? old;
    const view = state.params.method_view;
    const rows = res ? metricRows(res.results, table.rows, { L: deps.lPlanted?.() }) : [];
    // The planted structure's columns, when some method was measured against it.
    const planted = rows.some((r) => r.planted);
    const plantedCells = (r) => {
      if (!planted) return '';
      const p = r.planted;
      if (!p) return '<td></td><td></td>';
      const b = p.boundaries;
      return `<td title="${esc(`precision ${b.precision.toFixed(2)}, recall ${b.recall.toFixed(2)}: ${b.matched} of ${b.found} boundaries found match one of the ${b.planted} switches within ${p.boundary_tolerance} steps${r.id === 'L' ? ' (from the options card)' : ''}`)}">${b.f1.toFixed(2)}</td>`
        + `<td title="${esc(`waypoints with a subgoal within ${p.recovery_radius} moves`)}">${p.recovered} / ${p.planted}</td>`;
    };
    const maxOf = (key) => Math.max(0, ...rows.map((r) => (Number.isFinite(r[key]?.value) ? r[key].value : 0)));
    const maxWith = maxOf('withA');
    const maxCover = maxOf('cover');
    const status = blocked ? `Not measured: ${blocked}` : cur ? (cur.done ? `Measured in ${(cur.ms / 1000).toFixed(1)} s in a worker.` : 'Measuring…')
      : old ? 'Out of date: measuring the world on screen…' : $('card-compare').open ? 'Measuring the world on screen…' : '';
    const html = rows.map((r) => {
      const radio = r.id === 'A' ? '' : `<input type="radio" name="method-view" value="${r.id}" aria-label="Show ${r.id} on the grid"${view === r.id ? ' checked' : ''}${r.error || !cur ? ' disabled' : ''}>`;
      const tick = `<input type="checkbox" name="method-train" value="${r.id}" aria-label="Train ${r.id === 'A' ? 'A' : `A∪${r.id}`}"${untick.has(r.id) ? '' : ' checked'}${r.error ? ' disabled' : ''}>`;
      if (r.error) return `<tr><td>${radio}</td><td>${tick}</td><th scope="row" title="${esc(r.label)}">${esc(r.id.replace(/\+/g, '∪'))}</th><td colspan="${planted ? 6 : 4}" class="why small">${esc(r.error)}</td></tr>`;
      const alone = r.alone ? `${fmtEstimate(r.alone)}${r.unreachable ? '*' : ''}` : '';
      return `<tr><td>${radio}</td><td>${tick}</td><th scope="row" title="${esc(r.label + (r.variant ? `; variant: ${r.variant}` : ''))}">${r.id}</th><td>${r.options}</td>`
        + `<td title="${esc(estimateText(r.withA, 'decisions'))}">${fmtEstimate(r.withA)} ${logBar(r.withA, maxWith)}</td>`
        + `<td title="${esc(estimateText(r.alone, 'decisions') + (r.unreachable ? `; ${r.unreachable} ordered pairs can never be reached without the primitives and are left out` : ''))}">${alone}</td>`
        + `<td title="${esc(estimateText(r.cover, 'cover time'))}">${fmtEstimate(r.cover)} ${logBar(r.cover, maxCover)}</td>${plantedCells(r)}</tr>`;
    }).join('') + (rows.length ? `<tr><td><input type="radio" name="method-view" value="none" aria-label="Show no method on the grid"${view === 'none' ? ' checked' : ''}></td><td></td><th scope="row" class="muted">none</th><td colspan="${planted ? 6 : 4}" class="muted small">nothing drawn</td></tr>` : '');
    for (const th of $('compare-table').querySelectorAll('th.planted')) th.hidden = !planted;
    $('compare-train').disabled = !cur || !rows.some((r) => !r.error && !untick.has(r.id));
    $('compare-status').textContent = status;
    $('compare-table').classList.toggle('stale', !cur && !!old);
    $('compare-body').innerHTML = html || '<tr><td colspan="7" class="muted">Open this card to measure the methods on the world on screen.</td></tr>';
    renderOptions();
  }

  function renderOptions() {
    const cur = store.current('compare');
    const view = state.params.method_view;
    const r = cur?.results?.[view];
    const sel = $('compare-option');
    const labels = r && !r.error ? optionLabels(view, r) : [];
    sel.disabled = !labels.length;
    const want = ['all', ...labels].join('|');
    if (sel.dataset.labels !== want) {
      sel.dataset.labels = want;
      sel.replaceChildren(new Option(labels.length ? `all ${labels.length} options` : 'no method shown', '-1'), ...labels.map((l, i) => new Option(l, String(i))));
      if (optionIndex >= labels.length) optionIndex = -1;
      sel.value = String(optionIndex);
    }
  }

  $('compare-body').addEventListener('change', (e) => {
    if (e.target.name === 'method-train') {
      if (e.target.checked) untick.delete(e.target.value); else untick.add(e.target.value);
      render();
      return;
    }
    if (e.target.name !== 'method-view') return;
    state.params.method_view = e.target.value;
    optionIndex = -1;
    deps.viewChanged();
  });
  $('compare-option').addEventListener('change', (e) => { optionIndex = Number(e.target.value); deps.draw(); });
  $('card-compare').addEventListener('toggle', () => deps.draw());
  $('compare-train').onclick = () => {
    const res = store.current('compare')?.results ?? {};
    const ids = table.rows.map((m) => m.id).filter((id) => res[id] && !res[id].error && !untick.has(id));
    const sets = [...(untick.has('A') ? [] : ['A']), ...ids.map((id) => `A+${id}`)];
    if (sets.length) deps.trainSets(sets);
  };

  // The overlay of the last frame, kept while its inputs are the same: the grid draws
  // every frame, and the overlay (and its layer in gridview.js) need building only when
  // the result, the option or the size changes.
  let shown = { r: null, option: -1, w: 0, h: 0, value: null };
  function overlay() {
    const view = state.params.method_view;
    if (view === 'none') return null;
    const r = store.current('compare')?.results?.[view];
    if (!r || r.error) return null;
    const { width: w, height: h } = state;
    if (shown.r !== r || shown.option !== optionIndex || shown.w !== w || shown.h !== h) {
      shown = { r, option: optionIndex, w, h, value: { id: view, ...overlayOf(view, r, optionIndex, w, h) } };
    }
    return shown.value;
  }

  return { tick, overlay };
}
