// Offline support: network first (so a rebuild shows at once), the cache when offline.
// Every successful same-origin GET refreshes the cache; install precaches the app shell.
const CACHE = 'options-playground-v1';
const SHELL = ['./', './index.html', './style.css', './playground.js', './core.js', './schema.js', './codec.js', './requests.js',
  './gridview.js', './chart.js', './pool.js', './worker.js', './paper.js', './pkg/options_playground.js', './pkg/options_playground_bg.wasm'];

self.addEventListener('install', (e) => {
  e.waitUntil(caches.open(CACHE).then((c) => c.addAll(SHELL)).then(() => self.skipWaiting()));
});
self.addEventListener('activate', (e) => {
  e.waitUntil(caches.keys().then((keys) => Promise.all(keys.filter((k) => k !== CACHE).map((k) => caches.delete(k)))).then(() => self.clients.claim()));
});
self.addEventListener('fetch', (e) => {
  const req = e.request;
  if (req.method !== 'GET' || new URL(req.url).origin !== self.location.origin) return;
  e.respondWith((async () => {
    try {
      const res = await fetch(req);
      if (res.ok) {
        const copy = res.clone();
        caches.open(CACHE).then((c) => c.put(req, copy));
      }
      return res;
    } catch {
      const hit = await caches.match(req, { ignoreSearch: true });
      if (hit) return hit;
      if (req.mode === 'navigate') return caches.match('./index.html');
      throw new Error('offline and not cached');
    }
  })());
});
