// The trained agent (the `train` stage: repetition 0 of the same experiment): the greedy
// option per state drawn on the grid, and one greedy episode played on it. Trained on a
// training worker (not the stage worker), so the other cards keep answering and Cancel
// ends it.
import { $ } from './dom.js';
import { isCancelled } from './pool.js';
import { SHOWN_SETS, setLabel } from './schema.js';
import { optionColour } from './view.js';


/** The frames of the played episode: its steps, then where it ended. */
const framesOf = (a) => [...a.rollout, { cell: a.rollout_end.cell, option: null, end: true }];

/** Its options' legend: a swatch per subgoal option, with how many states prefer it (`actions`: the primitives' names). */
function legendOf(a, actions) {
  const counts = new Map();
  for (const [, , g] of a.greedy) if (g != null) counts.set(g, (counts.get(g) ?? 0) + 1);
  const nPrim = [...counts].filter(([o]) => actions.includes(a.option_names[o])).reduce((x, [, n]) => x + n, 0);
  const items = [];
  if (a.option_names.some((n) => actions.includes(n))) items.push(['#ffffff', `arrow: a primitive move (${nPrim} states)`]);
  a.option_names.forEach((n, i) => { if (!actions.includes(n)) items.push([optionColour(n, i, actions), `option ${n} (${counts.get(i) ?? 0} states)`]); });
  return items.map(([colour, label]) => {
    const el = document.createElement('span');
    el.className = 'small';
    el.innerHTML = `<i style="background:${colour};outline:1px solid #98a2b3"></i>${label}`;
    return el;
  });
}

/** The agent card; owns the playback (its timer and frame) and whether an agent is training. */
export function createAgentView(app) {
  const { store, state, table } = app;
  let timer = 0;
  let step = -1;
  let busy = false;
  let shownAgent = null;
  const info = (text) => { $('agent-info').textContent = text; };
  // What the card says before any agent (index.html; kept aside while the card loaded).
  const hint = $('agent-info').dataset.hint ?? $('agent-info').textContent;

  /** Stops the playback (an edit: the agent is the store's, and goes out of date by itself). */
  function stop() {
    clearInterval(timer);
    step = -1;
  }

  $('agent-train').onclick = async () => {
    const set = $('agent-set').value || state.params.sets[0];
    clearInterval(timer);
    info(`Training one ${setLabel(set)} agent (${state.params.episodes} episodes)…`);
    $('agent-train').disabled = true;
    busy = true;
    step = -1;
    let key = store.key('agent', set);
    try {
      const shown = await app.pipeline.shownSubgoals([set]);
      key = store.key('agent', set);
      const req = app.requests.train(state, set, shown);
      // On a training worker, not the stage worker, so a long training can be cancelled
      // (which ends that worker) and does not hold up the other cards' stages.
      const w = app.training.trainingPool()[0];
      // `train` is the second module's (docs/page.md, Loading): fetched and compiled once.
      if (!w.more) info(`Loading the core's second module for the trained agent, then training one ${setLabel(set)} agent (${state.params.episodes} episodes)…`);
      const episodes = req.agent?.episodes ?? 0;
      const onProgress = (n) => info(`Training one ${setLabel(set)} agent: ${n} of ${episodes} episodes…`);
      const { result, ms } = await app.training.track({ cancel: () => w.terminate() }, w.call('train', req, { onProgress, more: app.requests.needsMore('train', req) }));
      result.frames = framesOf(result);
      step = -1;
      store.put('agent', key, result, set);
      const steps = result.steps ?? [];
      const tail = steps.slice(-20);
      const mean = tail.reduce((x, y) => x + y, 0) / Math.max(1, tail.length);
      const cells = (result.subgoals ?? []).map(([r, c]) => `(${r},${c})`).join(' ') || 'none';
      // This card trains on the world's destination whatever the Train card's protocol.
      const run1 = state.params.protocol === 'same-task' ? 'run 1 of the experiment' : 'run 1 of the experiment under the same task (this card does not run the transfer protocols)';
      const whose = set in SHOWN_SETS ? `L = the options shown: ${cells}`
        : set.includes('L') ? `${run1}, whose own demonstrations gave L = ${cells}` : run1;
      store.put('note:agent', key, `${setLabel(result.set)} (${whose}): ${steps.length} episodes, last ${tail.length} average ${mean.toFixed(1)} steps, ${result.capped} capped. Tint = the greedy option in each state · ${ms.toFixed(0)} ms in a worker`, set);
      $('layer-agent').checked = true;
      app.view.draw();
    } catch (e) {
      store.drop('agent');
      if (isCancelled(e)) store.put('note:agent', store.key('agent', set), 'Cancelled.', set);
      else store.put('note:agent', key, `Could not train: ${table.words(e.message)}`, set);
    } finally {
      $('agent-train').disabled = app.training.busy();
      busy = false;
    }
  };
  $('agent-cancel').onclick = () => app.training.cancel();
  $('agent-retrain').onclick = () => $('agent-train').click();
  $('agent-play').onclick = () => {
    const a = store.current('agent');
    if (!a) return;
    clearInterval(timer);
    const frames = a.frames;
    step = 0;
    const delay = Math.max(16, Math.min(150, 6000 / frames.length));
    const show = () => {
      const st = frames[step];
      const what = st.end
        ? (a.rollout_end.reached ? 'reached the destination' : `stopped after ${a.rollout.length} steps without reaching it`)
        : st.option == null ? 'a random primitive move (no option can start here)'
          : table.actions.includes(a.option_names[st.option]) ? `the primitive move ${a.option_names[st.option]}` : `option ${a.option_names[st.option]}`;
      info(`step ${Math.min(step + 1, a.rollout.length)} / ${a.rollout.length} · ${what}`);
      app.view.draw();
    };
    show();
    timer = setInterval(() => {
      if (step >= frames.length - 1) { clearInterval(timer); return; }
      step++;
      show();
    }, delay);
  };

  function render() {
    const agent = store.current('agent');
    const stale = store.status('agent') === 'stale';
    $('agent-stale').hidden = !stale;
    $('agent-play').disabled = !agent;
    if (agent !== shownAgent) {
      shownAgent = agent;
      $('agent-legend').replaceChildren(...(agent ? legendOf(agent, table.actions) : []));
      if (!agent) stop();
    }
    if (step < 0 && !busy) info(store.current('note:agent') ?? (stale ? 'The world or a setting changed since this agent was trained.' : hint));
  }

  return {
    render,
    stop,
    /** The played episode's frame (-1: none). */
    step: () => step,
  };
}
