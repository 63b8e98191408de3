# Builds the static site (scripts/build-site.sh: the page and its wasm, release, wasm-opt)
# and publishes it with GitHub Pages. The site's URLs are relative, so it works under
# the repository's sub-path (https://<owner>.github.io/<repository>/).
# Repository settings → Pages → Source must be "GitHub Actions".
name: pages

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-node@v4
        with:
          node-version: 20
      # wasm-bindgen-cli and wasm-pack take minutes to build: keep them between runs.
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/bin/wasm-bindgen
            ~/.cargo/bin/wasm-bindgen-test-runner
            ~/.cargo/bin/wasm2es6js
            ~/.cargo/bin/wasm-pack
          key: wasm-tools-${{ runner.os }}-${{ hashFiles('scripts/setup.sh') }}
      - name: Toolchain (wasm target, wasm-bindgen-cli, wasm-pack, npm packages)
        run: scripts/setup.sh
      - name: Build the site
        run: scripts/build-site.sh dist/site
      - uses: actions/configure-pages@v5
      - uses: actions/upload-pages-artifact@v3
        with:
          path: dist/site

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
