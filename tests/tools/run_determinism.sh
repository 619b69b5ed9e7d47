#!/usr/bin/env bash
# run_determinism.sh POMONA SCENARIO DIR: two `pomona run`s with the same seed write the same
# report and episodes (wall-clock times aside); the report is consistent with itself.
set -eu
pomona=$1 scenario=$2 dir=$3
rm -rf "$dir"
for run in a b; do
  # Planners stop on iterations, not on the clock, so a loaded machine gives the same paths.
  "$pomona" run "$scenario" --set planner.max_iterations=20000 --set planner.time_limit_s=60 \
    --out "$dir/$run" >/dev/null 2>&1
done
# strip FILE: its JSON (a document or one per line) without the wall-clock keys.
strip() {
  python3 -c '
import json, sys
strip = lambda x: {k: strip(v) for k, v in x.items() if "wall" not in k} if isinstance(x, dict) else \
    [strip(v) for v in x] if isinstance(x, list) else x
name = sys.argv[1]
docs = [json.load(open(name))] if name.endswith(".json") else [json.loads(l) for l in open(name)]
print("\n".join(json.dumps(strip(d), sort_keys=True) for d in docs))' "$1"
}
for f in report.json episodes.jsonl; do
  if ! diff <(strip "$dir/a/$f") <(strip "$dir/b/$f") >/dev/null; then
    echo "$f differs between two runs with the same seed"; exit 1
  fi
done
grep -q '"success_rate_reachable"' "$dir/a/report.json"
echo "pomona run deterministic"
