#!/usr/bin/env bash
# pomona dataset --jobs: the same files as one process, for any J; a coordinator killed with
# SIGKILL part-way (its workers with it) and resumed with another J gives them too; SIGINT stops
# the workers and exits 130, and no worker is left.
#   dataset_jobs.sh POMONA SCENARIO WORK_DIR
set -euo pipefail
pomona="$1" scenario="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
args=(dataset "$scenario" --frames 12 --frames-per-scene 2)
# Waits (up to a minute) until DIR holds N finished frames.
wait_for_frames() {
  for _ in $(seq 1 600); do
    [ "$(ls "$1/labels" 2>/dev/null | wc -l)" -ge "$2" ] && return
    sleep 0.1
  done
}
"$pomona" "${args[@]}" --out "$work/one" > /dev/null
"$pomona" "${args[@]}" --out "$work/three" --jobs 3 > /dev/null
diff -r "$work/one" "$work/three"
[ ! -e "$work/three/workers" ] || { echo "the workers' folder was left"; exit 1; }
# The field mix too: a worker meets the conditions in another order than one process does, and
# compiles its renderer's programs in that order.
"$pomona" "${args[@]}" --conditions field --out "$work/field_one" > /dev/null
"$pomona" "${args[@]}" --conditions field --out "$work/field_three" --jobs 3 > /dev/null
diff -r "$work/field_one" "$work/field_three"

# Killed part-way: SIGKILL to the coordinator once some frames are done; its workers end with it.
"$pomona" "${args[@]}" --out "$work/killed" --jobs 2 > /dev/null 2>&1 &
coordinator=$!
wait_for_frames "$work/killed" 3
kill -KILL "$coordinator"
wait "$coordinator" 2> /dev/null || true
sleep 0.5
if pgrep -f -- "--out $work/killed" > /dev/null; then echo "a worker outlived its coordinator"; exit 1; fi
done_before=$(ls "$work/killed/labels" | wc -l)
[ "$done_before" -lt 12 ] || { echo "the run ended before it was killed"; exit 1; }
"$pomona" "${args[@]}" --out "$work/killed" --jobs 3 --resume | tee "$work/resume.txt"
grep -q "already there" "$work/resume.txt"
rm -rf "$work/killed/workers"
diff -r "$work/one" "$work/killed"

# SIGINT: exit 130, no worker left, and a resume finishes it.
"$pomona" "${args[@]}" --out "$work/stopped" --jobs 2 > "$work/stopped.txt" 2>&1 &
coordinator=$!
wait_for_frames "$work/stopped" 2
kill -INT "$coordinator"
status=0
wait "$coordinator" || status=$?
[ "$status" -eq 130 ] || { echo "SIGINT: exit $status, expected 130"; cat "$work/stopped.txt"; exit 1; }
grep -q "resume" "$work/stopped.txt"
sleep 0.5
if pgrep -f -- "--out $work/stopped" > /dev/null; then echo "a worker was left running"; exit 1; fi
"$pomona" "${args[@]}" --out "$work/stopped" --jobs 2 --resume > /dev/null
rm -rf "$work/stopped/workers"
diff -r "$work/one" "$work/stopped"
echo "dataset --jobs: identical for J = 1, 3 (nominal and field mix), after SIGKILL and resume, after SIGINT and resume"
