#!/usr/bin/env bash
# Builds the wasm package (release, wasm-opt from npm's binaryen applied).
#   scripts/build-wasm.sh            for the page (--target web) into www/pkg
#   scripts/build-wasm.sh --node     for Node scripts (into target/pkg-node)
#   scripts/build-wasm.sh --bench    for scripts/bench.mjs: Node, with the `bench` feature
#                                    (the benchKernel export), into target/pkg-bench
#   scripts/build-wasm.sh --out DIR  for the page, into DIR (scripts/build-site.sh)
# The page's package holds two modules with one JavaScript glue (docs/page.md, Loading):
#   options_playground_bg.wasm       the first screen's: every stage but `discover`,
#                                    `train`, `paper-setups` and `paper-verdicts` (feature
#                                    `page`: edit, plan, demonstrations, learn options,
#                                    experiments under the same task, summary, schema)
#   options_playground_more_bg.wasm  fetched when a card needs it (feature `page-more`:
#                                    the first's stages and the discovery methods, their
#                                    quality measures and their sets, the trained agent's
#                                    `train`, the paper's setups and verdicts, the
#                                    transfer protocols held-out and switch)
#   paper-claims.json                the paper's claims before a run (the second module's
#                                    `paper-verdicts` on no outcomes), for the paper view
#   schema-more.json                 what the second module's `schema` stage adds to the
#                                    first's (www/schema.js schemaDelta), without the help
#                                    the page never shows (pageTarget): with it the page's
#                                    table lists every set and method before the second
#                                    module is loaded
# wasm-bindgen writes the same glue for both (the exports do not depend on the features);
# the build checks that it does.
# Cargo's build directory is $CARGO_TARGET_DIR when set (wasm-pack asks cargo), else
# target/; the Node packages land in target/ of the checkout either way.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"
build() { wasm-pack --log-level warn build --release --mode no-install --no-pack "$@"; }
page() {
  local out tmp
  mkdir -p "$1"
  out="$(cd "$1" && pwd)"
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' RETURN
  build --target web --out-dir "$out" -- --no-default-features --features page
  build --target web --out-dir "$tmp" -- --no-default-features --features page-more
  if ! cmp -s "$tmp/options_playground.js" "$out/options_playground.js"; then
    echo "[build-wasm] the two modules' JavaScript glue differs: the page loads both with one (scripts/build-wasm.sh)" >&2
    exit 1
  fi
  mv "$tmp/options_playground_bg.wasm" "$out/options_playground_more_bg.wasm"
  # The page's table, from the second module (so the first screen lists every set and
  # method without loading it): what its schema stage adds to the first's, as a patch,
  # without the help the page never shows, checked to give the page the same table as
  # the second's schema. Both modules run under Node (one glue, two instances: a fresh
  # import of the glue per module).
  node --input-type=module -e '
    import { readFileSync, writeFileSync } from "node:fs";
    import { pathToFileURL } from "node:url";
    import { isDeepStrictEqual } from "node:util";
    const [dir, www] = process.argv.slice(1);
    const coreOf = async (wasm, tag) => {
      const glue = await import(`${pathToFileURL(`${dir}/options_playground.js`)}?${tag}`);
      glue.initSync({ module: readFileSync(`${dir}/${wasm}`) });
      return glue;
    };
    const more = await coreOf("options_playground_more_bg.wasm", "more");
    const first = JSON.parse((await coreOf("options_playground_bg.wasm", "first")).run("schema", "{}"));
    const full = JSON.parse(more.run("schema", "{}"));
    // The paper'"'"'s claims before a run (each "not run"), for the paper view.
    writeFileSync(`${dir}/paper-claims.json`, more.run("paper-verdicts", "{\"outcomes\": []}") + "\n");
    const { schemaDelta, withDelta, pageTarget, pageSchema } = await import(pathToFileURL(`${www}/schema.js`));
    const target = pageTarget(first, full);
    const delta = schemaDelta(first, target) ?? { "@obj": {} };
    if (!isDeepStrictEqual(withDelta(first, delta), target)) throw new Error("the schema patch does not give the second module'"'"'s schema (without the words the page does not show)");
    // The page reads the same table from the patched schema as from the second module'"'"'s own.
    const plain = (t) => JSON.parse(JSON.stringify({ ...t, stages: Object.fromEntries(Object.entries(t.stages).map(([k, m]) => [k, [...m.keys()]])) }));
    if (!isDeepStrictEqual(plain(pageSchema(withDelta(first, delta))), plain(pageSchema(full)))) throw new Error("the page'"'"'s table from the schema patch differs from the second module'"'"'s");
    writeFileSync(`${dir}/schema-more.json`, JSON.stringify(delta) + "\n");
  ' "$out" "$PWD/www"
}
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
    page "$2"
    ;;
  "")
    page www/pkg
    ;;
  *)
    echo "usage: scripts/build-wasm.sh [--node | --bench | --out DIR]" >&2
    exit 2
    ;;
esac
