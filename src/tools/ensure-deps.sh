#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# ensure-deps.sh SET — install the Debian packages of SET (build|test|aarch64) listed in
# config/packages.debian that are missing. Idempotent: when everything is present it runs one
# dpkg-query for the whole list and prints nothing (well under a second). test and aarch64 include
# build; aarch64 (the cross toolchain, arm64 libraries and qemu-user for make test-aarch64) first
# adds the arm64 architecture to dpkg when a package of it ("name:arm64") is wanted and dpkg does
# not know arm64 yet.
# While it installs it says what and how far, one line per step on stderr ("ensure-deps: ..."):
# the missing packages by name, apt-get's own summary (how many packages, how much to download),
# the download and the unpacking/setting up in steps of 10% with the package at hand (apt-get's
# APT::Status-Fd), the package-list update when one is needed, and the time it took. apt-get's
# full output goes to build/ensure-deps.log; on failure its last lines are shown.
set -eu
set_name=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
list="$top/config/packages.debian"
case "$set_name" in build|test|aarch64) ;; *) echo "ensure-deps: unknown set '$set_name' (build, test or aarch64)" >&2; exit 2 ;; esac
want=$(awk -v s="$set_name" '!/^#/ && NF>=2 { if ($1=="build" || (s!="build" && $1==s)) print $2 }' "$list")
say() { echo "ensure-deps: $*" >&2; }

# One dpkg-query for the whole list: "name:arch status" of every installed version of each name;
# a package is present when its native (or all-architecture) version is, or, for "name:arch", that
# architecture's.
native=$(dpkg --print-architecture 2>/dev/null || echo unknown)
names=$(for p in $want; do echo "${p%%:*}"; done | sort -u)
# shellcheck disable=SC2086
installed=$(dpkg-query -W -f='${Package}:${Architecture} ${Status}\n' $names 2>/dev/null || true)
missing=$(echo "$installed" | awk -v want="$want" -v native="$native" '
    / install ok installed$/ { ok[$1] = 1 }
    END {
        n = split(want, w, /[ \n]+/)
        for (i = 1; i <= n; i++) {
            if (w[i] == "") continue
            if (index(w[i], ":")) { if (!ok[w[i]]) printf " %s", w[i] }
            else if (!ok[w[i] ":" native] && !ok[w[i] ":all"]) printf " %s", w[i]
        }
    }')
# npm: NodeSource's nodejs package carries npm itself, Debian's does not (its npm is a separate
# package that conflicts with NodeSource's nodejs), so ask for Debian's npm only when no npm exists.
command -v npm >/dev/null 2>&1 || missing="$missing npm"
[ -z "$missing" ] && exit 0
count=$(echo $missing | wc -w)
if [ "$(id -u)" != 0 ]; then
    echo "ensure-deps: missing Debian packages (set '$set_name'):$missing" >&2
    echo "ensure-deps: not root, so nothing is installed; install them with:" >&2
    echo "    sudo apt-get install --no-install-recommends$missing" >&2
    echo "ensure-deps: (or run make as root once)" >&2
    exit 1
fi
mkdir -p "$top/build"
log="$top/build/ensure-deps.log"
: >"$log"
t0=$(date +%s)
say "installing $count missing Debian package(s) of set '$set_name':$missing"
say "(apt-get's full output: build/ensure-deps.log)"
export DEBIAN_FRONTEND=noninteractive
APT_OPTS="-q -o DPkg::Lock::Timeout=300"

# apt-get update, one line before and one after (it has no useful per-step status).
update_lists() {
    say "updating the package lists (apt-get update; $1)"
    t=$(date +%s)
    # shellcheck disable=SC2086
    if ! apt-get update $APT_OPTS >>"$log" 2>&1; then
        say "apt-get update failed; the last lines of build/ensure-deps.log:"
        tail -5 "$log" | sed 's/^/    /' >&2
        exit 1
    fi
    say "package lists updated in $(( $(date +%s) - t )) s"
}

# apt-get install with its machine-readable status on fd 3 (APT::Status-Fd), condensed to a line
# per 10% of the download and of the unpacking/setting up, naming the file or package at hand.
# Its exit status is kept in build/ensure-deps.rc (the pipe's status is the loop's).
install_missing() {
    rcfile="$top/build/ensure-deps.rc"
    echo 1 >"$rcfile"
    # shellcheck disable=SC2086
    { apt-get install -y $APT_OPTS -o APT::Status-Fd=3 --no-install-recommends $missing 3>&1 >>"$log" 2>&1
      echo $? >"$rcfile"; } | {
        dl=-1 pm=-1 told=0
        while IFS= read -r line; do
            # KIND:ITEM:PERCENT:TEXT; an ITEM of "name:arch" is taken whole (the percent is the
            # first numeric field)
            kind=${line%%:*}; rest=${line#*:}; item=${rest%%:*}; rest=${rest#*:}
            pct=${rest%%:*}
            case "$pct" in *[!0-9.]*) item="$item:$pct"; rest=${rest#*:}; pct=${rest%%:*} ;; esac
            msg=${rest#*:}; pct=${pct%%.*}
            case "$pct" in ''|*[!0-9]*) pct=0 ;; esac
            if [ $told -eq 0 ]; then
                told=1
                plan=$(grep -E "newly installed|^Need to get" "$log" | tr '\n' ' ' | sed 's/ *$//')
                [ -n "$plan" ] && say "apt-get: $plan"
            fi
            case "$kind" in
            dlstatus)
                b=$((pct / 10))
                if [ $b -gt $dl ]; then dl=$b; say "downloading $(printf '%3d' "$pct")%: $msg"; fi ;;
            pmstatus)
                b=$((pct / 10))
                if [ $b -gt $pm ]; then pm=$b; say "installing  $(printf '%3d' "$pct")%: $msg"; fi ;;
            pmerror) say "dpkg error: $item: $msg" ;;
            esac
        done
    }
    rc=$(cat "$rcfile"); rm -f "$rcfile"
    return "$rc"
}

foreign_update=0
for p in $missing; do
    case "$p" in *:*)
        a=${p#*:}
        if [ "$a" != "$native" ] && ! dpkg --print-foreign-architectures | grep -qx "$a"; then
            say "adding the $a architecture to dpkg (dpkg --add-architecture $a)"
            dpkg --add-architecture "$a"
            foreign_update=1
        fi ;;
    esac
done
[ $foreign_update -eq 1 ] && update_lists "the new architecture's lists"
# A stale or empty package list makes apt-get fail to find packages: update once, then install.
if ! install_missing; then
    update_lists "the first install attempt failed: stale or empty lists?"
    if ! install_missing; then
        say "apt-get install failed; the last lines of build/ensure-deps.log:"
        tail -8 "$log" | sed 's/^/    /' >&2
        exit 1
    fi
fi
say "installed$missing (set '$set_name') in $(( $(date +%s) - t0 )) s"
