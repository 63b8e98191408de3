// The World card: the preset menu (the core's presets and the paper's six setups), the
// size fields and Resize, the maze seed, ASCII import and export, the grid's PNG, Reset,
// and the seed and hand-drawn demonstrations of the demonstrations card; and what
// happens when the world is replaced by any of them, by Undo or by a link (`replaced`).
import { $, download, setProp } from './dom.js';
import { asciiRows, demoCells } from './requests.js';
import { checkParam } from './schema.js';

/** A preset's world as page state fields, with the H subgoals it comes with. */
export function presetState(core, name, width = 0, height = 0, seed = 0) {
  const g = core.presetGrid(name, width, height, seed);
  return { ...g, subgoals: core.presetSubgoals(name, g.width, g.height), handDemos: [], testGoals: [], waypoints: [] };
}

/** The page's first world: its default preset with every parameter at its default. */
export function defaultState(core, table) {
  return { ...presetState(core, table.byName.preset.def), params: table.defaults() };
}

/** A preset's name in the menu: "four-rooms-pond" → "Four rooms pond". */
const presetLabel = (name) => name[0].toUpperCase() + name.slice(1).replace(/-/g, ' ');

/** The World card; owns the text of its info line (rebuilt only when it changes). */
export function createWorldCard(app) {
  const { state, core, table, store } = app;
  const { say } = app.msg;
  const limits = table.limits;
  let infoShown = '';
  /**
   * The paper setup last chosen in the menu ({value, preset, destination}) while the
   * world is still that setup's: the menu shows it instead of its preset's name.
   */
  let setupShown = null;

  // The menu: the core's presets, the paper's six setups (the core's paper-setups), custom.
  const menu = $('preset');
  const group = Object.assign(document.createElement('optgroup'), { label: "The paper's six setups (§4.1)" });
  for (const s of app.paperSetups) group.append(new Option(s.title, `paper:${s.flavour}:${s.label}`));
  const custom = new Option('Custom (edited)', 'custom');
  custom.disabled = true;
  menu.replaceChildren(...table.presets.map((p) => Object.assign(new Option(presetLabel(p.name), p.name), { title: p.help })), group, custom);
  for (const id of ['size-w', 'size-h']) Object.assign($(id), { min: limits.minSide, max: limits.maxSide });

  /** The world was replaced (a preset, Resize, Undo, a link): everything follows it. */
  function replaced() {
    // Test goals stay only where the new world has an open cell (a preset brings none).
    // So do waypoints (one at the destination stays: the core's message says what is wrong).
    const open = ([r, c]) => r < state.height && c < state.width && state.cells[r * state.width + c] !== 1;
    state.testGoals = (state.testGoals ?? []).filter(open);
    state.waypoints = (state.waypoints ?? []).filter(open);
    core.setWorld(state);
    app.plan.setDynamics(); // a new World starts with the default dynamics
    app.agent.stop();
    app.controls.sync();
    app.plan.replan();
    app.pipeline.schedule();
    app.editor.updateButtons();
  }
  /** Shows `next` (fields of the state), one Undo away from the world before. */
  function load(next) {
    const before = app.editor.snapshot();
    Object.assign(state, next);
    app.editor.pushUndo(before);
    replaced();
    app.link.edited();
  }
  const sizeError = (text) => { $('size-error').textContent = text; $('size-error').hidden = !text; };

  menu.addEventListener('change', () => {
    const v = menu.value;
    app.msg.unsay(); // a hint about the world before ("Loaded the paper's setup: …") is not this one's
    try {
      if (v.startsWith('paper:')) {
        const [, flavour, label] = v.split(':');
        const setup = app.paperSetups.find((s) => s.flavour === flavour && s.label === label);
        const next = presetState(core, setup.preset);
        // The core moves the destination (a pond under it becomes free, its rule).
        core.setWorld(next);
        core.setDestination(setup.destination[0], setup.destination[1]);
        Object.assign(next, core.gridState());
        state.params.preset = setup.preset;
        load(next);
        setupShown = { value: v, preset: setup.preset, destination: [...setup.destination], width: next.width, height: next.height };
        say(`Loaded the paper's setup: ${flavour} flavour, destination [${label}] at (${setup.destination.join(',')}).`);
        return;
      }
      state.params.preset = v;
      // The four rooms are the paper's 13×13; the other presets take the size fields
      // (0: the core's own size for them).
      const size = v.startsWith('four-rooms') ? [0, 0] : [Number($('size-w').value) || 0, Number($('size-h').value) || 0];
      load(presetState(core, v, size[0], size[1], state.params.maze_seed));
    } catch (e) { say(e.message, 'error'); app.controls.sync(); }
  });
  $('resize').onclick = () => {
    const w = Number($('size-w').value);
    const h = Number($('size-h').value);
    if (![w, h].every((x) => Number.isInteger(x) && x >= limits.minSide && x <= limits.maxSide)) {
      sizeError(`Width and height must be whole numbers from ${limits.minSide} to ${limits.maxSide}.`);
      return;
    }
    try {
      const before = app.editor.snapshot();
      // A preset keeps its kind at the new size (a bigger four rooms, with its hallways
      // as H); an edited world grows or shrinks as one walled area (the core's resize).
      if (table.presets.some((p) => p.name === state.params.preset)) {
        Object.assign(state, presetState(core, state.params.preset, w, h, state.params.maze_seed));
      } else {
        core.resize(w, h);
        Object.assign(state, core.gridState());
        state.subgoals = state.subgoals.filter(([r, c]) => r < h && c < w && state.cells[r * w + c] !== 1);
        state.handDemos = state.handDemos.filter((d) => demoCells(table, d).every(([r, c]) => r < h && c < w));
        state.params.preset = 'custom';
      }
      sizeError('');
      app.editor.pushUndo(before);
      replaced();
      app.link.edited();
    } catch (e) { core.setWorld(state); app.plan.setDynamics(); sizeError(`Not resized: ${table.words(e.message)}`); }
  };
  // The maze seed is checked as typed like every field: its message beside it (no banner),
  // gone once the value is allowed.
  const seedField = () => {
    const raw = $('maze-seed').value.trim();
    try {
      const v = checkParam(table.byName.maze_seed, raw === '' ? NaN : Number(raw));
      markSeed('');
      return v;
    } catch (e) { markSeed(e.message); return null; }
  };
  const markSeed = (text) => {
    $('maze-seed-error').textContent = text;
    $('maze-seed-error').hidden = !text;
    $('maze-seed').classList.toggle('invalid', !!text);
    if (text) $('maze-seed').setAttribute('aria-invalid', 'true'); else $('maze-seed').removeAttribute('aria-invalid');
  };
  $('maze-seed').addEventListener('input', seedField);
  $('maze-seed').addEventListener('change', () => {
    const v = seedField();
    if (v === null) return;
    state.params.maze_seed = v;
    if (state.params.preset === 'maze') load(presetState(core, 'maze', state.width, state.height, v)); else app.link.edited();
  });
  $('new-maze').onclick = () => {
    state.params.maze_seed = crypto.getRandomValues(new Uint32Array(1))[0];
    state.params.preset = 'maze';
    try { load(presetState(core, 'maze', state.width >= 5 ? state.width : 21, state.height >= 5 ? state.height : 21, state.params.maze_seed)); } catch (e) { say(e.message, 'error'); }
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
      load({ ...g, subgoals: state.subgoals.filter(([r, c]) => r < g.height && c < g.width && g.cells[r * g.width + c] !== 1), handDemos: [], testGoals: [], waypoints: [] });
      say(`Imported a ${g.width}×${g.height} map.`);
    } catch (e) { say(`The map could not be imported: ${e.message}`, 'error'); }
  };
  $('png-grid').onclick = () => download('options-playground-grid.png', app.view.canvas.toDataURL('image/png'));
  $('new-seed').onclick = () => {
    state.params.seed = crypto.getRandomValues(new Uint32Array(1))[0];
    app.controls.sync();
    app.controls.changed(table.byName.seed);
  };
  // Clear hand-drawn, Clear waypoints: one Undo away.
  for (const [id, key] of [['clear-hand', 'handDemos'], ['clear-waypoints', 'waypoints']]) {
    $(id).onclick = () => {
      if (!state[key].length) return;
      app.editor.pushUndo(app.editor.snapshot());
      state[key] = [];
      app.link.edited();
      app.pipeline.schedule();
      app.view.draw();
    };
  }
  $('reset').onclick = () => {
    const before = app.editor.snapshot();
    Object.assign(state, defaultState(core, table));
    app.editor.pushUndo(before);
    replaced();
    app.link.edited();
  };

  /** The card's info line: states, and the cells that cannot reach the destination. */
  function render() {
    const { unreachable, mask } = store.reach;
    const nStates = store.maps.cellOfState.length;
    const lostH = state.subgoals.filter(([r, c]) => !mask[r * state.width + c]);
    const cells = lostH.map(([r, c]) => `(${r},${c})`).join(' ');
    const warnings = [
      unreachable ? ` · ${unreachable} cannot reach the destination (grey, hatched): walled off from it` : '',
      lostH.length ? ` · ${lostH.length === 1 ? 'subgoal H' : `${lostH.length} H subgoals`} ${cells} cannot reach the destination: options to ${lostH.length === 1 ? 'it' : 'them'} never lead there` : '',
    ].filter(Boolean);
    const first = `${state.width}×${state.height}, ${nStates} state${nStates === 1 ? '' : 's'}`;
    const text = [first, ...warnings].join('|');
    if (text !== infoShown) {
      // The same warnings (a stroke changes the count of states): the first line's words only.
      const el = $('world-info');
      if (infoShown.split('|').slice(1).join('|') === warnings.join('|') && el.firstChild?.nodeType === Node.TEXT_NODE) el.firstChild.data = first;
      else el.replaceChildren(first, ...warnings.map((t) => Object.assign(document.createElement('b'), { className: 'warn', textContent: t })));
      infoShown = text;
    }
    setProp($('resize'), 'disabled', app.controls.invalid('size-w') || app.controls.invalid('size-h'));
    // The loaded paper setup, while the world is still it.
    const s = setupShown;
    if (s && (state.params.preset !== s.preset || state.width !== s.width || state.height !== s.height || state.destination[0] !== s.destination[0] || state.destination[1] !== s.destination[1])) setupShown = null;
    const want = setupShown?.value ?? state.params.preset;
    if (menu.value !== want) menu.value = want;
  }

  return { replaced, load, render };
}
