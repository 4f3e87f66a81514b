#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_deb.sh — make deb for the host build (linux-pc) and for BOARD=rpi4 (arm64, the kiosk):
# dpkg-deb --info (name, the version `avatarbox version` prints, architecture, Depends naming the
# package of every NEEDED library of the binary and the shim, no OpenCV for the kiosk, conffiles,
# maintainer scripts), --contents (every file, root-owned), dpkg -x into a scratch root and the
# unpacked binary run from / and a scratch folder on the data it carries (run, faces, config
# --check); the maintainer scripts with stand-in commands (udev reloaded, the unit enabled only when
# asked, stopped by prerm); the arm64 binary's readelf -d without OpenCV, and its version and
# config --check under qemu-aarch64; the Depends of the dpkg -S fallback (no dpkg-shlibdeps). Prints
# ok/not ok/skip lines.
B=${B:-build}
tmp=$(mktemp -d /tmp/avb_deb.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
command -v dpkg-deb >/dev/null 2>&1 || { echo "skip - deb: dpkg-deb is not installed"; exit 0; }
for f in "$B/avatarbox" "$B/libusb-replay.so" "$B/default-capture.pcap" "$B/models/lm68.bin" "$B/default-scene/astronaut.png"; do
    [ -e "$f" ] || { echo "skip - deb: $f is not built (make)"; exit 0; }
done
version=$("$B/avatarbox" version | sed -n 's/^avatarbox \([^ ]*\) .*/\1/p')
mk() { env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u B nice make --no-print-directory -j2 "$@"; }

# check_deb NAME DEB ARCH READELF: info, contents, Depends against NEEDED; unpacks into $tmp/NAME
check_deb() {
    name=$1 deb=$2 arch=$3 readelf=$4
    dpkg-deb --info "$deb" >"$tmp/$name.info" 2>&1 || { fail "${name}_info" "$(cat "$tmp/$name.info")"; return 1; }
    field() { sed -n "s/^ $1: //p" "$tmp/$name.info"; }
    depends=$(field Depends)
    bad=""
    [ "$(field Package)" = avatarbox ] || bad="$bad Package=$(field Package)"
    [ "$(field Version)" = "$version" ] || bad="$bad Version=$(field Version) (avatarbox version: $version)"
    [ "$(field Architecture)" = "$arch" ] || bad="$bad Architecture=$(field Architecture)"
    for s in postinst prerm postrm conffiles; do grep -q "^ *[0-9]* bytes, *[0-9]* lines *\*\? *$s" "$tmp/$name.info" || bad="$bad no-$s"; done
    dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles >"$tmp/$name.conffiles"
    grep -qx /etc/avatarbox/avatarbox.conf "$tmp/$name.conffiles" || bad="$bad conffiles:$(cat "$tmp/$name.conffiles")"
    if [ -z "$bad" ]; then pass "${name}_info (avatarbox $version $arch; conffiles $(cat "$tmp/$name.conffiles"))"
    else fail "${name}_info" "$bad"; fi

    dpkg-deb --contents "$deb" >"$tmp/$name.contents"
    missing=""
    for f in ./usr/bin/avatarbox ./usr/lib/avatarbox/libusb-replay.so ./usr/share/avatarbox/models/lm68.bin \
             ./usr/share/avatarbox/models/face_cascade.bin ./usr/share/avatarbox/models/face_hog.bin \
             ./usr/share/avatarbox/basis/face.avbs ./usr/share/avatarbox/default-capture.pcap ./etc/avatarbox/avatarbox.conf \
             ./lib/udev/rules.d/51-avatarbox-kinect.rules ./lib/udev/rules.d/52-avatarbox-display.rules \
             ./lib/udev/rules.d/53-avatarbox-gpio-uart.rules ./lib/systemd/system/avatarbox.service \
             ./lib/modprobe.d/avatarbox-blacklist-gspca-kinect.conf ./usr/lib/tmpfiles.d/avatarbox-usbfs.conf \
             ./usr/share/doc/avatarbox/copyright ./usr/share/doc/avatarbox/deploy.md; do
        grep -q " $f\$" "$tmp/$name.contents" || missing="$missing $f"
    done
    notroot=$(grep -vc ' root/root ' "$tmp/$name.contents")
    if [ -z "$missing" ] && [ "$notroot" -eq 0 ]; then pass "${name}_contents ($(wc -l <"$tmp/$name.contents") entries, root/root)"
    else fail "${name}_contents" "missing:$missing" "not root-owned: $notroot"; fi

    rm -rf "$tmp/$name"
    dpkg -x "$deb" "$tmp/$name" || { fail "${name}_unpack"; return 1; }
    needed=$($readelf -d "$tmp/$name/usr/bin/avatarbox" "$tmp/$name/usr/lib/avatarbox/libusb-replay.so" |
        sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | sort -u)
    unmet=""
    for l in $needed; do
        p=$(dpkg -S "*/$l" 2>/dev/null | grep ":$arch: /\(usr/\)\?lib/" | sed -n '1s/^\([^:]*\):.*/\1/p')
        [ -n "$p" ] || p=$(dpkg -S "*/$l" 2>/dev/null | grep ": /\(usr/\)\?lib/" | sed -n '1s/^\([^:]*\):.*/\1/p')
        case " $depends," in *" $p "*|*" $p,"*) ;; *) unmet="$unmet $l($p)" ;; esac
    done
    if [ -n "$needed" ] && [ -z "$unmet" ]; then pass "${name}_depends_cover_needed ($(echo $needed | wc -w) libraries: $depends)"
    else fail "${name}_depends_cover_needed" "NEEDED: $(echo $needed)" "not in Depends:$unmet" "Depends: $depends"; fi
}

# 1. the host package
if mk deb >"$tmp/deb.log" 2>&1; then
    deb=$B/deb/avatarbox_${version}_$(dpkg --print-architecture).deb
    [ -f "$deb" ] && pass "host_deb_builds ($(basename "$deb"), $(( $(stat -c %s "$deb") / 1048576 )) MiB)" || fail "host_deb_builds" "no $deb"
else
    fail "host_deb_builds" "$(tail -8 "$tmp/deb.log")"; exit 1
fi
if check_deb host "$deb" "$(dpkg --print-architecture)" readelf; then
    r=$tmp/host
    mkdir -p "$tmp/scratch"
    cp "$B/default-scene/astronaut.png" "$tmp/scratch/face.png"
    (cd / && AVATARBOX_LOG=debug AVATARBOX_REPLAY_SPEED=0 "$r/usr/bin/avatarbox" run --frames 10) >"$tmp/run.out" 2>&1
    rc=$?
    depth=$(sed -n 's/^I run: total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p' "$tmp/run.out")
    if [ $rc -eq 0 ] && [ "${depth:-0}" -ge 8 ] && grep -q "^D paths: default capture: $r/usr/share/avatarbox/default-capture.pcap (install)" "$tmp/run.out" &&
        grep -q "^D paths: replay shim: $r/usr/lib/avatarbox/libusb-replay.so (install)" "$tmp/run.out" &&
        grep -q "models from $r/usr/share/avatarbox/models " "$tmp/run.out"; then
        pass "host_deb_unpacked_run_from_root (depth $depth; capture, shim, models of the package)"
    else fail "host_deb_unpacked_run_from_root" "rc=$rc depth=$depth" "$(grep -E '^[EW] |paths|models from' "$tmp/run.out" | tail -6)"; fi
    (cd "$tmp/scratch" && "$r/usr/bin/avatarbox" faces face.png) >"$tmp/faces.out" 2>&1
    grep -q '"points":\[\[' "$tmp/faces.out" && grep -q "models from $r/usr/share/avatarbox/models " "$tmp/faces.out" &&
        pass "host_deb_unpacked_faces_from_scratch" || fail "host_deb_unpacked_faces_from_scratch" "$(tail -4 "$tmp/faces.out")"
    (cd "$tmp/scratch" && "$r/usr/bin/avatarbox" config --check "$r/etc/avatarbox/avatarbox.conf") >"$tmp/cfg.out" 2>&1 &&
        cmp -s config/avatarbox.conf "$r/etc/avatarbox/avatarbox.conf" && pass "host_deb_config_check" ||
        fail "host_deb_config_check" "$(cat "$tmp/cfg.out")"

    # maintainer scripts, with stand-ins for the system commands (each logs its arguments) and a
    # scratch /run holding udev/ and systemd/system/ (AVATARBOX_RUNDIR)
    ctl=$tmp/ctl; mkdir -p "$ctl" "$tmp/stub" "$tmp/run/udev" "$tmp/run/systemd/system"
    dpkg-deb --control "$deb" "$ctl"
    for c in systemctl udevadm adduser addgroup systemd-tmpfiles; do
        printf '#!/bin/sh\necho "%s $*" >>"%s/calls"\n' "$c" "$tmp" >"$tmp/stub/$c"; chmod +x "$tmp/stub/$c"
    done
    printf '#!/bin/sh\nexit 2\n' >"$tmp/stub/getent"; chmod +x "$tmp/stub/getent"
    ms() { rm -f "$tmp/calls"; env PATH="$tmp/stub:$PATH" AVATARBOX_RUNDIR="$tmp/run" "$@" >"$tmp/ms.out" 2>&1; }
    ms sh "$ctl/postinst" configure
    rc=$?
    if [ $rc -eq 0 ] && grep -q '^addgroup .*--system avatarbox' "$tmp/calls" && grep -q '^adduser .*--system .*avatarbox$' "$tmp/calls" &&
        grep -q '^udevadm control --reload-rules' "$tmp/calls" && grep -q '^udevadm trigger' "$tmp/calls" &&
        grep -q '^systemctl daemon-reload' "$tmp/calls" && ! grep -q '^systemctl enable' "$tmp/calls"; then
        pass "postinst_reloads_udev_not_enabled ($(cut -d' ' -f1,2 "$tmp/calls" | sort -u | tr '\n' ';'))"
    else fail "postinst_reloads_udev_not_enabled" "rc=$rc" "$(cat "$tmp/calls" "$tmp/ms.out")"; fi
    ms env AVATARBOX_ENABLE=1 sh "$ctl/postinst" configure
    grep -q '^systemctl enable avatarbox.service' "$tmp/calls" && pass "postinst_enables_when_asked (AVATARBOX_ENABLE=1)" ||
        fail "postinst_enables_when_asked" "$(cat "$tmp/calls")"
    ms sh "$ctl/prerm" remove
    grep -q '^systemctl stop avatarbox.service' "$tmp/calls" && grep -q '^systemctl disable avatarbox.service' "$tmp/calls" &&
        pass "prerm_stops_and_disables" || fail "prerm_stops_and_disables" "$(cat "$tmp/calls" "$tmp/ms.out")"
    ms sh "$ctl/postrm" remove
    grep -q '^udevadm control --reload-rules' "$tmp/calls" && grep -q '^systemctl daemon-reload' "$tmp/calls" &&
        pass "postrm_reloads" || fail "postrm_reloads" "$(cat "$tmp/calls" "$tmp/ms.out")"
fi

# 2. the kiosk package for the Pi (arm64)
if ! command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 || [ ! -f /usr/lib/aarch64-linux-gnu/pkgconfig/libusb-1.0.pc ]; then
    echo "skip - rpi4_deb: no aarch64 cross toolchain with arm64 libusb-1.0 (src/tools/ensure-deps.sh aarch64)"; exit 0
fi
if mk deb BOARD=rpi4 >"$tmp/rdeb.log" 2>&1 && [ -f "$B/rpi4/deb/avatarbox_${version}_arm64.deb" ]; then
    rdeb=$B/rpi4/deb/avatarbox_${version}_arm64.deb
    pass "rpi4_deb_builds ($(basename "$rdeb"))"
else
    fail "rpi4_deb_builds" "$(tail -8 "$tmp/rdeb.log")"; exit 0
fi
if check_deb rpi4 "$rdeb" arm64 aarch64-linux-gnu-readelf; then
    r=$tmp/rpi4
    d=$(sed -n 's/^ Depends: //p' "$tmp/rpi4.info")
    needed=$(aarch64-linux-gnu-readelf -d "$r/usr/bin/avatarbox" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
    machine=$(aarch64-linux-gnu-readelf -h "$r/usr/bin/avatarbox" | sed -n 's/^ *Machine: *//p')
    if [ "$machine" = AArch64 ] && ! echo "$needed" | grep -qi 'opencv\|stdc++' && ! echo "$d" | grep -qi 'opencv\|stdc++' &&
        echo "$d" | grep -q 'libc6' && echo "$d" | grep -q 'libusb-1.0-0' && echo "$d" | grep -q 'libgpiod2'; then
        pass "rpi4_deb_no_opencv (readelf -d: $needed; Depends: $d)"
    else fail "rpi4_deb_no_opencv" "machine $machine" "NEEDED $needed" "Depends $d"; fi
    grep -q '^source = kinect' "$r/etc/avatarbox/avatarbox.conf" && grep -q '^realtime = true' "$r/etc/avatarbox/avatarbox.conf" &&
        pass "rpi4_deb_settings_for_the_kiosk" || fail "rpi4_deb_settings_for_the_kiosk" "$(grep -E '^(source|realtime)' "$r/etc/avatarbox/avatarbox.conf")"
    if command -v qemu-aarch64 >/dev/null 2>&1; then
        q="qemu-aarch64 -L /usr/aarch64-linux-gnu $r/usr/bin/avatarbox"
        v=$($q version 2>&1); c=$(cd / && $q config --check "$r/etc/avatarbox/avatarbox.conf" 2>&1)
        if echo "$v" | grep -q "^avatarbox $version (board rpi4, kiosk build" && echo "$c" | grep -q 'avatarbox.conf: ok'; then
            pass "rpi4_deb_unpacked_runs_under_qemu ($v)"
        else fail "rpi4_deb_unpacked_runs_under_qemu" "$v" "$c"; fi
    else
        echo "skip - rpi4_deb_unpacked_runs_under_qemu: no qemu-aarch64 (qemu-user)"
    fi
    # without dpkg-shlibdeps (a stand-in that finds nothing): Depends from dpkg -S of each library
    mkdir -p "$tmp/noshl"
    printf '#!/bin/sh\nexit 1\n' >"$tmp/noshl/dpkg-shlibdeps"; chmod +x "$tmp/noshl/dpkg-shlibdeps"
    if PATH="$tmp/noshl:$PATH" pkg/mkdeb.sh "$B/rpi4/deb/stage" arm64 "$version" none "$tmp/noshl" >"$tmp/noshl.log" 2>&1; then
        d=$(dpkg-deb --field "$tmp/noshl/avatarbox_${version}_arm64.deb" Depends)
        if [ "$d" = "libc6, libgpiod2, libusb-1.0-0, adduser" ]; then pass "rpi4_deb_depends_by_dpkg_s ($d)"
        else fail "rpi4_deb_depends_by_dpkg_s" "Depends: $d"; fi
    else
        fail "rpi4_deb_depends_by_dpkg_s" "$(cat "$tmp/noshl.log")"
    fi
fi
exit 0
