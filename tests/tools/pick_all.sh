#!/usr/bin/env bash
# `pomona pick SCENARIO --seed SEED --fruit all --oracle`: at least MIN_PERCENT of the fruit it
# could plan a pick for (every outcome but no_ik and no_path) are harvested, and --json gives
# the same outcomes with the pick's phases.
#   pick_all.sh POMONA SCENARIO SEED MIN_PERCENT
set -euo pipefail
pomona="$1" scenario="$2" seed="$3" min="$4"
text=$("$pomona" pick "$scenario" --seed "$seed" --fruit all --oracle 2>/dev/null)
echo "$text"
last=$(tail -1 <<<"$text")
[[ "$last" =~ harvested\ ([0-9]+)\ of\ ([0-9]+)\ \(([0-9]+)\ of\ the\ ([0-9]+)\ it\ could\ plan ]] \
  || { echo "no summary line"; exit 1; }
harvested=${BASH_REMATCH[3]} plannable=${BASH_REMATCH[4]}
[ "$plannable" -gt 0 ] || { echo "no fruit it could plan a pick for"; exit 1; }
if [ $((100 * harvested)) -lt $((min * plannable)) ]; then
  echo "harvested $harvested of $plannable plannable: under $min %"; exit 1
fi
json=$("$pomona" pick "$scenario" --seed "$seed" --fruit all --oracle --json 2>/dev/null)
lines=$(grep -c '"phase_s":' <<<"$json")
[ "$lines" -eq "${BASH_REMATCH[2]}" ] || { echo "--json: $lines objects with phase_s, expected ${BASH_REMATCH[2]}"; exit 1; }
harvested_json=$(grep -c '"outcome":"harvested"' <<<"$json")
[ "$harvested_json" -eq "${BASH_REMATCH[1]}" ] || { echo "--json harvested $harvested_json, text ${BASH_REMATCH[1]}"; exit 1; }
echo "pick: $harvested of $plannable plannable harvested (at least $min %), --json agrees"
