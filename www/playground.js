// The wiring: state, controls, editor, pipeline runs, link and autosave. The wasm World
// handle (main thread, for the live plan) lives in core.js; every other stage runs in a
// worker (pool.js). Views (gridview.js, chart.js) are given their data.

import { loadCore } from './core.js';
import * as requests from './requests.js';
import { PARAMS, BY_NAME, LIMITS, SET_NAMES, defaultParams, checkParam } from './schema.js';
import { encodeState, decodeState, LinkError, MOVES } from './codec.js';
import { stateMaps, demosRequest, optionsRequest, experimentRequest, trainRequest, asciiRows, SHOWN_SETS, paperChange } from './requests.js';
import { drawGrid, cellAt, layout, colourAt, PALETTE } from './gridview.js';
import { LineChart, totalSteps, rateText } from './chart.js';
import { StageWorker, LatestRunner, CancelledError, runExperiment } from './pool.js';
import { PAPER_SETUPS, PAPER_CLAIMS } from './paper.js';

const $ = (id) => document.getElementById(id);
const SAVE_KEY = 'options-playground/state';
const SET_COLOURS = { A: '#344054', H: '#7a2fd0', L: '#e4572e', R: '#98a2b3', 'A+H': '#1f77b4', 'A+L': '#2ca02c', 'A+R': '#bcbd22' };
// L and A∪L fixed to the options shown: lighter shades of L's and A∪L's colours.
Object.assign(SET_COLOURS, { 'L shown': '#f2a07b', 'A+L shown': '#8fd18f' });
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
function fatal(text) {
  $('fatal-text').textContent = text;
  $('fatal').hidden = false;
}
$('fatal-reload').onclick = () => location.reload();
window.addEventListener('error', (e) => fatal(`Unexpected error: ${e.message}`));
window.addEventListener('unhandledrejection', (e) => {
  if (e.reason instanceof CancelledError) { e.preventDefault(); return; }
  fatal(`Unexpected error: ${e.reason?.message ?? e.reason}`);
});

let core;
try {
  core = await loadCore();
} catch (e) {
  fatal(`The simulation core (WebAssembly) could not be loaded: ${e.message ?? e}. Is this page served over http(s)? Try reloading.`);
  throw e;
}
$('version').textContent = `Core ${core.version}; stages: ${core.stages.join(', ')}.`;
const has = (stage) => core.stages.includes(stage);

// ---------------------------------------------------------------- state
function presetState(name, width = 0, height = 0, seed = 0) {
  const g = core.presetGrid(name, width, height, seed);
  return { ...g, subgoals: name.startsWith('four-rooms') ? [[3, 6], [6, 2], [7, 9], [10, 6]] : [], handDemos: [] };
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
}
core.setWorld(state);
let maps = stateMaps(state);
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
const controls = new Map();
function buildControls() {
  for (const box of document.querySelectorAll('.params[data-group]')) {
    for (const p of PARAMS.filter((q) => q.group === box.dataset.group && !q.hidden)) {
      const id = `param-${p.name}`;
      const label = document.createElement('label');
      label.htmlFor = id;
      label.textContent = p.label;
      let input;
      let out = document.createElement('span');
      if (p.type === 'bool') {
        const wrap = document.createElement('label');
        wrap.className = 'check';
        input = document.createElement('input');
        input.type = 'checkbox';
        input.id = id;
        wrap.append(input, ` ${p.label}`);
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
          l.append(cb, ` ${o.replace('+', '∪')}`);
          wrap.append(l);
        }
        label.removeAttribute('for');
        box.append(label, wrap);
        input = wrap;
      } else {
        if (p.type === 'enum') {
          input = document.createElement('select');
          for (const o of p.options) input.append(new Option(o, o));
        } else {
          input = document.createElement('input');
          const slider = p.type === 'float' && p.max - p.min <= 1;
          input.type = slider ? 'range' : 'number';
          input.min = p.min;
          input.max = p.max;
          input.step = p.type === 'int' ? 1 : p.step ?? 'any';
          if (!slider) input.className = 'num wide';
          if (slider) out = document.createElement('output');
        }
        input.id = id;
        box.append(label, input, out);
      }
      controls.set(p.name, { p, input, out });
      const read = () => {
        if (p.type === 'bool') return input.checked;
        if (p.type === 'multi') return [...input.querySelectorAll('input:checked')].map((x) => x.value);
        if (p.type === 'enum') return input.value;
        return input.value === '' ? NaN : Number(input.value);
      };
      const apply = () => {
        try {
          const v = checkParam(p, read());
          input.removeAttribute?.('aria-invalid');
          state.params[p.name] = v;
          if (out.tagName === 'OUTPUT') out.textContent = formatParam(p, v);
          paramChanged(p);
        } catch (e) {
          input.setAttribute?.('aria-invalid', 'true');
          say(e.message, 'error');
        }
      };
      input.addEventListener(p.type === 'float' && input.type === 'range' ? 'input' : 'change', apply);
    }
  }
  for (const el of document.querySelectorAll('[data-param]')) {
    const p = BY_NAME[el.dataset.param];
    controls.set(p.name, { p, input: el, out: document.createElement('span') });
    el.addEventListener('change', () => { state.params[p.name] = el.checked; paramChanged(p); });
  }
}
function formatParam(p, v) {
  return p.type === 'float' ? (Math.abs(v) < 1 ? v.toFixed(3).replace(/0+$/, '').replace(/\.$/, '') : String(v)) : String(v);
}
function syncControls() {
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
  else if (p.group === 'view') draw();
}

// ---------------------------------------------------------------- the live plan and drawing
// Grids up to WORKER_PLAN_CELLS cells (32×32) are planned on the main thread, where
// value iteration takes well under a millisecond at 13×13, so painting shows the new
// values in the same frame. Bigger grids (128×128: ~70 ms per solve) are planned in a
// worker of their own, latest edit wins: the page keeps drawing the last values while
// the next ones are computed, and the main thread never blocks on a solve.
const WORKER_PLAN_CELLS = 32 * 32;
let plan = { values: null, optimal: null, info: null };
let planGen = 0;
const planWorker = new StageWorker((msg) => fatal(`The planning worker failed: ${msg}. It was restarted; your work is saved.`));
const latestPlan = new LatestRunner(planWorker);
function planText(i, ms, where) {
  return `${state.width}×${state.height}, ${i.n_states} states · value iteration: ${i.sweeps} sweeps, residual ${i.relative_residual.toExponential(1)} ${i.converged ? '(converged)' : '(NOT converged)'} · ${ms.toFixed(1)} ms${where}`;
}
function replan() {
  const gen = ++planGen;
  if (plan.values && plan.values.length !== state.width * state.height) plan = { values: null, optimal: null, info: null };
  if (state.width * state.height > WORKER_PLAN_CELLS) {
    const p = state.params;
    const size = `${state.width}×${state.height}`;
    $('plan-info').textContent = plan.info ? `${$('plan-info').textContent.replace(/ · planning…$/, '')} · planning…` : `${size} · planning…`;
    latestPlan.run('@plan', { map: asciiRows(state), dynamics: [p.p_intended, p.gamma, p.r_free, p.r_pond, p.r_dest] }).then(({ result, ms }) => {
      if (gen !== planGen) return;
      plan = result;
      $('plan-info').textContent = planText(result.info, ms, ' in a worker');
      draw();
    }, (e) => {
      if (e instanceof CancelledError || gen !== planGen) return;
      plan = { values: null, optimal: null, info: null };
      $('plan-info').textContent = `No plan: ${e.message}`;
      draw();
    });
    draw();
    return;
  }
  try {
    const t0 = performance.now();
    plan = core.plan();
    $('plan-info').textContent = planText(plan.info, performance.now() - t0, '');
  } catch (e) {
    plan = { values: null, optimal: null, info: null };
    $('plan-info').textContent = `No plan: ${e.message}`;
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
const pipe = { demos: null, options: null, agent: null, agentStep: -1, lRuns: null };

function draw() {
  if (frameQueued) return;
  frameQueued = true;
  requestAnimationFrame(() => { frameQueued = false; drawNow(); });
}

function cellsOfStates(states) { return states.map((s) => { const i = maps.cellOfState[s]; return [Math.floor(i / state.width), i % state.width]; }); }
function cellOf(s) { const i = maps.cellOfState[s]; return [Math.floor(i / state.width), i % state.width]; }

function gridModel() {
  const m = {
    width: state.width, height: state.height, cells: state.cells, destination: state.destination,
    values: plan.values, optimal: plan.optimal, subgoals: state.subgoals, hover, cursor, draft,
  };
  const o = pipe.options;
  const demoList = [];
  const generated = o?.demonstrations ?? pipe.demos?.demonstrations ?? [];
  if (state.params.demo_use !== 'hand') generated.forEach((d, k) => demoList.push({ states: d.states, final_state: d.final_state, colour: colourAt(k), hand: false }));
  state.handDemos.forEach((d, k) => demoList.push({ cellsDirect: demoCellsOf(d), colour: '#111', hand: true, k }));
  if (o?.demonstrations) {
    // learn-options returns the demonstrations it used (generated and hand-drawn, in order).
    demoList.length = 0;
    o.demonstrations.forEach((d, k) => demoList.push({ states: d.states, final_state: d.final_state, colour: colourAt(k), hand: false }));
  }
  m.demos = demoList.map((d, k) => {
    const cells = d.cellsDirect ?? cellsOfStates([...d.states, d.final_state]);
    const segs = o?.segments?.[k]?.map((sg) => ({ from: sg.start, to: Math.min(sg.end, cells.length - 1), colour: sg.subgoal == null ? '#98a2b3' : subgoalColour(sg.subgoal) }));
    return { cells, colour: d.colour, hand: d.hand, segments: segs };
  });
  if (o) {
    const candStates = o.candidates ?? [];
    m.candidates = candStates.map(cellOf);
    const labels = o.labels ?? [];
    const byCluster = new Map();
    candStates.forEach((s, i) => {
      const l = labels[i] ?? -1;
      if (l < 0) return;
      if (!byCluster.has(l)) byCluster.set(l, []);
      byCluster.get(l).push(cellOf(s));
    });
    m.clusters = [...byCluster].map(([l, cells]) => ({ cells, colour: colourAt(l) }));
    m.noise = candStates.filter((_, i) => (labels[i] ?? -1) < 0).map(cellOf);
    m.chosen = (o.chosen ?? []).map((s, i) => ({ cell: cellOf(s), colour: subgoalColour(s), label: `L${i + 1}` }));
  }
  if (hoverOption) m.optionPolicy = hoverOption;
  if (pipe.lRuns) m.lRuns = pipe.lRuns.runs.map(([r, c, n]) => ({ cell: [r, c], share: n / pipe.lRuns.reps }));
  const a = pipe.agent;
  if (a) {
    const option = new Int32Array(state.width * state.height).fill(-1);
    a.greedy.forEach((g, s) => { if (g != null && s < maps.cellOfState.length) option[maps.cellOfState[s]] = g; });
    m.greedy = { option, colours: a.option_names.map((n, i) => optionColour(n, i)), dirs: a.option_names.map((n) => ['N', 'S', 'E', 'W'].indexOf(n)) };
    if (pipe.agentStep >= 0 && a.frames?.[pipe.agentStep]) {
      const step = a.frames[pipe.agentStep];
      m.agent = cellOf(step.state);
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
function subgoalColour(s) {
  const chosen = pipe.options?.chosen ?? [];
  const i = chosen.indexOf(s);
  if (i >= 0) return colourAt(i);
  const cand = pipe.options?.candidates ?? [];
  const j = cand.indexOf(s);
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
  geom = drawGrid(ctx, w, h, gridModel(), show);
  updateReadout();
}
new ResizeObserver(draw).observe(canvas);
for (const id of ['layer-demos', 'layer-options', 'layer-agent', 'layer-lruns']) $(id).addEventListener('change', draw);

function updateReadout() {
  const at = hover ?? cursor;
  if (!at) { $('readout').innerHTML = '&nbsp;'; return; }
  const [r, c] = at;
  const i = r * state.width + c;
  const kind = ['free', 'wall', 'pond'][state.cells[i]];
  const s = maps.stateOfCell[i];
  const names = ['N', 'S', 'E', 'W'];
  let text = `(${r},${c}) ${r === state.destination[0] && c === state.destination[1] ? 'destination' : kind}`;
  if (s >= 0) text += ` · state ${s}`;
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
  maps = stateMaps(state);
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
      state.cells[i] = 0;
      state.destination = [r, c];
      changed = true;
    }
  } else if (t === 'subgoal' && first) {
    if (isWall([r, c])) { say('A subgoal must be on a free or pond cell.'); return false; }
    const k = state.subgoals.findIndex(([a, b]) => a === r && b === c);
    if (k >= 0) state.subgoals.splice(k, 1); else if (state.subgoals.length < LIMITS.maxSubgoals) state.subgoals.push([r, c]);
    changed = true;
  }
  if (changed && code !== undefined && code !== state.cells[i]) maps = stateMaps(state);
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
    maps = stateMaps(state);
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
  const s = maps.stateOfCell[at[0] * state.width + at[1]];
  for (const [setName, list] of Object.entries(o.options)) {
    const k = (list ?? []).findIndex((opt) => opt.subgoal === s);
    if (k < 0) continue;
    const opt = list[k];
    const policy = new Uint8Array(state.width * state.height).fill(255);
    opt.policy.forEach((a, st) => { if (st < maps.cellOfState.length) policy[maps.cellOfState[st]] = a; });
    const ci = (o.chosen ?? []).indexOf(s);
    hoverOption = { policy, colour: subgoalColour(s), label: `${setName}${k + 1} → (${at[0]},${at[1]})`, set: setName };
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
  try {
    if (v.startsWith('paper:')) {
      const [, flavour, label] = v.split(':');
      const setup = PAPER_SETUPS.find((s) => s.flavour === flavour && s.label === label);
      const next = presetState(`four-rooms-${flavour}`);
      next.destination = setup.destination;
      next.cells[setup.destination[0] * 13 + setup.destination[1]] = 0;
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
  if (!Number.isInteger(w) || !Number.isInteger(h) || w < LIMITS.minSide || h < LIMITS.minSide || w > LIMITS.maxSide || h > LIMITS.maxSide) {
    say(`Width and height must be whole numbers from ${LIMITS.minSide} to ${LIMITS.maxSide}.`, 'error');
    return;
  }
  try {
    const before = snapshot();
    if (state.params.preset === 'maze' || state.params.preset === 'open-room') {
      Object.assign(state, presetState(state.params.preset, w, h, state.params.maze_seed));
    } else {
      core.resize(w, h);
      Object.assign(state, core.gridState());
      state.subgoals = state.subgoals.filter(([r, c]) => r < h && c < w && state.cells[r * w + c] !== 1);
      state.handDemos = state.handDemos.filter((d) => demoCellsOf(d).every(([r, c]) => r < h && c < w));
      state.params.preset = 'custom';
    }
    pushUndo(before);
    worldReplaced();
    userEdited();
  } catch (e) { say(e.message, 'error'); syncControls(); }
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
const latestOptions = new LatestRunner(stageWorker);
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
  return pipe.options ? (pipe.options.chosen ?? []).map((s) => cellOf(s)) : null;
}
/** With the random-tie expert: in how many states its optimal moves tie (none at the
 * paper's p = 2/3 in four rooms, so the switch then changes nothing). */
function tiesText(st) {
  if (st.params.demo_ties !== 'random' || !plan.optimal) return '';
  const d = st.destination[0] * st.width + st.destination[1];
  let n = 0;
  plan.optimal.forEach((m, i) => { if (i !== d && m & (m - 1)) n++; });
  return n ? ` · the expert's moves tie in ${n} states` : ' · no state has tied moves here, so random ties change nothing';
}
async function runPipelineStages(gen) {
  pipelinePending = false;
  const snapshotState = cloneState(state);
  $('demos-info').textContent = 'Generating…';
  try {
    const { result, ms } = await latestDemos.run('demos', demosRequest(snapshotState));
    if (gen !== pipelineGen) return;
    pipe.demos = result;
    const lengths = result.demonstrations.map((d) => d.actions.length);
    $('demos-info').textContent = `${lengths.length} demonstrations, ${lengths.join(' + ')} = ${lengths.reduce((a, b) => a + b, 0)} steps${unreachableText(result.unreachable)} · ${ms.toFixed(0)} ms in a worker` + (state.handDemos.length ? ` · ${state.handDemos.length} hand-drawn` : '') + tiesText(snapshotState);
    draw();
  } catch (e) {
    if (e instanceof CancelledError) return;
    pipe.demos = null;
    $('demos-info').textContent = `No demonstrations: ${e.message}`;
    draw();
    return;
  }
  if (!has('learn-options')) {
    $('options-info').textContent = 'The options stage (learn-options) is not in this build of the core yet.';
    return;
  }
  if (state.params.demo_use === 'hand' && !state.handDemos.length) {
    pipe.options = null;
    $('options-info').textContent = 'Draw a demonstration with the Demo tool first (or let the options learn from generated demonstrations).';
    draw();
    return;
  }
  $('options-info').textContent = 'Learning options…';
  try {
    const { result, ms } = await latestOptions.run('learn-options', optionsRequest(snapshotState, pipe.demos?.demonstrations));
    if (gen !== pipelineGen) return;
    pipe.options = result;
    hoverOption = null;
    const chosen = (result.chosen ?? []).map((s) => `(${cellOf(s).join(',')})`).join(' ');
    const nClusters = result.clusters?.length ?? new Set((result.labels ?? []).filter((l) => l >= 0)).size;
    const noise = (result.labels ?? []).filter((l) => l < 0).length;
    $('options-info').innerHTML = '';
    $('options-info').append(
      `${result.candidates.length} candidate subgoals L (greedy cover ${result.greedy_size}${result.exact_size != null ? `, exact cover ${result.exact_size}${result.proven_optimal ? ', proven optimal' : ', budget ran out'}` : ''}`
      + `${result.primitive_steps ? `; ${result.primitive_steps} primitive steps` : ''}) → DBSCAN: ${nClusters} cluster${nClusters === 1 ? '' : 's'} + ${noise} noise point${noise === 1 ? '' : 's'}`
      + `${noise ? (state.params.noise === 'singletons' ? ' (kept as singletons)' : ' (dropped)') : ''} → top ${state.params.k} chosen: ${chosen || 'none'} · ${ms.toFixed(0)} ms in a worker`,
    );
    draw();
  } catch (e) {
    if (e instanceof CancelledError) return;
    pipe.options = null;
    $('options-info').textContent = `Options could not be learned: ${e.message}`;
    draw();
  }
}
function unreachableText(u) {
  const n = Array.isArray(u) ? u.length : Number(u) || 0;
  return n ? `; ${n} start${n > 1 ? 's' : ''} cannot reach the destination` : '';
}
$('json-options').onclick = () => {
  if (!pipe.options) { say('No learned options yet.'); return; }
  downloadText('options.json', JSON.stringify({ link: location.href, request: optionsRequest(state, pipe.demos?.demonstrations), result: pipe.options }, null, 1), 'application/json');
};

// ---------------------------------------------------------------- training
const chart = new LineChart($('chart'), $('chart-tip'));
let results = null;
let running = null;
function seriesOf(res) {
  return res.sets.map((s, i) => ({ name: s.name.replace(/\+/g, '∪'), key: s.name, colour: setColour(s.name, i), mean: s.mean, stderr: s.stderr, visible: true }));
}
/** The set of an experiment's results whose subgoals are each run's L: L, or A∪L where L was not run (they share them). */
function learnedSet(res) { return res.sets.find((x) => x.name === 'L') ?? res.sets.find((x) => x.name === 'A+L'); }
/** In how many runs a `subgoal_runs` list ([row, col, runs]) has the cell [r, c]. */
function runsAt(runs, [r, c]) { return runs.find(([gr, gc]) => gr === r && gc === c)?.[2] ?? 0; }
function showResults(res) {
  results = res;
  // What L was across the runs, for the grid's "L across runs" layer (until the world changes).
  const l = learnedSet(res);
  pipe.lRuns = l ? { set: l.name, reps: res.repetitions, runs: l.summary.subgoal_runs } : null;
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
  // The core's summary: first/last = mean steps of the first/last `summary_episodes`
  // episodes over all runs, all = of every episode.
  const k = res.sets[0]?.summary.summary_episodes ?? 20;
  const cols = [['first', `first ${k}`], ['last', `last ${k}`], ['all', 'all'], ['capped_fraction', 'capped'], ['mean_subgoals', 'subgoals'], ['destination', 'dest.']];
  const thead = $('summary').tHead;
  const tbody = $('summary').tBodies[0];
  thead.innerHTML = `<tr><th>Set</th>${cols.map(([, h]) => `<th>${h}</th>`).join('')}</tr>`;
  const fmt = (key, v) => (key === 'capped_fraction' ? `${(100 * v).toFixed(v && v < 0.01 ? 2 : 0)} %` : fmtNum(v));
  const cell = (s, key) => {
    const runs = s.summary.subgoal_runs;
    if (key === 'mean_subgoals') {
      // What the set held across the runs, most frequent first (e.g. what L learned).
      const top = runs.slice(0, 6).map(([r, c, n]) => `(${r},${c}) in ${n}`).join(', ');
      return `<td${top ? ` title="subgoals across the ${res.repetitions} runs: ${top}${runs.length > 6 ? ', …' : ''}"` : ''}>${fmt(key, s.summary[key])}</td>`;
    }
    if (key === 'destination') {
      if (!runs.length) return '<td>–</td>';
      const n = runsAt(runs, res.destination);
      return `<td title="runs whose set has the destination as a subgoal: ${n} of ${res.repetitions}">${Math.round((100 * n) / res.repetitions)} %</td>`;
    }
    return `<td>${fmt(key, s.summary[key])}</td>`;
  };
  tbody.innerHTML = res.sets.map((s, i) => `<tr><td><i class="sw" style="background:${setColour(s.name, i)}"></i> ${s.name.replace(/\+/g, '∪')}</td>${cols.map(([key]) => cell(s, key)).join('')}</tr>`).join('');
  $('summary-caption').textContent = `${res.repetitions} runs × ${res.episodes} episodes: mean steps per episode; capped = episodes cut at the cap; subgoals = mean number of subgoal options in the set (hover: which ones); dest. = runs in which the destination is one of them.`;
}
function fmtNum(v) {
  if (typeof v !== 'number') return v == null ? '–' : String(v);
  return Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(2);
}

function setRunning(on) {
  $('train').disabled = on || !canTrain();
  $('cancel').disabled = !on;
  $('paper-quick').disabled = on || !has('paper-setups');
  $('paper-full').disabled = on || !has('paper-setups');
  $('paper-cancel').disabled = !on;
  $('agent-train').disabled = on;
  $('agent-cancel').disabled = !on;
}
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
  setRunning(true);
  return job.promise.finally(() => { running = null; setRunning(false); });
}
function progressText(done, total, eta) {
  return `${Math.floor(done)} / ${total} runs${done < total ? ` · about ${eta < 90 ? `${Math.ceil(eta)} s` : `${Math.ceil(eta / 60)} min`} left` : ' · merging'}`;
}
$('train').onclick = async () => {
  let req;
  try {
    req = experimentRequest(state, await shownSubgoals(state.params.sets));
  } catch (e) {
    $('progress-text').textContent = `Not started: ${e.message}`;
    say(e.message, 'error');
    return;
  }
  $('progress').value = 0;
  $('progress-text').textContent = `0 / ${req.repetitions} runs · starting ${Math.min(workers(), req.repetitions)} workers`;
  const t0 = performance.now();
  try {
    const res = await startExperiment(req, (done, total, eta) => { $('progress').value = done / total; $('progress-text').textContent = progressText(done, total, eta); }, trainingPool());
    $('progress').value = 1;
    const secs = (performance.now() - t0) / 1000;
    $('progress-text').textContent = `${req.repetitions} / ${req.repetitions} runs · done in ${secs.toFixed(1)} s · ${rateText(totalSteps(res), secs)}`;
    res.request = req;
    showResults(res);
  } catch (e) {
    if (e instanceof CancelledError) { $('progress-text').textContent = 'Cancelled'; return; }
    $('progress-text').textContent = `Failed: ${e.message}`;
    say(`Training failed: ${e.message}`, 'error');
  }
};
$('cancel').onclick = () => running?.cancel();
$('paper-cancel').onclick = () => running?.cancel();
$('csv').onclick = () => {
  if (!results) { say('Train first: there are no curves yet.'); return; }
  const head = ['episode', ...results.sets.flatMap((s) => [`${s.name} mean`, `${s.name} stderr`])];
  const n = Math.max(...results.sets.map((s) => s.mean.length));
  const rows = [head.join(',')];
  for (let i = 0; i < n; i++) rows.push([i + 1, ...results.sets.flatMap((s) => [s.mean[i], s.stderr[i]])].join(','));
  downloadText('learning-curves.csv', rows.join('\n') + '\n', 'text/csv');
};
$('json-results').onclick = () => {
  if (!results) { say('Train first: there are no results yet.'); return; }
  downloadText('results.json', JSON.stringify({ link: location.href, ...results }, null, 1), 'application/json');
};
$('png-chart').onclick = () => download('learning-curves.png', chart.png());

// The trained agent (the `train` stage: repetition 0 of the same experiment): the
// greedy option per state as a tint, and one greedy episode played on the grid.
let playTimer = 0;
/** The trained agent belongs to the world it was trained in: an edit drops it. */
function clearAgent() {
  if (pipe.lRuns) { pipe.lRuns = null; draw(); } // the runs' L, too, belongs to the old world
  if (!pipe.agent) return;
  clearInterval(playTimer);
  pipe.agent = null;
  pipe.agentStep = -1;
  $('agent-play').disabled = true;
  $('agent-legend').innerHTML = '';
  $('agent-info').textContent = 'The world changed: train the agent again to see its greedy policy here.';
}
function fillAgentSets() {
  const sel = $('agent-set');
  const keep = sel.value || state.params.sets[0];
  sel.innerHTML = SET_NAMES.map((n) => `<option value="${n}">${n.replace(/\+/g, '∪')}</option>`).join('');
  sel.value = SET_NAMES.includes(keep) ? keep : state.params.sets[0];
}
function agentFrames(a) {
  return [...a.rollout, { state: a.rollout_end.state, option: null, end: true }];
}
function agentLegend(a) {
  const box = $('agent-legend');
  box.innerHTML = '';
  const prim = ['N', 'S', 'E', 'W'];
  const counts = new Map();
  for (const g of a.greedy) if (g != null) counts.set(g, (counts.get(g) ?? 0) + 1);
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
  try {
    const req = trainRequest(state, set, await shownSubgoals([set]));
    // On a training worker, not the stage worker, so a long training can be cancelled
    // (which ends that worker) and does not hold up the other cards' stages.
    const w = trainingPool()[0];
    running = { cancel: () => w.terminate() };
    setRunning(true);
    const episodes = req.agent?.episodes ?? 0;
    const onProgress = (n) => { $('agent-info').textContent = `Training one ${set.replace(/\+/g, '∪')} agent: ${n} of ${episodes} episodes…`; };
    const { result, ms } = await w.call('train', req, { onProgress }).finally(() => { running = null; setRunning(false); });
    pipe.agent = result;
    pipe.agent.frames = agentFrames(result);
    pipe.agentStep = -1;
    $('agent-play').disabled = false;
    const steps = result.steps ?? [];
    const tail = steps.slice(-20);
    const mean = tail.reduce((x, y) => x + y, 0) / Math.max(1, tail.length);
    const cells = (result.subgoals ?? []).map(([r, c]) => `(${r},${c})`).join(' ') || 'none';
    const whose = set in SHOWN_SETS ? `L = the options shown: ${cells}`
      : set.includes('L') ? `run 1 of the experiment, whose own demonstrations gave L = ${cells}` : 'run 1 of the experiment';
    $('agent-info').textContent = `${result.set.replace(/\+/g, '∪')} (${whose}): ${steps.length} episodes, last ${tail.length} average ${mean.toFixed(1)} steps, ${result.capped} capped. Tint = the greedy option in each state · ${ms.toFixed(0)} ms in a worker`;
    agentLegend(result);
    $('layer-agent').checked = true;
    draw();
  } catch (e) {
    $('agent-info').textContent = e instanceof CancelledError ? 'Cancelled.' : `Could not train: ${e.message}`;
  } finally {
    $('agent-train').disabled = !!running;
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
      : st.option == null ? 'a random primitive move (no option can start here)' : `option ${a.option_names[st.option]}`;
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
    item.innerHTML = `<h3>Fig. ${s.figure}: ${s.flavour}, destination [${s.label}] (${s.destination.join(',')})</h3><div class="chart-wrap"><canvas aria-label="Figure ${s.figure} curves"></canvas><div class="chart-tip" hidden></div></div><div class="legend"></div><p class="claim"><b>Paper:</b> ${PAPER_CLAIMS[s.figure]}</p><p class="claim measured"></p>`;
    box.append(item);
    const c = new LineChart(item.querySelector('canvas'), item.querySelector('.chart-tip'), { compact: true });
    c.emptyText = 'Run the paper experiments';
    c.item = item;
    paperCharts.push(c);
  }
}
/** The paper view's last run: its six requests and the results so far (tests read it). */
let paperRun = null;
async function runPaper(scale) {
  if (!has('paper-setups')) return;
  let setups;
  const change = paperChange(state);
  try {
    ({ result: setups } = await stageWorker.call('paper-setups', change ? { scale, change } : { scale }));
  } catch (e) { say(`The paper setups could not be loaded: ${e.message}`, 'error'); return; }
  const list = setups.setups;
  paperRun = { id: (paperRun?.id ?? 0) + 1, change, setups: list, requests: list.map((x) => x.request ?? x), results: [] };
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

// ---------------------------------------------------------------- start
buildControls();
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
// A read-only window for the browser tests (tests/e2e) and the curious console user.
window.__playground = {
  get state() { return state; }, pipe, get results() { return results; }, stageWorker, encode: () => encodeState(state),
  requests, gridModel, cellSize: () => geom?.s ?? 0,
  cellCentreCss: (r, c) => { const b = canvas.getBoundingClientRect(); return [geom.ox + (c + 0.5) * geom.s, geom.oy + (r + 0.5) * geom.s, b]; },
  chartSeries: () => chart.series.map((x) => ({ name: x.name, points: x.sm?.length ?? 0, finite: Array.from(x.sm ?? []).every(Number.isFinite) })),
  paperSeries: () => paperCharts.map((c) => c.series.map((x) => x.mean.length)),
  paperRun: () => paperRun,
  runningWorkers: () => StageWorker.live - 2, // all but the stage and the plan worker
  keptWorkers: () => trainPool?.filter((w) => !w.terminated).length ?? 0,
  workerCount: workers, // the Workers field, or the cores
};
document.documentElement.dataset.ready = 'true';
