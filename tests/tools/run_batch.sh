#!/usr/bin/env bash
# run_batch.sh POMONA SCENARIO DIR CHECK: pomona run's worker processes, against a baseline of the
# same four episodes run with --jobs 1 (CHECK baseline writes it to DIR/j1; the others need it).
#   jobs     --jobs 2 gives the baseline's episodes.jsonl rows and report (wall times aside)
#   resume   a run whose coordinator is killed with SIGKILL after its first episode, resumed,
#            equals the baseline; so does one stopped with SIGINT (exit 130, no worker left)
#   faults   a crashing and a hanging episode are recorded as crashed and timed_out, counted
#            apart, and the other two episodes equal the baseline's
#   compare  the baseline against --jobs 2's run is not distinguishable; against a run whose
#            planner pads the robot by 10 cm it is better, and that run worse (exit 3 with
#            --fail-on-regression); runs of other seeds or scenarios are refused (exit 2)
#   report   report.html of the baseline and the padded run, opened in a real browser (headless
#            Chromium): every chart and section parsed, nothing fetched from elsewhere
#   slurm    a real single-node Slurm cluster (munged, slurmctld and slurmd from Debian's packages,
#            configured in DIR/slurm for this host and stopped after): the run's --slurm-script
#            submitted as a 4-task job array, its merge job waited for; the merged report equals
#            the baseline
#   merge    shards 1/2 and 2/2 merged give the baseline's report; shards of another seed, or an
#            incomplete set, are refused (exit 2, naming why)
set -u
pomona=$1 scenario=$2 dir=$3 check=$4
args=(--episodes 4 --set perception.kind=oracle --set strategy.kind=global --set planner.max_iterations=5000)
mkdir -p "$dir"

# same A B [EPISODES]: the rows (and, without EPISODES, the reports) of two run folders agree,
# wall-clock times aside.
same() {
  python3 - "$@" <<'EOF'
import json, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if "wall" not in k}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
a, b = sys.argv[1], sys.argv[2]
only = set(int(e) for e in sys.argv[3].split(",")) if len(sys.argv) > 3 else None
def rows(d):
    out = {}
    for line in open(d + "/episodes.jsonl"):
        r = json.loads(line)
        if only is None or r["episode"] in only:
            out[r["episode"]] = strip(r)
    return out
ra, rb = rows(a), rows(b)
if ra != rb or not ra:
    print(f"episodes differ between {a} and {b}: {sorted(ra)} against {sorted(rb)}")
    for e in ra:
        if ra[e] != rb.get(e):
            print(f"  episode {e} differs")
    sys.exit(1)
if only is None:
    ja = strip(json.load(open(a + "/report.json")))
    jb = strip(json.load(open(b + "/report.json")))
    if ja != jb:
        print(f"reports differ: {[k for k in ja if ja[k] != jb.get(k)]}")
        sys.exit(1)
print(f"{b} equals {a} ({len(ra)} episodes)")
EOF
}

# value DIR KEY.PATH: a number from DIR/report.json
value() {
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1]+"/report.json"))
for k in sys.argv[2].split("."): r=r[k]
print(r)' "$1" "$2"
}

expect_exit() {  # expect_exit CODE PATTERN CMD...: exit CODE and PATTERN in its output
  local code=$1 pattern=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ $rc -ne "$code" ] || ! grep -qE "$pattern" <<<"$out"; then
    echo "expected exit $code and /$pattern/ from: $*"; echo "got exit $rc: $out" | tail -5; exit 1
  fi
}

case "$check" in
baseline)
  rm -rf "$dir/j1"
  "$pomona" run "$scenario" "${args[@]}" --jobs 1 --out "$dir/j1" > "$dir/j1.log" 2>&1 || {
    tail -20 "$dir/j1.log"; exit 1; }
  [ "$(wc -l < "$dir/j1/episodes.jsonl")" -eq 4 ] || { echo "baseline: not 4 episodes"; exit 1; }
  echo "baseline: 4 episodes" ;;
jobs)
  rm -rf "$dir/j2"
  "$pomona" run "$scenario" "${args[@]}" --jobs 2 --out "$dir/j2" > "$dir/j2.log" 2>&1 || {
    tail -20 "$dir/j2.log"; exit 1; }
  same "$dir/j1" "$dir/j2" || exit 1 ;;
resume)
  rm -rf "$dir/killed"
  "$pomona" run "$scenario" "${args[@]}" --jobs 1 --out "$dir/killed" > "$dir/killed.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do  # until the first episode is recorded, at most 300 s
    [ -s "$dir/killed/episodes.jsonl" ] && break
    sleep 0.5
  done
  kill -9 $pid
  wait $pid 2>/dev/null
  pkill -9 -f -- "--worker $dir/killed" || true  # the orphaned worker, as after a power loss
  n=$(wc -l < "$dir/killed/episodes.jsonl")
  [ "$n" -ge 1 ] && [ "$n" -lt 4 ] || { echo "resume: $n episodes recorded before the kill"; exit 1; }
  [ ! -e "$dir/killed/report.json" ] || { echo "resume: a report before all episodes ended"; exit 1; }
  "$pomona" run --resume "$dir/killed" --jobs 1 > "$dir/resumed.log" 2>&1 || { tail -20 "$dir/resumed.log"; exit 1; }
  grep -q "$((4 - n)) of 4 episodes to run (resumed)" "$dir/resumed.log" || {
    echo "resume: did not run exactly the $((4 - n)) missing episodes"; head -3 "$dir/resumed.log"; exit 1; }
  same "$dir/j1" "$dir/killed" || exit 1
  # Ctrl-C (SIGINT): the workers stop, what finished is kept, exit 130; resumed, the same.
  rm -rf "$dir/interrupted"
  "$pomona" run "$scenario" "${args[@]}" --jobs 2 --out "$dir/interrupted" > "$dir/interrupted.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do
    [ -s "$dir/interrupted/episodes.jsonl" ] && break
    sleep 0.5
  done
  kill -INT $pid
  wait $pid
  rc=$?
  [ $rc -eq 130 ] || { echo "interrupt: exit $rc, expected 130"; tail -3 "$dir/interrupted.log"; exit 1; }
  grep -q "pomona run --resume" "$dir/interrupted.log" || { echo "interrupt: no resume hint"; exit 1; }
  ! pgrep -f -- "--worker $dir/interrupted" > /dev/null || { echo "interrupt: workers left running"; exit 1; }
  "$pomona" run --resume "$dir/interrupted" > /dev/null 2>&1 || exit 1
  same "$dir/j1" "$dir/interrupted" || exit 1
  expect_exit 2 "give no SCENARIO" "$pomona" run "$scenario" --resume "$dir/killed"
  expect_exit 2 "is not a run folder" "$pomona" run --resume "$dir/nothing_here" ;;
faults)
  rm -rf "$dir/faults"
  "$pomona" run "$scenario" "${args[@]}" --jobs 2 --episode-timeout 20 --inject-fault crash@1 \
    --inject-fault hang@2 --out "$dir/faults" > "$dir/faults.log" 2>&1 || { tail -20 "$dir/faults.log"; exit 1; }
  [ "$(value "$dir/faults" episodes_failed.crashed)" = 1 ] || { echo "faults: crash not recorded"; exit 1; }
  [ "$(value "$dir/faults" episodes_failed.timed_out)" = 1 ] || { echo "faults: hang not recorded"; exit 1; }
  [ "$(value "$dir/faults" episodes)" = 2 ] || { echo "faults: not 2 judged episodes"; exit 1; }
  grep -q "killed by signal 6 (Aborted)" "$dir/faults/episodes.jsonl" || { echo "faults: no signal in the reason"; exit 1; }
  same "$dir/j1" "$dir/faults" 0,3 || exit 1
  # The judged figures are those of episodes 0 and 3 alone.
  total=$(python3 -c 'import json,sys
print(sum(len(json.loads(l)["fruits"]) for l in open(sys.argv[1]) if json.loads(l)["episode"] in (0,3)))' \
    "$dir/j1/episodes.jsonl")
  [ "$(value "$dir/faults" fruits_total)" = "$total" ] || { echo "faults: fruits_total counts failed episodes"; exit 1; }
  rm -rf "$dir/blowup"
  "$pomona" run "$scenario" --episodes 2 --inject-fault sim_error@1 --set perception.kind=oracle \
    --set strategy.kind=global --set orchard.trees=1 --out "$dir/blowup" > "$dir/blowup.log" 2>&1 || exit 1
  [ "$(value "$dir/blowup" episodes_failed.sim_error)" = 1 ] || { echo "faults: sim_error not recorded"; exit 1; }
  echo "faults: crashed, timed_out and sim_error recorded apart; the rest equal the baseline" ;;
merge)
  rm -rf "$dir/shards" "$dir/merged" "$dir/other"
  for k in 1 2; do
    "$pomona" run "$scenario" "${args[@]}" --shard $k/2 --out "$dir/shards" > "$dir/shard$k.log" 2>&1 || {
      tail -20 "$dir/shard$k.log"; exit 1; }
  done
  [ "$(wc -l < "$dir/shards/shard-2-of-2/episodes.jsonl")" -eq 2 ] || { echo "merge: shard 2 not 2 episodes"; exit 1; }
  "$pomona" merge "$dir/shards/shard-1-of-2" "$dir/shards/shard-2-of-2" --out "$dir/merged" > "$dir/merge.log" 2>&1 || {
    cat "$dir/merge.log"; exit 1; }
  same "$dir/j1" "$dir/merged" || exit 1
  expect_exit 2 "2 of the run's 4 episodes are in none of the folders" \
    "$pomona" merge "$dir/shards/shard-1-of-2" --out "$dir/other/m"
  # Another seed's shard (its episodes made to fail at once: only the manifest matters here).
  "$pomona" run "$scenario" "${args[@]}" --seed 8 --shard 2/2 --inject-fault sim_error@1 \
    --inject-fault sim_error@3 --out "$dir/other" > /dev/null 2>&1 || exit 1
  expect_exit 2 "not parts of one run: seed" \
    "$pomona" merge "$dir/shards/shard-1-of-2" "$dir/other/shard-2-of-2" --out "$dir/other/m"
  expect_exit 2 "episode 1 is in both" \
    "$pomona" merge "$dir/shards/shard-2-of-2" "$dir/merged" --out "$dir/other/m2"
  echo "merge: the shards give the single run's report; mismatched folders refused" ;;
compare)
  [ -f "$dir/j2/report.json" ] || "$pomona" run "$scenario" "${args[@]}" --jobs 2 --out "$dir/j2" > /dev/null 2>&1
  expect_exit 0 "is not distinguishable at 95 %" "$pomona" compare "$dir/j1" "$dir/j2" --fail-on-regression
  rm -rf "$dir/padded" "$dir/cmp"
  "$pomona" run "$scenario" "${args[@]}" --set planner.padding_m=0.1 --out "$dir/padded" > /dev/null 2>&1 || exit 1
  expect_exit 3 "padded is worse at 95 %" "$pomona" compare "$dir/j1" "$dir/padded" --fail-on-regression --out "$dir/cmp"
  python3 -c 'import json,sys; c=json.load(open(sys.argv[1])); assert c["verdict"]=="worse" and c["mcnemar_p"]<0.05 \
    and c["difference_ci95"][1]<0, c' "$dir/cmp/compare.json" || exit 1
  expect_exit 0 "j1 is better at 95 %" "$pomona" compare "$dir/padded" "$dir/j1" --fail-on-regression
  rm -rf "$dir/seed8" "$dir/trellis"
  "$pomona" run "$scenario" "${args[@]}" --seed 8 --inject-fault sim_error@0 --inject-fault sim_error@1 \
    --inject-fault sim_error@2 --inject-fault sim_error@3 --out "$dir/seed8" > /dev/null 2>&1 || exit 1
  expect_exit 2 "different episode seeds" "$pomona" compare "$dir/j1" "$dir/seed8"
  "$pomona" run "$(dirname "$scenario")/trellis.yaml" --episodes 1 --inject-fault sim_error@0 \
    --out "$dir/trellis" > /dev/null 2>&1 || exit 1
  expect_exit 2 "different scenarios" "$pomona" compare "$dir/j1" "$dir/trellis"
  echo "compare: verdicts and refusals as expected" ;;
report)
  [ -f "$dir/padded/report.json" ] || "$pomona" run "$scenario" "${args[@]}" --set planner.padding_m=0.1 \
    --out "$dir/padded" > /dev/null 2>&1
  rm -rf "$dir/html"
  "$pomona" report "$dir/j1" "$dir/padded" --out "$dir/html" > /dev/null || exit 1
  page="$dir/html/report.html"
  if grep -Eo '(src|href)="[a-z]+:' "$page" | grep -v 'href="file:' | head -1 | grep -q .; then
    echo "report: the page fetches from elsewhere"; exit 1
  fi
  dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --dump-dom "file://$page" 2>/dev/null)
  [ -n "$dom" ] || { echo "report: the browser did not load the page"; exit 1; }
  svgs=$(grep -o '<svg' "$page" | wc -l)
  [ "$svgs" -eq 10 ] || { echo "report: $svgs charts, expected 10"; exit 1; }
  [ "$(grep -o '<svg' <<<"$dom" | wc -l)" -eq "$svgs" ] || { echo "report: the browser parsed another number of charts"; exit 1; }
  for h in "Success rate" "Outcomes" "Distance" "Height" "Occlusion" "Centre error" "Orientation error" \
           "Cycle time" "Where it goes" "Planning" "Episodes"; do
    grep -q "<h[23]>$h" <<<"$dom" || { echo "report: no section '$h' in the parsed page"; exit 1; }
  done
  # Both runs' episode tables, each row with its seed and replay command.
  [ "$(grep -o -- '--episodes 1 --record replay' <<<"$dom" | wc -l)" -eq 8 ] || { echo "report: not 8 episode rows"; exit 1; }
  rate=$(python3 -c 'import json,sys; print("%.1f %%" % (100 * json.load(open(sys.argv[1]))["success_rate"]))' \
    "$dir/j1/report.json")
  grep -q "<td>$rate</td>" <<<"$dom" || { echo "report: the baseline's success rate $rate is not on the page"; exit 1; }
  # A recorded run: its row links the episode's video and shows its base view, both found from
  # the page's folder.
  rm -rf "$dir/recorded" "$dir/rec" "$dir/html_rec"
  "$pomona" run "$scenario" --episodes 1 --set perception.kind=oracle --set strategy.kind=global \
    --record "$dir/rec" --out "$dir/recorded" > /dev/null 2>&1 || exit 1
  "$pomona" report "$dir/recorded" --out "$dir/html_rec" > /dev/null || exit 1
  for link in $(grep -o 'href="[^"]*\.mp4"\|src="[^"]*\.png"' "$dir/html_rec/report.html" | sed 's/^[a-z]*="//; s/"$//'); do
    [ -s "$dir/html_rec/$link" ] || { echo "report: the recording link $link leads nowhere"; exit 1; }
    n=$((${n:-0} + 1))
  done
  [ "${n:-0}" -eq 2 ] || { echo "report: $n recording links, expected the video and the base view"; exit 1; }
  echo "report: $svgs charts, every section parsed by Chromium; recordings linked" ;;
slurm)
  s="$dir/slurm"
  rm -rf "$s" && mkdir -p "$s/munge" "$s/spool" "$s/state" "$s/log"
  s=$(cd "$s" && pwd)
  host=$(hostname -s)
  stop() {
    for p in slurmd slurmctld munge/munged; do
      [ -f "$s/$p.pid" ] && kill "$(cat "$s/$p.pid")" 2>/dev/null
    done
  }
  trap stop EXIT
  dd if=/dev/urandom of="$s/munge/munge.key" bs=1024 count=1 2>/dev/null && chmod 400 "$s/munge/munge.key"
  munged --force --key-file="$s/munge/munge.key" --socket="$s/munge/munge.socket" \
    --pid-file="$s/munge/munged.pid" --log-file="$s/munge/munged.log" --seed-file="$s/munge/munged.seed" || {
    echo "slurm: munged did not start"; cat "$s/munge/munged.log"; exit 1; }
  cat > "$s/slurm.conf" <<CONF
ClusterName=pomona-test
SlurmctldHost=$host
SlurmUser=$(id -un)
AuthType=auth/munge
AuthInfo=socket=$s/munge/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$s/slurm.conf"
  slurmctld -c || { echo "slurm: slurmctld did not start"; cat "$s/log/slurmctld.log"; exit 1; }
  slurmd || { echo "slurm: slurmd did not start"; cat "$s/log/slurmd.log"; exit 1; }
  for _ in $(seq 60); do
    sinfo -h -o %t 2>/dev/null | grep -q idle && break
    sleep 1
  done
  sinfo -h -o %t | grep -q idle || { echo "slurm: the node did not come up"; tail -5 "$s/log/slurmd.log"; exit 1; }
  "$pomona" run "$scenario" "${args[@]}" --out "$s/out" --slurm-script --tasks 4 > "$s/job.sbatch" || exit 1
  (cd "$s" && sbatch --cpus-per-task=1 job.sbatch) || { echo "slurm: sbatch refused the script"; exit 1; }
  for _ in $(seq 900); do  # the array and the merge it submits, at most 15 min
    [ -f "$s/out/merged/report.json" ] && [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 1
  done
  [ -f "$s/out/merged/report.json" ] || {
    echo "slurm: no merged report"; squeue; tail -5 "$s"/*.out "$s"/out/*.out 2>/dev/null; exit 1; }
  ls "$s/out" | grep -c '^shard-[1-4]-of-4$' | grep -qx 4 || { echo "slurm: not 4 shard folders"; ls "$s/out"; exit 1; }
  same "$dir/j1" "$s/out/merged" || exit 1
  echo "slurm: a 4-task array on a real Slurm, merged, equals the single run" ;;
*) echo "run_batch.sh: unknown check $check"; exit 2 ;;
esac
