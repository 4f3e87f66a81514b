#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_architecture_route.sh — docs/architecture.md's route of a frame matches the tree: every step
# ("N. `file` — **`function`**") names a file that exists and functions (**`name`**) defined in
# that file; every other file and identifier the steps name in backticks exists in the tree; each
# heading's file count ("Following one depth frame (N files)") is the number of distinct step
# files (the video route shares the first steps of the depth route: "Steps 1–K as for depth"), and
# the sentence "A depth frame crosses N files, a video frame M" gives the same counts.
# Prints ok/not ok lines.
doc=${1:-docs/architecture.md}
tmp=$(mktemp -d /tmp/avb_arch.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }

# One record per step: route, number, file, then the step's text on one line.
awk '
/^## Following one depth frame/ { route = "depth"; next }
/^## Following one video frame/ { route = "video"; next }
/^#/ { route = ""; next }
route != "" && /^[0-9]+\. `[^`]+` — / {
    if (text != "") print text
    n = $1; sub(/\./, "", n)
    f = $2; gsub(/`/, "", f)
    text = route "\t" n "\t" f "\t" $0
    next
}
route != "" && text != "" && /^   / { text = text " " $0; next }
{ if (text != "") print text; text = "" }
END { if (text != "") print text }
' "$doc" >"$tmp/steps"

# Step files and their functions in bold.
: >"$tmp/bad"
while IFS="$(printf '\t')" read -r route n file text; do
    if [ ! -f "$file" ]; then echo "#   $route step $n: $file does not exist" >>"$tmp/bad"; continue; fi
    for fn in $(printf '%s\n' "$text" | grep -o '\*\*`[a-z_0-9]*`\*\*' | tr -d '*`'); do
        grep -Eq "^[a-z][^;]*[^a-z0-9_]$fn\(.*[^;]$" "$file" || echo "#   $route step $n: $fn is not defined in $file" >>"$tmp/bad"
    done
done <"$tmp/steps"
if [ ! -s "$tmp/bad" ]; then pass "architecture_step_files_define_their_functions ($(wc -l <"$tmp/steps") steps)"
else fail "architecture_step_files_define_their_functions"; cat "$tmp/bad"; fi

# Every file and identifier named in backticks in a step exists in the tree.
bad=""
cut -f4 "$tmp/steps" | grep -o '`[^`]*`' | tr -d '`' | sort -u >"$tmp/names"
while read -r name; do
    case "$name" in
    */*.[ch]) [ -f "$name" ] || bad="$bad $name" ;;
    *.[ch]) [ -n "$(find drivers src tests -name "$name" | head -1)" ] || bad="$bad $name" ;;
    *[!a-zA-Z0-9_]*) ;;                 # not an identifier: a setting, an expression
    *_*) grep -rqw -- "$name" drivers src config tests || bad="$bad $name" ;;
    esac
done <"$tmp/names"
if [ -z "$bad" ]; then pass "architecture_named_files_and_identifiers_exist ($(wc -l <"$tmp/names") names)"
else fail "architecture_named_files_and_identifiers_exist" "missing:$bad"; fi

# The counts.
depth_files=$(awk -F'\t' '$1 == "depth" { print $3 }' "$tmp/steps" | sort -u | wc -l)
shared=$(grep -o 'Steps 1–[0-9]* as for depth' "$doc" | sed 's/Steps 1–\([0-9]*\).*/\1/')
video_files=$( { awk -F'\t' -v k="${shared:-0}" '$1 == "depth" && $2 <= k { print $3 }' "$tmp/steps"
                 awk -F'\t' '$1 == "video" { print $3 }' "$tmp/steps"; } | sort -u | wc -l)
depth_said=$(sed -n 's/^## Following one depth frame (\([0-9]*\) files)$/\1/p' "$doc")
video_said=$(sed -n 's/^## Following one video frame (\([0-9]*\) files)$/\1/p' "$doc")
sentence=$(tr '\n' ' ' <"$doc" | grep -o 'A depth frame crosses [0-9]* files, a video frame [0-9]*')
if [ "$depth_files" -gt 0 ] && [ "$depth_said" = "$depth_files" ] && [ "$video_said" = "$video_files" ] &&
   [ "$sentence" = "A depth frame crosses $depth_files files, a video frame $video_files" ]; then
    pass "architecture_counts_match_the_steps (depth $depth_files files, video $video_files)"
else
    fail "architecture_counts_match_the_steps" "steps: depth $depth_files files, video $video_files (steps 1-$shared shared)" \
        "headings: depth ${depth_said:-?}, video ${video_said:-?}; sentence: ${sentence:-missing}"
fi
