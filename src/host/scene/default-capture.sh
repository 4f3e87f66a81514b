#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# default-capture.sh scene BUILD_DIR — makes BUILD_DIR/default-scene from skimage's astronaut.png:
# the expressions and head turns of src/host/scene/default.script, ground truth in default-scene/truth.csv.
# The photograph comes from Debian's python3-skimage package: the .deb is downloaded (apt-get
# download, no installation, no Python) and only the one PNG is taken out of its data member.
set -eu
b=$2
photo="$b/default-scene/astronaut.png"
mkdir -p "$b/default-scene"
if [ ! -s "$photo" ]; then
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    deb=$(ls /var/cache/apt/archives/python3-skimage_*_all.deb 2>/dev/null | tail -n 1 || true)
    if [ -z "$deb" ]; then
        (cd "$tmp" && apt-get download python3-skimage >/dev/null 2>&1) || {
            apt-get update -q >/dev/null && (cd "$tmp" && apt-get download python3-skimage >/dev/null); } || {
            echo "default-capture: cannot download the Debian package python3-skimage (needed for astronaut.png)" >&2
            exit 1; }
        deb=$(ls "$tmp"/python3-skimage_*_all.deb)
    fi
    dpkg-deb --fsys-tarfile "$deb" | tar -x -O ./usr/lib/python3/dist-packages/skimage/data/astronaut.png > "$photo.tmp"
    mv "$photo.tmp" "$photo"
fi
rm -f "$b"/default-scene/[rd]-*.p?m
exec "$b/avb-mkscene" "$photo" "$b/default-scene" --script src/host/scene/default.script
