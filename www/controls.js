// The parameters' controls, built from the page's table (schema.js): every field is
// checked as it is typed (checkParam, with the core's ranges): a bad value gets a red
// outline and the message beside the field, is not taken into the state, and blocks the
// buttons that would use it (`blocking`) until fixed. An edit that is taken goes where it
// matters (`changed`): the plan, the pipeline, the chart or just the frame.
import { $, setText } from './dom.js';
import { checkParam, setLabel } from './schema.js';

/** A value as a slider's readout shows it. */
function formatParam(p, v) {
  return p.type === 'float' ? (Math.abs(v) < 1 ? v.toFixed(3).replace(/0+$/, '').replace(/\.$/, '') : String(v)) : String(v);
}

/** One control for parameter `p` in `box`; returns {input, out, errEl}. */
function control(p, box, table) {
  const id = `param-${p.name}`;
  const label = document.createElement('label');
  label.htmlFor = id;
  label.textContent = p.label;
  const help = p.help ?? '';
  // The help as a tooltip and as the field's accessible description.
  const desc = Object.assign(document.createElement('span'), { id: `${id}-help`, className: 'sr-only', textContent: help });
  const errEl = Object.assign(document.createElement('span'), { id: `${id}-error`, className: 'field-error', hidden: true });
  if (help) label.title = help;
  let input;
  let out = document.createElement('span');
  if (p.type === 'bool') {
    const wrap = document.createElement('label');
    wrap.className = 'check';
    input = Object.assign(document.createElement('input'), { type: 'checkbox', id });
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
      const cb = Object.assign(document.createElement('input'), { type: 'checkbox', value: o });
      cb.dataset.multi = p.name;
      l.title = table.setHelp[o] ?? '';
      l.append(cb, ` ${setLabel(o)}`);
      wrap.append(l);
    }
    label.removeAttribute('for');
    box.append(label, wrap);
    input = wrap;
  } else {
    if (p.type === 'enum') {
      input = document.createElement('select');
      for (const o of p.options) {
        const opt = new Option(p.labels?.[o] ?? o, o);
        if (p.choiceHelp?.[o]) opt.title = p.choiceHelp[o];
        input.append(opt);
      }
    } else {
      input = document.createElement('input');
      const slider = p.type === 'float' && p.max - p.min <= 1 && p.input !== 'number';
      input.type = slider ? 'range' : 'number';
      // An open end is not a value a slider may reach: one step inside it.
      const inset = slider ? Number(p.step ?? 0.001) : 0;
      if (p.min > -Number.MAX_VALUE) input.min = p.minOpen ? p.min + inset : p.min;
      if (p.max < Number.MAX_VALUE) input.max = p.maxOpen ? p.max - inset : p.max;
      input.step = p.type === 'int' ? 1 : p.step ?? 'any';
      if (slider) out = document.createElement('output');
      else input.className = 'num wide';
    }
    input.id = id;
    box.append(label, input, out);
  }
  box.append(errEl, desc);
  // The field's elements, so a card can show only the fields that apply (protocol.js).
  for (const el of box.querySelectorAll(`#${id}, label[for="${id}"], #${id}-error`)) el.dataset.field = p.name;
  if (out.isConnected) out.dataset.field = p.name;
  if (p.type === 'bool' || p.type === 'multi') input.closest('.check, .multi')?.setAttribute('data-field', p.name);
  input.setAttribute('aria-describedby', `${id}-help ${id}-error`);
  return { input, out, errEl };
}

/** Decimals of a step (0.01 → 2), so a scrubbed value prints as typed. */
const decimals = (step) => Math.max(0, -Math.floor(Math.log10(step) + 1e-9));

/**
 * Dragging the label of a number field or slider scrubs its value (Tangle's and
 * TensorFlow Playground's habit): one step per 6 px left or right, within the field's
 * range, each new value taken as if typed (so Live retrains as the mouse moves). A press
 * without a drag is a label's click (it focuses the field).
 */
function scrubbable(label, input, p) {
  label.classList.add('scrub');
  label.title = `${label.title ? `${label.title} ` : ''}(drag left or right to change)`;
  let dragged = false; // the last press was a drag: its click is not a label's click
  label.addEventListener('click', (ev) => { if (dragged) ev.preventDefault(); dragged = false; });
  label.addEventListener('pointerdown', (e) => {
    if ((e.button !== 0 && e.pointerType === 'mouse') || input.disabled) return;
    const x0 = e.clientX;
    const v0 = Number(input.value);
    if (!Number.isFinite(v0)) return;
    const step = p.type === 'int' ? 1 : Number(p.step) || 0.1;
    let moved = false;
    label.setPointerCapture(e.pointerId);
    const move = (ev) => {
      if (!moved && Math.abs(ev.clientX - x0) < 4) return;
      moved = true;
      let v = v0 + Math.round((ev.clientX - x0) / 6) * step;
      if (p.min > -Number.MAX_VALUE) v = Math.max(p.minOpen ? p.min + step : p.min, v);
      if (p.max < Number.MAX_VALUE) v = Math.min(p.maxOpen ? p.max - step : p.max, v);
      v = p.type === 'int' ? Math.round(v) : Number(v.toFixed(decimals(step)));
      if (Number(input.value) === v) return;
      input.value = String(v);
      input.dispatchEvent(new Event('input'));
      input.dispatchEvent(new Event('change'));
    };
    const end = (ev) => {
      label.removeEventListener('pointermove', move);
      label.removeEventListener('pointerup', end);
      label.removeEventListener('pointercancel', end);
      dragged = moved;
      if (moved) ev.preventDefault();
    };
    label.addEventListener('pointermove', move);
    label.addEventListener('pointerup', end);
    label.addEventListener('pointercancel', end);
  });
}

/** The controls; owns them and the fields whose typed value is not allowed now. */
export function createControls(app) {
  const { state, table } = app;
  const controls = new Map();
  /** Fields whose typed value is not allowed now: name → {group, message}. */
  const invalid = new Map();
  /** Fields a run does not read now (hidden): their values block nothing. */
  let off = new Set();
  /** Messages of checks across fields (the core's, protocol.js): name → message. */
  const flags = new Map();

  function mark(name, group, input, errEl, message) {
    if (message) invalid.set(name, { group, message }); else invalid.delete(name);
    input.classList?.toggle('invalid', !!message);
    if (message) input.setAttribute('aria-invalid', 'true'); else input.removeAttribute('aria-invalid');
    errEl.textContent = message ?? '';
    errEl.hidden = !message;
    app.render();
  }

  /** Parameter `p` took a new value: save it and recompute what reads it. */
  function changed(p) {
    app.link.edited();
    if (p.group === 'world') { app.plan.setDynamics(); app.agent.stop(); app.plan.replan(); app.pipeline.schedule(); }
    else if (p.group === 'demos' || p.group === 'options') app.pipeline.schedule();
    else if (p.name === 'log_scale' || p.name === 'window') app.training.chartOptions();
    else app.view.draw(); // the view switches, and the train card's out-of-date marks
  }

  for (const box of document.querySelectorAll('.params[data-group]')) {
    const level = box.dataset.level;
    for (const p of table.params.filter((q) => q.group === box.dataset.group && !q.hidden && (!level || (level === 'more') === !!q.more))) {
      const { input, out, errEl } = control(p, box, table);
      controls.set(p.name, { p, input, out });
      if (input.type === 'number' || input.type === 'range') scrubbable(box.querySelector(`label[for="param-${p.name}"]`), input, p);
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
          mark(p.name, p.group, input, errEl, e.message);
          return;
        }
        mark(p.name, p.group, input, errEl, null);
        if (!commit) return;
        state.params[p.name] = v;
        if (out.tagName === 'OUTPUT') setText(out, formatParam(p, v));
        changed(p);
      };
      const live = input.type === 'range' || p.type === 'multi' || p.type === 'bool' || p.type === 'enum';
      input.addEventListener('input', () => check(live));
      input.addEventListener('change', () => check(true));
    }
  }
  // The switches placed elsewhere (the grid's layers, the chart's log scale).
  for (const el of document.querySelectorAll('[data-param]')) {
    const p = table.byName[el.dataset.param];
    if (p.help) el.parentElement.title = p.help;
    controls.set(p.name, { p, input: el, out: document.createElement('span') });
    el.addEventListener('change', () => { state.params[p.name] = el.checked; changed(p); });
  }
  // Workers and the size fields are not link parameters, but are checked the same way.
  const field = (id, errId, group, p) => $(id).addEventListener('input', () => {
    let msg = null;
    try { checkParam(p, $(id).value.trim() === '' ? NaN : Number($(id).value)); } catch (e) { msg = e.message; }
    mark(id, group, $(id), $(errId), msg);
  });
  field('workers', 'workers-error', 'train', { label: 'Workers', type: 'int', min: 1, max: 32 });
  for (const [id, label] of [['size-w', 'Width'], ['size-h', 'Height']]) field(id, 'size-error', 'size', { label, type: 'int', min: table.limits.minSide, max: table.limits.maxSide });

  /** Every control shows the state's value (after the world or the parameters were replaced). */
  function sync() {
    for (const name of invalid.keys()) if (name !== 'workers') invalid.delete(name);
    flags.clear(); // the next render checks again
    for (const el of document.querySelectorAll('.invalid')) if (el.id !== 'workers') { el.classList.remove('invalid'); el.removeAttribute('aria-invalid'); }
    for (const el of document.querySelectorAll('.field-error')) if (el.id !== 'workers-error') el.hidden = true;
    for (const { p, input, out } of controls.values()) {
      const v = state.params[p.name];
      if (p.type === 'bool') input.checked = v;
      else if (p.type === 'multi') for (const cb of input.querySelectorAll('input')) cb.checked = v.includes(cb.value);
      else input.value = String(v);
      if (out.tagName === 'OUTPUT') setText(out, formatParam(p, v));
    }
    $('size-w').value = state.width;
    $('size-h').value = state.height;
    $('maze-seed').value = state.params.maze_seed;
    $('preset').value = state.params.preset;
    // The agent card's set menu: every set the page offers, keeping the one chosen.
    const sel = $('agent-set');
    const keep = sel.value || state.params.sets[0];
    // (Built again only when the sets differ: sync runs at the end of every stroke.)
    const names = table.sets.map((s) => s.name);
    if ([...sel.options].map((o) => o.value).join('\n') !== names.join('\n')) sel.replaceChildren(...table.sets.map((s) => new Option(setLabel(s.name), s.name)));
    sel.value = table.sets.some((s) => s.name === keep) ? keep : state.params.sets[0];
    if (!$('workers').value) $('workers').value = Math.max(1, Math.min(16, navigator.hardwareConcurrency || 2));
  }

  return {
    sync,
    changed,
    /** Whether field `name` (a parameter's name, or workers, size-w, size-h) holds a value that is not allowed. */
    invalid: (name) => invalid.has(name),
    /**
     * The first field a run reads (Workers and the methods' fields included: a run with
     * a method's set reads them) whose typed value is not allowed, in words ('' when
     * none); `groups`: the groups to look at.
     */
    blocking(groups = ['world', 'demos', 'options', 'train', 'protocol', 'methods']) {
      for (const [name, f] of invalid) {
        if (!groups.includes(f.group) || off.has(name.replace(/^flag:/, ''))) continue;
        // A check across fields says what is wrong in its own words (the core's).
        if (name.startsWith('flag:')) return /[.)]$/.test(f.message) ? f.message : `${f.message}.`;
        return `Fix ${f.message.replace(/^(\S[^]*?) must/, '$1: it must')} first.`;
      }
      return '';
    },
    /** The fields a run does not read now (names): hidden by the caller, blocking nothing. */
    setOff(names) { off = new Set(names); },
    /**
     * A check across fields says `message` (null: nothing) about field `name` (a
     * parameter's, or an element `el` with its error element `errEl`): shown beside it,
     * blocking like the field's own message (what reads `group`), until it says otherwise.
     */
    flag(name, message, el = controls.get(name)?.input, errEl = $(`param-${name}-error`), group = 'protocol') {
      if ((flags.get(name) ?? null) === (message ?? null)) return;
      if (message) flags.set(name, message); else flags.delete(name);
      mark(`flag:${name}`, group, el, errEl, message);
      const own = invalid.get(name); // the field's own message stays while it holds
      if (!message && own) { errEl.textContent = own.message; errEl.hidden = false; el.classList.add('invalid'); }
    },
  };
}
