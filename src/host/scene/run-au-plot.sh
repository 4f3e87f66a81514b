#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# run-au-plot.sh B EST.csv OUT.png [RUN_ARGS...] — `make run`'s AU figure: the estimate the loop
# wrote (--au-csv) against the default scene's ground truth ($B/default-scene/truth.csv), plotted by
# avb-au-plot, and one line of r (Pearson, every frame) per scripted target from avb-au-eval.
# The default scene's track is face 1. RUN_ARGS that choose another source (--capture, --kinect,
# --input) have no truth here: the step says so and does nothing. Exit 0, or 2 when a tool fails.
set -u
B=$1 EST=$2 OUT=$3
shift 3
TRUTH=$B/default-scene/truth.csv
for a in "$@"; do
    case $a in
    --capture|--capture=*|--kinect|--input|--input=*)
        echo "au plot: skipped (RUN_ARGS choose another source than the default scene: no truth for it)"
        exit 0 ;;
    esac
done
if [ ! -s "$EST" ]; then echo "au plot: $EST missing or empty (the run wrote no AU rows)" >&2; exit 2; fi
if [ ! -s "$TRUTH" ]; then echo "au plot: $TRUTH missing (make builds it with the default scene)" >&2; exit 2; fi
"$B/avb-au-plot" "$TRUTH" "$EST" "$OUT" --face 1 2>"$OUT.log" || { cat "$OUT.log" >&2; exit 2; }
echo "au plot: $OUT (the main AUs of $EST, solid, against the commanded ones of $TRUTH, dashed)"
"$B/avb-au-eval" "$TRUTH" "$EST" --face 1 >"$OUT.eval.txt" 2>&1
rc=$?
if [ $rc -eq 2 ]; then cat "$OUT.eval.txt" >&2; exit 2; fi
# one line: "au eval: r AU12 0.912, AU1 0.870, ... (N of M frames matched; full table: FILE)"
awk -v full="$OUT.eval.txt" '
    /^truth / { for (i = 1; i <= NF; i++) if ($i == "frames" && $(i + 1) == "matched") m = $(i - 1); n = $3 }
    /^target / { on = 1; next }
    /^neutral:/ { on = 0 }
    on && /^[^ ]/ && NF >= 8 { s = s (s == "" ? "" : ", ") $1 " " $4 }
    END { printf "au eval: r %s (%s of %s frames matched; table: %s)\n", s, m, n, full }' "$OUT.eval.txt"
exit 0
