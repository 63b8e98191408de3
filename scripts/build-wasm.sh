#!/usr/bin/env bash
# Builds the wasm package (release, wasm-opt from npm's binaryen applied).
#   scripts/build-wasm.sh            for the page (--target web) into www/pkg
#   scripts/build-wasm.sh --node     for Node scripts (into target/pkg-node)
#   scripts/build-wasm.sh --bench    for scripts/bench.mjs: Node, with the `bench` feature
#                                    (the benchKernel export), into target/pkg-bench
#   scripts/build-wasm.sh --out DIR  for the page, into DIR (scripts/build-site.sh)
# Cargo's build directory is $CARGO_TARGET_DIR when set (wasm-pack asks cargo), else
# target/; the Node packages land in target/ of the checkout either way.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"
build() { wasm-pack --log-level warn build --release --mode no-install --no-pack "$@"; }
case "${1:-}" in
  --node)
    build --target nodejs --out-dir target/pkg-node
    # The root package.json says "type": "module"; this output is CommonJS.
    echo '{"type": "commonjs"}' > target/pkg-node/package.json
    ;;
  --bench)
    build --target nodejs --out-dir target/pkg-bench -- --features bench
    echo '{"type": "commonjs"}' > target/pkg-bench/package.json
    ;;
  --out)
    [ -n "${2:-}" ] || { echo "usage: scripts/build-wasm.sh --out DIR" >&2; exit 2; }
    mkdir -p "$2"
    build --target web --out-dir "$(cd "$2" && pwd)" -- --no-default-features --features discover
    ;;
  "")
    # The page's module: only the stages the page calls (Cargo.toml, feature all-stages).
    build --target web --out-dir www/pkg -- --no-default-features --features discover
    ;;
  *)
    echo "usage: scripts/build-wasm.sh [--node | --bench | --out DIR]" >&2
    exit 2
    ;;
esac
