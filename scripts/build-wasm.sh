#!/usr/bin/env bash
# Builds the wasm package into www/pkg (release, wasm-opt from npm's binaryen applied).
#   scripts/build-wasm.sh            for the page (--target web)
#   scripts/build-wasm.sh --node     for Node scripts (into target/pkg-node)
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"
if [ "${1:-}" = "--node" ]; then
  wasm-pack --log-level warn build --release --target nodejs --mode no-install --no-pack --out-dir target/pkg-node
  # The root package.json says "type": "module"; this output is CommonJS.
  echo '{"type": "commonjs"}' > target/pkg-node/package.json
else
  wasm-pack --log-level warn build --release --target web --mode no-install --no-pack --out-dir www/pkg
fi
