# SPDX-License-Identifier: Apache-2.0
# identities.sh — sourced (`. src/host/scene/identities.sh`) by the scripts that play a scene
# script with several identities (src/host/scene/expr-sequences.sh, tests/au/bench_au_identities.sh).
# Needs B (the build folder); reads ${AVATARBOX_SHARED_DATA:-../shared/data}. Run from the
# repository root.
#
#   identities_lfpw N FN          FN NAME PHOTO PTS for each of the first N LFPW training photographs
#                                 that has its .pts (NAME lfpw-<basename>); returns 2 when the
#                                 shared data is absent (the caller says so), else FN's last status
#   identity_scene NAME PHOTO DIR SCRIPT [avb-mkscene options]
#                                 DIR/r-NNN.ppm, d-NNN.pgm, INDEX.txt, truth.csv, scene.txt, fit.txt
#                                 (old frames removed first); on failure the log's tail on stderr, 1
#   identity_capture NAME DIR PCAP
#                                 DIR's frames as a capture without faults (avatarbox synth); on
#                                 failure the log's tail on stderr, 1
#   identity_frames DIR           the frame count of DIR/truth.csv

IDENTITIES_LFPW=${AVATARBOX_SHARED_DATA:-../shared/data}/faces/lfpw-train

identities_lfpw() {
    [ -d "$IDENTITIES_LFPW" ] || return 2
    _id_n=0; _id_rc=0
    for _id_pts in "$IDENTITIES_LFPW"/*.pts; do
        [ "$_id_n" -lt "$1" ] || break
        _id_photo=${_id_pts%.pts}.png
        [ -e "$_id_photo" ] || continue
        _id_n=$((_id_n + 1))
        "$2" "lfpw-$(basename "${_id_pts%.pts}")" "$_id_photo" "$_id_pts"; _id_rc=$?
    done
    return "$_id_rc"
}

identity_frames() {
    echo $(($(wc -l <"$1/truth.csv") - 1))
}

identity_scene() {
    _is_name=$1; _is_photo=$2; _is_d=$3; _is_script=$4; shift 4
    mkdir -p "$_is_d"
    rm -f "$_is_d"/[rd]-*.p?m
    "$B/avb-mkscene" "$_is_photo" "$_is_d" --script "$_is_script" "$@" 2>"$_is_d/mkscene.log" && return 0
    echo "$_is_name: avb-mkscene failed:" >&2; tail -5 "$_is_d/mkscene.log" >&2
    return 1
}

identity_capture() {
    "$B/avatarbox" synth --force "$3" --depth "$2" --rgb "$2" --frames "$(identity_frames "$2")" \
        --faults /dev/null >"$2/synth.log" 2>&1 && return 0
    echo "$1: avatarbox synth failed:" >&2; tail -3 "$2/synth.log" >&2
    return 1
}
