// The page's start: loads the core, merges its schema into the page's table, opens the
// link's (or the saved, or the default) world and makes the controllers, which share one
// explicit context, `app`: the state and its store, the core, the table and the request
// builders, the workers, the messages, and each other. Each controller owns its own state
// (controls.js, editor.js, worldcard.js, plan.js, pipeline.js, compare.js, training.js,
// agent.js, paperview.js, link.js, view.js); no module holds state of its own.
import { loadCore } from './core.js';
import { pageSchema } from './schema.js';
import { makeRequests } from './requests.js';
import { Store } from './store.js';
import { workerFactory, LatestRunner, MORE_STAGES } from './pool.js';
import { $, esc, setProp } from './dom.js';
import { createMessages } from './messages.js';
import { createView } from './view.js';
import { createPlanner } from './plan.js';
import { createEditor } from './editor.js';
import { createLink, initialState } from './link.js';
import { createControls } from './controls.js';
import { createWorldCard } from './worldcard.js';
import { createPipeline } from './pipeline.js';
import { createTraining } from './training.js';
import { createProtocol } from './protocol.js';
import { testApi } from './testapi.js';

/**
 * The core's stages the page calls: the first module has these (docs/page.md), and the
 * second module (its schema: the page's table) also MORE_STAGES (pool.js).
 */
const STAGES = ['schema', 'summary', 'demos', 'learn-options', 'experiment-slice', 'experiment-merge'];

/** An error the page has explained on its panel, thrown on to stop the page's module. */
function explained(e) {
  if (e instanceof Error) e.explained = true;
  return e;
}

async function boot() {
  const msg = createMessages();
  let core;
  try {
    core = await loadCore();
  } catch (e) {
    msg.fatal(`The simulation core (WebAssembly) could not be loaded: ${e.message ?? e}. Is this page served over http(s)? Try reloading.`);
    throw explained(e);
  }
  $('version').textContent = `Core ${core.version}.`;
  // The core's description of its requests, sets, methods and presets (the page's table),
  // and the paper's six setups as the core defines them (the preset menu, the paper view).
  let table;
  let paperSetups;
  try {
    const missing = STAGES.filter((s) => !core.stages.includes(s));
    if (missing.length) throw new Error(`it has no stage ${missing.join(', ')}`);
    const more = [...STAGES, ...MORE_STAGES].filter((s) => !core.schema.stage_order?.includes(s));
    if (more.length) throw new Error(`its second part has no stage ${more.join(', ')}`);
    // The second module's paper-setups stage gives the same six (a test in src/api/paper.rs).
    if (!Array.isArray(core.schema.paper_setups)) throw new Error('it lists no paper_setups');
    paperSetups = core.schema.paper_setups.map((x) => ({
      figure: x.figure, title: x.title, preset: x.preset, flavour: x.preset.replace('four-rooms-', ''), label: x.label.replace(/[[\]]/g, ''), destination: x.destination, sets: x.sets,
    }));
    table = pageSchema(core.schema);
    core.codec = core.makeCodec(table);
  } catch (e) {
    msg.fatal(`The simulation core does not describe its requests as this page expects (${e.message}): the page and its core are from different builds. Reload the page.`);
    throw explained(e);
  }
  const { state, fromLink } = initialState(core, table, msg.say);
  core.setWorld(state);
  const requests = makeRequests(table);
  // The one owner of the page's state and of every result derived from it (store.js).
  const store = new Store(state, requests);
  const factory = workerFactory(core.module, () => core.more());
  const workers = { ...factory, stage: factory.make((m) => msg.fatal(`A worker failed: ${m}. It was restarted; your work is saved.`)) };

  const app = {
    core, table, requests, store, state, paperSetups, msg, workers,
    /** Whether the page is ready (the core loaded, the controls built, the world planned). */
    ready: false,
    /** Brings every card in line with the store (called on every frame the page draws). */
    render() {
      app.pipeline.render();
      app.worldCard.render();
      app.protocol.render();
      app.compare.tick();
      app.training.render();
      app.live.tick();
      app.paper.render();
      app.agent.render();
    },
  };
  app.view = createView(app);
  app.plan = createPlanner(app);
  app.editor = createEditor(app);
  app.link = createLink(app);
  app.controls = createControls(app);
  app.worldCard = createWorldCard(app);
  app.protocol = createProtocol(app);
  app.pipeline = createPipeline(app);
  // The comparison card: a worker of its own, started when the card first measures,
  // latest world wins (compare.js). Its code is loaded when the card is first opened (or
  // a link shows a method), like its module: a first visit downloads neither.
  let compareRunner = null;
  let compareCard = null;
  let compareLoading = null;
  const compareDeps = {
    $, esc, store, state, table, requests,
    runner: () => {
      compareRunner ??= new LatestRunner(factory.make((m) => msg.fatal(`The comparison worker failed: ${m}. It was restarted; your work is saved.`)), { abortAfterMs: 300 });
      return compareRunner;
    },
    ready: () => app.ready,
    // The methods' fields, and the demonstrations' (a bad waypoint) for the methods that read them.
    blocked: () => app.controls.blocking(['methods', 'demos']),
    optionsSettled: () => store.status('options') === 'current',
    shown: () => app.view.shown(),
    lPlanted: () => store.current('options')?.planted ?? null,
    generated: () => store.current('demos')?.demonstrations ?? [],
    draw: () => app.view.draw(),
    viewChanged: () => { app.link.edited(); app.view.draw(); },
    trainSets: (sets) => {
      state.params.sets = table.sets.map((s) => s.name).filter((x) => sets.includes(x));
      app.link.edited();
      app.controls.sync();
      app.render();
      $('card-results').scrollIntoView({ behavior: 'smooth', block: 'start' });
      $('train').click();
    },
  };
  app.compare = {
    tick() {
      if (compareCard) { compareCard.tick(); return; }
      if (compareLoading || !($('card-compare').open || state.params.method_view !== 'none')) return;
      compareLoading = import('./compare.js').then((m) => {
        compareCard = m.mountCompare(compareDeps);
        app.view.draw();
      }).catch((e) => {
        compareLoading = null;
        msg.say(`The comparison card could not be loaded: ${e.message ?? e}. Are you offline? It loads once, then works offline.`, 'error');
      });
    },
    overlay: () => compareCard?.overlay() ?? null,
  };
  $('card-compare').addEventListener('toggle', () => app.view.draw()); // opened: load and measure
  app.training = createTraining(app);
  // Live curves: its code is loaded when the switch is first on (a link may have it on).
  let liveView = null;
  let liveLoading = null;
  let liveChanged = false; // a change made while its code loaded
  app.live = {
    tick() {
      if (liveView) { liveView.tick(); return; }
      if (!state.params.live || liveLoading) return;
      liveLoading = import('./live.js').then((m) => {
        liveView = m.createLive(app);
        if (liveChanged) liveView.changed();
        app.render();
      }).catch((e) => {
        liveLoading = null;
        state.params.live = false;
        app.controls.sync();
        msg.say(`Live could not be loaded: ${e.message ?? e}. Are you offline? It loads once, then works offline.`, 'error');
      });
    },
    changed() { if (liveView) liveView.changed(); else if (state.params.live) liveChanged = true; },
    stop: () => liveView?.stop(),
    busy: () => liveView?.busy() ?? false,
  };
  // The trained agent's card: its code is loaded when it is first used (its button), so
  // a first visit does not download it; until then there is no agent to draw.
  let agentView = null;
  let agentLoading = null;
  app.agent = {
    render: () => agentView?.render(),
    stop: () => agentView?.stop(),
    step: () => agentView?.step() ?? -1,
  };
  for (const id of ['agent-train', 'agent-retrain']) {
    $(id).onclick = () => {
      const el = $('agent-info');
      el.dataset.hint ??= el.textContent; // the card's words before any agent, for agent.js
      el.textContent = 'Loading the agent card…';
      agentLoading ??= import('./agent.js').then((m) => { agentView = m.createAgentView(app); app.render(); }).catch((e) => {
        agentLoading = null;
        msg.say(`The agent card could not be loaded: ${e.message ?? e}. Are you offline? It loads once, then works offline.`, 'error');
        throw e;
      });
      agentLoading.then(() => $(id).click(), () => {});
    };
  }
  // The paper view: its code is loaded when its section comes near the screen (or one
  // of its buttons is used before that), so a first visit that does not scroll there does
  // not download it. Until then it draws nothing and its buttons load it first.
  let paperView = null;
  let paperLoading = null;
  const loadPaper = () => {
    paperLoading ??= import('./paperview.js').then((m) => {
      paperView = m.createPaperView(app);
      app.render();
      return paperView;
    }).catch((e) => {
      paperLoading = null;
      msg.say(`The paper view could not be loaded: ${e.message ?? e}. Are you offline? It loads once, then works offline.`, 'error');
      throw e;
    });
    return paperLoading;
  };
  app.paper = {
    render() {
      if (paperView) { paperView.render(); return; }
      for (const id of ['paper-quick', 'paper-full']) setProp($(id), 'disabled', !app.ready || app.training.busy());
    },
    chartOptions: () => paperView?.chartOptions(),
    series: () => paperView?.series() ?? [],
    run: () => paperView?.run() ?? null,
    /** Loads the paper view now (the test API, before it reads the view). */
    load: () => loadPaper(),
  };
  for (const id of ['paper-quick', 'paper-full']) {
    $(id).onclick = () => loadPaper().then(() => $(id).click(), () => {});
  }
  new IntersectionObserver((entries, io) => {
    if (entries.some((x) => x.isIntersecting)) { io.disconnect(); loadPaper().catch(() => {}); }
  }, { rootMargin: '200px 0px' }).observe($('paper'));
  store.subscribe(() => app.view.draw()); // a new result: redraw the grid and the cards

  app.controls.sync();
  app.plan.setDynamics();
  app.plan.replan();
  app.editor.updateButtons();
  app.pipeline.schedule();
  app.link.changed({ save: false });
  // A link that shows a method on the grid opens the comparison card, which measures it.
  if (state.params.method_view !== 'none') $('card-compare').open = true;
  window.__playground = testApi(app);
  app.ready = true;
  // A shared link opens with its world, demonstrations and options; its training is one
  // click away (not run by itself: it may take minutes of someone else's machine).
  if (fromLink) {
    const p = state.params;
    const live = p.live ? ', Live on: it trains again after your first change' : '';
    store.put('note:experiment', store.key('experiment'), `This link's experiment: press Train to reproduce its numbers (${p.live ? p.live_runs : p.repetitions} runs × ${p.episodes} episodes${live}).`);
  }
  app.render();
  document.documentElement.dataset.ready = 'true';
}

await boot();
