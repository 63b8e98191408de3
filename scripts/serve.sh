#!/usr/bin/env bash
# Installs what is missing, builds the page (wasm in release with wasm-opt; JavaScript and
# CSS minified, as scripts/build-site.sh writes it for hosting) and serves it on
# http://127.0.0.1:${PORT:-8080}/ with the four-rooms preset loaded.
#   scripts/serve.sh          the built page, from dist/site (what a visitor downloads)
#   scripts/serve.sh --dev    www/ itself, unminified (edit a file, reload the page)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build-wasm.sh
root=www
if [ "${1:-}" != "--dev" ]; then
  scripts/build-site.sh --no-build dist/site
  root=dist/site
fi
url="http://127.0.0.1:${PORT:-8080}/"
# Open a browser when there is a display to open it on.
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && command -v xdg-open >/dev/null; then
  (sleep 1; xdg-open "$url" >/dev/null 2>&1 || true) &
fi
exec node scripts/serve.mjs "${PORT:-8080}" --root "$root"
