#!/usr/bin/env bash
# The live console's bundle: build_console.sh SRC WORK OUT
#   SRC  services/monitor/console (package.json, package-lock.json, index.html, src/)
#   WORK where npm ci installs (uPlot, three.js, Foxglove's client and decoder, esbuild)
#   OUT  what lunar-monitor serves: index.html, console.js (esbuild's bundle), the style sheets
set -euo pipefail
src=$1
work=$2
out=$3
mkdir -p "$work" "$out"
cp "$src/package.json" "$src/package-lock.json" "$work/"
# npm ci again only when the lock file changed.
if ! cmp -s "$src/package-lock.json" "$work/node_modules/.lunar-console-lock" 2> /dev/null; then
  (cd "$work" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$src/package-lock.json" "$work/node_modules/.lunar-console-lock"
fi
rm -rf "$work/src"
cp -r "$src/src" "$work/src"
# The source map names each frame of a page error's stack (integration.console prints it).
rm -rf "$work/dist"
(cd "$work" && ./node_modules/.bin/esbuild src/main.js --bundle --format=esm --minify --sourcemap --log-level=warning \
  --outfile=dist/console.js)
cp "$src/index.html" "$src/src/style.css" "$work/node_modules/uplot/dist/uPlot.min.css" "$work/dist/console.js.map" "$out/"
cp "$work/dist/console.js" "$out/console.js.part"
mv "$out/console.js.part" "$out/console.js"
