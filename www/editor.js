// The grid editor: the tools (walls, ponds, the destination, H, a hand-drawn
// demonstration, the test goals, the waypoints, erase) by pointer, pen, touch or keyboard, a stroke at a time, with undo
// and redo of whole strokes; and what the pointer is over (the hovered cell, the keyboard
// cursor, the option whose subgoal is hovered).
import { $ } from './dom.js';
import { demoCells } from './requests.js';
import { sameCell } from './view.js';

const CODES = { free: 0, wall: 1, pond: 2, erase: 0 };
const KEYS = { f: 'free', w: 'wall', p: 'pond', g: 'dest', h: 'subgoal', t: 'test', v: 'waypoint', d: 'demo', e: 'erase' };

/** The cells of a straight stroke from a to b: Bresenham, 4-connected (a diagonal step is two moves). */
export function lineCells(a, b) {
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

/** The editor; owns the undo and redo stacks, the stroke, the draft demonstration, hover and cursor. */
export function createEditor(app) {
  const { state, core, table } = app;
  const { say } = app.msg;
  const canvas = app.view.canvas;
  const undoStack = [];
  const redoStack = [];
  let stroke = null;
  let draft = null;
  let hover = null;
  let cursor = null;
  let hoverOption = null;

  /** The world as Undo restores it (the preset's name with it): a copy of the state but its parameters. */
  const snapshot = () => { const { params, ...world } = state; return structuredClone({ ...world, preset: params.preset }); };
  const placed = (s) => [s.subgoals, s.handDemos, s.testGoals, s.waypoints];
  const sameSnap = (a, b) => a.width === b.width && a.height === b.height && a.destination.join() === b.destination.join()
    && a.cells.every((x, i) => x === b.cells[i]) && JSON.stringify(placed(a)) === JSON.stringify(placed(b));
  function restore(snap) {
    const { preset, ...world } = structuredClone(snap);
    Object.assign(state, world);
    state.params.preset = preset;
    app.worldCard.replaced();
  }
  function updateButtons() { $('undo').disabled = !undoStack.length; $('redo').disabled = !redoStack.length; }
  function pushUndo(before) { undoStack.push(before); if (undoStack.length > 200) undoStack.shift(); redoStack.length = 0; updateButtons(); }
  function undo() { if (!undoStack.length) return; redoStack.push(snapshot()); restore(undoStack.pop()); app.link.edited({ now: true }); }
  function redo() { if (!redoStack.length) return; undoStack.push(snapshot()); restore(redoStack.pop()); app.link.edited({ now: true }); }
  $('undo').onclick = undo;
  $('redo').onclick = redo;

  const tool = () => document.querySelector('input[name=tool]:checked').value;
  const isWall = ([r, c]) => state.cells[r * state.width + c] === 1;
  const isDest = (cell) => sameCell(cell, state.destination);

  /** Applies the tool to one cell; returns whether the world changed. */
  function applyTool(t, [r, c], first) {
    const i = r * state.width + c;
    const code = CODES[t];
    let changed = false;
    if (code !== undefined) {
      if (isDest([r, c]) && code !== 0) { if (first) say('The destination cannot be painted over: move it first (Goal tool).'); return false; }
      if (state.cells[i] !== code) {
        core.setCell(r, c, code);
        state.cells[i] = code;
        changed = true;
      }
      if (code === 1 || t === 'erase') {
        const count = () => state.subgoals.length + state.handDemos.length + state.testGoals.length + state.waypoints.length;
        const before = count();
        state.subgoals = state.subgoals.filter(([a, b]) => a !== r || b !== c);
        state.handDemos = state.handDemos.filter((d) => !demoCells(table, d).some(([a, b]) => a === r && b === c));
        // A wall over a test goal or a waypoint takes it away (each is an open cell).
        state.testGoals = state.testGoals.filter(([a, b]) => a !== r || b !== c);
        state.waypoints = state.waypoints.filter(([a, b]) => a !== r || b !== c);
        changed ||= before !== count();
      }
    } else if (t === 'dest') {
      if (isWall([r, c])) { if (first) say('The destination cannot be on a wall.'); return false; }
      if (!isDest([r, c])) {
        core.setDestination(r, c);
        state.cells[i] = core.gridState().cells[i]; // the core's rule: a pond under it becomes free
        state.destination = [r, c];
        // A demonstration ends at the destination: a waypoint there goes.
        state.waypoints = state.waypoints.filter(([a, b]) => a !== r || b !== c);
        changed = true;
      }
    } else if (t === 'subgoal' && first) {
      if (isWall([r, c])) { say('A subgoal must be on a free or pond cell.'); return false; }
      const k = state.subgoals.findIndex(([a, b]) => a === r && b === c);
      if (k >= 0) state.subgoals.splice(k, 1); else if (state.subgoals.length < table.limits.maxSubgoals) state.subgoals.push([r, c]);
      changed = true;
    } else if (t === 'waypoint' && first) {
      // The waypoint expert's cells, in the order clicked: a click on one takes it away.
      if (isWall([r, c]) || isDest([r, c])) { say('A waypoint must be a free or pond cell before the destination.'); return false; }
      const k = state.waypoints.findIndex(([a, b]) => a === r && b === c);
      if (k >= 0) state.waypoints.splice(k, 1); else if (state.waypoints.length < table.limits.maxWaypoints) state.waypoints.push([r, c]);
      changed = true;
    } else if (t === 'test' && first) {
      // The transfer protocols' goals: several for held-out, one for the switch (a
      // click elsewhere moves it).
      if (isWall([r, c])) { say('A test goal must be on a free or pond cell.'); return false; }
      if (isDest([r, c])) { say('A test goal must differ from the destination (the training goal).'); return false; }
      const k = state.testGoals.findIndex(([a, b]) => a === r && b === c);
      if (k >= 0) state.testGoals.splice(k, 1);
      else if (state.params.protocol === 'switch') state.testGoals = [[r, c]];
      else if (state.testGoals.length < table.limits.maxTestGoals) state.testGoals.push([r, c]);
      else { say(`At most ${table.limits.maxTestGoals} test goals.`); return false; }
      if (state.params.protocol === 'same-task') {
        state.params.protocol = 'held-out';
        say('Protocol set to held-out goals: every set is trained and scored on the test goals you pick (Train card).');
      }
      changed = true;
    }
    return changed;
  }

  function strokeStart(cell, t) {
    stroke = { before: snapshot(), last: cell, tool: t, changed: false };
    if (t === 'demo') {
      if (isWall(cell)) { say('A demonstration starts on a free or pond cell.'); stroke = null; return; }
      draft = [cell];
      app.view.draw();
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
      // A test goal is the protocol's and a waypoint the expert's, not the world's: the
      // preset and the plan stay.
      if (stroke.tool !== 'test' && stroke.tool !== 'waypoint') {
        state.params.preset = 'custom';
        app.agent.stop();
        app.plan.replan();
        if (!stroke.held) { stroke.held = true; app.pipeline.hold(); }
      }
    }
  }
  function extendDraft(cell) {
    const last = draft[draft.length - 1];
    if (sameCell(last, cell) || isDest(last)) return; // a demonstration ends at the destination
    for (const x of lineCells(last, cell).slice(1)) {
      if (isWall(x)) { $('readout').textContent = `(${x[0]},${x[1]}) is a wall: a demonstration can only make possible moves`; break; }
      const prev = draft[draft.length - 1];
      // Stepping back onto the previous cell undoes the last step, like retracing a pen line.
      if (draft.length >= 2 && sameCell(draft[draft.length - 2], x)) draft.pop();
      else if (Math.abs(prev[0] - x[0]) + Math.abs(prev[1] - x[1]) === 1 && draft.length <= table.limits.maxHandSteps) draft.push(x);
      if (isDest(x)) break;
    }
    app.view.draw();
  }
  function strokeEnd() {
    if (!stroke) return;
    if (stroke.tool === 'demo' && draft) {
      if (draft.length >= 2 && state.handDemos.length < table.limits.maxHandDemos) {
        const actions = [];
        for (let k = 1; k < draft.length; k++) {
          const dr = draft[k][0] - draft[k - 1][0];
          const dc = draft[k][1] - draft[k - 1][1];
          actions.push(table.moves.findIndex(([a, b]) => a === dr && b === dc));
        }
        state.handDemos.push({ start: draft[0], actions });
        stroke.changed = true;
        say(`Hand-drawn demonstration added: ${actions.length} moves${isDest(draft[draft.length - 1]) ? ', reaching the destination' : ' (it stops short of the destination, which is allowed)'}. ${state.params.demo_use === 'generated' ? 'Set “Options learn from” to hand or both to use it.' : ''}`);
      } else if (draft.length < 2) say('A demonstration needs at least one move: drag from cell to cell.');
      draft = null;
    }
    if (stroke.changed && !sameSnap(stroke.before, snapshot())) {
      pushUndo(stroke.before);
      app.link.edited({ now: true }); // the link records the stroke when it ends
      app.pipeline.schedule();
      app.controls.sync();
    } else if (stroke.held) app.pipeline.schedule(); // painted and erased again: the held run starts again
    stroke = null;
    app.view.draw();
  }

  /** Which option's policy the hovered (or cursor) cell shows: the option whose subgoal it is. */
  function updateHoverOption() {
    hoverOption = null;
    const at = hover ?? cursor;
    const o = app.store.current('options');
    if (!at || !o?.options) return;
    for (const [setName, list] of Object.entries(o.options)) {
      const k = (list ?? []).findIndex((opt) => sameCell(opt.subgoal, at));
      if (k < 0) continue;
      // The option's policy as the core gives it: per row, per column (255: no action).
      const policy = new Uint8Array(state.width * state.height).fill(255);
      list[k].policy.forEach((row, r) => { if (r < state.height) row.forEach((a, c) => { if (c < state.width) policy[r * state.width + c] = a; }); });
      hoverOption = { policy, colour: app.view.subgoalColour(at), label: `${setName}${k + 1} → (${at[0]},${at[1]})` };
      if (setName === 'L' || (o.chosen ?? []).some((x) => sameCell(x, at))) break;
    }
  }

  canvas.addEventListener('pointerdown', (e) => {
    if (e.button !== 0 && e.pointerType === 'mouse') return;
    const cell = app.view.cellOf(e);
    if (!cell) return;
    canvas.setPointerCapture(e.pointerId);
    canvas.focus({ preventScroll: true });
    strokeStart(cell, tool());
    e.preventDefault();
  });
  canvas.addEventListener('pointermove', (e) => {
    const cell = app.view.cellOf(e);
    if (stroke && cell) {
      // Coalesced events keep fast strokes continuous on pens and touch screens.
      for (const ev of e.getCoalescedEvents?.() ?? [e]) { const c = app.view.cellOf(ev); if (c) strokeTo(c); }
    }
    const changedHover = (cell?.join() ?? '') !== (hover?.join() ?? '');
    hover = cell;
    if (changedHover) { updateHoverOption(); app.view.draw(); }
  });
  canvas.addEventListener('pointerup', strokeEnd);
  canvas.addEventListener('pointercancel', strokeEnd);
  canvas.addEventListener('pointerleave', () => { if (!stroke) { hover = null; hoverOption = null; app.view.draw(); } });

  canvas.addEventListener('keydown', (e) => {
    const moves = { ArrowUp: [-1, 0], ArrowDown: [1, 0], ArrowLeft: [0, -1], ArrowRight: [0, 1] };
    if (moves[e.key]) {
      cursor ??= [Math.floor(state.height / 2), Math.floor(state.width / 2)];
      const next = [Math.min(state.height - 1, Math.max(0, cursor[0] + moves[e.key][0])), Math.min(state.width - 1, Math.max(0, cursor[1] + moves[e.key][1]))];
      if (draft && stroke) extendDraft(next);
      else if (stroke && e.shiftKey) strokeTo(next);
      cursor = next;
      updateHoverOption();
      app.view.draw();
      e.preventDefault();
    } else if ((e.key === ' ' || e.key === 'Enter') && !e.repeat) {
      cursor ??= [Math.floor(state.height / 2), Math.floor(state.width / 2)];
      const t = tool();
      if (t === 'demo') { if (draft) strokeEnd(); else strokeStart(cursor, t); } else { strokeStart(cursor, t); strokeEnd(); }
      e.preventDefault();
    } else if (e.key === 'Escape' && draft) { draft = null; stroke = null; app.view.draw(); }
  });
  // Focus from the keyboard shows the cursor at once (the middle cell), not only after
  // an arrow is pressed: a keyboard user sees where Space will paint.
  canvas.addEventListener('focus', () => {
    if (cursor || !canvas.matches(':focus-visible')) return;
    cursor = [Math.floor(state.height / 2), Math.floor(state.width / 2)];
    app.view.draw();
  });
  canvas.addEventListener('blur', () => { if (!stroke) { cursor = null; app.view.draw(); } });

  document.addEventListener('keydown', (e) => {
    const el = document.activeElement;
    const inField = /^(INPUT|SELECT|TEXTAREA)$/.test(el?.tagName) && el.type !== 'radio' && el.type !== 'checkbox';
    const key = e.key.toLowerCase();
    if ((e.ctrlKey || e.metaKey) && key === 'z' && !inField) { e.preventDefault(); if (e.shiftKey) redo(); else undo(); return; }
    if ((e.ctrlKey || e.metaKey) && key === 'y' && !inField) { e.preventDefault(); redo(); return; }
    if (inField || e.ctrlKey || e.metaKey || e.altKey) return;
    if (KEYS[key]) document.querySelector(`input[name=tool][value=${KEYS[key]}]`).checked = true;
  });

  return {
    snapshot,
    pushUndo,
    updateButtons,
    /** One click of tool `t` on cell (r, c), as the Space key makes it (the browser tests' way to edit). */
    paint(t, r, c) { strokeStart([r, c], t); strokeEnd(); },
    /** What the editor adds to the grid: the hovered cell, the cursor, the draft, a hovered option's policy. */
    marks: () => ({ hover, cursor, draft, ...(hoverOption ? { optionPolicy: hoverOption } : {}) }),
    /** The cell the readout describes and the option shown there. */
    pointed: () => ({ at: hover ?? cursor, hoverOption }),
    /** New options: the hovered option's policy is theirs to give again. */
    forgetHover() { hoverOption = null; },
  };
}
