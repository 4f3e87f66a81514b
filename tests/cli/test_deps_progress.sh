#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_deps_progress.sh — src/tools/ensure-deps.sh (the deps step of make, make test) says what it
# installs while it installs: the missing packages by name, apt-get's plan, the download and the
# unpacking/setting up in steps with the package at hand, the time; a second run with everything
# present prints nothing, calls no apt-get and one dpkg-query; a stale package list is updated
# once, with a line saying so; a failure shows apt-get's last lines. src/tools/ensure-npm.sh names
# the pinned npm packages with their versions while it installs, says when it goes to the registry,
# ends with the time, and is silent when they are there. apt-get, dpkg, dpkg-query, id
# and npm are fakes in a temporary folder put first on PATH (never anywhere else) that record their
# calls (apt-get writes APT::Status-Fd lines the way apt does: dlstatus:N:PCT:TEXT,
# pmstatus:PKG:PCT:TEXT) and "install" into a state file, for a copy of the script with a package
# list of its own.
set -u
T=$(mktemp -d "${TMPDIR:-/tmp}/avb-deps.XXXXXX") || exit 1
case "$T" in /?*/?*) [ -d "$T" ] || exit 1 ;; *) echo "not ok - no temporary folder"; exit 0 ;; esac
trap 'rm -rf "$T"' EXIT
check() { if eval "$2"; then echo "ok - $1"; else echo "not ok - $1"; sed 's/^/#   /' "$3" 2>/dev/null | tail -12; fi; }
FAKE=$T/fakebin
mkdir -p "$FAKE" "$T/tree/src/tools" "$T/tree/config"
cp src/tools/ensure-deps.sh "$T/tree/src/tools/"
cat >"$T/tree/config/packages.debian" <<'LIST'
# test list
build fake-alpha      # a
build fake-beta       # b
test  fake-gamma      # c
aarch64 fake-delta:arm64   # d
LIST
S=$T/state; C=$T/calls; : >"$S"; : >"$T/foreign"
# The fakes read their folder from FAKE_DIR at run time (nothing expanded into them here).
cat >"$FAKE/dpkg-query" <<'FAKE_DPKG_QUERY'
#!/bin/sh
echo "dpkg-query $*" >>"$FAKE_DIR/calls"
st=0
for a in "$@"; do
    case "$a" in -*) continue ;; esac
    grep "^$a:" "$FAKE_DIR/state" | sed 's/$/ install ok installed/' | grep . ||
        { echo "dpkg-query: no packages found matching $a" >&2; st=1; }
done
exit $st
FAKE_DPKG_QUERY
cat >"$FAKE/dpkg" <<'FAKE_DPKG'
#!/bin/sh
echo "dpkg $*" >>"$FAKE_DIR/calls"
case "$1" in
--print-architecture) echo amd64 ;;
--print-foreign-architectures) cat "$FAKE_DIR/foreign" ;;
--add-architecture) echo "$2" >>"$FAKE_DIR/foreign" ;;
esac
FAKE_DPKG
cat >"$FAKE/apt-get" <<'FAKE_APT'
#!/bin/sh
echo "apt-get $*" >>"$FAKE_DIR/calls"
[ "$1" = update ] && { echo "Reading package lists..."; exit 0; }
shift; pk=""; skip=0
for a in "$@"; do
    if [ $skip = 1 ]; then skip=0; continue; fi
    case "$a" in -o) skip=1 ;; -*) ;; *) pk="$pk $a" ;; esac
done
if [ -n "${FAKE_APT_FAIL:-}" ] && { [ "$FAKE_APT_FAIL" = always ] || [ ! -e "$FAKE_DIR/failed-once" ]; }; then
    touch "$FAKE_DIR/failed-once"
    for p in $pk; do echo "E: Unable to locate package $p" >&2; done
    exit 100
fi
n=$(echo $pk | wc -w)
echo "The following NEW packages will be installed:"; echo " $pk"
echo "0 upgraded, $n newly installed, 0 to remove and 0 not upgraded."
echo "Need to get 1234 kB of archives."
i=0
for p in $pk; do i=$((i + 1)); echo "dlstatus:$i:$((i * 100 / n)).0000:Retrieving file $i of $n" >&3; sleep 0.05; done
i=0
for p in $pk; do
    # apt names the package without its architecture; a "name:arch" item is parsed too
    arch=amd64; case "$p" in *:*) arch=${p#*:} ;; esac
    for st in "Preparing ${p%%:*}" "Unpacking ${p%%:*}" "Configuring ${p%%:*}" "Installed ${p%%:*}"; do
        i=$((i + 1)); echo "pmstatus:$p:$((i * 100 / (4 * n))).0000:$st ($arch)" >&3
    done
    case "$p" in *:*) echo "$p" >>"$FAKE_DIR/state" ;; *) echo "$p:amd64" >>"$FAKE_DIR/state" ;; esac
    echo "Setting up $p ..."
done
FAKE_APT
printf '#!/bin/sh\n[ "$1" = -u ] && { echo 0; exit 0; }\necho "fake id: only -u" >&2; exit 1\n' >"$FAKE/id"
cat >"$FAKE/npm" <<'FAKE_NPM'
#!/bin/sh
echo "npm $*" >>"$FAKE_DIR/calls"
[ "$1" = ci ] || exit 0
case " $* " in *" --offline "*) [ -n "${FAKE_NPM_NOT_CACHED:-}" ] && { echo "npm ERR! not in the cache"; exit 1; } ;; esac
for p in $(sed -n 's/^ *"node_modules\/\([^"]*\)": {.*/\1/p' package-lock.json); do
    mkdir -p "node_modules/$p" && echo '{}' >"node_modules/$p/package.json"
done
echo "added 3 packages"
FAKE_NPM
chmod +x "$FAKE/dpkg-query" "$FAKE/dpkg" "$FAKE/apt-get" "$FAKE/id" "$FAKE/npm"
run() { FAKE_DIR=$T PATH="$FAKE:$PATH" sh "$T/tree/src/tools/ensure-deps.sh" "$@"; }

# 1. three packages missing from set test: named, planned, downloaded and installed step by step
run test 2>"$T/e1.log"; rc=$?
sed 's/^/# /' "$T/e1.log"
check "set test: exit 0, the three missing packages named before anything is installed (exit $rc)" \
    '[ $rc -eq 0 ] && head -1 "$T/e1.log" | grep -q "installing 3 missing Debian package(s) of set .test.: fake-alpha fake-beta fake-gamma$"' "$T/e1.log"
check "apt-get's plan is shown (3 newly installed, 1234 kB to get)" \
    'grep -q "ensure-deps: apt-get: 0 upgraded, 3 newly installed, .* Need to get 1234 kB of archives." "$T/e1.log"' "$T/e1.log"
dl=$(grep -c "ensure-deps: downloading" "$T/e1.log"); inst=$(grep -c "ensure-deps: installing  " "$T/e1.log")
check "a line per download step ($dl) and per install step ($inst), naming the file or package" \
    '[ "$dl" -ge 3 ] && [ "$inst" -ge 5 ] && [ "$inst" -le 11 ] && grep -q "downloading 100%: Retrieving file 3 of 3" "$T/e1.log" &&
     grep -q "installing  100%: Installed fake-gamma (amd64)" "$T/e1.log"' "$T/e1.log"
check "the end: what was installed and how long it took; apt-get's output in build/ensure-deps.log" \
    'tail -1 "$T/e1.log" | grep -q "installed fake-alpha fake-beta fake-gamma (set .test.) in [0-9]* s" &&
     grep -q "Setting up fake-gamma" "$T/tree/build/ensure-deps.log" && ! grep -q "Setting up" "$T/e1.log"' "$T/e1.log"
check "one apt-get install of exactly the missing packages, with the status descriptor" \
    '[ "$(grep -c "^apt-get" "$C")" -eq 1 ] && grep -q "^apt-get install .*-o APT::Status-Fd=3 --no-install-recommends fake-alpha fake-beta fake-gamma$" "$C"' "$C"

# 2. everything present: silent, no apt-get, one dpkg-query for the whole list
: >"$C"
t0=$(date +%s%N); run test 2>"$T/e2.log"; rc=$?; t1=$(date +%s%N)
echo "# second run: $(( (t1 - t0) / 1000000 )) ms, calls: $(tr '\n' ';' <"$C")"
check "all present: exit 0, nothing printed, no apt-get, one dpkg-query (exit $rc)" \
    '[ $rc -eq 0 ] && [ ! -s "$T/e2.log" ] && ! grep -q "^apt-get" "$C" && [ "$(grep -c "^dpkg-query" "$C")" -eq 1 ]' "$T/e2.log"

# 3. a stale package list: the first install fails, one update with a line saying so, then the install
: >"$S"; : >"$C"; rm -f "$T/failed-once"
FAKE_APT_FAIL=once run build 2>"$T/e3.log"; rc=$?
grep -v "ing  *[0-9]*%" "$T/e3.log" | sed 's/^/# /'
check "stale lists: one apt-get update announced and timed, then the install (exit $rc)" \
    '[ $rc -eq 0 ] && grep -q "updating the package lists (apt-get update; the first install attempt failed" "$T/e3.log" &&
     grep -q "package lists updated in" "$T/e3.log" && [ "$(grep -c "^apt-get update" "$C")" -eq 1 ] &&
     tail -1 "$T/e3.log" | grep -q "installed fake-alpha fake-beta (set .build.)"' "$T/e3.log"

# 4. the aarch64 set: the arm64 architecture added and announced first
: >"$C"
run aarch64 2>"$T/e4.log"; rc=$?
check "aarch64: the arm64 architecture added and announced, the lists updated, fake-delta:arm64 installed (exit $rc)" \
    '[ $rc -eq 0 ] && grep -q "adding the arm64 architecture to dpkg" "$T/e4.log" && grep -q "^dpkg --add-architecture arm64" "$C" &&
     grep -q "^apt-get install .* fake-delta:arm64$" "$C" && grep -q "installed fake-delta:arm64 (set .aarch64.)" "$T/e4.log" &&
     [ "$(grep -c "installing .*fake-delta (arm64)" "$T/e4.log")" -eq 4 ]' "$T/e4.log"

# 5. an install that keeps failing: exit 1 and apt-get's last lines
: >"$S"
FAKE_APT_FAIL=always run build 2>"$T/e5.log"; rc=$?
check "a failing install: exit 1, apt-get's own error shown (exit $rc)" \
    '[ $rc -eq 1 ] && grep -q "apt-get install failed; the last lines of build/ensure-deps.log" "$T/e5.log" &&
     grep -q "E: Unable to locate package fake-alpha" "$T/e5.log"' "$T/e5.log"

# 6. the npm inputs: named with their versions, the registry announced when the cache lacks them
cp src/tools/ensure-npm.sh "$T/tree/src/tools/"
mkdir -p "$T/tree/config/npm" && cp config/npm/package.json config/npm/package-lock.json "$T/tree/config/npm/"
: >"$C"
FAKE_NPM_NOT_CACHED=1 FAKE_DIR=$T PATH="$FAKE:$PATH" sh "$T/tree/src/tools/ensure-npm.sh" "$T/npm" 2>"$T/n1.log"; rc=$?
sed 's/^/# /' "$T/n1.log"
want=$(awk '/^ *"node_modules\// { n = $1; gsub(/^"node_modules\/|":$/, "", n); next }
            n != "" && /^ *"version":/ { v = $2; gsub(/[",]/, "", v); printf "%s@%s\n", n, v; n = "" }' config/npm/package-lock.json)
miss=""; for p in $want; do grep -q "$p" "$T/n1.log" || miss="$miss $p"; done
check "ensure-npm: every pinned package named with its version (missing:${miss:- none}), the registry announced, the time at the end (exit $rc)" \
    '[ $rc -eq 0 ] && [ -z "$miss" ] && [ -n "$want" ] && grep -q "fetching from the npm registry" "$T/n1.log" &&
     tail -1 "$T/n1.log" | grep -q "ensure-npm: installed in [0-9]* s" && [ "$(grep -c "^npm ci" "$C")" -eq 2 ]' "$T/n1.log"
: >"$C"
FAKE_DIR=$T PATH="$FAKE:$PATH" sh "$T/tree/src/tools/ensure-npm.sh" "$T/npm" 2>"$T/n2.log"; rc=$?
check "ensure-npm again: silent, no npm call (exit $rc)" '[ $rc -eq 0 ] && [ ! -s "$T/n2.log" ] && [ ! -s "$C" ]' "$T/n2.log"
exit 0
