#!/usr/bin/env bash
# Rebuild tasp_cli/data/viewer/three-tasp.min.js from the npm registry's three.js:
# only the classes scripts/viewer/three_entry.js names, minified into one IIFE that
# defines the global TASP_THREE, so the viewer page needs no module loader, no network
# and no file beside it. Needs node and npm. Usage: scripts/viewer/vendor_three.sh
set -euo pipefail
THREE_VERSION=0.187.0
ESBUILD_VERSION=0.28.2
here="$(cd "$(dirname "$0")" && pwd)"
out="$here/../../tasp_cli/data/viewer"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --no-audit --no-fund --silent "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
cp "$here/three_entry.js" entry.js
{
  printf '/* three.js %s (https://threejs.org), MIT licence (three.LICENSE beside this\n' "$THREE_VERSION"
  printf '   file): the classes tasp view uses, bundled by scripts/viewer/vendor_three.sh\n'
  printf '   with esbuild %s. Do not edit. */\n' "$ESBUILD_VERSION"
  node_modules/.bin/esbuild entry.js --bundle --minify --format=iife \
    --global-name=TASP_THREE --legal-comments=none --target=es2020 --log-level=warning
} > "$out/three-tasp.min.js"
cp node_modules/three/LICENSE "$out/three.LICENSE"
ls -l "$out/three-tasp.min.js"
