#!/usr/bin/env bash
# JavaScript tests, run by tools/test.sh after the native suites:
#   1. builds the WebAssembly package (dist/) when it is missing or older than its sources
#   2. tsc --noEmit --strict on the package's .d.ts files (tests/node/types-check*.ts: a consumer
#      with the DOM lib and one with only @types/node)
#   3. node --test tests/node/  (needs the native CLI: $RIGSTREAM_CLI, default build/rigstream)
#   4. the browser tests, when tests/browser/run.mjs exists
#   5. the serving load tests (tests/load/: nginx in front of the server, 100 viewers of a live
#      game; nginx serving a producer's folder), about a minute
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash tools/build-wasm.sh --if-stale

export RIGSTREAM_CLI="${RIGSTREAM_CLI:-$root/build/rigstream}"
if [ ! -x "$RIGSTREAM_CLI" ]; then
  bash tools/native-build.sh build
fi

echo "== tsc --noEmit --strict (package types: with the DOM lib, and Node.js only)"
node_modules/.bin/tsc -p tests/node/tsconfig.json --noEmit --strict
node_modules/.bin/tsc -p tests/node/tsconfig-node.json --noEmit --strict

echo "== node --test tests/node/"
node --test tests/node/

if [ -f tests/browser/run.mjs ]; then
  echo "== browser tests"
  node tests/browser/run.mjs
fi

echo "== example apps"
node tests/examples/run.mjs

echo "== serving load tests (nginx in front, tests/load/)"
node --test tests/load/
