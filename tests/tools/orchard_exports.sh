#!/usr/bin/env bash
# orchard_exports.sh POMONA SCENARIO DIR: `pomona orchard` writes JSON, OBJ (+MTL), PLY and MJCF,
# creating DIR, and leaves no temporary files behind.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
"$pomona" orchard "$scenario" --out "$dir/o.json" --mesh "$dir/o.obj" --mjcf "$dir/o.xml"
"$pomona" orchard "$scenario" --mesh "$dir/o.ply" --seed 3
for f in o.json o.obj o.mtl o.xml o.ply; do
  [ -s "$dir/$f" ] || { echo "missing or empty: $f"; exit 1; }
done
grep -q '"fruits"' "$dir/o.json"
grep -q '<mujoco' "$dir/o.xml"
leftover=$(find "$dir" -name '*.tmp*' -o -name '.o.*' | wc -l)
[ "$leftover" -eq 0 ] || { echo "temporary files left: $leftover"; exit 1; }
echo "exports ok"
