#!/usr/bin/env bash
# limits.sh POMONA SCENARIO DIR: the largest scenario the validation ranges allow (200 trees at
# every per-tree limit, 4096 x 4096 cameras, a 5 mm map) is refused up front by run, pick, render
# and dataset: exit 1 within seconds, naming the memory an episode would need against what is
# available, and nothing written. The address space is capped at 16 GiB (ulimit -v), so the
# refusal holds on any machine; the estimate itself is tens of gigabytes.
set -euo pipefail
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
largest=(--set orchard.trees=200 --set orchard.fruit.per_tree=1000 --set orchard.tree.laterals_min=200
         --set orchard.tree.laterals_max=200 --set "orchard.tree.lateral_length_m=[3,3]"
         --set orchard.tree.segment_length_m=0.02 --set "orchard.tree.height_m=[8,8]"
         --set orchard.tree.first_lateral_height_m=0.1 --set orchard.leaves.per_metre=500
         --set orchard.leaves.cluster_leaves=20 --set cameras.base.width=4096 --set cameras.base.height=4096
         --set cameras.wrist.width=4096 --set cameras.wrist.height=4096 --set map.resolution=0.005)
ulimit -v $((16 * 1024 * 1024))

"$pomona" validate "$scenario" "${largest[@]}" --memory > "$dir/validate.txt"
gib=$(sed -n 's/.*an episode needs about \([0-9.]*\) GiB.*/\1/p' "$dir/validate.txt")
awk -v g="$gib" 'BEGIN { exit !(g > 40) }' || { cat "$dir/validate.txt"; echo "estimate $gib GiB: expected over 40"; exit 1; }

refused() {  # refused NAME CMD...: exit 1, the estimate and the memory available named, no output
  local name=$1; shift
  set +e
  "$@" > "$dir/$name.log" 2>&1
  local rc=$?
  set -e
  if [ "$rc" -ne 1 ] || ! grep -q "needs about [0-9.]* GiB (leaves .* more than the [0-9.]* GiB this machine has available" "$dir/$name.log"; then
    cat "$dir/$name.log"; echo "$name: expected exit 1 and the memory named, got $rc"; exit 1
  fi
  [ ! -e "$dir/$name" ] || { ls -R "$dir/$name"; echo "$name: wrote into its output folder"; exit 1; }
}
refused run "$pomona" run "$scenario" "${largest[@]}" --out "$dir/run"
refused pick "$pomona" pick "$scenario" "${largest[@]}" --fruit all --record "$dir/pick"
refused render "$pomona" render "$scenario" "${largest[@]}" --out "$dir/render"
refused dataset "$pomona" dataset "$scenario" "${largest[@]}" --frames 2 --out "$dir/dataset"
echo "limits: the largest scenario ($gib GiB an episode) refused up front by run, pick, render and dataset"
