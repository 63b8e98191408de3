// The link and saved work: the fragment is rewritten with `history.replaceState` after
// every change (debounced while fields are typed in; at once at the end of a stroke on
// the grid, so a reload right after it opens the painted world; any write still waiting
// is made when the page is hidden), saved in localStorage only after the user's own edits (so
// opening someone's link or a broken one never overwrites saved work), Copy link, a link
// opened over the page (one Undo away), the article's "try this" links, and offline use.
// Links are read and written by the core's codec (`core.codec`, src/link through wasm),
// the same code as the command line's `link decode` / `link encode` and the Python
// package's `World.from_link`.
import { $ } from './dom.js';
import { defaultState, presetState } from './worldcard.js';

const SAVE_KEY = 'options-playground/state';

/** A link the codec refused (its message says why), not a failure of the page. */
const isLinkError = (e) => e instanceof Error && e.name === 'LinkError';

/** The saved work, or null (unreadable saved work is ignored, never deleted). */
function readSaved(codec) {
  try {
    const text = localStorage.getItem(SAVE_KEY);
    return text ? codec.decode(text) : null;
  } catch {
    return null;
  }
}

/**
 * The state the page opens with: the link's, else the saved work, else the default world;
 * a link that cannot be opened says why. Returns {state, fromLink}.
 */
export function initialState(core, table, say) {
  let fromLink = null;
  try {
    fromLink = core.codec.decode(location.hash);
  } catch (e) {
    const saved = readSaved(core.codec);
    say(`This link could not be opened: ${isLinkError(e) ? e.message : 'it is malformed'}. ${saved ? 'Your saved work was loaded instead.' : 'The default world was loaded instead.'}`, 'error');
    return { state: saved ?? defaultState(core, table), fromLink: false };
  }
  return { state: fromLink ?? readSaved(core.codec) ?? defaultState(core, table), fromLink: !!fromLink };
}

/** The link; owns its debounce timer and whether edits are saved yet. */
export function createLink(app) {
  const { state, table, core } = app;
  const encode = (s) => core.codec.encode(s);
  let timer = 0;
  let waiting = null; // the write the timer will make: {save}
  let autosave = false; // only the user's own edits overwrite saved work

  function write({ save }) {
    clearTimeout(timer);
    waiting = null;
    let text;
    try {
      text = encode(state);
    } catch (e) {
      // The page made a state its codec refuses: a bug, said, and the old link kept.
      app.msg.say(`The link could not be written: ${e.message ?? e}.`, 'error');
      return;
    }
    history.replaceState(null, '', `#${text}`);
    if (save && autosave) {
      try { localStorage.setItem(SAVE_KEY, text); $('saved').textContent = 'Saved in this browser'; } catch { $('saved').textContent = 'Could not save (storage full?)'; }
    }
  }
  /**
   * The state changed: the fragment follows (and saved work, once the user has edited),
   * 120 ms after the last of a burst of changes, or at once (`now`).
   */
  function changed({ save = true, now = false } = {}) {
    clearTimeout(timer);
    waiting = { save: save || !!waiting?.save };
    if (now) { write(waiting); return; }
    timer = setTimeout(() => write(waiting), 120);
  }
  // Leaving or hiding the page: the write that is still waiting is made now.
  window.addEventListener('pagehide', () => { if (waiting) write(waiting); });
  document.addEventListener('visibilitychange', () => { if (document.hidden && waiting) write(waiting); });

  $('share').onclick = async () => {
    const url = `${location.origin}${location.pathname}#${encode(state)}`;
    history.replaceState(null, '', url);
    try {
      await navigator.clipboard.writeText(url);
      app.msg.say(`Link copied (${url.length} characters). Opening it reproduces this experiment number for number.`);
    } catch {
      app.msg.say(`Copy this link: ${url}`);
    }
  };
  window.addEventListener('hashchange', () => {
    if (location.hash.slice(1) === encode(state)) return;
    try {
      const next = core.codec.decode(location.hash);
      if (!next) return;
      app.editor.pushUndo(app.editor.snapshot()); // the world before the link stays one Undo away
      Object.assign(state, next);
      app.worldCard.replaced();
    } catch (e) {
      app.msg.say(`This link could not be opened: ${e.message}. Your current work is unchanged.`, 'error');
    }
  });
  if ('serviceWorker' in navigator && location.protocol.startsWith('http')) {
    navigator.serviceWorker.register('./sw.js').catch(() => {});
  }

  // The article's "try this" links: page states, encoded like any shared link.
  const tries = {
    paper: () => defaultState(core, table),
    // A free hallway cell, the paper's [45] (its setup's destination, as the core reads it).
    hallway: () => ({ ...defaultState(core, table), destination: app.paperSetups.find((s) => s.label === '45').destination }),
    big: () => ({ ...presetState(core, table.byName.preset.def, 32, 32), params: { ...table.defaults(), episodes: 300 } }),
    hand: () => { const s = defaultState(core, table); Object.assign(s.params, { demo_use: 'both', sets: ['A', 'L', 'A+L', 'L shown'] }); return s; },
    strict: () => { const s = defaultState(core, table); s.params.consistency = 'strict'; return s; },
  };
  // The field a link changes, where it is one (unfolded and highlighted after the link
  // is opened, so the change is seen).
  const changes = { strict: 'consistency' };
  /** The article's try-this links, once the article is in the page. */
  const wireTries = () => { for (const a of document.querySelectorAll('[data-try]')) {
    a.href = `#${encode(tries[a.dataset.try]())}`;
    a.addEventListener('click', () => {
      setTimeout(() => {
        const name = changes[a.dataset.try];
        const el = name && $(`param-${name}`);
        if (!el) { $('grid').scrollIntoView({ behavior: 'smooth', block: 'center' }); return; }
        for (let d = el.closest('details'); d; d = d.parentElement?.closest('details')) d.open = true;
        el.classList.add('changed');
        el.scrollIntoView({ behavior: 'smooth', block: 'center' });
        setTimeout(() => el.classList.remove('changed'), 4000);
      }, 0);
    });
  } };
  // The article under the tool (article.html), loaded when the reader comes near it: a
  // first visit that stays with the tool does not download it.
  let article = null;
  const loadArticle = () => {
    article ??= fetch(new URL('./article.html', import.meta.url)).then((r) => {
      if (!r.ok) throw new Error(`article.html answered ${r.status}`);
      return r.text();
    }).then((html) => {
      $('about-body').innerHTML = html;
      wireTries();
    }).catch(() => {
      article = null;
      $('about-body').querySelector('p').textContent = 'The article could not be loaded (offline before it was ever read?).';
    });
    return article;
  };
  new IntersectionObserver((entries, io) => {
    if (entries.some((x) => x.isIntersecting)) { io.disconnect(); loadArticle(); }
  }, { rootMargin: '200px 0px' }).observe($('about'));

  return {
    changed,
    /** The user edited: from now on their work is saved (`now`: the link written at once, not debounced). */
    edited({ now = false } = {}) { autosave = true; changed({ now }); app.live?.changed(); },
    /** The state as a link's fragment (without `#`). */
    encode: () => encode(state),
  };
}
