// Offline support: network first (so a rebuild shows at once), the cache when offline.
// Every successful same-origin GET refreshes the cache; install precaches the app shell.
// The page may be served from any sub-path (…/sub/path/sw.js): the shell's URLs are
// relative to this script, its scope is this script's folder (the default), and the
// cache is named after that scope, so two copies of the page on one origin (two paths
// of a static host) neither share nor delete each other's caches. The server's
// `Cache-Control: no-cache` and validators make the network fetches revalidations
// (a 304, no body) when nothing changed.
const PREFIX = 'options-playground-';
const CACHE = `${PREFIX}v3 ${self.registration.scope}`;
// './' is the page (index.html under its folder's URL, as it is visited); fetching
// './index.html' too would download the page a second time.
const SHELL = ['./', './style.css', './article.html', './agent.js', './canvasframe.js', './chart.js', './colours.js', './compare.js',
  './controls.js', './core.js', './dom.js', './editor.js', './gridlayers.js', './gridview.js', './legend.js',
  './link.js', './messages.js', './paperview.js', './pipeline.js', './plan.js',
  './playground.js', './pool.js', './protocol.js', './requests.js', './results.js', './schema.js', './store.js',
  './testapi.js', './training.js', './live.js', './stats.js', './view.js', './waypoints.js', './worker.js', './worldcard.js',
  './pkg/options_playground.js', './pkg/options_playground_bg.wasm', './pkg/schema-more.json'];
// The second module (pkg/options_playground_more_bg.wasm, the discovery methods) is not
// in the shell: it is cached, as every fetched file is, when a card first needs it, and
// from then on it works offline too.

/** Is `key` an older cache of this scope (or the one name all scopes used to share)? */
const stale = (key) => key !== CACHE && (key === `${PREFIX}v1` || (key.startsWith(PREFIX) && key.endsWith(` ${self.registration.scope}`)));

// The shell is taken from the HTTP cache when it is there (the page has just loaded it,
// so this costs no request); what it lacks is fetched. The fetch handler below refreshes
// every file the page fetches, so a copy from before a rebuild does not stay.
self.addEventListener('install', (e) => {
  e.waitUntil(caches.open(CACHE).then((c) => Promise.all(SHELL.map(async (url) => {
    const res = await fetch(url, { cache: 'force-cache' });
    if (!res.ok) throw new Error(`${url} answered ${res.status}`);
    await c.put(url, res);
  }))).then(() => self.skipWaiting()));
});
self.addEventListener('activate', (e) => {
  e.waitUntil(caches.keys().then((keys) => Promise.all(keys.filter(stale).map((k) => caches.delete(k)))).then(() => self.clients.claim()));
});
self.addEventListener('fetch', (e) => {
  const req = e.request;
  if (req.method !== 'GET' || new URL(req.url).origin !== self.location.origin) return;
  e.respondWith((async () => {
    try {
      const res = await fetch(req);
      if (res.ok) {
        const copy = res.clone();
        e.waitUntil(caches.open(CACHE).then((c) => c.put(req, copy)));
      }
      return res;
    } catch {
      const cache = await caches.open(CACHE);
      const hit = await cache.match(req, { ignoreSearch: true });
      if (hit) return hit;
      if (req.mode === 'navigate') {
        const page = await cache.match('./');
        if (page) return page;
      }
      throw new Error('offline and not cached');
    }
  })());
});
