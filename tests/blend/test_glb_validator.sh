#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_glb_validator.sh — the exported .glb passes Khronos' glTF validator with 0 errors and 0
# warnings, and its extras.targetNames read back equal to the basis blob's target names.
# Needs build/basis/face.glb (EXTRA_ALL), build/npm (EXTRA_TEST) and node; skips when absent.
glb=${AVB_GLB:-build/basis/face.glb}
blob=${AVB_BLOB:-build/basis/face.avbs}
tool=build/blendtool
if ! command -v node >/dev/null 2>&1; then echo "skip - glb_validator: node not installed"; exit 0; fi
if [ ! -f build/npm/node_modules/gltf-validator/package.json ]; then echo "skip - glb_validator: build/npm absent (src/tools/ensure-npm.sh)"; exit 0; fi
if [ ! -f "$glb" ] || [ ! -x "$tool" ]; then echo "not ok - glb_validator: $glb or $tool missing (make)"; exit 1; fi
out=$(node tests/blend/validate_glb.js "$glb" 2>&1)
echo "$out" | grep -v '^name ' | sed 's/^/# /'
e=$(echo "$out" | sed -n 's/^errors //p'); w=$(echo "$out" | sed -n 's/^warnings //p')
if [ "$e" = 0 ] && [ "$w" = 0 ] && echo "$out" | grep -q '^morph true'; then
    echo "ok - glb_validator_clean"
else
    echo "not ok - glb_validator_clean: errors '$e' warnings '$w'"
fi
# names: the blob (blendtool basis --list) and the GLB must agree, in order
want=$("$tool" basis --list --basis "$blob" | awk 'NR>1 {print $1, $2}')
got=$(echo "$out" | sed -n 's/^name //p')
n=$(echo "$want" | wc -l)
if [ -n "$want" ] && [ "$want" = "$got" ] && echo "$out" | grep -q "^targets $n $n\$"; then
    echo "ok - glb_target_names_read_back ($n names)"
else
    echo "not ok - glb_target_names_read_back"
    echo "# want: $(echo $want | head -c 200)"
    echo "# got:  $(echo $got | head -c 200)"
fi
# ensure-npm.sh is idempotent: with build/npm in place it prints nothing and leaves the stamp alone
before=$(stat -c %Y build/npm/.stamp 2>/dev/null)
msg=$(src/tools/ensure-npm.sh build/npm 2>&1); rc=$?
after=$(stat -c %Y build/npm/.stamp 2>/dev/null)
if [ "$rc" = 0 ] && [ -z "$msg" ] && [ -n "$before" ] && [ "$before" = "$after" ]; then echo "ok - ensure_npm_idempotent"
else echo "not ok - ensure_npm_idempotent: rc $rc, output '$msg', stamp $before -> $after"; fi
