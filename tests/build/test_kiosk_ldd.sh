#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_kiosk_ldd.sh — the kiosk build (make BOARD=host-kiosk, board/host-kiosk/board.mk) links only
# what runs on the box: (a) its direct and ldd-listed libraries are libc-level ones, libusb-1.0 (with
# what libusb itself needs) and libgpiod; (b) no OpenCV, basis generator (bg_*) or capture
# synthesiser (cap_synth*) symbols; (c) it replays the default capture through the host build's shim;
# (d) host-only commands and run --input are answered with a message and exit 2; the help lists the
# kiosk commands only; with a cross compiler, the rpi4 build's libraries and symbols. The host build (build/) must have made the shim, the models, the basis and
# the default capture (make test does). Prints ok/not ok/skip lines.
host=${B:-build}
kb=$host/host-kiosk
bin=$kb/avatarbox
tmp=$(mktemp -d /tmp/avb_kiosk.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }

# The kiosk objects only; a no-op when up to date. Not a recursive make of ours: drop the caller's
# jobserver and variables so the kiosk configuration is exactly what `make BOARD=host-kiosk` gives.
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u B nice make --no-print-directory -j2 BOARD=host-kiosk HOST_B="$host" \
        B="$kb" >"$tmp/build.log" 2>&1 && [ -x "$bin" ]; then
    pass "kiosk_builds"
else
    fail "kiosk_builds" "$(tail -20 "$tmp/build.log")"
    exit 1
fi

# (a) libraries. Allowed: the C runtime, libusb-1.0, libgpiod; besides those, only libraries that an
# allowed one pulls in itself (libusb-1.0 needs libudev on Debian), found by ldd of that library.
allowed='linux-vdso|linux-gate|ld-linux[^ ]*|libc|libm|libpthread|libdl|librt|libgcc_s|libusb-1\.0|libgpiod'
is_allowed() { echo "$1" | grep -Eq "^($allowed)\.so(\.[0-9]+)*\$"; }
needed=$(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
bad=""
for l in $needed; do is_allowed "$l" || bad="$bad $l"; done
if [ -n "$needed" ] && [ -z "$bad" ]; then pass "kiosk_needed_only_allowed ($(echo $needed))"
else fail "kiosk_needed_only_allowed" "DT_NEEDED: $(echo $needed)" "not allowed:$bad"; fi

ldd "$bin" >"$tmp/ldd" 2>&1
indirect=""
for p in $(sed -n 's/.*=> \([^ ]*\) .*/\1/p' "$tmp/ldd"); do
    is_allowed "$(basename "$p")" && ldd "$p" 2>/dev/null | sed -n 's/^[[:space:]]*\([^ ]*\) .*/\1/p' >>"$tmp/indirect"
done
bad=""
for l in $(sed -n 's/^[[:space:]]*\([^ ]*\).*/\1/p' "$tmp/ldd"); do
    n=$(basename "$l")
    is_allowed "$n" && continue
    grep -qx "$n" "$tmp/indirect" 2>/dev/null && { indirect="$indirect $n"; continue; }
    bad="$bad $n"
done
if [ -z "$bad" ] && ! grep -qi 'opencv\|stdc++\|not found' "$tmp/ldd"; then
    pass "kiosk_ldd_only_allowed (through libusb-1.0:${indirect:- none})"
else
    fail "kiosk_ldd_only_allowed" "not allowed:$bad" "$(cat "$tmp/ldd")"
fi

# (b) symbols: no OpenCV (namespace cv, mangled _ZN2cv / _ZNK2cv), no bg_*, no cap_synth*.
nm "$bin" >"$tmp/nm" 2>&1
cv=$(grep -c '_ZN2cv\|_ZNK2cv\|opencv' "$tmp/nm")
bg=$(grep -c ' [A-Za-z] bg_' "$tmp/nm")
syn=$(grep -c ' [A-Za-z] cap_synth\| [A-Za-z] cap_frames' "$tmp/nm")
total=$(grep -c ' [Tt] ' "$tmp/nm")
# the same check sees them in the host binary, so it can fail
hbg=$(nm "$host/avatarbox" 2>/dev/null | grep -c ' [A-Za-z] bg_')
hsyn=$(nm "$host/avatarbox" 2>/dev/null | grep -c ' [A-Za-z] cap_synth')
if [ "$total" -gt 100 ] && [ "$cv" -eq 0 ] && [ "$bg" -eq 0 ] && [ "$syn" -eq 0 ]; then
    pass "kiosk_no_host_symbols ($total functions; host binary: bg_ $hbg, cap_synth $hsyn)"
else
    fail "kiosk_no_host_symbols" "functions $total, OpenCV $cv, bg_ $bg, cap_synth/cap_frames $syn"
fi
if [ "$hbg" -gt 0 ] && [ "$hsyn" -gt 0 ]; then pass "host_binary_has_them (the check can fail)"
else fail "host_binary_has_them" "bg_ $hbg cap_synth $hsyn in $host/avatarbox"; fi

# (c) the default capture through the kiosk binary, over the host build's shim (replay_exec.c takes
# AVATARBOX_REPLAY_LIB; a kiosk box keeps the shim next to the binary instead).
cap=$host/default-capture.pcap
shim=$host/libusb-replay.so
if [ -f "$cap" ] && [ -f "$shim" ] && [ -f "$host/models/lm68.bin" ]; then
    AVATARBOX_REPLAY_LIB=$shim "$bin" run --capture "$cap" --frames 30 --set run.stats_interval_ms=250 --overlay "$tmp/ov.png" >"$tmp/run.out" 2>&1
    rc=$?
    depth=$(sed -n 's/^I run: total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p' "$tmp/run.out")
    face=$(grep -c '^I run: faces 1 \[id 1 ' "$tmp/run.out")
    if [ $rc -eq 0 ] && [ "${depth:-0}" -ge 28 ] && [ "$face" -ge 1 ]; then
        pass "kiosk_replays_default_capture (depth frames $depth, face tracked)"
    else
        fail "kiosk_replays_default_capture" "rc=$rc depth=$depth face lines=$face" "$(tail -8 "$tmp/run.out")"
    fi
    # the overlay is a PNG (our writer): signature and IHDR 640x480 RGB
    sig=$(od -An -tx1 -N24 "$tmp/ov.png" 2>/dev/null | tr -d ' \n')
    if [ "$sig" = "89504e470d0a1a0a0000000d4948445200000280000001e0" ]; then pass "kiosk_overlay_png"
    else fail "kiosk_overlay_png" "first bytes: $sig"; fi
else
    echo "skip - kiosk_replays_default_capture: the host build has not made $cap, $shim and the models (run make)"
fi

# (d) host-only commands: a message naming the command and the build, exit 2.
for c in dump synth faces basis preview display; do
    "$bin" $c x y >"$tmp/o" 2>"$tmp/e"
    rc=$?
    if [ $rc -eq 2 ] && grep -q "'$c' is a host-only command; this build (board host-kiosk, kiosk) leaves it out" "$tmp/e"; then
        pass "kiosk_leaves_out_$c"
    else
        fail "kiosk_leaves_out_$c" "rc=$rc" "$(cat "$tmp/e")"
    fi
done
"$bin" run --input "$tmp/none.avi" >"$tmp/o" 2>"$tmp/e"
rc=$?
if [ $rc -eq 2 ] && grep -q -- "--input .*host-only" "$tmp/e"; then pass "kiosk_leaves_out_run_input"
else fail "kiosk_leaves_out_run_input" "rc=$rc" "$(cat "$tmp/e")"; fi
"$bin" --help >"$tmp/help" 2>&1
listed=$(sed -n 's/^  \([a-z]*\) .*/\1/p' "$tmp/help" | sort | tr '\n' ' ')
if [ "$listed" = "config record run version " ]; then pass "kiosk_help_lists_kiosk_commands"
else fail "kiosk_help_lists_kiosk_commands" "listed: $listed"; fi
hl=$("$host/avatarbox" --help 2>&1 | sed -n 's/^  \([a-z]*\) .*/\1/p' | sort | tr '\n' ' ')
if [ "$hl" = "basis config display dump faces preview record run synth version " ]; then pass "host_help_lists_every_command"
else fail "host_help_lists_every_command" "listed: $hl"; fi
if "$bin" version | grep -q '(board host-kiosk, kiosk build'; then pass "kiosk_version_names_the_build"
else fail "kiosk_version_names_the_build" "$("$bin" version 2>&1)"; fi

# The same kiosk configuration for the Pi (board/rpi4), when the cross compiler and arm64 libusb are
# installed: direct libraries and symbols (it cannot run here).
if command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 && [ -f /usr/lib/aarch64-linux-gnu/pkgconfig/libusb-1.0.pc ]; then
    rb=$host/rpi4
    if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL nice make --no-print-directory -j2 BOARD=rpi4 HOST_B="$host" \
            B="$rb" >"$tmp/rpi4.log" 2>&1 && [ -x "$rb/avatarbox" ]; then
        rn=$(aarch64-linux-gnu-readelf -d "$rb/avatarbox" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
        bad=""
        for l in $rn; do is_allowed "$l" || bad="$bad $l"; done
        arch=$(aarch64-linux-gnu-readelf -h "$rb/avatarbox" | sed -n 's/^ *Machine: *//p')
        hs=$(aarch64-linux-gnu-nm "$rb/avatarbox" | grep -c ' [A-Za-z] bg_\| [A-Za-z] cap_synth\|_ZN2cv\|_ZNK2cv')
        if [ -z "$bad" ] && [ "$hs" -eq 0 ] && [ "$arch" = "AArch64" ]; then
            pass "rpi4_kiosk_cross_build ($arch: $(echo $rn))"
        else
            fail "rpi4_kiosk_cross_build" "machine $arch, DT_NEEDED $(echo $rn), not allowed:$bad, host symbols $hs"
        fi
    else
        fail "rpi4_kiosk_cross_build" "$(tail -20 "$tmp/rpi4.log")"
    fi
else
    echo "skip - rpi4_kiosk_cross_build: no aarch64-linux-gnu-gcc with arm64 libusb-1.0 (board/rpi4/board.mk)"
fi
exit 0
