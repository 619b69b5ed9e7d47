#!/usr/bin/env bash
# plan_bench_determinism.sh POMONA SCENARIO DIR: two plan-bench runs with the same seed give the
# same results apart from the planning times.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
for run in a b; do
  "$pomona" plan-bench "$scenario" --planners RRTConnect,KPIECE1 --queries 6 --max-iterations 20000 \
    --time-limit 30 --out "$dir/$run" >/dev/null
done
strip_times() { grep -v '"time_' "$1"; }
if ! diff <(strip_times "$dir/a/results.json") <(strip_times "$dir/b/results.json"); then
  echo "plan-bench results differ between two runs with the same seed"; exit 1
fi
grep -q '"success_rate"' "$dir/a/results.json"
[ -s "$dir/a/times.png" ] && [ -s "$dir/a/results.md" ]
echo "plan-bench deterministic"
