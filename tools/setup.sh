#!/usr/bin/env bash
# Installs everything rigstream needs on a Debian bookworm machine, idempotently.
# Called by `npm test` and `npm start` (through tools/ensure-built.mjs); safe to run again.
#   - Debian packages (compilers, zfp, simdjson, GLM, Catch2, Emscripten, Chromium, nginx for
#     tools/nginx-cache.sh and the serving load tests, the AArch64 cross compiler and qemu-user for
#     tools/cross-check.sh)
#   - simdjson's simdjson.cpp from Debian's *source* package (the binary package ships only the header)
#   - npm dependencies
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
third_party="$root/third_party"

packages=(cmake make g++ clang libclang-rt-14-dev pkg-config
          libzfp-dev zfp libsimdjson-dev libglm-dev catch2
          emscripten binaryen chromium dpkg-dev nginx
          g++-aarch64-linux-gnu qemu-user)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# URIs of this machine's apt sources that serve suite $1 with the main component: deb822
# stanzas (*.sources), then one-line entries (sources.list).
deb822_mirrors() {
  cat /etc/apt/sources.list.d/*.sources 2>/dev/null | awk -v suite="$1" '
    BEGIN { RS = ""; FS = "\n" }
    {
      uri = ""; ok_type = 0; ok_suite = 0; ok_comp = 0
      for (i = 1; i <= NF; i++) {
        split($i, kv, ":"); key = kv[1]; value = substr($i, length(key) + 2); sub(/^[ \t]+/, "", value)
        if (key == "Types" && value ~ /(^|[ \t])deb($|[ \t])/) ok_type = 1
        if (key == "URIs") { split(value, u, /[ \t]+/); uri = u[1] }
        if (key == "Suites" && (" " value " ") ~ (" " suite " ")) ok_suite = 1
        if (key == "Components" && (" " value " ") ~ / main /) ok_comp = 1
      }
      if (ok_type && ok_suite && ok_comp && uri != "") print uri
    }' || true
}
one_line_mirrors() {
  cat /etc/apt/sources.list 2>/dev/null | awk -v suite="$1" '
    $1 == "deb" { i = 2; if ($2 ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
                  if ($(i + 1) == suite && (" " $0 " ") ~ / main /) print $i }' || true
}
debian_mirror() {
  { deb822_mirrors "$1"; one_line_mirrors "$1"; } | awk 'NF { print; exit }'
}

sudo_cmd=()
if [ "$(id -u)" != 0 ]; then sudo_cmd=(sudo); fi

# deb-src entry so that `apt-get source simdjson` works (bookworm ships simdjson.cpp only in
# source). Its mirror is the one this machine's own apt sources use for the release's main
# component, so no host name is written here.
codename="$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")"
src_list=/etc/apt/sources.list.d/rigstream-src.sources
need_update=0
if [ ! -f "$src_list" ]; then
  mirror="$(debian_mirror "$codename")"
  [ -n "$mirror" ] || { echo "setup: no apt source for $codename main found to derive a deb-src entry from" >&2; exit 1; }
  printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$mirror" "$codename" | "${sudo_cmd[@]}" tee "$src_list" >/dev/null
  need_update=1
fi

if [ ${#missing[@]} -gt 0 ] || [ $need_update = 1 ]; then
  echo "setup: apt-get update" >&2
  "${sudo_cmd[@]}" apt-get update -qq
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  # Where the package could start its system-wide server (port 80), stop it: rigstream runs its
  # own nginx as the user (tools/nginx-cache.sh).
  if [[ " ${missing[*]} " == *" nginx "* ]] && [ -s /run/nginx.pid ]; then
    "${sudo_cmd[@]}" nginx -s quit 2>/dev/null || true
  fi
fi

simdjson_src="$third_party/simdjson/simdjson.cpp"
if [ ! -f "$simdjson_src" ]; then
  echo "setup: fetching simdjson source package" >&2
  tmp="$(mktemp -d)"
  (cd "$tmp" && apt-get source -qq --download-only simdjson >&2 && dpkg-source -x --no-check ./*.dsc src >/dev/null 2>&1)
  mkdir -p "$third_party/simdjson"
  found="$(find "$tmp/src" -path '*singleheader/simdjson.cpp' | head -1)"
  [ -n "$found" ] || { echo "setup: simdjson.cpp not found in the source package" >&2; exit 1; }
  cp "$found" "$simdjson_src"
  cp "$(dirname "$found")/simdjson.h" "$third_party/simdjson/simdjson.h"
  rm -rf "$tmp"
fi

if [ ! -f "$root/node_modules/.package-lock.json" ] || [ "$root/package-lock.json" -nt "$root/node_modules/.package-lock.json" ]; then
  echo "setup: npm install" >&2
  (cd "$root" && npm install --no-audit --no-fund >&2)
fi
echo "setup: ok" >&2
