#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# ensure-deps.sh SET — install the Debian packages of SET (build|test|aarch64) listed in
# config/packages.debian that are missing. Idempotent: when everything is present it only runs
# dpkg-query (well under a second). test and aarch64 include build; aarch64 (the cross toolchain,
# arm64 libraries and qemu-user for make test-aarch64) first adds the arm64 architecture to dpkg
# when a package of it ("name:arm64") is wanted and dpkg does not know arm64 yet.
set -eu
set_name=${1:-build}
top=$(cd "$(dirname "$0")/../.." && pwd)
list="$top/config/packages.debian"
case "$set_name" in build|test|aarch64) ;; *) echo "ensure-deps: unknown set '$set_name' (build, test or aarch64)" >&2; exit 2 ;; esac
want=$(awk -v s="$set_name" '!/^#/ && NF>=2 { if ($1=="build" || (s!="build" && $1==s)) print $2 }' "$list")
missing=""
for p in $want; do
    st=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    case "$st" in *"install ok installed"*) ;; *) missing="$missing $p" ;; esac
done
# npm: NodeSource's nodejs package carries npm itself, Debian's does not (its npm is a separate
# package that conflicts with NodeSource's nodejs), so ask for Debian's npm only when no npm exists.
command -v npm >/dev/null 2>&1 || missing="$missing npm"
[ -z "$missing" ] && exit 0
if [ "$(id -u)" != 0 ]; then
    echo "ensure-deps: missing Debian packages (set '$set_name'):$missing" >&2
    echo "ensure-deps: not root, so nothing is installed; install them with:" >&2
    echo "    sudo apt-get install --no-install-recommends$missing" >&2
    echo "ensure-deps: (or run make as root once)" >&2
    exit 1
fi
echo "ensure-deps: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
foreign_update=0
for p in $missing; do
    case "$p" in *:*)
        a=${p#*:}
        if [ "$a" != "$(dpkg --print-architecture)" ] && ! dpkg --print-foreign-architectures | grep -qx "$a"; then
            echo "ensure-deps: dpkg --add-architecture $a" >&2
            dpkg --add-architecture "$a"
            foreign_update=1
        fi ;;
    esac
done
[ $foreign_update -eq 1 ] && apt-get update -q -o DPkg::Lock::Timeout=300 >/dev/null
# A stale or empty package list makes apt-get fail to find packages: update once, then install.
apt-get install -y -q -o DPkg::Lock::Timeout=300 --no-install-recommends $missing >/dev/null 2>&1 || {
    apt-get update -q -o DPkg::Lock::Timeout=300 >/dev/null
    apt-get install -y -q -o DPkg::Lock::Timeout=300 --no-install-recommends $missing
}
