#!/usr/bin/env bash
# kill_resume.sh POMONA SCENARIO DIR WHAT [KILLS]: `kill -9` of every process of a `pomona WHAT`
# (dataset, train or run) at KILLS (default 12) seeded moments of an uninterrupted run's length,
# as a power loss would stop it. After each kill every file in the output is whole: byte-equal to
# the uninterrupted run's, or (for the files that grow as the work goes on) one that parses, or a
# temporary; then --resume, killed again at the next moment until one finishes, gives the same
# files as the uninterrupted run.
set -euo pipefail
pomona=$1 scenario=$2 dir=$3 what=$4 kills=${5:-12}
rm -rf "$dir" && mkdir -p "$dir"
small=(--set cameras.base.width=160 --set cameras.base.height=120 --set cameras.wrist.width=160
       --set cameras.wrist.height=120)

case "$what" in
  dataset)
    out=dataset
    start=("$pomona" dataset "$scenario" --frames 10 --frames-per-scene 2 --jobs 2 "${small[@]}" --out)
    resume=("$pomona" dataset "$scenario" --frames 10 --frames-per-scene 2 --jobs 2 "${small[@]}" --resume --out)
    ;;
  train)
    "$pomona" dataset "$scenario" --frames 6 "${small[@]}" --out "$dir/ds" > /dev/null
    out=rpn.pt
    tiny=(--data "$dir/ds" --epochs 3 --checkpoint-every 1 --width 0.35 --input-size 64 --neck-channels 16
          --prototypes 8 --batch 2 --threads 1)
    start=("$pomona" train rpn "${tiny[@]}" --out)
    resume=("$pomona" train rpn "${tiny[@]}" --resume --out)
    ;;
  run)
    out=run
    args=(--episodes 3 --jobs 2 --set perception.kind=oracle --set strategy.kind=global
          --set planner.max_iterations=5000 --set orchard.fruit.per_tree=6)
    start=("$pomona" run "$scenario" "${args[@]}" --out)
    resume=("$pomona" run --resume)
    ;;
  *) echo "kill_resume.sh: WHAT is dataset, train or run"; exit 2 ;;
esac

t0=$(date +%s.%N)
"${start[@]}" "$dir/ref/$out" > "$dir/ref.log" 2>&1 || { tail -20 "$dir/ref.log"; exit 1; }
t1=$(date +%s.%N)
length=$(python3 -c "print(max(0.5, $t1 - $t0))")

# kill_at DELAY CMD...: starts CMD, kills every process whose command line names the work folder
# DELAY s later (SIGKILL, all at once, workers too); returns 0 if CMD had already finished, and
# then sets `took` to how long it ran.
kill_at() {
  local delay=$1; shift
  "$@" > "$dir/last.log" 2>&1 &
  local pid=$! t0
  t0=$(date +%s.%N)
  while kill -0 "$pid" 2> /dev/null; do
    if awk -v now="$(date +%s.%N)" -v t0="$t0" -v d="$delay" 'BEGIN { exit !(now - t0 >= d) }'; then
      pkill -KILL -f -- "$dir/k" || true
      wait "$pid" 2> /dev/null || true
      return 1
    fi
    sleep 0.02
  done
  wait "$pid" || { echo "failed before the kill:"; tail -20 "$dir/last.log"; exit 1; }
  took=$(awk -v now="$(date +%s.%N)" -v t0="$t0" 'BEGIN { print now - t0 }')
  return 0
}

# whole K: every file of work folder K is the reference's, a growing file that parses, or a temporary.
whole() {
  python3 - "$dir/ref" "$1" <<'EOF'
import csv, filecmp, json, os, sys
ref, k = sys.argv[1], sys.argv[2]
bad = []
for root, _, files in os.walk(k):
    for name in files:
        p = os.path.join(root, name)
        rel = os.path.relpath(p, k)
        if ".tmp" in name or "/workers/" in "/" + rel or "/.scratch" in p:
            continue
        r = os.path.join(ref, rel)
        if os.path.exists(r) and filecmp.cmp(p, r, shallow=False):
            continue
        try:
            if name.endswith(".jsonl"):
                [json.loads(line) for line in open(p)]
            elif name.endswith(".json"):
                json.load(open(p))
            elif name.endswith(".csv"):
                rows = list(csv.reader(open(p)))
                assert rows and all(len(x) == len(rows[0]) for x in rows)
            elif name.endswith(".png"):  # the loss curves so far: a whole PNG
                data = open(p, "rb").read()
                assert data.startswith(b"\x89PNG\r\n\x1a\n") and data[-12:-4] == b"\0\0\0\0IEND", "cut short"
            elif name.endswith(".pt"):  # model files differ from the reference's in their archive ids
                assert os.path.getsize(p) > 0
            else:
                raise AssertionError("unexpected file")
        except Exception as e:
            bad.append(f"{rel}: {e}")
if bad:
    print("not whole after kill -9:", *bad, sep="\n  ")
    sys.exit(1)
EOF
}

# same A B: the outputs agree; model files by their tensors (the archives' ids differ run to run),
# run folders wall-clock times aside.
same() {
  python3 - "$1" "$2" "$what" <<'EOF'
import filecmp, json, os, sys, zipfile
a, b, what = sys.argv[1:]
def files(d):
    out = set()
    for root, _, names in os.walk(d):
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), d)
            if not rel.endswith(".log") and ".ckpt/" not in rel:
                out.add(rel)
    return out
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if "wall" not in k and k not in ("record",)}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
fa, fb = files(a), files(b)
if fa != fb:
    print("different files:", sorted(fa ^ fb)); sys.exit(1)
for rel in sorted(fa):
    p, q = os.path.join(a, rel), os.path.join(b, rel)
    if rel.endswith(".pt"):
        za, zb = zipfile.ZipFile(p), zipfile.ZipFile(q)
        names = [n for n in za.namelist() if not n.endswith("serialization_id")]
        if names != [n for n in zb.namelist() if not n.endswith("serialization_id")] or \
           any(za.read(n) != zb.read(n) for n in names):
            print("different weights:", rel); sys.exit(1)
    elif what == "run" and rel.endswith(".json"):
        if strip(json.load(open(p))) != strip(json.load(open(q))):
            print("different:", rel); sys.exit(1)
    elif what == "run" and rel.endswith(".jsonl"):
        if [strip(json.loads(l)) for l in open(p)] != [strip(json.loads(l)) for l in open(q)]:
            print("different:", rel); sys.exit(1)
    elif rel.endswith(".png") and what == "train":
        continue  # the loss curves' picture: drawn from losses.csv, which is compared
    elif not filecmp.cmp(p, q, shallow=False):
        print("different:", rel); sys.exit(1)
EOF
}

# continue_in K: sets `again` to the command that carries on the work in folder K: --resume, or
# for a run killed before its run.json was written (it had not begun: there is no run folder to
# resume) the command it was started with.
continue_in() {
  again=("${resume[@]}" "$1/$out")
  if [ "$what" = run ] && [ ! -f "$1/$out/run.json" ]; then again=("${start[@]}" "$1/$out"); fi
}

# Seeded moments in (0.1, 1.1) of the uninterrupted run's length: some land after it would have
# ended, when the resumed run has little or nothing left to do. A run that ends before its moment
# (the machine was busier when the length was taken) shortens the length the next ones take.
mapfile -t fractions < <(python3 -c "
import random
r = random.Random(37)
for _ in range($kills): print(round(0.1 + r.random(), 3))")
n_killed=0
for i in "${!fractions[@]}"; do
  k="$dir/k$i"
  mkdir -p "$k"
  moment=$(awk -v f="${fractions[$i]}" -v l="$length" 'BEGIN { printf "%.2f", f * l }')
  if kill_at "$moment" "${start[@]}" "$k/$out"; then
    echo "moment $i ($moment s): finished before the kill, after $took s"
    length=$took
  else
    n_killed=$((n_killed + 1))
    whole "$k" || exit 1
    # Resume, killed again half-way through what is left, then resumed to the end.
    continue_in "$k"
    if ! kill_at "$(awk -v m="$moment" 'BEGIN { printf "%.2f", m / 2 }')" "${again[@]}"; then
      whole "$k" || exit 1
      continue_in "$k"
      "${again[@]}" > "$dir/resume.log" 2>&1 || { echo "resume failed:"; tail -20 "$dir/resume.log"; exit 1; }
    fi
  fi
  same "$dir/ref" "$k" || { echo "moment $i ($moment s)"; exit 1; }
  rm -rf "$k"
done
[ "$n_killed" -ge $((kills / 2)) ] || { echo "only $n_killed of $kills moments killed the run"; exit 1; }
echo "kill -9 $what: $n_killed of $kills runs killed, each resumed to the uninterrupted run's files"
