// The one module that owns wasm handles on the main thread: the editable World (with its
// cached plan, for the live heatmap). Everything it returns is a copy (typed arrays,
// plain objects); nothing keeps a view into wasm memory.
// The wasm is fetched and compiled once, here; the compiled WebAssembly.Module (`module`)
// goes to every worker the page starts (pool.js workerFactory: a Module can be posted, and
// a worker instantiates it without fetching or compiling anything).
// The page has two modules with one glue (scripts/build-wasm.sh): the first screen's,
// loaded here, and the second (`more`: the discovery methods and their quality measures),
// fetched and compiled the first time a card needs it, for the workers only. The page's
// table is the second module's schema (`schema`): the first's with what the second adds
// (pkg/schema-more.json, schema.js withDelta), so the first screen lists every set and
// method before the second module is loaded.
import init, { World, LinkCodec, hasPanicked, version, stages, run } from './pkg/options_playground.js';
import { asciiRows, dynamicsArgs } from './requests.js';
import { withDelta } from './schema.js';

const WASM_URL = new URL('./pkg/options_playground_bg.wasm', import.meta.url);
const MORE_URL = new URL('./pkg/options_playground_more_bg.wasm', import.meta.url);
const SCHEMA_URL = new URL('./pkg/schema-more.json', import.meta.url);

/**
 * Fetches and compiles the wasm: streaming (compiling while the bytes arrive), or, when
 * that fails (a server that does not say application/wasm), from the whole response.
 */
export async function compileWasm(url = WASM_URL) {
  if (WebAssembly.compileStreaming) {
    try {
      return await WebAssembly.compileStreaming(fetch(url));
    } catch {
      // Fall through: fetch again (a revalidation) and compile the bytes.
    }
  }
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url} answered ${res.status}`);
  return WebAssembly.compile(await res.arrayBuffer());
}

/**
 * What the second module's schema adds to the first's, as build-wasm.sh wrote it: in the
 * page itself when scripts/build-site.sh put it there (one request fewer), else fetched.
 */
async function fetchSchemaDelta() {
  const inline = globalThis.document?.getElementById('schema-more');
  if (inline) return JSON.parse(inline.textContent);
  const res = await fetch(SCHEMA_URL);
  if (!res.ok) throw new Error(`${SCHEMA_URL} answered ${res.status}`);
  return res.json();
}

export async function loadCore() {
  const [module, delta] = await Promise.all([compileWasm(), fetchSchemaDelta()]);
  await init({ module_or_path: module });
  const schema = withDelta(JSON.parse(run('schema', '{}')), delta);
  // The second module, compiled once when first asked for (a failure, e.g. offline
  // before it was ever loaded, is said to that caller and tried again on the next ask).
  let more = null;
  let world = World.fromPreset('four-rooms-pond', 0, 0, 0);
  const gridOf = (wd) => ({ width: wd.width, height: wd.height, cells: wd.cells(), destination: Array.from(wd.destination()) });
  const replace = (next) => { world.free(); world = next; };
  return {
    module,
    schema,
    /**
     * The page's link codec (link.js): the core's (src/link), holding the page's table
     * (schema.js pageSchema of `schema`); throws, naming the field, when it lacks one.
     */
    makeCodec: (table) => LinkCodec.fromTable(table),
    /** Resolves to the second module (compiled once; fetched when first asked for). */
    more() {
      more ??= compileWasm(MORE_URL).catch((e) => {
        more = null;
        throw new Error(`the second part of the core (the discovery methods) could not be loaded: ${e.message ?? e}`);
      });
      return more;
    },
    /** Whether the second module has been asked for. */
    moreAsked: () => more !== null,
    version: version(),
    stages: stages(),
    hasPanicked,
    /** A JSON stage on the main thread (the quick ones: schema, summary), parsed. */
    run: (stage, request) => JSON.parse(run(stage, JSON.stringify(request))),
    /** A preset's grid as page state fields (a temporary handle, freed at once). */
    presetGrid(name, width, height, seed) {
      const wd = World.fromPreset(name, width, height, seed);
      try { return gridOf(wd); } finally { wd.free(); }
    },
    /** The hand-made subgoals H a preset comes with at a size, as [[row, col], …]. */
    presetSubgoals(name, width, height) {
      const flat = World.presetSubgoals(name, width, height);
      return Array.from({ length: flat.length / 2 }, (_, k) => [flat[2 * k], flat[2 * k + 1]]);
    },
    /** Parses an ASCII map into grid fields; throws the core's message on bad input. */
    parseAscii(text) {
      const wd = World.fromAscii(text);
      try { return gridOf(wd); } finally { wd.free(); }
    },
    setWorld(state) { replace(World.fromAscii(asciiRows(state).join('\n'))); },
    /** `d`: a request's `dynamics` ({p_intended, gamma, rewards: {free, pond, destination}}). */
    setDynamics(d) { world.setDynamics(...dynamicsArgs(d)); },
    setCell(r, c, code) { return world.setCell(r, c, code); },
    setDestination(r, c) { world.setDestination(r, c); },
    resize(w, h) { world.resize(w, h); },
    gridState() { return gridOf(world); },
    plan() {
      const info = world.planInfo(); // serde_wasm_bindgen gives a Map for a JSON object
      return { values: world.values(), optimal: world.optimal(), info: info instanceof Map ? Object.fromEntries(info) : info };
    },
  };
}
