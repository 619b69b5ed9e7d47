#!/usr/bin/env bash
# The field-condition figure scripts on a small dataset of every condition: the brightness
# histogram and the side-by-side frames are written, and the histogram's figures name each
# condition, the dusk frames darker than the nominal ones.
#   field_figures.sh POMONA PYTHON SOURCE_DIR WORK_DIR
set -euo pipefail
pomona=$1 python=$2 src=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
"$pomona" dataset "$src/scenarios/quickstart.yaml" --frames 12 --conditions each --frames-per-scene 12 \
  --set cameras.base.width=160 --set cameras.base.height=120 --set cameras.wrist.width=160 \
  --set cameras.wrist.height=120 --out "$work/each" > /dev/null
out=$("$python" "$src/tools/experiments/luminance_histogram.py" "$work/each" --out "$work/hist.png")
echo "$out"
"$python" "$src/tools/experiments/condition_frames.py" "$work/each" --out "$work/frames.jpg" --width 80
test -s "$work/hist.png" && test -s "$work/frames.jpg"
median() { echo "$out" | sed -n "s/^  $1: .*median \([0-9.]*\),.*/\1/p"; }
dusk=$(median dusk) nominal=$(median nominal)
for c in nominal front_lit backlit overcast low_sun dusk; do [ -n "$(median $c)" ] || { echo "no $c"; exit 1; }; done
awk -v d="$dusk" -v n="$nominal" 'BEGIN { exit !(d + 40 < n) }' || { echo "dusk $dusk not darker than nominal $nominal"; exit 1; }
echo "field figures: dusk median $dusk, nominal $nominal"
