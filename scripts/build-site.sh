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
  [ -f www/pkg/options_playground_more_bg.wasm ] || { echo "[build-site] www/pkg has no second module: run scripts/build-wasm.sh" >&2; exit 2; }
  cp www/pkg/options_playground.js www/pkg/options_playground_bg.wasm www/pkg/options_playground_more_bg.wasm www/pkg/schema-more.json www/pkg/paper-claims.json "$out/pkg/"
fi
# Only what the page loads: not the TypeScript declarations or wasm-pack's .gitignore.
find "$out/pkg" -type f ! -name options_playground.js ! -name options_playground_bg.wasm \
  ! -name options_playground_more_bg.wasm ! -name schema-more.json ! -name paper-claims.json -delete
esbuild="$PWD/node_modules/.bin/esbuild"
[ -x "$esbuild" ] || { echo "[build-site] esbuild is missing: run scripts/setup.sh" >&2; exit 2; }
# The page's modules bundled into one playground.js, minified: one file gzips ≈ 4.7 KB
# smaller than eleven, and a first visit makes ten requests fewer. The worker (worker.js,
# started by URL) and the wasm glue (pkg/, which the worker imports too) stay files of
# their own. The modules bundled are removed, and the service worker's shell lists the
# files that remain, except the second module: the service worker keeps it when a card
# first loads it (a first visit does not download it).
# The cards loaded only when used (compare.js, paperview.js, agent.js, live.js, waypoints.js, and the
# chart, chart.js, with the first curves: dynamic imports) are bundled
# each on its own under its own name, with copies of what they import (the page's modules
# keep no state, so two copies are as one): the first screen's bundle has none of their
# code, and the service worker keeps them when they are first loaded, as it keeps the
# second module.
lazy=(compare.js paperview.js agent.js live.js waypoints.js chart.js)
"$esbuild" www/playground.js --bundle --format=esm --minify --charset=utf8 --log-level=warning \
  --external:./pkg/options_playground.js "${lazy[@]/#/--external:./}" --metafile="$out/.meta.json" \
  --allow-overwrite --outfile="$out/playground.js"
for f in "${lazy[@]}"; do
  "$esbuild" "www/$f" --bundle --format=esm --minify --charset=utf8 --log-level=warning \
    --external:./pkg/options_playground.js --allow-overwrite --outfile="$out/lazy-$f"
done
node -e '
  const fs = require("fs"), path = require("path");
  const out = process.argv[1];
  const meta = JSON.parse(fs.readFileSync(path.join(out, ".meta.json"), "utf8"));
  fs.rmSync(path.join(out, ".meta.json"));
  for (const input of Object.keys(meta.inputs)) {
    const name = path.basename(input);
    if (name !== "playground.js" && path.dirname(input) === "www" && !process.argv.slice(2).includes(name)) fs.rmSync(path.join(out, name), { force: true });
  }
  // The lazy cards: each bundle takes the name of its source file.
  const lazy = new Set(process.argv.slice(2));
  for (const f of lazy) fs.renameSync(path.join(out, `lazy-${f}`), path.join(out, f));
  const files = [];
  const walk = (dir) => {
    for (const f of fs.readdirSync(path.join(out, dir)).sort()) {
      const rel = dir ? `${dir}/${f}` : f;
      if (fs.statSync(path.join(out, rel)).isDirectory()) walk(rel);
      else if (!["index.html", "sw.js", ".nojekyll", "options_playground_more_bg.wasm", "schema-more.json", "paper-claims.json", "article.html", "style.css"].includes(f) && !(dir === "" && lazy.has(f))) files.push(`./${rel}`);
    }
  };
  walk("");
  const sw = path.join(out, "sw.js");
  const text = fs.readFileSync(sw, "utf8");
  const shell = /const SHELL = \[[^\]]*\];/;
  if (!shell.test(text)) throw new Error("sw.js has no SHELL list to rewrite");
  fs.writeFileSync(sw, text.replace(shell, `const SHELL = ${JSON.stringify(["./", ...files])};`));
' "$out" "${lazy[@]}"
# The rest minified file by file (names, modules and relative URLs unchanged): what a
# visitor downloads. esbuild comes from npm (package.json); www/ stays the readable source.
for f in $(find "$out" -type f \( -name '*.js' -o -name '*.css' \) ! -path "$out/playground.js"); do
  fmt=(); case "$f" in *.js) fmt=(--format=esm);; esac
  "$esbuild" "$f" --minify --charset=utf8 "${fmt[@]}" --log-level=warning --allow-overwrite --outfile="$f"
done
# The page without its source's indentation (each line's leading blanks; line breaks stay,
# so the whitespace between inline elements renders as before). Only safe while the page
# has no <pre> and no <textarea> with text in it.
if grep -q '<pre' "$out/index.html" || grep -qE '<textarea[^>]*>[^<]' "$out/index.html"; then
  echo "[build-site] index.html has preformatted text: its indentation is kept" >&2
else
  sed -i 's/^[[:blank:]]*//' "$out/index.html" "$out/article.html"
fi
# The schema patch the page reads at start (pkg/schema-more.json) and the style sheet,
# inside the page: two requests fewer on a first visit (core.js reads the patch from
# there, or fetches the file; the service worker's shell has neither file).
node -e '
  const fs = require("fs"), path = require("path");
  const out = process.argv[1];
  const page = path.join(out, "index.html");
  const json = fs.readFileSync(path.join(out, "pkg/schema-more.json"), "utf8").trim().replace(/</g, "\\u003c");
  const html = fs.readFileSync(page, "utf8");
  if (!html.includes("</body>")) throw new Error("index.html has no </body>");
  fs.writeFileSync(page, html.replace("</body>", `<script type="application/json" id="schema-more">${json}</script>\n</body>`));
  fs.rmSync(path.join(out, "pkg/schema-more.json"));
  const link = "<link rel=\"stylesheet\" href=\"style.css\">";
  const withCss = fs.readFileSync(page, "utf8");
  if (!withCss.includes(link)) throw new Error("index.html has no style sheet link to inline");
  const css = fs.readFileSync(path.join(out, "style.css"), "utf8").trim();
  fs.writeFileSync(page, withCss.replace(link, () => `<style>${css}</style>`));
  fs.rmSync(path.join(out, "style.css"));
' "$out"
# GitHub Pages (when published from a branch) must not run Jekyll over the folder.
touch "$out/.nojekyll"

total=0
for f in $(cd "$out" && find . -type f ! -name .nojekyll | sort); do
  total=$((total + $(gzip -9 -c "$out/$f" | wc -c)))
done
echo "[build-site] $out: $(find "$out" -type f ! -name .nojekyll | wc -l) files, $(awk "BEGIN {printf \"%.1f\", $total / 1024}") KB gzip"
