#!/usr/bin/env bash
# Installs what is missing, builds the wasm (release, wasm-opt) and serves the playground
# on http://127.0.0.1:${PORT:-8080}/ with the four-rooms preset loaded.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build-wasm.sh
url="http://127.0.0.1:${PORT:-8080}/"
# Open a browser when there is a display to open it on.
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && command -v xdg-open >/dev/null; then
  (sleep 1; xdg-open "$url" >/dev/null 2>&1 || true) &
fi
exec node scripts/serve.mjs "${PORT:-8080}"
