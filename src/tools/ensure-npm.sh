#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# ensure-npm.sh [DEST] — install the pinned npm build inputs of config/npm (package.json +
# package-lock.json with versions and sha512 integrity) into DEST (default build/npm) with `npm ci`.
# Idempotent: when DEST/.stamp holds the sha256 of the lock file and every package directory exists,
# it exits at once (a few ms). Offline after the first install: npm ci first runs with --offline, so
# the npm cache (~/.npm/_cacache) alone serves the tarballs (integrity-checked against the lock);
# only when that fails does it ask the registry. With neither cache nor registry it fails with a
# message that says so. No install scripts are run (--ignore-scripts). While it installs it names
# the pinned packages (name@version, from the lock file), says when the cache alone was not enough
# and the registry is asked, and ends with the time it took (npm's output: DEST/npm-ci.log).
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
dest=${1:-$top/build/npm}
# absolute: the npm steps below run inside it, and the log path must still name the same file
mkdir -p "$dest"
dest=$(cd "$dest" && pwd)
src="$top/config/npm"
lock="$src/package-lock.json"
want=$(sha256sum "$lock" | cut -d' ' -f1)
# Package folders listed in the lock file ("node_modules/NAME": ...), to check the tree is whole.
pkgs=$(sed -n 's/^ *"node_modules\/\([^"]*\)": {.*/\1/p' "$lock")
ok=1
[ -f "$dest/.stamp" ] && [ "$(cat "$dest/.stamp")" = "$want" ] || ok=0
for p in $pkgs; do [ -f "$dest/node_modules/$p/package.json" ] || ok=0; done
[ "$ok" = 1 ] && exit 0
if ! command -v npm >/dev/null 2>&1; then
    echo "ensure-npm: npm is not installed (Debian package npm); it is needed to fetch the pinned" \
         "build inputs of config/npm/package-lock.json" >&2
    exit 1
fi
mkdir -p "$dest"
cp "$src/package.json" "$lock" "$dest/"
rm -f "$dest/.stamp"
# name@version of each pinned package: the "version" that follows its "node_modules/NAME" key
named=$(awk '/^ *"node_modules\// { n = $1; gsub(/^"node_modules\/|":$/, "", n); next }
             n != "" && /^ *"version":/ { v = $2; gsub(/[",]/, "", v); printf "%s%s@%s", sep, n, v; sep = ", "; n = "" }' "$lock")
t0=$(date +%s)
echo "ensure-npm: installing $(echo $pkgs | wc -w) pinned npm package(s) into $dest with npm ci: $named" >&2
log="$dest/npm-ci.log"
# First from the npm cache alone (no network at all), then from the registry.
if ! (cd "$dest" && npm ci --offline --ignore-scripts --no-audit --no-fund >"$log" 2>&1) &&
   ! { echo "ensure-npm: the npm cache does not hold them all: fetching from the npm registry" >&2
       (cd "$dest" && npm ci --prefer-offline --ignore-scripts --no-audit --no-fund \
        --fetch-retries=1 --fetch-timeout=30000 >>"$log" 2>&1); }; then
    echo "ensure-npm: npm ci failed in $dest (log: $log). The npm registry is unreachable and the" \
         "npm cache does not hold every pinned tarball, or an integrity check failed:" >&2
    tail -5 "$log" >&2
    exit 1
fi
for p in $pkgs; do
    [ -f "$dest/node_modules/$p/package.json" ] || { echo "ensure-npm: $p missing after npm ci" >&2; exit 1; }
done
echo "$want" >"$dest/.stamp"
echo "ensure-npm: installed in $(( $(date +%s) - t0 )) s (npm's output: $log)" >&2
