#!/usr/bin/env bash
# Writes the page as a self-contained static folder for any static host, under any
# sub-path (every URL in it is relative): the files of www/ and the wasm package built in
# release with wasm-opt (as scripts/build-wasm.sh builds it), its JavaScript and CSS
# minified; nothing else.
#   scripts/build-site.sh [DIR]              build the wasm into DIR/pkg (default dist/site)
#   scripts/build-site.sh --no-build [DIR]   copy the already built www/pkg instead
# Serve it to try it: node scripts/serve.mjs --root DIR [--base /sub/path/].
set -euo pipefail
cd "$(dirname "$0")/.."
build=1
if [ "${1:-}" = "--no-build" ]; then build=0; shift; fi
out="${1:-dist/site}"
case "$out" in ""|/|.|..) echo "[build-site] refusing to write to '$out'" >&2; exit 2;; esac

rm -rf "$out"
mkdir -p "$out/pkg"
# The default folder is a build output: keep it out of git.
[ "$out" = dist/site ] && [ ! -e dist/.gitignore ] && echo '*' > dist/.gitignore
# The page: what www/ holds except the wasm package (built or copied below).
for f in www/*; do
  if [ -f "$f" ]; then cp "$f" "$out/"; fi
done
if [ "$build" = 1 ]; then
  scripts/build-wasm.sh --out "$out/pkg"
else
  [ -f www/pkg/options_playground_bg.wasm ] || { echo "[build-site] www/pkg is missing: run scripts/build-wasm.sh" >&2; exit 2; }
  cp www/pkg/options_playground.js www/pkg/options_playground_bg.wasm "$out/pkg/"
fi
# Only what the page loads: not the TypeScript declarations or wasm-pack's .gitignore.
find "$out/pkg" -type f ! -name options_playground.js ! -name options_playground_bg.wasm -delete
# Minified, file by file (names, modules and relative URLs unchanged): what a visitor
# downloads. esbuild comes from npm (package.json); www/ stays the readable source.
esbuild="$PWD/node_modules/.bin/esbuild"
[ -x "$esbuild" ] || { echo "[build-site] esbuild is missing: run scripts/setup.sh" >&2; exit 2; }
for f in $(find "$out" -type f \( -name '*.js' -o -name '*.css' \)); do
  fmt=(); case "$f" in *.js) fmt=(--format=esm);; esac
  "$esbuild" "$f" --minify "${fmt[@]}" --log-level=warning --allow-overwrite --outfile="$f"
done
# GitHub Pages (when published from a branch) must not run Jekyll over the folder.
touch "$out/.nojekyll"

total=0
for f in $(cd "$out" && find . -type f ! -name .nojekyll | sort); do
  total=$((total + $(gzip -9 -c "$out/$f" | wc -c)))
done
echo "[build-site] $out: $(find "$out" -type f ! -name .nojekyll | wc -l) files, $(awk "BEGIN {printf \"%.1f\", $total / 1024}") KB gzip"
