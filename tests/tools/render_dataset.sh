#!/usr/bin/env bash
# render_dataset.sh POMONA SCENARIO DIR: `pomona render` writes its five files for both cameras;
# `pomona dataset` writes a small dataset, refuses to overwrite it (exit 2) and resumes it.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
for cam in base wrist; do
  "$pomona" render "$scenario" --camera "$cam" --out "$dir/$cam" --set cameras.$cam.width=320 \
    --set cameras.$cam.height=240
  for f in rgb.png depth.png instances.png overlay.png labels.json; do
    [ -s "$dir/$cam/$f" ] || { echo "missing: $cam/$f"; exit 1; }
  done
  grep -q '"approach_camera"' "$dir/$cam/labels.json"
done
"$pomona" render "$scenario" --pose 0,-1,1.5 --look-at 0,0,1.5 --noise off --out "$dir/posed"
"$pomona" dataset "$scenario" --frames 3 --out "$dir/ds" --set cameras.base.width=160 \
  --set cameras.base.height=120 --set cameras.wrist.width=160 --set cameras.wrist.height=120
set +e
"$pomona" dataset "$scenario" --frames 3 --out "$dir/ds" 2>"$dir/err.txt"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "expected exit 2 for an existing dataset, got $rc"; exit 1; }
grep -q "already holds a dataset" "$dir/err.txt"
"$pomona" dataset "$scenario" --frames 4 --out "$dir/ds" --resume --set cameras.base.width=160 \
  --set cameras.base.height=120 --set cameras.wrist.width=160 --set cameras.wrist.height=120 \
  | grep -q "1 frames written, 3 already there"
for f in annotations.json grasps.json dataset.json rgb/000003.png masks/000003.png; do
  [ -s "$dir/ds/$f" ] || { echo "missing: ds/$f"; exit 1; }
done
echo "render and dataset ok"
