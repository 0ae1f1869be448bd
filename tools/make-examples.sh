#!/usr/bin/env bash
# Example data for `npm start`, made by the project's own tools (nothing fetched is committed;
# examples/data/ is git-ignored):
#   examples/data/recorded/       a simulated 60 s match, 1 s segments + manifest.json
#   examples/data/clips/<name>/   each BVH clip of ../shared/data/mocap/ (when present), converted
#   examples/data/clips/index.json  the converted clips: [{"name","manifest"}]
# Idempotent: an output is remade only when it is missing or older than the rigstream binary.
# Usage: tools/make-examples.sh [--force]   (RIGSTREAM_BIN overrides build/rigstream)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${RIGSTREAM_BIN:-$root/build/rigstream}"
data="$root/examples/data"
mocap="$root/../shared/data/mocap"
force=0
[ "${1:-}" = "--force" ] && force=1

if [ ! -x "$bin" ]; then
  echo "make-examples: building $bin" >&2
  bash "$root/tools/native-build.sh" build >&2
fi

# up to date: the output exists and is newer than the binary (and than its input, if given)
fresh() {
  local out="$1" input="${2:-}"
  [ $force = 0 ] && [ -f "$out" ] && [ "$out" -nt "$bin" ] && { [ -z "$input" ] || [ "$out" -nt "$input" ]; }
}

# Writes into a temporary folder first, so a half-made output never replaces a good one.
replace_dir() {
  local tmp="$1" dest="$2"
  rm -rf "$dest.old"
  [ -d "$dest" ] && mv "$dest" "$dest.old"
  mv "$tmp" "$dest"
  rm -rf "$dest.old"
}

mkdir -p "$data"
if fresh "$data/recorded/manifest.json"; then
  echo "make-examples: recorded match up to date" >&2
else
  echo "make-examples: simulating a 60 s match -> examples/data/recorded/" >&2
  tmp="$data/.recorded.tmp"
  rm -rf "$tmp"
  "$bin" simulate --seed 1 --seconds 60 --segment 1 --out "$tmp"
  replace_dir "$tmp" "$data/recorded"
fi

if [ -d "$mocap" ]; then
  mkdir -p "$data/clips"
  index="["
  for clip in "$mocap"/*.bvh; do
    [ -f "$clip" ] || continue
    name="$(basename "$clip" .bvh)"
    out="$data/clips/$name"
    if fresh "$out/manifest.json" "$clip"; then
      echo "make-examples: clip $name up to date" >&2
    else
      echo "make-examples: converting $name" >&2
      tmp="$data/clips/.$name.tmp"
      rm -rf "$tmp"
      "$bin" bvh "$clip" --out "$tmp" --id "$name" --name "$name"
      replace_dir "$tmp" "$out"
    fi
    [ "$index" = "[" ] || index="$index,"
    index="$index
{\"name\":\"$name\",\"manifest\":\"$name/manifest.json\"}"
  done
  printf '%s]\n' "$index" > "$data/clips/index.json.tmp"
  mv "$data/clips/index.json.tmp" "$data/clips/index.json"
else
  echo "make-examples: $mocap not found: no BVH clips converted" >&2
fi
