#!/usr/bin/env bash
# Runs every test: installs what is missing first (scripts/setup.sh --browser), then
#   1. formatting and lints (native and wasm32),
#   2. native unit, integration, property and doc tests (the learning loop on every
#      kernel set the CPU has), and the kernel tests under qemu on CPUs without
#      AVX-512 and without AVX2, and on aarch64 (NEON),
#   3. the binding layer and the learning loop's golden hash under Node
#      (wasm-bindgen-test),
#   4. native vs wasm-under-Node byte comparison of seeded requests,
#   5. the page's JavaScript unit tests, the Python package (its wheel built and
#      installed into target/venv, then pytest), and the end-to-end tests in headless
#      Chromium (the scenarios in tests/e2e/, timing checks apart in timing.mjs).
# Reports land in test-output/. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --browser
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"
mkdir -p test-output
step() { printf '\n[test] == %s ==\n' "$*"; }

step "format and lints"
cargo fmt --check
cargo clippy --quiet --all-targets -- -D warnings
cargo clippy --quiet --target wasm32-unknown-unknown --lib --test wasm -- -D warnings
# The page's module: only the stages the page calls (all-stages off, discover on);
# and the bare core without the discovery methods.
cargo clippy --quiet --target wasm32-unknown-unknown --lib --no-default-features --features discover -- -D warnings
cargo clippy --quiet --target wasm32-unknown-unknown --lib --no-default-features -- -D warnings
# The page's two modules as scripts/build-wasm.sh builds them.
cargo clippy --quiet --target wasm32-unknown-unknown --lib --no-default-features --features page -- -D warnings
cargo clippy --quiet --target wasm32-unknown-unknown --lib --no-default-features --features page-more -- -D warnings

step "native tests (unit, integration, property, doc)"
# Property tests draw their cases from a fixed seed here, so this run is repeatable
# (a plain `cargo test` draws fresh cases each time; failures found that way are kept
# in the *.proptest-regressions files and re-run first). Override to explore.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261215}"
cargo test --profile ci
# A core without the transfer protocols (the page's first module): its schema lists only
# what it runs, and it refuses the rest by name.
cargo test --profile ci --lib --no-default-features --features page,paper-setups api::experiment::

step "the kernel sets on CPUs without AVX-512 and without AVX2 (qemu)"
# The native tests above run the learning loop on every kernel set this CPU has (on an
# AVX-512 host: SSE2, AVX2 and AVX-512; src/agents/lanes/). Here the kernel, dispatch
# and reference tests run again under qemu's emulated Haswell (AVX2, no AVX-512) and
# Nehalem (SSE2 only): dispatch must pick avx2 / sse2 there (a test checks
# OPTIONS_PLAYGROUND_EXPECT_KERNELS), the sets the CPU lacks are refused, and the
# command line refuses a forced set the CPU cannot run. (The -cpu flags drop the
# features qemu's TCG does not emulate, which it would otherwise warn about.)
if [ "$(uname -m)" = x86_64 ]; then
  kernel_tests=(agents::lanes agents::fast agents::reference)
  haswell="qemu-x86_64 -cpu Haswell,-pcid,-x2apic,-tsc-deadline,-hle,-invpcid,-rtm"
  nehalem="qemu-x86_64 -cpu Nehalem"
  CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="$haswell" OPTIONS_PLAYGROUND_EXPECT_KERNELS=avx2 \
    cargo test --profile ci --lib -- "${kernel_tests[@]}"
  CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="$nehalem" OPTIONS_PLAYGROUND_EXPECT_KERNELS=sse2 \
    cargo test --profile ci --lib -- "${kernel_tests[@]}"
  cargo build --profile ci --quiet --bin options-playground
  if out="$(OPTIONS_PLAYGROUND_KERNELS=avx2 $nehalem target/ci/options-playground --version 2>&1)"; then
    echo "the command line ran a forced kernel set the CPU lacks: $out" >&2; exit 1
  fi
  case "$out" in
    *"cannot run the kernel set avx2: it lacks avx, avx2"*) ;;
    *) echo "a forced kernel set the CPU lacks was refused with the wrong message: $out" >&2; exit 1 ;;
  esac
fi

step "the learning loop's NEON kernels on aarch64 (cross-built, under qemu)"
# aarch64's one kernel set (pairs of lanes in NEON, src/simd.rs), linted, and its kernel,
# reference and golden-hash tests run on an emulated aarch64.
if [ "$(uname -m)" = x86_64 ]; then
  cargo clippy --quiet --target aarch64-unknown-linux-gnu --lib -- -D warnings
  CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu" \
    cargo test --profile ci --target aarch64-unknown-linux-gnu --lib -- "${kernel_tests[@]}" agents::qlearning
fi

step "binding layer under Node (wasm-bindgen-test)"
cargo test --target wasm32-unknown-unknown --test wasm

step "the learning loop under Node: its golden hash, every loop and switch, bit for bit"
cargo test --release --target wasm32-unknown-unknown --lib bit_identical

step "the native benchmarks still run (each example once, at its smallest)"
# Nothing else runs them (bench_agents --paper once panicked with no test to say so).
cargo build --release --quiet --examples
target/release/examples/bench_agents --quick --paper > /dev/null
rm -rf "${TMPDIR:-/tmp}/bench-agents-paper"
target/release/examples/bench --grid four-rooms-pond learn > /dev/null
target/release/examples/bench_options --only four-rooms-pond --reps 1 --skip-128 > /dev/null
target/release/examples/bench_work > /dev/null

step "native vs wasm under Node: byte-identical results"
cargo build --release --quiet
scripts/build-wasm.sh --node
node tests/node/cross.mjs "$PWD/target/release/options-playground" "$PWD/target/pkg-node/options_playground.js"
node tests/node/world.mjs "$PWD/target/pkg-node/options_playground.js"
# The link codec: the core's (the page's, through wasm) natively and in wasm, and the
# reference tests/js/codec.js, over one corpus.
node tests/node/link.mjs "$PWD/target/release/options-playground" "$PWD/target/pkg-node/options_playground.js"

step "the sensitivity-run script still runs (scripts/variants.mjs, quick scale)"
variants_out="$(mktemp)"
node scripts/variants.mjs --scale quick --only base,strict --out "$variants_out"
grep -q '^## strict: ' "$variants_out" && grep -q '^| strict | pond-0 |' "$variants_out" \
  || { echo "scripts/variants.mjs wrote no strict table or L contents" >&2; exit 1; }
rm -f "$variants_out"

step "the planted-structure script still runs (scripts/planted.mjs, 2 seeds)"
planted_out="$(mktemp)"
node scripts/planted.mjs --seeds 2 --out "$planted_out"
[ "$(grep -c '^| L | ' "$planted_out")" = 3 ] && grep -q '^## Planted structure' "$planted_out" \
  || { echo "scripts/planted.mjs wrote no three tables with L" >&2; exit 1; }
rm -f "$planted_out"

step "the beyond-the-paper script still runs (scripts/beyond.mjs, quick scale)"
beyond_out="$(mktemp)"
node scripts/beyond.mjs --scale quick --out "$beyond_out"
grep -q '^| A∪E | ' "$beyond_out" && [ "$(grep -c '^### Fig' "$beyond_out")" = 18 ] \
  && grep -q '^## Held-out goals' "$beyond_out" && grep -q '^## Goal switch' "$beyond_out" \
  || { echo "scripts/beyond.mjs wrote no six tables per protocol with the method sets" >&2; exit 1; }
rm -f "$beyond_out"

if [ -d tests/js ]; then
  step "page unit tests (node:test)"
  node --test tests/js/
fi

step "the Python package: its wheel, the Gymnasium environment, links, MiniGrid (pytest)"
# The wheel is built from python/ (PyO3, maturin) in its own target directory and
# installed into target/venv (scripts/setup.sh); the tests compare it with the command
# line built above, byte for byte, and with the link corpus's results (tests/node/link.mjs
# --write: the reference codec's, which the core's equals).
export PYO3_PYTHON="$PWD/target/venv/bin/python"
cargo fmt --check --manifest-path python/Cargo.toml
CARGO_TARGET_DIR="$PWD/target/python" cargo clippy --quiet --manifest-path python/Cargo.toml -- -D warnings
rm -f target/wheels/options_playground-*.whl
CARGO_TARGET_DIR="$PWD/target/python" target/venv/bin/maturin build --quiet --release -m python/Cargo.toml -o target/wheels
target/venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/options_playground-*.whl
OPTIONS_PLAYGROUND_BIN="$PWD/target/release/options-playground" MPLBACKEND=Agg \
  target/venv/bin/python -m pytest -q -p no:cacheprovider tests/python

if [ -d tests/e2e ]; then
  step "end-to-end tests in headless Chromium"
  scripts/build-wasm.sh
  # The scenarios (tests/e2e/harness.mjs lists them); each writes test-output/e2e/<name>/.
  for scenario in first-use paper resilience big truth compare trap subpath python transfer waypoints timing; do
    node "tests/e2e/$scenario.mjs"
  done
fi
printf '\n[test] all tests passed\n'
