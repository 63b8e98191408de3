// The grid on screen: what it draws (the model of the current results, `model`), when
// (one frame per animation frame at most), its legend, its text summary and the readout
// under it. Only results of the world on screen are drawn (store.current); state-id data
// is therefore never drawn on a grid with another numbering.
import { $, setText } from './dom.js';
import { gridPainter, cellAt } from './gridview.js';
import { colourAt } from './colours.js';
import { legendItems } from './legend.js';
import { demoCells } from './requests.js';
import { fnv } from './store.js';
import { setLabel } from './schema.js';
import { runsAt, learnedSet } from './results.js';

// Subgoal options of a trained agent: distinct colours, in option order (no greys, so a
// filled cell never looks like a wall or a primitive move).
const OPTION_COLOURS = ['#e4572e', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#d62728', '#8c564b', '#e377c2', '#bcbd22'];
/** The colour of a trained agent's option `name`, the i-th of its options (`actions`: the primitives' names). */
export function optionColour(name, i, actions) {
  if (actions.includes(name)) return '#1d2433';
  return OPTION_COLOURS[Math.max(0, i - 4) % OPTION_COLOURS.length];
}

// Results name states by their cells ([row, col]); a result drawn is current, so its
// cells are this world's.
export const sameCell = (a, b) => a != null && b != null && a[0] === b[0] && a[1] === b[1];
const indexOfCell = (list, cell) => (list ?? []).findIndex((x) => sameCell(x, cell));

/** The grid view; owns the canvas, its painter, the last frame's geometry and legend. */
export function createView(app) {
  const { store, state } = app;
  const { actions } = app.table;
  const canvas = $('grid');
  const ctx = canvas.getContext('2d');
  let painter = gridPainter();
  let geom = null;
  let queued = false;
  let legendHtml = '';
  // The canvas's css size, as the ResizeObserver last gave it (reading clientWidth in a
  // frame would lay the page out there, before the frame's own layout).
  let cssSize = null;

  /** The subgoals the options card shows, as [row, col], or null while none are learned. */
  const shown = () => { const o = store.current('options'); return o ? (o.chosen ?? []).map(([r, c]) => [r, c]) : null; };
  /** What L was across the runs of the current training: {set, reps, runs}. */
  function lRuns() {
    const res = store.current('experiment');
    const l = res && learnedSet(res);
    return l ? { set: l.name, reps: res.repetitions, runs: l.summary.subgoal_runs } : null;
  }
  function subgoalColour(cell) {
    const o = store.current('options');
    const chosen = o?.chosen ?? [];
    const i = indexOfCell(chosen, cell);
    if (i >= 0) return colourAt(i);
    const j = indexOfCell(o?.candidates, cell);
    return colourAt(j >= 0 ? j + chosen.length : 0);
  }

  function draw() {
    if (queued) return;
    queued = true;
    requestAnimationFrame(() => { queued = false; drawNow(); });
  }

  /** The test goals the grid marks: {testGoals, switchGoal, testDrawn}. */
  function testGoalMarks() {
    const p = state.params;
    const drawn = p.protocol !== 'same-task' && p.goals_from === 'drawn';
    const res = store.current('experiment');
    // Drawn: the cells the current results drew (the switch's one new goal, or the
    // held-out goals); none before a run.
    const ran = p.protocol === 'switch' ? (res?.switch_goal ? [res.switch_goal] : []) : (res?.goals ?? []).map((g) => g.destination);
    const goals = drawn ? ran : state.testGoals;
    return { testGoals: goals, switchGoal: p.protocol === 'switch', testDrawn: drawn };
  }

  /** What the grid draws now, from the current results (gridview.js's model). */
  function model() {
    // The values of the world before an edit stay, washed out, while a big grid's new
    // plan is computed.
    const stalePlan = store.stale('plan');
    const plan = store.current('plan') ?? (stalePlan?.values?.length === state.width * state.height ? { ...stalePlan, optimal: null, stale: true } : app.plan.current());
    const ed = app.editor.marks();
    const m = {
      width: state.width, height: state.height, cells: state.cells, destination: state.destination,
      values: plan.values, optimal: plan.optimal, valuesStale: plan.stale, reach: store.reach.mask, subgoals: state.subgoals, ...ed,
      // Cells other than the destination that reach it (none: it is walled in).
      reaching: store.maps.cellOfState.length - store.reach.unreachable - 1,
      unreachable: store.reach.unreachable,
      // The picked test goals (under every protocol: the tool shows what it picked), or
      // with New goals drawn the held-out goals the current results drew (none before).
      ...testGoalMarks(),
      waypoints: state.waypoints,
    };
    const o = store.current('options');
    const demoList = [];
    if (o?.demonstrations) {
      // learn-options returns the demonstrations it used (generated and hand-drawn, in order).
      o.demonstrations.forEach((d, k) => demoList.push({ cells: d.cells, colour: colourAt(k), hand: false }));
    } else {
      if (state.params.demo_use !== 'hand') (store.current('demos')?.demonstrations ?? []).forEach((d, k) => demoList.push({ cells: d.cells, colour: colourAt(k), hand: false }));
      state.handDemos.forEach((d) => demoList.push({ cells: demoCells(app.table, d), colour: '#111', hand: true }));
    }
    m.demos = demoList.map((d, k) => {
      const segs = o?.segments?.[k]?.map((sg) => ({ from: sg.start, to: Math.min(sg.end, d.cells.length - 1), colour: sg.subgoal == null ? '#98a2b3' : subgoalColour(sg.subgoal) }));
      return { cells: d.cells, colour: d.colour, hand: d.hand, segments: segs };
    });
    if (o) {
      const cand = o.candidates ?? [];
      const labels = o.labels ?? [];
      const byCluster = new Map();
      cand.forEach((cell, i) => {
        const l = labels[i] ?? -1;
        if (l < 0) return;
        if (!byCluster.has(l)) byCluster.set(l, []);
        byCluster.get(l).push(cell);
      });
      m.candidates = cand;
      m.clusters = [...byCluster].map(([l, cells]) => ({ cells, colour: colourAt(l) }));
      m.noise = cand.filter((_, i) => (labels[i] ?? -1) < 0);
      m.chosen = (o.chosen ?? []).map((cell, i) => ({ cell, colour: subgoalColour(cell), label: `L${i + 1}` }));
    }
    m.method = app.compare.overlay();
    const runs = lRuns();
    if (runs) m.lRuns = runs.runs.map(([r, c, n]) => ({ cell: [r, c], share: n / runs.reps }));
    const a = store.current('agent');
    if (a) {
      // The agent's results name cells ([row, col, option]); it is current, so of this world.
      const option = new Int32Array(state.width * state.height).fill(-1);
      for (const [r, c, g] of a.greedy) if (g != null && r < state.height && c < state.width) option[r * state.width + c] = g;
      m.greedy = { option, colours: a.option_names.map((n, i) => optionColour(n, i, actions)), dirs: a.option_names.map((n) => actions.indexOf(n)) };
      const step = a.frames?.[app.agent.step()];
      if (step) {
        m.agent = step.cell;
        m.agentColour = step.option == null ? '#111' : optionColour(a.option_names[step.option], step.option, actions);
      }
    }
    return m;
  }

  function drawNow() {
    const dpr = window.devicePixelRatio || 1;
    cssSize ??= { w: canvas.clientWidth, h: canvas.clientHeight };
    const { w, h } = cssSize;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) { canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr); }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const show = {
      values: state.params.show_values, arrows: state.params.show_arrows, demos: $('layer-demos').checked,
      options: $('layer-options').checked, agent: $('layer-agent').checked, lruns: $('layer-lruns').checked,
      // The waypoints' painter and legend entry, from their module (loaded when the first is picked).
      ...app.pipeline?.waypointMarks(),
    };
    const m = model();
    geom = painter.draw(ctx, w, h, m, show);
    legend(m, show, geom.valueRange);
    readout();
    app.render();
  }

  function legend(m, show, valueRange) {
    const html = legendItems(m, show, valueRange).map((x) => `<span class="legend-item">${x.icon}${x.text}</span>`).join('');
    if (html !== legendHtml) { legendHtml = html; $('grid-legend').innerHTML = html; }
    // The canvas's text alternative: what is on the grid, in words.
    const o = store.current('options');
    const demos = store.current('demos');
    const chosen = o ? (o.chosen ?? []).map((cell) => `(${cell.join(',')})`).join(' ') : '';
    const text = `${state.width} by ${state.height} grid world, destination at (${state.destination.join(',')}); `
      + `${store.maps.cellOfState.length} states${store.reach.unreachable ? `, ${store.reach.unreachable} of them cannot reach the destination` : ''}; `
      + `${state.subgoals.length} hand-made subgoals H${state.subgoals.length ? ` at ${state.subgoals.map((x) => `(${x.join(',')})`).join(' ')}` : ''}; `
      + `${demos ? `${demos.demonstrations.length} demonstrations` : 'demonstrations being computed'}; `
      + `${o ? `learned subgoals L: ${chosen || 'none'}` : 'options being learned'}.`;
    setText($('grid-summary'), text);
  }

  function readout() {
    const { at, hoverOption } = app.editor.pointed();
    if (!at) { setText($('readout'), '\u00a0'); return; }
    const [r, c] = at;
    const i = r * state.width + c;
    const s = store.maps.stateOfCell[i];
    let text = `(${r},${c}) ${sameCell(at, state.destination) ? 'destination' : ['free', 'wall', 'pond'][state.cells[i]]}`;
    if (s >= 0) text += ` · state ${s}`;
    const plan = app.plan.current();
    if (s >= 0 && !store.reach.mask[i]) text += ' · cannot reach the destination';
    if (plan.values && Number.isFinite(plan.values[i])) text += ` · V = ${plan.values[i].toFixed(2)}`;
    if (plan.optimal?.[i]) text += ` · best: ${actions.filter((_, a) => plan.optimal[i] & (1 << a)).join(' ')}`;
    if (hoverOption) text += ` · showing option ${hoverOption.label}'s policy`;
    const runs = lRuns();
    const inL = runs ? runsAt(runs.runs, at) : 0;
    if (inL) text += ` · one of ${setLabel(runs.set)}'s subgoals in ${inL} of the last training's ${runs.reps} runs`;
    setText($('readout'), text);
  }

  new ResizeObserver(() => { cssSize = null; draw(); }).observe(canvas);
  for (const id of ['layer-demos', 'layer-options', 'layer-agent', 'layer-lruns']) $(id).addEventListener('change', draw);

  return {
    draw,
    drawNow,
    model,
    shown,
    subgoalColour,
    canvas,
    /** The cell under a pointer event, or null. */
    cellOf(e) {
      const rect = canvas.getBoundingClientRect();
      return geom ? cellAt(geom, e.clientX - rect.left, e.clientY - rect.top, state.width, state.height) : null;
    },
    /**
     * A frame drawn now: its model, FNV-1a of the canvas's pixels (the browser tests
     * compare frames), and where the grid is in the canvas (cell size s, corner ox, oy;
     * css pixels). `fresh`: by a new painter, which keeps nothing from the frames before
     * (every cell coloured again), as the one to compare the painter's frames with.
     */
    frame({ fresh = false } = {}) {
      cssSize = null;
      if (fresh) painter = gridPainter();
      drawNow();
      return { model: model(), hash: fnv(ctx.getImageData(0, 0, canvas.width, canvas.height).data), s: geom.s, ox: geom.ox, oy: geom.oy };
    },
  };
}
