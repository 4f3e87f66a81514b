#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_install.sh — make install into a scratch DESTDIR (PREFIX=/usr/local), then the installed
# binary from / and from a scratch folder: run on the default capture (a few frames), faces IMAGE,
# config --check; one case per step of the search of src/core/paths.h, each shown by the path the
# binary reports (option, environment, settings file, install location, checkout, and the checkout
# binary from /); make uninstall leaves no file. Prints ok/not ok/skip lines.
B=${B:-build}
src=$(pwd)
tmp=$(mktemp -d /tmp/avb_install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
for f in "$B/avatarbox" "$B/libusb-replay.so" "$B/default-capture.pcap" "$B/models/lm68.bin" "$B/basis/face.avbs" \
         "$B/default-scene/astronaut.png"; do
    [ -e "$f" ] || { echo "skip - install: $f is not built (make)"; exit 0; }
done
root=$tmp/root
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory install DESTDIR="$root" >"$tmp/install.log" 2>&1; then
    pass "install_destdir ($(find "$root" -type f | wc -l) files, $(du -sm "$root" | cut -f1) MB)"
else
    fail "install_destdir" "$(tail -5 "$tmp/install.log")"; exit 1
fi
bin=$root/usr/local/bin/avatarbox
share=$root/usr/local/share/avatarbox
missing=""
for f in usr/local/bin/avatarbox usr/local/lib/avatarbox/libusb-replay.so usr/local/share/avatarbox/models/lm68.bin \
         usr/local/share/avatarbox/models/face_cascade.bin usr/local/share/avatarbox/models/face_hog.bin \
         usr/local/share/avatarbox/basis/face.avbs usr/local/share/avatarbox/default-capture.pcap \
         etc/avatarbox/avatarbox.conf etc/udev/rules.d/51-avatarbox-kinect.rules lib/systemd/system/avatarbox.service \
         usr/local/share/doc/avatarbox/README; do
    [ -f "$root/$f" ] || missing="$missing $f"
done
ex=$(sed -n 's/^ExecStart=\([^ ]*\) .*/\1/p' "$root/lib/systemd/system/avatarbox.service")
if [ -z "$missing" ] && [ "$ex" = /usr/local/bin/avatarbox ] && cmp -s config/avatarbox.conf "$root/etc/avatarbox/avatarbox.conf"; then
    pass "install_layout (unit ExecStart=$ex, the settings file as shipped)"
else fail "install_layout" "missing:$missing" "ExecStart=$ex" "$(cmp config/avatarbox.conf "$root/etc/avatarbox/avatarbox.conf" 2>&1)"; fi

scratch=$tmp/scratch
mkdir -p "$scratch"
cp "$B/default-scene/astronaut.png" "$scratch/face.png"

# run FROM DIR ARGS...: the installed or another binary in DIR, log in $tmp/out
runat() { d=$1; shift; (cd "$d" && AVATARBOX_LOG=debug AVATARBOX_REPLAY_SPEED=0 "$@") >"$tmp/out" 2>&1; }
models_from() { sed -n 's/^I runner: face stages ready (models from \(.*\) loaded.*/\1/p' "$tmp/out" | head -1; }
found() { grep -c "^D paths: $1: $2 ($3" "$tmp/out"; }

# the installed binary on the default capture, from / and from a scratch folder
for d in / "$scratch"; do
    runat "$d" "$bin" run --frames 12
    rc=$?
    depth=$(sed -n 's/^I run: total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p' "$tmp/out")
    if [ $rc -eq 0 ] && [ "${depth:-0}" -ge 10 ] && [ "$(found 'default capture' "$share/default-capture.pcap" install)" -ge 1 ] &&
        [ "$(found 'replay shim' "$root/usr/local/lib/avatarbox/libusb-replay.so" install)" -ge 1 ] &&
        [ "$(models_from)" = "$share/models" ]; then
        pass "installed_run_from_$(basename "$d") (depth $depth, capture, shim and models of the install)"
    else
        fail "installed_run_from_$d" "rc=$rc depth=$depth models from $(models_from)" "$(grep -v '^D kinect' "$tmp/out" | tail -8)"
    fi
done
runat "$scratch" "$bin" faces face.png
n=$(grep -c '"points":\[\[' "$tmp/out")
if [ "$n" -ge 1 ] && [ "$(found 'model lm68.bin' "$share/models/lm68.bin" install)" -ge 1 ]; then
    pass "installed_faces_image_from_scratch ($n face, models of the install)"
else fail "installed_faces_image_from_scratch" "$(tail -5 "$tmp/out")"; fi
runat / "$bin" config --check "$root/etc/avatarbox/avatarbox.conf"
if [ $? -eq 0 ] && grep -q "avatarbox.conf: ok" "$tmp/out"; then pass "installed_config_check_from_root"
else fail "installed_config_check_from_root" "$(tail -3 "$tmp/out")"; fi
printf '[run]\nmax_frames = -3\n' >"$scratch/bad.conf"
runat "$scratch" "$bin" config --check bad.conf
if [ $? -ne 0 ] && grep -q "bad.conf:2" "$tmp/out"; then pass "installed_config_check_names_the_line ($(grep -o 'bad.conf:2.*' "$tmp/out" | head -1))"
else fail "installed_config_check_names_the_line" "$(tail -3 "$tmp/out")"; fi

# Step by step (core/paths.h), each with a models folder of its own (symbolic links to the real one)
for s in opt env conf; do mkdir -p "$tmp/$s/models" && ln -s "$src/$B/models/lm68.bin" "$src/$B/models/face_cascade.bin" "$src/$B/models/face_hog.bin" "$tmp/$s/models/"; done
ln -s "$src/$B/default-capture.pcap" "$tmp/env/"    # AVATARBOX_DATA_DIR is the folder of every data file
quick="--frames 3 --set blend.enabled=false --set au.enabled=false"
# 1. the command line
runat "$scratch" "$bin" faces face.png --models "$tmp/opt/models"
[ "$(models_from)" = "$tmp/opt/models" ] && pass "search_1_option (faces --models)" || fail "search_1_option" "models from $(models_from)"
runat "$scratch" "$bin" run $quick --set faces.models="$tmp/opt/models"
[ "$(models_from)" = "$tmp/opt/models" ] && pass "search_1_option_set (run --set faces.models)" || fail "search_1_option_set" "models from $(models_from)"
runat "$scratch" "$bin" config --config bad.conf
grep -q "bad.conf" "$tmp/out" && pass "search_1_option_config (--config)" || fail "search_1_option_config" "$(head -3 "$tmp/out")"
# 2. the environment: AVATARBOX_DATA_DIR over the settings file, the option over it
printf '[faces]\nmodels = %s\n' "$tmp/conf/models" >"$scratch/models.conf"
runat "$scratch" env AVATARBOX_DATA_DIR="$tmp/env" "$bin" run $quick --config models.conf
m=$(models_from)
if [ "$m" = "$tmp/env/models" ] && grep -q "left for AVATARBOX_DATA_DIR" "$tmp/out"; then pass "search_2_env_data_dir (over [faces] models)"
else fail "search_2_env_data_dir" "models from $m"; fi
runat "$scratch" env AVATARBOX_DATA_DIR="$tmp/env" "$bin" faces face.png --models "$tmp/opt/models"
[ "$(models_from)" = "$tmp/opt/models" ] && pass "search_1_option_over_env" || fail "search_1_option_over_env" "models from $(models_from)"
runat / env AVATARBOX_CONFIG="$scratch/models.conf" "$bin" config
grep -q "^# effective settings ($scratch/models.conf)" "$tmp/out" && pass "search_2_env_config (AVATARBOX_CONFIG)" ||
    fail "search_2_env_config" "$(head -2 "$tmp/out")"
runat "$scratch" env AVATARBOX_REPLAY_LIB="$src/$B/libusb-replay.so" "$bin" run --frames 3 --set faces.enabled=false
[ "$(found 'replay shim' "$src/$B/libusb-replay.so" environment)" -ge 1 ] && pass "search_2_env_replay_lib" ||
    fail "search_2_env_replay_lib" "$(grep 'paths' "$tmp/out")"
runat "$scratch" env AVATARBOX_DATA_DIR="$tmp/empty" "$bin" run --frames 3
if [ $? -ne 0 ] && grep -q "$tmp/empty/default-capture.pcap" "$tmp/out"; then pass "search_2_env_names_the_file ($(grep -o "E [a-z]*: $tmp/empty.*" "$tmp/out" | head -1 | sed "s#$tmp#TMP#g"))"
else fail "search_2_env_names_the_file" "$(tail -3 "$tmp/out")"; fi
# 3. the settings file
runat "$scratch" "$bin" run $quick --config models.conf
[ "$(models_from)" = "$tmp/conf/models" ] && pass "search_3_config_file ([faces] models)" || fail "search_3_config_file" "models from $(models_from)"
# 4. the install location (beside the binary), as above; the settings file is /etc's (not written here)
runat "$scratch" "$bin" faces face.png
[ "$(models_from)" = "$share/models" ] && pass "search_4_install (PREFIX/share/avatarbox)" || fail "search_4_install" "models from $(models_from)"
# 5. the checkout it was built in: the install without models, and the settings file
mv "$share/models" "$share/models.away"
runat "$scratch" "$bin" faces face.png
m=$(models_from)
mv "$share/models.away" "$share/models"
[ "$m" = "$src/$B/models" ] && pass "search_5_checkout (install has no models: $m)" || fail "search_5_checkout" "models from $m" "$(grep paths "$tmp/out")"
if [ ! -e /etc/avatarbox/avatarbox.conf ]; then
    runat / "$bin" config
    grep -q "^# effective settings ($src/config/avatarbox.conf)" "$tmp/out" && pass "search_5_checkout_config" ||
        fail "search_5_checkout_config" "$(head -2 "$tmp/out")"
else
    echo "skip - search_5_checkout_config: /etc/avatarbox/avatarbox.conf exists here (the install step wins)"
fi
# the checkout's own binary from /: the checkout first (the capture, the shim next to it, the models)
runat / "$src/$B/avatarbox" run --frames 3 --set blend.enabled=false --set au.enabled=false
if [ "$(models_from)" = "$src/$B/models" ] && [ "$(found 'replay shim' "$src/$B/libusb-replay.so" checkout)" -ge 1 ] &&
    [ "$(found 'default capture' "$src/$B/default-capture.pcap" checkout)" -ge 1 ]; then pass "checkout_binary_from_root"
else fail "checkout_binary_from_root" "$(grep -E 'paths|models from|^E' "$tmp/out" | head -6)"; fi

if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory uninstall DESTDIR="$root" >"$tmp/uninstall.log" 2>&1 &&
    [ -z "$(find "$root" -type f)" ]; then pass "uninstall_removes_every_file"
else fail "uninstall_removes_every_file" "$(find "$root" -type f | head -5)" "$(tail -3 "$tmp/uninstall.log")"; fi
exit 0
