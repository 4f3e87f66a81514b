#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# mkdeb.sh STAGE ARCH VERSION COMPRESS OUTDIR — the Debian package of a staged install (make deb
# runs `make install PREFIX=/usr DESTDIR=STAGE/debian/avatarbox` first): DEBIAN/control with the
# Depends of the binary's and the shim's NEEDED libraries (dpkg-shlibdeps for ARCH; without it, the
# package owning each library by dpkg -S), the maintainer scripts of pkg/debian, conffiles for
# /etc/avatarbox/avatarbox.conf, then dpkg-deb --root-owner-group -Z COMPRESS. Writes
# OUTDIR/avatarbox_VERSION_ARCH.deb and prints its path.
set -e
stage=$1 arch=$2 version=$3 compress=$4 out=$5
case $stage in /*) ;; *) stage=$(pwd)/$stage ;; esac
[ -n "$stage" ] && [ -n "$arch" ] && [ -n "$version" ] && [ -n "$compress" ] && [ -n "$out" ] ||
    { echo "usage: mkdeb.sh STAGE ARCH VERSION COMPRESS OUTDIR" >&2; exit 2; }
root=$stage/debian/avatarbox
elfs="$root/usr/bin/avatarbox $root/usr/lib/avatarbox/libusb-replay.so"
for f in $elfs "$root/etc/avatarbox/avatarbox.conf"; do
    [ -f "$f" ] || { echo "mkdeb.sh: $f is not in the staged install" >&2; exit 1; }
done
# a host package's OpenCV plugin: its libraries are the package's too
[ -f "$root/usr/lib/avatarbox/avatarbox-cv.so" ] && elfs="$elfs $root/usr/lib/avatarbox/avatarbox-cv.so"

# Depends from the NEEDED libraries
deps=""
if command -v dpkg-shlibdeps >/dev/null 2>&1; then
    printf 'Source: avatarbox\n\nPackage: avatarbox\nArchitecture: any\n' >"$stage/debian/control"
    deps=$(cd "$stage" && DEB_HOST_ARCH=$arch dpkg-shlibdeps -O $(echo "$elfs" | sed "s#$stage/##g") 2>"$stage/shlibdeps.log" |
        sed -n 's/^shlibs:Depends=//p') || deps=""
    rm -f "$stage/debian/control"
fi
if [ -z "$deps" ]; then
    # the multiarch folder of ARCH, then the package that owns each NEEDED library there
    case $arch in arm64) triplet=aarch64-linux-gnu ;; amd64) triplet=x86_64-linux-gnu ;; *) triplet=$(dpkg-architecture -a"$arch" -qDEB_HOST_MULTIARCH) ;; esac
    readelf=readelf; command -v "$triplet-readelf" >/dev/null 2>&1 && readelf=$triplet-readelf
    for lib in $($readelf -d $elfs | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | sort -u); do
        pkg=""
        for d in /lib/$triplet /usr/lib/$triplet; do
            [ -e "$d/$lib" ] && pkg=$(dpkg -S "$d/$lib" 2>/dev/null | sed -n '1s/^\([^:]*\):.*/\1/p') && [ -n "$pkg" ] && break
        done
        [ -n "$pkg" ] || { echo "mkdeb.sh: no $arch package owns $lib (install it: apt-get install ...:$arch)" >&2; exit 1; }
        case " $deps " in *" $pkg,"*|*" $pkg "*) ;; *) deps="${deps:+$deps, }$pkg" ;; esac
    done
fi
[ -n "$deps" ] || { echo "mkdeb.sh: no Depends found for $elfs" >&2; exit 1; }
deps="$deps, adduser"

mkdir -p "$root/DEBIAN"
for s in postinst prerm postrm; do install -m 0755 "pkg/debian/$s" "$root/DEBIAN/$s"; done
echo /etc/avatarbox/avatarbox.conf >"$root/DEBIAN/conffiles"
size=$(du -sk --exclude=DEBIAN "$root" | cut -f1)
cat >"$root/DEBIAN/control" <<CTRL
Package: avatarbox
Version: $version
Architecture: $arch
Maintainer: avatarbox developers <avatarbox@localhost>
Installed-Size: $size
Depends: $deps
Recommends: systemd, udev
Section: video
Priority: optional
Description: Kinect-driven facial-animation appliance
 avatarbox reads a Kinect v1 over libusb-1.0, finds faces and 68 landmarks,
 estimates head pose and FACS Action Units learnt online per person, and
 drives an avatar over a serial display protocol, GPIO status lines, or
 VMC / iFacialMocap over UDP (VSeeFace, VMagicMirror). It runs as a
 systemd service started when the Kinect is plugged in; the replay shim
 and the default capture let it run without a Kinect:
   avatarbox run --frames 60
 Enable the service at install time with AVATARBOX_ENABLE=1 or the file
 /etc/avatarbox/enable (/usr/share/doc/avatarbox/deploy.md).
CTRL
mkdir -p "$out"
deb=$out/avatarbox_${version}_$arch.deb
dpkg-deb --root-owner-group -Z"$compress" --build "$root" "$deb" >/dev/null
echo "$deb"
