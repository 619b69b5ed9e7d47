#!/usr/bin/env bash
# full_disk.sh POMONA SCENARIO DIR: a run's report, a dataset, a training checkpoint and a
# recording written onto a small tmpfs that fills up part-way. Each fails with exit 1 and a
# message naming the file it could not write, leaves what was there before whole (the same bytes,
# no temporaries), and a retry with space finishes with the files of a run that never ran out.
# Needs root to mount the tmpfs (CI runs as root): exits 77 (skipped) otherwise.
set -euo pipefail
pomona=$1 scenario=$2 dir=$3
[ "$(id -u)" -eq 0 ] || { echo "full_disk.sh: needs root to mount a tmpfs; skipped"; exit 77; }
rm -rf "$dir" && mkdir -p "$dir/mnt"
mount -t tmpfs -o size=32m tmpfs "$dir/mnt" 2> /dev/null || { echo "full_disk.sh: cannot mount a tmpfs; skipped"; exit 77; }
trap 'umount "$dir/mnt"' EXIT
mnt=$dir/mnt
small=(--set cameras.base.width=160 --set cameras.base.height=120 --set cameras.wrist.width=160
       --set cameras.wrist.height=120)
run_args=(--set perception.kind=oracle --set strategy.kind=global --set planner.max_iterations=5000
          --set orchard.fruit.per_tree=6)

# fill KB: leaves KB kilobytes free on the tmpfs.
fill() {
  local avail
  avail=$(df --output=avail -k "$mnt" | tail -1)
  [ "$avail" -gt "$1" ] && dd if=/dev/zero of="$mnt/filler" bs=1k count=$((avail - $1)) status=none 2> /dev/null || true
}
unfill() { rm -f "$mnt/filler"; }
# snapshot FOLDER: checksums of its files, temporaries included.
snapshot() { (cd "$1" && find . -type f ! -name filler -exec md5sum {} + | sort -k2); }
# expect_full LOG CMD...: CMD exits 1 naming a file under the tmpfs as one it cannot write.
expect_full() {
  local log=$1; shift
  local rc=0
  "$@" > "$log" 2>&1 || rc=$?
  [ "$rc" -eq 1 ] || { echo "expected exit 1 on a full disk, got $rc: $*"; tail -5 "$log"; exit 1; }
  grep -q "cannot write.*$mnt/" "$log" || { echo "no message naming the file: $*"; tail -5 "$log"; exit 1; }
  grep -o "cannot write[^:]*" "$log" | head -1
}
# kept BEFORE FOLDER: every file listed in BEFORE is still there, byte for byte, and no
# temporary is left.
kept() {
  local now
  now=$(snapshot "$2")
  while read -r sum name; do
    grep -q "^$sum  $name\$" <<< "$now" || { echo "$name changed or was lost on the full disk"; exit 1; }
  done < "$1"
  if grep -q '\.tmp' <<< "$now"; then echo "a temporary was left: $(grep '\.tmp' <<< "$now")"; exit 1; fi
}

# A run's report: the episodes are recorded, then report.json finds no room. The retry's report
# is the one the run wrote when it had room (whether two runs agree is cli.run.deterministic's).
"$pomona" run "$scenario" "${run_args[@]}" --episodes 2 --out "$mnt/run" > /dev/null 2>&1
mv "$mnt/run/report.json" "$dir/report_with_room.json"
snapshot "$mnt/run" > "$dir/before"
fill 0
expect_full "$dir/run.log" "$pomona" run --resume "$mnt/run"
kept "$dir/before" "$mnt/run"
unfill
"$pomona" run --resume "$mnt/run" > /dev/null 2>&1
python3 - "$dir/report_with_room.json" "$mnt/run/report.json" "$mnt/run/episodes.jsonl" <<'EOF'
import json, sys
strip = lambda x: {k: strip(v) for k, v in x.items() if "wall" not in k} if isinstance(x, dict) else \
    [strip(v) for v in x] if isinstance(x, list) else x
def differences(x, y, where=""):
    if isinstance(x, dict) and isinstance(y, dict):
        return [d for k in sorted(set(x) | set(y)) for d in differences(x.get(k), y.get(k), where + "/" + k)]
    if isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        return [d for i, (u, v) in enumerate(zip(x, y)) for d in differences(u, v, where + "/" + str(i))]
    return [] if x == y else [f"{where}: {x!r} against {y!r}"]
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
if a != b:
    # Which figures differ, and how the episodes ended.
    print("\n".join(differences(a, b)[:12]))
    for line in open(sys.argv[3]):
        e = json.loads(line)
        print(f"episode {e['episode']}: {e['status']} {e['reason']}")
    sys.exit("the retried run's report differs from the one it wrote with room")
EOF
rm -rf "$mnt/run"

# A dataset: some frames fit, then one does not.
"$pomona" dataset "$scenario" --frames 8 "${small[@]}" --out "$dir/ref_ds" > /dev/null 2>&1
"$pomona" dataset "$scenario" --frames 8 "${small[@]}" --out "$mnt/ds" > /dev/null 2>&1 || true
rm -rf "$mnt/ds"
fill 120
expect_full "$dir/ds.log" "$pomona" dataset "$scenario" --frames 8 "${small[@]}" --out "$mnt/ds"
snapshot "$mnt/ds" > "$dir/before"
n=$(ls "$mnt/ds/labels" 2> /dev/null | wc -l)
[ "$n" -lt 8 ] || { echo "the dataset fitted: the test's disk is too large"; exit 1; }
kept "$dir/before" "$mnt/ds"
unfill
"$pomona" dataset "$scenario" --frames 8 "${small[@]}" --out "$mnt/ds" --resume > /dev/null 2>&1
diff -r "$dir/ref_ds" "$mnt/ds" > /dev/null || { echo "the resumed dataset differs"; exit 1; }
rm -rf "$mnt/ds"

# A training checkpoint: the first epoch's model and checkpoint fit, the second's do not.
"$pomona" dataset "$scenario" --frames 6 "${small[@]}" --out "$dir/train_ds" > /dev/null 2>&1
tiny=(--data "$dir/train_ds" --width 0.35 --input-size 64 --neck-channels 16 --prototypes 8 --batch 2 --threads 1)
"$pomona" train rpn "${tiny[@]}" --epochs 2 --out "$dir/ref_m/rpn.pt" > /dev/null 2>&1
"$pomona" train rpn "${tiny[@]}" --epochs 1 --out "$mnt/m/rpn.pt" > /dev/null 2>&1
snapshot "$mnt/m" > "$dir/before"
fill 0
expect_full "$dir/train.log" "$pomona" train rpn "${tiny[@]}" --epochs 2 --resume --out "$mnt/m/rpn.pt"
kept "$dir/before" "$mnt/m"
unfill
"$pomona" train rpn "${tiny[@]}" --epochs 2 --resume --out "$mnt/m/rpn.pt" > /dev/null 2>&1
python3 - "$dir/ref_m/rpn.pt" "$mnt/m/rpn.pt" <<'EOF'
import sys, zipfile
a, b = (zipfile.ZipFile(p) for p in sys.argv[1:])
names = [n for n in a.namelist() if not n.endswith("serialization_id")]
same = names == [n for n in b.namelist() if not n.endswith("serialization_id")] and all(a.read(n) == b.read(n) for n in names)
sys.exit(0 if same else "the retried training's weights differ from an uninterrupted run's")
EOF
cmp "$dir/ref_m/rpn.losses.csv" "$mnt/m/rpn.losses.csv"
rm -rf "$mnt/m"

# A recording: the overview video finds no room. The episode is recorded as crashed with the
# reason; a run with space records it whole.
fill 200
"$pomona" run "$scenario" "${run_args[@]}" --episodes 1 --record "$mnt/rec" --out "$dir/rec_run" > "$dir/rec.log" 2>&1 || true
grep -q '"status":"crashed"' "$dir/rec_run/episodes.jsonl" || { echo "the episode was not recorded as crashed"; exit 1; }
grep -q "cannot write.*$mnt/rec/" "$dir/rec_run/episodes.jsonl" || { echo "no reason naming the file"; cat "$dir/rec_run/episodes.jsonl"; exit 1; }
if ls "$mnt/rec" | grep -q '\.tmp\|\.mp4$'; then echo "a partial video was left: $(ls "$mnt/rec")"; exit 1; fi
unfill
rm -rf "$dir/rec_run" "$mnt/rec"
"$pomona" run "$scenario" "${run_args[@]}" --episodes 1 --record "$mnt/rec" --out "$dir/rec_run" > /dev/null 2>&1
[ -s "$mnt/rec/episode_0.mp4" ] || { echo "no video after the retry"; exit 1; }
echo "full disk: report, dataset, checkpoint and recording fail naming the file, keep what was there, and finish with space"
