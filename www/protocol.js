// The Train card's transfer protocol (issue 29; docs/agents.md, Transfer protocols): the
// fields each protocol reads (the others hidden), the test goals picked on the grid, and
// the checks across fields that only the core can make (a test goal on a wall, at the
// destination, cut off from it; a switch past the run; a draw of more cells than there
// are): the core's own message beside the field, blocking Train like any field's.
// The protocols held-out and switch are in the second module only (docs/page.md,
// Loading), so the core's check runs in a worker of its own on that module, started the
// first time a protocol other than the same task is chosen: while it checks, Train waits
// (saying so); its answer is shown only if it is about the settings on screen.
import { $, setText, setProp } from './dom.js';
import { asciiRows } from './requests.js';
import { LatestRunner, isCancelled } from './pool.js';

/** The fields each protocol reads, besides Protocol and the interval level. */
const FIELDS = { 'same-task': [], 'held-out': ['goals_from', 'test_draw'], switch: ['goals_from', 'switch_episode'] };
const ALL = ['goals_from', 'test_draw', 'switch_episode'];

/** Where a core message belongs: the field it names (test goals: the picked goals' line). */
function placeOf(message) {
  if (/^(parameter )?test_goals\.draw\b/.test(message)) return 'test_draw';
  if (/^(parameter )?switch_episode\b/.test(message)) return 'switch_episode';
  if (/^(parameter )?level\b/.test(message)) return 'level';
  if (/^(test_goals|switch_goal)\b|^protocol "(held-out|switch)" needs/.test(message)) return 'goals';
  return null;
}

/** A core message about the goals in the page's words (test_goals[1] → test goal T2). */
const goalWords = (m) => m.replace(/^test_goals\[(\d+)\]/, (all, i) => `Test goal T${Number(i) + 1}`).replace(/^switch_goal\b/, 'New goal');

export function createProtocol(app) {
  const { state, table, requests } = app;
  /** The core's answer for request `key`: its message (null: allowed), or pending. */
  let checked = { key: null, message: null, pending: false };
  let last = { sig: null, places: null };
  /** The worker of the checks, on the second module (made when first needed). */
  let checker = null;
  // While a check is out, Train waits with this reason; nothing is shown beside a field
  // (the flag's elements are the page's own, never placed in it).
  const waiting = { el: document.createElement('span'), errEl: document.createElement('span') };
  const WAITING = "Waiting for the core to check the protocol's settings.";

  /**
   * The core's message about the protocol's keys for the world on screen: a string, null
   * (allowed), or undefined while the core is asked. The experiment-slice stage is asked
   * for an empty range of runs, so it reads and checks the request and then refuses only
   * the range (nothing is trained); on the second module, in a worker, latest request
   * wins (an answer for other settings is dropped).
   */
  function coreCheck() {
    const p = state.params;
    if (p.protocol === 'same-task') return null;
    const params = table.params.filter((x) => ['protocol', 'switch_episode', 'episodes', 'level'].includes(x.name));
    const req = requests.buildRequest('experiment-slice', state, { params, extra: { map: asciiRows(state), sets: ['A'], ...requests.transferKeys(state) } });
    Object.assign(req, { repetitions: 1, reps: [0, 0] });
    const key = JSON.stringify(req);
    if (key === checked.key) return checked.pending ? undefined : checked.message;
    const mine = { key, message: null, pending: true };
    checked = mine;
    checker ??= new LatestRunner(app.workers.make((m) => app.msg.fatal(`The protocol's checking worker failed: ${m}. It was restarted; your work is saved.`), 'protocol'));
    checker.run('experiment-slice', req, { more: requests.needsMore('experiment-slice', req) }).then(
      () => null,
      (e) => (isCancelled(e) ? undefined : String(e.message ?? e)),
    ).then((message) => {
      if (checked !== mine || message === undefined) return; // a newer check owns the answer
      // Everything but the range was read and allowed; a message about no setting here
      // (the second module could not be loaded) is the run's to say, when it runs.
      mine.message = message && !/^repetition range/.test(message) ? message : null;
      mine.pending = false;
      last.sig = null;
      app.render();
    });
    return undefined;
  }

  /** The fields and the picked goals' line as the state says; the checks' messages beside them. */
  function render() {
    const blockedOtherwise = ['episodes', 'switch_episode', 'level', 'test_draw'].some((x) => app.controls.invalid(x));
    // Under the same task nothing here reads the world (no goals, no core check): a
    // painted cell does not make it check again.
    const p = state.params;
    const sig = `${p.protocol === 'same-task' ? `same-task:${p.goals_from}` : app.store.fingerprint()}:${blockedOtherwise}`;
    if (sig !== last.sig) last = { sig, places: check(blockedOtherwise) };
    const { places } = last;
    $('protocol-box').toggleAttribute('data-checking', places.waiting);
    app.controls.flag('protocol_check', places.waiting ? WAITING : null, waiting.el, waiting.errEl);
    app.controls.flag('test_goals', places.goals, $('test-goals'), $('test-goals-error'));
    for (const name of ['test_draw', 'switch_episode', 'level']) app.controls.flag(name, places[name]);
  }

  function check(blockedOtherwise) {
    const p = state.params;
    const on = FIELDS[p.protocol] ?? [];
    const hidden = ALL.filter((x) => !on.includes(x) || (x === 'test_draw' && p.goals_from !== 'drawn'));
    for (const el of document.querySelectorAll('#protocol-box [data-field]')) el.classList.toggle('off', hidden.includes(el.dataset.field));
    app.controls.setOff(hidden);
    // The picked goals, in the request's order.
    const picked = p.protocol !== 'same-task' && p.goals_from === 'picked';
    const goals = state.testGoals ?? [];
    // The Test goal tool sits beside them; hidden with them, the Wall tool takes over.
    setProp($('test-goals'), 'hidden', !picked);
    const tool = document.querySelector('input[name=tool][value=test]');
    if (!picked && tool.checked) document.querySelector('input[name=tool][value=wall]').checked = true;
    const cells = goals.map(([r, c], k) => `${p.protocol === 'switch' ? 'N' : `T${k + 1}`} (${r},${c})`).join(', ');
    setText($('test-goals-text'), !picked ? '' : p.protocol === 'switch'
      ? `New goal: ${cells || 'none yet'} (click a cell of the grid with the tool).`
      : `Test goals: ${cells || 'none yet'} (click cells of the grid with the tool to pick or unpick).`);
    // The checks: the page's own first (how many goals are picked), then the core's.
    let goalsWhy = null;
    if (picked && !goals.length) goalsWhy = p.protocol === 'switch' ? 'Pick the new goal on the grid (Test goal tool), or set New goals to drawn.' : 'Pick at least one test goal on the grid (Test goal tool), or set New goals to drawn.';
    else if (picked && p.protocol === 'switch' && goals.length > 1) goalsWhy = `The goal switch moves to one new goal, but ${goals.length} are picked: unpick all but one (Test goal tool).`;
    const places = { goals: goalsWhy, test_draw: null, switch_episode: null, level: null, waiting: false };
    if (!goalsWhy && !blockedOtherwise) {
      const m = coreCheck();
      places.waiting = m === undefined;
      const at = m && placeOf(m);
      if (at) places[at] = at === 'goals' ? goalWords(m) : table.words(m);
    }
    return places;
  }

  return { render };
}
