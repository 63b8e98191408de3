// The wiring: state, controls, editor, pipeline runs, link and autosave. The wasm World
// handle (main thread, for the live plan) lives in core.js; every other stage runs in a
// worker (pool.js). Views (gridview.js, chart.js) are given their data.

import { loadCore } from './core.js';
import { run as coreRun } from './pkg/options_playground.js';
import * as requests from './requests.js';
import { PARAMS, BY_NAME, LIMITS, SET_NAMES, SET_HELP, MOVES, defaultParams, checkParam, pageWords, applyCoreSchema } from './schema.js';
import { encodeState, decodeState, LinkError } from './codec.js';
import { demosRequest, optionsRequest, experimentRequest, trainRequest, asciiRows, SHOWN_SETS, paperChange, setReasons } from './requests.js';
import { Store, fnv } from './store.js';
import { drawGrid, cellAt, layout, colourAt, PALETTE, legendItems } from './gridview.js';
import { LineChart, totalSteps, rateText } from './chart.js';
import { StageWorker, LatestRunner, CancelledError, runExperiment } from './pool.js';
import { PAPER_CLAIMS } from './paper.js';
import { mountCompare } from './compare.js';

const $ = (id) => document.getElementById(id);
const SAVE_KEY = 'options-playground/state';
const SET_COLOURS = { A: '#344054', H: '#7a2fd0', L: '#e4572e', R: '#98a2b3', 'A+H': '#1f77b4', 'A+L': '#2ca02c', 'A+R': '#bcbd22' };
// L and A∪L fixed to the options shown: lighter shades of L's and A∪L's colours.
Object.assign(SET_COLOURS, { 'L shown': '#f2a07b', 'A+L shown': '#8fd18f' });
// The discovery methods' sets: the method alone lighter, with the primitives darker.
Object.assign(SET_COLOURS, {
  V: '#f5b971', 'A+V': '#d9822b', DD: '#9edae5', 'A+DD': '#17becf', B: '#d2b48c', 'A+B': '#7c5a2e',
  E: '#f4a6b7', 'A+E': '#c2185b', C: '#b8d98d', 'A+C': '#5f8a1f',
});
const setColour = (name, i) => SET_COLOURS[name] ?? PALETTE[i % PALETTE.length];

// ---------------------------------------------------------------- messages and errors
let sayTimer = 0;
function say(text, kind = 'info') {
  $('message-text').textContent = text;
  $('message').classList.toggle('error', kind === 'error');
  $('message').hidden = false;
  // Hints fade after a while; errors stay until closed.
  clearTimeout(sayTimer);
  if (kind !== 'error') sayTimer = setTimeout(() => { $('message').hidden = true; }, 12000);
}
$('message-close').onclick = () => { $('message').hidden = true; };
/** Takes a hint about the world away (when the world is replaced); errors stay. */
function unsay() {
  if (!$('message').classList.contains('error')) $('message').hidden = true;
}
function fatal(text) {
  $('fatal-text').textContent = text;
  $('fatal').hidden = false;
}
$('fatal-reload').onclick = () => location.reload();
// (An error the page has already explained, rethrown to stop the page's module, keeps
// its explanation.)
window.addEventListener('error', (e) => { if (!e.error?.explained) fatal(`Unexpected error: ${e.message}`); });
window.addEventListener('unhandledrejection', (e) => {
  if (e.reason instanceof CancelledError) { e.preventDefault(); return; }
  fatal(`Unexpected error: ${e.reason?.message ?? e.reason}`);
});

let core;
try {
  core = await loadCore();
} catch (e) {
  fatal(`The simulation core (WebAssembly) could not be loaded: ${e.message ?? e}. Is this page served over http(s)? Try reloading.`);
  if (e instanceof Error) e.explained = true;
  throw e;
}
$('version').textContent = `Core ${core.version}.`;
const has = (stage) => core.stages.includes(stage);
// The core's own description of its requests (ranges, defaults, choices, help): the
// controls and the link codec check against it (schema.js applyCoreSchema).
/**
 * The paper's six setups as the core defines them (`paper-setups`): figure, flavour,
 * label and destination, for the preset menu and the paper view.
 */
let PAPER_SETUPS = [];
try {
  PAPER_SETUPS = JSON.parse(coreRun('paper-setups', '{"scale":"quick"}')).setups.map((x) => ({
    figure: x.figure, flavour: x.request.preset.replace('four-rooms-', ''), label: x.label.replace(/[[\]]/g, ''), destination: x.request.destination, sets: x.request.sets,
  }));
  applyCoreSchema(JSON.parse(coreRun('schema', '{}')));
} catch (e) {
  fatal(`The simulation core does not describe its requests as this page expects (${e.message}): the page and its core are from different builds. Reload the page.`);
  if (e instanceof Error) e.explained = true;
  throw e;
}

// ---------------------------------------------------------------- state
function presetState(name, width = 0, height = 0, seed = 0) {
  const g = core.presetGrid(name, width, height, seed);
  return { ...g, subgoals: core.presetSubgoals(name, g.width, g.height), handDemos: [] };
}
function defaultState() {
  return { ...presetState('four-rooms-pond'), params: defaultParams() };
}
const cloneState = (s) => ({
  width: s.width, height: s.height, cells: Uint8Array.from(s.cells), destination: [...s.destination],
  subgoals: s.subgoals.map((x) => [...x]), handDemos: s.handDemos.map((d) => ({ start: [...d.start], actions: [...d.actions] })),
  params: structuredClone(s.params),
});

function readSaved() {
  try {
    const text = localStorage.getItem(SAVE_KEY);
    return text ? decodeState(text) : null;
  } catch {
    return null; // unreadable saved work is ignored, never deleted
  }
}

let state;
let openedFromLink = false;
{
  const hash = location.hash;
  let fromLink = null;
  try {
    fromLink = decodeState(hash);
  } catch (e) {
    const saved = readSaved();
    say(`This link could not be opened: ${e instanceof LinkError ? e.message : 'it is malformed'}. ${saved ? 'Your saved work was loaded instead.' : 'The default world was loaded instead.'}`, 'error');
    state = saved ?? defaultState();
  }
  if (!state) state = fromLink ?? readSaved() ?? defaultState();
  openedFromLink = !!fromLink;
}
core.setWorld(state);
// The one owner of the page's state and of every result derived from it (store.js).
const store = new Store(state);
store.subscribe(() => draw()); // a new result: redraw the grid and the cards
let autosave = false; // only the user's own edits overwrite saved work

let linkTimer = 0;
function stateChanged({ save = true } = {}) {
  clearTimeout(linkTimer);
  linkTimer = setTimeout(() => {
    const text = encodeState(state);
    history.replaceState(null, '', `#${text}`);
    if (save && autosave) {
      try { localStorage.setItem(SAVE_KEY, text); $('saved').textContent = 'Saved in this browser'; } catch { $('saved').textContent = 'Could not save (storage full?)'; }
    }
  }, 120);
}
function userEdited() { autosave = true; stateChanged(); }

// ---------------------------------------------------------------- controls from the schema
// Every field is checked as it is typed (schema.js checkParam, with the core's ranges):
// a bad value gets a red outline and the message beside the field, is not taken into
// the state, and blocks the buttons that would use it (trainBlocked) until fixed.
const controls = new Map();
/** Fields whose typed value is not allowed now: name → {group, message}. */
const invalidFields = new Map();
function markField(name, group, input, errEl, message) {
  if (message) invalidFields.set(name, { group, message }); else invalidFields.delete(name);
  input.classList?.toggle('invalid', !!message);
  if (message) input.setAttribute('aria-invalid', 'true'); else input.removeAttribute('aria-invalid');
  errEl.textContent = message ?? '';
  errEl.hidden = !message;
  renderCards();
}
function helpText(p) {
  return p.help ?? '';
}
function buildControls() {
  for (const box of document.querySelectorAll('.params[data-group]')) {
    const level = box.dataset.level;
    for (const p of PARAMS.filter((q) => q.group === box.dataset.group && !q.hidden && (!level || (level === 'more') === !!q.more))) {
      const id = `param-${p.name}`;
      const label = document.createElement('label');
      label.htmlFor = id;
      label.textContent = p.label;
      const help = helpText(p);
      // The help as a tooltip and as the field's accessible description.
      const desc = document.createElement('span');
      desc.id = `${id}-help`;
      desc.className = 'sr-only';
      desc.textContent = help;
      const errEl = document.createElement('span');
      errEl.className = 'field-error';
      errEl.id = `${id}-error`;
      errEl.hidden = true;
      if (help) label.title = help;
      let input;
      let out = document.createElement('span');
      if (p.type === 'bool') {
        const wrap = document.createElement('label');
        wrap.className = 'check';
        input = document.createElement('input');
        input.type = 'checkbox';
        input.id = id;
        wrap.append(input, ` ${p.label}`);
        if (help) wrap.title = help;
        box.append(wrap);
      } else if (p.type === 'multi') {
        const wrap = document.createElement('div');
        wrap.className = 'multi';
        wrap.setAttribute('role', 'group');
        wrap.setAttribute('aria-label', p.label);
        for (const o of p.options) {
          const l = document.createElement('label');
          const cb = document.createElement('input');
          cb.type = 'checkbox';
          cb.value = o;
          cb.dataset.multi = p.name;
          l.title = SET_HELP[o] ?? '';
          l.append(cb, ` ${o.replace('+', '∪')}`);
          wrap.append(l);
        }
        label.removeAttribute('for');
        box.append(label, wrap);
        input = wrap;
      } else {
        if (p.type === 'enum') {
          input = document.createElement('select');
          for (const o of p.options) {
            const opt = new Option(o, o);
            if (p.choiceHelp?.[o]) opt.title = p.choiceHelp[o];
            input.append(opt);
          }
        } else {
          input = document.createElement('input');
          const slider = p.type === 'float' && p.max - p.min <= 1;
          input.type = slider ? 'range' : 'number';
          // An open end is not a value a slider may reach: one step inside it.
          const inset = slider ? Number(p.step ?? 0.001) : 0;
          if (p.min > -Number.MAX_VALUE) input.min = p.minOpen ? p.min + inset : p.min;
          if (p.max < Number.MAX_VALUE) input.max = p.maxOpen ? p.max - inset : p.max;
          input.step = p.type === 'int' ? 1 : p.step ?? 'any';
          if (!slider) input.className = 'num wide';
          if (slider) out = document.createElement('output');
        }
        input.id = id;
        box.append(label, input, out);
      }
      box.append(errEl, desc);
      input.setAttribute('aria-describedby', `${id}-help ${id}-error`);
      controls.set(p.name, { p, input, out, errEl });
      const read = () => {
        if (p.type === 'bool') return input.checked;
        if (p.type === 'multi') return [...input.querySelectorAll('input:checked')].map((x) => x.value);
        if (p.type === 'enum') return input.value;
        return input.value.trim() === '' ? NaN : Number(input.value);
      };
      const check = (commit) => {
        let v;
        try {
          v = checkParam(p, read());
        } catch (e) {
          markField(p.name, p.group, input, errEl, e.message);
          return;
        }
        markField(p.name, p.group, input, errEl, null);
        if (!commit) return;
        state.params[p.name] = v;
        if (out.tagName === 'OUTPUT') out.textContent = formatParam(p, v);
        paramChanged(p);
      };
      const live = input.type === 'range' || p.type === 'multi' || p.type === 'bool' || p.type === 'enum';
      input.addEventListener('input', () => check(live));
      input.addEventListener('change', () => check(true));
    }
  }
  for (const el of document.querySelectorAll('[data-param]')) {
    const p = BY_NAME[el.dataset.param];
    if (p.help) el.parentElement.title = p.help;
    controls.set(p.name, { p, input: el, out: document.createElement('span'), errEl: document.createElement('span') });
    el.addEventListener('change', () => { state.params[p.name] = el.checked; paramChanged(p); });
  }
  // Workers and the size fields are not link parameters, but are checked the same way.
  const workersP = { label: 'Workers', type: 'int', min: 1, max: 32 };
  $('workers').addEventListener('input', () => {
    let msg = null;
    try { checkParam(workersP, $('workers').value.trim() === '' ? NaN : Number($('workers').value)); } catch (e) { msg = e.message; }
    markField('workers', 'train', $('workers'), $('workers-error'), msg);
  });
  const sizeP = (label) => ({ label, type: 'int', min: LIMITS.minSide, max: LIMITS.maxSide });
  for (const [id, label] of [['size-w', 'Width'], ['size-h', 'Height']]) {
    $(id).addEventListener('input', () => {
      let msg = null;
      try { checkParam(sizeP(label), $(id).value.trim() === '' ? NaN : Number($(id).value)); } catch (e) { msg = e.message; }
      markField(id, 'size', $(id), $('size-error'), msg);
    });
  }
}
function formatParam(p, v) {
  return p.type === 'float' ? (Math.abs(v) < 1 ? v.toFixed(3).replace(/0+$/, '').replace(/\.$/, '') : String(v)) : String(v);
}
function syncControls() {
  for (const [name, f] of invalidFields) if (f.group !== 'train' || name !== 'workers') invalidFields.delete(name);
  for (const el of document.querySelectorAll('.invalid')) if (el.id !== 'workers') { el.classList.remove('invalid'); el.removeAttribute('aria-invalid'); }
  for (const el of document.querySelectorAll('.field-error')) if (el.id !== 'workers-error') el.hidden = true;
  for (const { p, input, out } of controls.values()) {
    const v = state.params[p.name];
    if (p.type === 'bool') input.checked = v;
    else if (p.type === 'multi') for (const cb of input.querySelectorAll('input')) cb.checked = v.includes(cb.value);
    else input.value = String(v);
    if (out.tagName === 'OUTPUT') out.textContent = formatParam(p, v);
  }
  $('size-w').value = state.width;
  $('size-h').value = state.height;
  $('maze-seed').value = state.params.maze_seed;
  $('preset').value = state.params.preset;
  fillAgentSets();
  const cores = navigator.hardwareConcurrency || 2;
  if (!$('workers').value) $('workers').value = Math.max(1, Math.min(16, cores));
}

function paramChanged(p) {
  userEdited();
  if (p.group === 'world') { core.setDynamics(state.params); clearAgent(); replan(); schedulePipeline(); }
  else if (p.group === 'demos' || p.group === 'options') schedulePipeline();
  else if (p.name === 'log_scale' || p.name === 'window') { chart.options({ log: state.params.log_scale, window: state.params.window }); paperCharts.forEach((c) => c.options({ log: state.params.log_scale })); }
  else draw(); // the view switches, and the train card's out-of-date marks
}

// ---------------------------------------------------------------- the live plan and drawing
// Grids up to WORKER_PLAN_CELLS cells (32×32) are planned on the main thread, where
// value iteration takes well under a millisecond at 13×13, so painting shows the new
// values in the same frame. Bigger grids (128×128: ~70 ms per solve) are planned in a
// worker of their own, latest edit wins: the page keeps drawing the last values while
// the next ones are computed, and the main thread never blocks on a solve.
const WORKER_PLAN_CELLS = 32 * 32;
const NO_PLAN = Object.freeze({ values: null, optimal: null, info: null });
const planWorker = new StageWorker((msg) => fatal(`The planning worker failed: ${msg}. It was restarted; your work is saved.`));
const latestPlan = new LatestRunner(planWorker);
function planText(i, ms, where) {
  return `${state.width}×${state.height}, ${i.n_states} states · value iteration: ${i.sweeps} sweeps, residual ${i.relative_residual.toExponential(1)} ${i.converged ? '(converged)' : '(NOT converged)'} · ${ms.toFixed(1)} ms${where}`;
}
/** The plan of the world on screen, or NO_PLAN while it is being computed. */
const currentPlan = () => store.current('plan') ?? NO_PLAN;
function replan() {
  const key = store.key('plan');
  if (store.status('plan') === 'current') { draw(); return; }
  if (state.width * state.height > WORKER_PLAN_CELLS) {
    const p = state.params;
    $('plan-info').textContent = `${state.width}×${state.height} · planning…`;
    latestPlan.run('@plan', { map: asciiRows(state), dynamics: [p.p_intended, p.gamma, p.r_free, p.r_pond, p.r_dest] }).then(({ result, ms }) => {
      store.put('plan', key, result);
      if (store.status('plan') === 'current') $('plan-info').textContent = planText(result.info, ms, ' in a worker');
      draw();
    }, (e) => {
      if (e instanceof CancelledError || key !== store.key('plan')) return;
      store.put('plan', key, NO_PLAN);
      $('plan-info').textContent = `No plan: ${pageWords(e.message)}`;
      draw();
    });
    draw();
    return;
  }
  try {
    const t0 = performance.now();
    const plan = core.plan();
    store.put('plan', key, plan);
    $('plan-info').textContent = planText(plan.info, performance.now() - t0, '');
  } catch (e) {
    store.put('plan', key, NO_PLAN);
    $('plan-info').textContent = `No plan: ${pageWords(e.message)}`;
    checkPanic();
  }
  draw();
}
function checkPanic() {
  if (core.hasPanicked()) fatal('The simulation core panicked (a bug). Your work is saved; reload the page to continue.');
}

const canvas = $('grid');
const ctx = canvas.getContext('2d');
let geom = null;
let hover = null;
let cursor = null;
let draft = null;
let hoverOption = null;
let frameQueued = false;
/**
 * The results of the world on screen, read from the store: each is null unless it was
 * computed from exactly today's inputs. (`agentStep`: the played episode's frame.)
 */
const pipe = {
  get demos() { return store.current('demos'); },
  get options() { return store.current('options'); },
  get agent() { return store.current('agent'); },
  /** What L was across the runs of the current training: {set, reps, runs}. */
  get lRuns() {
    const res = store.current('experiment');
    const l = res && learnedSet(res);
    return l ? { set: l.name, reps: res.repetitions, runs: l.summary.subgoal_runs } : null;
  },
  agentStep: -1,
};

function draw() {
  if (frameQueued) return;
  frameQueued = true;
  requestAnimationFrame(() => { frameQueued = false; drawNow(); });
}

// Results name states by their cells ([row, col]); a result drawn is current, so its
// cells are this world's.
const sameCell = (a, b) => a != null && b != null && a[0] === b[0] && a[1] === b[1];
const indexOfCell = (list, cell) => (list ?? []).findIndex((x) => sameCell(x, cell));

function gridModel() {
  // Only results of the world on screen are drawn (store.current); the values of the
  // world before an edit stay, washed out, while a big grid's new plan is computed.
  const stalePlan = store.stale('plan');
  const plan = store.current('plan') ?? (stalePlan && stalePlan.values?.length === state.width * state.height ? { ...stalePlan, optimal: null, stale: true } : NO_PLAN);
  const m = {
    width: state.width, height: state.height, cells: state.cells, destination: state.destination,
    values: plan.values, optimal: plan.optimal, valuesStale: plan.stale, reach: store.reach.mask, subgoals: state.subgoals, hover, cursor, draft,
  };
  const o = pipe.options;
  const demoList = [];
  const generated = o?.demonstrations ?? pipe.demos?.demonstrations ?? [];
  if (state.params.demo_use !== 'hand') generated.forEach((d, k) => demoList.push({ cells: d.cells, colour: colourAt(k), hand: false }));
  state.handDemos.forEach((d, k) => demoList.push({ cellsDirect: demoCellsOf(d), colour: '#111', hand: true, k }));
  if (o?.demonstrations) {
    // learn-options returns the demonstrations it used (generated and hand-drawn, in order).
    demoList.length = 0;
    o.demonstrations.forEach((d, k) => demoList.push({ cells: d.cells, colour: colourAt(k), hand: false }));
  }
  m.demos = demoList.map((d, k) => {
    const cells = d.cellsDirect ?? d.cells;
    const segs = o?.segments?.[k]?.map((sg) => ({ from: sg.start, to: Math.min(sg.end, cells.length - 1), colour: sg.subgoal == null ? '#98a2b3' : subgoalColour(sg.subgoal) }));
    return { cells, colour: d.colour, hand: d.hand, segments: segs };
  });
  if (o) {
    const candCells = o.candidates ?? [];
    m.candidates = candCells;
    const labels = o.labels ?? [];
    const byCluster = new Map();
    candCells.forEach((cell, i) => {
      const l = labels[i] ?? -1;
      if (l < 0) return;
      if (!byCluster.has(l)) byCluster.set(l, []);
      byCluster.get(l).push(cell);
    });
    m.clusters = [...byCluster].map(([l, cells]) => ({ cells, colour: colourAt(l) }));
    m.noise = candCells.filter((_, i) => (labels[i] ?? -1) < 0);
    m.chosen = (o.chosen ?? []).map((cell, i) => ({ cell, colour: subgoalColour(cell), label: `L${i + 1}` }));
  }
  if (hoverOption) m.optionPolicy = hoverOption;
  m.method = compare.overlay();
  if (pipe.lRuns) m.lRuns = pipe.lRuns.runs.map(([r, c, n]) => ({ cell: [r, c], share: n / pipe.lRuns.reps }));
  const a = pipe.agent;
  if (a) {
    // The agent's results name cells ([row, col, option]); it is current, so of this world.
    const option = new Int32Array(state.width * state.height).fill(-1);
    for (const [r, c, g] of a.greedy) if (g != null && r < state.height && c < state.width) option[r * state.width + c] = g;
    m.greedy = { option, colours: a.option_names.map((n, i) => optionColour(n, i)), dirs: a.option_names.map((n) => ['N', 'S', 'E', 'W'].indexOf(n)) };
    if (pipe.agentStep >= 0 && a.frames?.[pipe.agentStep]) {
      const step = a.frames[pipe.agentStep];
      m.agent = step.cell;
      m.agentColour = step.option == null ? '#111' : optionColour(a.option_names[step.option], step.option);
    }
  }
  return m;
}
// Subgoal options of a trained agent: distinct colours, in option order (no greys, so a
// filled cell never looks like a wall or a primitive move).
const OPTION_COLOURS = ['#e4572e', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#d62728', '#8c564b', '#e377c2', '#bcbd22'];
function optionColour(name, i) {
  if (['N', 'S', 'E', 'W'].includes(name)) return '#1d2433';
  return OPTION_COLOURS[Math.max(0, i - 4) % OPTION_COLOURS.length];
}
function subgoalColour(cell) {
  const chosen = pipe.options?.chosen ?? [];
  const i = indexOfCell(chosen, cell);
  if (i >= 0) return colourAt(i);
  const j = indexOfCell(pipe.options?.candidates, cell);
  return colourAt(j >= 0 ? j + chosen.length : 0);
}
function demoCellsOf(d) {
  const out = [d.start];
  let [r, c] = d.start;
  for (const a of d.actions) { r += MOVES[a][0]; c += MOVES[a][1]; out.push([r, c]); }
  return out;
}

function drawNow() {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) { canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr); }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const show = {
    values: state.params.show_values, arrows: state.params.show_arrows, demos: $('layer-demos').checked,
    options: $('layer-options').checked, agent: $('layer-agent').checked, lruns: $('layer-lruns').checked,
  };
  const model = gridModel();
  geom = drawGrid(ctx, w, h, model, show);
  renderLegend(model, show, geom.valueRange);
  updateReadout();
  renderCards();
}
new ResizeObserver(draw).observe(canvas);
for (const id of ['layer-demos', 'layer-options', 'layer-agent', 'layer-lruns']) $(id).addEventListener('change', draw);

let legendHtml = '';
function renderLegend(model, show, valueRange) {
  const html = legendItems(model, show, valueRange).map((x) => `<span class="legend-item">${x.icon}${x.text}</span>`).join('');
  if (html !== legendHtml) { legendHtml = html; $('grid-legend').innerHTML = html; }
  // The canvas's text alternative: what is on the grid, in words.
  const o = pipe.options;
  const chosen = o ? (o.chosen ?? []).map((cell) => `(${cell.join(',')})`).join(' ') : '';
  const text = `${state.width} by ${state.height} grid world, destination at (${state.destination.join(',')}); `
    + `${store.maps.cellOfState.length} states${store.reach.unreachable ? `, ${store.reach.unreachable} of them cannot reach the destination` : ''}; `
    + `${state.subgoals.length} hand-made subgoals H${state.subgoals.length ? ` at ${state.subgoals.map((x) => `(${x.join(',')})`).join(' ')}` : ''}; `
    + `${pipe.demos ? `${pipe.demos.demonstrations.length} demonstrations` : 'demonstrations being computed'}; `
    + `${o ? `learned subgoals L: ${chosen || 'none'}` : 'options being learned'}.`;
  if ($('grid-summary').textContent !== text) $('grid-summary').textContent = text;
}
function updateReadout() {
  const at = hover ?? cursor;
  if (!at) { $('readout').innerHTML = '&nbsp;'; return; }
  const [r, c] = at;
  const i = r * state.width + c;
  const kind = ['free', 'wall', 'pond'][state.cells[i]];
  const s = store.maps.stateOfCell[i];
  const names = ['N', 'S', 'E', 'W'];
  let text = `(${r},${c}) ${r === state.destination[0] && c === state.destination[1] ? 'destination' : kind}`;
  if (s >= 0) text += ` · state ${s}`;
  const plan = currentPlan();
  if (s >= 0 && !store.reach.mask[i]) text += ' · cannot reach the destination';
  if (plan.values && Number.isFinite(plan.values[i])) text += ` · V = ${plan.values[i].toFixed(2)}`;
  if (plan.optimal?.[i]) text += ` · best: ${names.filter((_, a) => plan.optimal[i] & (1 << a)).join(' ')}`;
  if (hoverOption) text += ` · showing option ${hoverOption.label}'s policy`;
  const inL = pipe.lRuns ? runsAt(pipe.lRuns.runs, at) : 0;
  if (inL) text += ` · one of ${pipe.lRuns.set.replace(/\+/g, '∪')}'s subgoals in ${inL} of the last training's ${pipe.lRuns.reps} runs`;
  $('readout').textContent = text;
}

// ---------------------------------------------------------------- editing
const undoStack = [];
const redoStack = [];
const snapshot = () => ({ width: state.width, height: state.height, cells: Uint8Array.from(state.cells), destination: [...state.destination], subgoals: state.subgoals.map((x) => [...x]), handDemos: state.handDemos.map((d) => ({ start: [...d.start], actions: [...d.actions] })), preset: state.params.preset });
const sameSnap = (a, b) => a.width === b.width && a.height === b.height && a.destination.join() === b.destination.join()
  && a.cells.every((x, i) => x === b.cells[i]) && JSON.stringify(a.subgoals) === JSON.stringify(b.subgoals) && JSON.stringify(a.handDemos) === JSON.stringify(b.handDemos);
function restore(snap) {
  Object.assign(state, { width: snap.width, height: snap.height, cells: Uint8Array.from(snap.cells), destination: [...snap.destination], subgoals: snap.subgoals.map((x) => [...x]), handDemos: snap.handDemos.map((d) => ({ start: [...d.start], actions: [...d.actions] })) });
  state.params.preset = snap.preset;
  worldReplaced();
}
function worldReplaced() {
  core.setWorld(state);
  clearAgent();
  syncControls();
  replan();
  schedulePipeline();
  updateUndoButtons();
}
function updateUndoButtons() { $('undo').disabled = !undoStack.length; $('redo').disabled = !redoStack.length; }
function pushUndo(before) { undoStack.push(before); if (undoStack.length > 200) undoStack.shift(); redoStack.length = 0; updateUndoButtons(); }
function undo() { if (!undoStack.length) return; redoStack.push(snapshot()); restore(undoStack.pop()); userEdited(); }
function redo() { if (!redoStack.length) return; undoStack.push(snapshot()); restore(redoStack.pop()); userEdited(); }
$('undo').onclick = undo;
$('redo').onclick = redo;

const tool = () => document.querySelector('input[name=tool]:checked').value;
const isWall = ([r, c]) => state.cells[r * state.width + c] === 1;
const isDest = ([r, c]) => r === state.destination[0] && c === state.destination[1];

/** Applies the tool to one cell; returns whether the world changed. */
function applyTool(t, [r, c], first) {
  const i = r * state.width + c;
  const code = { free: 0, wall: 1, pond: 2, erase: 0 }[t];
  let changed = false;
  if (code !== undefined) {
    if (isDest([r, c]) && code !== 0) { if (first) say('The destination cannot be painted over: move it first (Goal tool).'); return false; }
    if (state.cells[i] !== code) {
      core.setCell(r, c, code);
      state.cells[i] = code;
      changed = true;
    }
    if (code === 1 || t === 'erase') {
      const before = state.subgoals.length + state.handDemos.length;
      state.subgoals = state.subgoals.filter(([a, b]) => a !== r || b !== c);
      state.handDemos = state.handDemos.filter((d) => !demoCellsOf(d).some(([a, b]) => a === r && b === c));
      changed ||= before !== state.subgoals.length + state.handDemos.length;
    }
  } else if (t === 'dest') {
    if (isWall([r, c])) { if (first) say('The destination cannot be on a wall.'); return false; }
    if (!isDest([r, c])) {
      core.setDestination(r, c);
      state.cells[i] = core.gridState().cells[i]; // the core's rule: a pond under it becomes free
      state.destination = [r, c];
      changed = true;
    }
  } else if (t === 'subgoal' && first) {
    if (isWall([r, c])) { say('A subgoal must be on a free or pond cell.'); return false; }
    const k = state.subgoals.findIndex(([a, b]) => a === r && b === c);
    if (k >= 0) state.subgoals.splice(k, 1); else if (state.subgoals.length < LIMITS.maxSubgoals) state.subgoals.push([r, c]);
    changed = true;
  }
  return changed;
}

function lineCells(a, b) {
  // Bresenham, then 4-connected (a diagonal step becomes two moves).
  const out = [];
  let [r0, c0] = a;
  const [r1, c1] = b;
  const dr = Math.abs(r1 - r0);
  const dc = Math.abs(c1 - c0);
  const sr = r0 < r1 ? 1 : -1;
  const sc = c0 < c1 ? 1 : -1;
  let err = dc - dr;
  for (let guard = 0; guard < 1024; guard++) {
    out.push([r0, c0]);
    if (r0 === r1 && c0 === c1) break;
    const e2 = 2 * err;
    if (e2 > -dr) { err -= dr; c0 += sc; } else { err += dc; r0 += sr; }
  }
  return out;
}

let stroke = null;
function strokeStart(cell, t) {
  stroke = { before: snapshot(), last: cell, tool: t, changed: false };
  if (t === 'demo') {
    if (isWall(cell)) { say('A demonstration starts on a free or pond cell.'); stroke = null; return; }
    draft = [cell];
    draw();
    return;
  }
  strokeTo(cell, true);
}
function strokeTo(cell, first = false) {
  if (!stroke) return;
  if (stroke.tool === 'demo') { extendDraft(cell); return; }
  const cells = first ? [cell] : lineCells(stroke.last, cell).slice(1);
  let changed = false;
  for (const x of cells) changed = applyTool(stroke.tool, x, first) || changed;
  stroke.last = cell;
  if (changed) {
    stroke.changed = true;
    state.params.preset = 'custom';
    clearAgent();
    replan();
  }
}
function extendDraft(cell) {
  const last = draft[draft.length - 1];
  if (last[0] === cell[0] && last[1] === cell[1]) return;
  if (isDest(last)) return; // a demonstration ends at the destination
  for (const x of lineCells(last, cell).slice(1)) {
    if (isWall(x)) { $('readout').textContent = `(${x[0]},${x[1]}) is a wall: a demonstration can only make possible moves`; break; }
    const prev = draft[draft.length - 1];
    // Stepping back onto the previous cell undoes the last step, like retracing a pen line.
    if (draft.length >= 2 && draft[draft.length - 2][0] === x[0] && draft[draft.length - 2][1] === x[1]) draft.pop();
    else if (Math.abs(prev[0] - x[0]) + Math.abs(prev[1] - x[1]) === 1 && draft.length <= LIMITS.maxHandSteps) draft.push(x);
    if (isDest(x)) break;
  }
  draw();
}
function strokeEnd() {
  if (!stroke) return;
  if (stroke.tool === 'demo' && draft) {
    if (draft.length >= 2 && state.handDemos.length < LIMITS.maxHandDemos) {
      const actions = [];
      for (let k = 1; k < draft.length; k++) {
        const dr = draft[k][0] - draft[k - 1][0];
        const dc = draft[k][1] - draft[k - 1][1];
        actions.push(MOVES.findIndex(([a, b]) => a === dr && b === dc));
      }
      state.handDemos.push({ start: draft[0], actions });
      stroke.changed = true;
      say(`Hand-drawn demonstration added: ${actions.length} moves${isDest(draft[draft.length - 1]) ? ', reaching the destination' : ' (it stops short of the destination, which is allowed)'}. ${state.params.demo_use === 'generated' ? 'Set “Options learn from” to hand or both to use it.' : ''}`);
    } else if (draft.length < 2) say('A demonstration needs at least one move: drag from cell to cell.');
    draft = null;
  }
  if (stroke.changed && !sameSnap(stroke.before, snapshot())) {
    pushUndo(stroke.before);
    userEdited();
    schedulePipeline();
    syncControls();
  }
  stroke = null;
  draw();
}

function eventCell(e) {
  const rect = canvas.getBoundingClientRect();
  return geom ? cellAt(geom, e.clientX - rect.left, e.clientY - rect.top, state.width, state.height) : null;
}
canvas.addEventListener('pointerdown', (e) => {
  if (e.button !== 0 && e.pointerType === 'mouse') return;
  const cell = eventCell(e);
  if (!cell) return;
  canvas.setPointerCapture(e.pointerId);
  canvas.focus({ preventScroll: true });
  strokeStart(cell, tool());
  e.preventDefault();
});
canvas.addEventListener('pointermove', (e) => {
  const cell = eventCell(e);
  if (stroke && cell) {
    // Coalesced events keep fast strokes continuous on pens and touch screens.
    const evs = e.getCoalescedEvents?.() ?? [e];
    for (const ev of evs) { const c = eventCell(ev); if (c) strokeTo(c); }
  }
  const changedHover = (cell?.join() ?? '') !== (hover?.join() ?? '');
  hover = cell;
  if (changedHover) { updateHoverOption(); draw(); }
});
canvas.addEventListener('pointerup', strokeEnd);
canvas.addEventListener('pointercancel', strokeEnd);
canvas.addEventListener('pointerleave', () => { if (!stroke) { hover = null; hoverOption = null; draw(); } });

function updateHoverOption() {
  hoverOption = null;
  const at = hover ?? cursor;
  const o = pipe.options;
  if (!at || !o?.options) return;
  for (const [setName, list] of Object.entries(o.options)) {
    const k = (list ?? []).findIndex((opt) => sameCell(opt.subgoal, at));
    if (k < 0) continue;
    // The option's policy as the core gives it: per row, per column (255: no action).
    const policy = new Uint8Array(state.width * state.height).fill(255);
    list[k].policy.forEach((row, r) => { if (r < state.height) row.forEach((a, c) => { if (c < state.width) policy[r * state.width + c] = a; }); });
    const ci = indexOfCell(o.chosen, at);
    hoverOption = { policy, colour: subgoalColour(at), label: `${setName}${k + 1} → (${at[0]},${at[1]})`, set: setName };
    if (setName === 'L' || ci >= 0) break;
  }
}

canvas.addEventListener('keydown', (e) => {
  const moves = { ArrowUp: [-1, 0], ArrowDown: [1, 0], ArrowLeft: [0, -1], ArrowRight: [0, 1] };
  if (moves[e.key]) {
    cursor ??= [Math.floor(state.height / 2), Math.floor(state.width / 2)];
    const next = [Math.min(state.height - 1, Math.max(0, cursor[0] + moves[e.key][0])), Math.min(state.width - 1, Math.max(0, cursor[1] + moves[e.key][1]))];
    if (draft && stroke) extendDraft(next);
    else if (stroke && e.shiftKey) strokeTo(next);
    cursor = next;
    updateHoverOption();
    draw();
    e.preventDefault();
  } else if ((e.key === ' ' || e.key === 'Enter') && !e.repeat) {
    cursor ??= [Math.floor(state.height / 2), Math.floor(state.width / 2)];
    const t = tool();
    if (t === 'demo') { if (draft) strokeEnd(); else strokeStart(cursor, t); } else { strokeStart(cursor, t); strokeEnd(); }
    e.preventDefault();
  } else if (e.key === 'Escape' && draft) { draft = null; stroke = null; draw(); }
});
canvas.addEventListener('blur', () => { if (!stroke) { cursor = null; draw(); } });

document.addEventListener('keydown', (e) => {
  const inField = /^(INPUT|SELECT|TEXTAREA)$/.test(document.activeElement?.tagName) && document.activeElement.type !== 'radio' && document.activeElement.type !== 'checkbox';
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z' && !inField) { e.preventDefault(); if (e.shiftKey) redo(); else undo(); return; }
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'y' && !inField) { e.preventDefault(); redo(); return; }
  if (inField || e.ctrlKey || e.metaKey || e.altKey) return;
  const map = { f: 'free', w: 'wall', p: 'pond', g: 'dest', h: 'subgoal', d: 'demo', e: 'erase' };
  const t = map[e.key.toLowerCase()];
  if (t) { document.querySelector(`input[name=tool][value=${t}]`).checked = true; }
});

// ---------------------------------------------------------------- world card
function loadWorld(next, { keepParams = true } = {}) {
  const before = snapshot();
  Object.assign(state, next);
  if (!keepParams) state.params = defaultParams();
  pushUndo(before);
  worldReplaced();
  userEdited();
}
$('preset').addEventListener('change', () => {
  const v = $('preset').value;
  unsay(); // a hint about the world before ("Loaded the paper's setup: …") is not this one's
  try {
    if (v.startsWith('paper:')) {
      const [, flavour, label] = v.split(':');
      const setup = PAPER_SETUPS.find((s) => s.flavour === flavour && s.label === label);
      const next = presetState(`four-rooms-${flavour}`);
      // The core moves the destination (a pond under it becomes free, its rule).
      core.setWorld(next);
      core.setDestination(setup.destination[0], setup.destination[1]);
      Object.assign(next, core.gridState());
      state.params.preset = `four-rooms-${flavour}`;
      loadWorld(next);
      core.setWorld(state);
      replan();
      say(`Loaded the paper's setup: ${flavour} flavour, destination [${label}] at (${setup.destination.join(',')}).`);
      return;
    }
    state.params.preset = v;
    const [w, h] = v === 'open-room' || v === 'maze' ? [Number($('size-w').value) || 0, Number($('size-h').value) || 0] : [0, 0];
    const size = v === 'maze' ? [w || 21, h || 21] : v === 'open-room' ? [w || 13, h || 13] : [0, 0];
    loadWorld(presetState(v, size[0], size[1], state.params.maze_seed));
  } catch (e) { say(e.message, 'error'); syncControls(); }
});
$('resize').onclick = () => {
  const w = Number($('size-w').value);
  const h = Number($('size-h').value);
  const sizeError = (text) => { $('size-error').textContent = text; $('size-error').hidden = !text; };
  if (!Number.isInteger(w) || !Number.isInteger(h) || w < LIMITS.minSide || h < LIMITS.minSide || w > LIMITS.maxSide || h > LIMITS.maxSide) {
    sizeError(`Width and height must be whole numbers from ${LIMITS.minSide} to ${LIMITS.maxSide}.`);
    return;
  }
  try {
    const before = snapshot();
    // A preset keeps its kind at the new size (a bigger four rooms, with its hallways
    // as H); an edited world grows or shrinks as one walled area (the core's resize).
    if (['maze', 'open-room', 'four-rooms-pond', 'four-rooms-wall'].includes(state.params.preset)) {
      Object.assign(state, presetState(state.params.preset, w, h, state.params.maze_seed));
    } else {
      core.resize(w, h);
      Object.assign(state, core.gridState());
      state.subgoals = state.subgoals.filter(([r, c]) => r < h && c < w && state.cells[r * w + c] !== 1);
      state.handDemos = state.handDemos.filter((d) => demoCellsOf(d).every(([r, c]) => r < h && c < w));
      state.params.preset = 'custom';
    }
    sizeError('');
    pushUndo(before);
    worldReplaced();
    userEdited();
  } catch (e) { core.setWorld(state); sizeError(`Not resized: ${pageWords(e.message)}`); }
};
$('maze-seed').addEventListener('change', () => {
  const v = Number($('maze-seed').value);
  try { state.params.maze_seed = checkParam(BY_NAME.maze_seed, v); } catch (e) { say(e.message, 'error'); return; }
  if (state.params.preset === 'maze') loadWorld(presetState('maze', state.width, state.height, v)); else userEdited();
});
$('new-maze').onclick = () => {
  state.params.maze_seed = crypto.getRandomValues(new Uint32Array(1))[0];
  state.params.preset = 'maze';
  const w = state.width >= 5 ? state.width : 21;
  const h = state.height >= 5 ? state.height : 21;
  try { loadWorld(presetState('maze', w, h, state.params.maze_seed)); } catch (e) { say(e.message, 'error'); }
};
$('ascii-export').onclick = () => {
  const ta = $('ascii');
  ta.hidden = false;
  ta.value = asciiRows(state).join('\n');
  ta.focus();
  ta.select();
  say('The map is in the text box below the world controls (selected, ready to copy). Edit it and press Import ASCII to load it back.');
};
$('ascii-import').onclick = () => {
  const ta = $('ascii');
  if (ta.hidden || !ta.value.trim()) { ta.hidden = false; ta.value = ''; ta.placeholder = 'Paste a map: # wall, ~ pond, . free, G destination; one line per row. Then press Import ASCII again.'; ta.focus(); return; }
  try {
    const g = core.parseAscii(ta.value.trim());
    state.params.preset = 'custom';
    loadWorld({ ...g, subgoals: state.subgoals.filter(([r, c]) => r < g.height && c < g.width && g.cells[r * g.width + c] !== 1), handDemos: [] });
    say(`Imported a ${g.width}×${g.height} map.`);
  } catch (e) { say(`The map could not be imported: ${e.message}`, 'error'); }
};
$('png-grid').onclick = () => download('options-playground-grid.png', canvas.toDataURL('image/png'));
$('new-seed').onclick = () => {
  state.params.seed = crypto.getRandomValues(new Uint32Array(1))[0];
  syncControls();
  paramChanged(BY_NAME.seed);
};
$('clear-hand').onclick = () => {
  if (!state.handDemos.length) return;
  pushUndo(snapshot());
  state.handDemos = [];
  userEdited();
  schedulePipeline();
  draw();
};
$('reset').onclick = () => {
  const before = snapshot();
  const d = defaultState();
  Object.assign(state, d);
  pushUndo(before);
  worldReplaced();
  core.setDynamics(state.params);
  replan();
  userEdited();
};

// ---------------------------------------------------------------- pipeline: demos → options
const stageWorker = new StageWorker((msg) => fatal(`A worker failed: ${msg}. It was restarted; your work is saved.`));
const latestDemos = new LatestRunner(stageWorker);
// Learning options can take tens of seconds on a big grid: it has a worker of its own,
// and a newer request (an edit) or Cancel ends a call that has run for more than a
// moment instead of queueing behind it.
const optionsWorker = new StageWorker((msg) => fatal(`The options worker failed: ${msg}. It was restarted; your work is saved.`));
const latestOptions = new LatestRunner(optionsWorker, { abortAfterMs: 300 });
let optionsCancelled = false;
$('options-cancel').onclick = () => { optionsCancelled = true; latestOptions.cancel(); };
$('options-retry').onclick = () => { optionsCancelled = false; $('options-cancelled').hidden = true; schedulePipeline(); };
// The comparison card: a worker of its own, started when the card first measures,
// latest world wins (compare.js).
let compareWorker = null;
let compareRunner = null;
const compare = mountCompare({
  $, store, state, pageWords, draw,
  runner: () => {
    compareWorker ??= new StageWorker((msg) => fatal(`The comparison worker failed: ${msg}. It was restarted; your work is saved.`));
    compareRunner ??= new LatestRunner(compareWorker, { abortAfterMs: 300 });
    return compareRunner;
  },
  ready: () => ready && has('discover'),
  optionsSettled: () => store.status('options') === 'current',
  shown: () => (pipe.options ? (pipe.options.chosen ?? []).map(([r, c]) => [r, c]) : null),
  generated: () => pipe.demos?.demonstrations ?? [],
  viewChanged: () => { userEdited(); draw(); },
  trainSets: (sets) => {
    state.params.sets = SET_NAMES.filter((x) => sets.includes(x));
    userEdited();
    syncControls();
    renderCards();
    $('card-results').scrollIntoView({ behavior: 'smooth', block: 'start' });
    $('train').click();
  },
});
let pipelineTimer = 0;
let pipelineGen = 0;
// Callers waiting for the demonstrations and options of the current world (training with
// L fixed to the options shown): settled when the latest pipeline run has finished.
let pipelinePending = false;
let pipelineWaiters = [];
function schedulePipeline() {
  pipelinePending = true;
  clearTimeout(pipelineTimer);
  pipelineTimer = setTimeout(runPipeline, 40);
}
const pipelineIdle = () => (pipelinePending ? new Promise((r) => pipelineWaiters.push(r)) : Promise.resolve());
async function runPipeline() {
  const gen = ++pipelineGen;
  try {
    await runPipelineStages(gen);
  } finally {
    if (gen === pipelineGen && !pipelinePending) pipelineWaiters.splice(0).forEach((r) => r());
  }
}
/**
 * The subgoals the options card shows, as [row, col], once the pipeline is idle (null:
 * none learned), when `sets` has a "shown" set; null otherwise.
 */
async function shownSubgoals(sets) {
  if (!sets.some((s) => s in SHOWN_SETS)) return null;
  await pipelineIdle();
  return pipe.options ? (pipe.options.chosen ?? []).map(([r, c]) => [r, c]) : null;
}
/** With the random-tie expert: in how many states its optimal moves tie (none at the
 * paper's p = 2/3 in four rooms, so the switch then changes nothing). */
function tiesText(st) {
  const plan = currentPlan();
  if (st.params.demo_ties !== 'random' || !plan.optimal) return '';
  const d = st.destination[0] * st.width + st.destination[1];
  let n = 0;
  plan.optimal.forEach((m, i) => { if (i !== d && m & (m - 1)) n++; });
  return n ? ` · the expert's moves tie in ${n} states` : ' · no state has tied moves here, so random ties change nothing';
}
async function runPipelineStages(gen) {
  pipelinePending = false;
  const snapshotState = cloneState(state);
  // The keys of the inputs these requests are built from: results are filed under them,
  // so a reply that arrives after another edit is never taken for the new world's.
  const demosKey = store.key('demos');
  const optionsKey = store.key('options');
  renderCards();
  try {
    const { result, ms } = await latestDemos.run('demos', demosRequest(snapshotState));
    if (gen !== pipelineGen) return;
    const lengths = result.demonstrations.map((d) => d.actions.length);
    const n = lengths.length;
    store.put('demos', demosKey, result);
    store.put('note:demos', demosKey, `${n} demonstration${n === 1 ? '' : 's'}, ${lengths.join(' + ')} = ${lengths.reduce((a, b) => a + b, 0)} steps${unreachableText(result.unreachable)} · ${ms.toFixed(0)} ms in a worker` + (snapshotState.handDemos.length ? ` · ${snapshotState.handDemos.length} hand-drawn` : '') + tiesText(snapshotState));
  } catch (e) {
    if (e instanceof CancelledError) return;
    store.put('demos', demosKey, null);
    store.put('note:demos', demosKey, `No demonstrations: ${pageWords(e.message)}`);
    if (snapshotState.params.demo_use !== 'hand') {
      store.put('options', optionsKey, null);
      store.put('note:options', optionsKey, 'No options: there are no demonstrations to learn them from (see the card above).');
      return;
    }
  }
  if (!has('learn-options')) {
    store.put('note:options', optionsKey, 'The options stage (learn-options) is not in this build of the core yet.');
    return;
  }
  if (snapshotState.params.demo_use === 'hand' && !snapshotState.handDemos.length) {
    store.put('options', optionsKey, null);
    store.put('note:options', optionsKey, 'Draw a demonstration with the Demo tool first (or let the options learn from generated demonstrations).');
    return;
  }
  try {
    const demos = store.results.get('demos');
    optionsCancelled = false;
    $('options-cancelled').hidden = true;
    // Progress (goal groups solved) and Cancel appear when the stage takes a while.
    const t0 = performance.now();
    const onProgress = ({ done, total }) => {
      if (gen !== pipelineGen || performance.now() - t0 < 400) return;
      $('options-progress-wrap').hidden = false;
      $('options-progress').value = done / total;
      const secs = (performance.now() - t0) / 1000;
      const left = done ? (secs / done) * (total - done) : NaN;
      $('options-progress-text').textContent = `${done} / ${total} goal groups solved${Number.isFinite(left) && done < total ? ` · about ${Math.ceil(left)} s left` : ''}`;
    };
    let reply;
    try {
      reply = await latestOptions.run('learn-options', optionsRequest(snapshotState, demos?.key === demosKey ? demos.value?.demonstrations : []), { onProgress });
    } finally {
      if (gen === pipelineGen) $('options-progress-wrap').hidden = true;
    }
    const { result, ms } = reply;
    if (gen !== pipelineGen) return;
    hoverOption = null;
    const chosenCells = result.chosen ?? [];
    const chosen = chosenCells.map((cell) => `(${cell.join(',')})`).join(' ');
    const nClusters = result.clusters?.length ?? new Set((result.labels ?? []).filter((l) => l >= 0)).size;
    const noise = (result.labels ?? []).filter((l) => l < 0).length;
    const nCand = result.candidates.length;
    const plural = (k, word) => `${k} ${word}${k === 1 ? '' : 's'}`;
    const text = `${plural(nCand, 'candidate subgoal')} (greedy cover ${result.greedy_size}${result.exact_size != null ? `, exact cover ${result.exact_size}${result.proven_optimal ? ', proven optimal' : ', budget ran out'}` : ''}`
      + `${result.primitive_steps ? `; ${plural(result.primitive_steps, 'primitive step')}` : ''}) → DBSCAN: ${plural(nClusters, 'cluster')} + ${plural(noise, 'noise point')}`
      + `${noise ? (snapshotState.params.noise === 'singletons' ? ' (kept as singletons)' : ' (dropped)') : ''} → the top ${snapshotState.params.k} cluster${snapshotState.params.k === 1 ? '' : 's'} give ${chosenCells.length ? `L = ${chosen}` : 'no subgoal'} · ${ms.toFixed(0)} ms in a worker`;
    store.put('options', optionsKey, result);
    store.put('note:options', optionsKey, text);
  } catch (e) {
    if (e instanceof CancelledError) {
      if (optionsCancelled && gen === pipelineGen) {
        $('options-cancelled').hidden = false;
        store.put('note:options', optionsKey, 'Not learned: cancelled.');
      }
      return;
    }
    store.put('options', optionsKey, null);
    store.put('note:options', optionsKey, `Options could not be learned: ${pageWords(e.message)}`);
  }
}
function unreachableText(u) {
  const n = Array.isArray(u) ? u.length : Number(u) || 0;
  return n ? `; ${n} start${n > 1 ? 's' : ''} cannot reach the destination` : '';
}
$('json-options').onclick = () => {
  if (!pipe.options) { say('No learned options for this world yet: wait for the options card.'); return; }
  downloadText('options.json', JSON.stringify({ link: location.href, request: optionsRequest(state, pipe.demos?.demonstrations), result: pipe.options }, null, 1), 'application/json');
};

// ---------------------------------------------------------------- training
const chart = new LineChart($('chart'), $('chart-tip'));
let running = null;
function seriesOf(res) {
  return res.sets.map((s, i) => ({ name: s.name.replace(/\+/g, '∪'), key: s.name, colour: setColour(s.name, i), mean: s.mean, stderr: s.stderr, visible: true }));
}
/** The set of an experiment's results whose subgoals are each run's L: L, or A∪L where L was not run (they share them). */
function learnedSet(res) { return res.sets.find((x) => x.name === 'L') ?? res.sets.find((x) => x.name === 'A+L'); }
/** In how many runs a `subgoal_runs` list ([row, col, runs]) has the cell [r, c]. */
function runsAt(runs, [r, c]) { return runs.find(([gr, gc]) => gr === r && gc === c)?.[2] ?? 0; }
/** Draws an experiment's curves and summary (once per new result; renderCards greys them when out of date). */
function showResults(res) {
  draw();
  const series = seriesOf(res);
  chart.set(series, { log: state.params.log_scale, window: state.params.window });
  const legend = $('legend');
  legend.innerHTML = '';
  series.forEach((s) => {
    const b = document.createElement('button');
    b.type = 'button';
    b.setAttribute('aria-pressed', 'true');
    b.innerHTML = `<i style="background:${s.colour}"></i>${s.name}`;
    b.onclick = () => { s.visible = !s.visible; b.setAttribute('aria-pressed', String(s.visible)); chart.draw(); };
    legend.append(b);
  });
  // The core's summary lines (the `summary` stage, the same lines as the command line's
  // table): first/last = mean steps of the first/last `summary_episodes` episodes over
  // all runs, all = of every episode; the runs whose set held the destination.
  let sum;
  try {
    sum = JSON.parse(coreRun('summary', JSON.stringify({ results: { repetitions: res.repetitions, destination: res.destination, sets: res.sets.map(({ name, summary }) => ({ name, summary })) } })));
  } catch (e) {
    $('summary').tBodies[0].innerHTML = `<tr><td class="why">The summary could not be made: ${pageWords(e.message)}</td></tr>`;
    return;
  }
  const k = sum.summary_episodes ?? 20;
  const cols = [['first', `first ${k}`], ['last', `last ${k}`], ['all', 'all'], ['capped_fraction', 'capped'], ['mean_subgoals', 'subgoals'], ['destination_runs', 'dest.']];
  const thead = $('summary').tHead;
  const tbody = $('summary').tBodies[0];
  thead.innerHTML = `<tr><th>Set</th>${cols.map(([, h]) => `<th>${h}</th>`).join('')}</tr>`;
  const fmt = (key, v) => (key === 'capped_fraction' ? `${(100 * v).toFixed(v && v < 0.01 ? 2 : 0)} %` : fmtNum(v));
  const cell = (line, key) => {
    const runs = line.subgoal_runs;
    if (key === 'mean_subgoals') {
      // What the set held across the runs, most frequent first (e.g. what L learned).
      const top = runs.slice(0, 6).map(([r, c, n]) => `(${r},${c}) in ${n}`).join(', ');
      return `<td${top ? ` title="subgoals across the ${sum.repetitions} runs: ${top}${runs.length > 6 ? ', …' : ''}"` : ''}>${fmt(key, line[key])}</td>`;
    }
    if (key === 'destination_runs') {
      if (!runs.length || line.destination_runs == null) return '<td>–</td>';
      const n = line.destination_runs;
      return `<td title="runs whose set has the destination as a subgoal: ${n} of ${sum.repetitions}">${Math.round((100 * n) / sum.repetitions)} %</td>`;
    }
    return `<td>${fmt(key, line[key])}</td>`;
  };
  tbody.innerHTML = sum.lines.map((line, i) => `<tr><td><i class="sw" style="background:${setColour(line.set, i)}"></i> ${line.set.replace(/\+/g, '∪')}</td>${cols.map(([key]) => cell(line, key)).join('')}</tr>`).join('');
  $('summary-caption').textContent = `${res.repetitions} runs × ${res.episodes} episodes: mean steps per episode; capped = episodes cut at the cap; subgoals = mean number of subgoal options in the set (hover: which ones); dest. = runs in which the destination is one of them.`;
}
function fmtNum(v) {
  if (typeof v !== 'number') return v == null ? '–' : String(v);
  return Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2);
}

/** The first field a run reads (Workers included) whose typed value is not allowed, in words ('' when none). */
function fieldBlocking() {
  for (const f of invalidFields.values()) {
    if (['world', 'demos', 'options', 'train'].includes(f.group)) return `Fix ${f.message.replace(/^(\S[^]*?) must/, '$1: it must')} first.`;
  }
  return '';
}
/** Why each set cannot run now (setReasons, with the subgoals the options card shows). */
const setsWhy = () => setReasons(state, pipe.options ? (pipe.options.chosen ?? []).length : null);
/**
 * Why Train cannot start now, in the page's words ('' when it can): a field it needs
 * holds a value that is not allowed, or no ticked option set can run.
 */
function trainBlocked(why = setsWhy()) {
  if (!canTrain()) return 'The training stages are not in this build of the core.';
  const field = fieldBlocking();
  if (field) return field;
  const ticked = state.params.sets;
  if (!ticked.length) return 'Tick at least one option set.';
  if (ticked.every((x) => x in why)) return `No ticked set can run: ${ticked.map((x) => `${x.replace(/\+/g, '∪')}: ${why[x]}`).join('; ')}.`;
  return '';
}
/**
 * Brings every card in line with the store: each shows its current result, or its last
 * one greyed and marked out of date, or nothing. Called on every frame the page draws.
 */
function renderCards() {
  const note = (id, stage, pending) => {
    const el = $(id);
    const cur = store.current(`note:${stage}`);
    const old = store.stale(`note:${stage}`);
    el.classList.toggle('stale', cur == null && old != null);
    el.textContent = cur ?? (old != null ? `${pending} (out of date: ${old})` : pending);
  };
  note('demos-info', 'demos', 'Generating demonstrations for the world on screen…');
  note('options-info', 'options', 'Learning options for the world on screen…');
  // World card: states, and the cells that cannot reach the destination.
  const { unreachable, mask } = store.reach;
  const nStates = store.maps.cellOfState.length;
  const lostH = state.subgoals.filter(([r, c]) => !mask[r * state.width + c]);
  const warnings = [
    unreachable ? ` · ${unreachable} cannot reach the destination (grey, hatched): walled off from it` : '',
    lostH.length ? ` · ${lostH.length === 1 ? 'subgoal H' : `${lostH.length} H subgoals`} ${lostH.map(([r, c]) => `(${r},${c})`).join(' ')} cannot reach the destination: options to ${lostH.length === 1 ? 'it' : 'them'} never lead there` : '',
  ].filter(Boolean);
  const worldText = [`${state.width}×${state.height}, ${nStates} state${nStates === 1 ? '' : 's'}`, ...warnings];
  if (worldText.join('|') !== worldInfoShown) { // rebuilt only when it changes, not every frame
    worldInfoShown = worldText.join('|');
    $('world-info').replaceChildren(worldText[0], ...warnings.map((t) => Object.assign(document.createElement('b'), { className: 'warn', textContent: t })));
  }
  compare.tick();
  // Train card: which sets cannot run and why; whether Train can start.
  const why = setsWhy();
  for (const cb of document.querySelectorAll('input[data-multi=sets]')) {
    const reason = why[cb.value];
    cb.disabled = !!reason;
    cb.parentElement.classList.toggle('unavailable', !!reason);
    cb.parentElement.title = reason ? `${cb.value.replace(/\+/g, '∪')} cannot run: ${reason}` : SET_HELP[cb.value] ?? '';
  }
  const left = state.params.sets.filter((x) => x in why);
  $('sets-why').hidden = !left.length;
  $('sets-why').textContent = left.length ? `Left out of the run: ${[...new Set(left.map((x) => why[x]))].map((r) => `${left.filter((x) => why[x] === r).map((x) => x.replace(/\+/g, '∪')).join(' and ')} (${r})`).join('; ')}.` : '';
  const blocked = trainBlocked(why);
  $('train').disabled = !!running || !!blocked || !ready;
  $('train').title = !ready ? 'Loading the simulation core…' : blocked || 'Train every ticked set that can run';
  $('train-why').textContent = blocked;
  $('train-why').hidden = !blocked;
  // The paper view runs its own sets; with this page's settings it reads their fields.
  const paperBlocked = state.params.paper_switches ? fieldBlocking() : '';
  $('paper-quick').disabled = !!running || !has('paper-setups') || !!paperBlocked || !ready;
  $('paper-full').disabled = $('paper-quick').disabled;
  $('resize').disabled = invalidFields.has('size-w') || invalidFields.has('size-h');
  // The training's note (done / failed / cancelled) belongs to its inputs.
  if (!running) {
    const n = store.current('note:experiment');
    $('progress-text').textContent = n ?? '';
    if (n == null) $('progress').value = 0;
  }
  // Curves and summary: greyed with one button to recompute when out of date.
  const expStale = store.status('experiment') === 'stale';
  $('results-stale').hidden = !expStale;
  $('card-results').classList.toggle('stale', expStale);
  // The trained agent.
  const agent = store.current('agent');
  const agentStale = store.status('agent') === 'stale';
  $('agent-stale').hidden = !agentStale;
  $('agent-play').disabled = !agent;
  if (agent !== shownAgent) {
    shownAgent = agent;
    if (agent) agentLegend(agent); else $('agent-legend').innerHTML = '';
    if (!agent) { clearInterval(playTimer); pipe.agentStep = -1; }
  }
  if (pipe.agentStep < 0 && !agentBusy) {
    const n = store.current('note:agent');
    $('agent-info').textContent = n ?? (agentStale ? 'The world or a setting changed since this agent was trained.' : AGENT_HINT);
  }
}
const AGENT_HINT = 'Trains one agent of the chosen set (run 1 of the experiment above, same parameters); the greedy option in each state is then drawn on the grid, and an episode can be played.';
let shownAgent = null;
let worldInfoShown = '';
let agentBusy = false;
let ready = false;

function setRunning(on) {
  $('cancel').disabled = !on;
  $('paper-cancel').disabled = !on;
  $('agent-train').disabled = on;
  $('agent-cancel').disabled = !on;
  renderCards(); // Train and the paper's buttons
}
// Closing or reloading while a run is going asks first (the run would be lost).
let runStarted = 0;
window.addEventListener('beforeunload', (e) => {
  if (running && performance.now() - runStarted > 3000) { e.preventDefault(); e.returnValue = ''; }
});
const canTrain = () => has('experiment-slice') && has('experiment-merge');
function workers() {
  const n = Number($('workers').value);
  return Number.isInteger(n) && n >= 1 ? Math.min(n, 32) : navigator.hardwareConcurrency || 2;
}
const trainingFailed = (m) => fatal(`A training worker failed: ${m}`);
// The training workers, kept between runs so their wasm stays compiled and optimised
// (a fresh worker runs its first slices in V8's baseline code): made on the first run,
// made anew when the worker count changes or after a cancel, which has to end them.
let trainPool = null;
function trainingPool() {
  const n = workers();
  if (!trainPool || trainPool.length !== n || trainPool.some((w) => w.terminated)) {
    trainPool?.forEach((w) => w.terminate());
    trainPool = Array.from({ length: n }, () => new StageWorker(trainingFailed));
  }
  return trainPool;
}
function startExperiment(request, onProgress, pool) {
  const job = runExperiment(request, { workers: workers(), onProgress, onFatal: trainingFailed, pool });
  running = job;
  runStarted = performance.now();
  setRunning(true);
  return job.promise.finally(() => { running = null; setRunning(false); });
}
function progressText(done, total, eta) {
  return `${Math.floor(done)} / ${total} runs${done < total ? ` · about ${eta < 90 ? `${Math.ceil(eta)} s` : `${Math.ceil(eta / 60)} min`} left` : ' · merging'}`;
}
$('train').onclick = async () => {
  if (trainBlocked()) { renderCards(); return; }
  let req;
  let key;
  try {
    const shown = await shownSubgoals(state.params.sets);
    key = store.key('experiment');
    req = experimentRequest(state, shown);
  } catch (e) {
    store.put('note:experiment', store.key('experiment'), `Not started: ${pageWords(e.message)}`);
    return;
  }
  $('progress').value = 0;
  $('progress-text').textContent = `0 / ${req.repetitions} runs · starting ${Math.min(workers(), req.repetitions)} workers`;
  const t0 = performance.now();
  try {
    const res = await startExperiment(req, (done, total, eta) => { $('progress').value = done / total; $('progress-text').textContent = progressText(done, total, eta); }, trainingPool());
    $('progress').value = 1;
    const secs = (performance.now() - t0) / 1000;
    res.request = req;
    store.put('experiment', key, res);
    store.put('note:experiment', key, `${req.repetitions} / ${req.repetitions} runs · done in ${secs.toFixed(1)} s · ${rateText(totalSteps(res), secs)}`);
    showResults(res);
  } catch (e) {
    $('progress').value = 0;
    // A cancel is said about the page as it is now; a failure belongs to the run's inputs.
    if (e instanceof CancelledError) { store.put('note:experiment', store.key('experiment'), 'Cancelled'); return; }
    store.put('note:experiment', key, `Failed: ${pageWords(e.message)}`);
  }
};
$('cancel').onclick = () => running?.cancel();
$('stale-train').onclick = () => $('train').click();
$('agent-retrain').onclick = () => $('agent-train').click();
$('paper-cancel').onclick = () => running?.cancel();
$('csv').onclick = () => {
  const results = store.any('experiment');
  if (!results) { say('Train first: there are no curves yet.'); return; }
  const head = ['episode', ...results.sets.flatMap((s) => [`${s.name} mean`, `${s.name} stderr`])];
  const n = Math.max(...results.sets.map((s) => s.mean.length));
  const rows = [head.join(',')];
  for (let i = 0; i < n; i++) rows.push([i + 1, ...results.sets.flatMap((s) => [s.mean[i], s.stderr[i]])].join(','));
  downloadText('learning-curves.csv', rows.join('\n') + '\n', 'text/csv');
};
$('json-results').onclick = () => {
  const results = store.any('experiment');
  if (!results) { say('Train first: there are no results yet.'); return; }
  // The request is in the file, so results that are out of date still say what they are of.
  downloadText('results.json', JSON.stringify({ link: location.href, current: store.status('experiment') === 'current', ...results }, null, 1), 'application/json');
};
$('png-chart').onclick = () => download('learning-curves.png', chart.png());

// The trained agent (the `train` stage: repetition 0 of the same experiment): the
// greedy option per state as a tint, and one greedy episode played on the grid.
let playTimer = 0;
/** The trained agent belongs to the world it was trained in: an edit drops it. */
function clearAgent() {
  // The agent is the store's: an edit makes it out of date by itself; only its
  // playback belongs here.
  clearInterval(playTimer);
  pipe.agentStep = -1;
}
function fillAgentSets() {
  const sel = $('agent-set');
  const keep = sel.value || state.params.sets[0];
  sel.innerHTML = SET_NAMES.map((n) => `<option value="${n}">${n.replace(/\+/g, '∪')}</option>`).join('');
  sel.value = SET_NAMES.includes(keep) ? keep : state.params.sets[0];
}
function agentFrames(a) {
  return [...a.rollout, { cell: a.rollout_end.cell, option: null, end: true }];
}
function agentLegend(a) {
  const box = $('agent-legend');
  box.innerHTML = '';
  const prim = ['N', 'S', 'E', 'W'];
  const counts = new Map();
  for (const [, , g] of a.greedy) if (g != null) counts.set(g, (counts.get(g) ?? 0) + 1);
  const nPrim = [...counts].filter(([o]) => prim.includes(a.option_names[o])).reduce((x, [, n]) => x + n, 0);
  const items = [];
  if (a.option_names.some((n) => prim.includes(n))) items.push(['#ffffff', `arrow: a primitive move (${nPrim} states)`]);
  a.option_names.forEach((n, i) => { if (!prim.includes(n)) items.push([optionColour(n, i), `option ${n} (${counts.get(i) ?? 0} states)`]); });
  for (const [colour, label] of items) {
    const el = document.createElement('span');
    el.className = 'small';
    el.innerHTML = `<i style="background:${colour};outline:1px solid #98a2b3"></i>${label}`;
    box.append(el);
  }
}
$('agent-train').onclick = async () => {
  if (!has('train')) { say('The train stage is not in this build of the core yet.'); return; }
  const set = $('agent-set').value || state.params.sets[0];
  clearInterval(playTimer);
  $('agent-info').textContent = `Training one ${set.replace(/\+/g, '∪')} agent (${state.params.episodes} episodes)…`;
  $('agent-train').disabled = true;
  agentBusy = true;
  pipe.agentStep = -1;
  let key = store.key('agent', set);
  try {
    const shown = await shownSubgoals([set]);
    key = store.key('agent', set);
    const req = trainRequest(state, set, shown);
    // On a training worker, not the stage worker, so a long training can be cancelled
    // (which ends that worker) and does not hold up the other cards' stages.
    const w = trainingPool()[0];
    running = { cancel: () => w.terminate() };
    runStarted = performance.now();
    setRunning(true);
    const episodes = req.agent?.episodes ?? 0;
    const onProgress = (n) => { $('agent-info').textContent = `Training one ${set.replace(/\+/g, '∪')} agent: ${n} of ${episodes} episodes…`; };
    const { result, ms } = await w.call('train', req, { onProgress }).finally(() => { running = null; setRunning(false); });
    result.frames = agentFrames(result);
    pipe.agentStep = -1;
    store.put('agent', key, result, set);
    const steps = result.steps ?? [];
    const tail = steps.slice(-20);
    const mean = tail.reduce((x, y) => x + y, 0) / Math.max(1, tail.length);
    const cells = (result.subgoals ?? []).map(([r, c]) => `(${r},${c})`).join(' ') || 'none';
    const whose = set in SHOWN_SETS ? `L = the options shown: ${cells}`
      : set.includes('L') ? `run 1 of the experiment, whose own demonstrations gave L = ${cells}` : 'run 1 of the experiment';
    store.put('note:agent', key, `${result.set.replace(/\+/g, '∪')} (${whose}): ${steps.length} episodes, last ${tail.length} average ${mean.toFixed(1)} steps, ${result.capped} capped. Tint = the greedy option in each state · ${ms.toFixed(0)} ms in a worker`, set);
    $('layer-agent').checked = true;
    draw();
  } catch (e) {
    store.drop('agent');
    if (e instanceof CancelledError) store.put('note:agent', store.key('agent', set), 'Cancelled.', set);
    else store.put('note:agent', key, `Could not train: ${pageWords(e.message)}`, set);
  } finally {
    $('agent-train').disabled = !!running;
    agentBusy = false;
  }
};
$('agent-cancel').onclick = () => running?.cancel();
$('agent-play').onclick = () => {
  const a = pipe.agent;
  if (!a) return;
  clearInterval(playTimer);
  const frames = a.frames;
  pipe.agentStep = 0;
  const delay = Math.max(16, Math.min(150, 6000 / frames.length));
  const show = () => {
    const st = frames[pipe.agentStep];
    const what = st.end
      ? (a.rollout_end.reached ? 'reached the destination' : `stopped after ${a.rollout.length} steps without reaching it`)
      : st.option == null ? 'a random primitive move (no option can start here)'
        : ['N', 'S', 'E', 'W'].includes(a.option_names[st.option]) ? `the primitive move ${a.option_names[st.option]}` : `option ${a.option_names[st.option]}`;
    $('agent-info').textContent = `step ${Math.min(pipe.agentStep + 1, a.rollout.length)} / ${a.rollout.length} · ${what}`;
    draw();
  };
  show();
  playTimer = setInterval(() => {
    if (pipe.agentStep >= frames.length - 1) { clearInterval(playTimer); return; }
    pipe.agentStep++;
    show();
  }, delay);
};

// ---------------------------------------------------------------- the paper view
const paperCharts = [];
function buildPaper() {
  const box = $('paper-grid');
  box.innerHTML = '';
  for (const s of PAPER_SETUPS) {
    const item = document.createElement('article');
    item.className = 'paper-item';
    item.innerHTML = `<h3>Fig. ${s.figure}: ${s.flavour}, destination [${s.label}] (${s.destination.join(',')})</h3><div class="chart-wrap"><canvas aria-label="Figure ${s.figure} curves"></canvas><div class="chart-tip" hidden></div></div><div class="legend"></div><p class="claim"><b>Paper:</b> ${PAPER_CLAIMS[s.figure]}</p><p class="claim measured"></p><ul class="verdicts" aria-label="The paper's claims on this run"></ul>`;
    box.append(item);
    const c = new LineChart(item.querySelector('canvas'), item.querySelector('.chart-tip'), { compact: true });
    c.emptyText = 'Run the paper experiments';
    c.item = item;
    c.figure = s.figure;
    paperCharts.push(c);
  }
  const general = document.createElement('article');
  general.className = 'paper-item paper-general';
  general.innerHTML = '<h3>The general claims (end of §4.2 and §5)</h3><ul class="verdicts" aria-label="The paper\'s general claims on this run"><li class="muted">Judged when all six experiments have run.</li></ul>';
  box.append(general);
}
/**
 * The paper's claims judged on the run so far (the core's rules, `paper-verdicts`):
 * each figure's under its chart, the general ones below the six.
 */
async function showVerdicts() {
  if (!has('paper-verdicts') || !paperRun) return;
  const outcomes = paperRun.results.map((results, k) => ({ id: paperRun.setups[k].id, results }));
  let claims;
  try {
    ({ result: { claims } } = await stageWorker.call('paper-verdicts', { outcomes }));
  } catch (e) { say(`The claims could not be judged: ${pageWords(e.message)}`, 'error'); return; }
  const item = (c) => {
    const li = document.createElement('li');
    const v = document.createElement('b');
    v.className = `verdict v-${c.verdict.replace(/ /g, '-')}`;
    v.textContent = c.verdict;
    li.append(v, ` ${c.number}. ${c.claim} `);
    const why = document.createElement('span');
    why.className = 'muted small';
    why.textContent = c.verdict === 'not run' ? '' : `(${c.because})`;
    li.append(why);
    li.title = `Rule: ${c.rule}`;
    return li;
  };
  for (const c of paperCharts) {
    const ul = c.item.querySelector('.verdicts');
    ul.replaceChildren(...claims.filter((x) => x.figures.includes(c.figure) && x.verdict !== 'not run').map(item));
  }
  const general = claims.filter((x) => !x.figures.length);
  if (general.some((x) => x.verdict !== 'not run')) $('paper-grid').querySelector('.paper-general .verdicts').replaceChildren(...general.map(item));
}
/** The paper view's last run: its six requests and the results so far (tests read it). */
let paperRun = null;
async function runPaper(scale) {
  if (!has('paper-setups')) return;
  let setups;
  const change = paperChange(state, PAPER_SETUPS[0]?.sets ?? []);
  try {
    ({ result: setups } = await stageWorker.call('paper-setups', change ? { scale, change } : { scale }));
  } catch (e) { say(`The paper setups could not be loaded: ${e.message}`, 'error'); return; }
  const list = setups.setups;
  paperRun = { id: (paperRun?.id ?? 0) + 1, change, setups: list, requests: list.map((x) => x.request ?? x), results: [] };
  for (const c of paperCharts) c.item.querySelector('.verdicts').replaceChildren();
  const total = list.reduce((a, x) => a + (x.request ?? x).repetitions, 0);
  const t0 = performance.now();
  // The kept training workers for all six experiments: they stay warm (compiled,
  // optimised code) from one experiment to the next.
  await paperExperiments(list, total, t0, trainingPool());
}
async function paperExperiments(list, total, t0, pool) {
  let doneBefore = 0;
  for (let k = 0; k < list.length; k++) {
    const req = list[k].request ?? list[k];
    try {
      const res = await startExperiment(req, (done) => {
        const all = doneBefore + done;
        const el = (performance.now() - t0) / 1000;
        $('paper-progress').value = all / total;
        $('paper-progress-text').textContent = progressText(all, total, (el / all) * (total - all));
      }, pool);
      doneBefore += req.repetitions;
      paperRun.results.push(res);
      $('paper-json').disabled = false;
      const c = paperCharts[PAPER_SETUPS.findIndex((x) => x.figure === list[k].figure)] ?? paperCharts[k];
      const series = seriesOf(res);
      c.set(series, { log: state.params.log_scale, window: req.window ?? 20 });
      c.item.querySelector('.legend').innerHTML = series.map((s) => `<span class="small"><i style="background:${s.colour}"></i> ${s.name}</span>`).join(' ');
      const finals = res.sets.map((s) => `${s.name.replace(/\+/g, '∪')} ${fmtNum(s.summary.last)}`).join(', ');
      const how = state.params.paper_switches ? ", with this page's settings" : '';
      // Whether L holds the destination decides most of the paper's claims about L.
      const l = learnedSet(res);
      const held = l ? ` L held the destination in ${runsAt(l.summary.subgoal_runs, req.destination)} of ${res.repetitions} runs.` : '';
      c.item.querySelector('.measured').textContent = `Here (${res.repetitions} runs × ${res.episodes} episodes${how}), mean steps over the last ${res.sets[0]?.summary.summary_episodes ?? 20} episodes: ${finals}.${held}`;
      await showVerdicts();
    } catch (e) {
      if (!(e instanceof CancelledError)) say(`Paper experiment ${k + 1} failed: ${e.message}`, 'error');
      $('paper-progress-text').textContent = e instanceof CancelledError ? 'Cancelled' : 'Failed';
      return;
    }
  }
  $('paper-progress').value = 1;
  const secs = (performance.now() - t0) / 1000;
  const steps = paperRun.results.reduce((a, r) => a + totalSteps(r), 0);
  $('paper-progress-text').textContent = `${total} / ${total} runs · done in ${secs.toFixed(1)} s · ${rateText(steps, secs)}`;
}
$('paper-quick').onclick = () => runPaper('quick');
// The six requests and what each gave (as far as the run got), with the link.
$('paper-json').onclick = () => {
  if (!paperRun?.results.length) { say('Run the paper experiments first.'); return; }
  const runs = paperRun.results.map((result, k) => ({ id: paperRun.setups[k].id, figure: paperRun.setups[k].figure, request: paperRun.requests[k], result }));
  downloadText('paper-experiments.json', JSON.stringify({ link: location.href, change: paperRun.change, runs }, null, 1), 'application/json');
};
$('paper-full').onclick = () => {
  if (confirm('The full size is the paper\'s 200 runs × 3000 episodes for each of the six experiments: several minutes on all cores. Run it?')) runPaper('full');
};

// ---------------------------------------------------------------- link, download, offline
$('share').onclick = async () => {
  const url = `${location.origin}${location.pathname}#${encodeState(state)}`;
  history.replaceState(null, '', url);
  try {
    await navigator.clipboard.writeText(url);
    say(`Link copied (${url.length} characters). Opening it reproduces this experiment number for number.`);
  } catch {
    say(`Copy this link: ${url}`);
  }
};
function download(name, href) {
  const a = document.createElement('a');
  a.href = href;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
}
function downloadText(name, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  download(name, url);
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
window.addEventListener('hashchange', () => {
  if (location.hash.slice(1) === encodeState(state)) return;
  try {
    const next = decodeState(location.hash);
    if (!next) return;
    pushUndo(snapshot()); // the world before the link stays one Undo away
    Object.assign(state, next);
    worldReplaced();
    core.setDynamics(state.params);
    replan();
  } catch (e) {
    say(`This link could not be opened: ${e.message}. Your current work is unchanged.`, 'error');
  }
});
if ('serviceWorker' in navigator && location.protocol.startsWith('http')) {
  navigator.serviceWorker.register('./sw.js').catch(() => {});
}

// The article's "try this" links: page states, encoded like any shared link.
const TRIES = {
  paper: () => defaultState(),
  // A free hallway cell, the paper's [45] (its setup's destination, as the core reads it).
  hallway: () => ({ ...defaultState(), destination: PAPER_SETUPS.find((s) => s.label === '45').destination }),
  big: () => ({ ...presetState('four-rooms-pond', 32, 32), params: { ...defaultParams(), episodes: 300 } }),
  hand: () => { const s = defaultState(); Object.assign(s.params, { demo_use: 'both', sets: ['A', 'L', 'A+L', 'L shown'] }); return s; },
  strict: () => { const s = defaultState(); s.params.consistency = 'strict'; return s; },
};
function linkTries() {
  for (const a of document.querySelectorAll('[data-try]')) {
    a.href = `#${encodeState(TRIES[a.dataset.try]())}`;
    a.addEventListener('click', () => { setTimeout(() => $('grid').scrollIntoView({ behavior: 'smooth', block: 'center' }), 0); });
  }
}

// ---------------------------------------------------------------- start
buildControls();
linkTries();
buildPaper();
syncControls();
core.setDynamics(state.params);
replan();
updateUndoButtons();
setRunning(false);
if (!canTrain()) $('progress-text').textContent = 'The training stages (experiment-slice / experiment-merge) are not in this build of the core yet.';
if (!has('paper-setups')) $('paper-progress-text').textContent = 'The paper-setups stage is not in this build of the core yet.';
schedulePipeline();
stateChanged({ save: false });
// A link that shows a method on the grid opens the comparison card, which measures it.
if (state.params.method_view !== 'none') $('card-compare').open = true;
// A read-only window for the browser tests (tests/e2e) and the curious console user.
window.__playground = {
  stages: core.stages, get state() { return state; }, pipe, store,
  // For the tests: one click of a tool on a cell (the Space key's path), a frame drawn
  // now, and a hash of the grid canvas's pixels.
  paint: (t, r, c) => { strokeStart([r, c], t); strokeEnd(); },
  drawNow,
  pixelHash: () => fnv(ctx.getImageData(0, 0, canvas.width, canvas.height).data), get results() { return store.current('experiment'); }, stageWorker, encode: () => encodeState(state),
  requests, gridModel, compareRequests: () => requests.compareRequests(state, pipe.options ? (pipe.options.chosen ?? []).map(([r, c]) => [r, c]) : null, pipe.demos?.demonstrations ?? []), cellSize: () => geom?.s ?? 0,
  cellCentreCss: (r, c) => { const b = canvas.getBoundingClientRect(); return [geom.ox + (c + 0.5) * geom.s, geom.oy + (r + 0.5) * geom.s, b]; },
  chartSeries: () => chart.series.map((x) => ({ name: x.name, points: x.sm?.length ?? 0, finite: Array.from(x.sm ?? []).every(Number.isFinite) })),
  paperSeries: () => paperCharts.map((c) => c.series.map((x) => x.mean.length)),
  paperRun: () => paperRun,
  runningWorkers: () => StageWorker.live - 3 - (compareWorker ? 1 : 0), // all but the stage, options, plan and comparison workers
  keptWorkers: () => trainPool?.filter((w) => !w.terminated).length ?? 0,
  workerCount: workers, // the Workers field, or the cores
};
ready = true;
// A shared link opens with its world, demonstrations and options; its training is one
// click away (not run by itself: it may take minutes of someone else's machine).
if (openedFromLink) {
  const p = state.params;
  store.put('note:experiment', store.key('experiment'), `This link's experiment: press Train to reproduce its numbers (${p.repetitions} runs × ${p.episodes} episodes).`);
}
renderCards();
document.documentElement.dataset.ready = 'true';
