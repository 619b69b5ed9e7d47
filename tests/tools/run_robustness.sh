#!/usr/bin/env bash
# run_robustness.sh POMONA SCENARIO DIR: awkward placements still give a report with one outcome
# per fruit in reach, within a time limit: the robot 0.2 m from the trunk line (in the canopy),
# 3 m from it (no fruit in reach), a base camera that sees only the sky, fruit placed with no
# clearance from the wood, and a V-trellis wall leaning 35 degrees over the arm from 0.2 m.
set -u
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail=0
check() {  # check NAME ARGS...: exit 0 within 600 s, a report whose outcomes sum to fruits_total
  local name=$1
  shift
  timeout 600 "$pomona" run "$scenario" --episodes 1 --set perception.kind=oracle \
    --set planner.max_iterations=5000 --out "$dir/$name" "$@" > "$dir/$name.log" 2>&1
  local rc=$?
  if [ $rc -ne 0 ]; then
    echo "$name: exit $rc (124: it hung)"; tail -5 "$dir/$name.log"; fail=1; return
  fi
  local r="$dir/$name/report.json"
  local total outcomes
  total=$(sed -n 's/^  "fruits_total": \([0-9]*\),$/\1/p' "$r")
  outcomes=$(sed -n '/^  "outcomes": {/,/^  }/p' "$r" | sed -n 's/^    "[a-z_]*": \([0-9]*\),\{0,1\}$/\1/p' | awk '{ s += $1 } END { print s + 0 }')
  if [ -z "$total" ] || [ "${outcomes:-0}" != "$total" ]; then
    echo "$name: outcomes add up to '${outcomes}', fruits_total '${total}'"; fail=1; return
  fi
  echo "$name: $total fruit in reach, each with an outcome"
}
check too_close --set robot.row_distance_m=0.2
check too_far --set robot.row_distance_m=3.0
check sky_camera --set cameras.base.tilt_deg=-89  # the base camera sees only the sky
check fruit_in_wood --set orchard.fruit.clearance_m=0  # fruit may hang into the wood
check leaning_over --set orchard.architecture=v_trellis --set orchard.trellis.v_angle_deg=35 \
  --set robot.row_distance_m=0.2
exit $fail
